"""Step loop of the hand-assembled linear models, and the paper's RK4 as a SciPy ``OdeSolver``.

``integrate`` drives any SciPy ``OdeSolver`` step by step, samples the requested output
times from its dense output and stops at the first crossing of a divergence bound, so a
diverging run ends with a status and a time, never with an overflow, and after a budget of
steps, so a run that would go on for hours ends with a status too.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from collections.abc import Iterator
from typing import Any, Callable

import numpy as np
from scipy.integrate import DenseOutput, OdeSolver
from scipy.optimize import brentq

from models.exact import ModalDense
from models.hub import HubProfile
from models.run_options import max_steps_message

#: The first outputs of every ``OdeProblem``: eta_B and xi_B - xi_B(0).
TIP_OUTPUTS = 2


class _CubicHermite(DenseOutput):
    """Cubic Hermite interpolant of one step from both end values and slopes (O(h^4))."""

    def __init__(self, t_old: float, t: float, y_old, y, f_old, f) -> None:
        super().__init__(t_old, t)
        self._y_old, self._y, self._f_old, self._f = y_old, y, f_old, f

    def _call_impl(self, t):
        h = self.t - self.t_old
        s = (np.atleast_1d(t) - self.t_old) / h
        h00 = (1 + 2 * s) * (1 - s) ** 2
        h10 = s * (1 - s) ** 2
        h01 = s**2 * (3 - 2 * s)
        h11 = s**2 * (s - 1)
        y = (
            np.outer(self._y_old, h00)
            + np.outer(self._f_old * h, h10)
            + np.outer(self._y, h01)
            + np.outer(self._f * h, h11)
        )
        return y[:, 0] if np.ndim(t) == 0 else y


class RK4(OdeSolver):
    """Classical fixed-step fourth-order Runge-Kutta method (the paper's integrator).

    Parameters
    ----------
    fun, t0, y0, t_bound : see ``scipy.integrate.OdeSolver``.
    step : float
        Fixed step h, s; the last step is shortened to end at ``t_bound``.
    """

    def __init__(self, fun, t0, y0, t_bound, step: float, vectorized=False, **extraneous):
        if extraneous:  # as SciPy's own solvers do
            warnings.warn("The following arguments have no effect for RK4: "
                          + ", ".join(f"`{name}`" for name in extraneous), stacklevel=2)
        super().__init__(fun, t0, y0, t_bound, vectorized, support_complex=False)
        self.h = float(step)
        self.f = self.fun(self.t, self.y)
        self._previous: tuple | None = None

    def _step_impl(self):
        t, y, h = self.t, self.y, min(self.h, self.t_bound - self.t)
        k1 = self.f
        k2 = self.fun(t + h / 2, y + h / 2 * k1)
        k3 = self.fun(t + h / 2, y + h / 2 * k2)
        k4 = self.fun(t + h, y + h * k3)
        y_new = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        self._previous = (t, y, k1)
        self.t = t + h
        self.y = y_new
        self.f = self.fun(self.t, y_new)
        return True, None

    def _dense_output_impl(self):
        t_old, y_old, f_old = self._previous
        return _CubicHermite(t_old, self.t, y_old, self.y, f_old, self.f)


@dataclass(frozen=True, eq=False)
class LinearOutputs:
    """Outputs that are a linear map of the state, y -> ``rows`` @ y (rows: (m, size))."""

    rows: np.ndarray

    def __call__(self, y: np.ndarray) -> np.ndarray:
        return self.rows @ y


@dataclass(frozen=True, eq=False)
class OdeProblem:
    """A prepared integration: how to make its solvers, what to observe, how to read its state.

    The time span is cut into phases, each integrated by a solver of its own that starts
    from where the previous one ended: a spin-up's ramp is one phase with a largest step
    small enough to resolve it (``models.scales.RAMP_STEPS``), whatever its length.

    Attributes
    ----------
    start : ndarray
        State at t = 0.
    new_solver : callable
        ``(t0, y0, t_bound, max_step) -> scipy.integrate.OdeSolver``.
    phases : tuple of (float, float)
        (end time s, largest step s) of each phase, in order; the last ends at the end time.
    outputs : callable
        State y (or a (size, k) block of states) -> [eta_B, xi_B - xi_B(0), ...], m: the
        tip's two outputs first (the divergence bound applies to them), then any others;
        a ``LinearOutputs`` lets an exact solver (``models.exact``) sample them without the states.
    state : callable
        State y -> (v, v') of eq. (28) (identity split for the full model).
    info : dict
        Facts of the discretisation for ``solver_stats`` (reduced basis: modes, size, omega_m).
    fallback : callable, optional
        ``(t, y, t_bound, max_step) -> OdeSolver`` for the rest of a phase whose solver failed
        (the exact method's Radau); its failure then ends the run.
    """

    start: np.ndarray
    new_solver: Callable[[float, np.ndarray, float, float], OdeSolver]
    phases: tuple[tuple[float, float], ...]
    outputs: Callable[[np.ndarray], np.ndarray]
    state: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
    info: dict[str, Any] = field(default_factory=dict)
    fallback: Callable[[float, np.ndarray, float, float], OdeSolver] | None = None


def phases(hub: HubProfile, end_time: float, ramp_steps: int) -> tuple[tuple[float, float], ...]:
    """Phases of a run to ``end_time`` (s): one per piece of the profile (``hub.Piece``), a
    varying piece of time scale t_f with steps of at most t_f / ``ramp_steps``, a constant
    one with no bound; the last is cut at ``end_time``."""
    out = []
    for piece in hub.pieces:
        bound = np.inf if piece.constant else piece.scale / ramp_steps
        out.append((min(piece.end, end_time), bound))
        if piece.end >= end_time:
            break
    return tuple(out)


def solvers(problem: OdeProblem) -> Iterator[OdeSolver]:
    """The solvers of ``problem``'s phases, each made when the previous has finished
    (step each one until its ``status`` is no longer "running")."""
    t, y = 0.0, problem.start
    for end, max_step in problem.phases:
        solver = problem.new_solver(t, y, end, max_step)
        yield solver
        t, y = solver.t, solver.y


@dataclass(frozen=True)
class Trajectory:
    """Sampled outputs of one run.

    Attributes
    ----------
    time : ndarray, (k,)
        Output times reached, s.
    outputs : ndarray, (k, m)
        ``observe`` applied to the state at those times.
    status : {"ok", "diverged", "failed"}
    diverged_at : float or None
        Time of the first crossing of the bound, s.
    steps : int
        Steps taken.
    message : str
        Solver message on failure.
    evaluations : dict
        Right-hand side and Jacobian evaluations and LU decompositions, summed over phases.
    max_steps_reached : bool
        The run was stopped (``failed``) by its step budget.
    fallbacks : tuple of str
        Why a phase went on with ``OdeProblem.fallback``, one message per phase.
    """

    time: np.ndarray
    outputs: np.ndarray
    status: str
    diverged_at: float | None
    steps: int
    message: str
    evaluations: dict[str, int]
    max_steps_reached: bool = False
    fallbacks: tuple[str, ...] = ()


def integrate(problem: OdeProblem, times: np.ndarray, bound: float, max_steps: int | None = None) -> Trajectory:
    """Step ``problem``'s solvers to ``times[-1]``, sampling its outputs at ``times``.

    The run stops with status ``diverged`` when max |output| of the tip's two outputs first
    exceeds ``bound``: at the first sample or step end past it, at a time found by root finding
    on the step's dense output between it and the last point below; and with status ``failed``
    (``max_steps_reached``) after ``max_steps`` steps (None: no budget).
    """
    observe = problem.outputs

    def tip(y: np.ndarray) -> np.ndarray:
        return observe(y)[:TIP_OUTPUTS]

    def sample(dense: DenseOutput, t: np.ndarray) -> np.ndarray:
        if isinstance(observe, LinearOutputs) and isinstance(dense, ModalDense):
            return dense.project(t, observe.rows)
        return np.atleast_2d(observe(dense(t))).T

    sampled: list[np.ndarray] = [np.atleast_2d(observe(problem.start))]
    next_index = 1
    steps = 0
    counts = {"rhs_evaluations": 0, "jacobian_evaluations": 0, "lu_decompositions": 0}

    fallbacks: list[str] = []

    def finish(status: str, diverged_at: float | None, message: str, max_steps_reached: bool = False) -> Trajectory:
        outputs = np.vstack(sampled)
        return Trajectory(time=times[: outputs.shape[0]], outputs=outputs, status=status,
                          diverged_at=diverged_at, steps=steps, message=message, evaluations=counts,
                          max_steps_reached=max_steps_reached, fallbacks=tuple(fallbacks))

    t_phase, y_phase = 0.0, problem.start
    for end, max_step in problem.phases:
        solver = problem.new_solver(t_phase, y_phase, end, max_step)
        fell_back = False
        while solver.status == "running" and next_index < times.size:
            if steps == max_steps:
                _count(counts, solver)
                return finish("failed", None, max_steps_message(max_steps, solver.t, float(times[-1])), True)
            message = solver.step()
            if solver.status == "failed" and problem.fallback is not None and not fell_back:
                _count(counts, solver)
                fallbacks.append(f"from t = {solver.t:g} s: {message}")
                solver, fell_back = problem.fallback(solver.t, solver.y, end, max_step), True
                continue
            if solver.status == "failed":
                _count(counts, solver)
                return finish("failed", None, str(message))
            steps += 1
            stop = int(np.searchsorted(times, solver.t, side="right"))
            dense = solver.dense_output()
            block = sample(dense, times[next_index:stop]) if stop > next_index else sampled[0][:0]
            crossing = _first_crossing(block, times[next_index:stop], solver, tip, bound)
            if crossing is not None:
                lower, upper, count = crossing

                def margin(t: float) -> float:
                    return float(np.max(np.abs(tip(dense(t))))) - bound

                sampled.append(block[:count])
                _count(counts, solver)
                return finish("diverged", brentq(margin, lower, upper, xtol=1e-12), "")
            if not np.all(np.isfinite(solver.y)):
                _count(counts, solver)
                return finish("failed", None, "state is not finite")
            sampled.append(block)
            next_index = stop
        _count(counts, solver)
        if next_index >= times.size:
            break
        t_phase, y_phase = solver.t, solver.y
    return finish("ok", None, "")


def _first_crossing(block: np.ndarray, t: np.ndarray, solver: OdeSolver, tip, bound: float):
    """(lower, upper, samples below) of the first passage of ``bound`` in a step: between the
    first sample of ``block`` (at the times t) past it and the point before, or, with every
    sample below, between the last one and the step's end; None if nothing passes it."""
    over = np.flatnonzero(np.max(np.abs(block[:, :TIP_OUTPUTS]), axis=1, initial=0.0) > bound)
    if over.size:
        first = int(over[0])
        return (solver.t_old if first == 0 else float(t[first - 1])), float(t[first]), first
    end = tip(solver.y)
    if np.all(np.isfinite(end)) and np.max(np.abs(end)) > bound:
        return (float(t[-1]) if t.size else solver.t_old), solver.t, t.size
    return None


def _count(counts: dict[str, int], solver: OdeSolver) -> None:
    counts["rhs_evaluations"] += int(solver.nfev)
    counts["jacobian_evaluations"] += int(getattr(solver, "njev", 0))
    counts["lu_decompositions"] += int(getattr(solver, "nlu", 0))
