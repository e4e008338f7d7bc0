"""``fowt-tune optimize``: a tuning searched to beat a baseline DISCON.IN (issue 32)."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import click

from .common import (EXIT_CHECK_FAILED, force_option, format_option, grammar_output,
                     quiet_option, result, user_errors, wrote)
from .progress import progress_for


def _generations(advance):
    """The search's ``progress(generation, generations, evaluations, best)`` on a bar."""

    def report(generation, generations, evaluations, best):
        shown = "none feasible yet" if best != best else f"best {best:.6g}"
        advance(1, f"{evaluations} designs, {shown}")

    return report


@click.command("optimize")
@click.argument("case_file", metavar="CASE.yaml", type=click.Path(dir_okay=False, path_type=Path))
@click.option("-o", "--outdir", required=True, type=click.Path(file_okay=False, path_type=Path),
              help="Output folder: DISCON.IN, pareto.csv, pareto.png, report.md.")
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
@force_option("Overwrite existing files in OUTDIR.")
@quiet_option()
@format_option()
@user_errors
@grammar_output("optimize")
def optimize(case_file, outdir, baseline, template, objective, iec_class, turbulence,
             population, generations, seed, del_each, model, plant_model, workers, scheduler,
             wamit, wamit_ulen, sea, tower_base_height, rna_mass, tower_mass, tower_cm_height,
             plots, force, quiet, fmt):
    """Search the DISCON.IN of CASE.yaml's turbine that minimises the predicted lifetime
    tower-base DEL (or another objective) under the constraints against --baseline, and
    write it with its Pareto front and report.

    The design: Fl_Kp at 4 wind speeds, the speed PI's omega and zeta at 3, the
    floating-feedback low-pass and high-pass, the generator-speed low-pass (order, corner)
    and peak shaving (on/off, thrust fraction). The predictions come from the loop ROSCO
    runs with each candidate file around the case's full-order plant, or its 2-DOF plant
    without one (docs/optimize.md). Exit codes:
    0 done, 1 no design met the constraints or the written file fails the gate, 2 bad input.
    """
    from ..inputs.case import load_case
    from ..outputs.files import check_writable, write_outputs
    from ..outputs.optimize import optimize_files
    from ..parallel import TaskPool
    from ..provenance import file_sha256, git_commit, package_versions
    from ..readers.discon import read_discon
    from ..tuning.optimize import Settings, attribution
    from ..tuning.optimize import optimize as search

    from ..inputs.errors import require_extra

    require_extra("pymoo", "optimize", "optimize")
    if plots:
        from ..outputs.plots import require_matplotlib

        require_matplotlib(docstrings=False)
    template = template or baseline
    names = ["DISCON.IN", "pareto.csv", "report.md"] + (["pareto.png"] if plots else [])
    check_writable([outdir / n for n in names], force)
    case = load_case(case_file)
    site = getattr(case, "site", None)
    iec_class = iec_class or getattr(site, "iec_class", None) or "I"
    turbulence = turbulence or getattr(site, "turbulence", None) or "B"
    base_disc, template_disc = read_discon(baseline), read_discon(template)
    settings = Settings(objective=objective, iec_class=iec_class, turbulence=turbulence,
                        population=population, generations=generations, seed=seed,
                        del_each=del_each)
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
        attribution_rows=attribution(res), elapsed=elapsed, command=command,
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
