"""DISCON.IN writer: complete file, round-trip of our gains, filters, template patching."""

from __future__ import annotations

import math
import shutil
import types
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fowt_tune.rosco.check import check_discon
from fowt_tune.core.convention import to_rosco
from fowt_tune.readers.discon import ROSCO_PARAMETERS, parse_discon, read_discon
from fowt_tune.rosco.writer import (FORMAT_RTOL, TEMPLATE_MARK, format_number, patch_template,
                                     perf_file_name, render_discon, template_header)
from fowt_tune.tuning.rosco_parameters import (OWNED_PARAMETERS, choose_fl_filters,
                                               fl_filter_response, owned_parameters,
                                               rosco_parameters, rosco_turbine_defaults)
from fowt_tune.inputs.errors import InputError

from tests.conftest import EXAMPLE_DIR as DATA
from tests.conftest import ROSCO_SHIPPED_DISCON as TEMPLATE

CP_SRC = DATA / "Cp_Ct_Cq.IEA15MW.txt"
# IEA-15 on VolturnUS-S, method.md §8
J_R, N_G, H_T, J_T, K_T, D_T = 3.12456e8, 1.0, 150.0, 5.634e10, 2.751e9, 0.0


def make_result(*, zeta_plt=0.25, zeta_rot=1.0, nu_rot=0.2, m_tau_g=0.5, k_beta=None,
                gearbox_ratio=N_G):
    """A stand-in TuningResult built from the OpenFAST sensitivities and method.md §4."""
    df = pd.read_csv(DATA / "openfast_linearization_sensitivities.csv", comment="#")
    a = gearbox_ratio / J_R
    a_r = a * df.dTa_dOmega / gearbox_ratio          # per generator speed
    b = a * df.dTa_dbeta
    f = pd.DataFrame({"wind_speed": df.wind_speed, "pitch": df.pitch})
    f["above_rated"] = df.wind_speed >= 11.0
    f["k_I"] = -nu_rot**2 / b
    f["k_P"] = -(a_r + 2 * zeta_rot * nu_rot) / b
    if k_beta is None:
        f["k_beta"] = ((D_T + H_T**2 * df.dFa_dV - 2 * math.sqrt(K_T * J_T) * zeta_plt)
                       / (H_T * df.dFa_dbeta))
    else:
        f["k_beta"] = float(k_beta)
    f["k_tau_g"] = -m_tau_g * H_T / gearbox_ratio * df.dTa_dV
    f["PC_GS_KP"], f["PC_GS_KI"], f["Fl_Kp"] = to_rosco(f.k_P, f.k_I, f.k_beta)
    f["nu_plt"] = math.sqrt(K_T / J_T)
    f["stable"] = df.wind_speed != 12.0
    f["phi_nmpz"] = (df.dTa_dOmega / df.dTa_dbeta) < (df.dFa_dOmega / df.dFa_dbeta)
    f["omega_nmpz"] = False
    turbine = types.SimpleNamespace(
        name="IEA-15-240-RWT", rotor_inertia=J_R, gearbox_ratio=gearbox_ratio, hub_height=150.0,
        rated_rotor_speed=0.79168, rated_power=15e6, rotor_radius=120.97, air_density=1.225,
        generator_efficiency=0.95756, max_pitch_rate=0.0349, max_torque_rate=4.5e6,
        min_pitch=0.0, rated_wind_speed=None)
    platform = types.SimpleNamespace(name="VolturnUS-S", pitch_inertia=J_T, pitch_damping=D_T,
                                     pitch_stiffness=K_T)
    control = types.SimpleNamespace(k_beta_strategy="zeta" if k_beta is None else "value",
                                    zeta_plt=zeta_plt, zeta_rot=zeta_rot, nu_rot=nu_rot,
                                    m_tau_g=m_tau_g)
    case = types.SimpleNamespace(turbine=turbine, platform=platform, control=control,
                                 path=Path("examples/iea15_volturnus/case.yaml"))
    diagnostics = [types.SimpleNamespace(code="kP-sign", severity="warning",
                                         message="k_P changes sign", wind_speeds=[23.0, 24.0])]
    return types.SimpleNamespace(frame=f, case=case, diagnostics=diagnostics)


def write_discon(tmp_path, result=None, *, sub="out", cp_sub="data"):
    """Render a DISCON.IN into tmp_path/sub with the Cp file in tmp_path/cp_sub."""
    result = result or make_result()
    (tmp_path / cp_sub).mkdir(exist_ok=True)
    cp = tmp_path / cp_sub / "Cp_Ct_Cq.IEA15MW.txt"
    shutil.copy(CP_SRC, cp)
    out = tmp_path / sub
    out.mkdir(exist_ok=True)
    path = out / "DISCON.IN"
    values = rosco_parameters(result, perf_file=cp, perf_name=perf_file_name(cp, path, "keep"))
    path.write_text(render_discon(result, values, tool_version="9.9.9",
                                  case_path="examples/iea15_volturnus/case.yaml"))
    return path


def test_rendered_file_is_complete_and_clean(tmp_path):
    path = write_discon(tmp_path)
    disc = read_discon(path)
    bad = {n: p.error for n, p in disc.parameters.items() if not p.ok}
    assert bad == {}
    assert len(disc.parameters) == len(ROSCO_PARAMETERS) - 2  # notch indices read only if N>0
    assert disc.duplicates() == {}
    assert disc.unknown() == []
    assert disc.rosco_version == "2.10.6"
    findings = check_discon(path)
    # k_P changing sign at the last points (23, 24 m/s) is a warning since issue 13
    assert [f.code for f in findings if f.severity != "note"] in ([], ["k_P_sign_change"])
    # every section ROSCO's writer emits, in its order
    titles = [ln for ln in disc.lines if ln.startswith("!------- ")]
    ref = [ln for ln in TEMPLATE.read_text().splitlines() if ln.startswith("!------- ")]
    assert [t.split("---")[0] for t in titles[:len(ref)]] == [t.split("---")[0] for t in ref]
    assert "FOWT-TUNE EXTRA" in titles[-1]


def test_round_trip_full_precision(tmp_path):
    result = make_result()
    disc = read_discon(write_discon(tmp_path, result))
    f = result.frame
    above = f[f.above_rated].sort_values("wind_speed")
    kp, ki, kb = to_rosco(above.k_P, above.k_I, above.k_beta)
    assert disc["PC_GS_n"] == len(above)
    # to FORMAT_RTOL (1e-12): float noise is rounded away (issue 14 item 4)
    np.testing.assert_allclose(disc["PC_GS_angles"], above.pitch, rtol=FORMAT_RTOL, atol=0)
    np.testing.assert_allclose(disc["PC_GS_KP"], kp, rtol=FORMAT_RTOL, atol=0)
    np.testing.assert_allclose(disc["PC_GS_KI"], ki, rtol=FORMAT_RTOL, atol=0)
    assert disc["PC_GS_KD"] == (0.0,) * len(above)
    assert disc["PC_GS_TF"] == (0.0,) * len(above)
    _, _, kb_all = to_rosco(f.k_P, f.k_I, f.k_beta)
    assert disc["Fl_Mode"] == 2
    assert disc["Fl_n"] == len(f)
    np.testing.assert_allclose(disc["Fl_Kp"], kb_all, rtol=FORMAT_RTOL, atol=0)
    assert disc["Fl_U"] == tuple(f.wind_speed)
    np.testing.assert_allclose(disc["FT_TauG_Kp"], f.k_tau_g, rtol=FORMAT_RTOL, atol=0)
    assert disc["FT_TauG_U"] == tuple(f.wind_speed)
    assert disc["PerfFileName"] == "../data/Cp_Ct_Cq.IEA15MW.txt"
    assert disc["PerfTableSize"] == (36, 26)
    # ROSCO-side signs: positive k_P/k_I -> negative PC_GS_KP/KI; k_beta > 0 -> Fl_Kp < 0
    assert all(k < 0 for k in disc["PC_GS_KI"])
    assert all(k < 0 for k in disc["Fl_Kp"])


def test_header_says_what_and_warns(tmp_path):
    text = write_discon(tmp_path).read_text()
    head = text.split("!------- SIMULATION CONTROL")[0]
    assert "fowt-tune 9.9.9" in head
    assert "ROSCO version 2.10.6" in head
    assert "case file: examples/iea15_volturnus/case.yaml" in head
    assert "k_beta_strategy=zeta zeta_plt=0.25" in head
    assert "WARNING at 12 m/s: closed loop UNSTABLE" in head
    assert "[kP-sign]: k_P changes sign (at 23, 24 m/s)" in head
    assert "ROSCO 2.10 does NOT apply it" in head
    assert all(ln.startswith("!") or not ln.strip() for ln in head.splitlines())


def test_render_is_deterministic(tmp_path):
    a = write_discon(tmp_path, sub="a").read_text()
    b = write_discon(tmp_path, sub="b").read_text()
    assert a == b


def test_filters_keep_phase_at_nu_plt():
    nu = math.sqrt(K_T / J_T)
    fl = choose_fl_filters(nu)
    w, z = fl["F_FlCornerFreq"]
    ph, g = fl_filter_response(nu, corner_freq=w, damping=z, highpass_freq=fl["F_FlHighPassFreq"])
    assert abs(ph) < 1e-9
    assert 0.95 < g < 1.0
    # ROSCO's toolbox default (low-pass at the platform frequency, damping 1) lags ~87 deg
    ph0, g0 = fl_filter_response(nu, corner_freq=0.2130, damping=1.0, highpass_freq=0.01042)
    assert -92 < ph0 < -84 and 0.45 < g0 < 0.55
    # ROSCO's discrete (Tustin, dt = 0.025 s) filters: same to 0.1 deg
    phd, gd = fl_filter_response(nu, corner_freq=w, damping=z,
                                 highpass_freq=fl["F_FlHighPassFreq"], dt=0.025)
    assert abs(phd - ph) < 0.1 and abs(gd - g) < 1e-3


def test_numbers_round_trip_and_refuse_nonfinite():
    for x in (0.1, -1.1430000000000001e-05, 1e300, 5e-324, 2.0 / 3.0, -0.0, 0.7916813478):
        assert float(format_number(x)) == pytest.approx(x, rel=1e-12, abs=0)
    # float noise goes, as ROSCO's toolbox would write these; what carries digits keeps them
    assert format_number(7.125120000000001) == "7.12512"
    assert format_number(-1.1430000000000001e-05) == "-1.143e-05"
    assert format_number(15e6) == "1.5e+07" and float(format_number(3.0)) == 3.0
    assert format_number(0.7916813478) == "0.7916813478"
    assert format_number(2.0 / 3.0) == "0.666666666667"
    assert format_number(np.pi / 180) == "0.01745329251994"
    assert format_number(np.int64(7)) == "7"
    with pytest.raises(ValueError):
        format_number(float("nan"))


def _shortest_by_scan(f, rtol):
    """format_number's definition, digit by digit: the shortest %.Ng (N >= 6) within rtol."""
    for digits in range(6, 17):
        text = f"{f:.{digits}g}"
        if abs(float(text) - f) <= rtol * abs(f):
            return text
    return repr(f)


@settings(max_examples=1500, deadline=None)
@given(st.floats(allow_nan=False, allow_infinity=False)
       | st.builds(lambda x, n: round(x, n), st.floats(-1e4, 1e4), st.integers(0, 14)),
       st.sampled_from([FORMAT_RTOL, 1e-15, 0.0, 1e-9]))
def test_number_format_is_the_shortest_within_the_tolerance(x, rtol):
    # format_number bisects on the number of digits; the definition scans them
    assert format_number(x, rtol=rtol) == _shortest_by_scan(x, rtol)


def test_number_format_near_the_largest_double():
    # rounding up overflows to inf there, which breaks the bisection's monotonicity
    assert format_number(1.7976931348623157e308) == "1.797693134862e+308"
    assert format_number(-1.7976931348623157e308) == "-1.797693134862e+308"
    for x in (1.7976931348623157e308, 1.79769313486231e308, 9.99999999999999e307):
        assert format_number(x, rtol=1e-15) == _shortest_by_scan(x, 1e-15)
        assert math.isfinite(float(format_number(x, rtol=1e-15)))


def test_bad_schedules_are_input_errors(tmp_path):
    r = make_result()
    r.frame.loc[r.frame.wind_speed == 15.0, "k_P"] = float("nan")
    with pytest.raises(InputError, match="not finite"):
        owned_parameters(r)
    r = make_result()
    r.frame.loc[r.frame.wind_speed == 15.0, "pitch"] = 0.05
    with pytest.raises(InputError, match="strictly increasing"):
        owned_parameters(r)
    r = make_result()
    r.frame["above_rated"] = False
    with pytest.raises(InputError, match="above-rated"):
        owned_parameters(r)
    r = make_result()
    with pytest.raises(InputError, match="not found"):
        rosco_parameters(r, perf_file=tmp_path / "none.txt")


def test_gearbox_ratio_scales_hss_values():
    from fowt_tune.readers.cp_surface import read_cp_surface

    cp = read_cp_surface(CP_SRC, strict=True)
    t1 = make_result().case.turbine
    t50 = make_result(gearbox_ratio=50.0).case.turbine
    d1, d50 = rosco_turbine_defaults(t1, cp), rosco_turbine_defaults(t50, cp)
    assert d50["PC_RefSpd"] == pytest.approx(50 * d1["PC_RefSpd"])
    assert d50["VS_RtTq"] == pytest.approx(d1["VS_RtTq"] / 50)
    assert d50["VS_Rgn2K"] == pytest.approx(d1["VS_Rgn2K"] / 50**3)
    assert d50["WE_GearboxRatio"] == 50.0
    assert d50["WE_FOPoles"] == pytest.approx(d1["WE_FOPoles"])   # LSS dynamics unchanged
    assert 10.0 < d1["_v_rated"] < 11.2                              # IEA-15: 10.6-10.7 m/s
    assert all(a < 0 for a in d1["WE_FOPoles"])


def _template_dir(tmp_path):
    """The shipped IEA-15 DISCON with its Cp file where its PerfFileName points (beside it)."""
    (tmp_path / "UMaineSemi").mkdir()
    shutil.copy(CP_SRC, tmp_path / "UMaineSemi" / "Cp_Ct_Cq.IEA15MW.txt")
    path = tmp_path / "UMaineSemi" / "DISCON.IN"
    shutil.copy(TEMPLATE, path)
    return path


def test_template_mode_changes_only_owned_lines(tmp_path):
    path = _template_dir(tmp_path)
    text = path.read_text()
    ours = owned_parameters(make_result())
    patched = patch_template(text, ours)
    old, new = text.split("\n"), patched.split("\n")
    before = parse_discon(text)
    owned_lines = {before.parameters[n].line for n in OWNED_PARAMETERS}
    assert len(new) > len(old)                      # extra section appended at the end
    changed = {i + 1 for i, (a, b) in enumerate(zip(old, new)) if a != b}
    assert changed <= owned_lines
    assert all(a == b for i, (a, b) in enumerate(zip(old, new)) if i + 1 not in owned_lines)
    assert new[len(old) - 1:len(old)] == [""] or old[-1] == new[len(old) - 1]
    after = parse_discon(patched, path)
    for name in OWNED_PARAMETERS + ("FT_TauG_n", "FT_TauG_U", "FT_TauG_Kp"):
        want = ours[name]
        if isinstance(want, str) or np.ndim(want) == 0 and isinstance(want, (int, np.integer)):
            assert after[name] == want, name
        else:
            np.testing.assert_allclose(after[name], want, rtol=FORMAT_RTOL, atol=0,
                                       err_msg=name)
    # comment parts of the replaced lines are kept
    i = before.parameters["PC_GS_KP"].line - 1
    assert new[i].endswith(old[i][old[i].index("!"):])
    path.write_text(patched)
    assert [f for f in check_discon(path) if f.severity == "error"] == []


def test_template_of_other_version_is_refused(tmp_path):
    text = TEMPLATE.read_text().replace("ROSCO version 2.10.6", "ROSCO version 2.9.0")
    ours = owned_parameters(make_result())
    with pytest.raises(InputError, match="2.9.0"):
        patch_template(text, ours)
    assert "Fl_Kp" in patch_template(text, ours, force=True)
    with pytest.raises(InputError, match="does not say"):
        patch_template("\n".join(text.split("\n")[2:]), ours)


def test_template_keeps_crlf(tmp_path):
    text = TEMPLATE.read_text().replace("\n", "\r\n")
    patched = patch_template(text, owned_parameters(make_result()))
    assert patched.count("\n") == patched.count("\r\n")
    assert text.split("\r\n")[:5] == patched.split("\r\n")[:5]


def test_patching_twice_changes_nothing_more():
    ours = owned_parameters(make_result())
    once = patch_template(TEMPLATE.read_text(), ours)
    assert patch_template(once, ours) == once


def test_template_header_declares_the_design_and_nothing_else_moves():
    """A patched template carries fowt-tune's header at the end of its leading comment block:
    the same lines as a complete file's header (strategy, declared target, operating
    points) under one marker line; without those lines the file is the plain patch byte for
    byte, and a second patch replaces the block instead of adding one."""
    from fowt_tune.rosco.verify import declared_target

    r = make_result(zeta_plt=0.3)
    ours = owned_parameters(r)
    text = TEMPLATE.read_text()
    values = {"F_FlCornerFreq": ours["F_FlCornerFreq"],
              "F_FlHighPassFreq": ours["F_FlHighPassFreq"], "PerfFileName": "Cp.txt"}
    header = template_header(r, values, tool_version="9.9", case_path="case.yaml")
    patched = patch_template(text, ours, header=header)
    plain = patch_template(text, ours).split("\n")
    lines = patched.split("\n")
    at = lines.index(header[0])
    assert header[0].startswith(TEMPLATE_MARK) and "ROSCO version" not in header[0]
    assert lines[at:at + len(header)] == header
    assert lines[:at] + lines[at + len(header):] == plain
    # inside the template's leading comments, after its own (its ROSCO version still read)
    assert all(ln.startswith("!") for ln in lines[:at]) and not plain[at].startswith("!")
    disc = parse_discon(patched)
    assert disc.rosco_version == parse_discon(text).rosco_version
    assert declared_target(disc) == pytest.approx(0.3)
    again = patch_template(patched, ours, header=header)
    assert again == patched
    crlf = patch_template(text.replace("\n", "\r\n"), ours, header=header)
    assert crlf.count("\n") == crlf.count("\r\n")


def test_template_schedule_is_gated_against_its_target(tmp_path):
    """`schedule --template` with a target the loop cannot reach: the file declares it, so
    schedule and `check --case` on the written file both find damping_below_target, exactly
    where schedule.csv's coupled damping lies more than the tolerance below the target."""
    import json

    from click.testing import CliRunner

    from fowt_tune.cli.main import main
    from fowt_tune.findings import DAMPING_TOLERANCE

    from tests.conftest import EXAMPLE_CASE

    out = tmp_path / "out"
    res = CliRunner().invoke(main, ["schedule", str(EXAMPLE_CASE), "-o", str(out), "--template",
                                    str(TEMPLATE), "--strategy", "zeta", "--zeta-plt", "0.6",
                                    "--format", "json"])
    assert res.exit_code == 1, res.output
    frame = pd.read_csv(out / "schedule.csv", comment="#")
    above = frame[frame.above_rated.astype(bool)]
    low = above.wind_speed[above.zeta_plt_coupled < 0.6 - DAMPING_TOLERANCE].tolist()
    assert low
    def verdict(stdout):
        return {f["code"]: (f["severity"], f["wind_speeds"], f["line"])
                for f in json.loads(stdout)["findings"]}

    found = verdict(res.stdout)
    assert found["damping_below_target"][:2] == ("error", low)
    check = CliRunner().invoke(main, ["check", str(out / "DISCON.IN"), "--case",
                                      str(EXAMPLE_CASE), "--format", "json"])
    assert check.exit_code == 1 and verdict(check.stdout) == found


def test_header_is_ascii_and_keeps_diagnostics(tmp_path):
    r = make_result()
    r.diagnostics.append(types.SimpleNamespace(
        code="omega_nmpz", severity="warning", wind_speeds=[11.0],
        message="omega-NMPZ (β→ω zero in the right half-plane) at 11 m/s"))
    text = write_discon(tmp_path, r).read_text()
    assert text.isascii()
    assert ("WARNING [omega_nmpz]: omega-NMPZ (beta->omega zero in the right half-plane) "
            "at 11 m/s\n") in text


def test_template_tuning_is_designed_for_the_templates_loop(tmp_path):
    """`schedule --template`: the written file keeps the template's speed filter (ROSCO's
    second-order low-pass at 1.0081 rad/s, not our first-order default), so the design and
    schedule.csv must describe that loop: its real-loop columns equal `check --case`'s
    analysis of the written file (LoopSettings.from_discon of the file as read), and the
    file's filter is the template's."""
    from click.testing import CliRunner

    from fowt_tune.cli.main import main
    from fowt_tune.inputs.case import load_case
    from fowt_tune.rosco.verify import verify_discon

    from tests.conftest import EXAMPLE_CASE

    out = tmp_path / "out"
    res = CliRunner().invoke(main, ["schedule", str(EXAMPLE_CASE), "-o", str(out),
                                    "--template", str(TEMPLATE), "-q"])
    assert res.exit_code in (0, 1), res.output
    disc = read_discon(out / "DISCON.IN")
    assert disc["F_LPFType"] == 2 and disc["F_LPFCornerFreq"] == pytest.approx(1.0081)
    frame = pd.read_csv(out / "schedule.csv", comment="#")
    above = frame[frame.above_rated.astype(bool)].reset_index(drop=True)
    flown, _ = verify_discon(disc, load_case(EXAMPLE_CASE), as_frame=False)
    for col in ("zeta_plt_coupled", "nu_plt_coupled", "zeta_rot_coupled", "stable"):
        np.testing.assert_allclose(above[col].to_numpy(float),
                                   np.asarray(flown[col], float), rtol=1e-6, atol=1e-9,
                                   err_msg=col)
