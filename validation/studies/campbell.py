"""The Campbell study: in-plane bending frequencies against the constant hub rate, per model, beside the continuum beam.

``campbell`` computes the frequencies (``Point``), ``campbell_record`` adds theta'_cr and the
Southwell coefficients to make a ``CampbellRecord``; neither writes anything
(``validation.reporting.campbell`` draws and writes the record).

Frequencies are those seen in the rotating frame about the steady state at each rate W
(rad/s), lowest first; a mode that has gone unstable has none (null), and unstable modes
count first (mode 1 of the paper's model past theta'_cr).

* ``rsm``, ``rsm-stiffened`` (method ``eigen``): the eigenproblem about the steady state of
  eq. (28), with the gyroscopic matrix (``models.rsm_linear.frequencies``).
* the Exudyn models (method ``identified``): they are written in inertial coordinates (the
  floating frame's modes on a turning frame), so a
  linearisation about the rotating steady state is not time-invariant in their
  coordinates. Instead each runs a small free vibration at the constant rate W and the
  frequencies of eta_B are identified (``identify``): the beam starts at its relative
  equilibrium at the rate W - delta (``initial_state="steady"``), the hub is tapped up to W
  by a ``SpinUp`` of half a period of the highest mode asked for (``tap_scene``), and the
  ``WINDOW_PERIODS`` periods of mode 1 that follow are the signal. The runs go through the
  runner and its results store.
* ``continuum``: the rotating Euler-Bernoulli beam with hub radius and tip mass, its axial
  motion and the Coriolis coupling of axial and chordwise motion
  (``models.rotating_continuum``, ``axial=True``), the reference of every model;
  ``continuum-inextensible`` beside it leaves the axial motion out (the coupling lowers the
  chordwise frequencies by about W^2 / omega_axial^2: docs/beam-formulations.md gives the
  domain of each). Their frequencies are those of 2 E Hermite elements (E: the default of
  ``rotating_continuum.frequencies``), their errors from the three-level study E / 2, E, 2 E.

Identification: the matrix pencil method (Hua and Sarkar, IEEE Trans. ASSP 38 (1990) 814)
on eta_B sampled at least ``SAMPLES_PER_PERIOD`` times per period of the mode above the
highest asked for: the poles z = exp(s dt) of the signal's Hankel matrix, its signal subspace taken from the
eigenvectors of the Hankel matrix's Gram matrix above ``SIGNAL_LEVEL``; a mode is a pole
with Im s > 0, |damping ratio| below ``MAX_DAMPING_RATIO`` (the numerical damping of the
integrators is far less) and an amplitude of at least ``MIN_AMPLITUDE`` of the largest; its
frequency is Im s.

Every identified frequency carries its numerical error (``Point.error``): the free vibration
runs at the step h of ``tap_scene`` and at h / 2 and h / 4, and the three identified values
make a three-level study of the step (``validation.pipeline.verification.grid_convergence``:
observed order, asymptotic range, Roache's safety factor); while the estimate exceeds
``TOLERANCE`` (by default) of the frequency, or there is none, the step is halved again, at most
``MAX_HALVINGS`` times, and the estimate comes from the three finest levels. The frequency
given is the finest level's. Where no estimate could be made ``error`` is None and ``note``
says why. On a stocky beam at high rates the step of ``tap_scene`` alone is not enough: the
Coriolis coupling to the stiff axial motion, which that step does not resolve, pulls the
chordwise frequency down (docs/beam-formulations.md measures it).

Southwell coefficients (``southwell``): S_k of omega_k^2 = omega_k(0)^2 + S_k W^2, fitted by
least squares over the rates up to ``SOUTHWELL_RATES`` omega_1(0) (``SouthwellFit``). A grid
with fewer than ``SOUTHWELL_POINTS`` rates there (a coarse one, or the default grid of a beam
spun far past omega_1(0)) gets the low rates it lacks computed for the fit alone
(``southwell_rates``, ``southwell_points``: the record's ``southwell_points``, not the diagram's).

Progress: ``campbell`` advances a ``Progress`` once per eigenproblem, identification run and
reference rate, growing its total as the step studies ask for more runs.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np
import scipy.linalg as sl

from models import LINEAR_MODELS, MODEL_MODULES, default_terms, rotating_continuum, rsm_linear, scales
from validation.pipeline import cost
from validation.pipeline.configuration import resolved, scene_configuration
from validation.pipeline.critical_rate import critical_rate
from validation.pipeline.runner import Runner
from validation.pipeline.scene import HubSpec, Scene, parse_models
from validation.pipeline.verification import ROUNDOFF, STEP, Knob, grid_convergence
from validation.support.jsonio import finite_or_none, to_json
from validation.support.progress import Progress

#: Steps of the Exudyn models per period of the highest mode asked for at the coarsest level
#: of the step study, and the fewest output samples per period of the mode above it (the
#: signal identified): that mode is sampled below its Nyquist rate too, so it is a pole of its
#: own and not an alias among the modes asked for (a stocky beam's mode 2 sits 6 omega_1 up,
#: past the Nyquist rate of 10 samples per period of mode 1).
STEPS_PER_PERIOD = 20
SAMPLES_PER_PERIOD = 10
#: Length of the free vibration, periods of mode 1.
WINDOW_PERIODS = 2
#: Size of the tap, relative to max(W, omega_1(0)): a tip amplitude of about 1e-3 L.
TAP = 1e-3
#: Singular values of the Hankel matrix kept, relative to the largest: below lie the nonlinear
#: models' own sidebands omega_k +- omega_1 and the integration error (docs/design.md,
#: section 6); poles kept as modes: |damping ratio| and amplitude relative to the largest.
SIGNAL_LEVEL = 1e-4
MAX_DAMPING_RATIO = 0.01
MIN_AMPLITUDE = 1e-4
#: Largest rate of the Southwell fit, in units of omega_1(0) of the continuum, and the fewest
#: distinct rates up to it that the fit takes from a grid before it computes its own.
SOUTHWELL_RATES = 0.5
SOUTHWELL_POINTS = 4
#: The default grid reaches this many omega_1(0) of the continuum (past the paper's model's
#: theta'_cr, which is about omega_1(0)), or the scene's largest hub rate if that is higher.
DEFAULT_REACH = 3.0
#: The step study of the identified frequencies: relative error asked for, and most halvings
#: of the step of ``tap_scene``.
TOLERANCE = 1e-3
MAX_HALVINGS = 5
#: The references' names in the points (axial unknowns and their Coriolis coupling, and
#: without them), and the models of a diagram by default.
CONTINUUM = "continuum"
CONTINUUM_INEXTENSIBLE = "continuum-inextensible"
REFERENCES = {CONTINUUM: True, CONTINUUM_INEXTENSIBLE: False}
#: Per model: the ``Discretisation`` field that a spatial study (``campbell(spatial=True)``)
#: doubles, and its formal order (None: none known).
SPATIAL = {"rsm": ("segments", 2.0), "rsm-stiffened": ("segments", 2.0), "chain": ("segments", 2.0),
           "ancf": ("elements", 4.0), "beam2d": ("beam2d_elements", 4.0), "ffrf": ("ffrf_modes", None),
           "ffrf-stiffened": ("ffrf_modes", None)}
#: What a point's error covers (``Point.error_of``): the eigenvalues of a linear model's own
#: matrices are exact; an identified frequency's error is its step study's; with a spatial
#: study, the discretisation field's too; the references', their elements'.
ERROR_OF = {"eigen": "exact eigenvalues of the model's matrices", "identified": "step",
            "reference": "elements"}
#: Levels of the references' element study (cubic Hermite: formal order 4), relative to half
#: the default elements, coarsest first.
REFERENCE_LEVELS = (1, 2, 4)
_REFERENCE_ELEMENTS = Knob("elements", 2.0, 4.0)
#: Relative changes of the references' frequencies below which the element study sees only the
#: eigensolvers' round-off (on the paper's beam the inextensible mode 1 moves by 4e-7 from 48
#: to 96 elements, against the h^4 trend; the references differ by 1.6e-8 at W = 0, where they
#: are the same beam).
REFERENCE_ROUNDOFF = 1e-7
#: Most modes of the reference with axial unknowns: its dense state-space eigenproblem grows
#: as (16 E)^3 for E elements.
MAX_COUPLED_MODES = 12
MODEL_NAMES = tuple(MODEL_MODULES)


@dataclass(frozen=True)
class Point:
    """One frequency of the diagram: model, rate W (rad/s), mode (1, 2, ...), frequency
    (rad/s; None if the mode is unstable or was not found), method (``eigen`` or
    ``identified``), error (its estimated numerical error, rad/s: 0 for the linear models'
    exact eigenvalues; None where none could be estimated), note (why not, else "") and
    error_of (what the error covers: ``ERROR_OF``)."""

    model: str
    rate: float
    mode: int
    frequency: float | None
    method: str
    error: float | None = 0.0
    note: str = ""
    error_of: str = ""


@dataclass(frozen=True)
class SouthwellFit:
    """The Southwell coefficient of one model and mode: ``southwell`` (S, dimensionless; None
    if fewer than two rates had a frequency) fitted over ``rates`` rates (``southwell``)."""

    model: str
    mode: int
    southwell: float | None
    rates: int


@dataclass(frozen=True)
class CampbellRecord:
    """What a Campbell diagram computed (``campbell_record``).

    Attributes
    ----------
    scene : str
        The scene's name.
    rates : tuple of float
        The hub rates, rad/s.
    models : tuple of str
        The models (the points have the continuum too).
    modes : int
        Bending modes per model.
    tip_mass : float
        m_T of the scene's beam, kg.
    segments, elements : int
        Its n (rsm, rsm-stiffened, chain) and ANCF elements.
    omega_s, omega_1 : float
        sqrt(EI/(rho A L^4)) and omega_1(0) of the continuum, rad/s.
    points : tuple of Point
        Every frequency (``campbell``).
    critical_rates : dict
        theta'_cr (rad/s) of each model that has one (``critical_rates``).
    southwell : tuple of SouthwellFit
        The Southwell coefficients per model and mode (``southwell``).
    southwell_points : tuple of Point
        The frequencies at the low rates the grid lacked, computed for the fit alone
        (``southwell_points``; empty when the grid had enough).
    """

    scene: str
    rates: tuple[float, ...]
    models: tuple[str, ...]
    modes: int
    tip_mass: float
    segments: int
    elements: int
    omega_s: float
    omega_1: float
    points: tuple[Point, ...]
    critical_rates: dict[str, float]
    southwell: tuple[SouthwellFit, ...]
    southwell_points: tuple[Point, ...] = ()

    def to_json(self) -> str:
        """The record as JSON text: its attributes by name (points and fits as objects, null for None)."""
        return to_json(asdict(self))

    @classmethod
    def from_json(cls, text: str) -> CampbellRecord:
        """The record of ``to_json``'s text."""
        data: dict[str, Any] = json.loads(text)
        return cls(**{**data, "rates": tuple(data["rates"]), "models": tuple(data["models"]),
                      "points": tuple(Point(**point) for point in data["points"]),
                      "southwell": tuple(SouthwellFit(**fit) for fit in data["southwell"]),
                      "southwell_points": tuple(Point(**point) for point in data.get("southwell_points", ()))})


def first_frequency(scene: Scene) -> float:
    """omega_1(0) of the continuum beam of ``scene``, rad/s: the diagram's rate scale."""
    return float(rotating_continuum.frequencies(scene.beam, 0.0, 1)[0])


def default_rates(scene: Scene, count: int = 25) -> np.ndarray:
    """``count`` rates (rad/s) from 0 to the larger of ``DEFAULT_REACH`` omega_1(0) of the
    scene's beam and the largest hub rate of its profile (of a torque-driven hub, its rigid-body
    motion's: ``models.scales.motion``), so the diagram covers every rate the scene reaches."""
    largest = scales.motion(scene.beam, scene.hub.motion()).max_rate
    return np.linspace(0.0, max(DEFAULT_REACH * first_frequency(scene), float(largest)), count)


def tap_scene(scene: Scene, rate: float, count: int, halvings: int = 0) -> Scene:
    """The free-vibration run of ``scene``'s beam at the rate W = ``rate`` (rad/s) that
    ``count`` modes are identified from (see the module docstring).

    The continuum's frequencies at W set its time scales: the Exudyn step is
    1/``STEPS_PER_PERIOD`` of the period of mode ``count``, or less where mode ``count`` + 1
    needs it to be sampled ``SAMPLES_PER_PERIOD`` times a period; the output step is the
    largest multiple of the step that still does; the tap lasts half a period of mode
    ``count`` (in whole samples), and the run ends ``WINDOW_PERIODS`` periods of mode 1 after
    it. ``halvings``: the step halved so many times, the rest the same.
    """
    omega = rotating_continuum.frequencies(scene.beam, rate, count + 1)
    period, above = (2 * math.pi / float(w) for w in omega[-2:])
    step = min(period / STEPS_PER_PERIOD, above / SAMPLES_PER_PERIOD)
    sample = max(1, math.floor(above / SAMPLES_PER_PERIOD / step * (1 + 1e-9))) * step
    tap = math.ceil(0.5 * period / sample - 1e-9) * sample
    window = math.ceil(WINDOW_PERIODS * 2 * math.pi / float(omega[0]) / sample) * sample
    delta = TAP * max(abs(rate), first_frequency(scene))
    return replace(
        scene,
        name=f"{scene.name}-tap-{rate:g}" + (f"-h{halvings}" if halvings else ""),
        description=f"free vibration at {rate:g} rad/s after a tap of {delta:.3g} rad/s",
        hub=HubSpec("spin-up", float(rate), tap, initial_rate=float(rate) - delta),
        run=replace(scene.run, end_time=tap + window, output_step=sample, initial_state="steady", tolerance=None,
                    verify=False),
        discretisation=replace(scene.discretisation, step=step / 2**halvings),
        outputs=("tip_transverse",),
    )


def identify(signal: np.ndarray, step: float, count: int) -> np.ndarray:
    """The ``count`` lowest frequencies (rad/s) of a free vibration ``signal`` sampled every
    ``step`` s, by the matrix pencil method (module docstring); NaN where fewer are found."""
    y = np.asarray(signal, dtype=float)
    size = y.size
    pencil = size // 4
    hankel = sl.hankel(y[: size - pencil], y[size - pencil - 1 :])
    power, vectors = sl.eigh(hankel.T @ hankel)
    power, vectors = power[::-1], vectors[:, ::-1]
    order = int(np.count_nonzero(power > SIGNAL_LEVEL**2 * power[0]))
    basis = vectors[:, :order]
    z = sl.eigvals(sl.lstsq(basis[:-1], basis[1:])[0])
    # poles that grow or decay by more than e^30 over the window carry nothing identifiable
    z = z[np.abs(np.log(np.abs(z) + 1e-300)) * size < 30.0]
    s = np.log(z) / step
    amplitude = np.abs(sl.lstsq(np.exp(np.arange(size)[:, None] * step * s[None, :]), y.astype(complex))[0])
    damping = -s.real / np.abs(s)
    mode = (s.imag > 0) & (np.abs(damping) < MAX_DAMPING_RATIO) & (amplitude >= MIN_AMPLITUDE * amplitude.max(initial=0.0))
    found = np.sort(s.imag[mode])[:count]
    return np.pad(found, (0, count - found.size), constant_values=np.nan)


def terms_of(scene: Scene, model: str) -> frozenset[str]:
    """The terms linear model ``model`` keeps on ``scene``: its ``run.terms``, else the model's own."""
    return default_terms(model) if scene.run.terms is None else frozenset(scene.run.terms)


def critical_rates(scene: Scene, models: Sequence[str]) -> dict[str, float]:
    """theta'_cr (rad/s) of each model in ``models`` that has one with its terms on ``scene``
    (``validation.pipeline.critical_rate``): where its mode 1 reaches zero."""
    rates = {name: critical_rate(scene, name) for name in models}
    return {name: rate for name, rate in rates.items() if rate is not None}


def southwell_rates(rates: Sequence[float], omega_1: float) -> np.ndarray:
    """The rates (rad/s) the Southwell fit computes beyond ``rates``: none if ``rates`` has at
    least ``SOUTHWELL_POINTS`` distinct |W| up to ``SOUTHWELL_RATES`` ``omega_1`` (rad/s,
    omega_1(0)); else those of ``SOUTHWELL_POINTS`` rates evenly spaced from 0 to that bound
    that ``rates`` lacks."""
    top = SOUTHWELL_RATES * omega_1
    low = {abs(float(rate)) for rate in rates if abs(rate) <= top}
    if len(low) >= SOUTHWELL_POINTS:
        return np.empty(0)
    even = np.linspace(0.0, top, SOUTHWELL_POINTS)
    return np.array([w for w in even if not any(math.isclose(w, r, rel_tol=1e-9, abs_tol=1e-12 * top) for r in low)])


def southwell_points(scene: Scene, rates: Sequence[float], models: Sequence[str] = MODEL_NAMES, count: int = 3, *,
                     runner: Runner, tolerance: float = TOLERANCE, progress: Progress | None = None) -> list[Point]:
    """The points at the rates ``southwell_rates`` adds to ``rates`` (none: empty), as ``campbell``
    computes them without a spatial study (the fit takes the frequencies, which are those of the
    scene's discretisation either way)."""
    extra = southwell_rates(rates, first_frequency(scene))
    if not extra.size:
        return []
    return campbell(scene, extra, models, count, runner=runner, tolerance=tolerance, progress=progress)


def southwell(points: Sequence[Point], omega_1: float) -> list[SouthwellFit]:
    """Southwell coefficients S (dimensionless) per model and mode, in the order of the points:
    the least-squares slope of omega_k^2 against W^2 over the rates up to ``SOUTHWELL_RATES``
    ``omega_1`` (rad/s, omega_1(0)) where the mode has a frequency; None with fewer than two
    such rates (``SouthwellFit.rates``: how many were fitted)."""
    groups: dict[tuple[str, int], list[Point]] = {}
    for point in points:
        groups.setdefault((point.model, point.mode), []).append(point)
    rows = []
    for (model, mode), group in groups.items():
        low = [p for p in group if abs(p.rate) <= SOUTHWELL_RATES * omega_1 and p.frequency is not None]
        squared = np.array([[p.rate**2, p.frequency**2] for p in low]).reshape(-1, 2)
        fitted = len({p.rate for p in low}) >= 2
        slope = float(np.polyfit(squared[:, 0], squared[:, 1], 1)[0]) if fitted else None
        rows.append(SouthwellFit(model, mode, slope, len(low)))
    return rows


def records(points: Sequence[Point]) -> list[dict]:
    """The points as JSON-ready records ``{model, rate, mode, frequency, method, error, note, error_of}``."""
    return [asdict(point) for point in points]


def _points(model: str, rate: float, frequencies: np.ndarray, method: str, errors: np.ndarray | None = None,
            notes: Sequence[str] | None = None, error_of: str = "") -> list[Point]:
    errors = np.zeros(len(frequencies)) if errors is None else errors
    notes = [""] * len(frequencies) if notes is None else notes
    return [Point(model, float(rate), k + 1, finite_or_none(f), method,
                  float(e) if math.isfinite(f) and math.isfinite(e) else None, note if math.isfinite(f) else "",
                  error_of)
            for k, (f, e, note) in enumerate(zip(frequencies, errors, notes))]


def estimate(levels: Sequence[np.ndarray], knob: Knob, roundoff: float = ROUNDOFF, position: int = 0
             ) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Frequencies of the level at ``position`` (0: the finest, 2: the coarsest) of the three
    finest of ``levels`` (frequencies per level, coarsest first), their errors (rad/s; inf: no
    estimate) by ``grid_convergence`` with its ``roundoff`` (where the finer pair agrees to
    it, the sum of the two changes and of the round-off itself), and why not."""
    f3, f2, f1 = (np.asarray(level, dtype=float) for level in levels[-3:])
    errors, notes = np.full(f1.size, math.inf), [""] * f1.size
    for k in range(f1.size):
        if not np.all(np.isfinite([f1[k], f2[k], f3[k]])):
            notes[k] = "the mode was not found at every level of the study"
            continue
        if abs(f2[k] - f1[k]) <= roundoff * abs(f1[k]):  # the finer pair agrees to round-off
            errors[k] = abs(f2[k] - f1[k]) + abs(f3[k] - f2[k]) + roundoff * abs(f1[k])
            continue
        relative, _, notes[k] = grid_convergence(knob, f2[k] - f1[k], f3[k] - f2[k], abs(f1[k]), position, roundoff)
        errors[k] = relative * abs(f1[k])
    return (f1, f2, f3)[position], errors, notes


def _converged(levels: Sequence[np.ndarray], tolerance: float) -> bool:
    frequency, errors, _ = estimate(levels, STEP)
    found = np.isfinite(frequency)
    return bool(np.all(errors[found] <= tolerance * frequency[found]))


def reference_points(scene: Scene, rates: Sequence[float], count: int, progress: Progress | None = None
                     ) -> list[Point]:
    """The ``REFERENCES``' ``count`` lowest bending frequencies at each rate (rad/s) on
    ``scene``'s beam, with their element study (module docstring); ``progress`` advanced per rate."""
    base = max(rotating_continuum.DEFAULT_ELEMENTS, rotating_continuum.ELEMENTS_PER_MODE * count)
    points: list[Point] = []
    progress = progress or Progress(0, enabled=False)
    progress.grow(len(REFERENCES) * len(rates))
    for name, axial in REFERENCES.items():
        if axial and count > MAX_COUPLED_MODES:
            note = (f"not computed: the reference with axial unknowns takes at most {MAX_COUPLED_MODES} modes "
                    "(a dense eigenproblem)")
            points += [Point(name, float(rate), k + 1, None, "eigen", None, note, ERROR_OF["reference"])
                       for rate in rates for k in range(count)]
            for _ in rates:
                progress.advance()
            continue
        for rate in rates:
            progress.start(f"{name} at {rate:g} rad/s")
            levels = [rotating_continuum.frequencies(scene.beam, rate, count, axial=axial, elements=factor * base // 2)
                      for factor in REFERENCE_LEVELS]
            frequency, errors, notes = estimate(levels, _REFERENCE_ELEMENTS, REFERENCE_ROUNDOFF)
            points += _points(name, rate, frequency, "eigen", errors, notes, ERROR_OF["reference"])
            progress.advance()
    return points


def spatial_levels(scene: Scene, model: str) -> list[Scene]:
    """``scene`` at its own discretisation for ``model`` and at two finer ones (``SPATIAL``:
    the count doubled and doubled again), coarsest first; the floating frame's modes from the
    physics of the scene's hub where the scene leaves them to it."""
    field, _ = SPATIAL[model]
    grid = scene.discretisation
    base = getattr(grid, field)
    if base is None:
        base = grid.segment_count if field == "segments" else resolved(scene_configuration(model, scene), scene).modes
    return [replace(scene, discretisation=replace(grid, **{field: base * 2**k})) for k in range(3)]


def campbell(
    scene: Scene,
    rates: Sequence[float],
    models: Sequence[str] = MODEL_NAMES,
    count: int = 3,
    *,
    runner: Runner,
    tolerance: float = TOLERANCE,
    spatial: bool = False,
    progress: Progress | None = None,
) -> list[Point]:
    """The first ``count`` in-plane bending frequencies of every model in ``models`` at each
    rate (rad/s) on ``scene``'s beam (its n, ANCF elements and, for the linear models, its
    ``run.terms``), then the references (``reference_points``).

    The identified models' runs, with their step study (module docstring) until the estimate
    is within ``tolerance`` of the frequency, go through ``runner`` (``Runner.configurations``).
    ``spatial``: also a spatial study of every model (``spatial_levels``, three times the
    runs and more); the frequency is the scene's level's, its error the step study's plus
    the spatial estimate there (an identified frequency's changes below ``tolerance`` are
    taken as the step's noise). ``progress``: advanced per eigenproblem, run and reference
    rate, its total grown as they become known (module docstring).
    """
    names = parse_models(models, "models")
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise ValueError(f"campbell.modes = {count!r}: must be an integer >= 1")
    progress = progress or Progress(0, enabled=False)
    if not spatial:
        return (_model_points(scene, rates, names, count, runner, tolerance, progress)
                + reference_points(scene, rates, count, progress))
    points: list[Point] = []
    for name in names:
        field, order = SPATIAL[name]
        studied = [_model_points(level, rates, (name,), count, runner, tolerance, progress)
                   for level in spatial_levels(scene, name)]
        for coarse, middle, fine in zip(*studied):
            found = [np.array([math.nan if p.frequency is None else p.frequency]) for p in (coarse, middle, fine)]
            noise = REFERENCE_ROUNDOFF if name in LINEAR_MODELS else tolerance  # exact eigenvalues, or the step's
            _, error, reason = estimate(found, Knob(field, 2.0, order), noise, position=2)
            total = (coarse.error or 0.0) + float(error[0]) if coarse.error is not None else math.inf
            covers = field if name in LINEAR_MODELS else f"{coarse.error_of}, {field}"
            note = coarse.note or (f"spatial study: {reason[0]}" if reason[0] else "")
            points.append(replace(coarse, error=total if math.isfinite(total) and coarse.frequency is not None else None,
                                  note=note if coarse.frequency is not None else "", error_of=covers))
    return points + reference_points(scene, rates, count, progress)


def _model_points(scene: Scene, rates: Sequence[float], names: Sequence[str], count: int, runner: Runner,
                  tolerance: float, progress: Progress) -> list[Point]:
    """``campbell``'s points of the models alone, at the scene's discretisation."""
    points: list[Point] = []
    linear = [name for name in names if name in LINEAR_MODELS]
    progress.grow(len(linear) * len(rates))
    for name in linear:
        terms = terms_of(scene, name)
        for rate in rates:
            progress.start(f"{name} at {rate:g} rad/s")
            points += _points(name, rate, rsm_linear.frequencies(scene.beam, scene.discretisation.segment_count, rate, count,
                                                           terms=terms), "eigen", error_of=ERROR_OF["eigen"])
            progress.advance()
    identified = [(name, float(rate)) for name in names if name not in LINEAR_MODELS for rate in rates]
    levels: dict[tuple[str, float], list[np.ndarray]] = {key: [] for key in identified}
    stopped: dict[tuple[str, float], str] = {}
    pending = {key: range(3) for key in identified}
    while pending:
        jobs = [(key, tap_scene(scene, key[1], count, halvings)) for key, rounds in pending.items() for halvings in rounds]
        pairs = [(tap, scene_configuration(key[0], tap)) for key, tap in jobs]
        over = {key for (key, tap), (_, config) in zip(jobs, pairs) if cost.estimate(tap, config).seconds > scene.run.max_cost}
        if over and not any(levels.values()):  # refused before anything runs
            name, rate = min(over)
            raise ValueError(
                f"modes = {count}: the {name} free vibration at {rate:g} rad/s that identifies {count} modes, with its "
                f"step study, would take more than run.max_cost = {scene.run.max_cost:g} s of "
                f"{scene.source or scene.name}; ask for fewer modes or raise run.max_cost")
        stopped.update({key: f"the step study stopped at {len(levels[key]) - 1} halvings: the next would cost more "
                             f"than run.max_cost = {scene.run.max_cost:g} s" for key in over})
        runs = [(key, tap, config) for (key, tap), (_, config) in zip(jobs, pairs) if key not in over]
        progress.grow(len(runs))
        labels = [f"{tap.name} / {key[0]}" for key, tap, _ in runs]  # as ``run`` names its runs
        for (key, tap, _), result in zip(runs, runner.configurations([(tap, config) for _, tap, config in runs],
                                                                      progress, labels)):
            free = result.time >= tap.hub.ramp_time - 1e-9 * tap.run.end_time
            levels[key].append(identify(result.tip_transverse[free], tap.run.output_step, count)
                               if result.status == "ok" else np.full(count, np.nan))
        pending = {key: [len(levels[key])] for key in identified
                   if key not in stopped and len(levels[key]) <= MAX_HALVINGS
                   and not _converged(levels[key], tolerance)}
    # in the order of ``names``, each model's rates in order
    for name in names:
        for key in (key for key in identified if key[0] == name):
            frequency, errors, notes = estimate(levels[key], STEP)
            if key in stopped:
                notes = [note or stopped[key] for note in notes]
            points += _points(key[0], key[1], frequency, "identified", errors, notes, ERROR_OF["identified"])
    return points


def campbell_record(scene: Scene, points: Sequence[Point], low: Sequence[Point] = ()) -> CampbellRecord:
    """The record of the diagram ``points`` that ``campbell`` computed on ``scene``: with theta'_cr
    of each model that has one and the Southwell coefficients of every line, fitted over the
    points and ``low`` (``southwell_points``: the low rates the grid lacked); its rates, models
    and modes are those of the points, in their order."""
    omega_1 = first_frequency(scene)
    names = tuple(dict.fromkeys(point.model for point in points if point.model not in REFERENCES))
    return CampbellRecord(
        scene=scene.name, rates=tuple(dict.fromkeys(point.rate for point in points)), models=names,
        modes=max(point.mode for point in points), tip_mass=float(scene.beam.tip_mass),
        segments=scene.discretisation.segment_count, elements=scene.discretisation.elements, omega_s=float(scales.omega_s(scene.beam)),
        omega_1=omega_1, points=tuple(points),
        critical_rates={name: float(rate) for name, rate in critical_rates(scene, names).items()},
        southwell=tuple(southwell([*points, *low], omega_1)), southwell_points=tuple(low))
