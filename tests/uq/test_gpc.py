"""gPC against exact moments and against Monte Carlo; Sobol indices; the uq CLI."""

import math

import numpy as np
import pytest

from agents import open_loop
from uq import Uncertain, gpc, mcs, multi_indices, n_terms


def test_term_count_is_seed_eq9():
    for n, p in ((1, 2), (3, 2), (12, 2), (4, 3)):
        assert len(multi_indices(n, p)) == n_terms(n, p) == math.comb(n + p, p)


@pytest.mark.parametrize("dist", ["normal", "uniform"])
def test_gpc_is_exact_for_polynomials(dist):
    """y = a + b x1 + c x1 x2 + d x2^2 has known moments; order-2 gPC must reproduce them."""
    unc = [Uncertain("x1", 2.0, 0.1, dist), Uncertain("x2", -1.0, 0.2, dist)]

    def model(p):
        x1, x2 = p["x1"], p["x2"]
        return 1.0 + 3.0 * x1 + 0.5 * x1 * x2 + 2.0 * x2 ** 2

    g = gpc(model, unc, order=2)
    # exact moments by Gauss quadrature in the standard variables (exact for these degrees)
    if dist == "normal":
        xi, w = np.polynomial.hermite_e.hermegauss(8)
        w = w / w.sum()
    else:
        xi, w = np.polynomial.legendre.leggauss(8)
        w = w / 2.0
    X1, X2 = np.meshgrid(unc[0].to_physical(xi), unc[1].to_physical(xi), indexing="ij")
    W = np.outer(w, w)
    y = model({"x1": X1, "x2": X2})
    mean = float(np.sum(W * y))
    std = math.sqrt(float(np.sum(W * (y - mean) ** 2)))
    assert mean == pytest.approx(8.08, rel=1e-12)  # 1 + 3 (2) + 0.5 (2)(-1) + 2 (1 + 0.2^2)
    assert g.mean == pytest.approx(mean, rel=1e-10)
    assert g.std == pytest.approx(std, rel=1e-10)
    m = mcs(model, unc, samples=20000, seed=0)  # and Monte Carlo's interval holds them
    assert m.ci_mean[0] <= mean <= m.ci_mean[1] and m.ci_std[0] <= std <= m.ci_std[1]
    assert g.loo_error < 1e-20 or math.isnan(g.loo_error)
    first, total = g.sobol_first(), g.sobol_total()
    assert sum(first.values()) <= 1 + 1e-12 and all(total[k] >= first[k] - 1e-12 for k in first)


def test_sobol_indices_of_an_additive_model():
    unc = [Uncertain(n, 1.0, 0.1) for n in ("a", "b", "c")]
    g = gpc(lambda p: 1 * p["a"] + 2 * p["b"] + 0 * p["c"], unc, order=1, method="regression")
    s = g.sobol_first()
    assert s["a"] == pytest.approx(0.2, abs=1e-9) and s["b"] == pytest.approx(0.8, abs=1e-9)
    assert s["c"] == pytest.approx(0.0, abs=1e-9)
    assert g.loo_error < 1e-12


def test_gpc_matches_monte_carlo_on_the_simulator():
    """Short runs: gPC(p=2, 3 runs) mean within 0.5 % and sigma inside the MC 95 % interval."""
    model = open_loop(road="C", duration_s=12.0, window_s=(4.0, 12.0))
    unc = [Uncertain("k1", 66.6e3, 0.05)]
    g = gpc(model, unc, order=2)
    m = mcs(model, unc, samples=300, seed=2)
    assert g.n_runs == 3
    assert g.mean == pytest.approx(m.mean, rel=0.005)
    lo, hi = m.ci_std
    assert lo <= g.std <= hi


def test_regression_and_sparse_grids_agree_with_tensor_collocation():
    model = open_loop(road="C", duration_s=8.0, window_s=(3.0, 8.0))
    unc = [Uncertain("k1", 66.6e3, 0.05), Uncertain("k3", 95.54e3, 0.05)]
    col = gpc(model, unc, order=2)
    reg = gpc(model, unc, order=2, method="regression", oversampling=3)
    sp = gpc(model, unc, order=2, method="sparse")
    for other in (reg, sp):
        assert other.mean == pytest.approx(col.mean, rel=1e-3)
        assert other.std == pytest.approx(col.std, rel=0.05)
    assert reg.loo_error < 1e-2




def test_surrogate_sampling_takes_a_seed_or_a_generator_and_leaves_the_global_rng_alone():
    unc = [Uncertain("a", 1.0, 0.1), Uncertain("b", 2.0, 0.1, "uniform")]
    g = gpc(lambda p: p["a"] + p["b"] ** 2, unc, order=2)
    np.random.seed(123)
    before = np.random.random()
    np.random.seed(123)
    a = g.sample(1000, seed=7)
    assert np.random.random() == before  # the global state is untouched
    np.testing.assert_array_equal(a, g.sample(1000, seed=7))
    rng = np.random.default_rng(7)
    first, second = g.sample(1000, seed=rng), g.sample(1000, seed=rng)
    assert not np.array_equal(first, second)  # a Generator is drawn from, not reset to seed 0
    np.testing.assert_array_equal(first, g.sample(1000, seed=np.random.default_rng(7)))
    # the samples follow the surrogate's moments (mean within 4 standard errors)
    big = g.sample(20000, seed=1)
    assert abs(big.mean() - g.mean) < 4 * g.std / math.sqrt(big.size)
