"""``fowt-tune linearize``: OpenFAST linearizations of the model that is flown."""

from __future__ import annotations

from pathlib import Path

import click

from .common import (force_option, format_option, grammar_output, quiet_option, result,
                     user_errors, wrote)
from ..inputs.errors import InputError


@click.command("linearize")
@click.argument("model", metavar="MODEL.fst", type=click.Path(dir_okay=False))
@click.option("--wind", "wind", required=True, metavar="START:STOP:STEP|LIST",
              help="Wind speeds [m/s], e.g. 11:25:1.")
@click.option("-o", "--outdir", "outdir", required=True,
              type=click.Path(file_okay=False, writable=True),
              help="Folder of the run folders (one per wind speed; a rerun skips the wind "
                   "speeds already linearized).")
@click.option("--aero", type=click.Choice(["quasi-steady", "frozen", "dynamic"]),
              default="quasi-steady", show_default=True,
              help="Induction in the linearization: BEM re-solved at each perturbation, a "
                   "frozen wake, or DBEMT's continuous dynamic-inflow states.")
@click.option("--azimuths", type=int, default=12, show_default=True,
              help="Linearizations over one rotor revolution (NLinTimes).")
@click.option("--init-lin", "init_lin", multiple=True, metavar="GLOB",
              help="Linearizations whose steady states start the trim at the same wind "
                   "speeds (glob, quoted; repeatable).")
@click.option("--mooring", default="model", metavar="model|MAP.dat",
              help="The model's own mooring module, or a MAP++ input file linearized in "
                   "its place (quasi-static lines: far fewer states).")
@click.option("--trim", type=click.Choice(["steady", "initial"]), default="steady",
              show_default=True,
              help="steady: OpenFAST's CalcSteady pitch trim; initial: take the initial state "
                   "(--init-lin) as the steady one and linearize over one revolution after "
                   "--settle seconds (much faster for a floater).")
@click.option("--settle", type=float, default=10.0, show_default=True,
              help="With --trim initial: seconds before the first linearization [s].")
@click.option("--tmax", type=float, default=None,
              help="Longest simulated time the trim may take [s] (default 3000).")
@click.option("--openfast", "openfast", type=click.Path(dir_okay=False),
              help="OpenFAST executable (default $FOWT_TUNE_OPENFAST or PATH).")
@click.option("--scheduler", help="Dask scheduler address tcp://HOST:PORT (the "
              "[distributed] extra); default: local processes.")
@click.option("--workers", type=int, default=None,
              help="Local OpenFAST processes at once (default 1).")
@force_option("Linearize again the wind speeds already done.")
@quiet_option()
@format_option()
@user_errors
@grammar_output("linearize")
def linearize(model, wind, outdir, aero, azimuths, init_lin, mooring, trim, settle, tmax,
              openfast, scheduler, workers, force, quiet, fmt):
    """Linearize an OpenFAST model at several wind speeds with OpenFAST itself (v5.0.0):
    trimmed to its periodic steady state (CalcSteady, pitch trim), at AZIMUTHS rotor
    azimuths, every structural DOF and the mooring as the model has them, with the outputs
    ROSCO's floating feedback and fowt-tune's predictions need. Convert the files with
    `fowt-tune plant --model MODEL.fst`."""
    import numpy as np

    from ..inputs.ranges import parse_wind_speeds
    from ..parallel import map_tasks
    from ..readers.openfast_lin import expand_lin_globs
    from ..simulate.linearize import (DEFAULT_TMAX, LinearizationSetup, initial_states,
                                      linearize_task)
    from ..simulate.openfast import find_openfast

    speeds = [float(v) for v in np.atleast_1d(parse_wind_speeds(wind, "--wind", None))]
    if azimuths < 1 or azimuths > 72:
        raise InputError(f"--azimuths must be in 1..72, got {azimuths}")
    if not Path(model).is_file():
        raise InputError("OpenFAST model not found", path=model)
    find_openfast(openfast)
    setup = LinearizationSetup(model=str(Path(model).resolve()), aero=aero,
                               azimuths=azimuths, tmax=tmax or DEFAULT_TMAX,
                               openfast=openfast, mooring=mooring, trim=trim,
                               settle=settle)
    out = Path(outdir).resolve()
    starts = initial_states(expand_lin_globs(init_lin) if init_lin else (), speeds)
    tasks, keys, done = [], [], {}
    for v in speeds:
        folder = out / f"V{v:g}"
        existing = sorted(folder.glob(f"*/{Path(model).stem}.*.lin"))
        if len(existing) >= azimuths and not force:
            done[v] = [str(p) for p in existing]
            continue
        tasks.append((setup, v, str(folder), starts[v]))
        keys.append(f"V{v:g}")

    def report(r):
        click.echo(f"linearize {r.key}: {'ok' if r.ok else 'FAILED ' + str(r.error)[:300]}",
                   err=True)

    results = map_tasks(linearize_task, tasks, scheduler=scheduler, workers=workers or 1,
                        processes=False, progress=report, keys=keys) if tasks else []
    failed = [r for r in results if not r.ok]
    for (_, v, _, _), r in zip(tasks, results):
        if r.ok:
            done[v] = r.value
    files = [f for v in sorted(done) for f in done[v]]
    result(wind_speeds=sorted(done), aero=aero, files=len(files), failed=len(failed))
    wrote([out], prefix=f"linearized {len(done)} wind speeds ({len(files)} files, aero "
                        f"{aero}) in")
    if failed:
        raise click.exceptions.Exit(1)
