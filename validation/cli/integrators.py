"""``integrators``: Fig. 4 scenes with the paper's RK4 and the adaptive Radau integrator."""

from __future__ import annotations

import argparse

from validation.cli.common import model_number


def _final_rate(value: float) -> None:
    from models.hub import SpinUp

    SpinUp(value, 1.0)  # the spin-up's own check of w_f (any ramp)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--final-rate", type=model_number("--final-rate", _final_rate), action="append", metavar="W",
        help="w_f in rad/s (repeatable; default 1, 2, 4 as in Fig. 4)",
    )
    parser.add_argument("--repeat", type=int, default=3, help="runs per method for the median (default 3)")
    parser.add_argument("--json", action="store_true", help="print JSON")


def run(args: argparse.Namespace) -> int:
    from models import rsm_linear
    from validation.studies.integrator_comparison import compare_integrators
    from validation.support.jsonio import to_json

    if args.repeat < 1:
        raise ValueError(f"--repeat = {args.repeat}: must be an integer >= 1")
    rows = [compare_integrators(w, args.repeat) for w in (args.final_rate or [1.0, 2.0, 4.0])]
    if args.json:
        print(to_json(rows))
        return 0
    print("Fig. 4 scenes (m_T = 0, t_f = 15 s, 30 s), linear RSM n = 20: Radau against the paper's RK4")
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
