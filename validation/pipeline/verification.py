"""Solution verification: every run's numerical error estimated from three-level studies of its own knobs.

Two models that share a setting can agree on the same wrong answer, so agreement between
models is not verification. Every run's error is estimated from refinement studies of its
own discretisation knobs, one knob at a time, in the manner of Roache's grid convergence
index (GCI) and ASME V&V 20:

* each knob gets three solutions f1 (finest), f2, f3 at a constant ratio r (step and counts
  r = 2, Radau tolerance r = 10): by default the run and two coarser companions; where a
  coarser level is impossible (one segment, a count that does not halve) or a coarser
  companion fails or diverges numerically, the study moves one level finer (the run in the
  middle, then the coarsest), i.e. it refines instead;
* the observed order p = ln(e32 / e21) / ln r, with e21 = max_t |f2 - f1| and e32 = max_t
  |f3 - f2| relative to the run's peak;
* a level in numerical trouble (failed, diverged numerically, or a linear model's
  collocation that went on with Radau: its step is then no level of the step) is moved past
  like an impossible one;
* the solutions are in the asymptotic range when they converge (e21 < e32) and, for a knob
  with a formal order p_f, converge monotonically (d21 = f2 - f1 and d32 = f3 - f2 point the
  same way: their inner product over the series is positive; a sequence that alternates is
  not) with p in ``ORDER_BAND`` p_f (from 0.75 to 1.5 p_f: above it the estimate with p_f
  errs on the large side, below it the leading term does not dominate yet). An adaptive
  tolerance is not asked for a sign: its step sequence, and with it the sign of the change,
  moves with the tolerance while the size of the change follows it, which is all the
  estimate uses;
* then the error of the finest level is Fs e21 / (r^p' - 1), with p' = min(p, p_f) and
  Fs = ``SAFETY_FACTOR`` = 1.25 (Roache's three-level value) for a knob with a formal order,
  p' = p and Fs = ``SAFETY_FACTOR_NO_ORDER`` = 3 for a knob without one (Radau's tolerance, a
  modal basis: their order is only observed, and must be at least ``MIN_ORDER_NO_FORMAL``);
  the error of a coarser level the run sits at is the finest's plus the change to it;
* outside the asymptotic range: an order below the band (down to ``MIN_ORDER_NO_FORMAL``) is
  used as observed with Fs = 3 (a larger estimate than the formal order's); a sequence that
  converges with alternating sign gets 3 times half the range of the three solutions
  (``oscillation_error``, Celik et al. 2008); changes that do not converge but lie below
  ``FLOOR_FRACTION`` of the bound are the solver's floor (``floor_error``); otherwise, or where
  no three levels could be run, the knob has no estimate (infinite, with the reason) and the
  run is "not verified" (docs/design.md section 7 gives the reasons and measurements).

Knobs and formal orders: the Exudyn models' generalized-alpha step (p_f = 2), the chain's
segments n (p_f = 2) and the ANCF elements (cubic Hermite, p_f = 4), studied at the coarsest
step of the step study (4 h by default: cheap, and one knob at a time, because space and time
errors often have opposite signs); the linear models' segments n (p_f = 2) at the run's
tolerance, with ``method="exact"`` the ramps' collocation step (no single formal order, at
most ``collocation.SAMPLE_ORDER`` used; the constant-rate phases are exact), else Radau's tolerance
(no formal order), and the reduced modal basis (no formal order) at the run's n. A run with the paper's RK4 has no step knob here and is not verified.
A run's estimate is the sum over knobs; it is ``verified`` when every output's estimate is
within the bound. A run that diverged physically is verified on its series up to the
earliest divergence among the levels and on its divergence time: ``diverged_at_error``,
the sum over knobs of how far the divergence time moves across the study's levels (max -
min; inf where a level did not diverge), must be within the bound times the divergence time. The same estimate serves the default runs, the refinement loop
(``refine_until``) and the accuracy search (``validation.pipeline.accuracy``).

Numerical trouble is told apart from physics: a run that ``diverged`` is ``physical`` when
it is a model with a theta'_cr (``rsm``, and ``ffrf``: linear modes) past it (the hub rate at
the stop exceeds it), else ``numerical`` (the nonlinear beam cannot leave the divergence
bound of L, and the stiffened models have no theta'_cr: their critical rate is None).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from models import FFRF_MODELS, LINEAR_MODELS, SimulationResult, collocation
from validation.pipeline.configuration import Configuration
from validation.pipeline.estimate import (  # the rules of one knob's study, used here and by their callers
    FLOOR_FRACTION, MIN_ORDER_NO_FORMAL, ORDER_BAND, ROUNDOFF, SAFETY_FACTOR, SAFETY_FACTOR_NO_ORDER, Knob,
    floor_error, grid_convergence, study,
)
# ``finite`` (infinity as null) is the name the records here and accuracy.py write JSON through.
from validation.support.jsonio import finite_or_none, finite_values as finite

#: A displacement below this fraction of the beam's reach R + L is round-off of positions of that
#: size (eps = 2.2e-16 times the conditioning of the solves): the peak a displacement's
#: changes are relative to is at least this (``least_peaks``), so a beam at rest stays converged.
ROUNDOFF_REACH = 1e-12
#: Loosest and tightest Radau tolerance a companion may have.
RTOL_RANGE = (1e-12, 1e-2)


STEP = Knob("step", 2.0, 2.0)
#: beam2d: quadratic elements, whose nodal values converge at order 4 (measured on Fig. 4).
_SPATIAL = {"chain": Knob("segments", 2.0, 2.0), "ancf": Knob("elements", 2.0, 4.0),
            "beam2d": Knob("elements", 2.0, 4.0)}
_LINEAR_SEGMENTS = Knob("segments", 2.0, 2.0)
#: The floating frame's mesh: its condensed mass makes the loads, and the tip, converge at order 2.
_FFRF_MESH = Knob("elements", 2.0, 2.0)
_RTOL = Knob("rtol", 10.0, None)
#: The collocation's order differs between outputs and scenes (measured 4.7 to 8.6: the samples
#: inside a step converge at about s - 1, those at its ends at up to 2s - 2): no single formal
#: order; its estimate uses at most the samples' order (on Fig. 4 an order of 7 observed at
#: h, 2 h, 4 h would under-estimate the error of h by 3 times).
_COLLOCATION_STEP = Knob("step", 2.0, None, highest_order=float(collocation.END_ORDER),
                         estimate_order=float(collocation.SAMPLE_ORDER))
_MODES = Knob("modes", 2.0, None)
#: Offsets (positive: coarser) of the three levels, in the order tried.
_TRIPLES = ((0, 1, 2), (-1, 0, 1), (-2, -1, 0))


def knobs(config: Configuration) -> tuple[Knob, ...]:
    """The knobs whose error a run of ``config`` (resolved) carries."""
    if config.model in LINEAR_MODELS:
        out = [_LINEAR_SEGMENTS]
        if config.method == "exact":
            out.append(_COLLOCATION_STEP)
        elif config.method != "rk4":
            out.append(_RTOL)
        if config.modes is not None:
            out.append(_MODES)
        return tuple(out)
    if config.model in FFRF_MODELS:
        return (STEP, _MODES, _FFRF_MESH)
    return (STEP, _SPATIAL[config.model])


def level(config: Configuration, knob: Knob, offset: int) -> Configuration | None:
    """``config`` ``offset`` levels coarser (negative: finer) in ``knob``; None where that level
    does not exist (a count below 1 or not a whole number, a tolerance out of ``RTOL_RANGE``, a
    reduced basis larger than the coarser chain's 3n coordinates or mesh's transverse ones)."""
    value = getattr(config, knob.name)
    if knob.name in ("step", "rtol"):
        new = value * knob.ratio**offset
        if knob.name == "rtol" and not RTOL_RANGE[0] <= new <= RTOL_RANGE[1]:
            return None
        return replace(config, **{knob.name: new})
    factor = int(knob.ratio) ** abs(offset)
    if offset >= 0 and value % factor:
        return None
    count = value // factor if offset >= 0 else value * factor
    if knob.name == "segments" and config.modes is not None and config.modes > 3 * count:
        return None  # a reduced basis larger than the 3n coordinates of the coarser chain
    if knob.name == "elements" and config.model in FFRF_MODELS and config.modes > count:
        return None  # more bending modes than the coarser mesh has
    return replace(config, **{knob.name: count})


def refine(config: Configuration, knob: str, max_modes: int | None = None) -> Configuration:
    """``config`` one level finer in ``knob`` (step halved, a count doubled, rtol / 10); a
    reduced basis past ``max_modes`` modes becomes the full model; ``knob`` "method": a linear
    model's collocation replaced by Radau over the whole run (what a run that left the
    collocation went on with, so that every level of its studies is one integrator's)."""
    if knob == "method" and config.model in LINEAR_MODELS and config.method == "exact":
        return replace(config, method="radau", step=None)
    found = next((k for k in knobs(config) if k.name == knob), None)
    finer = None if found is None else level(config, found, -1)
    if finer is None:
        raise ValueError(f"refine: {config.label()} cannot be refined in {knob}")
    if knob == "modes" and max_modes is not None and finer.modes > max_modes and config.model in LINEAR_MODELS:
        return replace(config, modes=None)
    return finer


@dataclass(frozen=True)
class KnobEstimate:
    """The three-level study of one knob.

    Attributes
    ----------
    knob : str
    levels : tuple of str
        Labels of the three configurations, finest first (empty: none could be run).
    position : int
        Index in ``levels`` of the level whose error is estimated (0: the finest).
    formal_order : float or None
    observed_order : dict
        Per output (None where it could not be observed).
    error : dict
        Per output, relative to the run's peak; inf where there is no estimate.
    reason : dict
        Per output: "" where the estimate holds, else why there is none.
    refined : bool
        The study went finer than the configuration (a coarser level was impossible or failed).
    diverged_at : tuple of float or None
        Divergence time of each level, s (None: it did not diverge).
    """

    knob: str
    levels: tuple[str, ...]
    position: int
    formal_order: float | None
    observed_order: dict[str, float | None]
    error: dict[str, float]
    reason: dict[str, str]
    refined: bool
    diverged_at: tuple[float | None, ...] = ()

    @property
    def divergence_spread(self) -> float:
        """How far the divergence time moves across the levels, s: max - min (inf where a
        level did not diverge or none ran)."""
        times = self.diverged_at
        if not times or any(t is None for t in times):
            return math.inf
        return max(times) - min(times)

    def summary(self) -> dict[str, Any]:
        return {
            "levels": list(self.levels), "position": self.position, "formal_order": self.formal_order,
            "observed_order": self.observed_order, "error": finite(self.error), "reason": self.reason,
            "refined": self.refined, "diverged_at": list(self.diverged_at),
        }


@dataclass(frozen=True)
class Verification:
    """A run's estimated error and what it came from.

    Attributes
    ----------
    estimated_error : dict
        Per output, relative to the run's peak: the sum over knobs (inf where a knob has none).
    by_knob : dict
        ``{knob: {output: estimate}}``.
    knobs : dict
        ``{knob: KnobEstimate}``.
    verified : bool
        Every estimate within ``bound``.
    bound : float
    reason : str
        "" when verified, else why not (no estimate and why, or the estimate over the bound).
    companions : tuple of str
        Labels of the companion configurations run.
    companion_status : tuple of str
    companion_wall_time_s : float
        Solve time of the companions together, s (of the runs that computed them).
    diverged_at : float or None
        The run's divergence time, s (None: it did not diverge).
    diverged_at_error : float or None
        Its estimated error, s: the sum over knobs of how far it moves across each study's
        levels (inf where a level did not diverge); None for a run that did not diverge.
    """

    estimated_error: dict[str, float]
    by_knob: dict[str, dict[str, float]]
    knobs: dict[str, KnobEstimate]
    verified: bool
    bound: float
    reason: str
    companions: tuple[str, ...]
    companion_status: tuple[str, ...]
    companion_wall_time_s: float
    diverged_at: float | None = None
    diverged_at_error: float | None = None

    def against(self, bound: float) -> Verification:
        """This estimate judged against ``bound``: ``verified`` and ``reason`` for it."""
        if not self.knobs:  # ``unverifiable``: no estimate, whatever the bound
            return replace(self, bound=bound)
        series = all(e <= bound for e in self.estimated_error.values())
        timing = self.diverged_at is None or self.diverged_at_error <= bound * self.diverged_at
        verified = series and timing
        missing = [f"{out}: {r}" for s in self.knobs.values() for out, r in s.reason.items() if r]
        if verified:
            reason = ""
        elif missing:
            reason = "not verified: " + "; ".join(missing)
        elif not series:
            reason = (f"not verified: the estimated error {max(self.estimated_error.values()):.2g} of the peak "
                      f"exceeds the bound {bound:g}")
        else:
            moved = {name: s.divergence_spread for name, s in self.knobs.items()}
            worst = max(moved, key=lambda name: moved[name])
            reason = (f"not verified: the divergence time {self.diverged_at:.4g} s moves by {self.diverged_at_error:.3g} s "
                      f"across the levels (most with {worst}: {moved[worst]:.3g} s), more than the bound {bound:g} of it")
        return replace(self, verified=verified, bound=bound, reason=reason)

    @property
    def worst_knob(self) -> str:
        """The knob with the largest estimate over the outputs (one without an estimate first)."""
        return max(self.by_knob, key=lambda knob: max(self.by_knob[knob].values()))

    def summary(self) -> dict[str, Any]:
        """JSON-ready record (an infinite estimate is null)."""
        return {
            "estimated_error": finite(self.estimated_error),
            "by_knob": {knob: finite(errors) for knob, errors in self.by_knob.items()},
            "knobs": {knob: estimate.summary() for knob, estimate in self.knobs.items()},
            "verified": self.verified,
            "bound": self.bound,
            "reason": self.reason,
            "companions": list(self.companions),
            "companion_status": list(self.companion_status),
            "companion_wall_time_s": self.companion_wall_time_s,
            "diverged_at": self.diverged_at,
            "diverged_at_error": finite_or_none(self.diverged_at_error),
        }


@dataclass
class _Runs:
    """The companions run so far (a configuration is run once even if two studies share it)."""

    run: Callable[[Configuration], SimulationResult]
    done: dict[Configuration, SimulationResult] = field(default_factory=dict)

    def __call__(self, config: Configuration) -> SimulationResult:
        if config not in self.done:
            self.done[config] = self.run(config)
        return self.done[config]


def _knob_study(
    center: Configuration, knob: Knob, runs: _Runs, own: tuple[Configuration, SimulationResult],
    outputs: Sequence[str], peaks: dict[str, float], trouble: Callable[[SimulationResult], bool],
    affordable: Callable[[Configuration], bool], floor: float,
) -> tuple[KnobEstimate, int]:
    """The study of ``knob`` around ``center`` and the offset of its coarsest level."""
    why = "no three levels of it exist"
    for triple in _TRIPLES:
        configs = [level(center, knob, offset) for offset in triple]
        if any(c is None for c in configs):
            continue
        if not all(affordable(c) for c in configs if c != own[0]):
            why = "its finer levels are over run.max_cost"
            continue
        results = [own[1] if c == own[0] else runs(c) for c in configs]
        troubled = [f"{c.label()} {trouble_of(r)}" for c, r in zip(configs, results)
                    if trouble(r) or left_collocation(r)]
        if troubled:
            why = "; ".join(troubled)
            continue
        position = triple.index(0)
        estimates = {out: study(knob, results, position, peaks[out], out, floor) for out in outputs}
        return KnobEstimate(
            knob=knob.name, levels=tuple(c.label() for c in configs), position=position, formal_order=knob.order,
            observed_order={out: e[1] for out, e in estimates.items()},
            error={out: e[0] for out, e in estimates.items()}, reason={out: e[2] for out, e in estimates.items()},
            refined=triple[0] < 0, diverged_at=tuple(r.diverged_at for r in results),
        ), triple[-1]
    return KnobEstimate(knob=knob.name, levels=(), position=0, formal_order=knob.order,
                        observed_order={out: None for out in outputs}, error={out: math.inf for out in outputs},
                        reason={out: f"{knob.name}: {why}" for out in outputs}, refined=True), 0


def verify(
    config: Configuration, result: SimulationResult, run: Callable[[Configuration], SimulationResult],
    outputs: Sequence[str], bound: float,
    trouble: Callable[[SimulationResult], bool] = lambda result: result.status == "failed",
    affordable: Callable[[Configuration], bool] = lambda config: True,
    least_peak: Mapping[str, float] | None = None,
) -> Verification:
    """The ``Verification`` of ``result``, the run of ``config`` (resolved).

    Parameters
    ----------
    config : Configuration
    result : SimulationResult
    run : callable
        Runs a companion configuration (the runner's, through the store).
    outputs : sequence of str
        Outputs whose error counts.
    bound : float
        Relative error (of the peak) within which the run is verified.
    trouble : callable
        True for a companion that failed or diverged numerically: the study moves finer.
    affordable : callable
        False for a companion over the cost budget: it is not run.
    least_peak : mapping, optional
        The smallest peak an output's changes are relative to (``least_peaks``; default 0).
    """
    runs = _Runs(run)
    own = (config, result)
    least_peak = least_peak or {}
    peaks = {out: max(float(np.abs(getattr(result, out)).max(initial=0.0)), least_peak.get(out, 0.0))
             for out in outputs}
    studies: dict[str, KnobEstimate] = {}
    base = config
    if config.model in LINEAR_MODELS and config.method == "rk4":
        studies["rk4 step"] = KnobEstimate(
            knob="rk4 step", levels=(), position=0, formal_order=4.0, observed_order={out: None for out in outputs},
            error={out: math.inf for out in outputs}, refined=False,
            reason={out: "the RK4 step is set by stability, not a knob: its error is not estimated" for out in outputs})
    for knob in knobs(config):
        center = base if knob is not STEP and config.model not in LINEAR_MODELS else config
        estimate, coarsest = _knob_study(center, knob, runs, own, outputs, peaks, trouble, affordable,
                                         FLOOR_FRACTION * bound)
        studies[knob.name] = estimate
        if knob is STEP:  # the spatial knob is studied at the coarsest step that ran
            base = level(config, STEP, max(coarsest, 0)) or config
    by_knob = {name: dict(s.error) for name, s in studies.items()}
    errors = {out: sum(knob[out] for knob in by_knob.values()) for out in outputs}
    companions = list(runs.done.items())
    diverged = result.status == "diverged"
    return Verification(
        estimated_error=errors, by_knob=by_knob, knobs=studies, verified=False, bound=bound, reason="",
        companions=tuple(c.label() for c, _ in companions), companion_status=tuple(r.status for _, r in companions),
        companion_wall_time_s=float(sum(r.wall_time_s for _, r in companions)),
        diverged_at=result.diverged_at if diverged else None,
        diverged_at_error=sum(s.divergence_spread for s in studies.values() if s.knob != "rk4 step") if diverged else None,
    ).against(bound)


def least_peaks(reach: float, outputs: Sequence[str]) -> dict[str, float]:
    """``ROUNDOFF_REACH`` times ``reach`` R + L (m) for the displacement outputs among ``outputs``."""
    return {out: ROUNDOFF_REACH * reach for out in outputs if out in ("tip_transverse", "tip_axial")}


def unverifiable(outputs: Sequence[str], bound: float, why: str) -> Verification:
    """The verification of a run that gives no estimate itself (it failed, diverged
    numerically or passed its budget): not verified, because ``why``."""
    return Verification(estimated_error={out: math.inf for out in outputs}, by_knob={}, knobs={}, verified=False,
                        bound=bound, reason=f"not verified: {why}", companions=(), companion_status=(),
                        companion_wall_time_s=0.0)


def planned_companions(config: Configuration) -> tuple[Configuration, ...]:
    """The companions ``verify`` runs for ``config`` when every coarser level exists and runs
    (the benchmark times these)."""
    out: list[Configuration] = []
    base = config
    for knob in knobs(config):
        center = base if knob is not STEP and config.model not in LINEAR_MODELS else config
        triple = next((t for t in _TRIPLES if all(level(center, knob, o) is not None for o in t)), ())
        out += [c for c in (level(center, knob, o) for o in triple) if c not in out and c != config]
        if knob is STEP:
            base = level(config, STEP, 2)
    return tuple(out)


@dataclass(frozen=True)
class Refined:
    """The outcome of ``refine_until``: the last configuration, its result and verification
    (None where none was made), the configurations given up on the way, and why it stopped."""

    configuration: Configuration
    result: SimulationResult
    verification: Verification | None
    given_up: tuple[str, ...]
    stopped: str


def refine_until(
    config: Configuration, run: Callable[[Configuration], SimulationResult], outputs: Sequence[str], bound: float,
    *, refinements: float, trouble: Callable[[SimulationResult], bool], affordable: Callable[[Configuration], bool],
    refiner: Callable[[Configuration, str], Configuration] = refine,
    within: Callable[[Configuration], bool] = lambda config: True, estimate: bool = True,
    budget: float = math.inf, cost: Callable[[Configuration], float] = lambda config: 0.0,
    least_peak: Mapping[str, float] | None = None, refine_divergence: bool = True,
) -> Refined:
    """Run ``config`` and ``verify`` it within ``bound``; while it is in numerical trouble (its
    step, or a linear model's tolerance, refined; a collocation left for Radau: Radau
    throughout) or not verified (its worst knob refined, a physical divergence too: refining
    moves it, never removes it), refine it: at most ``refinements`` times, each configuration
    ``within`` the ladder and ``affordable``, and the estimated seconds (``cost``) of every run
    and companion so far within ``budget``. With ``estimate`` False no companion is run and
    only trouble is refined; with ``refine_divergence`` False a physical divergence stops it.
    """
    given_up: list[str] = []
    # every configuration priced once, before it runs, companions and refinements alike: a
    # companion is reserved when its study asks for it, and one the budget left cannot buy is
    # not run (its study moves on or has no estimate)
    priced: dict[Configuration, float] = {}

    def run_priced(c: Configuration) -> SimulationResult:
        priced.setdefault(c, cost(c))
        return run(c)

    def within_budget(c: Configuration) -> bool:
        if c not in priced:
            if not affordable(c) or sum(priced.values()) + cost(c) > budget:
                return False
            priced[c] = cost(c)
        return True

    while True:
        result = run_priced(config)
        spent = sum(priced.values())
        checked = None
        if result.solver_stats.get("max_steps_reached"):
            why = "the run was stopped by its step budget (run.max_cost)"
            return Refined(config, result, unverifiable(outputs, bound, why) if estimate else None, tuple(given_up),
                           f"{why}: a finer configuration would cost more")
        if trouble(result):
            knob = ("method" if left_collocation(result) else
                    "step" if config.model not in LINEAR_MODELS or config.method == "exact" else "rtol")
            why = "numerical trouble"
            if estimate:
                checked = unverifiable(outputs, bound, f"the run {trouble_of(result)}")
        else:
            if estimate:
                checked = verify(config, result, run_priced, outputs, bound, trouble, within_budget, least_peak)
                spent = sum(priced.values())
            # a physical divergence is verified as any run (its series up to the divergence and its
            # time), so one not verified is refined too: refining moves the divergence, never removes it
            if not refine_divergence and result.status == "diverged":
                return Refined(config, result, checked, tuple(given_up),
                               "diverged: refining does not remove a physical divergence")
            if checked is None or checked.verified:
                return Refined(config, result, checked, tuple(given_up), "verified" if checked else "not estimated")
            knob, why = checked.worst_knob, "not verified"
        if len(given_up) >= refinements:
            return Refined(config, result, checked, tuple(given_up),
                           f"{why} after {len(given_up)} refinements (the most allowed)")
        try:
            finer = refiner(config, knob)
        except ValueError as error:
            return Refined(config, result, checked, tuple(given_up), f"{why}; {knob} is not refined: {error}")
        if not within(finer):
            return Refined(config, result, checked, tuple(given_up), f"{why}; {finer.label()} is beyond the ladder")
        if not affordable(finer):
            return Refined(config, result, checked, tuple(given_up), f"{why}; {finer.label()} is over run.max_cost")
        ahead = (finer, *planned_companions(finer)) if estimate else (finer,)
        if spent + sum(cost(c) for c in ahead if c not in priced) > budget:
            return Refined(config, result, checked, tuple(given_up),
                           f"{why}; {finer.label()} with its companions would pass the budget of {budget:.3g} s")
        given_up.append(config.label())
        config = finer


def divergence(result: SimulationResult, model: str, critical_rate: float | None, hub) -> str | None:
    """``physical``, ``numerical`` or None (the run did not diverge); see the module docstring.
    ``critical_rate`` (rad/s) is the model's theta'_cr, None where it has none."""
    if result.status != "diverged":
        return None
    if (model in (*LINEAR_MODELS, *FFRF_MODELS) and critical_rate is not None
            and abs(_rate_at(result, hub, result.diverged_at)) > critical_rate):
        return "physical"
    return "numerical"


def _rate_at(result: SimulationResult, hub, t: float) -> float:
    """theta_dot at t (s): the prescribed profile's, or the run's own on a torque-driven hub."""
    if hasattr(hub, "angular_velocity"):
        return float(hub.angular_velocity(t))
    return float(np.interp(t, result.time, result.hub_rate))


def numerical_trouble(result: SimulationResult, model: str, critical_rate: float | None, hub) -> bool:
    """True if the run failed, diverged numerically or left its integrator (a linear model's
    collocation went on with Radau: that level is no level of the collocation's step, and of
    no study mixing the two): refining its step (or running Radau throughout) may mend it."""
    return (result.status == "failed" or divergence(result, model, critical_rate, hub) == "numerical"
            or bool(left_collocation(result)))


def left_collocation(result: SimulationResult) -> tuple[str, ...]:
    """Where and why a linear model's collocation went on with Radau (empty: it did not)."""
    return tuple(result.solver_stats.get("radau_after_collocation", ()))


def trouble_of(result: SimulationResult) -> str:
    """What went wrong with a run ``numerical_trouble`` flags, in a few words."""
    if result.status == "failed":
        return "failed"
    left = left_collocation(result)
    if left:  # first: a linear model past its theta'_cr diverges physically, and that is no trouble
        return "left the collocation " + "; ".join(left)
    return f"diverged at t = {result.diverged_at:.4g} s"
