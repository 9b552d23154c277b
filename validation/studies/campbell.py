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
* ``continuum``: the rotating Euler-Bernoulli beam with hub radius and tip mass
  (``models.rotating_continuum``), the reference of every model. It leaves out the axial
  motion and its Coriolis coupling, which rsm-stiffened keeps (docs/stiffened-model.md).

Identification: the matrix pencil method (Hua and Sarkar, IEEE Trans. ASSP 38 (1990) 814)
on eta_B sampled ``SAMPLES_PER_PERIOD`` times per period of the highest mode: the poles
z = exp(s dt) of the signal's Hankel matrix, its signal subspace taken from the
eigenvectors of the Hankel matrix's Gram matrix above ``SIGNAL_LEVEL``; a mode is a pole
with Im s > 0, |damping ratio| below ``MAX_DAMPING_RATIO`` (the numerical damping of the
integrators is far less) and an amplitude of at least ``MIN_AMPLITUDE`` of the largest; its
frequency is Im s.

Southwell coefficients (``southwell``): S_k of omega_k^2 = omega_k(0)^2 + S_k W^2, fitted by
least squares over the rates up to ``SOUTHWELL_RATES`` omega_1(0) (``SouthwellFit``).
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
from validation.pipeline.configuration import scene_configuration
from validation.pipeline.critical_rate import critical_rate
from validation.pipeline.runner import Runner
from validation.pipeline.scene import HubSpec, Scene, parse_models
from validation.support.jsonio import finite_or_none, to_json

#: Steps of the Exudyn models per period of the highest mode asked for, and output samples
#: per period (the signal identified); the first is a multiple of the second.
STEPS_PER_PERIOD = 40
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
#: Largest rate of the Southwell fit, in units of omega_1(0) of the continuum.
SOUTHWELL_RATES = 0.5
#: The reference's name in the points, and the models of a diagram by default.
CONTINUUM = "continuum"
MODEL_NAMES = tuple(MODEL_MODULES)


@dataclass(frozen=True)
class Point:
    """One frequency of the diagram: model, rate W (rad/s), mode (1, 2, ...), frequency
    (rad/s; None if the mode is unstable or was not found), method (``eigen`` or ``identified``)."""

    model: str
    rate: float
    mode: int
    frequency: float | None
    method: str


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

    def to_json(self) -> str:
        """The record as JSON text: its attributes by name (points and fits as objects, null for None)."""
        return to_json(asdict(self))

    @classmethod
    def from_json(cls, text: str) -> CampbellRecord:
        """The record of ``to_json``'s text."""
        data: dict[str, Any] = json.loads(text)
        return cls(**{**data, "rates": tuple(data["rates"]), "models": tuple(data["models"]),
                      "points": tuple(Point(**point) for point in data["points"]),
                      "southwell": tuple(SouthwellFit(**fit) for fit in data["southwell"])})


def default_rates(scene: Scene, count: int = 25) -> np.ndarray:
    """``count`` rates from 0 to 3 omega_1(0) of the scene's beam, rad/s (past the paper's
    model's theta'_cr, which is about omega_1(0))."""
    return np.linspace(0.0, 3.0 * float(rotating_continuum.frequencies(scene.beam, 0.0, 1)[0]), count)


def tap_scene(scene: Scene, rate: float, count: int) -> Scene:
    """The free-vibration run of ``scene``'s beam at the rate W = ``rate`` (rad/s) that
    ``count`` modes are identified from (see the module docstring).

    The continuum's frequencies at W set its time scales: the tap lasts half a period of
    mode ``count``, the Exudyn step is 1/``STEPS_PER_PERIOD`` and the output step
    1/``SAMPLES_PER_PERIOD`` of that period, and the run ends ``WINDOW_PERIODS`` periods
    of mode 1 after the tap.
    """
    omega = rotating_continuum.frequencies(scene.beam, rate, count)
    period = 2 * math.pi / float(omega[-1])
    sample = period / SAMPLES_PER_PERIOD
    tap = SAMPLES_PER_PERIOD // 2 * sample
    window = math.ceil(WINDOW_PERIODS * 2 * math.pi / float(omega[0]) / sample) * sample
    delta = TAP * max(abs(rate), float(rotating_continuum.frequencies(scene.beam, 0.0, 1)[0]))
    return replace(
        scene,
        name=f"{scene.name}-tap-{rate:g}",
        description=f"free vibration at {rate:g} rad/s after a tap of {delta:.3g} rad/s",
        hub=HubSpec("spin-up", float(rate), tap, initial_rate=float(rate) - delta),
        run=replace(scene.run, end_time=tap + window, output_step=sample, initial_state="steady", tolerance=None,
                    verify=False),
        discretisation=replace(scene.discretisation, step=period / STEPS_PER_PERIOD),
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
    """The points as JSON-ready records ``{model, rate, mode, frequency, method}``."""
    return [asdict(point) for point in points]


def _points(model: str, rate: float, frequencies: np.ndarray, method: str) -> list[Point]:
    return [Point(model, float(rate), k + 1, finite_or_none(f), method)
            for k, f in enumerate(frequencies)]


def campbell(
    scene: Scene,
    rates: Sequence[float],
    models: Sequence[str] = MODEL_NAMES,
    count: int = 3,
    *,
    runner: Runner,
) -> list[Point]:
    """The first ``count`` in-plane bending frequencies of every model in ``models`` at each
    rate (rad/s) on ``scene``'s beam (its n, ANCF elements and, for the linear models, its
    ``run.terms``), then the continuum reference (model ``CONTINUUM``).

    The identified models' runs go through ``runner`` (``Runner.configurations``).
    """
    names = parse_models(models, "models")
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise ValueError(f"campbell.modes = {count!r}: must be an integer >= 1")
    points: list[Point] = []
    for name in (name for name in names if name in LINEAR_MODELS):
        terms = terms_of(scene, name)
        for rate in rates:
            points += _points(name, rate, rsm_linear.frequencies(scene.beam, scene.discretisation.segments, rate, count,
                                                           terms=terms), "eigen")
    identified = [name for name in names if name not in LINEAR_MODELS]
    taps = [tap_scene(scene, rate, count) for rate in rates] if identified else []
    pairs = [(tap, scene_configuration(name, tap)) for name in identified for tap in taps]
    for tap, config in pairs:  # refused before anything runs
        seconds = cost.estimate(tap, config).seconds
        if seconds > scene.run.max_cost:
            raise ValueError(
                f"modes = {count}: the {config.model} free vibration at {tap.hub.final_rate:g} rad/s that identifies "
                f"{count} modes would take about {seconds:.3g} s, more than run.max_cost = {scene.run.max_cost:g} s of "
                f"{scene.source or scene.name}; ask for fewer modes or raise run.max_cost")
    results = iter(runner.configurations(pairs))
    for name in identified:
        for rate, tap in zip(rates, taps):
            result = next(results)
            free = result.time >= tap.hub.ramp_time - 1e-9 * tap.run.end_time
            found = (identify(result.tip_transverse[free], tap.run.output_step, count) if result.status == "ok"
                     else np.full(count, np.nan))
            points += _points(name, rate, found, "identified")
    for rate in rates:
        points += _points(CONTINUUM, rate, rotating_continuum.frequencies(scene.beam, rate, count), "eigen")
    return points


def campbell_record(scene: Scene, points: Sequence[Point]) -> CampbellRecord:
    """The record of the diagram ``points`` that ``campbell`` computed on ``scene``: with theta'_cr
    of each model that has one and the Southwell coefficients of every line; its rates, models
    and modes are those of the points, in their order."""
    omega_1 = float(rotating_continuum.frequencies(scene.beam, 0.0, 1)[0])
    names = tuple(dict.fromkeys(point.model for point in points if point.model != CONTINUUM))
    return CampbellRecord(
        scene=scene.name, rates=tuple(dict.fromkeys(point.rate for point in points)), models=names,
        modes=max(point.mode for point in points), tip_mass=float(scene.beam.tip_mass),
        segments=scene.discretisation.segments, elements=scene.discretisation.elements, omega_s=float(scales.omega_s(scene.beam)),
        omega_1=omega_1, points=tuple(points),
        critical_rates={name: float(rate) for name, rate in critical_rates(scene, names).items()},
        southwell=tuple(southwell(points, omega_1)))
