"""Exact propagation of a constant-rate phase y' = A y + b of the linear models, as a SciPy ``OdeSolver``.

At a constant hub rate eq. (28) is linear and time-invariant. With the eigen-decomposition
A = V diag(lambda) V^-1 its solution from y(t0) = y0 is, for tau = t - t0,

    y(t0 + tau) = V [exp(lambda tau) c + tau phi1(lambda tau) g],  c = V^-1 y0,  g = V^-1 b,

phi1(x) = (e^x - 1) / x (phi1(0) = 1): exact at any tau, so the cost of a phase is one
decomposition plus the output samples, whatever the stiffness or the length of the phase, and
the constant centrifugal load needs no steady solution (A may be singular, as at theta'_cr).
Its round-off grows with the condition number of V; past ``COND_LIMIT`` (eigenvectors that
nearly coincide, as near theta'_cr where two eigenvalues meet at 0) the phase is not
propagated this way (``Decomposition.usable``) and the caller integrates it instead.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import scipy.linalg as sl
from scipy.integrate import DenseOutput, OdeSolver

#: Largest (1-norm) condition number of V accepted: the propagated state carries an error of
#: about eps cond(V) of its scale (on the paper's beam, n = 20: cond(V) about 4e5).
COND_LIMIT = 1e7
#: Smallest block of samples whose exponentials ``exponentials`` factors (below it, direct).
_FACTORED_WIDTH = 8
#: Samples evaluated at once (bounds the memory of a long phase to a few MB per state entry).
BLOCK = 2048


class Decomposition:
    """A = V diag(lambda) V^-1 of a real first-order matrix A (1/s), shared by the phases that use it.

    With ``scale`` (s_k > 0, the units of y_k), A is decomposed in the coordinates y_k / s_k and
    ``condition`` is that of their eigenvectors, which bounds the round-off relative to the
    scaled state.

    A real state y has conjugate coordinates on conjugate eigenvalues, so only the half with
    Im lambda >= 0 is carried (``lam``): y = Re(``basis`` z) with the columns of a conjugate
    pair doubled; every product costs half.
    """

    def __init__(self, matrix: np.ndarray, scale: np.ndarray | None = None) -> None:
        # in the coordinates y / scale: A of a mechanical system in energy-like coordinates is
        # near normal, so its eigenvectors are far better conditioned than in SI units
        matrix = np.array(matrix, dtype=float)
        if scale is not None:
            matrix *= scale[None, :] / scale[:, None]
        lam, V = sl.eig(matrix, overwrite_a=True, check_finite=False)
        inverse = np.linalg.inv(V)
        # the 1-norm condition number: the inverse is at hand, an SVD would cost as much again
        self.condition = float(np.abs(V).sum(axis=0).max() * np.abs(inverse).sum(axis=0).max())
        if scale is not None:
            V, inverse = scale[:, None] * V, inverse / scale[None, :]
        # LAPACK returns a real matrix's complex eigenvalues in exactly conjugate pairs
        half = np.flatnonzero(lam.imag >= 0)
        self.lam = lam[half]
        self.basis = V[:, half] * np.where(lam.imag[half] > 0, 2.0, 1.0)
        self.inverse = inverse[half]

    @property
    def usable(self) -> bool:
        """The eigenvectors are conditioned well enough (``COND_LIMIT``) to propagate with."""
        return self.condition <= COND_LIMIT

    def coordinates(self, y: np.ndarray) -> np.ndarray:
        """The carried coordinates z of a real state y (or of a (size, k) block)."""
        return self.inverse @ y


def states(decomposition: Decomposition, coordinates: Callable[[np.ndarray], np.ndarray], t) -> np.ndarray:
    """(size, k) states Re(basis z(t)) at the times t (s) from ``coordinates`` z(t); (size,) at a scalar t."""
    with np.errstate(over="ignore", invalid="ignore"):
        y = (decomposition.basis @ coordinates(np.atleast_1d(t))).real
    return y[:, 0] if np.ndim(t) == 0 else y


class ModalDense(DenseOutput):
    """A dense output evaluated in eigen-coordinates: states, or linear outputs without the states.

    ``outputs(mapped, t)``, where given, is Re(mapped z(t)), (m, k), for ``mapped`` = rows V
    (m, half) without forming z(t) (``_Modal.outputs``); else z(t) is formed block by block.
    """

    def __init__(self, t_old: float, t: float, decomposition: Decomposition,
                 coordinates: Callable[[np.ndarray], np.ndarray],
                 outputs: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None) -> None:
        super().__init__(t_old, t)
        self._decomposition, self._coordinates, self._outputs = decomposition, coordinates, outputs

    def _call_impl(self, t):
        return states(self._decomposition, self._coordinates, t)

    def project(self, t: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """(k, m) values of the linear outputs ``rows`` (m, size) @ y at the times t (s)."""
        mapped = rows @ self._decomposition.basis
        t = np.atleast_1d(t)
        with np.errstate(over="ignore", invalid="ignore"):
            if self._outputs is not None:
                return self._outputs(mapped, t).T
            blocks = [(mapped @ self._coordinates(t[i: i + BLOCK])).real.T for i in range(0, t.size, BLOCK)]
        return np.vstack(blocks) if blocks else np.empty((0, rows.shape[0]))


def _uniform_blocks(tau: np.ndarray) -> tuple[float, int, int] | None:
    """(spacing, width w, blocks) where tau (k,) is equally spaced to round-off (as output samples
    are) and long enough to split into blocks of w = sqrt(k) samples, else None."""
    k = tau.size
    width = math.isqrt(k)
    if width < _FACTORED_WIDTH:
        return None
    spacing = (tau[-1] - tau[0]) / (k - 1)
    if np.abs(tau - (tau[0] + spacing * np.arange(k))).max() > 8 * np.finfo(float).eps * np.abs(tau).max():
        return None
    return spacing, width, -(-k // width)


def _factors(lam: np.ndarray, tau0: float, spacing: float, width: int, blocks: int) -> tuple[np.ndarray, np.ndarray]:
    """exp(lambda T_b), (m, blocks), and exp(lambda j dt), (m, w): their products are
    exp(lambda tau) at tau = T_b + j dt, each within a few eps of the direct value."""
    outer = np.exp(lam[:, None] * (tau0 + spacing * width * np.arange(blocks)))
    inner = np.exp(lam[:, None] * (spacing * np.arange(width)))
    return outer, inner


def exponentials(lam: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """exp(lambda tau), (m, k), for eigenvalues lambda (m,) and times tau (k,), s: on an equally
    spaced tau by blocks (``_factors``), 2 sqrt(k) exponentials per eigenvalue instead of k."""
    grid = _uniform_blocks(tau)
    if grid is None:
        return np.exp(lam[:, None] * tau)
    outer, inner = _factors(lam, tau[0], *grid)
    return (outer[:, :, None] * inner[:, None, :]).reshape(lam.size, -1)[:, :tau.size]


class _Modal:
    """The phase in eigen-coordinates: c = V^-1 y0, g = V^-1 b, from t0.

    z(tau) = e^x c + (e^x - 1) g / lambda, x = lambda tau, is written e^x (c + s) - s with
    s = g / lambda (0 where lambda = 0); where e^x - 1 would cancel (|x| < 0.5, and lambda = 0,
    where the forced part is tau g) the entries are corrected with expm1 (``_near``).
    """

    def __init__(self, decomposition: Decomposition, load: np.ndarray, t0: float, y0: np.ndarray) -> None:
        self.lam = decomposition.lam
        self.c = decomposition.coordinates(y0)
        self.g = decomposition.coordinates(load)
        self.t0 = t0
        zero = self.lam == 0
        self.s = np.where(zero, 0.0, self.g) / np.where(zero, 1.0, self.lam)

    def _near(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(modes, samples, correction) of the entries with |lambda tau| < 0.5: the exact z minus e^x (c + s) - s."""
        rows, cols = np.nonzero(np.abs(self.lam)[:, None] * tau < 0.5)
        lam, t = self.lam[rows], tau[cols]
        x = lam * t
        forced = np.where(x == 0, t, np.expm1(x) / np.where(x == 0, 1.0, lam))
        return rows, cols, forced * self.g[rows] - np.expm1(x) * self.s[rows]

    def coordinates(self, t: np.ndarray) -> np.ndarray:
        """(half, k) eigen-coordinates at the times t (s), k = t.size."""
        tau = np.asarray(t, dtype=float).reshape(-1) - self.t0
        with np.errstate(over="ignore", invalid="ignore"):
            out = exponentials(self.lam, tau) * (self.c + self.s)[:, None] - self.s[:, None]
            rows, cols, correction = self._near(tau)
            out[rows, cols] += correction
        return out

    def outputs(self, mapped: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Re(mapped z(t)), (m, k), for ``mapped`` (m, half): on an equally spaced t by the
        factors of ``_factors``, m (half) k products and no (half, k) array."""
        tau = np.asarray(t, dtype=float).reshape(-1) - self.t0
        grid = _uniform_blocks(tau)
        weighted = mapped * (self.c + self.s)
        with np.errstate(over="ignore", invalid="ignore"):
            if grid is None:
                values = weighted @ np.exp(self.lam[:, None] * tau)
            else:
                outer, inner = _factors(self.lam, tau[0], *grid)
                # sum_m a_rm outer_mb inner_mj, as (r, b, m) @ (m, w)
                values = ((weighted[:, None, :] * outer.T[None]) @ inner).reshape(mapped.shape[0], -1)[:, :tau.size]
            values = values - (mapped @ self.s)[:, None]
            rows, cols, correction = self._near(tau)
            if rows.size:
                np.add.at(values, (slice(None), cols), mapped[:, rows] * correction)
        return values.real


class ExactLTI(OdeSolver):
    """The exact solution of y' = A y + b over [t0, t_bound], in steps of at most ``max_step``.

    Parameters
    ----------
    fun, t0, y0, t_bound : see ``scipy.integrate.OdeSolver`` (``fun`` is y' = A y + b itself,
        kept for the interface: it is never called).
    decomposition : Decomposition
        Of A, 1/s.
    load : ndarray, (size,)
        b, in the units of y per second.
    max_step : float
        Longest step, s (inf: the phase in one step; its dense output is exact anywhere).
    """

    def __init__(self, fun, t0, y0, t_bound, decomposition: Decomposition, load: np.ndarray,
                 max_step: float = np.inf, vectorized=False, **extraneous):
        super().__init__(fun, t0, y0, t_bound, vectorized, support_complex=False)
        self._decomposition = decomposition
        self._modal = _Modal(decomposition, np.asarray(load, dtype=float), t0, self.y)
        self.max_step = max_step

    def _step_impl(self):
        self.t = min(self.t + self.max_step, self.t_bound)
        self.y = states(self._decomposition, self._modal.coordinates, self.t)
        return True, None

    def _dense_output_impl(self):
        return ModalDense(self.t_old, self.t, self._decomposition, self._modal.coordinates, self._modal.outputs)
