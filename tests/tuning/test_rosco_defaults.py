"""fowt-tune's DISCON.IN against ROSCO 2.10.6's own toolbox (tune_controller + write_DISCON) on
ROSCO's IEA-15-240-RWT-UMaineSemi tuning YAML (issue 14 item 2): every parameter we do not own
must be what the toolbox writes."""

from __future__ import annotations

import contextlib
import importlib
import io
import math
import os
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import openfast_io  # noqa: F401,E402  (a test dependency: missing is a failure)
import moorpy  # noqa: F401,E402  (a test dependency: missing is a failure)
from fowt_tune.cli.main import main  # noqa: E402
from fowt_tune.inputs.case import load_case  # noqa: E402
from fowt_tune.rosco.diff import diff_discon  # noqa: E402
from fowt_tune.readers.discon import read_discon  # noqa: E402
from fowt_tune.readers.cp_surface import read_cp_surface  # noqa: E402
from fowt_tune.tuning.rosco_parameters import OWNED_PARAMETERS  # noqa: E402
from fowt_tune.tuning.rosco_defaults import PRINTED_DECIMALS, toolbox_parameters  # noqa: E402
from tests.conftest import rosco_examples  # noqa: E402

#: Parameters where fowt-tune deliberately differs from the toolbox, beyond OWNED_PARAMETERS:
#: PerfFileName names the copy of the Cp file written beside DISCON.IN (``--perf-file copy``,
#: README), where the toolbox names its own relative path; the test checks the two files
#: hold the same table. WE_CP_n and WE_CP are not written (ROSCO 2.10 no longer reads them;
#: the toolbox still writes them).
DELIBERATE = ("PerfFileName", "WE_CP_n", "WE_CP")


def _yaml() -> Path:
    return rosco_examples("Test_Cases", "IEA-15-240-RWT", "IEA-15-240-RWT-UMaineSemi",
                          "IEA-15-240-RWT-UMaineSemi_ROSCO.yaml")


@pytest.fixture(scope="session")
def toolbox(tmp_path_factory):
    """ROSCO's toolbox on the YAML: its DISCON.IN and its full-precision DISCON_dict (~35 s)."""
    from rosco.toolbox import controller as ROSCO_controller
    from rosco.toolbox import turbine as ROSCO_turbine
    from rosco.toolbox.inputs.validation import load_rosco_yaml
    from rosco.toolbox.utilities import DISCON_dict, write_DISCON
    import openfast_io.FAST_reader as fast_reader

    if not fast_reader.ROSCO:  # fowt-tune read a model first, with the toolbox import blocked
        importlib.reload(fast_reader)

    tuning_yaml = _yaml()
    out = tmp_path_factory.mktemp("rosco_toolbox") / "DISCON.IN"
    with contextlib.redirect_stdout(io.StringIO()):
        inps = load_rosco_yaml(str(tuning_yaml))
        path_params = inps["path_params"]
        turbine = ROSCO_turbine.Turbine(inps["turbine_params"])
        controller = ROSCO_controller.Controller(inps["controller_params"])
        cp_file = os.path.join(tuning_yaml.parent, path_params["rotor_performance_filename"])
        turbine.load_from_fast(path_params["FAST_InputFile"],
                               os.path.join(tuning_yaml.parent, path_params["FAST_directory"]),
                               rot_source="txt", txt_filename=cp_file)
        controller.tune_controller(turbine)
        values = DISCON_dict(turbine, controller, txt_filename=cp_file)
        write_DISCON(turbine, controller, param_file=str(out),
                     txt_filename=os.path.relpath(cp_file, out.parent))
    return out, values


def _readme_commands(section):
    """The fowt-tune commands of the first bash block under a README section heading."""
    import shlex

    text = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    block = text.split(f"## {section}\n", 1)[1].split("```bash\n", 1)[1].split("```", 1)[0]
    return [shlex.split(line.split("#")[0]) for line in block.splitlines()
            if line.startswith("fowt-tune ")]


@pytest.fixture(scope="session", params=["yaml", "init"])
def ours(request, tmp_path_factory):
    """The README's "Start from your ROSCO yaml" on ROSCO's shipped UMaineSemi yaml, as a user
    runs it: `schedule X_ROSCO.yaml` (the first block), and `init` + `schedule case.yaml`
    (the second); with the defaults, both pass the gate (exit 0) on a first screen of at most
    15 lines."""
    out = tmp_path_factory.mktemp(f"ours_{request.param}")
    (one,) = _readme_commands("Start from your ROSCO yaml")
    yaml_name = _yaml().name
    assert one[1] == "schedule" and one[2] == yaml_name and one[3] == "-o"
    case = _yaml()
    if request.param == "init":
        text = (Path(__file__).resolve().parents[2] / "README.md").read_text()
        later = text.split("## Start from your ROSCO yaml\n", 1)[1].split("## ", 1)[0]
        init_line = next(ln for ln in later.splitlines() if ln.startswith("fowt-tune init"))
        words = init_line.split()
        assert words[2] == yaml_name and words[3] == "--output"
        case = out / "case.yaml"
        made = CliRunner().invoke(main, ["init", str(_yaml()), "--output", str(case),
                                         "--no-lin"])
        assert made.exit_code == 0, made.output
    result = CliRunner().invoke(main, ["schedule", str(case), "-o", str(out / "s")]
                                + one[5:])
    assert result.exit_code == 0, result.output
    lines = result.output.splitlines()
    # the first screen: at most 15 lines, the verdict then the next step
    assert len(lines) <= 15 and lines[-2].startswith("pass: "), result.output
    assert lines[-1].startswith("next: read "), result.output
    return out / "s"


def test_init_and_schedule_write_the_file_schedule_writes_from_the_yaml(tmp_path):
    """The case `init` writes keeps what the YAML says about every value fowt-tune does not
    tune (its rosco_toolbox section): the DISCON.IN is the same, line by line, but for the
    header line naming the case file."""
    case = tmp_path / "case.yaml"
    made = CliRunner().invoke(main, ["init", str(_yaml()), "--output", str(case), "--no-lin"])
    assert made.exit_code == 0, made.output
    assert "\nrosco_toolbox:\n" in case.read_text()
    files = {}
    for name, source in (("yaml", _yaml()), ("init", case)):
        res = CliRunner().invoke(main, ["schedule", str(source), "-o", str(tmp_path / name),
                                        "--format", "json"])
        assert res.exit_code in (0, 1), res.output
        files[name] = (tmp_path / name / "DISCON.IN").read_text().splitlines()
    a, b = files["yaml"], files["init"]
    assert len(a) == len(b) > 200
    differing = [(x, y) for x, y in zip(a, b) if x != y]
    assert len(differing) == 1 and differing[0][0].startswith("!    - case file:"), differing
    # a toolbox option changed in the case moves the file (the section is read)
    text = case.read_text().replace("  ps_percent: 0.8", "  ps_percent: 0.9")
    assert text != case.read_text()
    case.write_text(text)
    res = CliRunner().invoke(main, ["schedule", str(case), "-o", str(tmp_path / "ps"),
                                    "--format", "json"])
    assert res.exit_code in (0, 1), res.output
    changed = read_discon(tmp_path / "ps" / "DISCON.IN")["PS_BldPitchMin"]
    assert changed != read_discon(tmp_path / "yaml" / "DISCON.IN")["PS_BldPitchMin"]


def _printed_tokens(path, name):
    """The number tokens the toolbox printed on the line of ``name``."""
    for line in Path(path).read_text().splitlines():
        head, _, tail = line.partition("!")
        if tail.split() and tail.split()[0] == name:
            return head.split()
    raise KeyError(name)


def _half_ulp(token: str) -> float:
    """Half a unit in the last printed digit of a number token."""
    mantissa, _, exp = token.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 0.5 * 10.0 ** (-decimals) * 10.0 ** int(exp or 0)


def test_toolbox_parameters_equal_rosco_toolbox_in_full_precision(toolbox):
    """Every value toolbox_parameters returns equals ROSCO's own DISCON_dict (rtol 1e-7),
    except IPC_IntSat and PC_Switch, which we return as write_DISCON prints them."""
    _, theirs = toolbox
    case = load_case(_yaml())
    values = toolbox_parameters(case.turbine, read_cp_surface(case.performance_file, strict=True),
                                case.rosco_options)
    checked = 0
    for name, value in values.items():
        if name.startswith("_"):
            continue
        assert name in theirs, name
        a, b = np.atleast_1d(np.asarray(value, float)), np.atleast_1d(np.asarray(theirs[name],
                                                                                  float))
        if name in PRINTED_DECIMALS:  # IPC_IntSat 0.2618 printed '%.1f', PC_Switch '%.5f'
            assert a[0] == round(b[0], PRINTED_DECIMALS[name]) and a[0] != b[0], name
            continue
        assert a.shape == b.shape, name
        np.testing.assert_allclose(a, b, rtol=1e-7, atol=1e-12, err_msg=name)
        checked += 1
    assert checked > 100


def test_schedule_discon_differs_from_toolbox_only_in_owned_parameters(toolbox, ours):
    """`fowt-tune schedule` on ROSCO's YAML: a value we do not own equals the toolbox's
    file to its print precision (rtol 1e-4, or half a unit in its last printed digit)."""
    theirs_path, _ = toolbox
    ours_path = ours / "DISCON.IN"
    differences = diff_discon(ours_path, theirs_path, rtol=1e-4)
    left = []
    for d in differences:
        if d.name in OWNED_PARAMETERS or d.name in DELIBERATE:
            continue
        if d.reason == "value":
            a = np.atleast_1d(np.asarray(d.a, float))
            b = np.atleast_1d(np.asarray(d.b, float))
            tol = np.array([_half_ulp(t) for t in _printed_tokens(theirs_path, d.name)])
            if len(tol) == len(b) and np.all(np.abs(a - b) <= tol * (1 + 1e-9) + 1e-15):
                continue
        left.append(d)
    assert not left, "\n".join(f"{d.name}: ours {d.a} toolbox {d.b}" for d in left)
    # the owned ones do differ (the test can fail the other way)
    assert {"PC_GS_KP", "Fl_Kp"} <= {d.name for d in differences}
    # the parameters issue 33 names are compared, present in both files
    named = ("PS_Mode", "PS_BldPitchMin_N", "PS_WindSpeeds", "PS_BldPitchMin", "F_LPFType",
             "F_LPFCornerFreq", "F_LPFDamping", "F_NumNotchFilts", "F_NotchFreqs",
             "F_NotchBetaNum", "F_NotchBetaDen", "F_TwrTopNotch_N", "F_TwrTopNotch_Ind",
             "PA_Mode", "PA_CornerFreq", "PA_Damping", "VS_ControlMode", "VS_MinOMSpd",
             "VS_Rgn2K", "VS_RtTq", "VS_KP", "VS_KI", "VS_TSRopt", "WE_Mode", "WE_FOPoles_v",
             "WE_FOPoles", "WE_Jtot", "WE_BladeRadius")
    mine, toolbox_file = read_discon(ours_path), read_discon(theirs_path)
    assert all(mine.get(n) is not None and toolbox_file.get(n) is not None for n in named)
    assert not {d.name for d in left} & set(named)
    perf = {name: read_discon(path)["PerfFileName"] for name, path in
            (("ours", ours_path), ("theirs", theirs_path))}
    a = read_cp_surface(ours_path.parent / perf["ours"])
    b = read_cp_surface(theirs_path.parent / perf["theirs"])
    np.testing.assert_array_equal(a.cp, b.cp)


def test_schedule_discon_has_toolbox_minimum_speed_and_peak_shaving(ours):
    """Spot values against the YAML itself: VS_MinOMSpd = vs_minspd·N_g (0.5236 rad/s, N_g 1),
    PS_Mode 1 and a minimum pitch above fine pitch near rated (peak shaving, ps_percent 0.8),
    the tower notch at twr_freq = 3.355 rad/s on the tower-top signal."""
    from fowt_tune.readers.discon import read_discon

    p = read_discon(ours / "DISCON.IN").parameters
    assert math.isclose(p["VS_MinOMSpd"].value, 0.523598775, rel_tol=1e-9)
    assert p["PS_Mode"].value == 1
    u = np.asarray(p["PS_WindSpeeds"].value)
    pmin = np.asarray(p["PS_BldPitchMin"].value)
    assert pmin[np.argmin(abs(u - 10.74))] > 0.01
    assert p["F_NotchFreqs"].value == (3.355,) and p["F_TwrTopNotch_N"].value == 1
    report = (ours / "report.md").read_text()
    from fowt_tune.tuning.rosco_defaults import describe_choices

    assert describe_choices() in report


def test_docs_list_the_deliberate_choices():
    from fowt_tune.tuning.rosco_defaults import DELIBERATE_CHOICES, describe_choices

    root = Path(__file__).resolve().parents[2]
    assert describe_choices() in (root / "docs" / "rosco-yaml.md").read_text()
    listed = {n.strip() for row in DELIBERATE_CHOICES for n in row[0].split(",")}
    assert listed == set(OWNED_PARAMETERS) - {"FT_TauG_n", "FT_TauG_U", "FT_TauG_Kp"}
