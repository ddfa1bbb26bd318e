"""Classic seat controllers with the stable-baselines3 ``predict`` interface.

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
saturated limit cycle between the stops (measured with the LQG tuned on road C:
on road D 90 % of 10 s episodes end in it, ride index about 16 m/s^2; with the
guard none does, and road C's ride index rises by 0.4 %). ``endstop_guard=None``
switches it off.

The LQG also clips each sensor's innovation at ``innovation_gate`` (default
3) sigmas of its steady-state innovation covariance: an end-stop contact is
an outlier for its linear model, and without the gate one contact could turn
the Kalman estimate into garbage and the force into a saturated limit cycle
(road D, seed 0, 50 s, tuned on road C: ride index 13.8 m/s^2 ungated, 1.1
gated; 18 of 20 random 50 s episodes above 2 m/s^2 ungated, none gated; on
road C the gate never acts: 0.2748 either way). ``innovation_gate=None``
switches it off.
"""

from __future__ import annotations

import inspect
import math
from typing import Any

import numpy as np

from ridegym import kernel
from ridegym.checks import is_number
from ridegym import road as road_mod
from ridegym.envs.core import SENSOR_NOISE_STD, SeatControlCore
from ridegym.plant import linear_model, weighted_model, zoh

CONTROLLERS = ("passive", "skyhook", "groundhook", "hybrid", "lqr", "lqg", "adaptive_lqg")


def _core_of(env) -> SeatControlCore:
    e = env
    for _ in range(10):
        if hasattr(e, "core"):
            return e.core
        e = getattr(e, "unwrapped", None) or getattr(e, "env", None)
    raise ValueError(f"{env!r} is not a ridegym seat environment")


class Controller:
    """Base class: batched ``predict`` with per-environment state."""

    seat = "active"
    needs_full_obs = False

    def __init__(self, core: SeatControlCore):
        self.core = core
        self.seat = core.cfg.seat
        self.dt = 1.0 / core.cfg.control_hz
        self.fmax = float(core.sim.seat_params[0].force_max)
        self.c_min = float(core.sim.seat_params[0].c_min)
        self.c_max = float(core.sim.seat_params[0].c_max)
        if self.needs_full_obs and core.cfg.obs != "full":
            raise ValueError(f"{type(self).__name__} needs the full state: make the environment with obs='full'")
        if self.seat not in self.supported_seats():
            raise ValueError(f"{type(self).__name__} does not drive a {self.seat!r} seat; "
                             f"supported: {self.supported_seats()}")

    @classmethod
    def for_env(cls, env, **kwargs) -> "Controller":
        """The controller for ``env`` (a ridegym environment, vector environment or core) with gains ``kwargs``.

        Unknown gain names and non-numeric gains are refused with the valid names."""
        params = [p for p in inspect.signature(cls.__init__).parameters.values()
                  if p.name not in ("self", "core") and p.kind is p.POSITIONAL_OR_KEYWORD]
        names = [p.name for p in params]
        bad = [k for k in kwargs if k not in names]
        if bad:
            raise ValueError(f"{cls.__name__} has no gain {', '.join(map(repr, bad))}; its gains: "
                             f"{', '.join(names) or 'none'}")
        for k, v in kwargs.items():
            if not (v is None or is_number(v) or isinstance(v, (str, tuple, list, np.ndarray))):
                raise ValueError(f"{cls.__name__} gain {k}={v!r} must be a number")
            if is_number(v) and not math.isfinite(v):
                raise ValueError(f"{cls.__name__} gain {k}={v!r} must be finite")
        return cls(_core_of(env), **kwargs)

    def supported_seats(self) -> tuple[str, ...]:
        return ("active", "semiactive", "passive", "rigid")

    def state_size(self) -> int:
        return 0

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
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

    def act_with_residual(self, obs, state, residual):
        """(N, d) observations, (N, k) state, (N,) residual actions -> (N,) total actions, new state.

        The total is this controller's action plus ``residual``, clipped to [-1, 1]
        (a residual policy on top of a classic law). Controllers with an internal
        model (LQG, LQR) propagate it with the total, the force actually applied.
        """
        a, state = self.act(obs, state)
        return np.clip(a + residual, -1.0, 1.0), state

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


class Passive(Controller):
    """No control: zero actuator force (active seat) or the minimum damping (semi-active)."""

    def act(self, obs, state):
        if self.seat == "semiactive":
            return np.full(obs.shape[0], -1.0), state
        return np.zeros(obs.shape[0]), state


class _VelocityEstimates(Controller):
    """Seat and floor absolute velocities from leaky integrals of the accelerometers."""

    def __init__(self, core, highpass_hz: float = 0.2):
        super().__init__(core)
        if not highpass_hz > 0:
            raise ValueError(f"highpass_hz={highpass_hz!r} must be > 0")
        self.leak = math.exp(-2 * math.pi * highpass_hz * self.dt)

    def state_size(self) -> int:
        return 2

    def velocities(self, obs: np.ndarray, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Advance the leaky integrals in ``state`` and return (seat, floor) velocity estimates (m/s)."""
        state[:, 0] = self.leak * state[:, 0] + obs[:, 0] * self.dt
        state[:, 1] = self.leak * state[:, 1] + obs[:, 1] * self.dt
        return state[:, 0], state[:, 1]


class Skyhook(_VelocityEstimates):
    """Skyhook damper on the seat frame: ``F = -c_sky v_seat`` (N s/m)."""

    def __init__(self, core, c_sky: float = 2000.0, highpass_hz: float = 0.2):
        super().__init__(core, highpass_hz)
        self.c_sky = float(c_sky)

    def act(self, obs, state):
        vs, _ = self.velocities(obs, state)
        return self.force_to_action(-self.c_sky * vs, obs), state


class Groundhook(_VelocityEstimates):
    """``F = c_g v_floor``: pushes the seat with the floor's velocity (N s/m)."""

    def __init__(self, core, c_ground: float = 500.0, highpass_hz: float = 0.2):
        super().__init__(core, highpass_hz)
        self.c_ground = float(c_ground)

    def act(self, obs, state):
        _, vf = self.velocities(obs, state)
        return self.force_to_action(self.c_ground * vf, obs), state


class Hybrid(_VelocityEstimates):
    """``alpha`` skyhook + ``(1 - alpha)`` groundhook."""

    def __init__(self, core, c_sky: float = 2000.0, c_ground: float = 500.0, alpha: float = 0.8,
                 highpass_hz: float = 0.2):
        super().__init__(core, highpass_hz)
        if not 0 <= alpha <= 1:
            raise ValueError(f"alpha={alpha!r} must be in [0, 1]")
        self.c_sky, self.c_ground, self.alpha = float(c_sky), float(c_ground), float(alpha)

    def act(self, obs, state):
        vs, vf = self.velocities(obs, state)
        f = self.alpha * (-self.c_sky * vs) + (1 - self.alpha) * self.c_ground * vf
        return self.force_to_action(f, obs), state


# ------------------------------------------------------------ model-based
class _LQBase(Controller):
    """LQR gain on the model augmented with the weighting filters, at the control period."""

    def __init__(self, core, r_force: float = 0.05, q_travel: float = 2e4, member: int = 0,
                 endstop_guard: float | None = 0.85):
        super().__init__(core)
        self.stroke = float(core.sim.seat_params[member].stroke)
        if endstop_guard is not None and not (0 < endstop_guard <= 1.5):
            raise ValueError(f"endstop_guard={endstop_guard!r} must be a fraction of the stroke in (0, 1.5] or None")
        self.guard = None if endstop_guard is None else float(endstop_guard)
        if not (r_force > 0 and q_travel >= 0):
            raise ValueError(f"need r_force > 0 and q_travel >= 0, got {r_force}, {q_travel}")
        self.r_force, self.q_travel = float(r_force), float(q_travel)
        sim = core.sim  # the controller's model: the plant's parameters of ``member`` (privileged knowledge)
        m = linear_model(sim.human_params[member], sim.seat_params[member], sim.vehicle_params[member],
                         sim.seat, sim.coupling)
        self.model = m
        wm = weighted_model(m)
        A, B, Cz, Dz = wm.A, wm.B, wm.Cz, wm.Dz
        nx = wm.nx
        nf = A.shape[0] - nx
        self.nx, self.nf = nx, nf
        # travel (m) and force (in units of force_max) in the cost as well
        Ct = np.zeros((1, nx + nf))
        Ct[0, :nx] = m.Cy[2]
        self.Ad, self.Bd = zoh(A, B, self.dt)
        self._design = (Cz, Dz, Ct)
        self.K = self._gain(self.q_travel)
        # filter propagation alone (used with a plant state measured or estimated)
        self.Afd, self.Bfd = self.Ad[nx:, nx:], self.Ad[nx:, :nx]

    def _gain(self, q_travel: float) -> np.ndarray:
        """The discrete LQR gain (1, nx + nf) for travel weight ``q_travel`` (the design of ``__init__``)."""
        from scipy.linalg import solve_discrete_are

        Cz, Dz, Ct = self._design
        Q = Cz.T @ Cz + q_travel * Ct.T @ Ct
        S = Cz.T @ Dz
        R = Dz.T @ Dz + self.r_force / self.fmax ** 2
        P = solve_discrete_are(self.Ad, self.Bd, Q * self.dt, R * self.dt, s=S * self.dt)
        return np.linalg.solve(R * self.dt + self.Bd.T @ P @ self.Bd, self.Bd.T @ P @ self.Ad + (S * self.dt).T)

    def supported_seats(self):
        return ("active",)

    def _force(self, x, xf):
        return -(np.hstack([x, xf]) @ self.K.T)[:, 0]

    def act_with_residual(self, obs, state, residual):
        return self.act(obs, state, residual=np.asarray(residual, float))

    def _apply(self, x: np.ndarray, xf: np.ndarray, obs: np.ndarray, residual) -> tuple[np.ndarray, np.ndarray]:
        """The force of plant state ``x`` and filter state ``xf`` (plus a residual, saturated, guarded)
        and the design filters' state over the coming step with that force: (force N, new xf)."""
        f = self._force(x, xf)
        if residual is not None:
            f = f + residual * self.fmax
        f = np.clip(f, -self.fmax, self.fmax)
        if self.guard is not None:
            f = self._guarded(f, obs)
        xf_next = (np.hstack([x, xf]) @ self.Ad.T + f[:, None] @ self.Bd.T)[:, self.nx:]
        return f, xf_next

    def _guarded(self, f, obs):
        """The force that pushes further into an end-stop, faded out from ``guard`` x stroke to the stop."""
        x = obs[:, 2] / self.stroke
        fade = np.clip((1.0 - np.abs(x)) / (1.0 - min(self.guard, 0.999)), 0.0, 1.0)
        into = (x * f) > 0
        return np.where(into, f * fade, f)


class LQR(_LQBase):
    """Full-state LQR (privileged): reads the model state from ``obs="full"``."""

    needs_full_obs = True

    def state_size(self) -> int:
        return self.nf  # the design filters' states

    def act(self, obs, state, residual=None):
        k = 5 + self.core.preview.size
        x = obs[:, k:k + kernel.NY] - self.model.x0
        f, state[:] = self._apply(x, state, obs, residual)
        return f / self.fmax, state


class LQG(_LQBase):
    """LQR gain on a steady-state Kalman estimate from the sensor observations."""

    def __init__(self, core, r_force: float = 0.05, q_travel: float = 2e4, member: int = 0,
                 road_class: str | None = None, sensor_std=None, endstop_guard: float | None = 0.85,
                 innovation_gate: float | None = 3.0):
        super().__init__(core, r_force, q_travel, member, endstop_guard)
        if innovation_gate is not None and not (math.isfinite(innovation_gate) and innovation_gate > 0):
            raise ValueError(f"innovation_gate={innovation_gate!r} must be a number of sigmas > 0 or None")
        self.gate_sigmas = None if innovation_gate is None else float(innovation_gate)
        from scipy.linalg import solve_discrete_are

        m = self.model
        nx = self.nx
        cls = road_class or core.rand.road_classes[0]
        cls = "C" if str(cls).lower() == "flat" else str(cls).upper()
        v = float(np.max(core.sim.speed))
        # road heights: leaky integrated white noise with the ISO 8608 velocity intensity
        S_w = 2 * math.pi ** 2 * road_mod.ROAD_CLASSES[cls] * road_mod.N0 ** 2 * v
        leak = 2 * math.pi * 0.05
        # w' = -leak w + noise; the road rate reaches the plant through the tyre damping (Bwd) and,
        # with rigid axles, the floor sensor (Dwd; its noise part is left out of the sensor model)
        A = np.block([[m.A, m.Bw - leak * m.Bwd], [np.zeros((2, nx)), -leak * np.eye(2)]])
        B = np.vstack([m.Bu, np.zeros((2, 1))])
        n = nx + 2
        self.Ae, self.Be = zoh(A, B, self.dt)
        self.Ce = np.hstack([m.Cy, m.Dw - leak * m.Dwd])
        self.De = m.Dy
        G = np.vstack([m.Bwd, np.eye(2)])  # where the road-rate noise enters
        Qw = G @ (S_w * self.dt * np.eye(2)) @ G.T
        Qw += 1e-12 * np.eye(n)
        std = np.asarray(sensor_std if sensor_std is not None else
                         SENSOR_NOISE_STD * max(core.cfg.sensor_noise, 0.2), float)
        Rv = np.diag(std ** 2)
        P = solve_discrete_are(self.Ae.T, self.Ce.T, Qw, Rv)
        S = self.Ce @ P @ self.Ce.T + Rv  # innovation covariance
        self.L = P @ self.Ce.T @ np.linalg.inv(S)  # measurement update gain
        self.innovation_sd = np.sqrt(np.diag(S))
        self.ne = n

    def state_size(self) -> int:
        return self.ne + self.nf + 1  # estimate, design-filter states, last force

    def act(self, obs, state, residual=None):
        ne, nf = self.ne, self.nf
        xe = state[:, :ne]
        xf = state[:, ne:ne + nf]
        u_prev = state[:, ne + nf]
        y = obs[:, :4]
        # measurement update with the sensors taken after the last step
        innov = y - xe @ self.Ce.T - u_prev[:, None] * self.De[:, 0]
        if self.gate_sigmas is not None:  # an end-stop contact is an outlier of the linear model
            lim = self.gate_sigmas * self.innovation_sd
            innov = np.clip(innov, -lim, lim)
        xe = xe + innov @ self.L.T
        f, state[:, ne:ne + nf] = self._apply(xe[:, :self.nx], xf, obs, residual)
        state[:, :ne] = xe @ self.Ae.T + f[:, None] @ self.Be.T  # time update
        state[:, ne + nf] = f
        return f / self.fmax, state


class AdaptiveLQG(LQG):
    """A road-adaptive LQG: the comfort LQG on smooth roads, a damped suspension on rough ones.

    The force is the blend ``(1 - w) F_lqg + w F_damper`` of the LQG's (travel weight
    ``q_travel``) and a plain damper's on the measured travel rate,
    ``F_damper = -damping * travel_rate`` (N s/m, on top of the seat's own damper). ``w`` is
    scheduled on how rough the road is, measured where the seat is: the r.m.s. of the floor's
    vertical acceleration over the last ``hold_s`` (an exponential window), 0 below
    ``rms_soft``, 1 above ``rms_stiff`` (m/s^2), linear in between. (A schedule on the travel
    itself cannot tell a seat that uses its stroke on purpose from one that runs out of it; a
    stiff LQG is no fallback either: a seat held to the floor is a rigid seat.) The Kalman
    estimate sees the blended force; the end-stop guard and the innovation gate stay on.

    The defaults are ``agents.tune_over_roads`` on the sedan (nominal human, road seed 0, 50 s,
    60 km/h, roads A-E, the seat's own 500 N s/m damper): ride index 0.030 / 0.057 / 0.113 /
    0.588 / 1.817 m/s^2 on roads A-E, no end-stop hit, against 0.111 / 0.221 / 0.443 / 0.886 /
    1.769 for the passive seat tuned on road C (1131 N s/m). It still loses 2.7 % to that
    passive seat on road E, where its damper acts through the actuator's 8 ms lag; on a seat
    whose own damper is the tuned 1131 N s/m (``damping=0``, ``q_travel=100``, rms 1.1 / 2.0) it
    equals the passive seat on road E and beats it on A-D (0.026 / 0.049 / 0.129 / 0.806).
    Held out (16 humans at 5 % on their own roads, 30 s): far more robust than the plain LQG
    (60 km/h road D 0.886 against 1.765, passive 0.901), but not yet never worse than passive:
    at 30 km/h on road E the floor accelerates too little to trip the schedule (2.39 against
    1.04), and at 120 km/h on roads C-D it loses 4-17 % with end-stop hits.
    """

    def __init__(self, core, r_force: float = 0.001, q_travel: float = 200.0, damping: float = 630.0,
                 rms_soft: float = 1.2, rms_stiff: float = 2.4, hold_s: float = 2.0, member: int = 0,
                 road_class: str | None = None, sensor_std=None, endstop_guard: float | None = 0.85,
                 innovation_gate: float | None = 3.0):
        super().__init__(core, r_force, q_travel, member, road_class, sensor_std, endstop_guard, innovation_gate)
        if not (math.isfinite(damping) and damping >= 0):
            raise ValueError(f"damping={damping!r} must be >= 0 N s/m")
        if not (0 <= rms_soft < rms_stiff and math.isfinite(rms_stiff)):
            raise ValueError(f"need 0 <= rms_soft < rms_stiff (floor acceleration r.m.s., m/s^2), got "
                             f"{rms_soft!r}, {rms_stiff!r}")
        if not (math.isfinite(hold_s) and hold_s > 0):
            raise ValueError(f"hold_s={hold_s!r} must be > 0 s")
        self.damping, self.rms_soft, self.rms_stiff = float(damping), float(rms_soft), float(rms_stiff)
        self.decay = math.exp(-self.dt / float(hold_s))
        self._w, self._f_damper = np.zeros(1), np.zeros(1)

    def state_size(self) -> int:
        return super().state_size() + 1  # the floor's mean square acceleration

    def _force(self, x, xf):
        return (1.0 - self._w) * super()._force(x, xf) + self._w * self._f_damper

    def act(self, obs, state, residual=None):
        ms = self.decay * state[:, -1] + (1.0 - self.decay) * obs[:, 1] ** 2
        state[:, -1] = ms
        self._w = np.clip((np.sqrt(ms) - self.rms_soft) / (self.rms_stiff - self.rms_soft), 0.0, 1.0)
        self._f_damper = -self.damping * obs[:, 3]
        inner = state[:, :-1]
        action, inner = super().act(obs, inner, residual)
        state[:, :-1] = inner
        return action, state


_TABLE = {"passive": Passive, "skyhook": Skyhook, "groundhook": Groundhook, "hybrid": Hybrid, "lqr": LQR,
          "lqg": LQG, "adaptive_lqg": AdaptiveLQG}


def controller_class(name: str) -> type[Controller]:
    """The controller class of a name in :data:`CONTROLLERS`."""
    if name not in _TABLE:
        raise ValueError(f"unknown controller {name!r}; choose one of {', '.join(CONTROLLERS)} or a policy file")
    return _TABLE[name]


def env_requirements(controller) -> dict[str, Any]:
    """Environment options a controller needs: ``{"obs": "full"}`` for the full-state LQR, else ``{}``.

    ``controller``: a name or anything else (policies and objects need nothing)."""
    if isinstance(controller, str) and controller in _TABLE and _TABLE[controller].needs_full_obs:
        return {"obs": "full"}
    return {}


def make_controller(name: str, env, **kwargs: Any) -> Controller:
    """A controller by name: passive, skyhook, groundhook, hybrid, lqr, lqg."""
    return controller_class(name).for_env(env, **kwargs)
