"""The one palette of every figure of the report and the lesson: a colour and line style per model,
the rule for a difference of two models, and neutral colours for lines that are no model.

A reader learns a model's colour once: ``rsm`` is red in a response, a Campbell diagram, a sweep
and a work-precision diagram alike. A difference "A - B" of two models is drawn in A's colour
with B's line style (``difference_style``; the legends say so, ``DIFFERENCE_RULE``). Lines that
are neither a model nor a reference beam (the hub rate, the paper's points, a set of terms, a
tip mass) take black, the two colours no model has and a grey (``NEUTRAL``), in order.
"""

from __future__ import annotations

from matplotlib.colors import to_hex, to_rgb

#: Label, colour and line style of each model (matplotlib keywords).
MODEL_STYLE: dict[str, dict] = {
    "rsm": {"label": "linear RSM (paper)", "color": "tab:red", "linestyle": "-"},
    "rsm-stiffened": {"label": "linear RSM + geometric stiffness", "color": "tab:orange", "linestyle": "-."},
    "chain": {"label": "Exudyn rigid segment chain", "color": "tab:blue", "linestyle": "--"},
    "ancf": {"label": "Exudyn ANCF beam", "color": "tab:green", "linestyle": ":"},
    "beam2d": {"label": "Exudyn geometrically exact beam", "color": "tab:purple", "linestyle": (0, (5, 1))},
    "ffrf": {"label": "Exudyn floating frame, linear modes", "color": "tab:brown", "linestyle": (0, (3, 1, 1, 1))},
    "ffrf-stiffened": {"label": "Exudyn floating frame + geometric stiffness", "color": "tab:olive",
                       "linestyle": (0, (1, 1))},
}
#: The closed-form beams every model is held against.
CONTINUUM_STYLE = {"label": "continuum beam (reference)", "color": "black", "linestyle": "--"}
INEXTENSIBLE_STYLE = {"label": "continuum beam, inextensible", "color": "0.55", "linestyle": ":"}
REFERENCE_STYLE = {"continuum": CONTINUUM_STYLE, "continuum-inextensible": INEXTENSIBLE_STYLE}
#: Colours of lines that are no model, in the order they are handed out: black, the two colours
#: of matplotlib's tab10 that no model has, a grey; past them the same again, dashed.
NEUTRAL = ("black", "tab:pink", "tab:cyan", "0.6")
#: The hub rate and theta'_cr on a response figure.
HUB_COLOUR = "gray"
#: How a difference figure reads its lines (its legend title).
DIFFERENCE_RULE = "A − B: colour of A, line style of B"


def colour_word(name: str) -> str:
    """The colour of model ``name`` as prose names it (``tab:red`` -> ``red``)."""
    return MODEL_STYLE[name]["color"].removeprefix("tab:")


def model_colour(name: str) -> str | None:
    """The colour of model ``name`` (None for a name that is no model)."""
    return MODEL_STYLE.get(name, {}).get("color")


def neutral(k: int) -> dict:
    """Colour and line style of the ``k``-th line that is no model."""
    return {"color": NEUTRAL[k % len(NEUTRAL)], "linestyle": ("-", "--", ":")[k // len(NEUTRAL) % 3]}


def variant_colour(name: str, k: int = 1) -> str:
    """Model ``name``'s colour lightened for its ``k``-th variant (the same model on another beam),
    so the variant stays in its model's family and apart from every other model."""
    mix = min(0.45 * k, 0.8)
    return to_hex(tuple(c + (1.0 - c) * mix for c in to_rgb(model_colour(name) or NEUTRAL[0])))


def styles(names) -> dict[str, dict]:
    """Matplotlib keywords per line name: a model's or a reference beam's own style, the
    neutral colours in order for every other name (its label the name itself)."""
    out, k = {}, 0
    for name in names:
        known = MODEL_STYLE.get(name) or REFERENCE_STYLE.get(name)
        if known is None:
            known, k = {"label": name} | neutral(k), k + 1
        out[name] = dict(known)
    return out


def difference_style(column: str) -> dict:
    """The style of the difference ``"A - B"`` of two models: A's colour, B's line style, the
    column as its label; a column of another form gets the first neutral colour."""
    first, _, second = column.partition(" - ")
    colour = model_colour(first)
    if colour is None or second not in MODEL_STYLE:
        return {"label": column, "color": NEUTRAL[0], "linestyle": "-"}
    return {"label": column, "color": colour, "linestyle": MODEL_STYLE[second]["linestyle"]}
