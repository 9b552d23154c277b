"""The lesson on geometric stiffening: ``python -m validation lesson``, one page built from the suite's own runs.

It teaches with the models of one beam what the centrifugal force does to a spinning
cantilever: the Campbell diagram, a spin-up past the paper model's theta'_cr, the centrifugal
axial force P(x), foreshortening, what each term of eq. (28) does, an animation of the
centre line in the rotating frame, a hub driven by a torque, and exercises (the scene files of
validation/scenes/lesson/, bundled as ``lesson-<stem>`` so that ``run lesson-past-critical`` takes one
from any folder, each with what a student should see). Every run comes from the
runner: the scenes through ``Runner.gather`` (cached in the results store),
the identified frequencies through the Campbell study's ``Runner.configurations``; the page
runs no solver itself. It writes ``index.html`` (self-contained, figures and the animation
inline), ``README.md`` with the PNG and GIF files beside it, and the data as CSV.
Background and the teacher's notes: docs/lesson.md.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

from models import rotating_continuum
from models.rsm_matrices import assemble
from validation.pipeline.critical_rate import critical_rate
from validation.pipeline.runner import Runner
from validation.pipeline.scene import Scene, load_scene
from validation.pipeline.summary import SceneResults, timeseries_frame
from validation.reporting import figures, palette
from validation.reporting.campbell import points_frame
from validation.reporting.render import Section, file_link, html_page, markdown, significant
from validation.reporting.report import gather_with_progress, provenance, settled
from validation.reporting.timings import TIMINGS_FILE, timings_frame
from validation.studies import campbell
from validation.support.faults import EnvironmentFault
from validation.support.outputs import OutputFolder

TITLE = "Lesson: geometric stiffening of the rotating cantilever beam"
COMMAND = "python -m validation lesson"

#: The exercises in the order of the page: their scene names, which ``run`` and ``campbell`` take
#: from any folder (``lesson-<stem>`` is validation/scenes/lesson/<stem>.toml).
EXERCISES = ("lesson-past-critical", "lesson-no-stiffening", "lesson-no-softening", "lesson-no-coriolis",
             "lesson-no-hub-acceleration", "lesson-tip-mass", "lesson-steady-tap", "lesson-free-hub-flexible",
             "lesson-free-hub-stiff")
SPIN_UP = "lesson-past-critical"
#: The term-switch exercises: scene -> the term left out.
TERM_SWITCHES = {"lesson-no-stiffening": "stiffening", "lesson-no-softening": "softening",
                 "lesson-no-coriolis": "coriolis", "lesson-no-hub-acceleration": "hub_acceleration"}
TIP_MASS = "lesson-tip-mass"
#: The free-hub exercise: the same torque on the flexible and on the stiff beam.
FREE_HUB = ("lesson-free-hub-flexible", "lesson-free-hub-stiff")
#: Where the exercises' files are, from the repository root.
SCENE_FOLDER = "validation/scenes/lesson"
#: The validation report beside the lesson's folder (reports/ and reports/lesson/), in both forms.
REPORT_LINKS = ("../index.html", "../README.md")


@dataclass(frozen=True)
class Study:
    """How much the lesson computes.

    Attributes
    ----------
    end_time : float or None
        Every scene shortened to this, s (a quick look); None: as the scene files say.
    campbell_rates : int
        Rates of each Campbell diagram, 0 to 3 omega_1(0).
    campbell_modes : int
        Modes per model.
    frame_step : float
        Time between the animation's frames, s.
    """

    end_time: float | None = None
    campbell_rates: int = 25
    campbell_modes: int = 3
    frame_step: float = 0.25


FULL = Study()


def lesson_scenes(study: Study = FULL) -> dict[str, Scene]:
    """The exercises' scenes by name, shortened to ``study.end_time`` if it is set."""
    scenes = {name: load_scene(name) for name in EXERCISES}
    if study.end_time is None:
        return scenes
    return {name: replace(scene, run=replace(scene.run, end_time=min(study.end_time, scene.run.end_time),
                                             output_step=min(scene.run.output_step, study.end_time)))
            for name, scene in scenes.items()}


def foreshortening(x: np.ndarray, shape: np.ndarray) -> np.ndarray:
    """-1/2 int_0^L (d eta / d x)^2 dx (m) at each time of a centre line ``shape`` (times,
    points, 2) at the material coordinates ``x`` (m): the axial shortening of an inextensible
    beam bent to eta(x) (slopes by central differences, trapezoidal rule)."""
    slope = np.gradient(shape[:, :, 1], x, axis=1)
    return -0.5 * np.trapezoid(slope**2, x, axis=1)


def _introduction() -> Section:
    """What the page is, beside the validation report (linked in both its forms)."""
    page, readme = REPORT_LINKS
    text = (
        "This lesson teaches with the runs of the validation suite what the centrifugal force does to a spinning "
        f"cantilever. The [validation report]({page}) ([its Markdown form]({readme})) compares the same models "
        "on the paper's scenes and says how far each run can be trusted: whether it is verified and its estimated "
        "error. The exercises at the end are scenes bundled with the suite: `python -m validation scenes` lists "
        "them, and `python -m validation run NAME` runs one from any folder."
    )
    return Section("", text)


def _models_section() -> Section:
    table = pd.DataFrame([
        {"model": "`rsm`", "what it is": "the paper's linear rigid segment model, eq. (28)",
         "geometric stiffening": "no (zero-order)", "critical rate": "yes, θ̇_cr (Table 1)"},
        {"model": "`rsm-stiffened`", "what it is": "the same plus K_G, the geometric stiffness of the steady "
         "centrifugal axial force (docs/stiffened-model.md)", "geometric stiffening": "yes (first-order)",
         "critical rate": "none"},
        {"model": "`chain`", "what it is": "the same rigid segments in Exudyn, exact geometry",
         "geometric stiffening": "yes (nonlinear)", "critical rate": "none"},
        {"model": "`ancf`", "what it is": "Exudyn ANCF cable elements, a geometrically exact continuum beam",
         "geometric stiffening": "yes (nonlinear)", "critical rate": "none"},
        {"model": "`beam2d`", "what it is": "Exudyn's geometrically exact (Simo-Reissner) beam, with shear and "
         "rotary inertia", "geometric stiffening": "yes (nonlinear)", "critical rate": "none"},
        {"model": "`ffrf`", "what it is": "Exudyn's floating frame of reference: linear clamped modes in the "
         "turning frame, as flexible bodies from an FE package enter a multibody code",
         "geometric stiffening": "no (zero-order)", "critical rate": "yes, its first frequency"},
        {"model": "`ffrf-stiffened`", "what it is": "the same plus the geometric stiffness of the centrifugal "
         "tension in modal coordinates", "geometric stiffening": "yes (first-order)", "critical rate": "none"},
    ])
    text = (
        "A spinning beam feels the centrifugal force everywhere along it. Bent sideways by η, each piece "
        "is pushed further out, a *negative* stiffness −θ̇² M_m (the **softening**). The same force pulls "
        "the beam lengthwise, a tension P(x) largest at the hub, and a taut beam resists bending like a "
        "tightened string (the **geometric stiffness**, or *stiffening*). A model linearised before the "
        "tension can act on the bending keeps the softening and loses the stiffening: the *zero-order* "
        "model (Kane, Ryan and Banerjee 1987), here the paper's `rsm`, which turns unstable at a critical "
        "rate. Linearising about the stretched steady state instead keeps both (the *consistent* "
        "linearisation of Padilla and von Flotow): the first-order model `rsm-stiffened`. The three "
        "nonlinear Exudyn models keep the exact geometry and need no linearisation; Exudyn's floating frame "
        "is the same pair of linear theories in a second, independent code. Every model below is the same "
        "beam (the paper's, Section 4)."
    )
    return Section("Seven models of one beam", text, table)


def _campbell_sections(scenes: dict[str, Scene], study: Study, runner: Runner
                       ) -> tuple[list[Section], dict[str, bytes], dict[str, str]]:
    sections, pngs, csvs = [], {}, {}
    beams = {"m_T = 0": scenes[SPIN_UP], f"m_T = {scenes[TIP_MASS].beam.tip_mass:g} kg": scenes[TIP_MASS]}
    rows = []
    for k, (label, scene) in enumerate(beams.items()):
        rates = campbell.default_rates(scene, study.campbell_rates)
        points = campbell.campbell(scene, rates, campbell.MODEL_NAMES, study.campbell_modes, runner=runner)
        record = campbell.campbell_record(scene, points)
        frame = points_frame(record.points)
        omega_s, critical = record.omega_s, record.critical_rates
        name = f"campbell_{k}.png"
        pngs[name] = figures.png(figures.campbell_diagram(
            f"Campbell diagram, {label}: in-plane bending frequencies against hub rate, both divided by "
            f"ω_s = sqrt(EI/(ρAL⁴)) = {omega_s:.5g} rad/s", frame, critical, omega_s))
        alt = _campbell_alt(label, frame, critical, omega_s)
        csvs[f"campbell_{k}.csv"] = frame.assign(tip_mass=scene.beam.tip_mass).to_csv(index=False)
        rows += [{"beam": label} | asdict(fit) for fit in record.southwell]
        crossing = ", ".join(f"θ̇_cr = {w:.4g} rad/s = {w / omega_s:.3f} ω_s ({m})" for m, w in critical.items())
        command = f"`python -m validation campbell {SPIN_UP if k == 0 else TIP_MASS}`"
        sections.append(Section(
            "The Campbell diagram" if k == 0 else "",
            (f"The rotating-frame frequencies at each constant hub rate ({label}; {command}; "
             f"data: {file_link(f'campbell_{k}.csv')}). The linear models' come from their eigenproblem about "
             "the steady state (with the gyroscopic Coriolis matrix), the Exudyn models' are identified "
             "from a small free vibration after a tap of the hub (matrix pencil, with a study of its step), the black "
             "dashed lines are the continuum beam with its axial motion, the grey dotted ones the inextensible "
             "continuum (on this slender beam the two coincide). The paper's model's mode 1 falls and reaches zero at "
             f"{crossing or 'its critical rate'}: past it the straight spinning beam is unstable in that model. "
             "Every other model's mode 1 rises with the rate. The grey lines are the per-revolution "
             "excitations 1P, 2P, 3P a rotor engineer checks for resonance.") if k == 0 else
            (f"The same with a tip mass ({label}): every frequency is lower, and the linear branch reaches zero "
             f"at {crossing} ({command})."),
            image=name, alt=alt))
    southwell = pd.DataFrame(rows)
    csvs["southwell.csv"] = southwell.to_csv(index=False)
    table = southwell.pivot_table(index=["beam", "model"], columns="mode", values="southwell", sort=False)
    table.columns = [f"S, mode {c}" for c in table.columns]
    sections.append(Section(
        "", "**Southwell coefficients**, S in ω_k² = ω_k(0)² + S θ̇², fitted at low rates (up to "
        f"{campbell.SOUTHWELL_RATES:g} ω_1(0)). For in-plane bending the softening takes one θ̇² away: "
        "the zero-order model has S ≈ −1, the others the flapwise coefficient (Wright et al. 1982) less one, "
        f"larger with the hub radius r = {scenes[SPIN_UP].beam.hub_radius:g} m. Data: {file_link('southwell.csv')}.",
        significant(table.reset_index(), 4)))
    return sections, pngs, csvs


def _campbell_alt(label: str, frame: pd.DataFrame, critical: dict[str, float], omega_s: float) -> str:
    """What a Campbell diagram of ``points_frame`` shows, in words."""
    models = [m for m in frame["model"].unique() if not m.startswith("continuum")]
    mode1 = frame[frame["mode"] == 1]
    top = mode1[mode1["rate"] == mode1["rate"].max()].set_index("model")["frequency"]
    rising = [m for m in models if m not in critical and np.isfinite(top.get(m, np.nan))]
    falling = "; ".join(f"{m}'s mode 1 falls and reaches zero at θ̇_cr = {w / omega_s:.3f} ω_s" for m, w in critical.items())
    return (f"Campbell diagram of the paper's beam with {label}: the rotating-frame in-plane bending frequencies of "
            f"modes 1 to {frame['mode'].max()} against the hub rate from 0 to {frame['rate'].max() / omega_s:.2f} ω_s, "
            f"both divided by ω_s = {omega_s:.5g} rad/s, for {', '.join(models)} (one line each, the Exudyn models' "
            "identified points marked), the continuum beam (dashed) and the inextensible continuum (dotted), with "
            f"the per-revolution lines 1P to 3P. {falling or 'No mode 1 reaches zero'}"
            + (f"; the mode 1 of {', '.join(rising)} rises with the rate." if rising else "."))


def _peak(result) -> float:
    return float(np.abs(result.tip_transverse).max())


def _spin_up_sections(item: SceneResults) -> tuple[list[Section], dict[str, bytes], dict[str, str]]:
    scene, runs, summary = item.scene, item.runs, item.summary
    results = {name: run.result for name, run in runs.items()}
    pngs = {"spin_up.png": figures.png(figures.tip_response(
        f"{scene.name}: {scene.description}", results, scene.hub.motion(), summary["critical_rate"],
        summary["crosses_critical_at"], scene.tip_outputs))}
    paper, stiffened = results["rsm"], results["rsm-stiffened"]
    nonlinear = [name for name in ("chain", "ancf") if name in results]
    fate = (f"diverges at t = {paper.diverged_at:.2f} s (the bound L)" if paper.status == "diverged"
            else f"stays bounded within the {paper.time[-1]:g} s run (peak {_peak(paper):.3f} m)")
    k = min(paper.time.size, stiffened.time.size)
    apart = np.flatnonzero(np.abs(paper.tip_transverse[:k] - stiffened.tip_transverse[:k]) > 0.1 * _peak(stiffened))
    leaves = ("The zero-order model stays within a tenth of the peak of the first-order one" if apart.size == 0 else
              f"The zero-order model leaves the first-order one (by a tenth of the peak) at t = "
              f"{paper.time[apart[0]]:.1f} s, at {float(scene.hub.motion().angular_velocity(paper.time[apart[0]])):.2f} "
              "rad/s, because its bending stiffness falls with θ̇² while the first-order model's rises")
    crossing = summary["crosses_critical_at"]
    bounded = {name: _peak(result) for name, result in results.items() if result.status == "ok"}
    alt = (f"Two panels against time t from 0 to {scene.run.end_time:g} s on the spin-up to {scene.hub.final_rate:g} "
           "rad/s: the transverse tip deflection η_B (top) and the axial tip displacement ξ_B − ξ_B(0) (bottom) of "
           f"{', '.join(results)}, with the hub rate on a second axis and θ̇_cr = {summary['critical_rate']:.4g} rad/s "
           f"marked. The paper's model rsm {fate}"
           + (f"; {', '.join(bounded)} stay bounded together, peak |η_B| from {min(bounded.values()):.3f} to "
              f"{max(bounded.values()):.3f} m." if bounded else "."))
    agreement = "; ".join(f"its peak |η_B| {_peak(stiffened):.4f} m against {name}'s {_peak(results[name]):.4f} m "
                          f"({_peak(stiffened) / _peak(results[name]) - 1:+.1e})" for name in nonlinear)
    text = (
        f"Exercise `{SPIN_UP}`: the paper's Fig. 4 spin-up to {scene.hub.final_rate:g} rad/s in "
        f"{scene.hub.ramp_time:g} s. The hub passes θ̇_cr = {summary['critical_rate']:.4g} rad/s "
        + (f"at t = {crossing:.2f} s" if crossing is not None else "never in this window")
        + f". {leaves}, and {fate}. The first-order model stays bounded and close to the nonlinear pair: "
        f"{agreement}."
    )
    return [Section("A spin-up past the critical rate", text, image="spin_up.png", alt=alt)], pngs, {
        "spin_up_timeseries.csv": timeseries_frame(item.runs, scene.tip_outputs).to_csv(index=False)}


def _floating_frame_section(item: SceneResults) -> tuple[list[Section], dict[str, bytes], dict[str, str]]:
    """The floating-frame pair on the spin-up: the same divergence in a second code, and its cure."""
    scene, runs = item.scene, item.runs
    pair = [name for name in ("rsm", "ffrf", "rsm-stiffened", "ffrf-stiffened", "ancf") if name in runs]
    if not {"ffrf", "ffrf-stiffened"} <= set(pair):
        return [], {}, {}
    results = {name: runs[name].result for name in pair}
    hub = scene.hub.motion()
    floating, stiffened = results["ffrf"], results["ffrf-stiffened"]
    frame_rate = critical_rate(scene, "ffrf")
    pngs = {"floating_frame.png": figures.png(figures.tip_response(
        f"{scene.name}: the floating frame of reference beside the rigid segment models", results, hub,
        frame_rate, item.summary["crosses_critical_at"], ("tip_transverse",)))}
    if floating.status == "diverged":
        fate = (f"leaves at t = {floating.diverged_at:.2f} s, at {float(hub.angular_velocity(floating.diverged_at)):.3f} "
                "rad/s" + (f", where the paper's model leaves at t = {results['rsm'].diverged_at:.2f} s"
                           if results.get("rsm") is not None and results["rsm"].status == "diverged" else ""))
    else:
        fate = f"stays bounded in this window (peak {_peak(floating):.3f} m)"
    others = "; ".join(f"{name} {_peak(results[name]):.4f} m" for name in ("rsm-stiffened", "ancf") if name in results)
    text = (
        "The floating frame of reference is how flexible bodies from a finite-element package enter a "
        "multibody code: the beam's clamped modes ride on a frame that turns with the hub, and Exudyn adds "
        "the centrifugal, Coriolis and Euler forces of that frame (`ffrf`). Nothing of the rigid segment "
        "method is in it, yet with linear modes its first frequency is its critical rate, θ̇_cr = "
        f"{frame_rate:.5g} rad/s here against the continuum's "
        f"{float(rotating_continuum.frequencies(scene.beam, 0.0, 1)[0]):.5g} rad/s, and on this spin-up it "
        f"{fate}: the divergence belongs to the linear theory, not to the rigid segments (Kane, Ryan and "
        "Banerjee 1987 found it this way). Adding the geometric stiffness of the centrifugal tension in modal "
        "coordinates, the fix of industrial codes (`ffrf-stiffened`), keeps it bounded: peak |η_B| "
        f"{_peak(stiffened):.4f} m against {others}."
    )
    alt = (f"The transverse tip deflection η_B against time t of {', '.join(pair)} on the spin-up to "
           f"{scene.hub.final_rate:g} rad/s, with the hub rate and the floating frame's θ̇_cr = {frame_rate:.4g} rad/s "
           f"marked: ffrf {fate}; ffrf-stiffened stays bounded (peak {_peak(stiffened):.3f} m) with the others.")
    return [Section("The same divergence in a second code", text, image="floating_frame.png", alt=alt)], pngs, {}


def _tension_section(scenes: dict[str, Scene]) -> tuple[list[Section], dict[str, bytes], dict[str, str]]:
    continuum, joints, frequency = {}, {}, {}
    top = scenes[SPIN_UP].hub.final_rate
    rates = np.linspace(0.0, 2.5 * top, 60)
    for scene in (scenes[SPIN_UP], scenes[TIP_MASS]):
        beam = scene.beam
        label = f"m_T = {beam.tip_mass:g} kg"
        x = np.linspace(0.0, beam.length, 200)
        continuum[label] = (x, rotating_continuum.tension_per_rate_squared(beam, x))
        rsm = assemble(beam, scene.discretisation.segment_count)
        joints[label] = (rsm.segments.joint_position - beam.hub_radius, rsm.axial_force)
    beam = scenes[SPIN_UP].beam
    frequency["with the tension (the real beam)"] = (rates, np.array([rotating_continuum.frequencies(beam, w, 1)[0]
                                                                        for w in rates]))
    frequency["without it (zero-order: softening only)"] = (
        rates, np.array([rotating_continuum.frequencies(beam, w, 1, stiffening=False)[0] for w in rates]))
    root = rotating_continuum.tension_per_rate_squared(beam, np.array([0.0]))[0]
    text = (
        "Each piece of the beam at distance r + s from the axis pulls outwards with ρA θ̇² (r + s) ds, and the "
        "section at x carries everything outboard of it: "
        "P(x) = θ̇² [ρA (r (L − x) + (L² − x²)/2) + m_T (r + L)], largest at the hub "
        f"({root * top**2:.1f} N at {top:g} rad/s on the paper's beam) and zero at a free tip without a mass "
        "(`models/rotating_continuum.py`). rsm-stiffened's joint forces N_i = θ̇² n_i (the points) are the same "
        "P at the joints, exactly. Bending the beam tilts this force: the work it does, ½ ∫ P w′² dx, is the "
        "geometric stiffness, and it grows with θ̇² faster than the softening ½ θ̇² ∫ ρA w² dx falls. Right: "
        "with the tension mode 1 rises with the rate; without it, it falls as √(ω_1(0)² − θ̇²) and reaches "
        "zero at ω_1(0), the continuum's θ̇_cr."
    )
    data = pd.concat([pd.DataFrame({"tip_mass_label": label, "x": x, "tension_per_rate_squared": p})
                      for label, (x, p) in continuum.items()])
    alt = ("Left: the steady centrifugal axial force per squared hub rate, P(x)/θ̇² in kg m, along the beam from the "
           f"clamp to the tip, largest at the clamp ({root:.1f} kg m without a tip mass) and falling to the tip, as "
           f"continuum lines for {' and '.join(continuum)} with rsm-stiffened's joint forces as points on them. Right: "
           f"the continuum's mode 1 in rad/s against the hub rate from 0 to {rates[-1]:g} rad/s, rising with the tension "
           f"and, without it, falling to zero at θ̇ = ω_1(0) = {frequency['without it (zero-order: softening only)'][1][0]:.3f} "
           "rad/s.")
    return [Section("The centrifugal axial force, and how it stiffens", text + f" Data: {file_link('tension.csv')}.",
                    image="tension.png", alt=alt)], {
        "tension.png": figures.png(figures.tension_profile("Steady centrifugal tension and its effect on mode 1",
                                                           continuum, joints, frequency))}, {"tension.csv": data.to_csv(index=False)}


def _foreshortening_section(item: SceneResults) -> tuple[list[Section], dict[str, bytes], dict[str, str]]:
    scene, runs = item.scene, item.runs
    x = np.linspace(0.0, scene.beam.length, scene.shape_points)
    ancf, stiffened = runs["ancf"].result, runs["rsm-stiffened"].result
    short = foreshortening(x, ancf.shape)
    k = min(ancf.time.size, stiffened.time.size)
    series = {name: (runs[name].result.time, runs[name].result.tip_axial) for name in ("chain", "ancf", "rsm-stiffened")}
    series["−½∫w′² dx of ANCF's centre line"] = (ancf.time, short)
    series["−½∫w′² dx + rsm-stiffened's stretch"] = (ancf.time[:k], short[:k] + stiffened.tip_axial[:k])
    styles = {"−½∫w′² dx of ANCF's centre line": {"color": palette.NEUTRAL[0], "linestyle": ":", "linewidth": 1.5},
              "−½∫w′² dx + rsm-stiffened's stretch": {"color": palette.NEUTRAL[1], "linestyle": "--",
                                                       "linewidth": 1.2}}
    gap = float(np.abs(short[:k] + stiffened.tip_axial[:k] - ancf.tip_axial[:k]).max())
    text = (
        "A bent inextensible beam is shorter along ξ by ½ ∫ w′² dx (the arc keeps its length). The nonlinear "
        f"models show it: ANCF's tip moves inwards by up to {1e3 * abs(ancf.tip_axial.min()):.1f} mm, while "
        f"the centrifugal stretch alone is {1e3 * np.abs(stiffened.tip_axial).max():.3f} mm. The linear "
        "models have only the stretch (their axial coordinates are independent of the bending at first order). "
        "The foreshortening computed from ANCF's own centre line (the scene's `shape` output), added to the "
        f"stretch, follows ANCF's axial tip motion to {1e3 * gap:.2f} mm. Data: "
        f"{file_link('foreshortening.csv')}."
    )
    frame = pd.DataFrame({"time": ancf.time, "ancf_tip_axial": ancf.tip_axial, "foreshortening": short})
    alt = (f"The axial tip displacement ξ_B − ξ_B(0) in m against time t over {ancf.time[-1]:g} s of chain, ancf and "
           "rsm-stiffened, with the foreshortening −½∫w′² dx of ANCF's centre line (dotted) and that plus "
           f"rsm-stiffened's stretch (dashed): the nonlinear pair's tip moves inwards by up to "
           f"{1e3 * abs(ancf.tip_axial.min()):.1f} mm, rsm-stiffened's only stretches by "
           f"{1e3 * np.abs(stiffened.tip_axial).max():.3f} mm, and the sum lies on ANCF's curve to {1e3 * gap:.2f} mm.")
    return [Section("Foreshortening", text, image="foreshortening.png", alt=alt)], {
        "foreshortening.png": figures.png(figures.curves(
            f"{scene.name}: axial tip motion ξ_B − ξ_B(0) and the foreshortening of the bent beam", series,
            "time t [s]", "axial displacement [m]", styles))}, {"foreshortening.csv": frame.to_csv(index=False)}


def _terms_sections(results: dict[str, SceneResults], study: Study, runner: Runner
                    ) -> tuple[list[Section], dict[str, bytes], dict[str, str]]:
    base = results[SPIN_UP]
    full = base.runs["rsm-stiffened"].result
    series = {"all four terms": full}
    rows = [{"terms kept": "all four (rsm-stiffened)", "status": full.status, "peak |η_B| [m]": _peak(full),
             "θ̇_cr [rad/s]": None}]
    sets = {"all four terms": None}
    for name, dropped in TERM_SWITCHES.items():
        item = results[name]
        result = item.runs["rsm-stiffened"].result
        label = f"without {dropped}"
        series[label] = result
        sets[label] = item.scene.run.terms
        rows.append({"terms kept": ", ".join(item.scene.run.terms), "status": result.status,
                     "peak |η_B| [m]": _peak(result), "θ̇_cr [rad/s]": critical_rate(item.scene, "rsm-stiffened")})
    scene = base.scene
    pngs = {"terms_response.png": figures.png(figures.tip_response(
        "rsm-stiffened on the spin-up to 4 rad/s with one term of eq. (28) left out at a time", series,
        scene.hub.motion(), base.summary["critical_rate"], base.summary["crosses_critical_at"], ("tip_transverse",)))}
    rates = campbell.default_rates(scene, study.campbell_rates)
    points, critical = [], {}
    for label, terms in sets.items():
        switched = replace(scene, run=replace(scene.run, terms=terms))
        for point in campbell.campbell(switched, rates, ("rsm-stiffened",), min(2, study.campbell_modes),
                                       runner=runner):
            if point.model == "rsm-stiffened":
                points.append(replace(point, model=label))
        rate = critical_rate(switched, "rsm-stiffened")
        if rate is not None:
            critical[label] = rate
    frame = points_frame(points)
    alts = _terms_alts(dict(zip(sets, rows)), frame, critical)
    pngs["terms_frequencies.png"] = figures.png(figures.campbell_diagram(
        "rsm-stiffened's modes 1 and 2 against the hub rate with one term left out at a time", frame, critical))
    table = pd.DataFrame(rows)
    text = (
        "The linear models take a list of the terms they keep (`terms=` in Python, `[run] terms` in a scene): "
        "`softening` −θ̇² M_m v, `coriolis` 2θ̇ G v̇, `stiffening` K_G v and `hub_acceleration` θ̈ (f_a − G v). "
        "Left out one at a time from rsm-stiffened on exercise 1's spin-up: without the stiffening it is the "
        "paper's model and diverges; without the softening only the stiffening is left and the beam is too "
        "stiff; without the Coriolis coupling hardly anything changes for this slender beam; without the hub "
        "acceleration nothing bends the beam during the ramp. The frequencies tell the same story (below): "
        "only the set without stiffening has a θ̇_cr, the one without softening rises fastest, and at a constant "
        "rate the hub acceleration does nothing and the Coriolis coupling hardly anything, so three lines lie on "
        f"top of each other. Exercises {', '.join(f'`{name}`' for name in TERM_SWITCHES)}; data: "
        f"{file_link('terms.csv')}."
    )
    return [Section("What each term does", text, significant(table, 4), image="terms_response.png", alt=alts[0]),
            Section("", image="terms_frequencies.png", alt=alts[1])], pngs, {"terms.csv": table.to_csv(index=False)}


def _terms_alts(rows: dict[str, dict], frame: pd.DataFrame, critical: dict[str, float]) -> tuple[str, str]:
    """What the two term-switch figures show, in words: each set's run (``rows`` by the set's label)
    and its mode 1 at the top rate (NaN: unstable)."""
    runs = "; ".join(f"{label}: {row['status']}" + (f", peak |η_B| {row['peak |η_B| [m]']:.3g} m"
                                                   if row["status"] == "ok" else "") for label, row in rows.items())
    response = ("The transverse tip deflection η_B against time t of rsm-stiffened on the spin-up to 4 rad/s with "
                f"all four terms of eq. (28) and with one left out at a time, with the hub rate. {runs}.")
    mode1 = frame[frame["mode"] == 1]
    top = mode1[mode1["rate"] == mode1["rate"].max()]
    ends = "; ".join(f"{line.model} " + (f"{line.frequency:.3g} rad/s" if np.isfinite(line.frequency) else "unstable")
                     for line in top.itertuples())
    zero = "; ".join(f"the set {label} reaches zero at θ̇_cr = {rate:.4g} rad/s" for label, rate in critical.items())
    frequencies = ("Campbell diagram of rsm-stiffened's modes 1 and 2 in rad/s against the hub rate in rad/s, with all "
                   f"four terms and with one left out at a time: {zero or 'no set reaches zero'}. Mode 1 at "
                   f"{top['rate'].max():.3g} rad/s: {ends}.")
    return response, frequencies


def _animation_section(item: SceneResults, study: Study) -> tuple[list[Section], dict[str, bytes], dict[str, str]]:
    scene, runs, summary = item.scene, item.runs, item.summary
    shown = {name: runs[name].result for name in ("rsm", "rsm-stiffened", "ancf")}
    frames = np.arange(0.0, scene.run.end_time + 1e-9, study.frame_step)
    extent = 2.0 * max(float(np.abs(runs["ancf"].result.shape[..., 1]).max()), 0.05 * scene.beam.length)
    text = (
        f"The centre line in the frame turning with the hub during exercise `{SPIN_UP}`, true to scale: the "
        f"zero-order model ({palette.colour_word('rsm')}) bends back further and further as the hub approaches "
        "θ̇_cr, its stiffness K − θ̇² M_m falling towards zero, runs away once the hub has passed it and stops at "
        f"the divergence bound; the first-order model ({palette.colour_word('rsm-stiffened')}) and ANCF "
        f"({palette.colour_word('ancf')}) stay together, bent back while the hub "
        "accelerates and swinging about the straight line after the ramp. "
        f"One frame every {study.frame_step:g} s."
    )
    gif = figures.beam_animation(scene.name, shown, scene.hub.motion(), summary["critical_rate"], frames, extent)
    paper = shown["rsm"]
    fate = (f"is gone after its divergence at t = {paper.diverged_at:.2f} s" if paper.status == "diverged"
            else "stays bounded")
    alt = (f"Animation, {frames.size} frames over {frames[-1]:g} s: the centre lines of {', '.join(shown)} as η "
           "against ξ in m in the frame turning with the hub, true to scale, with the time and the hub rate against "
           f"θ̇_cr = {summary['critical_rate']:.3g} rad/s above. The paper's model rsm bends back further as the hub "
           f"nears θ̇_cr, runs away past it and {fate}; rsm-stiffened and ancf stay together, bent back during the "
           "ramp and swinging about the straight line after it.")
    return [Section("Animation: linear against nonlinear", text, image="spin_up.gif", alt=alt)], {"spin_up.gif": gif}, {}


def _free_hub_section(results: dict[str, SceneResults]) -> tuple[list[Section], dict[str, bytes], dict[str, str]]:
    """The same torque on the flexible and the stiff beam: the chain's hub rate against the rigid
    body's, and the ripple left once the torque is off."""
    series, rows, frames = {}, [], []
    for name in FREE_HUB:
        scene, result = results[name].scene, results[name].runs["chain"].result
        hub = scene.hub.motion()
        rigid = hub.rigid_motion(scene.beam).angular_velocity(result.time)
        after = result.time >= hub.end
        label = "flexible (the paper's beam)" if name == FREE_HUB[0] else "100 times stiffer"
        series[f"{label}: chain"] = (result.time, result.hub_rate)
        series[f"{label}: rigid body"] = (result.time, rigid)
        ripple = float(np.ptp(result.hub_rate[after])) if after.sum() > 1 else None
        rows.append({"beam": label, "peak |η_B| [m]": _peak(result),
                     "largest lag behind the rigid body [rad/s]": float(np.max(rigid - result.hub_rate)),
                     "ripple after the torque [rad/s]": ripple,
                     "angular momentum drift": result.solver_stats.get("angular_momentum_drift")})
        frames.append(pd.DataFrame({"beam": label, "time": result.time, "hub_rate": result.hub_rate,
                                    "rigid_hub_rate": rigid}))
    styles = {label: {"linestyle": "--" if "rigid" in label else "-",
                      "color": palette.model_colour("chain") if label.startswith("flexible")
                      else palette.variant_colour("chain")} for label in series}
    table = pd.DataFrame(rows)
    flexible, stiff = rows

    def ripple(row: dict) -> str:
        value = row["ripple after the torque [rad/s]"]
        return "(the run ends before the torque does)" if value is None else f"{value:.3g} rad/s"

    text = (
        "A motor does not prescribe the hub's rate: it applies a torque, and the hub's angle becomes an unknown "
        "(`[hub] drive = \"torque\"`, docs/free-hub.md). The same torque turns a hub of 20 kg m² with the "
        "paper's beam and with one 100 times stiffer (same mass). The rigid body would follow "
        "θ̈ = τ / (J_hub + J_beam) (dashed). The flexible beam bends back while the hub accelerates, so the hub "
        f"lags by up to {flexible['largest lag behind the rigid body [rad/s]']:.3g} rad/s and, once the torque is off, "
        f"its rate keeps rippling by {ripple(flexible)} as the beam swings and "
        "trades angular momentum with it; the stiff beam's hub lags by "
        f"{stiff['largest lag behind the rigid body [rad/s]']:.2g} rad/s and ripples by "
        f"{ripple(stiff)}. A prescribed rate hides this coupling. Exercises "
        f"`{FREE_HUB[0]}` and `{FREE_HUB[1]}`; data: {file_link('free_hub.csv')}."
    )
    alt = ("The chain's hub rate θ̇ in rad/s against time t in s under the same torque, on the paper's beam and on "
           "one 100 times stiffer, each beside the rigid body's rate (dashed): the flexible beam's hub lags by up to "
           f"{flexible['largest lag behind the rigid body [rad/s]']:.3g} rad/s and ripples by {ripple(flexible)} "
           f"after the torque; the stiff beam's lags by {stiff['largest lag behind the rigid body [rad/s]']:.2g} rad/s "
           "and follows the rigid body.")
    png = figures.png(figures.curves("The chain's hub rate under the same torque, flexible and stiff beam", series,
                                     "time t [s]", "hub rate θ̇ [rad/s]", styles))
    return ([Section("A hub driven by a torque", text, significant(table, 3), image="free_hub.png", alt=alt)],
            {"free_hub.png": png}, {"free_hub.csv": pd.concat(frames).to_csv(index=False)})


def _exercises_section(scenes: dict[str, Scene]) -> Section:
    rows = [{"exercise": f"`{name}`", "run it": f"`python -m validation run {name}`",
             "what you should see": scenes[name].description} for name in EXERCISES]
    text = (
        f"Each exercise is a scene bundled with the suite, the file `{SCENE_FOLDER}/<name without lesson->.toml` "
        "(its comments say more); `python -m validation scenes` lists them and the run commands below work from "
        "any folder. `run` writes `results/<scene>/timeseries.csv` and `summary.json` in the folder it runs in, and "
        "`shape.npz` (the centre line) where the scene's `outputs` ask for it; `python -m validation campbell NAME` "
        "draws the Campbell diagram of a scene's beam. Change a key (the tip mass, the final rate, the terms) in a "
        "copy of the file (`python -m validation scenes --json` gives each scene's `file`) and predict the result "
        "before you run it. Teacher's notes: docs/lesson.md."
    )
    return Section("Exercises", text, pd.DataFrame(rows))


#: The files ``write_lesson`` writes, relative to its folder.
LESSON_FILES = (
    "index.html", "README.md", "campbell_0.png", "campbell_1.png", "campbell_0.csv", "campbell_1.csv",
    "southwell.csv", "spin_up.png", "spin_up_timeseries.csv", "tension.png", "tension.csv", "foreshortening.png",
    "foreshortening.csv", "terms_response.png", "terms_frequencies.png", "terms.csv", "spin_up.gif",
    "floating_frame.png", "free_hub.png", "free_hub.csv", TIMINGS_FILE,
)


def _require_concluded(results: dict[str, SceneResults]) -> None:
    """Refuse, in one line, a lesson built on a run without samples (lost with its worker, or
    failed before its first output time): there is nothing to draw."""
    for name, item in results.items():
        for model, run in item.runs.items():
            if run.result.time.size == 0:
                raise EnvironmentFault(f"lesson: the {model} run of exercise {name} concluded nothing "
                                       f"({run.result.message}); run the lesson again")


def write_lesson(out: str | Path, *, study: Study = FULL, runner: Runner | None = None,
                 show_progress: bool = False) -> Path:
    """Write the lesson into ``out`` from the runner's results; return the folder.

    ``out`` is claimed (``OutputFolder``) before anything is computed: a file there that the
    suite did not write is never overwritten.

    Parameters
    ----------
    out : folder
        Where ``LESSON_FILES`` are written: index.html, README.md, the PNG and GIF files and the
        CSV data.
    study : Study
        How much to compute (``FULL`` by default; a shorter one for a quick look).
    runner : Runner, optional
        Where the results come from (default ``Runner.open()``: the default store, every core).
    """
    start = time.perf_counter()
    folder = OutputFolder(out, volatile=[TIMINGS_FILE])
    folder.claim(LESSON_FILES)
    scenes = lesson_scenes(study)
    runner = Runner.open() if runner is None else runner
    gathered = gather_with_progress(runner, list(scenes.values()), show_progress)
    results = dict(zip(scenes, gathered))
    _require_concluded(results)
    sections = [_introduction(), _models_section()]
    files: dict[str, bytes | str] = {}
    pngs: dict[str, bytes] = {}
    for made in (_campbell_sections(scenes, study, runner), _spin_up_sections(results[SPIN_UP]),
                 _floating_frame_section(results[SPIN_UP]), _tension_section(scenes), _foreshortening_section(results[SPIN_UP]),
                 _terms_sections(results, study, runner), _animation_section(results[SPIN_UP], study),
                 _free_hub_section(results)):
        sections += made[0]
        pngs |= made[1]
        files |= made[1] | made[2]
    sections.append(_exercises_section(scenes))
    prov = provenance()  # a figure is kept while none of the lesson's data moved (baseline.settle)
    files, _ = settled(folder, gathered, files, lambda kept: {
        "README.md": markdown(sections, prov, TITLE, COMMAND), "index.html": html_page(sections, kept, prov, TITLE, COMMAND)},
        scenes={"spin_up_timeseries.csv": scenes[SPIN_UP].name}, sources=dict.fromkeys(pngs, tuple(
            name for name in files if name.endswith(".csv"))))
    files[TIMINGS_FILE] = timings_frame(gathered, time.perf_counter() - start).to_csv(index=False)
    if set(files) != set(LESSON_FILES):
        raise RuntimeError(f"lesson: LESSON_FILES does not list what the lesson makes: {sorted(set(files) ^ set(LESSON_FILES))}")
    for name, data in files.items():
        folder.write(name, data)
    folder.finish(remove_stale=True)
    return Path(out)
