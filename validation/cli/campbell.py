"""``campbell [SCENE]``: in-plane bending frequencies against the constant hub rate for each model and the continuum."""

from __future__ import annotations

import argparse
import contextlib
import math
import sys
from typing import TYPE_CHECKING

from models import MODEL_MODULES
from validation.cli.common import add_store_argument, folder_argument, runner, stdout_to_stderr

#: The beam of the paper (Section 4, m_T = 0, n = 20).
DEFAULT_SCENE = "fig4-wf2"
DEFAULT_MODES = 3
#: Most modes a diagram takes: the continuum reference takes 8 elements a mode, a dense
#: eigenproblem of 16 K unknowns at every rate, and a diagram reads the lowest few.
MAX_MODES = 50
#: Most rates one diagram takes (each is an eigenproblem per linear model and a run per Exudyn model).
MAX_RATES = 1000

if TYPE_CHECKING:  # imported when the command runs: the command line starts at once
    import pandas as pd

    from validation.studies.campbell import CampbellRecord


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scene", nargs="?", default=DEFAULT_SCENE, metavar="SCENE",
                        help=f"bundled scene or TOML file whose beam (n, ANCF elements, tip mass, [run] terms) is "
                             f"used (default {DEFAULT_SCENE}: the paper's beam)")
    parser.add_argument("--rates", metavar="LIST|START:STOP:STEP",
                        help="hub rates in rad/s: a comma-separated list, or START:STOP:STEP with STOP included "
                             "(default 25 rates from 0 to the larger of 3 omega_1(0), omega_1(0) the continuum's "
                             "first frequency at rest, about theta'_cr of the paper's model, and the scene's largest "
                             "hub rate); the Southwell fit computes its own low rates where these have fewer than "
                             "4 up to 0.5 omega_1(0)")
    parser.add_argument("--models", metavar="LIST",
                        help="comma-separated models (default every model: " + ",".join(MODEL_MODULES) + ")")
    parser.add_argument("--modes", type=_modes, default=DEFAULT_MODES, metavar="K",
                        help=f"bending modes per model, 1..{MAX_MODES} (default {DEFAULT_MODES})")
    parser.add_argument("--dimensionless", action="store_true",
                        help="table and figure in rate / omega_s and frequency / omega_s, omega_s = sqrt(EI/(rho A L^4))")
    parser.add_argument("--json", action="store_true",
                        help="print a JSON list of {model, rate, mode, frequency, method, error, note, error_of} "
                             "(rad/s; frequency null for an unstable mode; method eigen or identified; error: the "
                             "estimated numerical error of what error_of names, null where none could be made, note "
                             "says why) and nothing else; the references are continuum (with axial unknowns and their "
                             "Coriolis coupling) and continuum-inextensible")
    parser.add_argument("--out", type=folder_argument("--out"), metavar="DIR",
                        help="write DIR/campbell.png, campbell.csv, campbell.json, southwell.csv and "
                             "campbell_record.json (the whole record: validation/reporting/campbell.py)")
    parser.add_argument("--spatial", action="store_true",
                        help="also study every model's own discretisation (its segments, elements or modes at the "
                             "scene's level and twice and four times it: at least three times the runs), so that each "
                             "error covers it too (error_of names what an error covers)")
    parser.add_argument("--force", action="store_true", help="recompute the identification runs")
    add_store_argument(parser)


def _modes(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if not 1 <= value <= MAX_MODES:
        raise argparse.ArgumentTypeError(f"--modes = {text!r}: must be an integer in 1..{MAX_MODES}")
    return value


def parse_rates(text: str):
    """Rates (rad/s, a NumPy array) from ``--rates``: ``0,1.5,3`` or ``0:10:0.5`` (STOP included),
    each a constant hub rate (``ConstantRate``'s range)."""
    import numpy as np

    from models.hub import ConstantRate
    from validation.pipeline.scene import reason

    if not text.strip():
        raise ValueError(f"--rates = {text!r}: must list at least one rate (rad/s); leave it out for the default rates")
    message = (f"--rates = {text!r}: must be at most {MAX_RATES} comma-separated finite rates in rad/s, or "
               "START:STOP:STEP with STEP > 0")
    try:
        if ":" in text:
            start, stop, step = (float(part) for part in text.split(":"))
            count = (stop - start) / step + 1 if step > 0 and stop >= start else math.nan
            if not 1 <= count <= MAX_RATES + 1e-9:
                raise ValueError(message)
            rates = start + step * np.arange(int(np.floor(count - 1 + 1e-9)) + 1)
        else:
            rates = np.array([float(part) for part in text.split(",")])
    except ValueError:
        raise ValueError(message) from None
    if not 1 <= rates.size <= MAX_RATES or not np.all(np.isfinite(rates)):
        raise ValueError(message)
    for rate in rates:
        try:
            ConstantRate(float(rate))
        except ValueError as error:
            raise ValueError(f"--rates = {text!r}: the rate {rate:g} rad/s {reason(error)}") from None
    return rates


def _format(title: str, frame: pd.DataFrame, record: CampbellRecord, low: float, scale: float, unit: str) -> str:
    import numpy as np

    critical, southwell = record.critical_rates, record.southwell
    models = list(dict.fromkeys(frame["model"]))
    lines = [title, f"frequencies {unit} in the rotating frame; '-' = unstable (or not found); method: eigen (rsm, "
                    "rsm-stiffened, continuum, continuum-inextensible), identified (the Exudyn models: matrix pencil "
                    "on a free vibration after a tap of the hub); +-: the estimated numerical error of the step of the "
                    "identified, the elements of the continua, and with --spatial of each model's own "
                    "discretisation too; '+-?' where none could be made"]
    lines += [f"theta'_cr of {name}: {rate / scale:.5g} {unit} (where its mode 1 reaches zero)"
              for name, rate in critical.items()]
    lines.append(f"{'rate':>9} {'mode':>4} " + " ".join(f"{m:>22}" for m in models))
    for (rate, mode), group in frame.groupby(["rate", "mode"], sort=True):
        values = dict(zip(group["model"], zip(group["frequency"], group["error"])))
        cells = [_cell(*values.get(m, (np.nan, np.nan)), scale) for m in models]
        lines.append(f"{rate / scale:9.4f} {mode:4d} " + " ".join(cells))
    added = _added_rates(record, low, scale, unit)
    if all(fit.southwell is None for fit in southwell):
        lines.append(f"Southwell coefficients: not fitted (fewer than two rates up to {low / scale:.4g} {unit}{added})")
        return "\n".join(lines)
    lines.append(f"Southwell coefficients S (omega_k^2 = omega_k(0)^2 + S W^2, fitted over the rates up to "
                 f"{low / scale:.4g} {unit}{added}):")
    modes = sorted({fit.mode for fit in southwell})
    width = max(len(model) for model in ["model", *models])
    lines.append(f"  {'model':{width}s} " + " ".join(f"{'mode ' + str(k):>9}" for k in modes))
    for model in models:
        rows = {fit.mode: fit.southwell for fit in southwell if fit.model == model}
        lines.append(f"  {model:{width}s} " + " ".join(f"{rows[k]:9.4f}" if rows.get(k) is not None else f"{'-':>9}"
                                                   for k in modes))
    return "\n".join(lines)


def _added_rates(record: CampbellRecord, low: float, scale: float, unit: str) -> str:
    """The words on the low rates the Southwell fit computed itself (none: "")."""
    from validation.studies.campbell import SOUTHWELL_POINTS

    added = list(dict.fromkeys(point.rate for point in record.southwell_points))
    if not added:
        return ""
    given = len({abs(rate) for rate in record.rates if abs(rate) <= low})
    return (f"; the diagram's rates have {given} there, fewer than {SOUTHWELL_POINTS}, so the fit also computed "
            + ", ".join(f"{rate / scale:.4g}" for rate in added) + f" {unit}")


def _cell(frequency: float, error: float, scale: float) -> str:
    import numpy as np

    if not np.isfinite(frequency):
        return f"{'-':>22}"
    spread = f"+-{error / scale:.1e}" if np.isfinite(error) else "+-?"
    return f"{frequency / scale:12.5f} {spread:>9}"


def _check_price(scene, rates, models, count: int) -> None:
    """ValueError before anything runs where an identified model's free vibrations at one rate,
    their first three step levels at every level of ``--spatial`` (the count doubled and
    doubled again), cost more than the scene's ``run.max_cost``; it names the model's
    discretisation key (``campbell.SPATIAL``)."""
    from models import LINEAR_MODELS
    from validation.pipeline import cost
    from validation.pipeline.configuration import scene_configuration
    from validation.studies import campbell

    for name in (name for name in models if name not in LINEAR_MODELS):
        levels = campbell.spatial_levels(scene, name)
        for rate in rates:
            taps = [campbell.tap_scene(level, rate, count, halvings) for level in levels for halvings in range(3)]
            seconds = sum(cost.estimate(tap, scene_configuration(name, tap)).seconds for tap in taps)
            if seconds > scene.run.max_cost:
                field = f"discretisation.{campbell.SPATIAL[name][0]}"
                value = getattr(campbell.spatial_levels(scene, name)[0].discretisation, campbell.SPATIAL[name][0])
                raise ValueError(
                    f"{scene.source or scene.name}: {field} = {value!r}: the {name} free vibrations at {rate:g} rad/s, "
                    f"{len(taps)} runs of the step and spatial study, would take about "
                    f"{seconds:.3g} s on this machine, more than run.max_cost = {scene.run.max_cost:g} s; use a "
                    "coarser discretisation, drop --spatial or raise run.max_cost")


def run(args: argparse.Namespace) -> int:
    from models import LINEAR_MODELS
    from validation.pipeline.scene import load_scene, parse_models
    from validation.reporting.campbell import CAMPBELL_FILES, points_frame, points_json, title, write_campbell
    from validation.studies import campbell
    from validation.support.outputs import OutputFolder
    from validation.support.progress import Progress, on_terminal

    scene = load_scene(args.scene)
    models = (campbell.MODEL_NAMES if args.models is None
              else parse_models([m.strip() for m in args.models.split(",")], "--models"))
    rates = campbell.default_rates(scene) if args.rates is None else parse_rates(args.rates)
    if any(name not in LINEAR_MODELS for name in models):
        for rate in rates:  # the free vibration an identified model runs at each rate is a scene of its own
            try:
                campbell.tap_scene(scene, rate, args.modes)
            except ValueError as error:
                given = "" if args.rates is None else f" = {args.rates!r}"
                raise ValueError(f"--rates{given}: at {rate:g} rad/s the free vibration that identifies "
                                 f"{args.modes} modes is no valid scene ({error})") from None
    if args.spatial:  # without, the study refuses a first step level over the budget itself
        _check_price(scene, rates, models, args.modes)
    out = None
    if args.out is not None:
        out = OutputFolder(args.out)
        out.claim(CAMPBELL_FILES)
    diagram_runner = runner(args)
    progress = Progress(0, enabled=not args.json and on_terminal())
    try:
        with stdout_to_stderr() if args.json else contextlib.nullcontext():
            points = campbell.campbell(scene, rates, models, args.modes, runner=diagram_runner, spatial=args.spatial,
                                       progress=progress)
            low = campbell.southwell_points(scene, rates, models, args.modes, runner=diagram_runner, progress=progress)
    finally:
        progress.close()
    record = campbell.campbell_record(scene, points, low)
    scale, unit = (record.omega_s, "/ omega_s") if args.dimensionless else (1.0, "[rad/s]")
    if args.json:
        print(points_json(record))
    else:
        print(_format(title(record), points_frame(record.points), record, campbell.SOUTHWELL_RATES * record.omega_1,
                      scale, unit))
    if out is not None:
        write_campbell(out, record, args.dimensionless)
        print(f"wrote {args.out}/{', '.join(CAMPBELL_FILES)}", file=sys.stderr if args.json else sys.stdout)
    return 0
