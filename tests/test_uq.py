"""gPC against exact moments and against Monte Carlo; Sobol indices; the uq CLI."""

import json
import math

import numpy as np
import pytest

from ridegym import cli
from uq import Uncertain, gpc, mcs, multi_indices, n_terms, open_loop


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
    m = mcs(model, unc, samples=200000, seed=0)
    assert g.mean == pytest.approx(m.mean, rel=2e-3)
    assert g.std == pytest.approx(m.std, rel=1e-2)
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


def test_uq_cli_json_and_errors(capsys):
    assert cli.main(["uq", "--method", "gpc", "--uncertain", "k1", "--duration", "8", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"mean", "std", "n_runs", "wall_time_s", "sobol_first", "sobol_total", "loo_error"} <= set(out)
    assert cli.main(["uq", "--method", "mcs", "--samples", "20", "--duration", "8", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["ci_mean"]) == 2 and len(out["ci_std"]) == 2
    assert cli.main(["uq", "--uncertain", "k99"]) == 2
    assert cli.main(["uq", "--cov", "0"]) == 2
    assert cli.main(["uq", "--order", "0"]) == 2
    assert cli.main(["uq", "--method", "mcs", "--samples", "1"]) == 2
    assert "error" in capsys.readouterr().err


def test_batches_executors_and_resume_give_identical_results(tmp_path):
    from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

    from uq import evaluate

    model = open_loop(road="C", duration_s=4.0, window_s=(1.0, 4.0))
    params = {"k1": 66.6e3 * (1 + 0.05 * np.random.default_rng(0).standard_normal(6))}
    ref = evaluate(model, params)  # one batch: in this process
    np.testing.assert_array_equal(evaluate(model, params, batch_size=2, executor=None), ref)
    # the default spreads several batches over local (spawned) processes
    np.testing.assert_allclose(evaluate(model, params, batch_size=2), ref, rtol=1e-12)
    with ThreadPoolExecutor(2) as ex:
        np.testing.assert_array_equal(evaluate(model, params, batch_size=2, executor=ex), ref)
    import multiprocessing

    # spawn, not fork: numba's OpenMP threads do not survive a fork
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as ex:
        # another process may have compiled the kernel afresh: equal to rounding, not to the bit
        np.testing.assert_allclose(evaluate(model, params, batch_size=3, executor=ex), ref, rtol=1e-12)

    # an interrupted study keeps what it finished and resumes from it
    ck = str(tmp_path / "study.npz")
    calls = []
    fail = [True]

    class Flaky:
        def describe(self):
            return "flaky"

        def __call__(self, p):
            calls.append(len(p["k1"]))
            if len(calls) == 2 and fail[0]:
                fail[0] = False
                raise RuntimeError("power cut")
            return model(p)

    with pytest.raises(RuntimeError, match="power cut"):
        evaluate(Flaky(), params, batch_size=2, checkpoint=ck)
    calls.clear()
    out = evaluate(Flaky(), params, batch_size=2, checkpoint=ck, progress=True)
    np.testing.assert_array_equal(out, ref)
    assert calls == [2, 2]  # only the two unfinished batches ran again
    with pytest.raises(ValueError, match="different study"):
        evaluate(Flaky(), {"k1": params["k1"] * 1.01}, batch_size=2, checkpoint=ck)


def test_dask_local_cluster_executor():
    distributed = pytest.importorskip("distributed")
    from uq import evaluate

    model = open_loop(road="C", duration_s=3.0, window_s=(1.0, 3.0))
    params = {"c3": 940.0 * (1 + 0.05 * np.random.default_rng(1).standard_normal(4))}
    ref = evaluate(model, params)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        out = evaluate(model, params, batch_size=2, executor=client.get_executor())
    np.testing.assert_allclose(out, ref, rtol=1e-12)  # worker processes: equal to rounding


def test_score_open_and_closed_loop_seats():
    from uq import score

    rigid = score("rigid", ["k1"], duration_s=8.0, window_start_s=2.0, road_seeds=(0, 1))
    assert rigid["mean"] > 0 and rigid["std"] > 0 and rigid["road_to_road_std"] > 0
    assert rigid["mean_plus_3std"] == pytest.approx(rigid["mean"] + 3 * rigid["std"])
    sky = score("skyhook", ["k1"], duration_s=8.0, window_start_s=2.0,
                env_kwargs={}, road_seeds=(0,))
    assert sky["mean"] > 0 and sky["force_rms_n"] > 0 and len(sky["per_road"]) == 1


def test_time_resolved_gpc_matches_its_nodes_and_mean():
    from uq import Uncertain, time_resolved

    tr = time_resolved([Uncertain("k1", 66.6e3, 0.05)], order=2, duration_s=4.0)
    # 3 nodes, 3 terms: the surrogate interpolates every node's history
    T = tr["coefficients"]
    assert T.shape[0] == 3 and T.shape[1] == tr["t"].size
    samples = tr["pdf_samples"](2.0, 5000)
    k = int(round(2.0 / 1e-3))
    assert np.mean(samples) == pytest.approx(tr["mean"][k], abs=3 * tr["std"][k] / np.sqrt(5000) + 1e-12)


def test_reproduce_quick_report(tmp_path):
    from uq.reproduce import reproduce

    res = reproduce(str(tmp_path), quick=True, progress=False)
    for f in ("report.md", "results.json", "fig08_time_resolved.png", "fig09_pdf.png", "fig11_road_classes.png",
              "fig12_pdfs.png", "fig13_stiffness_maps.png", "fig14_damping_maps.png"):
        assert (tmp_path / f).stat().st_size > 1000, f
    t3 = res["table3"]
    # the paper's finding: translational parameters spread the ride index far more than torsional ones
    assert min(t3[k]["std"] for k in ("k1", "k3", "c1", "c3")) > 10 * max(t3[k]["std"] for k in ("kT1", "kT2",
                                                                                               "cT1", "cT2"))
    # rougher roads, larger ride index and spread (Fig. 11)
    m = res["fig11"]["k1"]
    assert np.all(np.diff(m["mean"]) > 0) and np.all(np.diff(m["std"]) > 0)
    for v in res["gpc_vs_mc"].values():
        assert v["gpc_mean"] == pytest.approx(v["mc_mean"], rel=0.01)
    assert json.loads((tmp_path / "results.json").read_text())["quick"] is True
