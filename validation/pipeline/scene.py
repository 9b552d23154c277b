"""Scenes: what to simulate, as a TOML file (validation/scenes/*.toml or any path).

A scene names a beam (``[beam]``: the ``BeamParameters`` fields), a hub motion (``[hub]``), a
run (``[run]``) and how finely the models resolve it (``[discretisation]``: segments n, ANCF
elements, the Exudyn step); SI units. Every key but ``name`` is optional and defaults to the
paper's values (Section 4, Fig. 4 w_f = 2): the beam defaults are those of ``BeamParameters``,
the hub is the spin-up of eq. (45) with w_f = 2 rad/s and t_f = 15 s, the run lasts 30 s and
uses every model, n = 20, 8 ANCF elements and the beam2d default. Time and force defaults (output step, the Exudyn
step, Newton tolerance) come from the physics of the scene (``models.scales``); a scene may set
any of them. The discretisation's old keys (``RENAMED_KEYS``: ``beam.segments``,
``beam.elements``, ``run.step``) still load, with a FutureWarning (a deprecation shown to users).

Loading checks every key before anything runs: an unknown key, a wrong type or an
out-of-range value raises ValueError naming the file, the dotted key (``beam.length``),
the value and what is allowed. Range checks are those of the model's own dataclasses
(``BeamParameters``, ``SpinUp``, ``ConstantRate``, ``output_times``), so a scene allows
what the models accept, with three bounds of its own: at most ``MAX_COUNT`` segments and
elements, a budget ``run.max_cost`` of at least one step of its costliest model, and (for a
scene loaded from TOML) a run at least one time step of the models long.
"""

from __future__ import annotations

import os
import re
import tomllib
import warnings

import numpy as np
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass, field, fields, replace
from importlib import resources
from pathlib import Path
from typing import Any

from models import FFRF_MODELS, MODEL_MODULES, BeamParameters, scales
from models._checks import require_int, require_range
from models.hub import ConstantRate, HubProfile, Phase, Phases, Slew, SpinUp
from models.hub_table import COLUMNS, TableProfile, check_rows, read_table
from models.hub_torque import TorqueHub
from models.rsm_matrices import check_terms
from models.ffrf_basis import MAX_MODES
from models.run_options import ANCF_DEFAULT_ELEMENTS, BEAM2D_DEFAULT_ELEMENTS, DEFAULT_SEGMENTS, INITIAL_STATES, output_times
from validation.pipeline import plausibility
from validation.pipeline.cost import cheapest_step
from validation.pipeline.scene_scales import DEFAULT_FINAL_RATE, DEFAULT_RAMP_TIME, derived_scales
from validation.pipeline.verification import ROUNDOFF
from validation.support.messages import shown

#: Tip series a scene can ask for: eta_B and xi_B - xi_B(0) of ``SimulationResult``, m.
OUTPUTS = ("tip_transverse", "tip_axial")
#: The hub's angle theta (rad) and rate theta_dot (rad/s) at the output times
#: (``SimulationResult.hub_angle``, ``hub_rate``): the profile's for a prescribed hub, each model's
#: own for a torque-driven one; written as columns of timeseries.csv when a scene's outputs name them.
HUB_OUTPUTS = ("hub_rate", "hub_angle")
#: The centre line at the output times (``SimulationResult.shape``), computed only when a
#: scene's outputs name it, at ``SHAPE_POINTS`` material points from the clamp to the tip.
SHAPE = "shape"
SHAPE_POINTS = 21


#: Paper default of ``[run]`` (Fig. 4); [hub]'s are in ``scene_scales``, [beam]'s come from
#: ``BeamParameters``.
DEFAULT_END_TIME = 30.0
#: A run counts as verified when its estimated error is within 1 % of the peak.
DEFAULT_VERIFY_BOUND = 1e-2
#: Smallest run.tolerance and run.verify_bound: ten times what the estimate takes for round-off.
MIN_ACCURACY = 10 * ROUNDOFF
#: Budget of one model run: about ten minutes on this machine (validation/pipeline/cost.py).
DEFAULT_MAX_COST = 600.0

_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")
#: Longest scene name: file systems allow 255 bytes a name, and the report adds suffixes.
MAX_NAME = 200
#: Deepest nesting (tables, arrays, dotted keys) a scene file may have; scenes need 2.
MAX_NESTING = 16
#: Largest scene file, bytes.
MAX_FILE_SIZE = 1_000_000
#: Largest ``discretisation.segments`` and ``discretisation.elements``: a million segments are three million
#: unknowns, far past any budget the cost guard allows; the bound keeps its arithmetic in
#: floating point.
MAX_COUNT = 1_000_000
def reason(error: ValueError) -> str:
    """The 'must be ...' part of a models._checks message ('Owner.field = v: must be ...'), for
    a message naming the key or option the value came from."""
    text = str(error)
    _, sep, tail = text.partition(": must")
    return "must" + tail if sep else text


def _checked(key: str, value: Any, check: Callable[[], Any]) -> Any:
    """Run ``check()``; re-raise its ValueError as '<key> = <value>: must be ...'."""
    try:
        return check()
    except ValueError as error:
        raise ValueError(f"{key} = {shown(value)}: {reason(error)}") from None


def _read(key: str, path: str, check: Callable[[], Any]) -> Any:
    """Run ``check()`` on the table file ``path``; re-raise its ValueError as '<key> = <path>:
    <what is wrong>' (the whole reason: the row and what it must be)."""
    try:
        return check()
    except ValueError as error:
        raise ValueError(f"{key} = {shown(path)}: {str(error).removeprefix(f'{path}: ')}") from None


def parse_outputs(value: Any, key: str = "outputs") -> tuple[str, ...]:
    """Check a list of output names (each of ``OUTPUTS``, ``HUB_OUTPUTS`` and ``SHAPE`` at most
    once, at least one tip series)."""
    allowed = ", ".join((*OUTPUTS, *HUB_OUTPUTS, SHAPE))
    if isinstance(value, str) or not isinstance(value, Iterable):
        raise ValueError(f"{key} = {shown(value)}: must be a list of output names ({allowed})")
    names = list(value)
    if any(not isinstance(name, str) for name in names):
        raise ValueError(f"{key} = {shown(names)}: must be a list of output names (strings: {allowed})")
    if (len(set(names)) != len(names) or any(name not in (*OUTPUTS, *HUB_OUTPUTS, SHAPE) for name in names)
            or not set(names) & set(OUTPUTS)):
        raise ValueError(f"{key} = {shown(names)}: must name each of {allowed} at most once, at least one of "
                         f"{', '.join(OUTPUTS)}")
    return tuple(names)


def parse_models(value: Any, key: str = "run.models") -> tuple[str, ...]:
    """Check a list of model names (each of ``MODEL_MODULES``, no repeats, at least one)."""
    allowed = ", ".join(MODEL_MODULES)
    if isinstance(value, str) or not isinstance(value, Iterable):
        raise ValueError(f"{key} = {shown(value)}: must be a list of model names ({allowed})")
    names = list(value)
    if not names:
        raise ValueError(f"{key} = {names!r}: must name at least one model ({allowed})")
    for name in names:
        if not isinstance(name, str) or name not in MODEL_MODULES:
            raise ValueError(f"{key} = {shown(names)}: unknown model {shown(name)}; allowed: {allowed}")
    if len(set(names)) != len(names):
        raise ValueError(f"{key} = {shown(names)}: names a model twice")
    return tuple(names)


#: The keys of ``[hub]`` each profile takes (``final_rate`` and ``initial_rate`` have defaults where
#: the profile allows them), and those of a torque-driven hub (``drive = "torque"``).
PROFILE_KEYS = {
    "spin-up": ("final_rate", "ramp_time", "initial_rate"),
    "constant": ("final_rate",),
    "spin-down": ("initial_rate", "final_rate", "ramp_time"),
    "slew": ("angle", "slew_time"),
    "phases": ("phases", "initial_rate"),
    "table": ("table",),
}
TORQUE_KEYS = ("inertia", "torque", "torque_time", "torque_table", "initial_rate")
DRIVES = ("prescribed", "torque")
#: The keys of one entry of ``hub.phases`` (rad/s, s, s).
PHASE_KEYS = ("rate", "ramp", "hold")


@dataclass(frozen=True)
class HubSpec:
    """Hub motion of a scene (``[hub]``): a prescribed profile, or a hub driven by a torque.

    Parameters
    ----------
    profile : {"spin-up", "constant", "spin-down", "slew", "phases", "table"}
        ``spin-up``: eq. (45), ``SpinUp(final_rate, ramp_time, initial_rate)``;
        ``constant``: ``ConstantRate(final_rate)`` from t = 0;
        ``spin-down``: the mirror of eq. (45) from ``initial_rate`` down to ``final_rate``
        (default 0) in ``ramp_time``; ``slew``: ``Slew(angle, slew_time)``, rest to rest;
        ``phases``: ``Phases`` of ``{rate, ramp, hold}`` entries from ``initial_rate``;
        ``table``: ``hub_table.TableProfile`` of the CSV file ``table`` (``time,rate`` or
        ``time,angle``; a path relative to the scene file).
    final_rate, initial_rate : float or None
        w_f and w_0, rad/s (finite); defaults: w_f 2 rad/s (spin-up, constant), 0 (spin-down);
        w_0 0 (spin-up, phases, torque).
    ramp_time : float or None
        t_f, s (> 0); spin-up and spin-down, default 15 s.
    angle, slew_time : float or None
        The slew's angle (rad) and duration (s, > 0), both required for ``slew``.
    phases : tuple of (rate, ramp, hold) or None
        The entries of ``phases``, rad/s, s (> 0), s (>= 0, default 0).
    drive : {"prescribed", "torque"}
        ``torque``: no profile; a hub of ``inertia`` (kg m^2, > 0) turned by ``torque`` (N m)
        from t = 0 to ``torque_time`` (s) or by ``torque_table`` (CSV ``time,torque``, linear
        between rows, zero after the last), from ``initial_rate`` (``hub_torque.TorqueHub``).
    samples, torque_samples : tuple or None
        The rows read from ``table`` and ``torque_table`` (filled in on loading: what the
        results depend on, ``table`` only names them).
    """

    profile: str | None = None
    final_rate: float | None = None
    ramp_time: float | None = None
    initial_rate: float | None = None
    table: str | None = None
    angle: float | None = None
    slew_time: float | None = None
    phases: tuple | None = None
    drive: str = "prescribed"
    inertia: float | None = None
    torque: float | None = None
    torque_time: float | None = None
    torque_table: str | None = None
    samples: tuple | None = None
    torque_samples: tuple | None = None

    def __post_init__(self) -> None:
        if self.drive not in DRIVES:
            raise ValueError(f"hub.drive = {shown(self.drive)}: must be one of {', '.join(map(repr, DRIVES))}")
        if self.drive == "torque":
            self._only("drive = 'torque'", TORQUE_KEYS)
            if self.profile is not None:
                raise ValueError(f"hub.profile = {self.profile!r}: not with drive = 'torque' (the torque sets the "
                                 "motion; remove it)")
            self._torque()
        else:
            profile = "spin-up" if self.profile is None else self.profile
            if profile not in PROFILE_KEYS:
                allowed = ", ".join(repr(p) for p in PROFILE_KEYS)
                raise ValueError(f"hub.profile = {shown(profile)}: must be one of {allowed}")
            object.__setattr__(self, "profile", profile)
            self._only(f"profile {profile!r}", PROFILE_KEYS[profile])
            getattr(self, "_" + profile.replace("-", "_"))()
        object.__setattr__(self, "_motion", self._build())

    def _only(self, what: str, allowed: tuple[str, ...]) -> None:
        optional = [f.name for f in fields(self) if f.name not in ("profile", "drive", "samples", "torque_samples")]
        for key in optional:
            if key not in allowed and getattr(self, key) is not None:
                raise ValueError(f"hub.{key} = {shown(getattr(self, key))}: not allowed with {what} "
                                 f"(it takes {', '.join(allowed)}; remove it)")

    def _set(self, key: str, value: Any) -> None:
        object.__setattr__(self, key, value)

    def _rates(self, final_default: float, initial_default: float) -> None:
        final = final_default if self.final_rate is None else self.final_rate
        self._set("final_rate", _checked("hub.final_rate", final, lambda: ConstantRate(final).rate))
        start = initial_default if self.initial_rate is None else self.initial_rate
        self._set("initial_rate", _checked("hub.initial_rate", start, lambda: ConstantRate(start).rate))
        ramp = DEFAULT_RAMP_TIME if self.ramp_time is None else self.ramp_time
        self._set("ramp_time", _checked("hub.ramp_time", ramp, lambda: SpinUp(0.0, ramp).ramp_time))

    def _spin_up(self) -> None:
        self._rates(DEFAULT_FINAL_RATE, 0.0)

    def _constant(self) -> None:
        rate = DEFAULT_FINAL_RATE if self.final_rate is None else self.final_rate
        self._set("final_rate", _checked("hub.final_rate", rate, lambda: ConstantRate(rate).rate))

    def _spin_down(self) -> None:
        if self.initial_rate is None:
            raise ValueError("hub.initial_rate: missing; a spin-down starts from it (rad/s, above hub.final_rate)")
        self._rates(0.0, 0.0)
        if not abs(self.final_rate) < abs(self.initial_rate):
            raise ValueError(f"hub.final_rate = {self.final_rate!r}: a spin-down must end below |hub.initial_rate| = "
                             f"{abs(self.initial_rate)!r} rad/s in magnitude (for a spin-up write profile = 'spin-up')")

    def _slew(self) -> None:
        for key in ("angle", "slew_time"):
            if getattr(self, key) is None:
                raise ValueError(f"hub.{key}: missing; a slew needs angle (rad) and slew_time (s)")
        self._set("angle", _checked("hub.angle", self.angle, lambda: Slew(self.angle, 1.0).slew_angle))
        self._set("slew_time", _checked("hub.slew_time", self.slew_time, lambda: Slew(0.0, self.slew_time).slew_time))

    def _phases(self) -> None:
        entries = self.phases
        if entries is None or isinstance(entries, (str, dict)) or not entries:
            raise ValueError(f"hub.phases = {shown(entries)}: must be a list of tables "
                             "{rate = rad/s, ramp = s, hold = s}, at least one")
        checked = []
        for k, entry in enumerate(entries):
            where = f"hub.phases[{k}]"
            if isinstance(entry, dict):
                unknown = sorted(set(entry) - set(PHASE_KEYS))
                if unknown or "rate" not in entry or "ramp" not in entry:
                    raise ValueError(f"{where} = {shown(entry)}: must give rate and ramp (and hold), "
                                     f"keys of {', '.join(PHASE_KEYS)}")
                entry = tuple(entry.get(key, 0.0) for key in PHASE_KEYS)
            phase = _checked(where, entry, lambda: Phase(*entry))
            checked.append((phase.rate, phase.ramp, phase.hold))
        self._set("phases", tuple(checked))
        start = 0.0 if self.initial_rate is None else self.initial_rate
        self._set("initial_rate", _checked("hub.initial_rate", start, lambda: ConstantRate(start).rate))

    def _table(self) -> None:
        if self.table is None:
            raise ValueError("hub.table: missing; profile 'table' needs a CSV file (header time,rate or time,angle)")
        if self.samples is None:
            column, t, values = _read("hub.table", self.table, lambda: read_table(self.table, COLUMNS))
            _read("hub.table", self.table, lambda: check_rows(t, values, column, "table"))
            self._set("samples", (column, tuple(t.tolist()), tuple(values.tolist())))

    def _torque(self) -> None:
        if self.inertia is None:
            raise ValueError("hub.inertia: missing; a torque-driven hub needs its inertia (kg m^2, > 0)")
        self._set("inertia", _checked("hub.inertia", self.inertia, lambda: TorqueHub.constant(
            self.inertia, 0.0, 1.0).inertia))
        start = 0.0 if self.initial_rate is None else self.initial_rate
        self._set("initial_rate", _checked("hub.initial_rate", start, lambda: ConstantRate(start).rate))
        if self.torque_table is not None:
            for key in ("torque", "torque_time"):
                if getattr(self, key) is not None:
                    raise ValueError(f"hub.{key} = {shown(getattr(self, key))}: not with hub.torque_table (give "
                                     "torque and torque_time, or a torque_table)")
            if self.torque_samples is None:
                _, t, tau = _read("hub.torque_table", self.torque_table,
                                  lambda: read_table(self.torque_table, ("torque",)))
                _read("hub.torque_table", self.torque_table, lambda: check_rows(t, tau, "torque", "table", 2))
                self._set("torque_samples", (tuple(t.tolist()), tuple(tau.tolist())))
            t, tau = self.torque_samples
            return
        for key in ("torque", "torque_time"):
            if getattr(self, key) is None:
                raise ValueError(f"hub.{key}: missing; a torque-driven hub needs torque (N m) and torque_time (s), "
                                 "or a torque_table")
        self._set("torque", _checked("hub.torque", self.torque, lambda: TorqueHub.constant(
            1.0, self.torque, 1.0).torque[0]))
        self._set("torque_time", _checked("hub.torque_time", self.torque_time, lambda: TorqueHub.constant(
            1.0, 0.0, self.torque_time).end))

    def _build(self):
        if self.drive == "torque":
            if self.torque_samples is not None:
                return TorqueHub(self.inertia, *self.torque_samples, initial_rate=self.initial_rate)
            return TorqueHub.constant(self.inertia, self.torque, self.torque_time, self.initial_rate)
        if self.profile in ("spin-up", "spin-down"):
            return SpinUp(self.final_rate, self.ramp_time, initial_rate=self.initial_rate)
        if self.profile == "constant":
            return ConstantRate(self.final_rate)
        if self.profile == "slew":
            return Slew(self.angle, self.slew_time)
        if self.profile == "phases":
            return Phases(tuple(Phase(*entry) for entry in self.phases), self.initial_rate)
        column, t, values = self.samples
        return TableProfile(t, values, column)

    def to_dict(self) -> dict[str, Any]:
        """The ``[hub]`` keys (not the rows read from its tables; the tables by their paths)."""
        out = {key: value for key, value in asdict(self).items() if key not in ("samples", "torque_samples")}
        if self.phases is not None:
            out["phases"] = [dict(zip(PHASE_KEYS, entry)) for entry in self.phases]
        return out

    def motion(self) -> HubProfile | TorqueHub:
        """The hub object the models take: a ``HubProfile``, or a ``TorqueHub``."""
        return self._motion

    @property
    def torque_driven(self) -> bool:
        """The hub's angle is an unknown (``drive = "torque"``)."""
        return self.drive == "torque"


@dataclass(frozen=True)
class RunSpec:
    """What to run (``[run]``).

    Parameters
    ----------
    end_time : float
        Simulated time, s (> 0).
    output_step : float or None
        Output interval, s (> 0, <= end_time); None: from the physics of the scene
        (``models.scales.output_step``), filled in by ``Scene``.
    models : tuple of str
        Models to run, from ``models.MODEL_MODULES``; default all.
    terms : tuple of str or None
        Terms of eq. (28) the linear models keep (``models.rsm_matrices.TERMS``); None
        (default): each model's own set. The Exudyn models are not affected.
    initial_state : {"rest", "steady"}
        How every model starts (``models.simulate``): undeformed at rest, or at the steady
        state of the hub's initial rate.
    tolerance : float or None
        Accuracy asked for, relative to the peak of each output (0 < tolerance < 1). None
        (default): run each model as the scene configures it (``Discretisation``);
        given: the runner builds per model the cheapest configuration whose estimated
        error meets it (validation/pipeline/accuracy.py).
    newton_tolerance : float or None
        Absolute Newton tolerance of the Exudyn models, N (> 0); None: from the force scale.
    verify : bool
        Estimate every run's error from a cheaper companion run (validation/pipeline/verification.py).
    verify_bound : float
        A run is ``verified`` when its estimated error is within this, relative to the peak.
    max_cost : float
        Budget of one model run, estimated seconds on this machine
        (validation/pipeline/cost.py); a scene over it is refused before anything runs. At
        least the cost of one step of the costliest of ``models``: no run fits a smaller one.
    """

    end_time: float = DEFAULT_END_TIME
    output_step: float | None = None
    models: tuple[str, ...] = tuple(MODEL_MODULES)
    terms: tuple[str, ...] | None = None
    initial_state: str = "rest"
    tolerance: float | None = None
    newton_tolerance: float | None = None
    verify: bool = True
    verify_bound: float = DEFAULT_VERIFY_BOUND
    max_cost: float = DEFAULT_MAX_COST

    def __post_init__(self) -> None:
        end = self.end_time
        # output_times is the models' own check of the output grid.
        _checked("run.end_time", end, lambda: output_times(end, end))
        step = self.output_step
        if step is not None:
            _checked("run.output_step", step, lambda: output_times(step, step))
            _checked("run.output_step", step, lambda: output_times(end, step))
            object.__setattr__(self, "output_step", float(step))
        for key, unit in (("newton_tolerance", "N"), ("max_cost", "s")):
            value = getattr(self, key)
            if value is not None:
                object.__setattr__(self, key, _checked(f"run.{key}", value, lambda: require_range(
                    "RunSpec", key, value, low=0.0, low_inclusive=False, what=f"> 0 {unit}")))
        bound = _checked("run.verify_bound", self.verify_bound, lambda: require_range(
            "RunSpec", "verify_bound", self.verify_bound, low=0.0, low_inclusive=False, what="in (0, 1]"))
        if not MIN_ACCURACY <= bound <= 1.0:
            raise ValueError(f"run.verify_bound = {bound!r}: must be in [{MIN_ACCURACY:g}, 1] (relative to the peak; "
                             "an estimate cannot show less than ten times the round-off of the solvers)")
        object.__setattr__(self, "verify_bound", bound)
        if not isinstance(self.verify, bool):
            raise ValueError(f"run.verify = {self.verify!r}: must be true or false")
        if self.tolerance is not None:
            tol = _checked("run.tolerance", self.tolerance, lambda: require_range(
                "RunSpec", "tolerance", self.tolerance, low=0.0, low_inclusive=False, what="in (0, 1)"))
            if not MIN_ACCURACY <= tol < 1.0:
                raise ValueError(f"run.tolerance = {tol!r}: must be in [{MIN_ACCURACY:g}, 1) (relative to the peak; "
                                 "an estimate cannot show less than ten times the round-off of the solvers)")
            object.__setattr__(self, "tolerance", tol)
        object.__setattr__(self, "end_time", float(end))
        object.__setattr__(self, "models", parse_models(self.models))
        costliest = max(self.models, key=cheapest_step)
        if self.max_cost < cheapest_step(costliest):
            raise ValueError(
                f"run.max_cost = {self.max_cost!r}: must be at least {cheapest_step(costliest):g} s, the cost of "
                f"one step of {costliest} (estimated seconds on this machine, validation/pipeline/cost.py): no run "
                "fits a smaller budget"
            )
        if self.terms is not None:
            object.__setattr__(self, "terms", tuple(sorted(check_terms(self.terms, "run.terms"))))
        if self.initial_state not in INITIAL_STATES:
            raise ValueError(f"run.initial_state = {self.initial_state!r}: must be one of {', '.join(INITIAL_STATES)}")


@dataclass(frozen=True)
class Discretisation:
    """How finely the models resolve a scene (``[discretisation]``): options, not physics.

    Parameters
    ----------
    segments : int or None
        n of ``rsm``, ``rsm-stiffened`` and ``chain`` (eq. 2), 1..``MAX_COUNT``; None: not
        given, ``segment_count`` = 20 (the paper's), which the runner may refine for the
        linear models too. A given n is where the linear models stay: the model they reproduce.
    elements : int
        ANCF elements of ``ancf``, 1..``MAX_COUNT``, default 8.
    step : float or None
        Time step of the Exudyn models, s (> 0); None: from the physics (``models.scales``).
    beam2d_elements : int
        Elements of ``beam2d``, 1..``MAX_COUNT``, default ``run_options.BEAM2D_DEFAULT_ELEMENTS``.
    ffrf_modes : int or None
        Clamped modes of ``ffrf`` and ``ffrf-stiffened``, 1..``MAX_MODES``; None: from the
        physics (``models.scales.ffrf_modes``).
    """

    segments: int | None = None
    elements: int = ANCF_DEFAULT_ELEMENTS
    step: float | None = None
    beam2d_elements: int = BEAM2D_DEFAULT_ELEMENTS
    ffrf_modes: int | None = None

    def __post_init__(self) -> None:
        for key in ("segments", "elements", "beam2d_elements"):
            count = getattr(self, key)
            if count is None and key == "segments":
                continue
            count = _checked(f"discretisation.{key}", count, lambda: require_int("Discretisation", key, count, low=1))
            if count > MAX_COUNT:
                raise ValueError(f"discretisation.{key} = {shown(count)}: must be an integer in 1..{MAX_COUNT}")
            object.__setattr__(self, key, count)
        if self.ffrf_modes is not None:
            modes = self.ffrf_modes
            modes = _checked("discretisation.ffrf_modes", modes,
                             lambda: require_int("Discretisation", "ffrf_modes", modes, low=1))
            if modes > MAX_MODES:
                raise ValueError(f"discretisation.ffrf_modes = {shown(modes)}: must be an integer in 1..{MAX_MODES}")
            object.__setattr__(self, "ffrf_modes", modes)
        if self.step is not None:
            object.__setattr__(self, "step", _checked("discretisation.step", self.step, lambda: require_range(
                "Discretisation", "step", self.step, low=0.0, low_inclusive=False, what="> 0 s")))

    @property
    def segment_count(self) -> int:
        """n the rigid segment models start from: ``segments``, else the paper's 20."""
        return DEFAULT_SEGMENTS if self.segments is None else self.segments


@dataclass(frozen=True)
class Scene:
    """A validated scene.

    Parameters
    ----------
    name : str
        Scene name, also its output folder name (letters, digits, ``.``, ``_``, ``-``).
    description : str
        One line for people; not part of the results' identity.
    beam : BeamParameters
        Beam, hub radius and tip mass m_T.
    hub : HubSpec
        Hub motion.
    run : RunSpec
        End time, output step, models and tolerance.
    discretisation : Discretisation
        Segments n, ANCF elements and the Exudyn step.
    outputs : tuple of str
        Outputs the scene needs, from ``tip_transverse`` (eta_B) and ``tip_axial``
        (xi_B - xi_B(0)), default both, and ``shape`` (the centre line, written as
        shape.npz). Only these are written, and a tolerance only counts on the tip series.
    source : str
        Where the scene came from (bundled name or file path), for messages only.
    """

    name: str
    description: str = ""
    beam: BeamParameters = field(default_factory=BeamParameters)
    hub: HubSpec = field(default_factory=HubSpec)
    run: RunSpec = field(default_factory=RunSpec)
    discretisation: Discretisation = field(default_factory=Discretisation)
    outputs: tuple[str, ...] = OUTPUTS
    source: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not _NAME.fullmatch(self.name) or len(self.name) > MAX_NAME:
            raise ValueError(
                f"name = {shown(self.name)}: must be a non-empty string of at most {MAX_NAME} letters, digits, "
                "'.', '_', '-' starting with a letter or digit (it names the output folder and files)"
            )
        object.__setattr__(self, "outputs", parse_outputs(self.outputs))
        if self.hub.torque_driven and set(self.run.models) & set(FFRF_MODELS):
            left = ", ".join(m for m in self.run.models if m in FFRF_MODELS)
            raise ValueError(f"run.models = {list(self.run.models)!r}: {left} cannot take hub.drive = 'torque' (the "
                             "floating frame's reference angle is prescribed); list the others")
        step = derived_scales(self)
        if self.run.output_step is None:
            object.__setattr__(self, "run", replace(self.run, output_step=step))

    @property
    def tip_outputs(self) -> tuple[str, ...]:
        """The tip series of ``outputs`` (without ``shape``): what is judged and compared."""
        return tuple(out for out in self.outputs if out in OUTPUTS)

    @property
    def series_outputs(self) -> tuple[str, ...]:
        """The series of ``outputs`` written per output time: the tip series, then the hub's."""
        return self.tip_outputs + tuple(out for out in self.outputs if out in HUB_OUTPUTS)

    @property
    def shape_points(self) -> int | None:
        """``SHAPE_POINTS`` if the scene asks for the centre line, else None."""
        return SHAPE_POINTS if SHAPE in self.outputs else None

    def to_dict(self) -> dict[str, Any]:
        """The scene in the TOML layout with every key filled in (defaults included)."""
        run = asdict(self.run) | {"models": list(self.run.models)}
        run["terms"] = None if self.run.terms is None else list(self.run.terms)
        return {
            "name": self.name,
            "description": self.description,
            "beam": asdict(self.beam),
            "hub": self.hub.to_dict(),
            "run": run,
            "discretisation": asdict(self.discretisation),
            "outputs": list(self.outputs),
        }


# --- TOML layout: allowed keys and their types -------------------------------------------

_FLOAT, _INT, _STR, _BOOL = "a number", "an integer", "a string", "true or false"
_LIST, _OUTPUT_LIST, _TERM_LIST = "a list of model names", "a list of output names", "a list of term names"
_PHASE_LIST = "a list of tables {rate, ramp, hold}"

_LAYOUT: dict[str, dict[str, str]] = {
    "beam": {f.name: _FLOAT for f in fields(BeamParameters)},
    "hub": {"profile": _STR, "final_rate": _FLOAT, "ramp_time": _FLOAT, "initial_rate": _FLOAT, "table": _STR,
            "angle": _FLOAT, "slew_time": _FLOAT, "phases": _PHASE_LIST, "drive": _STR, "inertia": _FLOAT,
            "torque": _FLOAT, "torque_time": _FLOAT, "torque_table": _STR},
    "run": {"end_time": _FLOAT, "output_step": _FLOAT, "models": _LIST, "terms": _TERM_LIST,
            "initial_state": _STR, "tolerance": _FLOAT, "outputs": _OUTPUT_LIST,
            "newton_tolerance": _FLOAT, "verify": _BOOL, "verify_bound": _FLOAT, "max_cost": _FLOAT},
    "discretisation": {"segments": _INT, "elements": _INT, "step": _FLOAT, "beam2d_elements": _INT,
                       "ffrf_modes": _INT},
}
#: The discretisation's keys before it had a table of its own: old dotted key -> new one. The
#: old spelling loads with a FutureWarning (a deprecation shown to users); giving both is an error.
RENAMED_KEYS = {"beam.segments": "discretisation.segments", "beam.elements": "discretisation.elements",
                "run.step": "discretisation.step"}
_TOP_KEYS = {"name": _STR, "description": _STR, "outputs": _OUTPUT_LIST} | {
    table: "a table" for table in _LAYOUT
}
#: Every key of ``[beam]``, ``[hub]``, ``[run]`` and ``[discretisation]``, dotted (``hub.final_rate``), and what
#: it must be.
TABLE_KEYS = {f"{table}.{key}": kind for table, keys in _LAYOUT.items() for key, kind in keys.items()}
#: The kind of an integer key in ``TABLE_KEYS``.
INTEGER = _INT


def typed(key: str, value: Any, kind: str) -> Any:
    """Check a TOML value's type (``kind``: a value of ``TABLE_KEYS``); ints are accepted (and
    converted) for floats, bools never. ValueError '<key> = <value>: must be <kind> ...'."""
    if kind == _FLOAT and isinstance(value, (int, float)) and not isinstance(value, bool):
        try:
            return float(value)
        except OverflowError:  # an integer of more than 308 digits
            raise ValueError(f"{key} = {shown(value)}: must be a finite number (a float ends at 1.8e308)") from None
    if kind == _INT and isinstance(value, int) and not isinstance(value, bool):
        return value
    if kind == _STR and isinstance(value, str):
        return value
    if kind == _BOOL and isinstance(value, bool):
        return value
    if kind in (_LIST, _OUTPUT_LIST, _TERM_LIST, _PHASE_LIST) and isinstance(value, list):
        return value
    if kind == "a table" and isinstance(value, dict):
        return value
    raise ValueError(f"{key} = {shown(value)}: must be {kind}, not {type(value).__name__}")


def _known(prefix: str, table: dict[str, Any], allowed: dict[str, str]) -> dict[str, Any]:
    """Type-checked copy of ``table``; an unknown key is an error listing the allowed ones.

    None (which TOML cannot express, but ``Scene.to_dict`` writes for an unused
    ``hub.ramp_time``) counts as not given, so ``parse_scene(scene.to_dict())`` round-trips.
    """
    out = {}
    for key, value in table.items():
        # a key TOML quoted (any text, a line break too) is shown quoted, so the message stays one line
        dotted = f"{prefix}{key}" if key.isidentifier() else f"{prefix}{shown(key)}"
        if key not in allowed:
            where = f"[{prefix[:-1]}]" if prefix else "the top level"
            raise ValueError(f"{dotted} = {shown(value)}: unknown key; allowed in {where}: {', '.join(allowed)}")
        if value is not None:
            out[key] = typed(dotted, value, allowed[key])
    return out


def parse_scene(data: dict[str, Any], source: str = "<scene>", folder: str | os.PathLike | None = None) -> Scene:
    """Validate a scene given as a dict in the TOML layout (as ``tomllib`` returns it); the
    hub's table paths are relative to ``folder`` (None: the working directory).

    Raises
    ------
    ValueError
        '<source>: <key> = <value>: <what is allowed>' for the first bad key.
    """
    try:
        return _parse(data, source, folder)
    except ValueError as error:
        raise ValueError(f"{source}: {error}") from None


def modernised(data: dict[str, Any], source: str = "<scene>") -> dict[str, Any]:
    """A scene's TOML table with the old keys of ``RENAMED_KEYS`` moved into ``[discretisation]``,
    one FutureWarning each; ValueError if a key is given in both spellings. A table that is
    no table is left for ``parse_scene`` to refuse."""
    out = dict(data)
    for old, new in RENAMED_KEYS.items():
        table, key = old.split(".")
        new_table, new_key = new.split(".")
        both_tables = isinstance(out.get(table), dict) and isinstance(out.get(new_table, {}), dict)
        if not both_tables or key not in out[table]:
            continue
        values = dict(out[table])
        value = values.pop(key)
        out[table] = values
        if value is None:  # not given (``_known``)
            continue
        moved = dict(out.get(new_table, {}))
        if moved.get(new_key) is not None:
            raise ValueError(f"{old} = {shown(value)}: {new} is given too; give it once, as [{new_table}] {new_key}")
        warnings.warn(f"{source}: {old} is deprecated: write [{new_table}] {new_key}", FutureWarning,
                      stacklevel=3)
        out[new_table] = moved | {new_key: value}
    return out


def _parse(data: dict[str, Any], source: str, folder: str | os.PathLike | None) -> Scene:
    top = _known("", modernised(data, source), _TOP_KEYS)
    if "name" not in top:
        raise ValueError("name: missing; every scene needs a name (a string)")
    tables = {t: _known(f"{t}.", top.get(t, {}), keys) for t, keys in _LAYOUT.items()}
    for key in ("table", "torque_table"):
        if key in tables["hub"] and folder is not None:
            tables["hub"][key] = os.fspath(Path(folder) / tables["hub"][key])

    beam_values = dict(tables["beam"])
    for key, value in beam_values.items():
        # One field at a time, so the BeamParameters message is tied to its key.
        _checked(f"beam.{key}", value, lambda: BeamParameters(**{key: value}))
    run_values = dict(tables["run"])
    if "models" in run_values:
        run_values["models"] = parse_models(run_values["models"])
    if "terms" in run_values:
        run_values["terms"] = tuple(check_terms(run_values["terms"], "run.terms"))
    # ``outputs`` may sit at the top level (the spelling) or in [run]; not both.
    if "outputs" in top and "outputs" in run_values:
        raise ValueError(
            f"run.outputs = {shown(run_values['outputs'])}: outputs is also given at the top level; give it once"
        )
    outputs = parse_outputs(run_values.pop("outputs"), "run.outputs") if "outputs" in run_values else (
        parse_outputs(top["outputs"]) if "outputs" in top else OUTPUTS
    )
    scene = Scene(
        name=top["name"],
        description=top.get("description", ""),
        beam=BeamParameters(**beam_values),
        hub=HubSpec(**tables["hub"]),
        run=RunSpec(**run_values),
        discretisation=Discretisation(**tables["discretisation"]),
        outputs=outputs,
        source=source,
    )
    _check_one_step(scene)
    plausibility.warn(scene)
    return scene


def check_unique_names(scenes: Iterable[Scene]) -> None:
    """ValueError if two scenes share a name: their outputs would overwrite each other."""
    seen: dict[str, str] = {}
    for scene in scenes:
        if scene.name in seen:
            raise ValueError(
                f"scene name {scene.name!r} is used by both {seen[scene.name]} and {scene.source}: "
                "their outputs would overwrite each other"
            )
        seen[scene.name] = scene.source


def _check_one_step(scene: Scene) -> None:
    """ValueError unless a loaded scene's run lasts at least one time step of the models:
    ``discretisation.step``, else the physics step (``models.scales.exudyn_step``, at most 1/200 of the
    first bending period): a shorter run is less than one step of the beam's dynamics (and
    below 1e-9 of a step the Exudyn models take none). Checked on loading only: the scenes the
    suite derives (the cost guard's benign variants, Campbell taps) may be shorter."""
    end, given = scene.run.end_time, scene.discretisation.step
    step = given if given is not None else scales.exudyn_step(scene.beam, scene.hub.motion())
    if end >= step * (1 - 1e-9):
        return
    if given is not None:
        raise ValueError(f"discretisation.step = {given!r}: must be at most run.end_time = {end!r} s (a run takes at "
                         "least one step)")
    raise ValueError(
        f"run.end_time = {end!r}: must be at least {step:.3g} s, one time step of the models on this beam and hub "
        "(models.scales.exudyn_step: at most 1/200 of the first bending period); a shorter run takes no step"
    )


# --- Files and bundled scenes -------------------------------------------------------------

#: The lesson's scenes (validation/scenes/lesson/<stem>.toml) are bundled as ``lesson-<stem>``,
#: the name in their file, so ``run lesson-past-critical`` writes results/lesson-past-critical/.
LESSON_PREFIX = "lesson-"
_LESSON_FOLDER = "lesson"


def _scene_folder():
    return resources.files("validation").joinpath("scenes")


def _stems(folder) -> list[str]:
    return sorted(p.name[: -len(".toml")] for p in folder.iterdir() if p.name.endswith(".toml"))


def bundled_names() -> list[str]:
    """Names of the scenes shipped in validation/scenes/, sorted (the lesson's are ``lesson_names``)."""
    return _stems(_scene_folder())


def lesson_names() -> list[str]:
    """Names of the lesson's scenes shipped in validation/scenes/lesson/, sorted: ``lesson-<stem>``."""
    return [LESSON_PREFIX + stem for stem in _stems(_scene_folder().joinpath(_LESSON_FOLDER))]


def bundled_scenes() -> dict[str, Scene]:
    """The scenes shipped in validation/scenes/, by name, in name order."""
    return {name: load_scene(name) for name in bundled_names()}


def bundled_file(name: str) -> Path | None:
    """The file of bundled scene ``name`` (validation/scenes/fig4-wf2.toml; for a lesson scene
    ``lesson-past-critical`` validation/scenes/lesson/past-critical.toml); None if there is none."""
    folder = Path(str(_scene_folder()))
    candidates = [folder / f"{name}.toml"]
    if name.startswith(LESSON_PREFIX):
        candidates.append(folder / _LESSON_FOLDER / f"{name.removeprefix(LESSON_PREFIX)}.toml")
    return next((path for path in candidates if path.is_file()), None)


def load_scene(name_or_path: str | os.PathLike) -> Scene:
    """Load and validate a scene: a bundled name (``fig4-wf2``, or a lesson scene's
    ``lesson-past-critical``) or a path to a TOML file.

    A string that ends in ``.toml`` or contains a path separator is a path; otherwise a
    bundled name is tried first, then a file of that name.

    Raises
    ------
    ValueError
        If the scene does not exist, is not valid TOML, or has a bad key (message names
        the file, the key, the value and what is allowed).
    """
    text = os.fspath(name_or_path)
    looks_like_path = isinstance(name_or_path, os.PathLike) or text.endswith(".toml") or os.sep in text or "/" in text
    bundled = None if looks_like_path else bundled_file(text)
    if bundled is not None:
        source = f"scene {text!r} (validation/{bundled.relative_to(Path(str(_scene_folder())).parent).as_posix()})"
        return parse_scene(_toml(bundled.read_text(encoding="utf-8"), source), source, bundled.parent)
    path = Path(text)
    if not path.is_file():
        raise ValueError(
            f"scene {text!r}: no such file, and not a bundled scene (bundled: {', '.join(bundled_names())}; "
            f"the lesson's: {', '.join(lesson_names())})"
        )
    return parse_scene(read_toml(path), str(path), path.parent)


def read_toml(path: Path, what: str = "scene") -> dict[str, Any]:
    """The table of TOML file ``path``; ValueError naming it if it cannot be read or parsed."""
    try:
        content = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise ValueError(f"{path}: cannot read {what} file: {error}") from None
    return _toml(content, str(path))


def _toml(content: str, source: str) -> dict[str, Any]:
    """The table of TOML text ``content``; ValueError naming ``source`` if it is too large, too
    deeply nested (checked before the parser recurses over it) or not TOML."""
    if len(content) > MAX_FILE_SIZE:
        raise ValueError(f"{source}: {len(content)} characters: a scene file must have at most {MAX_FILE_SIZE}")
    _check_nesting(source, _nesting(content))
    try:
        data = tomllib.loads(content)
    except tomllib.TOMLDecodeError as error:
        raise ValueError(f"{source}: not valid TOML: {error}") from None
    except RecursionError:
        raise ValueError(f"{source}: not valid TOML: nested too deeply") from None
    except ValueError as error:  # Python's own limit: an integer of more than 4300 digits
        raise ValueError(f"{source}: cannot read a number: {str(error).partition(';')[0]}") from None
    # the scan does not see every spelling of a dotted key (quoted, spaced, digits); the
    # parsed tables do, before anything recurses over them (a message's repr)
    _check_nesting(source, _depth(data))
    return data


def _check_nesting(source: str, depth: int) -> None:
    if depth > MAX_NESTING:
        raise ValueError(f"{source}: nested {depth} levels deep (tables, arrays or dotted keys): "
                         f"a scene needs 2, at most {MAX_NESTING} are read")


def _depth(data: dict[str, Any]) -> int:
    """Deepest nesting of tables and arrays below the top-level table (iterative: a parsed
    document may be nested far deeper than Python recurses)."""
    deepest, todo = 0, [(data, 0)]
    while todo:
        value, depth = todo.pop()
        deepest = max(deepest, depth)
        items = value.values() if isinstance(value, dict) else value
        todo.extend((item, depth + 1) for item in items if isinstance(item, (dict, list)))
    return deepest


def _nesting(text: str) -> int:
    """Deepest nesting of brackets, braces and dotted keys outside strings and comments: a
    cheap scan, so that a hostile file is refused before the TOML parser recurses over it."""
    deepest = depth = dots = 0
    quote, in_comment, in_key, i = "", False, True, 0
    while i < len(text):
        c = text[i]
        if in_comment:
            if c == "\n":
                in_comment, in_key, dots = False, True, 0
        elif quote:
            if c == "\\" and quote == '"':
                i += 1
            elif text.startswith(quote, i):
                i += len(quote) - 1
                quote = ""
        elif text.startswith(('"""', "'''"), i):
            quote = text[i : i + 3]
            i += 2
        elif c in "\"'":
            quote = c
        elif c == "#":
            in_comment = True
        elif c in "[{":
            depth += 1
        elif c in "]}":
            depth = max(depth - 1, 0)
        elif c == "=":
            in_key = False
        elif c == "\n":
            in_key, dots = depth == 0 or in_key, 0
        elif c == "." and (in_key or depth and text[i - 1 : i].isalpha()):
            dots += 1
        deepest = max(deepest, depth + dots)
        i += 1
    return deepest
