"""Residual control on a classic base controller: the pure per-step functions.

A residual policy's action is scaled, faded out near the end-stops, optionally
high-passed (washout) and added to a classic controller's action; the policy
observes the environment's observation, the base's action and the residual's
state. The training wrapper (:mod:`agents.vec_env`) and the trained-policy
controller (:class:`agents.rl.policy.SeatPolicy`) both act through
:func:`residual_begin` and :func:`residual_step`, so training and
evaluation cannot drift apart.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from agents.control.base import Controller

FLOOR_REFERENCE_MS2 = 4.0
"""m/s^2: the floor's vertical acceleration r.m.s. (unweighted: the wheel hop's 11-12 Hz included) at and above
which a road-scaled residual has its whole range: about road E at 80 km/h in the sedan (road C 0.94 there, so a
quarter of the range; road A about a sixteenth)."""
FLOOR_WINDOW_S = 1.0
"""s: the time constant of a road-scaled residual's running mean square of the floor's acceleration."""


def augmented_obs_dim(base_obs_dim: int, base: Controller | None, washout: bool = False,
                      road_scaled: bool = False) -> int:
    """Size of the policy's observation: the environment's, the base action, the base's state
    (and the washout filter's state, and the road-scaled residual's running mean square)."""
    extra = int(bool(washout)) + int(bool(road_scaled))
    return base_obs_dim if base is None else base_obs_dim + 1 + base.state_size() + extra


def road_weight(obs: np.ndarray, mean_square: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """A road-scaled residual's weight and its running mean square: (N, d) observations, (N,) mean square of the
    floor's vertical acceleration (m^2/s^4, observation 1) -> (N,) weight ``min(1, rms / FLOOR_REFERENCE_MS2)``,
    the updated mean square (first-order, :data:`FLOOR_WINDOW_S`).

    Exploration noise of a fixed force drowns the smooth roads: 27 N of white noise on the no-road MPC multiplies
    its squared ride index by 23 on road A, 1.9 on C and 1.01 on E (60 km/h; docs/TRAINING.md, session 12). In
    units of the road's severity the residual's noise, and its authority, cost each road alike."""
    a = np.asarray(obs, float)[:, 1]
    mean_square = mean_square + (dt / (FLOOR_WINDOW_S + dt)) * (a * a - mean_square)
    return np.minimum(np.sqrt(mean_square) / FLOOR_REFERENCE_MS2, 1.0), mean_square


def augment(obs: np.ndarray, base_action: np.ndarray | None, base_state: np.ndarray | None) -> np.ndarray:
    """(N, d) observations -> (N, d [+ 1 + k]) with the base action and the residual's state
    (the base controller's, then the washout filter's, then the road's mean square)."""
    if base_action is None or base_state is None:
        return np.asarray(obs, np.float32)
    return np.hstack([obs, base_action.reshape(-1, 1), base_state]).astype(np.float32)


def residual_weight(obs: np.ndarray, fade: Sequence[float], stroke: float) -> np.ndarray | float:
    """1 below ``fade[0]`` x stroke of travel, 0 beyond ``fade[1]`` x stroke, linear between (1.0 without fade)."""
    if not fade:
        return 1.0
    x = np.abs(np.asarray(obs)[:, 2]) / stroke  # observation 2: suspension travel (m)
    return np.clip((fade[1] - x) / (fade[1] - fade[0]), 0.0, 1.0)


def washout(residual: np.ndarray, low: np.ndarray, washout_s: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """First-order high-pass of the residual force: (N,) residual, (N,) its low-pass -> applied, new low-pass.

    ``low`` follows the residual with time constant ``washout_s`` (s) and the
    applied residual is the difference, so a residual policy cannot hold a
    steady force: the static seat position stays the base controller's
    (without it PPO's residual drifted to a constant 50-100 N, moving the seat
    5-10 mm off centre and eating the stroke the rough stretches need).
    ``washout_s = 0``: no filter.
    """
    if not washout_s:
        return residual, low
    low = low + (dt / (washout_s + dt)) * (residual - low)
    return residual - low, low


def residual_begin(base: Controller, obs: np.ndarray, state: np.ndarray) -> tuple[np.ndarray, Any]:
    """What a residual policy observes, and the base controller's begun step: (N, d) observations, (N, k)
    residual state -> (N, d + 1 + k) observation and the ``pending`` that :func:`residual_step` finishes.

    The observation is the environment's, the base controller's action now (without the residual) and the
    residual's state: the base's, then the washout filter's, then the road's mean square. ``state`` is not changed. The base's step is
    done once for both (:meth:`agents.control.Controller.residual_begin`): an LQG's estimate is updated and
    its law evaluated here, and :func:`residual_step` adds the residual and propagates the estimate.
    """
    a0, pending = base.residual_begin(obs, state[:, :base.state_size()])
    return augment(obs, a0, state), (obs, pending)


def residual_observation(base: Controller, obs: np.ndarray, state: np.ndarray) -> np.ndarray:
    """What a residual policy observes (:func:`residual_begin`'s observation alone): (N, d) observations,
    (N, k) residual state -> (N, d + 1 + k)."""
    return residual_begin(base, obs, state)[0]


def residual_step(base: Controller, obs: np.ndarray, state: np.ndarray, action: np.ndarray, scale: float,
                  fade: Sequence[float] = (),
                  stroke: float = 0.0, washout_s: float = 0.0, pending: Any = None,
                  road_scaled: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """One control step of a residual policy: (N,) policy actions in [-1, 1] -> (N,) total actions.

    The action is scaled by ``scale`` (fractions of the force limit), with ``road_scaled`` also by the road's
    severity (:func:`road_weight`), faded out
    near the end-stops (``fade``, :func:`residual_weight`), high-passed
    (``washout_s``, :func:`washout`) and added to the base controller's action;
    ``state`` (N, base state + washout state + road mean square) is advanced with the force
    applied. ``pending``: :func:`residual_begin`'s, for these ``obs`` and ``state`` (the base's step is then
    finished, not done again; None: done whole). The training wrapper and :class:`SeatPolicy` both act
    through this.
    """
    kb = base.state_size()
    r = np.clip(np.asarray(action, float).reshape(len(obs)), -1.0, 1.0) * scale
    r = r * residual_weight(obs, fade, stroke)
    if road_scaled:  # its slot follows the washout filter's
        k = kb + int(bool(washout_s))
        w, state[:, k] = road_weight(obs, state[:, k], base.dt)
        r = r * w
    if washout_s:
        r, state[:, kb] = washout(r, state[:, kb], washout_s, base.dt)
    if pending is None:
        total, state[:, :kb] = base.act_with_residual(obs, state[:, :kb], r)
    else:
        begun_on, begun = pending
        if begun_on is not obs:
            raise ValueError("residual_step: pending is residual_begin's for other observations; pass the same obs "
                             "array to both (or pending=None for the whole step)")
        total, state[:, :kb] = base.residual_end(begun, state[:, :kb], r)
    return total, state


__all__ = ["FLOOR_REFERENCE_MS2", "FLOOR_WINDOW_S", "road_weight", "augmented_obs_dim", "augment", "residual_weight", "washout", "residual_begin", "residual_observation",
           "residual_step"]
