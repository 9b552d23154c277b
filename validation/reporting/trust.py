"""How far to trust the report's runs: what it compares, how to read its trust columns, and the counts per model."""

from __future__ import annotations

import numpy as np
import pandas as pd

from models import LINEAR_MODELS
from validation.pipeline.summary import SceneResults, largest_estimate, refined_to
from validation.pipeline.verification import ORDER_BAND, SAFETY_FACTOR, SAFETY_FACTOR_NO_ORDER
from validation.reporting import palette
from validation.reporting.render import Section, significant

#: What each model is, one line each (README.md's table of models says where its code is).
MODELS = {
    "rsm": "the paper's linear rigid segment model, eq. (28): n + 1 rigid segments and springs, linearised "
           "in the turning frame; no geometric stiffening, so it turns unstable at θ̇_cr",
    "rsm-stiffened": "the same plus the geometric stiffness of the centrifugal tension (first-order)",
    "chain": "the same segment chain as Exudyn rigid bodies and spring-dampers, exact geometry (nonlinear)",
    "ancf": "Exudyn ANCF cable elements, a geometrically exact continuum beam (nonlinear)",
    "beam2d": "Exudyn's geometrically exact (Simo-Reissner) beam, with shear, rotary inertia and stretch",
    "ffrf": "Exudyn's floating frame of reference with linear clamped modes (no geometric stiffening)",
    "ffrf-stiffened": "the same plus the geometric stiffness of the tension in modal coordinates",
}


def reading_sections() -> list[Section]:
    """What the report compares and how to read its trust columns (the code's own constants)."""
    models = pd.DataFrame([{"model": name, "colour in the figures": style["color"].removeprefix("tab:"),
                            "what it is": MODELS[name]} for name, style in palette.MODEL_STYLE.items()])
    low, high = ORDER_BAND
    compared = (
        "Every scene (a beam, a hub motion, a time span) is run by each of these models, and the runs are "
        "compared with each other and, where there is one, with the closed-form continuum beam. A model keeps "
        "its colour in every figure; a difference “A − B” of two models is drawn in A's colour with B's line "
        "style."
    )
    trust = (
        "Three things say how far to trust a number, and they are kept apart. **Estimated error**: the "
        "numerical error of the run itself, relative to its peak (largest over the scene's outputs), from the "
        "run's own companion runs, not from another model: each discretisation knob (time step, segments n, "
        "ANCF elements, Radau tolerance, modal basis) is run at three levels a constant ratio r apart; in the "
        "asymptotic range (the levels converge monotonically, the observed order p = ln(e32 / e21) / ln r "
        f"within {low:g} to {high:g} times the knob's formal order) the error is Roache's grid convergence "
        f"index F_s e21 / (r^p − 1), safety factor F_s = {SAFETY_FACTOR:g} ({SAFETY_FACTOR_NO_ORDER:g} for a "
        "knob without a formal order), summed over the knobs (validation/pipeline/verification.py; with a "
        "`run.tolerance`, from the accuracy search that chose the settings). Outside that range there is no "
        "estimate, and the scene's text says why."
        "\n\n**Verified**: *yes* when every output's estimated error is within the scene's "
        "`run.verify_bound` of the peak; *NO* when it exceeds it or there is none (do not trust that run to "
        "that bound); *not checked* when the scene asks for no estimate."
        "\n\n**Model-form difference**: how far two formulations of the beam differ (the difference figures, "
        "the column “largest |Δη_B| to another model”). It is not numerical error: where both runs are "
        "verified, a difference well beyond their estimated errors is what the models assume (geometric "
        "stiffening or not, shear, exact or linearised geometry); and two models that agree have not verified "
        "each other (they may share a setting)."
    )
    return [Section("What is compared and how to read trust", compared, models), Section("", trust)]


#: A linear model whose hub rate reaches this fraction of its theta'_cr is near the singularity of
#: K - theta'^2 M_m, where its response (and its error in n) grows without bound.
NEAR_CRITICAL = 0.8


def _peak_rate_ratio(item: SceneResults, name: str) -> float | None:
    """Largest |theta'| of the run over the scene's theta'_cr (the linear model's at its n), or None."""
    critical, run = item.summary.get("critical_rate"), item.runs[name]
    rate = run.result.hub_rate
    if rate is None and hasattr(item.scene.hub.motion(), "angular_velocity"):
        rate = item.scene.hub.motion().angular_velocity(run.result.time)
    if not critical or rate is None or not np.size(rate):
        return None
    return float(np.max(np.abs(rate))) / critical


def _why(item: SceneResults, name: str, ratio: float | None) -> str:
    """The physics behind an estimate above the bound, where the run shows it; else ''."""
    run = item.runs[name]
    if run.divergence == "physical":
        return "diverges physically past θ̇_cr: the response grows exponentially and refining does not remove it"
    if name in LINEAR_MODELS and ratio is not None and ratio >= NEAR_CRITICAL and " n " not in f" {refined_to(run)}":
        return (f"kept at the scene's n = {item.scene.discretisation.segment_count} (a scene that gives n keeps it) "
                f"with the hub at {ratio:.2f} θ̇_cr, where K − θ̇² M_m nears singularity and the error in n grows")
    return ""


def trust_sections(results: list[SceneResults]) -> list[Section]:
    """Per model: runs verified, not verified with an estimate above the bound, without an estimate,
    not checked; then each run not verified with what dominates its estimate and why."""
    counts, above = {}, []
    for item in results:
        for name, run in item.runs.items():
            estimate = largest_estimate(run)
            kind = ("verified" if run.verified else "not checked" if run.verified is None
                    else "no estimate" if estimate is None or not np.isfinite(estimate) else "above the bound")
            row = counts.setdefault(name, dict.fromkeys(("runs", "verified", "above the bound", "no estimate",
                                                           "not checked"), 0))
            row["runs"] += 1
            row[kind] += 1
            if kind in ("above the bound", "no estimate"):
                ratio = _peak_rate_ratio(item, name)
                reason = (run.verification or {}).get("reason", "").removeprefix("not verified: ")
                above.append({"scene": item.scene.name, "model": name, "not verified": kind,
                              "estimated error": estimate if kind == "above the bound" else None,
                              "bound": item.scene.run.verify_bound, "max θ̇ / θ̇_cr": ratio,
                              "what dominates, what would meet the bound": run.advice or reason or "-",
                              "physics": _why(item, name, ratio) or "-"})
    table = pd.DataFrame([{"model": name} | row for name, row in counts.items()]).rename(columns={
        "above the bound": "not verified: estimate above the bound",
        "no estimate": "not verified: no estimate"})
    no_estimate = sum(row["no estimate"] for row in counts.values())
    text = ("How many runs of each model are verified, how many are not because their estimated error exceeds "
            "the scene's bound (the estimate exists: the run is measured, and too coarse or in a regime its "
            "numerics cannot resolve), how many have no estimate (the studies could not conclude) and how many "
            f"were not checked. Runs without an estimate: {no_estimate}"
            + (" (there should be none)." if no_estimate else "."))
    sections = [Section("Trust, counted per model", text, table)]
    if above:
        sections.append(Section("", "The runs not verified: the estimate above the bound, or none; what dominates "
                                "(or why there is none) and, where the run shows it, the physics behind it.",
                                significant(pd.DataFrame(above))))
    return sections
