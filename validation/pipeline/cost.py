"""Cost guard: a run's work estimated before it starts, from the same scales as its defaults, and its step budget.

Work = steps x unknowns. The Exudyn models take ceil(T / h) steps of a size known before the
run; a linear model under ``method="exact"`` costs an eigen-decomposition of its 2 x 3n
states per rate its phases end at, a product per output sample and its ramps' collocation
steps (``exact_seconds``), and Radau's price where a decomposition is too ill-conditioned
(``_exact_cost``); its Radau adapts, and takes about ``RADAU_STEPS_PER_PERIOD`` steps per
period of the fastest mode it follows, plus ``scales.RAMP_STEPS`` in a ramp. It follows
the fastest resolved bending mode (``models.scales``) and, after a sudden load, the
undamped ringing of the stiff axial modes (``ringing_frequency``). Seconds per step and
unknown come from the bench's calibration on this 2-core machine (``calibration.json``
beside this module); the estimate is a guide, not a promise: within a factor 3 of the
steps on the probes of tests/test_cost_guard.py.

A run that, with its verification's companions (``verified_seconds``), passes the scene's
budget ``run.max_cost`` (s) is refused before anything runs, with
the key that makes it expensive: the key whose benign value (``_benign``: ten first periods,
n = 20, 8 elements, a rate at theta'_cr, the steady initial state, the paper's value of a
beam parameter ...) cuts the estimate the most. A run that starts is bounded while it runs:
after ``step_budget`` steps (``models.simulate`` option ``max_steps``) it ends ``failed``
(``budget_failure``), and the runner does not store it.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, fields, replace
from pathlib import Path

from scipy.optimize import brentq

from models import (
    FFRF_MODELS, LINEAR_MODELS, BeamParameters, SimulationResult, default_terms, rotating_continuum, rsm_linear, rsm_reduced, scales,
)
from models.hub import spans, survey_times, varying_time
from models.rsm_matrices import axial_scale, tip_stretch
from models.run_options import BEAM2D_DEFAULT_ELEMENTS, BEAM2D_DEFAULT_ORDER
from validation.pipeline import verification
from validation.pipeline.configuration import KNOBS, Configuration, resolved, scene_configuration
from validation.support.faults import EnvironmentFault, environment_fault
from validation.support.messages import shown

#: The bench's calibration (``validation.studies.bench.calibration``; ``make bench`` refreshes it).
CALIBRATION = Path(__file__).with_name("calibration.json")


def _calibration(path: Path) -> tuple[dict[str, float], dict[str, float]]:
    """Seconds per step (fixed part) and per step and unknown, by model, from calibration.json;
    an ``EnvironmentFault`` naming the file if it is missing or does not hold them."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        return data["seconds_per_step"], data["seconds_per_step_unknown"]
    except OSError as error:
        raise environment_fault(path, error, "the cost calibration") from None
    except (UnicodeDecodeError, ValueError, KeyError, TypeError) as error:
        raise EnvironmentFault(f"the cost calibration {path}: not a calibration.json of this suite ({error!r})"
                               ) from None


SECONDS_PER_STEP, SECONDS_PER_STEP_UNKNOWN = _calibration(CALIBRATION)
RADAU_STEPS_PER_PERIOD = 15
#: Beyond this n the full-basis Radau's absolute tolerances fall below the round-off floor of
#: its Newton iteration and its steps collapse (measured: 2.5 times the steps at n = 320,
#: a hundred times at 640): steps grow as (n / SEGMENTS_FLOOR)^4 beyond.
SEGMENTS_FLOOR = 160
#: Radau follows an axial mode's undamped ringing while its amplitude is above this fraction
#: of its absolute tolerance (``ringing_frequency``; measured, n = 6 to 40, spin-ups of 0.001
#: to 3 s and steps, rtol 1e-9 to 1e-5, L = 2 and 8 m: ringing of 0.05 of it set the steps,
#: ringing of 0.004 of it did not).
RINGING_LEVEL = 0.01
#: A run stops after this many times the steps ``run.max_cost`` buys at ``seconds_per_step``
#: (``step_budget``): the guard admits a run whose estimate is within the budget and the
#: estimate holds to a factor 3, so no run its estimate describes is stopped, while one that
#: it misjudges by more ends after a bounded work that does not depend on the machine.
BUDGET_FACTOR = 4.0
#: Seconds of the exact propagation (``models.exact``) per cubed state count (the
#: eigen-decomposition) and per output sample and state, measured on this machine with one
#: BLAS thread (rsm-stiffened at a constant rate, n = 10 to 80, medians of 3).
EXACT_SECONDS_PER_STATE_CUBED = 9e-9
EXACT_SECONDS_PER_SAMPLE_STATE = 1.5e-7
#: Seconds of one exponential collocation step (models/collocation.py, about 5 sweeps) per
#: squared state count (Fig. 4's ramp at n = 20: 30 steps in 23 ms).
COLLOCATION_SECONDS_PER_STEP_STATE_SQUARED = 5.3e-8


@dataclass(frozen=True)
class Cost:
    """Estimated work of one run: steps, unknowns and seconds on this machine."""

    steps: float
    unknowns: int
    seconds: float


def unknowns(config: Configuration) -> int:
    """Coordinates of the model: 3 per chain segment or linear-model segment (or the reduced
    basis), 4 per ANCF node, 3 per beam2d node, plus the driven hub of the Exudyn models; the
    floating frame's modal coordinates and its frame."""
    if config.model == "chain":
        return 3 * config.segments + 3
    if config.model == "ancf":
        return 4 * (config.elements + 1) + 6
    if config.model == "beam2d":
        return 3 * (BEAM2D_DEFAULT_ORDER * config.elements + 1) + 6
    if config.model in FFRF_MODELS:
        return config.modes + 3 + 6  # ffrf_basis: modes, axial mode, two statics; the frame
    return 2 * config.modes + 1 if config.modes else 3 * config.segments


def first_axial_frequency(beam: BeamParameters) -> float:
    """omega_a1 = beta c / L of the clamped bar with tip mass m_T (c = sqrt(E / rho),
    beta tan beta = rho A L / m_T; beta = pi / 2 without one), rad/s."""
    speed = math.sqrt(beam.youngs_modulus / beam.density)
    if beam.tip_mass == 0.0:
        return math.pi / 2 * speed / beam.length
    ratio = beam.beam_mass / beam.tip_mass
    # beta sin beta = ratio cos beta, without the pole of tan; near pi / 2 in gamma = pi / 2 - beta
    if ratio < 1.0:
        beta = brentq(lambda b: b * math.sin(b) - ratio * math.cos(b), 0.0, math.pi / 2, xtol=1e-300)
    else:
        beta = math.pi / 2 - brentq(lambda g: (math.pi / 2 - g) * math.cos(g) - ratio * math.sin(g), 0.0,
                                    math.pi / 2, xtol=1e-300)
    return beta * speed / beam.length


def _load_steps(scene) -> tuple[float, float]:
    """The sudden changes of the centrifugal load, as fractions of its largest value: the step at
    t = 0 (a hub already turning at a beam that starts at rest) and the ramp's change."""
    hub = scales.motion(scene.beam, scene.hub.motion())
    if scene.run.initial_state == "steady":
        start = 0.0
    else:
        start = (float(hub.angular_velocity(0.0)) / hub.max_rate) ** 2 if hub.max_rate else 0.0
    squares = hub.angular_velocity(survey_times(hub, scene.run.end_time)) ** 2
    return start, (float(squares.max() - squares.min()) / hub.max_rate**2 if hub.max_rate else 0.0)


def ringing_frequency(scene, config: Configuration, after_ramp: bool) -> float:
    """The fastest axial mode (rad/s) whose undamped ringing the linear model's Radau follows
    before (``after_ramp`` False) or after the end of a spin-up's ramp; 0 if none rings.

    A sudden change of the centrifugal load leaves the axial modes ringing about the new
    static stretch (``rsm_matrices.tip_stretch`` at the largest rate); mode omega carries a
    share (omega_a1 / omega)^3 of it (that of the continuous bar, ``first_axial_frequency``),
    all of it after a step and the fraction 8 pi^2 / (omega t_f)^3 (at most 1) after a
    spin-up's ramp of t_f, whose (1 - cos) acceleration ends with a jump in its second
    derivative. Radau follows the fastest mode whose ringing is above ``RINGING_LEVEL`` of
    its absolute tolerance (rtol times ``rsm_matrices.axial_scale``), up to the model's
    highest frequency (``rsm_linear.highest_frequency``; the reduced basis: its highest
    retained mode). The ramp's Euler force rings the stiff modes too (on the paper's beam
    most of the ringing goes without the ``hub_acceleration`` term); on spin-ups from rest
    and steps, where the rule was measured, both scale together, but a small tap from the
    steady state is over-estimated (the lesson's steady-tap, 2.97 to 3 rad/s: 20 to 45 times).
    """
    hub = scales.motion(scene.beam, scene.hub.motion())
    start, ramp = _load_steps(scene)
    ramp_time = scales.shortest_variation(hub)
    if start == ramp == 0.0:
        return 0.0
    lowest = first_axial_frequency(scene.beam)

    def share(omega: float) -> float:
        ramped = ramp * min(1.0, 8 * math.pi**2 / (omega * ramp_time) ** 3) if after_ramp and ramp_time else 0.0
        return (lowest / omega) ** 3 * (start + ramped)

    tolerance = config.rtol * axial_scale(scene.beam, scales.linear_velocity_scale(scene.beam, hub))
    level = RINGING_LEVEL * tolerance / tip_stretch(scene.beam, hub.max_rate)
    if share(lowest) < level:
        return 0.0
    if config.modes is None:
        highest = rsm_linear.highest_frequency(scene.beam, config.segments)
    else:
        terms = frozenset(scene.run.terms) if scene.run.terms is not None else default_terms(config.model)
        highest = float(rsm_reduced.reduce(scene.beam, config.segments, config.modes, terms).frequencies[-1])
    if highest <= lowest or share(highest) >= level:
        return highest
    return math.exp(brentq(lambda x: math.log(share(math.exp(x)) / level), math.log(lowest), math.log(highest)))


def estimate(scene, config: Configuration) -> Cost:
    """The estimated cost of ``config`` (resolved here) on ``scene``."""
    config = resolved(config, scene)
    hub = scene.hub.motion()
    end = scene.run.end_time
    if config.model in LINEAR_MODELS and config.method == "rk4":
        steps = end / rsm_linear.rk4_step(scene.beam, config.segments)
    elif config.model in LINEAR_MODELS and config.method == "exact":
        return _exact_cost(scene, config)
    elif config.model in LINEAR_MODELS:
        bending = float(scales.scales(scene.beam, hub).resolved.max())
        ramp_time, pieces = varying_time(scales.motion(scene.beam, hub), end)
        ramp = scales.RAMP_STEPS * pieces
        # the step follows the fastest mode that rings, during and after the ramp; on a free hub
        # the hub's equation couples the axial modes to theta'' and Radau follows the first
        # (measured on torque-spin-up: 31 000 steps in 30 s at omega_a1 = 980 rad/s)
        floor = first_axial_frequency(scene.beam) if scene.hub.torque_driven else 0.0
        during = max(bending, floor, ringing_frequency(scene, config, after_ramp=False))
        after = max(during, ringing_frequency(scene, config, after_ramp=True)) if end > ramp_time else during
        steps = ramp + RADAU_STEPS_PER_PERIOD * (during * ramp_time + after * (end - ramp_time)) / (2 * math.pi)
        if config.modes is None:
            steps *= max(1.0, config.segments / SEGMENTS_FLOOR) ** 4
    else:
        steps = math.ceil(end / config.step)
    count = unknowns(config)
    return Cost(steps=steps, unknowns=count, seconds=steps * seconds_per_step(config))


def _exact_cost(scene, config: Configuration) -> Cost:
    """The estimated cost of a linear model's ``method="exact"`` run (``config`` resolved): one
    decomposition per rate its phases end at (``rsm_linear.exact_references``), the samples and
    the collocation steps of the varying pieces; where a decomposition is too ill-conditioned
    the run goes on with Radau, priced here as Radau throughout. The decomposition nearest
    theta'_cr is looked at (``rsm_linear.decomposition``, kept for the run) only for a run
    within ``run.max_cost``: one over it is refused, whatever it is."""
    hub, end = scene.hub.motion(), scene.run.end_time
    count = unknowns(config)
    if scene.hub.torque_driven:  # no constant-rate phase: every phase is collocated (rsm_free_hub)
        steps = math.ceil(end / config.step)
        return Cost(steps=steps + 1, unknowns=count,
                    seconds=exact_seconds(count, end / scene.run.output_step, steps))
    steps = sum(math.ceil((b - a) / config.step) for a, b, piece in spans(hub, end) if not piece.constant)
    references = rsm_linear.exact_references(hub, end)
    seconds = exact_seconds(count, end / scene.run.output_step, steps, len(references))
    found = Cost(steps=steps + len(references), unknowns=count, seconds=seconds)
    if seconds > scene.run.max_cost:
        return found
    terms = frozenset(scene.run.terms) if scene.run.terms is not None else default_terms(config.model)
    # cond(V) grows where two eigenvalues meet, at theta'_cr (where K - theta'^2 M_m is singular),
    # and moves a few times only elsewhere (n = 20, 80: 2e3 to 1.4e4, 2e4 to 8e4 from rest to 20
    # rad/s and up to 0.9 theta'_cr): the phase nearest theta'_cr, or the fastest, says it
    critical = rsm_linear.critical_rate(scene.beam, config.segments, terms) or math.inf
    nearest = min(references, key=lambda r: abs(abs(r[0]) - critical) if math.isfinite(critical) else -abs(r[0]))
    if rsm_linear.decomposition(scene.beam, config.segments, terms, *nearest).usable:
        return found
    radau = estimate(scene, replace(config, method="radau", step=None))
    return Cost(steps=found.steps + radau.steps, unknowns=count, seconds=seconds + radau.seconds)


def exact_seconds(unknowns: int, samples: float, steps: int = 0, decompositions: int = 1) -> float:
    """Estimated seconds of a linear model's ``method="exact"`` run with ``unknowns`` coordinates
    (2 x as many states), ``samples`` output samples, ``steps`` collocation steps in its varying
    pieces and ``decompositions`` eigen-decompositions, on this machine."""
    states = 2 * unknowns
    return (EXACT_SECONDS_PER_STATE_CUBED * states**3 * decompositions + EXACT_SECONDS_PER_SAMPLE_STATE * states
            * samples + COLLOCATION_SECONDS_PER_STEP_STATE_SQUARED * states**2 * steps)


def seconds_per_step(config: Configuration) -> float:
    """Estimated seconds of one step of resolved ``config`` on this machine."""
    return SECONDS_PER_STEP[config.model] + SECONDS_PER_STEP_UNKNOWN[config.model] * unknowns(config)


def cheapest_step(model: str) -> float:
    """Estimated seconds of one step of ``model`` in its smallest configuration (one segment, or
    one ANCF element): no run of it costs less."""
    smallest = Configuration(model, **{k: 1 for k in ("segments", "elements", "modes") if k in KNOBS[model]})
    return seconds_per_step(smallest)


def step_budget(scene, config: Configuration) -> int:
    """The most steps a run of ``config`` on ``scene`` may take (option ``max_steps``):
    ``BUDGET_FACTOR`` times the steps ``run.max_cost`` buys at ``seconds_per_step``."""
    return max(1, math.ceil(BUDGET_FACTOR * scene.run.max_cost / seconds_per_step(resolved(config, scene))))


def budget_failure(scene, result: SimulationResult) -> SimulationResult:
    """``result`` of a run its ``step_budget`` stopped, with a message naming ``run.max_cost``."""
    return replace(result, message=(
        f"run.max_cost = {scene.run.max_cost:g} s: {result.message} ({BUDGET_FACTOR:g} times the steps the budget "
        "buys at the estimated cost per step); the run concluded nothing and is not stored: raise run.max_cost or "
        "make the scene cheaper"))


def _benign(scene, key: str):
    """``scene`` with ``key`` at a value that keeps a run cheap (ten first periods, n = 20, ...)."""
    hub = scene.hub.motion()
    period = 2 * math.pi / float(scales.scales(scene.beam, hub).frequencies[0])
    if key == "run.end_time":
        end = min(scene.run.end_time, 10 * period)
        return replace(scene, run=replace(scene.run, end_time=end, output_step=min(scene.run.output_step, end)))
    grid = scene.discretisation
    if key == "discretisation.segments":
        return replace(scene, discretisation=replace(grid, segments=min(grid.segment_count, 20)))
    if key == "discretisation.elements":
        return replace(scene, discretisation=replace(grid, elements=min(grid.elements, 8)))
    if key == "discretisation.beam2d_elements":
        return replace(scene, discretisation=replace(grid, beam2d_elements=min(grid.beam2d_elements,
                                                                               BEAM2D_DEFAULT_ELEMENTS)))
    if key == "hub.final_rate" and scene.hub.final_rate is not None:
        critical = float(rotating_continuum.frequencies(scene.beam, 0.0, 1)[0])
        rate = math.copysign(min(abs(scene.hub.final_rate), critical), scene.hub.final_rate or 1.0)
        return replace(scene, hub=replace(scene.hub, final_rate=rate))
    if key == "hub.ramp_time" and scene.hub.profile == "spin-up":
        return replace(scene, hub=replace(scene.hub, ramp_time=max(scene.hub.ramp_time, 10 * period)))
    if key == "discretisation.step" and grid.step is not None:
        return replace(scene, discretisation=replace(grid, step=None))
    if key == "hub.phases" and scene.hub.phases is not None:  # the first phase alone
        return replace(scene, hub=replace(scene.hub, phases=scene.hub.phases[:1]))
    if key == "run.initial_state":  # no sudden load of a turning hub on a beam at rest
        return replace(scene, run=replace(scene.run, initial_state="steady"))
    if key.startswith("beam."):  # a physical parameter: the paper's value
        field = key.removeprefix("beam.")
        return replace(scene, beam=replace(scene.beam, **{field: getattr(BeamParameters(), field)}))
    return scene


_KEYS = ("run.end_time", "discretisation.segments", "discretisation.elements", "discretisation.beam2d_elements",
         "hub.final_rate", "hub.ramp_time", "hub.phases",
         "discretisation.step", "run.initial_state", *(f"beam.{f.name}" for f in fields(BeamParameters)))


def verified_seconds(scene, config: Configuration) -> tuple[float, int]:
    """(estimated seconds, companions): of ``config`` on ``scene`` with the coarser companions
    its verification runs (``verification.planned_companions``) when the scene verifies its
    runs without an accuracy search (which prices each of its runs itself)."""
    config = resolved(config, scene)
    companions = (verification.planned_companions(config)
                  if scene.run.verify and scene.run.tolerance is None else ())
    return sum(estimate(scene, c).seconds for c in (config, *companions)), len(companions)


def check(scene, config: Configuration) -> Cost:
    """``estimate``, or ValueError naming the key that makes the run, with its verification's
    companions (``verified_seconds``), cost more than the scene's ``run.max_cost``."""
    cost = estimate(scene, config)
    budget = scene.run.max_cost
    total, companions = (cost.seconds, 0) if cost.seconds > budget else verified_seconds(scene, config)
    if total <= budget:
        return cost
    default = config == scene_configuration(config.model, scene)

    def benign_cost(key: str) -> float:
        benign = _benign(scene, key)
        again = scene_configuration(config.model, benign) if default else config
        return max(estimate(benign, again).seconds, 1e-12)

    saving = {key: cost.seconds / benign_cost(key) for key in _KEYS}
    key = max(saving, key=saving.get)
    value = _value(scene, key)
    where = f"{scene.source}: " if scene.source else ""
    verified = f" with its {companions} verification companions" if companions else ""
    raise ValueError(
        f"{where}{key} = {value}: the {config.model} run would take about {total:.3g} s on this machine{verified} "
        f"({cost.steps:.3g} steps x {cost.unknowns} unknowns), more than run.max_cost = {budget:g} s; "
        "change the key or raise run.max_cost"
    )


def _value(scene, key: str) -> str:

    table, name = key.split(".")
    return shown(getattr(getattr(scene, table), name))
