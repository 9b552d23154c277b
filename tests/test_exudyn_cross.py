"""The nonlinear Exudyn models: chain (n = 20), ANCF and beam2d (default elements) against each
other on the paper's scenes, solver statistics, closed-form centrifugal stretch, failure
handling, damping, silence."""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import pytest

from models import exudyn_ancf, exudyn_beam2d, exudyn_chain, scales
from models.beam import BeamParameters
from models.hub import ConstantRate, HubProfile, SpinUp

MODELS = {"chain": exudyn_chain, "ancf": exudyn_ancf, "beam2d": exudyn_beam2d}


@dataclass(frozen=True)
class Scene:
    tip_mass: float
    hub: HubProfile
    end_time: float
    eta_tolerance: float  # max_t |eta_chain - eta_ancf| / max_t |eta_ancf|
    axial_tolerance: float  # the same for xi_B - xi_B(0)


SCENES = {
    "fig4_wf2": Scene(0.0, SpinUp(2.0, 15.0), 30.0, 0.01, 0.05),
    # Beyond the linear model's critical rate (2.91 rad/s): the nonlinear models stay bounded.
    "wf4": Scene(0.0, SpinUp(4.0, 15.0), 30.0, 0.02, 0.02),
    "wf6": Scene(0.0, SpinUp(6.0, 15.0), 30.0, 0.02, 0.02),
    "wf10": Scene(0.0, SpinUp(10.0, 15.0), 30.0, 0.02, 0.02),
    "fig6": Scene(0.1, SpinUp(2.0, 30.0), 60.0, 0.01, 0.05),
    "fig7": Scene(0.5, SpinUp(1.8, 30.0), 60.0, 0.01, 0.05),
}
SUBCRITICAL = ["fig4_wf2", "fig6", "fig7"]


@lru_cache(maxsize=None)
def run(model: str, scene: str, damping: float = 0.0):
    setup = SCENES[scene]
    beam = BeamParameters(tip_mass=setup.tip_mass)  # the chain's default n = 20
    return MODELS[model].simulate(beam, setup.hub, setup.end_time, damping=damping)


def relative_difference(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a - b).max() / np.abs(b).max())


@pytest.mark.parametrize("scene", list(SCENES))
def test_chain_and_ancf_agree(scene):
    chain, ancf = run("chain", scene), run("ancf", scene)
    assert chain.status == "ok" and ancf.status == "ok"
    np.testing.assert_allclose(chain.time, ancf.time)
    setup = SCENES[scene]
    assert relative_difference(chain.tip_transverse, ancf.tip_transverse) < setup.eta_tolerance
    assert relative_difference(chain.tip_axial, ancf.tip_axial) < setup.axial_tolerance


@pytest.mark.parametrize("scene", list(SCENES))
def test_beam2d_agrees_with_ancf_and_the_chain(scene):
    """The geometrically exact beam has shear, rotary inertia and its own elements, yet on the
    paper's slender beam (L / k = 750) it follows ANCF to the chain-ANCF tolerance (measured
    1.5e-4 to 1.0e-3 of the peak, Figs. 4 at w_f = 4 to 10)."""
    beam2d, ancf, chain = run("beam2d", scene), run("ancf", scene), run("chain", scene)
    assert beam2d.status == "ok"
    setup = SCENES[scene]
    for other in (ancf, chain):
        assert relative_difference(beam2d.tip_transverse, other.tip_transverse) < setup.eta_tolerance
        assert relative_difference(beam2d.tip_axial, other.tip_axial) < setup.axial_tolerance


@pytest.mark.parametrize("model", list(MODELS))
@pytest.mark.parametrize("scene", SUBCRITICAL)
def test_subcritical_scenes_run_without_newton_failures(model, scene):
    result = run(model, scene)
    stats = result.solver_stats
    assert result.status == "ok"
    setup = SCENES[scene]
    step = scales.exudyn_step(BeamParameters(tip_mass=setup.tip_mass), setup.hub)  # the physics default
    assert result.steps == round(setup.end_time / step) and result.solver_stats["step_size"] == pytest.approx(step)
    assert stats["newton_failures"] == 0
    assert stats["step_reductions"] == 0
    assert stats["modified_newton_rejections"] == 0
    assert stats["newton_iterations"] < 3 * result.steps


def centrifugal_stretch(beam: BeamParameters, rate: float) -> float:
    """u(L) of a bar clamped at radius R, rotating at ``rate`` (rad/s), m:
    N(x) = rho A w^2 (R (L - x) + (L^2 - x^2)/2) + m_T w^2 (R + L), u(L) = int_0^L N/(EA) dx."""
    R, L = beam.hub_radius, beam.length
    bar = beam.density * rate**2 / beam.youngs_modulus * (R * L**2 / 2 + L**3 / 3)
    return bar + beam.tip_mass * rate**2 * (R + L) * L / beam.axial_stiffness


@pytest.mark.parametrize("model", list(MODELS))
@pytest.mark.parametrize("tip_mass", [0.0, 0.5])
def test_constant_rate_gives_the_static_centrifugal_stretch(model, tip_mass):
    beam = BeamParameters(tip_mass=tip_mass)
    result = MODELS[model].simulate(beam, ConstantRate(1.0), 3.0)
    # The step load's axial vibration is damped numerically within 1 s; average the rest.
    settled = result.tip_axial[result.time >= 2.0].mean()
    assert result.status == "ok"
    assert settled == pytest.approx(centrifugal_stretch(beam, 1.0), rel=2e-3)
    # Without angular acceleration only the Coriolis force of the axial vibration
    # moves B sideways (measured 0.14 mm and 0.19 mm).
    assert np.abs(result.tip_transverse).max() < 5e-4


@pytest.mark.parametrize("model", list(MODELS))
def test_absurd_step_fails_with_message(model):
    result = MODELS[model].simulate(
        BeamParameters(), ConstantRate(5.0), 30.0,
        step=5.0, adaptive_step=False,
    )
    assert result.status == "failed"
    assert "minimum step size" in result.message
    assert result.time[-1] < 30.0
    assert result.solver_stats["newton_failures"] == 1
    assert result.solver_stats["step_reductions"] == 0
    assert np.isfinite(result.tip_transverse).all() and np.isfinite(result.tip_axial).all()


@pytest.mark.parametrize("model", list(MODELS))
def test_damping_reduces_the_free_vibration_after_the_ramp(model):
    undamped, damped = run(model, "fig4_wf2"), run(model, "fig4_wf2", damping=0.01)
    late = undamped.time >= 25.0
    # Modal damping ratio beta w / 2 = 0.016 at w = 3.2 rad/s: amplitude x 0.5 in 15 s.
    ratio = np.ptp(damped.tip_transverse[late]) / np.ptp(undamped.tip_transverse[late])
    assert damped.status == "ok"
    assert ratio < 0.7


@pytest.mark.parametrize("model", list(MODELS))
def test_prints_nothing_and_warns_nothing(model, capfd):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        beam = BeamParameters(tip_mass=0.1)
        result = MODELS[model].simulate(beam, SpinUp(2.0, 15.0), 1.0, **({"segments": 4} if model == "chain" else {}))
    captured = capfd.readouterr()
    assert result.status == "ok"
    assert captured.out == "" and captured.err == ""
    assert not [w for w in caught if issubclass(w.category, DeprecationWarning)]
