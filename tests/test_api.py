"""The public API: ``import fowt_tune`` is light, and docs/api.md's examples run."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest

import fowt_tune
from tests.conftest import ROOT

API_DOC = ROOT / "docs" / "api.md"


def test_public_names_are_exported():
    assert set(fowt_tune.__all__) >= {"load_case", "tune", "TuningResult", "write_tuning",
                                      "check_discon"}
    for name in fowt_tune.__all__:
        assert getattr(fowt_tune, name) is not None, name


def test_import_fowt_tune_is_light():
    code = ("import sys, fowt_tune; heavy = [m for m in ('numpy', 'pandas', 'scipy', 'yaml') "
            "if m in sys.modules]; print(','.join(heavy))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=ROOT)
    assert out.stdout.strip() == ""


def test_api_doc_examples_run(tmp_path):
    blocks = re.findall(r"```python\n(.*?)```", API_DOC.read_text(), re.S)
    assert len(blocks) >= 2
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        for block in blocks:  # one namespace per block, in order (the second reads out/)
            exec(compile(block, str(API_DOC), "exec"), {})
    finally:
        os.chdir(cwd)
    names = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert names == ["Cp_Ct_Cq.IEA15MW.txt", "DISCON.IN", "report.md", "schedule.csv"]
    # the written schedule is the one tune() computed (independent reader: csv module)
    import csv

    with (tmp_path / "out" / "schedule.csv").open() as f:  # (the first line: # units)
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    res = fowt_tune.tune(fowt_tune.load_case(ROOT / "examples/iea15_volturnus/case.yaml"))
    # (cells are the shortest decimals within TABLE_RTOL of the value: float noise rounded)
    from fowt_tune.outputs.tables import TABLE_RTOL

    assert [float(r["k_P"]) for r in rows] == pytest.approx(list(res.columns["k_P"]),
                                                              rel=TABLE_RTOL, abs=0)
