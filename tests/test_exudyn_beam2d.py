"""Exudyn's geometrically exact beam (models/exudyn_beam2d.py): element order and count, shear."""

from __future__ import annotations

from functools import lru_cache

import exudyn as exu
import numpy as np
import pytest
from exudyn.itemInterface import LoadForceVector

from models import exudyn_beam2d
from models.beam import BeamParameters
from models.hub import ConstantRate, SpinUp
from models.run_options import BEAM2D_DEFAULT_ELEMENTS, BEAM2D_DEFAULT_ORDER

FIG4 = SpinUp(final_rate=2.0, ramp_time=15.0)


@lru_cache(maxsize=None)
def eta_peak(elements: int, order: int = BEAM2D_DEFAULT_ORDER) -> float:
    result = exudyn_beam2d.simulate(BeamParameters(), FIG4, 30.0, elements=elements, element_order=order)
    assert result.status == "ok"
    return float(np.abs(result.tip_transverse).max())


def test_default_elements_within_0p1_percent_of_32_elements():
    finest = eta_peak(32)
    assert abs(eta_peak(BEAM2D_DEFAULT_ELEMENTS) / finest - 1) < 1e-3
    # Half as many miss it (2 quadratic elements: -0.11 %), so the default is the smallest power of 2.
    assert abs(eta_peak(BEAM2D_DEFAULT_ELEMENTS // 2) / finest - 1) > 1e-3


def test_quadratic_elements_beat_linear_ones_of_more_nodes():
    """4 quadratic elements (9 nodes) are 8 times closer to 32 quadratic elements than 16 linear
    ones (17 nodes; measured 7e-5 against 5.7e-4 of the peak), at about half the solve time:
    why the default order is 2."""
    finest = eta_peak(32, 2)
    quadratic, linear = abs(eta_peak(4, 2) / finest - 1), abs(eta_peak(16, 1) / finest - 1)
    assert quadratic < linear / 4


@pytest.mark.parametrize("order", [1, 2])
def test_static_tip_load_gives_timoshenko_deflection(order):
    """P L^3 / (3 EI) + P L / (kappa G A) at B of a stocky cantilever (L / k = 35), where shear
    adds 0.8 % to Euler-Bernoulli's deflection: the shear stiffness is the beam's kappa G A."""
    side = 0.1
    beam = BeamParameters(length=1.0, area=side**2, second_moment=side**4 / 12, hub_radius=0.0)
    load = 1.0
    model = exudyn_beam2d.build(beam, ConstantRate(0.0), elements=8, element_order=order)
    model.mbs.AddLoad(LoadForceVector(markerNumber=model.tip_marker, loadVector=[0.0, load, 0.0]))
    model.mbs.Assemble()
    settings = exu.SimulationSettings()
    settings.solution.file.write = False
    settings.staticSolver.verboseMode = 0
    # above the round-off of the stiffest element force, eps (r + L) EA / l ~ 3e-6 N
    settings.staticSolver.newton.absoluteTolerance = 1e-4
    assert exu.MainSolverStatic().SolveSystem(model.mbs, settings)
    y = model.mbs.GetSensorValues(model.tip_sensor)[1]
    bending = load * beam.length**3 / (3 * beam.bending_stiffness)
    shear = load * beam.length / beam.shear_stiffness
    assert shear > 5e-3 * bending
    # quadratic elements are exact for a tip load (measured 3e-13, the geometric nonlinearity
    # (y / L)^2); linear ones with one-point integration converge at h^2 (8 elements: -0.39 %)
    assert y == pytest.approx(bending + shear, rel=1e-9 if order == 2 else 5e-3)


def test_bad_element_order_is_refused():
    with pytest.raises(ValueError, match=r"element_order = 3: must be 1 \(linear\) or 2 \(quadratic\)"):
        exudyn_beam2d.simulate(BeamParameters(), FIG4, 1.0, element_order=3)
