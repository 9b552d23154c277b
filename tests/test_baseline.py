"""A regenerated report against the folder's: within tolerance kept byte for byte, a real move named."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from validation.reporting.baseline import ERROR_FRACTION, ROUND_OFF, Tolerances, compare, settle

ERROR = 1e-4  # the run's estimated error, relative to its peak
PEAK = 0.3  # m


@pytest.fixture
def tol():
    rows = pd.DataFrame([{"scene": "s", "model": "rsm", "estimated_error": ERROR, "max_abs_tip_transverse_m": PEAK},
                         {"scene": "s", "model": "chain", "estimated_error": None, "max_abs_tip_transverse_m": PEAK}])
    return Tolerances.of(rows, {"s": 0.01})


def _series(shift: float = 0.0, at: int = 50) -> str:
    t = np.linspace(0.0, 1.0, 101)
    eta = PEAK * np.sin(3 * t)
    moved = eta.copy()
    moved[at] += shift
    frame = pd.concat([pd.DataFrame({"model": "rsm", "time": t, "tip_transverse": moved}),
                       pd.DataFrame({"model": "chain", "time": t, "tip_transverse": eta})])
    return frame.to_csv(index=False)


def test_tolerance_is_a_fraction_of_the_estimate_or_of_the_bound(tol):
    assert tol.relative["s", "rsm"] == pytest.approx(ERROR_FRACTION * ERROR)
    assert tol.relative["s", "chain"] == pytest.approx(ERROR_FRACTION * 0.01)  # no estimate: the bound's
    tiny = Tolerances.of(pd.DataFrame([{"scene": "s", "model": "rsm", "estimated_error": 1e-15,
                                        "max_abs_tip_transverse_m": PEAK}]), {"s": 0.01})
    assert tiny.relative["s", "rsm"] == ROUND_OFF


def test_series_within_tolerance_is_the_same_and_a_real_move_is_named(tol):
    old = _series().encode()
    assert compare("s_timeseries.csv", old, _series(1e-3 * ERROR_FRACTION * ERROR * PEAK), tol=tol, scene="s") is None
    # two percent of the estimate: flagged, with the model, the time and the values
    what = compare("s_timeseries.csv", old, _series(2 * ERROR_FRACTION * ERROR * PEAK), tol=tol, scene="s")
    assert what and what.startswith("rsm at t = 0.5 s tip_transverse:")
    # the model without an estimate is held to the bound's fraction, not waved through
    chain = _series().replace("chain,0.5,", "chain,0.5,9")
    assert "chain at t = 0.5 s" in compare("s_timeseries.csv", old, chain, tol=tol, scene="s")


def test_summary_text_counts_and_errors(tol):
    row = {"scene": "s", "model": "rsm", "status": "ok", "steps": 30, "estimated_error": ERROR,
           "max_abs_tip_transverse_m": PEAK, "verified": "yes"}
    old = pd.DataFrame([row]).to_csv(index=False).encode()

    def changed(**change):
        return compare("summary.csv", old, pd.DataFrame([row | change]).to_csv(index=False), tol=tol)

    assert changed(estimated_error=ERROR * (1 + 1e-9), max_abs_tip_transverse_m=PEAK * (1 + 1e-12)) is None
    assert "estimated_error" in changed(estimated_error=ERROR * 1.05)
    tiny = pd.DataFrame([row | {"estimated_error": 2e-9}]).to_csv(index=False).encode()  # an estimate at round-off
    assert compare("summary.csv", tiny, pd.DataFrame([row | {"estimated_error": 2.2e-9}]).to_csv(index=False),
                   tol=tol) is None
    assert "steps: 30 -> 31" in changed(steps=31)
    assert "verified: 'yes' -> 'NO'" in changed(verified="NO")


def test_page_numbers_within_their_last_printed_digit():
    old = b"| chain | 0.000734877 | n = 20 | 7.5e-06 |"
    assert compare("README.md", old, "| chain | 0.000734878 | n = 20 | 7.6e-06 |", tol=None) is None
    assert "'0.000734877' -> '0.000734879'" in compare("README.md", old, "| chain | 0.000734879 | n = 20 | 7.5e-06 |",
                                                       tol=None)
    assert "'20' -> '21'" in compare("README.md", old, "| chain | 0.000734877 | n = 21 | 7.5e-06 |", tol=None)
    assert compare("README.md", old, "| ancf | 0.000734877 | n = 20 | 7.5e-06 |", tol=None)
    assert compare("README.md", old, "| chain | 0.00073488 | n = 20 | 7.5e-06 |", tol=None)  # printed otherwise


def test_settle_keeps_the_folder_s_bytes_and_its_figures_until_their_data_move(tmp_path, tol):
    old = _series().replace("0.0,", "0.00,", 1)  # the folder's bytes differ, its numbers do not
    (tmp_path / "s_timeseries.csv").write_text(old)
    (tmp_path / "s_response.png").write_bytes(b"old drawing")
    owned = {"s_timeseries.csv", "s_response.png"}
    scenes, sources = {"s_timeseries.csv": "s"}, {"s_response.png": ("s_timeseries.csv",)}
    files, moves = settle(tmp_path, owned, {"s_timeseries.csv": _series(), "s_response.png": b"new drawing"}, tol,
                          scenes=scenes, sources=sources)
    assert moves == [] and files == {"s_timeseries.csv": old.encode(), "s_response.png": b"old drawing"}
    moved = _series(0.1)
    files, moves = settle(tmp_path, owned, {"s_timeseries.csv": moved, "s_response.png": b"new drawing"}, tol,
                          scenes=scenes, sources=sources)
    assert [m.file for m in moves] == ["s_timeseries.csv", "s_response.png"]
    assert files == {"s_timeseries.csv": moved, "s_response.png": b"new drawing"}
    # a file the folder does not own (or lacks) is new: written, and named
    files, moves = settle(tmp_path, set(), {"s_timeseries.csv": _series()}, tol, scenes=scenes)
    assert [str(m) for m in moves] == ["s_timeseries.csv: not in the folder's report"]


def test_numbers_printed_to_the_decade_of_their_error():
    from validation.reporting.runs_table import MOST_DIGITS, digits, printed

    assert digits(0.160262, 0.160262 * 3.7e-4) == 5  # 0.16026: its last digit at the error's decade
    assert digits(0.160262, None) == MOST_DIGITS and digits(5e-5, 1.0) == 2
    row = {"scene": "s", "model": "rsm", "estimated_error": 3.7e-4, "max_abs_tip_transverse_m": 0.1602623,
           "max_abs_tip_axial_m": 7.5018e-06, "largest_difference_m": 0.0125004, "diverged_at_s": None,
           "diverged_at_error_s": None, "steps": 30.0}
    shown = printed(pd.DataFrame([row, row | {"model": "chain", "estimated_error": 2.5e-4}])).iloc[0]
    assert (shown["max_abs_tip_transverse_m"], shown["estimated_error"], shown["steps"]) == ("0.16026", "0.00037", "30")
    # the run reproduced far within its error (1e-9 of the peak): the same digits
    again = printed(pd.DataFrame([row | {"max_abs_tip_transverse_m": 0.1602623 * (1 + 1e-9)}])).iloc[0]
    assert again["max_abs_tip_transverse_m"] == "0.16026"
