"""Exudyn ANCF beam (models/exudyn_ancf.py): default element count, static cantilever load."""

from __future__ import annotations

import exudyn as exu
import numpy as np
import pytest
from exudyn.itemInterface import LoadForceVector

from models import exudyn_ancf
from models.beam import BeamParameters
from models.hub import ConstantRate, SpinUp
from models.run_options import ANCF_DEFAULT_ELEMENTS

FIG4 = SpinUp(final_rate=2.0, ramp_time=15.0)


def eta_peak(elements: int) -> float:
    result = exudyn_ancf.simulate(BeamParameters(), FIG4, 30.0, elements=elements)
    assert result.status == "ok"
    return float(np.abs(result.tip_transverse).max())


def test_default_elements_within_0p1_percent_of_32_elements():
    finest = eta_peak(32)
    assert abs(eta_peak(ANCF_DEFAULT_ELEMENTS) / finest - 1) < 1e-3
    # Half as many miss it (4 elements: -0.17 %), so the default is the smallest power of 2.
    assert abs(eta_peak(ANCF_DEFAULT_ELEMENTS // 2) / finest - 1) > 1e-3


def test_static_tip_load_gives_cantilever_deflection():
    """P L^3 / (3 EI) at B for a load P across the beam clamped to the resting hub."""
    beam = BeamParameters()
    load = 0.01
    model = exudyn_ancf.build(beam, ConstantRate(0.0))
    model.mbs.AddLoad(LoadForceVector(markerNumber=model.tip_marker, loadVector=[0.0, load, 0.0]))
    model.mbs.Assemble()
    settings = exu.SimulationSettings()
    settings.solution.file.write = False
    settings.staticSolver.verboseMode = 0
    # Above the residual's round-off floor (~1e-8 N), cf. exudyn_common.newton_tolerance.
    settings.staticSolver.newton.absoluteTolerance = 1e-7
    assert exu.MainSolverStatic().SolveSystem(model.mbs, settings)
    x, y = model.mbs.GetSensorValues(model.tip_sensor)[:2]
    expected = load * beam.length**3 / (3 * beam.bending_stiffness)
    # Cubic elements are exact for a tip load; geometric nonlinearity is (y/L)^2 ~ 1e-7.
    assert y == pytest.approx(expected, rel=1e-5)
    assert x == pytest.approx(beam.hub_radius + beam.length, abs=1e-5)
