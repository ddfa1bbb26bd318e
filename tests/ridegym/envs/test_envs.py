"""Gymnasium environments: API conformance, reward identity, seeding, randomisation, vector forms."""

import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest

import ridegym  # noqa: F401  (registers the environments)
from ridegym import kernel
from ridegym.envs import SeatVectorEnv
from ridegym.envs.sb3 import SB3SeatVecEnv

IDS = ["ridegym/ActiveSeat-v0", "ridegym/SemiActiveSeat-v0"]


def test_registered_without_import():
    code = ("import gymnasium as gym; e = gym.make('ridegym:ridegym/ActiveSeat-v0'); "
            "print(e.reset(seed=0)[0].shape)")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "(5,)" in p.stdout


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_passes_without_warnings(env_id):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make(env_id, duration_s=1.0).unwrapped)
        sb3_check_env(gym.make(env_id, duration_s=1.0).unwrapped)


def test_episode_mean_reward_is_squared_ride_index():
    env = gym.make("ridegym/ActiveSeat-v0", duration_s=3.0, endstop_penalty=0.0)
    obs, info = env.reset(seed=1)
    rewards = []
    rng = np.random.default_rng(0)
    done = False
    while not done:
        obs, r, term, trunc, info = env.step(rng.uniform(-0.3, 0.3, 1).astype(np.float32))
        rewards.append(r)
        done = term or trunc
    assert trunc and len(rewards) == 300
    assert -np.mean(rewards) == pytest.approx(info["ride_index"] ** 2, rel=1e-9)
    assert set(info["weighted_acc"]) == set(ridegym.comfort.COMPONENT_NAMES)
    assert set(info["human"]) == set(ridegym.human.STIFFNESS_DAMPING)


def test_same_seed_same_trajectory_single_and_vector():
    env = gym.make("ridegym/ActiveSeat-v0", duration_s=1.0)
    venv = gym.make_vec("ridegym/ActiveSeat-v0", num_envs=3, duration_s=1.0)
    o1, i1 = env.reset(seed=12)
    ov, iv = venv.reset(seed=10)  # member 2 is seeded 12
    np.testing.assert_array_equal(o1, ov[2])
    assert i1["human"]["k1"] == iv["human"]["k1"][2]
    for k in range(40):
        a = np.full((3, 1), 0.5 * np.sin(k / 7), np.float32)
        o1, r1, *_ = env.step(a[2])
        ov, rv, *_ = venv.step(a)
        assert r1 == pytest.approx(rv[2], rel=1e-12, abs=0)
    np.testing.assert_array_equal(o1, ov[2])
    again = gym.make("ridegym/ActiveSeat-v0", duration_s=1.0)
    o2, _ = again.reset(seed=12)
    for k in range(40):
        o2, *_ = again.step(np.array([0.5 * np.sin(k / 7)], np.float32))
    np.testing.assert_array_equal(o1, o2)


def test_vector_next_step_autoreset():
    venv = SeatVectorEnv(num_envs=2, duration_s=0.05)
    venv.reset(seed=0)
    zeros = np.zeros((2, 1), np.float32)
    for _ in range(5):  # 0.05 s at 100 Hz
        _, _, term, trunc, _ = venv.step(zeros)
    assert trunc.all() and not term.any()
    obs, rew, term, trunc, info = venv.step(zeros)  # the reset step
    assert np.all(rew == 0) and not trunc.any()
    assert np.all(venv.core.steps == 0)


def test_sb3_vecenv_same_step_reset():
    v = SB3SeatVecEnv(num_envs=3, duration_s=0.05)
    v.seed(0)
    v.reset()
    for _ in range(5):
        obs, rew, done, infos = v.step(np.zeros((3, 1)))
    assert done.all()
    assert all("terminal_observation" in i and i["TimeLimit.truncated"] for i in infos)
    assert np.all(v.core.steps == 0)


def test_domain_randomisation_draws_and_fixing():
    venv = SeatVectorEnv(num_envs=400, duration_s=0.05)
    _, info = venv.reset(seed=3)
    k1 = info["human"]["k1"] / 66.6e3
    assert np.std(k1, ddof=1) == pytest.approx(0.05, rel=0.15)
    assert np.mean(k1) == pytest.approx(1.0, abs=0.01)
    assert np.all(np.abs(k1 - 1) <= 0.05 * 3 + 1e-12)
    env = gym.make("ridegym/ActiveSeat-v0", duration_s=0.1)
    _, info = env.reset(seed=0, options={"human": {"k1": 70000.0, "c3": 800.0}})
    assert info["human"]["k1"] == 70000.0 and info["human"]["c3"] == 800.0
    _, info_u = SeatVectorEnv(num_envs=400, duration_s=0.05, randomize={"human": "uniform", "width": 0.1}).reset(seed=0)
    u = info_u["human"]["k1"] / 66.6e3 - 1
    assert np.all(np.abs(u) <= 0.1) and np.std(u, ddof=1) == pytest.approx(0.1 / np.sqrt(3), rel=0.1)
    _, nominal = gym.make("ridegym/ActiveSeat-v0", randomize=False).reset(seed=0)
    assert nominal["human"]["k1"] == 66.6e3


@pytest.mark.parametrize("kwargs,match", [
    (dict(randomize={"sigma": -0.1}), "sigma"),
    (dict(randomize={"params": ("k1", "k99")}), "k99"),
    (dict(randomize={"road_classes": ("C", "Q")}), "'Q'"),
    (dict(road="Z"), "'Z'"),
    (dict(control_hz=300), "control_hz"),
    (dict(obs="pixels"), "obs"),
    (dict(flux=1), "flux"),
])
def test_bad_configuration_fails_at_construction(kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make("ridegym/ActiveSeat-v0", **kwargs)


def test_divergence_terminates_without_crash():
    env = gym.make("ridegym/ActiveSeat-v0", duration_s=1.0)
    env.reset(seed=0, options={"human": {"cT2": 2e4}})
    sim = env.unwrapped.core.sim
    sim.P[:, kernel.P_NEXP] = 0  # fault injection: the stiff head-neck mode left to RK4, past its stability limit
    for _ in range(50):
        obs, r, term, trunc, info = env.step(np.zeros(1, np.float32))
        if term:
            break
    assert term and info["diverged"] and r == -100.0
    assert np.all(np.isfinite(obs)) and env.observation_space.contains(obs)


def test_semiactive_action_maps_to_damping_range():
    env = gym.make("ridegym/SemiActiveSeat-v0", duration_s=0.1)
    env.reset(seed=0)
    _, _, _, _, lo = env.step(np.array([-1.0], np.float32))
    _, _, _, _, hi = env.step(np.array([1.0], np.float32))
    assert lo["damping"] == pytest.approx(100.0) and hi["damping"] == pytest.approx(3000.0)
    assert lo["actuator_force"] == 0.0


def test_render_rgb_array_side_view():
    env = gym.make("ridegym/ActiveSeat-v0", render_mode="rgb_array", duration_s=1.0)
    env.reset(seed=0)
    f0 = env.render()
    for _ in range(30):
        env.step(np.array([0.5], np.float32))
    f1 = env.render()
    assert f0.shape == f1.shape and f0.shape[2] == 3 and f0.dtype == np.uint8
    assert np.any(f0 != f1)
    env.close()


def test_options_and_preview_and_full_observation():
    env = gym.make("ridegym/ActiveSeat-v0", preview_m=(0.0, 2.0), obs="full", duration_s=0.5)
    obs, _ = env.reset(seed=0, options={"road": "E", "speed_kmh": 40.0})
    assert obs.shape == (5 + 2 + 21 + 40,)
    for _ in range(50):
        obs, *_ = env.step(np.zeros(1, np.float32))
    assert obs[5] != 0.0  # the road under the front wheel is class E
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"colour": 1})
    with pytest.raises(ValueError, match="speed_kmh"):
        env.reset(options={"speed_kmh": 500.0})


def test_a_timed_preview_reads_the_road_the_front_wheel_meets_later():
    """``preview_s``: the height tau s ahead (relative to the road under the front wheel now) is the rise the front
    wheel meets tau s later; the rear wheel's entry is the front wheel's road wheelbase / v earlier (relative); the
    speed is in m/s; with ``observe_mass`` the occupant's mass in kg. Works with the full observation."""
    from ridegym.envs import SeatVectorEnv

    taus = (0.0, 0.1, 0.3)
    wheelbase = SeatVectorEnv(num_envs=1, duration_s=1.0).core.wheelbase
    v_kmh = wheelbase / 0.15 * 3.6  # the rear wheel meets the front wheel's road 15 control steps later
    env = SeatVectorEnv(num_envs=2, preview_s=taus, observe_mass=True, obs="full", duration_s=3.0, road="E",
                        speed_kmh=v_kmh, randomize={"body_mass_kg": (55.0, 100.0)})
    obs, _ = env.reset(seed=3)
    core = env.core
    assert obs.shape == (2, 5 + 3 + 2 + 1 + 21 + 40)
    under = []  # the road under the front wheel at every control step
    seen = []
    for _ in range(150):
        under.append(core.sim.road_ahead(np.zeros(1))[:, 0].copy())
        seen.append(obs[:, 5:11].copy())
        obs, *_ = env.step(np.zeros((2, 1), np.float32))
    under, seen = np.array(under), np.array(seen)
    j = 40
    for i, tau in enumerate(taus):
        later = j + int(round(tau * 100))
        np.testing.assert_allclose(seen[j, :, i], under[later] - under[j], atol=2e-6)  # float32 observation
    np.testing.assert_allclose(seen[j, :, 3], under[j - 15] - under[j], atol=2e-6)
    assert np.all(seen[:, :, 4] == np.float32(v_kmh / 3.6))
    np.testing.assert_allclose(seen[0, :, 5], core.occupant_mass_kg, rtol=1e-6)
    assert np.ptp(core.occupant_mass_kg) > 0


def test_the_preview_sensor_has_a_reach_and_noise():
    """A production camera (15 m range, 30 ms latency, 2 mm noise) at 120 km/h: a reading 0.5 s (16.7 m) ahead is
    the height at the reach, 15 m less 1 m covered in the latency; its noise has the stated standard deviation."""
    from ridegym.envs import PreviewSensor, SeatVectorEnv

    ideal = SeatVectorEnv(num_envs=1, preview_s=(0.5,), duration_s=2.0, road="D", speed_kmh=120.0, randomize=False)
    cam = SeatVectorEnv(num_envs=1, preview_s=(0.5,), duration_s=2.0, road="D", speed_kmh=120.0, randomize=False,
                        preview_sensor=PreviewSensor(latency_s=0.03, range_m=15.0))
    ideal.reset(seed=0)
    cam.reset(seed=0)
    reach = 15.0 - 120 / 3.6 * 0.03
    for _ in range(30):
        o_cam, *_ = cam.step(np.zeros((1, 1), np.float32))
        ideal.step(np.zeros((1, 1), np.float32))
    want = cam.core.sim.road_ahead(np.array([reach])) - cam.core.sim.road_ahead(np.zeros(1))
    assert o_cam[0, 5] == pytest.approx(float(want[0, 0]), abs=1e-6)
    noisy = SeatVectorEnv(num_envs=1, preview_s=(0.0,), duration_s=2.0, road="D", randomize=False,
                          preview_sensor=PreviewSensor(noise_m=0.002))
    noisy.reset(seed=0)
    z = noisy.core.preview_reading(np.zeros((1, 4000))) - noisy.core.sim.road_ahead(np.zeros(1))
    assert np.std(z) == pytest.approx(0.002, rel=0.05)
    with pytest.raises(ValueError, match="preview_s"):
        SeatVectorEnv(num_envs=1, preview_s=(0.1, 6.0))
    with pytest.raises(ValueError, match="not both"):
        SeatVectorEnv(num_envs=1, preview_s=(0.1,), preview_m=(2.0,))
    with pytest.raises(ValueError, match="range_m"):
        PreviewSensor(range_m=0.0)


def test_an_async_vector_env_works_after_a_simulation_has_run_in_the_parent():
    """Gymnasium's ``AsyncVectorEnv`` forks its workers; after a parallel kernel has run in the parent (a batch of 64
    members), the children still step (numba's work-queue layer: GNU OpenMP aborted a forked child)."""
    code = ("import gymnasium as gym, numpy as np, ridegym\n"
            "ridegym.simulate(duration_s=2.0, window_s=None, params={'k1': np.full(64, ridegym.HumanParams().k1)})\n"
            "v = gym.make_vec('ridegym/ActiveSeat-v0', num_envs=4, vectorization_mode='async', duration_s=1.0)\n"
            "obs, _ = v.reset(seed=0)\n"
            "for _ in range(5):\n"
            "    obs, r, *_ = v.step(np.zeros((4, 1), np.float32))\n"
            "v.close()\n"
            "assert obs.shape == (4, 5) and np.all(np.isfinite(r))\n"
            "print('ok')\n")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0 and p.stdout.strip().endswith("ok"), p.stderr[-2000:]


def test_record_video_writes_a_file(tmp_path):
    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo

    env = RecordVideo(gym.make("ridegym/ActiveSeat-v0", render_mode="rgb_array", duration_s=0.3),
                      str(tmp_path), episode_trigger=lambda e: True)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, term, trunc, _ = env.step(np.zeros(1, np.float32))
        done = term or trunc
    env.close()
    videos = list(tmp_path.glob("*.mp4"))
    assert videos and videos[0].stat().st_size > 1000


def _keys(d, prefix=""):
    out = set()
    for k, v in d.items():
        if k.startswith("_"):
            continue
        out.add(prefix + k)
        if isinstance(v, dict):
            out |= _keys(v, prefix + k + ".")
    return out


def test_single_and_vector_environments_return_the_same_info_keys_and_values():
    env = gym.make("ridegym/ActiveSeat-v0", duration_s=0.5)
    venv = gym.make_vec("ridegym/ActiveSeat-v0", num_envs=2, duration_s=0.5)
    _, i1 = env.reset(seed=4)
    _, iv = venv.reset(seed=3)  # member 1 is seeded 4
    assert _keys(i1) == _keys(iv)
    a = np.array([0.3], np.float32)
    for _ in range(10):
        _, _, _, _, i1 = env.step(a)
        _, _, _, _, iv = venv.step(np.stack([a, a]))
    assert _keys(i1) == _keys(iv) >= {"ride_index", "penalties.endstop", "weighted_acc.hip_vertical", "road",
                                      "speed_kmh", "damping", "endstop_contact", "human.k1"}
    for key in _keys(i1):
        a1, av = i1, iv
        for part in key.split("."):
            a1, av = a1[part], av[part]
        if not isinstance(a1, dict):
            assert a1 == pytest.approx(av[1], rel=1e-12) if not isinstance(a1, str) else a1 == av[1], key
    assert all("_" + k in iv for k in iv if not k.startswith("_"))  # Gymnasium's masks


def test_reward_and_ride_index_follow_the_combination_rule():
    """combine="sum": the episode's ride index is the sum of the component values, and the reward's
    comfort term is the square of each step's summed value (one rule, comfort.overall_from_components)."""
    env = gym.make("ridegym/ActiveSeat-v0", duration_s=1.0, combine="sum", endstop_penalty=0.0)
    env.reset(seed=2)
    for _ in range(100):
        _, r, _, _, info = env.step(np.zeros(1, np.float32))
        comp = np.array([info["weighted_acc"][c.name] * c.factor for c in ridegym.comfort.COMPONENTS])
        assert -r == pytest.approx(comp.sum() ** 2, rel=1e-12)
    core = env.unwrapped.core
    ms = core.sim.ACC[0, kernel.A_SUM2:kernel.A_SUM2 + 5] / core.sim.ACC[0, kernel.A_N]
    assert info["ride_index"] == pytest.approx(float((np.sqrt(ms) * ridegym.comfort.FACTORS).sum()), rel=1e-12)
    with pytest.raises(ValueError, match="combine"):
        gym.make("ridegym/ActiveSeat-v0", combine="mean")


def test_vector_autoreset_integrates_exactly_like_a_fresh_single_environment():
    venv = SeatVectorEnv(num_envs=2, duration_s=0.3)
    venv.reset(seed=10)
    env = gym.make("ridegym/ActiveSeat-v0", duration_s=0.3)
    env.reset(seed=11)  # member 1
    a = np.full((2, 1), 0.2, np.float32)
    vec, single = [], []
    for _ in range(3 * 31 - 1):
        vec.append(venv.step(a)[1][1])
    for episode in range(3):
        if episode:
            single.append(0.0)  # the vector's reset step
            env.reset()
        single += [env.step(a[1])[1] for _ in range(30)]
    np.testing.assert_array_equal(vec, single[:len(vec)])


def test_bad_actions_and_sizes_are_refused():
    env = gym.make("ridegym/ActiveSeat-v0", duration_s=0.5)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="one value in"):
        env.step(np.zeros(3))
    with pytest.raises(ValueError, match="num_envs=0"):
        SB3SeatVecEnv(num_envs=0)
    with pytest.raises(ValueError, match="too stiff"):
        env.reset(options={"seat": ridegym.SeatParams(stiffness=1e14)})
    venv = gym.make("ridegym/ActiveSeat-v0", duration_s=np.int64(1))  # numpy numbers are numbers
    assert venv.unwrapped.core.max_steps == 100


def test_body_mass_in_domain_randomisation_and_reset_options():
    """randomize={"body_mass_kg": (55, 100)} draws occupants of that range (scaled humans); the reset option
    human={"body_mass": ...} fixes one, as params={"body_mass": ...} does in simulate."""
    from ridegym import human

    venv = SeatVectorEnv(num_envs=8, duration_s=0.5, randomize={"body_mass_kg": (55.0, 100.0), "sigma": 0.0})
    venv.reset(seed=3)
    masses = [human.body_mass(h) for h in venv.core.sim.human_params]
    assert min(masses) >= 55.0 and max(masses) <= 100.0 and np.std(masses) > 5.0
    env = gym.make("ridegym/ActiveSeat-v0", duration_s=0.5)
    env.reset(seed=0, options={"human": {"body_mass": 100.0}})
    h = env.unwrapped.core.sim.human_params[0]
    assert h == human.scaled(100.0)
    with pytest.raises(ValueError, match="body_mass_kg"):
        SeatVectorEnv(num_envs=1, randomize={"body_mass_kg": (55.0, 400.0)})


def test_a_slower_actuator_and_an_unweighed_occupant_change_the_plant_not_the_controllers_model():
    """The reset options ``seat`` and ``weighed_kg`` (and their randomisation) are model mismatches: the plant's
    actuator lag changes where the controller's model keeps the seat it was designed for, and the body mass the seat
    reads (by which the model-based seats pick their design) is the nominal occupant's, not the occupant's own.
    With the actuator idle (the passive seat) the lag changes nothing (to rounding); under the skyhook it changes the
    ride. The drawn seat and reading are part of the episode's options (a paired shadow replays them, whatever its
    own stream); they are drawn last, so the rest of an episode's draws are what they were without them."""
    from dataclasses import replace

    from agents import rollout
    from agents.control.registry import make_controller
    from ridegym.human import body_mass
    from ridegym.seat import SeatParams

    env = dict(duration_s=4.0, randomize=False, road="C", speed_kmh=80.0)
    slow = [{"road_seed": 5, "seat": SeatParams(actuator_tau=0.025)}]
    same = [{"road_seed": 5}]
    kw = dict(episodes=1, seed=0, env_kwargs=env, window_s=(1.0, None))
    p0, p1 = (rollout("ridegym/ActiveSeat-v0", "passive", member_options=m, **kw)["ride_index"][0] for m in (same, slow))
    s0, s1 = (rollout("ridegym/ActiveSeat-v0", "skyhook", member_options=m, **kw)["ride_index"][0] for m in (same, slow))
    assert p1 == pytest.approx(p0, rel=1e-9) and abs(s1 / s0 - 1) > 1e-3
    e = SeatVectorEnv(num_envs=1, duration_s=2.0, randomize=False)
    mpc = make_controller("mpc", e)
    e.core.reset_member(0, {"human": {"body_mass": 100.0}, "weighed_kg": 66.0, "seat": SeatParams(actuator_tau=0.02)})
    assert e.core.seat_params(0).actuator_tau == 0.02 and e.core.occupant_mass_kg[0] == 66.0
    assert mpc.bank[int(mpc.design_index(1)[0])] is mpc.bank[int(np.argmin(np.abs(mpc.masses - 66.0)))]
    with pytest.raises(ValueError, match="weighed_kg"):
        e.core.reset_member(0, {"weighed_kg": -3.0})
    with pytest.raises(ValueError, match="sensor_noise"):
        e.core.reset_member(0, {"sensor_noise": -1.0})

    rand = {"human": "gaussian", "body_mass_kg": [55.0, 100.0], "actuator_tau_s": [0.01, 0.03], "weighed": 0.5}
    e = SeatVectorEnv(num_envs=64, duration_s=1.0, randomize=rand)
    e.reset(seed=3)
    taus = np.array([e.core.seat_params(i).actuator_tau for i in range(64)])
    own = np.array([body_mass(e.core.human_params(i)) for i in range(64)])
    read = np.array([e.core.episode_options[i]["weighed_kg"] for i in range(64)])
    np.testing.assert_array_equal(read, e.core.occupant_mass_kg)  # what was read, so a replay reads it too
    assert np.all((taus >= 0.01) & (taus <= 0.03)) and 10 < np.sum(read == own) < 54
    assert np.all((read == own) | (read == 66.0))
    assert all(e.core.episode_options[i]["seat"] == replace(SeatParams(), actuator_tau=taus[i]) for i in range(64))
    twin = SeatVectorEnv(num_envs=64, duration_s=1.0, randomize=rand)
    twin.reset(seed=99)  # another stream: a replay of the options gives the same plant and reading
    for i in range(64):
        twin.core.reset_member(i, e.core.episode_options[i])
    np.testing.assert_array_equal(twin.core.occupant_mass_kg, e.core.occupant_mass_kg)
    assert [twin.core.seat_params(i) for i in range(64)] == [e.core.seat_params(i) for i in range(64)]
    # the plant's draws come last: the first episode's occupant, road and speed are what they were without them
    plain = SeatVectorEnv(num_envs=4, duration_s=1.0, randomize={"human": "gaussian", "body_mass_kg": [55.0, 100.0]})
    plain.reset(seed=3)
    for i in range(4):
        for key in ("human", "road", "road_seed", "speed_kmh"):
            assert plain.core.episode_options[i][key] == e.core.episode_options[i][key]
    with pytest.raises(ValueError, match="actuator_tau_s"):
        SeatVectorEnv(num_envs=1, randomize={"actuator_tau_s": [0.03, 0.01]})
