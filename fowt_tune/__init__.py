"""fowt-tune: blade-pitch controller tuning for floating offshore wind turbines.

The package turns turbine/platform parameters and linearized aerodynamic sensitivities into
a per-operating-point gain schedule (speed PI, torque and pitch compensation of the platform
pitch rate), analyses the coupled closed loop (modes, stability, non-minimum-phase zeros)
and writes tuning files for NREL's ROSCO controller.
"""

from ._version import __version__  # noqa: F401
