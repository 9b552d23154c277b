"""Models of the rotating cantilever beam, all built from one segment data source.

``BeamParameters`` (beam.py) and n -> ``segment_data`` (segments.py) -> models; hub motions in
hub.py (and hub_table.py), a torque-driven hub in hub_torque.py; every model returns ``SimulationResult`` (result.py). ``simulate`` is the one entry
point and the one place its options are documented.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from models.beam import BeamParameters
from models.hub import ConstantRate, HubProfile, Phase, Phases, Slew, SpinUp
from models.hub_table import TableProfile
from models.hub_torque import TorqueHub
from models.result import SimulationResult
from models.segments import SegmentData, segment_data

#: Model name -> module with ``simulate`` and ``OPTIONS``.
MODEL_MODULES = {
    "rsm": "models.rsm_linear",
    "rsm-stiffened": "models.rsm_stiffened",
    "chain": "models.exudyn_chain",
    "ancf": "models.exudyn_ancf",
    "beam2d": "models.exudyn_beam2d",
    "ffrf": "models.exudyn_ffrf",
    "ffrf-stiffened": "models.ffrf_stiffened",
}
#: The models written by hand in the rotating frame (rsm_linear.py): eq. (28) with the terms
#: each keeps, its integrators and reduced basis; the others are Exudyn's, nonlinear.
LINEAR_MODELS = ("rsm", "rsm-stiffened")
#: The floating frame of reference in Exudyn (exudyn_ffrf.py): linear modes, with and without
#: the geometric stiffness.
FFRF_MODELS = ("ffrf", "ffrf-stiffened")


def model_options(name: str) -> tuple[str, ...]:
    """The option names ``simulate`` takes for model ``name``."""
    _check_name(name)
    return importlib.import_module(MODEL_MODULES[name]).OPTIONS


def default_terms(name: str) -> frozenset[str]:
    """The terms of eq. (28) the linear model ``name`` (``LINEAR_MODELS``) keeps by default."""
    if name not in LINEAR_MODELS:
        raise ValueError(f"default_terms.name = {name!r}: must be one of {', '.join(LINEAR_MODELS)}")
    return importlib.import_module(MODEL_MODULES[name]).DEFAULT_TERMS


def simulate(name: str, beam: BeamParameters, hub: HubProfile, end_time: float, output_step: float | None = None,
             **options) -> SimulationResult:
    """Run model ``name`` on ``hub`` for ``end_time`` s, from rest in the rotating frame (or at the
    relative equilibrium with ``initial_state="steady"``).

    Parameters
    ----------
    name : str
        A key of ``MODEL_MODULES`` (each module says what its model is); Exudyn is imported
        only for the Exudyn models (all but ``rsm`` and ``rsm-stiffened``).
    beam : BeamParameters
        Beam, hub radius r and tip mass m_T (the physics; the discretisation is an option).
    hub : HubProfile or TorqueHub
        Prescribed theta(t) (``SpinUp``, eq. 45, up or down; ``ConstantRate``, ``Slew``, ``Phases``,
        ``TableProfile``), or a hub of inertia J_hub driven by a torque (``TorqueHub``: theta an
        unknown; not in the floating frame; the linear models as docs/free-hub.md says).
    end_time, output_step : float
        Simulated time and output interval, s (0 < output_step <= end_time); None: from the physics.
    **options
        Flat keywords, as ``scipy.integrate.solve_ivp`` takes them; an unknown one is a
        ValueError, one the chosen method does not use is warned about.

        Discretisation:

        * ``segments`` (``rsm``, ``rsm-stiffened``, ``chain``): n of eq. (2), an integer >= 1, default
          20: n + 1 rigid segments, segment 0 on the hub (``segments.segment_data``);
        * ``elements``: ``ancf``'s, default 8; ``beam2d``'s (``run_options``), of ``element_order``
          1 or 2 (default 2); the floating frame's mesh (``ffrf_basis.DEFAULT_ELEMENTS``);
        * ``modes`` (floating frame): clamped bending modes, default ``scales.ffrf_modes``;
        * ``step`` (the Exudyn models): time step h, s (default ``models.scales.exudyn_step``).

        Every model:

        * ``divergence_threshold`` (m, default L): bound on |eta_B| and |xi_B - xi_B(0)|; beyond
          it the run stops with status ``diverged``;
        * ``initial_state``: ``"rest"`` (default; the undeformed beam at rest in the rotating
          frame) or ``"steady"`` (the relative equilibrium at theta'(0): the straight beam
          stretched by its centrifugal load, at rest in the rotating frame; with a ``SpinUp``
          from w_0 close to w_f, a small free vibration at constant rate follows the ramp);
        * ``shape_points``: None (default) or K >= 2: also return the centre line
          ``SimulationResult.shape`` at K equally spaced material points from A to B;
        * ``max_steps``: None (default) or an integer >= 1, a step budget: past that many steps
          (Radau and RK4: steps taken; the Exudyn models: step attempts, each a Newton solve)
          the run ends ``failed`` (``solver_stats["max_steps_reached"]``): a bounded time.

        ``rsm`` and ``rsm-stiffened``:

        * ``method``: ``"exact"`` (default without ``modes``: constant-rate phases exact,
          models/exact.py, ramps collocated; on a ``TorqueHub`` every phase of the coupled
          equations collocated, models/rsm_free_hub.py), ``"radau"`` (adaptive Radau IIA, exact
          sparse Jacobian) or ``"rk4"`` (the paper's fixed-step RK4; not on a ``TorqueHub``);
        * ``rtol``: Radau's relative tolerance, 1e-13 < rtol < 1, default 1e-7;
        * ``step``: the exponential collocation's step in a ramp (``exact``), s > 0; default
          ``scales.collocation_step`` (a whole multiple of the output step);
        * ``rk4_safety``: RK4 step as a fraction of its stability limit, default 0.9;
        * ``modes``: None (full model, 3n coordinates) or m in 1..3n, the reduced basis of
          rsm_reduced.py (m clamped modes plus quasi-static corrections; by ``radau``, the
          default with ``modes``, or ``rk4``);
        * ``terms``: the terms of eq. (28) kept, a list out of ``"softening"`` (-theta'^2 M_m v),
          ``"coriolis"`` (2 theta' G v'), ``"stiffening"`` (K_G v) and
          ``"hub_acceleration"`` (theta'' (f_a - G v)); default the model's own set: ``rsm``
          all but the stiffening, ``rsm-stiffened`` all four (rsm_matrices.TERMS).

        The Exudyn models (generalized-alpha, see exudyn_common.py):

        * ``spectral_radius``: rho_inf in [0, 1), default 0.7; ``newton_tolerance``: absolute Newton
          residual tolerance, N (default: from the centrifugal load and the stiffest spring's round-off);
        * ``adaptive_step``: halve the step after a failed Newton solve (default True);
        * ``damping``, ``energy_recorder`` (chain, ancf, beam2d): stiffness-proportional damping time
          beta, s (default 0); an ``exudyn_energy.EnergyRecorder`` to fill (diagnostics).

    Returns
    -------
    SimulationResult
        eta_B and xi_B - xi_B(0) (m) of the free end B in the rotating frame, the hub's angle
        and rate, status (``ok``, ``diverged``, ``failed``), cost and solver statistics (a
        torque-driven run's angular-momentum and energy balances, ``hub_torque.balances``).
    """
    options = _legacy_options(name, beam) | options
    return _model_module(name, options).simulate(beam, hub, end_time, output_step, **options)


def _legacy_options(name: str, beam: BeamParameters) -> dict:
    """The deprecated ``BeamParameters(segments=..., elements=...)`` that model ``name`` takes
    (kept for one release: a beam built with them is simulated as before)."""
    if not beam.legacy_options:
        return {}
    allowed = model_options(name)
    return {option: value for option, value in beam.legacy_options.items() if option in allowed}


def _model_module(name: str, options: dict) -> ModuleType:
    """The module of model ``name``, once ``options`` are known to be among its ``OPTIONS``."""
    allowed = model_options(name)
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        raise ValueError(
            f"simulate({name!r}): unknown option {unknown[0]!r}; {name} takes: {', '.join(allowed)}"
        )
    return importlib.import_module(MODEL_MODULES[name])


def _check_name(name: str) -> None:
    if name not in MODEL_MODULES:
        raise ValueError(f"simulate.name = {name!r}: must be one of {', '.join(MODEL_MODULES)}")


__all__ = [
    "BeamParameters",
    "ConstantRate",
    "HubProfile",
    "Phase",
    "Phases",
    "Slew",
    "TableProfile",
    "TorqueHub",
    "FFRF_MODELS",
    "LINEAR_MODELS",
    "MODEL_MODULES",
    "SegmentData",
    "SimulationResult",
    "SpinUp",
    "default_terms",
    "model_options",
    "segment_data",
    "simulate",
]
