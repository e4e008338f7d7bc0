"""Rendering a tuning's files computes the DISCON.IN values once, for the file and the
report alike."""

from __future__ import annotations

import fowt_tune.rosco.writer as writer
from fowt_tune.outputs.files import tuning_files


def test_owned_parameters_are_computed_once_per_schedule(example_result, tmp_path,
                                                         monkeypatch):
    calls = []
    original = writer.owned_parameters

    def counting(result):
        calls.append(result)
        return original(result)

    monkeypatch.setattr(writer, "owned_parameters", counting)
    files = tuning_files(example_result, tmp_path)
    assert sorted(p.name for p in files) == ["Cp_Ct_Cq.IEA15MW.txt", "DISCON.IN", "report.md",
                                             "schedule.csv"]
    assert len(calls) == 1
    # the report's filter section shows the corner frequency the DISCON.IN carries
    ours = original(example_result)
    corner = f"{ours['F_FlCornerFreq'][0]:.6g}"
    assert f"F_FlCornerFreq = {corner} rad/s" in files[tmp_path / "report.md"]
