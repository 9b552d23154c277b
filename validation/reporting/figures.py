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
from matplotlib.figure import Figure  # noqa: E402

from models.hub import HubProfile  # noqa: E402
from models.result import SimulationResult  # noqa: E402
from validation.pipeline.scene import OUTPUTS  # noqa: E402
from validation.reporting import palette  # noqa: E402
from validation.reporting.palette import CONTINUUM_STYLE  # noqa: E402


def png(fig: Figure, dpi: int = 110) -> bytes:
    """The PNG file of ``fig``, without the Matplotlib version in its metadata (so the bytes follow
    the drawing, not the installed version: baseline.settle compares a figure without data by its
    bytes); the figure is closed."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi, metadata={"Software": None})
    plt.close(fig)
    return buffer.getvalue()


# How far beyond the bounded models' range a diverging curve is drawn before it is clipped.
_CLIP_MARGIN = 1.6


def critical_rate_curve(curve: pd.DataFrame, table: pd.DataFrame) -> Figure:
    """Paper Fig. 5: theta'_cr against m_T.

    ``curve`` has columns tip_mass (kg), critical_rate and continuum (rad/s); ``table``
    has tip_mass and paper (rad/s), the Table 1 points.
    """
    fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
    ax.plot(curve["tip_mass"], curve["critical_rate"], color=palette.model_colour("rsm"), label="linear RSM, n = 20")
    ax.plot(curve["tip_mass"], curve["continuum"], color=CONTINUUM_STYLE["color"], linestyle="--", linewidth=1,
            label="continuum (clamped-free beam with tip mass)")
    ax.plot(table["tip_mass"], table["paper"], "o", color=palette.NEUTRAL[0], markerfacecolor="none",
            label="paper, Table 1")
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
    styles = palette.styles(results)
    for ax, field in zip(axes, outputs):
        label = axis_labels[field]
        for name, result in results.items():
            style = styles[name]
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
            ax.axvline(crosses_critical_at, color=palette.HUB_COLOUR, linestyle="-.", linewidth=0.8)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        rate_ax = ax.twinx()
        rates = _plot_hub_rate(rate_ax, hub, results, end_time)
        if critical_rate is not None:
            rate_ax.axhline(critical_rate, color=palette.HUB_COLOUR, linestyle="-.", linewidth=0.8,
                            label=rf"$\dot\theta_{{cr}}$ = {critical_rate:.4g} rad/s")
        rate_ax.set_ylabel(r"hub rate $\dot\theta$ [rad/s]", color=palette.HUB_COLOUR)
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

    ``differences`` has a column ``time`` (s) and one column per model pair ``"A - B"``, in m,
    drawn in A's colour with B's line style (``palette.difference_style``).
    """
    fig, ax = plt.subplots(figsize=(7.5, 3.6), layout="constrained")
    for column in differences.columns.drop("time"):
        ax.semilogy(differences["time"], np.abs(differences[column]), **palette.difference_style(column))
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(r"$|\Delta\eta_B|$ [m]")
    # below a nanometre the differences are round-off, not physics
    ax.set_ylim(bottom=1e-9)
    ax.set_title("\n".join(textwrap.wrap(title, 80)), fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, title=palette.DIFFERENCE_RULE, title_fontsize=8)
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
        color = palette.model_colour(model)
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
        color = palette.model_colour(model)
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
    # a line that is no model (a term set of the lesson) takes the next neutral colour
    styles = palette.styles(points["model"].unique())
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
    styles = palette.styles(label for label in series if label not in (styles or {})) | (styles or {})
    fig, ax = plt.subplots(figsize=(7.5, 4.2), layout="constrained")
    for label, (x, y) in series.items():
        ax.plot(x, y, **({"label": label} | styles[label]))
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
        colour = palette.NEUTRAL[k % len(palette.NEUTRAL)]
        left.plot(x, tension, color=colour, label=f"continuum, {label}")
        left.plot(*joints[label], "o", color=colour, markersize=3.5, label=f"rsm-stiffened joints, {label}")
    left.set_xlabel("distance from the clamp x [m]")
    left.set_ylabel(r"$P(x)\,/\,\dot\theta^2$ [kg m]")
    left.set_title("centrifugal axial force along the beam", fontsize=9)
    for k, (label, (rates, omega)) in enumerate(frequency.items()):
        right.plot(rates, omega, label=label, **palette.neutral(k))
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
        ax.plot(t, rate, color=palette.HUB_COLOUR, linewidth=0.8, label=r"hub rate $\dot\theta$")
        return rate
    drawn = [np.zeros(1)]
    styles = palette.styles(results)
    for name, result in results.items():
        ax.plot(result.time, result.hub_rate, color=styles[name]["color"], linestyle=":", linewidth=1.0,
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
    styles = palette.styles(results)
    lines = {name: ax.plot([], [], linewidth=2, **styles[name])[0] for name in results}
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
                  + rf"$\dot\theta_{{cr}}$ = {critical_rate:.3g} rad/s")
        label.set_text(f"{title}\nt = {t:5.1f} s, hub rate {rate:.3g} rad/s " + versus)
        return [*lines.values(), ended]

    animation = FuncAnimation(fig, draw, frames=list(frames), blit=False)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "animation.gif"
        animation.save(path, writer=PillowWriter(fps=12), dpi=_ANIMATION_DPI)
        plt.close(fig)
        return path.read_bytes()
