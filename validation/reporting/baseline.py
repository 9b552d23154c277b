"""A regenerated report against the one already in its folder (the committed one): which numbers moved.

Two builds on one machine are byte-identical (figures, pages, series; with 1 worker or 2, from an
empty store or a full one), but the linear models and the continuum's root take their last digits
from the BLAS kernel the processor selects (OpenBLAS's OPENBLAS_CORETYPE: up to 1.5e-10 of the peak
measured here, docs/design.md "Reproducible reports"), so on another machine the CSV files differ in their last
digits. As a regression baseline is compared (OpenFAST's r-test), a number is the same result when it
lies within a tolerance derived from its run's estimated error: ``ERROR_FRACTION`` of it, never below
``ROUND_OFF`` of the peak. A file within tolerance everywhere keeps the folder's bytes (``settle``), so
regenerating leaves a checkout unchanged; one that moved is rewritten and named with its largest move
(``Move``); ``report --check`` writes nothing and exits 1 on a move.
"""

from __future__ import annotations

import io
import re
from collections.abc import Collection, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

#: A regenerated number within this fraction of its run's estimated error (relative to the peak) is
#: the same result: far below what the estimate resolves, yet a change of a few hundredths of the
#: error bar is reported.
ERROR_FRACTION = 0.01
#: Nor is a difference below this fraction of the peak a move, whatever the estimate: 27 times the
#: largest spread measured between BLAS kernels (3.7e-10 of the peak, docs/data/blas-kernels.json).
ROUND_OFF = 1e-8
#: Summary columns that count (exact), and the errors (within ERROR_FRACTION of themselves, and not
#: below ROUND_OFF of the peak, or of the divergence time: an estimate near round-off is round-off).
_COUNTS = ("steps", "newton_failures", "step_reductions")
_ERRORS = {"estimated_error": None, "diverged_at_error_s": "diverged_at_s"}
_NUMBER = re.compile(r"([-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?)")


@dataclass(frozen=True)
class Move:
    """A file of the regenerated report that differs from the folder's beyond tolerance: ``what``
    says where (the largest move, or why the file cannot be compared)."""

    file: str
    what: str

    def __str__(self) -> str:
        return f"{self.file}: {self.what}"


@dataclass(frozen=True)
class Tolerances:
    """Each run's tolerance, relative to its peak, and its peaks (m) from the summary rows."""

    relative: dict[tuple[str, str], float]
    peaks: dict[tuple[str, str], float]

    @classmethod
    def of(cls, rows: pd.DataFrame, bounds: dict[str, float]) -> Tolerances:
        """From ``runs_table.summary_rows`` and each scene's ``run.verify_bound``: ``ERROR_FRACTION`` of the
        run's estimated error, or of the bound where it has none, at least ``ROUND_OFF``."""
        relative, peaks = {}, {}
        for row in rows.itertuples(index=False):
            error = row.estimated_error
            error = bounds[row.scene] if error is None or not np.isfinite(error) else error
            relative[row.scene, row.model] = max(ROUND_OFF, ERROR_FRACTION * error)
            peaks[row.scene, row.model] = float(row.max_abs_tip_transverse_m or 0.0)
        return cls(relative, peaks)

    def absolute(self, scene: str, model: str) -> float:
        """The tolerance of model's eta_B in ``scene``, m."""
        return self.relative.get((scene, model), ROUND_OFF) * self.peaks.get((scene, model), 0.0)


def _worst(old: np.ndarray, new: np.ndarray, tolerance) -> tuple[int, float] | None:
    """Index and size of the largest |new - old| beyond ``tolerance`` (NaN equals NaN), or None."""
    old, new = np.asarray(old, dtype=float), np.asarray(new, dtype=float)
    gap = np.abs(new - old)
    gap[np.isnan(old) & np.isnan(new)] = 0.0
    gap[np.isnan(gap)] = np.inf  # a value against a missing one
    excess = gap - np.nan_to_num(np.broadcast_to(tolerance, gap.shape), nan=0.0)
    if not excess.size or excess.max() <= 0.0:
        return None
    k = int(np.argmax(excess))
    return k, float(gap[k])


def _frame(data: bytes | str) -> pd.DataFrame:
    return pd.read_csv(io.BytesIO(data.encode() if isinstance(data, str) else data))


def _moved(label: str, old, new, tolerance: float) -> str:
    old, new = (value.item() if isinstance(value, np.generic) else value for value in (old, new))
    return f"{label}: {old!r} -> {new!r} (tolerance {tolerance:.2g})"


def _columns(old: pd.DataFrame, new: pd.DataFrame, tolerance, label) -> str | None:
    """The first column of two like frames with a move: text equal, numbers within ``tolerance(column)``."""
    if list(old.columns) != list(new.columns):
        added, gone = [c for c in new.columns if c not in old.columns], [c for c in old.columns if c not in new.columns]
        return f"columns changed (new: {', '.join(added) or '-'}; gone: {', '.join(gone) or '-'}; or reordered)"
    if len(old) != len(new):
        return f"{len(old)} rows -> {len(new)}"
    for column in old.columns:
        a, b = old[column], new[column]
        if pd.api.types.is_numeric_dtype(a) and pd.api.types.is_numeric_dtype(b):
            tol = tolerance(column, a)
            worst = _worst(a.to_numpy(), b.to_numpy(), tol)
            if worst is not None:
                k = worst[0]
                return _moved(f"{label(k)} {column}", a.iloc[k], b.iloc[k], float(np.broadcast_to(tol, a.shape)[k]))
        elif not a.fillna("").astype(str).equals(b.fillna("").astype(str)):
            k = int(np.argmax(a.fillna("").astype(str).to_numpy() != b.fillna("").astype(str).to_numpy()))
            return f"{label(k)} {column}: {a.iloc[k]!r} -> {b.iloc[k]!r}"
    return None


def _peak(column: pd.Series) -> float:
    values = np.abs(column.to_numpy(dtype=float))
    return float(np.nanmax(values)) if np.isfinite(values).any() else 0.0


def _series(old: pd.DataFrame, new: pd.DataFrame, scene: str, tol: Tolerances) -> str | None:
    """A scene's series (``model, time, outputs``): each model's column within its run's tolerance."""
    def tolerance(column, values):
        if column == "time":
            return ROUND_OFF * _peak(values)
        peaks = values.abs().groupby(old["model"]).transform("max").fillna(0.0).to_numpy(dtype=float)
        return old["model"].map(lambda m: tol.relative.get((scene, m), ROUND_OFF)).to_numpy(dtype=float) * peaks

    return _columns(old, new, tolerance, lambda k: f"{old['model'].iloc[k]} at t = {old['time'].iloc[k]:g} s")


def _differences(old: pd.DataFrame, new: pd.DataFrame, scene: str, tol: Tolerances) -> str | None:
    """A scene's eta_B differences ``a - b``: within the sum of the two runs' tolerances."""
    def tolerance(column, values):
        if column == "time":
            return ROUND_OFF * _peak(values)
        a, b = column.split(" - ")
        return tol.absolute(scene, a) + tol.absolute(scene, b)

    return _columns(old, new, tolerance, lambda k: f"t = {old['time'].iloc[k]:g} s")


def _summary(old: pd.DataFrame, new: pd.DataFrame, tol: Tolerances) -> str | None:
    """The table of runs: text and counts equal, errors within ``ERROR_FRACTION`` of themselves, peaks
    and differences within their runs' tolerances, divergence times within their estimate's."""
    keys = list(zip(old["scene"], old["model"]))

    def tolerance(column, values):
        if column in _COUNTS:
            return 0.0
        if column in _ERRORS:
            scale = 1.0 if _ERRORS[column] is None else np.abs(old[_ERRORS[column]].to_numpy(dtype=float))
            return np.maximum(ERROR_FRACTION * np.abs(values.to_numpy(dtype=float)), ROUND_OFF * scale)
        if column == "largest_difference_m":
            largest = {s: max(tol.absolute(s2, m) for s2, m in keys if s2 == s) for s, _ in keys}
            return np.array([tol.absolute(s, m) + largest[s] for s, m in keys])
        if column == "diverged_at_s" and "diverged_at_error_s" in old:
            error = old["diverged_at_error_s"].to_numpy(dtype=float)
            return np.maximum(ROUND_OFF * np.abs(values.to_numpy(dtype=float)), ERROR_FRACTION * np.nan_to_num(error))
        return np.array([tol.relative.get(key, ROUND_OFF) for key in keys]) * np.abs(values.to_numpy(dtype=float))

    return _columns(old, new, tolerance, lambda k: f"{keys[k][0]} {keys[k][1]}")


def _table(old: pd.DataFrame, new: pd.DataFrame) -> str | None:
    """Any other table (Table 1, Fig. 5, the studies): numbers within ``ROUND_OFF`` of their column's peak."""
    return _columns(old, new, lambda column, values: ROUND_OFF * _peak(values), lambda k: f"row {k + 1}")


def _text(old: str, new: str) -> str | None:
    """A page: the same words, each number printed alike within one unit of its last digit (integers equal)."""
    a, b = _NUMBER.split(old), _NUMBER.split(new)
    for k, (x, y) in enumerate(zip(a, b)):
        if x == y:
            continue
        if (k % 2 == 0 or not ("." in x or "e" in x.lower()) or _unit(x) != _unit(y)
                or abs(float(x) - float(y)) > _unit(x) * (1 + 1e-9)):
            context = "".join(a[max(0, k - 8):k])[-50:].replace("\n", " ")
            return f"its text changed after {context!r}: {x[:40]!r} -> {y[:40]!r}"
    return None if len(a) == len(b) else "its text changed at its end"


def _unit(token: str) -> float:
    """One unit in the last printed digit of a number token ('0.00123' -> 1e-05, '7.5e-06' -> 1e-07)."""
    mantissa, _, exponent = token.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 10.0 ** (int(exponent or 0) - decimals)


def compare(name: str, old: bytes, new: bytes | str, *, tol: Tolerances, scene: str | None = None,
            data_moved: bool = False) -> str | None:
    """What moved between the folder's ``old`` file ``name`` and the regenerated ``new`` one, or None.

    A figure (PNG, GIF) has not moved when its bytes are equal or, the drawing aside, when the data
    it is drawn from did not move (``data_moved`` False); ``scene`` names a scene's series file.
    """
    payload = new.encode() if isinstance(new, str) else new
    if payload == old:
        return None
    suffix = Path(name).suffix
    if suffix in (".png", ".gif"):
        return "the figure changed (drawn anew or from moved data)" if data_moved else None
    if suffix in (".md", ".html"):
        return _text(old.decode(), payload.decode())
    if suffix != ".csv":
        return "its bytes changed"
    try:
        a, b = _frame(old), _frame(payload)
    except (ValueError, pd.errors.ParserError) as error:
        return f"cannot be read as CSV ({error})"
    if name.endswith("_timeseries.csv") and scene is not None:
        return _series(a, b, scene, tol)
    if name.endswith("_differences.csv") and scene is not None:
        return _differences(a, b, scene, tol)
    if name == "summary.csv":
        return _summary(a, b, tol)
    return _table(a, b)


def settle(folder: Path, owned: Collection[str], files: Mapping[str, bytes | str], tol: Tolerances, *,
           scenes: Mapping[str, str] = {}, sources: Mapping[str, tuple[str, ...]] = {},
           moved: Collection[str] = ()) -> tuple[dict[str, bytes | str], list[Move]]:
    """Each of ``files`` as it is to be written: the folder's bytes where it has an ``owned`` file
    that did not move, else the regenerated content; and the moves.

    ``scenes``: the scene of each series file; ``sources``: the data files each figure is drawn
    from (a figure with none moves when its bytes change); ``moved``: files already found moved.
    Data files are settled before the figures drawn from them.
    """
    final: dict[str, bytes | str] = {}
    moves: list[Move] = []
    moved = set(moved)
    for name in sorted(files, key=lambda n: Path(n).suffix in (".png", ".gif")):
        path = folder / name
        if name not in owned or not path.is_file():
            what = "not in the folder's report"
        else:
            old = path.read_bytes()
            figure_sources = sources.get(name)
            what = compare(name, old, files[name], tol=tol, scene=scenes.get(name),
                           data_moved=figure_sources is None or any(s in moved for s in figure_sources))
        final[name] = files[name] if what else old
        if what:
            moves.append(Move(name, what))
            moved.add(name)
    return final, moves
