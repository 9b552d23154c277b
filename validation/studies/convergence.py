"""Peak eta_B of the Exudyn models against ANCF elements and chain segments on Fig. 4, w_f = 2."""

from __future__ import annotations

import numpy as np
import pandas as pd

from validation.pipeline.configuration import Configuration
from validation.pipeline.runner import Runner
from validation.pipeline.scene import Scene, load_scene

#: Scene of the study (SpinUp(2, 15), 30 s, m_T = 0) and the counts compared.
SCENE = "fig4-wf2"
ANCF_ELEMENTS = (2, 4, 8, 16, 32)
CHAIN_SEGMENTS = (10, 20, 40, 80)
STUDY = {
    "ancf": ("elements", ANCF_ELEMENTS),
    "chain": ("segments", CHAIN_SEGMENTS),
}


def convergence_tables(runner: Runner, scene: Scene | None = None) -> dict[str, pd.DataFrame]:
    """Peak |eta_B| (m) per discretisation, its relative difference to the finest, status,
    steps and solve wall time (s): 'ancf' over elements, 'chain' over segments n, on
    ``scene`` (default the bundled ``SCENE``).

    Every run goes through ``runner`` (its store, where its execution says).
    """
    scene = load_scene(SCENE) if scene is None else scene
    configs = [Configuration(model, **{knob: count}) for model, (knob, counts) in STUDY.items() for count in counts]
    results = iter(runner.configurations([(scene, c) for c in configs]))
    tables = {}
    for model, (knob, counts) in STUDY.items():
        runs = [next(results) for _ in counts]
        peaks = np.array([np.abs(r.tip_transverse).max() for r in runs])
        tables[model] = pd.DataFrame({
            knob: list(counts),
            "eta_peak_m": peaks,
            "rel_diff_to_finest": peaks / peaks[-1] - 1.0,
            "status": [r.status for r in runs],
            "steps": [r.steps for r in runs],
            "wall_time_s": [r.wall_time_s for r in runs],
        })
    return tables
