"""report.md for a design review and report.html (issue 17): the file's values as written,
the same findings as the DISCON.IN header, ROSCO's own tuning beside ours, a verdict; the HTML
page self-contained and rendered by headless Chromium with every figure loaded."""

from __future__ import annotations

import re
import shutil
import subprocess

import numpy as np
import pytest
from click.testing import CliRunner

from fowt_tune.readers.discon import read_discon

from tests.conftest import EXAMPLE_CASE, ROSCO_SHIPPED_DISCON

#: Script added to a copy of report.html: writes "<loaded>/<total>" images into the DOM.
LOADED_PROBE = ('<script>window.addEventListener("load",function(){var im=document.images,'
                'ok=0;for(var i=0;i<im.length;i++){if(im[i].complete&&im[i].naturalWidth>0)'
                'ok++;}var d=document.createElement("div");d.id="fowt-loaded";'
                'd.textContent=ok+"/"+im.length;document.body.appendChild(d);});</script>')


def render_in_chromium(chromium, page, folder):
    """Load an HTML page in headless Chromium (the executable ``chromium``, from the fixture
    of that name) from ``folder`` (away from any PNG beside the report) with
    :data:`LOADED_PROBE`; returns (images loaded, images, the rendered DOM)."""
    alone = folder / "report.html"
    alone.parent.mkdir(parents=True, exist_ok=True)
    alone.write_text(page.replace("</body>", LOADED_PROBE + "</body>"), encoding="utf-8")
    done = subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu",
                           "--virtual-time-budget=10000", "--dump-dom", alone.as_uri()],
                          capture_output=True, text=True, timeout=180)
    m = re.search(r'id="fowt-loaded">(\d+)/(\d+)<', done.stdout)
    assert m, f"Chromium did not run the probe: {done.stderr[-2000:]}"
    return int(m.group(1)), int(m.group(2)), done.stdout


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """`schedule --plots --report-format html` of the quick-start case."""
    from fowt_tune.cli.main import main

    out = tmp_path_factory.mktemp("review") / "out"
    r = CliRunner().invoke(main, ["schedule", str(EXAMPLE_CASE), "-o", str(out), "--plots",
                                  "--report-format", "html", "-q"])
    assert r.exit_code == 0, r.output
    return out


def _header_codes(text):
    return {m.group(1) for m in re.finditer(r"^!\s+(?:WARNING|ERROR|NOTE) \[(\w+)\]", text,
                                            re.M)}


def _report_codes(text):
    section = text.split("## Findings", 1)[1].split("\n## ", 1)[0]
    return {m.group(1) for m in re.finditer(r"^- \*\*\w+\*\* `(\w+)`", section, re.M)}


def test_header_and_report_list_the_same_findings_as_the_gate(folder):
    from fowt_tune.inputs.case import load_case
    from fowt_tune.rosco.verify import gate

    header = (folder / "DISCON.IN").read_text()
    report = (folder / "report.md").read_text()
    _, findings = gate(read_discon(folder / "DISCON.IN"), load_case(EXAMPLE_CASE))
    codes = {f.code for f in findings}
    assert codes and _header_codes(header) == codes == _report_codes(report)
    # below rated ROSCO's pitch loop is off: neither the header nor the report flags points there
    assert not re.search(r"WARNING at (5|6|7|8|9|10) m/s", header)


def test_report_tabulates_the_file_as_written_next_to_ours_and_rosco_s(folder):
    report = (folder / "report.md").read_text()
    disc = read_discon(folder / "DISCON.IN")
    shipped = read_discon(ROSCO_SHIPPED_DISCON)
    table = report.split("## DISCON.IN as written, next to our gains", 1)[1]
    rows = [r for r in table.splitlines() if re.match(r"^\| \d", r)]
    import pandas as pd

    sched = pd.read_csv(folder / "schedule.csv", comment="#")
    above = sched[sched["above_rated"]].reset_index(drop=True)
    assert len(rows) >= len(above)
    for row, (_, point) in zip(rows, above.iterrows()):
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert float(cells[0]) == point["wind_speed"]
        kp = np.interp(point["pitch"], disc["PC_GS_angles"], disc["PC_GS_KP"])
        assert float(cells[1]) == pytest.approx(kp, rel=1e-3)        # PC_GS_KP as written
        assert float(cells[2]) == pytest.approx(-kp, rel=1e-3)       # our k_P = -PC_GS_KP
        fl = np.interp(point["wind_speed"], disc["Fl_U"], disc["Fl_Kp"])
        assert float(cells[5]) == pytest.approx(fl, rel=1e-3)
        ref_kp = np.interp(point["pitch"], shipped["PC_GS_angles"], shipped["PC_GS_KP"])
        assert float(cells[9]) == pytest.approx(ref_kp, rel=1e-3)   # ROSCO's own file
    for name in ("F_LPFCornerFreq", "F_FlCornerFreq", "F_FlHighPassFreq", "F_NotchFreqs",
                 "PA_Mode"):
        assert f"| {name} |" in report
    assert "## Verdict" in report and "passes the gate" in report


def test_report_says_why_no_stable_k_beta_exists(tmp_path):
    from fowt_tune.outputs.review import unstable_reasons

    class Result:
        columns = {"wind_speed": np.array([12.0, 13.0]), "above_rated": np.array([True, True]),
                   "k_beta_stable_min": np.array([np.nan, 1.0]),
                   "k_beta_stable_max": np.array([np.nan, 9.0]),
                   "zeta_plt_coupled": np.array([-0.05, 0.1]),
                   "zeta_rot_coupled": np.array([0.7, 0.7]), "k_P": np.array([1.0, 1.0]),
                   "k_I": np.array([0.1, 0.1]), "max_real_eig": np.array([0.01, -0.02])}

    lines = unstable_reasons(Result())
    assert len(lines) == 1 and lines[0].startswith("- 12 m/s") and "platform mode" in lines[0]
    assert "PC_GS_KP = -1" in lines[0]


def test_report_html_is_self_contained_and_loads_every_figure_in_chromium(chromium, folder,
                                                                         tmp_path):
    page = (folder / "report.html").read_text(encoding="utf-8")
    srcs = re.findall(r'<img [^>]*src="([^"]+)"', page)
    assert len(srcs) == 5 and all(s.startswith("data:image/png;base64,") for s in srcs)
    assert "href=" not in page and "<link" not in page  # nothing outside the file
    # away from the PNGs: must still render them
    loaded, total, dom = render_in_chromium(chromium, page, tmp_path / "moved")
    assert loaded == total == 5
    assert "<table>" in dom and "Verdict" in dom


def test_plot_report_format_html_refreshes_the_page(folder, tmp_path):
    from fowt_tune.cli.main import main

    out = tmp_path / "copy"
    shutil.copytree(folder, out)
    runner = CliRunner()
    r = runner.invoke(main, ["plot", str(out), "--case", str(EXAMPLE_CASE), "--report-format",
                             "html"])
    assert r.exit_code == 2 and "exists already" in r.stderr  # PNGs and report.html are there
    (out / "report.html").unlink()
    r = runner.invoke(main, ["plot", str(out), "--case", str(EXAMPLE_CASE), "--report-format",
                             "html", "--force"])
    assert r.exit_code == 0, r.output
    page = (out / "report.html").read_text()
    assert page.count("data:image/png;base64,") == 5
