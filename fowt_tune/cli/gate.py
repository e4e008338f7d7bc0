"""The CI gate every command shares: --format, --strict, --allow, and how findings are shown.

Exit codes: 0 passes, 1 an error finding (or a warning with ``--strict``) that is not
``--allow``-ed, 2 unusable input. Severities and codes: docs/findings.md.
"""

from __future__ import annotations

import click

from .common import EXIT_CHECK_FAILED, EXIT_OK, dumps  # noqa: F401 (dumps: re-exported)


#: What each --format value prints.
FORMAT_HELP = {"text": "text", "json": "json (docs/findings-schema.json)",
               "github": "github (::error file=...,line=...:: annotations)",
               "parquet": "parquet (text, and OUTDIR/schedule.parquet beside schedule.csv)"}


def gate_options(formats=("text", "json", "github")):
    """``--format``, ``--strict`` and ``--allow CODE`` (repeatable) for a command."""
    shown = [FORMAT_HELP[f] for f in formats]
    help_text = "Output: " + ", ".join(shown[:-1]) + " or " + shown[-1] + "."

    def wrap(func):
        options = [
            click.option("--format", "fmt", type=click.Choice(list(formats)), default="text",
                         show_default=True, help=help_text),
            click.option("--strict", is_flag=True, help="Also fail (exit 1) on warnings."),
            click.option("--allow", "allow", multiple=True, metavar="CODE",
                         callback=_canonical_allow,
                         help="Accept a finding code on purpose (repeatable); it is still "
                              "reported but does not fail. Codes: docs/findings.md."),
        ]
        for option in reversed(options):
            func = option(func)
        return func
    return wrap


def _canonical_allow(ctx, param, value):
    """``--allow``'s codes with old hyphenated spellings replaced (findings.CODE_ALIASES)."""
    from ..findings import canonical_codes

    return tuple(canonical_codes(value))


def check_allow(allow):
    """Raise InputError for an --allow code that is not in the catalogue."""
    from ..findings import unknown_codes
    from ..inputs.errors import InputError

    bad = unknown_codes(allow)
    if bad:
        raise InputError(f"--allow: unknown finding code '{bad[0]}' (see docs/findings.md)")


def text_lines(findings, allow=(), indent="  ", lines=True) -> list:
    """One line per finding, most severe first (allowed ones marked); ``lines=False`` leaves
    out the DISCON.IN line numbers."""
    from ..findings import sort_findings

    from ..findings import canonical_codes

    allow = set(canonical_codes(allow))
    out = []
    for f in sort_findings(findings):
        where = f"line {f.line}: " if f.line and lines else ""
        mark = " (allowed)" if f.code in allow else ""
        out.append(f"{indent}{f.severity}{mark}: [{f.code}] {where}{f.message}")
    return out


def next_step(findings, outdir, *, strict, allow) -> str:
    """The line after the verdict of ``schedule``: what to read or run next.

    Parameters
    ----------
    findings : list of Finding
    outdir : Path
        The folder the files were written to.
    strict : bool
    allow : sequence of str

    Returns
    -------
    str
        On a pass: the report, the figures and the CI check; on a fail: the remedy
        (docs/findings.md) of the blocking code listed first in the catalogue (``unstable``
        before ``damping_below_target``) and the report.
    """
    from ..findings import CATALOGUE, blocking

    report = outdir / "report.md"
    order = {code: i for i, code in enumerate(CATALOGUE)}  # the catalogue's: causes first
    bad = sorted(blocking(findings, strict=strict, allow=allow), key=lambda f: order[f.code])
    if bad:
        return (f"next: fix [{bad[0].code}]: {CATALOGUE[bad[0].code].remedy}; "
                f"{report} says where and why")
    return (f"next: read {report}; figures: fowt-tune plot {outdir}; "
            f"in CI: fowt-tune check {outdir / 'DISCON.IN'}")


def verdict_line(findings, *, strict, allow) -> str:
    """'FAIL: 2 error(s), 1 warning(s)' or 'pass: ...'."""
    from ..findings import blocking, counts, failed

    n = counts(findings)
    bad = failed(findings, strict=strict, allow=allow)
    word = "FAIL" if bad else "pass"
    if bad and strict and not failed(findings, allow=allow):
        word += " (--strict: warnings fail)"
    text = f"{word}: {n['error']} error(s), {n['warning']} warning(s), {n['note']} note(s)"
    if bad:
        codes = sorted({f.code for f in blocking(findings, strict=strict, allow=allow)})
        text += f"; failing codes: {', '.join(codes)} (accept on purpose with --allow CODE)"
    return text


def exit_code(findings, *, strict, allow) -> int:
    """EXIT_CHECK_FAILED when the findings fail the gate, else EXIT_OK."""
    from ..findings import failed

    return EXIT_CHECK_FAILED if failed(findings, strict=strict, allow=allow) else EXIT_OK


