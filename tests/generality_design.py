"""The generality design of issue 9: a fixed, seeded set of beams far from the paper's one.

Latin hypercube (seeded) over three decades each of length L (0.1 - 100 m), first bending
frequency f_1 (0.1 - 100 Hz) and tip-mass ratio m_T / (rho A L) (1e-3 - 1), with the
slenderness L / k (k the radius of gyration, 150 - 1000), hub radius r / L (0 - 0.2) and
density (1000 - 8000 kg/m^3) drawn beside them; a square cross-section, and E chosen so
that the beam has its f_1. Each beam is spun up below (0.6 theta'_cr) and past
(1.5 theta'_cr) its critical rate, ramp 3 T_1, run 4 T_1 (T_1 = 1 / f_1).
"""

from __future__ import annotations

import math

import numpy as np

from models import BeamParameters, continuum
from validation.pipeline.scene import HubSpec, RunSpec, Scene

SEED = 2026
BEAMS = 12
RATES = {"below": 0.6, "past": 1.5}


def _latin_hypercube(rng: np.random.Generator, count: int, dimensions: int) -> np.ndarray:
    """``count`` points in [0, 1)^dimensions, one per stratum in every dimension."""
    strata = np.stack([rng.permutation(count) for _ in range(dimensions)], axis=1)
    return (strata + rng.random((count, dimensions))) / count


def beams() -> list[tuple[str, BeamParameters]]:
    """The design's beams, named ``b00`` ... in design order."""
    rng = np.random.default_rng(SEED)
    u = _latin_hypercube(rng, BEAMS, 6)
    out = []
    for k, (a, b, c, d, e, f) in enumerate(u):
        length = 10 ** (-1 + 3 * a)
        frequency = 10 ** (-1 + 3 * b)  # Hz
        mass_ratio = 10 ** (-3 + 3 * c)
        slenderness = 10 ** (math.log10(150) + (math.log10(1000) - math.log10(150)) * d)
        hub_ratio = 0.2 * e
        density = 1000 * 8 ** f
        side = math.sqrt(12) * length / slenderness
        area, second_moment = side**2, side**4 / 12
        lam = continuum.first_eigenvalue(mass_ratio)
        omega = 2 * math.pi * frequency
        youngs = (omega / lam**2) ** 2 * density * area * length**4 / second_moment
        beam = BeamParameters(length=length, density=density, area=area, youngs_modulus=youngs,
                              second_moment=second_moment, hub_radius=hub_ratio * length,
                              tip_mass=mass_ratio * density * area * length)
        out.append((f"b{k:02d}", beam))
    return out


def scenes(models=("chain", "ancf")) -> list[Scene]:
    """Every beam of the design spun up below and past its theta'_cr, at default settings."""
    out = []
    for name, beam in beams():
        critical = continuum.critical_rate(beam)
        period = 2 * math.pi / critical
        for label, factor in RATES.items():
            out.append(Scene(
                name=f"{name}-{label}",
                beam=beam,
                hub=HubSpec("spin-up", factor * critical, 3 * period),
                run=RunSpec(end_time=4 * period, models=tuple(models)),
            ))
    return out
