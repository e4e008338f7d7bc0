"""Bicubic interpolating spline on a rectangular grid, numpy only.

Reproduces ``scipy.interpolate.RectBivariateSpline(x, y, z, kx=3, ky=3, s=0)``: FITPACK's
interpolating spline of degree 3 uses the knots ``[x0]*4 + x[2:-2] + [x_end]*4`` in each
direction (the not-a-knot end condition), and evaluation clamps points outside the grid to its
edge, as FITPACK's ``fpbisp`` does. Written here so that the schedule path does not import
``scipy.interpolate`` (a large share of the CLI's start-up time).

The tensor-product coefficients solve ``Bx @ C @ By.T = Z`` with the two 1-D collocation
matrices (Cox-de Boor recursion), once; they are then converted to the piecewise-polynomial
form (per grid cell, 4 x 4 coefficients of s^a·t^b) that every evaluation uses.
"""

from __future__ import annotations

import numpy as np

DEGREE = 3


def interpolation_knots(x: np.ndarray, k: int = DEGREE) -> np.ndarray:
    """FITPACK's knot vector of the interpolating spline (s=0) of odd degree ``k``.

    Parameters
    ----------
    x : numpy.ndarray
        Strictly increasing data abscissae, at least ``k + 1`` of them. [any unit]

    k : int
        Odd spline degree. [-]

    Returns
    -------
    numpy.ndarray
        ``len(x) + k + 1`` knots: ``x[0]`` and ``x[-1]`` repeated ``k + 1`` times around
        ``x[(k+1)//2 : -(k+1)//2]``. [unit of x]
    """
    half = (k + 1) // 2
    return np.concatenate([np.full(k + 1, x[0]), x[half:len(x) - half], np.full(k + 1, x[-1])])


def _span(t: np.ndarray, x: np.ndarray, k: int) -> np.ndarray:
    """Knot interval ``l`` with ``t[l] <= x < t[l+1]`` (last interval closed), per point."""
    n_coef = len(t) - k - 1
    return np.clip(np.searchsorted(t, x, side="right") - 1, k, n_coef - 1)


def _basis(t: np.ndarray, x: np.ndarray, span: np.ndarray, k: int):
    """The ``k + 1`` non-zero B-splines of degree ``k`` at x (column ``r``: B-spline
    ``span - k + r``), by the Cox-de Boor recursion (Piegl & Tiller, algorithm A2.2),
    vectorised over the points."""
    m = x.shape[0]
    left = np.empty((k + 1, m))
    right = np.empty((k + 1, m))
    values = np.zeros((k + 1, m))
    values[0] = 1.0
    for j in range(1, k + 1):
        left[j] = x - t[span + 1 - j]
        right[j] = t[span + j] - x
        saved = np.zeros(m)
        for r in range(j):
            temp = values[r] / (right[r + 1] + left[j - r])
            values[r] = saved + right[r + 1] * temp
            saved = left[j - r] * temp
        values[j] = saved
    return values.T


def collocation_matrix(t: np.ndarray, x: np.ndarray, k: int = DEGREE) -> np.ndarray:
    """Dense matrix ``B[p, i] = B_i(x_p)`` of the interpolation conditions.

    Parameters
    ----------
    t : numpy.ndarray
        Knot vector with ``len(x) + k + 1`` knots. [unit of x]
    x : numpy.ndarray
        Data abscissae. [unit of x]
    k : int
        Spline degree. [-]

    Returns
    -------
    numpy.ndarray
        ``(len(x), len(x))`` collocation matrix. [-]
    """
    x = np.asarray(x, dtype=float)
    span = _span(t, x, k)
    matrix = np.zeros((len(x), len(t) - k - 1))
    matrix[np.arange(len(x))[:, None], span[:, None] - k + np.arange(k + 1)] = _basis(t, x, span, k)
    return matrix


def _local_power_basis(t: np.ndarray, k: int = DEGREE):
    """Per knot interval, the non-zero B-splines as polynomials in ``s = (x - t_l) / h_l``.

    Returns the breakpoints (distinct knots), ``P[l, a, r]`` (coefficient of ``s**a`` in
    B-spline ``first[l] + r`` on interval ``l``) and ``first``.
    """
    spans = np.flatnonzero(t[k:len(t) - k - 1] < t[k + 1:len(t) - k]) + k
    left, width = t[spans], t[spans + 1] - t[spans]
    nodes = np.linspace(0.0, 1.0, k + 1)
    points = (left[:, None] + width[:, None] * nodes).ravel()
    values = _basis(t, points, np.repeat(spans, k + 1), k).reshape(len(spans), k + 1, k + 1)
    vandermonde = nodes[:, None] ** np.arange(k + 1)
    power = np.linalg.solve(vandermonde, values)     # (interval, a, r)
    breaks = np.append(left, t[spans[-1] + 1])
    return breaks, power, spans - k


def _powers(breaks: np.ndarray, x: np.ndarray, derivative: int):
    """Cell index and ``[1, s, s^2, s^3]`` (or its x-derivative) per point, clamped.

    Written with plain ufuncs: this runs hundreds of times per DISCON.IN (bisections).
    """
    x = np.minimum(np.maximum(x, breaks[0]), breaks[-1])
    cell = np.searchsorted(breaks, x, side="right") - 1
    cell = np.minimum(cell, len(breaks) - 2)
    lo = breaks[cell]
    width = breaks[cell + 1] - lo
    s = (x - lo) / width
    out = np.empty((len(x), DEGREE + 1))
    if derivative == 0:
        out[:, 0] = 1.0
        out[:, 1] = s
        out[:, 2] = s * s
        out[:, 3] = out[:, 2] * s
    elif derivative == 1:
        out[:, 0] = 0.0
        out[:, 1] = 1.0 / width
        out[:, 2] = 2.0 * s / width
        out[:, 3] = 3.0 * s * s / width
    else:
        raise ValueError(f"derivative must be 0 or 1, got {derivative}")
    return cell, out


class BicubicSpline:
    """Bicubic interpolating spline of ``z[i, j] = f(x[i], y[j])`` (scipy's s=0 spline).

    Parameters
    ----------
    x : numpy.ndarray
        Strictly increasing abscissae, at least 4. [unit of x]
    y : numpy.ndarray
        Strictly increasing ordinates, at least 4. [unit of y]
    z : numpy.ndarray
        ``(len(x), len(y))`` data. [unit of z]
    """

    def __init__(self, x, y, z):
        x, y, z = (np.asarray(a, dtype=float) for a in (x, y, z))
        if x.ndim != 1 or y.ndim != 1 or z.shape != (len(x), len(y)):
            raise ValueError(f"z must have shape (len(x), len(y)) = ({len(x)}, {len(y)}), "
                             f"got {z.shape}")
        for name, a in (("x", x), ("y", y)):
            if len(a) < DEGREE + 1 or np.any(np.diff(a) <= 0):
                raise ValueError(f"{name} must be strictly increasing with at least "
                                 f"{DEGREE + 1} entries")
        self.tx, self.ty = interpolation_knots(x), interpolation_knots(y)
        bx, by = collocation_matrix(self.tx, x), collocation_matrix(self.ty, y)
        # Bx C By^T = Z, one solve per direction.
        self.coefficients = np.linalg.solve(by, np.linalg.solve(bx, z).T).T
        # Evaluation uses the piecewise-polynomial form: per cell, 4 x 4 coefficients of
        # s^a t^b in the cell's normalised coordinates s, t in [0, 1] (few numpy calls per ev).
        self.breaks_x, px, first_x = _local_power_basis(self.tx)
        self.breaks_y, py, first_y = _local_power_basis(self.ty)
        offsets = np.arange(DEGREE + 1)
        block = self.coefficients[(first_x[:, None] + offsets)[:, None, :, None],
                                  (first_y[:, None] + offsets)[None, :, None, :]]
        self.cells = np.einsum("lar,lmrq,mbq->lmab", px, block, py)

    def ev(self, x, y, dx: int = 0, dy: int = 0) -> np.ndarray:
        """Spline (or a first partial derivative) at the points ``(x[p], y[p])``.

        Parameters
        ----------
        x, y : array_like
            Coordinates, broadcast against each other; clamped to the grid. [units of x, y]
        dx, dy : int
            Order (0 or 1) of the partial derivative in x and in y. [-]

        Returns
        -------
        numpy.ndarray
            Values in the broadcast shape of ``x`` and ``y``. [unit of z / (x^dx y^dy)]
        """
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        shape = x.shape
        ix, ux = _powers(self.breaks_x, x.ravel(), dx)
        iy, uy = _powers(self.breaks_y, y.ravel(), dy)
        return (ux[:, None, :] @ self.cells[ix, iy] @ uy[:, :, None]).reshape(shape)

    def ev_gradient(self, x, y):
        """Spline and both first partial derivatives at the points, in one pass.

        Parameters
        ----------
        x, y : array_like
            Coordinates, broadcast against each other; clamped to the grid. [units of x, y]

        Returns
        -------
        value, d_dx, d_dy : numpy.ndarray
            In the broadcast shape of ``x`` and ``y``. [unit of z], [unit of z / unit of x],
            [unit of z / unit of y]
        """
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        shape = x.shape
        ix, ux = _powers(self.breaks_x, x.ravel(), 0)
        _, dux = _powers(self.breaks_x, x.ravel(), 1)
        iy, uy = _powers(self.breaks_y, y.ravel(), 0)
        _, duy = _powers(self.breaks_y, y.ravel(), 1)
        right = self.cells[ix, iy] @ np.stack([uy, duy], axis=2)     # (point, a, 2)
        left = np.stack([ux, dux], axis=1)                            # (point, 2, a)
        out = left @ right                                            # (point, 2, 2)
        return (out[:, 0, 0].reshape(shape), out[:, 1, 0].reshape(shape),
                out[:, 0, 1].reshape(shape))

    def grid(self, x, y, dx: int = 0, dy: int = 0) -> np.ndarray:
        """Spline (or a first partial derivative) on the grid ``x`` by ``y``.

        Parameters
        ----------
        x, y : array_like
            1-D coordinates; clamped to the data grid. [units of x, y]
        dx, dy : int
            Order (0 or 1) of the partial derivative in x and in y. [-]

        Returns
        -------
        numpy.ndarray
            ``(len(x), len(y))`` values. [unit of z / (x^dx y^dy)]
        """
        x, y = np.atleast_1d(np.asarray(x, dtype=float)), np.atleast_1d(np.asarray(y, dtype=float))
        ix, ux = _powers(self.breaks_x, x, dx)
        iy, uy = _powers(self.breaks_y, y, dy)
        # contract the x powers first (one row of cells per x), then pick each y's cell
        left = np.einsum("pa,pmab->pmb", ux, self.cells[ix])
        return np.einsum("pqb,qb->pq", left[:, iy], uy)

    def __call__(self, x, y, dx: int = 0, dy: int = 0, grid: bool = True) -> np.ndarray:
        """Evaluate like ``RectBivariateSpline.__call__``: on a grid, or at points.

        Parameters
        ----------
        x, y : array_like
            Coordinates. [units of x, y]
        dx, dy : int
            Order (0 or 1) of the partial derivative in x and in y. [-]
        grid : bool
            True: on the grid ``x`` by ``y``; False: at the points ``(x[p], y[p])``.

        Returns
        -------
        numpy.ndarray
            Values. [unit of z / (x^dx y^dy)]
        """
        return self.grid(x, y, dx, dy) if grid else self.ev(x, y, dx, dy)
