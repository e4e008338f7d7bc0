"""``fowt-tune simulate``: fly DISCON.IN files on the reduced-order FOWT with ROSCO in the loop."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import click

from .common import (EXIT_BAD_INPUT, EXIT_CHECK_FAILED, force_option, format_option,
                     grammar_output, option, output_file_option, quiet_option, result,
                     user_errors, wrote)
from .progress import progress_for
from .sweep_output import write_sweep

EXIT_PARTIAL = EXIT_CHECK_FAILED


def _label(path: Path, taken: set) -> str:
    label = path.parent.name if path.name.upper() == "DISCON.IN" and path.parent.name else \
        path.stem
    base, i = label, 2
    while label in taken:
        label, i = f"{base}-{i}", i + 1
    taken.add(label)
    return label


def _output_path(output: Path, label: str, partial: bool, several: bool) -> Path:
    stem = output.stem + (f"_{label}" if several else "") + (".partial" if partial else "")
    return output.with_name(stem + output.suffix)


def _write_series(data, path: Path, force: bool) -> None:
    from ..outputs.files import write_outputs

    if path.suffix.lower() == ".parquet":
        import io

        buffer = io.BytesIO()
        data.to_parquet(buffer, index=False)
        content = buffer.getvalue()
    else:
        content = data.to_csv(index=False, float_format="%.9g")
    write_outputs({path: content}, force=force)  # staged, then renamed


@click.command()
@click.argument("case_file", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--discon", "discon", required=True, multiple=True,
              type=click.Path(dir_okay=False, path_type=Path), help="The tuning to fly (ROSCO "
              "2.10 DISCON.IN; repeatable); the first is the reference of the table.")
@click.option("--compare", "compare", multiple=True, type=click.Path(dir_okay=False,
              path_type=Path), help="Further DISCON.IN files flown on the same wind and waves "
              "(repeatable).")
@click.option("--wind", help="V | constant:V | steps:V@t,... | file:PATH | "
              "kaimal:V,CATEGORY[,seed=N][,average=rotor|point] | kaimal:V,ti=0.1[,seed=N]  "
              "[m/s, s]. The 2-DOF engine flies the rotor-effective Kaimal wind (disc-averaged "
              "IEC coherence) unless average=point; OpenFAST gets a TurbSim field.")
@click.option("--waves", default="none", show_default=True, help="none | regular:H,T | "
              "jonswap:Hs,Tp[,gamma][,seed=N] | file:PATH (time, pitch moment [N.m]).")
@click.option("--wamit", type=click.Path(dir_okay=False, path_type=Path),
              help="WAMIT first-order excitation file (.3) for regular/JONSWAP waves.")
@click.option("--wamit-ulen", default=1.0, show_default=True, type=float,
              help="WAMIT length scale ULEN [m].")
@click.option("-T", "--duration", default=600.0, show_default=True, type=float,
              help="Simulated time [s].")
@click.option("--dt", default=0.01, show_default=True, type=float,
              help="Controller and integration time step [s].")
@option("--phi0-deg", "phi0", aliases=("--phi0",), default=0.0, show_default=True, type=float,
        help="Initial platform pitch offset from the steady state [deg] (free decay).")
@click.option("--skip", default=None, type=float,
              help="Start-up time left out of the statistics [s] (default 100 s, or a fifth "
                   "of a shorter --duration); the table and JSON name the window they cover.")
@click.option("--actuator-bandwidth", default=2 * math.pi, show_default=True, type=float,
              help="First-order pitch actuator bandwidth [rad/s] (inf: ideal).")
@click.option("--quadratic-damping", default=None, type=float,
              help="Quadratic platform pitch damping D_q (viscous drag) [N.m.s^2/rad^2] "
                   "(default the case's platform.pitch_quadratic_damping).")
@click.option("--tower-base-height", default=0.0, type=float, show_default=True,
              help="Tower base above the pitch axis [m].")
@click.option("--rna-mass", default=0.0, type=float, show_default=True,
              help="RNA mass at the hub, for the tower-base moment [kg].")
@click.option("--tower-mass", default=0.0, type=float, show_default=True, help="Tower mass [kg].")
@click.option("--tower-cm-height", default=0.0, type=float, show_default=True,
              help="Tower centre of mass above the pitch axis [m].")
@click.option("--knee-range", type=float, help="Bilinear S-N knee range [N.m] (default: the "
              "reference tuning's DEL).")
@output_file_option("Time-series file (.csv or .parquet); with --compare one per tuning, "
                    "suffixed with its label. A stopped run is written as NAME.partial.csv.",
                    required=True)
@option("--output-stats", "stats_file", aliases=("--stats",),
        type=click.Path(dir_okay=False, writable=True, path_type=Path),
        help="Also write the statistics table as CSV.")
@force_option()
@click.option("--sweep", is_flag=True, help="DLC-1.2-like sweep: --wind-speeds x --seeds x "
              "tunings (Kaimal wind, --waves with each seed), in parallel; --output is the "
              "summary CSV.")
@click.option("--wind-speeds", default="4:24:2", show_default=True,
              help="Sweep wind speeds: 'start:stop:step' (stop included) or 'v1,v2,...' [m/s].")
@click.option("--seeds", default=1, show_default=True, type=click.IntRange(1),
              help="Sweep: seeds 1..N per wind speed.")
@click.option("--turbulence", default="B", show_default=True,
              help="Sweep: IEC turbulence category (A+, A, B, C) or ti=VALUE.")
@click.option("--jobs", type=click.IntRange(1), help="Parallel simulations (default: CPUs).")
@click.option("--plots", is_flag=True, help="Sweep: also write PNG plots of the statistics "
              "vs wind speed next to the summary (needs matplotlib).")
@click.option("--scheduler", help="Dask scheduler address tcp://HOST:8786 for --sweep (and "
              "OpenFAST flights); default $DASK_SCHEDULER_ADDRESS, else a local cluster.")
@click.option("--engine", type=click.Choice(["2dof", "openfast"]), default="2dof",
              show_default=True, help="2dof: the reduced-order model; openfast: the --model "
              "OpenFAST model.")
@click.option("--model", "model_fst", type=click.Path(dir_okay=False, path_type=Path),
              help="OpenFAST: the model's .fst (default: ROSCO 2.10's IEA-15 UMaineSemi "
              "example installed with the rosco package).")
@click.option("--openfast", "openfast_exe", type=click.Path(dir_okay=False, path_type=Path),
              help="OpenFAST executable (default $FOWT_TUNE_OPENFAST, else openfast on PATH).")
@click.option("--turbsim", "turbsim_exe", type=click.Path(dir_okay=False, path_type=Path),
              help="TurbSim executable for kaimal winds (default $FOWT_TUNE_TURBSIM, else "
              "turbsim on PATH).")
@click.option("--rundir", type=click.Path(file_okay=False, path_type=Path),
              help="OpenFAST: working folder of the run folders (default: OUTPUT_runs beside "
              "--output); a "
              "rerun of a sweep resumes there.")
@click.option("--dt-out", type=float, help="OpenFAST: output time step [s] (default: --dt).")
@click.option("--init-lin", multiple=True, type=click.Path(dir_okay=False, path_type=Path),
              help="OpenFAST: start from the operating point of these .lin files (platform "
              "surge, heave, pitch, rotor speed, blade pitch; repeatable, averaged) instead of "
              "the case's steady point.")
@quiet_option()
@format_option()
@user_errors
@grammar_output("simulate")
def simulate(case_file, discon, compare, wind, waves, wamit, wamit_ulen, duration, dt, phi0,
             skip, actuator_bandwidth, quadratic_damping, tower_base_height, rna_mass,
             tower_mass, tower_cm_height, knee_range, output, stats_file, force, sweep,
             wind_speeds, seeds, turbulence, jobs, plots, scheduler, engine, model_fst,
             openfast_exe, turbsim_exe, rundir, dt_out, init_lin, quiet, fmt):
    """Simulate CASE_FILE's turbine with ROSCO flying --discon (and --compare files).

    Nonlinear quasi-steady 2-DOF model (rotor speed, platform pitch) with ROSCO 2.10's
    libdiscon in the loop, in a child process per simulation. Writes the time series and
    prints the statistics table (% change against the --discon tuning).

    Exit codes: 0 done, 1 a simulation stopped early (its partial series is written),
    2 bad input.
    """
    from concurrent.futures import ThreadPoolExecutor

    from ..inputs.case import load_case
    from ..inputs.errors import InputError, require_extra
    from ..outputs.files import check_writable, write_atomic
    from ..rosco.runner import library_path
    from ..readers.wamit import read_wamit_excitation
    from ..simulate.environment import parse_waves, parse_wind
    from ..simulate.model import FowtModel, Structure
    from ..simulate.run import flight_inputs, read_flight_discon, simulate as run_simulation
    from ..simulate.stats import (comparison_table, default_skip, table_records,
                                  table_window)

    from ..inputs.limits import MAX_TIME_STEPS, check_count, check_option

    for name, value in (("--duration", duration), ("--dt", dt), ("--skip", skip),
                        ("--phi0-deg", phi0), ("--actuator-bandwidth", actuator_bandwidth),
                        ("--quadratic-damping", quadratic_damping),
                        ("--tower-base-height", tower_base_height), ("--rna-mass", rna_mass),
                        ("--tower-mass", tower_mass), ("--tower-cm-height", tower_cm_height),
                        ("--knee-range", knee_range), ("--wamit-ulen", wamit_ulen),
                        ("--dt-out", dt_out)):
        check_option(name, value)
    check_count(duration / dt, MAX_TIME_STEPS, "time steps", "--duration / --dt")
    if skip is None:
        skip = default_skip(duration)
    if not skip < duration:
        raise InputError(f"--skip ({skip:g} s) must be shorter than --duration "
                         f"({duration:g} s): nothing would be left for the statistics")
    library_path()  # the [rosco] extra, before any work
    require_extra("rainflow", "rosco", "fatigue statistics (rainflow counting)")
    if engine == "openfast":
        from .simulate_openfast import simulate_openfast

        return simulate_openfast(
            case_file=case_file, paths=[*discon, *compare], labels_of=_label, wind=wind,
            waves=waves, duration=duration, dt=dt, dt_out=dt_out, phi0=phi0, skip=skip,
            knee_range=knee_range, output=output, stats_file=stats_file, force=force,
            sweep=sweep, speeds=_speeds(wind_speeds) if sweep else None, seeds=seeds,
            turbulence=turbulence, jobs=jobs, scheduler=scheduler, model_fst=model_fst,
            openfast=openfast_exe, turbsim=turbsim_exe, rundir=rundir, init_lin=init_lin,
            shown=progress_for(quiet),
            default_dt=click.get_current_context().get_parameter_source("dt").name == "DEFAULT")
    case = load_case(case_file)
    structure = Structure(tower_base_height=tower_base_height, rna_mass=rna_mass,
                          tower_mass=tower_mass, tower_cm_height=tower_cm_height)
    model = FowtModel.from_case(case, actuator_bandwidth=actuator_bandwidth,
                                structure=structure, quadratic_damping=quadratic_damping)
    if wind is None and not sweep:
        raise InputError("give --wind (or --sweep)")
    wave_spec = parse_waves(waves)
    excitation = None
    if wave_spec.kind in ("regular", "jonswap"):
        if wamit is None:
            raise InputError(f"--waves {waves} needs --wamit FILE.3 (WAMIT first-order "
                             f"excitation)")
        excitation = read_wamit_excitation(wamit, ulen=wamit_ulen)
    paths = [*discon, *compare]
    for p in paths:
        read_flight_discon(p)
    taken: set = set()
    labels = [_label(p, taken) for p in paths]
    if sweep:
        write_sweep(model, dict(zip(labels, paths)), _speeds(wind_speeds), range(1, seeds + 1),
               turbulence=turbulence, waves=waves, excitation=excitation, duration=duration,
               dt=dt, skip=skip, jobs=jobs, knee_range=knee_range, output=output,
               force=force, plots=plots, scheduler=scheduler, shown=progress_for(quiet))
        return
    wind_spec = parse_wind(wind)
    several = len(paths) > 1
    for lab in labels:  # a run that stops early writes NAME.partial.csv: no overwrite either
        check_writable([_output_path(output, lab, partial, several)
                        for partial in (False, True)], force)
    if stats_file is not None:
        check_writable([stats_file], force)

    inputs = flight_inputs(model, wind_spec, wave_spec, duration=duration, dt=dt,
                           excitation=excitation)    # one wind and sea for every tuning

    def one(path):
        return run_simulation(model, path, wind_spec, wave_spec, duration=duration, dt=dt,
                              excitation=excitation, phi_offset=math.radians(phi0),
                              inputs=inputs)

    import os

    with ThreadPoolExecutor(max_workers=max(1, min(len(paths), os.cpu_count() or 1))) as pool:
        results = list(pool.map(one, paths))
    failed = False
    complete = {}
    lines, writes = [], []  # printed and written only once everything is computed
    if tower_base_height == 0.0 and rna_mass == 0.0 and tower_mass == 0.0:
        lines.append(("note: no tower/RNA data given: the tower-base moment is the thrust "
                      "moment Fa·h_t only (see --tower-base-height, --rna-mass, "
                      "--tower-mass)", True))
    for lab, path, res in zip(labels, paths, results):
        out = _output_path(output, lab, res.partial, several)
        if len(res.data):
            writes.append((res.data, out, force))
        status = "partial" if res.partial else "done"
        lines.append((f"{lab}: {status}, {len(res.data)} steps, wall {res.wall_time:.1f} s "
                      f"({res.settings['duration'] / max(res.wall_time, 1e-9):.0f}x real "
                      "time)" + (f" -> {out}" if len(res.data) else ""), False))
        for msg in res.messages:
            lines.append((f"{lab}: ROSCO: {msg}", True))
        if res.clipped:
            from ..findings import finding

            clipped = finding("cp_clipped", f"{res.clipped} aerodynamic evaluations outside "
                              "the Cp surface were clipped to it")
            lines.append((f"{lab}: {clipped.severity}: {clipped.message}", True))
        if res.partial or res.error:
            failed = True
            lines.append((f"{lab}: error: {res.error}", True))
        elif len(res.data) > 1:
            complete[lab] = res.data
    table = None
    if complete and labels[0] in complete:
        table = comparison_table(complete, skip=skip, knee_range=knee_range)
    for data, out, overwrite in writes:
        _write_series(data, out, overwrite)
    result(written=[out for _, out, _ in writes],
           runs=[{"label": lab, "discon": str(path), "status": "partial" if res.partial
                  else "done", "steps": len(res.data), "error": res.error or None,
                  "messages": list(res.messages)}
                 for lab, path, res in zip(labels, paths, results)])
    for text, to_err in lines:
        click.echo(text, err=to_err)
    if table is not None:
        import pandas as pd

        with pd.option_context("display.width", 200, "display.max_columns", 50,
                               "display.float_format", lambda x: f"{x:.4g}"):
            click.echo(table.to_string())
        result(stats=table_records(table),
               statistics_window=table_window(table, labels[0]))
        if stats_file is not None:
            write_atomic(stats_file, table.to_csv(float_format="%.9g"))
            wrote([stats_file])
    if failed:
        sys.exit(EXIT_PARTIAL)


def _speeds(text):
    from ..inputs.ranges import parse_wind_speeds

    return [float(v) for v in parse_wind_speeds(text, "--wind-speeds")]


__all__ = ["simulate", "EXIT_BAD_INPUT"]
