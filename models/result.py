"""The result every model returns: tip point B (and on request the centre line) in the rotating frame, status, cost."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

Status = Literal["ok", "diverged", "failed"]


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Time series of the free end B in the rotating frame and how the run ended.

    Attributes
    ----------
    model : str
        Model name (a key of ``models.MODEL_MODULES``).
    time : ndarray
        Output times, s; ends at the last output time reached.
    tip_transverse : ndarray
        eta_B, transverse deflection of B, m.
    tip_axial : ndarray
        xi_B - xi_B(0), axial displacement of B from its place xi_B(0) = r + L on the undeformed
        beam (the paper's notation, not the value at t = 0: a run from a steady state starts
        at the steady stretch), m.
    status : {"ok", "diverged", "failed"}
        ``diverged``: |eta_B| or |xi_B - xi_B(0)| exceeded the divergence threshold;
        ``failed``: the solver could not continue (see ``message``).
    diverged_at : float or None
        Time at which the threshold was crossed, s.
    wall_time_s : float
        Wall time of the time integration, s (model build excluded).
    steps : int
        Number of time steps taken.
    build_time_s : float
        Wall time of building the model, s.
    message : str
        Solver message (empty when ``ok``).
    solver_stats : dict
        Further solver statistics (function evaluations, Newton iterations, ...).
    shape : ndarray or None
        Centre line at the output times, (len(time), K, 2): xi and eta (m) in the rotating
        frame of K material points from the clamp A to the free end B (option
        ``shape_points``); None when not asked for.
    hub_angle, hub_rate : ndarray or None
        theta (rad) and theta_dot (rad/s) of the hub at the output times: the profile's for a
        prescribed hub, the model's unknowns for a torque-driven one (``hub_torque``); None
        only for a result made without them (an empty failure).
    """

    model: str
    time: np.ndarray
    tip_transverse: np.ndarray
    tip_axial: np.ndarray
    status: Status
    diverged_at: float | None
    wall_time_s: float
    steps: int
    build_time_s: float = 0.0
    message: str = ""
    solver_stats: dict = field(default_factory=dict)
    shape: np.ndarray | None = None
    hub_angle: np.ndarray | None = None
    hub_rate: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = len(self.time)
        if len(self.tip_transverse) != n or len(self.tip_axial) != n:
            raise ValueError("SimulationResult: time and tip series must have equal length")
        if self.shape is not None and (self.shape.ndim != 3 or self.shape.shape[0] != n or self.shape.shape[2] != 2):
            raise ValueError(f"SimulationResult.shape: must be (len(time), points, 2), not {self.shape.shape}")
        for name in ("hub_angle", "hub_rate"):
            value = getattr(self, name)
            if value is None and n == 0:
                value = np.zeros(0)
            if value is not None:
                value = np.asarray(value, dtype=float)
                if value.shape != (n,):
                    raise ValueError(f"SimulationResult.{name}: must have the {n} samples of time, not {value.shape}")
                object.__setattr__(self, name, value)
        for name in ("time", "tip_transverse", "tip_axial", "shape", "hub_angle", "hub_rate"):
            value = getattr(self, name)
            if value is not None and not np.all(np.isfinite(value)):
                raise ValueError(f"SimulationResult.{name}: contains NaN or inf")
