"""Classic controllers on the environments: interface, physics, model-based designs."""

import math
import os
from pathlib import Path

import numpy as np
import pytest

from agents import LQG, LQR, AdaptiveLQG, Passive, Skyhook, rollout
from ridegym.envs import SeatVectorEnv
from ridegym.seat import SeatParams

KW = dict(duration_s=12.0, randomize=False)


def test_predict_matches_sb3_signature():
    env = SeatVectorEnv(num_envs=2, **KW)
    obs, _ = env.reset(seed=0)
    sky = Skyhook(env.core, c_sky=1000.0)
    a, s = sky.predict(obs)
    assert a.shape == (2, 1) and a.dtype == np.float32 and s.shape == (2, 2)
    a1, s1 = sky.predict(obs[0], state=None, episode_start=np.array([True]), deterministic=True)
    assert a1.shape == (1,)


def test_control_beats_the_passive_seat_on_the_nominal_human():
    res = {}
    for name, extra in (("passive", {}), ("skyhook", {}), ("lqg", {}), ("lqr", {"obs": "full"})):
        ck = {"c_sky": 1400.0} if name == "skyhook" else {"q_travel": 1000.0} if name in ("lqr", "lqg") else {}
        r = rollout("ridegym/ActiveSeat-v0", name, episodes=2, seed=0, env_kwargs={**KW, **extra},
                    controller_kwargs=ck)
        assert not any(r["diverged"])
        res[name] = r
    p = res["passive"]["ride_index_mean"]
    assert res["skyhook"]["ride_index_mean"] < 0.9 * p
    assert res["lqg"]["ride_index_mean"] < 0.9 * p
    assert res["lqr"]["ride_index_mean"] < res["lqg"]["ride_index_mean"] * 1.02  # full state is no worse
    assert max(res["lqr"]["force_max_n"]) <= 1500.0 + 1e-6


def test_controller_errors():
    env = SeatVectorEnv(num_envs=1, **KW)
    with pytest.raises(ValueError, match="obs='full'"):
        LQR(env.core)
    semi = SeatVectorEnv(num_envs=1, seat="semiactive", **KW)
    with pytest.raises(ValueError, match="semiactive"):
        LQG(semi.core)
    with pytest.raises(ValueError, match="unknown controller"):
        rollout("ridegym/ActiveSeat-v0", "fuzzy", episodes=1, env_kwargs=KW)
    assert Passive(semi.core).predict(np.zeros(5))[0][0] == -1.0


def test_rollout_accepts_an_sb3_policy_file_and_checks_its_spaces(tmp_path):
    from stable_baselines3 import PPO

    from ridegym.envs.sb3 import SB3SeatVecEnv

    model = PPO("MlpPolicy", SB3SeatVecEnv(num_envs=1, duration_s=0.5), n_steps=16, batch_size=16,
                policy_kwargs={"net_arch": [8]}, device="cpu")
    path = tmp_path / "policy.zip"
    model.save(path)
    res = rollout("ridegym/ActiveSeat-v0", str(path), episodes=2, seed=0, window_s=(1.0, None),
                  env_kwargs=dict(duration_s=3.0, randomize=False))
    # the file acts exactly as the model it was saved from
    direct = rollout("ridegym/ActiveSeat-v0", model, episodes=2, seed=0, window_s=(1.0, None),
                     env_kwargs=dict(duration_s=3.0, randomize=False))
    np.testing.assert_allclose(res["ride_index"], direct["ride_index"], rtol=1e-12)
    with pytest.raises(ValueError, match="expects observations of shape"):
        rollout("ridegym/ActiveSeat-v0", str(path), episodes=1,
                env_kwargs=dict(duration_s=3.0, preview_m=(1.0,)))


def test_end_stop_guard_keeps_the_lqg_out_of_the_limit_cycle_on_a_rough_road():
    """Without the guard, an end-stop contact on road D starts a saturated limit cycle; with it, none.

    On the textbook vehicle, where the LQG tuned on road C meets its end-stops on road D (the sedan
    puts less of road D into the stroke at this gain)."""
    env_kw = dict(duration_s=10.0, randomize=False, road="D", vehicle="textbook")
    kw = {"q_travel": 502.0, "r_force": 0.001}
    bare = rollout("ridegym/ActiveSeat-v0", "lqg", episodes=4, seed=0, env_kwargs=env_kw, window_s=(2.0, None),
                   controller_kwargs={**kw, "endstop_guard": None, "innovation_gate": None})
    guarded = rollout("ridegym/ActiveSeat-v0", "lqg", episodes=4, seed=0, env_kwargs=env_kw, window_s=(2.0, None),
                      controller_kwargs=kw)
    passive = rollout("ridegym/ActiveSeat-v0", "passive", episodes=4, seed=0, env_kwargs=env_kw,
                      window_s=(2.0, None))
    assert max(bare["ride_index"]) > 3.0  # slamming between the stops
    assert max(guarded["ride_index"]) < max(passive["ride_index"])
    assert max(guarded["force_max_n"]) <= 1500.0 + 1e-9


def test_innovation_gate_keeps_the_lqg_estimate_through_end_stop_contacts():
    """Tuned on road C and driven on road D, the ungated LQG's Kalman estimate breaks at an end-stop
    contact and the force saturates into a limit cycle; clipping the innovations at 3 sigma keeps it
    out, and on road C (no contacts) the gate changes nothing. (The textbook vehicle: the case where the
    LQG tuned on road C meets its end-stops on road D.)"""
    kw = {"q_travel": 316.98, "r_force": 0.001}
    rough = dict(duration_s=30.0, randomize=False, road="D", vehicle="textbook")
    bare = rollout("ridegym/ActiveSeat-v0", "lqg", episodes=3, seed=0, env_kwargs=rough, window_s=(2.0, None),
                   controller_kwargs={**kw, "innovation_gate": None})
    gated = rollout("ridegym/ActiveSeat-v0", "lqg", episodes=3, seed=0, env_kwargs=rough, window_s=(2.0, None),
                    controller_kwargs=kw)
    assert max(bare["ride_index"]) > 5.0
    assert max(gated["ride_index"]) < 2.0
    smooth = dict(duration_s=10.0, randomize=False, road="C", vehicle="textbook")
    a = rollout("ridegym/ActiveSeat-v0", "lqg", episodes=3, seed=0, env_kwargs=smooth, controller_kwargs=kw)
    b = rollout("ridegym/ActiveSeat-v0", "lqg", episodes=3, seed=0, env_kwargs=smooth,
                controller_kwargs={**kw, "innovation_gate": None})
    np.testing.assert_allclose(a["ride_index"], b["ride_index"], rtol=1e-3)
    with pytest.raises(ValueError, match="innovation_gate"):
        rollout("ridegym/ActiveSeat-v0", "lqg", episodes=1, env_kwargs=smooth,
                controller_kwargs={**kw, "innovation_gate": -1.0})


OFF = {"rms_soft": math.inf, "disp_soft": math.inf, "travel_soft": math.inf}


def test_adaptive_lqg_is_the_lqg_on_smooth_roads_and_the_passive_seat_on_rough_ones():
    """With its schedule off the adaptive LQG is the LQG exactly; fully engaged, on the tuned passive seat's
    hardware, it is that passive seat (the actuator idles)."""
    kw = dict(duration_s=10.0, randomize=False, road="B")
    lqg = rollout("ridegym/ActiveSeat-v0", "lqg", episodes=2, seed=0, env_kwargs=kw,
                  controller_kwargs={"q_travel": 200.0, "r_force": 0.001})
    never = rollout("ridegym/ActiveSeat-v0", "adaptive_lqg", episodes=2, seed=0, env_kwargs=kw,
                    controller_kwargs={"q_travel": 200.0, "occupant_masses_kg": None, "road_class": None,
                                       **OFF})
    np.testing.assert_allclose(never["ride_index"], lqg["ride_index"], rtol=1e-12)
    seat = SeatParams(damping=1131.0)
    rough = dict(duration_s=20.0, randomize=False, road="E", seat_params=seat)
    passive = rollout("ridegym/ActiveSeat-v0", "passive", episodes=1, seed=0, env_kwargs=rough,
                      options={"road_seed": 0})
    always = rollout("ridegym/ActiveSeat-v0", "adaptive_lqg", episodes=1, seed=0, env_kwargs=rough,
                     options={"road_seed": 0}, controller_kwargs={"rms_soft": 0.0, "rms_stiff": 1e-9})
    assert always["ride_index"][0] == pytest.approx(passive["ride_index"][0], rel=1e-9)
    assert always["force_max_n"][0] < 1e-9
    plain = rollout("ridegym/ActiveSeat-v0", "lqg", episodes=1, seed=0, env_kwargs=rough, options={"road_seed": 0},
                    controller_kwargs={"q_travel": 200.0, "r_force": 0.001})
    assert plain["ride_index"][0] > 1.5 * passive["ride_index"][0]  # what the schedule avoids
    with pytest.raises(ValueError, match="rms_soft"):
        rollout("ridegym/ActiveSeat-v0", "adaptive_lqg", episodes=1, env_kwargs=kw,
                controller_kwargs={"rms_soft": 2.0, "rms_stiff": 1.0})
    with pytest.raises(ValueError, match="occupant_masses_kg"):
        rollout("ridegym/ActiveSeat-v0", "adaptive_lqg", episodes=1, env_kwargs=kw,
                controller_kwargs={"occupant_masses_kg": (80.0, 60.0)})


def test_adaptive_lqg_designs_for_the_occupant_it_carries():
    """A 100 kg occupant on road C at 80 km/h: one LQG designed for the 77 kg seed occupant reaches the
    end-stops and rides worse than the passive seat; the bank's design for the occupant's mass does not."""
    from agents import make_env

    env = make_env("ridegym/ActiveSeat-v0", 3, duration_s=2.0, randomize={"body_mass_kg": (50.0, 120.0)})
    env.reset(seed=3)
    ctrl = AdaptiveLQG.for_env(env)
    idx = ctrl.design_index(3)
    np.testing.assert_array_equal(ctrl.masses[idx], [min(ctrl.masses, key=lambda m: abs(m - x))
                                                     for x in env.core.occupant_mass_kg])
    kw = dict(duration_s=30.0, randomize=False, road="C", speed_kmh=80.0, seat_params=SeatParams(damping=1131.37))
    opts = {"road_seed": 1, "human": {"body_mass": 100.0}}
    runs = {name: rollout("ridegym/ActiveSeat-v0", c, episodes=1, seed=0, env_kwargs=kw, options=opts,
                          controller_kwargs=ck)
            for name, c, ck in (("passive", "passive", None), ("bank", "adaptive_lqg", None),
                                ("one", "adaptive_lqg", {"occupant_masses_kg": None}))}
    assert runs["bank"]["ride_index"][0] < 0.8 * runs["passive"]["ride_index"][0]
    assert runs["bank"]["end_stop_hits"][0] == 0
    assert runs["one"]["ride_index"][0] > runs["passive"]["ride_index"][0]


def test_tune_over_roads_compares_every_candidate_with_the_passive_seat_on_the_same_roads():
    from agents.seats.tuning import tune_over_roads

    grid = [{"q_travel": 200.0}, {"q_travel": 200.0, **OFF}, {"q_travel": 100.0}]
    seat = SeatParams(damping=1131.37)
    best, out = tune_over_roads("adaptive_lqg", grid, roads="BE", duration_s=12.0, seat_params=seat,
                                speed_kmh=(60.0, 90.0), humans=(None, {"body_mass": 100.0}))
    a, never, _ = out["candidates"]
    assert set(out["passive"]) == set(out["conditions"]) == {f"{r}@{v}#0{h}" for r in "BE" for v in (60, 90)
                                                             for h in ("", ",100kg")}
    assert never["ride_index"]["E@60#0"] > out["passive"]["E@60#0"]  # the plain LQG on road E: worse than passive
    assert a["ride_index"]["E@60#0"] < never["ride_index"]["E@60#0"]
    # the same candidates one by one, outside the batch: the same numbers
    one = rollout("ridegym/ActiveSeat-v0", "adaptive_lqg", episodes=1, seed=0, controller_kwargs=grid[2],
                  env_kwargs=dict(duration_s=12.0, randomize=False, road="E", speed_kmh=90.0, seat_params=seat),
                  options={"road_seed": 0, "human": {"body_mass": 100.0}}, window_s=(3.0, None))
    assert one["ride_index"][0] == pytest.approx(out["candidates"][2]["ride_index"]["E@90#0,100kg"], rel=1e-9)
    pool = [c for c in out["candidates"] if c["qualifies"]] or out["candidates"]
    assert best == min(pool, key=lambda c: c["score"])["gains"]


def test_the_shipped_classic_gains_are_the_tuning_tools_output(tmp_path):
    """tools/tune_classic_seats.py writes the gains file the report and the benchmark read; rerun small, its
    output has every seat and says how it was tuned; the shipped file's passive damper is the tuned one."""
    import subprocess
    import sys

    from agents.seats.tuning import shipped_gains, tune_passive

    out = tmp_path / "gains.toml"
    subprocess.run([sys.executable, "tools/tune_classic_seats.py", "--quick", "--out", str(out)], check=True,
                   capture_output=True, cwd=os.path.dirname(os.path.dirname(os.path.dirname(__file__))))
    small = shipped_gains(str(out))
    assert small["skyhook"]["c_sky"] in (1000.0, 4000.0) and small["lqg"]["q_travel"] in (200.0, 2e4)
    assert small["tuning"]["conditions"] == ["B@60#1", "D@60#1"]
    shipped = shipped_gains()
    assert shipped["passive"]["damping"] == pytest.approx(tune_passive(road="C", duration_s=50.0, seed=0)[0])
    assert len(shipped["tuning"]["conditions"]) == 30 and set(shipped["tuning"]["summary"]) == {"skyhook", "lqg", "lqr"}
    with pytest.raises(ValueError, match="does not exist"):
        shipped_gains(str(tmp_path / "none.toml"))


def test_the_adaptive_lqgs_stop_assist_keeps_the_stroke_on_a_rough_road():
    """The virtual bump stop: on road E at 80 km/h the adaptive LQG with the stop assist reaches the end-stops less
    often than without it (the fallback alone is the passive seat, which does), and it refuses a start at or
    beyond the stop."""
    from agents import rollout
    from ridegym import SeatParams

    env = dict(duration_s=10.0, randomize=False, road="E", speed_kmh=80.0, seat_params=SeatParams(damping=1131.37))
    plain = rollout("ridegym/ActiveSeat-v0", "adaptive_lqg", episodes=4, seed=3, env_kwargs=env)
    assisted = rollout("ridegym/ActiveSeat-v0", "adaptive_lqg", episodes=4, seed=3, env_kwargs=env,
                       controller_kwargs={"stop_assist": 0.7, "assist_damping": 2000.0})
    assert sum(plain["end_stop_hits"]) > 0
    assert sum(assisted["end_stop_hits"]) < sum(plain["end_stop_hits"])
    assert max(assisted["force_max_n"]) <= SeatParams().force_max + 1e-6
    with pytest.raises(ValueError, match="stop_assist"):
        rollout("ridegym/ActiveSeat-v0", "adaptive_lqg", episodes=1, env_kwargs=env, controller_kwargs={"stop_assist": 1.0})


_POLICIES = Path(__file__).resolve().parents[2] / "agents" / "policies"


@pytest.mark.parametrize("seat", ["passive", "skyhook", "groundhook", "hybrid", "lqr", "lqg", "adaptive_lqg",
                                  "lqg_road", "mpc", "mpc_preview", "policy:rl", "policy:rl-preview"])
def test_a_batched_rollout_member_is_the_episode_alone_bit_for_bit(seat):
    """Episode i of a batched rollout (seeded seed + i) equals a rollout of that episode alone, to the last bit:
    the simulator integrates each member alone, the controllers' matrix products are taken row by row
    (agents.control.base.rows_times), the MPC solves each member's plan on its own, and a trained policy's actor
    runs row by row in numpy (agents.policy), so a member's numbers do not depend on its batch."""
    from agents import rollout

    if seat.startswith("policy:"):
        seat = str(_POLICIES / seat.split(":", 1)[1])

    env = dict(duration_s=3.0, randomize=True, road="D", speed_kmh=70.0)
    batch = rollout("ridegym/ActiveSeat-v0", seat, episodes=3, seed=11, env_kwargs=env, window_s=(0.5, 3.0))
    alone = rollout("ridegym/ActiveSeat-v0", seat, episodes=1, seed=13, env_kwargs=env, window_s=(0.5, 3.0))
    assert batch["ride_index"][2] == alone["ride_index"][0]
    assert batch["max_travel_m"][2] == alone["max_travel_m"][0]


def test_the_mpcs_unconstrained_plan_is_the_lq_optimum_and_its_constraint_keeps_the_stroke():
    """Condensing checked against Riccati: with one period per block and the LQ terminal cost, the plan's first
    force is the infinite-horizon LQ gain on the planning model (its constraints inactive). And on a rough road
    the MPC keeps off the end-stops where the same cost without a travel limit in the plan would not."""
    from agents import rollout
    from agents.control.registry import make_controller
    from ridegym.envs import SeatVectorEnv

    env = SeatVectorEnv(num_envs=1, duration_s=2.0, randomize=False)
    mpc = make_controller("mpc", env, horizon_s=0.3, blocks=(1,) * 30)
    pm = mpc.plan_model
    A, B, P, R, S = pm["Ad"], pm["Bd"], pm["P"], pm["R"], pm["S"]
    K = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A + S.T)
    np.testing.assert_allclose(mpc._Hinv_F[0], K[0], rtol=1e-4, atol=1e-9 * np.abs(K).max())  # DARE accuracy
    kw = dict(episodes=2, seed=0, env_kwargs=dict(duration_s=12.0, randomize=False, road="E", speed_kmh=60.0),
              window_s=(2.0, 12.0))
    constrained = rollout("ridegym/ActiveSeat-v0", "mpc", **kw)
    loose = rollout("ridegym/ActiveSeat-v0", "mpc", controller_kwargs={"travel_limit": 1.0, "slack_weight": 1e-6}, **kw)
    passive = rollout("ridegym/ActiveSeat-v0", "passive", **{**kw, "env_kwargs": {**kw["env_kwargs"],
                                                                                    "seat_params": SeatParams(damping=1131.37)}})
    assert sum(constrained["end_stop_hits"]) == 0 < sum(loose["end_stop_hits"])
    assert max(constrained["ride_index"]) < 0.9 * min(passive["ride_index"])


def test_road_preview_takes_the_mpc_most_of_the_way_to_the_limit():
    """With 0.5 s of road preview (and the road a known input of its filter) the MPC on road D rides at well under
    half of the no-preview MPC's ride index, without end-stop contact; the preview reading is the road the
    simulator drives: under the front wheel now, and the rear wheel's where the front wheel was a wheelbase ago."""
    from agents import rollout
    from agents.control.registry import make_controller
    from ridegym.envs import SeatVectorEnv

    kw = dict(episodes=2, seed=0, env_kwargs=dict(duration_s=10.0, randomize=False, road="D", speed_kmh=60.0),
              window_s=(2.0, 10.0))
    plain = rollout("ridegym/ActiveSeat-v0", "mpc", **kw)
    preview = rollout("ridegym/ActiveSeat-v0", "mpc_preview", **kw)
    assert sum(preview["end_stop_hits"]) == 0
    assert max(preview["ride_index"]) < 0.5 * min(plain["ride_index"])
    env = SeatVectorEnv(num_envs=1, duration_s=4.0, randomize=False, road="C")
    env.reset(seed=1)
    mpc = make_controller("mpc_preview", env)
    W0 = mpc.road_preview()[0]
    for _ in range(int(round(mpc.wheelbase / (60 / 3.6) / 0.01))):  # one wheelbase on (to the period)
        env.step(np.zeros((1, 1), np.float32))
    assert mpc.road_preview()[0, 1] == pytest.approx(W0[0], abs=2e-3)  # the rear wheel is where the front was


@pytest.mark.parametrize("seat", ["mpc", "mpc_preview", "lqg_road"])
def test_the_mpc_drives_each_occupant_by_the_design_for_its_body_mass(seat):
    """The MPCs' occupant bank: each member is driven by the design nearest its occupant's body mass (as the
    seat's weight adjustment measures it), exactly as that design alone would drive it; the designs differ
    (a 55 kg and a 100 kg occupant get different forces from the same sensor readings)."""
    from agents.control.lq import OCCUPANT_MASSES_KG
    from agents.control.registry import make_controller
    from ridegym.envs import SeatVectorEnv

    env = SeatVectorEnv(num_envs=3, duration_s=2.0, randomize=False, road="D")
    env.reset(seed=0)
    for i, m in enumerate((55.0, 100.0, 82.0)):
        env.core.reset_member(i, {"human": {"body_mass": m}})
    for _ in range(30):
        obs, *_ = env.step(np.full((3, 1), 0.2, np.float32))
    mpc = make_controller(seat, env)
    idx = mpc.design_index(3)
    assert [OCCUPANT_MASSES_KG[i] for i in idx] == [55.0, 95.0, 85.0]  # nearest; a tie goes to the lighter
    state = np.zeros((3, mpc.state_size()))
    f_bank, _ = mpc.act(obs.astype(float), state.copy())
    for i in range(3):
        design = mpc.bank[idx[i]]
        design.rows = np.array([i])
        f_i, _ = design.act(obs[i:i + 1].astype(float), state[i:i + 1].copy())
        assert f_bank[i] == f_i[0]
    light, heavy = mpc.bank[idx[0]], mpc.bank[idx[1]]
    light.rows = heavy.rows = np.array([0])
    assert light.act(obs[:1].astype(float), state[:1].copy())[0][0] != heavy.act(obs[:1].astype(float),
                                                                                   state[:1].copy())[0][0]


def test_the_road_relative_lqg_does_not_push_against_a_uniform_shift_of_the_road_level():
    """Body, wheels, seat and occupant raised with the road by the same height is an equilibrium of the linear
    model: the road-relative LQG's gain on it is nil, where the absolute-coordinate LQG pushes kilonewtons per
    metre (issue 23: 5.8 kN/m); and it keeps off the end-stops on road E where the absolute LQG slams into them."""
    from agents import rollout
    from agents.control.registry import make_controller
    from ridegym.envs import SeatVectorEnv

    env = SeatVectorEnv(num_envs=1, duration_s=2.0, randomize=False)
    rel, lqg = make_controller("lqg_road", env), make_controller("lqg", env, q_travel=501.0)
    shift = np.zeros(rel.nx)
    shift[[0, 2, 3, 4, 6]] = 1.0  # body heave, both wheels, seat frame, hip vertical: 1 m up
    f_rel = float((rel.K_road @ np.concatenate([shift, np.zeros(rel.nf), [1.0, 1.0]]))[0])
    f_abs = float((lqg.K @ np.concatenate([shift, np.zeros(lqg.nf)]))[0])
    assert abs(f_abs) > 1000.0 and abs(f_rel) < 1e-3 * abs(f_abs)
    kw = dict(episodes=2, seed=0, env_kwargs=dict(duration_s=12.0, randomize=False, road="E", speed_kmh=60.0),
              window_s=(2.0, 12.0))
    assert sum(rollout("ridegym/ActiveSeat-v0", "lqg_road", **kw)["end_stop_hits"]) == 0
    assert sum(rollout("ridegym/ActiveSeat-v0", "lqg", controller_kwargs={"q_travel": 501.0}, **kw)["end_stop_hits"]) > 0


def test_the_preview_mpcs_tube_keeps_it_off_the_stops_where_its_plan_alone_does_not():
    """The tube (MPC ``tube``): the plan's travel limit shrinks by ``tube`` times the running r.m.s. of its own
    one-period travel prediction error. Where the plant does not follow the plan (road E at 110 km/h, a 55 kg
    occupant: tyre lift-off, the nonlinear occupant) the preview MPC without it touches the stops, with it it
    does not, and the limit it keeps is the plan's minus that margin (read back from the controller)."""
    from agents.control.mpc import TUBE_MIN
    from agents.control.registry import make_controller

    kw = dict(episodes=1, seed=0, window_s=(5.0, None),
              env_kwargs=dict(duration_s=12.0, randomize=False, road="E", speed_kmh=110.0),
              member_options=[{"road": "E", "road_seed": 100, "speed_kmh": 110.0, "human": {"body_mass": 55.0}}])
    # 0.9.1's design: the 0.9-stroke limit and the filter's process noise of the road class alone (filter_noise 1),
    # whose travel predictions err the most; at 0.9.3's defaults the plan alone keeps this, the hardest tuning
    # condition, off the stops (docs/DESIGN_NOTES.md)
    design = {"travel_limit": 0.9, "filter_noise": 1.0}
    plain = rollout("ridegym/ActiveSeat-v0", "mpc_preview", controller_kwargs={"tube": 0.0, **design}, **kw)
    tube = rollout("ridegym/ActiveSeat-v0", "mpc_preview", controller_kwargs=design, **kw)
    assert sum(plain["end_stop_hits"]) > 0 == sum(tube["end_stop_hits"])
    assert tube["ride_index"][0] < 1.05 * plain["ride_index"][0]  # what the margin costs: little
    env = SeatVectorEnv(num_envs=2, duration_s=2.0, randomize=False, preview_s=(0.5,))
    mpc = make_controller("mpc_preview", env, occupant_masses_kg=None)
    state = np.zeros((2, mpc.state_size()))
    ip = mpc.ne + mpc.nf + 1
    state[:, ip + 1] = [0.0, 0.002 ** 2]  # r.m.s. prediction error: none, 2 mm
    obs = np.zeros((2, env.observation_space.shape[1]))
    mpc.act(obs, state)
    np.testing.assert_allclose(mpc._ratio, [1.0, max(1 - 2 * 0.002 / mpc.limit_m, TUBE_MIN)], rtol=1e-3)


@pytest.mark.parametrize("seat", ["lqg", "adaptive_lqg", "skyhook"])
def test_a_residual_step_in_two_halves_is_the_whole_step_and_its_first_half_changes_nothing(seat):
    """A residual policy sees the base's action before it acts: ``residual_begin`` gives that action and
    ``residual_end`` finishes the same step (one estimate update, one law evaluation), with the same action
    and state as the whole step, ``act_with_residual``, bit for bit; the begun step can be dropped. The actions
    are also those of 0.9.0, which ran the base twice (its sums of |action| pinned: a regression check, since
    ``act`` itself is now built of the two halves)."""
    from agents import make_env
    from agents.control.registry import make_controller

    env = make_env("ridegym/ActiveSeat-v0", 4, duration_s=3.0, road="D",
                   randomize={"body_mass_kg": (50.0, 120.0)})
    obs, _ = env.reset(seed=5)
    kw = {"stop_assist": 0.8, "assist_damping": 500.0, "q_travel_stiff": 400.0} if seat == "adaptive_lqg" else {}
    ctrl = make_controller(seat, env, **kw)
    state = np.zeros((4, ctrl.state_size()))
    rng = np.random.default_rng(0)
    sums = np.zeros(2)
    for _ in range(120):  # a rough road, large residuals: the guard, the gate, the assist and the fade all act
        o = np.asarray(obs, float)
        before = state.copy()
        a0, pending = ctrl.residual_begin(o, state)
        np.testing.assert_array_equal(state, before)
        plain, _ = ctrl.act(o, before.copy())
        np.testing.assert_array_equal(a0, plain)
        r = rng.uniform(-0.5, 0.5, 4)
        whole, s_whole = ctrl.act_with_residual(o, before.copy(), r)
        total, state = ctrl.residual_end(pending, state, r)
        np.testing.assert_array_equal(total, whole)
        np.testing.assert_array_equal(state, s_whole)
        sums += np.abs(a0).sum(), np.abs(total).sum()
        obs, *_ = env.step(np.clip(total, -1, 1).reshape(4, 1).astype(np.float32))
    v090 = {"lqg": (191.52393513411312, 196.39297610606394), "adaptive_lqg": (171.41379273714765, 189.33981110050496),
            "skyhook": (56.451875165291845, 129.60507166879574)}  # 0.9.0 (a4a31ce), the same script
    # to 1e-9 on the machine that pinned them; on another machine (its CPU, numpy and scipy resolved another day)
    # the rough road amplifies the last digits of the Riccati solutions over the 120 steps: 3e-3 seen there
    np.testing.assert_allclose(sums, v090[seat], rtol=1e-2)


def test_the_adaptive_lqgs_gains_are_one_typed_design_that_checks_itself():
    """``AdaptiveLQGGains`` holds the design: its defaults are the controller's, a bad value is refused with its
    name and range where the design is made, and a design passed whole drives the seat exactly as its gains
    passed by name."""
    from dataclasses import asdict

    from agents import AdaptiveLQGGains, make_env

    assert AdaptiveLQG.gain_defaults() == asdict(AdaptiveLQGGains())
    with pytest.raises(ValueError, match=r"stop_assist=1.2 .*\[0, 1\)"):
        AdaptiveLQGGains(stop_assist=1.2)
    with pytest.raises(ValueError, match="travel_soft < travel_stiff"):
        AdaptiveLQGGains(travel_soft=0.9, travel_stiff=0.8)
    one = make_env("ridegym/ActiveSeat-v0", 1, duration_s=1.0)
    with pytest.raises(ValueError, match="has no gain 'q_travl'"):
        AdaptiveLQG.for_env(one, q_travl=3.0)
    with pytest.raises(ValueError, match="has no gain 'q_travl'"):
        AdaptiveLQG(one.core, q_travl=3.0)
    with pytest.raises(TypeError, match="must be an AdaptiveLQGGains"):
        AdaptiveLQG(one.core, {"q_travel": 3.0})
    design = AdaptiveLQGGains(q_travel=80.0, q_travel_stiff=300.0, stop_assist=0.8)
    env = make_env("ridegym/ActiveSeat-v0", 2, duration_s=2.0, road="D", randomize=False)
    obs, _ = env.reset(seed=1)
    whole, named = AdaptiveLQG(env.core, design), AdaptiveLQG.for_env(env, **asdict(design))
    assert whole.gains.q_travel == named.gains.q_travel == 80.0
    s1, s2 = np.zeros((2, whole.state_size())), np.zeros((2, named.state_size()))
    for _ in range(50):
        a1, s1 = whole.act(np.asarray(obs, float), s1)
        a2, s2 = named.act(np.asarray(obs, float), s2)
        np.testing.assert_array_equal(a1, a2)
        obs, *_ = env.step(np.clip(a1, -1, 1).reshape(2, 1).astype(np.float32))


def test_a_begun_residual_step_is_finished_only_on_its_own_observations():
    """``residual_step`` refuses a ``pending`` begun on other observations (it would finish another step)."""
    from agents import make_env
    from agents.rl.residual import residual_begin, residual_step

    env = make_env("ridegym/ActiveSeat-v0", 2, duration_s=1.0)
    obs, _ = env.reset(seed=0)
    base = AdaptiveLQG.for_env(env)
    o = np.asarray(obs, float)
    state = np.zeros((2, base.state_size()))
    _, pending = residual_begin(base, o, state)
    with pytest.raises(ValueError, match="other observations"):
        residual_step(base, o.copy(), state, np.zeros(2), 0.1, pending=pending)
    total, _ = residual_step(base, o, state, np.zeros(2), 0.1, pending=pending)
    assert total.shape == (2,)


def test_the_preview_mpc_plans_beyond_its_preview_on_the_road_held_at_its_last_previewed_height():
    """A plan longer than the preview reads no road beyond the preview: past it, each wheel's road is the last
    previewed height (the best guess of a road whose heights integrate white noise); a plan shorter than its
    preview is refused, and with the plan ending at the preview (``beyond_s=0``) it is the preview."""
    from agents import make_env
    from agents.control.mpc import PLAN_BEYOND_PREVIEW_S, MPCPreview

    env = make_env("ridegym/ActiveSeat-v0", 2, duration_s=5.0, road="D", speed_kmh=72.0, randomize=False)
    env.reset(seed=2)
    seat = MPCPreview.for_env(env, occupant_masses_kg=None)
    assert seat.horizon_s == pytest.approx(0.5 + PLAN_BEYOND_PREVIEW_S) and PLAN_BEYOND_PREVIEW_S > 0
    W = seat.road_preview()
    k = seat._t_k.size
    front, rear = W[:, 0::2], W[:, 1::2]
    n_prev = int(round(0.5 / seat.dt))
    np.testing.assert_array_equal(front[:, n_prev:], np.repeat(front[:, [n_prev]], k - n_prev, axis=1))
    v, L = 20.0, float(env.core.wheelbase)
    j = int(np.ceil((0.5 + L / v) / seat.dt))  # from here the rear wheel has reached the preview's end
    if j < k:
        np.testing.assert_allclose(rear[:, j:], front[:, [n_prev]].repeat(k - j, axis=1), atol=1e-12)
    assert np.any(np.diff(front[:, :n_prev + 1], axis=1) != 0)  # inside the preview the road is read
    with pytest.raises(ValueError, match="at least the preview"):
        from agents.control.mpc import MPC
        MPC.for_env(env, preview_s=0.5, horizon_s=0.3, occupant_masses_kg=None)
    short = MPCPreview.for_env(env, occupant_masses_kg=None, beyond_s=0.0)
    assert short.horizon_s == pytest.approx(0.5)
    with pytest.raises(ValueError, match=r"filter_noise=0.0 must be in \[1e-3, 1e9\]"):
        MPCPreview.for_env(env, occupant_masses_kg=None, filter_noise=0.0)


def _numpy_mpc_step(seat, obs, state, W):
    """0.9.2's numpy MPC step (before agents.control.mpc_step), kept as the reference: (action, new state)."""
    from agents.control.mpc import TUBE_MIN

    nx, nf, ne = seat.nx, seat.nf, seat.ne
    ip, state = ne + nf + 1, state.copy()
    err = obs[:, 2] - state[:, ip]
    state[:, ip + 1] += min(seat.dt / seat.tube_s, 1.0) * (err * err - state[:, ip + 1])
    ratio = np.clip(1.0 - seat.tube * np.sqrt(state[:, ip + 1]) / seat.limit_m, TUBE_MIN, 1.0)
    xf, u_prev = state[:, ne:ne + nf], state[:, ne + nf]
    if W is None:  # the LQG's filter, its innovation gated
        innov = obs[:, :4] - state[:, :ne] @ seat.Ce.T - u_prev[:, None] * seat.De[:, 0]
        if seat.gate_sigmas is not None:
            innov = np.clip(innov, -seat.gate_sigmas * seat.innovation_sd, seat.gate_sigmas * seat.innovation_sd)
        xe = state[:, :ne] + innov @ seat.L.T
        X0, lin, t0 = np.hstack([xe[:, :nx], xf, xe[:, nx:]]), 0.0, 0.0
    else:  # the preview filter, the road a known input
        m = seat.model
        innov = obs[:, :4] - state[:, :nx] @ m.Cy.T - u_prev[:, None] * m.Dy[:, 0] - W[:, :2] @ m.Dw.T
        xe = state[:, :nx] + innov @ seat.Lp.T
        X0, lin, t0 = np.hstack([xe, xf]), W @ seat._Hinv_Fw.T, W @ seat._trv_w.T
    v = -(X0 @ seat._Hinv_F.T + lin)
    trv0 = X0 @ seat._trv_x.T + t0
    travel = trv0 + v @ seat._trv_v.T
    for b in np.flatnonzero((np.abs(v).max(axis=1) > seat.fmax) | (np.abs(travel).max(axis=1) > seat.limit_m * ratio)):
        fv = X0[b] @ seat._F.T + (0.0 if W is None else W[b] @ seat._Fw.T)
        v[b] = seat._solve(fv, trv0[b], float(ratio[b]))
    f = v[:, 0]
    state[:, ne:ne + nf] = (np.hstack([xe[:, :nx], xf]) @ seat.Ad.T + f[:, None] * seat.Bd[:, 0])[:, nx:]
    if W is None:
        state[:, :ne] = xe @ seat.Ae.T + f[:, None] * seat.Be[:, 0]
    else:
        state[:, :nx] = xe @ seat.Ap.T + f[:, None] * seat.Bp[:, 0] + W[:, :2] @ seat.Ep0.T + W[:, 2:4] @ seat.Ep1.T
        state[:, nx:ne] = W[:, :2]
    state[:, ne + nf], state[:, ip] = f, trv0[:, 0] + v @ seat._trv_v[0]
    return f / seat.fmax, state


@pytest.mark.parametrize("kind", ["mpc_gated", "mpc_preview"])
def test_the_compiled_mpc_step_is_the_numpy_step(kind):
    """agents.control.mpc_step (numba, row by row) against 0.9.2's numpy step on states and sensors drawn at random
    (some members in the tube, some plans over a limit, so both the unconstrained and the QP branch run): the
    action and every state entry agree to 1e-9 of their scale. The no-road seat with its innovation gate on (3
    sigmas, off by default), so the gate's branch runs too."""
    from agents import make_env
    from agents.control.mpc import MPC, MPCPreview

    env = make_env("ridegym/ActiveSeat-v0", 6, duration_s=2.0, road="D", randomize=False, preview_s=(0.5,))
    env.reset(seed=4)
    seat = (MPC.for_env(env, occupant_masses_kg=None, innovation_gate=3.0, tube=2.0) if kind == "mpc_gated"
            else MPCPreview.for_env(env, occupant_masses_kg=None))
    rng = np.random.default_rng(5)
    state = rng.normal(0.0, 1e-3, (6, seat.state_size()))
    state[:, seat.ne + seat.nf] = rng.normal(0.0, 200.0, 6)  # the last force, N
    state[:, seat.ne + seat.nf + 2] = np.abs(rng.normal(0.0, 1e-6, 6))  # the tube's mean square, m^2
    obs = np.hstack([rng.normal(0.0, 1.0, (6, 2)), rng.normal(0.0, 0.02, (6, 1)), rng.normal(0.0, 0.2, (6, 1)),
                     np.zeros((6, env.observation_space.shape[1] - 4))])
    obs[:3, :4] *= 1e-6  # three members near rest: their unconstrained plans hold
    state[:3, :seat.ne + seat.nf + 1] *= 1e-6
    W = seat.road_preview() if kind == "mpc_preview" else None
    want_a, want_s = _numpy_mpc_step(seat, obs, state, W)
    solves = seat.solves
    got_a, got_s = seat.act(obs.copy(), state.copy())
    assert seat.solves - solves == solves and 0 < solves < 6  # the same plans broke a limit: some, not all
    np.testing.assert_allclose(got_a, want_a, rtol=1e-9, atol=1e-9)
    scale = np.abs(want_s).max(axis=0)  # each state entry on its own scale (forces in N, travel in m, filters)
    assert np.all(np.abs(got_s - want_s) <= 1e-9 * scale + 1e-15), np.abs(got_s - want_s).max(axis=0) / (scale + 1e-300)


def test_a_plan_daqp_refuses_is_a_counted_failure_and_the_seat_stays_picklable():
    """The MPC's DAQP workspace is reused from plan to plan: a problem it refuses (a non-finite travel, as a
    diverging member's) is a counted failure with the clipped unconstrained plan, never the last plan's answer;
    a seat that has solved still pickles (without its workspace, made again at the next solve)."""
    import pickle

    from agents import make_env
    from agents.control.mpc import MPC

    env = make_env("ridegym/ActiveSeat-v0", 1, duration_s=2.0, road="D", randomize=False)
    env.reset(seed=0)
    seat = MPC.for_env(env, occupant_masses_kg=None)
    N = seat._trv_v.shape[0]
    fv = np.full(seat.nv, 1e-3)
    first = seat._solve(fv, np.full(N, 2.0 * seat.limit_m))  # the travel beyond the limit: a constrained plan
    assert seat.solves == 1 and seat.failures == 0 and np.all(np.isfinite(first))
    bad = seat._solve(fv, np.full(N, np.inf))
    assert seat.failures == 1 and not np.array_equal(bad, first)
    np.testing.assert_allclose(bad, np.clip(-np.linalg.solve(seat._H, fv), -seat.fmax, seat.fmax))
    copy = pickle.loads(pickle.dumps(seat))
    assert copy._qp is None and seat._qp is not None
    np.testing.assert_array_equal(copy._solve(fv, np.full(N, 2.0 * seat.limit_m)), first)
