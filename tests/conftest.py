"""Shared fixtures: random but physically scaled plants, and the bundled IEA-15 example."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fowt_tune.core.plant import Plant

try:
    from hypothesis import settings as _hypothesis_settings
except ImportError:  # a test dependency; its tests fail on import, the others run
    _hypothesis_settings = None
else:
    #: Reproducible property tests (BRIEF: reproducibility): every run of a test draws the same
    #: examples (seeded from the test function, no example database), on any machine; no
    #: deadline (a loaded CI machine is not a failure). Loaded here, before any test module
    #: builds its ``settings(...)``, which inherit it. ``--hypothesis-profile random
    #: --hypothesis-seed N`` explores other examples.
    _hypothesis_settings.register_profile("fowt-tune", derandomize=True, deadline=None,
                                          database=None, print_blob=True)
    _hypothesis_settings.register_profile("random", _hypothesis_settings.get_profile(
        "fowt-tune"), derandomize=False)
    _hypothesis_settings.load_profile("fowt-tune")

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE_DIR = ROOT / "examples" / "iea15_volturnus"
TEST_DATA = ROOT / "tests" / "data"
EXAMPLE_CASE = EXAMPLE_DIR / "case.yaml"
EXAMPLE_TABLE = EXAMPLE_DIR / "openfast_linearization_sensitivities.csv"
#: ROSCO 2.10.6's shipped DISCON.IN for this FOWT (PerfFileName pointed at the Cp file beside it).
ROSCO_SHIPPED_DISCON = EXAMPLE_DIR / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN"
WAMIT_EXCITATION = EXAMPLE_DIR / "HydroData" / "IEA-15-240-RWT-UMaineSemi.3"
PAPER_NMPZ_CASES = TEST_DATA / "paper_nmpz_cases.csv"

#: IEA-15-240-RWT on VolturnUS-S, method.md §8.
IEA15 = dict(J_r=3.12456e8, N_g=1.0, h_t=150.0, J_t=5.634e10, D_t=0.0, K_t=2.751e9)


def random_plant(rng, n=50, N_g=None) -> Plant:
    """Random plants around IEA-15 magnitudes, signs as at above-rated points; N_g random
    unless given. Speed derivatives are per generator speed (Plant convention)."""
    N_g = rng.uniform(1.0, 100.0, n) if N_g is None else np.full(n, float(N_g))
    u = lambda lo, hi: rng.uniform(lo, hi, n)  # noqa: E731
    return Plant(
        J_r=u(1e7, 5e8), N_g=N_g, h_t=u(80.0, 180.0), J_t=u(1e10, 1e11), D_t=u(0.0, 5e8),
        K_t=u(1e9, 5e9),
        dTa_dOmega=-u(1e6, 1.5e8) / N_g, dTa_dV=u(1e6, 7e6), dTa_dbeta=-u(3e7, 4e8),
        dFa_dOmega=u(-5e6, 3e6) / N_g, dFa_dV=u(1e5, 3e5), dFa_dbeta=-u(3e6, 1.5e7),
        dTaw_dw=u(0.5, 2.0),
    )


#: The one reason a browser test skips (allowed by .ci/run only where Chromium is absent).
CHROMIUM_NOT_FOUND = "Chromium not found"


def find_chromium():
    """The headless-capable Chromium on PATH (chromium, chromium-browser or google-chrome), or
    None."""
    import shutil

    return next((p for p in map(shutil.which, ("chromium", "chromium-browser", "google-chrome"))
                 if p), None)


@pytest.fixture(scope="session")
def chromium():
    """The Chromium executable the browser tests render with; they skip with
    :data:`CHROMIUM_NOT_FOUND` where there is none (like the OpenFAST tests)."""
    path = find_chromium()
    if path is None:
        pytest.skip(CHROMIUM_NOT_FOUND)
    return path


@pytest.fixture
def rng():
    return np.random.default_rng(20261212)


@pytest.fixture(scope="session")
def example_result():
    from fowt_tune.inputs.case import load_case
    from fowt_tune.tuning.schedule import tune

    return tune(load_case(EXAMPLE_CASE))


def paper_matrix(plant, gains):
    """The paper's closed-loop matrix A0 + Bc·K0 (method.md §2): build_loop with every block
    off (LoopSettings.ideal()), the paper's k_tau_g included."""
    from fowt_tune.core.rosco_loop import build_loop

    return build_loop(plant, gains.k_P, gains.k_I, gains.k_beta, gains.k_tau_g).A


def read_deck_back(fst) -> dict:
    """An OpenFAST deck read back in full by openfast-io (``InputReader_OpenFAST.execute``,
    every module it names, ROSCO's toolbox not consulted): the independent reader of the
    files fowt-tune writes."""
    import openfast_io.FAST_reader as fast_reader

    fst = Path(fst)
    reader = fast_reader.InputReader_OpenFAST()
    reader.FAST_InputFile = fst.name
    reader.FAST_directory = str(fst.parent)
    saved, fast_reader.ROSCO = fast_reader.ROSCO, False
    try:
        reader.execute()
    finally:
        fast_reader.ROSCO = saved
    return reader.fst_vt


def rosco_examples(*parts) -> Path:
    """A file or folder under the ``rosco`` wheel's ``Examples/`` (rosco is a test
    dependency: a missing package or example fails the test)."""
    import importlib.util

    spec = importlib.util.find_spec("rosco")
    if spec is None or spec.origin is None:
        pytest.fail("rosco not installed (a test dependency)")
    path = Path(spec.origin).resolve().parents[1].joinpath("Examples", *parts)
    if not path.exists():
        pytest.fail(f"the rosco wheel's Examples are not installed ({path} is missing)")
    return path


def characteristic_polynomial_closed_form(plant, gains):
    """det(sI − A) from the corrected eq. (10) of method.md §3, highest power first.

    chi_A = chi_rot·chi_plt + (N_g·h_t/(J_r·J_t))·s·(dFa/dbeta·(k_P·s + k_I) + dFa/dOmega·s)
            ·(h_t·dTa/dV + N_g·k_tau_g − dTa/dbeta·k_beta).
    Used as a tested identity (det(sI − A) of ``build_loop`` with the paper's settings);
    eigenvalues are always computed from the matrix A.

    Parameters
    ----------
    plant : fowt_tune.core.plant.Plant
    gains : Gains

    Returns
    -------
    numpy.ndarray, shape (..., 5)
    """
    p, g = plant, gains
    a = p.a
    rot = [np.ones_like(a), -a * (p.dTa_dOmega + p.dTa_dbeta * g.k_P), -a * p.dTa_dbeta * g.k_I]
    plt_ = [np.ones_like(a),
            (p.D_t + p.h_t**2 * p.dFa_dV - g.k_beta * p.h_t * p.dFa_dbeta) / p.J_t,
            p.K_t / p.J_t]
    rot = np.stack(np.broadcast_arrays(*rot), axis=-1)
    plt_ = np.stack(np.broadcast_arrays(*plt_), axis=-1)
    prod = np.zeros(np.broadcast_shapes(rot.shape, plt_.shape)[:-1] + (5,))
    for i in range(3):
        for j in range(3):
            prod[..., i + j] += rot[..., i] * plt_[..., j]
    c = (p.N_g * p.h_t / (p.J_r * p.J_t)) * (p.h_t * p.dTa_dV + p.N_g * g.k_tau_g
                                              - p.dTa_dbeta * g.k_beta)
    prod[..., 2] += c * (p.dFa_dbeta * g.k_P + p.dFa_dOmega)
    prod[..., 3] += c * p.dFa_dbeta * g.k_I
    return prod
