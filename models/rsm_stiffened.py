"""The first-order linear rigid segment model: the paper's eq. (28) plus the geometric stiffness of the centrifugal force.

Same segment data (segments.py), matrices (rsm_matrices.py), integrators, reduced basis
(``modes``) and options as the paper's model ``rsm`` (rsm_linear.py); it keeps one term
more, K_G v, where K_G = theta'^2 sum_i n_i H_i is the steady axial force N_i of
each joint times the Hessian of its second-order axial displacement (derivation and
equation numbers S1-S10: docs/stiffened-model.md). It is the consistent linearisation of
the rigid segment chain (exudyn_chain.py) about its steady state: the tension of the
spinning beam stiffens its bending, so the model has no critical rate (S10) and stays
bounded where the paper's model diverges.
"""

from __future__ import annotations

import numpy as np

from models import rsm_linear
from models.beam import BeamParameters
from models.hub import HubProfile
from models.result import SimulationResult
from models.rsm_matrices import TERMS

#: Every term of eq. (28): softening, Coriolis, stiffening and hub acceleration.
DEFAULT_TERMS = frozenset(TERMS)
#: Options of ``simulate`` (documented on ``models.simulate``): those of ``rsm``.
OPTIONS = rsm_linear.OPTIONS


def simulate(beam: BeamParameters, hub: HubProfile, end_time: float, output_step: float | None = None,
             **options) -> SimulationResult:
    """Integrate the first-order model from t = 0 in the rotating frame; the response of B
    (model ``rsm-stiffened``). Options as documented on ``models.simulate``."""
    return rsm_linear.simulate_linear("rsm-stiffened", DEFAULT_TERMS, beam, hub, end_time, output_step, **options)


def frequencies(beam: BeamParameters, segments: int, rate: float, count: int = 3, *, terms=None) -> np.ndarray:
    """``rsm_linear.frequencies`` with this model's terms (default all four), rad/s."""
    return rsm_linear.frequencies(beam, segments, rate, count, terms=DEFAULT_TERMS if terms is None else terms)
