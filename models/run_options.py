"""Checks and defaults shared by every model's ``simulate``: segments, output grid, divergence bound, step budget."""

from __future__ import annotations

import numpy as np

from models._checks import require_int, require_range
from models import scales
from models.beam import BeamParameters
from models.hub import HubProfile


#: Default number n of elastic segments of the rigid segment models (``rsm``, ``rsm-stiffened``,
#: ``chain``; option ``segments``): the paper's n (Section 4).
DEFAULT_SEGMENTS = 20

#: Default number of ANCF elements of models/exudyn_ancf.py: the smallest count whose peak
#: eta_B is within 0.1 % of 32 elements on Fig. 4, w_f = 2 (tests/test_exudyn_ancf.py).
#: Kept here, free of Exudyn, so that loading a scene does not import it.
ANCF_DEFAULT_ELEMENTS = 8

#: Default element order and count of models/exudyn_beam2d.py (docs/beam-formulations.md).
BEAM2D_DEFAULT_ORDER = 2
BEAM2D_DEFAULT_ELEMENTS = 4

#: Initial states of every model (option ``initial_state``): ``rest``, the undeformed beam at rest
#: in the rotating frame; ``steady``, the relative equilibrium at the hub's initial rate
#: theta'(0): the straight beam stretched by its centrifugal load, at rest in the rotating frame.
INITIAL_STATES = ("rest", "steady")

#: Most output samples a run may ask for: a typo such as output_step = 1e-9 would
#: otherwise make the output grid alone take gigabytes.
MAX_SAMPLES = 10_000_000


def output_times(end_time: float, output_step: float) -> np.ndarray:
    """Output times 0, dt, 2 dt, ..., end_time in s (end_time > 0, 0 < dt <= end_time,
    at most ``MAX_SAMPLES`` samples).

    The last point is ``end_time`` itself even if it is not a multiple of dt.
    """
    end_time = require_range("simulate", "end_time", end_time, low=0.0, low_inclusive=False, what="> 0 s")
    output_step = require_range(
        "simulate", "output_step", output_step, low=0.0, low_inclusive=False, what="> 0 s"
    )
    if end_time / output_step > MAX_SAMPLES:
        raise ValueError(
            f"simulate.output_step = {output_step!r}: gives more than {MAX_SAMPLES:.0e} output samples "
            f"over end_time = {end_time!r} s; must be >= end_time / {MAX_SAMPLES:.0e}"
        )
    if output_step > end_time:
        raise ValueError(
            f"simulate.output_step = {output_step!r}: must be <= end_time = {end_time!r} s"
        )
    count = int(np.floor(end_time / output_step + 1e-9))
    times = output_step * np.arange(count + 1)
    if end_time - times[-1] > 1e-9 * end_time:
        times = np.append(times, end_time)
    times[-1] = min(times[-1], end_time)
    return times


def divergence_threshold(beam: BeamParameters, threshold: float | None) -> float:
    """Bound on |eta_B| and |xi_B - xi_B(0)| in m beyond which a run is ``diverged``.

    Default: the beam length L (issue 2); an explicit value must be > 0.
    """
    if threshold is None:
        return beam.length
    return require_range(
        "simulate", "divergence_threshold", threshold, low=0.0, low_inclusive=False, what="> 0 m"
    )


def sample_times(beam: BeamParameters, hub: HubProfile, end_time: float, output_step: float | None) -> np.ndarray:
    """``output_times`` with the output step of the call, or from the physics of the run
    (``models.scales.output_step``) when it is None."""
    if output_step is None:
        end_time = require_range("simulate", "end_time", end_time, low=0.0, low_inclusive=False, what="> 0 s")
        output_step = scales.output_step(beam, hub, end_time)
    return output_times(end_time, output_step)


def check_segments(value: int) -> int:
    """``value`` (option ``segments``: n, an integer >= 1) checked, or a one-line ValueError."""
    return require_int("simulate", "segments", value, low=1)


def check_max_steps(value: int | None) -> int | None:
    """``value`` (option ``max_steps``: None, or an integer >= 1) checked, or a one-line ValueError."""
    return None if value is None else require_int("simulate", "max_steps", value, low=1)


def max_steps_message(max_steps: int, t: float, end_time: float) -> str:
    """The message of a run stopped by its step budget ``max_steps`` at t (s) of ``end_time`` (s)."""
    return f"stopped after max_steps = {max_steps} steps at t = {t:g} s of {end_time:g} s"


def check_initial_state(value: str) -> str:
    """``value`` if it is one of ``INITIAL_STATES``, else a one-line ValueError."""
    if value not in INITIAL_STATES:
        raise ValueError(f"simulate.initial_state = {value!r}: must be one of {', '.join(INITIAL_STATES)}")
    return value


def shape_coordinates(beam: BeamParameters, shape_points: int | None) -> np.ndarray | None:
    """Material coordinates x_k = k L / (K - 1), k = 0 .. K - 1, of the ``shape`` output (m from
    the clamp A to the free end B) for ``shape_points`` K >= 2; None: no shape output."""
    if shape_points is None:
        return None
    count = require_int("simulate", "shape_points", shape_points, low=2)
    return np.linspace(0.0, beam.length, count)


def undeformed_shape(beam: BeamParameters, x: np.ndarray) -> np.ndarray:
    """(xi, eta) of the material points x (m) of the undeformed beam in the rotating frame, (k, 2), m."""
    return np.stack([beam.hub_radius + x, np.zeros_like(x)], axis=1)
