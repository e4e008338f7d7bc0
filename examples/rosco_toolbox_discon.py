"""Write the DISCON.IN ROSCO's own toolbox (``rosco.toolbox``, the ``rosco`` package) tunes
from a ROSCO tuning YAML and the OpenFAST model it names: the baseline fowt-tune's
tunings are compared with.

Usage::

    python examples/rosco_toolbox_discon.py [X_ROSCO.yaml] --output DISCON.IN \\
        [--set controller_params.Fl_Mode=2 ...] [--compare OURS.IN [--rtol 1e-3]]

Default X_ROSCO.yaml: the IEA-15-240-RWT-UMaineSemi_ROSCO.yaml installed with the ``rosco``
wheel. ``--set`` changes one YAML value before tuning (a number, or text). The Cp file is
named by its path relative to the written DISCON.IN, as ROSCO resolves PerfFileName. With
``--compare``, prints the parameters ROSCO would read differently from the two files
(:func:`fowt_tune.rosco.diff.diff_discon`, relative tolerance ``--rtol``: ROSCO's toolbox
writes 4-6 significant digits).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
from pathlib import Path


def umaine_semi_yaml() -> Path:
    """The IEA-15 UMaineSemi ROSCO tuning YAML installed with the ``rosco`` wheel.

    Returns
    -------
    Path
        ``.../Examples/Test_Cases/IEA-15-240-RWT/IEA-15-240-RWT-UMaineSemi/
        IEA-15-240-RWT-UMaineSemi_ROSCO.yaml`` under the rosco wheel's site-packages.
    """
    import importlib.util

    spec = importlib.util.find_spec("rosco")
    if spec is None or spec.origin is None:
        raise SystemExit("error: the rosco package is not installed (pip install rosco)")
    root = Path(spec.origin).resolve().parents[1]
    return (root / "Examples" / "Test_Cases" / "IEA-15-240-RWT" / "IEA-15-240-RWT-UMaineSemi"
            / "IEA-15-240-RWT-UMaineSemi_ROSCO.yaml")


def toolbox_discon(tuning_yaml: Path, output: Path, changes=()) -> Path:
    """Tune with ROSCO's toolbox (``tune_controller``) and write its DISCON.IN.

    Parameters
    ----------
    tuning_yaml : Path
    output : Path
    changes : iterable of (dotted key, value)
        Set before tuning (e.g. ``("controller_params.Fl_Mode", 2)``).

    Returns
    -------
    Path
        ``output``.
    """
    from rosco.toolbox import controller as ROSCO_controller
    from rosco.toolbox import turbine as ROSCO_turbine
    from rosco.toolbox.inputs.validation import load_rosco_yaml
    from rosco.toolbox.utilities import write_DISCON

    tuning_yaml = Path(tuning_yaml).resolve()
    output = Path(output).resolve()
    with contextlib.redirect_stdout(io.StringIO()):
        inps = load_rosco_yaml(str(tuning_yaml))
        for key, value in changes:
            section, name = key.split(".", 1)
            inps[section][name] = value
        path_params = inps["path_params"]
        turbine = ROSCO_turbine.Turbine(inps["turbine_params"])
        controller = ROSCO_controller.Controller(inps["controller_params"])
        cp_file = os.path.join(tuning_yaml.parent, path_params["rotor_performance_filename"])
        turbine.load_from_fast(path_params["FAST_InputFile"],
                               os.path.join(tuning_yaml.parent, path_params["FAST_directory"]),
                               rot_source="txt", txt_filename=cp_file)
        controller.tune_controller(turbine)
        output.parent.mkdir(parents=True, exist_ok=True)
        write_DISCON(turbine, controller, param_file=str(output),
                     txt_filename=os.path.relpath(cp_file, output.parent))
    return output


def _value(text):
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("tuning_yaml", type=Path, nargs="?")
    parser.add_argument("-o", "--output", type=Path, required=True)
    parser.add_argument("--set", dest="changes", action="append", default=[],
                        metavar="SECTION.KEY=VALUE")
    parser.add_argument("--compare", type=Path, help="a DISCON.IN to compare with")
    parser.add_argument("--rtol", type=float, default=1e-3)
    args = parser.parse_args(argv)
    changes = []
    for item in args.changes:
        key, _, value = item.partition("=")
        changes.append((key, _value(value)))
    written = toolbox_discon(args.tuning_yaml or umaine_semi_yaml(), args.output, changes)
    print(f"wrote {written}")
    if args.compare:
        from fowt_tune.rosco.diff import diff_discon, format_differences

        differences = diff_discon(args.compare, written, rtol=args.rtol)
        print(f"{len(differences)} parameters differ (rtol {args.rtol:g}):")
        print(format_differences(differences, str(args.compare), "ROSCO toolbox"))


if __name__ == "__main__":
    main()
