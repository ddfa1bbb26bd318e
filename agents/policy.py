"""Trained seat policies: an SB3 model, its observation statistics and (optionally) a base controller.

A policy folder, as ``ridegym train`` writes it (and as the shipped default,
``agents/policies/rl``, is laid out)::

    config.toml          the full training configuration (see agents.config.TrainConfig)
    model.zip            the stable-baselines3 model (weights, optimiser state)
    vecnormalize.pkl     VecNormalize's running observation/reward statistics
    validation.csv       the training curve on the validation humans

:class:`SeatPolicy` turns such a folder into a controller with the same
``predict(obs, state, episode_start, deterministic)`` interface as the classic
controllers of :mod:`agents.controllers`: it builds the base controller (a
residual policy adds its action to, e.g., the LQG) for the environment it will
drive, augments and normalises the observation exactly as in training (frozen
statistics), and returns the total action.

**Security**: SB3 zip files and ``vecnormalize.pkl`` unpickle Python objects:
load only policies you trust.
"""

from __future__ import annotations

import os
import pickle
from typing import Any

import numpy as np

from ridegym.files import atomic_write
from ridegym.seat import SeatParams

from .config import ALGOS, TrainConfig, build_base
from .residual import augmented_obs_dim, residual_observation, residual_step


def algo_class(name: str):
    """The SB3 class of ``algo`` (imported on first use: SB3 and torch load only then)."""
    if name not in ALGOS:
        raise ValueError(f"algo={name!r}: choose one of {', '.join(ALGOS)}")
    from .algorithms import algo_class as sb3_class

    return sb3_class(name)


class SeatPolicy:
    """A trained policy as a batched controller (``predict`` like SB3 and the classic controllers).

    ``model``: an SB3 algorithm; ``obs_rms``: (mean, var) of the policy's
    observations (None: no normalisation); ``base``: a built controller or None;
    ``residual_scale``: the policy's action is scaled by this before it is added
    to the base action; ``fade``: (start, end) fractions of the stroke over which
    the residual fades out with the travel (see :func:`residual_weight`);
    ``washout_s``: time constant of the residual's washout filter (see
    :func:`washout`; 0: none). The recurrent ``state`` that ``predict`` passes
    around is the base controller's state, then the washout filter's.
    """

    def __init__(self, model, obs_rms=None, clip_obs: float = 10.0, epsilon: float = 1e-8, base=None,
                 residual_scale: float = 1.0, name: str = "policy", config: dict | None = None, fade=(),
                 washout_s: float = 0.0):
        self.model = model
        self.obs_rms = obs_rms
        self.clip_obs, self.epsilon = float(clip_obs), float(epsilon)
        self.base = base
        self.residual_scale = float(residual_scale)
        self.fade = tuple(fade)
        self.stroke = float(base.core.sim.seat_params[0].stroke if base is not None else SeatParams().stroke)
        self.washout_s = float(washout_s) if base is not None else 0.0
        self.name = name
        self.config = dict(config or {})

    def state_size(self) -> int:
        return 0 if self.base is None else self.base.state_size() + int(bool(self.washout_s))

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        if self.obs_rms is None:
            return obs
        mean, var = self.obs_rms
        return np.clip((obs - mean) / np.sqrt(var + self.epsilon), -self.clip_obs, self.clip_obs).astype(np.float32)

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(obs, dtype=np.float64)
        single = obs.ndim == 1
        o = obs[None] if single else obs
        n = o.shape[0]
        k = self.state_size()
        state = np.zeros((n, k)) if state is None else np.array(state, float).reshape(n, k)
        if episode_start is not None:
            state[np.asarray(episode_start, bool).reshape(n)] = 0.0
        if self.base is None:
            a, _ = self.model.predict(self.normalize(o.astype(np.float32)), deterministic=deterministic)
            action = np.clip(np.asarray(a, float).reshape(n), -1.0, 1.0)
        else:
            x = residual_observation(self.base, o, state)
            r, _ = self.model.predict(self.normalize(x), deterministic=deterministic)
            action, state = residual_step(self.base, o, state, r, self.residual_scale, self.fade, self.stroke,
                                          self.washout_s)
        action = action.astype(np.float32).reshape(n, 1)
        return (action[0], state[0]) if single else (action, state)

    @classmethod
    def load(cls, path: str, env, model_file: str | None = None) -> "SeatPolicy":
        """Load a policy folder (or a ``model.zip`` inside one) for ``env``; refuses mismatched spaces.

        Only load files you trust: they unpickle.
        """
        folder, zip_path = _locate(path, model_file)
        cfg_path = os.path.join(folder, "config.toml")
        if not os.path.isfile(cfg_path):
            raise ValueError(f"{path!r} has no config.toml next to its model: not a ridegym policy folder "
                             f"(a bare SB3 zip loads with agents.load_policy)")
        cfg = TrainConfig.from_toml(cfg_path)
        base = build_base(cfg, env)
        n_env_obs = env.single_observation_space.shape[0]
        want = augmented_obs_dim(n_env_obs, base, cfg.residual_washout_s > 0)
        model = algo_class(cfg.algo).load(zip_path, device="cpu")
        if model.observation_space.shape != (want,):
            raise ValueError(f"policy {zip_path!r} expects observations of shape {model.observation_space.shape}; "
                             f"this environment (with base {cfg.base!r}) gives ({want},). Make the environment "
                             f"as in its config.toml (obs, preview_m) or retrain")
        if model.action_space.shape != env.single_action_space.shape:
            raise ValueError(f"policy {zip_path!r} acts with shape {model.action_space.shape}, "
                             f"the environment needs {env.single_action_space.shape}")
        obs_rms, clip_obs, eps = None, 10.0, 1e-8
        norm_path = os.path.join(os.path.dirname(zip_path), "vecnormalize.pkl")
        if not os.path.isfile(norm_path):
            norm_path = os.path.join(folder, "vecnormalize.pkl")
        if os.path.isfile(norm_path):
            with open(norm_path, "rb") as f:
                vn = pickle.load(f)  # noqa: S301 (trusted files only, as documented)
            if vn.norm_obs:
                obs_rms = (np.asarray(vn.obs_rms.mean, float), np.asarray(vn.obs_rms.var, float))
                if obs_rms[0].shape != (want,):
                    raise ValueError(f"{norm_path}: statistics for {obs_rms[0].shape} observations, need ({want},)")
            clip_obs, eps = float(vn.clip_obs), float(vn.epsilon)
        return cls(model, obs_rms, clip_obs, eps, base, cfg.residual_scale, name=os.path.basename(folder.rstrip("/")),
                   config=cfg.to_dict(), fade=cfg.residual_fade, washout_s=cfg.residual_washout_s)


def save_policy(model, folder: str) -> None:
    """Write a policy folder's model: ``model.zip`` and, if the model normalises, ``vecnormalize.pkl``.

    Each file is written atomically (a unique temporary name in ``folder``, then renamed).
    """
    os.makedirs(folder, exist_ok=True)
    atomic_write(os.path.join(folder, "model.zip"), model.save)
    vn = model.get_vec_normalize_env()
    if vn is not None:
        atomic_write(os.path.join(folder, "vecnormalize.pkl"), vn.save)


def _locate(path: str, model_file: str | None) -> tuple[str, str]:
    if os.path.isdir(path):
        zip_path = os.path.join(path, model_file or "model.zip")
        if not os.path.isfile(zip_path):
            raise ValueError(f"policy folder {path!r} has no {model_file or 'model.zip'}")
        return _locate(zip_path, None)
    if os.path.isfile(path):
        # a model.zip in a run folder, in its best/ or in checkpoints/step_N/: the nearest config.toml above
        here = os.path.dirname(os.path.abspath(path))
        for folder in (here, os.path.dirname(here), os.path.dirname(os.path.dirname(here))):
            if os.path.isfile(os.path.join(folder, "config.toml")):
                return folder, path
        return here, path
    raise ValueError(f"policy {path!r} does not exist (give a policy folder or its model.zip)")


def is_policy_folder(path: str) -> bool:
    """True when ``path`` is a ridegym policy folder or a model inside one."""
    try:
        folder, _ = _locate(path, None)
    except ValueError:
        return False
    return os.path.isfile(os.path.join(folder, "config.toml"))


def default_policy_path() -> str:
    """The policy shipped with the package (``agents/policies/rl``)."""
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), "policies", "rl")


def policy_info(path: str) -> dict[str, Any]:
    """The configuration of a policy folder, without loading the model."""
    folder, _ = _locate(path, None)
    return TrainConfig.from_toml(os.path.join(folder, "config.toml")).to_dict()
