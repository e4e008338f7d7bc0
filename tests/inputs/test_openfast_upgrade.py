"""The OpenFAST v4 -> v5.0.0 upgrade step (``fowt-tune upgrade-model``) and the checks of the
values derived from a model.

The v4 deck is made from ROSCO 2.10.6's IEA-15 UMaineSemi model (a v5 deck, in the rosco
test dependency) by taking out exactly the lines and columns OpenFAST v5.0.0 added (the
changes of the IEA-22 semi's v4 deck): upgrading it must give back what openfast-io reads
from the original, and upgrading the original must change nothing."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import openfast_io  # noqa: F401  (a test dependency: missing is a failure)

from fowt_tune.cli.main import main
from fowt_tune.inputs.errors import InputError
from fowt_tune.inputs.openfast_model import read_openfast_model
from fowt_tune.inputs.openfast_upgrade import (BLADE_COLUMNS, RULES, Insert, line_key,
                                               upgrade_model)
from tests.conftest import read_deck_back, rosco_examples

CASES = Path("Test_Cases/IEA-15-240-RWT")
SEMI = "IEA-15-240-RWT-UMaineSemi"


def _rosco_cases():
    return rosco_examples(*CASES.parts)


@pytest.fixture(scope="module")
def v5_deck(tmp_path_factory):
    """A copy of the v5 deck: the semi's folder and the turbine folder beside it."""
    root = tmp_path_factory.mktemp("v5")
    src = _rosco_cases()
    for name in (SEMI, "IEA-15-240-RWT"):
        shutil.copytree(src / name, root / name, ignore=shutil.ignore_patterns(
            "linearizations", "*.outb", "*.lin"))
    return root / SEMI / f"{SEMI}.fst"


def _module_files(fst: Path) -> dict:
    text = fst.read_text()
    out = {"fst": fst}
    for key, module in (("EDFile", "ElastoDyn"), ("AeroFile", "AeroDyn"),
                        ("ServoFile", "ServoDyn"), ("SeaStFile", "SeaState"),
                        ("HydroFile", "HydroDyn")):
        name = re.search(rf'"([^"]+)"\s+{key}\b', text).group(1)
        out[module] = (fst.parent / name).resolve()
    ed = out["ElastoDyn"].read_text()
    out["ElastoDynBlade"] = (out["ElastoDyn"].parent / re.search(
        r'"([^"]+)"\s+BldFile\(?1\)?', ed).group(1)).resolve()
    return out


def _drop_lines(path: Path, keys):
    keys = {k.lower() for k in keys}
    lines = path.read_text().split("\n")
    kept = [line for line in lines if (line_key(line) or "").lower() not in keys]
    assert len(lines) - len(kept) == len(keys), (path, keys)
    path.write_text("\n".join(kept))


def _add_pitch_axis(path: Path):
    """Insert the v4 PitchAxis column (value 0.5) after BlFract."""
    lines = path.read_text().split("\n")
    head = next(i for i, line in enumerate(lines) if line.split()[:1] == ["BlFract"])
    n = int(next(line for line in lines if line_key(line) == "NBlInpSt").split()[0])
    lines[head] = "    BlFract      PitchAxis      " + " ".join(lines[head].split()[1:])
    lines[head + 1] = "      (-)           (-)    " + " ".join(lines[head + 1].split()[1:])
    for i in range(head + 2, head + 2 + n):
        words = lines[i].split()
        lines[i] = " " + "  ".join([words[0], "5.0e-01", *words[1:]])
    path.write_text("\n".join(lines))


def _make_v4(v5_fst: Path, root: Path) -> Path:
    for folder in (SEMI, "IEA-15-240-RWT"):
        shutil.copytree(v5_fst.parents[1] / folder, root / folder)
    fst = root / SEMI / v5_fst.name
    files = _module_files(fst)
    for module in ("fst", "ElastoDyn", "HydroDyn", "SeaState", "ServoDyn"):
        _drop_lines(files[module], [r.key for r in RULES[module] if isinstance(r, Insert)])
    ad = files["AeroDyn"]
    text = ad.read_text().split("\n")
    at = next(i for i, line in enumerate(text) if line_key(line) == "CavitCheck")
    text.insert(at + 1, "False                  Buoyancy    - Include buoyancy effects? (flag)")
    head = next(i for i, line in enumerate(text) if line.split()[:1] == ["TwrElev"])
    n = int(next(line for line in text if line_key(line) == "NumTwrNds").split()[0])
    text[head] = "TwrElev        TwrDiam        TwrCd          TwrTI          TwrCb"
    text[head + 1] = "(m)              (m)           (-)            (-)            (-)"
    for i in range(head + 2, head + 2 + n):
        text[i] = "  ".join(text[i].split()[:5])
    ad.write_text("\n".join(text))
    _add_pitch_axis(files["ElastoDynBlade"])
    return fst




def _same(a, b):
    if isinstance(a, dict):
        return all(_same(a[k], b.get(k)) for k in a)
    if isinstance(a, (list, tuple, np.ndarray)) and not isinstance(a, str):
        a, b = np.asarray(a, dtype=object).ravel(), np.asarray(b, dtype=object).ravel()
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, str) and isinstance(b, str) and "/" in a:
        return Path(a).name == Path(b).name  # the file a path names, wherever the copy is
    if isinstance(a, float) and isinstance(b, float):
        return a == pytest.approx(b, rel=1e-12, abs=0.0)
    return a == b


def test_v4_deck_upgraded_reads_as_the_v5_deck(v5_deck, tmp_path):
    v4 = _make_v4(v5_deck, tmp_path / "v4")
    with pytest.raises(InputError, match="no ModCoupling line.*upgrade-model"):
        read_openfast_model(v4)
    out = tmp_path / "up"
    result = CliRunner().invoke(main, ["upgrade-model", str(v4), "-o", str(out)])
    assert result.exit_code == 0, result.output
    new = out / SEMI / v4.name
    assert f"the model: {new}" in result.output
    # every edit is listed: 8 + 10 + 2 + 1 + 9 lines, 1 removal, 2 table edits
    assert len(re.findall(r": added \S+ = ", result.output)) == 30
    assert "added column(s) TwrCp, TwrCa = 0" in result.output
    assert "removed Buoyancy" in result.output
    assert "dropped column(s) PitchAxis" in result.output
    got, want = read_deck_back(new), read_deck_back(v5_deck)
    for module in ("Fst", "ElastoDyn", "ElastoDynBlade", "ElastoDynTower", "AeroDyn",
                   "ServoDyn", "SeaState", "HydroDyn", "InflowWind"):
        neutral = {r.key: r.value for rules in RULES.values() for r in rules
                   if isinstance(r, Insert)}
        for key, value in want[module].items():
            key_v4 = re.sub(r"(\d)$", r"(\1)", key)
            if key_v4 in neutral or key in neutral:
                continue  # compared below: the v4 deck had no value for these
            assert _same(value, got[module][key]), (module, key)
    # the added lines carry OpenFAST's neutral values
    assert got["Fst"]["NRotors"] == 1 and got["Fst"]["CompSoil"] == 0
    assert got["ElastoDyn"]["PitchDOF"] is False and got["ElastoDyn"]["PtfmRefxt"] == 0.0
    assert got["HydroDyn"]["HstMod"] == 0 and got["SeaState"]["WvCrntMod"] == 0
    # the blade table is the v5 one to the digit: mass per length is mass again
    assert np.array_equal(got["ElastoDynBlade"]["BMassDen"],
                          want["ElastoDynBlade"]["BMassDen"])
    assert read_openfast_model(new).platform["pitch_inertia"].value == pytest.approx(
        read_openfast_model(v5_deck).platform["pitch_inertia"].value, rel=1e-12)


def test_a_v5_deck_is_copied_byte_for_byte(v5_deck):
    up = upgrade_model(v5_deck)
    assert not up.changed
    for rel, content in up.files.items():
        assert content == (up.base / rel).read_bytes(), rel


def test_upgrade_writes_nothing_outside_and_needs_force(v5_deck, tmp_path):
    v4 = _make_v4(v5_deck, tmp_path / "v4")
    out = tmp_path / "out"
    args = ["upgrade-model", str(v4), "-o", str(out)]
    assert CliRunner().invoke(main, args).exit_code == 0
    before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
    again = CliRunner().invoke(main, args)
    assert again.exit_code == 2 and again.output.count("error:") == 1
    assert "--force" in again.output
    assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == before
    assert CliRunner().invoke(main, [*args, "--force"]).exit_code == 0
    assert all(p.resolve().is_relative_to(out.resolve()) for p in out.rglob("*"))


def test_a_deck_older_than_v4_is_refused(v5_deck, tmp_path):
    v4 = _make_v4(v5_deck, tmp_path / "v3")
    _drop_lines(v4, ["CompSeaSt"])
    result = CliRunner().invoke(main, ["upgrade-model", str(v4), "-o", str(tmp_path / "o")])
    assert result.exit_code == 2
    assert "older than OpenFAST v4" in result.output and str(v4) in result.output
    assert not (tmp_path / "o").exists()


def test_a_v4_blade_table_is_an_error_naming_file_and_column(v5_deck, tmp_path):
    """openfast-io reads the v4 table by position: its 'BMassDen' would be the twist
    (negative towards the tip) and the rotor inertia would come out wrong, silently."""
    for folder in (SEMI, "IEA-15-240-RWT"):
        shutil.copytree(v5_deck.parents[1] / folder, tmp_path / folder)
    fst = tmp_path / SEMI / v5_deck.name
    blade = _module_files(fst)["ElastoDynBlade"]
    _add_pitch_axis(blade)
    with pytest.raises(InputError) as err:
        read_openfast_model(fst)
    text = str(err.value)
    assert str(blade) in text and "PitchAxis" in text and "upgrade-model" in text
    assert " ".join(BLADE_COLUMNS) in text


def test_a_negative_mass_per_length_is_an_error_naming_the_column(v5_deck, tmp_path):
    for folder in (SEMI, "IEA-15-240-RWT"):
        shutil.copytree(v5_deck.parents[1] / folder, tmp_path / folder)
    fst = tmp_path / SEMI / v5_deck.name
    blade = _module_files(fst)["ElastoDynBlade"]
    lines = blade.read_text().split("\n")
    head = next(i for i, line in enumerate(lines) if line.split()[:1] == ["BlFract"])
    words = lines[head + 5].split()
    words[2] = "-" + words[2]
    lines[head + 5] = "  ".join(words)
    blade.write_text("\n".join(lines))
    with pytest.raises(InputError, match=r"BMassDen \(column of the blade table\) is -.* at "
                                         r"station 4 of"):
        read_openfast_model(fst)
