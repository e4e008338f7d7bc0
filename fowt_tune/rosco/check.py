"""Check a DISCON.IN for what ROSCO 2.10 would silently accept (or crash on).

:func:`check_discon` reads the file with ROSCO's own rules (:mod:`fowt_tune.rosco.reader`)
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
* ``note`` — information: PC_GS_KP changing sign along the schedule (ROSCO's own IEA-15
  schedule does above ~22 m/s), retired names, the fowt-tune k_tau_g section ROSCO ignores.
"""

from __future__ import annotations

import re
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ..aero.cp_file import read_cp_surface
from ..inputs.errors import InputError
from .reader import (MAX_LINE_LENGTH, MAX_PARAM_LENGTH, RETIRED_PARAMETERS,
                     read_discon)

#: Severities, most severe first; ``error`` (and ``warning`` in strict mode) fail a check.
SEVERITIES = ("error", "warning", "note")
# Parameters ROSCO 2.10 replaces by 0 (with a printed warning) when missing.
_OPTIONAL = {"Echo", "LoggingLevel", "DT_Out", "Ext_Interface", "F_LPFType", "IPC_ControlMode",
             "VS_ControlMode", "VS_ConstPower", "VS_FBP", "PC_ControlMode", "Y_ControlMode",
             "SS_Mode", "PRC_Mode", "WE_Mode", "PS_Mode", "SU_Mode", "SD_Mode", "FL_Mode",
             "TD_Mode", "TRA_Mode", "Flp_Mode", "OL_Mode", "PA_Mode", "PF_Mode", "AWC_Mode",
             "Ext_Mode", "ZMQ_Mode", "CC_Mode", "StC_Mode", "F_NumNotchFilts", "VS_MinOMSpd",
             "Fl_n", "Ind_Breakpoint", "Ind_BldPitch", "Ind_GenTq", "Ind_YawRate", "ZMQ_ID"}


@dataclass(frozen=True)
class Finding:
    """One problem (or remark) about a DISCON.IN.

    Attributes
    ----------
    severity : str
        ``error``, ``warning`` or ``note`` (see module docstring).
    code : str
        Short machine-readable kind, e.g. ``duplicate``, ``array-length``, ``perf-file``.
    message : str
        What is wrong and what ROSCO does with it.
    line : int or None
        1-based line in the DISCON file.
    name : str or None
        The parameter concerned.
    """

    severity: str
    code: str
    message: str
    line: int | None = None
    name: str | None = None

    def to_dict(self) -> dict:
        """The finding as a JSON-ready dict."""
        return asdict(self)

    def __str__(self) -> str:
        where = f"line {self.line}: " if self.line else ""
        return f"{self.severity}: {where}{self.message}"


def failed(findings, *, strict=False) -> bool:
    """Whether the findings fail the check.

    Parameters
    ----------
    findings : iterable of Finding
        From :func:`check_discon` (and :func:`rosco_findings`).
    strict : bool, optional
        Count warnings as failures too.

    Returns
    -------
    bool
        True if there is an error (or, when ``strict``, a warning).
    """
    bad = {"error", "warning"} if strict else {"error"}
    return any(f.severity in bad for f in findings)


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
        out.append(Finding("error", "duplicate",
                           f"{entries[-1].name} is written {len(entries)} times (lines {lines}); "
                           f"ROSCO silently uses the last one (line {entries[-1].line})",
                           entries[-1].line, entries[-1].name))
    for e in disc.unknown():
        out.append(Finding("warning", "unknown-name",
                           f"{e.name} is not a ROSCO 2.10 parameter; ROSCO ignores this line",
                           e.line, e.name))
    for e in disc.entries:
        if e.name in RETIRED_PARAMETERS:
            out.append(Finding("note", "retired", f"{e.name} is no longer read by ROSCO 2.10",
                               e.line, e.name))
    for i, text in enumerate(disc.lines):
        if len(text) > MAX_LINE_LENGTH:
            out.append(Finding("error", "line-too-long",
                               f"line has {len(text)} characters; ROSCO reads only the first "
                               f"{MAX_LINE_LENGTH}", i + 1))
    for name, par in disc.parameters.items():
        if par.line is not None and names_on_line.get(par.line) != name.upper():
            out.append(Finding("error", "shadowed",
                               f"ROSCO takes {name} from line {par.line}, which is not that "
                               "parameter's line (a comment or another entry has the name at "
                               "the position ROSCO looks at)", par.line, name))


def _check_values(disc, out):
    for name, par in disc.parameters.items():
        if par.ok:
            if par.kind == "str":
                raw = _raw_first_word(disc.lines[par.line - 1][:MAX_LINE_LENGTH])
                quoted = re.match(r'\s*["\'](.*?)["\']', disc.lines[par.line - 1])
                if len(raw) > MAX_PARAM_LENGTH:
                    out.append(Finding("error", "string-too-long",
                                       f"{name} has {len(raw)} characters; ROSCO keeps "
                                       f"{MAX_PARAM_LENGTH} and then fails (a missing file "
                                       "crashes the host process)", par.line, name))
                elif quoted and quoted.group(1) != par.value:
                    out.append(Finding("error", "string-split",
                                       f"{name} {quoted.group(1)!r} contains a blank, comma, "
                                       f"semicolon or '!': ROSCO reads only {par.value!r}",
                                       par.line, name))
            continue
        entry = [e for e in disc.entries if e.name.upper() == name.upper()]
        if par.length is not None and entry and par.line is None:
            e = entry[-1]
            out.append(Finding("error", "array-length",
                               f"{name} has {len(e.values)} value(s) but ROSCO expects "
                               f"{par.length}; ROSCO treats it as missing", e.line, name))
        elif par.length is None and entry and par.line is None:
            e = entry[-1]
            code = "string-split" if par.kind == "str" else "value-words"
            out.append(Finding("error", code,
                               f"{name} is written here but ROSCO does not find it: it expects "
                               f"exactly one value word before the name, and this line has "
                               f"{len(e.values)} ({' '.join(e.values)!r}; blanks, commas, "
                               "semicolons, '!' and quotes split a value)", e.line, name))
        elif par.line is not None:
            out.append(Finding("error", "bad-value", f"{name}: {par.error}", par.line, name))
        elif par.length is None and "length" in (par.error or ""):
            out.append(Finding("error", "missing", f"{name}: {par.error}", None, name))
        else:
            sev = "warning" if name in _OPTIONAL else "error"
            what = ("ROSCO prints a warning and uses 0" if sev == "warning" else
                    "ROSCO stops, or uses 0 if its control mode allows it")
            out.append(Finding(sev, "missing", f"{name} is missing; {what}", None, name))


def _increasing(disc, name, out, *, strict):
    vals = disc.get(name)
    if not vals or len(vals) < 2:
        return
    d = np.diff(np.asarray(vals, float))
    line = disc.parameters[name].line
    if np.any(d < 0) or (strict and np.any(d == 0)):
        out.append(Finding("error", "not-increasing",
                           f"{name} must be {'strictly ' if strict else ''}increasing "
                           f"(ROSCO fails at run time otherwise): {list(vals)}", line, name))
    elif np.any(d == 0):
        out.append(Finding("warning", "not-increasing",
                           f"{name} has repeated values; ROSCO's interpolation is ill-defined "
                           "there", line, name))


def _check_gains(disc, out):
    _increasing(disc, "PC_GS_angles", out, strict=False)
    if (disc.get("Fl_Mode") or 0) > 0 and (disc.get("Fl_n") or 1) > 1:
        _increasing(disc, "Fl_U", out, strict=True)
    kp, ki = disc.get("PC_GS_KP"), disc.get("PC_GS_KI")
    line_p = disc.parameters["PC_GS_KP"].line
    if kp:
        kp = np.asarray(kp, float)
        if np.all(kp > 0):
            out.append(Finding("error", "sign",
                               "every PC_GS_KP is positive: the sign looks flipped (ROSCO's PI "
                               "acts on PC_RefSpd - GenSpeed, so its gains are negative; "
                               "PC_GS_KP = -k_P)", line_p, "PC_GS_KP"))
        elif np.any(kp > 0):
            idx = [int(i) + 1 for i in np.where(kp > 0)[0]]
            out.append(Finding("note", "sign-change",
                               f"PC_GS_KP is positive at schedule entries {idx} (it changes sign "
                               "along the schedule; ROSCO's own IEA-15 schedule does at high "
                               "wind)", line_p, "PC_GS_KP"))
    if ki:
        ki = np.asarray(ki, float)
        if np.any(ki > 0):
            idx = [int(i) + 1 for i in np.where(ki > 0)[0]]
            out.append(Finding("error", "sign",
                               f"PC_GS_KI is positive at schedule entries {idx}: the sign looks "
                               "flipped (PC_GS_KI = -k_I must be negative)",
                               disc.parameters["PC_GS_KI"].line, "PC_GS_KI"))
    fl = disc.get("Fl_Kp")
    if fl and (disc.get("Fl_Mode") or 0) > 0:
        fl = np.asarray(fl, float)
        if np.any(fl > 0):
            u = disc.get("Fl_U") or ()
            at = ([float(u[i]) for i in np.where(fl > 0)[0]] if len(u) == len(fl) else [])
            where = f" at Fl_U = {at} m/s" if at else ""
            out.append(Finding("warning", "fl-sign",
                               f"Fl_Kp > 0{where}: this floating feedback removes platform "
                               "damping (damping is added when Fl_Kp < 0, i.e. k_beta > 0)",
                               disc.parameters["Fl_Kp"].line, "Fl_Kp"))


def _check_perf(disc, cp_file, out):
    if (disc.get("WE_Mode") or 0) == 0 and cp_file is None:
        return
    par = disc.parameters.get("PerfFileName")
    files = []
    if par is not None and par.ok:
        p = Path(par.value)
        files.append((p if p.is_absolute() else Path(disc.path).parent / p, par.line))
    if cp_file is not None:
        files.append((Path(cp_file), None))
    size = disc.get("PerfTableSize")
    for f, line in files:
        if not f.exists():
            out.append(Finding("error", "perf-file",
                               f"rotor performance file {f} not found (PerfFileName is resolved "
                               "relative to the DISCON file); ROSCO crashes its host process "
                               "on this", line, "PerfFileName"))
            continue
        try:
            cp = read_cp_surface(f, strict=True)
        except InputError as exc:
            out.append(Finding("error", "perf-file", f"rotor performance file: {exc}", line,
                               "PerfFileName"))
            continue
        if size is not None and tuple(size) != cp.table_size:
            out.append(Finding("error", "perf-size",
                               f"PerfTableSize {list(size)} disagrees with {f.name} "
                               f"({cp.table_size[0]} pitch angles, {cp.table_size[1]} TSRs)",
                               disc.parameters["PerfTableSize"].line, "PerfTableSize"))


def _check_extras(disc, out):
    present = [p for p in disc.extras.values() if p.line is not None]
    if present:
        out.append(Finding("note", "tau-g",
                           "fowt-tune generator-torque feedback schedule (FT_TauG_*) present: "
                           "ROSCO 2.10 does not apply it", present[0].line))
    for p in disc.extras.values():
        if p.line is not None and not p.ok:
            out.append(Finding("error", "bad-value", f"{p.name}: {p.error}", p.line, p.name))


def check_discon(path, *, cp_file=None) -> list:
    """Check a DISCON.IN for what ROSCO 2.10 silently accepts or crashes on.

    Parameters
    ----------
    path : str or Path
        The DISCON.IN file.
    cp_file : str or Path, optional
        A rotor performance file PerfTableSize must also agree with (e.g. the case's).

    Returns
    -------
    list of Finding
        Sorted by severity, then line.

    Raises
    ------
    InputError
        If the file cannot be read at all.
    """
    disc = read_discon(path)
    out = []
    _check_structure(disc, out)
    _check_values(disc, out)
    _check_gains(disc, out)
    _check_perf(disc, cp_file, out)
    _check_extras(disc, out)
    order = {s: i for i, s in enumerate(SEVERITIES)}
    return sorted(out, key=lambda f: (order[f.severity], f.line or 0))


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
        out.append(Finding("error", "rosco-crash",
                           f"ROSCO crashed its process (exit code {run.returncode}): {tail}"))
    elif run.avi_fail is not None and run.avi_fail < 0:
        out.append(Finding("error", "rosco-fail",
                           f"ROSCO returned aviFAIL = {run.avi_fail}: "
                           + " | ".join(" ".join(m.split()) for m in run.messages)))
    elif run.avi_fail:
        out.append(Finding("warning", "rosco-message",
                           f"ROSCO returned aviFAIL = {run.avi_fail}: "
                           + " | ".join(" ".join(m.split()) for m in run.messages)))
    for w in run.warnings:
        out.append(Finding("warning", "rosco-warning", f"ROSCO: {w}"))
    return out


__all__ = ["Finding", "check_discon", "failed", "rosco_findings", "SEVERITIES"]
