"""Where the tower-load gap to ROSCO's shipped tuning comes from (slow, on demand; CI does not
run it): ``python benchmarks/bench_openfast_attribution.py [--speed 18] [--seed 1]``.

Flies, in OpenFAST with ROSCO 2.10.6's libdiscon, the same turbulent wind and sea as the
comparison of ``bench_openfast_campaign.py`` (IEC Kaimal B, JONSWAP, 700 s, statistics over
100–700 s), one file at a time:

* ``rosco``: ROSCO 2.10.6's shipped IEA-15 UMaineSemi file;
* ``recommended``: the committed quick start (``k_beta_strategy: recommended``, the paper's
  PI law);
* ``recommended+notch``, ``recommended+speed_filter``, ``recommended+speed_filter+actuator``: that
  file with one group of ROSCO's shipped parameters copied in (gains unchanged): the
  tower-top notch, the generator-speed low-pass, and the low-pass plus the pitch-actuator
  filter;
* ``speed_pi_filtered``: ``fowt-tune schedule --speed-pi filtered`` of the quick start (the PI
  roots placed on ROSCO's filtered rotor loop);
* ``rosco_loop``: ``fowt-tune schedule --template`` ROSCO's file ``--speed-pi filtered``, the
  recommended design for ROSCO's own loop (every parameter but the gain schedules and
  floating-feedback filter is ROSCO's).

With ``--decays`` it also flies free decays at 16 m/s (still water, +2° released, 100 s, as
the campaign's) of ROSCO's file with Fl_Kp set to :data:`DECAY_FL_KP`, of ``rosco_loop``
and of ``recommended``, and writes the fitted damping beside the linear model's (``check
--case``: ``zeta_plt_coupled`` of the file's loop at 16 m/s) to ``decays.csv``.

For each flight it writes the campaign's statistics and, from the ``.outb``, the standard
deviation of the tower-base moment TwrBsMyt, of the platform pitch and of the blade pitch in
frequency bands, to ``examples/iea15_volturnus/openfast/attribution/results.csv``, and prints
the Markdown table of the README there. Needs ``$FOWT_TUNE_OPENFAST`` and
``$FOWT_TUNE_TURBSIM`` (or ``openfast``/``turbsim`` on PATH); run folders go to ``--rundir``
(default ``examples/iea15_volturnus/openfast/runs``, git-ignored) and finished flights are
resumed.
"""

from __future__ import annotations

import argparse
import csv
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_openfast_campaign as campaign  # noqa: E402

HERE = campaign.OUT / "attribution"
#: ROSCO 2.10.6's shipped values copied into the paper-PI file, per variant.
ROSCO_NOTCH = {"F_NumNotchFilts": 1, "F_NotchFreqs": (3.355,), "F_NotchBetaNum": (0.0,),
               "F_NotchBetaDen": (0.25,), "F_TwrTopNotch_N": 1, "F_TwrTopNotch_Ind": (1,)}
ROSCO_SPEED_FILTER = {"F_LPFType": 2, "F_LPFCornerFreq": 1.0081, "F_LPFDamping": 0.7}
ROSCO_ACTUATOR = {"PA_Mode": 2, "PA_CornerFreq": 1.5708, "PA_Damping": 0.707}
#: Fl_Kp of ROSCO's file in the decays (ROSCO ships −9.1984). [s]
DECAY_FL_KP = (-3.0, -5.8, -9.1984, -16.0)
DECAY_SPEED = 16.0
#: Frequency bands of the spectral breakdown. [Hz]
BANDS = ((0.0, 0.02), (0.02, 0.05), (0.05, 0.12), (0.12, 0.3), (0.3, 0.7), (0.7, 10.0))


def variants(folder):
    """The DISCON.IN files flown, by label (the patched ones written into ``folder``)."""
    from fowt_tune.rosco.writer import patch_template

    folder.mkdir(parents=True, exist_ok=True)
    files = {"rosco": campaign.TUNINGS["rosco"], "recommended": campaign.TUNINGS["recommended"]}
    perf = str((ROOT / "examples" / "iea15_volturnus" / "Cp_Ct_Cq.IEA15MW.txt").resolve())
    base = Path(campaign.TUNINGS["recommended"]).read_text()
    for label, values in (("recommended+notch", ROSCO_NOTCH),
                          ("recommended+speed_filter", ROSCO_SPEED_FILTER),
                          ("recommended+speed_filter+actuator",
                           {**ROSCO_SPEED_FILTER, **ROSCO_ACTUATOR})):
        path = folder / f"{label}_DISCON.IN"
        path.write_text(patch_template(base, values, perf_name=perf))
        files[label] = path
    for label, extra in (("speed_pi_filtered", []),
                         ("rosco_loop", ["--template", str(campaign.TUNINGS["rosco"])])):
        out = folder / label
        subprocess.run([sys.executable, "-m", "fowt_tune", "schedule", str(campaign.CASE), "-o",
                        str(out), "--speed-pi", "filtered", "--force", "-q", *extra],
                       check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
        files[label] = out / "DISCON.IN"
    return files


def band_std(t, y, *, skip):
    """Standard deviation of ``y`` in each of :data:`BANDS` over t >= skip (Parseval)."""
    import numpy as np

    keep = t >= skip
    y = y[keep] - y[keep].mean()
    spectrum = np.fft.rfft(y)
    f = np.fft.rfftfreq(len(y), t[1] - t[0])
    return [float(np.sqrt(2.0 * np.sum(np.abs(spectrum[(f >= lo) & (f < hi)]) ** 2)) / len(y))
            for lo, hi in BANDS]


def bands(folder, skip):
    """Band-wise std of TwrBsMyt [MN·m], PtfmPitch [deg] and BldPitch1 [deg] of a flight."""
    from openfast_io.FAST_output_reader import FASTOutputFile

    outb = next(Path(folder).rglob("*.outb"))
    data = FASTOutputFile(str(outb)).toDataFrame()
    t = data["Time_[s]"].to_numpy()

    def column(prefix):
        return data[next(c for c in data.columns if c.startswith(prefix))].to_numpy()

    out = {}
    for name, prefix, scale in (("twr", "TwrBsMyt", 1e-3), ("ptfm", "PtfmPitch", 1.0),
                                ("bld", "BldPitch1", 1.0)):
        for (lo, hi), value in zip(BANDS, band_std(t, column(prefix) * scale, skip=skip)):
            out[f"{name}_std_{lo:g}_{hi:g}Hz"] = value
    return out


def decays(files, folder, rundir, workers):
    """Free decays at :data:`DECAY_SPEED`: OpenFAST's fitted damping against the model's."""
    from fowt_tune.inputs.case import load_case
    from fowt_tune.parallel import map_tasks
    from fowt_tune.readers.discon import read_discon
    from fowt_tune.rosco.verify import verify_discon
    from fowt_tune.rosco.writer import patch_template
    from fowt_tune.simulate.openfast_deck import rosco_example_model
    from fowt_tune.simulate.openfast_runs import FlightSetup

    perf = str((ROOT / "examples" / "iea15_volturnus" / "Cp_Ct_Cq.IEA15MW.txt").resolve())
    rosco = Path(campaign.TUNINGS["rosco"]).read_text()
    flown = {}
    for k in DECAY_FL_KP:
        path = folder / f"rosco_Fl_Kp{k:g}_DISCON.IN"
        path.write_text(patch_template(rosco, {"Fl_Kp": (k,)}, perf_name=perf))
        flown[f"rosco_Fl_Kp{k:g}"] = path
    flown["rosco_loop"] = files["rosco_loop"]
    flown["recommended"] = files["recommended"]
    v = DECAY_SPEED
    setup = FlightSetup(duration=100.0, phi0=campaign.DECAY_OFFSET_DEG,
                        init_lin=campaign.lin_files(v), model=str(rosco_example_model()),
                        case=str(campaign.CASE), dt_out=campaign.DT_OUT, minimal_outputs=True)
    keys = [f"attribution_decay_{label}_V{v:g}_T100" for label in flown]
    tasks = [("decay", setup, label, str(path), f"{v:g}", "none",
              str(rundir / "openfast" / key), None, 0.0)
             for (label, path), key in zip(flown.items(), keys)]
    out = map_tasks(campaign.openfast_task, tasks, workers=workers, processes=False,
                    progress=lambda r: print(f"{r.key}: {'ok' if r.ok else r.error}"),
                    result_dir=rundir / "openfast" / "results", keys=keys)
    case = load_case(campaign.CASE)
    rows = []
    for (label, path), r in zip(flown.items(), out):
        columns, _ = verify_discon(read_discon(path), case, path=path, as_frame=False)
        at = list(columns["wind_speed"]).index(v)
        k_beta = float(columns["k_beta"][at])
        rows.append({"tuning": label, "wind_speed": v, "k_beta_s": k_beta,
                     "model_zeta_plt": float(columns["zeta_plt_coupled"][at]),
                     "openfast_decay_zeta": r.value["decay_zeta"] if r.ok else float("nan"),
                     "openfast_decay_nu_rad_s": r.value["decay_nu_rad_s"] if r.ok
                     else float("nan")})
    with open(HERE / "decays.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows({k: (f"{x:.6g}" if isinstance(x, float) else x) for k, x in r.items()}
                         for r in rows)
    print("| file | k_beta = −Fl_Kp at 16 m/s [s] | linear model ζ_plt | OpenFAST decay ζ |")
    print("|---|---|---|---|")
    for r in rows:
        print(f"| {r['tuning']} | {r['k_beta_s']:.2f} | {r['model_zeta_plt']:.3f} | "
              f"{r['openfast_decay_zeta']:.3f} |")


def main(argv=None):
    from fowt_tune.simulate.openfast_deck import rosco_example_model
    from fowt_tune.simulate.openfast_runs import FlightSetup

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speed", type=float, default=18.0, help="[m/s]")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--rundir", type=Path, default=campaign.OUT / "runs")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--decays", action="store_true", help="also the 16 m/s free decays")
    args = parser.parse_args(argv)
    from fowt_tune.parallel import map_tasks

    rundir = args.rundir.resolve()
    v, s = args.speed, args.seed
    folder = Path(tempfile.mkdtemp(prefix="attribution_"))
    files = variants(folder)
    if args.decays:
        decays(files, folder, rundir, args.workers)
    setup = FlightSetup(duration=campaign.DURATION, init_lin=campaign.lin_files(v),
                        model=str(rosco_example_model()), case=str(campaign.CASE),
                        dt_out=campaign.DT_OUT, minimal_outputs=True)
    keys, tasks = [], []
    for label, path in files.items():
        key = f"attribution_{label}_V{v:g}_s{s}_T{campaign.DURATION:g}"
        keys.append(key)
        tasks.append(campaign.turbulent_task(setup, label, path, v, s,
                                             rundir / "openfast" / key,
                                             str(rundir / "openfast" / "wind"), campaign.SKIP))
    out = map_tasks(campaign.openfast_task, tasks, workers=args.workers, processes=False,
                    progress=lambda r: print(f"{r.key}: {'ok' if r.ok else r.error}"),
                    result_dir=rundir / "openfast" / "results", keys=keys)
    rows = []
    for label, key, r in zip(files, keys, out):
        if not r.ok:
            continue
        row = {"tuning": label, "wind_speed": v, "seed": s,
               **{k: val for k, val in r.value.items() if k not in ("folder", "wall_time")}}
        row.update(bands(rundir / "openfast" / key, campaign.SKIP))
        rows.append(row)
    HERE.mkdir(parents=True, exist_ok=True)
    with open(HERE / "results.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows({k: (f"{x:.6g}" if isinstance(x, float) else x) for k, x in r.items()}
                         for r in rows)
    print("| file | platform pitch std [deg] | tower DEL [MN·m] | rotor speed std [rpm] | "
          "rotor speed max [rpm] | mean power [MW] | pitch travel [deg/h] | TwrBsMyt std "
          "0.12–0.3 Hz [MN·m] | blade pitch std 0.12–0.3 Hz [deg] |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['tuning']} | {r['ptfm_pitch_std_deg']:.3f} | {r['twr_del_MNm']:.1f} | "
              f"{r['rotor_speed_std_rpm']:.3f} | {r['rotor_speed_max_rpm']:.2f} | "
              f"{r['power_mean_MW']:.3f} | {r['pitch_travel_deg_per_h']:.0f} | "
              f"{r['twr_std_0.12_0.3Hz']:.1f} | {r['bld_std_0.12_0.3Hz']:.3f} |")


if __name__ == "__main__":
    main()
