"""Warnings for a scene that runs but leaves its beam theory's domain, or whose profile does not fit the beam or the run."""

from __future__ import annotations

import math
import warnings

import numpy as np

from models import rotating_continuum, scales
from models.hub_table import TableProfile

#: A radius of gyration sqrt(I / A) of at least the length is no beam (area and second moment
#: swapped, or in other units); below this slenderness L / sqrt(I / A) shear and rotary
#: inertia, which only ``beam2d`` has, change the first frequency by a per cent or more.
SLENDERNESS = 20.0
#: Centrifugal strain P(0) / (E A) at the root beyond which the small-strain models (the linear
#: ones, the floating frame's linear modes, the cable's constitutive law) leave their domain.
STRAIN = 0.02
#: A table whose interpolated rate changes so fast that its steepest acceleration would cover
#: the table's whole range of rates within this fraction of the beam's first period is, for
#: the beam, a step (every mode excited): worth a warning.
FAST_TABLE = 0.1
#: A run that ends before this fraction of its hub's manoeuvre (a ramp, a slew, the phases, a
#: torque) has passed is implausible: part of a ramp is a fair study, a sliver of it a slip.
MANOEUVRE_SEEN = 0.1
#: The scene keys that set when each profile stops varying.
_PROFILE_KEYS = {"spin-up": "hub.ramp_time", "spin-down": "hub.ramp_time", "slew": "hub.slew_time",
                 "phases": "hub.phases", "table": "hub.table"}


def root_strain(beam, rate: float) -> float:
    """Centrifugal strain at the clamp, P(0) / (E A), at hub rate ``rate`` (rad/s): P(0) =
    rate^2 [rho A (r L + L^2 / 2) + m_T (r + L)] (N)."""
    mass_moment = beam.density * beam.area * (beam.hub_radius * beam.length + beam.length**2 / 2)
    load = rate**2 * (mass_moment + beam.tip_mass * (beam.hub_radius + beam.length))
    return load / (beam.youngs_modulus * beam.area)


def concerns(scene) -> list[str]:
    """One line per way ``scene`` leaves the domain of its models or is implausible (empty: none)."""
    beam, where = scene.beam, scene.source or scene.name
    out = []
    gyration = math.sqrt(beam.second_moment / beam.area)
    if gyration >= beam.length:
        out.append(f"{where}: beam.second_moment / beam.area = {beam.second_moment:.4g} / {beam.area:.4g} gives a "
                   f"radius of gyration sqrt(I/A) = {gyration:.4g} m, not below beam.length = {beam.length:.4g} m: no "
                   "beam has that (area and second moment swapped, or not in m^2 and m^4?)")
    elif beam.length / gyration < SLENDERNESS:
        out.append(f"{where}: beam.length / sqrt(beam.second_moment / beam.area) = {beam.length / gyration:.4g}, below "
                   f"{SLENDERNESS:g}: shear and rotary inertia matter, and only beam2d has them")
    rate = scales.motion(beam, scene.hub.motion()).max_rate
    strain = root_strain(beam, rate)
    if strain > STRAIN:
        out.append(f"{where}: the centrifugal strain at the root at {rate:.4g} rad/s is {strain:.4g} (beam.length = "
                   f"{beam.length:.4g} m, beam.density, beam.youngs_modulus, the hub's rate): beyond {STRAIN:g} the "
                   "small-strain models leave their domain (lengths in m, rates in rad/s?)")
    out += _profile_concerns(scene, where)
    return out


def _profile_concerns(scene, where: str) -> list[str]:
    """The run ends before the hub's manoeuvre (or torque) does; a table that is a step."""
    hub, end = scene.hub, scene.run.end_time
    out = []
    if hub.torque_driven:
        stops, key = (hub.torque_time, "hub.torque_time") if hub.torque_time is not None else (None, "")
    else:
        varying = [piece.end for piece in hub.motion().pieces if not piece.constant]
        stops, key = (varying[-1], _PROFILE_KEYS.get(hub.profile, "hub.profile")) if varying else (None, "")
    if stops is not None and math.isfinite(stops) and end < MANOEUVRE_SEEN * stops:
        out.append(f"{where}: run.end_time = {end:.4g} s sees under {MANOEUVRE_SEEN:g} of the hub's manoeuvre, which "
                   f"ends at {stops:.4g} s ({key}): final_rate and ramp_time swapped, or a unit slip?")
    return out + _table_concerns(scene, where)


def _table_concerns(scene, where: str) -> list[str]:
    """A rate or angle table whose interpolated rate (what the models see) changes faster than
    the beam's first period resolves: a step or noise in the table, not a manoeuvre. The period
    is the one at the table's slowest rate (the longest: the beam is softest there)."""
    hub = scene.hub.motion()
    if not isinstance(hub, TableProfile):
        return []
    times = hub.interval_times()
    rate = hub.angular_velocity(times)
    spread = float(rate.max() - rate.min())
    if spread == 0.0:
        return []
    steepest = float(np.abs(hub.angular_acceleration(times)).max())
    first = float(rotating_continuum.frequencies(scene.beam, float(np.abs(rate).min()), 1, stiffening=True)[0])
    period, sweep = 2 * math.pi / first, spread / steepest
    if sweep >= FAST_TABLE * period:
        return []
    return [f"{where}: hub.table {scene.hub.table}: its interpolated rate covers the table's range of rates "
            f"({spread:.3g} rad/s) at its steepest acceleration ({steepest:.3g} rad/s^2) in {sweep:.3g} s, under "
            f"{FAST_TABLE:g} of the beam's first period {period:.3g} s: the beam sees a step (every mode excited); "
            "check the table for jumps or noise"]


def warn(scene) -> None:
    """A ``UserWarning`` for each of ``concerns(scene)``."""
    for line in concerns(scene):
        warnings.warn(line, UserWarning, stacklevel=3)
