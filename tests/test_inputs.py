"""Bad beam, hub and run parameters give errors that name the field, value and range."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import models

from models import BeamParameters, rsm_linear
from models.hub import ConstantRate, SpinUp


@pytest.mark.parametrize(
    "field, value, allowed",
    [
        ("length", 0.0, "in [1e-30, 1e+30] m"),
        ("length", -8.0, "in [1e-30, 1e+30] m"),
        ("length", 1e300, "in [1e-30, 1e+30] m"),
        ("density", math.nan, "finite"),
        ("area", math.inf, "finite"),
        ("youngs_modulus", -1.0, "in [1e-30, 1e+30] N/m^2"),
        ("second_moment", 0.0, "in [1e-30, 1e+30] m^4"),
        ("hub_radius", -0.1, "0 or in [1e-30, 1e+30] m"),
        ("tip_mass", -0.5, "0 or in [1e-30, 1e+30] kg"),
        ("tip_mass", math.nan, "finite"),
        ("length", "8", "finite real number"),
    ],
)
def test_beam_parameter_errors(field, value, allowed):
    with pytest.raises(ValueError) as error:
        BeamParameters(**{field: value})
    text = str(error.value)
    assert text.startswith(f"BeamParameters.{field} = {value!r}") or text.startswith(
        f"BeamParameters.{field} = {float(value)!r}"
    ), text
    assert allowed in text


def test_the_discretisation_is_no_beam_parameter():
    # still accepted for a release (tests/test_deprecated.py), but no field: not in equality or a store key
    with pytest.warns(FutureWarning, match="segments"):
        beam = BeamParameters(segments=20)
    assert "segments" not in {f.name for f in dataclasses.fields(BeamParameters)}
    assert beam == BeamParameters()


@pytest.mark.parametrize("model", ["rsm", "rsm-stiffened", "chain"])
@pytest.mark.parametrize("value", [0, -3, 2.5, True, "4"])
def test_segments_option_errors(model, value):
    with pytest.raises(ValueError) as error:
        models.simulate(model, BeamParameters(), SpinUp(1.0, 15.0), 0.1, segments=value)
    assert str(error.value) == f"simulate.segments = {value!r}: must be an integer >= 1"


def test_segments_option_sets_n():
    """``segments`` is n of the segment data the model is built from (3n coordinates)."""
    result = models.simulate("rsm", BeamParameters(), SpinUp(1.0, 15.0), 0.1, segments=3, method="rk4")
    assert result.solver_stats["step_size"] == pytest.approx(rsm_linear.rk4_step(BeamParameters(), 3))
    assert rsm_linear.rk4_step(BeamParameters(), 3) > 2 * rsm_linear.rk4_step(BeamParameters(), 20)


def test_hub_radius_zero_is_allowed():
    assert BeamParameters(hub_radius=0).hub_radius == 0.0


@pytest.mark.parametrize(
    "make, field, allowed",
    [
        (lambda: SpinUp(final_rate=2.0, ramp_time=0.0), "SpinUp.ramp_time", "in [1e-30, 1e+30] s"),
        (lambda: SpinUp(final_rate=math.nan, ramp_time=15.0), "SpinUp.final_rate", "finite"),
        (lambda: ConstantRate(rate=math.inf), "ConstantRate.rate", "finite"),
    ],
)
def test_hub_parameter_errors(make, field, allowed):
    with pytest.raises(ValueError, match=field) as error:
        make()
    assert allowed in str(error.value)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"end_time": 0.0}, "end_time"),
        ({"end_time": -1.0}, "end_time"),
        ({"end_time": 1.0, "output_step": 0.0}, "output_step"),
        ({"end_time": 1.0, "output_step": 2.0}, "output_step"),
        ({"end_time": 1.0, "method": "euler"}, "method"),
        ({"end_time": 1.0, "rtol": 0.0}, "rtol"),
        ({"end_time": 1.0, "method": "rk4", "rk4_safety": 1.5}, "rk4_safety"),
        ({"end_time": 1.0, "divergence_threshold": -1.0}, "divergence_threshold"),
    ],
)
def test_simulate_argument_errors(kwargs, field):
    with pytest.raises(ValueError, match=f"simulate.{field}"):
        rsm_linear.simulate(BeamParameters(), SpinUp(1.0, 15.0), segments=2, **kwargs)


def test_unknown_option_is_an_error_naming_the_allowed_ones():
    with pytest.raises(ValueError, match=r"simulate\('rsm'\): unknown option 'stepp'; rsm takes: segments, method,"):
        models.simulate("rsm", BeamParameters(), SpinUp(1.0, 15.0), 1.0, segments=2, stepp=0.1)
    with pytest.raises(ValueError, match=r"unknown option 'modes'; chain takes: .*step, spectral_radius"):
        models.simulate("chain", BeamParameters(), SpinUp(1.0, 15.0), 1.0, segments=2, modes=4)


@pytest.mark.parametrize("method, option", [("rk4", {"rtol": 1e-6}), ("radau", {"rk4_safety": 0.5})])
def test_an_option_the_method_does_not_use_is_warned_about(method, option):
    with pytest.warns(UserWarning, match=f"{next(iter(option))} has no effect with method='{method}'"):
        rsm_linear.simulate(BeamParameters(), SpinUp(1.0, 15.0), 0.1, segments=2, method=method, **option)


def test_rk4_warns_about_extraneous_arguments_as_scipy_solvers_do():
    from models.integrators import RK4

    with pytest.warns(UserWarning, match="no effect for RK4: `rtol`"):
        RK4(lambda t, y: -y, 0.0, np.ones(1), 1.0, step=0.1, rtol=1e-3)
