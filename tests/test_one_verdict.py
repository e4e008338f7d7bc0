"""One verdict for one tuning (issue 13): `schedule`, `check --case` and `batch` report the
same codes and severities, on the committed tunings, ROSCO's shipped file and 20 hostile
variants; an unstable or sign-flipped tuning fails `fowt-tune check` with exit 1 and no flag.

Each command is run as a user runs it (through the CLI, JSON output); the three must agree
with each other, and the verdict must agree with an independent reading of the numbers
(the closed-loop columns of schedule.csv and the signs of the DISCON.IN gains as text).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

from fowt_tune.cli.main import main
from fowt_tune.findings import CATALOGUE, DAMPING_TOLERANCE

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "iea15_volturnus"
SHIPPED = EXAMPLE / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN"

#: CLI flag of each control override schedule accepts.
FLAGS = {"control.k_beta_strategy": "--strategy", "control.zeta_plt": "--zeta-plt",
         "control.nu_rot": "--nu-rot", "control.zeta_rot": "--zeta-rot",
         "control.m_tau_g": "--m-tau-g", "control.k_beta": "--k-beta"}

#: 20 hostile tunings of the example case: sign-flipped gains (slow PI: k_P < 0), positive
#: Fl_Kp, unstable PI, zeta targets below the natural damping, unreachable targets...
HOSTILE = [
    {"control.nu_rot": 0.01},
    {"control.nu_rot": 0.02},
    {"control.zeta_plt": 0.10, "control.nu_rot": 0.01},
    {"control.zeta_plt": 0.0},
    {"control.zeta_plt": 0.05},
    {"control.k_beta_strategy": "value", "control.k_beta": -2.0},
    {"control.k_beta_strategy": "value", "control.k_beta": -10.0},
    {"control.k_beta_strategy": "value", "control.k_beta": 50.0},
    {"control.nu_rot": 0.5},
    {"control.nu_rot": 1.0},
    {"control.zeta_rot": 0.1},
    {"control.zeta_rot": 0.05, "control.nu_rot": 0.3},
    {"control.k_beta_strategy": "coupled", "control.zeta_plt": 0.6},
    {"control.k_beta_strategy": "rosco", "control.nu_rot": 0.3},
    {"control.k_beta_strategy": "none"},
    {"control.m_tau_g": 1.0},
    {"control.k_beta_strategy": "coupled", "control.zeta_plt": 0.25, "control.m_tau_g": 0.5,
     "control.nu_rot": 0.05},
    {"control.zeta_plt": 0.5},
    {"control.k_beta_strategy": "coupled", "control.zeta_plt": 0.02, "control.nu_rot": 0.1},
    {"control.k_beta_strategy": "zeta", "control.zeta_plt": 1.5, "control.nu_rot": 0.4},
]


LISTING = yaml.safe_load((ROOT / "schedules" / "schedules.yaml").read_text())["schedules"]
#: The committed entries rendered into a template DISCON.IN (``template:``).
TEMPLATES = {f"committed-{name}": (ROOT / "schedules" / entry["template"]).resolve()
             for name, entry in LISTING.items() if "template" in entry}


def committed():
    return [(name, (ROOT / "schedules" / entry["case"]).resolve(), entry.get("set", {}))
            for name, entry in LISTING.items()]


def case_file(folder, base, values):
    """The base case with ``values`` set, its file paths made absolute (a case of its own)."""
    data = yaml.safe_load(base.read_text())
    for key in ("sensitivities", "performance_file", "cp_surface", "plant_model"):
        if isinstance(data.get(key), str):
            data[key] = str((base.parent / data[key]).resolve())
    if isinstance(data.get("cp_surface"), dict):
        for k, v in data["cp_surface"].items():
            if isinstance(v, str) and (base.parent / v).exists():
                data["cp_surface"][k] = str((base.parent / v).resolve())
    for key, value in values.items():
        section, name = key.split(".")
        data.setdefault(section, {})[name] = value
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "case.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def verdict(data):
    return {(f["code"], f["severity"]) for f in data["findings"]}


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def schedule_json(base, values, outdir, template=None):
    flags = [x for k, v in values.items() for x in (FLAGS[k], v)]
    flags += ["--template", template] if template is not None else []
    res = run("schedule", base, "-o", outdir, "--format", "json", *flags)
    assert res.exit_code in (0, 1), res.output
    data = json.loads(res.stdout)
    assert res.exit_code == (0 if data["ok"] else 1)
    return data


def check_json(discon, case=None):
    res = run("check", discon, *(["--case", case] if case else []), "--format", "json")
    assert res.exit_code in (0, 1), res.output
    data = json.loads(res.stdout)
    assert res.exit_code == (0 if data["ok"] else 1)
    return data


def batch_json(tmp_path, base, variants, name):
    """`fowt-tune batch --format json` of a zip study over ``variants`` (same keys)."""
    keys = sorted(variants[0])
    vary = {k: [v[k] for v in variants] for k in keys}
    study = tmp_path / f"{name}.yaml"
    study.write_text(yaml.safe_dump({"cases": [str(base)], "mode": "zip", "vary": vary}))
    res = run("batch", study, "-o", tmp_path / f"{name}_out", "-q", "--format", "json",
              "--no-schedules")
    assert res.exit_code in (0, 1), res.output
    data = json.loads(res.stdout)
    summary = pd.read_csv(tmp_path / f"{name}_out" / "summary.csv", keep_default_na=False, comment="#")
    by_values = {}
    for row, v in zip(summary.to_dict("records"), data["variants"]):
        assert row["id"] == v["id"] and row["status"] == "ok", row["error"]
        assert (row["n_errors"], row["n_warnings"]) == (v["n_errors"], v["n_warnings"])
        assert row["codes"] == ";".join(sorted({f["code"] for f in v["findings"]}))
        by_values[tuple(row[k] for k in keys)] = v
    return [by_values[tuple(v[k] for k in keys)] for v in variants]


def independent_errors(schedule_csv, discon_text, target, rated_rotor_speed=None):
    """The error codes the numbers alone call for: read from schedule.csv and the file."""
    frame = pd.read_csv(schedule_csv, comment="#")
    above = frame[frame.above_rated.astype(bool)]
    out = set()
    if not above.stable.astype(bool).all():
        out.add("unstable")
    if "rotor_speed_max_full_order" in above:  # a case with a full-order plant model
        stable = above.stable_full_order.astype(bool)
        if not stable.all():
            out.add("unstable_full_order")
        # the limit, 120 % of rated, on the predicted maximum over 600 s
        if (stable & (above.rotor_speed_max_full_order > 1.2 * rated_rotor_speed)).any():
            out.add("overspeed")
    lowered = isinstance(target, tuple)  # strategy 'recommended': ("lowered", requested)
    if lowered:
        target = target[1]
    if isinstance(target, dict):  # a per-wind-speed target, as the case file gives it
        target = np.interp(above.wind_speed, target["wind_speed"], target["value"])
    if lowered:
        # it may aim below the request where that is out of reach, never above it; the
        # file is judged against the target it aimed at
        designed = above.zeta_plt_target.to_numpy(float)
        assert (designed <= np.asarray(target, float) + 1e-12).all()
        target = designed
    if target is not None and (above.zeta_plt_coupled < target - DAMPING_TOLERANCE).any():
        out.add("damping_below_target")
    # a torque compensation ROSCO 2.10 does not run: needed where only it meets the bars
    # (the declared target less its tolerance, the default floor 0.05), lost elsewhere
    torque = above.k_tau_g.to_numpy(float) != 0
    if torque.any():
        zeta = above.zeta_plt_coupled.to_numpy(float)
        with_it = above.zeta_plt_with_k_tau_g.to_numpy(float)
        bar = np.full(zeta.shape, 0.05 - 1e-6)
        if target is not None:
            bar = np.fmax(np.asarray(target, float) - DAMPING_TOLERANCE, bar)
        needed = torque & ~(zeta >= bar) & (with_it >= bar)
        if needed.any():
            out.add("k_tau_g_needed")
        if (torque & ~needed).any():
            out.add("k_tau_g_damping_lost")
    kp = next(ln for ln in discon_text.splitlines() if "! PC_GS_KP" in ln)
    ki = next(ln for ln in discon_text.splitlines() if "! PC_GS_KI" in ln)
    kp = np.array(kp.split("!")[0].split(), float)
    ki = np.array(ki.split("!")[0].split(), float)
    if (kp > 0).all() or (ki > 0).any():
        out.add("sign")
    return out


def target_of(values, base):
    control = {**yaml.safe_load(base.read_text())["control"],
               **{k.split(".")[1]: v for k, v in values.items()}}
    if control["k_beta_strategy"] == "recommended":
        return ("lowered", control["zeta_plt"])
    return control["zeta_plt"] if control["k_beta_strategy"] in ("zeta", "coupled") else None


CASES = ([(f"committed-{n}", b, v) for n, b, v in committed()]
         + [(f"hostile-{i:02d}", EXAMPLE / "case.yaml", v) for i, v in enumerate(HOSTILE)])


@pytest.fixture(scope="module")
def verdicts(tmp_path_factory):
    """{name: (schedule, check --case on the file schedule wrote, batch, files folder,
    and as_committed: the schedule and folder rendered as regenerate renders the entry)}."""
    tmp = tmp_path_factory.mktemp("verdicts")
    out = {}
    for name, base, values in CASES:
        folder = tmp / name
        sched = schedule_json(base, values, folder / "out")
        case = case_file(folder / "case", base, values)
        out[name] = {"schedule": sched, "check": check_json(folder / "out" / "DISCON.IN", case),
                     "case": case, "folder": folder / "out", "base": base, "values": values}
        out[name]["as_committed"] = out[name]
        if name in TEMPLATES:  # schedule --template, as the committed file was written
            rendered = schedule_json(base, values, folder / "templated", TEMPLATES[name])
            out[name]["as_committed"] = {"schedule": rendered, "folder": folder / "templated"}
    groups = {}
    for name, base, values in CASES:
        groups.setdefault((base, tuple(sorted(values))), {}).setdefault(
            tuple(sorted(values.items())), []).append(name)   # same values: one variant
    for i, ((base, keys), by_values) in enumerate(groups.items()):
        if "control.k_beta" in keys:
            # a study validates each varied field alone, so strategy 'value' needs a k_beta
            # in its base case (ignored by the other strategies)
            base = case_file(tmp / f"base{i}", base, {"control.k_beta": 0.0})
        batch = batch_json(tmp, base, [dict(k) for k in by_values], f"study{i}")
        for names, v in zip(by_values.values(), batch):
            for n in names:
                out[n]["batch"] = v
    return out


@pytest.mark.parametrize("name", [c[0] for c in CASES])
def test_schedule_check_case_and_batch_agree(verdicts, name):
    v = verdicts[name]
    codes = verdict(v["schedule"])
    assert codes == verdict(v["check"]) == verdict(v["batch"]), name
    assert all(CATALOGUE[c].severity == s for c, s in codes)
    assert v["schedule"]["ok"] == v["check"]["ok"] == v["batch"]["ok"]
    # the errors are exactly those the numbers call for
    discon = v["folder"] / "DISCON.IN"
    expected = independent_errors(v["folder"] / "schedule.csv", discon.read_text(),
                                  target_of(v["values"], v["base"]),
                                  yaml.safe_load(v["base"].read_text())["turbine"]
                                  ["rated_rotor_speed"])
    assert {c for c, s in codes if s == "error"} == expected, name


def test_hostile_variants_cover_the_errors(verdicts):
    errors = set().union(*({c for c, s in verdict(v["schedule"]) if s == "error"}
                           for v in verdicts.values()))
    warnings = set().union(*({c for c, s in verdict(v["schedule"]) if s == "warning"}
                             for v in verdicts.values()))
    assert {"unstable", "sign", "damping_below_target"} <= errors
    assert {"fl_sign", "zeta_plt_below_natural", "omega_nmpz", "k_P_sign_change"} <= warnings


@pytest.mark.parametrize("name", [c[0] for c in CASES if c[0].startswith("committed-")])
def test_committed_file_checks_like_a_fresh_schedule(verdicts, name):
    folder = ROOT / "schedules" / name.removeprefix("committed-")
    assert verdict(check_json(folder / "DISCON.IN", verdicts[name]["case"])) == \
        verdict(verdicts[name]["as_committed"]["schedule"])


def test_unstable_tuning_fails_plain_check(verdicts):
    """No flag: the README's `fowt-tune check FILE` fails on an unstable tuning."""
    unstable = [v for v in verdicts.values()
                if ("unstable", "error") in verdict(v["schedule"])]
    assert unstable
    for v in unstable:
        res = run("check", v["folder"] / "DISCON.IN")
        assert res.exit_code == 1 and "[unstable]" in res.output, res.output
        assert run("check", v["folder"] / "DISCON.IN", "--allow", "unstable", "--allow",
                   "sign", "--allow", "damping_below_target").exit_code == 0


def test_rosco_shipped_file(tmp_path):
    """ROSCO's own file on the example case: check --case and the library gate agree, and
    the exit code follows the errors."""
    from fowt_tune.inputs.case import load_case
    from fowt_tune.readers.discon import read_discon
    from fowt_tune.rosco.verify import gate

    data = check_json(SHIPPED, EXAMPLE / "case.yaml")
    frame, findings = gate(read_discon(SHIPPED), load_case(EXAMPLE / "case.yaml"))
    assert verdict(data) == {(f.code, f.severity) for f in findings}
    assert data["ok"] == (not any(f.severity == "error" for f in findings))
    assert ("unstable" in {f.code for f in findings}) == (not frame.stable.all())
    # ROSCO's gains have ROSCO's signs: no sign error; no declared target: no target check
    assert not {"sign", "damping_below_target"} & {f.code for f in findings}
    # the file reader's own findings (no case) are a subset
    plain = check_json(SHIPPED)
    assert verdict(plain) <= verdict(data)


def _lines(data):
    """{(code, name, wind speeds): line} of a JSON report's findings."""
    return {(f["code"], f["name"], tuple(f["wind_speeds"])): f["line"] for f in data["findings"]}


def _assert_lines_point_at_their_subject(findings, text):
    """Each line names what the finding is about, read from the file itself: the parameter's
    own line, or the header-table row of the finding's first wind speed."""
    lines = text.split("\n")
    for (code, name, speeds), line in findings.items():
        if line is None:
            continue
        row = lines[line - 1]
        if name:
            # the parameter's line: its name first after the '!' (then a space or a tab)
            named = row.split("!", 1)[1].split()[:1] if "!" in row else []
            assert named == [name] and not row.startswith("!"), (code, line, row)
        elif speeds:
            assert row.startswith("!") and float(row[1:].split()[0]) == speeds[0], (code, row)


@pytest.mark.parametrize("name", [c[0] for c in CASES])
def test_one_line_per_finding_in_schedule_check_and_check_case(verdicts, name):
    """Issue 28 item 7: schedule's JSON, check --case and check (no case) give one DISCON.IN
    line for one finding; on the committed files too."""
    v = verdicts[name]
    discon = v["folder"] / "DISCON.IN"
    sched, case = _lines(v["schedule"]), _lines(v["check"])
    assert sched == case, name
    plain = _lines(check_json(discon))
    shared = set(plain) & set(sched)
    if name == "committed-iea15_quickstart":  # the file's own finding and a declared one
        assert {k[0] for k in shared} >= {"k_P_sign_change", "omega_nmpz"}
    assert {k: plain[k] for k in shared} == {k: sched[k] for k in shared}, name
    _assert_lines_point_at_their_subject(sched, discon.read_text())
    if name.startswith("committed-"):
        # the committed file against a fresh one written as regenerate writes it
        folder = ROOT / "schedules" / name.removeprefix("committed-")
        fresh = v["as_committed"]
        fresh_sched = _lines(fresh["schedule"])
        assert _lines(check_json(folder / "DISCON.IN")) == \
            _lines(check_json(fresh["folder"] / "DISCON.IN")), name
        assert _lines(check_json(folder / "DISCON.IN", v["case"])) == fresh_sched, name
        _assert_lines_point_at_their_subject(fresh_sched,
                                             (fresh["folder"] / "DISCON.IN").read_text())
