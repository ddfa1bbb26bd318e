"""The configuration of a training run (``TrainConfig``), its TOML form and the shipped defaults.

A run's every hyperparameter lives in a :class:`TrainConfig`, read from and
written to TOML (``agents/configs/{ppo,sac,td3}.toml`` are the shipped ones;
``ridegym train`` writes the full configuration of a run to ``OUT/config.toml``).
A policy folder's ``config.toml`` says how to rebuild the policy's base
controller and observation (:func:`build_base`, :mod:`agents.policy`).
"""

from __future__ import annotations

import dataclasses
import math
import os
import tomllib
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from agents.control.base import Controller
from agents.control.registry import make_controller
from ridegym.checks import integer, is_number
from ridegym.envs import ENV_SEATS
from ridegym.files import atomic_write_text
from ridegym.vehicle import STUDY_SPEED_KMH

ALGOS = ("ppo", "sac", "td3")
"""The stable-baselines3 algorithms a run can use (see :mod:`agents.algorithms`)."""
EVAL_SELECT = ("mean", "mean+worst", "ratio", "ratio+worst")
"""What the best checkpoint minimises (see :func:`selection_score`)."""
PAIRED_REWARDS = ("difference", "relative")
"""What a paired baseline's reward is (see :class:`TrainConfig`, ``paired_reward``)."""
TRAINING_ONLY = ("randomize", "terminate_on_endstop")
"""Environment options of the training environment that the validation environment leaves out."""

CONFIG_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "configs")
BASES = (None, "passive", "skyhook", "lqg", "adaptive_lqg", "lqg_road", "mpc", "mpc_preview")
"""The base controllers a residual policy can sit on (None: the policy acts alone; :mod:`agents.control`)."""


@dataclass
class TrainConfig:
    """Everything a training run depends on (units: SI; speeds km/h as in the environments).

    ``env``: keyword arguments of the environment (``duration_s``, ``road``,
    ``speed_kmh``, ``randomize``, penalties, ...); ``base``: a classic
    controller the policy's action is added to (residual learning) or ``None``
    for a policy that acts alone; ``base_kwargs``: its gains;
    ``residual_scale``: the policy's action in fractions of the force limit;
    ``residual_fade``: ``(start, end)`` fractions of the stroke over which the
    residual fades out with the suspension travel (a safety shield: near the
    end-stops the base controller acts alone; empty: no fade);
    ``residual_washout_s``: time constant (s) of a first-order washout
    (high-pass) filter on the residual force, so the policy cannot shift the
    seat's static position (0: none; see :func:`agents.rl.policy.washout`);
    ``residual_road_scaled``: the residual (its exploration and its authority) also in units of the road's
    severity, the running r.m.s. of the floor's acceleration over 4 m/s^2 (road E at 80 km/h), capped at 1
    (:func:`agents.rl.residual.road_weight`: a fixed exploration force drowns the smooth roads' signal);
    ``zero_init``: start a residual policy's action head at zero (training
    starts at the base controller); ``paired_baseline``: reward the policy
    relative to a shadow copy of each environment driven by the base controller
    alone on the same human, road and speed (common random numbers: the road's
    own contribution to the reward cancels, so the return measures what the
    residual changed; the shadow's reward does not depend on the policy's
    actions, so the policy gradient's expectation is unchanged);
    ``paired_reward``: with the paired baseline, ``"difference"`` (the policy's reward minus the
    shadow's) or ``"relative"`` (that difference over the shadow's mean cost so far in the episode, 0 in its
    first 2 s, :data:`agents.training.envs.RELATIVE_WARMUP_S`, so
    that the return is the relative improvement on the base: a 1 % gain on road A counts as much as one on
    road E, as in the ratio selections and the benchmark's normalised scores, where the difference lets
    the rough roads' squared accelerations, a thousand times road A's, drown the smooth ones);
    ``init_log_std``: SAC's initial log spread;
    ``action_noise_std``: Gaussian exploration noise of TD3 (and SAC), in
    units of the action;
    ``algo_kwargs``: the SB3 algorithm's constructor arguments (``policy_kwargs``
    included); ``normalize``: VecNormalize's arguments; ``eval_*``: the
    validation set and its schedule (timesteps); ``eval_roads``,
    ``eval_speeds_kmh``, ``eval_body_mass_kg``: the validation conditions over the
    operating range (road classes and speeds cycled over the validation humans, body
    masses spread evenly over a (low, high) range in kg; empty: the training
    environment's road and speed, the seed occupant's mass); ``eval_select``: what the
    best checkpoint minimises, ``"mean"`` (the validation mean ride index),
    ``"mean+worst"`` (mean plus the worst validation run: weighs the rough roads,
    which the mean underrates; docs/TRAINING.md, session 3), ``"ratio"`` (the mean
    over the validation runs of ride index / the passive seat's on the same run: every
    road counts alike, whatever its roughness) or ``"ratio+worst"`` (plus the worst
    such ratio: a checkpoint worse than passive anywhere pays for it). A checkpoint
    qualifies if it has no more end-stop hits than the passive seat (the seat's own
    suspension, actuator idle) on the same runs (zero with ``"mean"`` selections).
    """

    algo: str = "ppo"
    env_id: str = "ridegym/ActiveSeat-v0"
    timesteps: int = 1_000_000
    n_envs: int = 16
    seed: int = 0
    env: dict = field(default_factory=lambda: {"duration_s": 10.0, "road": "C", "speed_kmh": 60.0})
    base: str | None = None
    base_kwargs: dict = field(default_factory=dict)
    residual_scale: float = 1.0
    residual_fade: tuple = ()
    residual_washout_s: float = 0.0
    residual_road_scaled: bool = False
    zero_init: bool = True
    paired_baseline: bool = False
    paired_reward: str = "difference"
    init_log_std: float = -2.0
    action_noise_std: float = 0.0
    algo_kwargs: dict = field(default_factory=dict)
    normalize: dict = field(default_factory=lambda: {"norm_obs": True, "norm_reward": True, "clip_obs": 10.0})
    eval_freq: int = 100_000
    eval_humans: int = 26
    eval_duration_s: float = 20.0
    eval_road_seeds: tuple = (1001, 1002)
    eval_select: str = "mean"
    eval_roads: tuple = ()
    eval_speeds_kmh: tuple = ()
    eval_body_mass_kg: tuple = ()
    checkpoint_freq: int = 200_000
    torch_threads: int = 0

    def validate(self) -> None:
        self._check_types()
        if self.algo not in ALGOS:
            raise ValueError(f"algo={self.algo!r}: choose one of {', '.join(ALGOS)}")
        if self.env_id not in ENV_SEATS:
            raise ValueError(f"env_id={self.env_id!r}: choose one of {', '.join(ENV_SEATS)}")
        integer("seed", self.seed, 0, 2 ** 32 - 1)
        for name in ("timesteps", "n_envs", "eval_freq", "eval_humans", "checkpoint_freq"):
            v = getattr(self, name)
            if not (isinstance(v, int) and v >= 1):
                raise ValueError(f"{name}={v!r} must be an integer >= 1")
        if self.base not in BASES:
            raise ValueError(f"base={self.base!r}: choose none or one of {', '.join(b for b in BASES if b)}")
        if not (math.isfinite(self.residual_scale) and 0 < self.residual_scale <= 2):
            raise ValueError(f"residual_scale={self.residual_scale!r} must be in (0, 2]")
        if not (math.isfinite(self.action_noise_std) and self.action_noise_std >= 0):
            raise ValueError(f"action_noise_std={self.action_noise_std!r} must be >= 0")
        if self.residual_fade and not (len(self.residual_fade) == 2 and
                                       0 <= self.residual_fade[0] < self.residual_fade[1] <= 1.5):
            raise ValueError(f"residual_fade={self.residual_fade!r}: give (start, end) fractions of the stroke, "
                             f"0 <= start < end")
        w = self.residual_washout_s
        if not (is_number(w) and math.isfinite(w) and w >= 0):
            raise ValueError(f"residual_washout_s={w!r} must be a time constant >= 0 s (0: no washout)")
        if self.residual_road_scaled and self.base is None:
            raise ValueError("residual_road_scaled needs a base controller (base = 'passive' for the whole force)")
        if self.paired_reward not in PAIRED_REWARDS:
            raise ValueError(f"paired_reward={self.paired_reward!r}: choose one of {', '.join(PAIRED_REWARDS)}")
        if self.paired_reward != "difference" and not self.paired_baseline:
            raise ValueError(f"paired_reward={self.paired_reward!r} needs paired_baseline = true")
        if self.paired_baseline and self.base is None:
            raise ValueError(f"paired_baseline needs a base controller (base = one of {', '.join(b for b in BASES if b)})")
        if "critic_lr_scale" in self.algo_kwargs and self.algo != "ppo":
            raise ValueError(f"algo_kwargs critic_lr_scale is a PPO option; algo is {self.algo!r}")
        if self.eval_select not in EVAL_SELECT:
            raise ValueError(f"eval_select={self.eval_select!r}: choose one of {', '.join(EVAL_SELECT)}")
        from ridegym.road import check_classes

        if self.eval_roads:  # empty: the environment's own road
            check_classes(self.eval_roads, "eval_roads")
        lo, hi = STUDY_SPEED_KMH
        if any(not (is_number(v) and lo <= v <= hi) for v in self.eval_speeds_kmh):
            raise ValueError(f"eval_speeds_kmh={list(self.eval_speeds_kmh)} must be speeds in [{lo:g}, {hi:g}] km/h")
        m = self.eval_body_mass_kg
        if m and not (len(m) == 2 and all(is_number(x) for x in m) and 0 < m[0] <= m[1]):
            raise ValueError(f"eval_body_mass_kg={list(m)} must be (low, high) kg with 0 < low <= high")
        if not self.eval_duration_s > 2.0:
            raise ValueError(f"eval_duration_s={self.eval_duration_s!r} must be > 2 s")

    def _check_types(self) -> None:
        """Every field of the type its default has (ints not bools, numbers not strings), the algorithm's
        numeric options in range: a bad TOML value is a clear error here, not an exception inside SB3."""
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            default = f.default if f.default is not dataclasses.MISSING else f.default_factory()  # type: ignore[operator]
            if f.name == "base":
                if v is not None and not isinstance(v, str):
                    raise ValueError(f"base={v!r} must be a name (none or one of {', '.join(b for b in BASES if b)})")
                continue
            if isinstance(default, bool):
                ok = isinstance(v, bool)
                want = "true or false"
            elif isinstance(default, int):
                ok = isinstance(v, int) and not isinstance(v, bool) or isinstance(v, np.integer)
                want = "a whole number"
            elif isinstance(default, float):
                ok = is_number(v) and math.isfinite(float(v))
                want = "a finite number"
            elif isinstance(default, str):
                ok = isinstance(v, str)
                want = "a string"
            elif isinstance(default, dict):
                ok = isinstance(v, dict)
                want = "a table (mapping)"
            else:  # tuples: lists in TOML
                ok = isinstance(v, (tuple, list))
                want = "a list"
            if not ok:
                raise ValueError(f"{f.name}={v!r} must be {want}")
        if self.torch_threads < 0:
            raise ValueError(f"torch_threads={self.torch_threads!r} must be >= 0 (0: torch's default)")
        limits = {"n_steps": (1, None), "batch_size": (1, None), "n_epochs": (1, None), "buffer_size": (1, None),
                  "learning_starts": (0, None), "gradient_steps": (1, None)}
        for key, (least, _) in limits.items():
            if key in self.algo_kwargs:
                v = self.algo_kwargs[key]
                if not (isinstance(v, int) and not isinstance(v, bool) and v >= least):
                    raise ValueError(f"algo_kwargs {key}={v!r} must be a whole number >= {least}")
        fractions: dict[str, tuple[float, float]] = {"gamma": (0.0, 1.0), "gae_lambda": (0.0, 1.0), "tau": (0.0, 1.0)}
        for key in ("learning_rate", "ent_coef", "vf_coef", "max_grad_norm", "clip_range", "critic_lr_scale",
                    "gamma", "gae_lambda", "tau", "target_kl"):
            if key in self.algo_kwargs:
                v = self.algo_kwargs[key]
                lo, hi = fractions.get(key, (0.0, math.inf))
                if key == "ent_coef" and v == "auto":
                    continue
                if not (is_number(v) and math.isfinite(v) and (lo < v <= hi if key in fractions else v >= 0)):
                    raise ValueError(f"algo_kwargs {key}={v!r} must be a number "
                                     + (f"in ({lo:g}, {hi:g}]" if key in fractions else ">= 0"))
        pk = self.algo_kwargs.get("policy_kwargs", {})
        if not isinstance(pk, dict):
            raise ValueError(f"algo_kwargs policy_kwargs={pk!r} must be a table")
        arch = pk.get("net_arch")
        if arch is not None:
            layers = list(arch.values()) if isinstance(arch, dict) else [arch]
            if not all(isinstance(a, (list, tuple)) and all(isinstance(n, int) and not isinstance(n, bool)
                                                              and n >= 1 for n in a) for a in layers):
                raise ValueError(f"policy_kwargs net_arch={arch!r} must be a list of layer widths (whole numbers "
                                 f">= 1), or a table of such lists (pi, vf / qf)")
        if not isinstance(self.normalize, dict) or any(not isinstance(self.normalize.get(k, True), bool)
                                                       for k in ("norm_obs", "norm_reward")):
            raise ValueError(f"normalize={self.normalize!r}: norm_obs and norm_reward must be true or false")

    # ---------------------------------------------------------- TOML
    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["base"] = d["base"] or "none"
        d["eval_road_seeds"] = list(d["eval_road_seeds"])
        for k in ("eval_roads", "eval_speeds_kmh", "eval_body_mass_kg"):
            d[k] = list(d[k])
        d["residual_fade"] = list(d["residual_fade"])
        return d

    @classmethod
    def from_dict(cls, d: dict) -> TrainConfig:
        known = {f.name for f in dataclasses.fields(cls)}
        bad = sorted(set(d) - known)
        if bad:
            raise ValueError(f"unknown configuration key(s) {bad}; valid: {sorted(known)}")
        d = dict(d)
        if d.get("base") in ("none", "", None):
            d["base"] = None
        if "residual_fade" in d:
            d["residual_fade"] = tuple(float(x) for x in d["residual_fade"])
        if "eval_road_seeds" in d:
            d["eval_road_seeds"] = tuple(int(s) for s in d["eval_road_seeds"])
        for k in ("eval_roads", "eval_speeds_kmh", "eval_body_mass_kg"):
            if k in d:
                d[k] = tuple(d[k])
        cfg = cls(**d)
        cfg.validate()
        return cfg

    @classmethod
    def from_toml(cls, path: str) -> TrainConfig:
        if not os.path.isfile(path):
            raise ValueError(f"configuration file {path!r} does not exist")
        with open(path, "rb") as f:
            try:
                return cls.from_dict(tomllib.load(f))
            except tomllib.TOMLDecodeError as e:
                raise ValueError(f"{path}: not valid TOML ({e})") from None

    def write_toml(self, path: str) -> None:
        import tomli_w

        text = ("# ridegym training configuration (written by ridegym train; SI units, speeds km/h)\n"
                + tomli_w.dumps(_drop_none(self.to_dict())))
        atomic_write_text(path, text)


def _drop_none(d):
    if isinstance(d, dict):
        return {k: _drop_none(v) for k, v in d.items() if v is not None}
    if isinstance(d, (list, tuple)):
        return [_drop_none(v) for v in d]
    return d


def default_config(algo: str = "ppo") -> TrainConfig:
    """The shipped configuration for ``algo`` (``agents/configs/<algo>.toml``)."""
    if algo not in ALGOS:
        raise ValueError(f"algo={algo!r}: choose one of {', '.join(ALGOS)}")
    return TrainConfig.from_toml(os.path.join(CONFIG_DIR, f"{algo}.toml"))


def build_base(cfg: TrainConfig, env: Any) -> Controller | None:
    """The base controller of a residual policy, built for ``env`` (None without a base)."""
    if cfg.base is None:
        return None
    return make_controller(cfg.base, env, **cfg.base_kwargs)


def selection_score(row: dict, select: str = "mean") -> float:
    """What the best checkpoint minimises, from a validation row (``ride_mean``, ``ride_max`` in m/s^2;
    ``ratio_mean``, ``ratio_max``: ride index over the passive seat's on the same runs)."""
    if select not in EVAL_SELECT:
        raise ValueError(f"eval_select={select!r}: choose one of {', '.join(EVAL_SELECT)}")
    key = "ratio" if select.startswith("ratio") else "ride"
    score = float(row[f"{key}_mean"])
    return score + float(row[f"{key}_max"]) if select.endswith("+worst") else score


__all__ = ["ALGOS", "EVAL_SELECT", "PAIRED_REWARDS", "TRAINING_ONLY", "CONFIG_DIR", "BASES", "TrainConfig",
           "default_config", "build_base", "selection_score"]
