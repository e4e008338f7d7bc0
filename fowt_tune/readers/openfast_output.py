"""OpenFAST output files (``.outb`` binary, ``.out`` text), read with openfast-io's
``FAST_output_reader``, and the SI channels fowt-tune uses::

    time [s] = Time,  phi [rad] = PtfmPitch [deg],  rotor_speed [rad/s] = RotSpeed [rpm],
    pitch [rad] = BldPitch1 [deg],  power [W] = GenPwr [kW],
    tower_base_moment [N·m] = TwrBsMyt [kN·m],  thrust [N] = RotThrust [kN],
    gen_torque [N·m] = GenTq [kN·m],  wind [m/s] = Wind1VelX [m/s]
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..inputs.errors import InputError

__all__ = ["CHANNELS", "read_outb"]

#: OpenFAST channel -> (module outlist, SI channel name, scale to SI).
CHANNELS = {
    "PtfmPitch": ("ElastoDyn", "phi", math.pi / 180.0),
    "RotSpeed": ("ElastoDyn", "rotor_speed", math.pi / 30.0),
    "BldPitch1": ("ElastoDyn", "pitch", math.pi / 180.0),
    "GenPwr": ("ServoDyn", "power", 1e3),
    "TwrBsMyt": ("ElastoDyn", "tower_base_moment", 1e3),
    "RotThrust": ("ElastoDyn", "thrust", 1e3),
    "GenTq": ("ServoDyn", "gen_torque", 1e3),
    "Wind1VelX": ("InflowWind", "wind", 1.0),
}

def read_outb(path):
    """Read an OpenFAST ``.outb`` or ``.out`` (openfast-io) into SI channels (module docstring).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    pandas.DataFrame
        ``time`` and the SI channels of :data:`CHANNELS` that the file has, then every
        OpenFAST channel under its own name (OpenFAST units).

    Raises
    ------
    InputError
        When the file cannot be read or has no Time channel.
    """
    import pandas as pd
    from openfast_io.FAST_output_reader import FASTOutputFile

    path = Path(path)
    if not path.is_file():
        raise InputError("OpenFAST output not found", path=path)
    try:
        out = FASTOutputFile(str(path))
    except Exception as exc:  # noqa: BLE001 - a damaged file is reported, not raised
        raise InputError(f"cannot read the OpenFAST output: {type(exc).__name__}: {exc}",
                         path=path) from None
    names = list(out.info["attribute_names"])
    raw = pd.DataFrame(np.asarray(out.data, float), columns=names)
    if "Time" not in raw:
        raise InputError("no Time channel in the OpenFAST output", path=path)
    data = pd.DataFrame({"time": raw["Time"].to_numpy()})
    for name, (_, si, scale) in CHANNELS.items():
        if name in raw:
            data[si] = raw[name].to_numpy() * scale
    return pd.concat([data, raw], axis=1)
