"""One palette for every figure (issue 22, section 3): a model keeps its colour in responses,
differences, Campbell diagrams and the lesson's curves; a difference "A - B" is A's colour
with B's line style; lines that are no model never take a model's colour."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.colors import to_hex

import models
from models.hub import SpinUp
from models.result import SimulationResult
from validation.reporting import figures, palette


def _result(name: str, status: str = "ok") -> SimulationResult:
    t = np.linspace(0.0, 1.0, 11)
    return SimulationResult(model=name, time=t, tip_transverse=0.01 * t, tip_axial=-1e-4 * t, status=status,
                            diverged_at=None, wall_time_s=0.1, steps=10)


def _colours(ax) -> dict[str, str]:
    return {line.get_label(): to_hex(line.get_color()) for line in ax.get_lines()}


def test_every_model_has_its_own_colour_and_no_neutral_line_takes_one():
    colours = [to_hex(palette.model_colour(name)) for name in models.MODEL_MODULES]
    assert len(set(colours)) == len(colours) == len(models.MODEL_MODULES)
    assert not set(colours) & {to_hex(c) for c in palette.NEUTRAL}
    drawn = palette.styles(["chain", "all four terms", "continuum", "without softening"])
    assert [to_hex(drawn[n]["color"]) for n in ("all four terms", "without softening")] == [
        to_hex(c) for c in palette.NEUTRAL[:2]]
    assert drawn["continuum"] == palette.CONTINUUM_STYLE and drawn["chain"] == palette.MODEL_STYLE["chain"]


def test_a_difference_is_drawn_in_the_first_models_colour_with_the_seconds_line_style():
    frame = pd.DataFrame({"time": np.linspace(0.0, 1.0, 5), "rsm - chain": 1e-3, "chain - ancf": 1e-5})
    fig = figures.model_differences("differences", frame)
    ax = fig.axes[0]
    lines = {line.get_label(): line for line in ax.get_lines()}
    assert to_hex(lines["rsm - chain"].get_color()) == to_hex(palette.model_colour("rsm"))
    assert to_hex(lines["chain - ancf"].get_color()) == to_hex(palette.model_colour("chain"))
    assert lines["rsm - chain"].get_linestyle() == "--"  # the chain's dashes
    assert ax.get_legend().get_title().get_text() == palette.DIFFERENCE_RULE
    figures.plt.close(fig)


def test_the_chain_is_blue_in_a_response_and_in_a_campbell_diagram():
    fig = figures.tip_response("response", {"rsm": _result("rsm"), "chain": _result("chain"),
                                            "a term set": _result("a term set")}, SpinUp(1.0, 1.0), 2.9, None)
    drawn = _colours(fig.axes[0])
    assert drawn["Exudyn rigid segment chain"] == to_hex("tab:blue")
    assert drawn["linear RSM (paper)"] == to_hex(palette.model_colour("rsm"))
    assert drawn["a term set"] == to_hex(palette.NEUTRAL[0])
    figures.plt.close(fig)
    points = pd.DataFrame({"model": ["chain", "chain", "continuum", "continuum"], "rate": [0.0, 1.0, 0.0, 1.0],
                           "mode": 1, "frequency": [3.0, 3.2, 3.0, 3.1], "method": "eigen"})
    fig = figures.campbell_diagram("campbell", points, {})
    drawn = _colours(fig.axes[0])
    assert drawn["Exudyn rigid segment chain"] == to_hex(palette.model_colour("chain"))
    assert drawn[palette.CONTINUUM_STYLE["label"]] == to_hex("black")
    figures.plt.close(fig)
