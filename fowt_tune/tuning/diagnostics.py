"""Findings as data: collected by the analysis, shown by the CLI and the report.

:class:`Diagnostic` is :class:`fowt_tune.findings.Finding` (one type, one catalogue of codes);
the name stays for the code that builds schedule diagnostics.
"""

from __future__ import annotations

import numpy as np

from ..findings import Finding

#: The one finding type (fowt_tune.findings); kept under its former name.
Diagnostic = Finding


def format_speeds(wind_speeds) -> str:
    """'11, 12, 13 m/s' for a list of wind speeds."""
    values = [f"{w:g}" for w in np.atleast_1d(wind_speeds)]
    return ", ".join(values) + " m/s"
