"""Parameter-by-parameter comparison of two DISCON.IN files, as ROSCO 2.10 reads them."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Difference:
    """One parameter whose value ROSCO would read differently from two files.

    Attributes
    ----------
    name : str
        ROSCO parameter name.
    a, b : object
        The value read from each file (a tuple for arrays, None when missing/unusable).
    reason : str
        ``value``, ``length``, ``missing in a`` or ``missing in b``.
    """

    name: str
    a: object
    b: object
    reason: str


def _same(x, y, rtol):
    if isinstance(x, tuple) or isinstance(y, tuple):
        x = x if isinstance(x, tuple) else (x,)
        y = y if isinstance(y, tuple) else (y,)
        return len(x) == len(y) and all(_same(p, q, rtol) for p, q in zip(x, y))
    if isinstance(x, (int, float)) and isinstance(y, (int, float)):
        return math.isclose(float(x), float(y), rel_tol=rtol, abs_tol=1e-12)
    return str(x).strip().lower() == str(y).strip().lower()


def diff_discon(path_a, path_b, *, rtol: float = 1e-6) -> list:
    """Parameters that ROSCO 2.10 would read differently from two DISCON.IN files.

    Both files are read with :func:`fowt_tune.discon.reader.read_discon` (ROSCO's own lookup
    rules), so layout, comments and number formatting do not count; only values do.

    Parameters
    ----------
    path_a, path_b : str or Path
        The two DISCON.IN files.
    rtol : float
        Relative tolerance under which two numbers count as equal. [-]

    Returns
    -------
    list of Difference
        In ROSCO's reading order.
    """
    from ..readers.discon import read_discon

    a, b = read_discon(path_a), read_discon(path_b)
    out = []
    for name, pa in a.parameters.items():
        pb = b.parameters.get(name)
        va = pa.value if pa.ok else None
        vb = pb.value if pb is not None and pb.ok else None
        if va is None and vb is None:
            continue
        if isinstance(va, str) and isinstance(vb, str) and name.lower().endswith("filename"):
            # file names: ROSCO opens them relative to its working folder, written relative
            # to each DISCON.IN here; compare the files they name
            va_path = (Path(path_a).parent / va).resolve()
            if va_path == (Path(path_b).parent / vb).resolve():
                continue
        if va is None or vb is None:
            out.append(Difference(name, va, vb, "missing in a" if va is None else "missing in b"))
        elif not _same(va, vb, rtol):
            la = len(va) if isinstance(va, tuple) else 1
            lb = len(vb) if isinstance(vb, tuple) else 1
            out.append(Difference(name, va, vb, "length" if la != lb else "value"))
    return out


def format_differences(differences, label_a: str = "a", label_b: str = "b") -> str:
    """The differences as a Markdown table (long arrays shortened).

    Parameters
    ----------
    differences : list of Difference
    label_a, label_b : str
        Column titles for the two files.

    Returns
    -------
    str
    """
    def short(v):
        if isinstance(v, tuple):
            text = " ".join(f"{x:.6g}" if isinstance(x, float) else str(x) for x in v[:4])
            return f"[{len(v)}] {text}{' ...' if len(v) > 4 else ''}"
        return f"{v:.7g}" if isinstance(v, float) else str(v)

    lines = [f"| parameter | {label_a} | {label_b} | |", "|---|---|---|---|"]
    lines += [f"| {d.name} | {short(d.a)} | {short(d.b)} | {d.reason} |" for d in differences]
    return "\n".join(lines)
