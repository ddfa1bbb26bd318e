"""Steps per second of the seat-control environments.

    python benchmarks/bench_envs.py [--num-envs 256] [--steps 2000]

* a single environment from ``gymnasium.make`` (with its standard wrappers);
* the native vector environment from ``gymnasium.make_vec`` (one compiled call per step);
* the same number of single environments in Gymnasium's ``SyncVectorEnv`` (the plain way),
  and the ratio;
* the stable-baselines3 VecEnv over the same batch.
Random actions in [-1, 1]; control at 100 Hz, physics at 1 kHz output (RK4 inside).
"""

from __future__ import annotations

import argparse
import sys
import time

import gymnasium as gym
import numpy as np

import ridegym  # noqa: F401
from ridegym.progress import heartbeat


def _rate(step, n_steps, per_step_envs) -> float:
    step()
    t0 = time.perf_counter()
    for _ in range(n_steps):
        step()
    return n_steps * per_step_envs / (time.perf_counter() - t0)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--num-envs", type=int, default=256)
    ap.add_argument("--steps", type=int, default=2000, help="control steps for the single environment")
    args = ap.parse_args(argv)
    N = args.num_envs
    rng = np.random.default_rng(0)
    env_id = "ridegym/ActiveSeat-v0"

    env = gym.make(env_id, duration_s=100.0)
    env.reset(seed=0)
    acts = rng.uniform(-1, 1, (args.steps + 1, 1)).astype(np.float32)
    it = iter(acts)
    single = _rate(lambda: env.step(next(it)), args.steps, 1)
    print(f"single environment (gymnasium.make): {single:,.0f} control steps/s "
          f"({single / 100:.0f}x real time at 100 Hz)")

    venv = gym.make_vec(env_id, num_envs=N, duration_s=100.0)
    venv.reset(seed=0)
    a = rng.uniform(-1, 1, (N, 1)).astype(np.float32)
    native = _rate(lambda: venv.step(a), 200, N)
    print(f"native vector environment, N = {N}: {native:,.0f} env-steps/s")

    sync = gym.vector.SyncVectorEnv([lambda: gym.make(env_id, duration_s=100.0) for _ in range(N)])
    sync.reset(seed=0)
    sync_rate = _rate(lambda: sync.step(a), 20, N)
    print(f"SyncVectorEnv over {N} single environments: {sync_rate:,.0f} env-steps/s "
          f"-> native / sync = {native / sync_rate:.1f}x")

    from ridegym.envs.sb3 import SB3SeatVecEnv

    sb3 = SB3SeatVecEnv(num_envs=N, duration_s=100.0)
    sb3.seed(0)
    sb3.reset()
    sb3_rate = _rate(lambda: sb3.step(a), 200, N)
    print(f"stable-baselines3 VecEnv, N = {N}: {sb3_rate:,.0f} env-steps/s")
    print("targets: single >= 10,000 steps/s; native N = 256 >= 100,000 env-steps/s")
    return 0


if __name__ == "__main__":
    with heartbeat("benchmarks/bench_envs.py"):  # a line every 10 s of silence in a log
        code = main()
    sys.exit(code)
