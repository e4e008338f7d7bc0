"""The sweep table and its plots, shared by both simulate engines (CLI output only)."""

from __future__ import annotations

import math
import sys

import click

from .common import EXIT_CHECK_FAILED as EXIT_PARTIAL
from .common import wrote
from .progress import Progress

def write_sweep(model, tunings, speeds, seeds, *, turbulence, waves, excitation, duration, dt,
                skip, jobs, knee_range, output, force, plots, scheduler=None, table=None,
                shown=None):
    """Run the 2-DOF sweep (unless its ``table`` is given), write it and print its means.

    ``shown`` is the command's :class:`~.progress.Progress` (a bar over the runs).
    """
    import pandas as pd

    from ..outputs.files import check_writable, write_atomic
    from ..simulate.environment import parse_wind
    from ..simulate.run import sweep

    if table is None:
        parse_wind(f"kaimal:{speeds[0]:g},{turbulence}")   # validate the category early
        check_writable([output], force)
        n = len(speeds) * len(seeds) * len(tunings)
        with (shown or Progress(False)).bar(n, f"{n} simulations of {duration:g} s") as advance:
            table = sweep(model, tunings, speeds, seeds, turbulence=turbulence,
                          waves_text=waves, excitation=excitation, duration=duration, dt=dt,
                          skip=skip, jobs=jobs, knee_range=knee_range, progress=advance,
                          scheduler=scheduler)
    write_atomic(output, table.to_csv(index=False, float_format="%.9g"))
    wrote([output])
    failed = table[table.status != "ok"]
    for _, row in failed.iterrows():
        click.echo(f"{row.tuning} at {row.wind_speed:g} m/s seed {row.seed}: stopped: "
                   f"{row.error}", err=True)
    done = table[table.status == "ok"]
    if len(done):
        cols = ["phi_std", "tower_base_moment_std", "DEL", "power_mean", "pitch_std"]
        mean = done.groupby(["wind_speed", "tuning"])[cols].mean().unstack("tuning")
        scale = {"phi_std": 180 / math.pi, "tower_base_moment_std": 1e-6, "DEL": 1e-6,
                 "power_mean": 1e-6, "pitch_std": 180 / math.pi}
        for col in cols:
            mean[col] = mean[col] * scale[col]
        with pd.option_context("display.width", 200, "display.max_columns", 60,
                               "display.float_format", lambda x: f"{x:.4g}"):
            click.echo(f"mean over seeds, statistics over t = {skip:g} s to the end: "
                       "phi_std [deg], tower_base_moment_std [MN.m], DEL [MN.m], power_mean "
                       "[MW], pitch_std [deg]")
            click.echo(mean.to_string())
        if plots:
            from ..outputs.plots import require_matplotlib

            require_matplotlib(docstrings=False)
            for path in sweep_plots(done, output, cols, scale):
                wrote([path])
    if len(failed):
        sys.exit(EXIT_PARTIAL)


#: Axis label (with the unit after ``scale``) of each sweep statistic.
SWEEP_LABELS = {"phi_std": "platform pitch std φ_std [deg]",
                "tower_base_moment_std": "tower-base moment std [MN·m]",
                "DEL": "tower-base damage-equivalent load [MN·m]",
                "power_mean": "mean power [MW]", "pitch_std": "blade pitch std [deg]"}


def sweep_plots(done, output, cols, scale):
    from ..outputs.plots import figure_style, new_figure, save_figure

    paths = []
    with figure_style():
        fig = new_figure()  # one Agg figure reused, fixed margins (no tight_layout)
        for col in cols:
            fig.clear()
            fig.set_size_inches(6.0, 4.0)
            ax = fig.subplots()
            for label, part in done.groupby("tuning"):
                m = part.groupby("wind_speed")[col].mean() * scale[col]
                ax.plot(m.index, m.values, "o-", label=label)
            ax.set_xlabel("wind speed [m/s]")
            ax.set_ylabel(SWEEP_LABELS.get(col, col))
            ax.grid(True, alpha=0.3)
            ax.legend()
            fig.subplots_adjust(left=0.14, right=0.97, bottom=0.13, top=0.95)
            paths.append(save_figure(fig, output.with_name(f"{output.stem}_{col}.png")))
    return paths

