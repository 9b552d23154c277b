"""The Campbell diagram's files: the figure, the points (CSV, JSON), the Southwell coefficients and the record.

``write_campbell`` writes a ``validation.studies.campbell.CampbellRecord`` as ``CAMPBELL_FILES``:
``campbell.png`` (the diagram), ``campbell.csv`` and ``campbell.json`` (the points: ``model,
rate, mode, frequency, method, error, note, error_of``; rad/s, an unstable mode's frequency
and a missing estimate empty or null),
``southwell.csv`` (``model, mode, southwell, rates``: the rates fitted, those the Southwell fit
computed itself included) and ``campbell_record.json`` (``CampbellRecord.to_json``: the whole
record, with the points at those rates, which ``CampbellRecord.from_json`` reads back).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path

import pandas as pd

from validation.reporting.figures import campbell_diagram, png
from validation.studies.campbell import CampbellRecord, Point, records
from validation.support.jsonio import to_json
from validation.support.outputs import OutputFolder

#: What ``write_campbell`` writes into its folder.
CAMPBELL_FILES = ("campbell.png", "campbell.csv", "campbell.json", "southwell.csv", "campbell_record.json")


def points_frame(points: Sequence[Point]) -> pd.DataFrame:
    """The points as a table: columns model, rate (rad/s), mode, frequency (rad/s, NaN: unstable),
    method, error (rad/s, NaN: no estimate), note and error_of."""
    return pd.DataFrame(records(points)).astype({"frequency": float, "error": float})


def points_json(record: CampbellRecord) -> str:
    """The points as JSON text: a list of ``{model, rate, mode, frequency, method, error, note,
    error_of}`` (frequency null: unstable; error null: no estimate)."""
    return to_json(records(record.points))


def title(record: CampbellRecord) -> str:
    """The diagram's title: the scene, its beam's m_T, n, ANCF elements and omega_s."""
    return (f"Campbell diagram of {record.scene}: m_T = {record.tip_mass:g} kg, n = {record.segments}, "
            f"{record.elements} ANCF elements, omega_s = {record.omega_s:.5g} rad/s")


def write_campbell(out: OutputFolder | str | os.PathLike, record: CampbellRecord, dimensionless: bool = False
                   ) -> list[Path]:
    """Write ``CAMPBELL_FILES`` into ``out``, each atomically; the paths.

    ``out``: an ``OutputFolder`` that has claimed ``CAMPBELL_FILES`` (the command line claims
    before it computes), or a folder, claimed here. ``dimensionless``: the figure in rate /
    omega_s and frequency / omega_s."""
    if not isinstance(out, OutputFolder):
        out = OutputFolder(out)
        out.claim(CAMPBELL_FILES)
    frame = points_frame(record.points)
    figure = campbell_diagram(title(record), frame, record.critical_rates,
                              record.omega_s if dimensionless else None)
    written = [out.write("campbell.png", png(figure)),
               out.write("campbell.csv", frame.to_csv(index=False)),
               out.write("campbell.json", points_json(record) + "\n"),
               out.write("southwell.csv", pd.DataFrame([asdict(fit) for fit in record.southwell]).to_csv(index=False)),
               out.write("campbell_record.json", record.to_json() + "\n")]
    out.finish()
    return written
