"""A hub driven by a torque: a rigid hub of inertia J_hub whose angle is an unknown of the model.

The torque tau(t) (N m) is piecewise linear through a table's rows and zero after its last
row; a constant torque tau up to t_tau is the table [(0, tau), (t_tau, tau)]. Its impulse
int_0^t tau and the rigid-body motion theta'' = tau / (J_hub + J_beam) are exact
(``rigid_motion``): what the hub would do if the beam did not bend, the scale the models'
defaults and the cost guard build on (``models.scales``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import PPoly

from models._checks import require_magnitude
from models.beam import BeamParameters
from models.hub import Piece


def beam_inertia(beam: BeamParameters) -> float:
    """J_beam, kg m^2: the straight beam's moment of inertia about the hub axis,
    rho A ((r + L)^3 - r^3) / 3 + rho I L + m_T (r + L)^2 (the cross-section's rotary
    inertia rho I L included; the tip mass a point at B)."""
    r, L = beam.hub_radius, beam.length
    return beam.mass_per_length * ((r + L) ** 3 - r**3) / 3 + beam.rotary_inertia * L + beam.tip_mass * (r + L) ** 2


@dataclass(frozen=True, eq=False)
class TorqueHub:
    """A hub of inertia ``inertia`` driven by the torque through (``time``, ``torque``).

    Parameters
    ----------
    inertia : float
        J_hub, kg m^2 (> 0): the hub alone, without the beam.
    time, torque : tuple of float
        The torque table: s from 0, strictly increasing (at least two rows), N m; tau is
        linear between rows and zero after the last.
    initial_rate : float
        theta'(0), rad/s (finite), default 0.
    """

    inertia: float
    time: tuple[float, ...]
    torque: tuple[float, ...]
    initial_rate: float = 0.0
    _impulse: PPoly = field(init=False, repr=False, compare=False)
    _torque: PPoly = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "inertia", require_magnitude("TorqueHub", "inertia", self.inertia, "kg m^2"))
        object.__setattr__(self, "initial_rate", require_magnitude("TorqueHub", "initial_rate", self.initial_rate,
                                                                   "rad/s", zero=True, signed=True))
        t, tau = np.asarray(self.time, dtype=float).ravel(), np.asarray(self.torque, dtype=float).ravel()
        if t.size != tau.size or t.size < 2:
            raise ValueError(f"TorqueHub: {t.size} times and {tau.size} torques: needs two or more of each")
        if not (np.isfinite(t).all() and np.isfinite(tau).all()) or t[0] != 0.0 or (np.diff(t) <= 0).any():
            raise ValueError("TorqueHub.time: must start at 0 s and increase strictly, with finite torques")
        object.__setattr__(self, "time", tuple(t.tolist()))
        object.__setattr__(self, "torque", tuple(tau.tolist()))
        # linear pieces, then a zero piece after the last row (extrapolated to all later t)
        slope = np.diff(tau) / np.diff(t)
        coefficients = np.vstack([np.r_[slope, 0.0], np.r_[tau[:-1], 0.0]])
        torque = PPoly(coefficients, np.r_[t, t[-1] + 1.0])
        object.__setattr__(self, "_torque", torque)
        object.__setattr__(self, "_impulse", torque.antiderivative())

    @classmethod
    def constant(cls, inertia: float, torque: float, torque_time: float, initial_rate: float = 0.0) -> TorqueHub:
        """tau (N m) from t = 0 to ``torque_time`` (s, > 0), zero after."""
        tau = require_magnitude("TorqueHub", "torque", torque, "N m", zero=True, signed=True)
        end = require_magnitude("TorqueHub", "torque_time", torque_time, "s")
        return cls(inertia, (0.0, end), (tau, tau), initial_rate)

    def __eq__(self, other) -> bool:
        return isinstance(other, TorqueHub) and self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    def _key(self) -> tuple:
        return self.inertia, self.time, self.torque, self.initial_rate

    @property
    def end(self) -> float:
        """The time after which the torque is zero, s."""
        return self.time[-1]

    def torque_at(self, t: ArrayLike) -> np.ndarray:
        """tau(t), N m."""
        return self._torque(np.maximum(np.asarray(t, dtype=float), 0.0))

    def impulse(self, t: ArrayLike) -> np.ndarray:
        """int_0^t tau, N m s (exact for the piecewise-linear torque)."""
        return self._impulse(np.maximum(np.asarray(t, dtype=float), 0.0))

    def work_bound(self) -> float:
        """int |tau| dt over the table, N m s: bounds the change of angular momentum."""
        t, tau = np.asarray(self.time), np.asarray(self.torque)
        fine = np.linspace(0.0, self.end, 64 * t.size)
        return float(np.trapezoid(np.abs(np.interp(fine, t, tau)), fine))

    def rigid_motion(self, beam: BeamParameters) -> RigidMotion:
        """The hub's motion if the beam were rigid: theta'' = tau / (J_hub + J_beam)."""
        return RigidMotion(self, self.inertia + beam_inertia(beam))

    @property
    def pieces(self) -> tuple[Piece, ...]:
        """One piece per row interval of the torque (its slope changes at the rows, so an
        integrator's steps end there), then no torque."""
        t = self.time
        return (*(Piece(b, False, b - a) for a, b in zip(t[:-1], t[1:])), Piece(math.inf, True))


@dataclass(frozen=True)
class RigidMotion:
    """The ``HubProfile`` of a ``TorqueHub`` turning the rigid beam: total inertia ``inertia``
    (kg m^2), theta' = w_0 + impulse / J, theta from the impulse's exact antiderivative."""

    hub: TorqueHub
    inertia: float

    def angle(self, t: ArrayLike) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        return self.hub.initial_rate * t + self.hub._impulse.antiderivative()(np.maximum(t, 0.0)) / self.inertia

    def angular_velocity(self, t: ArrayLike) -> np.ndarray:
        return self.hub.initial_rate + self.hub.impulse(t) / self.inertia

    def angular_acceleration(self, t: ArrayLike) -> np.ndarray:
        return self.hub.torque_at(t) / self.inertia

    @property
    def max_rate(self) -> float:
        return abs(self.hub.initial_rate) + self.hub.work_bound() / self.inertia

    @property
    def pieces(self) -> tuple[Piece, ...]:
        return self.hub.pieces

    @property
    def starts_with_step(self) -> bool:
        """A torque switched on at t = 0 or off at its end is a step of the hub's acceleration
        (every mode excited)."""
        return self.hub.torque[0] != 0.0 or self.hub.torque[-1] != 0.0


def balances(hub: TorqueHub, time: np.ndarray, rate: np.ndarray, momentum: np.ndarray,
             energy: np.ndarray) -> dict[str, float]:
    """A torque-driven run's own checks from its output ``time`` (s), hub ``rate`` (rad/s), total
    angular momentum about the hub axis ``momentum`` (kg m^2/s) and energy ``energy`` (J):

    * ``angular_momentum_drift``: max |H - H(0) - int tau dt| / max |H|;
    * ``angular_momentum_drift_free``: max |H - H(t_tau)| / max |H| after the torque's end t_tau
      (only the integrator's error; 0.0 if the run ends before it);
    * ``energy_drift``: max |E - E(0) - W| / max |E - E(0)|, W = int tau theta' dt by the
      trapezoidal rule on the outputs (undamped runs; the rule's error is part of it).
    """
    if len(time) < 2:
        return {}
    scale = max(float(np.abs(momentum).max()), 1e-300)
    power = hub.torque_at(time) * rate
    work = np.r_[0.0, np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(time))]
    change = float(np.abs(energy - energy[0]).max())
    after = time >= hub.end
    free = float(np.abs(momentum[after] - momentum[after][0]).max() / scale) if after.sum() > 1 else 0.0
    return {"angular_momentum_drift": float(np.abs(momentum - momentum[0] - hub.impulse(time)).max() / scale),
            "angular_momentum_drift_free": free,
            "energy_drift": float(np.abs(energy - energy[0] - work).max() / change) if change > 0 else 0.0}
