"""``fowt-tune check DISCON.IN``: what ROSCO 2.10 silently accepts, and optionally ROSCO itself.

Registered on the main group with ``cli.add_command(check)``. Exit codes: 0 all good, 1 a
check failed (an error; also a warning with ``--strict``), 2 the file or options are unusable.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import click

from .common import (EXIT_CHECK_FAILED, EXIT_OK, overspeed_limit_option, user_errors,
                     zeta_plt_floor_option)
from .gate import gate_options


_LOOP_COLUMNS = ["wind_speed", "k_P", "k_I", "k_beta", "k_tau_g", "zeta_plt_coupled",
                 "nu_plt_coupled", "zeta_rot_coupled", "nu_rot_coupled", "stable",
                 "zeta_plt_ideal", "stable_ideal", "phi_nmpz", "omega_nmpz"]

#: The full-order columns check --case prints (when the case has a plant model).
_FULL_ORDER_COLUMNS = ["wind_speed", "stable_full_order", "zeta_plt_full_order",
                       "nu_plt_full_order", "zeta_rot_full_order", "nu_rot_full_order",
                       "rotor_speed_max_full_order"]


def _text_report(path, findings, run, loop=None, *, strict=False, allow=()) -> str:
    from .gate import text_lines, verdict_line

    lines = [f"{path}:"]
    if loop is not None:
        lines.append("  2-DOF closed loop with the file's gains and filters (above-rated "
                     "points of --case; *_ideal: the paper's unfiltered loop):")
        lines += ["    " + line for line in
                  loop[_LOOP_COLUMNS].to_string(index=False, float_format="{:.4g}".format)
                  .splitlines()]
        if _FULL_ORDER_COLUMNS[1] in loop:
            lines.append("  full-order closed loop (ROSCO's loop on the case's plant model, in "
                         "its wind and sea; rotor_speed_max: expected over 600 s [rad/s]):")
            lines += ["    " + line for line in
                      loop[_FULL_ORDER_COLUMNS].to_string(index=False,
                                                          float_format="{:.4g}".format)
                      .splitlines()]
    if not findings:
        lines.append("  ok: no problems found")
    lines += text_lines(findings, allow)
    if run is not None:
        status = ("crashed" if run.crashed else f"aviFAIL = {run.avi_fail}")
        steps = len(run.pitch)
        extra = (f", pitch command {run.pitch[0]:.6g} -> {run.pitch[-1]:.6g} rad"
                 if steps else "")
        lines.append(f"  rosco: libdiscon {status}, {steps} steps{extra}")
    lines.append("  " + verdict_line(findings, strict=strict, allow=allow))
    return "\n".join(lines)


def _json_report(path, findings, run, loop=None, *, strict=False, allow=()) -> dict:
    from ..findings import report

    extra = {}
    if loop is not None:
        extra["closed_loop"] = json.loads(loop[[c for c in loop.columns]].to_json(
            orient="records"))
    if run is not None:
        extra["rosco"] = {"ok": run.ok, "avi_fail": run.avi_fail, "crashed": run.crashed,
                          "returncode": run.returncode, "messages": run.messages,
                          "warnings": run.warnings, "steps": len(run.pitch),
                          "pitch_first": run.pitch[0] if run.pitch else None,
                          "pitch_last": run.pitch[-1] if run.pitch else None}
    return report(path, findings, strict=strict, allow=allow, command="check", **extra)


def changed_files(rev) -> list:
    """DISCON files (DISCON*.IN, *.IN) changed against git revision ``rev`` (and untracked
    ones), relative to the current folder.

    Parameters
    ----------
    rev : str
        A git revision (e.g. ``HEAD``, ``origin/main``).

    Returns
    -------
    list of Path
        Existing files only (a deleted file has nothing to check).
    """
    import os
    import subprocess

    from ..inputs.errors import InputError

    def git(*args):
        # -z: names as they are (git quotes non-ASCII characters and newlines otherwise)
        try:
            done = subprocess.run(["git", *args], capture_output=True, check=False)
        except OSError:
            raise InputError("--changed needs git on the PATH") from None
        if done.returncode:
            stderr = done.stderr.decode("utf-8", "replace").strip()
            raise InputError(f"--changed {rev}: git {' '.join(args)} failed: {stderr}")
        return [os.fsdecode(name) for name in done.stdout.split(b"\0") if name]

    if not rev or rev.startswith("-") or "\0" in rev:
        raise InputError(f"--changed {rev!r}: expected a git revision (e.g. HEAD, origin/main)")
    names = git("diff", "-z", "--name-only", "--relative", rev, "--")
    names += git("ls-files", "-z", "--others", "--exclude-standard")
    out = []
    for name in dict.fromkeys(names):
        path = Path(name)
        if path.suffix.upper() == ".IN" and path.is_file():
            out.append(path)
    return out


def _check_one(discon_file, *, run_rosco_, cp_file, wind_speed, steps, case, inputs=None):
    from ..rosco.check import check_discon, rosco_findings
    from ..inputs.errors import InputError

    if not discon_file.exists():
        raise InputError("file not found", path=discon_file)
    if discon_file.is_dir():
        raise InputError("is a folder, expected a DISCON.IN file", path=discon_file)
    loop = None
    if case is not None:
        from ..readers.discon import read_discon
        from ..rosco.verify import gate

        loop, findings = gate(read_discon(discon_file), case, cp_file=cp_file,
                              path=discon_file, inputs=inputs)
    else:
        findings = check_discon(discon_file, cp_file=cp_file, declared=True)
    run = None
    if run_rosco_:
        from ..rosco.runner import library_path, run_rosco
        from ..readers.discon import read_discon

        library_path()
        angles = read_discon(discon_file).get("PC_GS_angles")
        pitch = float(sorted(angles)[len(angles) // 2]) if angles else None
        run = run_rosco(discon_file, steps=steps, wind_speed=wind_speed, pitch=pitch)
        findings = findings + rosco_findings(run)
    return findings, run, loop


@click.command("check")
@click.argument("discon_files", nargs=-1, type=click.Path(path_type=Path))
@click.option("--rosco", "run_rosco_", is_flag=True,
              help="Also run ROSCO's libdiscon.so on the file (in a child process) for a few "
                   "hundred steps of a steady above-rated state and report its messages.")
@click.option("--cp-file", type=click.Path(path_type=Path),
              help="Rotor performance file PerfTableSize must also agree with.")
@click.option("--wind-speed", type=float, default=16.0, show_default=True,
              help="Wind speed of the steady state fed to ROSCO with --rosco [m/s].")
@click.option("--steps", type=click.IntRange(1, 100000), default=400, show_default=True,
              help="Controller calls with --rosco.")
@click.option("--case", "case_file", type=click.Path(dir_okay=False, path_type=Path),
              help="Case file: rebuild the closed loop with the file's gains and report "
                   "stability and NMPZ per above-rated operating point.")
@click.option("--changed", "changed", is_flag=False, flag_value="HEAD", default=None,
              metavar="[REV]", help="Check the *.IN files changed against git revision REV "
                                    "(default HEAD) and untracked ones, besides any given.")
@zeta_plt_floor_option
@overspeed_limit_option
@click.option("-q", "--quiet", is_flag=True,
              help="Text: print only the reports of the files that fail.")
@gate_options()
@user_errors
def check(discon_files, run_rosco_, cp_file, wind_speed, steps, case_file, changed,
          zeta_plt_floor, overspeed_limit, quiet, fmt, strict, allow):
    """Check DISCON_FILES the way ROSCO 2.10 reads them and flag what ROSCO silently accepts.

    Duplicates, unknown names, array lengths disagreeing with their *_n, PC_GS_angles or Fl_U
    not increasing, PC_GS_KP/KI sign flips, Fl_Kp > 0 (removes damping), a missing Cp file or
    a PerfTableSize that disagrees with it, strings over 200 characters. A fowt-tune file's
    header declares its closed-loop verdicts (an unstable point is an error); with --case the
    loop is rebuilt from the file's gains, as `fowt-tune schedule` does.

    Exit codes: 0 all good (notes and warnings are printed; --strict fails on warnings),
    1 a check failed (an error not --allow-ed), 2 the file or options are unusable.
    Codes and severities: docs/findings.md.
    """
    from ..findings import failed, report
    from ..inputs.errors import InputError
    from .gate import check_allow, dumps

    from ..inputs.limits import check_option

    check_option("--wind-speed", wind_speed)
    check_allow(allow)
    if cp_file is not None and not cp_file.is_file():
        raise InputError("rotor performance file not found (--cp-file)", path=cp_file)
    if zeta_plt_floor is not None and case_file is None:
        raise InputError("--zeta-plt-floor needs --case (the damping is the closed loop's "
                         "on a case)")
    if overspeed_limit is not None and case_file is None:
        raise InputError("--overspeed-limit needs --case (the rotor speed is predicted on "
                         "the case's full-order plant)")
    files = list(discon_files)
    if changed is not None:
        files += [p for p in changed_files(changed) if p not in files]
    elif not files:
        raise InputError("no DISCON file given (or use --changed)")
    case = inputs = None
    if case_file is not None:
        from ..inputs.case import load_case
        from ..tuning.inputs import analysis_inputs

        given = {f"control.{k}": v for k, v in (("zeta_plt_floor", zeta_plt_floor),
                                                 ("overspeed_limit", overspeed_limit))
                 if v is not None}
        case = load_case(case_file, given or None)
        try:  # once for every file (a case of .lin files is read on every core)
            inputs = analysis_inputs(case)
        except InputError:
            pass  # each file's gate reports it, as without a shared build
    results = [(f, *_check_one(f, run_rosco_=run_rosco_, cp_file=cp_file,
                               wind_speed=wind_speed, steps=steps, case=case,
                               inputs=inputs))
               for f in files]
    bad = any(failed(f, strict=strict, allow=allow) for _, f, _, _ in results)
    if fmt == "json":
        reports = [_json_report(p, f, run, loop, strict=strict, allow=allow)
                   for p, f, run, loop in results]
        if len(reports) == 1 and changed is None:
            data = reports[0]
        else:
            data = report(None, [x for _, f, _, _ in results for x in f], strict=strict,
                          allow=allow, command="check", reports=reports)
            data["ok"] = not bad
        click.echo(dumps(data))
    elif fmt == "github":
        from ..findings import github_lines

        for p, f, _, _ in results:
            for line in github_lines(p, f, allow=allow):
                click.echo(line)
    else:
        if not results and not quiet:
            click.echo("no changed DISCON files")
        for p, f, run, loop in results:
            if not quiet or failed(f, strict=strict, allow=allow):
                click.echo(_text_report(p, f, run, loop, strict=strict, allow=allow))
    sys.exit(EXIT_CHECK_FAILED if bad else EXIT_OK)
