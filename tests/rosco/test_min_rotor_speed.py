"""A cp-surface case with a minimum rotor speed (ROSCO VS_MinOMSpd > 0) writes its DISCON.IN
(issue 14 item 2): the steady tables start where that speed's TSR enters the Cp table."""

from __future__ import annotations

import shutil

import numpy as np
import yaml
from click.testing import CliRunner

from fowt_tune.cli.main import main
from fowt_tune.readers.cp_surface import read_cp_surface
from fowt_tune.readers.discon import read_discon
from tests.conftest import EXAMPLE_DIR


def test_minimum_rotor_speed_case_writes_its_tables(tmp_path):
    shutil.copy(EXAMPLE_DIR / "Cp_Ct_Cq.IEA15MW.txt", tmp_path)
    data = yaml.safe_load((EXAMPLE_DIR / "case_cp_surface.yaml").read_text())
    om_min = 0.523598775  # rad/s, ROSCO's IEA-15 vs_minspd
    data["cp_surface_options"] = {"wind_speeds": "5:25:1", "min_rotor_speed": om_min}
    (tmp_path / "case.yaml").write_text(yaml.safe_dump(data))
    # the file's content is tested here; the gate (unstable with this fast PI) on purpose
    result = CliRunner().invoke(main, ["schedule", str(tmp_path / "case.yaml"), "-o",
                                       str(tmp_path / "out"), "--allow", "unstable", "--allow", "damping_below_target"])
    assert result.exit_code == 0, result.output
    p = read_discon(tmp_path / "out" / "DISCON.IN").parameters
    n_g, radius = data["turbine"]["gearbox_ratio"], data["turbine"]["rotor_radius"]
    assert np.isclose(p["VS_MinOMSpd"].value, om_min * n_g, rtol=1e-12)
    tsr_max = read_cp_surface(tmp_path / "Cp_Ct_Cq.IEA15MW.txt", strict=True).tsr[-1]
    u = np.asarray(p["VS_FBP_U"].value)
    assert np.isclose(u[0], om_min * radius / tsr_max, rtol=1e-8)  # 4.368 m/s
    omega = np.asarray(p["VS_FBP_Omega"].value) / n_g
    assert np.isclose(omega[0], om_min, rtol=1e-9) and np.all(omega >= om_min * (1 - 1e-12))
