"""No figure in docs/*.md or README.md is typed by hand: it is generated, or a definition the code holds.

(a) Every generated block (``<!-- generated: NAME ARG ... -->`` ... ``<!-- /generated -->``,
docs/fragments.py) equals what its fragment renders now from the committed sources
(reports/bench/bench.json, reports/*.csv, docs/data/*.json, the code's scene keys and
argparse parsers), so a regenerated report or a changed option leaves a stale block that fails.

(b) Outside generated blocks a document holds no measured figure. A "number" is a run of
digits (with a decimal point, an exponent, or thousands separated by spaces: ``24 942``);
it is a measured figure when it is one of these kinds, each checked as stated:

- a date ``YYYY-MM-DD`` or a commit hash (7 to 40 hex digits with a digit and a letter):
  always flagged (the generated blocks and the report carry the provenance);
- a speed-up: a number followed by ``times`` or ``x`` and faster, slower, more, less,
  cheaper, costlier, larger or smaller: always flagged;
- a duration: a number followed by ``s``, ``ms``, ``seconds``, ``min``, ``minutes`` or
  ``hours``: allowed only if its value in seconds is a time the code defines (``durations``:
  the bundled scenes' ramp, end and output times, the reference runs' constants and windows
  of docs/measurements.py, the timeouts and cost defaults, the bench's targets);
- a percentage: allowed only if it is the default verification bound
  (``DEFAULT_VERIFY_BOUND``) or the ANCF element count's criterion (``ELEMENT_CRITERION``);
- a number in exponent form whose mantissa is not 1 (``3.2e-6``; ``1e-7`` is a tolerance):
  allowed only if it is a default of ``BeamParameters`` (the paper's beam);
- a quantity of three or more significant digits with a unit m, rad/s, Hz, N or kg
  (``0.372 m``, ``957 rad/s``): allowed only if it is a default of ``BeamParameters``, a
  value of the paper's Table 1 (``validation.studies.paper.TABLE_1``) or a parameter of a
  bundled scene.

Every other number (equation and section numbers, counts, the paper's parameters in words) is
a definition and not checked here.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "docs"))
import fragments  # noqa: E402  (docs/fragments.py: the generated blocks)

#: The ANCF element count's criterion (design.md section 3): within 0.1 % of 32 elements.
ELEMENT_CRITERION = 0.1

NUMBER = r"(?<![\w.−-])(\d{1,3}(?: \d{3})+(?![\d.])|\d+(?:\.\d+)?(?:e[-+−]?\d+)?)"
KINDS = {
    "date": re.compile(r"\b\d{4}-\d{2}-\d{2}\b"),
    "commit hash": re.compile(r"(?<![\w.])(?=[0-9a-f]*\d)(?=[0-9a-f]*[a-f])[0-9a-f]{7,40}\b"),
    "speed-up": re.compile(NUMBER + r"\s*(?:times|x|×)\s+(?:faster|slower|more|less|cheaper|costlier|larger|smaller)\b"),
    "duration": re.compile(NUMBER + r"\s*(ms|s|seconds?|min|minutes?|hours?)\b"),
    "percentage": re.compile(NUMBER + r"\s*%"),
    "exponent": re.compile(r"(?<![\w.])(\d\.\d+e[-+−]?\d+)\b"),
    "quantity": re.compile(NUMBER + r"\s*(?:m|rad/s|Hz|N|kg)(?![\w/²³⁴])"),
}


def _value(text: str) -> float:
    return float(text.replace(" ", "").replace("−", "-"))


def _measurements():
    spec = importlib.util.spec_from_file_location("measurements", ROOT / "docs" / "measurements.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _scenes():
    from validation.pipeline.scene import bundled_scenes, load_scene

    lesson = [load_scene(p) for p in sorted((ROOT / "validation" / "scenes" / "lesson").glob("*.toml"))]
    return [*bundled_scenes().values(), *lesson]


def _window_defaults(parser) -> list[float]:
    """The float defaults (windows, s) of every subcommand of docs/measurements.py."""
    subparsers = next(a for a in parser._actions if a.choices and isinstance(a.choices, dict))
    values = []
    for sub in subparsers.choices.values():
        for action in sub._actions:
            default = action.default if isinstance(action.default, tuple) else (action.default,)
            values += [d for d in default if isinstance(d, float)]
    return values


def durations() -> set[float]:
    """Times, s, the code defines: the ones a document may quote by hand."""
    import json

    from validation.cli import sweep as sweep_cli
    from validation.pipeline import execution, scene

    m = _measurements()
    times = {m.FIG4_RAMP, m.FIG4_END, *m.ABRUPT, m.OUTPUT_STEP, m.FINE_STEP, m.LONG_RUN_END,
             execution.TIMEOUT_FLOOR_S, scene.DEFAULT_MAX_COST, sweep_cli.DEFAULT_MAX_COST}
    times |= set(_window_defaults(m.build_parser()))
    for s in _scenes():
        d = s.to_dict()
        times |= {d["hub"]["ramp_time"], d["run"]["end_time"], d["run"]["output_step"]}
    targets = json.loads(fragments.BENCH.read_text())
    times |= {t["target_s"] for t in targets["targets"].values() if "target_s" in t}
    times.add(targets["campbell"]["target_s"])
    return {t for t in times if t is not None}


def quantities() -> set[float]:
    """Values with a unit a document may quote by hand: the paper's beam, Table 1, the scenes."""
    from models import BeamParameters
    from validation.studies.paper import TABLE_1

    b = BeamParameters()
    values = {v for v in dataclasses.asdict(b).values() if isinstance(v, float)}
    values |= {b.beam_mass, b.youngs_modulus * b.second_moment, b.youngs_modulus * b.area}  # paper.md's "derived"
    values |= set(TABLE_1.values()) | set(TABLE_1)
    for s in _scenes():
        d = s.to_dict()
        values |= {v for table in ("beam", "hub") for v in d[table].values() if isinstance(v, float)}
    return values


def _close(text: str, allowed: set[float]) -> bool:
    """Whether the number ``text`` is one of ``allowed`` rounded to the digits ``text`` shows."""
    value = _value(text)
    mantissa = text.replace(" ", "").split("e")[0]
    digits = len(mantissa.replace(".", "").lstrip("0")) or 1
    return any(a != 0 and float(f"{a:.{digits}g}") == float(f"{value:.{digits}g}") or a == value
               for a in allowed)


def hand_typed(text: str) -> list[str]:
    """The measured figures of ``text`` outside its generated blocks, each as ``kind: match``."""
    from validation.pipeline.scene import DEFAULT_VERIFY_BOUND

    text = fragments.MARK.sub("", text)
    allowed_durations, allowed_quantities = durations(), quantities()
    found = []
    for kind, pattern in KINDS.items():
        for match in pattern.finditer(text):
            value = match[1] if pattern.groups else None
            if kind == "duration":
                scale = {"ms": 1e-3, "min": 60, "minute": 60, "minutes": 60, "hour": 3600, "hours": 3600}
                if _close(value, {t / scale.get(match[2], 1) for t in allowed_durations}):
                    continue
            elif kind == "percentage" and _close(value, {100 * DEFAULT_VERIFY_BOUND, ELEMENT_CRITERION}):
                continue
            elif kind in ("exponent", "quantity"):
                digits = value.replace(" ", "").split("e")[0].replace(".", "").lstrip("0")
                if kind == "quantity" and len(digits) < 3:
                    continue
                if _close(value, allowed_quantities):
                    continue
            line = text.count("\n", 0, match.start()) + 1
            found.append(f"{kind}: {match[0]!r} (line {line} without generated blocks)")
    return found


@pytest.mark.parametrize("path", fragments.documents(), ids=lambda p: p.name)
def test_generated_blocks_are_current(path):
    stale = fragments.stale(path.read_text())
    assert stale == [], f"{path.name}: stale generated blocks {stale}; run python docs/measurements.py fragments"


@pytest.mark.parametrize("path", fragments.documents(), ids=lambda p: p.name)
def test_no_measured_figure_typed_by_hand(path):
    found = hand_typed(path.read_text())
    assert found == [], f"{path.name}: measured figures outside generated blocks:\n" + "\n".join(found)


def test_the_check_flags_what_design_md_used_to_type_by_hand():
    """Sentences of the lab-notebook design.md are flagged; the definitions beside them are not."""
    measured = [
        "On Fig. 4 Radau at rtol 1e-7 takes 197 steps and 0.29 s, the paper's RK4 293 942 steps and 70 s",
        "the fastest Radau run is 447 times faster than RK4 (`reports/bench/bench.json`, 2026-12-13)",
        "measured again on d6eb417 (hash a1dcdb70e673)",
        "they differ by at most 1.2e-6 m in η_B (3.2e-6 of the 0.372 m peak)",
        "the impulsive starts (28 to 99 %)",
        "ω_max = 24 942 rad/s at n = 20",
    ]
    for sentence in measured:
        assert hand_typed(sentence), sentence
    definitions = ("Fig. 4 = `SpinUp(2, 15)` (w_f = 2 rad/s at t_f = 15 s), 30 s, m_T = 0; on the common "
                   "0.01 s output grid; within 1 % of the continuum; E = 6.8952e10 N/m², EA ≈ 5.03e6 N; "
                   "rtol 1e-7; θ̇_cr = 2.61 rad/s")
    assert hand_typed(definitions) == []


def test_a_stale_block_is_found():
    block = "<!-- generated: bench targets.rsm_speedup_over_rk4.ratio .0f -->{}<!-- /generated -->"
    current = fragments.render("bench targets.rsm_speedup_over_rk4.ratio .0f")
    assert fragments.stale(block.format(current)) == []
    assert fragments.stale(block.format(int(current) + 1)) == ["bench targets.rsm_speedup_over_rk4.ratio .0f"]


def _word(number: float) -> str:
    return {2: "two", 3: "three", 4: "four"}.get(number, f"{number:g}")


def _quoted() -> list[tuple[str, str, float]]:
    """(document, the phrase with ``{}`` where it quotes the constant, the constant)."""
    from models import exudyn_common, scales
    from validation.pipeline import accuracy, plan, verification

    low, high = verification.ORDER_BAND
    return [
        ("README.md", "is refined (at most {} times)", _word(plan.MAX_REFINEMENTS)),
        ("docs/design.md", "(at most {} refinements of the worst knob", _word(plan.MAX_REFINEMENTS)),
        ("docs/design.md", "stop within {} times\n  `run.max_cost`", _word(accuracy.SEARCH_BUDGET)),
        ("docs/design.md", "p must lie within {} to", f"{low:g}"),
        ("docs/design.md", "to {} times the formal", f"{high:g}"),
        ("docs/design.md", "observed order (at least {}) is used", f"{verification.MIN_ORDER_NO_FORMAL:g}"),
        ("docs/design.md", "with the safety factor {}.", f"{verification.SAFETY_FACTOR_NO_ORDER:g}"),
        ("docs/design.md", "the error of the run is {} e21", f"{verification.SAFETY_FACTOR:g}"),
        ("docs/design.md", "the Exudyn step is 1/{} of the first period", f"{scales.PERIOD_STEPS}"),
        ("docs/design.md", "1/{} of each excited higher period", f"{scales.HIGHER_MODE_STEPS}"),
        ("docs/design.md", "steps of at most t_f/{}", f"{scales.RAMP_STEPS}"),
        ("docs/design.md", "({}/t_f Hz", f"{scales.EXCITATION_HZ_PER_INVERSE_RAMP:g}"),
        ("docs/design.md", "Newton's tolerance is {} of the larger", fragments.number(exudyn_common._LOAD_FRACTION, "g")),
        ("docs/design.md", "with at most\n{} halvings", f"{exudyn_common._MAX_HALVINGS}"),
    ]


@pytest.mark.parametrize("document, phrase, constant", _quoted(), ids=lambda x: str(x)[:40])
def test_a_quoted_code_constant_matches_the_code(document, phrase, constant):
    text = " ".join((ROOT / document).read_text().split())
    assert " ".join(phrase.format(constant).split()) in text, f"{document}: {phrase!r} should quote {constant}"
