"""Validation during training: the fixed validation episodes, scoring, the best checkpoint, the curve.

A :class:`ValidationCallback` scores the policy being trained, with frozen
observation statistics, on fixed validation humans (gPC regression nodes of
the 12 stiffness and damping values at 5 %) each on its own fixed road, logs to
TensorBoard, keeps the best hit-free policy in ``OUT/best``, writes
``validation.csv`` (and ``training_curve.png``) and the checkpoints.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from agents.rl.config import TRAINING_ONLY, TrainConfig, build_base, selection_score
from agents.rl.policy import SeatPolicy, save_policy
from agents.seats.rollout import rollout
from agents.training.envs import ActionRecord
from ridegym.files import atomic_write_bytes, atomic_write_text, save_figure, write_json
from ridegym.human import STIFFNESS_DAMPING, HumanParams
from ridegym.simulation import member_human, nominal_value
from uq import Uncertain, nodes


def validation_members(cfg: TrainConfig) -> list[dict]:
    """Reset options of the validation episodes: humans at gPC nodes, fixed roads, and (with
    ``cfg.eval_roads`` / ``eval_speeds_kmh`` / ``eval_body_mass_kg``) conditions over the operating range:
    road classes cycled over the humans, speeds cycled over the road cycles, body masses evenly spread
    (in a fixed shuffled order, so that mass is not aligned with road or speed)."""
    unc = [Uncertain(n, nominal_value(n), 0.05) for n in STIFFNESS_DAMPING]
    xi = nodes(unc, 1, "regression", oversampling=cfg.eval_humans / (len(unc) + 1))[:, :cfg.eval_humans]
    n = xi.shape[1]
    seeds = list(cfg.eval_road_seeds)
    roads = [str(r).upper() for r in cfg.eval_roads] or [cfg.env.get("road", "C")]
    speeds = [float(v) for v in cfg.eval_speeds_kmh] or [cfg.env.get("speed_kmh", 60.0)]
    members = []
    masses = None
    if cfg.eval_body_mass_kg:
        lo, hi = cfg.eval_body_mass_kg
        masses = np.random.default_rng(12345).permutation(np.linspace(lo, hi, n))
    for i in range(n):
        human = {u.name: float(u.to_physical(xi[d, i])) for d, u in enumerate(unc)}
        if masses is not None:  # the occupant scaled to its mass, the 12 values relative to the scaled ones
            scaled = member_human(HumanParams(), {"body_mass": float(masses[i])})
            human = {"body_mass": float(masses[i]),
                     **{k: v / nominal_value(k) * getattr(scaled, k) for k, v in human.items()}}
        members.append({"human": human, "road_seed": seeds[i % len(seeds)], "road": roads[i % len(roads)],
                        "speed_kmh": speeds[(i // len(roads)) % len(speeds)]})
    return members


def _validation_env(cfg: TrainConfig, members: list[dict]) -> dict:
    env_kw = {k: v for k, v in cfg.env.items() if k not in TRAINING_ONLY}
    env_kw.update(duration_s=cfg.eval_duration_s, randomize=False)
    vmax = max(float(m["speed_kmh"]) for m in members)
    env_kw["speed_kmh"] = max(vmax, float(env_kw.get("speed_kmh", 60.0)))  # the road is sized for the fastest
    return env_kw


def passive_reference(cfg: TrainConfig, members: list[dict]) -> dict:
    """The passive seat (the policy's seat hardware, actuator idle) on the validation episodes:
    ``{"ride_index": [...], "end_stop_hits": total}``, the reference of the ratio selections."""
    res = rollout(cfg.env_id, "passive", episodes=len(members), seed=0, window_s=(2.0, None),
                  env_kwargs=_validation_env(cfg, members), member_options=members)
    return {"ride_index": [float(x) for x in res["ride_index"]], "end_stop_hits": int(sum(res["end_stop_hits"]))}


def validate_policy(policy: Any, cfg: TrainConfig, members: list[dict], reference: dict | None = None) -> dict:
    """Ride index (mean, max), end-stop hits and force of ``policy`` on the validation episodes; with
    ``reference`` (:func:`passive_reference`) also the ratios to the passive seat (``ratio_mean``,
    ``ratio_max``) and the passive seat's hits (``passive_hits``)."""
    res = rollout(cfg.env_id, policy, episodes=len(members), seed=0, window_s=(2.0, None),
                  env_kwargs=_validation_env(cfg, members), member_options=members)
    r = np.asarray(res["ride_index"], float)
    out = {"ride_mean": float(np.mean(r)), "ride_max": float(np.max(r)),
           "end_stop_hits": int(sum(res["end_stop_hits"])), "max_travel_m": float(max(res["max_travel_m"])),
           "force_rms_n": float(np.mean(res["force_rms_n"]))}
    if reference is not None:
        q = r / np.asarray(reference["ride_index"], float)
        out.update(ratio_mean=float(np.mean(q)), ratio_max=float(np.max(q)),
                   passive_hits=int(reference["end_stop_hits"]))
    return out


def qualifies(row: dict) -> bool:
    """A validation row may be the best checkpoint: no more end-stop hits than the passive seat had on the
    same runs (no hit at all where no passive reference was measured)."""
    return int(row["end_stop_hits"]) <= int(row.get("passive_hits") or 0)


class ValidationCallback(BaseCallback):
    """Scores the policy on the validation set; keeps the best; writes the curve and checkpoints.

    ``cfg``: the run's configuration; ``out``: its folder; ``members``: the
    validation episodes (:func:`validation_members`); ``t_start`` (perf_counter
    time) and ``t_offset`` (s spent before a resume) time the run.
    """

    def __init__(self, cfg: TrainConfig, out: str, members: list[dict], t_start: float, t_offset: float,
                 reference: dict | None = None):
        super().__init__()
        self.cfg, self.out, self.members, self.reference = cfg, out, members, reference
        self.t_start, self.t_offset = t_start, t_offset
        self.last_eval = -1
        self.last_ckpt = 0
        self.best = math.inf
        best = os.path.join(self.out, "best", "validation.json")
        curve = os.path.join(self.out, "validation.csv")
        if os.path.isfile(best):  # a resumed run: the best so far, even if it came after the checkpoint
            with open(best) as f:
                self.best = selection_score(json.load(f), self.cfg.eval_select)
        elif os.path.isfile(curve):
            rows = read_curve(curve)
            ok = [selection_score(r, self.cfg.eval_select) for r in rows if qualifies(r)]
            self.best = min(ok) if ok else math.inf

    def _on_training_start(self):
        if self.num_timesteps == 0:
            self.last_eval = -self.cfg.eval_freq  # the first step is measured
        else:  # a resumed run: the next measurement where the uninterrupted run made it (the curve's grid)
            rows = read_curve(os.path.join(self.out, "validation.csv"))
            done = [int(r["timesteps"]) for r in rows if int(r["timesteps"]) <= self.num_timesteps]
            self.last_eval = max(done) if done else self.num_timesteps
        self.last_ckpt = self.num_timesteps

    def _on_step(self) -> bool:
        if self.num_timesteps - self.last_eval >= self.cfg.eval_freq:
            self.last_eval = self.num_timesteps
            self.evaluate()
        return True

    def _on_rollout_start(self) -> None:
        # between two rollouts, the model's whole state is its parameters, its optimiser, the environment's
        # state and the random generators' (PPO's rollout buffer is empty here), all of which a checkpoint keeps
        if self.num_timesteps - self.last_ckpt >= self.cfg.checkpoint_freq:
            self.last_ckpt = self.num_timesteps
            folder = os.path.join(self.out, "checkpoints", f"step_{self.num_timesteps:09d}")
            save_policy(self.model, folder)
            save_resume_state(self.model, folder)
            wall = self.t_offset + time.perf_counter() - self.t_start
            write_json(os.path.join(folder, "progress.json"),
                       {"timesteps": int(self.num_timesteps), "wall_s": round(wall, 1)}, indent=None)

    def evaluate(self) -> None:
        vn = self.model.get_vec_normalize_env()
        pol = _policy_of(self.model, vn, self.cfg)
        m = validate_policy(pol, self.cfg, self.members, self.reference)
        for k, v in m.items():
            self.logger.record(f"validation/{k}", v)
        wall = self.t_offset + time.perf_counter() - self.t_start
        m.update(timesteps=int(self.num_timesteps), wall_s=round(wall, 1))
        _append_curve(os.path.join(self.out, "validation.csv"), m)
        if qualifies(m) and selection_score(m, self.cfg.eval_select) < self.best:
            self.best = selection_score(m, self.cfg.eval_select)
            save_policy(self.model, os.path.join(self.out, "best"))
            self.cfg.write_toml(os.path.join(self.out, "best", "config.toml"))
            write_json(os.path.join(self.out, "best", "validation.json"), m)

    def _on_training_end(self):
        self.evaluate()


RESUME_ACTIONS, RESUME_RNG = "resume_actions.npy", "resume_rng.json"
"""A checkpoint's environment state (the actions applied since the training env's reset, as
:class:`agents.training.envs.ActionRecord` keeps them) and its random generators' states (torch, numpy, Python)."""


def save_resume_state(model: Any, folder: str) -> None:
    """Write what, beside the model and its statistics, a resumed run needs to continue exactly as the
    uninterrupted one: :data:`RESUME_ACTIONS` (if the model's environment records them) and :data:`RESUME_RNG`.
    Plain arrays and JSON: nothing to unpickle."""
    import random

    import torch

    vn = model.get_vec_normalize_env()
    record = vn.venv if vn is not None else model.get_env()
    if isinstance(record, ActionRecord):
        buf = io.BytesIO()
        np.save(buf, record.history(), allow_pickle=False)
        atomic_write_bytes(os.path.join(folder, RESUME_ACTIONS), buf.getvalue())
    name, keys, pos, has_gauss, gauss = np.random.get_state()
    version, internal, gauss_next = random.getstate()
    state = {"torch": torch.get_rng_state().tolist(),
             "numpy": [name, np.asarray(keys).tolist(), int(pos), int(has_gauss), float(gauss)],
             "python": [version, list(internal), gauss_next], "timesteps": int(model.num_timesteps)}
    write_json(os.path.join(folder, RESUME_RNG), state, indent=None)


def restore_rng(folder: str) -> bool:
    """Set torch's, numpy's and Python's global generators to a checkpoint's :data:`RESUME_RNG`; False if it has
    none (a checkpoint of ridegym 0.7.0 or earlier)."""
    import random

    import torch

    path = os.path.join(folder, RESUME_RNG)
    if not os.path.isfile(path):
        return False
    with open(path) as f:
        state = json.load(f)
    torch.set_rng_state(torch.tensor(state["torch"], dtype=torch.uint8))
    name, keys, pos, has_gauss, gauss = state["numpy"]
    np.random.set_state((name, np.asarray(keys, dtype=np.uint32), pos, has_gauss, gauss))
    version, internal, gauss_next = state["python"]
    random.setstate((version, tuple(internal), gauss_next))
    return True


CURVE_FIELDS = ("timesteps", "wall_s", "ride_mean", "ride_max", "end_stop_hits", "max_travel_m", "force_rms_n",
                "ratio_mean", "ratio_max", "passive_hits")


def _append_curve(path: str, row: dict) -> None:
    rows = read_curve(path)
    write_curve(path, [r for r in rows if int(r["timesteps"]) < row["timesteps"]] + [row])


def read_curve(path: str) -> list[dict]:
    """The rows of a ``validation.csv`` (strings, as csv reads them); [] if it does not exist."""
    if not os.path.isfile(path):
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


def write_curve(path: str, rows: list[dict]) -> None:
    """Write ``validation.csv`` rows (atomically)."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=CURVE_FIELDS, extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow(r)
    atomic_write_text(path, buf.getvalue())


def _policy_of(model, vn, cfg: TrainConfig) -> Callable[[Any], SeatPolicy]:
    """The model being trained as a frozen-statistics controller (a callable of the env)."""
    obs_rms = None
    clip, eps = 10.0, 1e-8
    if vn is not None and vn.norm_obs:
        obs_rms = (vn.obs_rms.mean.copy(), vn.obs_rms.var.copy())
        clip, eps = vn.clip_obs, vn.epsilon

    def make(env):
        return SeatPolicy(model, obs_rms, clip, eps, build_base(cfg, env), cfg.residual_scale,
                          fade=cfg.residual_fade, washout_s=cfg.residual_washout_s,
                          road_scaled=cfg.residual_road_scaled)

    return make


def plot_curve(out: str) -> None:
    """training_curve.png from validation.csv (ride index of the validation humans against steps)."""
    rows = read_curve(os.path.join(out, "validation.csv"))
    if not rows:
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.array([float(r["timesteps"]) for r in rows])
    rel = all(r.get("ratio_mean") not in (None, "") for r in rows)
    key = "ratio" if rel else "ride"
    m = np.array([float(r[f"{key}_mean"]) for r in rows])
    mx = np.array([float(r[f"{key}_max"]) for r in rows])
    hits = np.array([int(r["end_stop_hits"]) for r in rows])
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(t / 1e6, m, "o-", label="mean over validation humans")
    ax.plot(t / 1e6, mx, "--", label="worst validation human")
    allowed = np.array([int(r.get("passive_hits") or 0) for r in rows])
    if (hits > allowed).any():
        bad = hits > allowed
        ax.plot(t[bad] / 1e6, m[bad], "rx", label="more end-stop hits than passive" if rel else "end-stop hits")
    ax.set_xlabel("environment steps (millions)")
    if rel:
        ax.axhline(1.0, color="0.4", lw=0.8)
    ax.set_ylabel("ride index / passive seat's (-)" if rel else "ride index (m/s$^2$)")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    save_figure(fig, os.path.join(out, "training_curve.png"))


__all__ = ["validation_members", "passive_reference", "validate_policy", "qualifies", "ValidationCallback",
           "RESUME_ACTIONS", "RESUME_RNG", "save_resume_state", "restore_rng", "CURVE_FIELDS", "read_curve",
           "write_curve", "plot_curve"]
