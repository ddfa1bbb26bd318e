"""The training VecEnv stack: the batched environment, the residual wrapper, the paired baseline.

``SB3SeatVecEnv`` (N batched seats) -> :class:`BaseControllerVecEnv` (residual
learning on a classic controller, optionally against a paired shadow baseline)
-> ``VecMonitor``. This module imports stable-baselines3; ``agents.training``
is its only user.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper, VecMonitor

from agents.rl.config import TrainConfig, build_base
from agents.rl.residual import augmented_obs_dim, residual_begin, residual_observation, residual_step
from ridegym.envs import ENV_SEATS
from ridegym.envs.sb3 import SB3SeatVecEnv

RELATIVE_FLOOR = 1e-6
"""(m/s^2)^2: the smallest mean cost a relative paired reward divides by (weighted r.m.s. 1 mm/s^2)."""
RELATIVE_WARMUP_S = 2.0
"""s: a relative paired reward is 0 for the first seconds of an episode (the road fades in, the shadow's cost
is near 0 and its mean so far no measure of the road; the validation's ride index starts at 2 s too). The
early actions still earn the later rewards through the return."""


class BaseControllerVecEnv(VecEnvWrapper):
    """Residual learning on a classic controller: total action = base + scale x policy action.

    The policy observes the environment's observation, the base action and the
    base controller's state (for LQG: its Kalman estimate of the coupled
    model and the weighting filters); the base's internal model is propagated
    with the total force actually applied.
    """

    def __init__(self, venv, base, residual_scale: float, fade=(), shadow=None, washout_s: float = 0.0,
                 relative: bool = False, road_scaled: bool = False):
        self.base = base
        self.scale = float(residual_scale)
        self.fade = tuple(fade)
        self.washout_s = float(washout_s)
        self.road_scaled = bool(road_scaled)
        self.stroke = float(base.core.stroke[0])
        d = augmented_obs_dim(venv.observation_space.shape[0], base, self.washout_s > 0, self.road_scaled)
        space = spaces.Box(-np.inf, np.inf, shape=(d,), dtype=np.float32)
        super().__init__(venv, observation_space=space)
        # the residual's state: the base's, then the washout filter's, then the road's mean square
        self._state = np.zeros((venv.num_envs, base.state_size() + int(self.washout_s > 0) + int(self.road_scaled)))
        self._obs = None
        self._pending = None
        # paired baseline: (core, controller) of a shadow copy driven by the base alone
        self.shadow = shadow
        if shadow is not None:
            self._sstate = np.zeros((venv.num_envs, shadow[1].state_size()))
            self._sobs = None
        # relative paired reward: the shadow's summed cost and steps in the episode so far
        self.relative = bool(relative)
        if self.relative and shadow is None:
            raise ValueError("a relative paired reward needs the shadow (paired baseline)")
        self._cost_sum = np.zeros(venv.num_envs)
        self._steps = np.zeros(venv.num_envs)

    def _augment(self, obs):
        self._obs = np.asarray(obs, float)
        x, self._pending = residual_begin(self.base, self._obs, self._state)  # the base's step, finished by step_async
        return x

    def _replay(self, members):
        """Start the shadow copies of ``members`` on the same human, road and speed."""
        core, _ = self.shadow
        for i in members:
            core.reset_member(int(i), self.venv.core.episode_options[i])
            self._sstate[i] = 0.0
            self._cost_sum[i] = 0.0
            self._steps[i] = 0.0
        self._sobs = core.observations()

    def reset(self) -> np.ndarray:
        obs = self.venv.reset()
        self._state[:] = 0.0
        if self.shadow is not None:
            self._replay(range(self.num_envs))
        return self._augment(obs)

    def step_async(self, actions: np.ndarray) -> None:
        # the occupants of the episodes now running: a copy that ends resets before its terminal observation
        self._masses = getattr(self.base.core, "occupant_mass_kg", np.zeros(self.num_envs)).copy()
        if self._obs is None:
            raise RuntimeError("step_async before reset: the residual wrapper has no observation to act on")
        pending, self._pending = self._pending, None  # a begun step is finished once (None: the whole step)
        total, self._state = residual_step(self.base, self._obs, self._state, actions, self.scale, self.fade,
                                           self.stroke, self.washout_s, pending=pending,
                                           road_scaled=self.road_scaled)
        self.venv.step_async(total.reshape(self.num_envs, 1))

    def step_wait(self) -> Any:
        obs, rew, done, infos = self.venv.step_wait()
        if self.shadow is not None:
            core, ctrl = self.shadow
            a, self._sstate = ctrl.predict(self._sobs, state=self._sstate)
            base_rew = core.step(np.asarray(a, float).reshape(self.num_envs))["reward"]
            rew = rew - base_rew
            if self.relative:  # over the shadow's mean cost (m/s^2)^2 so far: a relative improvement per step
                self._cost_sum += np.maximum(-base_rew, 0.0)
                self._steps += 1
                warm = self._steps * self.base.dt >= RELATIVE_WARMUP_S
                rew = np.where(warm, rew / np.maximum(self._cost_sum / self._steps, RELATIVE_FLOOR), 0.0)
            rew = rew.astype(np.float32)
            self._sobs = core.observations()
            if done.any():
                self._replay(np.flatnonzero(done))
        for i in np.flatnonzero(done):
            if "terminal_observation" in infos[i]:
                # the final observation with the residual's state at the episode's end (SB3 bootstraps
                # the value of truncated episodes from it)
                t = infos[i]["terminal_observation"][None].astype(float)
                self.base.occupant_mass = self._masses[[i]]  # an occupant-aware base: the ended episode's
                self.base.rows = np.array([i])  # a preview base reads member i's road (the new episode's, already)
                infos[i]["terminal_observation"] = residual_observation(self.base, t, self._state[i:i + 1])[0]
                self.base.occupant_mass = None
                self.base.rows = None
            self._state[i] = 0.0
        return self._augment(obs), rew, done, infos


class ActionRecord(VecEnvWrapper):
    """Passes everything through and keeps every action batch stepped since the last reset, as applied.

    The training environment is deterministic given its seed and the actions applied to it, so this record is
    its state: :func:`agents.training.loop.train` saves it with each checkpoint and a resumed run steps a fresh
    environment through it to the state the interrupted run had (simulators, base controllers, shadow seats,
    the normaliser's statistics and return accumulators alike), without pickling any of them."""

    def __init__(self, venv: VecEnv) -> None:
        super().__init__(venv)
        self.actions: list[np.ndarray] = []

    def reset(self) -> Any:
        self.actions = []
        return self.venv.reset()

    def step_async(self, actions: np.ndarray) -> None:
        self.actions.append(np.array(actions, copy=True))
        self.venv.step_async(actions)

    def step_wait(self) -> Any:
        return self.venv.step_wait()

    def history(self) -> np.ndarray:
        """The actions so far, (steps, num_envs, action dim) (or (0, num_envs, dim) before the first step)."""
        if not self.actions:
            return np.zeros((0, self.num_envs, *(self.action_space.shape or ())), np.float32)
        return np.stack(self.actions)


def make_training_env(cfg: TrainConfig, seed: int | None = None) -> tuple[VecEnv, SB3SeatVecEnv]:
    """The wrapped training VecEnv (without VecNormalize) and its raw core environment."""
    raw = SB3SeatVecEnv(num_envs=cfg.n_envs, seat=ENV_SEATS[cfg.env_id], **cfg.env)
    raw.seed(cfg.seed if seed is None else seed)
    venv: VecEnv = raw
    base = build_base(cfg, raw)
    if base is not None:
        shadow = None
        if cfg.paired_baseline:
            twin = SB3SeatVecEnv(num_envs=cfg.n_envs, seat=ENV_SEATS[cfg.env_id], **cfg.env)
            s0 = cfg.seed if seed is None else seed
            twin.core.seed_noise([[s0, 1, i] for i in range(cfg.n_envs)])  # its own sensor noise
            shadow = (twin.core, build_base(cfg, twin))
        venv = BaseControllerVecEnv(raw, base, cfg.residual_scale, cfg.residual_fade, shadow,
                                    cfg.residual_washout_s, relative=cfg.paired_reward == "relative",
                                    road_scaled=cfg.residual_road_scaled)
    return VecMonitor(venv), raw


__all__ = ["RELATIVE_FLOOR", "RELATIVE_WARMUP_S", "BaseControllerVecEnv", "ActionRecord", "make_training_env"]
