"""Write the DISCON.IN that ROSCO's own toolbox tunes from a ROSCO tuning YAML (evidence for
issue 14, item 2: what a DISCON.IN "as ROSCO would write it" contains).

Usage::

    python tools/rosco_toolbox_discon.py [TUNING_YAML] -o OUT_DISCON.IN [--compare OURS.IN]

With ``--compare``, prints the parameters ROSCO would read differently from the two files
(:func:`fowt_tune.rosco.diff.diff_discon`, relative tolerance ``--rtol``, default 1e-3: ROSCO's
toolbox writes 4-6 significant digits).

Default TUNING_YAML: the IEA-15-240-RWT-UMaineSemi_ROSCO.yaml installed with the ``rosco``
wheel (located with importlib). Needs the ``rosco`` package (test dependency).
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


def write_toolbox_discon(tuning_yaml, discon_path) -> Path:
    """Tune with ROSCO's toolbox (``Controller.tune_controller``) and write its DISCON.IN.

    Parameters
    ----------
    tuning_yaml : str or Path
        A ROSCO tuning YAML (path_params, turbine_params, controller_params).
    discon_path : str or Path
        Where to write the DISCON.IN (its Cp file is named as ROSCO's toolbox names it).

    Returns
    -------
    Path
        ``discon_path``.
    """
    from rosco.toolbox import controller as ROSCO_controller
    from rosco.toolbox import turbine as ROSCO_turbine
    from rosco.toolbox.inputs.validation import load_rosco_yaml
    from rosco.toolbox.utilities import write_DISCON

    tuning_yaml = Path(tuning_yaml).resolve()
    discon_path = Path(discon_path).resolve()
    yaml_dir = tuning_yaml.parent
    with contextlib.redirect_stdout(io.StringIO()):
        inps = load_rosco_yaml(str(tuning_yaml))
        path_params = inps["path_params"]
        turbine = ROSCO_turbine.Turbine(inps["turbine_params"])
        controller = ROSCO_controller.Controller(inps["controller_params"])
        cp_file = os.path.join(yaml_dir, path_params["rotor_performance_filename"])
        turbine.load_from_fast(path_params["FAST_InputFile"],
                               os.path.join(yaml_dir, path_params["FAST_directory"]),
                               rot_source="txt", txt_filename=cp_file)
        controller.tune_controller(turbine)
        write_DISCON(turbine, controller, param_file=str(discon_path),
                     txt_filename=os.path.relpath(cp_file, discon_path.parent))
    return discon_path


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("tuning_yaml", nargs="?", type=Path)
    parser.add_argument("-o", "--output", type=Path, required=True)
    parser.add_argument("--compare", type=Path, help="a DISCON.IN to compare with")
    parser.add_argument("--rtol", type=float, default=1e-3)
    args = parser.parse_args()
    print(write_toolbox_discon(args.tuning_yaml or umaine_semi_yaml(), args.output))
    if args.compare:
        from fowt_tune.rosco.diff import diff_discon, format_differences

        differences = diff_discon(args.compare, args.output, rtol=args.rtol)
        print(f"{len(differences)} parameters differ (rtol {args.rtol:g}):")
        print(format_differences(differences, str(args.compare), "ROSCO toolbox"))
