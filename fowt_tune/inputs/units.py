"""Unit strings of input tables (e.g. ``kN.m.s/rad``) turned into SI scale factors.

A unit is a product of tokens separated by ``.``, ``*`` or ``·``, optionally followed by
``/`` and a denominator of the same form (``kN.s/m``, ``N.m/deg``). Each token carries a
scale to SI and a dimension in force (F), length (L) and time (T); angles are dimensionless
(``rad`` = 1, ``deg`` = pi/180) so the paper's "kN.m.rad" reads as kN·m per radian.
"""

from __future__ import annotations

import math
import re

# token -> (scale to SI, (F, L, T) exponents)
_TOKENS = {
    "": (1.0, (0, 0, 0)),
    "-": (1.0, (0, 0, 0)),
    "1": (1.0, (0, 0, 0)),
    "rad": (1.0, (0, 0, 0)),
    "deg": (math.pi / 180.0, (0, 0, 0)),
    "rpm": (2.0 * math.pi / 60.0, (0, 0, -1)),
    "N": (1.0, (1, 0, 0)),
    "kN": (1e3, (1, 0, 0)),
    "MN": (1e6, (1, 0, 0)),
    "Nm": (1.0, (1, 1, 0)),
    "kNm": (1e3, (1, 1, 0)),
    "MNm": (1e6, (1, 1, 0)),
    "m": (1.0, (0, 1, 0)),
    "s": (1.0, (0, 0, 1)),
}

_SPLIT = re.compile(r"[.*·]")


def parse_unit(unit: str) -> tuple[float, tuple[int, int, int]]:
    """Scale factor to SI and (force, length, time) dimension of a unit string.

    Parameters
    ----------
    unit : str
        Unit such as ``"kN.m.s/rad"``, ``"N/rad"``, ``"m/s"``, ``"deg"``.

    Returns
    -------
    scale : float
        Multiply a value in ``unit`` by this to get SI. [-]
    dims : tuple of int
        Exponents of force, length and time.

    Raises
    ------
    ValueError
        If a token is unknown or the string has more than one ``/``.
    """
    text = unit.strip()
    parts = text.split("/")
    if len(parts) > 2:
        raise ValueError(f"unit '{unit}' has more than one '/'")
    scale = 1.0
    dims = [0, 0, 0]
    for sign, part in zip((1, -1), parts):
        for token in _SPLIT.split(part.strip()):
            token = token.strip()
            if token not in _TOKENS:
                known = ", ".join(sorted(t for t in _TOKENS if t not in ("", "-", "1")))
                raise ValueError(f"unknown unit '{token}' in '{unit}' (known: {known})")
            token_scale, token_dims = _TOKENS[token]
            scale *= token_scale**sign
            for i in range(3):
                dims[i] += sign * token_dims[i]
    return scale, tuple(dims)


def format_dims(dims: tuple[int, int, int]) -> str:
    """Readable SI form of a (force, length, time) dimension, e.g. ``N.m.s``."""
    names = ("N", "m", "s")
    num = [n if e == 1 else f"{n}^{e}" for n, e in zip(names, dims) if e > 0]
    den = [n if e == -1 else f"{n}^{-e}" for n, e in zip(names, dims) if e < 0]
    text = ".".join(num) or "1"
    return f"{text}/{'.'.join(den)}" if den else text
