"""The benchmark protocol: held-out conditions, normalised scores, IQM with a bootstrap interval, one small run."""

import json
import os

import numpy as np
import pytest

from agents.rl.policy import default_policy_path
from agents.studies.benchmark import benchmark, format_table, held_out_conditions, iqm_with_ci, normalised_scores
from ridegym.human import STIFFNESS_DAMPING, HumanParams
from ridegym.simulation import member_human


def test_conditions_cover_every_road_speed_and_mass_with_scaled_occupants():
    conds = held_out_conditions("ABC", (40.0, 80.0), (55.0, 100.0), cov=0.05, seed=3)
    assert [(c["road"], c["speed_kmh"]) for c in conds] == [(r, v) for r in "ABC" for v in (40.0, 80.0)]
    assert len({c["road_seed"] for c in conds}) == len(conds) and min(c["road_seed"] for c in conds) == 3001
    assert {c["human"]["body_mass"] for c in conds if c["road"] == "A"} == {55.0, 100.0}
    for c in conds:  # stiffness and damping perturbed around the occupant scaled to its mass, not the seed's
        scaled = member_human(HumanParams(), {"body_mass": c["human"]["body_mass"]})
        ratio = np.array([c["human"][n] / getattr(scaled, n) for n in STIFFNESS_DAMPING])
        assert np.all(np.abs(ratio - 1) < 0.25) and np.std(ratio) > 0.005
    assert held_out_conditions("ABC", (40.0, 80.0), (55.0, 100.0), seed=3) == conds  # reproducible
    with pytest.raises(ValueError, match="roads"):
        held_out_conditions("AX")
    with pytest.raises(ValueError, match="speeds_kmh"):
        held_out_conditions("A", (0.0,))
    with pytest.raises(ValueError, match="body_mass_kg"):
        held_out_conditions("A", (60.0,), (10.0,))


def test_the_mismatch_conditions_apply_each_mismatch_to_every_seat_in_their_batch():
    """Each mismatch kind covers every road at every speed with road seeds of its own (from 4001), and the
    benchmark's seat batch applies it to the plant: an unweighed occupant (the MPC drives a 100 kg occupant with the
    66 kg design), a slower actuator (the passive seat, actuator idle, rides as before; the skyhook does not), noisier
    sensors; the bound's cache key tells the slower actuator apart; a kind's conditions do not depend on which
    other kinds are asked for."""
    from agents.seats.tuning import seat_setup, shipped_gains
    from agents.studies.benchmark import _bound_key, _evaluate, condition_name
    from agents.studies.mismatch import MISMATCHES, mismatch_conditions

    conds = mismatch_conditions(roads="CD", speeds_kmh=(60.0,), body_mass_kg=(100.0,))
    assert [c["mismatch"] for c in conds] == [k for k in MISMATCHES for _ in "CD"]
    assert sorted(c["road_seed"] for c in conds) == list(range(4001, 4007))
    assert len({condition_name(c) for c in conds}) == 6 and "actuator" in condition_name(conds[2])
    occupant = [c for c in conds if c["mismatch"] == "occupant"]
    ratio = [c["human"]["k1"] / member_human(HumanParams(), {"body_mass": 100.0}).k1 for c in occupant]
    assert occupant[0]["plant"] == {"weighed_kg": 66.0} and ratio != [1.0, 1.0]
    plain = [dict({k: v for k, v in c.items() if k not in ("plant", "mismatch")}) for c in conds]
    assert _bound_key(conds[2], 8.0, None) != _bound_key(plain[2], 8.0, None)
    assert _bound_key(conds[0], 8.0, None) == _bound_key(plain[0], 8.0, None)  # the reading changes no bound
    gains = shipped_gains()
    setups = {s: [seat_setup(s, gains)] for s in ("passive", "skyhook")}
    ride, _ = _evaluate(setups, conds, 8.0, None, lambda m: None)
    nominal, _ = _evaluate(setups, plain, 8.0, None, lambda m: None)
    act = [i for i, c in enumerate(conds) if c["mismatch"] == "actuator"]
    noisy = [i for i, c in enumerate(conds) if c["mismatch"] == "noise"]
    np.testing.assert_allclose(ride["passive"][0, act], nominal["passive"][0, act], rtol=1e-9)
    assert np.all(np.abs(ride["skyhook"][0, act] / nominal["skyhook"][0, act] - 1) > 1e-3)
    assert np.all(ride["skyhook"][0, noisy] != nominal["skyhook"][0, noisy])
    assert mismatch_conditions(["noise"], roads="CD", speeds_kmh=(60.0,), body_mass_kg=(100.0,)) == conds[4:]
    with pytest.raises(ValueError, match="mismatch kinds"):
        mismatch_conditions(["wind"])


def test_normalised_score_is_zero_at_passive_and_one_at_the_limit():
    s = normalised_scores([2.0, 1.0, 1.5, 3.0], [2.0, 2.0, 2.0, 2.0], [1.0, 1.0, 1.0, 2.5])
    np.testing.assert_allclose(s[:3], [0.0, 1.0, 0.5])
    assert np.isnan(s[3])  # no gap between the limit and the passive seat: no score


def test_iqm_interval_contains_the_point_and_shrinks_with_more_runs():
    rng = np.random.default_rng(0)
    few = {"a": 0.5 + 0.1 * rng.standard_normal((3, 10))}
    many = {"a": 0.5 + 0.1 * rng.standard_normal((30, 10))}
    f, m = iqm_with_ci(few, reps=500), iqm_with_ci(many, reps=500)
    for r in (f["a"], m["a"]):
        assert r["ci"][0] <= r["iqm"] <= r["ci"][1]
    assert m["a"]["ci"][1] - m["a"]["ci"][0] < f["a"]["ci"][1] - f["a"]["ci"][0]
    assert abs(m["a"]["iqm"] - 0.5) < 0.03
    with pytest.raises(ValueError, match="finite"):
        iqm_with_ci({"a": np.array([[np.nan, 1.0]])})


@pytest.mark.slow  # about a minute: CI runs it (pytest -m slow)
def test_a_small_benchmark_scores_seats_between_passive_and_the_limit(tmp_path):
    conds = held_out_conditions("BD", (60.0,), (77.5,))
    out = str(tmp_path / "bench")
    res = benchmark(out, policies=[default_policy_path()], classic=("adaptive_lqg",), conditions=conds,
                    duration_s=8.0, reps=200, progress=False)
    assert os.path.isfile(os.path.join(out, "benchmark.json")) and os.path.isfile(os.path.join(out, "bounds.json"))
    saved = json.load(open(os.path.join(out, "benchmark.json")))
    assert saved["best_classic"] == "adaptive_lqg" and set(saved["seats"]) == {"adaptive_lqg", "rl"}
    assert saved["seats"]["adaptive_lqg"]["admissible"] in (True, False) and "admissible_runs" in saved["verdict"]["rl"]
    lim = np.array([b["ride_index"] for b in res["bound"]])
    pas = np.array(res["passive"]["ride_index"])
    assert np.all(lim < pas)  # the limit is below the passive seat on every condition
    for seat in res["seats"].values():
        ride = np.array(seat["ride_index"])
        assert np.all(ride > lim)  # and no seat beats it
        assert seat["ci"][0] <= seat["iqm"] <= seat["ci"][1]
    assert "passive = 0" in format_table(res)
    again = benchmark(out, policies=[default_policy_path()], classic=("adaptive_lqg",), conditions=conds,
                      duration_s=8.0, reps=200, progress=False)  # the bounds come from the cache
    assert again["bound"] == res["bound"] and again["seats"]["rl"]["ride_index"] == res["seats"]["rl"]["ride_index"]


def test_a_seed_without_a_qualifying_checkpoint_is_scored_at_its_least_contact_one(tmp_path):
    from agents.studies.benchmark import fallback_checkpoint
    from agents.training.loop import run_finished
    from agents.training.validation import write_curve

    run = tmp_path / "seed_0"
    rows = [  # (steps, contacts, passive's, ratio mean, ratio max): none qualifies (contacts > 44)
        (100016, 47, 44, 0.570, 1.00), (200016, 45, 44, 0.590, 0.99), (300016, 45, 44, 0.580, 1.02),
        (400016, 46, 44, 0.500, 0.90), (402112, 48, 44, 0.400, 0.80)]
    write_curve(str(run / "validation.csv"), [
        {"timesteps": t, "wall_s": 1.0, "ride_mean": 0.5, "ride_max": 1.0, "end_stop_hits": h, "max_travel_m": 0.04,
         "force_rms_n": 10.0, "ratio_mean": m, "ratio_max": x, "passive_hits": p} for t, h, p, m, x in rows])
    for t, *_ in rows[:3]:  # the 400k row has no saved checkpoint
        folder = run / "checkpoints" / f"step_{t - 16:09d}"  # saved 16 steps (one batch step) before validation
        folder.mkdir(parents=True)
        (folder / "model.zip").write_bytes(b"")
        (folder / "progress.json").write_text("{}")  # written last: the checkpoint is complete
    # fewest contacts beyond the passive seat's (200k and 300k: 1 each), then the selection's score:
    # mean + worst ratio picks 200k (1.580 against 1.600), the mean alone 300k (0.580 against 0.590)
    assert fallback_checkpoint(str(run), "ratio+worst", n_envs=16).endswith("step_000200000")
    assert fallback_checkpoint(str(run), "ratio", n_envs=16).endswith("step_000300000")
    assert not run_finished(str(run), 400000)
    # the final model takes the last row (402112: 4 contacts too many, so still 200k)
    (run / "model.zip").write_bytes(b"")
    assert run_finished(str(run), 400000) and not run_finished(str(run), 600000)
    assert fallback_checkpoint(str(run), "ratio+worst", n_envs=16).endswith("step_000200000")
    empty = tmp_path / "seed_1"
    empty.mkdir()
    with pytest.raises(ValueError, match="no saved policy was validated"):
        fallback_checkpoint(str(empty), "ratio")


def test_benchmarked_policies_never_share_or_take_a_seats_name():
    """A policy folder named like a classic seat, or like the recipe's "rl", would be pooled into that seat's
    runs (its IQM, interval and verdict) or replace it: it gets its last two path parts, else it is refused."""
    from agents.studies.benchmark import _policy_names

    assert _policy_names(["a/mine", "b/other"], ("skyhook",), trained=True) == ["mine", "other"]
    assert _policy_names(["agents/policies/rl"], ("skyhook",), trained=True) == ["policies/rl"]
    assert _policy_names(["agents/policies/rl"], ("skyhook",), trained=False) == ["rl"]
    assert _policy_names(["x/best", "y/best"], (), trained=False) == ["best", "y/best"]
    with pytest.raises(ValueError, match="taken"):
        _policy_names(["skyhook", "x/skyhook", "skyhook"], ("skyhook",), trained=False)


@pytest.mark.slow  # about a minute (two worker processes load the kernels and torch): CI runs it (pytest -m slow)
def test_benchmark_on_a_local_dask_cluster_matches_the_local_run(tmp_path):
    """``ridegym benchmark --executor dask --scheduler ADDRESS`` runs the bounds, the seats and the policy on the
    cluster's workers (each at one kernel thread, set by the worker plugin) and scores what a local run scores."""
    distributed = pytest.importorskip("distributed")
    from ridegym.apps.cli import main
    from uq import dask_executor

    common = ["benchmark", "--no-train", "--policy", default_policy_path(), "--roads", "AC", "--speeds", "40",
              "--masses", "77.5", "--duration", "8", "--seats", "skyhook", "--reps", "200", "--json"]
    assert main(common + ["--out", str(tmp_path / "local")]) == 0
    threads = lambda: __import__("ridegym").get_num_threads()  # noqa: E731 - run in a task thread of a worker
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  env={"RIDEGYM_NUM_THREADS": "2"}) as cluster, distributed.Client(cluster) as client:
        before = client.submit(threads, pure=False).result()
        executor, disconnect = dask_executor(cluster.scheduler_address)
        during = executor.submit(threads).result()
        disconnect()
        assert main(common + ["--out", str(tmp_path / "dask"), "--executor", "dask",
                              "--scheduler", cluster.scheduler_address]) == 0
        ran = set(cluster.scheduler.task_prefixes)
        plugins = set(cluster.scheduler.worker_plugins)
    assert (before, during) == (2, 1)  # the workers' own setting; the plugin's while connected
    assert {"bound_task", "seat_task"} <= set(ran), sorted(ran)  # the bounds and the seats ran on the cluster
    assert "ridegym-kernel-threads" not in plugins  # removed on disconnect
    loc, far = (json.load(open(tmp_path / d / "benchmark.json")) for d in ("local", "dask"))
    for seat in ("skyhook", "rl"):
        np.testing.assert_allclose(far["seats"][seat]["ride_index"], loc["seats"][seat]["ride_index"], rtol=1e-9)
    np.testing.assert_allclose([b["ride_index"] for b in far["bound"]], [b["ride_index"] for b in loc["bound"]],
                               rtol=1e-9)
    assert far["verdict"] == loc["verdict"]
