"""Rendering a tuning's files computes the DISCON.IN values once, for the file and the
report alike; files are staged beside their target and never open an existing file."""

from __future__ import annotations

import os

import fowt_tune.tuning.rosco_parameters as mapping
from fowt_tune.outputs.files import create_beside, tuning_files, write_outputs


def test_owned_parameters_are_computed_once_per_schedule(example_result, tmp_path,
                                                         monkeypatch):
    calls = []
    original = mapping.owned_parameters

    def counting(result):
        calls.append(result)
        return original(result)

    monkeypatch.setattr(mapping, "owned_parameters", counting)
    files = tuning_files(example_result, tmp_path)
    assert sorted(p.name for p in files) == ["Cp_Ct_Cq.IEA15MW.txt", "DISCON.IN", "report.md",
                                             "schedule.csv"]
    assert len(calls) == 1
    # the report's filter section shows the corner frequency the DISCON.IN carries
    ours = original(example_result)
    corner = f"{ours['F_FlCornerFreq'][0]:.6g}"
    assert f"F_FlCornerFreq = {corner} rad/s" in files[tmp_path / "report.md"]


def test_a_staged_file_is_always_new(tmp_path, monkeypatch):
    """create_beside opens only a file it creates: where the first random name exists already
    (a stale file of another writer) it is left untouched and the next name is used; the
    staged file has the mode of any new file (0666 less the umask)."""
    target = tmp_path / "DISCON.IN"
    draws = iter([b"\x00" * 4, b"\x00" * 4, b"\x00\x00\x00\x01"])
    monkeypatch.setattr(os, "urandom", lambda n: next(draws))
    fd, first = create_beside(target, ".tmp")
    os.close(fd)
    first.write_text("another writer's")
    fd, second = create_beside(target, ".tmp")
    os.close(fd)
    assert first != second and first.parent == second.parent == tmp_path
    assert second.name == f".DISCON.IN.{os.getpid()}00000001.tmp"
    assert first.read_text() == "another writer's"
    umask = os.umask(0)
    os.umask(umask)
    assert second.stat().st_mode & 0o777 == 0o666 & ~umask


def test_write_outputs_leaves_only_the_targets(tmp_path):
    """Two files written at once: each replaces its target, with the usual mode, and no
    staged file is left behind."""
    paths = {tmp_path / "a" / "one.txt": "1\n", tmp_path / "two.bin": b"\x002"}
    written = write_outputs(paths)
    assert written == list(paths)
    assert (tmp_path / "a" / "one.txt").read_text() == "1\n"
    assert (tmp_path / "two.bin").read_bytes() == b"\x002"
    assert sorted(p.name for p in tmp_path.rglob("*") if p.is_file()) == ["one.txt",
                                                                          "two.bin"]
