"""Property tests: every parser of users' input returns a valid object or raises InputError,
never anything else, whatever the text (random edits of real files, random strings).

Kept fast (a few seconds each): ``max_examples`` is small and ``deadline=None`` because the
machine is shared; the fixtures in test_hostile_inputs.py pin the known hostile inputs.
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from fowt_tune.inputs.errors import InputError
from tests.conftest import EXAMPLE_DIR, rosco_examples

FAST = settings(max_examples=30, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])
SLOW = settings(max_examples=10, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])

HOSTILE_TOKENS = ["nan", ".nan", "inf", "-inf", ".inf", "1e308", "1e999", "-1e308", "0", "-0",
                  "-5", "1e-300", "9" * 400, "abc", "", "'", '"', ":", "- ", "{", "[", "!",
                  "\x00", "\t", "\n", "#", ",", ";", "1,2", "true", "null", "~", "&a", "*a",
                  "<<: *a", "\u00e9", "\ufeff", "TRUE", "1:2:3", "3:1e9:1e-3", "0x10"]
token = st.one_of(st.sampled_from(HOSTILE_TOKENS),
                  st.floats(allow_nan=True, allow_infinity=True).map(repr),
                  st.integers(min_value=-10**30, max_value=10**30).map(str),
                  st.text(max_size=12))


@st.composite
def edited(draw, text):
    """``text`` with a few random edits: a token replaced, a line dropped, duplicated or cut."""
    lines = text.splitlines()
    for _ in range(draw(st.integers(1, 4))):
        if not lines:
            break
        i = draw(st.integers(0, len(lines) - 1))
        kind = draw(st.sampled_from(["token", "token", "token", "drop", "dup", "cut"]))
        if kind == "token":
            words = lines[i].split(" ")
            j = draw(st.integers(0, len(words) - 1))
            words[j] = draw(token)
            lines[i] = " ".join(words)
        elif kind == "drop":
            del lines[i]
        elif kind == "dup":
            lines.insert(i, lines[i])
        else:
            lines = lines[:i]
    return "\n".join(lines) + draw(st.sampled_from(["\n", ""]))


def _ok_or_input_error(func, *args):
    try:
        return func(*args)
    except InputError:
        return None


CASE_TEXT = (EXAMPLE_DIR / "case.yaml").read_text()


@FAST
@given(text=edited(CASE_TEXT))
def test_case_yaml(tmp_path_factory, text):
    from fowt_tune.inputs.case import Case, load_case

    folder = tmp_path_factory.mktemp("case")
    for name in ("openfast_linearization_sensitivities.csv", "Cp_Ct_Cq.IEA15MW.txt"):
        (folder / name).write_bytes((EXAMPLE_DIR / name).read_bytes())
    path = folder / "case.yaml"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    case = _ok_or_input_error(load_case, path)
    if case is not None:
        assert isinstance(case, Case)
        t = case.turbine
        assert all(math.isfinite(v) and v > 0 for v in (t.rotor_inertia, t.gearbox_ratio,
                                                         t.hub_height, t.rated_power))
        assert "\n" not in t.name and "\n" not in case.platform.name


vary_value = st.one_of(
    st.lists(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=5),
                       st.integers(-10**20, 10**20)), max_size=4),
    st.fixed_dictionaries({"start": st.floats(), "stop": st.floats(), "step": st.floats()}),
    st.fixed_dictionaries({"start": st.floats(), "stop": st.floats(),
                           "num": st.integers(-3, 10**9)}),
    st.sampled_from(["0.1:0.5:0.1", "0.1:0.5:1e-9", "a:b:c", "1:0:1", "nan:1:1"]),
    st.floats(allow_nan=True), st.text(max_size=8))


@FAST
@given(vary=st.dictionaries(st.sampled_from(["control.zeta_plt", "control.nu_rot",
                                             "turbine.hub_height", "platform.pitch_stiffness",
                                             "control.k_beta_strategy", "bogus.field"]),
                            vary_value, max_size=3),
       mode=st.sampled_from(["grid", "zip", "other"]))
def test_study_yaml(tmp_path_factory, vary, mode):
    import yaml

    from fowt_tune.inputs.study import Study, load_study

    folder = tmp_path_factory.mktemp("study")
    (folder / "case.yaml").write_text(CASE_TEXT)
    for name in ("openfast_linearization_sensitivities.csv", "Cp_Ct_Cq.IEA15MW.txt"):
        (folder / name).write_bytes((EXAMPLE_DIR / name).read_bytes())
    path = folder / "study.yaml"
    path.write_text(yaml.safe_dump({"case": "case.yaml", "mode": mode, "vary": vary}))
    study = _ok_or_input_error(load_study, path)
    if study is not None:
        assert isinstance(study, Study)
        assert all("/" not in v.id and not v.id.startswith(".") for v in study.variants)


TABLE_TEXT = (EXAMPLE_DIR / "openfast_linearization_sensitivities.csv").read_text()


@FAST
@given(text=edited(TABLE_TEXT))
def test_sensitivity_csv(tmp_path_factory, text):
    from fowt_tune.inputs.table import OperatingPoints, read_sensitivity_table

    path = tmp_path_factory.mktemp("table") / "t.csv"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    points = _ok_or_input_error(read_sensitivity_table, path)
    if points is not None:
        assert isinstance(points, OperatingPoints)
        assert np.isfinite(points.wind_speed).all() and (np.diff(points.wind_speed) > 0).all()


CP_TEXT = (EXAMPLE_DIR / "Cp_Ct_Cq.IEA15MW.txt").read_text()


@FAST
@given(text=edited(CP_TEXT))
def test_cp_file(tmp_path_factory, text):
    from fowt_tune.readers.cp_surface import BETZ_LIMIT, read_cp_surface

    path = tmp_path_factory.mktemp("cp") / "Cp.txt"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    surface = _ok_or_input_error(read_cp_surface, path)
    if surface is not None:
        assert surface.cp.shape == (len(surface.tsr), len(surface.pitch))
        assert np.isfinite(surface.cp).all() and surface.cp.max() <= BETZ_LIMIT
    _ok_or_input_error(lambda p: read_cp_surface(p, strict=True), path)


DISCON_TEXT = (EXAMPLE_DIR / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN").read_text()


@FAST
@given(text=edited(DISCON_TEXT))
def test_discon_in(tmp_path_factory, text):
    from fowt_tune.rosco.check import Finding, check_discon

    folder = tmp_path_factory.mktemp("discon")
    (folder / "Cp_Ct_Cq.IEA15MW.txt").write_text(CP_TEXT)
    path = folder / "DISCON.IN"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    findings = _ok_or_input_error(check_discon, path)
    if findings is not None:
        assert all(isinstance(f, Finding) for f in findings)


LIN_PATH = sorted((EXAMPLE_DIR / "linearizations").glob("*.lin"))[0]
LIN_TEXT = LIN_PATH.read_text()


@SLOW
@given(text=edited(LIN_TEXT))
def test_openfast_lin(tmp_path_factory, text):
    from fowt_tune.readers.openfast_lin import read_lin_file

    path = tmp_path_factory.mktemp("lin") / "x.1.lin"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    _ok_or_input_error(read_lin_file, path)


spec_text = st.one_of(
    st.text(max_size=30),
    st.builds(lambda k, a: f"{k}:{a}",
              st.sampled_from(["constant", "steps", "kaimal", "file", "regular", "jonswap",
                               "none", "x"]),
              st.lists(token, max_size=4).map(",".join)))


@FAST
@given(text=spec_text)
@example(text="file:\x00")  # a NUL in a file name: open() raises ValueError
def test_wind_and_wave_strings(tmp_path, text):
    from fowt_tune.simulate.environment import parse_waves, parse_wind

    for parser in (parse_wind, parse_waves):
        try:
            parser(text, tmp_path)
        except InputError:
            pass


@FAST
@given(text=st.one_of(st.lists(token, min_size=3, max_size=3).map(":".join), token,
                      st.text(max_size=20)))
def test_range_strings(text):
    from fowt_tune.inputs.limits import MAX_RANGE_VALUES, MAX_WIND_SPEEDS
    from fowt_tune.inputs.ranges import parse_range, parse_wind_speeds, range_values

    values = _ok_or_input_error(parse_range, text)
    if values is not None:
        assert 1 <= len(values) <= MAX_RANGE_VALUES and all(map(math.isfinite, values))
    speeds = _ok_or_input_error(parse_wind_speeds, text)
    if speeds is not None:
        assert 1 <= len(speeds) <= MAX_WIND_SPEEDS and (speeds > 0).all()
    _ok_or_input_error(range_values, text)


# --------------------------------------------------------------------------- round 2
def _rosco_root():
    return rosco_examples("Test_Cases", "IEA-15-240-RWT")


@pytest.fixture(scope="module")
def rosco_copy(tmp_path_factory):
    """ROSCO 2.10's UMaineSemi example (yaml, OpenFAST model, Cp file), without .lin files."""
    import shutil

    root, folder = _rosco_root(), tmp_path_factory.mktemp("rosco")
    shutil.copytree(root / "IEA-15-240-RWT", folder / "IEA-15-240-RWT")
    shutil.copytree(root / "IEA-15-240-RWT-UMaineSemi", folder / "semi",
                    ignore=shutil.ignore_patterns("linearizations"))
    return folder / "semi"


ROSCO_YAML = "IEA-15-240-RWT-UMaineSemi_ROSCO.yaml"
ELASTODYN = "IEA-15-240-RWT-UMaineSemi_ElastoDyn.dat"


#: The ROSCO yaml and model reads: each example reads an OpenFAST model (seconds).
MODEL = settings(max_examples=5, deadline=None,
                 suppress_health_check=[HealthCheck.function_scoped_fixture,
                                        HealthCheck.too_slow])


@MODEL
@given(data=st.data())
def test_rosco_tuning_yaml_and_init(rosco_copy, tmp_path_factory, data):
    """An edited ROSCO tuning yaml: read (what `init` and `rosco_tuning:` do) into a case
    the case's own validation accepts, or an InputError; what init would write loads as a
    case, or nothing is written."""
    from fowt_tune.cli.init import _write_checked, render_case
    from fowt_tune.inputs.case import load_case, read_rosco_case

    text = data.draw(edited((rosco_copy / ROSCO_YAML).read_text()))
    path = rosco_copy / f"edited_{data.draw(st.integers(0, 10**9))}_ROSCO.yaml"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    try:
        rosco = _ok_or_input_error(read_rosco_case, path)
        if rosco is not None:
            out = tmp_path_factory.mktemp("init") / "case.yaml"
            written = _ok_or_input_error(_write_checked, out, render_case(rosco, out), rosco)
            if out.exists():
                assert isinstance(load_case(out).turbine.rotor_inertia, float)
            else:
                assert written is None and not any(out.parent.iterdir())
        case = path.with_name(path.stem + "_case.yaml")
        case.write_text(f"rosco_tuning: {path.name}\n")
        _ok_or_input_error(load_case, case)
    finally:
        path.unlink()


@MODEL
@given(data=st.data())
def test_openfast_model_of_init(rosco_copy, tmp_path_factory, data):
    """An edited ElastoDyn file behind a ROSCO yaml: a model or an InputError."""
    import shutil

    from fowt_tune.inputs.case import read_rosco_case

    folder = tmp_path_factory.mktemp("model") / "semi"
    shutil.copytree(rosco_copy, folder, ignore=shutil.ignore_patterns("edited_*"))
    (folder.parent / "IEA-15-240-RWT").symlink_to(rosco_copy.parent / "IEA-15-240-RWT")
    text = data.draw(edited((rosco_copy / ELASTODYN).read_text()))
    (folder / ELASTODYN).write_text(text, encoding="utf-8", errors="surrogatepass")
    _ok_or_input_error(read_rosco_case, folder / ROSCO_YAML)


@FAST
@given(path=st.text(min_size=1, max_size=40), message=st.text(max_size=60),
       line=st.one_of(st.none(), st.integers(1, 10**6)))
def test_github_annotations_are_one_command_each(path, message, line):
    """Whatever the path and message, each finding is one workflow command whose file=
    property decodes back to the path (GitHub's escapes) and nothing else can be injected."""
    import re

    from fowt_tune.findings import finding, github_lines

    lines = github_lines(path, [finding("duplicate", message or "m", line=line)])
    assert len(lines) == 1 and "\n" not in lines[0] and "\r" not in lines[0]
    m = re.fullmatch(r"::error file=([^,:]*)(,line=\d+)?,title=duplicate::(.*)", lines[0])
    assert m, lines[0]
    decode = (lambda s: s.replace("%2C", ",").replace("%3A", ":").replace("%0A", "\n")
              .replace("%0D", "\r").replace("%25", "%"))
    assert decode(m.group(1)) == path
    assert decode(m.group(3)) == (message or "m")


@FAST
@given(text=st.text(max_size=4000), width=st.integers(20, 2048))
def test_long_header_comments_wrap_and_read_back(text, width):
    from fowt_tune.rosco.header import unwrap_comments, wrap_comment

    line = "!    - case file: " + text.replace("\n", " ").replace("\r", " ")
    pieces = wrap_comment(line, width)
    assert all(len(p) <= width for p in pieces)
    assert unwrap_comments(pieces) == [line]
