"""Native batched seat-control environments: Gymnasium ``VectorEnv`` and stable-baselines3 ``VecEnv``.

Both step all N models with one compiled call of the core per control step
(no subprocesses, no per-environment Python loop in the physics).

* :class:`SeatVectorEnv` follows Gymnasium's vector API with autoreset mode
  NEXT_STEP (the step after an episode ends resets that environment and
  returns its first observation, reward 0): ``gymnasium.make_vec(id, num_envs=N)``.
* :class:`ridegym.envs.sb3.SB3SeatVecEnv` follows stable-baselines3's ``VecEnv``
  (same-step reset, ``infos[i]["terminal_observation"]`` and ``"TimeLimit.truncated"``).

``reset(seed=s)`` seeds environment i with ``s + i``, so environment i follows
the trajectory of a single environment seeded ``s + i``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ..checks import seed_value
from .core import CoreConfig, SeatControlCore
from .render import RendersFirstMember


def config_from_kwargs(seat: str, kwargs: dict, max_episode_steps: int | None = None) -> CoreConfig:
    """The :class:`CoreConfig` of the environment keyword arguments (``max_episode_steps`` sets the duration)."""
    kwargs = dict(kwargs)
    kwargs.setdefault("seat", seat)
    if max_episode_steps is not None:
        kwargs["duration_s"] = max_episode_steps / kwargs.get("control_hz", 100.0)
    try:
        return CoreConfig(**kwargs)
    except TypeError as e:
        raise ValueError(str(e)) from None


class SeatVectorEnv(RendersFirstMember, VectorEnv):  # type: ignore[misc]  # render(): member 0's frame, not a tuple
    """N seat-control environments in one batch (see ``ActiveSeatEnv`` for spaces and reward)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25, "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, seat: str = "active", render_mode: str | None = None,
                 max_episode_steps: int | None = None, **kwargs: Any):
        if not (isinstance(num_envs, int) and num_envs >= 1):
            raise ValueError(f"num_envs={num_envs!r} must be an integer >= 1")
        self.core = SeatControlCore(num_envs, config_from_kwargs(seat, kwargs, max_episode_steps))
        self.num_envs = num_envs
        self.render_mode = render_mode
        lo, hi = self.core.observation_bounds()
        self.single_observation_space = spaces.Box(lo, hi, dtype=np.float32)
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._prev_done = np.zeros(num_envs, bool)
        self._renderer = None

    def reset(self, *, seed: int | Sequence[int] | None = None,
              options: dict | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        seeds = _seed_list(seed, self.num_envs)
        super().reset(seed=seeds[0] if seed is None or isinstance(seed, (int, np.integer)) else None)
        for i in range(self.num_envs):
            if seeds[i] is not None or self.core.rngs[i] is None:
                self.core.rngs[i] = np.random.default_rng(seeds[i])
        mask = options.get("reset_mask") if options else None
        opts = {k: v for k, v in (options or {}).items() if k != "reset_mask"}
        for i in range(self.num_envs):
            if mask is None or mask[i]:
                self.core.reset_member(i, opts)
        self._prev_done[:] = False
        return self.core.observations(), self._infos(None)

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        actions = self.core.check_action(actions)
        done_before = self._prev_done.copy()
        terms = self.core.step(actions)
        reward = terms["reward"].astype(np.float64)
        terminated = terms["terminated"].copy()
        truncated = terms["truncated"].copy()
        if done_before.any():  # NEXT_STEP autoreset: these ignore their action and start anew
            for i in np.flatnonzero(done_before):
                self.core.reset_member(i)  # type: ignore[arg-type]  # a numpy integer index
            reward[done_before] = 0.0
            terminated[done_before] = False
            truncated[done_before] = False
        self._prev_done = terminated | truncated
        return self.core.observations(), reward, terminated, truncated, self._infos(terms)

    def _infos(self, terms) -> dict[str, Any]:
        """The core's info of every member (the single environment's keys), with Gymnasium's masks."""
        return _with_masks(self.core.info_batch(terms), np.ones(self.num_envs, bool))

    def close_extras(self, **kwargs: Any) -> None:
        self._close_renderer()


def _with_masks(info: dict, ones: np.ndarray) -> dict:
    """Gymnasium's vector-info layout: every key ``k`` gets a boolean mask ``_k`` (all members)."""
    out: dict[str, Any] = {}
    for k, v in info.items():
        out[k] = _with_masks(v, ones) if isinstance(v, dict) else v
        out["_" + k] = ones
    return out


def _seed_list(seed, n) -> list:
    if seed is None:
        return [None] * n
    if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
        return [int(seed) + i for i in range(n)] if seed_value(seed) is not None else [None] * n
    if isinstance(seed, (str, bytes, bool)) or not hasattr(seed, "__len__"):
        raise ValueError(f"seed={seed!r} must be a whole number >= 0, None, or one seed per environment")
    seeds = [seed_value(s, f"seed[{i}]") for i, s in enumerate(seed)]
    if len(seeds) != n:
        raise ValueError(f"{len(seeds)} seeds for {n} environments")
    return seeds


def make_vector_active(num_envs: int = 1, max_episode_steps: int | None = None, **kwargs) -> SeatVectorEnv:
    return SeatVectorEnv(num_envs=num_envs, seat=kwargs.pop("seat", "active"),
                         max_episode_steps=max_episode_steps, **kwargs)


def make_vector_semiactive(num_envs: int = 1, max_episode_steps: int | None = None, **kwargs) -> SeatVectorEnv:
    return SeatVectorEnv(num_envs=num_envs, seat=kwargs.pop("seat", "semiactive"),
                         max_episode_steps=max_episode_steps, **kwargs)


__all__ = ["config_from_kwargs", "SeatVectorEnv", "make_vector_active", "make_vector_semiactive"]
