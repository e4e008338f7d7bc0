"""``fowt-tune optimize``: a tuning searched to beat a baseline DISCON.IN (issue 32)."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import click

from .common import (EXIT_CHECK_FAILED, force_option, format_option, grammar_output,
                     quiet_option, result, user_errors, wrote)
from .progress import flight_line, progress_for


def _generations(advance):
    """The search's ``progress(generation, generations, evaluations, best)`` on a bar."""

    def report(generation, generations, evaluations, best):
        shown = "none feasible yet" if best != best else f"best {best:.6g}"
        advance(1, f"{evaluations} designs, {shown}")

    return report


@click.command("optimize")
@click.argument("case_file", metavar="CASE.yaml", type=click.Path(dir_okay=False, path_type=Path))
@click.option("-o", "--outdir", required=True, type=click.Path(file_okay=False, path_type=Path),
              help="Output folder: DISCON.IN, pareto.csv, attribution.csv, relaxed.csv, "
                   "pareto.png, report.md.")
@click.option("--baseline", required=True, type=click.Path(dir_okay=False, path_type=Path),
              help="The DISCON.IN to beat (e.g. ROSCO's shipped file): its predictions set "
                   "the constraints.")
@click.option("--template", type=click.Path(dir_okay=False, path_type=Path),
              help="The DISCON.IN the design is patched into (default: --baseline).")
@click.option("--objective", type=click.Choice(["del", "platform_pitch", "pitch_travel"]),
              default="del", show_default=True,
              help="What the chosen design minimises: lifetime tower-base DEL (m = 4), "
                   "platform-pitch std or pitch travel, Weibull-weighted.")
@click.option("--iec-class", type=click.Choice(["I", "II", "III"]),
              help="IEC wind class: the Rayleigh distribution of the wind-speed weights "
                   "(V_ave 10, 8.5, 7.5 m/s); default the case's site.iec_class.")
@click.option("--turbulence", type=click.Choice(["A+", "A", "B", "C"]),
              help="IEC turbulence category of the predicted wind; default the case's "
                   "site.turbulence.")
@click.option("--population", type=click.IntRange(8, 1000), default=48, show_default=True,
              help="NSGA-II population.")
@click.option("--generations", type=click.IntRange(1, 1000), default=40, show_default=True,
              help="NSGA-II generations.")
@click.option("--seed", type=int, default=1, show_default=True,
              help="Random seed: the same seed gives the same design.")
@click.option("--del-each/--no-del-each", default=True, show_default=True,
              help="Constrain the tower DEL at every wind speed to the baseline's.")
@click.option("--speed-bandwidth", type=click.FloatRange(min=0.0, max=10.0),
              help="Smallest speed-loop bandwidth (where |S| reaches 1/sqrt 2) relative "
                   "to --baseline's at every wind speed, the speed_bandwidth constraint "
                   "(0: none); default 0.7 on the full-order plant, none on the 2-DOF "
                   "plant.")
@click.option("--model", type=click.Choice(["full-order", "2-dof"]),
              help="The plant the predictions close ROSCO's loop around: the full-order plant "
                   "(the case's plant_model or --plant-model) or the 2-DOF plant of the "
                   "case's sensitivities; default full-order where the case has one.")
@click.option("--plant-model", type=click.Path(dir_okay=False, path_type=Path),
              help="A full-order plant file (fowt-tune plant) in place of the case's "
                   "plant_model.")
@click.option("--workers", type=click.IntRange(1, 256),
              help="Parallel evaluations (default one per core; 1: this process).")
@click.option("--scheduler", help="Dask scheduler address tcp://HOST:8786 (default "
                                  "$DASK_SCHEDULER_ADDRESS, else a local cluster).")
@click.option("--wamit", type=click.Path(dir_okay=False, path_type=Path),
              help="WAMIT first-order excitation file (.3): waves in the 2-DOF plant's "
                   "predictions (the full-order plant carries its own).")
@click.option("--wamit-ulen", type=float, default=1.0, show_default=True,
              help="WAMIT length scale ULEN [m].")
@click.option("--sea", metavar="V:HS:TP,...",
              help="Sea states per wind speed [m/s:m:s], interpolated between them, e.g. "
                   "12:1.84:7.44,18:3.06:8.05; default the case's site wave_height and "
                   "wave_period.")
@click.option("--tower-base-height", type=float, default=0.0, show_default=True,
              help="Tower base above the platform pitch axis [m] (tower-base moment).")
@click.option("--rna-mass", type=float, default=0.0, show_default=True,
              help="RNA mass at the hub [kg] (inertia and gravity in the tower-base moment).")
@click.option("--tower-mass", type=float, default=0.0, show_default=True,
              help="Tower mass [kg].")
@click.option("--tower-cm-height", type=float, default=0.0, show_default=True,
              help="Tower centre of mass above the pitch axis [m].")
@click.option("--plots/--no-plots", default=True, show_default=True,
              help="Write pareto.png (needs matplotlib).")
@click.option("--confirm", type=click.Choice(["openfast"]),
              help="Then fly the chosen DISCON.IN and --baseline in OpenFAST in the same "
                   "turbulent winds (TurbSim Kaimal, the search's --turbulence) and seas (the "
                   "case's site JONSWAP per wind speed, wave seed = wind seed), on the Dask "
                   "path of simulate --engine openfast --sweep; writes OUTDIR/confirm.csv.")
@click.option("--confirm-wind-speeds", default="12,14,18,22", show_default=True,
              metavar="V,V,...", help="Wind speeds of the confirmation flights [m/s].")
@click.option("--confirm-seeds", type=click.IntRange(1, 100), default=3, show_default=True,
              help="Turbulence seeds per wind speed (1..N).")
@click.option("--confirm-duration", type=click.FloatRange(min=1.0), default=700.0,
              show_default=True, help="Simulated time per flight [s].")
@click.option("--confirm-skip", type=click.FloatRange(min=0.0), default=100.0,
              show_default=True, help="Start-up time left out of the statistics [s].")
@click.option("--openfast", type=click.Path(dir_okay=False, path_type=Path),
              help="OpenFAST executable (default $FOWT_TUNE_OPENFAST, else PATH).")
@click.option("--turbsim", type=click.Path(dir_okay=False, path_type=Path),
              help="TurbSim executable (default $FOWT_TUNE_TURBSIM, else PATH).")
@click.option("--model-fst", type=click.Path(dir_okay=False, path_type=Path),
              help="OpenFAST model of the flights (default: ROSCO's IEA-15 UMaineSemi "
                   "example model).")
@click.option("--rundir", type=click.Path(file_okay=False, path_type=Path),
              help="Run folders of the flights (default OUTDIR/confirm_runs; a rerun "
                   "resumes there).")
@force_option("Overwrite existing files in OUTDIR.")
@quiet_option()
@format_option()
@user_errors
@grammar_output("optimize")
def optimize(case_file, outdir, baseline, template, objective, iec_class, turbulence,
             population, generations, seed, del_each, speed_bandwidth, model, plant_model, workers, scheduler,
             wamit, wamit_ulen, sea, tower_base_height, rna_mass, tower_mass, tower_cm_height,
             plots, confirm, confirm_wind_speeds, confirm_seeds, confirm_duration, confirm_skip,
             openfast, turbsim, model_fst, rundir, force, quiet, fmt):
    """Search the DISCON.IN of CASE.yaml's turbine that minimises the predicted lifetime
    tower-base DEL (or another objective) under the constraints against --baseline, and
    write it with its Pareto front and report.

    The design: Fl_Kp at 4 wind speeds, the speed PI's omega and zeta at 3, the
    floating-feedback low-pass and high-pass, the generator-speed low-pass (order, corner)
    and peak shaving (on/off, thrust fraction). The predictions come from the loop ROSCO
    runs with each candidate file around the case's full-order plant, or its 2-DOF plant
    without one (docs/optimize.md). With --confirm openfast the chosen file and --baseline
    then fly in OpenFAST in the same winds and seas (confirm.csv). Exit codes: 0 done, 1 no
    design met the constraints or the written file fails the gate, 2 bad input, 3 a
    confirmation flight failed.
    """
    from ..inputs.case import load_case
    from ..outputs.files import check_writable, write_outputs
    from ..outputs.optimize import optimize_files
    from ..parallel import TaskPool
    from ..provenance import file_sha256, git_commit, package_versions
    from ..readers.discon import read_discon
    from ..tuning.optimize import Settings, group_steps
    from ..tuning.optimize import optimize as search

    from ..inputs.errors import require_extra

    require_extra("pymoo", "optimize", "optimize")
    if plots:
        from ..outputs.plots import require_matplotlib

        require_matplotlib(docstrings=False)
    template = template or baseline
    names = (["DISCON.IN", "pareto.csv", "attribution.csv", "relaxed.csv", "report.md"]
             + (["pareto.png"] if plots else [])
             + (["confirm.csv"] if confirm else []))
    check_writable([outdir / n for n in names], force)
    case = load_case(case_file)
    speeds = _confirm_speeds(confirm_wind_speeds) if confirm else None
    if confirm:
        from ..simulate.openfast import find_openfast
        from ..simulate.turbsim import find_turbsim

        find_openfast(openfast)                  # missing: an error before the search
        find_turbsim(turbsim)
    site = getattr(case, "site", None)
    iec_class = iec_class or getattr(site, "iec_class", None) or "I"
    turbulence = turbulence or getattr(site, "turbulence", None) or "B"
    base_disc, template_disc = read_discon(baseline), read_discon(template)
    settings = Settings(objective=objective, iec_class=iec_class, turbulence=turbulence,
                        population=population, generations=generations, seed=seed,
                        del_each=del_each, bandwidth_of_baseline=speed_bandwidth)
    from ..core.full_plant import Structure

    structure = Structure(tower_base_height=tower_base_height, rna_mass=rna_mass,
                          tower_mass=tower_mass, tower_cm_height=tower_cm_height)
    seas = _sea(sea)
    excitation = _excitation(wamit, wamit_ulen)
    start = time.perf_counter()
    with TaskPool(scheduler=scheduler, workers=workers) as pool, progress_for(quiet).bar(
            generations, f"optimize: {generations} generations") as advance:
        res = search(case, template_disc, base_disc, settings, pool=pool,
                     progress=_generations(advance), model=_MODELS.get(model),
                     plant_model=plant_model, structure=structure,
                     wave_excitation=excitation, sea=seas)
    elapsed = time.perf_counter() - start
    command = (f"fowt-tune optimize {case_file} --baseline {baseline} --objective {objective} "
               f"--iec-class {iec_class} --turbulence {turbulence} --population {population} "
               f"--generations {generations} --seed {seed}"
               + ("" if del_each else " --no-del-each")
               + ("" if speed_bandwidth is None else f" --speed-bandwidth {speed_bandwidth:g}")
               + (f" --model {model}" if model else "")
               + (f" --plant-model {plant_model}" if plant_model else "")
               + (f" --wamit {wamit}" if wamit is not None else "")
               + (f" --wamit-ulen {wamit_ulen:g}" if wamit is not None and wamit_ulen != 1
                  else "")
               + (f" --sea {sea}" if sea else "")
               + "".join(f" --{k.replace('_', '-')} {v:g}" for k, v in
                         vars(structure).items() if v))
    versions = package_versions()
    prov = [f"commit {git_commit()}", f"baseline {baseline.name} sha256 {file_sha256(baseline)}",
            f"template {template.name} sha256 {file_sha256(template)}",
            "versions " + ", ".join(f"{k} {v}" for k, v in versions.items() if v)]
    result(evaluations=res.evaluations, seconds=round(elapsed, 3),
           feasible=res.best is not None, front=len(res.front))
    if res.best is None:
        from ..outputs.optimize import render_report

        report = outdir / "report.md"
        write_outputs({report: render_report(
            res, recommended=None, attribution_rows=[], findings=[], elapsed=elapsed,
            command=command, provenance_lines=prov)}, force=force)
        click.echo(f"optimize: no design met every constraint ({res.evaluations} evaluated); "
                   "no DISCON.IN written, the smallest violations are in the report",
                   err=True)
        wrote([report])
        sys.exit(EXIT_CHECK_FAILED)
    recommended = _recommended(case, res)
    files, findings = optimize_files(
        res, outdir, template_path=template, case=case, recommended=recommended,
        attribution_rows=group_steps(res.problem, res.baseline_values, res.values(),
                                     res.weights), elapsed=elapsed, command=command,
        provenance_lines=prov, plots=plots)
    write_outputs(files, force=force)
    f_best, f_base = res.archive.F[res.best], None
    from ..tuning.optimize import OBJECTIVES, objectives

    f_base = objectives(res.baseline, res.weights)
    k = list(OBJECTIVES).index(objective)
    change = 100.0 * (f_best[k] / f_base[k] - 1.0)
    click.echo(f"optimize: {res.evaluations} designs in {elapsed:.1f} s; predicted {objective} "
               f"{change:+.1f} % against {baseline.name}")
    result(change_percent=change)
    wrote(list(files))
    errors = [f for f in findings if f.severity == "error"]
    for f in findings:
        if f.severity == "error" or not quiet:
            click.echo(f"{f.severity}: {f.code}: {f.message}", err=True)
    if errors:
        sys.exit(EXIT_CHECK_FAILED)
    if confirm:
        confirm_openfast(case, case_file, {"baseline": baseline,
                                           "optimized": outdir / "DISCON.IN"},
                         speeds, confirm_seeds, turbulence=turbulence,
                         duration=confirm_duration, skip=confirm_skip, openfast=openfast,
                         turbsim=turbsim, model_fst=model_fst,
                         rundir=rundir or outdir / "confirm_runs",
                         output=outdir / "confirm.csv", scheduler=scheduler, workers=workers,
                         quiet=quiet)


def confirm_openfast(case, case_file, tunings, speeds, seeds, *, turbulence, duration, skip,
                     openfast, turbsim, model_fst, rundir, output, scheduler, workers, quiet):
    """Fly the tunings in OpenFAST in the same winds and seas (``--confirm openfast``).

    The sweep of ``simulate --engine openfast --sweep``
    (:func:`fowt_tune.simulate.openfast_runs.sweep`, on :func:`fowt_tune.parallel.map_tasks`:
    Dask): TurbSim Kaimal fields per (wind speed, seed) shared by the tunings, the case's
    site JONSWAP sea at each wind speed (wave seed = wind seed), every flight from the
    case's steady state; statistics over ``skip`` to the end.

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case
    case_file : Path
    tunings : dict of str -> Path
        Label -> DISCON.IN.
    speeds : list of float
        [m/s]
    seeds : int
        Seeds 1..seeds.
    turbulence : str
        IEC category.
    duration, skip : float
        [s]
    openfast, turbsim, model_fst, rundir, output : Path or None
    scheduler : str or None
    workers : int or None
    quiet : bool
    """
    from ..simulate.openfast_deck import rosco_example_model
    from ..simulate.openfast_runs import FlightSetup, sweep
    from ..tuning.predict import environment
    from .sweep_output import write_sweep

    env = environment(case, speeds)
    waves = {float(v): f"jonswap:{hs:g},{tp:g},{env.wave_gamma:g}"
             for v, hs, tp in zip(speeds, env.wave_height, env.wave_period)}
    model = Path(model_fst) if model_fst is not None else rosco_example_model()
    setup = FlightSetup(model=str(model.resolve()), case=str(Path(case_file).resolve()),
                        duration=float(duration), openfast=str(openfast) if openfast else None,
                        turbsim=str(turbsim) if turbsim else None)
    n = len(speeds) * seeds * len(tunings)
    shown = progress_for(quiet)
    with shown.bar(n, f"confirm: {n} OpenFAST flights of {duration:g} s") as advance:
        table = sweep(setup, tunings, speeds, range(1, seeds + 1), turbulence=turbulence,
                      waves_text=waves, root=Path(rundir), skip=skip, scheduler=scheduler,
                      workers=workers,
                      progress=lambda r: (shown.line(flight_line(r, "OpenFAST")), advance(1)))
    click.echo(f"confirm: run folders in {rundir}")
    write_sweep(None, tunings, speeds, range(1, seeds + 1), turbulence=turbulence, waves=waves,
                excitation=None, duration=duration, dt=None, skip=skip, jobs=workers,
                knee_range=None, output=output, force=True, plots=False, table=table)


def _confirm_speeds(text):
    """The wind speeds of ``--confirm-wind-speeds`` [m/s]."""
    from ..inputs.errors import InputError

    try:
        speeds = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise InputError(f"--confirm-wind-speeds: expected V,V,... in m/s, got {text!r}",
                         field="--confirm-wind-speeds") from None
    if not speeds or any(not v > 0 for v in speeds) or len(set(speeds)) != len(speeds):
        raise InputError(f"--confirm-wind-speeds: {text!r}: give distinct positive wind "
                         "speeds", field="--confirm-wind-speeds")
    return speeds


#: --model choices -> the search's plant.
_MODELS = {"full-order": "full-order", "2-dof": "2-DOF"}


def _sea(text):
    """(wind speeds [m/s], Hs [m], Tp [s]) of ``--sea`` (None without it)."""
    from ..inputs.errors import InputError

    if text is None:
        return None
    rows = []
    for item in [s for s in text.split(",") if s.strip()]:
        parts = item.split(":")
        try:
            v, hs, tp = (float(x) for x in parts)
        except ValueError:
            raise InputError(f"--sea: expected V:HS:TP, got {item!r}", field="--sea") from None
        if not (v > 0 and hs >= 0 and tp > 0):
            raise InputError(f"--sea: {item!r}: wind speed and peak period must be positive, "
                             "Hs not negative", field="--sea")
        rows.append((v, hs, tp))
    rows.sort()
    if not rows or len({r[0] for r in rows}) != len(rows):
        raise InputError("--sea: give one V:HS:TP per wind speed", field="--sea")
    return tuple(tuple(r[i] for r in rows) for i in range(3))


def _excitation(wamit, ulen):
    """The 2-DOF plant's (omega [rad/s], complex pitch moment per metre of wave amplitude
    [N·m/m]) of a WAMIT .3 file: ρ·g·ULEN³·X̄5 (None without ``--wamit``)."""
    if wamit is None:
        return None
    import numpy as np

    from ..readers.wamit import read_wamit_excitation
    from ..simulate.environment import GRAVITY, RHO_WATER

    exc = read_wamit_excitation(wamit, ulen=ulen)
    return (np.asarray(exc.omega, float),
            RHO_WATER * GRAVITY * exc.ulen ** 3 * np.asarray(exc.x, complex))


def _recommended(case, res):
    """Predictions of the case's fixed-target ``recommended`` tuning (None if it fails)."""
    import dataclasses

    from ..inputs.errors import InputError
    from ..tuning.rosco_parameters import rosco_parameters
    from ..tuning.schedule import tune

    control = dataclasses.replace(case.control, k_beta_strategy="recommended")
    try:
        tuned = tune(dataclasses.replace(case, control=control))
        return res.problem.predict([rosco_parameters(tuned)])[0]
    except (InputError, ValueError):
        return None
