"""The control targets a fowt-tune DISCON.IN declares in its header, written and read back.

A case's control fields (``zeta_plt``, ``nu_rot``...) are a scalar, a list with one value per
operating point, or a per-wind-speed schedule ``{wind_speed: [...], value: [...]}``. The
header's ``strategy:`` line carries each as one whitespace-free token, so that ``check``
judges a file against the target it was designed for:

* scalar: ``0.25``
* per operating point: ``0.1,0.2,0.25`` (the sensitivity table's order)
* per wind speed: ``11:0.12,13:0.19,15:0.25`` (``wind_speed[m/s]:value`` pairs, linear in
  between, held beyond the ends)
"""
from __future__ import annotations

import numpy as np

#: Longest header comment line written (ROSCO reads 2048 characters of a line; a longer
#: comment, e.g. a case path of 3,400 characters, continues on the next line).
COMMENT_WIDTH = 1000
#: A header line ending with this continues on the next line, which starts with
#: :data:`CONTINUED`; the text joins without a separator.
CONTINUES = "\\"
CONTINUED = "!+"


def wrap_comment(line: str, width: int = COMMENT_WIDTH) -> list:
    """A header comment line as lines of at most ``width`` characters.

    Parameters
    ----------
    line : str
        A comment line (starts with ``!``).
    width : int
        Longest line written. [characters]

    Returns
    -------
    list of str
        ``[line]`` when it fits; else pieces ending with :data:`CONTINUES`, each next one
        starting with :data:`CONTINUED` (:func:`unwrap_comments` joins them back).
    """
    if len(line) <= width:
        return [line]
    room = width - len(CONTINUES)
    out, rest = [line[:room] + CONTINUES], line[room:]
    room = width - len(CONTINUED) - len(CONTINUES)
    while len(rest) + len(CONTINUED) > width:
        out.append(CONTINUED + rest[:room] + CONTINUES)
        rest = rest[room:]
    out.append(CONTINUED + rest)
    return out


def unwrap_comments(lines) -> list:
    """The leading comment lines of a DISCON.IN with :func:`wrap_comment`'s pieces joined.

    Parameters
    ----------
    lines : iterable of str
        The file's lines; reading stops at the first line that is not a comment.

    Returns
    -------
    list of str
    """
    out = []
    joining = False
    for text in lines:
        if not text.startswith("!"):
            break
        if joining and text.startswith(CONTINUED):
            out[-1] = out[-1][:-len(CONTINUES)] + text[len(CONTINUED):]
        else:
            out.append(text)
        joining = out[-1].endswith(CONTINUES)
    return out


def header_schedule(value) -> str:
    """One control field as a header token (see the module docstring).

    Parameters
    ----------
    value : float, list of float, dict or str
        The case's value; anything else is written with ``str``.

    Returns
    -------
    str
        A token without whitespace.
    """
    if isinstance(value, dict) and {"wind_speed", "value"} <= set(value):
        return ",".join(f"{format_number(w)}:{format_number(v)}"
                        for w, v in zip(value["wind_speed"], value["value"]))
    if isinstance(value, (list, tuple)):
        return ",".join(format_number(v) for v in value)
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return format_number(value)
    return str(value).replace(" ", "")


def format_number(x) -> str:
    """The shortest decimal that reads back within 1e-12 of ``x`` (float noise rounded).

    Parameters
    ----------
    x : float
        A control value (a damping ratio, a frequency [rad/s], a wind speed [m/s]).

    Returns
    -------
    str
    """
    return repr(float(f"{float(x):.12g}"))


def parse_header_schedule(token: str):
    """Read back :func:`header_schedule`'s token.

    Parameters
    ----------
    token : str

    Returns
    -------
    float, list of float, dict or None
        None when the token is not a number, a list or a schedule.
    """
    try:
        if ":" in token:
            pairs = [item.split(":") for item in token.split(",")]
            if any(len(p) != 2 for p in pairs):
                return None
            ws, vals = (list(map(float, column)) for column in zip(*pairs))
            if any(b <= a for a, b in zip(ws, ws[1:])):
                return None
            return {"wind_speed": ws, "value": vals}
        if "," in token:
            return [float(v) for v in token.split(",")]
        return float(token)
    except ValueError:
        return None


def target_per_point(target, wind_speed):
    """A declared target at each operating point.

    Parameters
    ----------
    target : float, list, dict or None
        :func:`parse_header_schedule`'s result.
    wind_speed : numpy.ndarray
        Operating-point wind speeds. [m/s]

    Returns
    -------
    numpy.ndarray
        The target per point; NaN (no check) for None or a list of another length. [-]
    """
    wind_speed = np.asarray(wind_speed, float)
    if isinstance(target, dict):
        return np.interp(wind_speed, target["wind_speed"], target["value"])
    if isinstance(target, list):
        if len(target) != len(wind_speed):
            return np.full(len(wind_speed), np.nan)
        return np.asarray(target, float)
    return np.full(len(wind_speed), np.nan if target is None else float(target))
