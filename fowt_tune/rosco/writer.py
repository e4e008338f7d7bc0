"""Write ROSCO 2.10 DISCON.IN files: the complete file, or our blocks patched into a template.

The writer only formats. :func:`render_discon` writes the mapping that
:func:`fowt_tune.tuning.rosco_parameters.rosco_parameters` decided, every section ROSCO
2.10.6's toolbox writer emits, in its order and with its descriptions (the parameter table
:data:`fowt_tune.readers.discon.LAYOUT`, taken from the shipped
``ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN``), then the extra section ROSCO ignores
(``FT_TauG_*``, :data:`fowt_tune.readers.discon.EXTRA_PARAMETERS`). Numbers are written so
they read back within :data:`FORMAT_RTOL`. No date is written, so a file regenerates
byte-identically.

:func:`patch_template` replaces only the lines we own in an existing DISCON.IN.
"""

from __future__ import annotations

import functools
import math
import os
from pathlib import Path

import numpy as np

from ..inputs.errors import InputError
from ..readers.discon import (EXTRA_PARAMETERS, EXTRA_SECTION, LAYOUT, MAX_LINE_LENGTH,
                              RETIRED_PARAMETERS, ROSCO_PARAMETERS, parse_discon)
from ..tuning.rosco_parameters import fl_filter_response, result_columns
from .header import header_schedule, wrap_comment

#: ROSCO version whose DISCON.IN layout and reader rules this module follows.
ROSCO_VERSION = "2.10.6"
_KINDS = {name: kind for _, items in LAYOUT for name, kind, _ in items}
_DESCRIPTIONS = {name: text for _, items in LAYOUT for name, _, text in items}


# --------------------------------------------------------------------------- formatting
#: Largest relative change format_number may make to a float (rounding away float noise such
#: as 7.125120000000001 -> 7.12512); far below what `check --case` must reproduce (1e-9).
FORMAT_RTOL = 1e-12


def format_number(x, rtol: float = FORMAT_RTOL) -> str:
    """Format one number the way ROSCO's toolbox would, as short as the value allows.

    Parameters
    ----------
    x : int, float or numpy scalar
        The value (booleans are written as 0/1).
    rtol : float
        Largest relative change the text may make to a float [-] (tables use a tighter
        one, a few units in the last place of a double).

    Returns
    -------
    str
        ``str(int)`` for integers; for floats the shortest ``%.Ng`` form (N >= 6 significant
        digits) that reads back within :data:`FORMAT_RTOL` of the value: 7.12512 rather than
        7.125120000000001, while tuned gains keep the 12+ digits their closed loop needs.

    Raises
    ------
    ValueError
        For NaN or infinite values (ROSCO cannot use them).
    """
    if isinstance(x, (bool, np.bool_)):
        return str(int(x))
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    f = float(x)
    if not math.isfinite(f):
        raise ValueError(f"cannot write the non-finite number {f!r} to DISCON.IN")
    tolerance = rtol * abs(f)
    text = f"{f:.6g}"
    if abs(float(text) - f) <= tolerance:
        return text
    if abs(f) > 1e307:  # rounding up can overflow to inf: not monotone, scan
        return next((t for t in (f"{f:.{n}g}" for n in range(7, 17))
                     if abs(float(t) - f) <= tolerance), repr(f))
    # the smallest N in 7..16 by bisection: rounding to N + 1 digits is never farther from
    # f than rounding to N (the N-digit text is an (N + 1)-digit decimal too), so the test
    # is monotone in N
    lo, hi = 7, 17
    while lo < hi:
        mid = (lo + hi) // 2
        if abs(float(f"{f:.{mid}g}") - f) <= tolerance:
            hi = mid
        else:
            lo = mid + 1
    return f"{f:.{lo}g}" if lo <= 16 else repr(f)


def format_numbers(values, rtol: float = FORMAT_RTOL) -> list:
    """:func:`format_number` of every float of an array, decided together.

    The same texts as ``[format_number(x, rtol) for x in values]``: the same candidates
    (``%.6g``, then the bisection over 7..16 significant digits) read back and compared with
    the same arithmetic, but each step tests every number still undecided at once.

    Parameters
    ----------
    values : array_like of float
        Finite values.
    rtol : float
        As :func:`format_number`. [-]

    Returns
    -------
    list of str

    Raises
    ------
    ValueError
        For NaN or infinite values.
    """
    x = np.ascontiguousarray(np.asarray(values, float).ravel())
    if not np.isfinite(x).all():
        bad = float(x[~np.isfinite(x)][0])
        raise ValueError(f"cannot write the non-finite number {bad!r} to DISCON.IN")
    # a batch writes the same numbers (operating points, defaults) in every file: each
    # distinct double (by its bits, so 0.0 and -0.0 stay apart) is decided once
    bits = x.view(np.int64).tolist()
    known = _NUMBER_TEXTS.setdefault(float(rtol), {})
    texts = [known.get(b) for b in bits]
    missing = [i for i, t in enumerate(texts) if t is None]
    if missing:
        if len(known) > 200_000:
            known.clear()
        for i, text in zip(missing, _shortest_texts(x[missing], rtol)):
            texts[i] = known[bits[i]] = text
    return texts


#: rtol -> {bits of a double: its text} of :func:`format_numbers`.
_NUMBER_TEXTS: dict = {}


def _shortest_texts(x, rtol) -> list:
    """:func:`format_numbers` of finite doubles, decided together (no memo)."""
    floats = x.tolist()
    texts = [f"{f:.6g}" for f in floats]
    tolerance = rtol * np.abs(x)
    back = np.array([float(t) for t in texts])
    undecided = np.flatnonzero(np.abs(back - x) > tolerance)
    if not len(undecided):
        return texts
    huge = np.abs(x[undecided]) > 1e307  # rounding up can overflow: the scalar's scan
    for i in undecided[huge].tolist():
        texts[i] = format_number(floats[i], rtol)
    undecided = undecided[~huge]
    # the bisection of format_number, every undecided number one step at a time
    lo = np.full(len(undecided), 7)
    hi = np.full(len(undecided), 17)
    sub, tol = x[undecided], tolerance[undecided]
    active = lo < hi
    while active.any():
        k = np.flatnonzero(active)
        mid = (lo[k] + hi[k]) // 2
        back = np.array([float(f"{f:.{n}g}") for f, n in zip(sub[k].tolist(), mid.tolist())])
        ok = np.abs(back - sub[k]) <= tol[k]
        hi[k] = np.where(ok, mid, hi[k])
        lo[k] = np.where(ok, lo[k], mid + 1)
        active = lo < hi
    for i, f, n in zip(undecided.tolist(), sub.tolist(), lo.tolist()):
        texts[i] = f"{f:.{n}g}" if n <= 16 else repr(f)
    return texts


def format_value(value, kind: str) -> str:
    """Format a parameter value for its DISCON.IN line.

    Parameters
    ----------
    value : int, float, str or sequence
        The value; arrays are written on one line separated by three blanks.
    kind : str
        ``int``, ``float``, ``str``, ``int[]`` or ``float[]`` (strings are double-quoted).

    Returns
    -------
    str
    """
    if kind == "str":
        return f'"{value}"'
    if np.ndim(value) == 0 and not isinstance(value, (list, tuple)):
        value = value if kind != "int" else int(value)
        return format_number(value)
    if kind.startswith("int"):
        return "   ".join(format_number(int(v)) for v in value)
    return "   ".join(format_numbers(value))


def format_line(name: str, value, kind: str, description: str = "") -> str:
    """One DISCON.IN line: values, then ``! name - description``.

    Parameters
    ----------
    name : str
        Parameter name.
    value : int, float, str or sequence
        Its value (see :func:`format_value`).
    kind : str
        Its type (see :func:`format_value`).
    description : str, optional
        Text after the name; dropped if the line would exceed ROSCO's 2048 characters.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If the values alone do not fit in ROSCO's line length.
    """
    vals = format_value(value, kind)
    line = f"{vals:<19} ! {name:<17} - {description}".rstrip()
    if len(line) > MAX_LINE_LENGTH:
        line = f"{vals} ! {name}"
        if len(line) > MAX_LINE_LENGTH:
            raise ValueError(f"{name}: {len(line)} characters, more than ROSCO's "
                             f"{MAX_LINE_LENGTH}-character line")
    return line


def _kind(name: str) -> str:
    return _KINDS.get(name, "float")


# --------------------------------------------------------------------------- header
def _yes(flag) -> str:
    try:
        return "yes" if bool(flag) else "no"
    except (TypeError, ValueError):
        return "?"


def _short(x) -> str:
    try:
        return f"{float(x):.6g}"
    except (TypeError, ValueError):
        return str(x)


def _declared_target(result):
    """The zeta_plt the header declares: the case's, or for strategy 'recommended' (which
    lowers an out-of-reach target) the one designed for, per above-rated wind speed."""
    c = result.case.control
    if getattr(c, "k_beta_strategy", None) != "recommended":
        return getattr(c, "zeta_plt", "?")
    f = result_columns(result)
    above = np.asarray(f["above_rated"], bool)
    return {"wind_speed": [float(w) for w in np.asarray(f["wind_speed"])[above]],
            "value": [float(z) for z in np.asarray(f["zeta_plt_target"])[above]]}


def _header(result, values, *, tool_version, case_path) -> list:
    t, c = result.case.turbine, result.case.control
    plat = result.case.platform
    w, z = values["F_FlCornerFreq"]
    nu_mean = float(np.nanmean(np.asarray(result_columns(result)["nu_plt"], float)))
    ph, g = fl_filter_response(nu_mean, corner_freq=w, damping=z,
                               highpass_freq=values["F_FlHighPassFreq"])
    out = [
        f"! Controller parameter input file for the {t.name} wind turbine on the {plat.name}"
        " platform",
        f"!    - File written by fowt-tune {tool_version} for ROSCO version {ROSCO_VERSION}"
        " (ROSCO toolbox layout)",
        f"!    - case file: {case_path}",
        f"!    - strategy: k_beta_strategy={getattr(c, 'k_beta_strategy', '?')}"
        f" zeta_plt={header_schedule(_declared_target(result))}"
        f" zeta_rot={header_schedule(getattr(c, 'zeta_rot', '?'))}"
        f" nu_rot={header_schedule(getattr(c, 'nu_rot', '?'))}"
        f" m_tau_g={header_schedule(getattr(c, 'm_tau_g', '?'))}",
        "!    - signs: ROSCO PC_GS_KP=-k_P PC_GS_KI=-k_I Fl_Kp=-k_beta (fowt-tune k_beta>0 feathers"
        " while the rotor moves downwind)",
        f"!    - floating feedback filters at nu_plt={nu_mean:.6g} rad/s: phase {ph:+.2f} deg,"
        f" gain {g:.4f} (low-pass {w:.6g} rad/s zeta {z:.4g}, high-pass"
        f" {values['F_FlHighPassFreq']:.6g} rad/s)",
        "!    - the generator-torque feedback k_tau_g is written in the last section (FT_TauG_*);"
        " ROSCO 2.10 does NOT apply it",
        f"!    - rotor performance file: {values['PerfFileName']}",
        "!",
        "!    operating points:  U[m/s]  above_rated  stable  phi_nmpz  omega_nmpz"
        "  k_P[s]  k_I[-]  k_beta[s]  k_tau_g[N.m.s/rad]",
    ]
    f = result_columns(result)
    n = len(f["wind_speed"])
    cols = {k: (list(f[k]) if k in f else [None] * n) for k in
            ("wind_speed", "above_rated", "stable", "phi_nmpz", "omega_nmpz", "k_P", "k_I",
             "k_beta", "k_tau_g")}
    for i in range(n):
        below = cols["above_rated"][i] is not None and not bool(cols["above_rated"][i])
        # ROSCO's pitch loop does not run below rated: no closed-loop verdict to declare
        verdicts = (["-"] * 3 if below else
                    [_yes(cols[k][i]) for k in ("stable", "phi_nmpz", "omega_nmpz")])
        out.append("!      " + "  ".join([
            _short(cols["wind_speed"][i]), _yes(cols["above_rated"][i]), *verdicts,
            _short(cols["k_P"][i]), _short(cols["k_I"][i]), _short(cols["k_beta"][i]),
            _short(cols["k_tau_g"][i])] + (["not pitch-controlled"] if below else [])))
    warn = []
    for i in range(n):
        if cols["above_rated"][i] is not None and not bool(cols["above_rated"][i]):
            continue  # ROSCO's pitch loop is inactive below rated (as report.md says)
        issues = []
        if cols["stable"][i] is not None and not bool(cols["stable"][i]):
            issues.append("closed loop UNSTABLE")
        if cols["phi_nmpz"][i] is not None and bool(cols["phi_nmpz"][i]):
            issues.append("non-minimum-phase zero beta->phi")
        if cols["omega_nmpz"][i] is not None and bool(cols["omega_nmpz"][i]):
            issues.append("non-minimum-phase zero beta->omega")
        if issues:
            warn.append(f"!    WARNING at {_short(cols['wind_speed'][i])} m/s: "
                        + "; ".join(issues))
    for d in getattr(result, "diagnostics", None) or []:
        ws = getattr(d, "wind_speeds", None)
        msg = " ".join(str(getattr(d, "message", "")).split())
        where = (f" (at {', '.join(_short(x) for x in ws)} m/s)"
                 if ws is not None and len(ws) and "m/s" not in msg else "")
        warn.append(f"!    {str(getattr(d, 'severity', 'note')).upper()} "
                    f"[{getattr(d, 'code', '?')}]: {msg}{where}")
    if warn:
        out += ["!"] + warn
    # a long comment (a deep case path, a long per-wind-speed target) continues on the next
    # line, within ROSCO's 2048 characters (fowt_tune.rosco.header.unwrap_comments reads it)
    return [piece for line in out for piece in wrap_comment(_ascii(_one_line(line)))]


def _one_line(text: str) -> str:
    """A comment line that stays one line: control characters (a newline in a case name or
    path) are shown escaped, so no text of the user's can start a parameter line."""
    if text.isprintable():
        return text
    return "".join(ch if ch.isprintable() else repr(ch)[1:-1] for ch in text)


_ASCII = {"\u2192": "->", "\u2190": "<-", "\u2264": "<=", "\u2265": ">=", "\u00b7": "*",
          "\u2212": "-", "\u03b2": "beta", "\u03c9": "omega", "\u03b6": "zeta",
          "\u03bd": "nu", "\u03c6": "phi", "\u00b2": "^2", "\u2013": "-", "\u2014": "-"}


@functools.lru_cache(maxsize=4096)
def _ascii(text: str) -> str:
    """Comment text in plain ASCII (the Fortran reader and old editors see bytes)."""
    for k, v in _ASCII.items():
        text = text.replace(k, v)
    return text.encode("ascii", "replace").decode("ascii")


# --------------------------------------------------------------------------- render / patch
#: How DISCON.IN names its rotor performance file: a copy beside it (default), the path
#: kept relative to DISCON.IN, or an absolute path.
PERF_FILE_MODES = ("copy", "keep", "absolute")


def check_perf_name(name: str, source=None) -> str:
    """A PerfFileName value ROSCO reads whole, or an InputError.

    Parameters
    ----------
    name : str
        The value (a path, relative to DISCON.IN or absolute).
    source : Path, optional
        The Cp file it names, for the message.

    Returns
    -------
    str
        ``name`` with forward slashes.
    """
    name = str(name).replace(os.sep, "/")
    if len(name) > 200 or any(ch in name for ch in " ,;!'\"\t"):
        raise InputError("the Cp file's name in DISCON.IN (PerfFileName) must be at most 200 "
                         "characters without blanks, commas, semicolons, '!' or quotes (ROSCO "
                         f"splits or cuts it): {name!r} (try --perf-file copy)", path=source)
    return name


def perf_file_name(perf_file, discon_path, mode: str = "copy") -> str:
    """The PerfFileName a DISCON.IN at ``discon_path`` gets for the Cp file ``perf_file``.

    ROSCO resolves a relative PerfFileName against the DISCON.IN's folder.

    Parameters
    ----------
    perf_file : str or Path
        The rotor performance (Cp/Ct/Cq) file.
    discon_path : str or Path
        Where the DISCON.IN will be written.
    mode : {"copy", "keep", "absolute"}
        ``copy``: the file's own name (the caller writes a copy beside DISCON.IN); ``keep``:
        the path relative to DISCON.IN's folder; ``absolute``: the resolved absolute path.

    Returns
    -------
    str
    """
    perf, disc_dir = Path(perf_file), Path(discon_path).parent
    if mode == "copy":
        return check_perf_name(perf.name, perf)
    if mode == "absolute":
        return check_perf_name(str(perf.resolve()), perf)
    try:
        rel = os.path.relpath(perf.resolve(), disc_dir.resolve())
    except ValueError:  # other drive (Windows)
        rel = str(perf.resolve())
    return check_perf_name(rel, perf)


def _format_line_cached(name, value, kind, description):
    """format_line, memoised: most lines are the same in every file of a batch."""
    try:
        return _FORMAT_CACHE[(name, value, kind)]
    except KeyError:
        line = format_line(name, value, kind, description)
        if len(_FORMAT_CACHE) < 100_000:
            _FORMAT_CACHE[(name, value, kind)] = line
        return line
    except TypeError:  # unhashable value
        return format_line(name, value, kind, description)


_FORMAT_CACHE: dict = {}


def render_discon(result, values, *, tool_version, case_path) -> str:
    """The complete ROSCO 2.10 DISCON.IN text of a tuning: its decided values, formatted.

    Parameters
    ----------
    result : fowt_tune.tuning.schedule.TuningResult
        For the header: ``frame`` (one row per operating point), ``case`` (turbine,
        platform, control) and ``diagnostics``.
    values : dict
        Every value of the file by ROSCO name (ROSCO signs, SI), PerfFileName and FT_TauG_*
        included: :func:`fowt_tune.tuning.rosco_parameters.rosco_parameters`.
    tool_version : str
        fowt-tune version, written in the header.
    case_path : str or Path
        The case file, written in the header as given.

    Returns
    -------
    str
        The file content (ends with a newline).

    Raises
    ------
    KeyError
        If ``values`` lacks a parameter of the layout (a bug: the mapping is complete).
    """
    out = _header(result, values, tool_version=tool_version, case_path=case_path)
    for title, items in LAYOUT:
        dashes = 20 if title == EXTRA_SECTION else max(3, 70 - len(title))
        out += ["", f"!------- {title} " + "-" * dashes]
        for name, kind, desc in items:
            if name in RETIRED_PARAMETERS:
                continue  # the toolbox still writes them; ROSCO 2.10 does not read them
            if name not in values:
                raise KeyError(f"internal: no value for ROSCO parameter {name}")
            line = (format_line(name, values[name], kind, desc) if name in EXTRA_PARAMETERS
                    else _format_line_cached(name, values[name], kind, desc))
            out.append(line)
    return "\n".join(out) + "\n"


def _replace_value(text: str, name: str, value) -> str:
    """Replace the values of one line, keeping its comment part and column when possible."""
    cr = "\r" if text.endswith("\r") else ""
    body = text[:-1] if cr else text
    vals = format_value(value, _kind(name))
    bang = body.find("!")
    if bang < 0:
        return f"{vals} {name}{cr}"
    comment = body[bang:]
    pad = max(bang - len(vals), 1)
    return f"{vals}{' ' * pad}{comment}{cr}"


#: First line of the block :func:`patch_template` adds to a template's header.
TEMPLATE_MARK = "!    - fowt-tune "


def template_header(result, values, *, tool_version, case_path) -> list:
    """fowt-tune's header for a patched template: what the file declares (strategy, target,
    operating points, findings), as in a complete file, under one line that says what
    fowt-tune replaced.

    Parameters
    ----------
    result : fowt_tune.tuning.schedule.TuningResult
    values : dict
        ``F_FlCornerFreq``, ``F_FlHighPassFreq`` and ``PerfFileName`` of the patched file.
    tool_version : str
    case_path : str or Path

    Returns
    -------
    list of str
        Comment lines, the first starting with :data:`TEMPLATE_MARK`.
    """
    lines = _header(result, values, tool_version=tool_version, case_path=case_path)
    mark = (f"{TEMPLATE_MARK}{tool_version} wrote its PC_GS_*, Fl_*, F_FlCornerFreq, "
            "F_FlHighPassFreq and FT_TauG_* values into this file (schedule --template); "
            "every other parameter line is the template's")
    return [mark] + lines[2:]


def _insert_header(lines: list, header) -> list:
    """``lines`` with ``header`` at the end of the leading comment block (where check reads a
    file's declarations), replacing a block an earlier patch put there."""
    end = 0
    while end < len(lines) and lines[end].lstrip().startswith("!") \
            and not lines[end].startswith("!---"):
        end += 1
    start = next((i for i in range(end) if lines[i].startswith(TEMPLATE_MARK)), end)
    eol = "\r" if lines and lines[0].endswith("\r") else ""
    return lines[:start] + [h + eol for h in header] + lines[end:]


def patch_template(template_text: str, ours: dict, *, force=False, perf_name=None,
                   header=None) -> str:
    """Put our values into an existing DISCON.IN, leaving every other line byte-identical.

    Each owned parameter's value is replaced on the line ROSCO reads it from (the last
    match; its comment part is kept). Extra parameters (FT_*) missing from the template are
    appended in a marked section at the end. With ``header``, fowt-tune's comment lines
    (:func:`template_header`) end the template's leading comment block, so that ``check``
    reads the strategy, target and operating points the file was designed for; a block a
    previous patch left there is replaced.

    Parameters
    ----------
    template_text : str
        The template file's content.
    ours : dict
        Parameter name -> value, e.g. :func:`owned_parameters` output.
    force : bool, optional
        Accept a template whose header names another ROSCO version than 2.10, or none.
    perf_name : str, optional
        A new PerfFileName (see :func:`perf_file_name`); default: the template's, unchanged.
    header : list of str, optional
        Comment lines to add (:func:`template_header`); default none.

    Returns
    -------
    str
        The patched text.

    Raises
    ------
    InputError
        Other ROSCO version (without ``force``), an owned parameter ROSCO cannot find in the
        template, or an unknown parameter name in ``ours``.
    """
    disc = parse_discon(template_text, "template")
    want = ".".join(ROSCO_VERSION.split(".")[:2])
    have = disc.rosco_version
    if not force and (have is None or ".".join(have.split(".")[:2]) != want):
        said = (f"says ROSCO version {have}" if have
                else "does not say which ROSCO version it is for")
        raise InputError(f"the template {said}; fowt-tune writes ROSCO {want} files "
                         "(use --force to patch it anyway)")
    lines = template_text.split("\n")
    appended = []
    if perf_name is not None:
        ours = {**ours, "PerfFileName": perf_name}
    for name, value in ours.items():
        if name in ROSCO_PARAMETERS:
            par = disc.parameters.get(name)
            if par is None or par.line is None:
                # the array length may change with its count: look for the name anywhere
                par_line = _line_by_name(disc, name)
                if par_line is None:
                    raise InputError(f"the template has no usable {name} line to replace")
            else:
                par_line = par.line
            lines[par_line - 1] = _replace_value(lines[par_line - 1], name, value)
        elif name in EXTRA_PARAMETERS:
            line = _line_by_name(disc, name)
            if line is None:
                appended.append(format_line(name, value, _kind(name), _DESCRIPTIONS[name]))
            else:
                lines[line - 1] = _replace_value(lines[line - 1], name, value)
        else:
            raise InputError(f"{name} is not a ROSCO 2.10 or fowt-tune parameter")
    if header is not None:
        lines = _insert_header(lines, header)
    text = "\n".join(lines)
    if appended:
        eol = "\r\n" if "\r\n" in template_text else "\n"
        if not text.endswith("\n"):
            text += eol
        text += eol.join(["", f"!------- {EXTRA_SECTION} " + "-" * 20] + appended) + eol
    return text


def _line_by_name(disc, name):
    """Line (1-based) of the last entry whose name is ``name``, whatever its length."""
    hits = [e.line for e in disc.entries if e.name.upper() == name.upper()]
    return hits[-1] if hits else None
