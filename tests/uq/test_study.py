"""Running studies: batches, executors (threads, spawned processes, Dask), checkpoints and resume."""

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest

from agents import open_loop
from uq import evaluate


def test_batches_executors_and_resume_give_identical_results(tmp_path):
    model = open_loop(road="C", duration_s=4.0, window_s=(1.0, 4.0))
    params = {"k1": 66.6e3 * (1 + 0.05 * np.random.default_rng(0).standard_normal(6))}
    ref = evaluate(model, params)  # one batch: in this process
    np.testing.assert_array_equal(evaluate(model, params, batch_size=2, executor=None), ref)
    # the default spreads several batches over local (spawned) processes
    np.testing.assert_allclose(evaluate(model, params, batch_size=2), ref, rtol=1e-12)
    with ThreadPoolExecutor(2) as ex:
        np.testing.assert_array_equal(evaluate(model, params, batch_size=2, executor=ex), ref)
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

    model = open_loop(road="C", duration_s=3.0, window_s=(1.0, 3.0))
    params = {"c3": 940.0 * (1 + 0.05 * np.random.default_rng(1).standard_normal(4))}
    ref = evaluate(model, params)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        out = evaluate(model, params, batch_size=2, executor=client.get_executor())
    np.testing.assert_allclose(out, ref, rtol=1e-12)  # worker processes: equal to rounding


def test_checkpoints_carry_a_checksum_and_damage_is_a_clear_error(tmp_path):
    model = open_loop(road="C", duration_s=3.0, window_s=(1.0, 3.0))
    params = {"k1": 66.6e3 * (1 + 0.05 * np.random.default_rng(2).standard_normal(4))}
    ck = str(tmp_path / "study.npz")
    ref = evaluate(model, params, batch_size=2, executor=None, checkpoint=ck)
    with np.load(ck) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["values"] = arrays["values"].copy()
    arrays["values"][0] *= 2  # a tampered value with an intact fingerprint
    np.savez(ck, **arrays)
    with pytest.raises(ValueError, match="checksum"):
        evaluate(model, params, batch_size=2, executor=None, checkpoint=ck)
    for damaged in (b"", b"PK\x03\x04 truncated"):
        with open(ck, "wb") as f:
            f.write(damaged)
        with pytest.raises(ValueError, match="damaged"):
            evaluate(model, params, batch_size=2, executor=None, checkpoint=ck)
    os.remove(ck)
    np.testing.assert_array_equal(evaluate(model, params, batch_size=2, executor=None, checkpoint=ck), ref)
