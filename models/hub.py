"""Prescribed hub motions theta(t) with closed-form angle, rate and acceleration."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import math

import numpy as np
from numpy.typing import ArrayLike

from models._checks import require_magnitude


@dataclass(frozen=True)
class MathOps:
    """The functions a profile's formulas are written in, so that each is written once: NumPy's
    for arrays, Python's for a float (integrators call per stage), or another set with the same
    meaning (Exudyn's symbolic functions, models/exudyn_common.py). ``where(c, a, b)``: a where
    c holds, else b."""

    cos: Callable
    sin: Callable
    minimum: Callable
    where: Callable


NUMPY = MathOps(np.cos, np.sin, np.minimum, np.where)
SCALAR = MathOps(math.cos, math.sin, min, lambda condition, a, b: a if condition else b)


def _evaluate(formula: Callable, t: ArrayLike):
    """``formula(t, ops)`` at a float (Python's functions: skips NumPy's overhead) or an array."""
    if isinstance(t, float):
        return formula(t, SCALAR)
    return formula(np.asarray(t, dtype=float), NUMPY)


@runtime_checkable
class HubProfile(Protocol):
    """Hub angle theta (rad), angular velocity theta_dot (rad/s), angular acceleration
    theta_ddot (rad/s^2) of a prescribed hub motion starting at t = 0.

    Each method takes a time t in s (scalar or array) and returns the same shape.
    ``max_rate`` is the largest |theta_dot| over all t >= 0, rad/s. A profile may also give
    ``angle_with(t, ops)``, theta(t) in the functions of a ``MathOps``: the Exudyn models then
    hand its formula to the solver (a symbolic offset) instead of setting it every step.
    """

    def angle(self, t: ArrayLike) -> np.ndarray: ...

    def angular_velocity(self, t: ArrayLike) -> np.ndarray: ...

    def angular_acceleration(self, t: ArrayLike) -> np.ndarray: ...

    @property
    def max_rate(self) -> float: ...


@dataclass(frozen=True)
class SpinUp:
    """The paper's smooth spin-up, eq. (45), and its integral (errata 7), from an initial rate.

    theta_dot = w_0 + (w_f - w_0) (t/t_f - sin(2 pi t/t_f)/(2 pi)) for t <= t_f, w_f after;
    w_0 = 0 is eq. (45). A nonzero w_0 (with the beam started at its steady state) gives a
    small smooth change of rate, the tap a free vibration at constant rate starts from.

    Parameters
    ----------
    final_rate : float
        w_f, rad/s (finite).
    ramp_time : float
        t_f, s (> 0).
    initial_rate : float
        w_0, rad/s (finite), default 0.
    """

    final_rate: float
    ramp_time: float
    initial_rate: float = 0.0

    def __post_init__(self) -> None:
        for field in ("final_rate", "initial_rate"):
            object.__setattr__(self, field, require_magnitude("SpinUp", field, getattr(self, field), "rad/s",
                                                              zero=True, signed=True))
        object.__setattr__(self, "ramp_time", require_magnitude("SpinUp", "ramp_time", self.ramp_time, "s"))

    def angle(self, t: ArrayLike) -> np.ndarray:
        return _evaluate(self.angle_with, t)

    def angular_velocity(self, t: ArrayLike) -> np.ndarray:
        return _evaluate(self.angular_velocity_with, t)

    def angular_acceleration(self, t: ArrayLike) -> np.ndarray:
        return _evaluate(self.angular_acceleration_with, t)

    def angle_with(self, t, ops: MathOps):
        """theta(t), rad, in the functions ``ops`` (``NUMPY``, ``SCALAR`` or a symbolic set)."""
        w0, change, tf = self.initial_rate, self.final_rate - self.initial_rate, self.ramp_time
        phase = 2 * math.pi * ops.minimum(t, tf) / tf
        ramp = w0 * t + change * t * t / (2 * tf) + change * tf / (4 * math.pi**2) * (ops.cos(phase) - 1)
        return ops.where(t <= tf, ramp, self.final_rate * (t - tf / 2) + w0 * tf / 2)

    def angular_velocity_with(self, t, ops: MathOps):
        w0, change, tf = self.initial_rate, self.final_rate - self.initial_rate, self.ramp_time
        phase = 2 * math.pi * ops.minimum(t, tf) / tf
        return ops.where(t <= tf, w0 + change * (t / tf - ops.sin(phase) / (2 * math.pi)), self.final_rate)

    def angular_acceleration_with(self, t, ops: MathOps):
        change, tf = self.final_rate - self.initial_rate, self.ramp_time
        phase = 2 * math.pi * ops.minimum(t, tf) / tf
        return ops.where(t <= tf, change / tf * (1 - ops.cos(phase)), 0.0 * t)

    @property
    def max_rate(self) -> float:
        # theta_dot runs monotonically from w_0 to w_f
        return max(abs(self.initial_rate), abs(self.final_rate))


@dataclass(frozen=True)
class ConstantRate:
    """Constant hub rate from t = 0: theta = rate t.

    From rest in the rotating frame (the default) the centrifugal load acts as a step.

    Parameters
    ----------
    rate : float
        theta_dot, rad/s (finite).
    """

    rate: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "rate", require_magnitude("ConstantRate", "rate", self.rate, "rad/s",
                                                           zero=True, signed=True))

    def angle(self, t: ArrayLike) -> np.ndarray:
        return _evaluate(self.angle_with, t)

    def angle_with(self, t, ops: MathOps):
        """theta(t) = rate t, rad (``ops`` unused: the formula needs none)."""
        return self.rate * t

    def angular_velocity(self, t: ArrayLike) -> np.ndarray:
        return np.full_like(np.asarray(t, dtype=float), self.rate)

    def angular_acceleration(self, t: ArrayLike) -> np.ndarray:
        return np.zeros_like(np.asarray(t, dtype=float))

    @property
    def max_rate(self) -> float:
        return abs(self.rate)
