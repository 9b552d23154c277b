"""Wall times of a page's runs, kept in a file of their own (``TIMINGS_FILE``).

A wall time changes from build to build while the result does not (a run served from the
store carries the time of the run that computed it; a fresh store computes it again), so the
report and the lesson write it here and nowhere else: their other files are byte-identical
whenever the results are, and this one is listed in the folder's manifest without a digest
(``OutputFolder(volatile=...)``).
"""

from __future__ import annotations

import pandas as pd

from validation.pipeline.summary import SceneResults
from validation.support import provenance as _provenance

#: The file name, beside the page.
TIMINGS_FILE = "timings.csv"
#: Its columns: what was timed (``run``: a scene's model run, ``study``: a study's run, ``page``:
#: the whole build), where the result came from (``computed``, ``store``), the wall time (s)
#: and, on the ``page`` row, the machine that built the page.
COLUMNS = ("part", "scene", "model", "configuration", "source", "wall_time_s", "machine")


def timings_frame(results: list[SceneResults], page_time_s: float,
                  studies: dict[str, pd.DataFrame] | None = None, study_scene: str = "") -> pd.DataFrame:
    """One row per model run of ``results`` (its solve wall time, s, and whether it was computed
    now or served from the store), one per row of each study table in ``studies`` (model ->
    a frame with a ``wall_time_s`` column, its first column the knob counted; of scene
    ``study_scene``), and one for the whole build (``page_time_s``, s, with the machine)."""
    rows = [{"part": "run", "scene": item.scene.name, "model": name, "configuration": run.configuration.label(),
             "source": "store" if run.cached else "computed", "wall_time_s": run.result.wall_time_s}
            for item in results for name, run in item.runs.items()]
    for model, frame in (studies or {}).items():
        knob = frame.columns[0]
        rows += [{"part": "study", "scene": study_scene, "model": model, "configuration": f"{knob}={count}",
                  "wall_time_s": wall} for count, wall in zip(frame[knob], frame["wall_time_s"])]
    machine = _provenance.machine()
    rows.append({"part": "page", "wall_time_s": page_time_s,
                 "machine": f"{machine.platform}, {machine.cpu_count} cores"})
    return pd.DataFrame(rows, columns=list(COLUMNS))
