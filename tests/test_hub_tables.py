"""Hub tables that are what they say: the issue's angle tables start at rest, stay within their
rows and end where their last rows say; random tables with plateaus and steps keep their shape
(hypothesis); a table with a plateau forms its scales, and a scale that cannot be formed names
its cause."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from models import BeamParameters, scales, simulate
from models.hub import Slew, SpinUp
from models.hub_table import TableProfile
from validation import load_scene

#: Gauss-Legendre nodes and weights on [0, 1]: exact for the rate's polynomials (degree <= 4)
#: and the acceleration's, so angle = int rate holds to round-off.
_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(4)
_NODES, _WEIGHTS = (_NODES + 1) / 2, _WEIGHTS / 2


def _scene(tmp_path, rows: str, column: str, end_time: float):
    (tmp_path / "t.csv").write_text(f"time,{column}\n" + rows.replace(" / ", "\n") + "\n")
    path = tmp_path / "s.toml"
    path.write_text(f'name = "t"\n[hub]\nprofile = "table"\ntable = "t.csv"\n[run]\nend_time = {end_time}\n')
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scene = load_scene(path)
    return scene, [str(w.message) for w in caught if issubclass(w.category, UserWarning)]


@pytest.mark.parametrize("rows, top, warned", [("0,0 / 1,0 / 1.1,0.1 / 2,0.1 / 3,0.1", 0.1, True),
                                                ("0,0 / 1,0 / 1.001,1 / 2,1 / 3,1", 1.0, True)])
def test_the_issue_angle_tables_start_and_end_at_rest_within_their_rows(tmp_path, rows, top, warned):
    scene, messages = _scene(tmp_path, rows, "angle", 6.0)
    hub = scene.hub.motion()
    t = np.linspace(0.0, 6.0, 600_001)
    angle = hub.angle(t)
    assert float(hub.angular_velocity(0.0)) == 0.0 and float(hub.angular_velocity(6.0)) == 0.0
    assert angle.min() == 0.0 and angle.max() == top and float(hub.angle(6.0)) == top
    assert np.diff(angle).min() >= 0.0  # monotone, as the rows are
    assert np.all(angle[t <= 1.0] == 0.0) and np.all(angle[t >= 2.0] == top)  # at rest where the rows are
    assert any("the beam sees a step" in m for m in messages) is warned, messages


def _cycloid_rows() -> tuple[np.ndarray, np.ndarray]:
    t = np.r_[np.arange(0.0, 11.0), 12.0, 14.0]
    return t, Slew(1.0, 10.0).angle(t)


def test_a_smooth_angle_table_ends_at_its_last_row_unwarned(tmp_path):
    """The issue's cycloidal 1 rad slew sampled every second: held at 1 rad at rest after its
    last row, at rest at t = 0, no jump warning; in a run (rsm), the output hub series too."""
    t, angle = _cycloid_rows()
    scene, messages = _scene(tmp_path, " / ".join(f"{a!r},{b!r}" for a, b in zip(t.tolist(), angle.tolist())), "angle", 20.0)
    hub = scene.hub.motion()
    assert float(hub.angle(20.0)) == 1.0 and float(hub.angular_velocity(20.0)) == 0.0
    assert float(hub.angular_velocity(0.0)) == 0.0
    assert not any("step" in m for m in messages), messages
    # the slew itself to the interpolant's accuracy at 1 s rows: 5.7e-4 rad/s of 0.2 rad/s
    fine = np.linspace(0.0, 10.0, 10_001)
    assert np.abs(hub.angular_velocity(fine) - Slew(1.0, 10.0).angular_velocity(fine)).max() < 1e-3
    result = simulate("rsm", scene.beam, hub, 20.0, 0.05)
    assert result.status == "ok" and result.hub_angle[-1] == 1.0 and result.hub_rate[0] == 0.0


def test_the_plateau_rate_table_of_eq_45_forms_its_scales(tmp_path):
    """Issue 32: eq. (45) sampled every 0.05 s as time,rate, the ramp then its plateau (rates
    exactly 2 there), once refused with a NaN largest rate blamed on beam.length."""
    t = np.round(np.arange(0.0, 30.0001, 0.05), 2)
    rows = " / ".join(f"{a:g},{b:.6g}" for a, b in zip(t, SpinUp(2.0, 15.0).angular_velocity(t)))
    scene, _ = _scene(tmp_path, rows, "rate", 30.0)
    hub = scene.hub.motion()
    assert hub.max_rate == 2.0
    found = scales.scales(scene.beam, hub)
    assert np.isfinite(found.frequencies).all() and math.isfinite(scene.run.output_step)


def test_a_scale_that_cannot_be_formed_names_its_cause(tmp_path):
    (tmp_path / "t.csv").write_text("time,rate\n0,0\n1,1e200\n2,1e200\n3,1e200\n")
    path = tmp_path / "s.toml"
    path.write_text('name = "t"\n[hub]\nprofile = "table"\ntable = "t.csv"\n')
    with pytest.raises(ValueError, match=r"s\.toml: hub\.table = '.*t\.csv': with the other keys it gives no finite "
                                         r"physical scale \(bending frequencies at the largest rate 1e\+200 rad/s"):
        load_scene(path)


@st.composite
def tables(draw):
    """(time, values, column): plateaus, steps (a change within a short interval), single rows
    between plateaus and smooth stretches, from t = 0 at uneven row spacings."""
    column = draw(st.sampled_from(["rate", "angle"]))
    value = draw(st.sampled_from([0.0, draw(st.floats(-3.0, 3.0))]))
    times, values, t = [0.0], [value], 0.0
    for _ in range(draw(st.integers(2, 7))):
        kind = draw(st.sampled_from(["plateau", "step", "row", "smooth"]))
        if kind == "plateau":
            rows = draw(st.integers(1, 4))
            new = [value] * rows
        elif kind == "row":
            new = [value + draw(st.floats(-2.0, 2.0)), value]
        elif kind == "step":
            value += draw(st.floats(-2.0, 2.0))
            new = [value]
        else:
            steps = draw(st.lists(st.floats(-0.5, 0.5), min_size=2, max_size=5))
            new = list(value + np.cumsum(steps))
            value = new[-1]
        for v in new:
            gap = 1e-3 if kind == "step" else draw(st.floats(0.05, 2.0))
            t += gap
            times.append(t)
            values.append(v)
    times.append(t + 1.0)
    values.append(value)
    return np.array(times), np.array(values), column


@settings(max_examples=150, deadline=None)
@given(tables())
def test_a_table_keeps_its_shape(table):
    t, y, column = table
    hub = TableProfile(t, y, column)
    shaped, slope = (hub.angular_velocity, hub.angular_acceleration) if column == "rate" else (
        hub.angle, hub.angular_velocity)
    scale = max(1.0, float(np.abs(y).max()))
    np.testing.assert_allclose(shaped(t), y, rtol=0, atol=1e-12 * scale)
    s = np.linspace(0.0, 1.0, 65)
    for a, b, ya, yb in zip(t[:-1], t[1:], y[:-1], y[1:]):
        inside = shaped(a + (b - a) * s)
        # no overshoot: between the two rows' values; monotone as they are; at rest where they are
        assert inside.min() >= min(ya, yb) - 1e-12 * scale and inside.max() <= max(ya, yb) + 1e-12 * scale
        assert np.all(np.sign(yb - ya) * np.diff(inside) >= -1e-12 * scale)
        if ya == yb:
            assert np.all(inside == ya) and not np.any(slope(a + (b - a) * s))
        # angle = int rate and rate = int acceleration over the interval (exact quadrature)
        at = a + (b - a) * _NODES
        for lower, upper in ((hub.angular_velocity, hub.angle), (hub.angular_acceleration, hub.angular_velocity)):
            integral = (b - a) * float(_WEIGHTS @ lower(at))
            assert integral == pytest.approx(float(upper(b) - upper(a)), abs=1e-9 * scale * max(1.0, b - a))
    # continuous acceleration at the rows, held after the last row
    eps = 1e-9
    left, right = hub.angular_acceleration(t[1:-1] - eps), hub.angular_acceleration(t[1:-1] + eps)
    peak = float(np.abs(hub.angular_acceleration(hub.interval_times())).max())
    assert np.abs(left - right).max() <= 1e-4 * max(peak, 1e-12)
    after = t[-1] + np.array([0.0, 0.5, 7.0])
    rate = hub.final_rate
    assert rate == (y[-1] if column == "rate" else 0.0)  # the tables end on a plateau: at rest (angle)
    np.testing.assert_array_equal(hub.angular_velocity(after), rate)
    np.testing.assert_array_equal(hub.angular_acceleration(after), 0.0)
    np.testing.assert_allclose(hub.angle(after), float(hub.angle(t[-1])) + rate * (after - t[-1]), rtol=1e-14)
    # a largest rate that is finite and attained (the rows' largest for a rate table)
    assert math.isfinite(hub.max_rate)
    if column == "rate":
        assert hub.max_rate == float(np.abs(y).max())
    assert math.isfinite(scales.scales(BeamParameters(), hub).step_bound)


@pytest.mark.parametrize("command", [["run", "--models", "rsm"], ["campbell", "--rates", "0,1", "--models", "rsm",
                                                                    "--modes", "1", "--json"]])
def test_run_and_campbell_read_a_table_from_beside_the_scene(tmp_path, monkeypatch, command):
    from validation.cli import main

    here, elsewhere = tmp_path / "scene", tmp_path / "elsewhere"
    here.mkdir(), elsewhere.mkdir()
    (here / "a.csv").write_text("time,rate\n0,0\n1,0.5\n2,1\n3,1\n")
    path = here / "s.toml"
    path.write_text('name = "beside"\n[hub]\nprofile = "table"\ntable = "a.csv"\n[run]\nend_time = 2.0\nverify = false\n')
    monkeypatch.chdir(elsewhere)  # no a.csv here
    name, *options = command
    assert main([name, str(path), *options, "--store", str(tmp_path / "store"), "--out", str(tmp_path / "out")]) == 0
