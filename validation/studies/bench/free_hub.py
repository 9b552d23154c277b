"""Issue 37's free-hub target: a torque-driven linear run against the same beam's prescribed spin-up, side by side."""

from __future__ import annotations

import statistics

from models.hub_torque import TorqueHub
from validation.pipeline.configuration import Configuration, resolved, simulate_configuration
from validation.pipeline.scene import Scene, load_scene, parse_scene
from validation.pipeline.verification import verify
from validation.studies.bench.records import FreeHubTarget
from validation.studies.bench.study import Study, timed

#: The torque-driven run at most this many times the prescribed one's solve time.
FREE_HUB_TARGET = 5.0
FREE_HUB_MODEL = "rsm"
#: ``TorqueHub.constant`` of the issue: J_hub (kg m^2), tau (N m), t_tau (s); and its window (s).
FREE_HUB_TORQUE = (20.0, 8.2, 15.0)
FREE_HUB_END_TIME = 30.0


def free_hub_scenes(end_time: float = FREE_HUB_END_TIME) -> tuple[Scene, Scene]:
    """(torque-driven, prescribed) scenes of fig4-wf2's beam (n = 20, m_T = 0), ``end_time`` s,
    each at its default output step: the hub of ``FREE_HUB_TORQUE``, and the spin-up (eq. 45)
    to the rate the rigid body reaches when the torque ends, in the torque's time."""
    data = load_scene("fig4-wf2").to_dict()
    data["run"] = data["run"] | {"end_time": end_time, "output_step": None, "models": [FREE_HUB_MODEL]}
    inertia, torque, torque_time = FREE_HUB_TORQUE
    torque_scene = parse_scene(data | {
        "name": "bench-free-hub", "description": "fig4-wf2's beam on a torque-driven hub",
        "hub": {"drive": "torque", "inertia": inertia, "torque": torque, "torque_time": torque_time}})
    rate = float(TorqueHub.constant(inertia, torque, torque_time).rigid_motion(torque_scene.beam)
                 .angular_velocity(torque_time))
    prescribed = parse_scene(data | {
        "name": "bench-free-hub-prescribed", "description": "the same beam spun up to the rigid body's rate",
        "hub": {"profile": "spin-up", "final_rate": rate, "ramp_time": torque_time}})
    return torque_scene, prescribed


def free_hub(study: Study, log) -> FreeHubTarget:
    """``FREE_HUB_MODEL``'s default run on the torque-driven scene and on the prescribed one
    (``free_hub_scenes``, the study's window where it has one), alternately ``study.repeats``
    times (model caches cleared before each run), medians of the solve times; then the
    torque-driven run's verification (its companions, in this process). Met: the ratio at most
    ``FREE_HUB_TARGET`` and the integrator's own estimate (the step's) within the scene's bound;
    n is the scene's 20, the paper's, whose estimate the record keeps beside it."""
    torque_scene, prescribed = free_hub_scenes(study.end_time or FREE_HUB_END_TIME)
    config = Configuration(FREE_HUB_MODEL)
    torque_runs, prescribed_runs = [], []
    for _ in range(study.repeats):
        torque_runs.append(timed(torque_scene, config, 1))
        prescribed_runs.append(timed(prescribed, config, 1))
    result, other = torque_runs[-1][0], prescribed_runs[-1][0]
    times = tuple(timing.solve_time_s for _, timing in torque_runs)
    other_times = tuple(timing.solve_time_s for _, timing in prescribed_runs)
    ratio = statistics.median(times) / statistics.median(other_times)
    run = resolved(config, torque_scene)
    check = verify(run, result, lambda c: simulate_configuration(torque_scene, c), torque_scene.outputs,
                   torque_scene.run.verify_bound)
    estimate = max(check.estimated_error.values())
    step = max(check.by_knob.get("step", {"": float("inf")}).values())
    bound = torque_scene.run.verify_bound
    log(f"free hub {FREE_HUB_MODEL} torque-driven {statistics.median(times):.3f} s ({result.steps} steps) against "
        f"prescribed {statistics.median(other_times):.3f} s ({other.steps} steps): {ratio:.1f} times; "
        f"estimated error of the step {step:.2g}, of every knob {estimate:.2g} "
        f"({'verified' if check.verified else 'not verified'})")
    inertia, torque, torque_time = FREE_HUB_TORQUE
    return FreeHubTarget(
        model=FREE_HUB_MODEL, hub=f"TorqueHub.constant({inertia:g}, {torque:g}, {torque_time:g})",
        prescribed=f"SpinUp({prescribed.hub.final_rate:.4g}, {torque_time:g})", end_time=torque_scene.run.end_time,
        solve_time_s=statistics.median(times), prescribed_solve_time_s=statistics.median(other_times),
        solve_times_s=times, prescribed_solve_times_s=other_times, steps=result.steps, prescribed_steps=other.steps,
        step_error=step if step < float("inf") else None, estimated_error=estimate if estimate < float("inf") else None,
        verified=check.verified, ratio=ratio, target=FREE_HUB_TARGET,
        met=result.status == "ok" and ratio <= FREE_HUB_TARGET and step <= bound)

