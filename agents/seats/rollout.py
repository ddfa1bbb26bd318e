"""Roll controllers out on the batched environments and summarise their ride comfort."""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from agents.control.registry import CONTROLLERS, env_requirements, make_controller
from agents.rl.policy import SeatPolicy, default_policy_path, is_policy_folder, load_model
from ridegym import comfort, kernel
from ridegym.envs import ENV_SEATS
from ridegym.envs.vector import SeatVectorEnv
from ridegym.simulation import CHANNELS


def make_env(env_id: str, num_envs: int, **kwargs) -> SeatVectorEnv:
    """The vector environment of ``env_id`` with ``num_envs`` copies (``kwargs``: environment options)."""
    if env_id not in ENV_SEATS:
        raise ValueError(f"unknown environment {env_id!r}; choose one of {', '.join(ENV_SEATS)}")
    kwargs.setdefault("seat", ENV_SEATS[env_id])
    return SeatVectorEnv(num_envs=num_envs, **kwargs)


def load_policy(path: str, env: Any, trust: bool = False) -> Any:
    """Load a policy for ``env``: ``"rl"`` (the shipped one), a ``ridegym train`` folder, or an SB3 zip.

    A folder (or a zip inside one, next to its ``config.toml``) becomes a
    :class:`agents.rl.policy.SeatPolicy` with its normalisation and base controller;
    a bare SB3 zip acts on the raw observations. Observation and action spaces
    must match the environment, or the policy is refused. Nothing is unpickled
    unless ``trust=True`` (see :mod:`agents.policy`); a damaged file is a ValueError.
    """
    if path == "rl":
        path = default_policy_path()
    if is_policy_folder(path):
        return SeatPolicy.load(path, env, trust=trust)
    if not os.path.isfile(path):
        raise ValueError(f"policy file {path!r} does not exist")
    return load_model(path, obs_shape=env.single_observation_space.shape, act_shape=env.single_action_space.shape,
                      trust=trust)


def rollout(env_id_or_env: Any, controller: Any, episodes: int = 5, seed: int = 0, *,
            window_s: tuple[float, float | None] | None | str = comfort.DEFAULT_WINDOW,
            env_kwargs: Mapping[str, Any] | None = None, controller_kwargs: Mapping[str, Any] | None = None,
            options: Mapping[str, Any] | None = None,
            member_options: Sequence[Mapping[str, Any]] | None = None, record: bool = False) -> dict[str, Any]:
    """Run ``episodes`` episodes in one batch and return per-episode metrics.

    ``controller``: a name (passive, skyhook, groundhook, hybrid, lqr, lqg),
    ``"rl"`` (the shipped policy) or a policy folder (run on the seat hardware it was trained with unless
    ``env_kwargs`` sets ``seat_params``), an SB3 zip, an object with ``predict``, or a callable
    ``f(env) -> controller``. Episodes i = 0..episodes-1 run in parallel, seeded
    ``seed + i`` (human, road). A named controller's environment needs (the LQR's
    ``obs="full"``) are added to ``env_kwargs``. ``window_s``: every metric (ride
    index, travel, hits, force, power) is taken from ``window_s[0]`` s to the
    episode's end (``(start, None)`` or ``(start, duration)``; None: the whole episode; ``"auto"``, the default:
    :func:`ridegym.comfort.default_window`, 5 s to the end of a 50 s episode as in the seed paper).
    ``member_options``: one reset-options dict per episode (e.g. a fixed human each).
    ``record``: also return ``"record"``, the physics-rate time histories
    (``t`` (n,) s and channels (episodes, ..., n): ``weighted``, ``accelerations``,
    ``travel``, ``actuator_force``; SI units).
    Returns lists (one entry per episode) of ``ride_index`` (m/s^2),
    ``components``, ``vdv`` (overall VDV, m/s^1.75), ``crest_factor`` (the largest component's),
    ``seat_value_pct`` (SEAT, %), ``floor_wrms``, ``max_travel_m``, ``end_stop_hits``, ``force_rms_n``,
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
        env = make_env(env_id_or_env, episodes, **{**env_requirements(controller), **_policy_seat(controller),
                                                   **dict(env_kwargs or {})})
    with single_blas_thread():  # a controller's design (Riccati equations, the MPC's QP) on one BLAS thread: the same
        ctrl = _resolve(controller, env, controller_kwargs or {})  # numbers in a worker process as here
    core = env.core
    w0 = window_start(window_s, core.cfg.duration_s)
    k0 = int(round(w0 * core.cfg.control_hz))
    if not 0 <= k0 < core.max_steps:
        raise ValueError(f"window start {w0} s must lie inside the episode (0, {core.cfg.duration_s}) s")
    first = dict(options) if options else None
    if member_options is not None and first is None:
        first = {"road": "flat"}  # every member gets its own road next: do not synthesise one twice
    obs, _ = env.reset(seed=seed, options=first)
    if member_options is not None:
        if len(member_options) != env.num_envs:
            raise ValueError(f"{len(member_options)} member options for {env.num_envs} episodes")
        for i, opt in enumerate(member_options):
            core.reset_member(i, opt)
        obs = core.observations()
    hist = _run_episodes(env, ctrl, obs, k0, record)
    out = _episode_metrics(core, controller, ctrl, episodes, seed, w0)
    if record and hist is not None:
        out["record"] = {"t": core.cfg.dt_s * np.arange(hist.shape[2])}
        for name in ("weighted", "accelerations", "travel", "actuator_force"):
            i0, kk = CHANNELS[name]
            out["record"][name] = hist[:, i0:i0 + kk] if kk > 1 else hist[:, i0]
    return out


def _run_episodes(env, ctrl, obs, k0: int, record: bool) -> np.ndarray | None:
    """Step every episode to its end; the analysis window restarts before control step ``k0``.

    Returns the physics-rate record (episodes, NREC, steps x substeps) with ``record``.
    """
    with single_blas_thread():
        return _step_episodes(env, ctrl, obs, k0, record)


def single_blas_thread() -> Any:
    """A context with BLAS on one thread: the controllers' small matrix products in the control loop gain
    nothing from threads, and OpenBLAS's spinning threads slowed the simulator's own (numba) threads
    (docs/DESIGN_NOTES.md)."""
    from threadpoolctl import threadpool_limits

    return threadpool_limits(1, user_api="blas")


def _step_episodes(env, ctrl, obs, k0: int, record: bool) -> np.ndarray | None:
    core = env.core
    m = core.substeps_per_action
    rec = np.zeros((env.num_envs, kernel.NREC, m)) if record else None
    hist = np.zeros((env.num_envs, kernel.NREC, core.max_steps * m)) if record else None
    state = None
    start = np.ones(env.num_envs, bool)
    for k in range(core.max_steps):
        if k == k0:
            core.restart_window()
        action, state = ctrl.predict(obs, state=state, episode_start=start, deterministic=True)
        start[:] = False
        if hist is not None:
            core.step(np.asarray(action, float).reshape(env.num_envs), record=rec)
            hist[:, :, k * m:(k + 1) * m] = rec
            obs = core.observations()
        else:
            obs, *_ = env.step(action)
    return hist


def window_start(window_s: tuple[float, float | None] | None | str, duration_s: float) -> float:
    """The start (s) of an episode's analysis window ``window_s``, which runs to the episode's end.

    ``window_s``: ``"auto"`` (:func:`ridegym.comfort.default_window`), None (the whole episode) or ``(start,
    end)`` with ``end`` None or the episode's end (``duration_s``); another end is a ValueError, since the
    environment's metrics accumulate to the episode's end."""
    w = comfort.resolve_window(window_s, duration_s)
    if w is None:
        return 0.0
    try:
        start, end = w
    except (TypeError, ValueError):
        raise ValueError(f"window_s={window_s!r} must be (start, end) in s, None or 'auto'") from None
    if end is not None and abs(float(end) - duration_s) > 1e-9 * max(1.0, duration_s):
        raise ValueError(f"window_s={window_s!r}: an episode's window runs to its end; give end None or "
                         f"{duration_s:g} s (the episode's duration)")
    return float(start)


def window_argument(window_s: tuple[float, float | None] | None | str,
                    window_start_s: float | None) -> tuple[float, float | None] | None | str:
    """``window_s``, or ``(window_start_s, None)`` from the keyword that 0.7 and earlier took (deprecated: a
    DeprecationWarning; give ``window_s=(start, None)``)."""
    if window_start_s is None:
        return window_s
    warnings.warn("window_start_s is deprecated; give window_s=(start, None)", DeprecationWarning, stacklevel=3)
    return (float(window_start_s), None)


def _episode_metrics(core, controller, ctrl, episodes: int, seed: int, w0: float) -> dict[str, Any]:
    """The window's ride values and seat statistics of every episode, from the simulator's accumulators."""
    rv = core.ride()
    stats = core.statistics()
    ride = rv.overall
    finite = ride[np.isfinite(ride)]
    return {
        "controller": controller if isinstance(controller, str) else type(ctrl).__name__,
        "episodes": episodes, "seed": seed,
        "ride_index": ride.tolist(),
        "components": {nm: rv.components[nm].tolist() for nm in comfort.COMPONENT_NAMES},
        "vdv": rv.vdv_overall.tolist(),
        "crest_factor": np.max(np.stack([rv.crest[nm] for nm in rv.crest]), axis=0).tolist(),
        **{k: v.tolist() for k, v in stats.items() if k != "end_stop_time_s"},
        "diverged": core.diverged.tolist(),
        "human": {k: v.tolist() for k, v in core.human_values.items()},
        "window_s": [w0, core.cfg.duration_s],
        "ride_index_mean": float(np.mean(finite)) if finite.size else math.nan,
        "ride_index_std": float(np.std(finite, ddof=1)) if finite.size > 1 else 0.0,
    }


def _policy_seat(controller) -> dict:
    """A policy named by ``"rl"``, its folder or its model.zip runs on the seat hardware it was trained with and
    observes what it was trained to observe, unless the caller sets those (:func:`agents.rl.policy.policy_env_kwargs`)."""
    if isinstance(controller, str) and controller not in CONTROLLERS and (
            controller == "rl" or os.path.isdir(controller) or controller.endswith(".zip")):
        from agents.rl.policy import default_policy_path, policy_env_kwargs_or_none

        return policy_env_kwargs_or_none(default_policy_path() if controller == "rl" else controller)
    return {}


def _resolve(controller, env, kwargs) -> Any:
    if isinstance(controller, str):
        if controller in CONTROLLERS:
            return make_controller(controller, env, **kwargs)
        if controller == "rl" or os.path.exists(controller) or controller.endswith(".zip"):
            bad = [k for k in kwargs if k != "trust"]
            if bad:
                raise ValueError(f"a policy takes no gains ({', '.join(bad)}); its only option is trust")
            return load_policy(controller, env, trust=bool(kwargs.get("trust", False)))
        raise ValueError(f"unknown controller {controller!r}; choose one of {', '.join(CONTROLLERS)} "
                         f"or give a policy file")
    if hasattr(controller, "predict"):
        return controller
    if callable(controller):
        return controller(env)
    raise ValueError(f"controller={controller!r}: give a name, a policy file or an object with predict()")


__all__ = ["make_env", "load_policy", "rollout", "single_blas_thread", "window_start", "window_argument"]
