"""Prescribed hub motions beyond the spin-up: each profile against its closed form or its table,
a table of eq. (45) against the analytic spin-up in every model, and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from models import MODEL_MODULES, BeamParameters, simulate
from models.hub import Phase, Phases, Slew, SpinUp, piece_after
from models.hub_table import TableProfile
from validation import load_scene

T = np.linspace(0.0, 40.0, 4001)


def _consistent(profile, times=T, scale=1.0):
    """angle' = rate and rate' = acceleration, by Gauss-Kronrod quadrature of the derivative
    between successive times, to round-off."""
    for lower, upper in (("angular_velocity", "angle"), ("angular_acceleration", "angular_velocity")):
        f = getattr(profile, lower)
        breaks = [p.end for p in profile.pieces if math.isfinite(p.end)]
        for a, b in zip(times[:-1:97], times[97::97]):
            inside = [x for x in breaks if a < x < b]
            integral = quad(lambda s: float(f(float(s))), a, b, points=inside or None, epsabs=0.0, epsrel=1e-12)[0]
            change = float(getattr(profile, upper)(b)) - float(getattr(profile, upper)(a))
            assert integral == pytest.approx(change, abs=1e-9 * scale)


def test_spin_down_is_the_mirror_of_eq_45():
    down, up = SpinUp(0.5, 15.0, initial_rate=2.0), SpinUp(2.0, 15.0, initial_rate=0.5)
    t = T[T <= 15.0]
    # eq. (45) run backwards in time: theta_dot_down(t) = theta_dot_up(t_f - t)
    np.testing.assert_allclose(down.angular_velocity(t), up.angular_velocity(15.0 - t), rtol=0, atol=1e-14)
    closed = 2.0 - 1.5 * (t / 15.0 - np.sin(2 * np.pi * t / 15.0) / (2 * np.pi))
    np.testing.assert_allclose(down.angular_velocity(t), closed, rtol=0, atol=1e-14)
    assert down.max_rate == 2.0 and float(down.angular_velocity(20.0)) == 0.5
    _consistent(down, scale=30.0)


def test_slew_reaches_its_angle_at_rest_with_smooth_acceleration():
    slew = Slew(math.pi / 2, 10.0)
    t = T[T <= 10.0]
    np.testing.assert_allclose(slew.angular_velocity(t), math.pi / 20 * (1 - np.cos(np.pi * t / 5)), atol=1e-15)
    np.testing.assert_allclose(slew.angular_acceleration(t), math.pi**2 / 100 * np.sin(np.pi * t / 5), atol=1e-15)
    assert float(slew.angle(10.0)) == pytest.approx(math.pi / 2, rel=1e-15)
    after = T[T > 10.0]
    assert np.all(slew.angle(after) == pytest.approx(math.pi / 2)) and not np.any(slew.angular_velocity(after))
    assert slew.angular_acceleration(0.0) == 0.0 and abs(float(slew.angular_acceleration(10.0))) < 1e-15
    assert slew.max_rate == pytest.approx(float(slew.angular_velocity(5.0)), rel=1e-15)
    _consistent(slew, scale=2.0)


def test_phases_ramp_as_eq_45_and_hold():
    phases = Phases((Phase(1.0, 5.0, 10.0), Phase(2.0, 4.0, 0.0), Phase(0.5, 3.0, 2.0)))
    # each ramp is eq. (45) from the rate before, shifted to its start
    t = np.linspace(15.0, 19.0, 41)
    np.testing.assert_allclose(phases.angular_velocity(t), SpinUp(2.0, 4.0, initial_rate=1.0).angular_velocity(t - 15),
                               atol=1e-14)
    assert float(phases.angular_velocity(10.0)) == 1.0 and float(phases.angular_velocity(30.0)) == 0.5
    assert [(p.end, p.constant) for p in phases.pieces] == [(5.0, False), (15.0, True), (19.0, False), (22.0, False),
                                                            (math.inf, True)]
    assert piece_after(phases, 15.0).constant is False and piece_after(phases, 5.0).constant is True
    assert phases.max_rate == 2.0
    _consistent(phases, scale=60.0)


@pytest.mark.parametrize("column", ["rate", "angle"])
def test_table_interpolates_its_rows_with_continuous_acceleration(column):
    exact = SpinUp(2.0, 15.0)
    rows = np.linspace(0.0, 15.0, 31)
    values = exact.angular_velocity(rows) if column == "rate" else exact.angle(rows)
    table = TableProfile(rows, values, column)
    through = table.angular_velocity(rows) if column == "rate" else table.angle(rows)
    np.testing.assert_allclose(through, values, rtol=0, atol=1e-13)
    # continuous acceleration across the rows and into the held rate after the last
    eps = 1e-9
    left, right = table.angular_acceleration(rows[1:] - eps), table.angular_acceleration(rows[1:] + eps)
    assert np.abs(left - right).max() < 1e-6
    # the acceleration at the first row from the rows (eq. 45's is zero: 1.2e-4 rad/s^2 of the
    # angle table's quintic spline, 4e-4 of the peak 4/15), zero at and after the last row
    assert abs(float(table.angular_acceleration(0.0))) < 1e-3 * 4 / 15 and float(table.angular_acceleration(20.0)) == 0.0
    assert abs(float(table.angular_acceleration(15.0))) == 0.0
    # the spline's error on eq. (45), fourth order in the spacing of 0.5 s
    fine = np.linspace(0.0, 30.0, 3001)
    assert np.abs(table.angular_velocity(fine) - exact.angular_velocity(fine)).max() < 2e-5
    _consistent(table, scale=30.0)


def _rate_table(tmp_path, rows: int = 61):
    t = np.linspace(0.0, 15.0, rows)
    path = tmp_path / "rate.csv"
    path.write_text("time,rate\n" + "".join(f"{a!r},{b!r}\n" for a, b in zip(t.tolist(),
                                                                        SpinUp(2.0, 15.0).angular_velocity(t).tolist())))
    return path


@pytest.mark.parametrize("model", list(MODEL_MODULES))
def test_a_table_of_eq_45_reproduces_the_analytic_spin_up(model, tmp_path):
    """The same step for both runs (the table's row spacing would set a finer default one): what
    differs is the profile, and the spline's error on eq. (45) at 0.25 s rows is 4e-7 of the rate."""
    path = _rate_table(tmp_path)
    scene = tmp_path / "table.toml"
    scene.write_text(f'name = "table"\n[hub]\nprofile = "table"\ntable = "{path.name}"\n')
    table = load_scene(scene).hub.motion()
    beam = BeamParameters()
    options = {} if model in ("rsm", "rsm-stiffened") else {"step": 0.01}
    analytic = simulate(model, beam, SpinUp(2.0, 15.0), 30.0, 0.01, **options)
    tabled = simulate(model, beam, table, 30.0, 0.01, **options)
    assert analytic.status == tabled.status == "ok"
    for out in ("tip_transverse", "tip_axial"):
        a, b = getattr(analytic, out), getattr(tabled, out)
        assert np.abs(a - b).max() <= 1e-3 * np.abs(a).max(), out
    np.testing.assert_allclose(tabled.hub_rate, analytic.hub_rate, rtol=0, atol=1e-6)


BAD = {
    "missing table": ('profile = "table"\ntable = "nowhere.csv"\n', None, "hub.table = ", "cannot read"),
    "no header": ('profile = "table"\ntable = "t.csv"\n', "0,0\n1,1\n", "hub.table = ", "must be time,rate or time,angle"),
    "unsorted": ('profile = "table"\ntable = "t.csv"\n', "time,rate\n0,0\n2,1\n1,2\n3,3\n", "hub.table = ",
                 "row 3 time = 1.0 comes before row 2's 2.0"),
    "duplicate": ('profile = "table"\ntable = "t.csv"\n', "time,rate\n0,0\n1,1\n1,2\n3,3\n", "hub.table = ", "repeats"),
    "not finite": ('profile = "table"\ntable = "t.csv"\n', "time,rate\n0,0\n1,nan\n2,2\n3,3\n", "hub.table = ",
                   "row 2 (time = 1.0, rate = nan): must be finite"),
    "not a number": ('profile = "table"\ntable = "t.csv"\n', "time,rate\n0,0\n1,x\n", "hub.table = ",
                     "line 3 '1,x': must be two numbers"),
    "negative inertia": ('drive = "torque"\ninertia = -1.0\ntorque = 1.0\ntorque_time = 1.0\n', None,
                         "hub.inertia = -1.0", "must be in [1e-30, 1e+30] kg m^2"),
    "torque table without time": ('drive = "torque"\ninertia = 1.0\ntorque_table = "t.csv"\n', "t,torque\n0,1\n1,1\n",
                                  "hub.torque_table = ", "has no time column"),
    "torque without time": ('drive = "torque"\ninertia = 1.0\ntorque = 1.0\n', None, "hub.torque_time: missing", "or a torque_table"),
    "profile with torque": ('drive = "torque"\nprofile = "slew"\ninertia = 1.0\ntorque = 1.0\ntorque_time = 1.0\n', None,
                            "hub.profile = 'slew'", "not with drive = 'torque'"),
    "slew without angle": ('profile = "slew"\nslew_time = 1.0\n', None, "hub.angle: missing", "slew_time"),
    "phase without ramp": ('profile = "phases"\nphases = [{rate = 1.0}]\n', None, "hub.phases[0]", "must give rate and ramp"),
    "spin-down upward": ('profile = "spin-down"\ninitial_rate = 1.0\nfinal_rate = 2.0\n', None, "hub.final_rate = 2.0",
                         "must end below"),
    "ffrf on a torque hub": ('drive = "torque"\ninertia = 1.0\ntorque = 1.0\ntorque_time = 1.0\n', None,
                             "run.models", "ffrf, ffrf-stiffened cannot take hub.drive = 'torque'"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_hub_input_is_one_line_naming_the_key(case, tmp_path):
    hub, table, *expected = BAD[case]
    if table is not None:
        (tmp_path / "t.csv").write_text(table)
    path = tmp_path / "bad.toml"
    path.write_text(f'name = "bad"\n[hub]\n{hub}')
    with pytest.raises(ValueError) as error:
        load_scene(path)
    message = str(error.value)
    assert "\n" not in message and message.startswith(f"{path}: ")
    for part in expected:
        assert part in message, message


def test_a_steep_table_is_warned_about(tmp_path):
    (tmp_path / "step.csv").write_text("time,rate\n0,0\n1,0\n1.001,2\n5,2\n")
    path = tmp_path / "steep.toml"
    path.write_text('name = "steep"\n[hub]\nprofile = "table"\ntable = "step.csv"\n')
    with pytest.warns(UserWarning) as caught:
        load_scene(path)
    messages = [str(w.message) for w in caught]
    assert any("under 0.1 of the beam's first period" in m for m in messages), messages
    # the interpolant keeps the rows' range: no overshoot of the jump (the former cubic spline reached 1187 rad/s)
    assert load_scene(path).hub.motion().max_rate == 2.0
