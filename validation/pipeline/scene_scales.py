"""A scene's physical scales formed once on loading, or one error naming what keeps them from forming."""

from __future__ import annotations

from dataclasses import fields

import numpy as np

from models import BeamParameters, scales

#: The paper's spin-up (eq. 45): the defaults of hub.final_rate (rad/s) and hub.ramp_time (s).
DEFAULT_FINAL_RATE = 2.0
DEFAULT_RAMP_TIME = 15.0


def _short(value) -> str:
    """A value's repr, cut to a line."""
    text = repr(value)
    return text if len(text) <= 80 else f"{text[:60]}... <{len(text)} characters>"


def derived_scales(scene) -> float:
    """The scene's physical scales (``models.scales``) computed once, so a scene whose keys
    overflow or underflow them in combination is refused here, naming the cause: the hub key
    if the hub's largest rate is not finite, else the scale that fails and the key farthest,
    in decades, from the paper's value (the hub's largest rate counting as its key's value);
    returns the physics output step, s."""
    hub = scene.hub
    rate = scales.motion(scene.beam, hub.motion()).max_rate
    if not np.isfinite(rate):
        key = _hub_key(scene)
        raise ValueError(f"{key} = {_short(getattr(hub, key[4:]))}: gives a largest hub rate of {rate!r} rad/s: must "
                         "give a finite one (check the units, SI)")
    what = f"bending frequencies at the largest rate {rate:.4g} rad/s"
    try:
        with np.errstate(all="raise"):
            found = scales.scales(scene.beam, hub.motion())
            if not all(np.isfinite([found.omega_s, *found.frequencies])):
                raise FloatingPointError("not finite")
            what = f"centrifugal load at {rate:.4g} rad/s, output step"
            step = scales.output_step(scene.beam, hub.motion(), scene.run.end_time)
        if not np.isfinite(found.force) or not np.isfinite(step) or step <= 0.0:
            raise FloatingPointError("not finite")
    except (ArithmeticError, ValueError, np.linalg.LinAlgError) as error:
        key, value = _farthest_from_default(scene, rate)
        raise ValueError(f"{key} = {_short(value)}: with the other keys it gives no finite physical scale ({what}: "
                         f"{type(error).__name__}); bring it nearer the paper's value or check the units (SI)") from None
    return step


#: The hub key that sets a prescribed profile's rates, by ``hub.profile`` (else hub.final_rate).
_HUB_RATE_KEYS = {"table": "hub.table", "phases": "hub.phases", "slew": "hub.angle", "spin-down": "hub.initial_rate"}


def _hub_key(scene) -> str:
    """The hub key that sets the scene's hub rates."""
    return "hub.inertia" if scene.hub.torque_driven else _HUB_RATE_KEYS.get(scene.hub.profile, "hub.final_rate")


def _farthest_from_default(scene, rate: float) -> tuple[str, object]:
    """The beam or hub key whose value is farthest, in decades, from the paper's default, and
    its value; the hub's key is judged by the largest rate ``rate`` (rad/s) it gives."""
    defaults = BeamParameters()
    candidates = {f"beam.{f.name}": (getattr(scene.beam, f.name), getattr(defaults, f.name))
                  for f in fields(BeamParameters)}
    hub_key = _hub_key(scene)
    candidates[hub_key] = (rate, DEFAULT_FINAL_RATE)
    if scene.hub.ramp_time is not None:
        candidates["hub.ramp_time"] = (scene.hub.ramp_time, DEFAULT_RAMP_TIME)

    def decades(pair: tuple[float, float]) -> float:
        value, default = abs(pair[0]), abs(pair[1]) or 1.0
        return abs(np.log10(value / default)) if value > 0 else 0.0

    key = max(candidates, key=lambda k: decades(candidates[k]))
    return key, getattr(scene.hub, key[4:]) if key.startswith("hub.") else candidates[key][0]
