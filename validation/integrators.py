"""The paper's fixed-step RK4 against the adaptive Radau integrator on the Fig. 4 scenes."""

from __future__ import annotations

import argparse
import json
import statistics

import numpy as np

from models import BeamParameters, rsm_linear
from models.hub import SpinUp


def compare_integrators(final_rate: float, repeat: int = 3, end_time: float = 30.0) -> dict:
    """Run Fig. 4's scene (m_T = 0, t_f = 15 s) with both integrators of the linear model.

    Returns status, median solve wall time (s) over ``repeat`` runs, steps, peak |eta_B| (m)
    per method, and the largest difference of eta_B and xi_B between the two (m) over the
    common time span.
    """
    beam = BeamParameters()
    hub = SpinUp(final_rate=final_rate, ramp_time=15.0)
    out: dict = {"final_rate": final_rate, "end_time": end_time}
    results = {}
    for method in rsm_linear.METHODS:
        runs = [rsm_linear.simulate(beam, hub, end_time, method=method) for _ in range(repeat)]
        result = runs[0]
        results[method] = result
        out[method] = {
            "status": result.status,
            "diverged_at": result.diverged_at,
            "wall_time_s": statistics.median(r.wall_time_s for r in runs),
            "steps": result.steps,
            "max_abs_tip_transverse": float(np.abs(result.tip_transverse).max()),
        }
    k = min(r.time.size for r in results.values())
    a, b = results["radau"], results["rk4"]
    out["max_diff_tip_transverse"] = float(np.abs(a.tip_transverse[:k] - b.tip_transverse[:k]).max())
    out["max_diff_tip_axial"] = float(np.abs(a.tip_axial[:k] - b.tip_axial[:k]).max())
    return out


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--final-rate", type=float, action="append", metavar="W",
        help="w_f in rad/s (repeatable; default 1, 2, 4 as in Fig. 4)",
    )
    parser.add_argument("--repeat", type=int, default=3, help="runs per method for the median (default 3)")
    parser.add_argument("--json", action="store_true", help="print JSON")


def run(args: argparse.Namespace) -> int:
    if args.repeat < 1:
        raise ValueError(f"--repeat = {args.repeat}: must be an integer >= 1")
    rows = [compare_integrators(w, args.repeat) for w in (args.final_rate or [1.0, 2.0, 4.0])]
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    print("Fig. 4 scenes (m_T = 0, t_f = 15 s, 30 s), linear RSM n = 20: Radau vs the paper's RK4")
    print(f"{'w_f':>5} {'method':>6} {'status':>9} {'t_div [s]':>9} {'wall [s]':>9} {'steps':>8} "
          f"{'max|eta_B| [m]':>15}")
    for row in rows:
        for method in rsm_linear.METHODS:
            r = row[method]
            t_div = f"{r['diverged_at']:9.3f}" if r["diverged_at"] is not None else f"{'-':>9}"
            print(f"{row['final_rate']:5.2f} {method:>6} {r['status']:>9} {t_div} {r['wall_time_s']:9.3f} "
                  f"{r['steps']:8d} {r['max_abs_tip_transverse']:15.6f}")
        print(f"      max |eta_B(radau) - eta_B(rk4)| = {row['max_diff_tip_transverse']:.3e} m, "
              f"max |xi_B difference| = {row['max_diff_tip_axial']:.3e} m")
    return 0
