"""Roll controllers out on the batched environments and summarise their ride comfort."""

from __future__ import annotations

import math
import os
from typing import Any, Mapping

import numpy as np

from ridegym import _dynamics as dyn
from ridegym.envs.core import FACTORS2
from ridegym.envs.vector import SeatVectorEnv

from .controllers import CONTROLLERS, Controller, make_controller

ENV_SEATS = {"ridegym/ActiveSeat-v0": "active", "ridegym/SemiActiveSeat-v0": "semiactive"}


def make_env(env_id: str, num_envs: int, **kwargs) -> SeatVectorEnv:
    if env_id not in ENV_SEATS:
        raise ValueError(f"unknown environment {env_id!r}; choose one of {', '.join(ENV_SEATS)}")
    kwargs.setdefault("seat", ENV_SEATS[env_id])
    return SeatVectorEnv(num_envs=num_envs, **kwargs)


def load_policy(path: str, env) -> Any:
    """Load a policy for ``env``: ``"rl"`` (the shipped one), a ``ridegym train`` folder, or an SB3 zip.

    A folder (or a zip inside one, next to its ``config.toml``) becomes a
    :class:`agents.policy.SeatPolicy` with its normalisation and base controller;
    a bare SB3 zip acts on the raw observations. Observation and action spaces
    must match the environment, or the policy is refused. Only load files you
    trust: they unpickle.
    """
    from stable_baselines3 import PPO, SAC, TD3

    from .policy import SeatPolicy, default_policy_path, is_policy_folder

    if path == "rl":
        path = default_policy_path()
    if is_policy_folder(path):
        return SeatPolicy.load(path, env)
    if not os.path.isfile(path):
        raise ValueError(f"policy file {path!r} does not exist")
    last = None
    for algo in (SAC, PPO, TD3):
        try:
            model = algo.load(path, device="cpu")
            break
        except Exception as e:  # wrong algorithm class: try the next
            last = e
    else:
        raise ValueError(f"cannot load {path!r} as an SB3 SAC/PPO/TD3 model: {last}")
    obs_space = env.single_observation_space
    if model.observation_space.shape != obs_space.shape:
        raise ValueError(f"policy {path!r} expects observations of shape {model.observation_space.shape}, "
                         f"the environment gives {obs_space.shape}")
    if model.action_space.shape != env.single_action_space.shape:
        raise ValueError(f"policy {path!r} acts with shape {model.action_space.shape}, "
                         f"the environment needs {env.single_action_space.shape}")
    return model


def rollout(env_id_or_env, controller, episodes: int = 5, seed: int = 0, *, window_s=(5.0, None),
            env_kwargs: Mapping[str, Any] | None = None, controller_kwargs: Mapping[str, Any] | None = None,
            options: Mapping[str, Any] | None = None,
            member_options: list[Mapping[str, Any]] | None = None, record: bool = False) -> dict[str, Any]:
    """Run ``episodes`` episodes in one batch and return per-episode metrics.

    ``controller``: a name (passive, skyhook, groundhook, hybrid, lqr, lqg),
    ``"rl"`` (the shipped policy), a policy folder or SB3 zip, an object with ``predict``, or a callable
    ``f(env) -> controller``. Episodes i = 0..episodes-1 run in parallel, seeded
    ``seed + i`` (human, road). ``window_s``: the ride index is taken from
    ``window_s[0]`` s to the episode's end (the seed paper's 5-50 s convention).
    ``member_options``: one reset-options dict per episode (e.g. a fixed human each).
    ``record``: also return ``"record"``, the physics-rate time histories
    (``t`` (n,) s and channels (episodes, ..., n): ``weighted``, ``accelerations``,
    ``travel``, ``actuator_force``; SI units).
    Returns lists (one entry per episode) of ``ride_index`` (m/s^2),
    ``components``, ``max_travel_m``, ``end_stop_hits``, ``force_rms_n``,
    ``force_max_n``, ``power_mean_w``, ``diverged``, the human parameters, and
    their means.
    """
    if not (isinstance(episodes, int) and episodes >= 1):
        raise ValueError(f"episodes={episodes!r} must be an integer >= 1")
    if isinstance(env_id_or_env, SeatVectorEnv):
        env = env_id_or_env
        if env.num_envs != episodes:
            raise ValueError(f"the environment has {env.num_envs} copies for {episodes} episodes")
    else:
        env = make_env(env_id_or_env, episodes, **dict(env_kwargs or {}))
    ctrl = _resolve(controller, env, controller_kwargs or {})
    obs, _ = env.reset(seed=seed, options=dict(options) if options else None)
    core = env.core
    if member_options is not None:
        if len(member_options) != env.num_envs:
            raise ValueError(f"{len(member_options)} member options for {env.num_envs} episodes")
        for i, opt in enumerate(member_options):
            core.reset_member(i, opt)
        obs = core.observations()
    steps = core.max_steps
    w0 = 0.0 if window_s is None else float(window_s[0])
    k0 = int(round(w0 * core.cfg.control_hz))
    if not 0 <= k0 < steps:
        raise ValueError(f"window start {w0} s must lie inside the episode (0, {core.cfg.duration_s}) s")
    state = None
    start = np.ones(env.num_envs, bool)
    snap = core.sim.ACC.copy()
    m = core.substeps_per_action
    rec = np.zeros((env.num_envs, dyn.NREC, m)) if record else None
    hist = np.zeros((env.num_envs, dyn.NREC, steps * m)) if record else None
    for k in range(steps):
        if k == k0:
            snap = core.sim.ACC.copy()
        action, state = ctrl.predict(obs, state=state, episode_start=start, deterministic=True)
        start[:] = False
        if record:
            core.step(np.asarray(action, float).reshape(env.num_envs), record=rec)
            hist[:, :, k * m:(k + 1) * m] = rec
            obs = core.observations()
        else:
            obs, _, term, trunc, _ = env.step(action)
    A = core.sim.ACC - snap
    n = np.maximum(A[:, dyn.A_N], 1.0)
    sum2 = A[:, dyn.A_SUM2:dyn.A_SUM2 + 5]
    comp = np.sqrt(sum2 / n[:, None] * FACTORS2)
    ride = np.sqrt(np.sum(comp ** 2, axis=1))
    diverged = core.sim.diverged.copy()
    ride = np.where(diverged, np.nan, ride)
    from ridegym.comfort import COMPONENT_NAMES

    out: dict[str, Any] = {
        "controller": controller if isinstance(controller, str) else type(ctrl).__name__,
        "episodes": episodes, "seed": seed,
        "ride_index": ride.tolist(),
        "components": {nm: comp[:, i].tolist() for i, nm in enumerate(COMPONENT_NAMES)},
        "max_travel_m": core.sim.ACC[:, dyn.A_TRAVEL_MAX].tolist(),
        "end_stop_hits": A[:, dyn.A_HITS].astype(int).tolist(),
        "force_rms_n": np.sqrt(A[:, dyn.A_F2] / n).tolist(),
        "force_max_n": core.sim.ACC[:, dyn.A_FMAX].tolist(),
        "power_mean_w": (A[:, dyn.A_POWER] / n).tolist(),
        "diverged": diverged.tolist(),
        "human": {k: v.tolist() for k, v in core.human_values.items()},
        "window_s": [w0, core.cfg.duration_s],
    }
    if record:
        from ridegym.simulation import _CHANNELS

        out["record"] = {"t": core.cfg.dt_s * np.arange(steps * m)}
        for name in ("weighted", "accelerations", "travel", "actuator_force"):
            i0, kk = _CHANNELS[name]
            out["record"][name] = hist[:, i0:i0 + kk] if kk > 1 else hist[:, i0]
    finite = ride[np.isfinite(ride)]
    out["ride_index_mean"] = float(np.mean(finite)) if finite.size else math.nan
    out["ride_index_std"] = float(np.std(finite, ddof=1)) if finite.size > 1 else 0.0
    return out


def _resolve(controller, env, kwargs) -> Any:
    if isinstance(controller, str):
        if controller in CONTROLLERS:
            return make_controller(controller, env, **kwargs)
        if controller == "rl" or os.path.exists(controller) or controller.endswith(".zip"):
            return load_policy(controller, env)
        raise ValueError(f"unknown controller {controller!r}; choose one of {', '.join(CONTROLLERS)} "
                         f"or give a policy file")
    if hasattr(controller, "predict"):
        return controller
    if callable(controller):
        return controller(env)
    raise ValueError(f"controller={controller!r}: give a name, a policy file or an object with predict()")


def tune_skyhook(env_id: str = "ridegym/ActiveSeat-v0", gains=None, duration_s: float = 20.0,
                 seed: int = 0, **env_kwargs) -> tuple[float, dict[float, float]]:
    """Pick the skyhook gain with the lowest ride index on the nominal human (one batched run).

    Candidates that hit the end-stops are ruled out. Returns (best gain, {gain: ride index}).
    """
    gains = np.asarray(gains if gains is not None else np.geomspace(250.0, 16000.0, 13), float)
    env = make_env(env_id, gains.size, duration_s=duration_s, randomize=False, **env_kwargs)
    ctrl = _PerMemberSkyhook(env, gains)
    res = rollout(env, ctrl, episodes=gains.size, seed=seed, window_s=(min(5.0, duration_s / 4), None),
                  options={"road_seed": seed})
    scores = {float(g): (r if h == 0 else math.inf) for g, r, h in
              zip(gains, res["ride_index"], res["end_stop_hits"])}
    best = min(scores, key=scores.get)
    return best, scores


def tune_lq(env_id: str = "ridegym/ActiveSeat-v0", r_force=(0.001,),
            q_travel=tuple(np.geomspace(200.0, 2e4, 11)), kind: str = "lqg", duration_s: float = 20.0, seed: int = 0,
            **env_kwargs) -> tuple[dict, dict]:
    """Grid-search the LQ weights (r_force, q_travel) on the nominal human; end-stop hits rule out.

    The force weight matters little next to the travel weight (the force limit is
    enforced by saturation), so the default grid scans the travel weight only.
    """
    grid = [(float(r), float(q)) for r in r_force for q in q_travel]
    obs = "full" if kind == "lqr" else env_kwargs.pop("obs", "sensors")
    env = make_env(env_id, len(grid), duration_s=duration_s, randomize=False, obs=obs, **env_kwargs)
    from .controllers import LQG, LQR

    cls = LQR if kind == "lqr" else LQG
    ctrls = [cls(env.core, r_force=r, q_travel=q) for r, q in grid]
    res = rollout(env, _Stack(ctrls), episodes=len(grid), seed=seed, window_s=(min(5.0, duration_s / 4), None),
                  options={"road_seed": seed})
    scores = {g: (r if h == 0 else math.inf) for g, r, h in zip(grid, res["ride_index"], res["end_stop_hits"])}
    best = min(scores, key=scores.get)
    return {"r_force": float(best[0]), "q_travel": float(best[1])}, scores


class _PerMemberSkyhook(Controller):
    """Skyhook with one gain per environment copy (for tuning in one batch)."""

    def __init__(self, env, gains):
        from .controllers import Skyhook

        self._sky = Skyhook(env.core)
        super().__init__(env.core)
        self.gains = np.asarray(gains, float)

    def state_size(self) -> int:
        return 2

    def _act(self, obs, state):
        vs, _ = self._sky._velocities(obs, state)
        return self._sky._force_to_action(-self.gains * vs, obs), state


class _Stack(Controller):
    """Different controllers for the members of one batch (same state size)."""

    def __init__(self, ctrls):
        super().__init__(ctrls[0].core)
        self.ctrls = ctrls

    def state_size(self) -> int:
        return self.ctrls[0].state_size()

    def _act(self, obs, state):
        out = np.zeros(obs.shape[0])
        for i, c in enumerate(self.ctrls):
            a, s = c._act(obs[i:i + 1], state[i:i + 1])
            out[i] = a[0]
            state[i] = s[0]
        return out, state


def tune_passive(dampings=None, road: str = "C", speed_kmh: float = 60.0, duration_s: float = 50.0,
                 seed: int = 0) -> tuple[float, dict[float, float]]:
    """The passive seat's damping (N s/m) with the lowest ride index on the nominal human (one batch).

    Candidates that hit the end-stops are ruled out. Returns (best damping, {damping: ride index}).
    """
    import ridegym

    c = np.asarray(dampings if dampings is not None else np.geomspace(100.0, 6400.0, 13), float)
    if c.ndim != 1 or c.size == 0 or np.any(~np.isfinite(c)) or np.any(c <= 0):
        raise ValueError(f"dampings={dampings!r} must be positive N s/m values")
    r = ridegym.simulate(road=road, speed_kmh=speed_kmh, duration_s=duration_s, seat="passive", seed=seed,
                         params={"seat.damping": c}, window_s=(min(5.0, duration_s / 4), duration_s),
                         record=False)
    scores = {float(ci): (float(ri) if h == 0 else math.inf) for ci, ri, h in
              zip(c, r.ride_index, r.end_stop_hits)}
    best = min(scores, key=scores.get)
    return best, scores
