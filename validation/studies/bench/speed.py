"""Workflow speed sub-studies: the cost of verification, the Campbell diagram, a sweep's throughput, the short ramp, a large sweep."""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from validation.pipeline.plan import plan
from validation.pipeline.execution import Execution, close_workers, local_cluster
from validation.pipeline.runner import Runner
from validation.pipeline.scene import Scene, load_scene
from validation.pipeline.sweep import SweepSpec, parse_sweep
from validation.studies import campbell
from validation.pipeline.configuration import Configuration
from validation.studies.bench.records import (
    CampbellSpeed, LargeSweep, ShortRamp, Throughput, ThroughputRun, VerificationCost,
)
from validation.studies.bench.study import Study, clear_model_caches, timed
from validation.studies.sweep import run_sweep

#: Campbell diagram of the four models at 25 rates (issue 11), s of wall time; the target is
#: kept on those four.
CAMPBELL_TARGET_S = 30.0
CAMPBELL_MODELS = ("rsm", "rsm-stiffened", "chain", "ancf")
#: Issue 19: the short ramp's linear run, s of solve time. Issue 37: a 1000-point linear sweep,
#: verified, s of wall time of the whole ``sweep`` command; the speedup of a sweep on 2 local
#: processes over 1 (its points are independent).
SHORT_RAMP_TARGET_S = 0.1
LARGE_SWEEP_TARGET_S = 15.0
SWEEP_SPEEDUP_TARGET = 1.9
SHORT_RAMP_MODEL = "rsm-stiffened"
SHORT_RAMP_TIME, SHORT_RAMP_END_TIME = 0.65, 20.0


def verification_cost(scene: Scene, study: Study, log) -> dict[str, VerificationCost]:
    """Solve time of each model's default run on ``scene`` and of its verification companions
    (its ``plan.Plan``), medians of ``study.repeats`` runs, side by side."""
    out = {}
    for model in ("rsm", "chain", "ancf"):
        planned = plan(scene, model)
        config, companions = planned.configuration, planned.companions
        _, run_timing = timed(scene, config, study.repeats)
        total = float(sum(timed(scene, part, study.repeats)[1].solve_time_s for part in companions))
        walls = _verified_wall(scene, model, study) if study.verification_wall else {}
        out[model] = VerificationCost(configuration=config.label(), solve_time_s=run_timing.solve_time_s,
                                      companions=tuple(part.label() for part in companions),
                                      companion_solve_time_s=total, ratio=total / run_timing.solve_time_s, **walls)
        log(f"verification {scene.name:10s} {config.label():28s} run {run_timing.solve_time_s:.3f} s, "
            f"companions {total:.3f} s ({total / run_timing.solve_time_s:.2f} of the run)"
            + (f"; wall verified {walls['verified_wall_time_s']:.2f} s against {walls['unverified_wall_time_s']:.2f} s"
               if walls else ""))
    return out


def _verified_wall(scene: Scene, model: str, study: Study) -> dict[str, float]:
    """Median wall times (s) of ``model``'s run on ``scene`` through ``Runner.scenes`` on 2 local
    processes (worker start-up included, as the ``run`` command pays it), verified and not,
    each from an empty store."""
    walls = {}
    for verify in (True, False):
        case = replace(scene, run=replace(scene.run, verify=verify))
        times = []
        for _ in range(study.repeats):
            close_workers()
            with tempfile.TemporaryDirectory() as folder:
                start = time.perf_counter()
                Runner.open(folder, execution=Execution(workers=2)).scenes([case], [model])
                times.append(time.perf_counter() - start)
        walls[verify] = statistics.median(times)
    return {"verified_wall_time_s": walls[True], "unverified_wall_time_s": walls[False],
            "wall_ratio": (walls[True] - walls[False]) / walls[False]}


def short_ramp_scene(end_time: float = SHORT_RAMP_END_TIME) -> Scene:
    """Issue 19's probe: the paper's beam (m_T = 0) spun up to 2 rad/s in ``SHORT_RAMP_TIME``
    (a third of its first period), ``end_time`` s simulated, ``SHORT_RAMP_MODEL`` run."""
    base = load_scene("fig4-wf2")
    return replace(base, name="short-ramp", description="fig4-wf2's beam spun up in 0.65 s",
                   hub=replace(base.hub, ramp_time=SHORT_RAMP_TIME),
                   run=replace(base.run, end_time=end_time, models=(SHORT_RAMP_MODEL,)))


def short_ramp(study: Study, log) -> ShortRamp:
    """``SHORT_RAMP_MODEL``'s default run on ``short_ramp_scene`` (median of ``study.repeats``)
    against the paper's RK4 on it (one run), in this process."""
    scene = short_ramp_scene(study.short_ramp_end_time or SHORT_RAMP_END_TIME)
    result, timing = timed(scene, Configuration(SHORT_RAMP_MODEL), study.repeats)
    rk4, rk4_timing = timed(scene, Configuration(SHORT_RAMP_MODEL, method="rk4"), 1)
    difference = max(float(np.abs(getattr(result, out) - getattr(rk4, out)).max() / np.abs(getattr(rk4, out)).max())
                     for out in ("tip_transverse", "tip_axial"))
    log(f"short ramp {SHORT_RAMP_MODEL} {timing.solve_time_s:.3f} s ({result.steps} steps) against RK4 "
        f"{rk4_timing.solve_time_s:.1f} s ({rk4.steps} steps), difference {difference:.1e}")
    return ShortRamp(scene=scene.name, end_time=scene.run.end_time, configuration=SHORT_RAMP_MODEL,
                     solve_time_s=timing.solve_time_s, steps=result.steps, rk4_solve_time_s=rk4_timing.solve_time_s,
                     rk4_steps=rk4.steps, difference_to_rk4=difference, target_s=SHORT_RAMP_TARGET_S,
                     met=timing.solve_time_s < SHORT_RAMP_TARGET_S)


def large_sweep(study: Study, log) -> LargeSweep:
    """Wall time of the whole ``sweep`` command (a process of its own: start, spec, runs, store,
    sweep.csv and maps) of rsm over ``study.large_sweep_rates`` hub rates (0.05 to 2 rad/s) x
    ``study.large_sweep_tip_masses`` tip masses (0 to 0.24 kg) on fig4-wf2, verified (the
    default), on 2 local processes from an empty store (one sweep: it is long)."""
    data = load_scene("fig4-wf2").to_dict() | {"name": "large-sweep"}
    data["run"] = data["run"] | {"models": ["rsm"]}
    data["sweep"] = {"hub.final_rate": [float(x) for x in np.linspace(0.05, 2.0, study.large_sweep_rates)],
                     "beam.tip_mass": [float(x) for x in np.linspace(0.0, 0.24, study.large_sweep_tip_masses)]}
    points = len(parse_sweep(data, "bench large sweep").points)  # checked here: a bad spec is no slow command
    with tempfile.TemporaryDirectory() as folder:
        spec = Path(folder) / "large-sweep.toml"
        spec.write_text(_toml(data), encoding="utf-8")
        command = [sys.executable, "-m", "validation", "sweep", str(spec), "--workers", "2",
                   "--store", str(Path(folder) / "store"), "--out", str(Path(folder) / "out")]
        root = str(Path(__file__).resolve().parents[3])  # the project, also when it is not installed
        env = os.environ | {"PYTHONPATH": os.pathsep.join(filter(None, (root, os.environ.get("PYTHONPATH"))))}
        start = time.perf_counter()
        done = subprocess.run(command, capture_output=True, text=True, env=env)
        wall = time.perf_counter() - start
    if done.returncode != 0:
        raise RuntimeError(f"bench large sweep: the sweep command exited {done.returncode}: "
                           f"{done.stderr.strip().splitlines()[-1:] or done.stdout}")
    log(f"large sweep {points} points of rsm, verified, the whole command: {wall:.1f} s "
        f"(target {LARGE_SWEEP_TARGET_S:g} s)")
    return LargeSweep(scene="fig4-wf2", model="rsm", points=points, end_time=float(data["run"]["end_time"]), workers=2,
                      wall_time_s=wall, points_per_s=points / wall, target_s=LARGE_SWEEP_TARGET_S,
                      met=wall <= LARGE_SWEEP_TARGET_S, verified=True, command="python -m validation sweep --workers 2")


def _toml(data: dict) -> str:
    """A scene or sweep spec of ``Scene.to_dict``'s shape (top-level values, then tables of
    numbers, text, booleans and their lists; None left out) as TOML: JSON spells those alike."""
    lines = [f"{json.dumps(key)} = {json.dumps(value)}" for key, value in data.items()
             if value is not None and not isinstance(value, dict)]
    for table, values in data.items():
        if isinstance(values, dict):
            lines += [f"[{table}]"] + [f"{json.dumps(key)} = {json.dumps(value)}" for key, value in values.items()
                                       if value is not None]
    return "\n".join(lines) + "\n"


def campbell_speed(study: Study, log, execution: Execution | None = None) -> CampbellSpeed:
    """Wall time (s) of the Campbell diagram of ``CAMPBELL_MODELS`` at ``study.campbell_rates`` rates
    and 3 modes on fig4-wf2, from an empty store, run where ``execution`` says."""
    scene = load_scene("fig4-wf2")
    rates = campbell.default_rates(scene, study.campbell_rates)
    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        points = campbell.campbell(scene, rates, CAMPBELL_MODELS, 3, runner=Runner.open(folder, execution=execution))
        wall = time.perf_counter() - start
    found = sum(p.frequency is not None for p in points if p.model not in campbell.REFERENCES)
    log(f"campbell {len(CAMPBELL_MODELS)} models x {rates.size} rates x 3 modes: {wall:.1f} s")
    return CampbellSpeed(models=CAMPBELL_MODELS, rates=int(rates.size), modes=3, wall_time_s=wall,
                         frequencies=found, target_s=CAMPBELL_TARGET_S, met=wall < CAMPBELL_TARGET_S)


def throughput_spec(study: Study) -> SweepSpec:
    """The throughput sweep: hub rate x tip mass on a window of ``fig4-wf2``, rsm and chain, no
    verification (the runs themselves are measured)."""
    data = load_scene("fig4-wf2").to_dict() | {"name": "throughput"}
    data["run"] = data["run"] | {"end_time": study.throughput_end_time, "output_step": None,
                                 "models": ["rsm", "chain"], "verify": False}
    data["sweep"] = {"hub.final_rate": list(study.throughput_rates), "beam.tip_mass": list(study.throughput_tip_masses)}
    return parse_sweep(data, "bench throughput sweep")


#: How the throughput sweep is run: local processes (1 is this process) and a local 2-worker Dask cluster.
THROUGHPUT_LOCAL = (("local, 1 process", 1), ("local, 2 processes", 2))
THROUGHPUT_DASK = ("Dask, 2 workers", 2)


def _sweep_times(spec: SweepSpec, name: str, execution: Execution, study: Study, log) -> ThroughputRun:
    """Wall times of ``study.repeats`` whole sweeps of ``spec`` on ``execution``, each from an empty store."""
    points = len(spec.points)
    times = []
    for _ in range(study.repeats):
        clear_model_caches()  # the in-process runs pay their builds like fresh workers do
        close_workers()  # and each sweep starts its workers, as a sweep command does
        with tempfile.TemporaryDirectory() as folder:
            start = time.perf_counter()
            runs = run_sweep(spec, Runner.open(folder, execution=execution))
            times.append(time.perf_counter() - start)
        failed = [run.result.message for point in runs for run in point.values() if run.result.status == "failed"]
        if failed:
            raise RuntimeError(f"bench throughput: {name}: {len(failed)} runs failed ({failed[0]})")
    wall = statistics.median(times)
    log(f"throughput {name:20s} {points} points in {wall:7.2f} s: {points / wall:6.2f} points/s")
    return ThroughputRun(wall_times_s=tuple(times), wall_time_s=wall, points_per_s=points / wall)


def throughput(study: Study, log) -> Throughput:
    """Points per second of ``throughput_spec`` on 1 and 2 local processes and on a local
    2-worker Dask cluster: median wall time of ``study.repeats`` whole sweeps, each from an
    empty store (client checks, runs, results sent back and stored). A local run starts its
    worker processes (spawn, imports) inside the time, as the ``sweep`` command does; the Dask
    cluster is started and its workers warmed up (one untimed sweep) before."""
    spec = throughput_spec(study)
    points = len(spec.points)
    out = {name: _sweep_times(spec, name, Execution(workers=workers), study, log) for name, workers in THROUGHPUT_LOCAL}
    name, workers = THROUGHPUT_DASK
    with local_cluster(workers) as cluster:
        dask = Execution(scheduler=cluster.scheduler_address)
        with tempfile.TemporaryDirectory() as folder:
            run_sweep(spec, Runner.open(folder, execution=dask))  # warm-up: the workers import the project
        out[name] = _sweep_times(spec, name, dask, study, log)
    one, two, remote = (out[n].wall_time_s for n in ("local, 1 process", "local, 2 processes", name))
    log(f"throughput: 2 local processes {one / two:.2f} times one (target {SWEEP_SPEEDUP_TARGET:g})")
    return Throughput(points=points, runs_per_point=2, end_time=study.throughput_end_time,
                      sweep={k: tuple(v) for k, v in spec.to_dict()["sweep"].items()}, repeats=study.repeats,
                      configurations=out,
                      scaling_efficiency=(one / two) / 2, dask_overhead_per_point_s=(remote - two) / points,
                      speedup=one / two, speedup_target=SWEEP_SPEEDUP_TARGET, met=one / two >= SWEEP_SPEEDUP_TARGET)
