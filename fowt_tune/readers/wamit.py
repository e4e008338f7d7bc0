"""WAMIT output files as HydroDyn reads them: the added mass and radiation damping (``.1``),
the hydrostatic restoring (``.hst``), the wave excitation (``.3``), dimensional (SI), and
SS_Fitting's radiation state-space (``.ss``)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..inputs.errors import InputError, read_user_text
from .cp_surface import fortran_real

__all__ = ["WaveExcitation", "read_wamit_1_matrix", "read_wamit_excitation",
           "read_wamit_hst_matrix", "read_wamit_ss"]

#: WAMIT's length-scale exponent of A_ij and B_ij for (surge, surge), (surge, pitch),
#: (pitch, pitch): L^3, L^4, L^5.
_WAMIT_POWER = np.array([[3, 4], [4, 5]])


def _wamit_entries(path, what, expect):
    """WAMIT rows as {(first column value, i, j): the remaining numbers}."""
    rows = {}
    for lineno, line in enumerate(read_user_text(path, what).splitlines(), 1):
        words = line.split()
        if not words:
            continue
        try:
            numbers = [float(w) for w in words]
        except ValueError:
            raise InputError(f"expected '{expect}'", path=path, line=lineno) from None
        if len(numbers) < (4 if "PER" in expect else 3):
            raise InputError(f"expected '{expect}'", path=path, line=lineno)
        if "PER" in expect:
            rows[(numbers[0], int(numbers[1]), int(numbers[2]))] = numbers[3:]
        else:
            rows[(int(numbers[0]), int(numbers[1]))] = numbers[2:]
    return rows


def read_wamit_1_matrix(path, rho: float, length: float = 1.0):
    """Surge-pitch added mass and radiation damping from a WAMIT ``.1`` file, dimensional.

    Parameters
    ----------
    path : Path
        The ``.1`` file: rows ``PER I J A [B]`` (PER = -1 zero, PER = 0 infinite frequency).
    rho : float
        Water density. [kg/m³]
    length : float
        WAMIT length scale ULEN. [m]

    Returns
    -------
    omega : numpy.ndarray, shape (n,)
        Frequencies, ascending, 0 first and inf last. [rad/s]
    added_mass : numpy.ndarray, shape (n, 2, 2)
        ρ L^k A_ij for i, j in (surge, pitch). [kg, kg·m, kg·m²]
    damping : numpy.ndarray, shape (n, 2, 2)
        ρ ω L^k B_ij (0 at both limits). [N·s/m, N·s, N·m·s/rad]

    Raises
    ------
    InputError
        For an unreadable file or one without pitch (5, 5) entries at both limits.
    """
    rows = _wamit_entries(path, "WAMIT .1 file", "PER I J A [B]")
    index = {1: 0, 5: 1}
    by_omega = {}
    for (per, i, j), rest in rows.items():
        if i in index and j in index:
            w = 0.0 if per < 0 else math.inf if per == 0 else 2.0 * math.pi / per
            a = rest[0]
            b = rest[1] if len(rest) > 1 else 0.0
            by_omega.setdefault(w, {})[(index[i], index[j])] = (a, b)
    if (1, 1) not in by_omega.get(0.0, {}) or (1, 1) not in by_omega.get(math.inf, {}):
        raise InputError("no pitch (5, 5) added mass at both the zero (PER = -1) and "
                         "infinite (PER = 0) frequency limits", path=path)
    omega = np.array(sorted(by_omega))
    scale = rho * float(length) ** _WAMIT_POWER
    added = np.zeros((len(omega), 2, 2))
    damping = np.zeros((len(omega), 2, 2))
    for n, w in enumerate(omega):
        for (i, j), (a, b) in by_omega[w].items():
            added[n, i, j] = a * scale[i, j]
            if math.isfinite(w) and w > 0.0:
                damping[n, i, j] = b * w * scale[i, j]
    return omega, added, damping


def read_wamit_hst_matrix(path, rho: float, gravity: float, length: float = 1.0):
    """Surge-pitch hydrostatic restoring from a WAMIT ``.hst`` file. [N/m, N, N·m/rad]

    Parameters
    ----------
    path : Path
        Rows ``I J C`` (non-dimensional).
    rho, gravity, length : float
        [kg/m³], [m/s²], ULEN [m].

    Returns
    -------
    numpy.ndarray, shape (2, 2)
        ρ g L^(k-1) C_ij for i, j in (surge, pitch) (C_11 = C_15 = 0 for a free-floating
        body; the entries are read, not assumed).

    Raises
    ------
    InputError
        For an unreadable file or one without the (5, 5) entry.
    """
    rows = _wamit_entries(path, "WAMIT .hst file", "I J C")
    if (5, 5) not in rows:
        raise InputError("no pitch (5, 5) entry", path=path)
    index = {1: 0, 5: 1}
    out = np.zeros((2, 2))
    scale = rho * gravity * float(length) ** (_WAMIT_POWER - 1)
    for (i, j), rest in rows.items():
        if i in index and j in index:
            out[index[i], index[j]] = rest[0] * scale[index[i], index[j]]
    return out


@dataclass
class WaveExcitation:
    """First-order pitch excitation per unit amplitude from a WAMIT ``.3`` file.

    Attributes
    ----------
    omega : numpy.ndarray
        Wave frequencies, increasing. [rad/s]
    x : numpy.ndarray (complex)
        Nondimensional exciting moment X̄_5 per unit wave amplitude A (WAMIT's
        ``X̄_i = X_i / (rho·g·A·ULEN^m)``, m = 3 for moments). [-]
    path : Path
    heading : float
        Wave heading. [deg]
    ulen : float
        WAMIT length scale ULEN of the file. [m]
    """

    omega: np.ndarray
    x: np.ndarray
    path: Path
    heading: float = 0.0
    ulen: float = 1.0


def read_wamit_excitation(path, heading: float = 0.0, dof: int = 5,
                          ulen: float = 1.0) -> WaveExcitation:
    """First-order excitation of one mode and heading from a WAMIT ``.3`` file.

    Parameters
    ----------
    path : str or Path
        The ``.3`` file: PER [s], BETA [deg], I, Mod, Pha [deg], Re, Im per line (PER < 0 or
        0 rows, the zero and infinite frequency, are skipped).
    heading : float
        Wave heading BETA. [deg]
    dof : int
        Mode I (5 = pitch). [-]
    ulen : float
        WAMIT length scale ULEN the file was computed with (in the WAMIT input; HydroDyn's
        WAMITULEN). [m]

    Returns
    -------
    WaveExcitation

    Raises
    ------
    InputError
        For a missing or unreadable file, or no rows of that heading and mode.
    """
    path = Path(path)
    text = read_user_text(path, "WAMIT excitation file (.3)", errors="replace")
    rows = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        parts = line.split()
        if not parts:
            continue
        if len(parts) < 7:
            raise InputError(f"expected 7 columns (PER BETA I Mod Pha Re Im), got "
                             f"{len(parts)}", path=path, line=lineno)
        try:
            per, beta, mode = float(parts[0]), float(parts[1]), int(parts[2])
            re_, im_ = float(parts[5]), float(parts[6])
        except ValueError:
            raise InputError("not a WAMIT .3 line (numbers expected)", path=path,
                             line=lineno) from None
        if mode == dof and abs(beta - heading) < 1e-6 and per > 0:
            rows.append((2.0 * math.pi / per, re_, im_))
    if not rows:
        raise InputError(f"no rows for heading {heading:g} deg and mode {dof} (is this a "
                         f"WAMIT .3 first-order excitation file?)", path=path)
    rows.sort()
    data = np.array(rows)
    if not (ulen > 0 and math.isfinite(ulen)):
        raise InputError(f"ULEN must be a positive length [m], got {ulen!r}")
    return WaveExcitation(omega=data[:, 0], x=data[:, 1] + 1j * data[:, 2], path=path,
                          heading=heading, ulen=float(ulen))


def read_wamit_ss(path):
    """A, B, C of a WAMIT/SS_Fitting radiation state-space file (``.ss``), as HydroDyn's
    ``RdtnMod 2`` reads it.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    a : numpy.ndarray, shape (n, n)
        State matrix. [1/s]
    b : numpy.ndarray, shape (n, 6)
        Input matrix (platform velocities). [as written]
    c : numpy.ndarray, shape (6, n)
        Output matrix (platform loads per state). [as written]

    Raises
    ------
    InputError
        Not an SS_Fitting file, or fewer numbers than its state count needs.
    """
    lines = read_user_text(path, "WAMIT radiation state-space file (.ss)").splitlines()
    try:
        n = int(lines[2].split()[0])
        values = [v for line in lines[4:] for v in map(fortran_real, line.split()[:max(n, 6)])
                  if v is not None]
    except (IndexError, ValueError):
        raise InputError("not an SS_Fitting radiation state-space file", path=path) from None
    need = n * n + 12 * n
    if len(values) < need:
        raise InputError(f"expected {need} numbers for {n} states, found {len(values)}",
                         path=path)
    return (np.array(values[:n * n]).reshape(n, n),
            np.array(values[n * n:n * n + 6 * n]).reshape(n, 6),
            np.array(values[n * n + 6 * n:need]).reshape(6, n))
