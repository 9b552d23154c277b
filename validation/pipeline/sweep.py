"""The sweep spec: a scene TOML plus a ``[sweep]`` table, parsed into points, each a scene of its own.

Vocabulary: this module parses and validates the *spec* (``SweepSpec``); the sweep *study*
(``validation.studies.sweep``) runs its points and returns their rows (``SweepRecord``);
``validation.reporting.sweep`` writes the record (sweep.csv, sweep.json, the maps); the
``sweep`` subcommand (``validation.cli.sweep``) calls the three.

``[sweep]`` maps dotted scene keys (any key of ``[beam]``, ``[hub]``, ``[run]`` or
``[discretisation]``, such as ``"hub.final_rate"``) to a list of values or to a range
``{start, stop, num}``: ``num`` evenly spaced values from ``start`` to ``stop``, both included
(``numpy.linspace`` semantics). A key may be quoted (``"hub.final_rate" = [1.0, 2.0]``) or a TOML
dotted key (``hub.final_rate = [1.0, 2.0]``). An integer key (``discretisation.segments``,
``discretisation.elements``) takes a range's whole numbers as integers. The old names of the
discretisation's keys (``scene.RENAMED_KEYS``: ``beam.segments`` ...) are still accepted, with
a FutureWarning, and name their columns as given.

The points are the Cartesian product of the values, in the order the keys are given, the last
key varying fastest; at most ``MAX_POINTS`` of them. Point k is the scene of the file (which
must be valid by itself) with those values set, named ``<name>-<k>`` (k from 0, zero-padded to
the same width), and is validated like any scene. The files the scene names (``hub.table``,
``hub.torque_table``, swept or not) are read from beside the spec, wherever the command is
started, as ``run`` reads a scene's. A value may be a list or a table (``hub.phases``): it is
shown in the rows in TOML's inline form. Its results are shared through the store
with identical scenes (the store key does not include the name).

Loading checks everything before anything runs, in time linear in the points; an error is
one line naming the file, the dotted key, the value and what is allowed. ``run_costs`` gives
the estimated cost of every point's runs (validation/pipeline/cost.py), for a budget of the
whole sweep.
"""

from __future__ import annotations

import copy
import itertools
import math
import os
import warnings
from collections.abc import Container
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from models import BeamParameters
from validation.pipeline.configuration import Configuration
from validation.pipeline.plan import plans
from validation.pipeline.runner import result_content
from validation.pipeline.scene import (
    INTEGER, RENAMED_KEYS, TABLE_KEYS, Scene, modernised, parse_scene, read_toml, shown, typed,
)
from validation.pipeline.store import content_key

#: Keys of a range value.
RANGE_KEYS = ("start", "stop", "num")
#: Most points a sweep may have (a 100 x 100 map): each is validated as a scene (about a
#: millisecond) and is at least one run.
MAX_POINTS = 10_000


@dataclass(frozen=True)
class SweepPoint:
    """One point of a sweep: its index, the swept values by dotted key, and its scene."""

    index: int
    values: dict[str, Any]
    scene: Scene


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep.

    Attributes
    ----------
    name : str
        The scene's name, the sweep's output folder.
    source : str
        The spec file, for messages.
    axes : tuple of (str, tuple)
        Each swept dotted key and its values, in the order given.
    points : tuple of SweepPoint
        The Cartesian product (the last key varying fastest).
    base : dict
        The scene's TOML table without ``[sweep]`` (what each point changes).
    folder : str or None
        The folder the scene's table files are relative to (the spec's; None: the working one).
    """

    name: str
    source: str
    axes: tuple[tuple[str, tuple[Any, ...]], ...]
    points: tuple[SweepPoint, ...]
    base: dict[str, Any] = field(repr=False)
    folder: str | None = None

    @property
    def keys(self) -> tuple[str, ...]:
        """The swept dotted keys, in order."""
        return tuple(key for key, _ in self.axes)

    def scene_at(self, values: dict[str, Any], name: str | None = None) -> Scene:
        """The scene with ``values`` (dotted key -> value) set; ValueError as ``parse_scene``."""
        data = copy.deepcopy(self.base)
        for key, value in values.items():
            table, _, item = RENAMED_KEYS.get(key, key).partition(".")
            data.setdefault(table, {})[item] = value
        data["name"] = name or self.name
        return parse_scene(data, self.source, self.folder)

    def to_dict(self) -> dict[str, Any]:
        """The spec for sweep.json: name, source, the swept values, the scene as given, the folder
        its files are read from."""
        return {"name": self.name, "source": self.source, "sweep": {key: list(values) for key, values in self.axes},
                "scene": self.base, "folder": self.folder}


def numeric(values: Any) -> bool:
    """True if every value is a number (not a bool): a swept key's axis of values, else of categories."""
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def load_sweep(path: str | os.PathLike) -> SweepSpec:
    """Load and validate the sweep spec at ``path`` (see the module docstring).

    Raises
    ------
    ValueError
        '<file>: sweep.<key> = <value>: <what is allowed>' for the first bad entry, or the
        scene's own message for the scene or for a point (which names its key and value).
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"sweep spec {str(path)!r}: no such file")
    return parse_sweep(read_toml(path, "sweep spec"), str(path), os.fspath(path.resolve().parent))


def parse_sweep(data: dict[str, Any], source: str = "<sweep>", folder: str | None = None) -> SweepSpec:
    """Validate a sweep spec given as a dict in the TOML layout (as ``tomllib`` returns it); the
    files it names are relative to ``folder`` (None: the working directory)."""
    base = dict(data)
    table = base.pop("sweep", None)
    try:  # the old keys warned about once here, not at every point
        base = modernised(base, source)
    except ValueError as error:
        raise ValueError(f"{source}: {error}") from None
    scene = parse_scene(base, source, folder)  # the scene part, valid by itself
    if table is None:
        raise ValueError(f"{source}: [sweep]: missing; a sweep spec maps dotted scene keys to values, "
                         'such as [sweep] "hub.final_rate" = [1.0, 2.0]')
    if not isinstance(table, dict) or not table:
        raise ValueError(f"{source}: sweep = {table!r}: must be a table of at least one dotted scene key")
    try:
        flat = _flatten(table)
        _check_renamed(flat)
        axes = tuple((key, _values(key, value)) for key, value in flat.items())
        _check_size(axes)
    except ValueError as error:
        raise ValueError(f"{source}: {error}") from None
    spec = SweepSpec(name=scene.name, source=source, axes=axes, points=(), base=base, folder=folder)
    shape = [len(values) for _, values in axes]
    count = math.prod(shape)
    width = len(str(count - 1))
    # Validated with the beam's keys varying slowest, so the points of one beam follow each
    # other and share its matrices (the models' caches); numbered in the order given.
    order = sorted(range(len(axes)), key=lambda axis: not RENAMED_KEYS.get(axes[axis][0], axes[axis][0]).startswith(
        ("beam.", "discretisation.segments")))
    strides = [math.prod(shape[axis + 1:]) for axis in range(len(axes))]
    points: list[SweepPoint | None] = [None] * count
    for picks in itertools.product(*(range(shape[axis]) for axis in order)):
        index = sum(pick * strides[axis] for axis, pick in zip(order, picks))
        chosen = dict(zip(order, picks))
        values = {key: axis_values[chosen[axis]] for axis, (key, axis_values) in enumerate(axes)}
        try:
            point = spec.scene_at(values, f"{scene.name}-{index:0{width}d}")
        except ValueError as error:
            raise _at_point(source, index, values, error) from None
        points[index] = SweepPoint(index, values, point)
    return SweepSpec(name=scene.name, source=source, axes=axes, points=tuple(points), base=base, folder=folder)


def _at_point(source: str, index: int, values: dict[str, Any], error: ValueError) -> ValueError:
    """``error`` of sweep point ``index`` as one line naming the point and its values."""
    where = ", ".join(f"{key} = {shown(value)}" for key, value in values.items())
    return ValueError(f"{source}: sweep point {index} ({where}): {str(error).removeprefix(f'{source}: ')}")


def run_costs(spec: SweepSpec, stored: Container[str] = frozenset()) -> list[dict[str, float]]:
    """The estimated seconds of every point's runs on this machine (validation/pipeline/cost.py),
    ``{model: seconds}`` per point: the run of each of the point's models as the runner starts it
    (its ``plan.Plan``), with its verification companions when ``run.verify``, less the
    runs whose store key (``runner.result_content``) is in ``stored``. Not counted:
    refinements, which run only for a run in trouble, each within ``run.max_cost``
    (validation/pipeline/runner.py), and, with ``run.tolerance``, the accuracy search's rungs
    after the first.

    Raises
    ------
    ValueError
        For a run over its scene's ``run.max_cost`` (stored or not, as the runner refuses it),
        naming the point and the key that makes it expensive (``cost.check``).
    """
    def missing(scene: Scene, config: Configuration, seconds: float) -> float:
        return 0.0 if stored and content_key(result_content(scene, config)) in stored else seconds

    by_beam: dict[BeamParameters, list[SweepPoint]] = {}
    for point in spec.points:  # one beam at a time: its matrices are built once (as in parse_sweep)
        by_beam.setdefault(point.scene.beam, []).append(point)
    costs: list[dict[str, float]] = [{} for _ in spec.points]
    for group in by_beam.values():
        for point in group:
            scene = point.scene
            try:
                planned = plans(scene)
            except ValueError as error:
                raise _at_point(spec.source, point.index, point.values, error) from None
            for name, run in planned.items():
                seconds = missing(scene, run.configuration, run.cost.seconds)
                if scene.run.verify and scene.run.tolerance is None:
                    seconds += sum(missing(scene, part, run.seconds(part)) for part in run.companions)
                costs[point.index][name] = seconds
    return costs


def _flatten(table: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{dotted key: value}``; a table that is not a range is a TOML dotted key (``hub.final_rate = ...``)."""
    out: dict[str, Any] = {}
    for key, value in table.items():
        dotted = f"{prefix}{key}"
        if isinstance(value, dict) and value and not set(value) & set(RANGE_KEYS):
            nested = _flatten(value, f"{dotted}.")
        else:
            nested = {dotted: value}
        for name, item in nested.items():
            if name in out:
                raise ValueError(f"sweep.{name} = {item!r}: given twice (quoted and as a dotted key); give it once")
            out[name] = item
    return out


def _values(key: str, value: Any) -> tuple[Any, ...]:
    """The values of one swept key, checked (a list or a range; not empty; at most
    ``MAX_POINTS``; each of the key's type; no repeats); an old key name (``RENAMED_KEYS``) is warned about."""
    if key in RENAMED_KEYS:
        warnings.warn(f"sweep.{key} is deprecated: write {RENAMED_KEYS[key]}", FutureWarning, stacklevel=4)
    kind = TABLE_KEYS.get(RENAMED_KEYS.get(key, key))
    if kind is None:
        table = key.partition(".")[0]
        allowed = [k for k in TABLE_KEYS if k.startswith(f"{table}.")]
        if allowed:
            raise ValueError(f"sweep.{key} = {shown(value)}: unknown key; the keys of [{table}] are: "
                             f"{', '.join(allowed)}")
        raise ValueError(f"sweep.{key} = {shown(value)}: not a scene key; a sweep varies beam., hub., run. or "
                         "discretisation. keys (such as hub.final_rate, beam.tip_mass)")
    if isinstance(value, dict):
        values = _range(key, value)
    elif isinstance(value, list):
        if not value:
            raise ValueError(f"sweep.{key} = []: must list at least one value")
        if len(value) > MAX_POINTS:
            raise ValueError(f"sweep.{key} = {shown(value)}: lists {len(value)} values; a sweep has at most "
                             f"{MAX_POINTS} points")
        values = tuple(value)
    else:
        raise ValueError(f"sweep.{key} = {shown(value)}: must be a list of values or a range {{start, stop, num}}")
    seen = set()
    for k, item in enumerate(values):
        same = _identity(typed(f"sweep.{key}[{k}]", item, kind))
        if same in seen:
            raise ValueError(f"sweep.{key} = {shown(list(values))}: lists {shown(item)} twice; each value once")
        seen.add(same)
    return values


def _check_renamed(flat: dict[str, Any]) -> None:
    """ValueError if a key is swept under its old name (``RENAMED_KEYS``) and its new one."""
    for old, new in RENAMED_KEYS.items():
        if old in flat and new in flat:
            raise ValueError(f"sweep.{old} = {shown(flat[old])}: sweep.{new} is given too; give it once, as {new}")


def _identity(value: Any) -> Any:
    """A hashable stand-in for a typed value, equal for values that are the same scene value."""
    if isinstance(value, list):
        return tuple(_identity(item) for item in value)
    if isinstance(value, dict):
        return tuple(sorted((key, _identity(item)) for key, item in value.items()))
    return value + 0.0 if isinstance(value, float) else value  # -0.0 is 0.0


def _check_size(axes: tuple[tuple[str, tuple[Any, ...]], ...]) -> None:
    """ValueError naming the keys and their counts if their product has more than ``MAX_POINTS`` points."""
    count = math.prod(len(values) for _, values in axes)
    if count > MAX_POINTS:
        largest = max(axes, key=lambda axis: len(axis[1]))[0]
        product = " x ".join(f"sweep.{key} ({len(values)} values)" for key, values in axes)
        raise ValueError(f"{product} = {count} points: a sweep has at most {MAX_POINTS}; sweep fewer values "
                         f"(such as of {largest})")


def _range(key: str, value: dict[str, Any]) -> tuple[Any, ...]:
    """``numpy.linspace(start, stop, num)`` as plain numbers (integers for an integer key)."""
    unknown = sorted(set(value) - set(RANGE_KEYS))
    missing = [k for k in RANGE_KEYS if k not in value]
    if unknown or missing:
        raise ValueError(f"sweep.{key} = {shown(value)}: a range has exactly the keys start, stop, num"
                         + (f" (unknown: {', '.join(unknown)})" if unknown else f" (missing: {', '.join(missing)})"))
    ends = []
    for end in ("start", "stop"):
        item = value[end]
        number = _finite(item)
        if number is None:
            raise ValueError(f"sweep.{key}.{end} = {shown(item)}: must be a finite number")
        ends.append(number)
    num = value["num"]
    if isinstance(num, bool) or not isinstance(num, int) or num < 1:
        raise ValueError(f"sweep.{key}.num = {shown(num)}: must be an integer >= 1")
    if num > MAX_POINTS:
        raise ValueError(f"sweep.{key}.num = {shown(num)}: must be at most {MAX_POINTS} (a sweep has at most "
                         f"{MAX_POINTS} points)")
    values = [float(v) for v in np.linspace(*ends, num)]
    if TABLE_KEYS[RENAMED_KEYS.get(key, key)] == INTEGER:
        return tuple(int(v) if v.is_integer() else v for v in values)
    return tuple(values)


def _finite(value: Any) -> float | None:
    """``value`` as a finite float, or None if it is no number or none a float holds."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    try:
        number = float(value)
    except OverflowError:
        return None
    return number if math.isfinite(number) else None
