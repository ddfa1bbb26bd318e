"""The batched seat-control core as a stable-baselines3 ``VecEnv`` (no subprocesses)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env.base_vec_env import VecEnv as _SB3VecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvIndices

from .core import SeatControlCore
from .vector import config_from_kwargs


class SB3SeatVecEnv(_SB3VecEnv):
    """The batched core as a stable-baselines3 ``VecEnv`` (same-step autoreset).

    ``SB3SeatVecEnv(num_envs=16, seat="active", **env_kwargs)``; ``seed(s)``
    then ``reset()`` seeds environment i with ``s + i``.
    """

    def __init__(self, num_envs: int = 1, seat: str = "active", **kwargs: Any):
        self.core = SeatControlCore(num_envs, config_from_kwargs(seat, kwargs, None))
        lo, hi = self.core.observation_bounds()
        obs_space = spaces.Box(lo, hi, dtype=np.float32)
        act_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self.render_mode = None
        super().__init__(num_envs, obs_space, act_space)
        self._actions = np.zeros(num_envs)

    def reset(self) -> np.ndarray:
        for i in range(self.num_envs):
            if self._seeds[i] is not None:
                self.core.rngs[i] = np.random.default_rng(self._seeds[i])
            self.core.reset_member(i, self._options[i] or None)
        self._reset_seeds()
        self._reset_options()
        return self.core.observations()

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = self.core.check_action(actions)

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict]]:
        terms = self.core.step(self._actions)
        obs = self.core.observations()
        done = terms["terminated"] | terms["truncated"]
        ride = self.core.running_ride_index()
        infos: list[dict] = [{} for _ in range(self.num_envs)]
        for i in np.flatnonzero(done):
            infos[i] = {"terminal_observation": obs[i].copy(),
                        "TimeLimit.truncated": bool(terms["truncated"][i] and not terms["terminated"][i]),
                        "episode_ride_index": float(ride[i]), "diverged": bool(self.core.sim.diverged[i])}
            self.core.reset_member(int(i))
        if done.any():
            obs = self.core.observations()
        return obs, terms["reward"].astype(np.float32), done, infos

    def close(self) -> None:
        pass

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        idx = self._get_indices(indices) if hasattr(self, "num_envs") else range(self.core.n)
        value = getattr(self, attr_name) if attr_name == "render_mode" else getattr(self.core.cfg, attr_name)
        return [value for _ in idx]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise AttributeError(f"SB3SeatVecEnv does not support setting {attr_name!r}")

    def env_method(self, method_name: str, *method_args: Any, indices: VecEnvIndices = None,
                   **method_kwargs: Any) -> list[Any]:
        raise AttributeError(f"SB3SeatVecEnv has no per-environment method {method_name!r}")

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]


__all__ = ["SB3SeatVecEnv"]
