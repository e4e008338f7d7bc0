"""Warnings as data: collected by the analysis, shown by the CLI and the report."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Diagnostic:
    """One finding about a tuning.

    Attributes
    ----------
    code : str
        Stable identifier (e.g. ``phi_nmpz``, ``unstable``) for scripts and tests.
    severity : str
        ``warning`` (counts for ``--strict``) or ``info``.
    message : str
        One readable sentence or two.
    wind_speeds : tuple of float
        Operating points concerned. [m/s]
    """

    code: str
    severity: str
    message: str
    wind_speeds: tuple = ()

    def __str__(self) -> str:
        return f"{self.severity}: {self.message}"


def format_speeds(wind_speeds) -> str:
    """'11, 12, 13 m/s' for a list of wind speeds."""
    values = [f"{w:g}" for w in np.atleast_1d(wind_speeds)]
    return ", ".join(values) + " m/s"
