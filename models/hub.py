"""Prescribed hub motions theta(t) with closed-form angle, rate and acceleration."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import math

import numpy as np
from numpy.typing import ArrayLike

from models._checks import require_magnitude


@runtime_checkable
class HubProfile(Protocol):
    """Hub angle theta (rad), angular velocity theta_dot (rad/s), angular acceleration
    theta_ddot (rad/s^2) of a prescribed hub motion starting at t = 0.

    Each method takes a time t in s (scalar or array) and returns the same shape.
    ``max_rate`` is the largest |theta_dot| over all t >= 0, rad/s.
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

    def _phase(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        t = np.asarray(t, dtype=float)
        return t, 2 * np.pi * np.minimum(t, self.ramp_time) / self.ramp_time

    def angle(self, t: ArrayLike) -> np.ndarray:
        t, phase = self._phase(t)
        w0, change, tf = self.initial_rate, self.final_rate - self.initial_rate, self.ramp_time
        ramp = w0 * t + change * t**2 / (2 * tf) + change * tf / (4 * np.pi**2) * (np.cos(phase) - 1)
        return np.where(t <= tf, ramp, self.final_rate * (t - tf / 2) + w0 * tf / 2)

    def angular_velocity(self, t: ArrayLike) -> np.ndarray:
        w0, change, tf = self.initial_rate, self.final_rate - self.initial_rate, self.ramp_time
        if isinstance(t, float):  # integrators call this per stage: skip numpy's overhead
            if t > tf:
                return self.final_rate
            return w0 + change * (t / tf - math.sin(2 * math.pi * t / tf) / (2 * math.pi))
        t, phase = self._phase(t)
        return np.where(t <= tf, w0 + change * t / tf - change / (2 * np.pi) * np.sin(phase), self.final_rate)

    def angular_acceleration(self, t: ArrayLike) -> np.ndarray:
        change, tf = self.final_rate - self.initial_rate, self.ramp_time
        if isinstance(t, float):
            return 0.0 if t > tf else change / tf * (1 - math.cos(2 * math.pi * t / tf))
        t, phase = self._phase(t)
        return np.where(t <= tf, change / tf * (1 - np.cos(phase)), 0.0)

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
        return self.rate * np.asarray(t, dtype=float)

    def angular_velocity(self, t: ArrayLike) -> np.ndarray:
        return np.full_like(np.asarray(t, dtype=float), self.rate)

    def angular_acceleration(self, t: ArrayLike) -> np.ndarray:
        return np.zeros_like(np.asarray(t, dtype=float))

    @property
    def max_rate(self) -> float:
        return abs(self.rate)
