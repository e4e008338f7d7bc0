"""report.md / report.html of `fowt-tune batch` (issue 17): a real 4-variant study of the
quick-start case; the report's ranking, numbers and gate counts are checked against summary.csv
read independently with pandas and the per-variant ``ok`` flags of ``--format json``."""

from __future__ import annotations

import base64
import json
import re
from collections import Counter

import pandas as pd
import pytest
from click.testing import CliRunner

from fowt_tune.cli.main import main
from tests.conftest import EXAMPLE_CASE
from tests.outputs.test_report_html import render_in_chromium


def _write_study(folder, vary):
    lines = [f"case: {EXAMPLE_CASE.as_posix()}", "vary:"]
    lines += [f"  {key}: [{', '.join(map(str, values))}]" for key, values in vary.items()]
    path = folder / "study.yaml"
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """The zeta_plt x k_beta_strategy study with its figure: (folder, --format json)."""
    root = tmp_path_factory.mktemp("study")
    path = _write_study(root, {"control.zeta_plt": [0.1, 0.25],
                               "control.k_beta_strategy": ["zeta", "coupled"]})
    out = root / "out"
    r = CliRunner().invoke(main, ["batch", str(path), "-o", str(out), "-q", "--format", "json",
                                  "--report-format", "html", "--plots"])
    assert r.exit_code in (0, 1), r.output
    return out, json.loads(r.stdout)


def _summary(out):
    return pd.read_csv(out / "summary.csv", comment="#", keep_default_na=False,
                       na_values=[""])


def _ranking(report):
    """The ranking table of report.md: list of {header: cell}."""
    section = report.split("## Ranking", 1)[1].split("\n## ", 1)[0]
    rows = [line for line in section.splitlines() if line.startswith("|")]

    def cells(line):
        return [c.strip().replace("\\|", "|")
                for c in re.split(r"(?<!\\)\|", line.strip()[1:-1])]

    head = cells(rows[0])
    return [dict(zip(head, cells(line))) for line in rows[2:]]


def _count(report, label):
    return int(re.search(rf"^- {label}: (\d+)", report, re.M).group(1))


def _tiers(doc):
    """0 a clean pass, 1 a pass below the default damping floor, 2 a failing variant."""
    return {v["id"]: 2 if not v["ok"] else
            1 if any(f["code"] == "damping_below_default_floor" for f in v["findings"]) else 0
            for v in doc["variants"]}


def test_report_ranks_the_summary_rows_by_gate_then_platform_damping(study):
    out, doc = study
    report = (out / "report.md").read_text()
    csv = _summary(out)
    rows = _ranking(report)
    expected = csv.sort_values("zeta_plt_coupled_min", ascending=False, kind="stable")
    tier = _tiers(doc)
    expected = expected.assign(tier=[tier[v] for v in expected["id"]]).sort_values(
        "tier", kind="stable")
    assert [r["id"].strip("`") for r in rows] == list(expected["id"])
    assert len(rows) == 4
    assert report.startswith("# Study report: study.yaml")
    for r in rows:
        row = csv.set_index("id").loc[r["id"].strip("`")]
        zeta = r["zeta_plt_coupled_min [-]"]
        assert zeta == f"{row['zeta_plt_coupled_min']:.4f}"        # to the printed precision
        assert float(r["at wind speed [m/s]"]) == row["zeta_plt_coupled_min_wind_speed"]
        assert int(r["n_unstable [-]"]) == row["n_unstable"]
        assert float(r["largest |Fl_Kp| [s]"]) == pytest.approx(row["max_abs_Fl_Kp"], rel=1e-5)
        assert r["k_beta_reachable [bool]"] == str(bool(row["k_beta_reachable"]))
        assert float(r["control.zeta_plt [-]"]) == row["control.zeta_plt"]
        assert r["control.k_beta_strategy [-]"] == row["control.k_beta_strategy"]
        codes = {c.strip("* ") for c in r["finding codes [-]"].split(",")}
        assert codes == set(row["codes"].split(";"))
    # the varied fields and their values
    assert "| `control.zeta_plt` | - | 0.1, 0.25 |" in report
    assert "| `control.k_beta_strategy` | - | zeta, coupled |" in report


def test_gate_counts_and_verdict_agree_with_the_json_and_summary_csv(study):
    out, doc = study
    report = (out / "report.md").read_text()
    csv = _summary(out)
    ok = {v["id"]: v["ok"] for v in doc["variants"]}
    assert set(ok) == set(csv["id"])
    status_ok = set(csv.loc[csv["status"] == "ok", "id"])
    assert _count(report, "variants listed in summary.csv") == len(csv)
    assert _count(report, r"analysed \(status ok\)") == len(status_ok)
    assert _count(report, r"invalid or failed \(status not ok\)") == len(csv) - len(status_ok)
    assert _count(report, "passing the gate") == sum(ok.values())
    assert _count(report, "failing the gate") == sum(1 for v, good in ok.items()
                                                     if not good and v in status_ok)
    # the study has a mix (else the verdict below is not tested)
    assert 0 < sum(ok.values()) < len(ok)
    gate = {r["id"].strip("`"): r["gate [-]"] for r in _ranking(report)}
    assert gate == {v: "pass" if good else "fail" for v, good in ok.items()}
    # an unstable point is an error of the gate: no variant with one passes
    for vid in csv.loc[csv["n_unstable"] > 0, "id"]:
        assert gate[vid] == "fail"
    ranked = csv.sort_values("zeta_plt_coupled_min", ascending=False, kind="stable")
    tier = _tiers(doc)
    best = min((v for v in ranked["id"] if ok[v]), key=lambda v: tier[v])
    verdict = report.split("## Verdict", 1)[1]
    assert verdict.strip().startswith(f"**`{best}`**")
    assert f"`{best}/DISCON.IN`" in verdict and (out / best / "DISCON.IN").is_file()
    assert "passes the gate" in verdict
    # json exit semantics: the run exits 1 exactly when some variant fails
    assert doc["ok"] is all(ok.values())


def test_no_passing_variant_names_the_most_common_blocking_codes(tmp_path):
    # -0.5 is below the plausibility limit of zeta_plt: an invalid variant
    path = _write_study(tmp_path, {"control.zeta_plt": [0.1, 0.25, -0.5],
                                   "control.k_beta_strategy": ["zeta", "coupled"]})
    out = tmp_path / "out"
    r = CliRunner().invoke(main, ["batch", str(path), "-o", str(out), "-q", "--analysis-only",
                                  "--strict", "--format", "json"])
    assert r.exit_code == 1, r.output
    doc = json.loads(r.stdout)
    assert not any(v["ok"] for v in doc["variants"])
    invalid = [v["id"] for v in doc["variants"] if v["status"] != "ok"]
    assert len(invalid) == 2
    tally = Counter()
    for v in doc["variants"]:  # --strict: errors and warnings block
        tally.update({f["code"] for f in v["findings"] if f["severity"] in ("error", "warning")})
    report = (out / "report.md").read_text()
    verdict = report.split("## Verdict", 1)[1]
    assert "No listed variant passes the gate" in verdict
    named = re.findall(r"`(\w[\w-]*)` \((\d+) of (\d+)\)", verdict)
    assert named and all(int(of) == 6 for _, _, of in named)
    assert {code: int(k) for code, k, _ in named}.items() <= tally.items()
    assert int(named[0][1]) == max(tally.values())  # the most common first
    assert "2 invalid or failed (e.g. `" in verdict
    # the (0.1, coupled) variant passes without --strict (test above) but has warnings
    assert _count(report, "failing the gate") == 4
    assert _count(report, r"invalid or failed \(status not ok\)") == 2
    assert "--strict" in report and "--analysis-only: no variant files" in report


def test_sort_by_and_require_stable_are_the_order_and_rows_of_summary_csv(tmp_path):
    path = _write_study(tmp_path, {"control.zeta_plt": [0.1, 0.25],
                                   "control.k_beta_strategy": ["zeta", "coupled"]})
    out = tmp_path / "out"
    r = CliRunner().invoke(main, ["batch", str(path), "-o", str(out), "-q", "--analysis-only",
                                  "--require-stable", "--sort-by", "max_abs_Fl_Kp",
                                  "--ascending"])
    assert r.exit_code in (0, 1), r.output
    csv = _summary(out)
    report = (out / "report.md").read_text()
    rows = _ranking(report)
    assert [r["id"].strip("`") for r in rows] == list(csv["id"])
    assert list(csv["max_abs_Fl_Kp"]) == sorted(csv["max_abs_Fl_Kp"])
    assert (csv["n_unstable"] == 0).all() and 0 < len(csv) < 4
    assert f"({4 - len(csv)} more hidden by --require-stable)" in report


def test_report_in_a_folder_that_is_not_a_batch_folder_needs_force(tmp_path):
    path = _write_study(tmp_path, {"control.zeta_plt": [0.1]})
    out = tmp_path / "out"
    out.mkdir()
    (out / "report.md").write_text("someone's notes\n")
    runner = CliRunner()
    r = runner.invoke(main, ["batch", str(path), "-o", str(out), "-q", "--analysis-only"])
    assert r.exit_code == 2 and r.stderr.startswith("error:") and "report.md" in r.stderr
    assert (out / "report.md").read_text() == "someone's notes\n"
    assert not (out / "summary.csv").exists()
    r = runner.invoke(main, ["batch", str(path), "-o", str(out), "-q", "--analysis-only",
                             "--force"])
    assert r.exit_code in (0, 1), r.output
    assert (out / "report.md").read_text().startswith("# Study report")


def test_escaped_bars_stay_inside_their_table_cell():
    from fowt_tune.outputs.html import markdown_to_html

    page = markdown_to_html("| a | largest \\|Fl_Kp\\| [s] |\n|---|---|\n| 1 | 2 |\n", ".")
    assert "<th>largest |Fl_Kp| [s]</th>" in page
    assert page.count("<th>") == page.count("<td>") == 2


def test_study_report_html_renders_in_chromium(chromium, study, tmp_path):
    out, _ = study
    page = (out / "report.html").read_text(encoding="utf-8")
    assert "href=" not in page and "<link" not in page
    # the one figure (zeta_plt is the one numeric field), inline and the same bytes as the PNG
    srcs = re.findall(r'<img [^>]*src="data:image/png;base64,([^"]+)"', page)
    assert len(srcs) == 1 and page.count("<img") == 1
    assert base64.b64decode(srcs[0]) == (out / "study_damping.png").read_bytes()
    assert "![zeta_plt_coupled_min of each variant](study_damping.png)" in \
        (out / "report.md").read_text()
    loaded, total, dom = render_in_chromium(chromium, page, tmp_path / "moved")
    assert loaded == total == 1
    ranking = dom.split("<h2>Ranking</h2>", 1)[1].split("<h2>", 1)[0]
    heads = re.findall(r"<th>(.*?)</th>", ranking)
    assert "largest |Fl_Kp| [s]" in heads
    body = re.findall(r"<tr>(.*?)</tr>", ranking.split("<tbody>", 1)[1])
    csv = _summary(out)
    assert len(body) == len(csv)
    for row in body:  # every row has one cell per header
        assert len(re.findall(r"<td>", row)) == len(heads)
    assert "Verdict" in dom and "passes the gate" in dom


def test_the_figure_needs_exactly_one_varied_numeric_field(tmp_path):
    from fowt_tune.inputs.study import load_study
    from fowt_tune.outputs.study_figure import numeric_field

    one = load_study(_write_study(tmp_path, {"control.zeta_plt": [0.1, 0.2],
                                             "control.k_beta_strategy": ["zeta", "coupled"]}))
    assert numeric_field(one) == "control.zeta_plt"
    two = load_study(_write_study(tmp_path, {"control.zeta_plt": [0.1, 0.2],
                                             "control.nu_rot": [0.2, 0.3]}))
    assert numeric_field(two) is None
    out = tmp_path / "out"
    r = CliRunner().invoke(main, ["batch", str(tmp_path / "study.yaml"), "-o", str(out),
                                  "--analysis-only", "--plots"])
    assert r.exit_code in (0, 1), r.output
    assert "note: --plots: no figure" in r.stderr and not (out / "study_damping.png").exists()
    assert "![" not in (out / "report.md").read_text()


def test_a_pass_below_the_default_floor_ranks_below_every_clean_pass():
    """ranked(): clean passes first, then passes with damping_below_default_floor (a
    warning: they pass without --strict), then failing and invalid variants; within a tier by
    zeta_plt_coupled_min, largest first. With --strict the floor warning fails."""
    from fowt_tune.findings import Finding
    from fowt_tune.outputs.study_report import ranked

    table = pd.DataFrame({"id": ["a", "b", "c", "d", "e"],
                          "status": ["ok", "ok", "ok", "ok", "invalid"],
                          "zeta_plt_coupled_min": [0.04, 0.2, 0.3, 0.1, float("nan")]})
    floor = Finding("damping_below_default_floor", "", "low", (11.0,))
    unstable = Finding("unstable", "", "unstable", (11.0,))
    findings = {"a": [floor], "b": [], "c": [unstable], "d": []}
    assert list(ranked(table, findings=findings)["id"]) == ["b", "d", "a", "c", "e"]
    assert list(ranked(table, findings=findings, strict=True)["id"]) == ["b", "d", "c", "a",
                                                                          "e"]
    assert list(ranked(table)["id"]) == ["c", "b", "d", "a", "e"]
