"""The five figures (issue 17): image snapshots, the data behind each figure, and `plot`
drawing from the folder's own files without re-tuning.

The image tests are snapshot tests (they catch a change, they do not prove the figure right;
the data tests below check what is drawn against schedule.csv, the DISCON.IN and the
analysis). The snapshots are committed under tests/outputs/figure_snapshot/ and compared with
``matplotlib.testing.compare.compare_images`` at an RMS tolerance of :data:`TOLERANCE` (0-255
grey levels): the figures use a fixed size, dpi and font (DejaVu Sans, shipped with
matplotlib) on the Agg backend, so only a change in what is drawn exceeds it. They are
drawn from a frozen copy of schedules/iea15_quickstart (schedule.csv, DISCON.IN) so that
regenerating the committed schedules does not move them. A test never writes them: after an
intended change, ``python tests/outputs/figure_snapshot/make_snapshot.py`` redraws them, in
the same commit.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

from fowt_tune.outputs import figure_data, plots
from fowt_tune.readers.discon import read_discon

from tests.conftest import EXAMPLE_CASE, ROOT, ROSCO_SHIPPED_DISCON

import matplotlib  # noqa: F401,E402  (a test dependency: missing is a failure)

SNAPSHOT = Path(__file__).parent / "figure_snapshot"
FROZEN = SNAPSHOT / "iea15_quickstart"
#: RMS difference allowed between a drawn figure and its snapshot [grey levels, 0-255].
TOLERANCE = 2.0


@pytest.fixture(scope="module")
def quick_data():
    from fowt_tune.inputs.case import load_case

    frame = figure_data.read_schedule_csv(FROZEN / "schedule.csv")
    return figure_data.figure_data(frame, read_discon(FROZEN / "DISCON.IN"),
                                   load_case(EXAMPLE_CASE))


def _lines(fig):
    return {line.get_gid(): line for ax in fig.axes for line in ax.get_lines()
            if line.get_gid()}


def _draw(name, data):
    fig = plots.new_figure()
    with plots.figure_style():
        draw = plots.DRAW[name]
        draw(fig, data)
    return fig


# --------------------------------------------------------------------------- images


@pytest.fixture(scope="module")
def drawn(quick_data, tmp_path_factory):
    """The five figures written once by write_plots."""
    out = tmp_path_factory.mktemp("figures")
    return out, plots.write_plots(quick_data, out)


@pytest.mark.parametrize("key", list(plots.FIGURES))
def test_figure_matches_its_snapshot(key, drawn):
    from matplotlib.testing.compare import compare_images

    out, written = drawn
    name = plots.FIGURES[key][0]
    actual = out / name
    assert actual in written
    expected = SNAPSHOT / name
    assert expected.is_file(), f"no snapshot {expected} (make_snapshot.py draws it)"
    result = compare_images(str(expected), str(actual), tol=TOLERANCE)
    assert result is None, result


def test_figures_drawn_twice_are_the_same_bytes(quick_data, drawn, tmp_path):
    out, written = drawn
    assert [p.name for p in written] == [name for name, _ in plots.FIGURES.values()]
    again = plots.write_plots(quick_data, tmp_path)
    for a, b in zip(written, again):
        assert a.read_bytes() == b.read_bytes(), a.name


def test_figures_from_precomputed_responses_are_the_same_bytes(quick_data, drawn, tmp_path,
                                                               monkeypatch):
    """compute_responses (by `plot` and `schedule --plots`) computes the root loci and Bodes
    the figures draw: drawing then computes none, and the images are the bytes drawn
    without it."""
    import dataclasses

    from fowt_tune.core import responses

    data = dataclasses.replace(quick_data, responses={})
    data = figure_data.compute_responses(data)
    assert sorted(kind for kind, _ in data.responses) == ["bode", "root_locus"]
    calls = []
    for name in ("root_locus", "wave_bode", "track_branches"):
        original = getattr(responses, name)
        monkeypatch.setattr(responses, name,
                            lambda *a, _f=original, _n=name, **k: calls.append(_n) or _f(*a, **k))
    written = plots.write_plots(data, tmp_path)
    assert calls == []
    for a, b in zip(drawn[1], written):
        assert a.read_bytes() == b.read_bytes(), a.name


# --------------------------------------------------------------------------- data behind them


def test_gain_schedule_lines_are_schedule_csv_and_the_discon_as_rosco_reads_it(quick_data):
    fig = _draw("gain_schedules", quick_data)
    lines = _lines(fig)
    frame = pd.read_csv(FROZEN / "schedule.csv", comment="#")
    above = frame[frame["above_rated"]]
    disc = read_discon(FROZEN / "DISCON.IN")
    angles = np.asarray(disc["PC_GS_angles"], float)
    for col in ("PC_GS_KP", "PC_GS_KI", "Fl_Kp"):
        line = lines[f"schedule:{col}"]
        np.testing.assert_array_equal(line.get_xdata(), above["wind_speed"].to_numpy())
        np.testing.assert_array_equal(line.get_ydata(), above[col].to_numpy())
    # the file's values as ROSCO interpolates them: PC_GS_* in blade pitch, Fl_Kp in wind speed
    for col in ("PC_GS_KP", "PC_GS_KI"):
        expected = np.interp(above["pitch"], angles, np.asarray(disc[col], float))
        np.testing.assert_allclose(lines[f"discon:{col}"].get_ydata(), expected, rtol=1e-12)
    fl = np.interp(above["wind_speed"], np.asarray(disc["Fl_U"], float),
                   np.asarray(disc["Fl_Kp"], float))
    np.testing.assert_allclose(lines["discon:Fl_Kp"].get_ydata(), fl, rtol=1e-12)
    # ROSCO's shipped file, the same interpolation of its own tables
    shipped = read_discon(ROSCO_SHIPPED_DISCON)
    ref = lines["reference:PC_GS_KP"]
    np.testing.assert_allclose(
        ref.get_ydata(), np.interp(above["pitch"], np.asarray(shipped["PC_GS_angles"], float),
                                   np.asarray(shipped["PC_GS_KP"], float)), rtol=1e-12)
    # region 3 on its own scale: no below-rated point drawn; k_tau_g all zero -> no panel
    assert lines["schedule:PC_GS_KP"].get_xdata().min() > frame.loc[~frame["above_rated"],
                                                                    "wind_speed"].max()
    assert (frame["k_tau_g"] == 0).all() and len(fig.axes) == 3
    for ax in fig.axes:
        assert "[" in ax.get_ylabel() and "[" in ax.get_xlabel()


def test_damping_lines_shading_and_nmpz_marks(quick_data):
    fig = _draw("damping", quick_data)
    lines = _lines(fig)
    frame = pd.read_csv(FROZEN / "schedule.csv", comment="#")
    above = frame[frame["above_rated"]]
    for col in ("zeta_plt_coupled", "zeta_plt_decoupled", "zeta_plt_ideal", "zeta0_plt",
                "zeta_plt_target"):
        np.testing.assert_array_equal(lines[f"schedule:{col}"].get_ydata(), above[col])
    # ROSCO's shipped tuning on the same loop model: its own verify_discon numbers
    from fowt_tune.inputs.case import load_case
    from fowt_tune.rosco.verify import verify_discon

    ref, _ = verify_discon(read_discon(ROSCO_SHIPPED_DISCON), load_case(EXAMPLE_CASE))
    np.testing.assert_allclose(lines["reference:zeta_plt_coupled"].get_ydata(),
                               ref["zeta_plt_coupled"], rtol=1e-12)
    # NMPZ ticks sit in a strip at the bottom (axes coordinates), at the NMPZ wind speeds
    om = lines["nmpz:omega_nmpz"]
    np.testing.assert_array_equal(om.get_xdata(), above.loc[above["omega_nmpz"], "wind_speed"])
    assert np.all(np.asarray(om.get_ydata()) < 0.1) and om.get_markersize() <= 5
    ax = fig.axes[0]
    assert "[-]" in ax.get_ylabel() and "[m/s]" in ax.get_xlabel()


def test_damping_shades_exactly_the_unstable_above_rated_points():
    frame = figure_data.read_schedule_csv(ROOT / "schedules" / "iea15_zeta_0.25" / "schedule.csv")
    assert frame["stable"].dtype == bool and frame["above_rated"].dtype == bool
    assert (~frame["stable"] & ~frame["above_rated"]).any()  # below-rated unstable rows exist
    data = figure_data.figure_data(frame, None, None)
    fig = _draw("damping", data)
    spans = [p for p in fig.axes[0].patches if str(p.get_gid()).startswith("shade:")]
    covered = []
    for patch in spans:
        if hasattr(patch, "get_width"):  # a Rectangle (matplotlib >= 3.9)
            lo, hi = patch.get_x(), patch.get_x() + patch.get_width()
        else:  # a Polygon
            x = np.asarray(patch.get_xy())[:, 0]
            lo, hi = float(np.min(x)), float(np.max(x))
        covered += [w for w in frame["wind_speed"] if lo < w < hi]
    expected = frame["wind_speed"][frame["above_rated"] & ~frame["stable"]].tolist()
    assert sorted(covered) == expected


def test_pole_zero_colours_every_point_by_wind_speed(quick_data):
    fig = _draw("pole_zero", quick_data)
    ax = fig.axes[0]
    colls = {c.get_gid(): c for c in ax.collections if c.get_gid()}
    frame = quick_data.columns
    ws = frame["wind_speed"][frame["above_rated"]]
    poles = colls["poles"]
    n_states = len(poles.get_offsets()) // len(ws)
    np.testing.assert_array_equal(poles.get_array(), np.repeat(ws, n_states))
    # the zeros' edge colours are the colour bar's colour of their wind speed (RHP ones too)
    zeros = colls["zeros:omega"]
    cmap, norm = poles.get_cmap(), poles.norm
    per = len(zeros.get_offsets()) // len(ws)
    np.testing.assert_allclose(zeros.get_edgecolors(), cmap(norm(np.repeat(ws, per))))
    assert len(fig.axes) == 2 and "wind speed [m/s]" in fig.axes[1].get_ylabel()


def test_root_locus_follows_the_mode_and_passes_through_the_file_s_loop(quick_data):
    points = figure_data.locus_points(quick_data)
    loci = figure_data.root_loci(quick_data, points)
    frame = quick_data.columns
    for i, rl in zip(points, loci):
        branches, ip, _, k0 = figure_data.tracked_locus(rl)
        assert rl.k_beta[k0] == pytest.approx(frame["k_beta"][i], rel=1e-12)
        lam = branches[k0, ip]
        # at the file's k_beta the followed mode is schedule.csv's real-loop platform mode
        assert -lam.real / abs(lam) == pytest.approx(frame["zeta_plt_coupled"][i],
                                                     rel=1e-6)
        assert abs(lam) == pytest.approx(frame["nu_plt_coupled"][i], rel=1e-6)
        # and it is continuous: no step larger than a tenth of the branch's extent
        steps = np.abs(np.diff(branches[:, ip]))
        extent = np.ptp(branches[:, ip].real) + np.ptp(branches[:, ip].imag)
        assert steps.max() < 0.1 * extent


def test_track_branches_follows_crossing_modes_not_their_order():
    from fowt_tune.core.responses import track_branches

    k = np.linspace(0.0, 1.0, 101)
    a = -0.1 + 1j * (0.5 + k)        # rises through b at k = 0.5
    b = -0.2 + 1j * (1.5 - k)
    c = -1.0 - 0.3 * k + 0j
    truth = np.stack([a, b, c], axis=1)
    rng = np.random.default_rng(3)
    shuffled = np.array([row[rng.permutation(3)] for row in truth])
    shuffled[0] = truth[0]
    out = track_branches(shuffled)
    np.testing.assert_array_equal(out, truth)
    # sorting by imaginary part (a label) would swap a and b after the crossing
    by_label = np.sort_complex(shuffled)
    assert not np.array_equal(by_label[:, 1], truth[:, 0])


def test_track_branches_keeps_each_row_a_permutation():
    from fowt_tune.core.responses import track_branches

    rng = np.random.default_rng(5)
    lam = rng.normal(size=(30, 6)) + 1j * rng.normal(size=(30, 6))
    out = track_branches(lam)
    for row_in, row_out in zip(lam, out):
        np.testing.assert_array_equal(np.sort_complex(row_in), np.sort_complex(row_out))


# --------------------------------------------------------------------------- plot never re-tunes


def test_plot_draws_the_folder_not_a_re_tuning(tmp_path):
    """`schedule --plots` with one set of overrides, then `plot` with other overrides and
    the case as is: the figures are identical to the first ones (drawn from the folder)."""
    from matplotlib.testing.compare import compare_images

    from fowt_tune.cli.main import main

    out = tmp_path / "out"
    runner = CliRunner()
    r = runner.invoke(main, ["schedule", str(EXAMPLE_CASE), "-o", str(out), "--strategy",
                             "zeta", "--zeta-plt", "0.1", "--plots", "-q", "--allow",
                             "unstable", "--allow", "damping_below_target"])
    assert r.exit_code in (0, 1), r.output
    listed = r.stdout.strip().splitlines()[-1].removeprefix("wrote ").split(", ")
    assert {Path(f).name for f in listed} >= {name for name, _ in plots.FIGURES.values()}
    first = tmp_path / "first"
    first.mkdir()
    for name, _ in plots.FIGURES.values():
        shutil.copyfile(out / name, first / name)
    r = runner.invoke(main, ["plot", str(out), "--case", str(EXAMPLE_CASE), "--strategy",
                             "coupled", "--zeta-plt", "0.3", "--force"])
    assert r.exit_code == 0, r.output
    assert "ignored" in r.stderr and "never re-tunes" in r.stderr
    for name, _ in plots.FIGURES.values():
        assert compare_images(str(first / name), str(out / name), tol=0) is None, name
    # and the curves are the folder's: its k_beta (strategy zeta 0.1), not the case's design
    frame = figure_data.read_schedule_csv(out / "schedule.csv")
    from fowt_tune.inputs.case import load_case

    data = figure_data.figure_data(frame, read_discon(out / "DISCON.IN"), load_case(EXAMPLE_CASE))
    above = frame["above_rated"]
    np.testing.assert_allclose(np.asarray(data.gains.k_beta)[above],
                               frame["k_beta"][above], rtol=1e-5)
    assert np.allclose(frame["zeta_plt_decoupled"][above], 0.1)


def test_plot_without_a_case_draws_what_the_folder_holds(tmp_path):
    from fowt_tune.cli.main import main

    out = tmp_path / "folder"
    out.mkdir()
    for name in ("schedule.csv", "DISCON.IN"):
        shutil.copyfile(FROZEN / name, out / name)  # the header's case path does not resolve
    r = CliRunner().invoke(main, ["plot", str(out)])
    assert r.exit_code == 0, r.output
    assert (out / "gain_schedules.png").is_file() and (out / "platform_damping.png").is_file()
    assert not (out / "root_locus.png").exists() and "give --case" in r.stderr
    # the note on the header's case file (the folder is read in a forked child while
    # matplotlib imports) is printed by the command itself
    assert "DISCON.IN names the case file" in r.stderr and "which does not exist" in r.stderr


def test_plot_refuses_a_case_with_other_operating_points(tmp_path):
    from fowt_tune.cli.main import main

    out = tmp_path / "folder"
    out.mkdir()
    frame = pd.read_csv(FROZEN / "schedule.csv")
    frame["wind_speed"] += 0.5
    frame.to_csv(out / "schedule.csv", index=False)
    shutil.copyfile(FROZEN / "DISCON.IN", out / "DISCON.IN")
    r = CliRunner().invoke(main, ["plot", str(out), "--case", str(EXAMPLE_CASE)])
    assert r.exit_code == 2 and r.stderr.startswith("error:") and "operating points" in r.stderr
    assert not list(out.glob("*.png"))


def test_plot_names_a_broken_schedule_csv_and_writes_nothing(tmp_path):
    from fowt_tune.cli.main import main

    out = tmp_path / "folder"
    out.mkdir()
    lines = [x for x in (FROZEN / "schedule.csv").read_text().splitlines()
             if not x.startswith("#")]
    header, row = lines[0].split(","), lines[4].split(",")
    row[header.index("stable")] = "perhaps"
    lines[4] = ",".join(row)
    (out / "schedule.csv").write_text("\n".join(lines) + "\n")
    r = CliRunner().invoke(main, ["plot", str(out)])
    assert r.exit_code == 2 and r.stderr.startswith("error:"), r.output
    assert f"line 5, column {header.index('stable') + 1}" in r.stderr and "'perhaps' is not True or False" in r.stderr
    assert "Traceback" not in r.output and not list(out.glob("*.png"))
    (out / "schedule.csv").write_text("wind_speed,k_P\n12,1\n")
    r = CliRunner().invoke(main, ["plot", str(out)])
    assert r.exit_code == 2 and "missing" in r.stderr and "above_rated" in r.stderr


def test_sweep_plots_label_every_axis_with_its_unit(tmp_path):
    from fowt_tune.cli.sweep_output import SWEEP_LABELS, sweep_plots

    cols = list(SWEEP_LABELS)
    done = pd.DataFrame({"tuning": ["a", "a", "b", "b"], "wind_speed": [12.0, 14.0, 12.0, 14.0],
                         **{c: [1.0, 2.0, 3.0, 4.0] for c in cols}})
    paths = sweep_plots(done, tmp_path / "sweep.csv", cols, {c: 1.0 for c in cols})
    assert [p.name for p in paths] == [f"sweep_{c}.png" for c in cols]
    assert all(p.read_bytes()[:4] == b"\x89PNG" for p in paths)
    assert all(re.search(r"\[[^\]]+\]$", SWEEP_LABELS[c]) for c in cols)


def test_bode_curves_are_normalised_by_the_static_gain(quick_data):
    """|φ/w|·K_t/(dTaw/dw) → 1 as ω → 0 (a rate feedback and a speed loop add no static
    platform moment): every curve starts at 1, and the band is [ν/√2, √2·ν]."""
    fig = plots.new_figure()
    with plots.figure_style():
        plots.draw_bode(fig, quick_data)
    nu = quick_data.col("nu_plt")[0]
    for ax in fig.axes:
        curves = [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 10]
        assert len(curves) >= 4
        for line in curves:
            assert line.get_ydata()[0] == pytest.approx(1.0, rel=0.02)
        band = [p for p in ax.patches if p.get_label() == "I_damped"][0]
        assert band.get_x() == pytest.approx(nu / np.sqrt(2), rel=1e-9)
        assert band.get_x() + band.get_width() == pytest.approx(nu * np.sqrt(2), rel=1e-9)
        assert "[rad/s]" in ax.get_xlabel()
    assert "[-]" in fig.axes[0].get_ylabel()


def _folder_data(name):
    """FigureData of a committed schedules/ folder with its case's plant."""
    from fowt_tune.inputs.case import load_case

    folder = ROOT / "schedules" / name
    frame = figure_data.read_schedule_csv(folder / "schedule.csv")
    return figure_data.figure_data(frame, read_discon(folder / "DISCON.IN"),
                                   load_case(EXAMPLE_CASE))


def _titles(fig):
    return " ".join([fig._suptitle.get_text() if fig._suptitle else ""]
                    + [ax.get_title() for ax in fig.axes])


@pytest.mark.parametrize("key", ["damping", "bode", "pole_zero", "root_locus"])
def test_each_loop_figure_names_the_loop_it_draws(key, quick_data):
    fig = _draw(key, quick_data)
    assert "ROSCO's loop with this DISCON.IN" in _titles(fig)
    frame = figure_data.read_schedule_csv(FROZEN / "schedule.csv")
    paper = figure_data.figure_data(frame, None, None)  # no file: the paper's loop
    assert "the paper's loop" in _titles(_draw("damping", paper))


def test_damping_marks_each_unstable_point_on_its_loop_s_curve():
    """A × on the real-loop curve where schedule.csv's `stable` is false, on the paper's
    loop where `stable_ideal` is, on the reference where its own analysis says so."""
    data = _folder_data("iea15_zeta_0.25")
    lines = _lines(_draw("damping", data))
    frame = pd.read_csv(ROOT / "schedules" / "iea15_zeta_0.25" / "schedule.csv", comment="#")
    above = frame[frame["above_rated"]]
    for col, flag in (("zeta_plt_coupled", "stable"), ("zeta_plt_ideal", "stable_ideal")):
        bad = above[~above[flag]]
        assert len(bad)  # the paper's formula with ROSCO's PI: unstable near rated
        mark = lines[f"unstable:{col}"]
        np.testing.assert_array_equal(mark.get_xdata(), bad["wind_speed"])
        np.testing.assert_array_equal(mark.get_ydata(), bad[col])
    ref = data.reference.columns
    if (~np.asarray(ref["stable"], bool)).any():
        assert "unstable:reference" in lines
    else:
        assert "unstable:reference" not in lines
    # the quick start is stable everywhere: no mark on its curve
    assert "unstable:zeta_plt_coupled" not in _lines(_draw("damping", _folder_data(
        "iea15_quickstart")))


def test_damping_axis_covers_the_compared_tunings_and_marks_outliers(quick_data):
    """The axis spans this file's real-loop damping and the reference's; an outlier of a
    compared tuning is clipped and drawn as a triangle on the axis edge with its value; a
    reference curve (the paper's formula and loop) leaving that band says so in the legend."""
    fig = _draw("damping", quick_data)
    lo, hi = fig.axes[0].get_ylim()
    rows = quick_data.above
    ours = quick_data.col("zeta_plt_coupled", rows)
    ref = np.asarray(quick_data.reference.columns["zeta_plt_coupled"], float)
    assert lo <= min(ours.min(), ref.min()) and hi >= max(ours.max(), ref.max())
    assert hi - lo <= 1.2 * (max(ours.max(), ref.max(), 0.27) - min(ours.min(), ref.min(), 0))

    columns = {k: np.array(v, copy=True) for k, v in quick_data.columns.items()}
    i, j = rows[3], rows[5]
    columns["zeta_plt_coupled"][i] = -0.9   # an outlier of this tuning
    columns["zeta_plt_ideal"][j] = 1.7      # another curve far above the band
    from dataclasses import replace

    data = replace(quick_data, columns=columns, responses={})
    fig = _draw("damping", data)
    lo2, hi2 = fig.axes[0].get_ylim()
    assert lo2 > -0.9 and hi2 < 1.7 and (lo2, hi2) == pytest.approx((lo, hi), abs=0.05)
    lines = _lines(fig)
    w = quick_data.col("wind_speed")
    low = lines["outside:zeta_plt_coupled:below"]
    assert list(low.get_xdata()) == [w[i]] and low.get_marker() == "v"
    assert "outside:zeta_plt_coupled:above" not in lines
    assert not any(gid.startswith("outside:zeta_plt_ideal") for gid in lines)
    ideal = lines["schedule:zeta_plt_ideal"]
    beyond = int(np.sum((ideal.get_ydata() > hi2) | (ideal.get_ydata() < lo2)))
    assert beyond >= 1 and ideal.get_label().endswith(
        f"({beyond} of {len(rows)} points beyond the axis)")
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert texts == ["-0.9"]


def test_bode_marks_the_curves_of_unstable_loops():
    """Each coupled curve's loop is checked: dotted and labelled UNSTABLE where the loop
    ROSCO runs is unstable. The verdicts agree with the committed schedules' own analysis:
    the paper's formula (tuned k_beta) is unstable at 11 and 17 m/s and stable at 24, and
    k_beta = 0 (the reference schedule) likewise."""
    data = _folder_data("iea15_zeta_0.25")
    points = figure_data.locus_points(data)
    bodes = figure_data.figure_responses(data, "bode", points)
    tuned = pd.read_csv(ROOT / "schedules" / "iea15_zeta_0.25" / "schedule.csv", comment="#")
    zero = pd.read_csv(ROOT / "schedules" / "iea15_reference" / "schedule.csv", comment="#")
    for i, bode in zip(points, bodes):
        assert list(bode.stable) == [bool(zero["stable"][i]), bool(tuned["stable"][i])]
    assert not all(b.stable.all() for b in bodes) and any(b.stable.all() for b in bodes)
    fig = plots.new_figure()
    with plots.figure_style():
        plots.draw_bode(fig, data, points)
    for ax, bode in zip(fig.axes, bodes):
        for j, ok in enumerate(bode.stable):
            state = "stable" if ok else "unstable"
            line = next(ln for ln in ax.get_lines()
                        if ln.get_gid() == f"bode:coupled:{j}:{state}")
            assert (line.get_linestyle() == ":") == (not ok)
            assert ("UNSTABLE" in line.get_label()) == (not ok)


def test_plot_reference_puts_the_reference_s_table_into_report_md(tmp_path, monkeypatch):
    """`plot DIR --case CASE --reference FILE` replaces report.md's "DISCON.IN as written"
    table by one with the reference's columns: its PC_GS_KP / PC_GS_KI interpolated in blade
    pitch at each point (np.interp on the file's own PC_GS_angles), its Fl_Kp, and its
    real-loop damping and stability, which are those of the reference's own committed tuning
    of the same case (schedules/iea15_zeta_0.25/schedule.csv). The figures are not what this
    test is about: drawing them is skipped."""
    from fowt_tune.cli.main import main
    from fowt_tune.outputs import review

    out = tmp_path / "quick"
    out.mkdir()
    for name in ("schedule.csv", "DISCON.IN", "report.md"):
        shutil.copyfile(ROOT / "schedules" / "iea15_quickstart" / name, out / name)
    before = (out / "report.md").read_text()
    assert "| ROSCO PC_GS_KP [s] |" in before  # the quick start's report: ROSCO's file beside
    monkeypatch.setattr(figure_data, "compute_responses", lambda data: data)
    monkeypatch.setattr(plots, "write_plots", lambda data, outdir, force=False: [])
    ref_folder = ROOT / "schedules" / "iea15_zeta_0.25"
    r = CliRunner().invoke(main, ["plot", str(out), "--case", str(EXAMPLE_CASE),
                                  "--reference", str(ref_folder / "DISCON.IN"), "--force"])
    assert r.exit_code == 0, r.output
    text = (out / "report.md").read_text()
    assert text.count(review.VALUES_HEADING) == 1
    section = text.split(review.VALUES_HEADING, 1)[1].split("\n## ", 1)[0]
    rows = [ln for ln in section.splitlines() if ln.startswith("| ")]
    head = [c.strip() for c in rows[0].strip("|").split("|")]
    assert head[-5:] == ["reference PC_GS_KP [s]", "reference PC_GS_KI [-]",
                         "reference Fl_Kp [s]", "reference ζ_plt real loop", "reference stable"]
    table = {float(r.split("|")[1]): [c.strip() for c in r.strip("|").split("|")]
             for r in rows[1:] if r.split("|")[1].strip().replace(".", "").isdigit()}
    frame = pd.read_csv(out / "schedule.csv", comment="#")
    theirs = pd.read_csv(ref_folder / "schedule.csv", comment="#")
    ref = read_discon(ref_folder / "DISCON.IN")
    above = frame[frame["above_rated"]]
    assert sorted(table) == list(above["wind_speed"])
    for _, row in above.iterrows():
        cells = table[float(row["wind_speed"])]
        kp = np.interp(row["pitch"], ref["PC_GS_angles"], ref["PC_GS_KP"])
        ki = np.interp(row["pitch"], ref["PC_GS_angles"], ref["PC_GS_KI"])
        assert float(cells[-5]) == pytest.approx(kp, rel=5e-4)
        assert float(cells[-4]) == pytest.approx(ki, rel=5e-4)
        mine = theirs[theirs["wind_speed"] == row["wind_speed"]].iloc[0]
        fl = np.interp(row["wind_speed"], ref["Fl_U"], ref["Fl_Kp"]) if np.size(
            ref["Fl_Kp"]) > 1 else float(np.ravel(ref["Fl_Kp"])[0])
        assert float(cells[-3]) == pytest.approx(fl, rel=5e-4)
        assert float(cells[-2]) == pytest.approx(mine["zeta_plt_coupled"], rel=5e-4, abs=1e-4)
        assert cells[-1] == ("yes" if mine["stable"] else "no")
    assert "| ROSCO PC_GS_KP [s] |" not in text and "reference `" in section
