"""Machinery shared by the single seat-control environments (one core of one member)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..checks import seed_value
from .core import CoreConfig, SeatControlCore
from .render import RendersFirstMember


class SeatEnvBase(RendersFirstMember, gym.Env):
    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}
    _seat = "active"

    def __init__(self, render_mode: str | None = None, **kwargs: Any):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r}: choose one of {self.metadata['render_modes']} or None")
        kwargs.setdefault("seat", self._seat)
        try:
            cfg = CoreConfig(**kwargs)
        except TypeError as e:
            raise ValueError(f"{type(self).__name__}: {e}") from None
        self.core = SeatControlCore(1, cfg)
        self.render_mode = render_mode
        lo, hi = self.core.observation_bounds()
        self.observation_space = spaces.Box(lo, hi, dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self._renderer = None
        self._needs_reset = True

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed_value(seed))
        self.core.rngs[0] = self.np_random
        self.core.reset_member(0, options)
        self._needs_reset = False
        obs = self.core.observations()[0]
        return obs, self.core.info(0)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        terms = self.core.step(action)  # the core checks its shape
        obs = self.core.observations()[0]
        info = self.core.info(0, terms)
        return obs, terms["reward"].item(0), terms["terminated"].item(0), terms["truncated"].item(0), info

    def close(self) -> None:
        self._close_renderer()


__all__ = ["SeatEnvBase"]
