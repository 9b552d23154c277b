"""Exact propagation of a constant-rate phase y' = A y + b of the linear models, as a SciPy ``OdeSolver``.

At a constant hub rate eq. (28) is linear and time-invariant. With the eigen-decomposition
A = V diag(lambda) V^-1 its solution from y(t0) = y0 is, for tau = t - t0,

    y(t0 + tau) = V [exp(lambda tau) c + tau phi1(lambda tau) g],  c = V^-1 y0,  g = V^-1 b,

phi1(x) = (e^x - 1) / x (phi1(0) = 1): exact at any tau, so the cost of a phase is one
decomposition plus the output samples, whatever the stiffness or the length of the phase, and
the constant centrifugal load needs no steady solution (A may be singular, as at theta'_cr).
Its round-off grows with the condition number of V; past ``COND_LIMIT`` (eigenvectors that
nearly coincide, as near theta'_cr where two eigenvalues meet at 0) the phase is not
propagated this way (``ExactLTI.usable``) and the caller integrates it instead.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sl
from scipy.integrate import DenseOutput, OdeSolver

#: Largest condition number of V accepted: the propagated state carries an error of about
#: eps cond(V) of its scale (measured 3e-11 of the peak at cond(V) = 6.5e4, docs/design.md).
COND_LIMIT = 1e7
#: Samples evaluated at once (bounds the memory of a long phase to a few MB per state entry).
BLOCK = 2048


class _Modal:
    """The phase in eigen-coordinates: lambda, V, c = V^-1 y0, g = V^-1 b, from t0."""

    def __init__(self, matrix: np.ndarray, load: np.ndarray, t0: float, y0: np.ndarray) -> None:
        self.lam, self.V = sl.eig(matrix)
        self.condition = float(np.linalg.cond(self.V))
        solve = sl.lu_factor(self.V)
        self.c = sl.lu_solve(solve, y0.astype(complex))
        self.g = sl.lu_solve(solve, load.astype(complex))
        self.t0 = t0

    def coordinates(self, t: np.ndarray) -> np.ndarray:
        """(size, k) eigen-coordinates at the times t (s), k = t.size."""
        tau = np.asarray(t, dtype=float).reshape(1, -1) - self.t0
        x = self.lam[:, None] * tau
        with np.errstate(over="ignore", invalid="ignore"):
            grow = np.exp(x)
            # tau phi1(lambda tau) = expm1(x) / lambda, = tau where lambda = 0
            forced = np.where(x == 0, tau, np.expm1(x) / np.where(self.lam == 0, 1.0, self.lam)[:, None])
            return grow * self.c[:, None] + forced * self.g[:, None]

    def project(self, t: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """(k, m) values of the linear outputs ``rows`` (m, size) at the times t (s)."""
        mapped = rows @ self.V
        t = np.atleast_1d(t)
        blocks = [(mapped @ self.coordinates(t[i: i + BLOCK])).real.T for i in range(0, t.size, BLOCK)]
        return np.vstack(blocks) if blocks else np.empty((0, rows.shape[0]))

    def state(self, t: np.ndarray) -> np.ndarray:
        """(size, k) states at the times t (s), or (size,) at a scalar t."""
        with np.errstate(over="ignore", invalid="ignore"):
            y = (self.V @ self.coordinates(np.atleast_1d(t))).real
        return y[:, 0] if np.ndim(t) == 0 else y


class ExactDense(DenseOutput):
    """The exact solution over one step; ``project`` gives linear outputs without the states."""

    def __init__(self, t_old: float, t: float, modal: _Modal) -> None:
        super().__init__(t_old, t)
        self._modal = modal

    def _call_impl(self, t):
        return self._modal.state(t)

    def project(self, t: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """(k, m) values of the outputs ``rows`` @ y at the times t (s)."""
        return self._modal.project(t, rows)


class ExactLTI(OdeSolver):
    """The exact solution of y' = A y + b over [t0, t_bound], in steps of at most ``max_step``.

    Parameters
    ----------
    fun, t0, y0, t_bound : see ``scipy.integrate.OdeSolver`` (``fun`` is y' = A y + b itself,
        kept for the interface: it is never called).
    matrix : ndarray, (size, size)
        A, 1/s.
    load : ndarray, (size,)
        b, in the units of y per second.
    max_step : float
        Longest step, s (inf: the phase in one step; its dense output is exact anywhere).
    """

    def __init__(self, fun, t0, y0, t_bound, matrix: np.ndarray, load: np.ndarray, max_step: float = np.inf,
                 vectorized=False, **extraneous):
        super().__init__(fun, t0, y0, t_bound, vectorized, support_complex=False)
        self._modal = _Modal(np.asarray(matrix, dtype=float), np.asarray(load, dtype=float), t0, self.y)
        self.max_step = max_step

    @property
    def usable(self) -> bool:
        """The eigenvectors are conditioned well enough (``COND_LIMIT``) for an exact propagation."""
        return self._modal.condition <= COND_LIMIT

    @property
    def condition(self) -> float:
        """cond(V) of the decomposition."""
        return self._modal.condition

    def _step_impl(self):
        self.t = min(self.t + self.max_step, self.t_bound)
        self.y = self._modal.state(self.t)
        return True, None

    def _dense_output_impl(self):
        return ExactDense(self.t_old, self.t, self._modal)
