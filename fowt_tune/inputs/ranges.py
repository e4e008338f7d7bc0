"""The one parser of ranges: ``start:stop:step`` text (command-line options, case files) and
``{start, stop, step}`` / ``{start, stop, num}`` mappings (study files), stop included.

Rule: ``step > 0``, ``stop >= start`` and ``stop - start`` a whole number of steps (within
1e-9 of a step); the values are ``numpy.linspace(start, stop, count + 1)``, so the last one
is exactly ``stop``.
"""

from __future__ import annotations

import math

from .errors import InputError


def _fail(message, where, path):
    # a file field is named as the error's field; a command-line option leads the message
    if path is not None:
        return InputError(message, path=path, field=where or None)
    return InputError(f"{where}: {message}" if where else message)


def inclusive_range(start, stop, step, where: str = "", path=None) -> list:
    """``start, start + step, ..., stop`` (stop included).

    Parameters
    ----------
    start, stop, step : float
        The range, in the caller's unit.
    where : str
        Option or dotted field, for error messages.
    path : Path, optional
        The file the range comes from, for error messages.

    Returns
    -------
    list of float

    Raises
    ------
    InputError
        Unless ``step > 0``, ``stop >= start`` and ``stop - start`` is a whole number of steps.
    """
    import numpy as np

    from .limits import MAX_RANGE_VALUES, check_count

    start, stop, step = float(start), float(stop), float(step)
    if not all(np.isfinite([start, stop, step])):
        raise _fail(f"start, stop and step must be finite numbers, got "
                    f"{start:g}:{stop:g}:{step:g}", where, path)
    if not step > 0 or stop < start:
        raise _fail(f"need step > 0 and stop >= start, got {start:g}:{stop:g}:{step:g}",
                    where, path)
    count = (stop - start) / step
    check_count(count + 1, MAX_RANGE_VALUES, "values", where, path)
    if abs(count - round(count)) > 1e-9 * max(1.0, count):
        raise _fail(f"(stop - start) must be a whole number of steps, got "
                    f"{start:g}:{stop:g}:{step:g}", where, path)
    return [float(v) for v in np.linspace(start, stop, int(round(count)) + 1)]


def parse_range(text: str, where: str = "", path=None) -> list:
    """Values of a ``"start:stop:step"`` text (see :func:`inclusive_range`).

    Parameters
    ----------
    text : str
        E.g. ``"3:25:1"``.
    where : str
        Option or dotted field, for error messages.
    path : Path, optional
        The file the text comes from, for error messages.

    Returns
    -------
    list of float

    Raises
    ------
    InputError
        For text that is not three numbers separated by colons, or a bad range.
    """
    parts = str(text).split(":")
    try:
        start, stop, step = (float(p) for p in parts) if len(parts) == 3 else (None,) * 3
    except ValueError:
        start = None
    if start is None:
        raise _fail(f"expected start:stop:step (e.g. 3:25:1), got '{text}'", where, path)
    return inclusive_range(start, stop, step, where, path)


def range_values(spec, where: str = "", path=None) -> list:
    """A study's value list: a list as is, ``{start, stop, step}``, ``{start, stop, num}``,
    a ``"start:stop:step"`` text, or one value.

    Parameters
    ----------
    spec : list, dict, str or scalar
        The specification.
    where : str
        Dotted field, for error messages.
    path : Path, optional
        The study file, for error messages.

    Returns
    -------
    list

    Raises
    ------
    InputError
        For an empty list, an unknown mapping or a bad range.
    """
    import numpy as np

    from .limits import MAX_RANGE_VALUES, check_count

    if isinstance(spec, list):
        if not spec:
            raise _fail("empty list of values", where, path)
        check_count(len(spec), MAX_RANGE_VALUES, "values", where, path)
        for i, value in enumerate(spec):
            if isinstance(value, float) and not math.isfinite(value):
                raise _fail(f"entry {i + 1} is {value!r}, expected a finite number", where,
                            path)
        return spec
    if isinstance(spec, dict):
        keys = set(spec)
        if keys == {"start", "stop", "num"}:
            num = spec["num"]
            if not isinstance(num, int) or isinstance(num, bool) or num < 1:
                raise _fail(f"num must be a positive integer, got {num!r}", where, path)
            check_count(num, MAX_RANGE_VALUES, "values", where, path)
            ends = [spec["start"], spec["stop"]]
            if not all(isinstance(e, (int, float)) and not isinstance(e, bool)
                       and np.isfinite(e) for e in ends):
                raise _fail(f"start and stop must be finite numbers, got {ends!r}", where, path)
            return [float(v) for v in np.linspace(spec["start"], spec["stop"], num)]
        if keys == {"start", "stop", "step"}:
            try:
                return inclusive_range(spec["start"], spec["stop"], spec["step"], where, path)
            except (TypeError, ValueError, OverflowError):
                raise _fail("start, stop and step must be numbers", where, path) from None
        raise _fail("expected a list of values or a range {start, stop, step} or "
                    "{start, stop, num}", where, path)
    if isinstance(spec, str) and spec.count(":") == 2:
        return parse_range(spec, where, path)
    return [spec]


def parse_wind_speeds(value, where: str = "--wind-speeds", path=None):
    """Wind speeds from ``"start:stop:step"`` (stop included), ``"3,4,5"`` or a list.

    Parameters
    ----------
    value : str or list of float
        The specification. [m/s]
    where : str
        Option or field name, for error messages.
    path : Path, optional
        The file the value comes from, for error messages.

    Returns
    -------
    numpy.ndarray
        Strictly increasing positive wind speeds. [m/s]

    Raises
    ------
    InputError
        For an unparsable, empty, non-positive or non-increasing specification.
    """
    import numpy as np

    if isinstance(value, (int, float)):
        values = [float(value)]
    elif isinstance(value, str) and ":" in value:
        values = parse_range(value, where, path)
    elif isinstance(value, str):
        tokens = [t for t in value.replace(",", " ").split() if t]
        try:
            values = [float(t) for t in tokens]
        except ValueError:
            raise _fail(f"expected numbers separated by commas, got '{value}'", where,
                        path) from None
    else:
        try:
            values = [float(t) for t in value]
        except (TypeError, ValueError, OverflowError):
            raise _fail("expected a list of wind speeds [m/s]", where, path) from None
    from .limits import MAX_WIND_SPEEDS, TABLE_LIMITS, check_count

    check_count(len(values), MAX_WIND_SPEEDS, "wind speeds", where, path)
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        raise _fail("no wind speeds given", where, path)
    if not np.isfinite(v).all() or (v <= 0).any():
        raise _fail("wind speeds must be positive numbers [m/s]", where, path)
    if (np.diff(v) <= 0).any():
        raise _fail("wind speeds must be strictly increasing", where, path)
    lo, hi = TABLE_LIMITS["wind_speed"]
    outside = v[(v < lo) | (v > hi)]
    if outside.size:
        raise _fail(f"{outside[0]:g} m/s is outside the plausible [{lo:g}, {hi:g}] m/s "
                    "(docs/limits.md)", where, path)
    return v
