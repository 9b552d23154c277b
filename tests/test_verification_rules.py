"""The estimate's rules cannot say verified on a wrong answer (validation/pipeline/verification.py).

Synthetic three-level studies whose true error is known: a discretisation error of formal
order p_f or a reduced one (down to p_f / 2: stiff components, order reduction) with a
higher-order term of up to half the leading one at the coarsest level (one as large as the
leading term can fake any order: no three levels tell it), plus solver noise, which can
make the changes alternate or stop converging. Whenever ``grid_convergence`` says the finest level is within the bound, its true
error is.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from models import SimulationResult
from validation.pipeline import verification
from validation.pipeline.configuration import Configuration

SHAPE = np.sin(np.linspace(0.0, 6.0, 40))
BOUND = 1e-2


@settings(max_examples=400, deadline=None)
@given(
    c1=st.floats(-0.5, 0.5), c2=st.floats(-0.5, 0.5), formal=st.sampled_from([2.0, 4.0]),
    leading=st.floats(0.5, 1.5), h=st.floats(0.02, 0.5), noise=st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3),
    noise_level=st.sampled_from([0.0, 1e-6, 1e-5, 1e-4]), position=st.sampled_from([0, 1, 2]),
)
def test_verified_means_the_true_error_is_within_the_bound(c1, c2, formal, leading, h, noise, noise_level, position):
    knob = verification.Knob("step", 2.0, formal)
    order = leading * formal  # the leading order: reduced (below the band) up to 1.5 times the formal one
    rng = np.random.default_rng(abs(hash((c1, c2, h))) % 2**32)
    pattern = rng.standard_normal(SHAPE.size)  # the noise has a shape of its own
    steps = [h, 2 * h, 4 * h]
    # error C1 s^p (1 + C2 s / 4h): a higher-order term of up to half the leading one at the coarsest level
    errors = [c1 * s**order * (1.0 + c2 * s / (4 * h)) * SHAPE + noise_level * n * pattern for s, n in zip(steps, noise)]
    exact = SHAPE
    levels = [exact + e for e in errors]
    peak = float(np.abs(levels[0]).max())
    estimate, _, _ = verification.grid_convergence(knob, levels[1] - levels[0], levels[2] - levels[1], peak,
                                                   position, floor=verification.FLOOR_FRACTION * BOUND)
    true = float(np.abs(errors[position]).max()) / peak
    if estimate <= BOUND:
        assert true <= BOUND, (estimate, true)


def _diverging_chain(moves: float):
    """A synthetic chain run that diverges at t = 10 s + ``moves`` (h / 0.01 s - 1) s, its
    series exact (the same at every level) up to there."""
    def run(config: Configuration) -> SimulationResult:
        at = 10.0 + moves * (config.step / 0.01 - 1.0)
        time = np.arange(0.0, at, 0.05)
        values = np.sin(time)
        return SimulationResult(model="chain", time=time, tip_transverse=values, tip_axial=values, status="diverged",
                                diverged_at=float(at), wall_time_s=1.0, steps=time.size)
    return run


def test_a_divergence_time_that_moves_across_the_levels_is_not_verified():
    config = Configuration("chain", segments=20, step=0.01)
    # 0.3 s between h and 4 h: 3 % of 10 s, over the bound of 1 %, though the series agree
    run = _diverging_chain(0.1)
    check = verification.verify(config, run(config), run, ("tip_transverse",), BOUND)
    assert check.diverged_at == 10.0 and check.diverged_at_error == pytest.approx(0.3)
    assert max(check.estimated_error.values()) <= BOUND
    assert not check.verified and "divergence time" in check.reason
    # 0.03 s: verified, with that error
    run = _diverging_chain(0.01)
    check = verification.verify(config, run(config), run, ("tip_transverse",), BOUND)
    assert check.verified and check.diverged_at_error == pytest.approx(0.03)
    assert check.summary()["diverged_at_error"] == pytest.approx(0.03)


def test_a_level_that_does_not_diverge_leaves_the_divergence_time_without_an_estimate():
    config = Configuration("chain", segments=20, step=0.01)
    diverging = _diverging_chain(0.0)

    def run(c: Configuration) -> SimulationResult:
        result = diverging(c)
        return replace(result, status="ok", diverged_at=None) if c.step > 0.03 else result

    check = verification.verify(config, run(config), run, ("tip_transverse",), BOUND)
    assert check.diverged_at_error == math.inf and not check.verified
    assert check.summary()["diverged_at_error"] is None
