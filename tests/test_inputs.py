"""Bad beam, hub and run parameters give errors that name the field, value and range."""

from __future__ import annotations

import math

import pytest

from models import BeamParameters, rsm_linear
from models.hub import ConstantRate, SpinUp


@pytest.mark.parametrize(
    "field, value, allowed",
    [
        ("length", 0.0, "> 0"),
        ("length", -8.0, "> 0"),
        ("density", math.nan, "finite"),
        ("area", math.inf, "finite"),
        ("youngs_modulus", -1.0, "> 0"),
        ("second_moment", 0.0, "> 0"),
        ("hub_radius", -0.1, ">= 0"),
        ("tip_mass", -0.5, ">= 0"),
        ("tip_mass", math.nan, "finite"),
        ("segments", 0, "integer >= 1"),
        ("segments", 2.5, "integer >= 1"),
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


def test_hub_radius_zero_is_allowed():
    assert BeamParameters(hub_radius=0).hub_radius == 0.0


@pytest.mark.parametrize(
    "make, field, allowed",
    [
        (lambda: SpinUp(final_rate=2.0, ramp_time=0.0), "SpinUp.ramp_time", "> 0"),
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
        ({"end_time": 1.0, "rk4_safety": 1.5}, "rk4_safety"),
        ({"end_time": 1.0, "divergence_threshold": -1.0}, "divergence_threshold"),
    ],
)
def test_simulate_argument_errors(kwargs, field):
    with pytest.raises(ValueError, match=f"simulate.{field}"):
        rsm_linear.simulate(BeamParameters(segments=2), SpinUp(1.0, 15.0), **kwargs)
