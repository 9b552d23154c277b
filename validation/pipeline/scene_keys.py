"""What each scene key means to a reader: a short label and its SI unit, the one table of them.

``KEYS`` maps every key of a scene (``name``, ``description``, ``outputs`` and each dotted key of
``validation.pipeline.scene.TABLE_KEYS``) to a ``KeyInfo``; the sweep's figures label their axes
from it (``axis_label``) and docs/fragments.py builds the README's scene-key table from its units.
A unit of ``-`` is a dimensionless number, a name or a list.
"""

from __future__ import annotations

from dataclasses import dataclass

from validation.pipeline.scene import RENAMED_KEYS


@dataclass(frozen=True)
class KeyInfo:
    """A scene key for people: ``label`` (a few words and the symbol of docs/paper.md) and ``unit`` (SI, ``-``: none)."""

    label: str
    unit: str


#: Every scene key, in the order of the README's table.
KEYS: dict[str, KeyInfo] = {
    "name": KeyInfo("scene name", "-"),
    "description": KeyInfo("description", "-"),
    "outputs": KeyInfo("outputs", "-"),
    "run.outputs": KeyInfo("outputs", "-"),
    "beam.length": KeyInfo("beam length L", "m"),
    "beam.density": KeyInfo("density ρ", "kg/m³"),
    "beam.area": KeyInfo("cross-section area A", "m²"),
    "beam.youngs_modulus": KeyInfo("Young's modulus E", "N/m²"),
    "beam.second_moment": KeyInfo("second moment of area I_z", "m⁴"),
    "beam.hub_radius": KeyInfo("hub radius r", "m"),
    "beam.tip_mass": KeyInfo("tip mass m_T", "kg"),
    "beam.poisson_ratio": KeyInfo("Poisson's ratio ν", "-"),
    "beam.shear_coefficient": KeyInfo("shear coefficient κ", "-"),
    "hub.profile": KeyInfo("hub profile", "-"),
    "hub.final_rate": KeyInfo("final hub rate w_f", "rad/s"),
    "hub.initial_rate": KeyInfo("initial hub rate", "rad/s"),
    "hub.ramp_time": KeyInfo("ramp time t_f", "s"),
    "hub.angle": KeyInfo("slew angle", "rad"),
    "hub.slew_time": KeyInfo("slew time", "s"),
    "hub.phases": KeyInfo("rate phases", "-"),
    "hub.table": KeyInfo("hub table", "-"),
    "hub.drive": KeyInfo("hub drive", "-"),
    "hub.inertia": KeyInfo("hub inertia J_hub", "kg m²"),
    "hub.torque": KeyInfo("hub torque τ", "N m"),
    "hub.torque_time": KeyInfo("torque time t_τ", "s"),
    "hub.torque_table": KeyInfo("torque table", "-"),
    "run.end_time": KeyInfo("simulated time", "s"),
    "run.output_step": KeyInfo("output step", "s"),
    "run.models": KeyInfo("models", "-"),
    "run.terms": KeyInfo("terms of eq. (28)", "-"),
    "run.initial_state": KeyInfo("initial state", "-"),
    "run.newton_tolerance": KeyInfo("Newton tolerance", "N"),
    "run.tolerance": KeyInfo("accuracy tolerance (of the peak)", "-"),
    "run.verify": KeyInfo("verify", "-"),
    "run.verify_bound": KeyInfo("verification bound (of the peak)", "-"),
    "discretisation.segments": KeyInfo("segments n", "-"),
    "discretisation.elements": KeyInfo("ANCF elements", "-"),
    "discretisation.beam2d_elements": KeyInfo("beam2d elements", "-"),
    "discretisation.ffrf_modes": KeyInfo("floating-frame modes", "-"),
    "discretisation.step": KeyInfo("Exudyn time step", "s"),
    "run.max_cost": KeyInfo("budget of one run", "s"),
}


def key_info(key: str) -> KeyInfo:
    """The ``KeyInfo`` of a scene key, an old name (``RENAMED_KEYS``) as its new one; KeyError for no scene key."""
    return KEYS[RENAMED_KEYS.get(key, key)]


def axis_label(key: str) -> str:
    """An axis label for a swept key: ``final hub rate w_f [rad/s]`` (no unit for a unit of ``-``)."""
    info = key_info(key)
    return info.label if info.unit == "-" else f"{info.label} [{info.unit}]"
