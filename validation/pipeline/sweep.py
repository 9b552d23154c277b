"""Sweep specs: a scene TOML plus a ``[sweep]`` table; each point of the sweep is a scene of its own.

``[sweep]`` maps dotted scene keys (any key of ``[beam]``, ``[hub]`` or ``[run]``, such as
``"hub.final_rate"``) to a list of values or to a range ``{start, stop, num}``: ``num`` evenly
spaced values from ``start`` to ``stop``, both included (``numpy.linspace`` semantics). A key
may be quoted (``"hub.final_rate" = [1.0, 2.0]``) or a TOML dotted key
(``hub.final_rate = [1.0, 2.0]``). An integer key (``beam.segments``, ``beam.elements``) takes
a range's whole numbers as integers.

The points are the Cartesian product of the values, in the order the keys are given, the last
key varying fastest. Point k is the scene of the file (which must be valid by itself) with
those values set, named ``<name>-<k>`` (k from 0, zero-padded to the same width), and is
validated like any scene. Its results are shared through the store with identical scenes
(the store key does not include the name).

Loading checks everything before anything runs; an error is one line naming the file, the
dotted key, the value and what is allowed.
"""

from __future__ import annotations

import copy
import itertools
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from validation.pipeline.scene import INTEGER, TABLE_KEYS, Scene, parse_scene, read_toml

#: Keys of a range value.
RANGE_KEYS = ("start", "stop", "num")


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
    """

    name: str
    source: str
    axes: tuple[tuple[str, tuple[Any, ...]], ...]
    points: tuple[SweepPoint, ...]
    base: dict[str, Any] = field(repr=False)

    @property
    def keys(self) -> tuple[str, ...]:
        """The swept dotted keys, in order."""
        return tuple(key for key, _ in self.axes)

    def scene_at(self, values: dict[str, Any], name: str | None = None) -> Scene:
        """The scene with ``values`` (dotted key -> value) set; ValueError as ``parse_scene``."""
        data = copy.deepcopy(self.base)
        for key, value in values.items():
            table, _, item = key.partition(".")
            data.setdefault(table, {})[item] = value
        data["name"] = name or self.name
        return parse_scene(data, self.source)

    def to_dict(self) -> dict[str, Any]:
        """The spec for sweep.json: name, source, the swept values, the scene as given."""
        return {"name": self.name, "source": self.source, "sweep": {key: list(values) for key, values in self.axes},
                "scene": self.base}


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
    return parse_sweep(read_toml(path, "sweep spec"), str(path))


def parse_sweep(data: dict[str, Any], source: str = "<sweep>") -> SweepSpec:
    """Validate a sweep spec given as a dict in the TOML layout (as ``tomllib`` returns it)."""
    base = dict(data)
    table = base.pop("sweep", None)
    scene = parse_scene(base, source)  # the scene part, valid by itself
    if table is None:
        raise ValueError(f"{source}: [sweep]: missing; a sweep spec maps dotted scene keys to values, "
                         'such as [sweep] "hub.final_rate" = [1.0, 2.0]')
    if not isinstance(table, dict) or not table:
        raise ValueError(f"{source}: sweep = {table!r}: must be a table of at least one dotted scene key")
    try:
        axes = tuple((key, _values(key, value)) for key, value in _flatten(table).items())
    except ValueError as error:
        raise ValueError(f"{source}: {error}") from None
    spec = SweepSpec(name=scene.name, source=source, axes=axes, points=(), base=base)
    combos = list(itertools.product(*(values for _, values in axes)))
    width = len(str(len(combos) - 1))
    points = []
    for index, combo in enumerate(combos):
        values = dict(zip(spec.keys, combo))
        where = ", ".join(f"{key} = {value!r}" for key, value in values.items())
        try:
            point = spec.scene_at(values, f"{scene.name}-{index:0{width}d}")
        except ValueError as error:
            message = str(error).removeprefix(f"{source}: ")
            raise ValueError(f"{source}: sweep point {index} ({where}): {message}") from None
        points.append(SweepPoint(index, values, point))
    return SweepSpec(name=scene.name, source=source, axes=axes, points=tuple(points), base=base)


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
    """The values of one swept key, checked (a list or a range; not empty; no repeats)."""
    if key not in TABLE_KEYS:
        table = key.partition(".")[0]
        allowed = [k for k in TABLE_KEYS if k.startswith(f"{table}.")]
        if allowed:
            raise ValueError(f"sweep.{key} = {value!r}: unknown key; the keys of [{table}] are: {', '.join(allowed)}")
        raise ValueError(f"sweep.{key} = {value!r}: not a scene key; a sweep varies beam., hub. or run. keys "
                         "(such as hub.final_rate, beam.tip_mass)")
    if isinstance(value, dict):
        values = _range(key, value)
    elif isinstance(value, list):
        if not value:
            raise ValueError(f"sweep.{key} = []: must list at least one value")
        values = tuple(value)
    else:
        raise ValueError(f"sweep.{key} = {value!r}: must be a list of values or a range {{start, stop, num}}")
    for k, item in enumerate(values):
        if item in values[:k]:
            raise ValueError(f"sweep.{key} = {list(values)!r}: lists {item!r} twice; each value once")
    return values


def _range(key: str, value: dict[str, Any]) -> tuple[Any, ...]:
    """``numpy.linspace(start, stop, num)`` as plain numbers (integers for an integer key)."""
    unknown = sorted(set(value) - set(RANGE_KEYS))
    missing = [k for k in RANGE_KEYS if k not in value]
    if unknown or missing:
        raise ValueError(f"sweep.{key} = {value!r}: a range has exactly the keys start, stop, num"
                         + (f" (unknown: {', '.join(unknown)})" if unknown else f" (missing: {', '.join(missing)})"))
    for end in ("start", "stop"):
        item = value[end]
        if isinstance(item, bool) or not isinstance(item, (int, float)) or not np.isfinite(item):
            raise ValueError(f"sweep.{key}.{end} = {item!r}: must be a finite number")
    num = value["num"]
    if isinstance(num, bool) or not isinstance(num, int) or num < 1:
        raise ValueError(f"sweep.{key}.num = {num!r}: must be an integer >= 1")
    values = [float(v) for v in np.linspace(value["start"], value["stop"], num)]
    if TABLE_KEYS[key] == INTEGER:
        return tuple(int(v) if v.is_integer() else v for v in values)
    return tuple(values)
