"""Prescribed hub motions theta(t): angle, rate and acceleration in closed form or from a table.

Each profile also says where its rate is constant and where it varies (``pieces``), so that
integrators cut the run there and step through a varying piece finely enough; the profiles:
the paper's spin-up (eq. 45, also from a higher rate down: a spin-down), a constant rate, a
rest-to-rest slew, a sequence of eq. (45) ramps and holds, and a table of measured rates or
angles (``models.hub_table``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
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


@dataclass(frozen=True)
class Piece:
    """A time span of a profile ending at ``end`` (s, inf for the last): its rate is
    ``constant`` there, or varies on the time scale ``scale`` (s: the duration of a ramp, or
    what a table resolves; a varying piece is integrated in steps of at most a fraction of it)."""

    end: float
    constant: bool
    scale: float = math.inf


def piece_after(profile: "HubProfile", t: float) -> Piece:
    """The piece of ``profile`` that holds the times just after t (s): the first that ends later."""
    for piece in profile.pieces:
        if t < piece.end:
            return piece
    return profile.pieces[-1]


def spans(profile: "HubProfile", end_time: float) -> list[tuple[float, float, Piece]]:
    """(start s, end s, piece) of the pieces of ``profile`` that overlap [0, end_time]."""
    out, start = [], 0.0
    for piece in profile.pieces:
        out.append((start, min(piece.end, end_time), piece))
        if piece.end >= end_time:
            break
        start = piece.end
    return out


def varying_time(profile: "HubProfile", end_time: float) -> tuple[float, int]:
    """The time (s) in [0, end_time] the rate of ``profile`` varies, and in how many pieces."""
    varying = [(b - a) for a, b, piece in spans(profile, end_time) if not piece.constant]
    return float(sum(varying)), len(varying)


def survey_times(profile: "HubProfile", end_time: float, per_scale: int = 16) -> np.ndarray:
    """Times (s) that resolve the rate of ``profile`` over [0, end_time]: each piece's ends, and
    ``per_scale`` points per time scale of a varying piece (at least as many per piece)."""
    parts = [np.array([0.0, end_time])]
    for start, end, piece in spans(profile, end_time):
        count = 2 if piece.constant else per_scale * max(1, math.ceil((end - start) / piece.scale)) + 1
        parts.append(np.linspace(start, end, count))
    return np.unique(np.concatenate(parts))


@runtime_checkable
class HubProfile(Protocol):
    """Hub angle theta (rad), angular velocity theta_dot (rad/s), angular acceleration
    theta_ddot (rad/s^2) of a prescribed hub motion starting at t = 0.

    Each method takes a time t in s (scalar or array) and returns the same shape.
    ``max_rate`` is the largest |theta_dot| over all t >= 0, rad/s. ``pieces`` cut t >= 0 into
    ``Piece``s, in order; ``starts_with_step``: the rate jumps from rest at t = 0 (a step load
    in the rotating frame that excites every mode). A profile may also give
    ``angle_with(t, ops)``, theta(t) in the functions of a ``MathOps``: the Exudyn models then
    hand its formula to the solver (a symbolic offset) instead of setting it every step.
    """

    def angle(self, t: ArrayLike) -> np.ndarray: ...

    def angular_velocity(self, t: ArrayLike) -> np.ndarray: ...

    def angular_acceleration(self, t: ArrayLike) -> np.ndarray: ...

    @property
    def max_rate(self) -> float: ...

    @property
    def pieces(self) -> tuple[Piece, ...]: ...

    @property
    def starts_with_step(self) -> bool: ...


class _Formulas:
    """angle, angular_velocity and angular_acceleration from a profile's ``*_with`` formulas."""

    def angle(self, t: ArrayLike) -> np.ndarray:
        return _evaluate(self.angle_with, t)

    def angular_velocity(self, t: ArrayLike) -> np.ndarray:
        return _evaluate(self.angular_velocity_with, t)

    def angular_acceleration(self, t: ArrayLike) -> np.ndarray:
        return _evaluate(self.angular_acceleration_with, t)

    starts_with_step = False


@dataclass(frozen=True)
class SpinUp(_Formulas):
    """The paper's smooth spin-up, eq. (45), and its integral (errata 7), from an initial rate.

    theta_dot = w_0 + (w_f - w_0) (t/t_f - sin(2 pi t/t_f)/(2 pi)) for t <= t_f, w_f after;
    w_0 = 0 is eq. (45). A nonzero w_0 (with the beam started at its steady state) gives a
    small smooth change of rate, the tap a free vibration at constant rate starts from; a w_0
    above w_f is the mirror of eq. (45), a spin-down.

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

    @property
    def pieces(self) -> tuple[Piece, ...]:
        return (Piece(self.ramp_time, False, self.ramp_time), Piece(math.inf, True))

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

    @property
    def pieces(self) -> tuple[Piece, ...]:
        return (Piece(math.inf, True),)

    @property
    def starts_with_step(self) -> bool:
        return self.rate != 0.0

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


@dataclass(frozen=True)
class Slew(_Formulas):
    """A rest-to-rest slew through ``slew_angle`` in ``slew_time``, then at rest: the cycloidal
    profile, smooth in acceleration (zero at both ends).

    theta_dot = (A / t_s) (1 - cos(2 pi t / t_s)) for t <= t_s, 0 after; theta(t_s) = A.

    Parameters
    ----------
    slew_angle : float
        A, rad (finite, may be negative).
    slew_time : float
        t_s, s (> 0).
    """

    slew_angle: float
    slew_time: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "slew_angle", require_magnitude("Slew", "slew_angle", self.slew_angle, "rad",
                                                                 zero=True, signed=True))
        object.__setattr__(self, "slew_time", require_magnitude("Slew", "slew_time", self.slew_time, "s"))

    @property
    def pieces(self) -> tuple[Piece, ...]:
        return (Piece(self.slew_time, False, self.slew_time), Piece(math.inf, True))

    def angle_with(self, t, ops: MathOps):
        A, ts = self.slew_angle, self.slew_time
        phase = 2 * math.pi * ops.minimum(t, ts) / ts
        return ops.where(t <= ts, A / ts * t - A / (2 * math.pi) * ops.sin(phase), A + 0.0 * t)

    def angular_velocity_with(self, t, ops: MathOps):
        A, ts = self.slew_angle, self.slew_time
        phase = 2 * math.pi * ops.minimum(t, ts) / ts
        return ops.where(t <= ts, A / ts * (1 - ops.cos(phase)), 0.0 * t)

    def angular_acceleration_with(self, t, ops: MathOps):
        A, ts = self.slew_angle, self.slew_time
        phase = 2 * math.pi * ops.minimum(t, ts) / ts
        return ops.where(t <= ts, 2 * math.pi * A / ts**2 * ops.sin(phase), 0.0 * t)

    @property
    def max_rate(self) -> float:
        return 2 * abs(self.slew_angle) / self.slew_time


@dataclass(frozen=True)
class Phase:
    """One phase of ``Phases``: a ramp of eq. (45) shape to ``rate`` (rad/s) lasting ``ramp``
    (s, > 0), then ``hold`` s (>= 0) at that rate."""

    rate: float
    ramp: float
    hold: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "rate", require_magnitude("Phase", "rate", self.rate, "rad/s", zero=True, signed=True))
        object.__setattr__(self, "ramp", require_magnitude("Phase", "ramp", self.ramp, "s"))
        hold = require_magnitude("Phase", "hold", self.hold, "s", zero=True)
        object.__setattr__(self, "hold", hold)


@dataclass(frozen=True)
class Phases:
    """Ramps and holds in sequence (a step test): each ``Phase`` ramps from the rate before it
    (``initial_rate`` for the first) as eq. (45) does, ``SpinUp`` of that phase shifted in
    time, then holds its rate; the last rate is held after the last phase.

    Parameters
    ----------
    phases : tuple of Phase
        At least one.
    initial_rate : float
        The rate at t = 0, rad/s (finite), default 0.
    """

    phases: tuple[Phase, ...]
    initial_rate: float = 0.0
    _ramps: tuple = field(init=False, repr=False, compare=False)
    _starts: np.ndarray = field(init=False, repr=False, compare=False)
    _pieces: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.phases, (tuple, list)) or not self.phases or not all(
                isinstance(p, Phase) for p in self.phases):
            raise ValueError(f"Phases.phases = {self.phases!r}: must be a non-empty list of Phase")
        object.__setattr__(self, "phases", tuple(self.phases))
        object.__setattr__(self, "initial_rate", require_magnitude("Phases", "initial_rate", self.initial_rate,
                                                                   "rad/s", zero=True, signed=True))
        # (start s, the ramp as a SpinUp from its start, angle at its start rad) of each phase
        ramps, t, rate, angle = [], 0.0, self.initial_rate, 0.0
        for phase in self.phases:
            ramp = SpinUp(phase.rate, phase.ramp, initial_rate=rate)
            ramps.append((t, ramp, angle))
            span = phase.ramp + phase.hold
            angle += float(ramp.angle(span))
            t, rate = t + span, phase.rate
        object.__setattr__(self, "_ramps", tuple(ramps))
        object.__setattr__(self, "_starts", np.array([start for start, _, _ in ramps]))
        object.__setattr__(self, "_pieces", self._cut())

    @property
    def pieces(self) -> tuple[Piece, ...]:
        return self._pieces

    def _cut(self) -> tuple[Piece, ...]:
        out, t = [], 0.0
        for phase in self.phases:
            t += phase.ramp
            out.append(Piece(t, False, phase.ramp))
            if phase.hold > 0:
                t += phase.hold
                out.append(Piece(t, True))
        if out[-1].constant:
            out.pop()
        out.append(Piece(math.inf, True))
        return tuple(out)

    starts_with_step = False

    def _combine(self, t: ArrayLike, part: Callable) -> np.ndarray:
        # each time evaluated by the phase it lies in only (searched): the cost of an evaluation
        # does not grow with the number of phases
        scalar = isinstance(t, float)
        t = np.asarray(t, dtype=float)
        index = np.searchsorted(self._starts, t, side="right") - 1
        out = np.zeros_like(t)
        for k in np.unique(index[index >= 0]):
            start, ramp, angle = self._ramps[k]
            here = index == k
            out[here] = part(ramp, np.maximum(t[here] - start, 0.0), angle)
        return float(out) if scalar else out

    def angle(self, t: ArrayLike) -> np.ndarray:
        return self._combine(t, lambda ramp, s, angle: angle + ramp.angle(s))

    def angular_velocity(self, t: ArrayLike) -> np.ndarray:
        return self._combine(t, lambda ramp, s, angle: ramp.angular_velocity(s))

    def angular_acceleration(self, t: ArrayLike) -> np.ndarray:
        return self._combine(t, lambda ramp, s, angle: ramp.angular_acceleration(s))

    @property
    def max_rate(self) -> float:
        # each ramp is monotonic between its end rates
        return max(abs(self.initial_rate), *(abs(p.rate) for p in self.phases))
