"""Sweep specs, the sweep's rows and files, resuming, and the linear model's stability map."""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.colors import to_rgba

import models
from models import BeamParameters, rsm_linear
from scene_files import chain_cost, write_scene, write_sweep_spec
from validation import load_scene
from validation.cli import main
from validation.pipeline import runner
from validation.pipeline.runner import Runner
from validation.pipeline.execution import Execution, Lost
from validation.pipeline import scene_keys
from validation.pipeline.scene import TABLE_KEYS
from validation.pipeline.store import ResultStore
from validation.pipeline.summary import NO_ESTIMATE
from validation.pipeline.sweep import load_sweep
from validation.reporting import figures, sweep_plots
from validation.reporting.sweep import sweep_figures, write_sweep
from validation.studies.sweep import DEPRECATED_COLUMNS, SweepRecord, critical_curve, run_sweep, sweep_record

ISSUE_COLUMNS = ["model", "status", "diverged_at", "max_abs_tip_transverse", "max_abs_tip_axial", "critical_speed",
                 "estimated_error", "wall_time_s", "source"]
UNIT_COLUMNS = ["diverged_at_s", "max_abs_tip_transverse_m", "max_abs_tip_axial_m", "critical_rate_rad_s"]
#: A point counts as near theta'_cr, and is left out of the exact check, within 3 % of it: on
#: the short run below a rate 1 % above it already diverges, but that margin is not the claim.
NEAR = 0.03


def test_points_are_the_product_of_the_values_in_the_order_given(tmp_path):
    path = write_sweep_spec(tmp_path, "grid", {"hub.final_rate": {"start": 1.0, "stop": 2.0, "num": 3},
                                               "discretisation.segments": [4, 6]})
    spec = load_sweep(path)
    assert spec.keys == ("hub.final_rate", "discretisation.segments")
    assert [tuple(p.values.values()) for p in spec.points] == [
        (1.0, 4), (1.0, 6), (1.5, 4), (1.5, 6), (2.0, 4), (2.0, 6)]
    assert [p.scene.name for p in spec.points] == [f"grid-{k}" for k in range(6)]
    last = spec.points[-1].scene
    assert (last.hub.final_rate, last.discretisation.segments, last.run.end_time, last.run.verify) == (2.0, 6, 3.0,
                                                                                                         False)
    assert spec.to_dict()["sweep"] == {"hub.final_rate": [1.0, 1.5, 2.0], "discretisation.segments": [4, 6]}


def test_the_documented_example_spec_loads():
    spec = load_sweep(Path(__file__).parents[1] / "docs" / "rate-tipmass.toml")
    assert len(spec.points) == 15 and spec.points[0].scene.run.models == ("rsm", "rsm-stiffened", "chain", "ancf", "beam2d",
                                                                           "ffrf", "ffrf-stiffened")


def test_dotted_toml_keys_integer_ranges_and_padded_names(tmp_path):
    path = write_scene(tmp_path, "dotted")
    path.write_text(path.read_text() + "[sweep]\ndiscretisation.segments = {start = 4, stop = 8, num = 3}\n"
                    "beam.tip_mass = [0.0, 0.1, 0.2, 0.3]\n")
    spec = load_sweep(path)
    assert spec.axes == (("discretisation.segments", (4, 6, 8)), ("beam.tip_mass", (0.0, 0.1, 0.2, 0.3)))
    assert all(isinstance(p.scene.discretisation.segments, int) for p in spec.points)
    assert spec.points[0].scene.name == "dotted-00" and spec.points[-1].scene.name == "dotted-11"


@pytest.mark.parametrize("spelling", ["quoted", "dotted"])
def test_the_old_names_of_the_discretisation_keys_still_sweep(tmp_path, spelling):
    """``beam.segments``, ``beam.elements``, ``run.step``: one FutureWarning each, the same
    scenes as the new names, and the axes (sweep.csv's columns) as the spec spells them."""
    old = {"beam.segments": [4, 6], "beam.elements": [2, 3], "run.step": [0.01, 0.02]}
    new = {f"discretisation.{key.split('.')[1]}": values for key, values in old.items()}
    path = write_scene(tmp_path, "old")
    if spelling == "quoted":
        path = write_sweep_spec(tmp_path, "old", old)
    else:
        path.write_text(path.read_text() + "[sweep]\n" + "".join(f"{k} = {v}\n" for k, v in old.items()))
    with pytest.warns(FutureWarning) as caught:
        spec = load_sweep(path)
    assert [str(w.message) for w in caught] == [f"sweep.{key} is deprecated: write {renamed}"
                                                for key, renamed in zip(old, new)]
    assert spec.keys == tuple(old)
    renamed = load_sweep(write_sweep_spec(tmp_path, "new", new))
    assert [p.scene.discretisation for p in spec.points] == [p.scene.discretisation for p in renamed.points]
    assert spec.points[-1].scene.discretisation.segments == 6 and spec.points[-1].scene.discretisation.step == 0.02


def test_an_old_key_in_the_swept_scene_warns_once(tmp_path):
    path = write_sweep_spec(tmp_path, "base", {"hub.final_rate": [1.0, 1.5, 2.0]}, discretisation={"segments": None},
                            beam={"segments": 5})
    with pytest.warns(FutureWarning) as caught:
        spec = load_sweep(path)
    assert [str(w.message) for w in caught] == [f"{path}: beam.segments is deprecated: write [discretisation] segments"]
    assert {p.scene.discretisation.segments for p in spec.points} == {5}


@pytest.mark.parametrize("lines, expected", [
    ('hub.final_rte = [1.0]', ["sweep.hub.final_rte = [1.0]: unknown key", "hub.final_rate"]),
    ('"name" = ["a", "b"]', ["sweep.name = ['a', 'b']: not a scene key", "beam., hub., run. or discretisation."]),
    ('"hub.final_rate" = 2.0', ["sweep.hub.final_rate = 2.0: must be a list of values or a range {start, stop, num}"]),
    ('"hub.final_rate" = []', ["sweep.hub.final_rate = []: must list at least one value"]),
    ('"hub.final_rate" = {start = 1.0, stop = 2.0, num = 0}', ["sweep.hub.final_rate.num = 0: must be an integer >= 1"]),
    ('"hub.final_rate" = {start = 1.0, stop = 2.0}', ["sweep.hub.final_rate = ", "(missing: num)"]),
    ('"hub.final_rate" = [1.0, 1.0]', ["sweep.hub.final_rate = [1.0, 1.0]: lists 1.0 twice"]),
    ('"discretisation.segments" = [4, 0]',
     ["sweep point 1 (discretisation.segments = 0): discretisation.segments = 0: must be an integer >= 1"]),
    ('"discretisation.elements" = [4, 2.5]', ["sweep.discretisation.elements[1] = 2.5: must be an integer"]),
    ('"beam.segments" = [4]\n"discretisation.segments" = [6]',
     ["sweep.beam.segments = [4]: sweep.discretisation.segments is given too; give it once, as "
      "discretisation.segments"]),
    ('"beam.tip_mass" = [0.0, -0.5]', ["sweep point 1 (beam.tip_mass = -0.5): beam.tip_mass = -0.5: must be"]),
    ("", ["[sweep]: missing"]),
])
def test_a_bad_spec_is_one_line_naming_file_key_and_value(tmp_path, capsys, lines, expected):
    path = write_scene(tmp_path, "bad")
    if lines:
        path.write_text(path.read_text() + "[sweep]\n" + lines + "\n")
    with pytest.raises(ValueError) as caught:
        load_sweep(path)
    message = str(caught.value)
    assert "\n" not in message and message.startswith(f"{path}: ")
    for part in expected:
        assert part in message
    assert main(["sweep", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err == f"error: {message}\n"
    assert not (tmp_path / "out").exists()


def test_resumed_sweep_computes_only_what_is_missing(tmp_path, monkeypatch, capsys):
    store, out = tmp_path / "store", tmp_path / "out"
    part = write_sweep_spec(tmp_path, "part", {"hub.final_rate": [1.0, 2.0]})
    whole = write_sweep_spec(tmp_path, "whole", {"hub.final_rate": [0.5, 1.0, 1.5, 2.0]})
    common = ["--workers", "1", "--store", str(store), "--out", str(out)]
    assert main(["sweep", str(part), *common]) == 0
    assert "2 computed" in capsys.readouterr().out
    rates = []
    real = models.simulate
    monkeypatch.setattr(models, "simulate", lambda name, beam, hub, *a, **k: rates.append(hub.final_rate)
                        or real(name, beam, hub, *a, **k))
    assert main(["sweep", str(whole), *common, "--json"]) == 0
    assert sorted(rates) == [0.5, 1.5]  # the two points the first sweep left out, nothing else
    printed = json.loads(capsys.readouterr().out)
    assert printed == json.loads((out / "whole" / "sweep.json").read_text())
    frame = pd.read_csv(out / "whole" / "sweep.csv")
    assert list(frame.columns) == ["hub.final_rate", *ISSUE_COLUMNS, "point", "scene", "divergence", "verified",
                                   "message", *UNIT_COLUMNS]
    for old, new in DEPRECATED_COLUMNS.items():  # the deprecated names carry the unit-named columns' values
        pd.testing.assert_series_equal(frame[old], frame[new], check_names=False)
    assert list(frame["source"]) == ["computed", "store", "computed", "store"]
    assert list(frame["scene"]) == ["whole-0", "whole-1", "whole-2", "whole-3"]
    before = pd.read_csv(out / "part" / "sweep.csv")
    assert list(frame["max_abs_tip_transverse"][[1, 3]]) == list(before["max_abs_tip_transverse"])
    # a slower spin-up bends the beam less: real, growing peaks
    assert frame["max_abs_tip_transverse_m"].is_monotonic_increasing and frame["max_abs_tip_transverse_m"].min() > 1e-3
    assert frame["estimated_error"].isna().all()  # run.verify = false
    assert (out / "whole" / "peaks.png").stat().st_size > 0
    assert printed["rows"][0]["estimated_error"] is None and printed["spec"]["sweep"]["hub.final_rate"][0] == 0.5


def test_linear_model_diverges_exactly_where_the_rate_exceeds_its_critical_rate(tmp_path):
    # A short, stiff beam (L = 2 m: theta'_cr about 16 times the paper beam's) spun up in 1 s,
    # so a rate past theta'_cr diverges within the 1.5 s run.
    path = write_sweep_spec(
        tmp_path, "map", {"hub.final_rate": {"start": 28.0, "stop": 52.0, "num": 4}, "beam.tip_mass": [0.0, 0.02, 0.08]},
        beam={"length": 2.0}, discretisation={"segments": 5}, hub={"ramp_time": 1.0}, run={"end_time": 1.5},
    )
    spec = load_sweep(path)
    record = sweep_record(spec, run_sweep(spec, Runner.open(tmp_path / "store", execution=Execution(workers=1))))
    checked, near = 0, 0
    for row in record.rows:
        critical = rsm_linear.critical_rate(BeamParameters(length=2.0, tip_mass=row.values["beam.tip_mass"]), 5)
        assert row.critical_rate_rad_s == pytest.approx(critical, rel=1e-12)
        margin = row.values["hub.final_rate"] / critical - 1.0
        if abs(margin) < NEAR:
            near += 1
            continue
        assert row.status == ("diverged" if margin > 0 else "ok"), row
        assert row.divergence == ("physical" if margin > 0 else None)
        assert (row.diverged_at_s is not None) == (margin > 0)
        checked += 1
    assert (checked, near) == (11, 1)  # 44 rad/s is 2.7 % above theta'_cr = 42.84 rad/s at 0.02 kg
    assert {row.status for row in record.rows} == {"ok", "diverged"}
    files = {p.name for p in write_sweep(tmp_path / "out", record)}
    assert files == {"sweep.csv", "sweep.json", "rsm_status.png"}  # no nonlinear model: no ratio maps


def test_a_run_lost_with_its_worker_is_failed_with_the_reason_and_not_stored(tmp_path, monkeypatch):
    spec = load_sweep(write_sweep_spec(tmp_path, "lost", {"hub.final_rate": [1.0, 2.0]}))
    monkeypatch.setattr(runner, "run_tasks", lambda function, tasks, *args, **kwargs:
                        [Lost("its worker process died while running it, 2 times")] * len(tasks))
    rows = sweep_record(spec, run_sweep(spec, Runner.open(tmp_path / "store"))).rows
    assert [(r.status, r.source) for r in rows] == [("failed", "lost")] * 2
    assert rows[0].message == "its worker process died while running it, 2 times"
    assert not ResultStore(tmp_path / "store").entries()


def test_a_worker_running_other_code_is_refused_and_nothing_stored(tmp_path, monkeypatch):
    real = runner._on_worker

    def other_code(task):
        value, added, versions = real(task)
        return value, added, versions | {"models_source": "0" * 64}

    monkeypatch.setattr(runner, "_on_worker", other_code)
    with pytest.raises(ValueError, match=r"a worker runs other code than this client \(models_source"):
        Runner.open(tmp_path / "store", execution=Execution(workers=1)).scenes([load_scene(write_scene(tmp_path))])
    assert not ResultStore(tmp_path / "store").entries()


def test_the_output_folder_and_the_cost_are_checked_before_anything_runs(tmp_path, monkeypatch, capsys):
    calls = []
    real = models.simulate
    monkeypatch.setattr(models, "simulate", lambda *a, **k: calls.append(a[0]) or real(*a, **k))
    spec = write_sweep_spec(tmp_path, "owned", {"hub.final_rate": [1.0, 2.0]})
    out = tmp_path / "out"
    (out / "owned").mkdir(parents=True)
    (out / "owned" / "sweep.csv").write_text("a user's file\n")
    assert main(["sweep", str(spec), "--workers", "1", "--store", str(tmp_path / "store"), "--out", str(out)]) == 2
    assert "sweep.csv" in capsys.readouterr().err
    assert (out / "owned" / "sweep.csv").read_text() == "a user's file\n"
    costly = write_sweep_spec(tmp_path, "costly", {"discretisation.segments": [6, 400]}, models_list=("chain",),
                              run={"max_cost": chain_cost(tmp_path, 400) / 4})
    assert main(["sweep", str(costly), "--workers", "1", "--store", str(tmp_path / "store"),
                 "--out", str(tmp_path / "other")]) == 2
    assert "discretisation.segments = 400" in capsys.readouterr().err
    assert calls == [] and not (tmp_path / "other").exists()


def test_a_map_of_a_model_no_longer_run_is_removed_and_other_sweeps_are_kept(tmp_path):
    store, out = tmp_path / "store", tmp_path / "out"
    both = load_sweep(write_sweep_spec(tmp_path, "grid", {"hub.final_rate": [1.0, 2.0], "beam.tip_mass": [0.0, 0.1]},
                                       models_list=("rsm", "chain")))
    other = load_sweep(write_sweep_spec(tmp_path, "other", {"hub.final_rate": [1.0, 2.0]}))
    write_sweep(out, sweep_record(other, run_sweep(other, Runner.open(store, execution=Execution(workers=1)))))
    write_sweep(out, sweep_record(both, run_sweep(both, Runner.open(store, execution=Execution(workers=1)))))
    assert (out / "grid" / "rsm_peak_ratio.png").exists()
    alone = load_sweep(write_sweep_spec(tmp_path, "grid", {"hub.final_rate": [1.0, 2.0], "beam.tip_mass": [0.0, 0.1]}))
    write_sweep(out, sweep_record(alone, run_sweep(alone, Runner.open(store, execution=Execution(workers=1)))))
    assert {p.name for p in (out / "grid").iterdir()} == {"sweep.csv", "sweep.json", "rsm_status.png"}
    assert (out / "other" / "peaks.png").exists()


def test_the_record_reads_back_from_its_json_and_its_files(tmp_path):
    # two keys (one of them integer), a diverged linear run and an output left out: every kind of cell
    spec = load_sweep(write_sweep_spec(tmp_path, "back", {"hub.final_rate": [24.0, 56.0], "discretisation.segments": [4, 5]},
                                       models_list=("rsm", "rsm-stiffened"), beam={"length": 2.0},
                                       hub={"ramp_time": 1.0}, run={"end_time": 1.5, "outputs": ["tip_transverse"]}))
    record = sweep_record(spec, run_sweep(spec, Runner.open(tmp_path / "store", execution=Execution(workers=1))))
    assert len(record.rows) == 8 and {row.status for row in record.rows} == {"ok", "diverged"}
    assert all(row.max_abs_tip_axial_m is None and row.max_abs_tip_transverse_m > 1e-3 for row in record.rows)
    assert SweepRecord.from_json(record.to_json()) == record
    write_sweep(tmp_path / "out", record)
    folder = tmp_path / "out" / "back"
    assert SweepRecord.from_json((folder / "sweep.json").read_text()) == record
    frame = pd.read_csv(folder / "sweep.csv")
    assert list(frame.columns) == record.columns
    for (_, line), row in zip(frame.iterrows(), record.rows):
        assert (line["hub.final_rate"], line["discretisation.segments"]) == (row.values["hub.final_rate"], row.values["discretisation.segments"])
        assert (line["model"], line["status"], line["source"]) == (row.model, row.status, row.source)
        assert line["max_abs_tip_transverse_m"] == line["max_abs_tip_transverse"] == row.max_abs_tip_transverse_m
        assert line["critical_rate_rad_s"] == row.critical_rate_rad_s
        assert (pd.isna(line["diverged_at_s"]) and row.diverged_at_s is None) or line["diverged_at_s"] == row.diverged_at_s
        assert pd.isna(line["max_abs_tip_axial_m"]) and pd.isna(line["max_abs_tip_axial"])


# --- what a user reads: the table, the counts, the maps ---------------------------------------

#: A short stiff beam (L = 2 m, n = 5: theta'_cr = 46.96 and 38.25 rad/s at the two tip
#: masses) spun up in 1 s, verified to 1 % of the peak: at 1 rad/s both linear models are
#: verified and agree within 0.2 %; at 30 rad/s n = 5 is too coarse for 1 % (not verified); past
#: theta'_cr rsm diverges, and at 45 rad/s without a tip mass theta'_cr runs through the cell.
TRUST_SWEEP = {"hub.final_rate": [1.0, 30.0, 45.0, 60.0], "beam.tip_mass": [0.0, 0.05]}


@pytest.fixture(scope="module")
def trust_sweep(tmp_path_factory):
    """The CLI's stdout on ``TRUST_SWEEP`` and the record it wrote (sweep.json)."""
    folder = tmp_path_factory.mktemp("trust")
    path = write_sweep_spec(folder, "trust", TRUST_SWEEP, beam={"length": 2.0}, discretisation={"segments": 5},
                            hub={"ramp_time": 1.0}, run={"end_time": 1.5, "models": ["rsm", "rsm-stiffened"],
                                                          "verify": True, "verify_bound": 0.01})
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        assert main(["sweep", str(path), "--workers", "1", "--store", str(folder / "store"),
                     "--out", str(folder / "out")]) == 0
    return printed.getvalue(), SweepRecord.from_json((folder / "out" / "trust" / "sweep.json").read_text())


def test_the_sweep_prints_a_table_with_a_header_and_counts_the_runs_not_verified(trust_sweep):
    text, record = trust_sweep
    lines = text.splitlines()
    rows = record.rows
    bad = [row for row in rows if row.verified is False]
    assert {row.verified for row in rows} == {True, False} and {row.status for row in rows} == {"ok", "diverged"}
    count = next(line for line in lines if line.startswith("  not verified:"))
    assert count == (f"  not verified: {len(bad)} of 16 runs at {len({row.point for row in bad})} of 8 points, do not "
                     f"trust them; failed: 0; diverged: 3 (3 of them the linear model past its theta'_cr)")
    header = next(k for k, line in enumerate(lines) if line.split()[:3] == ["point", "hub.final_rate", "beam.tip_mass"])
    for word in ("model", "status", "max|eta_B| [m]", "theta'_cr [rad/s]", "est. error", "verified", "source"):
        assert word in lines[header], word
    table = lines[header + 1:header + 1 + len(rows)]
    assert len(table) == len(rows)
    # right-aligned columns: each cell ends where its header does
    ends = {word: lines[header].index(word) + len(word) for word in ("beam.tip_mass", "est. error", "verified")}
    for line, row in zip(table, rows):
        assert line[:ends["beam.tip_mass"]].split() == [str(row.point), f"{row.values['hub.final_rate']:g}",
                                                        f"{row.values['beam.tip_mass']:g}"]
        estimate = NO_ESTIMATE if row.estimated_error is None else f"{row.estimated_error:.3g}"
        assert line[:ends["est. error"]].endswith(f" {estimate}")
        assert line[:ends["verified"]].endswith(" " + {True: "yes", False: "NO"}[row.verified])
        assert row.model in line.split() and row.status in line.split()


def _figures(record: SweepRecord, monkeypatch) -> dict:
    """The sweep's matplotlib figures by name, kept open (``figures.png`` captured)."""
    drawn = []
    monkeypatch.setattr(figures, "png", lambda fig: drawn.append(fig) or b"")
    names = list(sweep_figures(record))
    return dict(zip(names, drawn))


def test_the_maps_label_their_axes_in_words_and_units_from_the_scene_key_table(trust_sweep, monkeypatch):
    assert set(scene_keys.KEYS) == {"name", "description", "outputs", *TABLE_KEYS}
    assert scene_keys.axis_label("beam.segments") == scene_keys.axis_label("discretisation.segments") == "segments n"
    ax = _figures(trust_sweep[1], monkeypatch)["rsm_status.png"].axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("final hub rate w_f [rad/s]", "tip mass m_T [kg]")


def test_points_not_verified_are_hatched_on_the_map_and_the_legend_says_so(trust_sweep, monkeypatch):
    record = trust_sweep[1]
    fig = _figures(record, monkeypatch)["rsm_status.png"]
    ax = fig.axes[0]
    hatched = {(round(p.get_x() + 0.5), round(p.get_y() + 0.5)) for p in ax.patches if p.get_hatch()}
    rates, masses = TRUST_SWEEP["hub.final_rate"], TRUST_SWEEP["beam.tip_mass"]
    expected = {(rates.index(row.values["hub.final_rate"]), masses.index(row.values["beam.tip_mass"]))
                for row in record.rows if row.model == "rsm" and row.verified is False}
    assert hatched == expected and 0 < len(expected) < 8
    assert sweep_plots.UNVERIFIED in [text.get_text() for text in fig.legends[0].get_texts()]


def _luminance(rgba) -> float:
    linear = [c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in rgba[:3]]
    return 0.2126 * linear[0] + 0.7152 * linear[1] + 0.0722 * linear[2]


def test_a_ratio_map_is_centred_on_one_and_its_labels_read_and_keep_clear_of_the_curve(trust_sweep):
    """rsm-stiffened over rsm: within 0.2 % at 1 rad/s, a pale cell (not black against white);
    every label in ink of WCAG contrast >= 4.5 on its cell and off the theta'_cr curve."""
    record = trust_sweep[1]
    rates, masses = TRUST_SWEEP["hub.final_rate"], TRUST_SWEEP["beam.tip_mass"]
    peak = {(row.model, row.values["hub.final_rate"], row.values["beam.tip_mass"]): row.max_abs_tip_transverse_m
            for row in record.rows if row.status == "ok"}
    ratio = np.array([[peak[("rsm-stiffened", w, m)] / peak[("rsm", w, m)] if ("rsm", w, m) in peak else np.nan
                       for w in rates] for m in masses])
    assert np.all(np.abs(ratio[:, 0] - 1) < 2e-3) and np.all(np.abs(ratio[:, 1] - 1) > 0.1)
    others, speeds = critical_curve(record.spec, rates, ("beam.tip_mass", masses))
    fig = sweep_plots.sweep_value_map("ratio", ("hub.final_rate", rates), ("beam.tip_mass", masses), ratio,
                                      "rsm-stiffened / rsm", (speeds, others), centre=1.0)
    ax = fig.axes[0]
    mesh = ax.collections[0]
    span = max(np.nanmax(np.abs(ratio - 1)), sweep_plots.MIN_SPAN)
    assert mesh.norm.vmin == pytest.approx(1 - span) and mesh.norm.vmax == pytest.approx(1 + span)
    assert f"colour range {1 - span:.3g} to {1 + span:.3g}" in fig.axes[1].get_ylabel()
    colours = mesh.cmap(mesh.norm(ratio))
    assert all(_luminance(colours[j, 0]) > 0.8 for j in range(len(masses)))
    (curve,) = [line for line in ax.lines if line.get_label().startswith(r"$\dot\theta")]
    line = sweep_plots._dense(curve.get_data())
    renderer = fig.canvas.get_renderer()
    texts = [text for text in ax.texts if text.get_text()]
    assert len(texts) == np.isfinite(ratio).sum() == 5
    for text in texts:
        i, j = (round(v) for v in text.get_position())
        ink, cell = (_luminance(to_rgba(text.get_color())), _luminance(colours[j, i]))
        assert (max(ink, cell) + 0.05) / (min(ink, cell) + 0.05) >= 4.5, text.get_text()
        box = ax.transData.inverted().transform(text.get_window_extent(renderer))
        assert sweep_plots._clearance(line, box) > 0.0, text.get_text()


def _rate_rows(folder: Path, name: str, top: float) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / name).write_text(f"time,rate\n0,0\n1,{top / 2}\n2,{top}\n3,{top}\n")


def test_a_sweep_reads_its_tables_from_beside_the_spec_wherever_it_is_started(tmp_path, monkeypatch):
    """The same rows from the spec's folder and from another one that holds a decoy a.csv (the
    working folder once won); the swept hub.table too is read from beside the spec."""
    here, elsewhere = tmp_path / "spec", tmp_path / "elsewhere"
    _rate_rows(here, "a.csv", 1.0)
    _rate_rows(here, "b.csv", 0.5)
    _rate_rows(elsewhere, "a.csv", 2.0)
    hub = {"final_rate": None, "ramp_time": None, "profile": "table", "table": "a.csv"}
    spec = write_sweep_spec(here, "tables", {"hub.table": ["a.csv", "b.csv"]}, hub=hub)
    frames = []
    for folder in (here, elsewhere):
        monkeypatch.chdir(folder)
        out = tmp_path / f"out-{folder.name}"
        assert main(["sweep", str(spec), "--workers", "1", "--store", str(tmp_path / f"store-{folder.name}"),
                     "--out", str(out)]) == 0
        frames.append(pd.read_csv(out / "tables" / "sweep.csv"))
    pd.testing.assert_series_equal(frames[0]["max_abs_tip_transverse_m"], frames[1]["max_abs_tip_transverse_m"])
    assert list(frames[1]["hub.table"]) == ["a.csv", "b.csv"]
    peaks = frames[0]["max_abs_tip_transverse_m"]
    assert peaks[0] > 1.5 * peaks[1] > 0  # the two tables are two motions: the spec's, not the decoy
    record = SweepRecord.from_json((tmp_path / "out-elsewhere" / "tables" / "sweep.json").read_text())
    assert record.spec.points[1].scene.hub.samples[2][-1] == 0.5  # read back from beside the spec too


def test_a_sweep_over_phases_runs_and_shows_them_in_its_rows(tmp_path, capsys):
    phases = [[{"rate": 1.0, "ramp": 1.0, "hold": 0.0}], [{"rate": 0.5, "ramp": 1.0, "hold": 0.0}]]
    hub = {"final_rate": None, "ramp_time": None, "profile": "phases", "phases": phases[0]}
    spec = write_sweep_spec(tmp_path, "phased", {"hub.phases": phases}, hub=hub, run={"end_time": 2.0})
    out = tmp_path / "out"
    assert main(["sweep", str(spec), "--workers", "1", "--store", str(tmp_path / "store"), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "[{rate = 1, ramp = 1, hold = 0}]" in printed and "[{rate = 0.5, ramp = 1, hold = 0}]" in printed
    frame = pd.read_csv(out / "phased" / "sweep.csv")
    assert [json.loads(value) for value in frame["hub.phases"]] == phases
    record = SweepRecord.from_json((out / "phased" / "sweep.json").read_text())
    assert [point.values["hub.phases"] for point in record.spec.points] == phases
    assert list(frame["status"]) == ["ok", "ok"] and frame["max_abs_tip_transverse_m"][0] > frame[
        "max_abs_tip_transverse_m"][1] > 0
    same = write_sweep_spec(tmp_path, "twice", {"hub.phases": [phases[0], phases[0]]}, hub=hub)
    with pytest.raises(ValueError, match=r"sweep\.hub\.phases = .*: lists .* twice; each value once"):
        load_sweep(same)
