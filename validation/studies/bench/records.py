"""The bench's typed records (one per sub-study, ``BenchRecord`` for the whole bench) and their JSON form."""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass, field, fields, replace
from typing import Any

from models import FFRF_MODELS, LINEAR_MODELS
from validation.pipeline.configuration import Configuration

#: Knobs of a configuration a bench row spells out, in the order of bench.json and bench.csv.
ROW_KNOBS = ("segments", "elements", "step", "method", "rtol", "modes")


def _field(record: type | None = None, shape: str = "one", optional: bool = False):
    """A field read as ``record`` values (``shape``: one, a tuple or a dict of them; None: plain
    JSON); ``optional``: absent from older bench.json files, left out of the JSON when None."""
    metadata = {"record": record, "shape": shape, "optional": optional}
    return field(default=None, metadata=metadata) if optional else field(metadata=metadata)


def _plain(value: Any) -> Any:
    """JSON-ready form of a field value: records by their ``to_json``, tuples as lists."""
    if hasattr(value, "to_json"):
        return value.to_json()
    if isinstance(value, (tuple, list)):
        return [_plain(item) for item in value]
    if isinstance(value, dict):
        return {key: _plain(item) for key, item in value.items()}
    return value


def _frozen(value: Any) -> Any:
    """JSON lists as tuples, so a read record is as immutable as a measured one."""
    if isinstance(value, list):
        return tuple(_frozen(item) for item in value)
    if isinstance(value, dict):
        return {key: _frozen(item) for key, item in value.items()}
    return value


class _Record:
    """``to_json`` / ``from_json`` of a frozen dataclass whose fields are its JSON keys, in order."""

    def to_json(self) -> dict[str, Any]:
        """The JSON object of this record (the keys bench.json has)."""
        return {f.name: _plain(getattr(self, f.name)) for f in fields(self)
                if not (f.metadata.get("optional") and getattr(self, f.name) is None)}

    @classmethod
    def from_json(cls, data: dict[str, Any]):
        """The record of the JSON object ``data``; ValueError naming a missing or unknown key."""
        if not isinstance(data, dict):
            raise ValueError(f"{cls.__name__}: not a JSON object: {data!r:.60}")
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - names)
        if unknown:
            raise ValueError(f"{cls.__name__}: unknown key {unknown[0]!r}")
        values = {}
        for f in fields(cls):
            if f.name not in data:
                if f.metadata.get("optional"):
                    continue
                raise ValueError(f"{cls.__name__}: no {f.name!r}")
            values[f.name] = _read(f.metadata, data[f.name])
        return cls(**values)


def _read(metadata, value: Any) -> Any:
    record = metadata.get("record")
    if record is None or value is None:
        return _frozen(value)
    if metadata["shape"] == "tuple":
        return tuple(record.from_json(item) for item in value)
    if metadata["shape"] == "dict":
        return {key: record.from_json(item) for key, item in value.items()}
    return record.from_json(value)


def series_name(config: Configuration) -> str:
    """The line a point belongs to in the work-precision diagram (one per model and method)."""
    if config.model in LINEAR_MODELS:
        if config.method == "rk4":
            return f"{config.model} RK4 (paper)"
        if config.method == "exact":
            return f"{config.model} exact phases, collocation ramp"
        return f"{config.model} Radau, {config.modes} modes" if config.modes else f"{config.model} Radau, full"
    if config.model == "chain":
        return f"chain n={config.segments}"
    if config.model in FFRF_MODELS:
        return f"{config.model} {config.modes} modes"
    return f"{config.model} {config.elements} elements"


@dataclass(frozen=True, kw_only=True)
class BenchRow:
    """One timed point of the work-precision sweep.

    Attributes
    ----------
    scene : str
    configuration : Configuration
        The point's model and knobs (its label and its series follow from it).
    status : str
    steps : int
    solve_time_s, build_time_s : float
        Medians over the repeats, s.
    solve_times_s : tuple of float
        Every repeat's solve time, s.
    error_transverse, error_axial : float or None
        Max over time of |y - y_ref| / max |y_ref| for eta_B and xi_B - xi_B(0); None: not measurable.
    """

    scene: str
    configuration: Configuration
    status: str
    steps: int
    solve_time_s: float
    build_time_s: float
    solve_times_s: tuple[float, ...]
    error_transverse: float | None
    error_axial: float | None

    @property
    def model(self) -> str:
        return self.configuration.model

    @property
    def label(self) -> str:
        return self.configuration.label()

    @property
    def series(self) -> str:
        return series_name(self.configuration)

    @property
    def worst_error(self) -> float:
        """The larger of the two errors; infinity when one is not measurable."""
        values = (self.error_transverse, self.error_axial)
        return math.inf if None in values else max(values)

    def to_json(self) -> dict[str, Any]:
        """The row as in bench.json (model, series, label and each knob spelled out)."""
        knobs = self.configuration.knobs()
        return {"scene": self.scene, "model": self.model, "series": self.series, "label": self.label,
                **{k: knobs.get(k) for k in ROW_KNOBS}, "status": self.status, "steps": self.steps,
                "solve_time_s": self.solve_time_s, "build_time_s": self.build_time_s,
                "solve_times_s": list(self.solve_times_s), "error_transverse": self.error_transverse,
                "error_axial": self.error_axial}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> BenchRow:
        """The row of a bench.json row; ValueError if its label or series is not that of its knobs."""
        config = Configuration(data["model"], **{k: data[k] for k in ROW_KNOBS if data[k] is not None})
        row = cls(scene=data["scene"], configuration=config, status=data["status"], steps=data["steps"],
                  solve_time_s=data["solve_time_s"], build_time_s=data["build_time_s"],
                  solve_times_s=tuple(data["solve_times_s"]), error_transverse=data["error_transverse"],
                  error_axial=data["error_axial"])
        for key in ("label", "series"):
            if data[key] != getattr(row, key):
                raise ValueError(f"BenchRow: {key} = {data[key]!r} is not that of its knobs ({getattr(row, key)!r})")
        return row


def _exponent(value: float) -> str:
    """``1e-3`` for 0.001: the spelling of a bound in a target's name."""
    mantissa, exponent = f"{value:.0e}".split("e")
    return f"{mantissa}e{int(exponent)}"


@dataclass(frozen=True, kw_only=True)
class SpeedupTarget(_Record):
    """The linear model's target: its fastest point within ``error_bound`` (both outputs; any
    method but the paper's RK4) at least ``target`` times faster than the paper's RK4 in the
    same bench (times in s; ``rk4_error``: RK4's own); ``fastest`` None: no point meets the bound."""

    error_bound: float
    fastest: str | None
    solve_time_s: float | None
    rk4_solve_time_s: float
    rk4_error: float
    ratio: float | None
    target: float
    met: bool

    @property
    def name(self) -> str:
        return "rsm_speedup_over_rk4"


@dataclass(frozen=True, kw_only=True)
class SolveTimeTarget(_Record):
    """A nonlinear model's target: its fastest point within ``error_bound`` solves in under
    ``target_s`` seconds; ``fastest`` None: no point meets the bound."""

    model: str
    error_bound: float
    target_s: float
    fastest: str | None
    solve_time_s: float | None
    met: bool

    @property
    def name(self) -> str:
        return f"{self.model}_solve_time_at_{_exponent(self.error_bound)}"

    def to_json(self) -> dict[str, Any]:
        """The target as in bench.json (its model is in its name)."""
        return {k: v for k, v in super().to_json().items() if k != "model"}


@dataclass(frozen=True, kw_only=True)
class RatioTarget(_Record):
    """A model's fastest point within ``error_bound`` against ``other``'s, both measured in the
    same bench: ``ratio`` = other's solve time over the model's, at least ``target``; a
    ``fastest`` None: that model has no point within the bound."""

    model: str
    other: str
    error_bound: float
    fastest: str | None
    solve_time_s: float | None
    other_fastest: str | None
    other_solve_time_s: float | None
    ratio: float | None
    target: float
    met: bool

    @property
    def name(self) -> str:
        return f"{self.model}_against_{self.other}_at_{_exponent(self.error_bound)}"


@dataclass(frozen=True, kw_only=True)
class FreeHubTarget(_Record):
    """Issue 37: ``model``'s default run of ``end_time`` s on the torque-driven hub ``hub`` against
    its default run on the same beam's prescribed spin-up ``prescribed`` (the rigid body's final
    rate, reached in the torque's time), solve times side by side in one process (medians, s);
    ``ratio`` = the torque-driven run's over the prescribed one's, at most ``target``, with the
    torque-driven run's own estimate within its bound: ``step_error``, its integrator's (the
    collocation step's knob), and ``estimated_error``, every knob's (n too, the scene's); worst
    output, relative to its peak, None where there is none; ``verified``: the whole estimate."""

    model: str
    hub: str
    prescribed: str
    end_time: float
    solve_time_s: float
    prescribed_solve_time_s: float
    solve_times_s: tuple[float, ...]
    prescribed_solve_times_s: tuple[float, ...]
    steps: int
    prescribed_steps: int
    step_error: float | None
    estimated_error: float | None
    verified: bool
    ratio: float
    target: float
    met: bool

    @property
    def name(self) -> str:
        return f"{self.model}_torque_within_{self.target:g}x_prescribed"


Target = SpeedupTarget | SolveTimeTarget | RatioTarget | FreeHubTarget


def targets_to_json(targets: tuple[Target, ...]) -> dict[str, Any]:
    """bench.json's ``targets``: each target's JSON under its name."""
    return {target.name: target.to_json() for target in targets}


def targets_from_json(data: dict[str, Any]) -> tuple[Target, ...]:
    """The targets of bench.json's ``targets``; ValueError for a name that is not a target's."""
    out = []
    for name, value in data.items():
        if name == "rsm_speedup_over_rk4":
            target = SpeedupTarget.from_json(value)
        elif "_torque_within_" in name:
            target = FreeHubTarget.from_json(value)
        elif "_against_" in name:
            target = RatioTarget.from_json(value)
        else:
            target = SolveTimeTarget.from_json(value | {"model": name.partition("_solve_time_at_")[0]})
        if target.name != name:
            raise ValueError(f"targets: {name!r} is not a target of this suite (its bound gives {target.name!r})")
        out.append(target)
    return tuple(out)


@dataclass(frozen=True, kw_only=True)
class SceneInfo(_Record):
    """A bench scene's window and physics: end time (s), tip mass (kg), w_f (rad/s), t_f (s)."""

    end_time: float
    tip_mass: float
    final_rate: float
    ramp_time: float


@dataclass(frozen=True, kw_only=True)
class LinearReference(_Record):
    """A linear reference (Radau at a tight tolerance) and, when RK4 is swept, its distance to
    the paper's RK4 (``transverse``, ``axial``: relative to the peak)."""

    configuration: str
    status: str
    distance_to_rk4: dict[str, float | None] | None = _field(optional=True)


@dataclass(frozen=True, kw_only=True)
class NonlinearReference(_Record):
    """ANCF refined in step, then elements: the configurations tried, the last change of each
    knob (relative to the peak), their sum as the estimated error, whether each change fell
    below the reference change, and the chain at large n as a cross-check."""

    configuration: str
    status: str
    refinements: tuple[str, ...]
    last_change_by_knob: dict[str, float | None]
    estimated_error: float | None
    met: bool
    chain_check: str
    chain_check_difference: dict[str, float | None]


@dataclass(frozen=True, kw_only=True)
class StiffenedReference(_Record):
    """rsm-stiffened's own reference and its distance to the nonlinear one (its model error)."""

    configuration: str
    status: str
    distance_to_nonlinear: dict[str, float | None]


@dataclass(frozen=True, kw_only=True)
class SceneReferences(_Record):
    """The references of one bench scene."""

    linear: LinearReference = _field(LinearReference)
    nonlinear: NonlinearReference = _field(NonlinearReference)
    stiffened: StiffenedReference | None = _field(StiffenedReference, optional=True)
    #: The formulations judged against a fine run of their own: model -> its configuration.
    own: dict[str, str] | None = _field(optional=True)


@dataclass(frozen=True, kw_only=True)
class VerificationCost(_Record):
    """A default run's solve time and its verification companions' (s), side by side; and the
    wall time (s) of the run verified, its levels side by side on 2 local processes, against
    the run alone, each from an empty store (``wall_ratio``: the verification's share)."""

    configuration: str
    solve_time_s: float
    companions: tuple[str, ...]
    companion_solve_time_s: float
    ratio: float
    verified_wall_time_s: float | None = _field(optional=True)
    unverified_wall_time_s: float | None = _field(optional=True)
    wall_ratio: float | None = _field(optional=True)


@dataclass(frozen=True, kw_only=True)
class ShortRamp(_Record):
    """A linear model's default run on the short ramp (``scene``), its solve time (median, s),
    steps, and the paper's RK4 on it in the same bench (s) with the largest difference between
    the two relative to the peak (both outputs); met: solve time under ``target_s``."""

    scene: str
    end_time: float
    configuration: str
    solve_time_s: float
    steps: int
    rk4_solve_time_s: float
    rk4_steps: int
    difference_to_rk4: float
    target_s: float
    met: bool


@dataclass(frozen=True, kw_only=True)
class LargeSweep(_Record):
    """The wall time (s) of a sweep of the linear model over hub rate x tip mass (``points``
    points, from an empty store, ``workers`` local processes) against ``target_s``; ``verified``:
    every run with its error estimate (the default; an older bench.json timed it without), and
    ``command``: timed as the whole ``sweep`` command (None: the sweep inside the bench)."""

    scene: str
    model: str
    points: int
    end_time: float
    workers: int
    wall_time_s: float
    points_per_s: float
    target_s: float
    met: bool
    verified: bool | None = _field(optional=True)
    command: str | None = _field(optional=True)


@dataclass(frozen=True, kw_only=True)
class CampbellSpeed(_Record):
    """Wall time (s) of a Campbell diagram from an empty store against ``target_s``."""

    models: tuple[str, ...]
    rates: int
    modes: int
    wall_time_s: float
    frequencies: int
    target_s: float
    met: bool


@dataclass(frozen=True, kw_only=True)
class ScalingRow(_Record):
    """One point of a scaling series; a point not run (status ``not run``, ``over budget``) has no times."""

    series: str
    model: str
    count: int
    status: str
    steps: int | None = _field(optional=True)
    solve_time_s: float | None = _field(optional=True)
    build_time_s: float | None = _field(optional=True)


@dataclass(frozen=True, kw_only=True)
class ScalingSlope(_Record):
    """Log-log slopes of a series' solve time against n: all points, the last four, build plus solve."""

    all: float
    last_four: float
    build_and_solve: float
    largest_count: int


@dataclass(frozen=True, kw_only=True)
class Scaling(_Record):
    """The scaling study: its window (s), its points and each series' slopes."""

    end_time: float
    rows: tuple[ScalingRow, ...] = _field(ScalingRow, "tuple")
    slopes: dict[str, ScalingSlope] = _field(ScalingSlope, "dict")


@dataclass(frozen=True, kw_only=True)
class ThroughputRun(_Record):
    """Wall times (s) of whole sweeps on one execution, their median and points per second."""

    wall_times_s: tuple[float, ...]
    wall_time_s: float
    points_per_s: float


@dataclass(frozen=True, kw_only=True)
class Throughput(_Record):
    """A sweep's throughput per execution, the scaling efficiency and Dask's overhead per point (s);
    ``speedup``: 1 local process's wall time over 2 processes', against ``speedup_target`` (``met``;
    absent from an older bench.json)."""

    points: int
    runs_per_point: int
    end_time: float
    sweep: dict[str, tuple[float, ...]]
    repeats: int
    configurations: dict[str, ThroughputRun] = _field(ThroughputRun, "dict")
    scaling_efficiency: float
    dask_overhead_per_point_s: float
    speedup: float | None = _field(optional=True)
    speedup_target: float | None = _field(optional=True)
    met: bool | None = _field(optional=True)


@dataclass(frozen=True, kw_only=True)
class CalibrationPoint(_Record):
    """Short runs of one model at one size: unknowns, steps and each repeat's solve time (s)."""

    model: str
    configuration: str
    unknowns: int
    steps: int
    solve_times_s: tuple[float, ...]

    @property
    def seconds_per_step(self) -> float:
        """Median solve time over the steps, s."""
        return statistics.median(self.solve_times_s) / self.steps


def fit(points: tuple[CalibrationPoint, ...]) -> tuple[dict[str, float], dict[str, float]]:
    """Seconds per step = fixed + per unknown x unknowns, least squares per model over ``points``,
    neither part negative (on a shared machine the noise can tilt a line a model barely has).

    Returns
    -------
    fixed, per_unknown : dict
        By model, s and s per unknown.
    """
    fixed, per_unknown = {}, {}
    for model in dict.fromkeys(p.model for p in points):
        mine = [p for p in points if p.model == model]
        fixed[model], per_unknown[model] = _line(tuple(float(p.unknowns) for p in mine),
                                                 tuple(p.seconds_per_step for p in mine))
    return fixed, per_unknown


def _line(x: tuple[float, ...], y: tuple[float, ...]) -> tuple[float, float]:
    """(intercept, slope) of the least-squares line through (x, y), neither negative: the
    non-negative least squares of two unknowns in closed form, in Python floats, so that the
    same timings give the same bits on every machine (bench.json is read back and compared)."""
    n, mean_x, mean_y = len(x), sum(x) / len(x), sum(y) / len(y)
    spread = sum((a - mean_x) ** 2 for a in x)
    if n > 1 and spread > 0:
        slope = sum((a - mean_x) * (b - mean_y) for a, b in zip(x, y)) / spread
        if slope >= 0.0 and mean_y - slope * mean_x >= 0.0:
            return mean_y - slope * mean_x, slope
    # the minimum is on a face: a constant, or a line through the origin (whichever fits better)
    squares = sum(a * a for a in x)
    candidates = [(max(mean_y, 0.0), 0.0), (0.0, max(sum(a * b for a, b in zip(x, y)) / squares, 0.0) if squares else 0.0)]
    return min(candidates, key=lambda c: sum((c[0] + c[1] * a - b) ** 2 for a, b in zip(x, y)))


@dataclass(frozen=True, kw_only=True)
class CalibrationRecord(_Record):
    """The calibration of ``validation.pipeline.cost``: short runs of each model at two sizes on
    ``scene`` (``end_time`` s), medians of ``repeats``; its JSON adds the fitted seconds per step
    (``seconds_per_step``, ``seconds_per_step_unknown``), which cost.py reads."""

    scene: str
    end_time: float
    repeats: int
    points: tuple[CalibrationPoint, ...] = _field(CalibrationPoint, "tuple")
    provenance: dict[str, Any]

    def to_json(self) -> dict[str, Any]:
        """calibration.json: the fit first (what cost.py reads), then the timings it came from."""
        fixed, per_unknown = fit(self.points)
        return {"seconds_per_step": fixed, "seconds_per_step_unknown": per_unknown} | super().to_json()

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> CalibrationRecord:
        """The record of a calibration.json; ValueError if its fit is not that of its timings."""
        stored = {key: data.get(key) for key in ("seconds_per_step", "seconds_per_step_unknown")}
        record = super().from_json({k: v for k, v in data.items() if k not in stored})
        for (key, value), fitted in zip(stored.items(), fit(record.points)):
            if value is None or set(value) != set(fitted) or not all(
                    math.isclose(value[m], fitted[m], rel_tol=1e-9) for m in fitted):
                raise ValueError(f"calibration: {key} = {value!r} is not the fit of its points ({fitted!r})")
        return record


@dataclass(frozen=True, kw_only=True)
class BenchRecord(_Record):
    """The whole bench (bench.json). ``reference_change``: the nonlinear references' stopping
    change, relative to the peak (the linear references' tolerance is in their configurations;
    the targets carry their bounds). What an older bench.json lacks (verification, Campbell,
    throughput, reference change, calibration) is None."""

    quick: bool
    repeats: int
    reference_change: float | None = _field(optional=True)
    scenes: dict[str, SceneInfo] = _field(SceneInfo, "dict")
    references: dict[str, SceneReferences] = _field(SceneReferences, "dict")
    rows: tuple[BenchRow, ...] = _field(BenchRow, "tuple")
    pareto_transverse: dict[str, dict[str, tuple[str, ...]]]
    targets: tuple[Target, ...]
    verification: dict[str, VerificationCost] | None = _field(VerificationCost, "dict", optional=True)
    campbell: CampbellSpeed | None = _field(CampbellSpeed, optional=True)
    scaling: Scaling = _field(Scaling)
    throughput: Throughput | None = _field(Throughput, optional=True)
    calibration: CalibrationRecord | None = _field(CalibrationRecord, optional=True)
    short_ramp: ShortRamp | None = _field(ShortRamp, optional=True)
    large_sweep: LargeSweep | None = _field(LargeSweep, optional=True)
    provenance: dict[str, Any]

    def to_json(self) -> dict[str, Any]:
        """bench.json's object."""
        data = super().to_json()
        data["targets"] = targets_to_json(self.targets)  # keyed by name, in place
        return data

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> BenchRecord:
        """The record of a bench.json; ValueError naming what does not fit."""
        if not isinstance(data, dict) or "targets" not in data:
            raise ValueError("BenchRecord: no 'targets'")
        record = super().from_json({k: v for k, v in data.items() if k != "targets"} | {"targets": []})
        return replace(record, targets=targets_from_json(data["targets"]))
