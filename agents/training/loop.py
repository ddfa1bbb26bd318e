"""Training robust seat controllers with stable-baselines3 (``ridegym train``).

The pipeline::

    SB3SeatVecEnv (N batched seats, domain randomisation on)
      -> BaseControllerVecEnv (optional residual on a classic law: LQG, skyhook, ...)
      -> VecMonitor -> VecNormalize (observation and reward statistics, saved with the model)
      -> PPO / SAC / TD3

Every hyperparameter lives in a TOML file (``agents/configs/*.toml``; the full
configuration of a run is written to ``OUT/config.toml``; :mod:`agents.config`).
The VecEnv stack is built in :mod:`agents.vec_env`, validation and the curve
live in :mod:`agents.validation`, the policy folder format in :mod:`agents.policy`. During training a
:class:`ValidationCallback` scores the current policy, with frozen
normalisation, on a fixed validation set: humans at gPC regression nodes of the
12 stiffness and damping values (5 %), each on its own fixed road; the best
policy so far (lowest mean ride index among those without end-stop hits) is
kept in ``OUT/best``. Checkpoints (model and statistics) go to
``OUT/checkpoints``; TensorBoard logs to ``OUT/tb``; ``--resume`` continues from
the newest checkpoint.
"""

from __future__ import annotations

import glob
import importlib.util
import json
import math
import os
import re
import sys
import time
import warnings

import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.running_mean_std import RunningMeanStd
from stable_baselines3.common.vec_env import VecNormalize

from agents.rl.config import TrainConfig
from agents.rl.policy import NORMALIZATION_FILE, algo_class, load_model, save_policy
from agents.training.envs import ActionRecord, make_training_env
from agents.training.validation import (
    RESUME_ACTIONS,
    RESUME_RNG,
    ValidationCallback,
    passive_reference,
    plot_curve,
    read_curve,
    restore_rng,
    save_resume_state,
    validation_members,
    write_curve,
)
from ridegym.progress import HEARTBEAT_S, format_duration, is_terminal


def checkpoints(out: str) -> list[tuple[int, str]]:
    """The complete checkpoints of the run in ``out``: (timesteps, folder), oldest first. A checkpoint is complete
    once its ``progress.json``, written last, is there (one cut short by an interruption is passed over)."""
    found = []
    for d in glob.glob(os.path.join(out, "checkpoints", "step_*")):
        m = re.search(r"step_(\d+)$", d)
        if m and all(os.path.isfile(os.path.join(d, f)) for f in ("model.zip", "progress.json")):
            found.append((int(m.group(1)), d))
    return sorted(found)


def _latest_checkpoint(out: str) -> tuple[str, int] | None:
    found = checkpoints(out)
    return (found[-1][1], found[-1][0]) if found else None


def _final_model_point(out: str) -> tuple[str, int] | None:
    """The run's final model as a resume point (``out``, its timesteps from the last validation row), if the run
    ended (a run shorter than ``checkpoint_freq`` has no checkpoint to resume from, only this)."""
    rows = read_curve(os.path.join(out, "validation.csv"))
    if rows and all(os.path.isfile(os.path.join(out, f)) for f in ("model.zip", NORMALIZATION_FILE)):
        return out, int(rows[-1]["timesteps"])
    return None


def run_finished(out: str, timesteps: int) -> bool:
    """Whether the training run in ``out`` ended: its final model is there and its last validation row
    (taken when a run ends) reached ``timesteps``."""
    rows = read_curve(os.path.join(out, "validation.csv"))
    return os.path.isfile(os.path.join(out, "model.zip")) and bool(rows) and int(rows[-1]["timesteps"]) >= timesteps


def check_same_recipe(cfg: TrainConfig, out: str) -> None:
    """ValueError unless the run in ``out`` (its config.toml) has ``cfg``'s configuration, timesteps aside."""
    old = TrainConfig.from_toml(os.path.join(out, "config.toml"))
    if {k: v for k, v in old.to_dict().items() if k != "timesteps"} != \
            {k: v for k, v in cfg.to_dict().items() if k != "timesteps"}:
        raise ValueError(f"{out}/config.toml differs from the configuration given; use the same one, or "
                         f"another folder")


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


def _resume_point(cfg: TrainConfig, out: str) -> tuple[tuple[str, int], float]:
    """The newest checkpoint of the run in ``out`` (folder, timesteps) and the wall time spent up to it (s).

    The validation curve beyond the checkpoint is cut off: it is measured again.
    """
    if not os.path.isfile(os.path.join(out, "config.toml")):
        raise ValueError(f"nothing to resume in {out!r}: no config.toml")
    check_same_recipe(cfg, out)
    start = _latest_checkpoint(out)
    final = _final_model_point(out)
    if final is not None and (start is None or final[1] > start[1]):  # a run that ended before a checkpoint
        start = final
    if start is None:
        raise ValueError(f"nothing to resume in {out!r}: no checkpoint yet")
    if run_finished(out, cfg.timesteps):
        # resuming would only cut its last validation rows and overwrite its final model
        raise ValueError(f"the run in {out!r} is finished (timesteps={cfg.timesteps} reached); give more "
                         f"timesteps to continue it")
    curve = os.path.join(out, "validation.csv")
    rows = [r for r in read_curve(curve) if int(r["timesteps"]) <= start[1]]
    if os.path.isfile(curve):
        write_curve(curve, rows)
    t_offset = float(rows[-1]["wall_s"]) if rows else 0.0  # time spent up to the checkpoint's validation
    progress_file = os.path.join(start[0], "progress.json")
    if os.path.isfile(progress_file):
        with open(progress_file) as f:
            t_offset = max(t_offset, float(json.load(f)["wall_s"]))
    return start, t_offset


def _normalizer(cfg: TrainConfig, venv, state: dict | None = None) -> VecNormalize:
    """VecNormalize on ``venv`` as the config says, with a checkpoint's statistics (``normalization.json``)."""
    vn = VecNormalize(ActionRecord(venv), gamma=cfg.algo_kwargs.get("gamma", 0.99), **cfg.normalize)
    if state is not None:
        assert isinstance(vn.obs_rms, RunningMeanStd)  # a Box observation space: one set of statistics
        vn.obs_rms.mean, vn.obs_rms.var = np.asarray(state["obs_mean"]), np.asarray(state["obs_var"])
        vn.obs_rms.count = state["obs_count"]
        vn.ret_rms.mean, vn.ret_rms.var = np.asarray(state["ret_mean"]), np.asarray(state["ret_var"])
        vn.ret_rms.count = state["ret_count"]
    return vn


def _resumed_model(cfg: TrainConfig, folder: str, venv):
    """The model of a checkpoint folder on ``venv`` (nothing unpickled: the schedules come from the config)."""
    with open(os.path.join(folder, NORMALIZATION_FILE)) as f:
        vn = _normalizer(cfg, venv, json.load(f))
    extra = {k: v for k, v in _schedules(cfg.algo_kwargs).items()
             if k in ("learning_rate", "clip_range", "train_freq")}
    if cfg.action_noise_std > 0 and cfg.algo in ("sac", "td3"):
        extra["action_noise"] = NormalActionNoise(np.zeros(1), np.full(1, cfg.action_noise_std))
    model = load_model(os.path.join(folder, "model.zip"), cfg.algo, custom_objects=extra)
    model.set_env(vn)
    return model


def _replay(cfg: TrainConfig, folder: str, model) -> str | None:
    """Bring the resumed model's fresh training environment to the checkpoint's state: seed and reset it as the
    run did, then step it, normaliser included, through the checkpoint's recorded actions
    (:class:`agents.training.envs.ActionRecord`); SB3's last observation is the replay's. Returns None when the
    replay reproduced the checkpoint's normaliser statistics bit for bit, else why the resumed run cannot
    continue exactly (then it goes on from the checkpoint's statistics and a fresh reset)."""
    path = os.path.join(folder, RESUME_ACTIONS)
    if not os.path.isfile(path):
        return f"the checkpoint has no {RESUME_ACTIONS} (written by ridegym 0.7.1 and later)"
    actions = np.load(path, allow_pickle=False)
    vn = model.get_vec_normalize_env()
    if actions.ndim < 2 or actions.shape[1] != vn.num_envs or actions.shape[0] * vn.num_envs != model.num_timesteps:
        return (f"{path} holds {actions.shape} actions for {model.num_timesteps} steps of {vn.num_envs} "
                f"environments")
    saved = (vn.obs_rms, vn.ret_rms)
    vn.obs_rms = RunningMeanStd(shape=saved[0].mean.shape)
    vn.ret_rms = RunningMeanStd(shape=())
    vn.seed(cfg.seed)  # as the model's construction did (SB3's set_random_seed), then learn()'s reset
    obs = vn.reset()
    dones = np.ones(vn.num_envs, dtype=bool)
    for a in actions:
        obs, _, dones, _ = vn.step(a)
    same = all(np.array_equal(np.asarray(getattr(new, k)), np.asarray(getattr(old, k)))
               for new, old in zip((vn.obs_rms, vn.ret_rms), saved) for k in ("mean", "var", "count"))
    if not same:
        vn.obs_rms, vn.ret_rms = saved
        return "replaying the recorded actions did not reproduce the checkpoint's normaliser (a changed environment?)"
    # SB3 keeps where the next rollout starts in these three attributes and offers no public setter: learn()
    # with reset_num_timesteps=False starts from them. They are the one place we write into SB3 (its 2.x
    # OnPolicyAlgorithm/OffPolicyAlgorithm; test_interruptions checks the resumed run against an uninterrupted one).
    model._last_obs, model._last_episode_starts = obs, dones
    model._last_original_obs = vn.get_original_obs()
    return None


def _new_model(cfg: TrainConfig, out: str, venv, verbose: int):
    """A fresh SB3 model on ``venv`` (wrapped in a new VecNormalize), its residual head at zero."""
    vn = _normalizer(cfg, venv)
    tb = os.path.join(out, "tb") if importlib.util.find_spec("tensorboard") else None
    extra = {}
    if cfg.action_noise_std > 0 and cfg.algo in ("sac", "td3"):
        extra["action_noise"] = NormalActionNoise(np.zeros(1), np.full(1, cfg.action_noise_std))
    model = algo_class(cfg.algo)("MlpPolicy", vn, seed=cfg.seed, device="cpu", tensorboard_log=tb,
                                 verbose=verbose, **_schedules(cfg.algo_kwargs), **extra)
    if cfg.base is not None and cfg.zero_init:
        _zero_init(model, cfg)
    return model


class StepLines(BaseCallback):
    """In a log (stderr not a terminal, where SB3 draws no bar), a line every ``every_s`` s: steps done of
    ``total``, the elapsed time, the time left at the rate so far, and the best validation score."""

    def __init__(self, total: int, validation: ValidationCallback, every_s: float | None = None):
        super().__init__()
        self.total, self.validation = total, validation
        self.every_s = HEARTBEAT_S if every_s is None else every_s
        self.t0 = self.last = time.perf_counter()
        self.first = 0

    def _on_training_start(self) -> None:
        self.first = self.num_timesteps

    def _on_step(self) -> bool:
        now = time.perf_counter()
        if now - self.last >= self.every_s:
            self.last = now
            done = self.num_timesteps - self.first
            left = (self.total - self.num_timesteps) * (now - self.t0) / done if done > 0 else math.inf
            best = self.validation.best
            print(f"train: {self.num_timesteps:,}/{self.total:,} steps ({100 * self.num_timesteps / self.total:.0f} %), "
                  f"{format_duration(now - self.t0)}, about {format_duration(left)} left"
                  + (f"; best validation {best:.4f}" if math.isfinite(best) else ""), file=sys.stderr, flush=True)
        return True


def train(cfg: TrainConfig, out: str, resume: bool = False, progress: bool = True, verbose: int = 0) -> dict:
    """Train a policy as ``cfg`` says into the folder ``out``; returns a summary.

    ``resume``: continue from the newest checkpoint in ``out`` (its config.toml
    must equal ``cfg``), to ``cfg.timesteps`` in total. A PPO run resumed from a checkpoint ends on the
    uninterrupted run's validation table and weights, bit for bit: checkpoints are taken between rollouts
    and keep the actions applied (replayed into a fresh environment) and the generators' states; where that
    cannot hold (SAC and TD3, whose replay buffer is not kept; a checkpoint of 0.7.0) a warning says why. The final model, its
    statistics and the configuration land in ``out``; the best validation model
    in ``out/best``. ``progress``: SB3's progress bar on a terminal, a line every 10 s in a log
    (:class:`StepLines`).
    """
    cfg.validate()
    if cfg.torch_threads:
        torch.set_num_threads(cfg.torch_threads)
    os.makedirs(out, exist_ok=True)
    start, t_offset = None, 0.0
    if resume:
        start, t_offset = _resume_point(cfg, out)
    elif os.path.isfile(os.path.join(out, "model.zip")) or _latest_checkpoint(out):
        raise ValueError(f"{out!r} already holds a run; use --resume or another --out")
    cfg.write_toml(os.path.join(out, "config.toml"))
    members = validation_members(cfg)
    reference = passive_reference(cfg, members) if cfg.eval_select.startswith("ratio") else None
    venv, _ = make_training_env(cfg)
    inexact = None
    if start is not None:
        folder, done_steps = start
        model = _resumed_model(cfg, folder, venv)
        inexact = _replay(cfg, folder, model)
        if inexact is None and not os.path.isfile(os.path.join(folder, RESUME_RNG)):
            inexact = f"the checkpoint has no {RESUME_RNG}"
        if inexact is None and cfg.algo in ("sac", "td3"):  # its buffer: up to 10^6 transitions a checkpoint
            inexact = f"{cfg.algo.upper()}'s replay buffer is not checkpointed (it starts empty)"
        if inexact is not None:
            warnings.warn(f"resuming {out} from {folder}: not exactly as an uninterrupted run, since {inexact}",
                          UserWarning, stacklevel=2)
    else:
        done_steps = 0
        model = _new_model(cfg, out, venv, verbose)
    t0 = time.perf_counter()
    cb = ValidationCallback(cfg, out, members, t0, t_offset, reference)
    remaining = cfg.timesteps - done_steps
    if remaining > 0:
        if start is not None and inexact is None:
            restore_rng(start[0])  # last, so that nothing draws from the generators before the first rollout
        terminal = is_terminal()
        bar = progress and terminal and all(importlib.util.find_spec(m) for m in ("rich", "tqdm"))
        callbacks: list[BaseCallback] = [cb, StepLines(cfg.timesteps, cb)] if progress and not terminal else [cb]
        model.learn(total_timesteps=remaining, callback=CallbackList(callbacks), progress_bar=bar,
                    reset_num_timesteps=start is None, tb_log_name=cfg.algo)
    save_policy(model, out)
    save_resume_state(model, out)  # a run extended later continues from here as from a checkpoint
    wall = t_offset + time.perf_counter() - t0
    summary = {"out": out, "timesteps": int(model.num_timesteps), "wall_s": round(wall, 1),
               "best_score": cb.best if math.isfinite(cb.best) else None, "select": cfg.eval_select}
    plot_curve(out)
    return summary


__all__ = ["train", "checkpoints", "run_finished", "check_same_recipe", "StepLines"]
