"""fowt-tune: blade-pitch controller tuning for floating offshore wind turbines.

The package turns turbine/platform parameters and linearized aerodynamic sensitivities into
a per-operating-point gain schedule (speed PI, torque and pitch compensation of the platform
pitch rate), analyses the coupled closed loop (modes, stability, non-minimum-phase zeros)
and writes tuning files for NREL's ROSCO controller.

Public API (docs/api.md), imported on first use so that ``import fowt_tune`` stays light::

    import fowt_tune as ft
    res = ft.tune(ft.load_case("case.yaml"))
    ft.write_tuning(res, "out/")

Layers (docs/architecture.md): core <- aero <- inputs <- tuning <- rosco <- outputs <-
simulate <- cli; each imports only the layers below it.
"""

from ._version import __version__

__all__ = ["load_case", "tune", "TuningResult", "write_tuning", "check_discon", "__version__"]

#: Where each public name lives.
_API = {
    "load_case": "fowt_tune.inputs.case",
    "tune": "fowt_tune.tuning.schedule",
    "TuningResult": "fowt_tune.tuning.schedule",
    "write_tuning": "fowt_tune.outputs.files",
    "check_discon": "fowt_tune.rosco.check",
}


def __getattr__(name):
    if name in _API:
        import importlib

        value = getattr(importlib.import_module(_API[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'fowt_tune' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_API))
