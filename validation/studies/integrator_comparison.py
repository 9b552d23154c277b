"""The paper's fixed-step RK4 against the adaptive Radau integrator on the Fig. 4 scenes."""

from __future__ import annotations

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
