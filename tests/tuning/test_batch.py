"""`fowt-tune batch`: expansion, ids, summary vs single runs, resume, interruption, failures."""

import shutil

import numpy as np
import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

from fowt_tune.inputs.study import load_study
from fowt_tune.outputs.batch import run_batch
from fowt_tune.tuning.batch import summarise
from fowt_tune.inputs.case import load_case, with_overrides
from fowt_tune.cli.main import main
from fowt_tune.inputs.errors import InputError
from fowt_tune.tuning.schedule import tune

from tests.conftest import EXAMPLE_CASE


@pytest.fixture
def example_dir(tmp_path):
    dest = tmp_path / "example"
    shutil.copytree(EXAMPLE_CASE.parent, dest)
    return dest


def write_study(folder, vary, mode="grid", cases=("example/case.yaml",)):
    path = folder / "study.yaml"
    path.write_text(yaml.safe_dump({"cases": list(cases), "mode": mode, "vary": vary}))
    return path


def test_grid_zip_and_ranges(tmp_path, example_dir):
    study = load_study(write_study(tmp_path, {
        "control.zeta_plt": [0.1, 0.2, 0.3],
        "control.nu_rot": {"start": 0.02, "stop": 0.1, "num": 5},
        "platform.pitch_stiffness": {"start": 2.5e9, "stop": 3.0e9, "step": 2.5e8}}))
    assert len(study.variants) == 3 * 5 * 3
    assert study.vary["platform.pitch_stiffness"] == [2.5e9, 2.75e9, 3.0e9]
    zipped = load_study(write_study(tmp_path, {"control.zeta_plt": [0.1, 0.2],
                                               "control.m_tau_g": [0.0, 0.5]}, mode="zip"))
    assert [v.values for v in zipped.variants] == [
        {"control.zeta_plt": 0.1, "control.m_tau_g": 0.0},
        {"control.zeta_plt": 0.2, "control.m_tau_g": 0.5}]


@pytest.mark.parametrize("vary, mode, field", [
    ({"control.zeta_pl": [0.1]}, "grid", "vary.control.zeta_pl"),
    ({"control.zeta_plt": []}, "grid", "vary.control.zeta_plt"),
    ({"control.zeta_plt": [0.1, 0.2], "control.nu_rot": [0.1]}, "zip", "vary"),
])
def test_bad_studies_name_the_entry(tmp_path, example_dir, vary, mode, field):
    with pytest.raises(InputError) as err:
        load_study(write_study(tmp_path, vary, mode))
    assert err.value.field == field
    assert "study.yaml" in str(err.value)


def test_ids_are_stable_and_do_not_depend_on_order(tmp_path, example_dir):
    a = load_study(write_study(tmp_path, {"control.zeta_plt": [0.1, 0.2],
                                          "control.nu_rot": [0.05, 0.1]}))
    ids_a = {tuple(sorted(v.values.items())): v.id for v in a.variants}
    b = load_study(write_study(tmp_path, {"control.nu_rot": [0.1, 0.05],
                                          "control.zeta_plt": [0.2, 0.1]}))
    ids_b = {tuple(sorted(v.values.items())): v.id for v in b.variants}
    assert ids_a == ids_b and len(set(ids_a.values())) == 4


def test_summary_rows_equal_single_case_runs(tmp_path, example_dir):
    vary = {"control.zeta_plt": [0.1, 0.3], "control.nu_rot": [0.05, 0.2],
            "control.k_beta_strategy": ["zeta", "coupled", "rosco"],
            "control.speed_pi": ["paper", "filtered"],
            "platform.pitch_stiffness": [2.751e9, 3.5e9], "control.m_tau_g": [0.0, 0.4]}
    study = load_study(write_study(tmp_path, vary))
    summary = run_batch(study, tmp_path / "out", analysis_only=True).summary
    # --screen ideal: the paper's loop, equal to single runs' *_ideal columns where the
    # k_beta does not depend on the loop (zeta, rosco)
    ideal = run_batch(study, tmp_path / "out_ideal", analysis_only=True, screen="ideal").summary
    assert len(ideal) == len(summary)
    base = load_case(example_dir / "case.yaml")
    rng = np.random.default_rng(1)
    for i in rng.choice(len(study.variants), 10, replace=False):
        v = study.variants[i]
        alone = tune(with_overrides(base, v.values)).frame
        above = alone["above_rated"].to_numpy()[None, :]
        cols = {k: alone[k].to_numpy()[None, :] for k in alone.columns}
        expected = summarise(cols, above, alone["wind_speed"].to_numpy())
        row = summary[summary.id == v.id].iloc[0]
        for key, value in expected.items():
            assert row[key] == pytest.approx(value[0], rel=1e-9, abs=1e-12), (v.values, key)


def test_varied_turbine_of_a_cp_surface_case_rederives_its_operating_points(tmp_path,
                                                                              example_dir):
    # a Cp-surface case's steady schedule depends on the turbine: each variant must get the
    # operating points of its own turbine, exactly as `fowt-tune schedule` of that variant
    vary = {"turbine.rated_power": [12e6, 15e6], "turbine.rotor_radius": [115.0, 120.97],
            "control.zeta_plt": [0.1, 0.3]}
    study = load_study(write_study(tmp_path, vary, cases=("example/case_cp_surface.yaml",)))
    summary = run_batch(study, tmp_path / "out", analysis_only=True).summary
    base = load_case(example_dir / "case_cp_surface.yaml")
    pitch_at_25 = set()
    for v in study.variants:
        alone = tune(with_overrides(base, v.values))
        frame = alone.frame
        pitch_at_25.add(round(float(frame["pitch"].iloc[-1]), 9))
        cols = {k: frame[k].to_numpy()[None, :] for k in frame.columns}
        expected = summarise(cols, frame["above_rated"].to_numpy()[None, :],
                             frame["wind_speed"].to_numpy())
        row = summary[summary.id == v.id].iloc[0]
        for key, value in expected.items():
            assert row[key] == pytest.approx(value[0], rel=1e-9, abs=1e-12), (v.values, key)
    # the turbines differ, so do their steady schedules (the test can fail)
    assert len(pitch_at_25) == 4


def test_resume_and_hash_invalidation(tmp_path, example_dir):
    path = write_study(tmp_path, {"control.zeta_plt": [0.1, 0.2, 0.3]})
    out = tmp_path / "out"
    first = run_batch(load_study(path), out)
    assert (first.written, first.skipped) == (3, 0)
    files = sorted(p.relative_to(out) for p in out.rglob("*") if p.is_file())
    assert len([f for f in files if f.name == "DISCON.IN"]) == 3
    assert not [f for f in files if f.name.endswith(".tmp")]
    second = run_batch(load_study(path), out)
    assert (second.written, second.skipped) == (0, 3)
    case = example_dir / "case.yaml"  # change the base case: every variant is rewritten
    case.write_text(case.read_text().replace("pitch_damping: 0.0", "pitch_damping: 1.0e7"))
    third = run_batch(load_study(path), out)
    assert (third.written, third.skipped) == (3, 0)


def test_work_per_variant_one_tune_each_and_none_on_resume(tmp_path, example_dir,
                                                           monkeypatch):
    """A complexity guard (no wall time): a written batch tunes each variant once, in one
    batched call per chunk (its files and its gate come from that one tuning), analyses each
    group of equal loops in one call (tunings and gates alike), and reads the operating
    points once per base case; a resume of a finished batch tunes nothing and gives the
    same summary and gate."""
    import fowt_tune.tuning.inputs as inputs_module
    import fowt_tune.tuning.schedule as schedule_module

    calls = {"tune_variants": 0, "variants": 0, "analyse": 0, "loops": 0, "points": 0}
    real_tune, real_points = schedule_module.tune_variants, inputs_module.load_operating_points
    real_analyse, real_loops = schedule_module.analyse, schedule_module.closed_loop_analysis

    def counted_tune(inputs, cases, **kwargs):
        calls["tune_variants"] += 1
        calls["variants"] += len(cases)
        return real_tune(inputs, cases, **kwargs)

    def counted_analyse(*args, **kwargs):
        calls["analyse"] += 1
        return real_analyse(*args, **kwargs)

    def counted_loops(*args, **kwargs):
        calls["loops"] += 1
        return real_loops(*args, **kwargs)

    def counted_points(*args, **kwargs):
        calls["points"] += 1
        return real_points(*args, **kwargs)

    monkeypatch.setattr(schedule_module, "tune_variants", counted_tune)
    monkeypatch.setattr(schedule_module, "closed_loop_analysis", counted_loops)
    monkeypatch.setattr(schedule_module, "analyse", counted_analyse)
    monkeypatch.setattr(inputs_module, "load_operating_points", counted_points)
    path = write_study(tmp_path, {"control.zeta_plt": [0.1, 0.2, 0.3],
                                  "control.nu_rot": [0.15, 0.2],
                                  "control.k_beta_strategy": ["zeta"]})
    out = tmp_path / "out"
    first = run_batch(load_study(path), out)
    assert first.written == 6
    # one loop (the zeta strategy's filters do not depend on the targets): one analysis of
    # the six tunings, one of the six files' gains (the gate)
    assert calls == {"tune_variants": 1, "variants": 6, "analyse": 1, "loops": 2,
                     "points": 1}
    calls.update(tune_variants=0, variants=0, analyse=0, loops=0, points=0)
    manifest = out / "manifest.json"
    before = (manifest.read_bytes(), manifest.stat().st_mtime_ns)
    again = run_batch(load_study(path), out)
    assert (again.written, again.skipped, calls["variants"]) == (0, 6, 0)
    # a resume that completes nothing new writes no bookkeeping either
    assert (manifest.read_bytes(), manifest.stat().st_mtime_ns) == before
    assert not (out / "manifest.journal").exists()
    pd.testing.assert_frame_equal(again.summary, first.summary)
    assert {k: [f.to_dict() for f in v] for k, v in again.findings.items()} == \
        {k: [f.to_dict() for f in v] for k, v in first.findings.items()}
    assert any(first.findings.values())


def test_interrupted_run_says_what_is_complete(tmp_path, example_dir):
    import json

    path = write_study(tmp_path, {"control.zeta_plt": [0.1, 0.15, 0.2, 0.25, 0.3]})
    out = tmp_path / "out"

    def interrupt_after_two(items, length):
        for k, item in enumerate(items):
            if k == 2:
                raise KeyboardInterrupt
            yield item

    with pytest.raises(KeyboardInterrupt):
        run_batch(load_study(path), out, progress=interrupt_after_two)
    manifest = json.loads((out / "manifest.json").read_text())["variants"]
    complete = [k for k, e in manifest.items() if e["status"] == "complete"]
    assert len(complete) == 2
    for vid in complete:
        assert (out / vid / "DISCON.IN").stat().st_size > 0
    assert not list(out.rglob("*.tmp")) and not (out / "manifest.journal").exists()
    rest = run_batch(load_study(path), out)
    assert (rest.written, rest.skipped) == (3, 2)


def test_failing_variants_are_reported_and_do_not_stop_the_others(tmp_path, example_dir):
    path = write_study(tmp_path, {"control.m_tau_g": [0.0, 1.5, 0.5]})
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["batch", str(path), "-o", str(out), "-q"])
    assert result.exit_code == 1, result.output
    summary = pd.read_csv(out / "summary.csv", keep_default_na=False, comment="#")
    bad = summary[summary["control.m_tau_g"] == 1.5].iloc[0]
    assert bad.status == "invalid" and "must be <= 1" in bad.error
    assert (summary.status == "ok").sum() == 2
    assert "Traceback" not in result.output
    # its resume completes nothing new: the manifest (invalid entry included) is left as is
    before = (out / "manifest.json").stat().st_mtime_ns
    again = run_batch(load_study(path), out)
    assert (again.written, again.skipped, again.failed) == (0, 2, 1)
    assert (out / "manifest.json").stat().st_mtime_ns == before


def test_write_failure_and_fail_fast(tmp_path, example_dir):
    case = example_dir / "case.yaml"
    case.write_text(case.read_text().replace("  rotor_radius: 120.97", ""))  # DISCON needs it
    path = write_study(tmp_path, {"control.zeta_plt": [0.1, 0.2]})
    result = run_batch(load_study(path), tmp_path / "out")
    assert result.failed == 2 and result.written == 0
    assert (result.summary.status == "failed").all()
    assert result.summary.error.str.contains("rotor_radius").all()
    with pytest.raises(InputError):
        run_batch(load_study(path), tmp_path / "out2", fail_fast=True)


def test_cli_analysis_only_filter_and_sort(tmp_path, example_dir):
    # the paper's zeta formula (the example case itself is the stable coupled design)
    path = write_study(tmp_path, {"control.nu_rot": [0.02, 0.05, 0.2],
                                  "control.k_beta_strategy": ["zeta"]})
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["batch", str(path), "-o", str(out), "--analysis-only",
                                       "--require-stable", "--sort-by",
                                       "zeta_plt_coupled_min"])
    # nu_rot = 0.02 gives k_P < 0 at every point: PC_GS_KP all positive, a sign ROSCO
    # misreads, so the listed variant fails the gate (exit 1) unless accepted on purpose;
    # the second run replaces the first's summary.csv, which needs --force
    # (the formula also misses the example's declared target on ROSCO's filtered loop:
    # damping_below_target, the error the gate gives the formula's files; and the slow PIs
    # overspeed on the case's full-order plant: overspeed)
    assert result.exit_code == 1 and "fails the gate" in result.output, result.output
    summary = pd.read_csv(out / "summary.csv", keep_default_na=False, comment="#")
    slow = summary["control.nu_rot"] == 0.02
    has_sign = summary.codes.str.split(";").apply(lambda codes: "sign" in codes)
    assert has_sign.tolist() == slow.tolist()
    result = CliRunner().invoke(main, ["batch", str(path), "-o", str(out), "--analysis-only",
                                       "--require-stable", "--sort-by",
                                       "zeta_plt_coupled_min", "--allow", "sign",
                                       "--allow", "damping_below_target", "--allow",
                                       "overspeed", "--force"])
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in out.iterdir()) == ["report.md", "summary.csv"]
    summary = pd.read_csv(out / "summary.csv", comment="#")
    assert (summary.n_unstable == 0).all()
    assert 0.2 not in summary["control.nu_rot"].tolist()  # unstable near rated
    assert summary.zeta_plt_coupled_min.is_monotonic_decreasing
    bad = CliRunner().invoke(main, ["batch", str(path), "-o", str(out), "--sort-by", "nope"])
    assert bad.exit_code == 2 and "nope" in bad.stderr


def test_written_files_equal_a_single_schedule_run(tmp_path, example_dir):
    from fowt_tune.outputs.files import tuning_files

    path = write_study(tmp_path, {"control.zeta_plt": [0.15, 0.3],
                                  "control.k_beta_strategy": ["zeta", "coupled"],
                                  "platform.pitch_damping": [0.0, 2e8]})
    study = load_study(path)
    out = tmp_path / "out"
    run_batch(study, out)
    base = load_case(example_dir / "case.yaml")
    for v in study.variants:
        alone = tuning_files(tune(with_overrides(base, v.values)), out / v.id, report=False)
        for file, text in alone.items():
            written = file.read_text()
            if file.name == "DISCON.IN":  # the header names the variant's values differently
                written, text = (
                    "\n".join(line for line in t.splitlines() if not line.startswith("!"))
                    for t in (written, text))
            assert written == text, (v.values, file.name)


def test_variants_are_named_by_their_varied_values(tmp_path, example_dir):
    """stderr, the JSON and report.md name a variant by its varied values (not only its
    hash id); a study of several base cases puts the case name first."""
    import json

    from fowt_tune.inputs.study import variant_label

    assert variant_label({"control.zeta_plt": 0.25, "control.nu_rot": 0.1}) == \
        "zeta_plt=0.25, nu_rot=0.1"
    assert variant_label({"turbine.name": "a", "platform.name": "b"}) == \
        "turbine.name=a, platform.name=b"  # the same last part: named in full
    assert variant_label({}) == "base case" and variant_label({}, "iea") == "iea"
    path = write_study(tmp_path, {"control.k_beta_strategy": ["zeta", "recommended"],
                                  "control.zeta_plt": [0.25]})
    study = load_study(path)
    assert [v.label for v in study.variants] == [
        "k_beta_strategy=zeta, zeta_plt=0.25", "k_beta_strategy=recommended, zeta_plt=0.25"]
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["batch", str(path), "-o", str(out), "-q",
                                       "--analysis-only"])
    assert result.exit_code == 1, result.output  # the paper's formula fails the gate
    failing = study.variants[0]
    assert (f"  {failing.label} ({failing.id}): fails the gate (damping_below_target, "
            "overspeed, unstable, unstable_full_order)") in result.stderr.splitlines()
    data = json.loads(CliRunner().invoke(main, ["batch", str(path), "-o", str(out), "-q",
                                                "--analysis-only", "--format", "json",
                                                "--force"]).stdout)
    by_id = {v["id"]: v for v in data["variants"]}
    for v in study.variants:
        assert by_id[v.id]["label"] == v.label and by_id[v.id]["values"] == v.values
    report = (out / "report.md").read_text()
    assert ("control.k_beta_strategy = recommended, control.zeta_plt = 0.25" in
            report.split("## Verdict", 1)[1])


def test_failing_variants_are_all_listed_or_counted(tmp_path, example_dir, monkeypatch):
    """Up to LISTED failing variants are named on stderr, then how many more there are."""
    from fowt_tune.cli import batch as batch_cli

    monkeypatch.setattr(batch_cli, "LISTED", 2)
    path = write_study(tmp_path, {"control.zeta_plt": [0.1, 0.15, 0.2, 0.25, 0.3],
                                  "control.k_beta_strategy": ["zeta"]})
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["batch", str(path), "-o", str(out), "-q",
                                       "--analysis-only"])
    named = [ln for ln in result.stderr.splitlines() if ln.endswith(")") and
             "fails the gate" in ln]
    assert result.exit_code == 1 and len(named) == 2, result.output
    assert f"  and 3 more failing the gate (all in {out / 'report.md'})" in result.stderr


def test_a_rerun_removes_its_own_stale_report_html_and_figure(tmp_path, example_dir):
    """report.html and study_damping.png of an earlier run of the same study go when the
    rerun does not write them; in a folder of another study nothing is removed."""
    path = write_study(tmp_path, {"control.zeta_plt": [0.1, 0.2]})
    out = tmp_path / "out"
    first = CliRunner().invoke(main, ["batch", str(path), "-o", str(out), "-q",
                                      "--no-schedules", "--report-format", "html",
                                      "--plots"])
    assert first.exit_code == 0, first.output
    assert (out / "report.html").is_file() and (out / "study_damping.png").is_file()
    again = CliRunner().invoke(main, ["batch", str(path), "-o", str(out), "-q",
                                      "--no-schedules"])
    assert again.exit_code == 0, again.output
    assert not (out / "report.html").exists() and not (out / "study_damping.png").exists()
    assert (out / "report.md").is_file() and (out / "summary.csv").is_file()
    # a folder that is no batch folder: --force writes into it and leaves its files alone
    other = tmp_path / "other"
    other.mkdir()
    (other / "report.html").write_text("<p>mine</p>")
    forced = CliRunner().invoke(main, ["batch", str(path), "-o", str(other), "-q",
                                       "--analysis-only", "--force"])
    assert forced.exit_code == 0, forced.output
    assert (other / "report.html").read_text() == "<p>mine</p>"
