"""`check --case`: the gains read back from a written DISCON.IN give the same closed loop."""

import numpy as np
from click.testing import CliRunner

from fowt_tune.inputs.case import load_case
from fowt_tune.cli.main import main
from fowt_tune.readers.discon import read_discon
from fowt_tune.rosco.verify import verify_discon
from fowt_tune.outputs.files import tuning_files, write_outputs
from fowt_tune.tuning.schedule import tune

from tests.conftest import EXAMPLE_CASE


def test_gains_read_back_reproduce_the_schedule_analysis(tmp_path):
    case = load_case(EXAMPLE_CASE, {"control.m_tau_g": 0.3})
    result = tune(case)
    write_outputs(tuning_files(result, tmp_path, report=False))
    loop, findings = verify_discon(read_discon(tmp_path / "DISCON.IN"), case)
    ours = result.frame[result.frame.above_rated].reset_index(drop=True)
    for name in ("k_P", "k_I", "k_beta", "k_tau_g", "zeta_plt_coupled", "zeta_rot_coupled",
                 "omega_nmpz_zero"):
        # DISCON.IN numbers are rounded to 1e-12 (format_number): the loop to 1e-9
        np.testing.assert_allclose(loop[name], ours[name], rtol=1e-9, atol=1e-12,
                                   err_msg=name)
    np.testing.assert_array_equal(loop.stable, ours.stable)
    unstable = [f for f in findings if f.code == "unstable"]
    n = int((~ours.stable).sum())
    assert len(unstable) == (1 if n else 0)
    assert len(unstable[0].wind_speeds if unstable else ()) == n


def test_check_case_option_prints_the_closed_loop(tmp_path):
    result = tune(load_case(EXAMPLE_CASE, {"control.nu_rot": 0.05}))
    write_outputs(tuning_files(result, tmp_path, report=False))
    out = CliRunner().invoke(main, ["check", str(tmp_path / "DISCON.IN"), "--case",
                                    str(EXAMPLE_CASE), "--format", "json"])
    import json

    data = json.loads(out.stdout)
    # the slow PI (0.05 rad/s) is stable but overspeeds on the case's full-order plant
    assert out.exit_code == 1, out.output
    assert {f["code"] for f in data["findings"] if f["severity"] == "error"} == {"overspeed"}
    rows = data["closed_loop"]
    assert len(rows) == int(result.frame.above_rated.sum())
    assert all(r["stable"] for r in rows)
