"""Physical scales of a run, and every time and force default the models derive from them.

No default is an absolute number tuned on one beam: each comes from the beam and the hub
profile of the run (SI units).

* Frequencies: the first ``MODES`` in-plane bending frequencies omega_k of the real
  (stiffened) beam at the profile's largest rate W_max (``rotating_continuum``); the
  largest rate gives the highest frequencies, so the rules below hold over the whole run.
* Excitation: a profile's varying piece of time scale t_f (a spin-up's ramp, a slew, a
  table's row spacing, ``hub.Piece``) excites frequencies up to about 4 / t_f Hz (the
  spectrum of eq. (45)'s (1 - cos) acceleration pulse falls off as omega^-3 beyond); a
  constant rate from t = 0, or a torque switched on, is a step load and excites every mode.
* A torque-driven hub (``hub_torque.TorqueHub``) takes the scales of its rigid-body motion
  (``motion``): the rate it would reach if the beam did not bend.
* Resolved modes: mode 1 always, and modes 2..``MODES`` whose omega_k lies below the
  excitation (the others respond quasi-statically).

Rules:

* Exudyn step h (generalized-alpha, second order, error ~ (omega h)^2): ``PERIOD_STEPS``
  steps per period of mode 1 and ``HIGHER_MODE_STEPS`` per period of each higher resolved
  mode, rounded down to the R10 series (1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5, 6.3, 8 x 10^k)
  so the steps are readable and a beam scaled by a power of ten gets the same steps in
  units of its own periods.
* Output step: the same rule rounded down to 1, 2, 5 x 10^k, at most end_time / 200 and at
  least end_time / ``MAX_DEFAULT_SAMPLES``.
* Linear model: its largest step in a varying piece is t_f / ``RAMP_STEPS`` (each piece is
  integrated on its own, so a ramp of any length is resolved); its exponential collocation
  (``method="exact"``) takes at most that and ``COLLOCATION_PERIOD_STEPS`` steps per period of
  the fastest resolved mode, a whole multiple (or fraction) of the output step, so the samples
  fall at the same places in every step and a halved step keeps them there; its velocity
  scale is max(W_max, omega_1(0)).
* Force scale (Newton tolerance): the larger of the centrifugal load (rho A L + m_T)
  W_max^2 (r + L) and the bending force EI / L^2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from models import rotating_continuum
from models.beam import BeamParameters
from models.hub import HubProfile
from models.hub_torque import TorqueHub

MODES = 3
PERIOD_STEPS = 200
HIGHER_MODE_STEPS = 40
RAMP_STEPS = 8
COLLOCATION_PERIOD_STEPS = 4
EXCITATION_HZ_PER_INVERSE_RAMP = 4.0
MAX_DEFAULT_SAMPLES = 100_000

_R10 = (1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0)
_R3 = (1.0, 2.0, 5.0)


def round_down(value: float, series: tuple[float, ...] = _R10) -> float:
    """The largest number of ``series`` x 10^k that is <= ``value`` (> 0)."""
    exponent = math.floor(math.log10(value))
    for mantissa in reversed(series):
        candidate = mantissa * 10.0**exponent
        if candidate <= value * (1 + 1e-12):
            return candidate
    return series[-1] * 10.0 ** (exponent - 1)


def motion(beam: BeamParameters, hub: HubProfile | TorqueHub) -> HubProfile:
    """The hub motion the scales build on: the profile itself, or a torque-driven hub's
    rigid-body motion (``TorqueHub.rigid_motion``)."""
    return hub.rigid_motion(beam) if isinstance(hub, TorqueHub) else hub


def shortest_variation(hub: HubProfile) -> float | None:
    """The smallest time scale of the profile's varying pieces, s; None if its rate never varies."""
    varying = [piece.scale for piece in hub.pieces if not piece.constant]
    return min(varying) if varying else None


def excitation_frequency(hub: HubProfile) -> float:
    """Highest frequency the profile excites, rad/s (inf for a step such as ``ConstantRate``)."""
    shortest = shortest_variation(hub)
    if hub.starts_with_step or (shortest is not None and not math.isfinite(shortest)):
        return math.inf
    return 0.0 if shortest is None else 2 * math.pi * EXCITATION_HZ_PER_INVERSE_RAMP / shortest


def omega_s(beam: BeamParameters) -> float:
    """sqrt(EI / (rho A L^4)), rad/s: the bending frequency scale of the beam (omega_1 of the
    cantilever at rest is 3.516 omega_s without a tip mass)."""
    return math.sqrt(beam.bending_stiffness / (beam.mass_per_length * beam.length**4))


@dataclass(frozen=True)
class Scales:
    """The scales of a run.

    Attributes
    ----------
    omega_s : float
        sqrt(EI / (rho A L^4)), rad/s.
    max_rate : float
        W_max, rad/s.
    frequencies : ndarray, (MODES,)
        omega_k of the stiffened beam at W_max, rad/s.
    excitation : float
        Highest frequency the hub profile excites, rad/s.
    resolved : ndarray
        The frequencies the time step must resolve (mode 1 and the excited higher modes), rad/s.
    force : float
        Force scale, N.
    """

    omega_s: float
    max_rate: float
    frequencies: np.ndarray
    excitation: float
    resolved: np.ndarray
    force: float

    @property
    def step_bound(self) -> float:
        """The unrounded step of the rule in the module docstring, s."""
        counts = np.r_[PERIOD_STEPS, np.full(self.resolved.size - 1, HIGHER_MODE_STEPS)]
        return float(np.min(2 * np.pi / (counts * self.resolved)))


@lru_cache(maxsize=16384)  # a sweep's points (at most 10 000) each ask for theirs several times
def scales(beam: BeamParameters, hub: HubProfile | TorqueHub) -> Scales:
    """The physical scales of ``beam`` driven by ``hub``."""
    hub = motion(beam, hub)
    rate = hub.max_rate
    omega = rotating_continuum.frequencies(beam, rate, MODES, stiffening=True)
    excitation = excitation_frequency(hub)
    resolved = np.r_[omega[0], omega[1:][omega[1:] <= excitation]]
    reach = beam.hub_radius + beam.length
    centrifugal = (beam.beam_mass + beam.tip_mass) * rate**2 * reach
    return Scales(
        omega_s=omega_s(beam),
        max_rate=rate,
        frequencies=omega,
        excitation=excitation,
        resolved=resolved,
        force=max(centrifugal, beam.bending_stiffness / beam.length**2),
    )


def exudyn_step(beam: BeamParameters, hub: HubProfile) -> float:
    """Default generalized-alpha step of the Exudyn models, s."""
    return round_down(scales(beam, hub).step_bound)


def ffrf_modes(beam: BeamParameters, hub: HubProfile) -> int:
    """Default clamped modes of the floating frame (``ffrf``): twice the bending modes the step
    resolves (mode 1 and the excited ones), so that the verification's halved basis still has them."""
    return 2 * int(scales(beam, hub).resolved.size)


def output_step(beam: BeamParameters, hub: HubProfile, end_time: float) -> float:
    """Default output interval, s, for a run of ``end_time`` s."""
    step = round_down(min(scales(beam, hub).step_bound, end_time / 200.0), _R3)
    return max(step, end_time / MAX_DEFAULT_SAMPLES)


def collocation_step(beam: BeamParameters, hub: HubProfile, output_step: float | None = None) -> float:
    """Default step of the linear models' exponential collocation in a ramp, s: the rule in the
    module docstring, aligned to ``output_step`` (s) when it is given."""
    bound = 2 * math.pi / (COLLOCATION_PERIOD_STEPS * float(scales(beam, hub).resolved.max()))
    shortest = shortest_variation(motion(beam, hub))
    if shortest is not None:
        bound = min(bound, shortest / RAMP_STEPS)
    if output_step is None:
        return bound
    if bound >= output_step:
        return output_step * math.floor(bound / output_step * (1 + 1e-12))
    return output_step / math.ceil(output_step / bound)


def linear_velocity_scale(beam: BeamParameters, hub: HubProfile) -> float:
    """max(W_max, omega_1(0)) in rad/s: the rate that turns the linear model's length and
    angle scales into velocity scales."""
    return max(motion(beam, hub).max_rate, float(rotating_continuum.frequencies(beam, 0.0, 1)[0]))
