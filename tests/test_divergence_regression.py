"""Divergence as a regression: on every bundled scene the linear model ends ``diverged``
exactly when w_f exceeds the scene's theta'_cr, and the nonlinear models end ``ok``.

Every run is a cold one (an empty store per test) over the scene's full end time: no
shortened runs, so the nonlinear models are shown to stay bounded through the whole
steady phase above theta'_cr, where the linear model has already diverged.
"""

from __future__ import annotations

import numpy as np
import pytest

from models import rsm_linear
from validation import load_scene, run_scene
from validation.pipeline.scene import bundled_names
from validation.pipeline.summary import crosses_critical_at

#: The paper's divergent cases: Fig. 4 w_f = 4, Fig. 6 w_f = 2.7, Fig. 7 w_f = 2 rad/s, and the
#: three non-paper beams, all spun past their theta'_cr.
DIVERGED = {"fig4-wf4", "fig6-wf2.7", "fig7-wf2", "aluminium-strip-fast", "steel-strip", "stocky-aluminium"}
#: Largest |eta_B| / L of the nonlinear models: a few tenths of a metre on the paper's 8 m beam;
#: the non-paper beams are spun up harder.
BOUNDED = {"aluminium-strip-fast": 0.2, "steel-strip": 0.2}
#: The prescribed hubs (a torque-driven hub's rate is the models' own: tests/test_free_hub.py).
SCENES = [name for name in bundled_names() if not load_scene(name).hub.torque_driven]


def test_the_bundled_scenes_include_the_seven_of_the_paper():
    paper = [name for name in SCENES if load_scene(name).description.startswith("Paper Fig.")]
    assert len(paper) == 7 and DIVERGED & set(paper) == {"fig4-wf4", "fig6-wf2.7", "fig7-wf2"}


@pytest.mark.slow  # full end times, cold stores (module docstring)
@pytest.mark.parametrize("name", SCENES)
def test_linear_model_diverges_exactly_above_critical(name, tmp_path):
    scene = load_scene(name)
    critical = rsm_linear.critical_rate(scene.beam, scene.discretisation.segment_count)
    above = scene.hub.motion().max_rate > critical
    assert above == (name in DIVERGED), f"max rate {scene.hub.motion().max_rate}, theta'_cr = {critical:.4f} rad/s"

    result = run_scene(scene, ["rsm"], store=tmp_path)["rsm"]
    if above:
        assert result.status == "diverged", result.message
        crossing = crosses_critical_at(scene.hub.motion(), critical, scene.run.end_time)
        # The growth starts once the hub rate passes theta'_cr, and reaches the bound L
        # within the run.
        assert crossing < result.diverged_at < scene.run.end_time
        assert np.abs(result.tip_transverse).max() > 0.5 * scene.beam.length
    else:
        assert result.status == "ok", result.message
        assert result.diverged_at is None
        assert result.time[-1] == pytest.approx(scene.run.end_time)
        assert np.abs(result.tip_transverse).max() < 0.1 * scene.beam.length


@pytest.mark.slow
@pytest.mark.parametrize("model", ["chain", "ancf"])
@pytest.mark.parametrize("name", SCENES)
def test_nonlinear_models_stay_bounded(name, model, tmp_path):
    scene = load_scene(name)
    result = run_scene(scene, [model], store=tmp_path)[model]
    assert result.status == "ok", result.message
    assert result.diverged_at is None
    assert result.time[-1] == pytest.approx(scene.run.end_time)  # the full run, not shortened
    # Geometric stiffening keeps the tip within a few tenths of a metre (L = 8 m).
    assert np.abs(result.tip_transverse).max() < BOUNDED.get(name, 0.1) * scene.beam.length
