"""Closed-form continuum reference: the clamped-free Euler-Bernoulli beam with a tip mass.

The linear model has no geometric stiffening, so its critical hub rate is where
K - theta'^2 M_m turns singular. In the continuum limit that is the static problem
EI w'''' = theta'^2 rho A w, w(0) = w'(0) = 0, w''(L) = 0, EI w'''(L) = -theta'^2 m_T w(L),
whose smallest eigenvalue theta'^2 equals the square of the first bending frequency of
the non-rotating cantilever with a point tip mass (no rotary inertia, because M_m has no
rotational entries). With w = A(cosh bx - cos bx) + B(sinh bx - sin bx), lam = bL and
mu = m_T/(rho A L), the boundary conditions at L give the frequency equation

    1 + cos(lam) cosh(lam) + mu lam (cos(lam) sinh(lam) - sin(lam) cosh(lam)) = 0,

and omega_1 = lam^2 sqrt(EI/(rho A L^4)) (Blevins, *Formulas for Natural Frequency and Mode
Shape*, 1979, Table 8-1; Laura, Pombo, Susemihl, J. Sound Vib. 37 (1974) 161-168). For
mu = 0, lam = 1.87510 and omega_1 = 3.51602 sqrt(EI/(rho A L^4)). The hub radius does not
enter: it shifts the centrifugal load, not K or M_m.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from models._deprecated import renamed
from models.beam import BeamParameters


def frequency_equation(lam: float, mass_ratio: float) -> float:
    """Left-hand side of the clamped-free tip-mass frequency equation (dimensionless)."""
    return (
        1.0
        + np.cos(lam) * np.cosh(lam)
        + mass_ratio * lam * (np.cos(lam) * np.sinh(lam) - np.sin(lam) * np.cosh(lam))
    )


def first_eigenvalue(mass_ratio: float) -> float:
    """lam_1 = b_1 L of the first bending mode for mu = m_T/(rho A L) >= 0."""
    # f(lam) > 0 near 0 and f(2) < 0 for every mu >= 0, and lam_1 <= 1.8751 < 2.
    return float(brentq(frequency_equation, 1e-3, 2.0, args=(mass_ratio,), xtol=1e-14))


def critical_rate(beam: BeamParameters) -> float:
    """Continuum critical hub rate theta'_cr = omega_1 of the non-rotating beam, rad/s."""
    lam = first_eigenvalue(beam.tip_mass / beam.beam_mass)
    return lam**2 * float(np.sqrt(beam.bending_stiffness / (beam.mass_per_length * beam.length**4)))


#: The former name (before a0cc94b), kept for one release with a FutureWarning.
critical_speed = renamed("models.continuum.critical_speed", critical_rate, "a0cc94b")
