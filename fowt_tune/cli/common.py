"""What every fowt-tune command shares: exit codes, the user-error wrapper, option sets."""

from __future__ import annotations

import functools
import sys

import click

EXIT_OK, EXIT_CHECK_FAILED, EXIT_BAD_INPUT, EXIT_BUG = 0, 1, 2, 3

#: The line that follows the traceback of an unexpected exception.
BUG_LINE = "this is a bug in fowt-tune, please report it with the command and inputs"


def _os_error_line(exc: OSError) -> str:
    """One line for a file-system failure: the file, then what the system said."""
    where = exc.filename if exc.filename is not None else ""
    text = exc.strerror or str(exc)
    return f"error: {where}: {text}" if where else f"error: {text}"


def user_errors(func):
    """The one error boundary of every command.

    InputError and file-system failures (a full disk, a read-only folder: OSError) become
    one ``error: ...`` line and exit code 2. Any other exception is a bug in fowt-tune: its
    traceback is printed, then :data:`BUG_LINE`, and the exit code is 3. Exit codes 0/1 of
    the command itself, click's own usage errors (2) and Ctrl-C (130) pass through.
    """

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        from ..inputs.errors import InputError

        json_errors = kwargs.get("fmt") == "json"

        def bad_input(line):
            if json_errors:  # stdout still carries one JSON document
                click.echo(_error_document(func.__name__, line[len("error: "):]))
            click.echo(line, err=True)
            sys.exit(EXIT_BAD_INPUT)

        try:
            return func(*args, **kwargs)
        except InputError as exc:
            bad_input(f"error: {' '.join(str(exc).splitlines())}")
        except OSError as exc:
            bad_input(_os_error_line(exc))
        except MemoryError:
            bad_input("error: out of memory (see docs/limits.md for the size limits)")
        except (click.exceptions.Exit, click.ClickException, click.Abort, KeyboardInterrupt,
                SystemExit):
            raise
        except RuntimeError as exc:
            loop = _symlink_loop(exc)
            if loop is None:
                _report_bug()
            bad_input(f"error: {loop}: a symbolic link that points back at itself (a "
                      "symlink loop)")
        except Exception:  # noqa: BLE001 - the one place that reports bugs
            _report_bug()

    return wrapper


#: Commands whose JSON follows docs/findings-schema.json.
_GATE_COMMANDS = ("check", "schedule", "batch")


def _error_document(command: str, message: str) -> str:
    """The one JSON document of ``--format json`` when the input is unusable (exit 2)."""
    if command in _GATE_COMMANDS:  # docs/findings-schema.json's error_report
        from ..findings import SCHEMA_VERSION

        data = {"schema_version": SCHEMA_VERSION, "command": command, "ok": False,
                "exit_code": EXIT_BAD_INPUT, "error": message}
    else:
        data = {"command": command, "written": [], "exit_code": EXIT_BAD_INPUT, "ok": False,
                "error": message}
    return dumps(data)


def _symlink_loop(exc: RuntimeError):
    """The path of pathlib's ``Symlink loop from '...'`` (Python < 3.13; later versions
    raise OSError ELOOP, reported as any OSError), else None."""
    text = str(exc)
    prefix = "Symlink loop from "
    return text[len(prefix):].strip("'\"") if text.startswith(prefix) else None


def _report_bug():
    """Print the current exception's traceback and :data:`BUG_LINE`; exit 3."""
    import traceback

    traceback.print_exc()
    click.echo(BUG_LINE, err=True)
    sys.exit(EXIT_BUG)


#: The control options of `schedule` (:func:`control_overrides`, --zeta-plt-floor,
#: --overspeed-limit) and their case fields.
CONTROL_FLAGS = {"k_beta_strategy": "--strategy", "zeta_plt": "--zeta-plt",
                 "zeta_rot": "--zeta-rot", "nu_rot": "--nu-rot", "speed_pi": "--speed-pi",
                 "m_tau_g": "--m-tau-g", "k_beta": "--k-beta",
                 "zeta_plt_floor": "--zeta-plt-floor", "overspeed_limit": "--overspeed-limit"}


def load_case_with_flags(case_file, overrides: dict):
    """The case with the control options given on the command line; an option's bad value
    is named by the option (``--zeta-plt 25``), not by the case file's field.

    Parameters
    ----------
    case_file : Path
    overrides : dict
        :func:`control_overrides`' parameters (None: not given).

    Returns
    -------
    fowt_tune.inputs.case.Case

    Raises
    ------
    InputError
    """
    from ..inputs.case import load_case
    from ..inputs.errors import InputError
    from ..inputs.limits import OPTION_LIMITS, check_option

    given, flags = {}, {}
    for key, value in overrides.items():
        if value is None:
            continue
        flag = CONTROL_FLAGS[key]
        if flag in OPTION_LIMITS:
            check_option(flag, value)
        given[f"control.{key}"], flags[f"control.{key}"] = value, flag
    try:
        case = load_case(case_file, given)
    except InputError as exc:
        if exc.field in flags:
            raise InputError(f"{flags[exc.field]} {given[exc.field]}: {exc.message}") from None
        other = {f"control.{k}": f for k, f in CONTROL_FLAGS.items()}.get(exc.field or "")
        if other is not None and given:  # a field an option could have given
            raise InputError(f"{exc.message} (or give {other})", path=exc.path,
                             field=exc.field) from None
        raise
    _refuse_unused_flags(case, given)
    return case


def _refuse_unused_flags(case, given):
    """An option the case's strategy would silently ignore is a mistake, not a tuning."""
    from ..inputs.errors import InputError
    from ..tuning.schedule import uses_target_strategy

    strategy = case.control.k_beta_strategy
    if "control.k_beta" in given and strategy != "value":
        raise InputError(f"--k-beta {given['control.k_beta']:g}: only --strategy value uses "
                         f"it (the strategy here is '{strategy}', which sets k_beta itself); "
                         "add --strategy value")
    if "control.zeta_plt" in given and not uses_target_strategy(strategy):
        raise InputError(f"--zeta-plt {given['control.zeta_plt']:g}: strategy '{strategy}' "
                         "has no damping target (zeta, coupled and recommended aim at one); "
                         "give --strategy recommended, or leave --zeta-plt out")


def control_overrides(func):
    """The command-line options that override a case's control targets (schedule, plot)."""
    options = [
        click.option("--strategy", "k_beta_strategy",
                     type=click.Choice(["zeta", "coupled", "recommended", "rosco", "none",
                                        "value"]),
                     help="k_beta strategy (overrides control.k_beta_strategy)."),
        click.option("--zeta-plt", type=float, help="Target platform damping ratio [-]."),
        click.option("--zeta-rot", type=float, help="Rotor-loop damping ratio [-] (all "
                     "points)."),
        click.option("--nu-rot", type=float, help="Rotor-loop natural frequency [rad/s]."),
        click.option("--speed-pi", type=click.Choice(["paper", "filtered"]),
                     help="Speed PI law (overrides control.speed_pi): filtered places its "
                     "roots on ROSCO's filtered rotor loop."),
        click.option("--m-tau-g", type=float, help="Torque-compensation fraction in [0, 1] "
                     "[-]."),
        click.option("--k-beta", type=float, help="k_beta for --strategy value [s]."),
    ]
    for option in reversed(options):
        func = option(func)
    return func


def zeta_plt_floor_option(func):
    """``--zeta-plt-floor`` (schedule, check, batch): control.zeta_plt_floor for the case."""
    return click.option("--zeta-plt-floor", "zeta_plt_floor", type=float, default=None,
                        help="Floor on the coupled platform damping ratio at every "
                        "above-rated point [-] (control.zeta_plt_floor): below it the gate "
                        "reports an error, whatever the strategy and target (without it: a "
                        "warning below 0.05).")(func)



def overspeed_limit_option(func):
    """``--overspeed-limit`` (schedule, check, batch): control.overspeed_limit for the case."""
    return click.option("--overspeed-limit", "overspeed_limit", type=float, default=None,
                        help="Limit of the predicted maximum rotor speed over 600 s at every "
                        "above-rated point, a fraction of rated [-] (control.overspeed_limit, "
                        "default 1.2): above it the gate reports overspeed, an error (cases "
                        "with a full-order plant_model:).")(func)

# --------------------------------------------------------------------------- one grammar
# Every command: -o/--outdir for a folder, --output FILE for a file, --plots to draw,
# -q/--quiet, --format, --force for any overwrite, SI options (a degree option ends in -deg).
# Old spellings stay for one release as hidden aliases (they work, --help does not show them);
# tests/cli/test_grammar.py walks every command and checks all of this.


class GrammarOption(click.Option):
    """A click option with old spellings that still work but are not shown in --help.

    Parameters
    ----------
    param_decls : list of str
        The option's names (and its parameter name), as for :class:`click.Option`.
    aliases : sequence of str
        Old spellings (e.g. ``"--amplitude"``): accepted, hidden from --help.
    **kwargs
        As for :class:`click.Option`.
    """

    def __init__(self, param_decls=None, aliases=(), **kwargs):
        self.aliases = tuple(aliases)
        super().__init__(list(param_decls or ()) + list(self.aliases), **kwargs)

    def get_help_record(self, ctx):
        saved = self.opts, self.secondary_opts
        self.opts = [o for o in self.opts if o not in self.aliases]
        self.secondary_opts = [o for o in self.secondary_opts if o not in self.aliases]
        try:
            return super().get_help_record(ctx)
        finally:
            self.opts, self.secondary_opts = saved


def option(*param_decls, aliases=(), **kwargs):
    """``click.option`` with hidden old spellings (:class:`GrammarOption`)."""
    return click.option(*param_decls, cls=GrammarOption, aliases=aliases, **kwargs)


def output_file_option(help_text, *, required=False, name="output", aliases=("-o",)):
    """``--output FILE`` (the one spelling of a file a command writes; ``-o`` is hidden: it
    names the output folder, ``-o/--outdir``, everywhere else)."""
    from pathlib import Path

    return option("--output", name, aliases=aliases, required=required,
                  type=click.Path(dir_okay=False, writable=True, path_type=Path),
                  help=help_text)


def quiet_option(help_text="Print only the result and errors: no notes, warnings or "
                           "progress on stderr."):
    """``-q/--quiet``."""
    return click.option("-q", "--quiet", is_flag=True, help=help_text)


def format_option(formats=("text", "json")):
    """``--format text|json`` of a command without findings (those use gate_options)."""
    return click.option("--format", "fmt", type=click.Choice(list(formats)), default="text",
                        show_default=True,
                        help="Output: text, or json (one JSON document on stdout: the "
                             "command, exit code, files written and its result; the text "
                             "lines go to stderr).")


def force_option(help_text="Overwrite existing output files."):
    """``--force``."""
    return click.option("--force", is_flag=True, help=help_text)


class _Result:
    """What a command reports in ``--format json`` (set through :func:`result`)."""

    def __init__(self, command):
        self.data = {"command": command, "written": []}


_CURRENT = []


def result(**items):
    """Record part of the current command's JSON result (no-op outside ``--format json``).

    Parameters
    ----------
    **items
        Key -> JSON-able value; ``written`` (a list of paths) is appended to.
    """
    if not _CURRENT:
        return
    data = _CURRENT[-1].data
    for key, value in items.items():
        if key == "written":
            data["written"] += [str(p) for p in value]
        else:
            data[key] = value


def wrote(paths, *, prefix="wrote"):
    """Print ``wrote A, B`` and record the files in the JSON result.

    Parameters
    ----------
    paths : sequence of Path or str
        The files written.
    prefix : str
        The line's first word(s).
    """
    paths = list(paths)
    result(written=paths)
    if paths:
        click.echo(f"{prefix} {', '.join(str(p) for p in paths)}")


def grammar_output(command):
    """Give a command ``-q/--quiet`` and ``--format text|json`` behaviour.

    Text: as the command prints, with stderr silenced by ``--quiet``. JSON: stdout carries
    one JSON document (``command``, ``exit_code``, ``ok``, ``written`` and what the command
    recorded with :func:`result`); the text lines go to stderr (none with ``--quiet``).
    Apply below :func:`user_errors`, so error lines are printed after the streams are
    restored.
    """
    def wrap(func):
        @functools.wraps(func)
        def wrapper(*args, **kwargs):
            import contextlib
            import io

            fmt, quiet = kwargs.get("fmt", "text"), kwargs.get("quiet", False)
            real_stdout = sys.stdout
            sink = io.StringIO()
            out = contextlib.ExitStack()
            if fmt == "json":
                out.enter_context(contextlib.redirect_stdout(sink if quiet else sys.stderr))
            if quiet:
                out.enter_context(contextlib.redirect_stderr(sink))
            record = _Result(command)
            _CURRENT.append(record)
            code = 0
            try:
                with out:
                    func(*args, **kwargs)
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
                if code not in (EXIT_OK, EXIT_CHECK_FAILED):
                    raise
                raise_after = exc
            else:
                raise_after = None
            finally:
                _CURRENT.pop()
            if fmt == "json":

                real_stdout.write(dumps({**record.data, "exit_code": code,
                                         "ok": code == EXIT_OK}) + "\n")
                real_stdout.flush()
            if raise_after is not None:
                raise raise_after
        return wrapper
    return wrap


def dumps(data) -> str:
    """JSON text of a report (NaN written as null).

    Parameters
    ----------
    data : dict
        The report.

    Returns
    -------
    str
    """
    import json

    return json.dumps(_clean(data), indent=2)


def _clean(value):
    if isinstance(value, float) and value != value:
        return None
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    return value
