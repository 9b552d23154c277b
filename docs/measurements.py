"""Measures the figures of docs/design.md and docs/stiffened-model.md, one subcommand per table (``--write``: docs/data/).

Run from the repository root with the project's environment, for example

    .venv/bin/python docs/measurements.py exudyn-settings
    .venv/bin/python docs/measurements.py references
    .venv/bin/python docs/measurements.py reduced-basis
    .venv/bin/python docs/measurements.py axial-ringing
    .venv/bin/python docs/measurements.py stiffened
    .venv/bin/python docs/measurements.py identification
    .venv/bin/python docs/measurements.py scale-invariance
    .venv/bin/python docs/measurements.py generality
    .venv/bin/python docs/measurements.py hard-cases
    .venv/bin/python docs/measurements.py stocky
    .venv/bin/python docs/measurements.py all
    .venv/bin/python docs/measurements.py fragments

Every table is plain text on stdout, headed by the date, the command, the machine's load
and the code version (commit and a hash of models/*.py); with ``--write`` the tables and
that header also go to docs/data/<subcommand>.json, from which ``fragments`` (docs/fragments.py)
renders the generated blocks of docs/*.md and README.md. Only the public API is used (``models.simulate``, ``models.BeamParameters``, the hub
profiles and ``validation.pipeline.accuracy.relative_error``), and every solver setting
is passed explicitly, so that a change of a default does not change a figure silently. The
exceptions are ``scale-invariance`` and ``generality``, whose subject is the defaults
themselves: they run every model as a scene would (``simulate`` without options, and the
runner with its verification, on the seeded design of tests/generality_design.py), and
``stocky``, which runs the suite's own Campbell and parting studies through the runner.

Error of a run: max_t |y - y_ref| / max_t |y_ref| on the common 0.01 s output grid, for
y = eta_B ("eta") and y = xi_B - xi_B(0) ("xi"). Wall times are solve times
(``SimulationResult.wall_time_s``, build excluded), the median of ``--repeat`` runs
(default 3) unless a table says "single run"; they are illustrative (a 2-core machine).

Figures printed by the project's own commands are not repeated here:
``.venv/bin/python -m validation integrators`` (Radau against RK4 on Fig. 4),
``... convergence`` (ANCF elements, chain segments), ``... bench`` (work-precision) and
``... campbell`` (the frequencies of every model and the continuum).
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import io
import json
import math
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import fragments
from models import BeamParameters, SpinUp, rsm_stiffened, scales, simulate
from validation.pipeline.accuracy import relative_error
from validation.pipeline.scene import Scene
from validation.studies.bench.speed import large_sweep
from validation.studies.bench.study import FULL
from validation.studies.campbell import identify, tap_scene
from validation.support.provenance import Provenance, describe

#: The paper's Fig. 4 scene: w_f = 2 rad/s reached after t_f = 15 s, 30 s simulated.
FIG4_RAMP, FIG4_END = 15.0, 30.0
#: The abrupt spin-up: w_f = 0.5 rad/s reached after 0.5 s.
ABRUPT = (0.5, 0.5)
OUTPUT_STEP = 0.01
SEGMENTS = 20
ELEMENTS = 8
#: Fine generalized-alpha step of the Exudyn reference runs, s.
FINE_STEP = 0.00125
#: Simulated time of the long free vibration with the reduced basis (axial-ringing), s.
LONG_RUN_END = 600.5


# --------------------------------------------------------------------------- runs


def beam(tip_mass: float = 0.0) -> BeamParameters:
    """The paper's beam (Section 4) with ``tip_mass`` set explicitly (n: the options' ``SEGMENTS``)."""
    return BeamParameters(tip_mass=tip_mass)


def exudyn_options(
    name: str,
    b: BeamParameters,
    *,
    step: float,
    spectral_radius: float,
    newton_tolerance: float | None = None,
    adaptive_step: bool = True,
) -> dict:
    """Every option of ``chain`` / ``ancf`` given explicitly (``None``: the scaled tolerance)."""
    options = dict(
        step=step,
        spectral_radius=spectral_radius,
        newton_tolerance=newton_tolerance,
        adaptive_step=adaptive_step,
        damping=0.0,
        divergence_threshold=b.length,
    )
    if name == "ancf":
        options["elements"] = ELEMENTS
    else:
        options["segments"] = SEGMENTS
    return options


def rsm_options(b: BeamParameters, *, method: str, modes: int | None, rtol: float = 1e-7,
                rk4_safety: float = 0.9) -> dict:
    """Every option of ``rsm`` the chosen method uses, given explicitly."""
    options = dict(segments=SEGMENTS, method=method, modes=modes, divergence_threshold=b.length)
    if method in ("radau", "exact"):
        options["rtol"] = rtol
    else:
        options["rk4_safety"] = rk4_safety
    return options


class Run:
    """A configuration run ``repeat`` times: the first result and the median wall time."""

    def __init__(self, name, b, hub, end_time, repeat, **options):
        self.results = [simulate(name, b, hub, end_time, OUTPUT_STEP, **options)
                        for _ in range(max(repeat, 1))]
        self.result = self.results[0]
        self.wall = statistics.median(r.wall_time_s for r in self.results)
        self.repeat = len(self.results)

    def errors(self, reference) -> tuple[float, float]:
        return (relative_error(self.result, reference, "tip_transverse"),
                relative_error(self.result, reference, "tip_axial"))

    @property
    def stats(self) -> dict:
        return self.result.solver_stats


# --------------------------------------------------------------------------- printing


def fmt_error(value: float, status: str = "ok") -> str:
    if status != "ok":
        return "-"
    return "inf" if value == float("inf") else f"{value:.1e}"


#: The tables the running subcommand printed, in order, for ``--write`` (docs/data/<command>.json).
TABLES: list[dict] = []


def table(headers: list[str], rows: list[list], note: str = "") -> None:
    """Print a plain-text table, columns right-aligned, and keep it in ``TABLES``."""
    cells = [[str(c) for c in row] for row in rows]
    if not TABLES or "headers" in TABLES[-1]:
        TABLES.append({"title": ""})
    TABLES[-1].update(headers=list(headers), rows=cells, note=note)
    widths = [max(len(h), *(len(r[k]) for r in cells)) if cells else len(h)
              for k, h in enumerate(headers)]
    line = "  ".join(h.rjust(w) for h, w in zip(headers, widths))
    print(line)
    print("-" * len(line))
    for r in cells:
        print("  ".join(c.rjust(w) for c, w in zip(r, widths)))
    if note:
        print(note)
    print()


def heading(title: str) -> None:
    TABLES.append({"title": title})
    print(title)
    print("=" * len(title))


ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))  # the test designs scale-invariance and generality measure


def code_version(described: Provenance) -> str:
    """The commit, whether models/ differs from it, and the models' code digest (the one in
    every store key, ``validation.support.provenance.code_versions``)."""
    dirty = " (models/ modified)" if described.revision.changed else ""
    return f"commit {described.revision.short}{dirty}, models source {described.code['models_source'][:12]}"


def header(command: str) -> None:
    described = describe(paths=("models",))
    versions = [f"{package} {described.code[package]}" for package in ("numpy", "scipy", "exudyn")]
    now = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    print(f"# docs/measurements.py {command}   date {now}")
    print(f"# {described.machine.machine}, {described.machine.cpu_count} cores, load average "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}; python {described.machine.python}, "
          + ", ".join(versions))
    print(f"# {code_version(described)}")
    print()


# --------------------------------------------------------------------------- exudyn-settings


def exudyn_fig4(repeat: int) -> None:
    heading("Exudyn settings on Fig. 4: SpinUp(2, 15), 30 s, m_T = 0, chain n = 20, ANCF 8 elements")
    b = beam()
    hub = SpinUp(2.0, FIG4_RAMP)
    rows, tolerances = [], []
    for name in ("chain", "ancf"):
        ref = Run(name, b, hub, FIG4_END, 1,
                  **exudyn_options(name, b, step=FINE_STEP, spectral_radius=0.7))
        tolerances.append(f"{name} {ref.stats['newton_tolerance']:.2e} N")
        configs = [(0.9, 0.01), (0.8, 0.01), (0.7, 0.01), (0.7, 0.02), (0.7, 0.005)]
        for rho, h in configs:
            run = Run(name, b, hub, FIG4_END, repeat,
                      **exudyn_options(name, b, step=h, spectral_radius=rho))
            s, steps = run.stats, max(run.result.steps, 1)
            eta, xi = run.errors(ref.result)
            rows.append([name, rho, h, run.result.status, run.result.steps,
                         f"{s['newton_iterations'] / steps:.2f}", f"{s['jacobian_updates'] / steps:.2f}",
                         s["newton_failures"], f"{run.wall:.2f}",
                         fmt_error(eta, run.result.status), fmt_error(xi, run.result.status)])
        rows.append([name, "0.7", FINE_STEP, ref.result.status, ref.result.steps, "", "", "",
                     f"{ref.wall:.2f}*", "(ref)", "(ref)"])
    table(["model", "rho_inf", "step [s]", "status", "steps", "Newton it/step", "Jac/step",
           "Newton fail", "wall [s]", "err eta", "err xi"], rows,
          f"Reference: the same model at step {FINE_STEP} s, rho_inf 0.7 (*: single run). "
          "Newton tolerance: the scaled default (newton_tolerance=None),\n"
          f"{', '.join(tolerances)}; adaptive step on; wall: median of {repeat}.")


def exudyn_high_spin(repeat: int) -> None:
    heading("Exudyn settings at high spin: SpinUp(w_f, 15), 30 s, step 0.01 s, m_T = 0")
    b = beam()
    rows = []
    for wf in (10.0, 20.0):
        hub = SpinUp(wf, FIG4_RAMP)
        for name in ("chain", "ancf"):
            ref = Run(name, b, hub, FIG4_END, 1,
                      **exudyn_options(name, b, step=FINE_STEP, spectral_radius=0.7))
            for rho in (0.9, 0.8, 0.7):
                run = Run(name, b, hub, FIG4_END, repeat,
                          **exudyn_options(name, b, step=0.01, spectral_radius=rho))
                r, s = run.result, run.stats
                stop = ("-" if r.status == "ok" else
                        f"{r.diverged_at:.2f}" if r.diverged_at is not None else f"{r.time[-1]:.2f}")
                eta, xi = run.errors(ref.result)
                rows.append([wf, name, rho, r.status, stop, r.steps, s["newton_failures"],
                             s["step_reductions"], f"{run.wall:.2f}",
                             fmt_error(eta, r.status), fmt_error(xi, r.status)])
            rows.append([wf, name, "0.7", ref.result.status, "-", ref.result.steps,
                         ref.stats["newton_failures"], ref.stats["step_reductions"],
                         f"{ref.wall:.2f}*", f"(ref h={FINE_STEP})", ""])
    table(["w_f", "model", "rho_inf", "status", "stopped at [s]", "steps", "Newton fail",
           "step halvings", "wall [s]", "err eta", "err xi"], rows,
          f"diverged: |eta_B| or |xi_B - xi_B(0)| > L; failed: Newton failed at the smallest "
          f"step (10 halvings).\nErrors against the reference row (*: single run); wall: median "
          f"of {repeat}.")


def exudyn_newton(repeat: int) -> None:
    end = 0.5
    heading(f"Newton tolerance: first {end} s of Fig. 4, step 0.01 s, rho_inf 0.7")
    b = beam()
    hub = SpinUp(2.0, FIG4_RAMP)
    rows = []
    for name in ("chain", "ancf"):
        for tolerance in (1e-10, 1e-9, 1e-8, 3e-8, 1e-7, 1e-6, None):
            for adaptive in (True, False):
                if tolerance is not None and tolerance > 1e-10 and not adaptive:
                    continue
                run = Run(name, b, hub, end, 1, **exudyn_options(
                    name, b, step=0.01, spectral_radius=0.7, newton_tolerance=tolerance,
                    adaptive_step=adaptive))
                r, s = run.result, run.stats
                stop = "-" if r.status == "ok" else r.message.split(":")[0].replace(
                    "Exudyn solver stopped at ", "")
                label = f"{tolerance:g}" if tolerance is not None else f"None = {s['newton_tolerance']:.1e}"
                rows.append([name, label, "on" if adaptive else "off", r.status, stop, r.steps,
                             s["newton_iterations"], s["newton_failures"], s["step_reductions"]])
    table(["model", "newton_tolerance [N]", "adaptive", "status", "stopped at", "steps",
           "Newton it", "Newton fail", "step halvings"], rows,
          "1e-10 N is Exudyn's own default absolute tolerance; None is the project's scaled one.\n"
          "Single runs (status and counts do not vary).")


SECTIONS = {"fig4": exudyn_fig4, "high-spin": exudyn_high_spin, "newton": exudyn_newton}


def cmd_exudyn_settings(args) -> None:
    for section in args.section or list(SECTIONS):
        SECTIONS[section](args.repeat)


# --------------------------------------------------------------------------- reduced-basis


MODES = (None, 1, 2, 3, 4, 6, 8, 12)


def full_highest_frequency(b: BeamParameters) -> float:
    """omega_max of the full model: the reduced basis with all 3n modes is eq. (28) itself."""
    r = simulate("rsm", b, SpinUp(*ABRUPT), OUTPUT_STEP, OUTPUT_STEP,
                 **rsm_options(b, method="radau", modes=3 * SEGMENTS))
    return r.solver_stats["highest_frequency"]


def cmd_reduced_basis(args) -> None:
    repeat, window = args.repeat, args.full_window
    b = beam()
    omega_max = full_highest_frequency(b)

    heading("Reduced basis on Fig. 4: SpinUp(2, 15), 30 s, n = 20, m_T = 0, Radau rtol 1e-7")
    hub = SpinUp(2.0, FIG4_RAMP)
    ref = Run("rsm", b, hub, FIG4_END, 1, **rsm_options(b, method="radau", modes=None, rtol=1e-10))
    rows = []
    for m in MODES:
        run = Run("rsm", b, hub, FIG4_END, repeat, **rsm_options(b, method="radau", modes=m))
        floor = Run("rsm", b, hub, FIG4_END, 1,
                    **rsm_options(b, method="radau", modes=m, rtol=1e-10)) if m else None
        eta, xi = run.errors(ref.result)
        feta, fxi = floor.errors(ref.result) if floor else (0.0, 0.0)
        rows.append(["full" if m is None else m, run.stats.get("basis_size", 3 * SEGMENTS),
                     f"{run.stats.get('highest_frequency', omega_max):.1f}",
                     fmt_error(eta), fmt_error(xi), run.result.steps, f"{run.wall:.3f}",
                     fmt_error(feta) if floor else "(ref)", fmt_error(fxi) if floor else "(ref)"])
    table(["modes m", "size", "omega_m [rad/s]", "err eta", "err xi", "steps", "wall [s]",
           "floor eta", "floor xi"], rows,
          f"Reference: full model, Radau rtol 1e-10 ({ref.result.steps} steps, {ref.wall:.1f} s, "
          "single run). floor: the same basis at rtol 1e-10 against it\n(the error of the basis "
          f"itself). size: m + quasi-static corrections. Wall: median of {repeat}.")

    heading("Reduced basis on the abrupt spin-up: SpinUp(0.5, 0.5), 30 s, n = 20, m_T = 0, "
            "Radau rtol 1e-7")
    hub = SpinUp(*ABRUPT)
    ref = Run("rsm", b, hub, FIG4_END, 1, **rsm_options(b, method="rk4", modes=None))
    rows = []
    for m in MODES:
        end = window if m is None else FIG4_END
        run = Run("rsm", b, hub, end, 1 if m is None else repeat,
                  **rsm_options(b, method="radau", modes=m))
        eta, xi = run.errors(ref.result)
        rows.append(["full" if m is None else m, f"{end:g}",
                     run.stats.get("basis_size", 3 * SEGMENTS),
                     f"{run.stats.get('highest_frequency', omega_max):.1f}",
                     fmt_error(eta, run.result.status), fmt_error(xi, run.result.status),
                     run.result.steps, f"{run.result.steps / end:.0f}",
                     f"{run.wall:.2f}" + ("*" if m is None else "")])
    table(["modes m", "window [s]", "size", "omega_m [rad/s]", "err eta", "err xi", "steps",
           "steps/s", "wall [s]"], rows,
          f"Reference: full model, the paper's RK4 at 0.9 of its stability limit (step "
          f"{ref.stats['step_size']:.3e} s, {ref.result.steps} steps, {ref.wall:.1f} s, single "
          f"run).\nThe full model with Radau "
          f"runs on the first {window:g} s only (*: single run; errors over that window); "
          f"wall: median of {repeat}.")


# --------------------------------------------------------------------------- references


def cmd_references(args) -> None:
    b = beam()
    heading("The linear model's references: full Radau at rtol 1e-10 against the paper's RK4 "
            "(n = 20, m_T = 0)")
    rows = []
    for label, hub, end in (("Fig. 4, SpinUp(2, 15)", SpinUp(2.0, FIG4_RAMP), FIG4_END),
                            ("abrupt, SpinUp(0.5, 0.5)", SpinUp(*ABRUPT), args.abrupt_window)):
        radau = Run("rsm", b, hub, end, 1, **rsm_options(b, method="radau", modes=None, rtol=1e-10))
        rk4 = Run("rsm", b, hub, end, 1, **rsm_options(b, method="rk4", modes=None))
        eta, xi = radau.errors(rk4.result)
        rows.append([label, f"{end:g}", radau.result.steps, f"{radau.wall:.1f}", rk4.result.steps,
                     f"{rk4.stats['step_size']:.3e}", f"{rk4.wall:.1f}", fmt_error(eta), fmt_error(xi)])
    table(["scene", "window [s]", "Radau steps", "Radau wall [s]", "RK4 steps", "RK4 step [s]",
           "RK4 wall [s]", "diff eta", "diff xi"], rows,
          "diff: max_t |y_Radau - y_RK4| / max_t |y_RK4|. The abrupt case runs on a short window "
          "(Radau at 1e-10 follows the axial ringing).\nSingle runs.")


# --------------------------------------------------------------------------- axial-ringing


def cmd_axial_ringing(args) -> None:
    b = beam()
    t1, t2 = args.window
    omega_max = full_highest_frequency(b)
    heading(f"Axial ringing after SpinUp(0.5, 0.5), n = 20, m_T = 0: Radau steps between "
            f"t = {t1:g} s and {t2:g} s (hub at constant rate)")
    rows = []
    cases = [("full", None, 1e-6), ("full", None, 1e-7), ("full", None, 1e-8), ("4 modes", 4, 1e-7),
             ("12 modes", 12, 1e-7), ("13 modes", 13, 1e-7)]
    for label, m, rtol in cases:
        hub = SpinUp(*ABRUPT)
        short = simulate("rsm", b, hub, t1, OUTPUT_STEP, **rsm_options(b, method="radau", modes=m, rtol=rtol))
        long = simulate("rsm", b, hub, t2, OUTPUT_STEP, **rsm_options(b, method="radau", modes=m, rtol=rtol))
        steps = long.steps - short.steps
        per_second = steps / (t2 - t1)
        omega = long.solver_stats.get("highest_frequency", omega_max)
        rows.append([label, f"{rtol:g}", f"{omega:.1f}", long.steps, f"{per_second:.0f}",
                     f"{1 / per_second:.2e}", f"{2 * math.pi / omega:.2e}",
                     f"{long.wall_time_s / long.steps * 1e3:.2f}"])
    axial = math.pi / (2 * b.length) * (b.youngs_modulus / b.density) ** 0.5
    hub = SpinUp(2.0, FIG4_RAMP)
    smooth = simulate("rsm", b, hub, FIG4_END, OUTPUT_STEP,
                      **rsm_options(b, method="radau", modes=None, rtol=1e-7))
    table(["model", "rtol", "omega_max [rad/s]", f"steps to {t2:g} s", "steps/s",
           "mean step [s]", "2 pi/omega_max [s]", "ms/step"], rows,
          f"For comparison, the full model on Fig. 4 (SpinUp(2, 15), 30 s, rtol 1e-7): "
          f"{smooth.steps} steps ({smooth.steps / FIG4_END:.0f} per second).\n"
          f"Modes 1-12 are bending modes; mode 13 is the first axial one (the clamped-free bar: "
          f"pi/(2L) sqrt(E/rho) = {axial:.1f} rad/s).\nSingle runs; ms/step is illustrative.")

    if args.long_run:
        end = LONG_RUN_END
        heading(f"Long free vibration with the reduced basis: SpinUp(0.5, 0.5), {end:g} s, 4 modes, "
                "Radau rtol 1e-7")
        run = Run("rsm", b, SpinUp(*ABRUPT), end, 1, **rsm_options(b, method="radau", modes=4, rtol=1e-7))
        table(["status", "steps", "wall [s]"],
              [[run.result.status, run.result.steps, f"{run.wall:.1f}"]], "Single run.")


# --------------------------------------------------------------------------- main


# --------------------------------------------------------------------------- stiffened


def cmd_stiffened(args) -> None:
    """Peak |eta_B| of the four models on Fig. 4's spin-up (t_f = 15 s, 30 s) to 2, 4, 10 rad/s."""
    heading("Peak |eta_B| [m] on SpinUp(w_f, 15 s), 30 s, m_T = 0, n = 20, 8 ANCF elements")
    rows = []
    for final_rate in (2.0, 4.0, 10.0):
        b, hub = beam(), SpinUp(final_rate, FIG4_RAMP)
        step = scales.exudyn_step(b, hub)
        runs = {name: simulate(name, b, hub, FIG4_END, OUTPUT_STEP,
                               **(rsm_options(b, method="radau", modes=None) if name.startswith("rsm")
                                  else exudyn_options(name, b, step=step, spectral_radius=0.7)))
                for name in ("rsm", "rsm-stiffened", "chain", "ancf")}
        peak = {name: float(np.abs(r.tip_transverse).max()) for name, r in runs.items()}
        rsm = runs["rsm"]
        rows.append([f"{final_rate:g}", f"{step:g}",
                     f"{peak['rsm']:.4f}" if rsm.status == "ok" else f"diverged at {rsm.diverged_at:.2f} s",
                     f"{peak['rsm-stiffened']:.4f}", f"{peak['chain']:.4f}", f"{peak['ancf']:.4f}",
                     f"{peak['rsm-stiffened'] / peak['chain'] - 1:+.1e}", f"{peak['rsm-stiffened'] / peak['ancf'] - 1:+.1e}",
                     f"{peak['chain'] / peak['ancf'] - 1:+.1e}"])
    table(["w_f", "Exudyn h [s]", "rsm", "rsm-stiffened", "chain", "ancf", "stiff/chain-1", "stiff/ancf-1",
           "chain/ancf-1"], rows)


# --------------------------------------------------------------------------- defaults


def cmd_scale_invariance(args) -> None:
    """The paper's beam (m_T = 0.1 kg, SpinUp(2, 15), 30 s) against a copy ten times smaller with
    the same dimensionless groups (tests/test_scale_invariance.py), every model at its defaults."""
    from test_scale_invariance import END, HUB, PAPER, SCALE, smaller

    heading("Scale invariance at default settings: max |eta/L - eta'/L'| and the same for xi, of the peak")
    small, rows = smaller(PAPER, SCALE), []
    for name in ("rsm", "rsm-stiffened", "chain", "ancf"):
        big = simulate(name, PAPER, HUB, END)
        tiny = simulate(name, small, SpinUp(HUB.final_rate * SCALE, HUB.ramp_time / SCALE), END / SCALE)
        diffs = []
        for output in ("tip_transverse", "tip_axial"):
            a, b = getattr(big, output) / PAPER.length, getattr(tiny, output) / small.length
            diffs.append(f"{np.abs(a - b).max() / np.abs(a).max():.1e}")
        rows.append([name, f"{big.status} / {tiny.status}", *diffs, f"{big.steps} / {tiny.steps}"])
    table(["model", "status", "eta", "xi", "steps"], rows)


def cmd_generality(args) -> None:
    """Every scene of tests/generality_design.py through the runner at default settings (a
    scratch store): the configuration, its own estimated error, the distance to the same model
    refined to 2n (or 2 elements) and h/2, and the wall time (single runs)."""

    from generality_design import beams, scenes
    from test_generality import refined, worst

    from models import continuum
    from validation.pipeline.execution import Execution
    from validation.pipeline.runner import Runner

    heading("Generality design at default settings: estimated against actual error (of the peak)")
    design, rows = dict(beams()), []
    with tempfile.TemporaryDirectory() as store:
        runner = Runner.open(store, execution=Execution(workers=1))  # single runs: their wall times are quoted
        for scene in scenes():
            b = design[scene.name.split("-")[0]]
            (runs,) = runner.scenes([scene])
            for name, run in runs.items():
                reference = runner.result(scene, refined(run.configuration))
                rows.append([scene.name, f"{b.length:.3g}", f"{continuum.critical_rate(b) / (2 * math.pi):.3g}",
                             f"{b.tip_mass / b.beam_mass:.3g}", name, run.configuration.label(),
                             len(run.refinements), run.result.status, run.verified,
                             f"{max(run.estimated_error.values()):.2g}",
                             f"{worst(run.result, reference, scene.outputs):.2g}", f"{run.result.wall_time_s:.2f}"])
            rows.append([scene.name, "", "", "", "chain - ancf", "", "", "", "", "",
                         f"{worst(runs['chain'].result, runs['ancf'].result, scene.outputs):.2g}", ""])
    table(["scene", "L [m]", "f_1 [Hz]", "m_T/m", "model", "configuration", "refinements", "status", "verified",
           "estimated", "actual", "wall [s]"], rows,
          "actual: against the same model at 2n (or 2 elements) and h/2; chain - ancf: their distance")


# --------------------------------------------------------------------------- hard-cases


def cmd_hard_cases(args) -> None:
    """The full hard-case design of validation/studies/hard_cases.py (the test runs a small
    part of it): every model through the runner at default settings (a scratch store), its
    estimate and verdict, and its actual error against the converged run."""
    import functools

    from validation.pipeline.runner import Runner
    from validation.studies import hard_cases

    heading(f"Hard cases ({args.cases} scenes, seed {hard_cases.SEED}): estimated against actual error (of the peak)")
    rows, wrong = [], 0
    with tempfile.TemporaryDirectory() as folder:
        cases = [(scene, model) for scene in hard_cases.design(args.cases) for model in scene.run.models]
        outcomes = Runner.open(args.store or folder).map(
            [functools.partial(hard_cases.evaluate, scene, model) for scene, model in cases])
        for (scene, model), o in zip(cases, outcomes):
            if not isinstance(o, hard_cases.Outcome):  # a Lost task: its worker died twice
                raise RuntimeError(f"hard case {scene.name} / {model} lost with its worker: {o.reason}")
            bad = bool(o.verified) and o.actual > scene.run.verify_bound
            wrong += bad
            estimated = "-" if o.estimated is None else f"{o.estimated:.2g}"
            rows.append([o.case, model, o.configuration, o.status, estimated,
                         {True: "yes", False: "no", None: "-"}[o.verified], f"{o.actual:.2g}",
                         f"{o.reference_change:.1g}", "WRONG" if bad else "", o.reason[:90]])
    table(["case", "model", "configuration", "status", "estimated", "verified", "actual", "ref. change", "",
           "why not verified"], rows,
          f"actual: against the converged run (hard_cases.reference); ref. change: that run against one twice as "
          f"coarse; verified runs over the bound: {wrong}")


# --------------------------------------------------------------------------- identification


def cmd_identification(args) -> None:
    """Frequencies identified from the tapped free vibration of validation/studies/campbell.py:
    rsm-stiffened (integrated by Radau to rtol 1e-7) against its own eigenvalues, and the
    chain and ANCF at the study's step (1/40 of the highest mode's period) against a step
    halved, whose difference is three quarters of the generalized-alpha period error."""
    heading("Identified frequencies, paper's beam, 3 modes: relative error or change")
    rows = []
    for tip_mass in (0.0, 0.5):
        scene = Scene(name="identification", beam=beam(tip_mass))
        for rate in (0.0, 4.0, 10.0):
            tap = tap_scene(scene, rate, 3)
            hub, run = tap.hub.motion(), tap.run

            def frequencies(name, **options):
                result = simulate(name, tap.beam, hub, run.end_time, run.output_step, initial_state="steady",
                                  **options)
                free = result.time >= tap.hub.ramp_time - 1e-9
                return identify(result.tip_transverse[free], run.output_step, 3)

            stiffened = frequencies("rsm-stiffened", **rsm_options(tap.beam, method="radau", modes=None))
            row = [f"{tip_mass:g}", f"{rate:g}",
                   " ".join(f"{e:.1e}" for e in stiffened / rsm_stiffened.frequencies(tap.beam, SEGMENTS, rate, 3) - 1)]
            for name in ("chain", "ancf"):
                step = tap.discretisation.step
                coarse = frequencies(name, **exudyn_options(name, tap.beam, step=step, spectral_radius=0.7))
                fine = frequencies(name, **exudyn_options(name, tap.beam, step=step / 2, spectral_radius=0.7))
                row.append(" ".join(f"{e:+.1e}" for e in coarse / fine - 1))
            rows.append(row)
    table(["m_T", "W [rad/s]", "rsm-stiffened vs eigen (modes 1-3)", "chain h vs h/2", "ancf h vs h/2"], rows)


# --------------------------------------------------------------------------- linear-speed

#: Issue 19's scenes: (label, tip mass kg, model, hub, end time s).
LINEAR_SPEED_SCENES = (
    ("fig4-wf2", 0.0, "rsm", SpinUp(2.0, FIG4_RAMP), FIG4_END),
    ("fig7-wf2", 0.5, "rsm", SpinUp(2.0, 30.0), 60.0),
    ("short ramp", 0.0, "rsm-stiffened", SpinUp(2.0, 0.65), 20.0),
)


def cmd_linear_speed(args) -> None:
    """The linear models before (Radau on every phase, the former default) and now (exact
    phases, collocated ramps) against the paper's RK4 in the same run, then a 1000-point sweep."""
    heading("The linear models: Radau (before) and the exact method (now) against the paper's RK4 (n = 20)")
    rows = []
    for label, tip_mass, model, hub, end in LINEAR_SPEED_SCENES:
        b = beam(tip_mass)
        rk4 = Run(model, b, hub, end, 1, **rsm_options(b, method="rk4", modes=None))
        for method in ("radau", "exact"):
            once = Run(model, b, hub, end, 1, **rsm_options(b, method=method, modes=None))
            run = once if once.wall > 5.0 else Run(model, b, hub, end, args.repeat, **rsm_options(b, method=method,
                                                                                                    modes=None))
            eta, xi = run.errors(rk4.result)
            divergence = (f"{abs(run.result.diverged_at - rk4.result.diverged_at):.1e}"
                          if run.result.status == rk4.result.status == "diverged" else "-")
            rows.append([label, model, method, run.result.status, run.result.steps, f"{run.wall:.4f}", run.repeat,
                         f"{rk4.wall:.1f}", f"{rk4.wall / run.wall:.0f}", fmt_error(eta, "ok"), fmt_error(xi, "ok"),
                         divergence])
    table(["scene", "model", "method", "status", "steps", "solve [s]", "runs", "RK4 solve [s]", "RK4 / solve",
           "diff eta", "diff xi", "|t_div - t_div RK4| [s]"], rows,
          "diff: max_t |y - y_RK4| / max_t |y_RK4| (up to the divergence where there is one); radau: rtol 1e-7; "
          "exact: its default collocation step (models.scales.collocation_step).\nsolve: median of 'runs' runs "
          "(one where a run takes over 5 s); RK4 single run.")
    heading("A 1000-point sweep of rsm over hub rate x tip mass on fig4-wf2 (2 local processes, empty store)")
    record = large_sweep(FULL, log=lambda text: None)
    table(["points", "end time [s]", "workers", "wall [s]", "points / s", "target [s]"],
          [[record.points, f"{record.end_time:g}", record.workers, f"{record.wall_time_s:.1f}",
            f"{record.points_per_s:.0f}", f"{record.target_s:g}"]], "Single sweep (workers start inside the time).")


# --------------------------------------------------------------------------- exudyn-step

#: How the hub and the checks reach an Exudyn step: (variant, symbolic offset, pre-step function,
#: steps between readings of B). The variants without the checks are measurements only (no
#: divergence stop, no budget).
EXUDYN_STEP_VARIANTS = (
    ("before: offset set per step, B read every step", False, "full", 1),
    ("symbolic offset, B read every step", True, "full", 1),
    ("now: symbolic offset, B read every check interval", True, "full", None),
    ("symbolic offset, empty pre-step function", True, "empty", None),
    ("symbolic offset, no pre-step function", True, "none", None),
)


def cmd_exudyn_step(args) -> None:
    """The share of an Exudyn step spent in Python: the chain and ANCF on Fig. 4 (w_f = 2 rad/s,
    30 s) with the hub offset set by the pre-step function or given as a symbolic function, B
    read every step or every ``DIVERGENCE_CHECK_INTERVAL``, and with the pre-step function
    emptied or left out (internals patched for the measurement)."""
    from models import exudyn_common

    heading("The Exudyn step's Python: hub offset and pre-step checks (fig4-wf2, 30 s, default settings)")
    prescribe, guarded, interval = (exudyn_common.prescribe_angle, exudyn_common._guarded,
                                    exudyn_common.DIVERGENCE_CHECK_INTERVAL)
    pre_steps = {"full": guarded, "empty": lambda function, caught, signals=None: (lambda mbs, t: True),
                 "none": lambda function, caught, signals=None: 0}
    rows = []
    try:
        for model in ("chain", "ancf"):
            walls: dict[str, list[float]] = {variant[0]: [] for variant in EXUDYN_STEP_VARIANTS}
            steps = {}
            for _ in range(args.repeat):  # interleaved: the machine's drift falls on every variant alike
                for name, symbolic, pre_step, every in EXUDYN_STEP_VARIANTS:
                    exudyn_common.prescribe_angle = prescribe if symbolic else (lambda mbs, constraint, hub: False)
                    exudyn_common._guarded = pre_steps[pre_step]
                    exudyn_common.DIVERGENCE_CHECK_INTERVAL = every or interval
                    result = simulate(model, beam(0.0), SpinUp(2.0, FIG4_RAMP), FIG4_END, OUTPUT_STEP)
                    walls[name].append(result.wall_time_s)
                    steps[name] = result.steps
            before = statistics.median(walls[EXUDYN_STEP_VARIANTS[0][0]])
            bare = statistics.median(walls[EXUDYN_STEP_VARIANTS[-1][0]])
            for name, *_ in EXUDYN_STEP_VARIANTS:
                median = statistics.median(walls[name])
                rows.append([model, name, steps[name], f"{median:.3f}", f"{min(walls[name]):.3f}",
                             f"{max(walls[name]):.3f}", f"{median / before:.2f}",
                             f"{1e6 * (median - bare) / steps[name]:.1f}"])
    finally:
        exudyn_common.prescribe_angle, exudyn_common._guarded = prescribe, guarded
        exudyn_common.DIVERGENCE_CHECK_INTERVAL = interval
    table(["model", "hub offset and pre-step", "steps", "solve [s]", "min [s]", "max [s]", "of before",
           "us per step over none"], rows,
          f"solve: median of {args.repeat} runs of each variant, interleaved; 'over none': (solve - solve without a "
          f"pre-step function) / steps; check interval: {interval} step attempts.")


# --------------------------------------------------------------------------- formulations

#: The spin-ups of the formulations' table: Fig. 4's ramp to these w_f, rad/s.
FORMULATION_RATES = (2.0, 4.0, 10.0)
FORMULATION_MODELS = ("rsm", "rsm-stiffened", "chain", "ancf", "beam2d", "ffrf", "ffrf-stiffened")
#: The window of the floating frame's convergence studies on Fig. 4, s.
FFRF_WINDOW = 10.0


def _formulation_peaks(args) -> None:
    heading("Peak |eta_B| [m] of every model at its defaults on SpinUp(w_f, 15 s), 30 s, m_T = 0")
    rows = []
    for final_rate in FORMULATION_RATES:
        hub, cells, solve = SpinUp(final_rate, FIG4_RAMP), [], []
        for name in FORMULATION_MODELS:
            walls = []
            for _ in range(args.repeat):
                result = simulate(name, beam(), hub, FIG4_END, OUTPUT_STEP)
                walls.append(result.wall_time_s)
            cells.append(f"{np.abs(result.tip_transverse).max():.4f}" if result.status == "ok"
                         else f"{result.status} at {result.diverged_at:.2f} s")
            solve.append(f"{statistics.median(walls):.3f}")
        rows.append([f"{final_rate:g}", *cells])
        rows.append([f"{final_rate:g} solve [s]", *solve])
    table(["w_f", *FORMULATION_MODELS], rows, f"solve: median of {args.repeat} runs.")


def _beam2d_elements(args) -> None:
    heading("beam2d on fig4-wf2: peak |eta_B| against elements and order, against 32 quadratic elements")
    reference = float(np.abs(simulate("beam2d", beam(), SpinUp(2.0, FIG4_RAMP), FIG4_END, OUTPUT_STEP,
                                      elements=32, element_order=2).tip_transverse).max())
    rows = []
    for order, counts in ((1, (8, 16, 32, 64)), (2, (2, 4, 8, 16))):
        for count in counts:
            walls = []
            for _ in range(args.repeat):
                result = simulate("beam2d", beam(), SpinUp(2.0, FIG4_RAMP), FIG4_END, OUTPUT_STEP,
                                  elements=count, element_order=order)
                walls.append(result.wall_time_s)
            peak = float(np.abs(result.tip_transverse).max())
            rows.append([order, count, order * count + 1, f"{peak:.6f}", f"{peak / reference - 1:+.1e}",
                         f"{statistics.median(walls):.3f}"])
    table(["order", "elements", "nodes", "peak [m]", "to 32 quadratic", "solve [s]"], rows,
          f"solve: median of {args.repeat} runs.")


def _ffrf_critical(args) -> None:
    from models import continuum, rsm_linear
    from models.ffrf_basis import modal_beam

    heading("ffrf: theta'_cr (its first frequency at rest) against the continuum and Table 1's rsm")
    rows = []
    for tip_mass in (0.0, 0.1, 0.5):
        b = beam(tip_mass)
        frame, exact = modal_beam(b, 2).critical_rate, continuum.critical_rate(b)
        rows.append([f"{tip_mass:g}", f"{frame:.6f}", f"{exact:.6f}", f"{frame / exact - 1:+.1e}",
                     f"{rsm_linear.critical_rate(b, SEGMENTS):.4f}", f"{rsm_linear.critical_rate(b, 160):.6f}"])
    table(["m_T [kg]", "ffrf", "continuum", "ffrf/continuum-1", "rsm n = 20", "rsm n = 160"], rows)


def _ffrf_convergence(args) -> None:
    import models.ffrf_basis as basis

    heading(f"ffrf on fig4-wf2 ({FFRF_WINDOW:g} s): change of eta_B and xi_B with the mesh, the modes and the "
            "axial modes, relative to each peak")
    hub = SpinUp(2.0, FIG4_RAMP)

    def run(**options):
        return simulate("ffrf", beam(), hub, FFRF_WINDOW, OUTPUT_STEP, **options)

    def change(a, b) -> list[str]:
        return [f"{np.abs(getattr(a, o) - getattr(b, o)).max() / np.abs(getattr(a, o)).max():.1e}"
                for o in ("tip_transverse", "tip_axial")]

    rows = []
    meshes = {count: run(modes=2, elements=count) for count in (24, 48, 96, 192, 384)}
    rows += [["elements", f"{count // 2} -> {count}", *change(meshes[count], meshes[count // 2])]
             for count in (48, 96, 192, 384)]
    bases = {m: run(modes=m) for m in (1, 2, 4, 8, 16)}
    rows += [["modes", f"{m // 2} -> {m}", *change(bases[m], bases[m // 2])] for m in (2, 4, 8, 16)]
    axial = basis.AXIAL_MODES
    try:
        for count in (2, 4, 8):
            basis.AXIAL_MODES = count
            basis.modal_beam.cache_clear()
            rows.append(["axial modes", f"{axial} -> {count}", *change(run(modes=2), bases[2])])
    finally:
        basis.AXIAL_MODES = axial
        basis.modal_beam.cache_clear()
    table(["knob", "levels", "eta_B", "xi_B"], rows,
          "max_t |y_finer - y_coarser| / max_t |y_finer|; defaults otherwise (96 elements, 2 modes, 1 axial mode, "
          "the physics step).")


def cmd_formulations(args) -> None:
    """Every formulation on Fig. 4's spin-ups; beam2d's element order; ffrf's critical rate and its
    convergence in mesh, modes and axial modes (docs/beam-formulations.md)."""
    _formulation_peaks(args)
    _beam2d_elements(args)
    _ffrf_critical(args)
    _ffrf_convergence(args)


def _chung_yoo() -> None:
    from dataclasses import replace

    from models import rotating_continuum
    from validation.pipeline.scene import load_scene
    from validation.studies.parting import CHUNG_YOO, CHUNG_YOO_RATES, SCENE

    stocky = load_scene(SCENE)
    heading("The continuum with axial motion and Coriolis coupling against Chung and Yoo's Table 2 (slenderness 70)")
    rows = []
    for delta, published in CHUNG_YOO.items():
        b = replace(stocky.beam, hub_radius=delta * stocky.beam.length)
        omega_s = scales.omega_s(b)
        for gamma, value in zip(CHUNG_YOO_RATES, published):
            frequency, chordwise = rotating_continuum.coupled_modes(b, gamma * omega_s, 96)
            veered = gamma == 50 and delta == 5.0
            coupled = (frequency[0] if veered else frequency[chordwise > 0.5][0]) / omega_s
            inextensible = rotating_continuum.frequencies(b, gamma * omega_s, 1, elements=96)[0] / omega_s
            rows.append([f"{delta:g}", f"{gamma:g}", f"{value:.4f}", f"{coupled:.5f}", f"{coupled / value - 1:+.1e}",
                         f"{inextensible:.5f}", f"{inextensible / value - 1:+.1e}", "yes" if veered else ""])
    table(["r / L", "W / omega_s", "published", "continuum", "to published", "inextensible", "to published",
           "veered"], rows,
          "96 Hermite elements; frequencies / omega_s. The published values as transcribed in two codes that test "
          "against the paper; veered: the lowest coupled mode, most of its kinetic energy axial.")


def _identification_steps() -> None:
    from validation.pipeline.configuration import scene_configuration
    from validation.pipeline.runner import Runner
    from validation.studies import campbell
    from validation.pipeline.scene import load_scene
    from validation.studies.parting import SCENE

    scene = load_scene(SCENE)
    omega_s = scales.omega_s(scene.beam)
    heading(f"The chain's identified mode 1 on {SCENE} at 10 omega_s against the step of its free vibration")
    rows = []
    with tempfile.TemporaryDirectory() as store:
        runner = Runner.open(store)
        for halvings in range(campbell.MAX_HALVINGS + 1):
            tap = campbell.tap_scene(scene, 10 * omega_s, 1, halvings)
            result = runner.result(tap, scene_configuration("chain", tap))
            free = result.time >= tap.hub.ramp_time - 1e-9 * tap.run.end_time
            found = campbell.identify(result.tip_transverse[free], tap.run.output_step, 1)[0]
            rows.append([halvings, f"{tap.discretisation.step:.3e}", f"{found / omega_s:.5f}",
                         f"{np.abs(result.tip_transverse[free]).max() / scene.beam.length:.1e}"])
    table(["halvings", "step [s]", "mode 1 / omega_s", "max |eta_B| / L"], rows,
          "The free vibration of campbell.tap_scene at its step halved so many times (modes = 1).")


def _partings() -> None:
    from validation.pipeline.runner import Runner
    from validation.pipeline.scene import load_scene
    from validation.studies import parting

    heading("Where the formulations part on the stocky beam: mode 1, its numerical error and its difference "
            "to each reference")
    with tempfile.TemporaryDirectory() as store:
        found = parting.partings(runner=Runner.open(store))
    omega_s = scales.omega_s(load_scene(parting.SCENE).beam)
    rows = []
    for row in found:
        rate = row.rate / omega_s
        if row.frequency is None:
            rows.append([row.model, f"{rate:.3g}", "unstable", "-", "-", "-", "-"])
            continue
        rows.append([row.model, f"{rate:.3g}", f"{row.frequency / omega_s:.5f}",
                     "-" if row.error is None else f"{row.error / row.frequency:.1e}",
                     f"{row.frequency / row.continuum - 1:+.1e}", f"{row.frequency / row.inextensible - 1:+.1e}",
                     {True: "parts", False: "within its error", None: "not verified"}[row.parts]])
    table(["model", "W / omega_s", "mode 1 / omega_s", "numerical error", "to continuum", "to inextensible",
           "against the continuum"], rows,
          "validation.studies.parting: numerical error = step study + spatial study (scene's level, two finer), "
          "relative; the differences relative to each reference.")


def cmd_stocky(args) -> None:
    """The stocky beam: the extensible continuum against the published table, the identification's
    step, and where the formulations part (docs/beam-formulations.md)."""
    _chung_yoo()
    _identification_steps()
    _partings()


#: Torques of the free-hub table (N m) on the hub of torque-spin-up (J_hub = 20 kg m^2, the
#: torque ramped on over 3 s, held to 12 s, off by 15 s), 30 s each: below, past and far past
#: the linear model's theta'_cr for a rigid beam.
FREE_HUB_TORQUES = (8.2, 16.9, 23.0)


def cmd_free_hub(args) -> None:
    """The zero-order model past theta'_cr on a free hub (docs/free-hub.md): the same torque
    profile at three levels, rsm against rsm-stiffened and the chain."""
    from models.hub_torque import TorqueHub
    from models.rsm_linear import critical_rate

    beam = BeamParameters()
    critical = critical_rate(beam, 20)
    heading(f"A free hub past theta'_cr = {critical:.3f} rad/s (n = 20): J_hub = 20 kg m^2, torque ramped on "
            "0-3 s, held, off 12-15 s, 30 s, m_T = 0")
    rows = []
    for torque in FREE_HUB_TORQUES:
        hub = TorqueHub(20.0, (0.0, 3.0, 12.0, 15.0), (0.0, torque, torque, 0.0))
        rigid = float(hub.rigid_motion(beam).angular_velocity(30.0))
        for model in ("rsm", "rsm-stiffened", "chain"):
            r = simulate(model, beam, hub, 30.0, 0.01)
            end = "-" if r.diverged_at is not None else f"{r.hub_rate[-1]:.3f}"
            rows.append([f"{torque:g}", f"{rigid:.3f}", model, r.status,
                         "-" if r.diverged_at is None else f"{r.diverged_at:.2f}", f"{np.abs(r.tip_transverse).max():.3f}",
                         f"{r.hub_rate.max():.3f}", end, f"{r.solver_stats['angular_momentum_drift']:.1e}",
                         f"{r.steps}"])
    table(["torque [N m]", "rigid rate [rad/s]", "model", "status", "diverged at [s]", "peak |eta_B| [m]",
           "largest hub rate [rad/s]", "hub rate at 30 s [rad/s]", "angular momentum drift", "steps"], rows,
          "rigid rate: theta' at 30 s of the rigid beam, int tau dt / (J_hub + J_beam); divergence bound L = 8 m.")


# --------------------------------------------------------------------------- blas-kernels

#: OpenBLAS kernels measured against the first (``OPENBLAS_CORETYPE``; a processor selects one).
KERNELS = ("Haswell", "SkylakeX", "Sandybridge")
_KERNEL_RUN = """
import sys, numpy as np
from models import BeamParameters, SpinUp, simulate
b, hub = BeamParameters(), SpinUp(float(sys.argv[2]), {ramp})
r = simulate(sys.argv[1], b, hub, {end}, {step}, segments={n}, method="exact", rtol=1e-7, divergence_threshold=b.length)
np.save(sys.argv[3], np.stack([r.tip_transverse, r.tip_axial]))
"""


def _kernel_series(model: str, final_rate: float, kernel: str, threads: int, folder: str) -> np.ndarray:
    """The linear model's tip series on Fig. 4's spin-up, computed in a process with that kernel."""
    import subprocess

    path = os.path.join(folder, f"{model}-{final_rate}-{kernel}-{threads}.npy")
    code = _KERNEL_RUN.format(ramp=FIG4_RAMP, end=FIG4_END, step=OUTPUT_STEP, n=SEGMENTS)
    env = os.environ | {"OPENBLAS_CORETYPE": kernel, "OPENBLAS_NUM_THREADS": str(threads), "PYTHONPATH": str(ROOT)}
    subprocess.run([sys.executable, "-c", code, model, str(final_rate), path], env=env, check=True)
    return np.load(path)


def cmd_blas_kernels(args) -> None:
    """How far the linear models' series move with the BLAS kernel and thread count (docs/design.md
    section 8: why a regenerated report is compared within tolerance, not byte for byte)."""
    heading(f"Largest |y - y_{KERNELS[0]}| / max |y_{KERNELS[0]}| on SpinUp(w_f, 15 s), 30 s, n = 20, exact method")
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for model in ("rsm", "rsm-stiffened"):
            for final_rate in (1.0, 2.0):
                base = _kernel_series(model, final_rate, KERNELS[0], 1, folder)
                for kernel, threads in [(k, 1) for k in KERNELS[1:]] + [(KERNELS[0], 2)]:
                    other = _kernel_series(model, final_rate, kernel, threads, folder)
                    rows.append([model, f"{final_rate:g}", f"{kernel}, {threads} thread(s)"] + [
                        f"{float(np.max(np.abs(other[k] - base[k])) / np.max(np.abs(base[k]))):.1e}" for k in (0, 1)])
    table(["model", "w_f [rad/s]", "against", "eta_B", "xi_B"], rows,
          f"against {KERNELS[0]} with 1 thread; 0.0e+00: bit for bit the same.")


# --------------------------------------------------------------------------- chain-step

#: The chain-step table: (n, rho_inf, Newton tolerance over the default) per row, steps h, 2 h, 4 h (s).
CHAIN_STEP_VARIANTS = ((160, 0.7, 1.0), (160, 0.7, 0.1), (160, 0.5, 1.0), (160, 0.9, 1.0), (80, 0.7, 1.0), (20, 0.7, 1.0))
CHAIN_STEPS = (0.01, 0.02, 0.04)


def _plateau_frequency(r, after: float) -> float:
    """The first mode's frequency in eta_B after ``after`` (s): a + b t + A sin(w t + phi) fitted."""
    from scipy.optimize import curve_fit
    keep = r.time > after
    t, y = r.time[keep] - after, r.tip_transverse[keep]
    (_, _, _, w, _), _ = curve_fit(lambda t, a, b, A, w, p: a + b * t + A * np.sin(w * t + p), t, y,
                                   p0=[y.mean(), 0.0, np.abs(y - y.mean()).max(), 3.1, 0.0])
    return float(w)


def cmd_chain_step(args) -> None:
    """The chain's step study on fig4-wf2 (design.md section 7): eta_B and xi_B changes between
    h, 2 h and 4 h and the first mode's frequency in the plateau, for n, rho_inf and the Newton
    tolerance varied one at a time."""
    beam, hub = BeamParameters(), SpinUp(final_rate=2.0, ramp_time=15.0)
    heading("The chain's step study on fig4-wf2 (30 s; h = 0.01, 0.02, 0.04 s)")
    rows = []
    for segments, radius, tighter in CHAIN_STEP_VARIANTS:
        runs = []
        for h in CHAIN_STEPS:
            options = dict(segments=segments, step=h, spectral_radius=radius)
            if tighter != 1.0:
                default = simulate("chain", beam, hub, 30.0, 0.01, segments=segments, step=h).solver_stats
                options["newton_tolerance"] = tighter * default["newton_tolerance"]
            runs.append(simulate("chain", beam, hub, 30.0, 0.01, **options))
        changes = []
        for output in ("tip_transverse", "tip_axial"):
            f = [getattr(r, output) for r in runs]
            peak = float(np.abs(f[0]).max())
            changes += [f"{np.abs(f[1] - f[0]).max() / peak:.2g}", f"{np.abs(f[2] - f[1]).max() / peak:.2g}"]
        late = runs[0].time[np.argmax(np.abs(runs[1].tip_transverse - runs[0].tip_transverse))]
        rows.append([str(segments), f"{radius:g}", f"{tighter:g}", *changes, f"{late:.1f}",
                     *(f"{_plateau_frequency(r, 16.0):.4f}" for r in runs)])
    table(["n", "rho_inf", "Newton tol. / default", "eta_B h-2h", "eta_B 2h-4h", "xi_B h-2h", "xi_B 2h-4h",
           "t of eta_B h-2h [s]", "w1 plateau h [rad/s]", "w1 2h", "w1 4h"], rows,
          "changes relative to the run's peak; w1: the first mode's frequency in eta_B over 16-30 s (fitted).")


COMMANDS = {
    "chain-step": cmd_chain_step,
    "exudyn-settings": cmd_exudyn_settings,
    "references": cmd_references,
    "reduced-basis": cmd_reduced_basis,
    "axial-ringing": cmd_axial_ringing,
    "stiffened": cmd_stiffened,
    "identification": cmd_identification,
    "scale-invariance": cmd_scale_invariance,
    "generality": cmd_generality,
    "hard-cases": cmd_hard_cases,
    "linear-speed": cmd_linear_speed,
    "exudyn-step": cmd_exudyn_step,
    "formulations": cmd_formulations,
    "stocky": cmd_stocky,
    "free-hub": cmd_free_hub,
    "blas-kernels": cmd_blas_kernels,
}


def build_parser() -> argparse.ArgumentParser:
    """The command line: one subparser per table, plus ``all`` and ``fragments``."""
    parser = argparse.ArgumentParser(
        prog=".venv/bin/python docs/measurements.py",
        description=__doc__.splitlines()[0],
    )
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--repeat", type=int, default=3,
                        help="runs per timed configuration, the median is printed (default 3)")
    common.add_argument("--write", action="store_true",
                        help="also write the tables to docs/data/<subcommand>.json, the source of the "
                        "docs' generated blocks (then run the fragments subcommand)")
    sub = parser.add_subparsers(dest="command", required=True, metavar="SUBCOMMAND")
    p = sub.add_parser("exudyn-settings", parents=[common],
                       help="generalized-alpha spectral radius, step and Newton tolerance of "
                       "the chain and ANCF models")
    p.add_argument("--section", action="append", choices=list(SECTIONS),
                   help="only this table (repeatable; default: all three)")
    p = sub.add_parser("references", parents=[common],
                       help="the linear model's references: Radau at rtol 1e-10 against RK4")
    p.add_argument("--abrupt-window", type=float, default=1.5, metavar="T",
                   help="simulated time of the abrupt spin-up comparison, s (default 1.5)")
    p = sub.add_parser("reduced-basis", parents=[common],
                       help="modes m of the reduced linear model on Fig. 4 and on the abrupt "
                       "spin-up")
    p.add_argument("--full-window", type=float, default=3.0, metavar="T",
                   help="simulated time of the full Radau run on the abrupt spin-up, s (default 3)")
    p = sub.add_parser("axial-ringing", parents=[common],
                       help="Radau steps per second of the full linear model after an abrupt "
                       "start, against 4 modes")
    p.add_argument("--window", type=float, nargs=2, default=(1.0, 3.0), metavar=("T1", "T2"),
                   help="count the steps between T1 and T2, s (default 1 3)")
    p.add_argument("--no-long-run", dest="long_run", action="store_false",
                   help=f"skip the {LONG_RUN_END:g} s run with 4 modes")
    sub.add_parser("stiffened", parents=[common],
                   help="peak eta_B of the four models on spin-ups to 2, 4 and 10 rad/s")
    sub.add_parser("identification", parents=[common],
                   help="accuracy of the Campbell diagram's identified frequencies")
    sub.add_parser("scale-invariance", parents=[common],
                   help="the paper's beam against a copy ten times smaller, every model at its defaults")
    sub.add_parser("generality", parents=[common],
                   help="the generality design through the runner at default settings")
    p = sub.add_parser("hard-cases", parents=[common],
                       help="the hard-case design of the error estimate, every model")
    p.add_argument("--cases", type=int, default=12, help="scenes of the design (default 12, two of each kind)")
    p.add_argument("--store", help="results store to reuse (default: a scratch store, removed afterwards)")
    sub.add_parser("linear-speed", parents=[common],
                   help="the linear models' Radau and exact method against RK4, and a 1000-point sweep "
                   "(about 4 minutes)")
    sub.add_parser("exudyn-step", parents=[common],
                   help="the Exudyn step's Python share: hub offset in the pre-step or symbolic, checks or none "
                   "(about 2 minutes at --repeat 9)")
    sub.add_parser("formulations", parents=[common],
                   help="beam2d, ffrf and ffrf-stiffened beside the others: Fig. 4 peaks, element order, critical "
                   "rates, convergence of the floating frame (about 2 minutes)")
    sub.add_parser("stocky", parents=[common],
                   help="the stocky beam: the extensible continuum against Chung and Yoo's table, the identification's "
                   "step, where the formulations part (about a minute)")
    sub.add_parser("chain-step", parents=[common],
                   help="the chain's step study on fig4-wf2 against n, rho_inf and the Newton tolerance")
    sub.add_parser("free-hub", parents=[common],
                   help="the zero-order model past theta'_cr on a torque-driven hub, against rsm-stiffened and the "
                   "chain (about 10 minutes)")
    sub.add_parser("blas-kernels", parents=[common],
                   help="how far the linear models' series move with OpenBLAS's kernel and thread count (a minute)")
    p = sub.add_parser("all", parents=[common], help="every subcommand above, in order")
    p.set_defaults(cases=12, store=None, section=None, full_window=3.0, window=(1.0, 3.0), long_run=True,
                   abrupt_window=1.5)
    p = sub.add_parser("fragments", help="rewrite every generated block of docs/*.md and README.md from "
                       "the committed sources (reports/, docs/data/)")
    p.add_argument("--check", action="store_true", help="change nothing; exit 1 naming each stale block")
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command == "fragments":
        return fragments.main(args.check)
    if args.repeat < 1:
        parser.error("--repeat must be >= 1")
    if args.command in ("axial-ringing", "all") and not 0 < args.window[0] < args.window[1]:
        parser.error("--window: need 0 < T1 < T2")

    if args.write and getattr(args, "section", None):
        parser.error("--write: a data file holds every table of its subcommand; drop --section")

    commands = list(COMMANDS) if args.command == "all" else [args.command]
    for command in commands:
        run_command(command, args)
    return 0


def run_command(command: str, args: argparse.Namespace) -> None:
    """Print one subcommand's tables; with ``--write`` also keep them in docs/data/<command>.json."""
    start = time.perf_counter()
    TABLES.clear()
    provenance = io.StringIO()
    with contextlib.redirect_stdout(provenance):
        header(command)
    print(provenance.getvalue(), end="")
    COMMANDS[command](args)
    print(f"# {command}: {time.perf_counter() - start:.0f} s")
    print()
    sys.stdout.flush()
    if args.write:
        path = fragments.DATA / f"{command}.json"
        path.parent.mkdir(exist_ok=True)
        data = {"command": command, "arguments": sys.argv[1:],
                "provenance": [line for line in provenance.getvalue().splitlines() if line],
                "tables": TABLES}
        path.write_text(json.dumps(data, indent=1, ensure_ascii=False) + "\n")
        print(f"# wrote {path.relative_to(ROOT)}")


if __name__ == "__main__":
    sys.exit(main())
