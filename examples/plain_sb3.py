"""Bring your own RL: plain stable-baselines3 PPO on the batched seat environment (docs/RL_RECIPE.md).

    python examples/plain_sb3.py [--timesteps 100000] [--seed 0] [--out DIR]

No residual, no base controller, no custom algorithm: SB3's PPO on ``SB3SeatVecEnv`` (16 copies in one
process, domain randomisation over the occupant's 12 stiffness and damping values at 5 %), wrapped in SB3's
``VecNormalize`` (observations and rewards), with the settings the shipped recipe found to matter: a small
initial action noise (``log_std_init=-2``: the seat's force is the whole action, and a random 1.5 kN push
rides far worse than doing nothing), a long discount horizon (gamma 0.99 at 100 Hz is 1 s), and the tuned
passive seat's hardware (damping 1131 N s/m), so that the zero action *is* the tuned passive seat. Then the
policy and that passive seat drive 5 held-out runs (road C, 60 km/h, road seeds 100-104, the nominal occupant,
30 s scored from 5 s). Writes DIR/model.zip and DIR/plain_sb3.json (default ./plain-sb3).
"""
import argparse
import json
import os
import time

import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize

from agents import rollout
from ridegym import SeatParams
from ridegym.envs.sb3 import SB3SeatVecEnv
from ridegym.files import atomic_write_text
from ridegym.progress import heartbeat

TUNED = SeatParams(damping=1131.37)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--timesteps", type=int, default=100_000, help="environment steps (default 100000)")
    ap.add_argument("--seed", type=int, default=0, help="training seed (default 0)")
    ap.add_argument("--out", default="plain-sb3", help="output folder (default ./plain-sb3)")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    env = SB3SeatVecEnv(num_envs=16, duration_s=10.0, road="C", speed_kmh=60.0, seat_params=TUNED,
                        randomize={"human": "gaussian", "sigma": 0.05})
    env.seed(args.seed)
    venv = VecNormalize(env, norm_obs=True, norm_reward=True, gamma=0.99)
    model = PPO("MlpPolicy", venv, n_steps=256, batch_size=1024, n_epochs=5, learning_rate=1e-4, gamma=0.99,
                clip_range=0.1, policy_kwargs={"log_std_init": -2.0, "net_arch": [64, 64]}, seed=args.seed,
                verbose=0)
    t0 = time.perf_counter()
    model.learn(total_timesteps=args.timesteps, progress_bar=False)
    train_s = time.perf_counter() - t0
    model.save(os.path.join(args.out, "model.zip"))
    venv.training = False
    mean, var = venv.obs_rms.mean.copy(), venv.obs_rms.var.copy()

    def policy(e):  # the trained actor, deterministic, on frozen observation statistics
        class Frozen:
            def predict(self, obs, state=None, episode_start=None, deterministic=True):
                x = np.clip((np.asarray(obs) - mean) / np.sqrt(var + venv.epsilon), -venv.clip_obs, venv.clip_obs)
                a, _ = model.predict(x.astype(np.float32), deterministic=True)
                return a, state
        return Frozen()

    members = [{"road": "C", "road_seed": s, "speed_kmh": 60.0} for s in range(100, 105)]
    kw = dict(episodes=5, seed=0, window_s=(5.0, None), member_options=members)
    ppo = rollout("ridegym/ActiveSeat-v0", policy, env_kwargs={"duration_s": 30.0, "randomize": False,
                                                               "seat_params": TUNED}, **kw)
    passive = rollout("ridegym/ActiveSeat-v0", "passive", env_kwargs={"duration_s": 30.0, "randomize": False,
                                                                      "seat_params": TUNED}, **kw)
    out = {"timesteps": args.timesteps, "train_s": round(train_s, 1), "seed": args.seed,
           "ppo_ride_index": ppo["ride_index"], "passive_ride_index": passive["ride_index"],
           "ppo_end_stop_hits": ppo["end_stop_hits"], "passive_end_stop_hits": passive["end_stop_hits"],
           "ratio_mean": float(np.mean(np.array(ppo["ride_index"]) / np.array(passive["ride_index"])))}
    atomic_write_text(os.path.join(args.out, "plain_sb3.json"), json.dumps(out, indent=1))
    print(f"trained {args.timesteps} steps in {train_s:.0f} s; ride index PPO "
          f"{np.mean(ppo['ride_index']):.4f} vs tuned passive {np.mean(passive['ride_index']):.4f} m/s^2 "
          f"(ratio {out['ratio_mean']:.3f}); end-stop contacts {sum(ppo['end_stop_hits'])} vs "
          f"{sum(passive['end_stop_hits'])}")


if __name__ == "__main__":
    with heartbeat("examples/plain_sb3.py"):  # a line every 10 s of silence in a log
        main()
