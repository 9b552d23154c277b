"""Discretization study of the Exudyn models on the paper's Fig. 4 scene, w_f = 2 rad/s.

Scene: SpinUp(final_rate=2, ramp_time=15) (eq. 45), 30 s, m_T = 0. For each
discretization the peak |eta_B| over time is compared with the finest one:
(a) ANCF with 2, 4, 8, 16, 32 elements, (b) rigid segment chain with n = 10, 20, 40, 80.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable, Sequence

import numpy as np
import pandas as pd

from models import exudyn_ancf, exudyn_chain
from models.beam import BeamParameters
from models.hub import SpinUp
from models.result import SimulationResult

HUB = SpinUp(final_rate=2.0, ramp_time=15.0)
END_TIME = 30.0
ANCF_ELEMENTS = (2, 4, 8, 16, 32)
CHAIN_SEGMENTS = (10, 20, 40, 80)


def _table(
    label: str, counts: Sequence[int], simulate: Callable[[int], SimulationResult]
) -> pd.DataFrame:
    """Peak |eta_B| (m) per discretization and its relative difference to the last (finest)."""
    results = [simulate(count) for count in counts]
    peaks = np.array([np.abs(result.tip_transverse).max() for result in results])
    return pd.DataFrame(
        {
            label: list(counts),
            "eta_peak_m": peaks,
            "rel_diff_to_finest": peaks / peaks[-1] - 1.0,
            "status": [result.status for result in results],
            "steps": [result.steps for result in results],
            "wall_time_s": [result.wall_time_s for result in results],
        }
    )


def convergence_tables() -> dict[str, pd.DataFrame]:
    """Peak eta_B on Fig. 4, w_f = 2, 30 s: 'ancf' over elements, 'chain' over segments n."""
    return {
        "ancf": _table(
            "elements", ANCF_ELEMENTS,
            lambda count: exudyn_ancf.simulate(BeamParameters(), HUB, END_TIME, elements=count),
        ),
        "chain": _table(
            "segments", CHAIN_SEGMENTS,
            lambda count: exudyn_chain.simulate(BeamParameters(segments=count), HUB, END_TIME),
        ),
    }


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``python -m validation convergence``."""
    parser.add_argument("--json", action="store_true", help="print the tables as JSON")


def run(args: argparse.Namespace) -> int:
    """Print the tables (text or JSON); exit code 1 if a run did not end 'ok'."""
    tables = convergence_tables()
    if args.json:
        records = {name: table.to_dict(orient="records") for name, table in tables.items()}
        print(json.dumps(records, indent=2))
    else:
        titles = {
            "ancf": "(a) ANCF, peak eta_B vs. elements",
            "chain": "(b) rigid segment chain, peak eta_B vs. segments n",
        }
        print(
            f"Fig. 4 scene: SpinUp(w_f={HUB.final_rate:g} rad/s, t_f={HUB.ramp_time:g} s), "
            f"{END_TIME:g} s"
        )
        for name, table in tables.items():
            print(f"\n{titles[name]}")
            print(
                table.to_string(
                    index=False,
                    formatters={
                        "eta_peak_m": "{:.7f}".format,
                        "rel_diff_to_finest": "{:+.2e}".format,
                        "wall_time_s": "{:.3f}".format,
                    },
                )
            )
    return int(any((table["status"] != "ok").any() for table in tables.values()))
