"""Generalised polynomial chaos on standard variables (seed paper section 2.3).

Every uncertain input is a *standard* random variable xi of the Askey scheme
(seed Table 2) mapped to its physical value inside the model wrapper
(docs/FACTS.md s. 5: chaospy's moment and Sobol routines go wrong, silently, for
distributions in physical units at order >= 3):

=========  ==================  =====================  ==============================
name       standard variable   orthonormal basis      physical value
=========  ==================  =====================  ==============================
normal     N(0, 1)             Hermite                mu (1 + cov xi)
uniform    U(-1, 1)            Legendre               mu (1 + sqrt(3) cov xi)
gamma      Gamma(k, 1)         Laguerre               mu (1 + cov (xi - k) / sqrt(k))
beta       Beta(a, b) on [0,1] Jacobi                 mu (1 + cov (xi - m) / s)
=========  ==================  =====================  ==============================

(``cov`` is the coefficient of variation sigma / mu of the physical value; m, s
the standard variable's mean and standard deviation.)

The expansion ``y(xi) = sum_j a_j Phi_j(xi)`` uses products of orthonormal
univariate polynomials over a total-degree multi-index set, so that the mean
is ``a_0``, the variance ``sum_{j>=1} a_j^2`` (seed Eq. 13 with <Phi_j^2> = 1)
and the Sobol indices follow from the multi-indices directly.
Coefficients come from least squares (seed Eq. 12) at

* ``"collocation"``: the tensor grid of the roots of the order-(p+1)
  polynomials (the seed's collocation points: chaospy's Gaussian quadrature);
* ``"sparse"``: a Smolyak sparse grid of the same rules;
* ``"regression"``: Sobol low-discrepancy points, ``oversampling`` times as
  many as there are terms.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from .inputs import DISTRIBUTIONS, Uncertain, draw_standard, standard_variable
from .study import evaluate


def multi_indices(n_dim: int, order: int) -> np.ndarray:
    """Total-degree multi-indices (S+1, n) with |alpha| <= order, graded (seed Eq. 9 count)."""
    out = [np.zeros(n_dim, int)]
    for deg in range(1, order + 1):
        level: list[list[int]] = []

        def rec(prefix: list[int], left: int, d: int, level: list[list[int]] = level) -> None:
            if d == n_dim - 1:
                level.append(prefix + [left])
                return
            for k in range(left, -1, -1):
                rec(prefix + [k], left - k, d + 1)

        rec([], deg, 0)
        out.extend(np.array(v) for v in level)
    return np.array(out)


def index_set(n_dim: int, order: int, linear: Sequence[int] = ()) -> np.ndarray:
    """Total-degree multi-indices (graded) in which the variables ``linear`` (their positions) appear only
    alone and to the first degree: an anisotropic set for inputs known to act weakly and additively (the 12
    human stiffness and damping values at 5 %), which keeps the run count of a study with many of them near
    the count of its few strong inputs (``linear=()``: :func:`multi_indices`)."""
    alphas = multi_indices(n_dim, order)
    lin = np.zeros(n_dim, bool)
    lin[list(linear)] = True
    if not lin.any():
        return alphas
    weak = alphas[:, lin].sum(axis=1)
    keep = (weak == 0) | ((weak == 1) & (alphas.sum(axis=1) == 1))
    return alphas[keep]


def n_terms(n_dim: int, order: int) -> int:
    """S + 1 = (p + n)! / (p! n!) (seed Eq. 9)."""
    return math.comb(order + n_dim, n_dim)


# chaospy builds its rules by discretised Stieltjes recurrences (tens of ms each);
# they depend only on the standard variable and the order, so they are kept.
@functools.cache
def _expansion(dist: str, shape: tuple, order: int):
    import chaospy

    return chaospy.generate_expansion(order, standard_variable(dist, shape), normed=True)


@functools.cache
def _gauss_1d(dist: str, shape: tuple, order: int) -> np.ndarray:
    """Roots of the order-(p+1) orthogonal polynomial of one standard variable."""
    import chaospy

    x, _ = chaospy.generate_quadrature(order, standard_variable(dist, shape), rule="gaussian")
    x = np.asarray(x, float).ravel()
    x.setflags(write=False)
    return x


def _univariate(unc: Sequence[Uncertain], order: int):
    return [_expansion(u.dist, tuple(u.shape), order) for u in unc]


def design_matrix(unc: Sequence[Uncertain], order: int, xi: np.ndarray, alphas: np.ndarray) -> np.ndarray:
    """Phi_j(xi_m): (M, S+1) for nodes ``xi`` (n, M)."""
    polys = _univariate(unc, order)
    vals = [np.atleast_2d(np.asarray(p(xi[d]), float)) for d, p in enumerate(polys)]  # (order+1, M)
    T = np.ones((xi.shape[1], len(alphas)))
    for j, a in enumerate(alphas):
        for d, k in enumerate(a):
            if k:
                T[:, j] *= vals[d][k]
    return T


def nodes(unc: Sequence[Uncertain], order: int, method: str = "collocation", oversampling: float = 2.0,
          seed: int = 0, n_terms_: int | None = None) -> np.ndarray:
    """Standard-variable nodes (n, M) for the chosen method (``n_terms_``: the size of the expansion's index
    set when it is not the total-degree one, for the regression's count)."""
    import chaospy

    if method not in ("collocation", "sparse", "regression"):
        raise ValueError(f"method={method!r}: choose 'collocation', 'sparse' or 'regression'")
    if method != "collocation":
        joint = chaospy.J(*[u.standard() for u in unc])
    if method == "collocation":  # tensor grid, first variable slowest
        axes = [_gauss_1d(u.dist, tuple(u.shape), order) for u in unc]
        x = np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")])
    elif method == "sparse":
        x, _ = chaospy.generate_quadrature(order + 1, joint, rule="gaussian", sparse=True)
    else:  # regression
        m = int(math.ceil(oversampling * (n_terms_ or n_terms(len(unc), order))))
        x = joint.sample(m, rule="sobol")  # deterministic low-discrepancy points
    return np.atleast_2d(np.asarray(x, float))


@dataclass
class GPCResult:
    """A fitted expansion: coefficients, moments, Sobol indices, leave-one-out error."""

    names: list[str]
    order: int
    method: str
    alphas: np.ndarray
    coefficients: np.ndarray
    nodes: np.ndarray
    values: np.ndarray
    loo_error: float
    uncertain: list[Uncertain] = field(repr=False, default_factory=list)

    @property
    def mean(self) -> float:
        return float(self.coefficients[0])

    @property
    def std(self) -> float:
        return float(math.sqrt(np.sum(self.coefficients[1:] ** 2)))

    @property
    def n_runs(self) -> int:
        return int(self.values.shape[0])

    def sobol_first(self) -> dict[str, float]:
        var = self.std ** 2
        out = {}
        for d, name in enumerate(self.names):
            only = (self.alphas[:, d] > 0) & (np.sum(self.alphas > 0, axis=1) == 1)
            out[name] = float(np.sum(self.coefficients[only] ** 2) / var) if var > 0 else 0.0
        return out

    def sobol_total(self) -> dict[str, float]:
        var = self.std ** 2
        return {name: float(np.sum(self.coefficients[self.alphas[:, d] > 0] ** 2) / var) if var > 0 else 0.0
                for d, name in enumerate(self.names)}

    def group_variance(self, groups: dict[str, Sequence[str]]) -> dict[str, float]:
        """The variance of the terms that involve only the variables of each group (its closed Sobol
        variance: its inputs' effects alone and their interactions among themselves), and under
        ``"interaction"`` what is left: the terms that mix groups. The values add up to the variance.
        ``groups``: name -> variable names (each variable in at most one group)."""
        out, used = {}, np.zeros(len(self.alphas), bool)
        active = self.alphas > 0
        for g, names in groups.items():
            cols = [self.names.index(n) for n in names]
            others = np.ones(len(self.names), bool)
            others[cols] = False
            mine = active[:, cols].any(axis=1) & ~active[:, others].any(axis=1)
            out[g] = float(np.sum(self.coefficients[mine] ** 2))
            used |= mine
        used[0] = True
        out["interaction"] = float(np.sum(self.coefficients[~used] ** 2))
        return out

    def moments_given(self, fixed: Sequence[str], xi_fixed: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Mean and variance (M,) over the other inputs with the inputs ``fixed`` (names) held at the standard
        values ``xi_fixed`` (len(fixed), M): exact for the expansion (the basis is orthonormal), e.g. a
        design's robustness from a surrogate over design and uncertain inputs together."""
        cols = [self.names.index(n) for n in fixed]
        xi_fixed = np.atleast_2d(np.asarray(xi_fixed, float))
        unc = [self.uncertain[c] for c in cols]
        T = design_matrix(unc, self.order, xi_fixed, self.alphas[:, cols])  # (M, S+1): the fixed factors
        free = np.delete(self.alphas, cols, axis=1)
        keys: dict[tuple, list[int]] = {}
        for j, row in enumerate(map(tuple, free)):
            keys.setdefault(row, []).append(j)
        mean = np.zeros(xi_fixed.shape[1])
        var = np.zeros(xi_fixed.shape[1])
        for key, js in keys.items():
            c = T[:, js] @ self.coefficients[js]
            if any(key):
                var += c ** 2
            else:
                mean += c
        return mean, var

    def __call__(self, xi) -> np.ndarray:
        """Evaluate the surrogate at standard nodes (n, M)."""
        return design_matrix(self.uncertain, self.order, np.atleast_2d(xi), self.alphas) @ self.coefficients

    def sample(self, n: int, seed: int | np.random.Generator | None = None) -> np.ndarray:
        """Surrogate values at ``n`` random draws of the inputs (for its PDF).

        ``seed``: an int, a ``numpy.random.Generator`` (drawn from, so successive
        calls differ) or None (fresh entropy). NumPy's global RNG is not touched.
        """
        xi = draw_standard(self.uncertain, n, seed)
        return self(xi)


def fit(values: np.ndarray, xi: np.ndarray, unc: Sequence[Uncertain], order: int, method: str,
        alphas: np.ndarray | None = None) -> GPCResult:
    """Least-squares coefficients (seed Eq. 12) and the leave-one-out error (hat matrix).

    ``alphas``: the multi-index set (default: total degree ``order``; :func:`index_set` for an
    anisotropic one)."""
    alphas = multi_indices(len(unc), order) if alphas is None else np.asarray(alphas, int)
    T = design_matrix(unc, order, xi, alphas)
    if T.shape[0] < T.shape[1]:
        raise ValueError(f"{T.shape[0]} runs are too few for {T.shape[1]} terms at order {order}")
    y = np.asarray(values, float)
    coef, *_ = np.linalg.lstsq(T, y, rcond=None)
    # leave-one-out by the hat matrix: e_i / (1 - h_ii)
    Q, _ = np.linalg.qr(T)
    h = np.sum(Q ** 2, axis=1)
    resid = y - T @ coef
    var = np.var(y)
    with np.errstate(divide="ignore", invalid="ignore"):
        loo = np.mean((resid / (1.0 - h)) ** 2) / var if var > 0 else 0.0
    if T.shape[0] == T.shape[1]:
        loo = float("nan")  # interpolation: leave-one-out is undefined
    return GPCResult([u.name for u in unc], order, method, alphas, coef, xi, y, float(loo), list(unc))


def gpc(model: Callable[[Mapping[str, np.ndarray]], np.ndarray], unc: Sequence[Uncertain], order: int = 2,
        method: str = "collocation", oversampling: float = 2.0, seed: int = 0, **run) -> GPCResult:
    """Fit a gPC surrogate of ``model`` (a batched function of physical parameter arrays).

    ``run``: ``batch_size``, ``executor``, ``checkpoint``, ``progress`` for
    :func:`uq.study.evaluate`.
    """
    if not (isinstance(order, int) and order >= 1):
        raise ValueError(f"order={order!r} must be an integer >= 1")
    if not unc:
        raise ValueError("give at least one uncertain parameter")
    xi = nodes(unc, order, method, oversampling, seed)
    terms = n_terms(len(unc), order)
    if xi.shape[1] < terms:
        raise ValueError(f"{xi.shape[1]} runs are too few for the {terms} terms of order {order} in "
                         f"{len(unc)} variables; raise oversampling")
    phys = {u.name: u.to_physical(xi[d]) for d, u in enumerate(unc)}
    return fit(evaluate(model, phys, desc=f"gPC p={order}", **run), xi, unc, order, method)


__all__ = ["DISTRIBUTIONS", "Uncertain", "draw_standard", "multi_indices", "index_set", "n_terms",
           "design_matrix", "nodes", "GPCResult", "fit", "gpc"]
