"""The console script ``fowt-tune`` (and ``python -m fowt_tune``): Ctrl-C is exit code 130
from its first instruction, also while the command line's modules are still importing."""

from __future__ import annotations

import os
import sys


def run():
    """Run the command line (:func:`fowt_tune.cli.main.run`); Ctrl-C at any moment prints one
    line and ends the process with exit code 130 (128 + SIGINT, as a shell reports it)."""
    try:
        from .main import run as command_line

        command_line()
    except KeyboardInterrupt:
        try:
            sys.stderr.write("interrupted (Ctrl-C): nothing half-written was left\n")
            sys.stderr.flush()
        except (OSError, ValueError):
            pass
        os._exit(130)
