"""``fowt-tune batch``: run a design study and write summary.csv (and each variant's files)."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from .common import user_errors, zeta_plt_floor_option
from .progress import progress_for
from .gate import gate_options


#: Failing (and invalid) variants named one per line on stderr; the rest are counted.
LISTED = 10


@click.command("batch")
@click.argument("study_file", type=click.Path(dir_okay=False, path_type=Path))
@click.option("-o", "--outdir", required=True, type=click.Path(file_okay=False, path_type=Path),
              help="Output folder: summary.csv, report.md, manifest.json, one folder per "
                   "variant.")
@click.option("--analysis-only", is_flag=True, help="Write summary.csv only.")
@click.option("--no-schedules", is_flag=True, help="No schedule.csv per variant.")
@click.option("--require-stable", is_flag=True,
              help="List only variants stable at every above-rated point in summary.csv "
                   "(invalid or failed variants stay listed).")
@click.option("--sort-by", default=None, metavar="COLUMN",
              help="Sort summary.csv by this column (e.g. zeta_plt_coupled_min).")
@click.option("--ascending/--descending", default=False, show_default=True,
              help="Sort order for --sort-by.")
@click.option("--fail-fast", is_flag=True, help="Stop at the first failing variant.")
@zeta_plt_floor_option
@click.option("--force", is_flag=True,
              help="Write into an existing folder that is not a batch folder; overwrite "
                   "summary.csv.")
@click.option("-q", "--quiet", is_flag=True, help="No progress bar.")
@click.option("--screen", type=click.Choice(["real", "ideal"]), default="real",
              show_default=True,
              help="Loop of summary.csv's damping columns: 'real' = the loop ROSCO runs with "
                   "each variant's file (its filters), 'ideal' = the paper's unfiltered loop. "
                   "Each variant's gate (n_errors, n_warnings, codes) and its written files "
                   "always come from its tuning on the real loop, so 'ideal' costs as much.")
@click.option("--plots", is_flag=True,
              help="Also draw OUTDIR/study_damping.png (zeta_plt_coupled_min against the one "
                   "varied numeric field; needs matplotlib, the 'plots' extra) and link it "
                   "from report.md.")
@click.option("--report-format", "report_format", type=click.Choice(["md", "html"]),
              default="md", show_default=True,
              help="html: also write OUTDIR/report.html, report.md as one self-contained "
                   "page.")
@gate_options(formats=("text", "json"))
@user_errors
def batch(study_file, outdir, analysis_only, no_schedules, require_stable, sort_by, ascending,
          fail_fast, zeta_plt_floor, force, quiet, screen, plots, report_format, fmt, strict,
          allow):
    """Analyse every variant of STUDY_FILE and write OUTDIR/summary.csv and report.md.

    report.md (and report.html with --report-format html) ranks the variants listed in
    summary.csv (by zeta_plt_coupled_min unless --sort-by), counts those passing the gate
    and names the best one that passes.

    Each variant's DISCON.IN goes through the gate of `fowt-tune schedule` and `fowt-tune
    check --case` (same codes; summary.csv: n_errors, n_warnings, codes).
    Re-running skips variants whose inputs (hash in manifest.json) did not change.
    Exit codes: 0 done, 1 some variant failed (invalid, not written) or a variant listed in
    summary.csv fails the gate (an error not --allow-ed, or a warning with --strict),
    2 bad study or options.
    """
    from ..inputs.study import load_study
    from ..outputs.batch import (check_summary_target, folder_lock, is_study_folder,
                                 run_batch, stale_study_files)
    from ..tuning.batch import SUMMARY_COLUMNS
    from ..inputs.errors import InputError
    from ..outputs.files import write_outputs
    from ..outputs.tables import render_summary_csv
    from ..findings import blocking, failed
    from .gate import check_allow

    check_allow(allow)
    if plots:
        from ..outputs.plots import require_matplotlib

        require_matplotlib(docstrings=False)
    study = load_study(study_file)
    if zeta_plt_floor is not None:
        from ..inputs.case import with_overrides

        study.cases = [with_overrides(c, {"control.zeta_plt_floor": zeta_plt_floor})
                       for c in study.cases]
    if sort_by is not None and sort_by not in (["id", "case", *study.vary, *SUMMARY_COLUMNS]):
        raise InputError(f"--sort-by: unknown column '{sort_by}' (one of: "
                         f"{', '.join(SUMMARY_COLUMNS)})")
    summary_path = outdir / "summary.csv"
    check_summary_target(outdir, study.path, force)
    own_folder = is_study_folder(outdir, study.path)
    shown = progress_for(quiet)
    progress = ((lambda items, length: shown.items(items, length, "variants"))
                if shown.enabled else None)
    with folder_lock(outdir):
        try:
            result = run_batch(study, outdir, analysis_only=analysis_only,
                               schedules=not no_schedules, fail_fast=fail_fast, force=force,
                               progress=progress, screen=screen)
        except KeyboardInterrupt:
            click.echo("interrupted: manifest.json lists the variants completed so far", err=True)
            sys.exit(130)
        table = result.summary
        if require_stable:
            table = table[(table.status != "ok") | (table.n_unstable == 0)]
        if sort_by is not None:
            table = table.sort_values(sort_by, ascending=ascending, kind="stable")
        from ..outputs.study_report import gate_states, study_report

        files = {summary_path: render_summary_csv(table)}
        figure = None
        if plots:
            from ..outputs.study_figure import FIGURE_NAME, study_figure_png

            png = study_figure_png(table, study, gate_states(table, result.findings or {},
                                                             strict=strict, allow=allow))
            if png is not None:
                files[outdir / FIGURE_NAME] = png
                figure = FIGURE_NAME
            elif not quiet and fmt == "text":
                click.echo("note: --plots: no figure (it needs exactly one varied numeric "
                           "field and a variant with a value)", err=True)
        report_md = study_report(table, study, result.findings or {}, strict=strict,
                                 allow=allow, sort_by=sort_by, ascending=ascending,
                                 figure=figure, written=not analysis_only)
        files[outdir / "report.md"] = report_md
        if report_format == "html":
            from ..outputs.html import markdown_to_html

            files[outdir / "report.html"] = markdown_to_html(
                report_md, outdir, title=f"fowt-tune study report: {study.path.name}",
                images={figure: files[outdir / figure]} if figure else None)
        write_outputs(files, force=True)
        if own_folder:  # this study's report.html or figure of an earlier run, not rewritten
            for stale in stale_study_files(outdir, files):
                stale.unlink()
    labels = {v.id: v.label for v in study.variants}
    listed = [vid for vid in table.id if vid in (result.findings or {})]
    failing = [vid for vid in listed if failed(result.findings[vid], strict=strict, allow=allow)]
    if fmt == "json":
        from ..findings import SCHEMA_VERSION, report
        from .gate import dumps

        rows = table.set_index("id")
        values = {v.id: v.values for v in study.variants}
        variants = [{"id": vid, "label": labels.get(vid, vid),
                     "values": values.get(vid, {}), "status": rows.loc[vid, "status"],
                     **report(None, result.findings.get(vid, []), strict=strict, allow=allow,
                              command="batch")} for vid in table.id]
        for v in variants:
            del v["schema_version"], v["command"], v["strict"], v["allow"], v["file"]
            v["ok"] = bool(v["ok"]) and v["status"] == "ok"
        click.echo(dumps({"schema_version": SCHEMA_VERSION, "command": "batch",
                          "file": str(summary_path), "strict": strict, "allow": list(allow),
                          "ok": not failing and not result.failed, "variants": variants}))
    else:
        click.echo(f"{len(study.variants)} variants: {result.written} written, "
                   f"{result.skipped} unchanged, {result.failed} invalid or failed, "
                   f"{len(failing)} failing the gate; wrote "
                   f"{', '.join(str(p) for p in files)}")
        for vid in failing[:LISTED]:
            codes = sorted({f.code for f in blocking(result.findings[vid], strict=strict,
                                                     allow=allow)})
            click.echo(f"  {labels.get(vid, vid)} ({vid}): fails the gate "
                       f"({', '.join(codes)})", err=True)
        if len(failing) > LISTED:
            click.echo(f"  and {len(failing) - LISTED} more failing the gate (all in "
                       f"{outdir / 'report.md'})", err=True)
    if result.failed:
        invalid = result.summary[result.summary.status != "ok"]
        for _, row in invalid.head(LISTED).iterrows():
            click.echo(f"  {labels.get(row['id'], row['id'])} ({row['id']}): {row['error']}",
                       err=True)
        if len(invalid) > LISTED:
            click.echo(f"  and {len(invalid) - LISTED} more invalid or failed (all in "
                       f"{summary_path})", err=True)
    if result.failed or failing:
        sys.exit(1)
