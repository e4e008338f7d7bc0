"""``fowt-tune simulate --engine openfast``: parse-and-print side (the work is in
:mod:`fowt_tune.simulate.openfast_runs`)."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from .common import EXIT_CHECK_FAILED, result, wrote
from .progress import Progress, flight_line


def simulate_openfast(*, case_file, paths, labels_of, wind, waves, duration, dt, dt_out, phi0,
                      skip, knee_range, output, stats_file, force, sweep, speeds, seeds,
                      turbulence, jobs, scheduler, model_fst, openfast, turbsim, rundir,
                      default_dt, init_lin=(), shown=None):
    """Fly DISCON.IN files in an OpenFAST model and print the statistics table.

    Parameters
    ----------
    case_file : Path
        fowt-tune case (steady initial state of each flight).
    paths : list of Path
        DISCON.IN files; the first is the reference.
    labels_of : callable
        ``(path, taken) -> label``.
    wind, waves : str
        ``--wind`` / ``--waves``.
    duration, dt : float
        [s]; dt is the model's own when ``default_dt``.
    dt_out : float or None
        [s]
    phi0 : float
        [deg]
    skip : float
        [s]
    knee_range : float or None
        [N·m]
    output, stats_file : Path
    force, sweep : bool
    speeds : list of float or None
        Sweep wind speeds. [m/s]
    seeds : int
    turbulence : str
    jobs : int or None
    scheduler : str or None
    model_fst, openfast, turbsim, rundir : Path or None
    default_dt : bool
        True when --dt was not given.
    init_lin : tuple of Path
        Linearization files giving the initial state (else the case's steady point).
    shown : Progress, optional
        The command's progress (a bar and a line per finished flight).
    """
    from ..inputs.case import load_case
    from ..inputs.errors import InputError
    from ..outputs.files import check_writable, write_atomic
    from ..simulate.environment import parse_waves
    from ..simulate.openfast_deck import parse_openfast_wind as parse_wind
    from ..simulate.openfast import find_openfast
    from ..simulate.openfast_deck import rosco_example_model
    from ..simulate.openfast_runs import FlightSetup, fly_tunings
    from ..simulate.openfast_runs import sweep as run_sweep
    from ..simulate.stats import comparison_table, table_records, table_window

    shown = shown or Progress(False)
    find_openfast(openfast)
    load_case(case_file)                                   # bad case: error before any run
    model = Path(model_fst) if model_fst is not None else rosco_example_model()
    if not model.is_file():
        raise InputError("OpenFAST model not found", path=model)
    for p in paths:
        if not p.is_file():
            raise InputError("DISCON.IN not found", path=p)
    taken: set = set()
    labels = [labels_of(p, taken) for p in paths]
    tunings = dict(zip(labels, paths))
    parse_waves(waves)
    root = Path(rundir) if rundir is not None else output.with_name(output.stem + "_runs")
    setup = FlightSetup(model=str(model.resolve()), case=str(Path(case_file).resolve()),
                        duration=float(duration), dt=None if default_dt else float(dt),
                        dt_out=dt_out, phi0=float(phi0),
                        openfast=str(openfast) if openfast else None,
                        turbsim=str(turbsim) if turbsim else None,
                        init_lin=tuple(str(Path(p).resolve()) for p in init_lin))
    if init_lin:
        from ..simulate.openfast_deck import initial_state_from_lin

        initial_state_from_lin(setup.init_lin)             # bad file: error before any run
    if sweep:
        from .sweep_output import write_sweep
        from ..simulate.environment import parse_wind as _pw

        _pw(f"kaimal:{speeds[0]:g},{turbulence}")
        check_writable([output], force)
        n = len(speeds) * seeds * len(tunings)
        with shown.bar(n, f"{n} OpenFAST flights of {duration:g} s") as advance:
            table = run_sweep(setup, tunings, speeds, range(1, seeds + 1),
                              turbulence=turbulence, waves_text=waves, root=root, skip=skip,
                              knee_range=knee_range, scheduler=scheduler, workers=jobs,
                              progress=lambda r: (shown.line(flight_line(r, "OpenFAST")),
                                                  advance(1)))
        click.echo(f"run folders in {root}")
        write_sweep(None, tunings, speeds, range(1, seeds + 1), turbulence=turbulence, waves=waves,
               excitation=None, duration=duration, dt=dt, skip=skip, jobs=jobs,
               knee_range=knee_range, output=output, force=True, plots=False, table=table)
        return
    if wind is None:
        raise InputError("give --wind (or --sweep)")
    parse_wind(wind)
    several = len(paths) > 1
    outs = {lab: output.with_name(output.stem + (f"_{lab}" if several else "") + output.suffix)
            for lab in labels}
    check_writable(list(outs.values()) + ([stats_file] if stats_file else []), force)
    label = f"{len(tunings)} OpenFAST flights of {duration:g} s"
    with shown.bar(len(tunings), label) as advance:
        results = fly_tunings(setup, tunings, wind=wind, waves=waves, root=root,
                              scheduler=scheduler, workers=jobs,
                              progress=lambda r: (shown.line(flight_line(r, "OpenFAST")),
                                                  advance(1)))
    complete, failed = {}, False
    for lab, r in results.items():
        if not r.ok:
            failed = True
            click.echo(f"{lab}: error: {r.error}", err=True)
            continue
        data = r.value["data"]
        _write(_table_columns(data), outs[lab])
        click.echo(f"{lab}: done, {len(data)} rows, OpenFAST wall {r.value['wall_time']:.1f} s "
                   f"({duration / max(r.value['wall_time'], 1e-9):.2f}x real time), run folder "
                   f"{r.value['folder']} -> {outs[lab]}")
        complete[lab] = data
    if complete and labels[0] in complete:
        import pandas as pd

        table = comparison_table(complete, skip=skip, knee_range=knee_range)
        result(stats=table_records(table),
               statistics_window=table_window(table, labels[0]))
        with pd.option_context("display.width", 200, "display.max_columns", 50,
                               "display.float_format", lambda x: f"{x:.4g}"):
            click.echo(table.to_string())
        if stats_file is not None:
            write_atomic(stats_file, table.to_csv(float_format="%.9g"))
            wrote([stats_file])
    if failed:
        sys.exit(EXIT_CHECK_FAILED)


def _table_columns(data):
    """SI channels and their OpenFAST sources (all channels stay in the run's .outb)."""
    from ..readers.openfast_output import CHANNELS

    keep = ["time"] + [si for _, si, _ in CHANNELS.values()] + list(CHANNELS)
    return data[[c for c in dict.fromkeys(keep) if c in data.columns]]


def _write(data, path: Path) -> None:
    from ..outputs.files import write_atomic

    if path.suffix.lower() == ".parquet":
        path.parent.mkdir(parents=True, exist_ok=True)
        data.to_parquet(path, index=False)
    else:
        write_atomic(path, data.to_csv(index=False, float_format="%.9g"))
