"""Matplotlib figures of a sweep: its peaks against one swept key, and maps over two.

Axes are labelled in words and units from the scene-key table (``validation.pipeline.scene_keys``),
not by dotted key. Points that are not verified (their ``verified`` false: the estimated error
beyond ``run.verify_bound``, or none could be made) are open markers on the peaks and hatched
cells on the maps, as the legend says. The maps of a ratio or a difference use a diverging colour
map centred on equality whose range, stated on the colour bar, spans at least ``MIN_SPAN`` of
it either way, so a difference of a few tenths of a per cent stays pale; a cell's label is dark
or light by the colour under it and is moved within its cell clear of the theta'_cr curve.
"""

from __future__ import annotations

import textwrap

import numpy as np
import pandas as pd
from matplotlib import pyplot as plt
from matplotlib.colors import ListedColormap, Normalize
from matplotlib.figure import Figure
from matplotlib.patches import Patch, Rectangle

from validation.pipeline.scene_keys import axis_label
from validation.pipeline.sweep import numeric
from validation.reporting.palette import MODEL_STYLE

#: Colours of a run's status on the sweep maps.
STATUS_COLORS = {"ok": "tab:green", "diverged": "tab:red", "failed": "black"}
PEAK_LABELS = {"max_abs_tip_transverse_m": r"peak $|\eta_B|$ [m]",
               "max_abs_tip_axial_m": r"peak $|\xi_B-\xi_B(0)|$ [m]"}
#: Least half-range of a map's colour scale, relative to equality (a ratio's 1, a difference's
#: 0): the default ``run.verify_bound``, so differences within what a run is verified to are pale.
MIN_SPAN = 0.01
#: Maps with at most this many cells get a label in each.
MAX_LABELLED_CELLS = 144
#: Where a cell's label may sit, as offsets from the cell's centre (cells are 1 x 1), in order of
#: preference: the centre, then its upper and lower, left and right parts.
LABEL_PLACES = ((0.0, 0.0), (0.0, 0.3), (0.0, -0.3), (-0.22, 0.3), (0.22, -0.3), (-0.22, -0.3), (0.22, 0.3))
#: The hatch and the legend's words for a point that is not verified.
HATCH = "////"
UNVERIFIED = "hatched: not verified\n(estimated error beyond run.verify_bound, or none)"
#: Least gap (cells) between a cell's label and the theta'_cr curve, beyond the label's extent:
#: the curve's white outline.
LABEL_GAP = 0.05
_CURVE_LABEL = r"$\dot\theta_{cr}$ of the linear model"


def _positions(values) -> tuple[np.ndarray, list[str]]:
    """Where a swept key's values sit on an axis: the values themselves if numbers, else 0, 1, ...
    (with the values as tick labels)."""
    if numeric(values):
        return np.asarray(values, dtype=float), []
    return np.arange(len(values), dtype=float), [str(v) for v in values]


def sweep_peaks(title: str, axis: tuple[str, list], rows: pd.DataFrame, critical_rate: float | None = None
                ) -> Figure:
    """1-D sweep: the peaks against the swept value, a line per model.

    ``axis``: (dotted key, its values); ``rows``: the sweep rows (columns key, model, status,
    verified and the ``max_abs_*_m`` peaks in m). Crosses mark diverged runs (the peak before
    the bound was passed), open markers runs not verified; failed runs are left out.
    ``critical_rate`` (rad/s): theta'_cr drawn as a vertical line (a rate sweep).
    """
    key, values = axis
    peaks = [c for c in PEAK_LABELS if rows[c].notna().any()]
    fig, axes = plt.subplots(len(peaks), 1, figsize=(7.0, 1.6 + 2.8 * len(peaks)), sharex=True,
                             layout="constrained", squeeze=False)
    position, labels = _positions(values)
    where = dict(zip(map(repr, values), position))
    for ax, column in zip(axes[:, 0], peaks):
        for model, group in rows.groupby("model", sort=False):
            style = MODEL_STYLE.get(model, {"label": model})
            drawn = group[group["status"].isin(["ok", "diverged"])]
            x = np.array([where[repr(v)] for v in drawn[key]])
            y = drawn[column].to_numpy()
            order = np.argsort(x)
            ax.plot(x[order], y[order], marker="o", markersize=4, **style)
            doubtful = drawn["verified"].eq(False).to_numpy(dtype=bool)  # None (not checked) is not False
            ax.plot(x[doubtful], y[doubtful], "o", markersize=7, markerfacecolor="white", color=style.get("color"))
            crossed = drawn["status"].to_numpy() == "diverged"
            ax.plot(x[crossed], y[crossed], "x", color=style.get("color"), markersize=9)
        if critical_rate is not None:
            ax.axvline(critical_rate, color="gray", linestyle="-.", linewidth=0.8,
                       label=rf"$\dot\theta_{{cr}}$ = {critical_rate:.4g} rad/s")
        if (rows[column].dropna() > 0).all():
            ax.set_yscale("log")
        ax.set_ylabel(PEAK_LABELS[column])
        ax.grid(True, which="both", alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    if labels:
        axes[-1, 0].set_xticks(position, labels)
    axes[-1, 0].set_xlabel(axis_label(key))
    fig.suptitle("\n".join(textwrap.wrap(title, 80)), fontsize=10)
    fig.supxlabel("x: diverged (the peak before the bound); open marker: not verified", fontsize=8)
    return fig


def _mesh(ax, values: np.ndarray, **style):
    """Cells centred on the indices (i, j) of the sorted values; NaN cells left blank."""
    rows, columns = values.shape
    return ax.pcolormesh(np.arange(columns), np.arange(rows), np.ma.masked_invalid(values), shading="nearest",
                         edgecolors="white", linewidth=0.5, **style)


def _map_axes(ax, x: tuple[str, list], y: tuple[str, list]) -> None:
    for axis, (key, values), ticks in ((ax.xaxis, x, ax.set_xticks), (ax.yaxis, y, ax.set_yticks)):
        ticks(np.arange(len(values)), [f"{v:.4g}" if numeric([v]) else str(v) for v in values])
        axis.set_label_text(axis_label(key))


def _curve_indices(x: tuple[str, list], y: tuple[str, list], curve: tuple[np.ndarray, np.ndarray] | None
                   ) -> tuple[np.ndarray, np.ndarray] | None:
    """``curve`` (x values, y values) on a map whose cells sit at the indices of the sorted values
    (NaN outside the swept range)."""
    if curve is None:
        return None
    cx, cy = (np.interp(c, np.asarray(values, float), np.arange(len(values)), left=np.nan, right=np.nan)
              for c, (_, values) in zip(curve, (x, y)))
    return cx, cy


def _draw_curve(ax, indices: tuple[np.ndarray, np.ndarray] | None) -> list:
    """Draw the theta'_cr curve (``_curve_indices``); its legend handle, if drawn."""
    if indices is None:
        return []
    ax.plot(*indices, color="white", linewidth=3.0)
    (line,) = ax.plot(*indices, color="black", linewidth=1.4, linestyle="--", label=_CURVE_LABEL)
    return [line]


def _mark_unverified(ax, unverified: np.ndarray | None, colours: np.ndarray) -> list:
    """Hatch the cells of ``unverified`` ([j, i] booleans), the hatch dark or light against the
    cell's colour (``colours``: RGBA per cell); its legend handle, if any."""
    if unverified is None or not unverified.any():
        return []
    for (j, i) in zip(*np.nonzero(unverified)):
        ax.add_patch(Rectangle((i - 0.5, j - 0.5), 1.0, 1.0, fill=False, hatch=HATCH, linewidth=0.0,
                               edgecolor=_ink(colours[j, i], faint=True)))
    return [Patch(facecolor="white", edgecolor="0.3", hatch=HATCH, label=UNVERIFIED)]


def _ink(rgba, faint: bool = False) -> str:
    """Black or white, whichever reads on the colour ``rgba`` (by its relative luminance, WCAG)."""
    linear = [c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in rgba[:3]]
    light = 0.2126 * linear[0] + 0.7152 * linear[1] + 0.0722 * linear[2] > 0.18
    if faint:
        return "0.25" if light else "0.85"
    return "black" if light else "white"


def _legend(fig: Figure, handles: list) -> None:
    if handles:  # below the axes, where it covers no cell
        fig.legend(handles=handles, fontsize=8, ncols=min(len(handles), 2), loc="outside lower center")


def _title(ax, title: str) -> None:
    ax.set_title("\n".join(textwrap.wrap(title, 70)), fontsize=10)


def sweep_status_map(title: str, x: tuple[str, list], y: tuple[str, list], status: np.ndarray,
                     curve: tuple[np.ndarray, np.ndarray] | None = None, unverified: np.ndarray | None = None
                     ) -> Figure:
    """2-D sweep: a model's status per point, with the theta'_cr curve.

    ``x``, ``y``: (dotted key, sorted values); ``status[j, i]`` is the status at (x_i, y_j)
    (None where the model did not run); ``curve``: x and y values of theta'_cr = hub rate;
    ``unverified[j, i]``: the point is not verified (hatched).
    """
    names = list(STATUS_COLORS)
    codes = np.array([[names.index(s) if s in names else np.nan for s in row] for row in status], dtype=float)
    fig, ax = plt.subplots(figsize=(6.8, 5.2), layout="constrained")
    cmap = ListedColormap([STATUS_COLORS[n] for n in names])
    norm = Normalize(-0.5, len(names) - 0.5)
    _mesh(ax, codes, cmap=cmap, norm=norm)
    _map_axes(ax, x, y)
    handles = [Patch(color=STATUS_COLORS[n], label=n) for n in names if (status == n).any()]
    handles += _draw_curve(ax, _curve_indices(x, y, curve))
    handles += _mark_unverified(ax, unverified, cmap(norm(np.nan_to_num(codes))))
    _legend(fig, handles)
    _title(ax, title)
    return fig


def sweep_value_map(title: str, x: tuple[str, list], y: tuple[str, list], values: np.ndarray, label: str,
                    curve: tuple[np.ndarray, np.ndarray] | None = None, centre: float = 0.0,
                    unverified: np.ndarray | None = None, percent: bool = False) -> Figure:
    """2-D sweep: a ratio (``centre`` 1) or a relative difference (``centre`` 0) per point (NaN:
    not defined there, left blank), each cell labelled (at most ``MAX_LABELLED_CELLS``).

    ``x``, ``y``, ``curve``, ``unverified`` as for ``sweep_status_map``; ``values[j, i]`` at
    (x_i, y_j). The colour map diverges from ``centre`` over at least ``MIN_SPAN`` either way,
    its range named on the colour bar beside ``label``; ``percent``: values shown in per cent.
    """
    scale = 100.0 if percent else 1.0
    shown, middle = values * scale, centre * scale
    deviation = np.abs(shown - middle)
    span = max(float(np.nanmax(deviation)) if np.isfinite(shown).any() else 0.0, MIN_SPAN * scale)
    unit = " %" if percent else ""
    fig, ax = plt.subplots(figsize=(6.8, 5.2), layout="constrained")
    norm = Normalize(middle - span, middle + span)
    mesh = _mesh(ax, shown, cmap="RdBu_r", norm=norm)
    _map_axes(ax, x, y)
    indices = _curve_indices(x, y, curve)
    handles = _draw_curve(ax, indices)
    colours = mesh.cmap(norm(np.nan_to_num(shown, nan=middle)))
    if unverified is not None:  # a blank cell shows nothing to doubt
        unverified = unverified & np.isfinite(shown)
    handles += _mark_unverified(ax, unverified, colours)
    fig.colorbar(mesh, ax=ax, label=f"{label}\ncolour range {middle - span:.3g} to {middle + span:.3g}{unit}")
    _legend(fig, handles)
    _title(ax, title)
    if shown.size <= MAX_LABELLED_CELLS:
        _label_cells(fig, ax, shown, colours, indices, "{:.2g}" if percent else "{:.4g}")
    return fig


def _label_cells(fig: Figure, ax, shown: np.ndarray, colours: np.ndarray,
                 curve: tuple[np.ndarray, np.ndarray] | None, spec: str) -> None:
    """Each finite cell's value, in ink that reads on its colour, at the first of ``LABEL_PLACES``
    whose text the theta'_cr curve (indices) does not cross (else the one farthest from it)."""
    fig.canvas.draw()  # lays the figure out, so the texts' extents are known; then kept as it is
    fig.set_layout_engine("none")
    line = _dense(curve)
    renderer = fig.canvas.get_renderer()
    to_data = ax.transData.inverted()
    for (j, i), value in np.ndenumerate(shown):
        if not np.isfinite(value):
            continue
        ink = _ink(colours[j, i])
        # on a patch of the cell's own colour, so a hatch does not run through the digits
        text = ax.text(i, j, spec.format(value), ha="center", va="center", fontsize=7, color=ink,
                       bbox={"facecolor": colours[j, i], "edgecolor": "none", "pad": 1.0})
        best, clearance = None, -np.inf
        for dx, dy in LABEL_PLACES:
            text.set_position((i + dx, j + dy))
            box = to_data.transform(text.get_window_extent(renderer).expanded(1.15, 1.3))
            gap = _clearance(line, box)
            if gap > clearance:
                best, clearance = (i + dx, j + dy), gap
            if gap > LABEL_GAP:
                break
        text.set_position(best)


def _dense(curve: tuple[np.ndarray, np.ndarray] | None, per_segment: int = 12) -> np.ndarray:
    """The curve's polyline sampled ``per_segment`` times a segment, as (k, 2) points (none: empty)."""
    if curve is None:
        return np.empty((0, 2))
    points = np.column_stack(curve)
    points = points[np.isfinite(points).all(axis=1)]
    if len(points) < 2:
        return points
    t = np.linspace(0.0, 1.0, per_segment, endpoint=False)
    segments = points[:-1, None, :] + t[None, :, None] * (points[1:] - points[:-1])[:, None, :]
    return np.vstack([segments.reshape(-1, 2), points[-1:]])


def _clearance(line: np.ndarray, box: np.ndarray) -> float:
    """How far (data units) the sampled ``line`` passes outside the box ``[[x0, y0], [x1, y1]]``:
    > 0 clear of it, <= 0 through it; inf without a line."""
    if not len(line):
        return np.inf
    low, high = box.min(axis=0), box.max(axis=0)
    outside = np.maximum(low - line, line - high).max(axis=1)  # > 0 for a point outside the box
    return float(outside.min())
