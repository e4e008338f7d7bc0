"""Batched tuning and gating equal one variant at a time (issue 29: the batch's tunings and
gates are vectorised over variants, with the same results as ``fowt-tune schedule``)."""

import numpy as np
import pytest

from fowt_tune.inputs.case import load_case, with_overrides
from fowt_tune.outputs.files import tuning_files
from fowt_tune.readers.discon import parse_discon, read_discon
from fowt_tune.rosco.verify import gate, gates
from fowt_tune.tuning.inputs import analysis_inputs
from fowt_tune.tuning.schedule import tune, tune_variants

from tests.conftest import EXAMPLE_DIR, ROSCO_SHIPPED_DISCON


def _variants(strategy, values):
    base = load_case(EXAMPLE_DIR / "case_paper_zeta.yaml")
    variants = [{"control.k_beta_strategy": strategy, **v} for v in values]
    return base, variants, [with_overrides(base, v) for v in variants]


def _assert_columns_equal(a, b):
    assert list(a) == list(b)
    for name in a:
        np.testing.assert_array_equal(np.asarray(a[name]), np.asarray(b[name]), err_msg=name)


@pytest.mark.parametrize("strategy, values", [
    ("zeta", [{"control.zeta_plt": z, "control.nu_rot": nu, "control.m_tau_g": m}
              for z in (0.1, 0.3) for nu in (0.1, 0.2) for m in (0.0, 0.5)]),
    ("coupled", [{"control.zeta_plt": 0.1}, {"control.zeta_plt": 0.2,
                                             "control.nu_rot": 0.15}]),
])
def test_tune_variants_equal_tune_of_each_case(strategy, values):
    base, variants, cases = _variants(strategy, values)
    batched = tune_variants(analysis_inputs(base, variants), cases)
    for case, res in zip(cases, batched):
        alone = tune(case)
        _assert_columns_equal(res.columns, alone.columns)
        assert res.discon == alone.discon and res.settings == alone.settings
        assert [d.to_dict() for d in res.diagnostics] == [d.to_dict()
                                                          for d in alone.diagnostics]


def test_batched_gates_equal_one_file_at_a_time(tmp_path):
    base, variants, cases = _variants("zeta", [{"control.zeta_plt": z, "control.nu_rot": nu}
                                               for z in (0.1, 0.3) for nu in (0.1, 0.2)])
    inputs = analysis_inputs(base, variants)
    discs, paths = [], []
    for i, res in enumerate(tune_variants(inputs, cases)):
        folder = tmp_path / str(i)
        path = folder / "DISCON.IN"
        discs.append(parse_discon(tuning_files(res, folder, schedule=False, report=False,
                                               gate=False)[path], path))
        paths.append(path)
    # another loop among them: ROSCO's shipped file (its own filters) on the first variant
    discs.insert(1, read_discon(ROSCO_SHIPPED_DISCON))
    paths.insert(1, ROSCO_SHIPPED_DISCON)
    cases.insert(1, cases[0])
    indices = [0, 0, 1, 2, 3]
    batched = gates(discs, cases, inputs=inputs, indices=indices, paths=paths)
    for disc, case, index, path, (table, found) in zip(discs, cases, indices, paths, batched):
        alone_table, alone = gate(disc, case, inputs=inputs, index=index, path=path,
                                  as_frame=False)
        assert [f.to_dict() for f in found] == [f.to_dict() for f in alone]
        _assert_columns_equal(table, alone_table)
    assert any(found for _, found in batched)
