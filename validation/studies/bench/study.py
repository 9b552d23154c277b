"""What a bench run measures (``Study``, ``FULL``, ``QUICK``) and the timing every sub-study shares."""

from __future__ import annotations

import datetime as _dt
import statistics
from dataclasses import dataclass, replace
from typing import Any

from models import rsm_free_hub, rsm_linear, rsm_matrices, rsm_reduced, segments
from models.result import SimulationResult
from validation.pipeline.configuration import Configuration, simulate_configuration
from validation.pipeline.scene import Scene, load_scene
from validation.support.provenance import describe


@dataclass(frozen=True)
class Study:
    """What one bench run measures.

    Attributes
    ----------
    scenes : tuple of str
        Bundled scenes swept.
    end_time : float or None
        Shortened simulated time, s (quick form); None: each scene's own.
    repeats : int
        Runs per point; the median is reported.
    sweep : dict
        Configurations per model (the scene's n and elements unless set).
    reference_change : float
        Stopping change of the nonlinear reference's refinement, relative to the peak.
    reference_start : Configuration
        Coarsest nonlinear reference tried (ANCF elements and step).
    chain_check : Configuration
        Chain at large n, cross-check of the nonlinear reference.
    scaling_counts : tuple of int
        n or elements of the scaling study.
    scaling_end_time : float
        Simulated time of the scaling runs, s.
    throughput_rates, throughput_tip_masses : tuple of float
        The throughput sweep's hub rates w_f (rad/s) and tip masses (kg) on ``fig4-wf2``.
    throughput_end_time : float
        Simulated time of its runs, s.
    campbell_rates : int
        Rates of the Campbell diagram timed.
    short_ramp_end_time : float or None
        Window of the short-ramp scene, s (None: the whole scene).
    large_sweep_rates, large_sweep_tip_masses : int
        Hub rates and tip masses of the large linear sweep on ``fig4-wf2``.
    verification_wall : bool
        Time verified runs against unverified ones through worker processes.
    """

    scenes: tuple[str, ...]
    end_time: float | None
    repeats: int
    sweep: dict[str, tuple[Configuration, ...]]
    reference_change: float
    reference_start: Configuration
    chain_check: Configuration
    scaling_counts: tuple[int, ...]
    scaling_end_time: float
    throughput_rates: tuple[float, ...]
    throughput_tip_masses: tuple[float, ...]
    throughput_end_time: float
    campbell_rates: int
    short_ramp_end_time: float | None
    large_sweep_rates: int
    large_sweep_tip_masses: int
    verification_wall: bool


def _sweep(rtols, modal, counts, steps, stiffened, exact_steps) -> dict[str, tuple[Configuration, ...]]:
    rsm = [Configuration("rsm", step=h) for h in exact_steps]
    rsm += [Configuration("rsm", method="radau", rtol=r) for r in rtols]
    rsm += [Configuration("rsm", modes=m, rtol=r) for m in modal for r in rtols]
    rsm.append(Configuration("rsm", method="rk4"))
    return {
        "rsm": tuple(rsm),
        "rsm-stiffened": tuple(Configuration("rsm-stiffened", modes=m, rtol=r, method=None if m else "radau")
                               for m, r in stiffened),
        "chain": tuple(Configuration("chain", segments=n, step=h) for n in counts["chain"] for h in steps),
        "ancf": tuple(Configuration("ancf", elements=e, step=h) for e in counts["ancf"] for h in steps),
        "beam2d": tuple(Configuration("beam2d", elements=e, step=h) for e in counts["beam2d"] for h in steps),
        **{model: tuple(Configuration(model, modes=m, step=h) for m in counts["ffrf"] for h in steps)
           for model in ("ffrf", "ffrf-stiffened")},
    }


FULL = Study(
    scenes=("fig4-wf2", "fig6-wf2"),
    end_time=None,
    repeats=3,
    sweep=_sweep(
        (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8), (4, 8, 16),
        {"chain": (5, 10, 20, 40), "ancf": (2, 4, 8, 16), "beam2d": (1, 2, 4, 8), "ffrf": (1, 2, 4)},
        (0.02, 0.01, 0.005),
        ((None, 1e-4), (None, 1e-6), (None, 1e-7), (None, 1e-8), (4, 1e-6), (4, 1e-8)),
        (2.0, 1.0, 0.5, 0.25, 0.125),
    ),
    reference_change=1e-6,
    reference_start=Configuration("ancf", elements=16, step=0.0025),
    chain_check=Configuration("chain", segments=160),
    scaling_counts=(10, 20, 40, 80, 160, 320, 640, 1280),
    scaling_end_time=5.0,
    throughput_rates=(0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.25),
    throughput_tip_masses=(0.0, 0.05, 0.1, 0.15),
    throughput_end_time=10.0,
    campbell_rates=25,
    short_ramp_end_time=None,
    large_sweep_rates=40,
    large_sweep_tip_masses=25,
    verification_wall=True,
)

QUICK = Study(
    scenes=("fig4-wf2", "fig6-wf2"),
    end_time=3.0,
    repeats=3,
    sweep=_sweep((1e-4, 1e-6), (8,), {"chain": (5, 10), "ancf": (2, 4), "beam2d": (2, 4), "ffrf": (1, 2)},
                 (0.02, 0.01), ((None, 1e-7),), (0.5, 0.25)),
    reference_change=1e-5,
    reference_start=Configuration("ancf", elements=8, step=0.0025),
    chain_check=Configuration("chain", segments=40),
    scaling_counts=(10, 20, 40, 80),
    scaling_end_time=1.0,
    throughput_rates=(1.0, 1.5, 2.0, 2.5),
    throughput_tip_masses=(0.0, 0.1),
    throughput_end_time=2.0,
    campbell_rates=4,
    short_ramp_end_time=0.5,
    large_sweep_rates=2,
    large_sweep_tip_masses=2,
    verification_wall=False,
)


def clear_model_caches() -> None:
    """Forget assembled models so every timed run pays its own build."""
    rsm_matrices.assemble.cache_clear()
    rsm_linear.highest_frequency.cache_clear()
    rsm_linear.decomposition.cache_clear()
    rsm_linear.operators.cache_clear()
    rsm_free_hub.linearisation.cache_clear()
    rsm_reduced.reduce.cache_clear()
    segments.segment_data.cache_clear()


@dataclass(frozen=True)
class Timing:
    """Median solve and build times of repeated runs and every solve time, s."""

    solve_time_s: float
    build_time_s: float
    solve_times_s: tuple[float, ...]


def timed(scene: Scene, config: Configuration, repeats: int) -> tuple[SimulationResult, Timing]:
    """Run ``config`` on ``scene`` ``repeats`` times, one after the other; the last result and the times."""
    runs = []
    for _ in range(repeats):
        clear_model_caches()
        runs.append(simulate_configuration(scene, config))
    return runs[-1], Timing(solve_time_s=statistics.median(r.wall_time_s for r in runs),
                            build_time_s=statistics.median(r.build_time_s for r in runs),
                            solve_times_s=tuple(r.wall_time_s for r in runs))


def study_scene(name: str, study: Study) -> Scene:
    """Bundled scene ``name``, shortened to the study's window if it has one."""
    scene = load_scene(name)
    return scene if study.end_time is None else replace(scene, run=replace(scene.run, end_time=study.end_time))


def provenance() -> dict[str, Any]:
    """When, where and with which code a bench record was measured."""
    described = describe()
    return {
        "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "machine": f"{described.machine.node} {described.machine.machine} {described.machine.processor}".strip(),
        "python": described.machine.python,
        "versions": described.code,
        "commit": described.revision.label(),
    }
