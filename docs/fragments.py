"""Generated blocks of docs/*.md and README.md: every measured figure is rendered from a committed source.

A block is ``<!-- generated: NAME ARG ... -->TEXT<!-- /generated -->`` (arguments split as by
the shell); TEXT is what ``FRAGMENTS[NAME](*ARGS)`` returns. A block whose opening marker ends
its line is a block of lines, else an inline figure. ``python docs/measurements.py fragments``
rewrites every block in place; ``--check`` only names the stale ones (tests/test_docs_numbers.py
does the same). The sources are committed files: ``reports/bench/bench.json``, the report's
CSV files under ``reports/``, and ``docs/data/<subcommand>.json`` written by
``docs/measurements.py <subcommand> --write``; only ``first-run`` computes (one linear-model
run, about a second), in a scratch folder. A block whose source is missing is left as it is
and named on stderr (exit 2).
"""

from __future__ import annotations

import csv
import json
import os
import re
import shlex
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: Tables written by ``docs/measurements.py SUBCOMMAND --write``.
DATA = ROOT / "docs" / "data"
REPORTS = ROOT / "reports"
BENCH = REPORTS / "bench" / "bench.json"

MARK = re.compile(r"<!-- generated: (?P<spec>[^>]*?) -->(?P<body>.*?)<!-- /generated -->", re.S)


def documents() -> list[Path]:
    """The files whose generated blocks are kept current: README.md and docs/*.md."""
    return [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


# --------------------------------------------------------------------------- formatting


def number(value: float | int | str, spec: str = "") -> str:
    """``value`` in Python's format ``spec``, with the docs' conventions: a space between
    thousands (``,`` in the spec) and no exponent padding (1.2e-6, not 1.2e-06)."""
    if isinstance(value, str) or value is None:
        return str(value)
    text = format(value, spec).replace(",", " ")
    return re.sub(r"e([+-])0*(\d)", lambda m: f"e{'-' if m[1] == '-' else ''}{m[2]}", text)


def markdown_table(headers: list[str], rows: list[list[str]]) -> str:
    """A Markdown table (``|`` in a cell escaped)."""
    def line(cells):
        return "| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |"
    return "\n".join([line(headers), "|" + "---|" * len(headers), *(line(r) for r in rows)])


# --------------------------------------------------------------------------- sources


def _load(path: Path):
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"{path.relative_to(ROOT)}: missing (see the generated block's source)") from None


def _dig(data, path: str):
    """``data`` followed along ``path``: dotted keys, ``[k]`` list indices, ``[key=value]`` the
    one list item whose ``key`` is ``value`` (several conditions joined by ``&``)."""
    for part in re.findall(r"[^.\[\]]+|\[[^\]]*\]", path):
        if part.startswith("["):
            inner = part[1:-1]
            if "=" not in inner:
                data = data[int(inner)]
                continue
            wanted = dict(condition.split("=", 1) for condition in inner.split("&"))
            found = [item for item in data if all(str(item.get(k)) == v for k, v in wanted.items())]
            if len(found) != 1:
                raise ValueError(f"{path}: {len(found)} items match [{inner}], need exactly one")
            data = found[0]
        else:
            data = data[part]
    return data


def bench(path: str, spec: str = "") -> str:
    """One value of reports/bench/bench.json (``path`` as in ``_dig``)."""
    return number(_dig(_load(BENCH), path), spec)


def report_csv(name: str, where: str, column: str, spec: str = "") -> str:
    """One cell of ``reports/<name>``: the row matching ``where`` (``key=value&...``)."""
    with (REPORTS / name).open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    value = _dig(rows, f"[{where}]")[column]
    try:
        return number(float(value), spec)
    except ValueError:
        return value


def _provenance(lines: list[str]) -> str:
    """The date, commit and load of a measurements header, in one line."""
    date = re.search(r"date (\S+)", lines[0])
    load = re.search(r"load average ([\d. ]+);", lines[1])
    version = lines[2].lstrip("# ")
    return f"{date[1][:10] if date else '?'}, {version}, load average {load[1].strip() if load else '?'}"


def measured(command: str, index: str = "0") -> str:
    """Table ``index`` of docs/data/<command>.json, with its note and provenance."""
    data = _load(DATA / f"{command}.json")
    tables = data["tables"]
    if not 0 <= int(index) < len(tables):
        raise ValueError(f"docs/data/{command}.json has {len(tables)} tables, not table {index}")
    t = tables[int(index)]
    note = " ".join(t["note"].split())
    source = measured_source(data)
    return "\n".join([f"*{t['title']}*", "", markdown_table(t["headers"], t["rows"]), "",
                      f"{note + ' ' if note else ''}Source: {source}."])


def measured_cell(command: str, index: str, row: str, column: str) -> str:
    """One cell of table ``index`` of docs/data/<command>.json: the first row whose first
    cell is ``row``, in the column headed ``column``."""
    t = _load(DATA / f"{command}.json")["tables"][int(index)]
    found = [r for r in t["rows"] if r[0] == row]
    if not found or column not in t["headers"]:
        raise ValueError(f"docs/data/{command}.json table {index}: no row {row!r} or column {column!r}")
    return found[0][t["headers"].index(column)]


def bench_targets() -> str:
    """The bench's speed targets: bound, fastest configuration, its time, the target, met."""
    data = _load(BENCH)
    rows = []
    for name, t in data["targets"].items():
        other = t.get("other")
        target = ((f"within {other}'s time" if t["target"] == 1 else f"{t['target']:g} times faster than {other}")
                  if other else
                  f"{t['target']:g} times faster than RK4" if "target" in t else f"{t['target_s']:g} s")
        if t.get("solve_time_s") is None:
            achieved = "-"
        elif other:
            achieved = (f"{number(t['solve_time_s'], '.2f')} s against {other}'s "
                        + (f"{number(t['other_solve_time_s'], '.2f')} s ({number(t['ratio'], '.1f')})"
                           if t.get("ratio") is not None else "none within the bound"))
        elif "ratio" in t:
            achieved = (f"{number(t['ratio'], '.0f')} times faster ({number(t['solve_time_s'], '.2f')} s "
                        f"against RK4's {number(t['rk4_solve_time_s'], '.1f')} s)")
        else:
            achieved = f"{number(t['solve_time_s'], '.2f')} s"
        rows.append([name, number(t["error_bound"], "g"), t["fastest"] or "none within the bound", achieved, target,
                     "yes" if t["met"] else "no"])
    for name, key, what, value in (("short_ramp", "short_ramp", "configuration", "solve_time_s"),
                                   ("large_sweep", "large_sweep", "points", "wall_time_s")):
        if data.get(key):
            t = data[key]
            rows.append([name, "-", str(t[what]), f"{number(t[value], '.2f')} s", f"{t['target_s']:g} s",
                         "yes" if t["met"] else "no"])
    campbell = data["campbell"]
    rows.append(["campbell", "-", f"{len(campbell['models'])} models, {campbell['rates']} rates, "
                 f"{campbell['modes']} modes", f"{number(campbell['wall_time_s'], '.1f')} s",
                 f"{campbell['target_s']:g} s", "yes" if campbell["met"] else "no"])
    return "\n".join([markdown_table(["target", "error bound", "fastest", "achieved", "target", "met"], rows),
                      "", f"Source: `reports/bench/bench.json` ({bench_provenance()})."])


def bench_scaling() -> str:
    """The bench's log-log slopes of solve time against n (or the element count)."""
    data = _load(BENCH)["scaling"]
    rows = [[series, number(s["all"], ".2f"), number(s["last_four"], ".2f"), number(s["build_and_solve"], ".2f"),
             str(s["largest_count"])] for series, s in data["slopes"].items()]
    return "\n".join([markdown_table(["series", "slope, all", "slope, last four", "slope, build and solve",
                                      "largest n"], rows), "",
                      f"{number(data['end_time'], 'g')} s simulated. Source: `reports/bench/bench.json` → "
                      f"`scaling` ({bench_provenance()})."])


def bench_verification() -> str:
    """What a default run's verification companions cost, relative to the run."""
    data = _load(BENCH)["verification"]
    rows = [[model, v["configuration"], ", ".join(v["companions"]), number(v["solve_time_s"], ".2f"),
             number(v["companion_solve_time_s"], ".2f"), number(v["ratio"], ".2f")] for model, v in data.items()]
    return "\n".join([markdown_table(["model", "run", "companions", "run [s]", "companions [s]", "ratio"], rows),
                      "", f"Source: `reports/bench/bench.json` → `verification` ({bench_provenance()})."])


def bench_provenance() -> str:
    """Where and when the bench was measured."""
    p = _load(BENCH)["provenance"]
    return f"{p['date'][:10]}, {p['machine']}, models source {p['versions']['models_source'][:12]}"


def hard_cases() -> str:
    """The hard-case design by kind: runs, verified, verified runs over the bound, the largest
    actual error of a verified run (docs/data/hard-cases.json, written by ``make bench``)."""
    data = _load(DATA / "hard-cases.json")
    t = data["tables"][0]
    column = {name: t["headers"].index(name) for name in ("case", "verified", "actual")}
    wrong = t["headers"].index("")
    kinds: dict[str, list[list[str]]] = {}
    for row in t["rows"]:
        kinds.setdefault(row[column["case"]].split("-", 1)[-1], []).append(row)  # h00-one-segment
    rows = []
    for kind, runs in kinds.items():
        verified = [r for r in runs if r[column["verified"]] == "yes"]
        largest = max((float(r[column["actual"]]) for r in verified), default=None)
        rows.append([kind, str(len(runs)), str(len(verified)), str(sum(r[wrong] == "WRONG" for r in runs)),
                     "-" if largest is None else number(largest, ".2g")])
    return "\n".join([markdown_table(["kind", "runs", "verified", "verified runs over the bound",
                                      "largest actual error of a verified run"], rows), "",
                      f"Every run: `docs/data/hard-cases.json`, from {measured_source(data)}."])


def measured_source(data: dict) -> str:
    """The command that wrote a docs/data file and its provenance; without ``--write`` and
    ``--store DIR``, which change where results go, not what they are."""
    arguments, kept = list(data["arguments"]), []
    while arguments:
        argument = arguments.pop(0)
        if argument == "--store":
            arguments.pop(0)
        elif argument != "--write" and not argument.startswith("--store="):
            kept.append(argument)
    command = " ".join(kept)
    return f"`docs/measurements.py {command}` ({_provenance(data['provenance'])})"


# --------------------------------------------------------------------------- README tables


def _constants() -> dict[str, float | int]:
    """The code constants the README's prose quotes, by the name its templates use."""
    from validation.cli import campbell, sweep as sweep_cli
    from validation.pipeline import accuracy, cost, execution, scene, sweep

    return {"MAX_MODES": campbell.MAX_MODES, "SWEEP_MAX_COST": sweep_cli.DEFAULT_MAX_COST,
            "MAX_POINTS": sweep.MAX_POINTS, "TIMEOUT_FLOOR_S": execution.TIMEOUT_FLOOR_S,
            "TIMEOUT_FACTOR": execution.TIMEOUT_FACTOR, "BUDGET_FACTOR": cost.BUDGET_FACTOR,
            "SEARCH_BUDGET": accuracy.SEARCH_BUDGET, "SHAPE_POINTS": scene.SHAPE_POINTS}


def _fill(template: str) -> str:
    """``template`` with ``{NAME}`` or ``{NAME:spec}`` replaced by the code constant NAME."""
    constants = _constants()
    return re.sub(r"\{(\w+)(?::([^}]*))?\}", lambda m: number(constants[m[1]], m[2] or "g"), template)


#: The README's scene-key table: rows of keys (every key of ``validation.pipeline.scene`` once)
#: and their meaning; units come from ``validation.pipeline.scene_keys.KEYS``, defaults from
#: ``Scene().to_dict()`` unless ``DEFAULT_TEXT`` names them.
SCENE_KEYS: list[tuple[tuple[str, ...], str]] = [
    (("name",), "scene name and output folder (letters, digits, `.`, `_`, `-`)"),
    (("description",), "one line for people"),
    (("outputs", "run.outputs"), "outputs to write and judge: `tip_transverse` (η_B), `tip_axial` "
     "(ξ_B − ξ_B(0), from B's place r + L on the undeformed beam: from `initial_state = \"steady\"` it starts at "
     "the steady stretch); written too: `hub_rate`, `hub_angle` (rad/s, rad), `shape` ({SHAPE_POINTS} points)"),
    (("beam.length",), "beam length L"),
    (("beam.density", "beam.area", "beam.youngs_modulus", "beam.second_moment"),
     "ρ, cross-section A, E, I_z"),
    (("beam.hub_radius", "beam.tip_mass"), "r; m_T at the free end B"),
    (("beam.poisson_ratio", "beam.shear_coefficient"), "ν (shear modulus E / (2 (1 + ν))) and κ of the "
     "shear stiffness κ G A of `beam2d`; the Euler-Bernoulli models use neither"),
    (("hub.profile",), '`"spin-up"` (eq. 45), `"constant"` (from t = 0), `"spin-down"`, `"slew"`, '
     '`"phases"`, `"table"` (`models/hub.py`, `hub_table.py`)'),
    (("hub.final_rate", "hub.initial_rate"),
     'w_f (the constant rate for `"constant"`; 0 for a spin-down); the rate the profile starts from'),
    (("hub.ramp_time",), "t_f of the spin-up or spin-down"),
    (("hub.angle", "hub.slew_time", "hub.phases", "hub.table"), "slew: rest to rest through "
     "the angle; phases: `[{rate, ramp, hold}, ...]`; table: a CSV `time,rate` or `time,angle` beside the scene (shape-preserving, held after its last row)"),
    (("hub.drive", "hub.inertia", "hub.torque", "hub.torque_time", "hub.torque_table"),
     '`"torque"`: the hub\'s angle an unknown, J_hub turned by τ until t_τ or a CSV `time,torque` '
     "([derivation](docs/free-hub.md))"),
    (("run.end_time",), "simulated time"),
    (("run.output_step",), "output interval"),
    (("run.models",), "models to run"),
    (("run.terms",), "terms of eq. (28) the linear models keep: `softening`, `coriolis`, `stiffening`, "
     "`hub_acceleration`"),
    (("run.initial_state",), '`"rest"` or `"steady"` (the relative equilibrium at the initial rate)'),
    (("run.newton_tolerance",), "Newton residual tolerance of the Exudyn models"),
    (("run.tolerance",), "build each model to this error of the peak (accuracy search, "
     "`validation/pipeline/accuracy.py`)"),
    (("run.verify", "run.verify_bound"), "estimate each run's error from its companions; `verified` when "
     "the estimate is within the bound, relative to the peak"),
    (("discretisation.segments", "discretisation.elements", "discretisation.beam2d_elements",
      "discretisation.ffrf_modes"), "n of `rsm`, `rsm-stiffened` and `chain`; ANCF elements of `ancf` "
     "(formerly `beam.segments`, `beam.elements`: still read, with a warning); quadratic elements of `beam2d`; "
     "clamped modes of `ffrf` and `ffrf-stiffened`"),
    (("discretisation.step",), "time step of the Exudyn models (formerly `run.step`)"),
    (("run.max_cost",), "budget of one model run with its verification's companions (estimated seconds on a "
     "2-core machine, priced before anything runs: over it the scene is refused naming the expensive key); a "
     "run past {BUDGET_FACTOR} times the steps it buys ends `failed` and is not stored; an accuracy search or "
     "refinement prices each run and companion before it starts and stops within {SEARCH_BUDGET} times it"),
]
#: Defaults the table states in words: required, or computed from the scene's physics.
DEFAULT_TEXT = {"name": "required", "run.output_step": "from the physics", "discretisation.step": "from the physics",
                "run.newton_tolerance": "from the force scale", "run.terms": "each model's own",
                "run.tolerance": "none", "run.models": "every model", "run.outputs": "both tip series",
                "outputs": "both tip series", "discretisation.ffrf_modes": "from the physics",
                "discretisation.segments": "20"}


def _default(value) -> str:
    if value is None:
        return "none"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, str):
        return f'`"{value}"`'
    return number(value, "g")


def scene_keys() -> str:
    """The README's table of scene keys; fails naming a key of the code the table lacks, or one
    it lists that the code does not have."""
    from validation.pipeline.scene import TABLE_KEYS, Scene
    from validation.pipeline.scene_keys import KEYS

    code = {"name", "description", "outputs", *TABLE_KEYS}
    listed = [key for keys, _ in SCENE_KEYS for key in keys]
    for where, known in (("docs/fragments.py SCENE_KEYS", listed), ("validation/pipeline/scene_keys.py KEYS", KEYS)):
        if sorted(known) != sorted(code):
            raise ValueError(f"{where}: missing {sorted(code - set(known))}, not scene keys {sorted(set(known) - code)}")
    flat = {}
    for table, value in Scene(name="x").to_dict().items():
        flat |= {f"{table}.{k}": v for k, v in value.items()} if isinstance(value, dict) else {table: value}
    rows = []
    for keys, meaning in SCENE_KEYS:
        defaults = dict.fromkeys(DEFAULT_TEXT.get(k) or _default(flat[k]) for k in keys)  # once each
        units = [KEYS[k].unit for k in keys]
        unit = units[0] if len(set(units)) == 1 else ", ".join(units)  # one unit for a row that shares it
        rows.append([", ".join(f"`{k}`" for k in keys), unit, ", ".join(defaults), _fill(meaning)])
    return markdown_table(["key", "unit", "default", "meaning"], rows)


#: What each subcommand does, in the README's words (its usage comes from its argparse parser).
COMMANDS = {
    "critical": "Table 1: θ̇_cr of the linear model beside the paper and the continuum; JSON list of "
                "`{tip_mass, n, critical_rate, paper, continuum}` (kg, -, rad/s; `critical_speed`: its former "
                "name); `--check`: exit 1 if a row is off the paper's two printed decimals (CI)",
    "campbell": "frequencies against hub rate per model and the continua `continuum` (axial motion and Coriolis "
                "coupling) and `continuum-inextensible` (at most {MAX_MODES} modes), Southwell coefficients (the fit "
                "computes its own low rates where the grid has too few); by default the rates reach the scene's "
                "largest hub rate; JSON "
                "list of `{model, rate, mode, frequency, method, error, note, error_of}` (rad/s; null: unstable; `eigen` or "
                "`identified`; `error`: the estimated numerical error of what `error_of` names, null with a `note` "
                "where there is none; `--spatial`: each model's own discretisation too)",
    "lesson": "the lesson on geometric stiffening (default `reports/lesson/`)",
    "run": "run scenes through the results store, on every core (`--workers N`); writes "
           "`DIR/<scene>/timeseries.csv` (`model, time, "
           "tip_transverse, tip_axial`: s, m, m; `hub_rate, hub_angle` where asked), `summary.json` and, with the `shape` output, `shape.npz`; "
           "default `DIR` is `results/`",
    "scenes": "the bundled scenes, then the lesson's (`lesson-past-critical`, ...: `run` takes them by name); `--json` adds each scene's `group` (`suite`, `lesson`) and `file`",
    "sweep": "a parameter sweep: a scene TOML plus `[sweep]` (dotted `beam.`/`hub.`/`run.`/`discretisation.` "
             "keys to lists or "
             "`{start, stop, num}`, as `numpy.linspace`; at most {MAX_POINTS:,} points; example "
             "`docs/rate-tipmass.toml`; a value may be a list or table, such as `hub.phases`; the files it "
             "names, `hub.table` swept or not, are read from beside the spec); refused before anything runs if the estimated seconds of its runs the "
             "store lacks, summed, exceed `--max-cost` (default {SWEEP_MAX_COST}; `validation/pipeline/cost.py`); "
             "on a cluster whose workers are gone, the runs not returned are reported lost once none has "
             "returned for {TIMEOUT_FLOOR_S} s plus {TIMEOUT_FACTOR} times the largest run's estimate; writes "
             "`DIR/<name>/sweep.csv` (columns: `validation/studies/sweep.py`), `sweep.json` and maps; default "
             "`DIR` is `results/sweeps/`",
    "report": "the validation report (default `reports/`); a file already there whose numbers it reproduces within "
              "tolerance (1% of each run's estimated error, design.md §8) is kept; `--check`: write nothing, name "
              "each file that moved and its largest move, exit 1 on one",
    "bench": "work-precision benchmark: `bench.json`, `bench.csv`, `scaling.csv`, `calibration.json` (the cost "
             "estimate's seconds per step; `make bench` ships it); the full form judges the speed targets (exit 1 "
             "on a miss)",
    "convergence": "peak η_B against ANCF elements and chain segments on `fig4-wf2`",
    "integrators": "Fig. 4 with the paper's RK4 and the adaptive Radau integrator",
}


def _usage(parser) -> str:
    """``parser``'s usage without the program name and ``[-h]``, on one line, ``|`` escaped later."""
    usage = " ".join(parser.format_usage().split())
    return usage.removeprefix(f"usage: {parser.prog}").replace("[-h] ", "").replace("[-h]", "").strip()


def commands() -> str:
    """The README's command table: every subcommand of ``validation.cli.SUBCOMMANDS`` with the
    usage of its own argparse parser; fails naming a subcommand ``COMMANDS`` lacks or has extra."""
    import argparse
    import importlib

    from validation.cli import SUBCOMMANDS

    if set(COMMANDS) != set(SUBCOMMANDS):
        raise ValueError(f"docs/fragments.py COMMANDS: missing {sorted(set(SUBCOMMANDS) - set(COMMANDS))}, "
                         f"not subcommands {sorted(set(COMMANDS) - set(SUBCOMMANDS))}")
    rows = []
    for name in COMMANDS:
        parser = argparse.ArgumentParser(prog=name)
        importlib.import_module(f"validation.cli.{SUBCOMMANDS[name][0]}").add_arguments(parser)
        rows.append([f"`{name} {_usage(parser)}`".replace(" `", "`"), _fill(COMMANDS[name])])
    return markdown_table(["subcommand", "what it does"], rows)


#: The run the README opens with.
FIRST_RUN = ("run", "fig4-wf1", "--models", "rsm")


def first_run() -> str:
    """``rotbeam run fig4-wf1 --models rsm`` and what it prints, run in a scratch folder with an
    empty store; the wall time, which differs from run to run, is shown as ``…``."""
    with tempfile.TemporaryDirectory() as folder:
        env = os.environ | {"ROTBEAM_STORE": str(Path(folder) / "store"),
                            "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
        done = subprocess.run([sys.executable, "-m", "validation", *FIRST_RUN], cwd=folder, env=env,
                              capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise ValueError(f"rotbeam {' '.join(FIRST_RUN)}: exit {done.returncode}: {done.stderr.strip()}")
    lines = done.stdout.rstrip("\n").splitlines()
    header = next(k for k, line in enumerate(lines) if "wall [s]" in line)
    end = lines[header].index("wall [s]") + len("wall [s]")
    for k in range(header + 1, len(lines)):
        start = lines[k].rindex(" ", 0, end) + 1
        lines[k] = lines[k][:start] + "…".rjust(end - start) + lines[k][end:]
    return "\n".join(["```console", f"$ rotbeam {' '.join(FIRST_RUN)}", *lines, "```"])


# --------------------------------------------------------------------------- blocks


FRAGMENTS: dict[str, Callable[..., str]] = {
    "bench": bench,
    "bench-targets": bench_targets,
    "bench-scaling": bench_scaling,
    "bench-verification": bench_verification,
    "bench-provenance": bench_provenance,
    "report-csv": report_csv,
    "measured": measured,
    "measured-cell": measured_cell,
    "hard-cases": hard_cases,
    "scene-keys": scene_keys,
    "commands": commands,
    "first-run": first_run,
}


def render(spec: str) -> str:
    """The text of the block ``<!-- generated: spec -->``."""
    name, *args = shlex.split(spec)
    if name not in FRAGMENTS:
        raise ValueError(f"generated: {name!r} is not a fragment; one of {', '.join(FRAGMENTS)}")
    try:
        return FRAGMENTS[name](*args)
    except (ValueError, KeyError, IndexError, TypeError) as error:
        raise ValueError(f"block <!-- generated: {spec} -->: {error}") from None


def refreshed(text: str, errors: list[str] | None = None) -> str:
    """``text`` with every generated block rendered afresh. A block that cannot be rendered
    raises ValueError, or, given ``errors``, is kept as it is and its error appended there."""
    def block(match: re.Match) -> str:
        try:
            body = render(match["spec"])
        except ValueError as error:
            if errors is None:
                raise
            errors.append(str(error))
            return match[0]
        if match["body"].startswith("\n"):
            body = f"\n{body}\n"
        return f"<!-- generated: {match['spec']} -->{body}<!-- /generated -->"
    return MARK.sub(block, text)


def stale(text: str) -> list[str]:
    """The specs of the blocks of ``text`` whose content differs from their fragment."""
    return [m["spec"] for m in MARK.finditer(text) if refreshed(m[0]) != m[0]]


def main(check: bool = False) -> int:
    """Rewrite every generated block of ``documents()`` (``check``: only print the stale ones,
    exit 1); a block whose source is missing is named on stderr and kept (exit 2)."""
    found, errors = False, []
    for path in documents():
        text, failed = path.read_text(), []
        if check:
            for spec in stale(text):
                print(f"{path.relative_to(ROOT)}: stale block <!-- generated: {spec} -->")
                found = True
        elif (new := refreshed(text, failed)) != text:
            path.write_text(new)
            print(f"rewrote {path.relative_to(ROOT)}")
        errors += [f"{path.relative_to(ROOT)}: {error}" for error in failed]
    for error in errors:
        print(f"error: {error}", file=sys.stderr)
    return 2 if errors else int(found)
