"""Batch is exactly schedule: on random variants of turbine, platform and control fields, of
a sensitivity-table case and of a Cp-surface case (whose operating points depend on the
turbine), every summary row equals the summary of one ``tune`` (what ``fowt-tune
schedule`` runs) of that variant's case."""

import shutil

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fowt_tune.inputs.case import load_case, with_overrides
from fowt_tune.inputs.errors import InputError
from fowt_tune.inputs.study import load_study
from fowt_tune.outputs.batch import run_batch
from fowt_tune.tuning.batch import summarise
from fowt_tune.tuning.schedule import tune
from tests.conftest import EXAMPLE_DIR

#: Field -> (base value, relative spread): variants are base·factor, factor in [1/s, s].
NUMERIC = {
    "turbine.rotor_inertia": (3.12456e8, 1.5), "turbine.gearbox_ratio": (1.0, 1.0),
    "turbine.hub_height": (150.0, 1.2), "turbine.rated_rotor_speed": (0.79168, 1.1),
    "turbine.rated_power": (15e6, 1.2), "turbine.rotor_radius": (120.97, 1.05),
    "turbine.air_density": (1.225, 1.05), "turbine.generator_efficiency": (0.95756, 1.04),
    "platform.pitch_inertia": (5.634e10, 1.3), "platform.pitch_damping": (1e8, 3.0),
    "platform.pitch_stiffness": (2.751e9, 1.3), "control.zeta_plt": (0.25, 2.0),
    "control.nu_rot": (0.2, 1.5), "control.zeta_rot": (1.0, 1.5),
    "control.m_tau_g": (0.3, 2.0),
}
TURBINE_FIELDS = [k for k in NUMERIC if k.startswith("turbine.")]


def _value(field, factor):
    base, spread = NUMERIC[field]
    value = base * spread ** factor
    if field == "turbine.gearbox_ratio":
        return 1.0 + 49.0 * (factor + 1) / 2  # 1 (direct drive) to 50
    if field in ("turbine.generator_efficiency", "control.m_tau_g"):
        return min(value, 1.0)
    return float(value)


@st.composite
def studies(draw):
    case = draw(st.sampled_from(["case.yaml", "case_cp_surface.yaml"]))
    # at least one turbine field (the redesign's bug was there), one or two others
    fields = [draw(st.sampled_from(TURBINE_FIELDS))]
    fields += draw(st.lists(st.sampled_from(list(NUMERIC)), min_size=1, max_size=2,
                            unique=True))
    fields = list(dict.fromkeys(fields))
    factor = st.floats(-1.0, 1.0, allow_nan=False)
    vary = {f: sorted({_value(f, draw(factor)) for _ in range(2)}) for f in fields}
    vary["control.k_beta_strategy"] = draw(st.lists(st.sampled_from(["zeta", "coupled",
                                                                     "rosco", "none"]),
                                                    min_size=1, max_size=2, unique=True))
    return case, vary


@pytest.fixture(scope="module")
def example(tmp_path_factory):
    root = tmp_path_factory.mktemp("prop")
    shutil.copytree(EXAMPLE_DIR, root / "example",
                    ignore=shutil.ignore_patterns("linearizations", "HydroData", "simulation"))
    return root


@settings(max_examples=10, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(spec=studies())
def test_batch_summary_equals_single_schedule_runs(example, spec):
    case_name, vary = spec
    path = example / "study.yaml"
    path.write_text(yaml.safe_dump({"case": f"example/{case_name}", "vary": vary}))
    study = load_study(path)
    summary = run_batch(study, example / "out", analysis_only=True).summary
    base = load_case(example / "example" / case_name)
    for v in study.variants:
        row = summary[summary.id == v.id].iloc[0]
        try:
            alone = tune(with_overrides(base, v.values)).frame
        except InputError:
            assert row["status"] != "ok", v.values
            continue
        assert row["status"] == "ok", (v.values, row["error"])
        cols = {k: alone[k].to_numpy()[None, :] for k in alone.columns}
        expected = summarise(cols, alone["above_rated"].to_numpy()[None, :],
                             alone["wind_speed"].to_numpy())
        for key, value in expected.items():
            got = row[key]
            want = value[0]
            if isinstance(want, (bool, np.bool_)):
                assert bool(got) == bool(want), (v.values, key)
            else:
                assert got == pytest.approx(want, rel=1e-9, abs=1e-12, nan_ok=True), \
                    (v.values, key)
