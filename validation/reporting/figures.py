"""Matplotlib figures of the report; each function returns a Figure and the data it shows.

Figures never run a model: they draw results handed to them by the report, which gets
them from the runner.
"""

from __future__ import annotations

import io
import textwrap

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from models.hub import HubProfile  # noqa: E402
from models.result import SimulationResult  # noqa: E402
from validation.pipeline.scene import OUTPUTS  # noqa: E402
from validation.pipeline.sweep import numeric  # noqa: E402

MODEL_STYLE = {
    "rsm": {"label": "linear RSM (paper)", "color": "tab:red", "linestyle": "-"},
    "rsm-stiffened": {"label": "linear RSM + geometric stiffness", "color": "tab:orange", "linestyle": "-."},
    "chain": {"label": "Exudyn rigid segment chain", "color": "tab:blue", "linestyle": "--"},
    "ancf": {"label": "Exudyn ANCF beam", "color": "tab:green", "linestyle": ":"},
    "beam2d": {"label": "Exudyn geometrically exact beam", "color": "tab:purple", "linestyle": (0, (5, 1))},
    "ffrf": {"label": "Exudyn floating frame, linear modes", "color": "tab:brown", "linestyle": (0, (3, 1, 1, 1))},
    "ffrf-stiffened": {"label": "Exudyn floating frame + geometric stiffness", "color": "tab:olive",
                       "linestyle": (0, (1, 1))},
}


def png(fig: Figure, dpi: int = 110) -> bytes:
    """The PNG file of ``fig``; the figure is closed."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    plt.close(fig)
    return buffer.getvalue()


CONTINUUM_STYLE = {"label": "continuum beam (reference)", "color": "black", "linestyle": "--"}
INEXTENSIBLE_STYLE = {"label": "continuum beam, inextensible", "color": "0.55", "linestyle": ":"}

# How far beyond the bounded models' range a diverging curve is drawn before it is clipped.
_CLIP_MARGIN = 1.6


def critical_rate_curve(curve: pd.DataFrame, table: pd.DataFrame) -> Figure:
    """Paper Fig. 5: theta'_cr against m_T.

    ``curve`` has columns tip_mass (kg), critical_rate and continuum (rad/s); ``table``
    has tip_mass and paper (rad/s), the Table 1 points.
    """
    fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
    ax.plot(curve["tip_mass"], curve["critical_rate"], color="tab:red", label="linear RSM, n = 20")
    ax.plot(curve["tip_mass"], curve["continuum"], color="black", linestyle="--", linewidth=1,
            label="continuum (clamped-free beam with tip mass)")
    ax.plot(table["tip_mass"], table["paper"], "o", color="tab:blue", label="paper, Table 1")
    ax.set_xlabel("tip mass $m_T$ [kg]")
    ax.set_ylabel(r"critical hub rate $\dot\theta_{cr}$ [rad/s]")
    ax.set_title("Critical hub rate of the linear model (paper Fig. 5)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return fig


def tip_response(
    title: str,
    results: dict[str, SimulationResult],
    hub: HubProfile,
    critical_rate: float | None,
    crosses_critical_at: float | None,
    outputs: tuple[str, ...] = OUTPUTS,
) -> Figure:
    """Paper Figs. 4, 6, 7 re-made: eta_B and xi_B - xi_B(0) (the scene's ``outputs``) of
    every model, hub rate on a second axis, the crossing of theta'_cr and the divergence of
    the linear model marked (``critical_rate`` None: the terms kept have no theta'_cr).

    A diverging curve is clipped to the range of the bounded ones, so it cannot squash them.
    A run without samples (lost with its worker) is not drawn.
    """
    results = {name: r for name, r in results.items() if r.time.size}
    axis_labels = {
        "tip_transverse": r"transverse tip deflection $\eta_B$ [m]",
        "tip_axial": r"axial tip displacement $\xi_B-\xi_B(0)$ [m]",
    }
    fig, axes = plt.subplots(len(outputs), 1, figsize=(7.5, 1.0 + 3.0 * len(outputs)), sharex=True,
                             layout="constrained", squeeze=False)
    axes = axes[:, 0]
    bounded = [r for r in results.values() if r.status == "ok"] or list(results.values())
    end_time = max(r.time[-1] for r in results.values())
    diverged = [name for name, r in results.items() if r.status == "diverged"]
    for ax, field in zip(axes, outputs):
        label = axis_labels[field]
        for name, result in results.items():
            style = MODEL_STYLE.get(name, {"label": name})
            ax.plot(result.time, getattr(result, field), **style)
            if result.status == "diverged":
                ax.axvline(result.diverged_at, color=style.get("color"), linewidth=0.8)
                # one above the other: two models can leave at the same time (rsm and ffrf)
                ax.annotate(f"{name} diverged, t = {result.diverged_at:.2f} s",
                            xy=(result.diverged_at, 0.0), xycoords=("data", "axes fraction"),
                            xytext=(4, 4 + 11 * diverged.index(name)), textcoords="offset points", fontsize=8,
                            color=style.get("color"))
        extent = max(float(np.abs(getattr(r, field)).max()) for r in bounded)
        if extent > 0:
            ax.set_ylim(-_CLIP_MARGIN * extent, _CLIP_MARGIN * extent)
        if crosses_critical_at is not None:
            ax.axvline(crosses_critical_at, color="gray", linestyle="-.", linewidth=0.8)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        rate_ax = ax.twinx()
        rates = _plot_hub_rate(rate_ax, hub, results, end_time)
        if critical_rate is not None:
            rate_ax.axhline(critical_rate, color="gray", linestyle="-.", linewidth=0.8,
                            label=rf"$\dot\theta_{{cr}}$ = {critical_rate:.3f} rad/s")
        rate_ax.set_ylabel(r"hub rate $\dot\theta$ [rad/s]", color="gray")
        rate_ax.set_ylim(1.15 * min(rates.min(), 0.0), 1.15 * max(rates.max(), critical_rate or 0.0, 1e-300))
    handles, labels = axes[0].get_legend_handles_labels()
    rate_handles, rate_labels = rate_ax.get_legend_handles_labels()
    fig.legend(handles + rate_handles, labels + rate_labels, fontsize=8, ncols=2 if len(results) > 4 else 3,
               loc="outside lower center")
    axes[-1].set_xlabel("time t [s]")
    axes[-1].set_xlim(0.0, end_time)
    fig.suptitle("\n".join(textwrap.wrap(title, 80)), fontsize=10)
    return fig


def model_differences(title: str, differences: pd.DataFrame) -> Figure:
    """|eta_B| differences between models over time on a log scale, so that a small
    discretisation difference and an exponential divergence show on one axis.

    ``differences`` has a column ``time`` (s) and one column per model pair, in m.
    """
    fig, ax = plt.subplots(figsize=(7.5, 3.6), layout="constrained")
    for column in differences.columns.drop("time"):
        ax.semilogy(differences["time"], np.abs(differences[column]), label=column)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(r"$|\Delta\eta_B|$ [m]")
    # below a nanometre the differences are round-off, not physics
    ax.set_ylim(bottom=1e-9)
    ax.set_title("\n".join(textwrap.wrap(title, 80)), fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def work_precision(title: str, rows: pd.DataFrame, error: str = "error_transverse") -> Figure:
    """Log-log solve time against error, one line per model and method (``series``),
    each model's Pareto front drawn over its points.

    ``rows`` are the bench rows of one scene (columns model, series, solve_time_s in s,
    ``error`` relative to the peak, pareto).
    """
    fig, ax = plt.subplots(figsize=(7.5, 5.0), layout="constrained")
    ok = rows[rows["status"].eq("ok") & rows[error].notna()]
    markers = "osD^v<>"
    for model, group in ok.groupby("model", sort=False):
        color = MODEL_STYLE.get(model, {}).get("color")
        for k, (series, line) in enumerate(group.groupby("series", sort=False)):
            line = line.sort_values("solve_time_s")
            ax.loglog(line[error], line["solve_time_s"], marker=markers[k % len(markers)],
                      color=color, alpha=0.45, linewidth=0.8, markersize=4, label=series)
        front = group[group["pareto"]].sort_values("solve_time_s")
        ax.loglog(front[error], front["solve_time_s"], color=color, linewidth=2.2,
                  label=f"{model}: Pareto front")
    ax.set_xlabel(f"error of {'η_B' if error == 'error_transverse' else 'ξ_B'}: "
                  "max |y − y_ref| / max |y_ref|")
    ax.set_ylabel("solve wall time [s] (median)")
    ax.set_title("\n".join(textwrap.wrap(title, 80)), fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    fig.legend(fontsize=7, ncols=3, loc="outside lower center")
    return fig


def scaling(rows: pd.DataFrame, slopes: dict[str, dict[str, float]]) -> Figure:
    """Log-log solve time (s) against n (segments, or ANCF elements), one line per series."""
    fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
    ran = rows[rows["status"].eq("ok")]
    for k, (series, group) in enumerate(ran.groupby("series", sort=False)):
        model = group["model"].iloc[0]
        color = MODEL_STYLE.get(model, {}).get("color")
        ax.loglog(group["count"], group["solve_time_s"], marker="os^D"[k % 4], color=color,
                  linestyle="-" if series == model else "--",  # a variant of the model
                  label=f"{series}: slope {slopes[series]['all']:.2f}")
    ax.set_xlabel("segments n (ANCF: elements)")
    ax.set_ylabel("solve wall time [s] (median)")
    ax.set_title("Cost against discretisation (window of fig4-wf2)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return fig


# --- sweeps -------------------------------------------------------------------------------

#: Colours of a run's status on the sweep maps.
STATUS_COLORS = {"ok": "tab:green", "diverged": "tab:red", "failed": "black"}
_PEAK_LABELS = {"max_abs_tip_transverse_m": r"peak $|\eta_B|$ [m]",
                "max_abs_tip_axial_m": r"peak $|\xi_B-\xi_B(0)|$ [m]"}


def _positions(values) -> tuple[np.ndarray, list[str]]:
    """Where a swept key's values sit on an axis: the values themselves if numbers, else 0, 1, ...
    (with the values as tick labels)."""
    if numeric(values):
        return np.asarray(values, dtype=float), []
    return np.arange(len(values), dtype=float), [str(v) for v in values]


def sweep_peaks(title: str, axis: tuple[str, list], rows: pd.DataFrame, critical_rate: float | None = None
                ) -> Figure:
    """1-D sweep: the peaks against the swept value, a line per model.

    ``axis``: (dotted key, its values); ``rows``: the sweep rows (columns key, model, status
    and the ``max_abs_*_m`` peaks in m). Crosses mark diverged runs (the peak before the bound
    was passed); failed runs are left out. ``critical_rate`` (rad/s): theta'_cr drawn as a
    vertical line (a rate sweep).
    """
    key, values = axis
    peaks = [c for c in _PEAK_LABELS if rows[c].notna().any()]
    fig, axes = plt.subplots(len(peaks), 1, figsize=(7.0, 1.2 + 2.8 * len(peaks)), sharex=True,
                             layout="constrained", squeeze=False)
    position, labels = _positions(values)
    where = dict(zip(map(repr, values), position))
    for ax, column in zip(axes[:, 0], peaks):
        for model, group in rows.groupby("model", sort=False):
            style = MODEL_STYLE.get(model, {"label": model})
            drawn = group[group["status"].isin(["ok", "diverged"])]
            x = np.array([where[repr(v)] for v in drawn[key]])
            order = np.argsort(x)
            ax.plot(x[order], drawn[column].to_numpy()[order], marker="o", markersize=4, **style)
            crossed = drawn["status"].to_numpy() == "diverged"
            ax.plot(x[crossed], drawn[column].to_numpy()[crossed], "x", color=style.get("color"), markersize=9)
        if critical_rate is not None:
            ax.axvline(critical_rate, color="gray", linestyle="-.", linewidth=0.8,
                       label=rf"$\dot\theta_{{cr}}$ = {critical_rate:.3f} rad/s")
        if (rows[column].dropna() > 0).all():
            ax.set_yscale("log")
        ax.set_ylabel(_PEAK_LABELS[column])
        ax.grid(True, which="both", alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    if labels:
        axes[-1, 0].set_xticks(position, labels)
    axes[-1, 0].set_xlabel(f"{key}  (x: diverged, peak before the bound)")
    fig.suptitle("\n".join(textwrap.wrap(title, 80)), fontsize=10)
    return fig


def _mesh(ax, values: np.ndarray, **style):
    """Cells centred on the indices (i, j) of the sorted values; NaN cells left blank."""
    rows, columns = values.shape
    return ax.pcolormesh(np.arange(columns), np.arange(rows), np.ma.masked_invalid(values), shading="nearest",
                         edgecolors="white", linewidth=0.5, **style)


def _map_axes(ax, x: tuple[str, list], y: tuple[str, list]) -> None:
    for axis, (key, values), ticks in ((ax.xaxis, x, ax.set_xticks), (ax.yaxis, y, ax.set_yticks)):
        ticks(np.arange(len(values)), [f"{v:.4g}" if numeric([v]) else str(v) for v in values])
        axis.set_label_text(key)


def _draw_curve(ax, x: tuple[str, list], y: tuple[str, list], curve: tuple[np.ndarray, np.ndarray] | None) -> None:
    """Draw ``curve`` (x values, y values) on a map whose cells sit at the indices of the sorted values."""
    if curve is None:
        return
    cx, cy = (np.interp(c, np.asarray(values, float), np.arange(len(values)), left=np.nan, right=np.nan)
              for c, (_, values) in zip(curve, (x, y)))
    ax.plot(cx, cy, color="white", linewidth=3.0)
    ax.plot(cx, cy, color="black", linewidth=1.4, linestyle="--", label=r"$\dot\theta_{cr}$ of the linear model")
    ax.legend(fontsize=8, loc="upper left")


def sweep_status_map(title: str, x: tuple[str, list], y: tuple[str, list], status: np.ndarray,
                     curve: tuple[np.ndarray, np.ndarray] | None = None) -> Figure:
    """2-D sweep: a model's status per point, with the theta'_cr curve.

    ``x``, ``y``: (dotted key, sorted values); ``status[j, i]`` is the status at (x_i, y_j)
    (None where the model did not run); ``curve``: x and y values of theta'_cr = hub rate.
    """
    names = list(STATUS_COLORS)
    codes = np.array([[names.index(s) if s in names else np.nan for s in row] for row in status], dtype=float)
    fig, ax = plt.subplots(figsize=(6.8, 4.8), layout="constrained")
    cmap = ListedColormap([STATUS_COLORS[n] for n in names])
    _mesh(ax, codes, cmap=cmap, vmin=-0.5, vmax=len(names) - 0.5)
    _map_axes(ax, x, y)
    handles = [Patch(color=STATUS_COLORS[n], label=n) for n in names if (status == n).any()]
    _draw_curve(ax, x, y, curve)
    fig.legend(handles=handles, fontsize=8, ncols=len(handles), loc="outside lower center")
    ax.set_title("\n".join(textwrap.wrap(title, 70)), fontsize=10)
    return fig


def sweep_value_map(title: str, x: tuple[str, list], y: tuple[str, list], values: np.ndarray, label: str,
                    curve: tuple[np.ndarray, np.ndarray] | None = None, centre: float | None = None) -> Figure:
    """2-D sweep: a number per point (NaN: not defined there, left blank), annotated.

    ``x``, ``y``, ``curve`` as for ``sweep_status_map``; ``values[j, i]`` at (x_i, y_j), with the
    colour bar's ``label``. ``centre``: a diverging colour map symmetric about this value (a
    difference); else sequential.
    """
    fig, ax = plt.subplots(figsize=(6.8, 4.8), layout="constrained")
    if centre is None:
        mesh = _mesh(ax, values, cmap="viridis")
    else:
        span = float(np.nanmax(np.abs(values - centre))) if np.isfinite(values).any() else 1.0
        mesh = _mesh(ax, values, cmap="RdBu_r", vmin=centre - span, vmax=centre + span)
    if values.size <= 144:
        for (j, i), value in np.ndenumerate(values):
            if np.isfinite(value):
                ax.text(i, j, f"{value:.3g}", ha="center", va="center", fontsize=7)
    _map_axes(ax, x, y)
    _draw_curve(ax, x, y, curve)
    fig.colorbar(mesh, ax=ax, label=label)
    ax.set_title("\n".join(textwrap.wrap(title, 70)), fontsize=10)
    return fig


def campbell_diagram(title: str, points: pd.DataFrame, critical: dict[str, float], omega_s: float | None = None
                     ) -> Figure:
    """Campbell diagram: frequency against hub rate, one colour per model, one line per mode,
    the continuum dashed in black (the inextensible one dotted in grey), the per-revolution lines omega = k theta' (1P-3P) as a
    rotor engineer draws them, and theta'_cr where a linear branch reaches zero.

    ``points`` has columns model (a model, ``continuum``, or any other name of a line),
    rate (rad/s), mode, frequency (rad/s, NaN if unstable) and method; ``critical`` is
    theta'_cr (rad/s) per line that has one; with
    ``omega_s`` (rad/s) both axes are divided by it (dimensionless).
    """
    scale = 1.0 if omega_s is None else omega_s
    # a line that is no model (a term set of the lesson) takes the next colour of the cycle
    colours = iter(plt.rcParams["axes.prop_cycle"].by_key()["color"])
    references = {"continuum": CONTINUUM_STYLE, "continuum-inextensible": INEXTENSIBLE_STYLE}
    styles = {model: MODEL_STYLE.get(model) or references.get(model)
              or {"label": model, "color": next(colours), "linestyle": "-"} for model in points["model"].unique()}
    fig, ax = plt.subplots(figsize=(7.5, 5.2), layout="constrained")
    top = np.nanmax(points["frequency"]) / scale
    right = points["rate"].max() / scale
    for k in (1, 2, 3):
        ax.plot([0, right], [0, k * right], color="0.8", linewidth=0.8, zorder=0)
        if k * right < 1.05 * top:
            ax.annotate(f"{k}P", (right, k * right), fontsize=7, color="0.5", xytext=(2, 0), textcoords="offset points")
    for model, group in points.groupby("model", sort=False):
        style = styles[model]
        identified = (group["method"] == "identified").any()
        for k, (mode, line) in enumerate(group.groupby("mode")):
            rates, values = line["rate"].to_numpy(), line["frequency"].to_numpy()
            if mode == 1 and model in critical:
                # the branch reaches zero at theta'_cr, between the sampled rates
                order = np.argsort(np.r_[rates, critical[model]])
                rates, values = np.r_[rates, critical[model]][order], np.r_[values, 0.0][order]
            ax.plot(rates / scale, values / scale, color=style["color"], linestyle=style["linestyle"],
                    linewidth=1.2, marker="o" if identified else None, markersize=3.5,
                    label=style["label"] + (" (identified)" if identified else "") if k == 0 else None)
    for model, rate in critical.items():
        color = styles[model]["color"]
        ax.axvline(rate / scale, color=color, linestyle=":", linewidth=0.9)
        ax.plot([rate / scale], [0.0], "x", color=color, markersize=8, markeredgewidth=2)
        ax.annotate(rf"$\dot\theta_{{cr}}$ = {rate / scale:.3g}", (rate / scale, 0.0), xytext=(4, 6),
                    textcoords="offset points", color=color, fontsize=8)
    unit = r"/ $\omega_s$" if omega_s is not None else "[rad/s]"
    ax.set_xlabel(rf"hub rate $\dot\theta$ {unit}")
    ax.set_ylabel(rf"in-plane bending frequency $\omega_k$ (rotating frame) {unit}")
    ax.set_xlim(0.0, right)
    ax.set_ylim(0.0, 1.05 * top)
    ax.set_title("\n".join(textwrap.wrap(title, 80)), fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    return fig


def curves(title: str, series: dict[str, tuple[np.ndarray, np.ndarray]], xlabel: str, ylabel: str,
           styles: dict[str, dict] | None = None) -> Figure:
    """Line plot of ``series`` (label -> (x, y)), each in ``styles`` (label -> matplotlib
    keywords) or in the model's style when the label is a model."""
    styles = styles or {}
    fig, ax = plt.subplots(figsize=(7.5, 4.2), layout="constrained")
    for label, (x, y) in series.items():
        style = styles.get(label) or MODEL_STYLE.get(label, {})
        ax.plot(x, y, **({"label": label} | style))
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title("\n".join(textwrap.wrap(title, 80)), fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def tension_profile(title: str, continuum: dict[str, tuple[np.ndarray, np.ndarray]],
                    joints: dict[str, tuple[np.ndarray, np.ndarray]],
                    frequency: dict[str, tuple[np.ndarray, np.ndarray]]) -> Figure:
    """Left: the steady centrifugal tension per squared rate, P(x) / theta'^2 (kg m), along the
    beam (``continuum``: label -> (x m, P / W^2)) with the joint forces of the stiffened
    segment model as points (``joints``, same labels); right: mode 1 against the rate with and
    without the tension (``frequency``: label -> (rates rad/s, omega_1 rad/s))."""
    fig, (left, right) = plt.subplots(1, 2, figsize=(9.5, 4.0), layout="constrained")
    for k, (label, (x, tension)) in enumerate(continuum.items()):
        colour = f"C{k}"
        left.plot(x, tension, color=colour, label=f"continuum, {label}")
        left.plot(*joints[label], "o", color=colour, markersize=3.5, label=f"rsm-stiffened joints, {label}")
    left.set_xlabel("distance from the clamp x [m]")
    left.set_ylabel(r"$P(x)\,/\,\dot\theta^2$ [kg m]")
    left.set_title("centrifugal axial force along the beam", fontsize=9)
    for label, (rates, omega) in frequency.items():
        right.plot(rates, omega, label=label)
    right.set_xlabel(r"hub rate $\dot\theta$ [rad/s]")
    right.set_ylabel(r"$\omega_1$ (rotating frame) [rad/s]")
    right.set_title("what the tension does to mode 1 (continuum)", fontsize=9)
    right.set_ylim(bottom=0.0)
    for ax in (left, right):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("\n".join(textwrap.wrap(title, 90)), fontsize=10)
    return fig


def _plot_hub_rate(ax, hub, results: dict[str, SimulationResult], end_time: float) -> np.ndarray:
    """The hub rate on ``ax``: the prescribed profile's, one gray line, or, on a torque-driven
    hub, each model's own (its colour, dotted); returns the rates drawn (rad/s)."""
    if isinstance(hub, HubProfile):
        t = np.linspace(0.0, end_time, 400)
        rate = np.asarray(hub.angular_velocity(t), dtype=float)
        ax.plot(t, rate, color="gray", linewidth=0.8, label=r"hub rate $\dot\theta$")
        return rate
    drawn = [np.zeros(1)]
    for name, result in results.items():
        style = MODEL_STYLE.get(name, {})
        ax.plot(result.time, result.hub_rate, color=style.get("color"), linestyle=":", linewidth=1.0,
                label=rf"hub rate $\dot\theta$, {name}")
        drawn.append(result.hub_rate)
    return np.concatenate(drawn)


#: Resolution of the animation: 110 dots an inch, as ``png``, fonts in points stay as legible.
_ANIMATION_DPI = 110


def beam_animation(title: str, results: dict[str, SimulationResult], hub: HubProfile,
                   critical_rate: float | None, frames: np.ndarray, extent: float) -> bytes:
    """GIF of the centre lines (``SimulationResult.shape``) in the rotating frame at the times
    ``frames`` (s), true to scale; a run that stopped early is named with its status from
    then on; eta is drawn within +-``extent`` m. Drawn about 950 px wide, the width of the page's
    text, with the legend below the axes: it stays legible in a browser 1280 px wide."""
    import tempfile
    from pathlib import Path

    from matplotlib.animation import FuncAnimation, PillowWriter

    fig, ax = plt.subplots(figsize=(8.6, 3.7), layout="constrained")
    reach = max(float(result.shape[..., 0].max()) for result in results.values())
    lines = {name: ax.plot([], [], linewidth=2, **MODEL_STYLE.get(name, {"label": name}))[0] for name in results}
    ax.plot([0.0, reach], [0.0, 0.0], color="0.75", linewidth=0.8, zorder=0)
    ax.set_xlim(0.0, 1.05 * reach)
    ax.set_ylim(-extent, extent)
    ax.set_aspect("equal")
    ax.set_xlabel(r"$\xi$ [m] (rotating frame)")
    ax.set_ylabel(r"$\eta$ [m]")
    ax.grid(True, alpha=0.3)
    fig.legend(fontsize=10, ncols=len(results), loc="outside lower center")
    label = ax.set_title("", fontsize=11)
    ended = ax.text(0.99, 0.96, "", ha="right", va="top", transform=ax.transAxes, fontsize=10)

    def draw(t: float):
        gone = []
        for name, result in results.items():
            if t <= result.time[-1] + 1e-9:
                k = int(np.searchsorted(result.time, t - 1e-9))
                lines[name].set_data(result.shape[k, :, 0], result.shape[k, :, 1])
            else:
                lines[name].set_data([], [])
                gone.append(f"{name}: {result.status} at t = {result.time[-1]:.2f} s")
        ended.set_text("\n".join(gone))
        rate = (float(hub.angular_velocity(t)) if isinstance(hub, HubProfile) else
                float(np.interp(t, *next((r.time, r.hub_rate) for r in results.values()))))
        versus = ("" if critical_rate is None else ("> " if rate > critical_rate else "< ")
                  + rf"$\dot\theta_{{cr}}$ = {critical_rate:.2f} rad/s")
        label.set_text(f"{title}\nt = {t:5.1f} s, hub rate {rate:.2f} rad/s " + versus)
        return [*lines.values(), ended]

    animation = FuncAnimation(fig, draw, frames=list(frames), blit=False)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "animation.gif"
        animation.save(path, writer=PillowWriter(fps=12), dpi=_ANIMATION_DPI)
        plt.close(fig)
        return path.read_bytes()
