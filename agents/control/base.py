"""The controller interface: SB3's ``predict`` on a batch, built from the environment it drives.

Classic seat controllers with the stable-baselines3 ``predict`` interface.

Every controller answers ``predict(obs, state=None, episode_start=None,
deterministic=True) -> (action, state)`` for a batch of observations (N, d)
or one observation (d,), exactly as an SB3 model does, so evaluation treats a
trained policy and a classic controller alike. Actions are in [-1, 1]: the
fraction of the actuator force limit (active seat) or the position in the
damping range (semi-active seat).

All controllers are built from the environment they will drive
(``controller = Skyhook.for_env(env)``) so that they know its force limit,
control period and model.

* :class:`Passive`: zero force (the passive suspension seat).
* :class:`Skyhook`: force ``-c_sky v_seat`` on the seat frame's absolute
  velocity, estimated by a leaky integral of the seat accelerometer; on a
  semi-active seat, the clipped skyhook law (``c_sky`` when the damper can
  produce the skyhook force, ``c_min`` otherwise).
* :class:`Groundhook`: ``+c_g v_floor`` (cancels the floor's motion through the
  suspension), and :class:`Hybrid`, ``alpha`` skyhook + (1 - alpha) groundhook.
* :class:`LQR`: discrete-time linear-quadratic regulator on the linearised
  coupled model (half-car, seat, actuator lag, linear human) augmented with the
  BS 6841 weighting filters, weighting the five factored, weighted accelerations,
  the suspension travel and the force. Full state: needs ``obs="full"``
  (privileged upper reference).
* :class:`LQG`: the same gain on a steady-state Kalman estimate from the
  sensors the RL agent gets (seat and floor accelerations, travel and its rate),
  with the road modelled as integrated white noise of the ISO 8608 class.

Both LQ controllers saturate at the force limit, and fade out the part of
their force that pushes further into an end-stop between ``endstop_guard``
(default 85 %) of the stroke and the stop: their linear model knows no
end-stops, and without this guard a contact on a rough road can start a
saturated limit cycle between the stops (docs/DESIGN_NOTES.md has the measurement).
``endstop_guard=None`` switches it off.

The LQG also clips each sensor's innovation at ``innovation_gate`` (default
3) sigmas of its steady-state innovation covariance: an end-stop contact is
an outlier for its linear model, and without the gate one contact could turn
the Kalman estimate into garbage and the force into a saturated limit cycle
(docs/DESIGN_NOTES.md has the measurement). ``innovation_gate=None``
switches it off.
"""

from __future__ import annotations

import inspect
import math
from typing import Any

import numpy as np

from ridegym.checks import is_number
from ridegym.envs.core import SeatControlCore


def _core_of(env) -> SeatControlCore:
    e = env
    for _ in range(10):
        if hasattr(e, "core"):
            return e.core
        e = getattr(e, "unwrapped", None) or getattr(e, "env", None)
    raise ValueError(f"{env!r} is not a ridegym seat environment")



def rows_times(X: np.ndarray, M: np.ndarray) -> np.ndarray:
    """``X @ M`` for a batch of rows ``X`` (B, n), each row on its own: a stacked product, one (1, n) x (n, m)
    product per member, so that a member's numbers do not depend on the size of its batch (a plain (B, n)
    matrix product lets BLAS block the rows together, and a member of a batched rollout then drifted 1e-8
    from the same episode alone)."""
    return np.matmul(X[:, None, :], M)[:, 0]


class Controller:
    """Base class: batched ``predict`` with per-environment state."""

    seat = "active"
    needs_full_obs = False
    may_be_infinite: tuple[str, ...] = ()  # gains for which +inf means "off"
    rows: np.ndarray | None = None
    """Which members of the core the rows of the next ``act``/``predict`` call are (None: all, in order). Whoever
    drives a controller on a subset of the members sets it; controllers that hold per-member designs read it."""
    occupant_mass: np.ndarray | None = None
    """The body masses (kg) of the rows of the next call, where they are not the core's (None: the core's), e.g.
    an ended episode's occupant; an occupant-aware controller picks its design by it, the others ignore it."""

    def __init__(self, core: SeatControlCore):
        self.core = core
        self.seat = core.cfg.seat
        self.dt = 1.0 / core.cfg.control_hz
        self.fmax = float(core.fmax[0])
        self.c_min = float(core.c_min[0])
        self.c_max = float(core.c_max[0])
        if self.needs_full_obs and core.cfg.obs != "full":
            raise ValueError(f"{type(self).__name__} needs the full state: make the environment with obs='full'")
        if self.seat not in self.supported_seats():
            raise ValueError(f"{type(self).__name__} does not drive a {self.seat!r} seat; "
                             f"supported: {self.supported_seats()}")

    @classmethod
    def gain_defaults(cls) -> dict[str, Any]:
        """The controller's gains and their defaults, in order: its keyword-only constructor parameters (a
        controller with a gains dataclass, :class:`agents.control.AdaptiveLQGGains`, overrides this with its
        fields)."""
        return {p.name: p.default for p in inspect.signature(cls.__init__).parameters.values()
                if p.name not in ("self", "core") and p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)}

    @classmethod
    def for_env(cls, env: Any, **kwargs: Any) -> Controller:
        """The controller for ``env`` (a ridegym environment, vector environment or core) with gains ``kwargs``.

        Unknown gain names and non-numeric gains are refused with the valid names."""
        names = list(cls.gain_defaults())
        bad = [k for k in kwargs if k not in names]
        if bad:
            raise ValueError(f"{cls.__name__} has no gain {', '.join(map(repr, bad))}; its gains: "
                             f"{', '.join(names) or 'none'}")
        for k, v in kwargs.items():
            if not (v is None or isinstance(v, bool) or is_number(v) or isinstance(v, (str, tuple, list, np.ndarray))):
                raise ValueError(f"{cls.__name__} gain {k}={v!r} must be a number")
            if is_number(v) and not math.isfinite(v) and not (k in cls.may_be_infinite and v == math.inf):
                raise ValueError(f"{cls.__name__} gain {k}={v!r} must be finite")
        return cls(_core_of(env), **kwargs)

    def supported_seats(self) -> tuple[str, ...]:
        return ("active", "semiactive", "passive", "rigid")

    def state_size(self) -> int:
        return 0

    def predict(self, obs: np.ndarray, state: np.ndarray | None = None, episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, np.ndarray]:
        obs = np.asarray(obs, dtype=float)
        single = obs.ndim == 1
        o = obs[None] if single else obs
        n = o.shape[0]
        if state is None:
            state = np.zeros((n, self.state_size()))
        else:
            state = np.array(state, dtype=float).reshape(n, self.state_size())
        if episode_start is not None:
            state[np.asarray(episode_start, bool).reshape(n)] = 0.0
        action, state = self.act(o, state)
        action = np.clip(action, -1.0, 1.0).astype(np.float32).reshape(n, 1)
        return (action[0], state[0]) if single else (action, state)

    def act(self, obs: np.ndarray, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One control step for a batch: (N, d) observations and (N, k) state -> (N,) actions
        (not yet clipped to [-1, 1]) and the new state (updated in place). ``predict`` wraps it."""
        raise NotImplementedError

    def act_with_residual(self, obs: np.ndarray, state: np.ndarray, residual: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(N, d) observations, (N, k) state, (N,) residual actions -> (N,) total actions, new state.

        The total is this controller's action plus ``residual``, clipped to [-1, 1]
        (a residual policy on top of a classic law). Controllers with an internal
        model (LQG, LQR) propagate it with the total, the force actually applied.
        """
        a, state = self.act(obs, state)
        return np.clip(a + residual, -1.0, 1.0), state

    def residual_begin(self, obs: np.ndarray, state: np.ndarray) -> tuple[np.ndarray | None, Any]:
        """The first half of a residual step: (N, d) observations, (N, k) state -> (N,) this controller's action
        without a residual (what a residual policy observes) and what :meth:`residual_end` needs.

        ``state`` is not changed: a begun step may be dropped (a terminal observation). Controllers with an
        internal model (LQG, the adaptive LQG) do their estimate's update and their law once here, so that a
        residual step costs one of their steps, not two; the others act on a copy of the state.
        """
        a, _ = self.act(obs, state.copy())
        return a, obs

    def residual_end(self, pending: Any, state: np.ndarray, residual: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """The second half: :meth:`residual_begin`'s ``pending``, (N, k) state, (N,) residual actions -> (N,) total
        actions and the new state, as :meth:`act_with_residual` on the begun step's observations (``residual``
        None: as :meth:`act`)."""
        return self.act(pending, state) if residual is None else self.act_with_residual(pending, state, residual)

    def force_to_action(self, force: np.ndarray, obs: np.ndarray) -> np.ndarray:
        """Map a desired force (N, up on the seat frame) to the environment's action: the fraction of
        the force limit (active seat) or, for a semi-active seat, the damping that best realises it."""
        if self.seat == "semiactive":
            rate = obs[:, 3]  # travel rate
            with np.errstate(divide="ignore", invalid="ignore"):
                c = np.where(force * rate < 0, -force / np.where(rate == 0, np.inf, rate), self.c_min)
            c = np.clip(np.nan_to_num(c, nan=self.c_min), self.c_min, self.c_max)
            return 2.0 * (c - self.c_min) / (self.c_max - self.c_min) - 1.0
        return force / self.fmax


__all__ = ["rows_times", "Controller"]
