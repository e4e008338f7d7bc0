"""The paper's NMPZ parameter sets and its claims about the pitch-step response, checked on
the model: one module for everything that is the paper's rather than the method's.

- :data:`PAPER_SETS` (the printed sets, kN units) and :data:`PAPER_COMPLETION` (the
  IEA-15/VolturnUS-S values completing them), :func:`paper_sets` (SI plants);
- :func:`step_facts` (measured features of a step response of
  :func:`fowt_tune.core.responses.step_response`) and :func:`paper_claims` (the paper's
  descriptions, each with a verdict);
- :func:`paper_set_runs` (every set with no feedback and with a speed PI) and
  :func:`paper_summary` (what the runs show together), as ``fowt-tune step --paper-sets``
  prints them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .core import laws, nmpz
from .core import responses as R
from .core.model import Gains
from .core.plant import Plant



def _completion() -> dict:
    import json
    from pathlib import Path

    data = json.loads((Path(__file__).with_name("paper_completion.json")).read_text())
    return {k: float(v) for k, v in data.items() if not k.startswith("_")}


#: Platform and turbine values completing the paper's NMPZ parameter sets, which print only
#: the six aerodynamic derivatives: IEA-15-240-RWT on VolturnUS-S, docs/method.md §8 (example
#: data, in ``paper_completion.json`` beside this module).
PAPER_COMPLETION = _completion()

#: The paper's printed NMPZ parameter sets (tables tab:nmpz1, tab:nmpz2, tab:nmpz_concl;
#: also tests/data/paper_nmpz_cases.csv), in the paper's kN units:
#: (case, table, dTa_dV kN·s, dFa_dV kN·s/m, dTa_dOmega kN·m·s/rad, dFa_dOmega kN·s/rad,
#: dTa_dbeta kN·m/rad, dFa_dbeta kN/rad, phi_nmpz stated, omega_nmpz stated (None: not
#: stated)). Speeds are the paper's Omega; with N_g = 1 rotor and generator speed coincide.
PAPER_SETS = (
    ("nmpz1_false", "tab:nmpz1", 2980.9, 354.8, -58597.1, -5658.0, -152347.8, -16052.2,
     False, False),
    ("nmpz1_true", "tab:nmpz1", 3079.0, 355.6, -55499.5, -5820.4, -160140.5, -15260.0,
     True, None),
    ("nmpz2_false", "tab:nmpz2", 2980.9, 354.8, -58597.1, -5658.0, -152347.8, -16052.2,
     False, False),
    ("nmpz2_true", "tab:nmpz2", 2838.0, 303.0, -59428.7, -6282.9, -133058.7, -18247.0,
     None, True),
    ("both_true", "tab:nmpz_concl", 3105.0, 293.0, -51356.5, -7150.0, -148063.0, -16543.6,
     True, True),
)

#: Speed-PI targets for the paper's sets when a PI is included (the IEA-15 example's,
#: ROSCO's IEA-15 values; the paper prints no gains for these sets).
PAPER_PI = dict(zeta_rot=1.0, nu_rot=0.2)


@dataclass
class PaperSet:
    """One of the paper's NMPZ parameter sets, completed to a full plant.

    Attributes
    ----------
    name, table : str
    plant : Plant
        SI; platform and rotor values from :data:`PAPER_COMPLETION`.
    phi_nmpz_stated, omega_nmpz_stated : bool or None
        The paper's verdicts (None: not stated).
    """

    name: str
    table: str
    plant: object
    phi_nmpz_stated: object
    omega_nmpz_stated: object


def paper_sets():
    """The paper's NMPZ sets (kN converted ×1e3), completed with IEA-15/VolturnUS-S values.

    Returns
    -------
    list of PaperSet
    """
    out = []
    for (name, table, dTa_dV, dFa_dV, dTa_dO, dFa_dO, dTa_db, dFa_db, phi_s,
         om_s) in PAPER_SETS:
        plant = Plant(**PAPER_COMPLETION, dTa_dV=dTa_dV * 1e3, dFa_dV=dFa_dV * 1e3,
                      dTa_dOmega=dTa_dO * 1e3, dFa_dOmega=dFa_dO * 1e3,
                      dTa_dbeta=dTa_db * 1e3, dFa_dbeta=dFa_db * 1e3)
        out.append(PaperSet(name, table, plant, phi_s, om_s))
    return out


@dataclass
class Claim:
    """One statement of the paper about a step response, checked on the model.

    Attributes
    ----------
    text : str
        What the paper says.
    holds : bool
        Whether the model's response shows it.
    detail : str
        The numbers behind the verdict.
    """

    text: str
    holds: bool
    detail: str


@dataclass
class StepFacts:
    """Measured features of a pitch-step response (per unit of the step sign).

    Attributes
    ----------
    omega_down_first, phidot_down_first : bool
        omega and phidot are < 0 over the first ``early`` seconds after the step.
    phidot_positive_at : float
        First time phidot > 0 after the step (NaN: never). [s]
    phi_positive_at : float
        First time phi > 0 after the step (NaN: never). [s]
    omega_positive_at : float
        First time omega > 0 after the step (NaN: never). [s]
    phi_final : float
        Final value of phi from the theory (NaN if A is unstable); with no feedback the
        static value of :func:`fowt_tune.core.responses.static_phi_no_feedback`. [rad]
    phi_end : float
        phi at the last sample. [rad]
    stable : bool
    diverges : bool
        An eigenvalue of A has Re > 1e-9 1/s (a pole at 0 — theta with no feedback — does
        not count).
    """

    omega_down_first: bool
    phidot_down_first: bool
    phidot_positive_at: float
    phi_positive_at: float
    omega_positive_at: float
    phi_final: float
    phi_end: float
    stable: bool
    diverges: bool = False


def _first_time(t, mask):
    idx = np.flatnonzero(mask)
    return float(t[idx[0]]) if idx.size else float("nan")


def step_facts(resp: R.StepResponse, phi_final=np.nan, early=1.0, rel_tol=1e-9) -> StepFacts:
    """Features of a step response that the paper's descriptions refer to.

    Parameters
    ----------
    resp : fowt_tune.core.responses.StepResponse
    phi_final : float
        Final phi from theory, if known. [rad]
    early : float
        "Just after the step" window. [s]
    rel_tol : float
        Values within rel_tol·max|signal| of zero count as zero (round-off). [-]

    Returns
    -------
    StepFacts
    """
    sign = np.sign(resp.amplitude) or 1.0
    t = resp.time
    after = t > resp.t_step
    win = after & (t <= resp.t_step + early)

    def positive(x):
        x = sign * x
        return after & (x > rel_tol * max(np.abs(x[after]).max(), 1e-300))

    return StepFacts(
        omega_down_first=bool(np.all(sign * resp.omega[win] < 0)),
        phidot_down_first=bool(np.all(sign * resp.phidot[win] < 0)),
        phidot_positive_at=_first_time(t, positive(resp.phidot)),
        phi_positive_at=_first_time(t, positive(resp.phi)),
        omega_positive_at=_first_time(t, positive(resp.omega)),
        phi_final=float(phi_final), phi_end=float(resp.phi[-1]), stable=resp.stable,
        diverges=bool(resp.max_real > 1e-9))


def paper_claims(facts: StepFacts, phi_nmpz: bool, omega_nmpz: bool = False):
    """The paper's descriptions of the pitch-step response, checked on measured facts.

    - both: "just after the step both omega and phidot decrease";
    - no phi-NMPZ: "phi keeps decreasing" (phidot stays <= 0 after the step);
    - phi-NMPZ: "phidot turns positive and phi rises although beta stepped up" (phidot > 0
      at some time and phi above its pre-step value at some time);
    - omega-NMPZ: "omega jumps (only for a short time) into positive values";
    - both NMPZs: "soon both phidot and omega diverge" (an eigenvalue with Re > 0).

    Parameters
    ----------
    facts : StepFacts
    phi_nmpz, omega_nmpz : bool
        Whether the set has the zero (computed, not as stated).

    Returns
    -------
    list of Claim
    """
    def at(value):
        return "never" if np.isnan(value) else f"from t = {value:.2f} s"

    claims = [Claim("just after the step both omega and phidot decrease",
                    facts.omega_down_first and facts.phidot_down_first,
                    f"omega {'<' if facts.omega_down_first else 'not <'} 0 and phidot "
                    f"{'<' if facts.phidot_down_first else 'not <'} 0 over the first second")]
    if not phi_nmpz:
        claims.append(Claim("without phi-NMPZ, phi keeps decreasing",
                            bool(np.isnan(facts.phidot_positive_at)),
                            f"phidot > 0 {at(facts.phidot_positive_at)}; phi > 0 "
                            f"{at(facts.phi_positive_at)}"))
    else:
        holds = bool(not np.isnan(facts.phidot_positive_at)
                     and not np.isnan(facts.phi_positive_at))
        claims.append(Claim("with phi-NMPZ, phidot turns positive and phi rises although "
                            "beta stepped up", holds,
                            f"phidot > 0 {at(facts.phidot_positive_at)}; phi > 0 "
                            f"{at(facts.phi_positive_at)}"))
    if omega_nmpz:
        claims.append(Claim("with omega-NMPZ, omega jumps (for a short time) into positive "
                            "values", bool(not np.isnan(facts.omega_positive_at)),
                            f"omega > 0 {at(facts.omega_positive_at)}"))
    if phi_nmpz and omega_nmpz:
        claims.append(Claim("with both NMPZs, phidot and omega soon diverge", facts.diverges,
                            "an eigenvalue of A has Re > 0" if facts.diverges
                            else "no eigenvalue of A has Re > 0"))
    return claims


def paper_set_runs(duration=200.0, t_step=10.0, dt=0.05, amplitude=math.radians(1.0)):
    """Step responses of the paper's sets, with no feedback and with a speed PI.

    Parameters
    ----------
    duration, t_step, dt : float
        [s]
    amplitude : float
        Pitch step. [rad]

    Returns
    -------
    list of dict
        Keys: set (PaperSet), config ("no feedback" or "speed PI ..."), gains, response,
        theory, facts, phi_nmpz, omega_nmpz (computed), claims.
    """
    runs = []
    for ps in paper_sets():
        phi_n = bool(nmpz.phi_zero(ps.plant) > 0)
        om_n = bool(nmpz.omega_zeros(ps.plant, 0.0)[0].real > 0)
        k_P, k_I = laws.speed_pi_gains(ps.plant, PAPER_PI["zeta_rot"], PAPER_PI["nu_rot"])
        configs = [("no feedback (K0 = 0)", Gains()),
                   (f"speed PI (zeta_rot = {PAPER_PI['zeta_rot']:g}, nu_rot = "
                    f"{PAPER_PI['nu_rot']:g} rad/s), k_beta = k_tau_g = 0",
                    Gains(k_P=k_P, k_I=k_I))]
        for label, gains in configs:
            resp = R.step_response(ps.plant, gains, duration=duration, t_step=t_step, dt=dt,
                                   amplitude=amplitude)
            theory = R.step_theory(ps.plant, gains)
            if label.startswith("no feedback"):
                # theta ramps (pole at 0), the other states settle: static phi is finite
                phi_final = float(R.static_phi_no_feedback(ps.plant)) * amplitude
            else:
                phi_final = theory.final_value[2] * amplitude
            facts = step_facts(resp, phi_final)
            runs.append(dict(set=ps, config=label, gains=gains, response=resp, theory=theory,
                             facts=facts, phi_nmpz=phi_n, omega_nmpz=om_n,
                             claims=paper_claims(facts, phi_n, om_n)))
    return runs


def paper_summary(runs) -> str:
    """One paragraph on what the model shows across the sets.

    Parameters
    ----------
    runs : list of dict
        :func:`paper_set_runs`.

    Returns
    -------
    str
        Lines starting "Summary:".
    """
    lines = ["Summary:"]
    first = all(r["claims"][0].holds for r in runs)
    lines.append("- 'just after the step both omega and phidot decrease': "
                 + ("shown in every set and configuration (the initial slopes are "
                    "a·dTa/dbeta < 0 and h_t/J_t·dFa/dbeta < 0)." if first
                    else "NOT shown in every run (see above)."))
    no_nmpz = [r for r in runs if not r["phi_nmpz"]]
    with_nmpz = [r for r in runs if r["phi_nmpz"]]
    pos_no = [r for r in no_nmpz if not np.isnan(r["facts"].phidot_positive_at)]
    if no_nmpz:
        lines.append(f"- without phi-NMPZ, phidot still turns positive in {len(pos_no)} of "
                     f"{len(no_nmpz)} runs: the lightly damped platform (nu_plt ≈ "
                     f"{float(runs[0]['set'].plant.nu_plt):.3g} rad/s) overshoots about half a "
                     "period after the step, so 'phi keeps decreasing' is not what this "
                     "model shows, and a positive phidot does not distinguish the sets.")
    nf = [r for r in runs if r["config"].startswith("no")]
    agree = [r for r in nf if (r["facts"].phi_final > 0) == r["phi_nmpz"]]
    lines.append(f"- with no feedback, the sign of the static phi follows the phi-NMPZ in "
                 f"{len(agree)} of {len(nf)} sets (phi ends above its pre-step value exactly "
                 "when the zero is in the right half-plane): that part of the paper's "
                 "description is reproduced, as a small static offset under a large "
                 "oscillation.")
    pi = [r for r in runs if not r["config"].startswith("no")]
    unstable = [r["set"].name for r in pi if not r["theory"].stable]
    lines.append("- with the speed PI the integral action cancels the static effect "
                 "(final phi = 0 where stable); unstable with the PI: "
                 + (", ".join(unstable) if unstable else "none") + ".")
    if with_nmpz:
        ok = [r for r in with_nmpz if r["claims"][1].holds]
        lines.append(f"- with phi-NMPZ, 'phidot turns positive and phi rises' holds in "
                     f"{len(ok)} of {len(with_nmpz)} runs — but it holds equally without "
                     "the zero (see above).")
    return "\n".join(lines)
