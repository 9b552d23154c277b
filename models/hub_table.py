"""A hub motion given as a table of rates or angles (a measured log), interpolated by a spline.

* ``column="rate"``: theta_dot is the cubic interpolating spline of the rates with zero
  slope at both ends (its acceleration is zero there), so the acceleration the models see
  is continuous (piecewise quadratic, C1); theta is its exact antiderivative. The spline's
  error is fourth order in the row spacing for a smooth rate.
* ``column="angle"``: theta is the quintic interpolating spline of the angles with zero
  second and third derivatives at both ends, so the acceleration is continuous
  (piecewise cubic, C2) and zero at both ends; its error is sixth order in the angle, fourth
  in the acceleration.

After the last row the rate is held (angle table: the rate of the spline's end); the first
row must be at t = 0. A table may hold features as short as its row spacing, so that is
the time scale of its varying piece (``hub.Piece``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import PPoly, make_interp_spline

from models.hub import Piece

COLUMNS = ("rate", "angle")
#: Fewest rows of a table: a cubic spline with its two end conditions needs four.
MIN_ROWS = 4


def check_rows(time: np.ndarray, values: np.ndarray, column: str, where: str = "table",
               minimum: int = MIN_ROWS) -> None:
    """ValueError naming ``where`` and the first bad row (1-based, after the header) unless there
    are ``minimum`` rows or more, the times start at 0 and increase strictly and every value is
    finite."""
    if time.size < minimum:
        raise ValueError(f"{where}: {time.size} rows: must have at least {minimum}")
    bad = np.flatnonzero(~(np.isfinite(time) & np.isfinite(values)))
    if bad.size:
        k = int(bad[0])
        raise ValueError(f"{where}: row {k + 1} (time = {float(time[k])!r}, {column} = {float(values[k])!r}): "
                         "must be finite")
    if time[0] != 0.0:
        raise ValueError(f"{where}: row 1 time = {float(time[0])!r}: must be 0 s (a run starts there)")
    step = np.diff(time)
    if (step <= 0).any():
        k = int(np.flatnonzero(step <= 0)[0]) + 1
        what = "repeats" if step[k - 1] == 0 else "comes before"
        raise ValueError(f"{where}: row {k + 1} time = {float(time[k])!r} {what} row {k}'s {float(time[k - 1])!r}: "
                         "times must increase strictly")


@dataclass(frozen=True, eq=False)
class TableProfile:
    """A ``HubProfile`` through the rows of a table (see the module docstring).

    Parameters
    ----------
    time : array, (k,)
        s, from 0, strictly increasing, k >= ``MIN_ROWS``.
    values : array, (k,)
        theta_dot (rad/s) for ``column="rate"``, theta (rad) for ``column="angle"``; finite.
    column : {"rate", "angle"}
    """

    time: tuple[float, ...]
    values: tuple[float, ...]
    column: str = "rate"
    _splines: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        t, y = np.asarray(self.time, dtype=float).ravel(), np.asarray(self.values, dtype=float).ravel()
        if t.size != y.size:
            raise ValueError(f"TableProfile: {t.size} times but {y.size} values")
        if self.column not in COLUMNS:
            raise ValueError(f"TableProfile.column = {self.column!r}: must be one of {', '.join(COLUMNS)}")
        check_rows(t, y, self.column, "TableProfile")
        object.__setattr__(self, "time", tuple(t.tolist()))
        object.__setattr__(self, "values", tuple(y.tolist()))
        if self.column == "rate":
            rate = PPoly.from_spline(make_interp_spline(t, y, k=3, bc_type=([(1, 0.0)], [(1, 0.0)])))
            angle = rate.antiderivative()
        else:
            angle = PPoly.from_spline(make_interp_spline(t, y, k=5, bc_type=([(2, 0.0), (3, 0.0)],
                                                                              [(2, 0.0), (3, 0.0)])))
            rate = angle.derivative()
        object.__setattr__(self, "_splines", (angle, rate, rate.derivative()))

    def __eq__(self, other) -> bool:
        return isinstance(other, TableProfile) and (self.time, self.values, self.column) == (
            other.time, other.values, other.column)

    def __hash__(self) -> int:
        return hash((self.time, self.values, self.column))

    @property
    def end(self) -> float:
        """The last row's time, s."""
        return self.time[-1]

    def _held(self, t: ArrayLike, k: int) -> np.ndarray:
        """Derivative ``k`` of theta (0, 1, 2) at t, the rate held after the last row."""
        scalar = isinstance(t, float)
        t = np.asarray(t, dtype=float)
        inside = np.minimum(t, self.end)
        value = self._splines[k](inside)
        if k == 0:
            value = value + self._splines[1](self.end) * (t - inside)
        elif k == 2:
            value = np.where(t > self.end, 0.0, value)
        return float(value) if scalar else value

    def angle(self, t: ArrayLike) -> np.ndarray:
        return self._held(t, 0)

    def angular_velocity(self, t: ArrayLike) -> np.ndarray:
        return self._held(t, 1)

    def angular_acceleration(self, t: ArrayLike) -> np.ndarray:
        return self._held(t, 2)

    @property
    def max_rate(self) -> float:
        """Largest |theta_dot|: at the ends and the zeros of the acceleration between rows."""
        rate, accel = self._splines[1], self._splines[2]
        candidates = np.r_[self.time[0], self.end, accel.roots(extrapolate=False)]
        return float(np.abs(rate(candidates)).max())

    @property
    def pieces(self) -> tuple[Piece, ...]:
        spacing = float(np.diff(self.time).min())
        return (Piece(self.end, False, spacing), Piece(math.inf, True))

    starts_with_step = False

    def row_rates(self) -> tuple[np.ndarray, np.ndarray]:
        """(times s, rates rad/s) the rows themselves give: the rates of a rate table, the angles'
        differences at the mid-times of an angle table (no spline in between)."""
        t, y = np.asarray(self.time), np.asarray(self.values)
        if self.column == "rate":
            return t, y
        return 0.5 * (t[1:] + t[:-1]), np.diff(y) / np.diff(t)


def read_table(path, columns: tuple[str, ...]) -> tuple[str, np.ndarray, np.ndarray]:
    """(column, times, values) of a CSV file with the header ``time,<column>``, ``<column>`` one
    of ``columns``; ValueError naming the file and what is wrong (a missing file, header or
    time column, a value that is not a number)."""
    try:
        with open(path, encoding="utf-8") as handle:
            lines = handle.read().splitlines()
    except (OSError, UnicodeDecodeError) as error:
        raise ValueError(f"cannot read {path}: {error}") from None
    rows = [line for line in lines if line.strip() and not line.lstrip().startswith("#")]
    if not rows:
        raise ValueError(f"{path}: empty; must have a header time,{' or time,'.join(columns)} and rows")
    header = [name.strip() for name in rows[0].split(",")]
    allowed = " or ".join(f"time,{c}" for c in columns)
    if len(header) != 2 or header[0] != "time" or header[1] not in columns:
        missing = "" if "time" in header else " has no time column"
        raise ValueError(f"{path}: header {','.join(header)!r}{missing}: must be {allowed}")
    data = []
    for number, line in enumerate(rows[1:], start=2):
        cells = line.split(",")
        try:
            if len(cells) != 2:
                raise ValueError
            data.append((float(cells[0]), float(cells[1])))
        except ValueError:
            raise ValueError(f"{path}: line {number} {line.strip()!r}: must be two numbers, time,{header[1]}") from None
    array = np.array(data, dtype=float).reshape(-1, 2)
    return header[1], array[:, 0], array[:, 1]
