"""``critical``: Table 1, the linear model's critical hub rate against tip mass."""

from __future__ import annotations

import argparse
from dataclasses import asdict

from validation.studies.paper import PAPER_SEGMENTS


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--n", type=int, default=PAPER_SEGMENTS, help="number of segments n (default 20)")
    parser.add_argument(
        "--tip-mass", type=float, action="append", metavar="M",
        help="tip mass m_T in kg (repeatable; default the seven of Table 1)",
    )
    parser.add_argument("--json", action="store_true", help="print a JSON list instead of a table")


def run(args: argparse.Namespace) -> int:
    from validation.studies.table1 import critical_table, format_table
    from validation.support.jsonio import to_json

    rows = critical_table(args.tip_mass, args.n)
    print(to_json([asdict(row) for row in rows]) if args.json else format_table(rows))
    return 0
