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

        try:
            return func(*args, **kwargs)
        except InputError as exc:
            click.echo(f"error: {' '.join(str(exc).splitlines())}", err=True)
            sys.exit(EXIT_BAD_INPUT)
        except OSError as exc:
            click.echo(_os_error_line(exc), err=True)
            sys.exit(EXIT_BAD_INPUT)
        except MemoryError:
            click.echo("error: out of memory (see docs/limits.md for the size limits)",
                       err=True)
            sys.exit(EXIT_BAD_INPUT)
        except (click.exceptions.Exit, click.ClickException, click.Abort, KeyboardInterrupt,
                SystemExit):
            raise
        except Exception:  # noqa: BLE001 - the one place that reports bugs
            import traceback

            traceback.print_exc()
            click.echo(BUG_LINE, err=True)
            sys.exit(EXIT_BUG)

    return wrapper


def control_overrides(func):
    """The command-line options that override a case's control targets (schedule, plot)."""
    options = [
        click.option("--strategy", "k_beta_strategy",
                     type=click.Choice(["zeta", "coupled", "rosco", "none", "value"]),
                     help="k_beta strategy (overrides control.k_beta_strategy)."),
        click.option("--zeta-plt", type=float, help="Target platform damping ratio [-]."),
        click.option("--zeta-rot", type=float, help="Rotor-loop damping ratio [-] (all "
                     "points)."),
        click.option("--nu-rot", type=float, help="Rotor-loop natural frequency [rad/s]."),
        click.option("--m-tau-g", type=float, help="Torque-compensation fraction in [0, 1] "
                     "[-]."),
        click.option("--k-beta", type=float, help="k_beta for --strategy value [s]."),
    ]
    for option in reversed(options):
        func = option(func)
    return func
