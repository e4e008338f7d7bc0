"""Check a DISCON.IN for what ROSCO 2.10 would silently accept (or crash on).

:func:`check_discon` reads the file with ROSCO's own rules (:mod:`fowt_tune.readers.discon`)
and returns :class:`Finding` objects:

* ``error`` — ROSCO would stop, crash, or run something other than the file seems to say:
  missing or non-numeric values, array lengths disagreeing with their ``*_n``, duplicates (the
  last one wins), a value read from a comment line, lines cut at 2048 characters, strings over
  200 characters or containing separators, PC_GS_angles or Fl_U not increasing, an
  all-positive PC_GS_KP or a positive PC_GS_KI (sign flipped: ROSCO's PI acts on
  PC_RefSpd − GenSpeed), a missing or unreadable Cp file (resolved relative to the DISCON
  file, as ROSCO does), PerfTableSize disagreeing with it.
* ``warning`` — legal but worth a look: names ROSCO does not know (ignored), Fl_Kp > 0 (the
  floating feedback removes platform damping, fowt-tune k_beta < 0), a missing parameter
  ROSCO replaces by 0 with a warning.
  PC_GS_KP changing sign along the schedule (``k_P_sign_change``; ROSCO's own IEA-15
  schedule does above ~22 m/s).
* ``note`` — information: retired names, a non-zero fowt-tune k_tau_g section ROSCO ignores.

Codes and severities come from the one catalogue, :mod:`fowt_tune.findings`.
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import numpy as np

from ..readers.cp_surface import read_cp_surface
from ..findings import SEVERITIES, Finding, failed, finding, sort_findings
from ..inputs.errors import InputError
from ..readers.discon import (MAX_LINE_LENGTH, MAX_PARAM_LENGTH, RETIRED_PARAMETERS,
                     read_discon)

# Parameters ROSCO 2.10 replaces by 0 (with a printed warning) when missing.
_OPTIONAL = {"Echo", "LoggingLevel", "DT_Out", "Ext_Interface", "F_LPFType", "IPC_ControlMode",
             "VS_ControlMode", "VS_ConstPower", "VS_FBP", "PC_ControlMode", "Y_ControlMode",
             "SS_Mode", "PRC_Mode", "WE_Mode", "PS_Mode", "SU_Mode", "SD_Mode", "FL_Mode",
             "TD_Mode", "TRA_Mode", "Flp_Mode", "OL_Mode", "PA_Mode", "PF_Mode", "AWC_Mode",
             "Ext_Mode", "ZMQ_Mode", "CC_Mode", "StC_Mode", "F_NumNotchFilts", "VS_MinOMSpd",
             "Fl_n", "Ind_Breakpoint", "Ind_BldPitch", "Ind_GenTq", "Ind_YawRate", "ZMQ_ID"}


def _f(code, message, line=None, name=None):
    return finding(code, message, line=line, name=name)


def _raw_first_word(text: str) -> str:
    """First word of a line without ROSCO's 200-character cut."""
    words = [w for w in re.split(r"[ ,!;'\"\t]+", text) if w]
    return words[0] if words else ""


def _check_structure(disc, out):
    names_on_line = {}
    for e in disc.entries:
        names_on_line.setdefault(e.line, e.name.upper())
    for key, entries in disc.duplicates().items():
        lines = ", ".join(str(e.line) for e in entries)
        out.append(_f("duplicate",
                           f"{entries[-1].name} is written {len(entries)} times (lines {lines}); "
                           f"ROSCO silently uses the last one (line {entries[-1].line})",
                           entries[-1].line, entries[-1].name))
    for e in disc.unknown():
        out.append(_f("unknown_name",
                           f"{e.name} is not a ROSCO 2.10 parameter; ROSCO ignores this line",
                           e.line, e.name))
    for e in disc.entries:
        if e.name in RETIRED_PARAMETERS:
            out.append(_f("retired", f"{e.name} is no longer read by ROSCO 2.10",
                               e.line, e.name))
    for i, text in enumerate(disc.lines):
        if len(text) > MAX_LINE_LENGTH:
            out.append(_f("line_too_long",
                               f"line has {len(text)} characters; ROSCO reads only the first "
                               f"{MAX_LINE_LENGTH}", i + 1))
    for name, par in disc.parameters.items():
        if par.line is not None and names_on_line.get(par.line) != name.upper():
            out.append(_f("shadowed",
                               f"ROSCO takes {name} from line {par.line}, which is not that "
                               "parameter's line (a comment or another entry has the name at "
                               "the position ROSCO looks at)", par.line, name))


#: Arrays whose count ROSCO 2.10 allows to be 0, and then fills with its default [0]
#: (ReadSetParameters.f90: ParseAry(..., AllowDefault = count == 0)): the count of each.
_DEFAULT_WHEN_NONE = {
    "F_NotchFreqs": "F_NumNotchFilts", "F_NotchBetaNum": "F_NumNotchFilts",
    "F_NotchBetaDen": "F_NumNotchFilts", "F_GenSpdNotch_Ind": "F_GenSpdNotch_N",
    "F_TwrTopNotch_Ind": "F_TwrTopNotch_N", "SU_LoadStages": "SU_LoadStages_N",
    "SU_LoadRampDuration": "SU_LoadStages_N", "SU_LoadHoldDuration": "SU_LoadStages_N"}


def _placeholder(name, entry):
    """The finding for values written to an array whose count is 0 (ROSCO's toolbox writes a
    single 0): ROSCO 2.10's FindLine looks for the name as the line's first word, does not
    find it, prints "Did not find correct size" and uses its default [0], which nothing
    reads while the count is 0."""
    count = _DEFAULT_WHEN_NONE[name]
    values = [v for v in (_to_float(w) for w in entry.values)]
    if all(v == 0 for v in values):
        return _f("array_placeholder",
                  f"{name} holds the placeholder {' '.join(entry.values)} with {count} = 0: "
                  "ROSCO 2.10 prints \"Did not find correct size\" and uses its default 0, "
                  "which nothing reads while the count is 0", entry.line, name)
    return _f("array_ignored",
              f"{name} has {len(entry.values)} value(s) ({' '.join(entry.values[:4])}) but "
              f"{count} = 0: ROSCO 2.10 ignores them (it uses its default 0 and no filter or "
              f"stage reads it); set {count} to use them", entry.line, name)


def _to_float(word):
    try:
        return float(word.replace("d", "e").replace("D", "e"))
    except ValueError:
        return None


def _check_values(disc, out):
    for name, par in disc.parameters.items():
        if par.ok:
            if par.kind == "str":
                raw = _raw_first_word(disc.lines[par.line - 1][:MAX_LINE_LENGTH])
                quoted = re.match(r'\s*["\'](.*?)["\']', disc.lines[par.line - 1])
                if len(raw) > MAX_PARAM_LENGTH:
                    out.append(_f("string_too_long",
                                       f"{name} has {len(raw)} characters; ROSCO keeps "
                                       f"{MAX_PARAM_LENGTH} and then fails (a missing file "
                                       "crashes the host process)", par.line, name))
                elif quoted and quoted.group(1) != par.value:
                    out.append(_f("string_split",
                                       f"{name} {quoted.group(1)!r} contains a blank, comma, "
                                       f"semicolon or '!': ROSCO reads only {par.value!r}",
                                       par.line, name))
            continue
        entry = [e for e in disc.entries if e.name.upper() == name.upper()]
        if par.length == 0 and entry and par.line is None and name in _DEFAULT_WHEN_NONE:
            out.append(_placeholder(name, entry[-1]))
        elif par.length is not None and entry and par.line is None:
            e = entry[-1]
            out.append(_f("array_length",
                               f"{name} has {len(e.values)} value(s) but ROSCO expects "
                               f"{par.length}; ROSCO treats it as missing", e.line, name))
        elif par.length is None and entry and par.line is None:
            e = entry[-1]
            code = "string_split" if par.kind == "str" else "value_words"
            out.append(_f(code,
                               f"{name} is written here but ROSCO does not find it: it expects "
                               f"exactly one value word before the name, and this line has "
                               f"{len(e.values)} ({' '.join(e.values)!r}; blanks, commas, "
                               "semicolons, '!' and quotes split a value)", e.line, name))
        elif par.line is not None:
            out.append(_f("bad_value", f"{name}: {par.error}", par.line, name))
        elif par.length is None and "length" in (par.error or ""):
            out.append(_f("missing", f"{name}: {par.error}", None, name))
        else:
            sev = "warning" if name in _OPTIONAL else "error"
            what = ("ROSCO prints a warning and uses 0" if sev == "warning" else
                    "ROSCO stops, or uses 0 if its control mode allows it")
            out.append(_f("missing_optional" if sev == "warning" else "missing",
                           f"{name} is missing; {what}", None, name))


def _increasing(disc, name, out, *, strict):
    vals = disc.get(name)
    if not vals or len(vals) < 2:
        return
    d = np.diff(np.asarray(vals, float))
    line = disc.parameters[name].line
    if np.any(d < 0) or (strict and np.any(d == 0)):
        out.append(_f("not_increasing",
                           f"{name} must be {'strictly ' if strict else ''}increasing "
                           f"(ROSCO fails at run time otherwise): {list(vals)}", line, name))
    elif np.any(d == 0):
        out.append(_f("repeated_values",
                           f"{name} has repeated values; ROSCO's interpolation is ill-defined "
                           "there", line, name))


def _entries(disc, mask) -> str:
    """Where PC_GS entries ``mask`` are: the wind speeds of a fowt-tune file's header table
    (one above-rated row per entry), else their PC_GS_angles in degrees."""
    from ..tuning.diagnostics import format_speeds

    mask = np.asarray(mask, bool)
    winds = [float(r["U"]) for r in declared_table(disc) if r.get("above_rated") == "yes"]
    if len(winds) == len(mask):
        return format_speeds(np.asarray(winds)[mask], winds)
    angles = disc.get("PC_GS_angles")
    if angles is not None and len(angles) == len(mask):
        return ("PC_GS_angles " + ", ".join(f"{np.degrees(a):.3g}" for a in
                                            np.asarray(angles, float)[mask]) + " deg")
    return "entries " + ", ".join(str(int(i) + 1) for i in np.flatnonzero(mask))


def _check_gains(disc, out):
    _increasing(disc, "PC_GS_angles", out, strict=False)
    if (disc.get("Fl_Mode") or 0) > 0 and (disc.get("Fl_n") or 1) > 1:
        _increasing(disc, "Fl_U", out, strict=True)
    kp, ki = disc.get("PC_GS_KP"), disc.get("PC_GS_KI")
    line_p = disc.parameters["PC_GS_KP"].line
    if kp:
        kp = np.asarray(kp, float)
        if np.all(kp > 0):
            out.append(_f("sign",
                               "every PC_GS_KP is positive: the sign looks flipped (ROSCO's PI "
                               "acts on PC_RefSpd - GenSpeed, so its gains are negative; "
                               "PC_GS_KP = -k_P)", line_p, "PC_GS_KP"))
        elif np.any(kp > 0):
            out.append(_f("k_P_sign_change",
                               f"PC_GS_KP is positive at {_entries(disc, kp > 0)} (it changes "
                               "sign along the schedule; ROSCO's own IEA-15 schedule does at "
                               "high wind)", line_p, "PC_GS_KP"))
    if ki:
        ki = np.asarray(ki, float)
        if np.any(ki > 0):
            out.append(_f("sign",
                               f"PC_GS_KI is positive at {_entries(disc, ki > 0)}: the sign "
                               "looks flipped (PC_GS_KI = -k_I must be negative)",
                               disc.parameters["PC_GS_KI"].line, "PC_GS_KI"))
    fl = disc.get("Fl_Kp")
    if fl and (disc.get("Fl_Mode") or 0) > 0:
        fl = np.asarray(fl, float)
        if np.any(fl > 0):
            u = disc.get("Fl_U") or ()
            at = ([float(u[i]) for i in np.where(fl > 0)[0]] if len(u) == len(fl) else [])
            where = f" at Fl_U = {at} m/s" if at else ""
            out.append(_f("fl_sign",
                               f"Fl_Kp > 0{where}: this floating feedback removes platform "
                               "damping (damping is added when Fl_Kp < 0, i.e. k_beta > 0)",
                               disc.parameters["Fl_Kp"].line, "Fl_Kp"))


def _check_perf(disc, cp_file, out, staged=None):
    if (disc.get("WE_Mode") or 0) == 0 and cp_file is None:
        return
    par = disc.parameters.get("PerfFileName")
    files = []
    if par is not None and par.ok:
        p = Path(par.value)
        f = p if p.is_absolute() else Path(disc.path).parent / p
        if not f.exists():  # the DISCON folder may not exist yet (a file about to be written)
            f = Path(os.path.normpath(Path(disc.path).absolute().parent / p))
        # a Cp copy staged to be written beside the DISCON.IN in the same command
        f = {Path(os.path.abspath(k)): Path(v) for k, v in (staged or {}).items()}.get(
            Path(os.path.abspath(f)), f)
        files.append((f, par.line))
    if cp_file is not None:
        files.append((Path(cp_file), None))
    size = disc.get("PerfTableSize")
    for f, line in files:
        if not f.exists():
            out.append(_f("perf_file",
                               f"rotor performance file {f} not found (PerfFileName is resolved "
                               "relative to the DISCON file); ROSCO crashes its host process "
                               "on this", line, "PerfFileName"))
            continue
        try:
            cp = read_cp_surface(f, strict=True)
        except InputError as exc:
            out.append(_f("perf_file", f"rotor performance file: {exc}", line,
                               "PerfFileName"))
            continue
        if size is not None and tuple(size) != cp.table_size:
            out.append(_f("perf_size",
                               f"PerfTableSize {list(size)} disagrees with {f.name} "
                               f"({cp.table_size[0]} pitch angles, {cp.table_size[1]} TSRs)",
                               disc.parameters["PerfTableSize"].line, "PerfTableSize"))


def _check_extras(disc, out):
    kp = disc.extras.get("FT_TauG_Kp")
    if kp is not None and kp.line is not None and kp.ok and np.any(np.asarray(kp.value) != 0):
        out.append(_f("k_tau_g_not_applied_by_rosco",
                      "fowt-tune generator-torque feedback schedule FT_TauG_Kp is non-zero: "
                      "ROSCO 2.10 does not apply it", kp.line, "FT_TauG_Kp"))
    for p in disc.extras.values():
        if p.line is not None and not p.ok:
            out.append(_f("bad_value", f"{p.name}: {p.error}", p.line, p.name))


# --------------------------------------------------------------------------- limits
#: Mode switches ROSCO 2.10 knows: name -> allowed integer values (others make it stop or
#: run an undefined branch).
MODE_VALUES = {
    "Echo": range(0, 2), "LoggingLevel": range(0, 4), "F_LPFType": range(1, 3),
    "IPC_ControlMode": range(0, 3), "VS_ControlMode": range(0, 5), "VS_ConstPower": range(0, 2),
    "VS_FBP": range(0, 4), "PC_ControlMode": range(0, 2), "Y_ControlMode": range(0, 3),
    "SS_Mode": range(0, 2), "PRC_Mode": range(0, 3), "WE_Mode": range(0, 4),
    "PS_Mode": range(0, 4), "SU_Mode": range(0, 3), "SD_Mode": range(0, 2),
    "FL_Mode": range(0, 3), "TD_Mode": range(0, 2), "TRA_Mode": range(0, 2),
    "Flp_Mode": range(0, 4), "OL_Mode": range(0, 3), "PA_Mode": range(0, 3),
    "PF_Mode": range(0, 2), "AWC_Mode": range(0, 3), "Ext_Mode": range(0, 2),
    "ZMQ_Mode": range(0, 2), "CC_Mode": range(0, 3), "StC_Mode": range(0, 3),
}
#: Scalar parameters: name -> (lower, upper, lower_open) in ROSCO's units (SI, HSS; VS_GenEff
#: in percent as ROSCO reads it).
PARAMETER_LIMITS = {
    "PC_RefSpd": (0.0, 1e4, True),  # rad/s (HSS)
    "VS_RefSpd": (0.0, 1e4, True),  # rad/s (HSS)
    "VS_GenEff": (0.0, 100.0, True),  # %
    "WE_GearboxRatio": (1e-3, 1e3, False),  # -
    "WE_BladeRadius": (0.0, 300.0, True),  # m
    "WE_Jtot": (0.0, 1e11, True),  # kg·m²
    "WE_RhoAir": (0.5, 1100.0, False),  # kg/m³ (water for ROSCO's MHK examples)
    "VS_RtPwr": (0.0, 1e8, True),  # W
    "VS_RtTq": (0.0, 1e9, True),  # N·m (HSS)
    "VS_MaxTq": (0.0, 1e9, True),  # N·m (HSS)
    "VS_MaxRat": (0.0, 1e10, True),  # N·m/s
    "PC_MaxRat": (0.0, 2.0, True),  # rad/s
    "PC_MaxPit": (-0.5, 1.6, False),  # rad
    "PC_MinPit": (-0.5, 1.6, False),  # rad
    "PC_FinePit": (-0.5, 1.6, False),  # rad
    "F_LPFCornerFreq": (0.0, 1e3, True),  # rad/s
    "VS_MinOMSpd": (0.0, 1e4, False),  # rad/s
    "DT_Out": (0.0, 1e4, False),  # s (0: OpenFAST's sampling period)
}
#: Gain-schedule arrays: name -> largest magnitude of an entry in ROSCO's units (10^4 times
#: the largest of a utility turbine: IEA-15's |PC_GS_KP| <= 1.8 s, |Fl_Kp| <= 34 s).
ARRAY_LIMITS = {
    "PC_GS_KP": 1e4,  # s (rad of pitch per rad/s of generator speed)
    "PC_GS_KI": 1e4,  # - (rad of pitch per rad of generator speed)
    "PC_GS_KD": 1e4,  # s²
    "PC_GS_TF": 1e4,  # s
    "Fl_Kp": 1e4,  # s
    "VS_KP": 1e12,  # N·m·s/rad
    "VS_KI": 1e12,  # N·m/rad
}


def check_limits(disc) -> list:
    """ROSCO's own constraints and plausibility limits on DISCON parameters.

    New finding codes (all ``error``): ``mode_value`` (a mode number ROSCO 2.10 does not
    know, e.g. VS_ControlMode = 99), ``out_of_range`` (a value outside
    :data:`PARAMETER_LIMITS`, e.g. WE_GearboxRatio = 0, PC_RefSpd = 1e999, VS_GenEff
    outside (0, 100] %), ``pitch_limits`` (PC_MaxPit <= PC_MinPit).

    Parameters
    ----------
    disc : fowt_tune.readers.discon.DisconFile
        As read by :func:`fowt_tune.readers.discon.read_discon`.

    Returns
    -------
    list of Finding
    """
    out = []

    def line(name):
        par = disc.parameters.get(name)
        return getattr(par, "line", None)

    def scalar(name):
        value = disc.get(name)
        if isinstance(value, (list, tuple, np.ndarray)):
            return None
        try:
            return None if value is None else float(value)
        except (TypeError, ValueError, OverflowError):
            return None

    for name, allowed in MODE_VALUES.items():
        value = scalar(name)
        if value is not None and (not np.isfinite(value) or value != int(value)
                                  or int(value) not in allowed):
            out.append(finding("mode_value", f"{name} = {value:g} is not a mode ROSCO 2.10 "
                               f"knows (one of {', '.join(str(v) for v in allowed)})",
                               line=line(name), name=name))
    for name, (lo, hi, lo_open) in PARAMETER_LIMITS.items():
        value = scalar(name)
        if value is None:
            continue
        below = value <= lo if lo_open else value < lo
        if not np.isfinite(value) or below or value > hi:
            bracket = "(" if lo_open else "["
            out.append(finding("out_of_range",
                               f"{name} = {value:g} is outside {bracket}{lo:g}, {hi:g}]",
                               line=line(name), name=name))
    for name, largest in ARRAY_LIMITS.items():
        values = disc.get(name)
        if values is None:
            continue
        try:
            values = np.atleast_1d(np.asarray(values, float))
        except (TypeError, ValueError):
            continue  # not numbers: bad_value says so
        out_of = ~(np.abs(values) <= largest)  # NaN and inf too
        if out_of.any():
            i = int(np.flatnonzero(out_of)[0])
            out.append(finding("out_of_range",
                               f"{name} entry {i + 1} = {values[i]:g} is outside "
                               f"[-{largest:g}, {largest:g}]",
                               line=line(name), name=name))
    for name, par in disc.parameters.items():  # any real ROSCO would read as inf or NaN
        if name in PARAMETER_LIMITS or name in ARRAY_LIMITS or not getattr(par, "ok", False):
            continue
        values = par.value if isinstance(par.value, tuple) else (par.value,)
        if any(isinstance(v, float) and not math.isfinite(v) for v in values):
            out.append(finding("out_of_range", f"{name} is not a finite number "
                               f"({', '.join(str(v) for v in values[:4])})",
                               line=line(name), name=name))
    top, bottom = scalar("PC_MaxPit"), scalar("PC_MinPit")
    if top is not None and bottom is not None and not top > bottom:
        out.append(finding("pitch_limits",
                           f"PC_MaxPit = {top:g} rad must exceed PC_MinPit = {bottom:g} rad",
                           line=line("PC_MaxPit"), name="PC_MaxPit"))
    return out


def check_discon(path, *, cp_file=None, declared=False) -> list:
    """Check a DISCON.IN for what ROSCO 2.10 silently accepts or crashes on.

    Parameters
    ----------
    path : str or Path
        The DISCON.IN file.
    cp_file : str or Path, optional
        A rotor performance file PerfTableSize must also agree with (e.g. the case's).
    declared : bool, optional
        Also report the closed-loop verdicts (``unstable``, ``phi_nmpz``, ``omega_nmpz``)
        that a fowt-tune file declares in its header table (what ``check`` without
        ``--case`` can know about the loop).

    Returns
    -------
    list of Finding
        Sorted by severity, then line.

    Raises
    ------
    InputError
        If the file cannot be read at all.
    """
    return check_disc(read_discon(path), cp_file=cp_file, declared=declared)


def check_disc(disc, *, cp_file=None, declared=False, staged=None) -> list:
    """:func:`check_discon` of a parsed file (e.g. text about to be written).

    Parameters
    ----------
    disc : fowt_tune.readers.discon.DisconFile
        From :func:`fowt_tune.readers.discon.parse_discon`; its path locates PerfFileName.
    cp_file : str or Path, optional
        A rotor performance file PerfTableSize must also agree with.
    declared : bool, optional
        Also report the verdicts the header table declares (see :func:`check_discon`).
    staged : dict of Path -> Path, optional
        Files about to be written by the same command (target -> the source they copy), so
        a PerfFileName naming a staged Cp copy is checked against its source.

    Returns
    -------
    list of Finding
        Sorted by severity, then line.
    """
    out = []
    _check_structure(disc, out)
    _check_values(disc, out)
    _check_gains(disc, out)
    _check_perf(disc, cp_file, out, staged)
    _check_extras(disc, out)
    out += check_limits(disc)
    out = _older_rosco(disc, out)
    if declared:
        out += declared_findings(disc)
    return sort_findings(out)


#: What the layout of an older ROSCO gives, one finding per line: summed up in one
#: ``rosco_version`` finding instead.
_MIGRATION_CODES = ("missing", "missing_optional", "unknown_name", "retired", "array_length",
                    "array_placeholder", "array_ignored",
                    "value_words", "shadowed", "bad_value")
#: Without a version in its header, a file missing this many of ROSCO 2.10's parameters is
#: taken for an older layout.
_OLD_LAYOUT_MISSING = 20


def _older_rosco(disc, out) -> list:
    """One ``rosco_version`` error for a file written for a ROSCO older than 2.10 (its header
    says so, or it lacks many 2.10 parameters) in place of the per-line findings its older
    layout causes (a 2.4.1 file gives some 60 of them), with what ROSCO 2.10 needs and
    ROSCO's own tool to convert it."""
    version = disc.rosco_version
    older = None
    if version is not None:
        try:
            older = tuple(int(x) for x in version.split(".")[:2]) < (2, 10)
        except ValueError:
            older = None
    missing = [f for f in out if f.code in ("missing", "missing_optional")]
    if older is False or (older is None and len(missing) < _OLD_LAYOUT_MISSING):
        return out
    gone = [f for f in out if f.code in ("unknown_name", "retired")]
    names = ", ".join(f.name for f in missing[:5] if f.name) + (" ..." if len(missing) > 5
                                                                 else "")
    said = (f"written for ROSCO {version} (its header)" if older
            else f"in a layout older than ROSCO 2.10 ({len(missing)} of its parameters are "
                 "missing)")
    line = next((i + 1 for i, text in enumerate(disc.lines)
                 if version and text.startswith("!") and version in text), None)
    summary = finding(
        "rosco_version",
        f"{said}: ROSCO 2.10 needs {len(missing)} parameters it lacks ({names}) and no longer "
        f"reads {len(gone)} of its lines; convert it with ROSCO's "
        "rosco.toolbox.tune.update_discon_version(file, tuning_yaml, new_file) (ROSCO's "
        "Examples/19_update_discon_version.py) and check the new file, or write it afresh "
        "from the tuning yaml (fowt-tune schedule X_ROSCO.yaml)", line=line)
    return [summary] + [f for f in out if f.code not in _MIGRATION_CODES]


_TABLE_HEAD = re.compile(r"^!\s+operating points:\s+(.*)$")


def declared_table(disc) -> list:
    """The header table of a fowt-tune DISCON.IN: one dict per operating point.

    Parameters
    ----------
    disc : fowt_tune.readers.discon.DisconFile

    Returns
    -------
    list of dict
        Keys from the table head without units (``U``, ``above_rated``, ``stable``, ...),
        values as text, and ``line`` (1-based); empty for files without the table.
    """
    rows, names = [], None
    for i, text in enumerate(disc.lines):
        if not text.startswith("!"):
            if names is not None:
                break
            continue
        head = _TABLE_HEAD.match(text)
        if head:
            names = [w.split("[")[0] for w in head.group(1).split()]
        elif names is not None:
            words = text[1:].split()
            if len(words) < len(names) or words[1] not in ("yes", "no"):
                break  # (a below-rated row ends with the words "not pitch-controlled")
            rows.append({**dict(zip(names, words)), "line": i + 1})
    return rows


def declared_findings(disc) -> list:
    """Closed-loop verdicts a fowt-tune file declares in its header (no case needed).

    Parameters
    ----------
    disc : fowt_tune.readers.discon.DisconFile

    Returns
    -------
    list of Finding
        ``unstable`` (error), ``phi_nmpz`` and ``omega_nmpz`` (warnings) at the above-rated
        rows the table marks so; nothing for a file without the table.
    """
    from ..tuning.diagnostics import format_speeds

    rows = [r for r in declared_table(disc) if r.get("above_rated") == "yes"]
    grid = [float(r["U"]) for r in rows]
    out = []
    for key, code, text in (("stable", "unstable", "closed loop UNSTABLE"),
                            ("phi_nmpz", "phi_nmpz", "phi-NMPZ"),
                            ("omega_nmpz", "omega_nmpz", "omega-NMPZ")):
        bad = [r for r in rows if r.get(key) == ("no" if key == "stable" else "yes")]
        if bad:
            speeds = [float(r["U"]) for r in bad]
            at = format_speeds(speeds, grid)
            out.append(Finding(code, "", f"{text} at {at}, as the file's header declares "
                               "(check --case CASE recomputes it)", tuple(speeds),
                               bad[0]["line"]))
    return out


def locate_in_table(disc, findings) -> list:
    """Give each finding about operating points the DISCON.IN line that declares its first
    wind speed: the header-table row of a fowt-tune file (as :func:`declared_findings` does),
    so ``schedule``, ``check`` and ``check --case`` name one line for one finding.

    Parameters
    ----------
    disc : fowt_tune.readers.discon.DisconFile
    findings : list of Finding
        Findings with ``wind_speeds`` and no line get the row's line; others are kept.

    Returns
    -------
    list of Finding
    """
    import dataclasses

    rows = {}
    for row in declared_table(disc):
        try:
            # to 1e-6 m/s: the header prints the wind speed rounded, the finding has it
            # as computed (a round-off apart on another machine)
            rows.setdefault(round(float(row["U"]), 6), row["line"])
        except (KeyError, ValueError):
            continue
    if not rows:
        return list(findings)
    out = []
    for f in findings:
        if f.line is None and f.wind_speeds:
            line = next((rows[w] for w in (round(float(x), 6) for x in f.wind_speeds)
                         if w in rows), None)
            f = dataclasses.replace(f, line=line) if line is not None else f
        out.append(f)
    return out


def rosco_findings(run) -> list:
    """Findings from a :class:`fowt_tune.rosco.runner.RoscoRun`.

    Parameters
    ----------
    run : RoscoRun
        Result of running ROSCO's libdiscon on the file.

    Returns
    -------
    list of Finding
        An error if ROSCO crashed or returned aviFAIL < 0, a warning per ROSCO warning line.
    """
    out = []
    if run.crashed:
        tail = " | ".join(ln.strip() for ln in run.output.strip().splitlines()[-3:])
        out.append(_f("rosco_crash",
                           f"ROSCO crashed its process (exit code {run.returncode}): {tail}"))
    elif run.avi_fail is not None and run.avi_fail < 0:
        out.append(_f("rosco_fail",
                           f"ROSCO returned aviFAIL = {run.avi_fail}: "
                           + " | ".join(" ".join(m.split()) for m in run.messages)))
    elif run.avi_fail:
        out.append(_f("rosco_message",
                           f"ROSCO returned aviFAIL = {run.avi_fail}: "
                           + " | ".join(" ".join(m.split()) for m in run.messages)))
    for w in run.warnings:
        out.append(_f("rosco_warning", f"ROSCO: {w}"))
    return out


__all__ = ["Finding", "check_disc", "check_discon", "declared_findings", "declared_table",
           "failed", "locate_in_table", "rosco_findings", "SEVERITIES"]
