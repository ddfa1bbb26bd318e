"""Training pipeline: configuration, residual wrapper, paired baseline, validation, resume; trained policies."""

import csv
import json
import os
from pathlib import Path

import numpy as np
import pytest

import agents
from agents.control.lq import LQG
from agents.rl.config import TrainConfig, build_base, default_config, selection_score
from agents.rl.policy import SeatPolicy, default_policy_path
from agents.rl.residual import residual_weight, washout
from agents.seats.rollout import load_policy, rollout
from agents.training.envs import make_training_env
from agents.training.loop import train
from agents.training.validation import validate_policy, validation_members
from ridegym.envs.sb3 import SB3SeatVecEnv
from ridegym.envs.vector import SeatVectorEnv
from ridegym.seat import SeatParams


class _Zero:
    """Stands in for an SB3 model whose action is always 0."""

    def predict(self, obs, deterministic=True):
        return np.zeros((len(obs), 1), np.float32), None


def test_config_round_trips_through_toml_and_rejects_bad_keys(tmp_path):
    cfg = default_config("ppo")
    path = str(tmp_path / "c.toml")
    cfg.write_toml(path)
    again = TrainConfig.from_toml(path)
    assert again.to_dict() == cfg.to_dict()
    bad = tmp_path / "bad.toml"
    bad.write_text('algo = "ppo"\nlearning_rat = 1\n')
    with pytest.raises(ValueError, match="learning_rat"):
        TrainConfig.from_toml(str(bad))
    bad.write_text('algo = "dqn"\n')
    with pytest.raises(ValueError, match="dqn"):
        TrainConfig.from_toml(str(bad))
    with pytest.raises(ValueError, match="does not exist"):
        TrainConfig.from_toml(str(tmp_path / "missing.toml"))


def test_zero_residual_is_exactly_the_base_controller():
    """A residual policy that adds nothing drives the seat exactly as its LQG base does."""
    env_kw = dict(duration_s=4.0, randomize=False, road="C")
    kw = {"r_force": 0.001, "q_travel": 502.0}
    ref = rollout("ridegym/ActiveSeat-v0", "lqg", episodes=2, seed=3, env_kwargs=env_kw, controller_kwargs=kw,
                  window_s=(1.0, None))
    res = rollout("ridegym/ActiveSeat-v0", lambda env: SeatPolicy(_Zero(), base=LQG.for_env(env, **kw),
                                                                   residual_scale=0.3),
                  episodes=2, seed=3, env_kwargs=env_kw, window_s=(1.0, None))
    np.testing.assert_allclose(res["ride_index"], ref["ride_index"], rtol=1e-12)
    assert res["ride_index"][0] > 0.05


def test_training_wrapper_with_zero_action_matches_the_base_rewards():
    cfg = default_config("ppo")
    cfg.n_envs = 2
    cfg.paired_baseline = False  # the plain rewards (the paired ones are tested below)
    cfg.env = dict(cfg.env, duration_s=2.0)
    venv, raw = make_training_env(cfg, seed=5)
    obs = venv.reset()
    assert obs.shape == (2, venv.observation_space.shape[0]) and obs.shape[1] > 5
    rewards = []
    for _ in range(150):
        obs, r, done, infos = venv.step(np.zeros((2, 1)))
        rewards.append(r)
    assert np.all(np.isfinite(rewards)) and np.mean(rewards) < 0
    # the same episodes driven by the base controller alone (the recipe's: the adaptive LQG), stepped by hand
    env = SB3SeatVecEnv(num_envs=2, seat="active", **cfg.env)
    env.seed(5)
    ctrl = build_base(cfg, env)
    o = env.reset()
    state = None
    ref = []
    for k in range(150):
        a, state = ctrl.predict(o, state=state, episode_start=np.full(2, k == 0))
        o, r, d, _ = env.step(a)
        ref.append(r)
    np.testing.assert_allclose(np.array(rewards), np.array(ref), rtol=1e-5, atol=1e-7)


def test_paired_baseline_cancels_the_road_and_keeps_the_residuals_effect():
    """Common random numbers: with a zero residual the shadow (base alone, same human and road)
    earns the same reward, so the paired return is ~0 while the plain one is about -20 per 2 s.
    A constant residual's paired return is its plain return minus the base's."""
    cfg = default_config("ppo")
    cfg.n_envs = 3
    # road C at 120 km/h for all three (the recipe's other randomisation would put a copy on a rough road,
    # where the residual fades with the base's schedule and a push may even help)
    cfg.env = dict(cfg.env, duration_s=2.0, randomize={"human": "gaussian", "sigma": 0.05})
    cfg.paired_baseline = True
    returns = {}
    for paired in (True, False):
        for push in (0.0, 0.5):
            cfg.paired_baseline = paired
            venv, raw = make_training_env(cfg, seed=11)
            venv.reset()
            total = np.zeros(3)
            for _ in range(200):  # one full episode; the shadow restarts with the next one
                _, r, done, _ = venv.step(np.full((3, 1), push))
                total += r
            assert done.all()
            returns[paired, push] = total
    plain0, plain1 = returns[False, 0.0], returns[False, 0.5]
    assert np.all(plain0 < -1.0)
    assert np.all(np.abs(returns[True, 0.0]) < 1e-4 * np.abs(plain0))  # only the sensor noise differs
    np.testing.assert_allclose(returns[True, 0.5], plain1 - plain0, rtol=1e-3, atol=1e-3)
    assert np.all(returns[True, 0.5] < 0)  # a constant 135 N push costs comfort
    # after the automatic reset the shadow replays the new episodes (a second zero-residual episode)
    cfg.paired_baseline = True
    venv, raw = make_training_env(cfg, seed=11)
    venv.reset()
    for _ in range(200):
        venv.step(np.full((3, 1), 0.5))
    total = np.zeros(3)
    for _ in range(200):
        _, r, _, _ = venv.step(np.zeros((3, 1)))
        total += r
    assert np.all(np.abs(total) < 1e-4 * np.abs(plain0))
    with pytest.raises(ValueError, match="paired_baseline needs a base"):
        TrainConfig.from_dict({"paired_baseline": True, "base": "none"})


def test_relative_paired_reward_is_the_difference_over_the_shadows_mean_cost():
    """paired_reward = "relative": each step's paired reward divided by the shadow's mean cost so far in the
    episode, so that a residual's return is its relative effect whatever the road's roughness."""
    cfg = default_config("ppo")
    cfg.n_envs = 2
    cfg.env = dict(cfg.env, duration_s=3.0, randomize={"human": "gaussian", "sigma": 0.05})
    runs = {}
    for paired, mode, push in ((False, "difference", 0.0), (True, "difference", 0.5), (True, "relative", 0.5)):
        cfg.paired_baseline, cfg.paired_reward = paired, mode
        venv, _ = make_training_env(cfg, seed=5)
        venv.reset()
        runs[paired, mode] = np.array([venv.step(np.full((2, 1), push))[1] for _ in range(250)])
    base_cost = -runs[False, "difference"]  # the base alone: its plain reward is minus its cost
    assert np.all(base_cost > 0)
    mean_so_far = np.cumsum(base_cost, axis=0) / np.arange(1, 251)[:, None]
    diff = runs[True, "difference"]
    assert np.all(diff.sum(axis=0) < 0)  # a constant push costs comfort
    k0 = int(round(2.0 / 0.01)) - 1  # the first 2 s (199 steps at 100 Hz) earn 0: the road is fading in
    assert np.all(runs[True, "relative"][:k0] == 0)
    np.testing.assert_allclose(runs[True, "relative"][k0:], diff[k0:] / mean_so_far[k0:], rtol=1e-3, atol=1e-9)
    with pytest.raises(ValueError, match="paired_reward"):
        TrainConfig.from_dict({"paired_reward": "ratio"})
    with pytest.raises(ValueError, match="needs paired_baseline"):
        TrainConfig.from_dict({"paired_reward": "relative", "base": "adaptive_lqg", "paired_baseline": False})


def test_washout_keeps_the_static_seat_position_the_bases():
    """A constant residual moves the seat off centre; through the washout filter (time constant
    1 s) it decays as exp(-t / 1 s), so 10 s later the seat is back where the base holds it."""
    low = np.zeros(1)
    applied = []
    for _ in range(300):  # 3 s at 100 Hz
        a, low = washout(np.ones(1), low, 1.0, 0.01)
        applied.append(a[0])
    assert applied[0] == pytest.approx(1 - 0.01 / 1.01)
    assert applied[100] == pytest.approx(np.exp(-1.0), rel=0.02)  # after 1 s: 1/e
    assert applied[-1] < 0.06
    offsets, dims = {}, {}
    for tau in (0.0, 1.0):
        cfg = default_config("ppo")  # on the plain LQG (q_travel 502): the washout's mechanics, not the base's
        cfg.n_envs, cfg.residual_washout_s = 2, tau
        cfg.base, cfg.base_kwargs = "lqg", {"r_force": 0.001, "q_travel": 502.0}
        cfg.env = dict(cfg.env, duration_s=12.0, road="flat", randomize={"human": "gaussian", "sigma": 0.05})
        cfg.env.pop("seat_params")
        venv, raw = make_training_env(cfg, seed=3)
        venv.reset()
        travel = []
        for _ in range(1200):
            obs, _, _, _ = venv.step(np.full((2, 1), 0.5))  # +225 N held
            travel.append(raw.core.observations()[:, 2])
        offsets[tau] = np.mean(travel[-200:])  # the last 2 s
        dims[tau] = venv.observation_space.shape[0]
    assert abs(offsets[0.0]) > 2e-3  # a held force moves the seat by millimetres
    assert abs(offsets[1.0]) < 0.05 * abs(offsets[0.0])
    assert dims[1.0] == dims[0.0] + 1  # the policy observes the filter's state
    # a loaded SeatPolicy filters its residual the same way
    class _Push:
        def predict(self, obs, deterministic=True):
            assert obs.shape[1] == dims[1.0]
            return np.full((len(obs), 1), 0.5, np.float32), None

    kw = {"r_force": 0.001, "q_travel": 502.0}
    res = rollout("ridegym/ActiveSeat-v0",
                  lambda env: SeatPolicy(_Push(), base=LQG.for_env(env, **kw), residual_scale=0.3, washout_s=1.0),
                  episodes=1, env_kwargs=dict(duration_s=12.0, road="flat", randomize=False), record=True)
    tr = res["record"]["travel"][0]
    np.testing.assert_allclose(np.mean(tr[-2000:]), offsets[1.0], atol=0.05 * abs(offsets[0.0]))
    with pytest.raises(ValueError, match="residual_washout_s"):
        TrainConfig.from_dict({"residual_washout_s": -1.0, "base": "lqg"})


def test_ppo_critic_learns_at_its_own_rate_and_saves_and_loads(tmp_path, monkeypatch):
    monkeypatch.setenv("SB3_LOGDIR", str(tmp_path / "sb3"))  # SB3's default logger folder: not a new one in /tmp
    """SeatPPO: a second optimiser group for the value network at critic_lr_scale x the
    (scheduled) learning rate; save/load keeps it; plain SB3 PPO zips still load."""
    import gymnasium as gym
    from stable_baselines3 import PPO

    from agents.rl.algorithms import SeatPPO

    env = gym.make("Pendulum-v1")
    m = SeatPPO("MlpPolicy", env, n_steps=64, batch_size=64, n_epochs=1, learning_rate=1e-4,
                critic_lr_scale=10.0, seed=0, device="cpu")
    groups = m.policy.optimizer.param_groups
    critic = {id(p) for p in list(m.policy.value_net.parameters()) + list(m.policy.mlp_extractor.value_net.parameters())}
    assert len(groups) == 2 and {id(p) for p in groups[1]["params"]} == critic
    assert not critic & {id(p) for p in groups[0]["params"]}
    m.learn(128)
    assert [g["lr"] for g in m.policy.optimizer.param_groups] == pytest.approx([1e-4, 1e-3])
    m.save(str(tmp_path / "m.zip"))
    again = SeatPPO.load(str(tmp_path / "m.zip"), device="cpu")
    assert again.critic_lr_scale == 10.0 and len(again.policy.optimizer.param_groups) == 2
    PPO("MlpPolicy", env, n_steps=64, device="cpu").save(str(tmp_path / "plain.zip"))
    assert len(SeatPPO.load(str(tmp_path / "plain.zip"), device="cpu").policy.optimizer.param_groups) == 1
    with pytest.raises(ValueError, match="critic_lr_scale"):
        SeatPPO("MlpPolicy", env, critic_lr_scale=0.0, device="cpu")
    with pytest.raises(ValueError, match="PPO option"):
        TrainConfig.from_dict({"algo": "sac", "algo_kwargs": {"critic_lr_scale": 3.0}})


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    out = str(tmp_path_factory.mktemp("run") / "tiny")
    cfg = default_config("ppo")
    cfg.timesteps, cfg.n_envs = 1024, 4
    cfg.algo_kwargs = dict(cfg.algo_kwargs, n_steps=128, batch_size=256, n_epochs=1)
    cfg.eval_freq, cfg.checkpoint_freq = 512, 512
    cfg.eval_humans, cfg.eval_duration_s = 2, 3.0
    cfg.env = dict(cfg.env, duration_s=2.0)
    summary = train(cfg, out, progress=False)
    return cfg, out, summary


def test_train_writes_model_statistics_config_curve_and_checkpoints(tiny_run):
    cfg, out, summary = tiny_run
    for name in ("config.toml", "model.zip", "normalization.json", "validation.csv", "training_curve.png",
                 "best/model.zip", "best/normalization.json", "best/config.toml"):
        assert os.path.isfile(os.path.join(out, name)), name
    assert os.path.isdir(os.path.join(out, "tb"))
    assert summary["timesteps"] >= cfg.timesteps
    assert any(d.startswith("step_") for d in os.listdir(os.path.join(out, "checkpoints")))
    assert TrainConfig.from_toml(os.path.join(out, "config.toml")).to_dict() == cfg.to_dict()
    with open(os.path.join(out, "validation.csv")) as f:
        lines = f.read().splitlines()
    assert lines[0].startswith("timesteps,wall_s,ride_mean") and len(lines) >= 3
    with pytest.raises(ValueError, match="already holds a run"):
        train(cfg, out, progress=False)


def test_best_checkpoint_minimises_the_selection_score(tiny_run):
    """best/ holds the qualifying validation row (no more end-stop hits than the passive seat on the same runs)
    with the lowest score (the recipe's: mean + worst ratio to the passive seat); mean + worst weighs the rough
    roads."""
    from agents.training.validation import qualifies

    cfg, out, _ = tiny_run
    with open(os.path.join(out, "validation.csv")) as f:
        rows = [r for r in csv.DictReader(f) if qualifies(r)]
    with open(os.path.join(out, "best", "validation.json")) as f:
        best = json.load(f)
    assert cfg.eval_select == "ratio+worst" and rows and all(r["ratio_mean"] not in ("", None) for r in rows)
    assert selection_score(best, cfg.eval_select) == pytest.approx(min(selection_score(r, cfg.eval_select)
                                                                       for r in rows))
    a = {"ride_mean": 0.21, "ride_max": 0.30, "ratio_mean": 0.5, "ratio_max": 1.2}  # better mean, worse rough road
    b = {"ride_mean": 0.22, "ride_max": 0.27, "ratio_mean": 0.6, "ratio_max": 1.0}
    assert selection_score(a) < selection_score(b)
    assert selection_score(a, "mean+worst") > selection_score(b, "mean+worst")
    assert selection_score(a, "ratio") < selection_score(b, "ratio")
    assert selection_score(a, "ratio+worst") > selection_score(b, "ratio+worst")
    assert qualifies({"end_stop_hits": "3", "passive_hits": "3"}) and not qualifies({"end_stop_hits": 1})
    with pytest.raises(ValueError, match="eval_select"):
        TrainConfig.from_dict({"eval_select": "median"})


def test_a_run_shorter_than_a_checkpoint_resumes_from_its_final_model(tmp_path):
    """A run that ended before its first checkpoint (issue 29: ``train --resume`` after a short run failed with
    "no checkpoint yet") continues from its final model, to the new total, its curve kept."""
    cfg = default_config("ppo")
    cfg.timesteps, cfg.n_envs = 512, 4
    cfg.algo_kwargs = dict(cfg.algo_kwargs, n_steps=128, batch_size=256, n_epochs=1)
    cfg.eval_freq, cfg.checkpoint_freq = 10 ** 6, 10 ** 6
    cfg.eval_humans, cfg.eval_duration_s = 2, 3.0
    cfg.env = dict(cfg.env, duration_s=2.0)
    out = str(tmp_path / "short")
    first = train(cfg, out, progress=False)
    assert not os.path.isdir(os.path.join(out, "checkpoints")) or not os.listdir(os.path.join(out, "checkpoints"))
    cfg.timesteps = 1024
    again = train(cfg, out, resume=True, progress=False)
    assert again["timesteps"] >= 1024 > first["timesteps"]
    with open(os.path.join(out, "validation.csv")) as f:
        steps = [int(r["timesteps"]) for r in csv.DictReader(f)]
    assert first["timesteps"] in steps and steps == sorted(set(steps)) and steps[-1] >= 1024


def test_a_resumed_run_ends_where_the_uninterrupted_one_does(tiny_run, tmp_path, monkeypatch):
    """Issue 30: the tiny run's recipe, interrupted (Ctrl-C) just after its first checkpoint, then resumed to the
    same total, ends on the uninterrupted run's numbers: the same validation table (the rows after the
    checkpoint measured again, none dropped) and the same final weights, bit for bit. The checkpoint keeps the
    actions applied (the environment's state, replayed into a fresh one) and the random generators' states;
    no warning says the resume is inexact."""
    import warnings

    from agents.rl.policy import load_model
    from agents.training.validation import ValidationCallback

    cfg, out, _ = tiny_run
    cut = str(tmp_path / "cut")
    keep = ValidationCallback._on_rollout_start

    def interrupted(self):
        keep(self)
        if os.path.isdir(os.path.join(self.out, "checkpoints")):
            raise KeyboardInterrupt  # as Ctrl-C right after the first checkpoint

    monkeypatch.setattr(ValidationCallback, "_on_rollout_start", interrupted)
    with pytest.raises(KeyboardInterrupt):
        train(cfg, cut, progress=False)
    monkeypatch.undo()
    ckpts = os.listdir(os.path.join(cut, "checkpoints"))
    assert len(ckpts) == 1 and not os.path.isfile(os.path.join(cut, "model.zip"))
    with open(os.path.join(out, "validation.csv")) as f:
        full = [int(r["timesteps"]) for r in csv.DictReader(f)]
    assert any(t > int(ckpts[0][5:]) for t in full[:-1])  # a row after the checkpoint, to be measured again
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        train(cfg, cut, resume=True, progress=False)

    def table(folder):
        with open(os.path.join(folder, "validation.csv")) as f:
            return [{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(f)]

    assert [int(r["timesteps"]) for r in table(cut)] == full
    assert table(cut) == table(out)
    a = load_model(os.path.join(out, "model.zip"), "ppo").policy.state_dict()
    b = load_model(os.path.join(cut, "model.zip"), "ppo").policy.state_dict()
    assert a.keys() == b.keys() and all(bool((a[k] == b[k]).all()) for k in a)


def test_resume_continues_from_the_last_checkpoint(tiny_run):
    cfg, out, _ = tiny_run
    import copy

    ckpts = sorted(os.listdir(os.path.join(out, "checkpoints")))
    with open(os.path.join(out, "checkpoints", ckpts[-1], "progress.json")) as f:
        progress = json.load(f)
    assert progress["timesteps"] == int(ckpts[-1][5:]) and progress["wall_s"] > 0
    more = copy.deepcopy(cfg)
    more.timesteps = 2048
    summary = train(more, out, resume=True, progress=False)
    assert summary["timesteps"] >= 2048
    # the curve is measured again beyond the checkpoint: steps rise strictly, and so does the wall time
    with open(os.path.join(out, "validation.csv")) as f:
        rows = list(csv.DictReader(f))
    steps = [int(r["timesteps"]) for r in rows]
    walls = [float(r["wall_s"]) for r in rows]
    assert steps == sorted(set(steps)) and max(steps) >= 2048
    assert all(b >= a for a, b in zip(walls, walls[1:]))
    other = copy.deepcopy(more)
    other.seed = 99
    with pytest.raises(ValueError, match="differs"):
        train(other, out, resume=True, progress=False)
    # a finished run is not resumed: that would cut its last validation rows and overwrite its final model
    with open(os.path.join(out, "validation.csv")) as f:
        before = f.read()
    with pytest.raises(ValueError, match="finished"):
        train(more, out, resume=True, progress=False)
    with open(os.path.join(out, "validation.csv")) as f:
        assert f.read() == before


def test_trained_policy_loads_and_mismatched_spaces_are_refused(tiny_run):
    """The best/ folder, loaded as a policy, scores on the validation episodes exactly what training
    measured for it (best/validation.json): model, statistics and base rebuilt faithfully."""
    cfg, out, _ = tiny_run
    with open(os.path.join(out, "best", "validation.json")) as f:
        measured = json.load(f)
    again = validate_policy(lambda env: load_policy(os.path.join(out, "best"), env), cfg, validation_members(cfg))
    assert again["ride_mean"] == pytest.approx(measured["ride_mean"], rel=1e-9)
    assert again["end_stop_hits"] == measured["end_stop_hits"]
    with pytest.raises(ValueError, match="expects observations of shape"):
        rollout("ridegym/ActiveSeat-v0", out, episodes=1, env_kwargs=dict(duration_s=3.0, preview_m=(1.0,)))


def test_shipped_policy_is_complete_and_drives_the_seat():
    folder = default_policy_path()
    for name in ("config.toml", "model.zip", "normalization.json", "validation.csv", "TRAINED.json"):
        assert os.path.isfile(os.path.join(folder, name)), name
    with open(os.path.join(folder, "TRAINED.json")) as f:
        info = json.load(f)
    assert info["wall_s"] <= 3600
    assert len(info["benchmark"]["per_seed_iqm"]) >= 3  # several seeds, published with the policy
    assert os.path.isfile(os.path.join(folder, "benchmark.json"))
    seat = {"seat_params": SeatParams(damping=1131.3708498984765)}
    kw = dict(duration_s=8.0, randomize=False)
    res = rollout("ridegym/ActiveSeat-v0", "rl", episodes=2, seed=0, window_s=(2.0, None), env_kwargs=kw)
    base = rollout("ridegym/ActiveSeat-v0", "adaptive_lqg", episodes=2, seed=0, window_s=(2.0, None),
                   env_kwargs={**kw, **seat})
    passive = rollout("ridegym/ActiveSeat-v0", "passive", episodes=2, seed=0, window_s=(2.0, None),
                      env_kwargs={**kw, **seat})
    assert max(res["end_stop_hits"]) == 0
    assert np.mean(res["ride_index"]) < 0.75 * np.mean(passive["ride_index"])
    # a residual on the adaptive LQG: close to it, not something else
    assert abs(np.mean(res["ride_index"]) / np.mean(base["ride_index"]) - 1) < 0.2


def test_shipped_policy_keeps_its_numbers_on_the_reports_road():
    """Regression: on the report's road (seed 0, 60 km/h, 50 s, window 5-50 s), nominal human, sedan, on the
    seat it was trained with (the passive seat's damper, applied by rollout itself): the shipped RL seat
    scores 0.1788 on road C against 0.2006 for its base, the adaptive LQG, and rides road E exactly as the
    passive seat does (its schedule has fallen back; README and TRAINING.md quote these)."""
    seat = {"seat_params": SeatParams(damping=1131.3708498984765)}
    out = {}
    for road in "CE":
        kw = dict(duration_s=50.0, randomize=False, road=road)
        out[road] = [rollout("ridegym/ActiveSeat-v0", c, episodes=1, seed=0, env_kwargs=k,
                             options={"road_seed": 0})
                     for c, k in (("rl", kw), ("adaptive_lqg", {**kw, **seat}), ("passive", {**kw, **seat}))]
    rl, base, _ = out["C"]
    assert rl["ride_index"][0] == pytest.approx(0.1788, abs=3e-4)
    assert base["ride_index"][0] == pytest.approx(0.2006, abs=3e-4)
    assert rl["end_stop_hits"] == [0] and rl["force_max_n"][0] < SeatParams().force_max
    rl, _, passive = out["E"]
    assert rl["ride_index"][0] == pytest.approx(passive["ride_index"][0], rel=1e-4)


def test_textbook_vehicle_reproduces_ridegym_0_2():
    """The old plant under its own name: the policy of ridegym 0.2 on the textbook vehicle scores what it
    scored there (0.26820273683700435 against the LQG's 0.2748 on the report's road): bit for bit in our
    runs up to 0.6.1; to 3e-5 since 0.7, whose step (exponential RK4, one step per 1 ms instead of two
    RK4 steps) moved it by 6.5e-6 (0.26820447), the size of either integrator's error on this road."""
    kw = dict(duration_s=50.0, randomize=False, road="C", vehicle="textbook")
    folder = str(Path(agents.__file__).parent / "policies" / "rl-textbook")
    old = rollout("ridegym/ActiveSeat-v0", folder, episodes=1, seed=0, env_kwargs=kw,
                  options={"road_seed": 0})
    lqg = rollout("ridegym/ActiveSeat-v0", "lqg", episodes=1, seed=0, env_kwargs=kw, options={"road_seed": 0},
                  controller_kwargs={"q_travel": 316.98, "r_force": 0.001})
    assert old["ride_index"][0] == pytest.approx(0.26820273683700435, rel=3e-5)
    assert lqg["ride_index"][0] == pytest.approx(0.2748, abs=5e-5)


def test_travel_penalty_is_the_squared_excess_over_the_margin():
    kw = dict(duration_s=3.0, randomize=False, road="E", endstop_penalty=0.0)
    plain = SeatVectorEnv(num_envs=1, **kw)
    pen = SeatVectorEnv(num_envs=1, travel_penalty=2.0, travel_margin=0.25, **kw)
    plain.reset(seed=1)
    pen.reset(seed=1)
    seen = 0
    for _ in range(200):
        a = np.full((1, 1), 0.3)
        _, r0, *_ = plain.step(a)
        obs, r1, *_ = pen.step(a)
        x = abs(float(pen.core.last_sensors[0, 2])) / 0.040
        want = 2.0 * (max(x - 0.25, 0.0) / 0.75) ** 2
        assert float(r0[0] - r1[0]) == pytest.approx(want, rel=1e-9, abs=1e-12)
        seen += want > 0
    assert seen > 10  # the push of 450 N takes the seat beyond the margin
    with pytest.raises(ValueError, match="travel_margin"):
        SeatVectorEnv(num_envs=1, travel_margin=1.0)


@pytest.mark.parametrize("algo", ["sac", "td3"])
def test_off_policy_algorithms_train_from_their_configs(tmp_path, algo):
    cfg = default_config(algo)
    cfg.timesteps, cfg.n_envs = 400, 4
    cfg.algo_kwargs = dict(cfg.algo_kwargs, learning_starts=100, buffer_size=5000, batch_size=64)
    cfg.eval_freq, cfg.checkpoint_freq = 10 ** 6, 10 ** 6
    cfg.eval_humans, cfg.eval_duration_s = 2, 3.0
    cfg.env = dict(cfg.env, duration_s=2.0)
    out = str(tmp_path / algo)
    train(cfg, out, progress=False)
    # the saved final model scores what training's last validation measured for it
    with open(os.path.join(out, "validation.csv")) as f:
        last = list(csv.DictReader(f))[-1]
    again = validate_policy(lambda env: load_policy(out, env), cfg, validation_members(cfg))
    assert again["ride_mean"] == pytest.approx(float(last["ride_mean"]), rel=1e-6)


def test_residual_fades_out_towards_the_end_stops():
    obs = np.zeros((5, 5))
    obs[:, 2] = [0.0, 0.019, -0.027, 0.034, -0.05]  # travel, m (stroke 40 mm)
    w = residual_weight(obs, (0.5, 0.85), 0.040)
    np.testing.assert_allclose(w, [1.0, 1.0, (0.85 - 0.675) / 0.35, 0.0, 0.0], atol=1e-12)
    assert residual_weight(obs, (), 0.040) == 1.0
    with pytest.raises(ValueError, match="residual_fade"):
        TrainConfig.from_dict({"residual_fade": [0.9, 0.5]})


@pytest.mark.parametrize("recipe", ["rl", "rl-preview", "rl-scratch"])
def test_the_issue_26_recipes_start_from_their_base_and_replay_it_in_the_shadow(recipe):
    """The recipes of agents/configs (rl: a residual on the no-road MPC; rl-preview: on the preview MPC, the preview
    in the observation; rl-scratch: the whole force from the policy, the passive seat as the reward's reference)
    load, and with a zero action each training copy is its base (the shadow drives the same plant with the base
    alone), so the relative paired reward is ~0 after its warm-up, where a push earns a clearly negative one."""
    from agents.rl.config import CONFIG_DIR

    cfg = TrainConfig.from_toml(os.path.join(CONFIG_DIR, f"{recipe}.toml"))
    cfg.n_envs = 2
    cfg.env = dict(cfg.env, duration_s=3.0, randomize={"human": "gaussian", "road_classes": ["C"],
                                                       "speed_kmh": [60.0, 60.0], "body_mass_kg": [55.0, 100.0],
                                                       "weighed": 0.5, "actuator_tau_s": [0.008, 0.010]})
    # (a small lag error only: the preview MPC is not robust to a large one, and on its unstable ride the last bit
    # of the residual's zero, added in the solve, grows to 0.7 of a step's relative reward within 3 s)
    total = {}
    for push in (0.0, 0.3):
        venv, raw = make_training_env(cfg, seed=5)
        obs = venv.reset()
        if recipe == "rl-preview":
            assert obs.shape[1] > 5 + len(cfg.env["preview_s"])  # the preview in the policy's observation
        total[push] = np.zeros(2)
        for _ in range(300):
            _, r, _, _ = venv.step(np.full((2, 1), push))
            total[push] += r
    assert np.all(np.abs(total[0.0]) < 1e-4) and np.all(total[0.3] < -1.0), total  # float32 rewards


def test_a_road_scaled_residual_is_in_units_of_the_floors_acceleration():
    """residual_road_scaled: the residual is weighted by the running r.m.s. of the floor's vertical acceleration
    over 4 m/s^2 (capped at 1), kept in the residual's state after the base's: on a flat road the residual is
    nothing (the floor barely moves: 1e-12 of the force limit), on road C (floor 0.94 m/s^2 r.m.s.) it is about a quarter of what it is on road E, and
    the weight is the running r.m.s. of the observed floor acceleration."""
    from agents.rl.residual import FLOOR_REFERENCE_MS2, FLOOR_WINDOW_S, residual_step
    from agents.seats.rollout import make_env

    totals = {}
    for road in ("flat", "C", "E"):
        env = make_env("ridegym/ActiveSeat-v0", 1, duration_s=3.0, randomize=False, road=road, speed_kmh=80.0)
        obs, _ = env.reset(seed=2)
        base = build_base(TrainConfig(base="skyhook"), env)
        k = base.state_size()
        state, plain, ms = np.zeros((1, k + 1)), np.zeros((1, k)), 0.0
        gap = []
        for _ in range(250):
            o = np.asarray(obs, float)
            ms += (0.01 / (FLOOR_WINDOW_S + 0.01)) * (o[0, 1] ** 2 - ms)
            total, state = residual_step(base, o, state, np.array([1.0]), 0.1, road_scaled=True)
            alone, plain = base.act(o, plain)
            gap.append(float(total[0] - alone[0]))
            obs, *_ = env.step(np.clip(total, -1, 1).reshape(1, 1).astype(np.float32))
            plain = state[:, :k].copy()  # the base's own state follows the applied force
        assert state[0, k] == pytest.approx(ms, rel=1e-9)
        assert gap[-1] == pytest.approx(0.1 * min(np.sqrt(ms) / FLOOR_REFERENCE_MS2, 1.0), rel=1e-6)
        totals[road] = abs(gap[-1])
    assert totals["flat"] < 1e-12 and 0.15 < totals["C"] / totals["E"] < 0.4
    with pytest.raises(ValueError, match="residual_road_scaled needs a base"):
        TrainConfig.from_dict({"residual_road_scaled": True, "base": "none"})
