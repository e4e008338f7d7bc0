"""``fowt-tune check DISCON.IN``: what ROSCO 2.10 silently accepts, and optionally ROSCO itself.

Registered on the main group with ``cli.add_command(check)``. Exit codes: 0 all good, 1 a
check failed (an error; also a warning with ``--strict``), 2 the file or options are unusable.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import click

from .common import EXIT_BAD_INPUT, EXIT_CHECK_FAILED, EXIT_OK


_LOOP_COLUMNS = ["wind_speed", "k_P", "k_I", "k_beta", "k_tau_g", "zeta_plt_coupled",
                 "nu_plt_coupled", "zeta_rot_coupled", "nu_rot_coupled", "stable",
                 "zeta_plt_ideal", "stable_ideal", "phi_nmpz", "omega_nmpz"]


def _text_report(path, findings, run, loop=None) -> str:
    lines = [f"{path}:"]
    if loop is not None:
        lines.append("  closed loop with the file's gains and filters (above-rated points of "
                     "--case; *_ideal: the paper's unfiltered loop):")
        lines += ["    " + line for line in
                  loop[_LOOP_COLUMNS].to_string(index=False, float_format="{:.4g}".format)
                  .splitlines()]
    if not findings:
        lines.append("  ok: no problems found")
    for f in findings:
        where = f"line {f.line}: " if f.line else ""
        lines.append(f"  {f.severity}: {where}{f.message}")
    if run is not None:
        status = ("crashed" if run.crashed else f"aviFAIL = {run.avi_fail}")
        steps = len(run.pitch)
        extra = (f", pitch command {run.pitch[0]:.6g} -> {run.pitch[-1]:.6g} rad"
                 if steps else "")
        lines.append(f"  rosco: libdiscon {status}, {steps} steps{extra}")
    return "\n".join(lines)


def _json_report(path, findings, run, failed, loop=None) -> str:
    data = {"file": str(path), "ok": not failed,
            "findings": [f.to_dict() for f in findings]}
    if loop is not None:
        data["closed_loop"] = json.loads(loop.to_json(orient="records"))
    if run is not None:
        data["rosco"] = {"ok": run.ok, "avi_fail": run.avi_fail, "crashed": run.crashed,
                         "returncode": run.returncode, "messages": run.messages,
                         "warnings": run.warnings, "steps": len(run.pitch),
                         "pitch_first": run.pitch[0] if run.pitch else None,
                         "pitch_last": run.pitch[-1] if run.pitch else None}
    return json.dumps(data, indent=2)


@click.command("check")
@click.argument("discon_file", type=click.Path(path_type=Path))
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
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text",
              show_default=True, help="Output format.")
@click.option("--strict", is_flag=True, help="Also fail (exit 1) on warnings.")
def check(discon_file, run_rosco_, cp_file, wind_speed, steps, case_file, fmt, strict):
    """Check DISCON_FILE the way ROSCO 2.10 reads it and flag what ROSCO silently accepts.

    Duplicates, unknown names, array lengths disagreeing with their *_n, PC_GS_angles or Fl_U
    not increasing, PC_GS_KP/KI sign flips, Fl_Kp > 0 (removes damping), a missing Cp file or
    a PerfTableSize that disagrees with it, strings over 200 characters.

    Exit codes: 0 all good (notes and warnings are printed; --strict fails on warnings),
    1 a check failed (an error), 2 the file or options are unusable.
    """
    from ..rosco.check import check_discon, failed, rosco_findings
    from ..inputs.errors import InputError

    try:
        if not discon_file.exists():
            raise InputError("file not found", path=discon_file)
        if discon_file.is_dir():
            raise InputError("is a folder, expected a DISCON.IN file", path=discon_file)
        if cp_file is not None and not cp_file.is_file():
            raise InputError("rotor performance file not found (--cp-file)", path=cp_file)
        findings = check_discon(discon_file, cp_file=cp_file)
        loop = None
        if case_file is not None:
            from ..inputs.case import load_case
            from ..rosco.reader import read_discon
            from ..rosco.verify import verify_discon

            loop, loop_findings = verify_discon(read_discon(discon_file), load_case(case_file),
                                                path=discon_file)
            findings = findings + loop_findings
        run = None
        if run_rosco_:
            from ..rosco.runner import library_path, run_rosco

            library_path()
            from ..rosco.reader import read_discon

            angles = read_discon(discon_file).get("PC_GS_angles")
            pitch = float(sorted(angles)[len(angles) // 2]) if angles else None
            run = run_rosco(discon_file, steps=steps, wind_speed=wind_speed, pitch=pitch)
            findings = findings + rosco_findings(run)
    except InputError as exc:
        click.echo(f"error: {exc}", err=True)
        sys.exit(EXIT_BAD_INPUT)
    bad = failed(findings, strict=strict)
    if fmt == "json":
        click.echo(_json_report(discon_file, findings, run, bad, loop))
    else:
        click.echo(_text_report(discon_file, findings, run, loop))
    sys.exit(EXIT_CHECK_FAILED if bad else EXIT_OK)
