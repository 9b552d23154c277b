"""``critical``: Table 1, the linear model's critical hub rate against tip mass."""

from __future__ import annotations

import argparse
import sys
from dataclasses import asdict

from validation.cli.common import model_number
from validation.studies.paper import PAPER_SEGMENTS

#: Largest n of ``--n``: the sparse eigenproblem of 3n coordinates stays within seconds and
#: memory of a workstation.
MAX_SEGMENTS = 1_000_000
#: ``--check`` tolerance: half a unit of the paper's last printed digit (two decimals).
CHECK_TOLERANCE = 0.005


def _segments(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = None
    if value is None or not 1 <= value <= MAX_SEGMENTS:
        raise argparse.ArgumentTypeError(f"--n = {text!r}: must be an integer in 1..{MAX_SEGMENTS}")
    return value


def _tip_mass(value: float) -> None:
    from validation.studies.table1 import check_tip_mass

    check_tip_mass(value)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--n", type=_segments, default=PAPER_SEGMENTS, help="number of segments n (default 20)")
    parser.add_argument(
        "--tip-mass", type=model_number("--tip-mass", _tip_mass), action="append", metavar="M",
        help="tip mass m_T in kg: 0 or in [1e-30, 1e12 times the beam's mass] (repeatable; default the seven of "
             "Table 1)",
    )
    parser.add_argument("--json", action="store_true", help="print a JSON list instead of a table")
    parser.add_argument("--check", action="store_true",
                        help="exit 1 if a row differs from the paper's Table 1 beyond its printed two decimals")


def run(args: argparse.Namespace) -> int:
    from validation.studies.table1 import critical_table, format_table
    from validation.support.jsonio import to_json

    rows = critical_table(args.tip_mass, args.n)
    # critical_speed: the former name of critical_rate, kept for the scripts that read it
    print(to_json([asdict(row) | {"critical_speed": row.critical_rate} for row in rows]) if args.json
          else format_table(rows))
    if args.check:
        off = [row for row in rows if row.paper is not None and abs(row.critical_rate - row.paper) > CHECK_TOLERANCE]
        for row in off:
            print(f"check: m_T = {row.tip_mass:g} kg: suite {row.critical_rate:.5g} rad/s, paper {row.paper:.2f} rad/s",
                  file=sys.stderr)
        return 1 if off else 0
    return 0
