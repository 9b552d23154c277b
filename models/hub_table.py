"""A hub motion given as a table of rates or angles (a measured log), by a shape-preserving interpolant.

The interpolant keeps the table's shape: between two rows it stays between their values, it
is monotone where the rows are and at rest where they are at rest (Hyman 1983, "Accurate
monotonicity preserving cubic interpolation", SIAM J. Sci. Stat. Comput. 4; for angles the
rate's integral over each row interval is the angle's change there, so the angle passes
through the rows and its rate keeps the angle's monotonicity).

* ``column="rate"``: theta_dot is the cubic Hermite interpolant of the rates whose slopes at
  the rows are the not-a-knot cubic spline's, limited as Hyman does (zero where the rows turn
  or rest, at most three times the neighbouring differences, so each interval is monotone):
  fourth order in the row spacing where the rates are smooth and monotone, lower near their
  extrema (capped at the rows' values there); theta_dot is C1 (the acceleration continuous,
  piecewise quadratic) and theta its exact antiderivative.
* ``column="angle"``: theta is a quintic Hermite interpolant (C2: the acceleration
  continuous, piecewise cubic) whose rates and accelerations at the rows are the not-a-knot
  quintic spline's (the first row's rate the one-sided three-point difference: zero for any
  start from rest, theta ~ t^p with p >= 2), zero where the angles turn or rest, and reduced
  where needed until the rate has the sign of the angle's change on every interval
  (``_monotone``).

End conditions come from the rows, except at the last row, whose acceleration is zero so that
the hold after it is continuous: after the last row the hub
keeps the last row's rate (a rate table) or the angle's rate there (an angle table: zero,
at rest, when its last two rows are equal; the rate its last rows move at otherwise), at
zero acceleration. The first row must be at t = 0. A table may hold features as short as
its row spacing, so that is the time scale of its varying piece (``hub.Piece``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import PPoly, make_interp_spline

from models.hub import Piece

COLUMNS = ("rate", "angle")
#: Fewest rows of a table: the splines the slopes come from need four.
MIN_ROWS = 4
#: Hyman's bound on a monotone cubic's slope at a row, in units of the smaller neighbouring
#: difference (inside the Fritsch-Carlson region, so the interval stays monotone).
HYMAN = 3.0
#: Halvings of a row's rate and acceleration before they are set to zero (``_monotone``).
HALVINGS = 8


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


def _limited(secants: np.ndarray, slopes: np.ndarray, factor: float = HYMAN) -> np.ndarray:
    """Hyman's limiter: the slopes at the rows, zero where the neighbouring differences
    ``secants`` turn or rest, else of their sign and at most ``factor`` times the smaller."""
    left, right = np.r_[secants[0], secants], np.r_[secants, secants[-1]]
    sign = np.sign(right)
    same = np.sign(left) * np.sign(right) > 0
    bound = np.inf if math.isinf(factor) else factor * np.minimum(np.abs(left), np.abs(right))
    return np.where(same, sign * np.minimum(np.maximum(sign * slopes, 0.0), bound), 0.0)


def _quartic(h, m, d0, d1, a0, a1) -> np.ndarray:
    """(5, k) coefficients, lowest power first, of the rate r(s) on s in [0, 1] (t = t_i + s h)
    with r(0) = d0, r(1) = d1, dr/dt = a0, a1 there and mean m (the angle's difference over h):
    the cubic Hermite interpolant plus c s^2 (1 - s)^2, whose mean is c / 30."""
    b0, b1 = a0 * h, a1 * h
    c2, c3 = 3 * (d1 - d0) - 2 * b0 - b1, 2 * (d0 - d1) + b0 + b1
    c = 30.0 * (m - (d0 + d1) / 2 - (b0 - b1) / 12)
    return np.array([d0, b0, c2 + c, c3 - 2 * c, c])


def _keeps_sign(coefficients: np.ndarray, m: float) -> bool:
    """True if the quartic (lowest power first) has the sign of m on [0, 1] (is zero for m = 0)."""
    scale = max(abs(m), *np.abs(coefficients[:2]))
    if m == 0.0:
        return not np.any(coefficients)
    derivative = np.arange(1, 5) * coefficients[1:]
    stationary = [r.real for r in np.roots(derivative[::-1]) if abs(r.imag) < 1e-12 and 0.0 < r.real < 1.0]
    at = np.r_[0.0, 1.0, stationary]
    values = np.polynomial.polynomial.polyval(at, coefficients)
    return float(np.min(np.sign(m) * values)) >= -1e-12 * scale


def _monotone(t: np.ndarray, theta: np.ndarray, rate: np.ndarray, accel: np.ndarray) -> np.ndarray:
    """(5, k) rate coefficients per row interval (``_quartic``) whose sign is that of the
    angle's change there: on an interval where it is not, the rates and accelerations of its
    two rows are halved (accelerations first, ``HALVINGS`` times, then zero; then the rates),
    until it is; zero rates and accelerations always give it (r = 30 m s^2 (1 - s)^2)."""
    h, rate, accel = np.diff(t), rate.copy(), accel.copy()
    m = np.diff(theta) / h
    ladder = [(0.5**k, 1.0) for k in range(1, HALVINGS + 1)] + [(0.0, 1.0)]
    ladder += [(0.0, 0.5**k) for k in range(1, HALVINGS + 1)] + [(0.0, 0.0)]
    changed = True
    while changed:
        changed = False
        for i in range(h.size):
            ends = [i, i + 1]
            if _keeps_sign(_quartic(h[i], m[i], *rate[ends], *accel[ends]), m[i]):
                continue
            for fa, fd in ladder:
                if _keeps_sign(_quartic(h[i], m[i], *(fd * rate[ends]), *(fa * accel[ends])), m[i]):
                    break
            rate[ends], accel[ends], changed = fd * rate[ends], fa * accel[ends], True
    return _quartic(h, m, rate[:-1], rate[1:], accel[:-1], accel[1:])


def _rate_table(t: np.ndarray, y: np.ndarray) -> tuple[PPoly, PPoly]:
    """(angle, rate) of a rate table (module docstring)."""
    secants = np.diff(y) / np.diff(t)
    slopes = _limited(secants, make_interp_spline(t, y, k=3).derivative()(t))
    slopes[-1] = 0.0
    h = np.diff(t)[None, :]
    d0, d1 = slopes[None, :-1], slopes[None, 1:]
    # the cubic Hermite interpolant in powers of (t - t_i), highest first
    cubic = np.vstack([(d0 + d1 - 2 * secants) / h**2, (3 * secants - 2 * d0 - d1) / h, d0, y[None, :-1]])
    rate = PPoly(cubic, t)
    return rate.antiderivative(), rate


def _angle_table(t: np.ndarray, y: np.ndarray) -> tuple[PPoly, PPoly]:
    """(angle, rate) of an angle table (module docstring)."""
    secants = np.diff(y) / np.diff(t)
    spline = make_interp_spline(t, y, k=5 if t.size >= 6 else 3)
    slopes = spline.derivative()(t)
    h0, h1 = t[1] - t[0], t[2] - t[1]
    slopes[0] = ((2 * h0 + h1) * secants[0] - h0 * secants[1]) / (h0 + h1)
    rate = _limited(secants, slopes, math.inf)  # _monotone bounds them
    rest = (np.r_[secants[0], secants] == 0.0) | (np.r_[secants, secants[-1]] == 0.0)
    accel = np.where(rest, 0.0, spline.derivative(2)(t))
    # where the rate is zero at a turn (or a start from rest) the rate leaves zero with the sign
    # of the next difference, so its slope has that sign too
    ahead = np.sign(np.r_[secants, secants[-1]])
    accel = np.where(rate == 0.0, ahead * np.maximum(ahead * accel, 0.0), accel)
    accel[-1] = 0.0
    s_powers = _monotone(t, y, rate, accel)
    h = np.diff(t)
    in_t = s_powers / h ** np.arange(5)[:, None]
    quartic = in_t[::-1]
    quintic = np.vstack([quartic / np.arange(5, 0, -1)[:, None], y[:-1]])
    return PPoly(quintic, t), PPoly(quartic, t)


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
        angle, rate = (_rate_table if self.column == "rate" else _angle_table)(t, y)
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
        """Derivative ``k`` of theta (0, 1, 2) at t, held after the last row (module docstring):
        the last row's angle (an angle table) exactly, moving on at the held rate."""
        scalar = isinstance(t, float)
        t = np.asarray(t, dtype=float)
        inside = np.minimum(t, self.end)
        after = t >= self.end
        value = self._splines[k](inside)
        if k == 0:
            last = self.values[-1] if self.column == "angle" else float(self._splines[0](self.end))
            value = np.where(after, last + self.final_rate * (t - self.end), value)
        elif k == 1:
            value = np.where(after, self.final_rate, value)
        else:
            value = np.where(after, 0.0, value)
        return float(value) if scalar else value

    @property
    def final_rate(self) -> float:
        """theta_dot at and after the last row, rad/s."""
        return self.values[-1] if self.column == "rate" else float(self._splines[1](self.end))

    def angle(self, t: ArrayLike) -> np.ndarray:
        return self._held(t, 0)

    def angular_velocity(self, t: ArrayLike) -> np.ndarray:
        return self._held(t, 1)

    def angular_acceleration(self, t: ArrayLike) -> np.ndarray:
        return self._held(t, 2)

    @property
    def max_rate(self) -> float:
        """Largest |theta_dot|: the rows' (a rate table: monotone between rows), or at the rows
        and the zeros of the acceleration between them (an interval where the acceleration is
        identically zero, at rest, has no root: scipy gives NaN there)."""
        if self.column == "rate":
            return float(np.abs(self.values).max())
        roots = self._splines[2].roots(extrapolate=False)
        candidates = np.r_[np.asarray(self.time), roots[np.isfinite(roots)]]
        return float(np.abs(self._splines[1](candidates)).max())

    @property
    def pieces(self) -> tuple[Piece, ...]:
        spacing = float(np.diff(self.time).min())
        return (Piece(self.end, False, spacing), Piece(math.inf, True))

    starts_with_step = False

    def interval_times(self, per_interval: int = 16) -> np.ndarray:
        """``per_interval`` + 1 evenly spaced times (s) in each row interval: what resolves the
        interpolant (whose features are no shorter than an interval)."""
        t = np.asarray(self.time)
        fine = t[:-1, None] + np.diff(t)[:, None] * np.linspace(0.0, 1.0, per_interval + 1)[None, :]
        return np.unique(fine)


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
