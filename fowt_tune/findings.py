"""The one catalogue of findings: every code fowt-tune reports, its severity, meaning, remedy.

``schedule``, ``check`` (with or without ``--case``), ``batch`` and ``simulate`` build their
findings only through :class:`Finding`, which refuses a code that is not in
:data:`CATALOGUE` or a severity other than the catalogue's. docs/findings.md is generated from
the catalogue (:func:`catalogue_markdown`; a test keeps it in step) and the JSON reports
follow docs/findings-schema.json (:data:`SCHEMA_VERSION`).

Severities mean something in CI:

* ``error`` — exit 1 without any flag: the tuning is unsafe or ROSCO would reject or misread
  the file;
* ``warning`` — exit 0, exit 1 with ``--strict``;
* ``note`` — information, never fails.

``--allow CODE`` (repeatable) accepts a known finding on purpose: it is still reported, marked
``allowed``, and does not fail the gate.

This module imports nothing from the package: every layer may use it.
"""

from __future__ import annotations

from dataclasses import dataclass

#: Version of the JSON report layout (docs/findings-schema.json); bump on a breaking change.
SCHEMA_VERSION = "1.1"
#: Severities, most severe first.
SEVERITIES = ("error", "warning", "note")
#: Coupled platform damping may fall this far below the target the file declares before it is
#: an error (``damping_below_target``). [-] (damping ratio, absolute)
DAMPING_TOLERANCE = 0.02
#: Coupled platform damping may fall this far below the floor (``zeta_plt_floor``) and still
#: meet it: a design placed on the floor reads back from its DISCON.IN's rounded numbers a
#: hair (~1e-12) away from it, and that round-off must not flip the finding. [-] (damping
#: ratio, absolute)
FLOOR_TOLERANCE = 1e-6


@dataclass(frozen=True)
class Code:
    """One catalogue entry.

    Attributes
    ----------
    severity : str
        ``error``, ``warning`` or ``note``.
    meaning : str
        One line: what the finding says.
    remedy : str
        What to do about it.
    """

    severity: str
    meaning: str
    remedy: str


_E, _W, _N = "error", "warning", "note"

#: Every code, by group (the group is only for docs/findings.md).
GROUPS = {
    "Closed loop (the tuning on its case)": {
        "unstable": Code(_E, "the closed loop is unstable at an above-rated operating point",
                         "lower nu_rot or |k_beta| (see k_beta_stable_min/max in "
                         "schedule.csv); where no k_beta is stable (empty interval), change "
                         "the loop: k_beta_strategy: recommended (its filter designed for the "
                         "loop) or control.speed_pi: filtered"),
        "unstable_full_order": Code(
            _E, "the full-order closed loop (ROSCO's loop on the case's plant model, in the "
                "case's sea) is unstable at an above-rated operating point (cases with "
                "plant_model:)",
            "as unstable; compare the *_full_order columns of schedule.csv with the 2-DOF "
            "ones (fowt-tune predict gives the full-order modes of any file)"),
        "overspeed": Code(
            _E, "the predicted maximum rotor speed over 600 s (full-order plant, the case's "
                "wind and sea: rotor_speed_max_full_order) is above the overspeed limit, "
                "control.overspeed_limit (or --overspeed-limit) times the rated rotor speed, "
                "default 1.2, at an above-rated operating point (cases with plant_model:)",
            "a faster speed PI (nu_rot), or a lower |k_beta|; `fowt-tune predict` gives the "
            "rotor-speed std and maximum of any file"),
        "damping_below_target": Code(
            _E, "coupled platform damping is more than DAMPING_TOLERANCE (0.02) below the "
                "zeta_plt target the file declares",
            "use k_beta_strategy: coupled (it solves for the coupled damping), a slower PI "
            "(nu_rot), or a lower zeta_plt target"),
        "damping_below_floor": Code(
            _E, "coupled platform damping below the floor the case or --zeta-plt-floor sets "
                "(control.zeta_plt_floor), whatever the strategy and the declared target",
            "k_beta_strategy: recommended (the filter designed for the worst point), a "
            "slower PI (nu_rot), or a lower floor"),
        "damping_below_default_floor": Code(
            _W, "coupled platform damping below the default floor 0.05 "
                "(DEFAULT_ZETA_PLT_FLOOR), whatever the strategy and the declared target",
            "as damping_below_floor; set control.zeta_plt_floor (or --zeta-plt-floor) to "
            "make it an error"),
        "zeta_plt_below_natural": Code(
            _W, "with the zeta formula, a zeta_plt target below the platform's natural "
                "damping zeta0_plt removes damping (k_beta < 0, Fl_Kp > 0)",
            "raise zeta_plt above zeta0_plt (schedule.csv), or use k_beta_strategy: none"),
        "target_missed": Code(_W, "coupled platform damping is far above the zeta_plt target",
                              "use k_beta_strategy: coupled to aim at the coupled damping"),
        "target_unreachable": Code(_W, "no stable k_beta reaches the zeta_plt target (coupled "
                                       "strategy)", "lower zeta_plt or slow the PI (nu_rot)"),
        "k_tau_g_needed": Code(
            _E, "the file reaches its declared zeta_plt target (less 0.02) or the floor only "
                "with its generator-torque feedback k_tau_g (m_tau_g > 0), which ROSCO 2.10 "
                "does not run: ROSCO delivers less (the message names the wind speeds and the "
                "damping ROSCO's loop has there)",
            "set m_tau_g: 0 and design k_beta for the loop ROSCO runs (k_beta_strategy: "
            "recommended), or lower the target"),
        "k_tau_g_damping_lost": Code(
            _E, "the case asks for a torque compensation k_tau_g (m_tau_g > 0) that ROSCO "
                "2.10 does not run: the file's platform damping is that of the loop without it "
                "(the message says how much of the asked-for damping is lost); the file meets "
                "its target and floor without it (else k_tau_g_needed), but the tuning that "
                "runs is not the one the case asks for",
            "set m_tau_g: 0 (ROSCO runs the same gains; k_beta_strategy: recommended reaches "
            "the damping with k_beta), --allow k_tau_g_damping_lost to accept it knowingly, "
            "or run the torque feedback in a controller of your own"),
        "target_lowered": Code(_N, "strategy 'recommended' aims below the requested zeta_plt "
                                   "where that is out of reach (best reachable less 0.01)",
                               "none needed; schedule.csv's zeta_plt_target is the target "
                               "designed for"),
        "phi_nmpz": Code(_W, "non-minimum-phase zero from pitch to platform pitch",
                         "none by gains (a rotor property); keep the platform loop slow"),
        "omega_nmpz": Code(_W, "non-minimum-phase zero from pitch to rotor speed",
                           "raise m_tau_g to m_tau_g_min (torque compensation)"),
        "omega_nmpz_unfixable": Code(_W, "an omega-NMPZ that no m_tau_g >= 0 removes",
                                     "check the sensitivities' signs (dTa/dV, dFa/dbeta)"),
        "m_tau_g_min_above_one": Code(_W, "removing the omega-NMPZ needs m_tau_g > 1",
                                      "accept the NMPZ or limit the pitch bandwidth"),
        "nu_rot_near_nu_plt": Code(_W, "nu_rot within a factor 2 of the platform frequency",
                                   "move nu_rot away from nu_plt (slower PI)"),
        "k_P_sign_change": Code(_W, "k_P (and PC_GS_KP) changes sign across the above-rated "
                                    "schedule", "check the sensitivities at high wind; "
                                                "ROSCO's own IEA-15 schedule does this"),
        "mixed_modes": Code(_W, "platform and rotor modes are strongly mixed (platform share "
                                "< 60 %): modal dampings are less meaningful",
                            "separate nu_rot from nu_plt"),
        "unusual_platform_frequency": Code(
            _W, "the platform pitch frequency nu_plt is outside the 0.1-0.6 rad/s of "
                "semi-submersibles and spars (a tension-leg platform pitches much stiffer)",
            "for a TLP none; otherwise check platform.pitch_inertia [kg·m²] and "
            "pitch_stiffness [N·m/rad] (docs/limits.md)"),
        "no_above_rated": Code(_W, "no operating point is above rated",
                               "check turbine.rated_wind_speed and the operating points"),
        "torque_limited": Code(_N, "torque compensation limited by "
                                   "control.torque_compensation_limit", "none needed"),
        "torque_comp_large": Code(_W, "torque compensation asks > 10 % of rated torque for a "
                                      "2 deg platform oscillation",
                                  "set control.torque_compensation_limit or lower m_tau_g"),
        "sign_dTa_dbeta": Code(_W, "dTa/dbeta >= 0: the PI law's sign assumption fails",
                               "check the sensitivities at these points"),
        "sign_dFa_dbeta": Code(_W, "dFa/dbeta > 0: k_beta > 0 removes damping",
                               "check the sensitivities at these points"),
        "sign_dTa_dOmega": Code(_W, "dTa/dOmega >= 0: the rotor is aerodynamically unstable",
                                "check the sensitivities at these points"),
        "sign_dFa_dV": Code(_W, "dFa/dV <= 0: thrust does not damp the platform",
                            "check the sensitivities at these points"),
        "no_discon": Code(_W, "DISCON.IN not written: the case names no performance file",
                          "set performance_file: (or use cp_surface:)"),
    },
    "DISCON.IN as ROSCO 2.10 reads it": {
        "sign": Code(_E, "a gain sign ROSCO would misread (every PC_GS_KP > 0, or a "
                         "PC_GS_KI > 0)", "PC_GS_KP = -k_P and PC_GS_KI = -k_I are negative "
                                          "(ROSCO's PI acts on PC_RefSpd - GenSpeed)"),
        "fl_sign": Code(_W, "Fl_Kp > 0: the floating feedback removes platform damping",
                        "Fl_Kp = -k_beta must be negative to add damping"),
        "duplicate": Code(_E, "a parameter is written twice; ROSCO silently uses the last",
                          "delete the extra line"),
        "unknown_name": Code(_W, "a name ROSCO 2.10 does not read (the line is ignored)",
                             "fix the spelling or delete the line"),
        "retired": Code(_N, "a parameter ROSCO 2.10 no longer reads", "delete the line"),
        "array_placeholder": Code(_N, "the toolbox's single 0 written to an array whose count "
                                      "is 0 (e.g. F_NotchFreqs with F_NumNotchFilts = 0): ROSCO "
                                      "2.10 uses its default 0, the same", "none needed"),
        "rosco_version": Code(_E, "a file written for a ROSCO older than 2.10 (its header's "
                                  "version, or many 2.10 parameters missing): its per-line "
                                  "findings are summed up in this one",
                              "convert it with ROSCO's rosco.toolbox.tune."
                              "update_discon_version (Examples/19_update_discon_version.py) "
                              "or write it afresh from the tuning yaml"),
        "line_too_long": Code(_E, "a line longer than ROSCO's 2048 characters",
                              "shorten the line (fewer digits or a shorter comment)"),
        "shadowed": Code(_E, "ROSCO takes the value from another line than the parameter's",
                         "put the value word first, the name second"),
        "string_too_long": Code(_E, "a string longer than ROSCO's 200 characters",
                                "use a shorter (relative) path"),
        "string_split": Code(_E, "a string with a blank, comma, semicolon or '!': ROSCO reads "
                                 "only its first word", "rename the file without them"),
        "array_length": Code(_E, "an array whose length disagrees with its *_n",
                             "write as many values as the *_n parameter says"),
        "array_ignored": Code(_W, "values written to an array whose count is 0 (e.g. "
                                  "F_NotchFreqs with F_NumNotchFilts = 0): ROSCO 2.10 ignores "
                                  "them", "set the count (F_NumNotchFilts, ...) to use them, "
                                          "or write the single placeholder 0"),
        "value_words": Code(_E, "a line with more or fewer value words than ROSCO expects",
                            "one value word (or *_n for arrays) before the name"),
        "bad_value": Code(_E, "a value ROSCO cannot read as its type", "write a number"),
        "missing": Code(_E, "a required parameter is missing", "add it (see ROSCO's "
                                                              "DISCON.IN layout)"),
        "missing_optional": Code(_W, "a parameter ROSCO replaces by 0 when missing",
                                 "add it explicitly"),
        "not_increasing": Code(_E, "PC_GS_angles or Fl_U not increasing: ROSCO fails at run "
                                   "time", "sort the schedule"),
        "repeated_values": Code(_W, "PC_GS_angles has repeated values",
                                "remove the repeated entries"),
        "perf_file": Code(_E, "the rotor performance file is missing or unreadable",
                          "fix PerfFileName (relative to the DISCON file)"),
        "perf_size": Code(_E, "PerfTableSize disagrees with the performance file",
                          "set PerfTableSize to the file's table size"),
        "mode_value": Code(_E, "a mode number ROSCO 2.10 does not know (e.g. VS_ControlMode "
                               "= 99): ROSCO stops or runs an undefined branch",
                           "use one of the values ROSCO's DISCON.IN documents for the mode"),
        "out_of_range": Code(_E, "a parameter outside its physically meaningful range "
                                 "(docs/limits.md), e.g. WE_GearboxRatio = 0 or VS_GenEff > 100 %",
                             "fix the value (units as ROSCO reads them: SI, HSS, VS_GenEff in %)"),
        "pitch_limits": Code(_E, "PC_MaxPit is not above PC_MinPit", "swap or fix the limits"),
        "k_tau_g_not_applied_by_rosco": Code(
            _N, "a non-zero generator-torque feedback (FT_TauG_Kp) that ROSCO 2.10 ignores",
            "none needed in ROSCO; apply it in your own controller"),
    },
    "ROSCO's library (check --rosco)": {
        "rosco_crash": Code(_E, "ROSCO crashed its process", "read ROSCO's messages"),
        "rosco_fail": Code(_E, "ROSCO returned aviFAIL < 0", "read ROSCO's messages"),
        "rosco_message": Code(_W, "ROSCO returned aviFAIL > 0", "read ROSCO's messages"),
        "rosco_warning": Code(_W, "ROSCO printed a warning", "read ROSCO's messages"),
    },
    "Simulation": {
        "cp_clipped": Code(_W, "aerodynamic evaluations outside the Cp table (clipped)",
                           "extend the Cp table or check the operating range"),
    },
}

#: code -> Code, all groups.
CATALOGUE = {code: entry for group in GROUPS.values() for code, entry in group.items()}
#: Old spellings of codes (hyphenated until 2026-12), still accepted by ``--allow``.
CODE_ALIASES = {code.replace("_", "-"): code for code in (
    "fl_sign", "unknown_name", "line_too_long", "string_too_long", "string_split",
    "array_length", "value_words", "bad_value", "missing_optional", "not_increasing",
    "repeated_values", "perf_file", "perf_size", "mode_value", "out_of_range", "pitch_limits",
    "rosco_crash", "rosco_fail", "rosco_message", "rosco_warning")}


def canonical_codes(allow) -> list:
    """``allow`` with old spellings (:data:`CODE_ALIASES`) replaced by the catalogue's codes.

    Parameters
    ----------
    allow : iterable of str

    Returns
    -------
    list of str
    """
    return [CODE_ALIASES.get(code, code) for code in allow]


@dataclass(frozen=True)
class Finding:
    """One finding about a tuning or a DISCON.IN.

    Attributes
    ----------
    code : str
        A key of :data:`CATALOGUE`.
    severity : str
        The catalogue's severity of the code (given or filled in).
    message : str
        One readable sentence or two.
    wind_speeds : tuple of float
        Operating points concerned. [m/s]
    line : int or None
        1-based line of the DISCON file where known.
    name : str or None
        The parameter concerned.
    """

    code: str
    severity: str = ""
    message: str = ""
    wind_speeds: tuple = ()
    line: int | None = None
    name: str | None = None

    def __post_init__(self):
        entry = CATALOGUE.get(self.code)
        if entry is None:
            raise ValueError(f"finding code {self.code!r} is not in fowt_tune.findings.CATALOGUE")
        if not self.severity:
            object.__setattr__(self, "severity", entry.severity)
        elif self.severity != entry.severity:
            raise ValueError(f"finding {self.code!r} has severity {entry.severity!r} in the "
                             f"catalogue, not {self.severity!r}")
        object.__setattr__(self, "wind_speeds", tuple(float(w) for w in self.wind_speeds))

    def to_dict(self, allow=()) -> dict:
        """The finding as a JSON-ready dict (docs/findings-schema.json).

        Parameters
        ----------
        allow : iterable of str
            Codes accepted on purpose (marked ``allowed``).
        """
        return {"code": self.code, "severity": self.severity, "message": self.message,
                "line": self.line, "name": self.name, "wind_speeds": list(self.wind_speeds),
                "allowed": self.code in set(canonical_codes(allow))}

    def __str__(self) -> str:
        where = f"line {self.line}: " if self.line else ""
        return f"{self.severity}: {where}{self.message}"


def finding(code, message, *, line=None, name=None, wind_speeds=()) -> Finding:
    """A :class:`Finding` with the catalogue's severity.

    Parameters
    ----------
    code : str
        Key of :data:`CATALOGUE`.
    message : str
        The readable text.
    line : int, optional
        DISCON line (1-based).
    name : str, optional
        The parameter.
    wind_speeds : sequence of float, optional
        Operating points concerned. [m/s]

    Returns
    -------
    Finding
    """
    return Finding(code, "", message, tuple(wind_speeds), line, name)


def sort_findings(findings) -> list:
    """Most severe first, then by line, then by code (stable)."""
    order = {s: i for i, s in enumerate(SEVERITIES)}
    return sorted(findings, key=lambda f: (order[f.severity], f.line or 0, f.code))


def unknown_codes(allow) -> list:
    """The codes of ``allow`` that are not in the catalogue (for an ``error:`` line)."""
    return [c for c in allow if CODE_ALIASES.get(c, c) not in CATALOGUE]


def blocking(findings, *, strict=False, allow=()) -> list:
    """The findings that fail the gate.

    Parameters
    ----------
    findings : iterable of Finding
    strict : bool
        Warnings fail too.
    allow : iterable of str
        Codes accepted on purpose.

    Returns
    -------
    list of Finding
        Errors (and warnings when ``strict``) whose code is not allowed.
    """
    bad = {"error", "warning"} if strict else {"error"}
    allow = set(canonical_codes(allow))
    return [f for f in findings if f.severity in bad and f.code not in allow]


def failed(findings, *, strict=False, allow=()) -> bool:
    """Whether the findings fail the gate (see :func:`blocking`).

    Parameters
    ----------
    findings : iterable of Finding
    strict : bool
        Warnings fail too.
    allow : iterable of str
        Codes accepted on purpose.

    Returns
    -------
    bool
    """
    return bool(blocking(findings, strict=strict, allow=allow))


def counts(findings) -> dict:
    """Number of findings per severity: {'error': n, 'warning': n, 'note': n}."""
    out = dict.fromkeys(SEVERITIES, 0)
    for f in findings:
        out[f.severity] += 1
    return out


def codes_text(findings) -> str:
    """The distinct codes, sorted, separated by ';' (summary.csv's ``codes`` column)."""
    return ";".join(sorted({f.code for f in findings}))


def report(file, findings, *, strict=False, allow=(), command="check", **extra) -> dict:
    """One file's JSON report (docs/findings-schema.json).

    Parameters
    ----------
    file : str or Path or None
        The DISCON file (None when no file was written).
    findings : list of Finding
    strict : bool
        Warnings fail.
    allow : iterable of str
        Codes accepted on purpose.
    command : str
        ``check``, ``schedule`` or ``batch``.
    **extra
        More keys (e.g. ``closed_loop``, ``rosco``).

    Returns
    -------
    dict
    """
    allow = list(allow)
    n = counts(findings)
    data = {"schema_version": SCHEMA_VERSION, "command": command,
            "file": None if file is None else str(file),
            "ok": not failed(findings, strict=strict, allow=allow),
            "strict": bool(strict), "allow": allow,
            "n_errors": n["error"], "n_warnings": n["warning"], "n_notes": n["note"],
            "findings": [f.to_dict(allow) for f in sort_findings(findings)]}
    data.update(extra)
    return data


def github_lines(path, findings, *, allow=()) -> list:
    """GitHub Actions workflow commands, one per finding (notes as ``::notice``).

    Parameters
    ----------
    path : str or Path
        The file the annotations point at.
    findings : iterable of Finding
    allow : iterable of str
        Allowed codes are written as notices.

    Returns
    -------
    list of str
        ``::error file=PATH,line=N,title=CODE::message``.
    """
    kind = {"error": "error", "warning": "warning", "note": "notice"}
    out = []
    for f in sort_findings(findings):
        level = "notice" if f.code in set(canonical_codes(allow)) else kind[f.severity]
        where = f"file={escape_property(path)}" + (f",line={f.line}" if f.line else "")
        out.append(f"::{level} {where},title={escape_property(f.code)}::"
                   f"{escape_data(f.message)}")
    return out


def escape_data(text) -> str:
    """A workflow command's message, escaped as GitHub's toolkit does (``%``, CR, LF), so
    no text of the user's can end the command or start another.

    Parameters
    ----------
    text : str

    Returns
    -------
    str
    """
    return str(text).replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def escape_property(text) -> str:
    """A workflow command's property value (``file=``, ``title=``), escaped as GitHub's
    toolkit does: the data escapes and ``:`` and ``,``, so a path with ``,`` or ``::``
    cannot rewrite the line or title and a newline cannot inject a command.

    Parameters
    ----------
    text : str or Path

    Returns
    -------
    str
    """
    return escape_data(text).replace(":", "%3A").replace(",", "%2C")


def catalogue_markdown() -> str:
    """docs/findings.md: the catalogue as tables (generated; a test keeps the file in step)."""
    lines = ["# Findings", "",
             "<!-- generated from fowt_tune/findings.py by "
             "`python -m fowt_tune.findings > docs/findings.md`; do not edit -->", "",
             "Every finding `fowt-tune schedule`, `check`, `check --case`, `batch` and "
             "`simulate` report has one code from this table. The same inputs give the same "
             "codes in all of them.", "",
             "* **error**: exit 1 with no flag (the tuning is unsafe, or ROSCO would reject "
             "or misread the file);",
             "* **warning**: exit 0, exit 1 with `--strict`;",
             "* **note**: information only.", "",
             "`--allow CODE` (repeatable) accepts a known finding on purpose: it is still "
             "reported (marked allowed) but does not fail. Codes are snake_case; the old "
             "hyphenated spellings (" + ", ".join(f"`{a}`" for a in CODE_ALIASES) +
             ") are still accepted by `--allow`.", "",
             f"`damping_below_target` uses a tolerance of {DAMPING_TOLERANCE} (damping ratio): "
             "an error when the coupled platform damping at an above-rated point is below the "
             "target minus this. The target is the `zeta_plt=` of the file's header line "
             "`!    - strategy: k_beta_strategy=zeta|coupled zeta_plt=...` (written by "
             "fowt-tune); files without a declared target skip this check.", "",
             f"`damping_below_floor` and `damping_below_default_floor` use a tolerance of "
             f"{FLOOR_TOLERANCE:g} (damping ratio), so that a design placed on the floor "
             "is not judged below it by the round-off of its file's numbers.", "",
             "A finding's `line` is the DISCON.IN line as written: the parameter's own line, "
             "or for a finding about operating points the header-table row of its first wind "
             "speed (a fowt-tune file; none in other files). `schedule`, `check` and `check "
             "--case` give the same line for the same finding.", "",
             f"JSON reports (`--format json`) carry `\"schema_version\": \"{SCHEMA_VERSION}\"` "
             "and follow [findings-schema.json](findings-schema.json).", ""]
    for group, entries in GROUPS.items():
        lines += [f"## {group}", "", "| code | severity | meaning | remedy |",
                  "|---|---|---|---|"]
        lines += [f"| `{code}` | {e.severity} | {e.meaning} | {e.remedy} |"
                  for code, e in entries.items()]
        lines.append("")
    return "\n".join(lines)


if __name__ == "__main__":  # pragma: no cover
    print(catalogue_markdown())
