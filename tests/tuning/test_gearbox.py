"""The gearbox ratio N_g is a change of variables: a geared turbine and its direct-drive
equivalent give the same closed loop (method.md §1)."""

from __future__ import annotations

import copy

import numpy as np

from tests.conftest import paper_matrix
import pytest

from fowt_tune.core.model import Gains
from fowt_tune.inputs.case import load_case
from fowt_tune.tuning.schedule import tune

from tests.inputs.case_files import (  # noqa: F401
    BASE_CASE, COMMENTS, DELETE, HEADER, HEADER_LINE, ROWS, assert_names, base_yaml_text,
    first_data_line, mutate, raises_input_error, table_text,
    write_case, write_case_text, write_table)



N_G = 97.0


def _geared_pair(tmp_path, **control):
    (tmp_path / "dd").mkdir()
    (tmp_path / "geared").mkdir()
    data = mutate(control=control)
    dd = tune(load_case(write_case(tmp_path / "dd", data)))
    data = copy.deepcopy(data)
    data["turbine"]["gearbox_ratio"] = N_G
    geared = tune(load_case(write_case(tmp_path / "geared", data)))
    return dd, geared


def _eigenvalues(result):
    f = result.frame
    gains = Gains(k_P=f["k_P"].to_numpy(), k_I=f["k_I"].to_numpy(),
                  k_beta=f["k_beta"].to_numpy(), k_tau_g=f["k_tau_g"].to_numpy())
    lam = np.linalg.eigvals(paper_matrix(result.plant, gains))
    return np.sort_complex(lam)


@pytest.mark.parametrize("strategy", ["zeta", "coupled", "rosco"])
def test_gearbox_ratio_is_a_change_of_variables(tmp_path, strategy):
    dd, geared = _geared_pair(tmp_path, m_tau_g=0.5, k_beta_strategy=strategy)
    a, b = dd.frame, geared.frame
    for col in ("k_P", "k_I", "k_tau_g", "k_tau_g_unlimited", "PC_GS_KP", "PC_GS_KI"):
        np.testing.assert_allclose(b[col], a[col] / N_G, rtol=1e-10, atol=0, err_msg=col)
    for col in ("k_beta", "Fl_Kp", "zeta0_plt", "zeta_plt_decoupled", "zeta_plt_coupled",
                "nu_plt_coupled", "zeta_rot_coupled", "nu_rot_coupled", "max_real_eig",
                "phi_nmpz_zero", "omega_nmpz_zero", "m_tau_g_min", "torque_comp_fraction"):
        np.testing.assert_allclose(b[col], a[col], rtol=1e-7, atol=1e-12, err_msg=col)
    np.testing.assert_array_equal(b["stable"], a["stable"])
    np.testing.assert_array_equal(b["omega_nmpz"], a["omega_nmpz"])
    lam_dd, lam_g = _eigenvalues(dd), _eigenvalues(geared)
    # coupled: k_beta comes from a bisection on the filtered loop's damping (to 1e-5), so the
    # change of variables holds to that solver's round-off, not to 1e-9
    np.testing.assert_allclose(lam_g, lam_dd, rtol=1e-9 if strategy != "coupled" else 1e-6,
                               atol=1e-12)


def test_gearbox_k_tau_g_formula(tmp_path):
    dd, geared = _geared_pair(tmp_path, m_tau_g=0.5)
    dTa_dV = np.array([float(r[4]) for r in ROWS])
    h_t = BASE_CASE["turbine"]["hub_height"]
    np.testing.assert_allclose(geared.frame["k_tau_g"], -0.5 * h_t / N_G * dTa_dV,
                               rtol=1e-14)
    np.testing.assert_allclose(dd.frame["k_tau_g"], -0.5 * h_t * dTa_dV, rtol=1e-14)


def test_gearbox_equivalence_is_not_vacuous(tmp_path):
    """Reading J_r as an HSS inertia (J_r/N_g²) would change the eigenvalues: the
    comparison above really depends on the convention."""
    import dataclasses

    (tmp_path / "dd").mkdir()
    case = load_case(write_case(tmp_path / "dd"))
    dd = tune(case)
    # built directly: load_case refuses a rotor inertia N_g^2 too small for the rotor
    # (docs/limits.md), which is the point of this convention
    turbine = dataclasses.replace(case.turbine, gearbox_ratio=N_G,
                                  rotor_inertia=case.turbine.rotor_inertia / N_G**2)
    wrong = tune(dataclasses.replace(case, turbine=turbine))
    assert not np.allclose(_eigenvalues(wrong), _eigenvalues(dd), rtol=1e-3)


def test_an_hss_inertia_is_refused_naming_the_gearbox(tmp_path):
    (tmp_path / "wrong").mkdir()
    data = copy.deepcopy(BASE_CASE)
    data["turbine"]["gearbox_ratio"] = N_G
    data["turbine"]["rotor_inertia"] = BASE_CASE["turbine"]["rotor_inertia"] / N_G**2
    message = str(raises_input_error(lambda: load_case(write_case(tmp_path / "wrong", data))))
    assert "turbine.rotor_inertia" in message and "HSS" in message and f"gearbox_ratio^2 = {N_G ** 2:g}" in message
