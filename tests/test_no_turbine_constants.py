"""No constant of one turbine in the code: fowt_tune/ is scanned for the numbers of the
IEA-15-240-RWT on the VolturnUS-S (docs/method.md §8, the shipped example and ROSCO's file
for it). They belong in example data (cases, schedules, fowt_tune/paper_completion.json),
never in a default, a fallback or a limit."""

from __future__ import annotations

import io
import math
import tokenize

import pytest

from tests.conftest import ROOT

#: value -> what it is on the IEA-15 / VolturnUS-S
IEA15_NUMBERS = {
    15e6: "rated power [W]", 120.97: "rotor radius [m]", 0.79168: "rated rotor speed [rad/s]",
    0.213: "platform frequency / ROSCO's F_FlCornerFreq [rad/s]",
    3.12456e8: "rotor inertia [kg m^2]", 5.634e10: "platform pitch inertia [kg m^2]",
    2.751e9: "platform pitch stiffness [N m/rad]", 10.74: "rated wind speed [m/s]",
    1.68e10: "AddBQuad(5,5) [N m s^2/rad^2]", 9.1984: "ROSCO's Fl_Kp [s]",
    0.2206: "derived nu_plt [rad/s]", 0.221: "nu_plt [rad/s]", 4.387e10: "structure inertia",
    1.2466e10: "added mass A55(0)", 2.194e9: "hydrostatic C55", 0.95756: "generator efficiency",
    1.017e6: "RNA mass [kg]", 1.263e6: "tower mass [kg]", 150.0: "hub height [m]",
}
#: Numbers that are a hub height only in a line that speaks of heights (150 is also a
#: plotting offset).
CONTEXTUAL = {150.0: ("h_t", "hub", "height")}


def _numbers(path):
    source = path.read_text()
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.NUMBER:
            try:
                yield float(tok.string.replace("_", "")), tok
            except ValueError:
                continue


def offenders(folder, root=ROOT):
    found = []
    for path in sorted(folder.rglob("*.py")):
        for value, tok in _numbers(path):
            for ref, what in IEA15_NUMBERS.items():
                if value and math.isclose(value, ref, rel_tol=1e-9):
                    words = CONTEXTUAL.get(ref)
                    if words and not any(w in tok.line.lower() for w in words):
                        continue
                    found.append(f"{path.relative_to(root)}:{tok.start[0]}: {tok.string} "
                                 f"(the IEA-15's {what})")
    return found


def test_no_iea15_number_in_the_code():
    assert offenders(ROOT / "fowt_tune") == []


def test_the_scan_finds_a_planted_constant(tmp_path):
    (tmp_path / "m.py").write_text("HUB_HEIGHT = 150.0  # m\nOFFSETS = (100.0, 150.0)\n"
                                   "radius = 120.97\n")
    found = offenders(tmp_path, root=tmp_path)
    assert len(found) == 2 and "m.py:1" in found[0] and "m.py:3" in found[1]


@pytest.mark.parametrize("field, small, large", [
    ("turbine.rated_power", 1e3, 3e7), ("turbine.rotor_radius", 1.0, 200.0),
    ("turbine.rotor_inertia", 1e3, 5e10), ("turbine.hub_height", 5.0, 250.0)])
def test_plausibility_limits_admit_small_and_large_turbines(field, small, large):
    """The limits scale with the turbine: a 1 kW research rotor and a 30 MW design are both
    inside them (the IEA-15 is not the yardstick)."""
    from fowt_tune.inputs.limits import CASE_LIMITS

    lo, hi = CASE_LIMITS[field]
    assert lo <= small and large <= hi
