"""The same inputs give the same design on any machine (issue 28 item 1).

Every number of every input file (case, sensitivity table, Cp/Ct/Cq surface) is perturbed by
1e-12 relative, as a different BLAS or numpy version would, and the committed schedules'
DISCON.IN files are rendered again: every number must stay within 1e-9 relative and every
word (every discrete setting: filter choice, modes, yes/no columns) must stay the same.
Also the ``recommended`` design asked for 0.25, whose targets are lowered where out of reach
(its k_beta there sit at the peak of the damping curve, the ill-conditioned case).
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from fowt_tune.outputs.regenerate import Entry, load_list, render_entry

ROOT = Path(__file__).resolve().parents[2]
SCHEDULES = ROOT / "schedules" / "schedules.yaml"
#: Relative size of the input perturbation, and of the change allowed in the file. [-]
PERTURBATION, ALLOWED = 1e-12, 1e-9
#: Numbers below this fraction of the largest on their DISCON.IN line are compared relative
#: to that fraction of the largest. [-]
NEAR_ZERO = 0.01
#: A number in a value position: after a blank, '[', ',' or ':' and before a blank, ']' or ','.
NUMBER = re.compile(r"(?<=[\s\[,:])[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?=[\s\],]|$)")
#: Any number in a DISCON.IN line (also inside ``name=value`` words of the header).
ANY_NUMBER = re.compile(r"(?<![\w.])[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?![\w.])")


def _perturbed(x, rng):
    # integral values only upwards: schema bounds sit on them (gearbox_ratio >= 1)
    sign = 1.0 if x == round(x) else rng.choice((-1.0, 1.0))
    return repr(float(x * (1.0 + PERTURBATION * sign)))


def _perturb_text(text, rng, comment="#"):
    out = []
    for line in text.splitlines(keepends=True):
        body, sep, rest = line.partition(comment)
        body = NUMBER.sub(lambda m: _perturbed(float(m.group()), rng), " " + body)[1:]
        out.append(body + sep + rest)
    return "".join(out)


def perturbed_case(case_path, folder, seed):
    """A copy of a case and the files it names in ``folder``, every number perturbed."""
    import yaml

    rng = np.random.default_rng(seed)
    folder.mkdir(parents=True, exist_ok=True)
    text = Path(case_path).read_text()
    data = yaml.safe_load(text)
    for key in ("sensitivities", "cp_surface", "performance_file"):
        if isinstance(data.get(key), str):
            source = Path(case_path).parent / data[key]
            (folder / Path(data[key]).name).write_text(_perturb_text(source.read_text(), rng))
            text = text.replace(data[key], Path(data[key]).name)
    if isinstance(data.get("plant_model"), str):  # a binary model file: copied as it is
        source = Path(case_path).parent / data["plant_model"]
        (folder / source.name).write_bytes(source.read_bytes())
        text = text.replace(data["plant_model"], source.name)
    target = folder / Path(case_path).name
    target.write_text(_perturb_text(text, rng))
    return target


def _numbers_and_words(line):
    return ([float(x) for x in ANY_NUMBER.findall(line)],
            ANY_NUMBER.sub("#", line).split())


def compare_discon(a, b):
    """The first difference between two DISCON.IN texts beyond :data:`ALLOWED`, or None.

    Numbers differ by at most ALLOWED of the larger magnitude, or, for numbers below
    :data:`NEAR_ZERO` of the largest on their line (a gain schedule crossing zero: k_P is a
    difference of two terms there), of that fraction of the largest; words are equal, except
    the case file's path."""
    la, lb = a.splitlines(), b.splitlines()
    if len(la) != len(lb):
        return f"{len(la)} lines against {len(lb)}"
    for i, (x, y) in enumerate(zip(la, lb), start=1):
        if "case file:" in x:
            continue
        (nx, wx), (ny, wy) = _numbers_and_words(x), _numbers_and_words(y)
        if wx != wy or len(nx) != len(ny):
            return f"line {i}: {x!r} against {y!r}"
        if nx:
            nx, ny = np.array(nx), np.array(ny)
            scale = np.maximum(np.maximum(np.abs(nx), np.abs(ny)),
                               NEAR_ZERO * np.abs(np.concatenate([nx, ny])).max())
            bad = np.abs(nx - ny) > ALLOWED * scale
            if bad.any():
                j = int(np.argmax(bad))
                return (f"line {i}: {nx[j]!r} against {ny[j]!r} (relative "
                        f"{abs(nx[j] - ny[j]) / scale[j]:.2g}): {x[:60]!r}")
    return None


def _entries():
    entries = {e.name: e for e in load_list(SCHEDULES)}
    entries["recommended_0.25"] = Entry("recommended_0.25", Path("unused"),
                                        ROOT / "examples" / "iea15_volturnus" / "case.yaml",
                                        {"control.zeta_plt": 0.25})
    return entries


ENTRIES = _entries()


@pytest.mark.parametrize("name", sorted(ENTRIES))
def test_design_is_stable_under_round_off(name, tmp_path):
    entry = ENTRIES[name]
    reference = render_entry(Entry(name, tmp_path / "a", entry.case_path, entry.overrides))
    for seed in (1, 2):
        case = perturbed_case(entry.case_path, tmp_path / f"in{seed}", seed)
        assert case.read_text() != entry.case_path.read_text()
        files = render_entry(Entry(name, tmp_path / f"b{seed}", case, entry.overrides))
        a = next(t for p, t in reference.items() if Path(p).name == "DISCON.IN")
        b = next(t for p, t in files.items() if Path(p).name == "DISCON.IN")
        assert a != b or name.startswith("iea15_reference"), "the perturbation reached nothing"
        diff = compare_discon(a, b)
        assert diff is None, f"{name}, seed {seed}: {diff}"


def test_the_comparison_sees_a_change_beyond_the_tolerance():
    text = "1.0   2.0 ! X - x\n0 ! Y - y\n"
    assert compare_discon(text, text.replace("2.0", "2.0000000001")) is None
    assert "line 1" in compare_discon(text, text.replace("2.0", "2.00000001"))
    assert "line 2" in compare_discon(text, text.replace("0 ! Y", "1 ! Y"))
    assert compare_discon(text, text.replace("! Y", "! Z")) is not None
