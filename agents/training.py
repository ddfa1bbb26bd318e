"""Training robust seat controllers with stable-baselines3 (``ridegym train``).

The pipeline::

    SB3SeatVecEnv (N batched seats, domain randomisation on)
      -> BaseControllerVecEnv (optional residual on a classic law: LQG, skyhook, ...)
      -> VecMonitor -> VecNormalize (observation and reward statistics, saved with the model)
      -> PPO / SAC / TD3

Every hyperparameter lives in a TOML file (``agents/configs/*.toml``; the full
configuration of a run is written to ``OUT/config.toml``). During training a
:class:`ValidationCallback` scores the current policy, with frozen
normalisation, on a fixed validation set: humans at gPC regression nodes of the
12 stiffness and damping values (5 %), each on its own fixed road; the best
policy so far (lowest mean ride index among those without end-stop hits) is
kept in ``OUT/best``. Checkpoints (model and statistics) go to
``OUT/checkpoints``; TensorBoard logs to ``OUT/tb``; ``--resume`` continues from
the newest checkpoint.
"""

from __future__ import annotations

import csv
import dataclasses
import glob
import json
import math
import os
import re
import shutil
import time
import tomllib
from dataclasses import dataclass, field

import numpy as np

from .policy import ALGOS, SeatPolicy, _algo_class, augmented_obs_dim, residual_observation, residual_step

CONFIG_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "configs")
BASES = (None, "passive", "skyhook", "lqg")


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
    seat's static position (0: none; see :func:`agents.policy.washout`);
    ``zero_init``: start a residual policy's action head at zero (training
    starts at the base controller); ``paired_baseline``: reward the policy
    relative to a shadow copy of each environment driven by the base controller
    alone on the same human, road and speed (common random numbers: the road's
    own contribution to the reward cancels, so the return measures what the
    residual changed; the shadow's reward does not depend on the policy's
    actions, so the policy gradient's expectation is unchanged);
    ``init_log_std``: SAC's initial log spread;
    ``action_noise_std``: Gaussian exploration noise of TD3 (and SAC), in
    units of the action;
    ``algo_kwargs``: the SB3 algorithm's constructor arguments (``policy_kwargs``
    included); ``normalize``: VecNormalize's arguments; ``eval_*``: the
    validation set and its schedule (timesteps); ``eval_select``: what the
    best hit-free checkpoint minimises, ``"mean"`` (the validation mean ride
    index) or ``"mean+worst"`` (mean plus the worst validation run: weighs the
    rough roads, which the mean underrates; docs/TRAINING.md, session 3).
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
    zero_init: bool = True
    paired_baseline: bool = False
    init_log_std: float = -2.0
    action_noise_std: float = 0.0
    algo_kwargs: dict = field(default_factory=dict)
    normalize: dict = field(default_factory=lambda: {"norm_obs": True, "norm_reward": True, "clip_obs": 10.0})
    eval_freq: int = 100_000
    eval_humans: int = 26
    eval_duration_s: float = 20.0
    eval_road_seeds: tuple = (1001, 1002)
    eval_select: str = "mean"
    checkpoint_freq: int = 200_000
    torch_threads: int = 0

    def validate(self) -> None:
        if self.algo not in ALGOS:
            raise ValueError(f"algo={self.algo!r}: choose one of {', '.join(ALGOS)}")
        from .evaluation import ENV_SEATS

        if self.env_id not in ENV_SEATS:
            raise ValueError(f"env_id={self.env_id!r}: choose one of {', '.join(ENV_SEATS)}")
        for name in ("timesteps", "n_envs", "eval_freq", "eval_humans", "checkpoint_freq"):
            v = getattr(self, name)
            if not (isinstance(v, int) and v >= 1):
                raise ValueError(f"{name}={v!r} must be an integer >= 1")
        if self.base not in BASES:
            raise ValueError(f"base={self.base!r}: choose none, passive, skyhook or lqg")
        if not (math.isfinite(self.residual_scale) and 0 < self.residual_scale <= 2):
            raise ValueError(f"residual_scale={self.residual_scale!r} must be in (0, 2]")
        if not (math.isfinite(self.action_noise_std) and self.action_noise_std >= 0):
            raise ValueError(f"action_noise_std={self.action_noise_std!r} must be >= 0")
        if self.residual_fade and not (len(self.residual_fade) == 2 and
                                       0 <= self.residual_fade[0] < self.residual_fade[1] <= 1.5):
            raise ValueError(f"residual_fade={self.residual_fade!r}: give (start, end) fractions of the stroke, "
                             f"0 <= start < end")
        w = self.residual_washout_s
        if not (isinstance(w, (int, float)) and math.isfinite(w) and w >= 0):
            raise ValueError(f"residual_washout_s={w!r} must be a time constant >= 0 s (0: no washout)")
        if self.paired_baseline and self.base is None:
            raise ValueError("paired_baseline needs a base controller (base = 'lqg', 'skyhook' or 'passive')")
        if "critic_lr_scale" in self.algo_kwargs and self.algo != "ppo":
            raise ValueError(f"algo_kwargs critic_lr_scale is a PPO option; algo is {self.algo!r}")
        if self.eval_select not in EVAL_SELECT:
            raise ValueError(f"eval_select={self.eval_select!r}: choose one of {', '.join(EVAL_SELECT)}")
        if not self.eval_duration_s > 2.0:
            raise ValueError(f"eval_duration_s={self.eval_duration_s!r} must be > 2 s")

    # ---------------------------------------------------------- TOML
    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["base"] = d["base"] or "none"
        d["eval_road_seeds"] = list(d["eval_road_seeds"])
        d["residual_fade"] = list(d["residual_fade"])
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "TrainConfig":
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
        cfg = cls(**d)
        cfg.validate()
        return cfg

    @classmethod
    def from_toml(cls, path: str) -> "TrainConfig":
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


def atomic_write_text(path: str, text: str) -> None:
    from ridegym.cli import atomic_write_bytes

    atomic_write_bytes(path, text.encode())


def default_config(algo: str = "ppo") -> TrainConfig:
    """The shipped configuration for ``algo`` (``agents/configs/<algo>.toml``)."""
    if algo not in ALGOS:
        raise ValueError(f"algo={algo!r}: choose one of {', '.join(ALGOS)}")
    return TrainConfig.from_toml(os.path.join(CONFIG_DIR, f"{algo}.toml"))


def build_base(cfg: TrainConfig, env):
    """The base controller of a residual policy, built for ``env`` (None without a base)."""
    if cfg.base is None:
        return None
    from .controllers import make_controller

    return make_controller(cfg.base, env, **cfg.base_kwargs)


# ------------------------------------------------------------- env wrapper
def _vec_env_wrapper():
    from stable_baselines3.common.vec_env import VecEnvWrapper

    class BaseControllerVecEnv(VecEnvWrapper):
        """Residual learning on a classic controller: total action = base + scale x policy action.

        The policy observes the environment's observation, the base action and the
        base controller's state (for LQG: its Kalman estimate of the coupled
        model and the weighting filters); the base's internal model is propagated
        with the total force actually applied.
        """

        def __init__(self, venv, base, residual_scale: float, fade=(), shadow=None, washout_s: float = 0.0):
            from gymnasium import spaces

            self.base = base
            self.scale = float(residual_scale)
            self.fade = tuple(fade)
            self.washout_s = float(washout_s)
            self.stroke = float(base.core.sim.seat_params[0].stroke)
            d = augmented_obs_dim(venv.observation_space.shape[0], base, self.washout_s > 0)
            space = spaces.Box(-np.inf, np.inf, shape=(d,), dtype=np.float32)
            super().__init__(venv, observation_space=space)
            # the residual's state: the base's, then the washout filter's
            self._state = np.zeros((venv.num_envs, base.state_size() + int(self.washout_s > 0)))
            self._obs = None
            # paired baseline: (core, controller) of a shadow copy driven by the base alone
            self.shadow = shadow
            if shadow is not None:
                self._sstate = np.zeros((venv.num_envs, shadow[1].state_size()))
                self._sobs = None

        def _augment(self, obs):
            self._obs = np.asarray(obs, float)
            return residual_observation(self.base, self._obs, self._state)

        def _replay(self, members):
            """Start the shadow copies of ``members`` on the same human, road and speed."""
            core, _ = self.shadow
            for i in members:
                core.reset_member(int(i), self.venv.core.episode_options[i])
                self._sstate[i] = 0.0
            self._sobs = core.observations()

        def reset(self):
            obs = self.venv.reset()
            self._state[:] = 0.0
            if self.shadow is not None:
                self._replay(range(self.num_envs))
            return self._augment(obs)

        def step_async(self, actions):
            total, self._state = residual_step(self.base, self._obs, self._state, actions, self.scale, self.fade,
                                               self.stroke, self.washout_s)
            self.venv.step_async(total.reshape(self.num_envs, 1))

        def step_wait(self):
            obs, rew, done, infos = self.venv.step_wait()
            if self.shadow is not None:
                core, ctrl = self.shadow
                a, self._sstate = ctrl.predict(self._sobs, state=self._sstate)
                base_rew = core.step(np.asarray(a, float).reshape(self.num_envs))["reward"]
                rew = (rew - base_rew).astype(np.float32)
                self._sobs = core.observations()
                if done.any():
                    self._replay(np.flatnonzero(done))
            for i in np.flatnonzero(done):
                if "terminal_observation" in infos[i]:
                    # the final observation with the residual's state at the episode's end (SB3 bootstraps
                    # the value of truncated episodes from it)
                    t = infos[i]["terminal_observation"][None].astype(float)
                    infos[i]["terminal_observation"] = residual_observation(self.base, t, self._state[i:i + 1])[0]
                self._state[i] = 0.0
            return self._augment(obs), rew, done, infos

    return BaseControllerVecEnv


def make_training_env(cfg: TrainConfig, seed: int | None = None):
    """The wrapped training VecEnv (without VecNormalize) and its raw core environment."""
    from stable_baselines3.common.vec_env import VecMonitor

    from ridegym.envs.sb3 import SB3SeatVecEnv

    from .evaluation import ENV_SEATS

    raw = SB3SeatVecEnv(num_envs=cfg.n_envs, seat=ENV_SEATS[cfg.env_id], **cfg.env)
    raw.seed(cfg.seed if seed is None else seed)
    venv = raw
    base = build_base(cfg, raw)
    if base is not None:
        shadow = None
        if cfg.paired_baseline:
            twin = SB3SeatVecEnv(num_envs=cfg.n_envs, seat=ENV_SEATS[cfg.env_id], **cfg.env)
            s0 = cfg.seed if seed is None else seed
            twin.core.rngs = [np.random.default_rng([s0, 1, i]) for i in range(cfg.n_envs)]  # sensor noise
            shadow = (twin.core, build_base(cfg, twin))
        venv = _vec_env_wrapper()(raw, base, cfg.residual_scale, cfg.residual_fade, shadow,
                                  cfg.residual_washout_s)
    return VecMonitor(venv), raw


# ------------------------------------------------------------- validation
def validation_members(cfg: TrainConfig) -> list[dict]:
    """Reset options of the validation episodes: humans at gPC nodes, fixed roads."""
    from uq import Uncertain, nodes, nominal_value

    from ridegym.human import STIFFNESS_DAMPING

    unc = [Uncertain(n, nominal_value(n), 0.05) for n in STIFFNESS_DAMPING]
    xi = nodes(unc, 1, "regression", oversampling=cfg.eval_humans / (len(unc) + 1))[:, :cfg.eval_humans]
    seeds = list(cfg.eval_road_seeds)
    road = cfg.env.get("road", "C")
    speed = cfg.env.get("speed_kmh", 60.0)
    return [{"human": {u.name: float(u.to_physical(xi[d, i])) for d, u in enumerate(unc)},
             "road_seed": seeds[i % len(seeds)], "road": road, "speed_kmh": speed} for i in range(xi.shape[1])]


def validate_policy(policy, cfg: TrainConfig, members: list[dict]) -> dict:
    """Ride index (mean, max), end-stop hits and force of ``policy`` on the validation episodes."""
    from .evaluation import rollout

    env_kw = {k: v for k, v in cfg.env.items() if k not in TRAINING_ONLY}
    env_kw.update(duration_s=cfg.eval_duration_s, randomize=False)
    res = rollout(cfg.env_id, policy, episodes=len(members), seed=0, window_s=(2.0, None), env_kwargs=env_kw,
                  member_options=members)
    r = np.asarray(res["ride_index"], float)
    return {"ride_mean": float(np.mean(r)), "ride_max": float(np.max(r)),
            "end_stop_hits": int(sum(res["end_stop_hits"])), "max_travel_m": float(max(res["max_travel_m"])),
            "force_rms_n": float(np.mean(res["force_rms_n"]))}


def _callbacks(cfg: TrainConfig, out: str, members: list[dict], t_start: float, t_offset: float):
    from stable_baselines3.common.callbacks import BaseCallback

    class ValidationCallback(BaseCallback):
        """Scores the policy on the validation set; keeps the best; writes the curve and checkpoints."""

        def __init__(self):
            super().__init__()
            self.last_eval = -1
            self.last_ckpt = 0
            self.best = math.inf
            best = os.path.join(out, "best", "validation.json")
            curve = os.path.join(out, "validation.csv")
            if os.path.isfile(best):  # a resumed run: the best so far, even if it came after the checkpoint
                with open(best) as f:
                    self.best = selection_score(json.load(f), cfg.eval_select)
            elif os.path.isfile(curve):
                with open(curve) as f:
                    rows = list(csv.DictReader(f))
                ok = [selection_score(r, cfg.eval_select) for r in rows if int(r["end_stop_hits"]) == 0]
                self.best = min(ok) if ok else math.inf

        def _on_training_start(self):
            self.last_eval = self.num_timesteps - cfg.eval_freq if self.num_timesteps == 0 else self.num_timesteps
            self.last_ckpt = self.num_timesteps

        def _on_step(self) -> bool:
            if self.num_timesteps - self.last_eval >= cfg.eval_freq:
                self.last_eval = self.num_timesteps
                self.evaluate()
            if self.num_timesteps - self.last_ckpt >= cfg.checkpoint_freq:
                self.last_ckpt = self.num_timesteps
                folder = os.path.join(out, "checkpoints", f"step_{self.num_timesteps:09d}")
                save_run(self.model, folder)
                wall = t_offset + time.perf_counter() - t_start
                atomic_write_text(os.path.join(folder, "progress.json"),
                                  json.dumps({"timesteps": int(self.num_timesteps), "wall_s": round(wall, 1)}))
            return True

        def evaluate(self):
            vn = self.model.get_vec_normalize_env()
            pol = _policy_of(self.model, vn, cfg)
            m = validate_policy(pol, cfg, members)
            for k, v in m.items():
                self.logger.record(f"validation/{k}", v)
            wall = t_offset + time.perf_counter() - t_start
            m.update(timesteps=int(self.num_timesteps), wall_s=round(wall, 1))
            _append_curve(os.path.join(out, "validation.csv"), m)
            if m["end_stop_hits"] == 0 and selection_score(m, cfg.eval_select) < self.best:
                self.best = selection_score(m, cfg.eval_select)
                save_run(self.model, os.path.join(out, "best"))
                cfg.write_toml(os.path.join(out, "best", "config.toml"))
                atomic_write_text(os.path.join(out, "best", "validation.json"), json.dumps(m, indent=1))

        def _on_training_end(self):
            self.evaluate()

    return ValidationCallback()


EVAL_SELECT = ("mean", "mean+worst")


def selection_score(row: dict, select: str = "mean") -> float:
    """What the best checkpoint minimises, from a validation row (``ride_mean``, ``ride_max``; m/s^2)."""
    if select not in EVAL_SELECT:
        raise ValueError(f"eval_select={select!r}: choose one of {', '.join(EVAL_SELECT)}")
    score = float(row["ride_mean"])
    return score + float(row["ride_max"]) if select == "mean+worst" else score


TRAINING_ONLY = ("randomize", "terminate_on_endstop")  # not part of the environment a policy is scored in
CURVE_FIELDS = ("timesteps", "wall_s", "ride_mean", "ride_max", "end_stop_hits", "max_travel_m", "force_rms_n")


def _append_curve(path: str, row: dict) -> None:
    rows = []
    if os.path.isfile(path):
        with open(path) as f:
            rows = list(csv.DictReader(f))
    _write_curve(path, [r for r in rows if int(r["timesteps"]) < row["timesteps"]] + [row])


def _write_curve(path: str, rows: list[dict]) -> None:
    import io

    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=CURVE_FIELDS, extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow(r)
    atomic_write_text(path, buf.getvalue())


def _policy_of(model, vn, cfg: TrainConfig) -> "SeatPolicy":
    """The model being trained as a frozen-statistics controller (a callable of the env)."""
    obs_rms = None
    clip, eps = 10.0, 1e-8
    if vn is not None and vn.norm_obs:
        obs_rms = (vn.obs_rms.mean.copy(), vn.obs_rms.var.copy())
        clip, eps = vn.clip_obs, vn.epsilon

    def make(env):
        return SeatPolicy(model, obs_rms, clip, eps, build_base(cfg, env), cfg.residual_scale,
                          fade=cfg.residual_fade, washout_s=cfg.residual_washout_s)

    return make


def save_run(model, folder: str) -> None:
    """model.zip and vecnormalize.pkl into ``folder``, each written atomically."""
    os.makedirs(folder, exist_ok=True)
    tmp = os.path.join(folder, ".tmp-model.zip")
    model.save(tmp)
    os.replace(tmp, os.path.join(folder, "model.zip"))
    vn = model.get_vec_normalize_env()
    if vn is not None:
        tmp = os.path.join(folder, ".tmp-vecnormalize.pkl")
        vn.save(tmp)
        os.replace(tmp, os.path.join(folder, "vecnormalize.pkl"))


def _latest_checkpoint(out: str) -> tuple[str, int] | None:
    found = []
    for d in glob.glob(os.path.join(out, "checkpoints", "step_*")):
        m = re.search(r"step_(\d+)$", d)
        if m and os.path.isfile(os.path.join(d, "model.zip")):
            found.append((int(m.group(1)), d))
    return (max(found)[1], max(found)[0]) if found else None


def _schedules(kwargs: dict) -> dict:
    """``"linear:X"`` for ``learning_rate`` / ``clip_range``: X at the start, falling linearly to 0."""
    out = dict(kwargs)
    for key in ("learning_rate", "clip_range"):
        v = out.get(key)
        if isinstance(v, str):
            kind, _, num = v.partition(":")
            try:
                x = float(num)
            except ValueError:
                x = math.nan
            if kind != "linear" or not (x > 0):
                raise ValueError(f"{key}={v!r}: give a number or 'linear:X' with X > 0")
            out[key] = _Linear(x)
    return out


class _Linear:
    """A picklable linear schedule (SB3 passes the remaining progress, 1 -> 0)."""

    def __init__(self, x: float):
        self.x = x

    def __call__(self, progress_remaining: float) -> float:
        return self.x * progress_remaining


def _zero_init(model, cfg: TrainConfig) -> None:
    """Start a residual policy at the base controller: the action head's weights and bias at 0."""
    import torch

    pol = model.policy
    heads = []
    if hasattr(pol, "action_net"):  # PPO
        heads.append(pol.action_net)
    for name in ("actor", "actor_target"):  # SAC / TD3
        a = getattr(pol, name, None)
        if a is not None:
            heads.append(getattr(a, "mu", None))
    with torch.no_grad():
        ls = getattr(getattr(pol, "actor", None), "log_std", None)
        if isinstance(ls, torch.nn.Linear):  # SAC: a state-independent initial spread
            ls.weight.zero_()
            ls.bias.fill_(cfg.init_log_std)
        for h in heads:
            if h is None:
                continue
            last = h if isinstance(h, torch.nn.Linear) else [m for m in h.modules() if isinstance(m, torch.nn.Linear)][-1]
            last.weight.zero_()
            last.bias.zero_()


def train(cfg: TrainConfig, out: str, resume: bool = False, progress: bool = True, verbose: int = 0) -> dict:
    """Train a policy as ``cfg`` says into the folder ``out``; returns a summary.

    ``resume``: continue from the newest checkpoint in ``out`` (its config.toml
    must equal ``cfg``), to ``cfg.timesteps`` in total. The final model, its
    statistics and the configuration land in ``out``; the best validation model
    in ``out/best``.
    """
    import torch
    from stable_baselines3.common.vec_env import VecNormalize

    cfg.validate()
    if cfg.torch_threads:
        torch.set_num_threads(cfg.torch_threads)
    os.makedirs(out, exist_ok=True)
    cfg_path = os.path.join(out, "config.toml")
    t_offset = 0.0
    start = None
    if resume:
        if not os.path.isfile(cfg_path):
            raise ValueError(f"nothing to resume in {out!r}: no config.toml")
        old = TrainConfig.from_toml(cfg_path)
        if {k: v for k, v in old.to_dict().items() if k != "timesteps"} != \
                {k: v for k, v in cfg.to_dict().items() if k != "timesteps"}:
            raise ValueError(f"{out}/config.toml differs from the configuration given; resume with the same one")
        start = _latest_checkpoint(out)
        if start is None:
            raise ValueError(f"nothing to resume in {out!r}: no checkpoint yet")
        curve = os.path.join(out, "validation.csv")
        rows = []
        if os.path.isfile(curve):  # the curve beyond the checkpoint is measured again
            with open(curve) as f:
                rows = [r for r in csv.DictReader(f) if int(r["timesteps"]) <= start[1]]
            _write_curve(curve, rows)
        progress = os.path.join(start[0], "progress.json")
        t_offset = float(rows[-1]["wall_s"]) if rows else 0.0  # time spent up to the checkpoint's validation
        if os.path.isfile(progress):
            with open(progress) as f:
                t_offset = max(t_offset, float(json.load(f)["wall_s"]))
    elif os.path.isfile(os.path.join(out, "model.zip")) or _latest_checkpoint(out):
        raise ValueError(f"{out!r} already holds a run; use --resume or another --out")
    cfg.write_toml(cfg_path)
    members = validation_members(cfg)
    venv, _ = make_training_env(cfg)
    algo = _algo_class(cfg.algo)
    if start is not None:
        folder, done_steps = start
        vn = VecNormalize.load(os.path.join(folder, "vecnormalize.pkl"), venv)
        model = algo.load(os.path.join(folder, "model.zip"), env=vn, device="cpu")
        # after a resume the validation curve beyond the checkpoint is recomputed
    else:
        done_steps = 0
        vn = VecNormalize(venv, gamma=cfg.algo_kwargs.get("gamma", 0.99), **cfg.normalize)
        tb = os.path.join(out, "tb")
        try:
            import tensorboard  # noqa: F401
        except ImportError:
            tb = None
        extra = {}
        if cfg.action_noise_std > 0 and cfg.algo in ("sac", "td3"):
            from stable_baselines3.common.noise import NormalActionNoise

            extra["action_noise"] = NormalActionNoise(np.zeros(1), np.full(1, cfg.action_noise_std))
        model = algo("MlpPolicy", vn, seed=cfg.seed, device="cpu", tensorboard_log=tb, verbose=verbose,
                     **_schedules(cfg.algo_kwargs), **extra)
        if cfg.base is not None and cfg.zero_init:
            _zero_init(model, cfg)
    t0 = time.perf_counter()
    cb = _callbacks(cfg, out, members, t0, t_offset)
    remaining = cfg.timesteps - done_steps
    if remaining > 0:
        model.learn(total_timesteps=remaining, callback=cb, progress_bar=progress and _has_rich(),
                    reset_num_timesteps=start is None, tb_log_name=cfg.algo)
    save_run(model, out)
    wall = t_offset + time.perf_counter() - t0
    summary = {"out": out, "timesteps": int(model.num_timesteps), "wall_s": round(wall, 1),
               "best_score": cb.best if math.isfinite(cb.best) else None, "select": cfg.eval_select}
    _plot_curve(out)
    return summary


def _has_rich() -> bool:
    try:
        import rich  # noqa: F401
        import tqdm  # noqa: F401
    except ImportError:
        return False
    return True


def _plot_curve(out: str) -> None:
    """training_curve.png from validation.csv (ride index of the validation humans against steps)."""
    path = os.path.join(out, "validation.csv")
    if not os.path.isfile(path):
        return
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.array([float(r["timesteps"]) for r in rows])
    m = np.array([float(r["ride_mean"]) for r in rows])
    mx = np.array([float(r["ride_max"]) for r in rows])
    hits = np.array([int(r["end_stop_hits"]) for r in rows])
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(t / 1e6, m, "o-", label="mean over validation humans")
    ax.plot(t / 1e6, mx, "--", label="worst validation human")
    if hits.any():
        ax.plot(t[hits > 0] / 1e6, m[hits > 0], "rx", label="end-stop hits")
    ax.set_xlabel("environment steps (millions)")
    ax.set_ylabel("ride index (m/s$^2$)")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    tmp = os.path.join(out, ".tmp-training_curve.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    os.replace(tmp, os.path.join(out, "training_curve.png"))


def copy_policy(run: str, dest: str, which: str = "best") -> None:
    """Copy a run's ``best`` (or ``final``) policy with its config and curve into ``dest``."""
    src = os.path.join(run, "best") if which == "best" else run
    os.makedirs(dest, exist_ok=True)
    for name in ("model.zip", "vecnormalize.pkl"):
        shutil.copy2(os.path.join(src, name), os.path.join(dest, name))
    for name in ("config.toml", "validation.csv", "training_curve.png"):
        if os.path.isfile(os.path.join(run, name)):
            shutil.copy2(os.path.join(run, name), os.path.join(dest, name))


__all__ = ["TrainConfig", "train", "default_config", "make_training_env", "validation_members",
           "validate_policy", "save_run", "copy_policy", "build_base"]
