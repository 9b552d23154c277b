"""Exponential Lobatto collocation for a phase of the linear models whose hub rate varies, as a SciPy ``OdeSolver``.

In the eigen-coordinates z = V^-1 y of a fixed matrix A_ref (``models.exact.Decomposition``:
A at the rate the phase ends at), eq. (28) reads z' = Lambda z + g(t, z) with the slowly
varying, non-stiff remainder g = V^-1 [(A(t) - A_ref) y + b(t)]. A step [t_n, t_n + h]
interpolates g at the ``NODES`` Lobatto points c_1 = 0 < ... < c_s = 1 (Lagrange basis l_j)
and integrates the linear part exactly:

    z(t_n + theta h) = exp(theta h Lambda) z_n + sum_j W_j(theta) g_j,
    W_j(theta) = h int_0^theta exp((theta - u) h Lambda) l_j(u) du
               = h sum_m a_jm m! theta^(m+1) phi_(m+1)(theta h Lambda),

(l_j(u) = sum_m a_jm u^m; phi_k the exponential integrator functions), with the stage values
g_j = g(t_n + c_j h, z(t_n + c_j h)) found by fixed-point sweeps from the previous step's
polynomial extrapolated. The stiff axial modes enter only through exp(h Lambda), so the step
follows the rate's variation and the bending modes it excites, not the stiffest spring; the
same formula at any theta is the dense output. Order: ``SAMPLE_ORDER`` = s - 1 measured at the
samples inside a step, up to 2s - 2 at the step ends (measured 4.7 to 8.6 over outputs and scenes).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass
from math import factorial

import numpy as np
from numpy.polynomial.legendre import Legendre
import scipy.sparse as sp
from scipy.integrate import OdeSolver

from models.exact import Decomposition, ModalDense

#: Lobatto points per step s; the order at the samples inside a step, s - 1 (measured 4.7 to
#: 5.0 where the samples fall inside the steps), and at the step ends, 2s - 2.
NODES = 6
SAMPLE_ORDER = NODES - 1
END_ORDER = 2 * NODES - 2
#: Fixed-point sweeps per step at most, and the relative change of the stage values below which
#: the sweeps stop: 1e-10, or ten times the round-off eps cond(V) of the eigen-coordinates.
MAX_SWEEPS = 30
SWEEP_TOLERANCE = 1e-10
#: |x| below which phi_k(x) is summed as its Taylor series (40 terms), above which the
#: recurrence phi_(k+1) = (phi_k - 1/k!) / x is used (it loses at most k!/|x|^k of eps).
_SERIES_RADIUS = 2.0
_SERIES_TERMS = 40


def _lobatto(s: int) -> np.ndarray:
    inner = np.sort(Legendre.basis(s - 1).deriv().roots().real)
    return np.r_[0.0, (inner + 1.0) / 2.0, 1.0]


_NODES = _lobatto(NODES)
#: a[j, m]: l_j(u) = sum_m a[j, m] u^m.
_LAGRANGE = np.linalg.inv(np.vander(_NODES, increasing=True)).T
#: Values at the next step's nodes (1 + c_i) of this step's Lagrange basis: the predictor.
_EXTRAPOLATE = np.array([[np.polyval(_LAGRANGE[j][::-1], 1.0 + c) for j in range(NODES)] for c in _NODES])


@functools.cache
def _series_coefficients(count: int) -> np.ndarray:
    """1 / (j + k)!, (count + 1, terms): row k times the powers x^j is the series of phi_k."""
    return np.array([[1.0 / factorial(j + k) for j in range(_SERIES_TERMS)] for k in range(count + 1)])


def phi_functions(x: np.ndarray, count: int) -> list[np.ndarray]:
    """phi_0(x) = e^x, ..., phi_count(x) for a complex array x (phi_(k+1)(x) = (phi_k(x) - 1/k!) / x)."""
    x = np.asarray(x, dtype=complex)
    small = np.abs(x) < _SERIES_RADIUS
    safe = np.where(small, 1.0, x)
    # the series of every phi_k at once: sum_j x^j / (j + k)!, one product with the powers
    powers = np.cumprod(np.vstack([np.ones(small.sum()), np.repeat(x[small][None], _SERIES_TERMS - 1, axis=0)]),
                        axis=0)
    series = _series_coefficients(count) @ powers
    with np.errstate(over="ignore", invalid="ignore"):
        out = [np.exp(x)]
        direct = out[0]
        for k in range(1, count + 1):
            direct = (direct - 1.0 / factorial(k - 1)) / safe
            value = direct.copy()
            value[small] = series[k]
            out.append(value)
    return out


def weights(lam: np.ndarray, h: float, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """exp(theta h lambda), (k, size), and W_j(theta), (k, s, size), at the fractions theta (k,) of a step h (s)."""
    theta = np.asarray(theta, dtype=float)
    phi = phi_functions(theta[:, None] * h * lam[None, :], NODES)
    # P[m] = m! theta^(m+1) phi_(m+1), then W_j = h sum_m a_jm P[m]
    P = np.stack([factorial(m) * theta[:, None] ** (m + 1) * phi[m + 1] for m in range(NODES)])
    return phi[0], h * np.einsum("jm,mkn->kjn", _LAGRANGE, P)


@dataclass(frozen=True, eq=False)
class LinearRemainder:
    """r(t, y) = sum_k a_k(t) D_k y + sum_l b_l(t) f_l: the part of y' that A_ref leaves out.

    Attributes
    ----------
    matrices : tuple of (size, size) sparse arrays
        D_k, 1/s (or 1/s^2 per rate unit: the coefficients carry the rest).
    loads : tuple of (size,) arrays
        f_l.
    coefficients : callable
        Times t (k,), s -> (len(matrices) + len(loads), k): the a_k(t), then the b_l(t).
    """

    matrices: tuple
    loads: tuple[np.ndarray, ...]
    coefficients: Callable[[np.ndarray], np.ndarray]


class ExponentialCollocation(OdeSolver):
    """Exponential Lobatto collocation of y' = A_ref y + r(t, y) in steps of ``step``.

    Parameters
    ----------
    fun, t0, y0, t_bound : see ``scipy.integrate.OdeSolver`` (``fun`` is kept for the interface).
    decomposition : models.exact.Decomposition
        Of A_ref, 1/s.
    remainder : LinearRemainder
        r(t, y) = (A(t) - A_ref) y + b(t).
    step : float
        h, s; the last step is shortened to end at ``t_bound``.
    """

    def __init__(self, fun, t0, y0, t_bound, decomposition: Decomposition, remainder: LinearRemainder,
                 step: float, vectorized=False, **extraneous):
        super().__init__(fun, t0, y0, t_bound, vectorized, support_complex=False)
        self._decomposition, self.h = decomposition, float(step)
        self._prepare(remainder)
        self._z = decomposition.coordinates(self.y)
        self._stages: np.ndarray | None = None  # g_j of the last step, (size, s)
        self._last_h: float | None = None
        self._cache: dict[tuple[float, bytes], tuple[np.ndarray, np.ndarray]] = {}
        self._previous: tuple[float, float, np.ndarray, np.ndarray] | None = None
        self.nsweeps = 0
        self._tolerance = max(SWEEP_TOLERANCE, 10 * np.finfo(float).eps * decomposition.condition)

    def _prepare(self, remainder: LinearRemainder) -> None:
        """Set up ``_coefficients`` and ``_g`` for ``remainder`` (a subclass with another kind of
        remainder overrides both)."""
        # only the rows the remainder fills are mapped back to eigen-coordinates
        filled = np.zeros(self.y.size, dtype=bool)
        for D in remainder.matrices:
            filled[np.unique(D.nonzero()[0])] = True
        for f in remainder.loads:
            filled |= f != 0
        self._filled = np.flatnonzero(filled)
        # one sparse product per evaluation: the D_k's filled rows stacked, (count filled, size)
        self._count = len(remainder.matrices)
        self._stacked = sp.csr_array(sp.vstack([sp.csr_array(D)[self._filled] for D in remainder.matrices]))
        self._loads = np.stack([f[self._filled] for f in remainder.loads], axis=1)
        self._inverse = self._decomposition.inverse[:, self._filled]
        self._coefficients = remainder.coefficients

    def _weights(self, h: float, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        # rounded: the step starts are sums of steps, so the same fractions differ in the last bits
        key = (h, np.round(theta, 10).tobytes())
        if key not in self._cache:
            self._cache[key] = weights(self._decomposition.lam, h, theta)
        return self._cache[key]

    def _g(self, coefficients: np.ndarray, Z: np.ndarray) -> np.ndarray:
        """g = V^-1 r for the carried coordinates Z (half, k) at k times with the remainder's
        ``coefficients`` there, (count + loads, k)."""
        count = self._count
        Y = (self._decomposition.basis @ Z).real
        products = (self._stacked @ Y).reshape(count, -1, Y.shape[1])
        r = self._loads @ coefficients[count:] + np.einsum("cfk,ck->fk", products, coefficients[:count])
        return self._inverse @ r

    def _step_impl(self):
        t, z = self.t, self._z
        h = min(self.h, self.t_bound - t)
        E, W = self._weights(h, _NODES)
        coefficients = self._coefficients(t + _NODES * h)
        if self._stages is None:
            stages = np.repeat(self._g(coefficients[:, :1], z[:, None]), NODES, axis=1)
        elif h == self._last_h:
            stages = self._stages @ _EXTRAPOLATE.T
            stages[:, 0] = self._stages[:, -1]
        else:
            stages = np.repeat(self._stages[:, -1:], NODES, axis=1)
        inner = np.transpose(W[1:], (2, 0, 1))  # (size, s - 1, s)
        for _ in range(MAX_SWEEPS):
            self.nsweeps += 1
            Z = E[1:].T * z[:, None] + np.einsum("kij,kj->ki", inner, stages)
            new = self._g(coefficients[:, 1:], Z)
            change = float(np.abs(new - stages[:, 1:]).max())
            stages[:, 1:] = new
            if change <= self._tolerance * max(float(np.abs(stages).max()), 1e-300):
                break
        else:
            return False, (f"the collocation's fixed-point sweeps did not settle in {MAX_SWEEPS} sweeps at t = {t:g} s "
                           f"(step {h:g} s too long for the rate's variation)")
        z_new = E[-1] * z + np.einsum("ji,ij->i", W[-1], stages)
        self._previous = (t, h, z, stages.copy())
        self._stages, self._last_h = stages, h
        self.t, self._z = t + h, z_new
        self.y = (self._decomposition.basis @ z_new).real
        return True, None

    def _dense_output_impl(self):
        t_old, h, z, stages = self._previous

        def coordinates(t: np.ndarray) -> np.ndarray:
            E, W = self._weights(h, (np.asarray(t, dtype=float) - t_old) / h)
            return E.T * z[:, None] + np.einsum("kjn,nj->nk", W, stages)

        return ModalDense(t_old, self.t, self._decomposition, coordinates)
