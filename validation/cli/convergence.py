"""``convergence``: peak eta_B against ANCF elements and chain segments (Fig. 4, w_f = 2)."""

from __future__ import annotations

import argparse

from validation.cli.common import add_store_argument, runner

_TITLES = {
    "ancf": "(a) ANCF, peak eta_B against elements",
    "chain": "(b) rigid segment chain, peak eta_B against segments n",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print the tables as JSON")
    add_store_argument(parser)


def run(args: argparse.Namespace) -> int:
    """Print the tables (text or JSON); exit code 1 if a run did not end 'ok'."""
    from validation.studies.convergence import SCENE, convergence_tables
    from validation.support.jsonio import to_json

    tables = convergence_tables(runner(args))
    if args.json:
        print(to_json({name: table.to_dict(orient="records") for name, table in tables.items()}))
    else:
        print(f"scene {SCENE} (SpinUp(2, 15), 30 s, m_T = 0); results through the store")
        formats = {"eta_peak_m": "{:.7f}".format, "rel_diff_to_finest": "{:+.2e}".format,
                   "wall_time_s": "{:.3f}".format}
        for name, table in tables.items():
            print(f"\n{_TITLES[name]}\n{table.to_string(index=False, formatters=formats)}")
    return int(any((table["status"] != "ok").any() for table in tables.values()))
