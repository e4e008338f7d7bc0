"""What every fowt-tune command shares: exit codes, the user-error wrapper, option sets."""

from __future__ import annotations

import functools
import sys

import click

EXIT_OK, EXIT_CHECK_FAILED, EXIT_BAD_INPUT = 0, 1, 2


def user_errors(func):
    """Turn InputError (and unreadable-file errors) into 'error: ...' and exit code 2."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        from ..inputs.errors import InputError

        try:
            return func(*args, **kwargs)
        except InputError as exc:
            click.echo(f"error: {exc}", err=True)
            sys.exit(EXIT_BAD_INPUT)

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
