"""Legendre-Gauss-Radau (LGR) collocation tables on the unit element [0, 1].

One finite element of degree ``d`` carries ``d + 1`` state nodes: the element start tau_0 = 0 and
the ``d`` flipped LGR points tau_1 < ... < tau_d = 1, the roots of P_{d-1}(s) - P_d(s) on s in
(-1, 1] (P_n the Legendre polynomials) mapped by tau = (1 + s) / 2.  Sources: Garg, Patterson,
Hager, Rao, Benson, Huntington, "A unified framework for the numerical solution of optimal control
problems using pseudospectral methods", Automatica 46 (2010) 1843-1851, sec. 2.3 (flipped LGR points
include the right end); Betts, "Practical Methods for Optimal Control ... Using Nonlinear
Programming", 2nd ed., SIAM 2010, sec. 4.5 (collocation as implicit Runge-Kutta); the same points are
returned by ``casadi.collocation_points(d, "radau")`` (a test cross-checks).

Tables (all numpy, computed once per degree):

* ``tau``  (d+1,)       state nodes, tau[0] = 0, tau[d] = 1;
* ``D``    (d, d+1)     differentiation matrix, D[j-1, k] = l_k'(tau_j) for the Lagrange basis
                        l_k over ``tau``; the collocation equations of an element of duration T are
                        sum_k D[j-1, k] x_k = T f(x_j, u_j)  for j = 1..d;
* ``B``    (d,)         Radau quadrature weights on [0, 1] at tau_1..tau_d, B_j = int_0^1 lc_j,
                        with lc_j the Lagrange basis over the collocation points only (exact for
                        polynomials of degree 2d - 2);
* ``C``    (d+1, d+1)   power-basis coefficients of l_k (highest power first, numpy.polyval order),
                        used to evaluate the state polynomial between nodes;
* ``Cu``   (d, d)       the same for lc_j (the control rule, see ``transcription``);
* ``Bu``   (d, d)       Bernstein coefficients of the control polynomial from its values at the
                        collocation points: p(tau) = sum_j u_j lc_j(tau) = sum_r b_r B_r(tau),
                        b = Bu u, B_r the degree d - 1 Bernstein basis on [0, 1].  A polynomial lies
                        in the convex hull of its Bernstein coefficients (Farouki, "The Bernstein
                        polynomial basis: a centennial retrospective", Comput. Aided Geom. Des. 29
                        (2012) 379-419, sec. 2), so bounds on b bound p on the whole element.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.polynomial import legendre as npleg
from scipy.special import comb

MIN_DEGREE = 1
MAX_DEGREE = 12


def _lgr_points_flipped(d: int) -> np.ndarray:
    """The d flipped LGR points on (0, 1], last one exactly 1 (Garg et al. 2010, sec. 2.3)."""
    if d == 1:
        return np.array([1.0])
    # Flipped LGR: roots of P_{d-1}(s) - P_d(s) on (-1, 1]; s = 1 is always one of them.
    coef = np.zeros(d + 1)
    coef[d - 1] = 1.0
    coef[d] = -1.0
    s = np.sort(np.real(npleg.legroots(coef)))
    s[-1] = 1.0
    return (1.0 + s) / 2.0


def _lagrange_coefficients(nodes: np.ndarray) -> np.ndarray:
    """Row k: power-basis coefficients (numpy.polyval order) of the Lagrange polynomial l_k."""
    n = len(nodes)
    C = np.zeros((n, n))
    for k in range(n):
        others = np.delete(nodes, k)
        p = np.poly(others) if n > 1 else np.array([1.0])
        C[k] = p / np.polyval(p, nodes[k])
    return C


def _differentiation_matrix(nodes: np.ndarray) -> np.ndarray:
    """D[j, k] = l_k'(x_j) by the barycentric formula (Berrut & Trefethen, SIAM Review 46 (2004)
    501-517, eq. 9.4): off-diagonal (w_k / w_j) / (x_j - x_k), diagonal = minus the row sum, so
    every row sums to zero exactly (derivative of a constant)."""
    n = len(nodes)
    diff = nodes[:, None] - nodes[None, :]
    np.fill_diagonal(diff, 1.0)
    w = 1.0 / np.prod(diff, axis=1)
    D = (w[None, :] / w[:, None]) / diff
    np.fill_diagonal(D, 0.0)
    np.fill_diagonal(D, -D.sum(axis=1))
    return D


@dataclass(frozen=True)
class RadauTables:
    degree: int
    tau: np.ndarray
    D: np.ndarray
    B: np.ndarray
    C: np.ndarray
    Cu: np.ndarray
    Bu: np.ndarray

    def state_basis(self, tau: np.ndarray) -> np.ndarray:
        """Values l_k(tau) of the state basis, shape (len(tau), d+1)."""
        tau = np.atleast_1d(np.asarray(tau, dtype=float))
        return np.stack([np.polyval(c, tau) for c in self.C], axis=1)

    def state_basis_derivative(self, tau: np.ndarray) -> np.ndarray:
        """Values l_k'(tau) (per unit tau), shape (len(tau), d+1)."""
        tau = np.atleast_1d(np.asarray(tau, dtype=float))
        return np.stack([np.polyval(np.polyder(c), tau) for c in self.C], axis=1)

    def control_basis(self, tau: np.ndarray) -> np.ndarray:
        """Values lc_j(tau) of the control basis over tau_1..tau_d, shape (len(tau), d)."""
        tau = np.atleast_1d(np.asarray(tau, dtype=float))
        return np.stack([np.polyval(c, tau) for c in self.Cu], axis=1)


@lru_cache(maxsize=None)
def radau_tables(degree: int) -> RadauTables:
    """Collocation tables for one LGR element of the given degree (1 = implicit Euler)."""
    if not isinstance(degree, (int, np.integer)) or not MIN_DEGREE <= degree <= MAX_DEGREE:
        raise ValueError(
            f"degree = {degree!r} is not allowed: it must be an integer in [{MIN_DEGREE}, {MAX_DEGREE}]"
        )
    d = int(degree)
    colloc = _lgr_points_flipped(d)
    tau = np.concatenate([[0.0], colloc])
    C = _lagrange_coefficients(tau)
    D = _differentiation_matrix(tau)[1:, :]
    Cu = _lagrange_coefficients(colloc)
    B = np.array([np.polyval(np.polyint(Cu[j]), 1.0) - np.polyval(np.polyint(Cu[j]), 0.0) for j in range(d)])
    Bu = np.linalg.inv(_bernstein_basis(d - 1, colloc))
    for arr in (tau, D, B, C, Cu, Bu):
        arr.setflags(write=False)
    return RadauTables(degree=d, tau=tau, D=D, B=B, C=C, Cu=Cu, Bu=Bu)


def _bernstein_basis(n: int, tau: np.ndarray) -> np.ndarray:
    """A[k, r] = B_r^n(tau_k) = C(n, r) tau_k^r (1 - tau_k)^(n - r)."""
    r = np.arange(n + 1)
    return comb(n, r)[None, :] * tau[:, None] ** r[None, :] * (1.0 - tau[:, None]) ** (n - r)[None, :]
