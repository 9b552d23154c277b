"""Scale invariance: a beam ten times smaller with the same dimensionless groups gives the same
dimensionless response at default settings, for every model (issue 9)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from models import MODEL_MODULES, BeamParameters, SpinUp, simulate
from models.scales import scales

PAPER = BeamParameters(tip_mass=0.1)
HUB = SpinUp(2.0, 15.0)
END = 30.0
SCALE = 10.0


def smaller(beam: BeamParameters, factor: float) -> BeamParameters:
    """Lengths / factor with rho and E kept: A / factor^2, I / factor^4, m_T / factor^3, so
    r / L, m_T / (rho A L) and E A L^2 / (E I) are unchanged and omega_s grows by factor."""
    return replace(beam, length=beam.length / factor, hub_radius=beam.hub_radius / factor,
                   area=beam.area / factor**2, second_moment=beam.second_moment / factor**4,
                   tip_mass=beam.tip_mass / factor**3)


@pytest.mark.parametrize("model", list(MODEL_MODULES))
def test_ten_times_smaller_beam_gives_the_same_dimensionless_response(model):
    """eta_B / L against t omega_s (omega_s = sqrt(EI / (rho A L^4))), lambda = rate / omega_s
    and t_f omega_s kept: the two runs agree within 1e-3 of the peak, because every default
    (step, output step, Newton tolerance, Radau's scales) comes from the beam's own scales."""
    small = smaller(PAPER, SCALE)
    omega, omega_small = scales(PAPER, HUB).omega_s, scales(small, SpinUp(2.0 * SCALE, 15.0 / SCALE)).omega_s
    assert omega_small == pytest.approx(SCALE * omega)
    big = simulate(model, PAPER, HUB, END)
    tiny = simulate(model, small, SpinUp(2.0 * SCALE, 15.0 / SCALE), END / SCALE)
    assert big.status == tiny.status == "ok"
    np.testing.assert_allclose(tiny.time * omega_small, big.time * omega, rtol=1e-9)
    for output in ("tip_transverse", "tip_axial"):
        a, b = getattr(big, output) / PAPER.length, getattr(tiny, output) / small.length
        assert np.abs(a - b).max() < 1e-3 * np.abs(a).max(), output
