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
from ridegym import road as road_mod
from ridegym.checks import is_number
from ridegym.envs.core import SENSOR_NOISE_STD, SeatControlCore
from ridegym.plant import linear_model, weighted_model, zoh
from ridegym.simulation import member_human

CONTROLLERS = ("passive", "skyhook", "groundhook", "hybrid", "lqr", "lqg", "adaptive_lqg", "mpc", "mpc_preview",
               "lqg_road")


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
    def for_env(cls, env, **kwargs) -> Controller:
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
            if not (v is None or isinstance(v, bool) or is_number(v) or isinstance(v, (str, tuple, list, np.ndarray))):
                raise ValueError(f"{cls.__name__} gain {k}={v!r} must be a number")
            if is_number(v) and not math.isfinite(v) and not (k in cls.may_be_infinite and v == math.inf):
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
                 endstop_guard: float | None = 0.85, human=None):
        super().__init__(core)
        self.stroke = float(core.sim.seat_params[member].stroke)
        if endstop_guard is not None and not (0 < endstop_guard <= 1.5):
            raise ValueError(f"endstop_guard={endstop_guard!r} must be a fraction of the stroke in (0, 1.5] or None")
        self.guard = None if endstop_guard is None else float(endstop_guard)
        if not (r_force > 0 and q_travel >= 0):
            raise ValueError(f"need r_force > 0 and q_travel >= 0, got {r_force}, {q_travel}")
        self.r_force, self.q_travel = float(r_force), float(q_travel)
        sim = core.sim  # the controller's model: the plant's parameters of ``member`` (privileged knowledge)
        m = linear_model(human if human is not None else sim.human_params[member], sim.seat_params[member],
                         sim.vehicle_params[member], sim.seat, sim.coupling)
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
        return -rows_times(np.hstack([x, xf]), self.K.T)[:, 0]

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
        xf_next = (rows_times(np.hstack([x, xf]), self.Ad.T) + f[:, None] * self.Bd[:, 0])[:, self.nx:]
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
        k = 5 + self.core.extra_obs_size
        x = obs[:, k:k + kernel.NY] - self.model.x0
        f, state[:] = self._apply(x, state, obs, residual)
        return f / self.fmax, state


class LQG(_LQBase):
    """LQR gain on a steady-state Kalman estimate from the sensor observations."""

    def __init__(self, core, r_force: float = 0.05, q_travel: float = 2e4, member: int = 0,
                 road_class: str | None = None, sensor_std=None, endstop_guard: float | None = 0.85,
                 innovation_gate: float | None = 3.0, human=None):
        super().__init__(core, r_force, q_travel, member, endstop_guard, human)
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
        self.leak = leak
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

    def _control(self, xe: np.ndarray, xf: np.ndarray, obs: np.ndarray, residual):
        """The force of the estimate ``xe`` (plant, road heights) and the design filters' state ``xf``, and the
        filters' next state: the LQ gain on the plant's part (the MPC plans instead)."""
        return self._apply(xe[:, :self.nx], xf, obs, residual)

    def act(self, obs, state, residual=None):
        ne, nf = self.ne, self.nf
        xe = state[:, :ne]
        xf = state[:, ne:ne + nf]
        u_prev = state[:, ne + nf]
        y = obs[:, :4]
        # measurement update with the sensors taken after the last step
        innov = y - rows_times(xe, self.Ce.T) - u_prev[:, None] * self.De[:, 0]
        if self.gate_sigmas is not None:  # an end-stop contact is an outlier of the linear model
            lim = self.gate_sigmas * self.innovation_sd
            innov = np.clip(innov, -lim, lim)
        xe = xe + rows_times(innov, self.L.T)
        f, state[:, ne:ne + nf] = self._control(xe, xf, obs, residual)
        state[:, :ne] = rows_times(xe, self.Ae.T) + f[:, None] * self.Be[:, 0]  # time update
        state[:, ne + nf] = f
        return f / self.fmax, state


TUBE_MIN = 0.5
"""The tube never shrinks an MPC's travel limit below this fraction of it."""

PLAN_LEAK = 1e-3
"""The decay (1/s) of the road heights in the no-road planning model: so slow that the road level is, for the plan,
where the Kalman filter puts it (a tiny leak keeps the Riccati equation's unit-circle modes off the circle)."""


OCCUPANT_MASSES_KG = (45.0, 55.0, 65.0, 75.0, 85.0, 95.0, 105.0, 115.0, 125.0)
"""Body masses (kg) of the occupant-design banks (the MPCs, the adaptive LQG): 10 kg apart over the adult range."""


def nearest_design(core: SeatControlCore, masses: np.ndarray, n: int, rows: np.ndarray | None = None,
                   occupant_mass: np.ndarray | None = None) -> np.ndarray:
    """(n,) index into ``masses`` (kg) of the design nearest each row's occupant (a tie goes to the lighter):
    ``occupant_mass`` if given for the n rows, else the core's ``occupant_mass_kg`` of ``rows`` (or of all
    members when n is the core's size)."""
    if occupant_mass is not None and len(occupant_mass) == n:
        mass = np.asarray(occupant_mass, float)
    elif rows is not None and len(rows) == n:
        mass = core.occupant_mass_kg[rows]
    elif n == core.n:
        mass = core.occupant_mass_kg
    else:
        raise ValueError(f"{n} observations for {core.n} environment copies: set the controller's rows to say "
                         f"which copies they are")
    return np.abs(mass[:, None] - masses[None, :]).argmin(axis=1)


def _occupant_masses(masses) -> np.ndarray:
    m = np.asarray(masses, float)
    if m.ndim != 1 or m.size == 0 or not np.all(np.isfinite(m)) or np.any(m <= 0) or np.any(np.diff(m) <= 0):
        raise ValueError(f"occupant_masses_kg={masses!r} must be increasing masses > 0 kg")
    return m


class MPC(LQG):
    """Model-predictive seat: a receding-horizon QP on the weighted linear model, on the LQG's sensors.

    Every control period it plans the actuator force over ``horizon_s`` (piecewise constant on
    ``blocks``: the first period alone, then longer blocks, so the QP stays small) to minimise the LQ
    seats' cost (the BS 6841 weighted accelerations squared, ``q_travel`` times the travel squared and
    ``r_force`` times the force squared, in units of ``force_max``) plus the LQ terminal cost, subject to
    the force limit (hard) and the travel within ``travel_limit`` of the stroke at every period of the
    horizon (soft: one slack variable, penalised ``slack_weight`` times its square), and applies the
    first period's force.

    **Its state** comes from the LQG's steady-state Kalman filter on the environment's four sensors,
    which also estimates the road heights under the wheels (leaky integrated white noise of the road
    class's ISO 8608 intensity). **Road knowledge**, ``preview_s``:

    * 0 (``"mpc"``): none. The prediction carries the filter's road heights, expected to stay where they
      are (the ``leak`` pulls them back to zero), so a uniform shift of the road level is an equilibrium of
      the model it plans on: the seat does not push to follow the long waves, as the absolute-coordinate
      LQG does (its 5.8 kN/m gain on the road level).
    * > 0 (``"mpc_preview"``, 0.5 s): the road heights under the front wheel over the next ``preview_s``
      (read through the environment's preview sensor, ``core.preview_reading``: ideal by default,
      ``preview_sensor=PreviewSensor.production()`` for a production camera's noise, latency and range) and
      under the rear wheel, which the front wheel has already passed; the prediction takes them as a known input
      (linear between the periods), and the terminal cost is taken about the equilibrium on the road at the
      horizon's end. The horizon is the preview.

    **The occupant**: a design bank over body mass, as the adaptive LQG's: one design per mass of
    ``occupant_masses_kg`` (:data:`OCCUPANT_MASSES_KG`, 45-125 kg, the environment's nominal occupant scaled to
    each mass), each member driven by the design nearest its occupant's mass as the seat's weight adjustment
    measures it (``core.occupant_mass_kg``); the occupant's stiffness and damping are not known to it.
    ``occupant_masses_kg=None``: one design, for member ``member``'s occupant (``human=`` for another).

    **The QP** (:func:`daqp.solve`, a dual active-set solver for small dense QPs; ``len(blocks)`` + 1
    variables, 2 x (periods of the horizon) travel rows, scaled to units of the limits): condensed once at
    construction; a member whose unconstrained plan respects both limits takes it without a solve (the
    common case), the others are solved one by one. No end-stop clamp after the plan (``endstop_guard`` is
    None): the constraint is in the plan.

    **The tube** (``tube``, ``tube_s``): the travel limit of the plan shrinks by ``tube`` times the running
    r.m.s. (over ``tube_s``) of the error of its own one-period travel prediction (the travel measured a period
    later against the plan's), never below :data:`TUBE_MIN` of it: the plan keeps its limit, but the plant,
    whose occupant's stiffness and damping, nonlinearity and tyre lift-off it does not know, does not follow it
    exactly; on a rough road the errors grow (1.3 mm r.m.s., 5 mm at most, on E at 110 km/h) and so does the
    margin. 0 (the no-road seat's default) switches it off.

    **Gains**: ``q_travel`` 30 (a light travel weight: the stroke is the constraint's job), the 1 s horizon
    of the no-road seat, the 0.9-stroke soft limit of the preview seat: chosen by ``examples/tune_mpc.py`` on
    conditions apart from the benchmark's, the report's and the examples' (docs/CHANGES.md, 0.6.1);
    ``r_force`` 0.05 as the LQ seats and the bound.
    """

    def __init__(self, core, r_force: float = 0.05, q_travel: float = 30.0, horizon_s: float = 1.0,
                 blocks: tuple[int, ...] | None = None, travel_limit: float = 0.9, slack_weight: float = 1e3,
                 preview_s: float = 0.0, member: int = 0, road_class: str | None = "C", sensor_std=None,
                 innovation_gate: float | None = None, human=None, occupant_masses_kg=OCCUPANT_MASSES_KG,
                 tube: float = 0.0, tube_s: float = 1.0):
        super().__init__(core, r_force, q_travel, member, road_class, sensor_std, endstop_guard=None,
                         innovation_gate=innovation_gate, human=human)
        from scipy.linalg import solve_discrete_are

        self.rows: np.ndarray | None = None  # which members of the core the rows of a call are (None: all)
        self.bank: list | None = None
        self.masses: np.ndarray | None = None
        if occupant_masses_kg is not None and human is None:
            self.masses = _occupant_masses(occupant_masses_kg)
            design = dict(r_force=r_force, q_travel=q_travel, horizon_s=horizon_s, blocks=blocks,
                          travel_limit=travel_limit, slack_weight=slack_weight, preview_s=preview_s, member=member,
                          road_class=road_class, sensor_std=sensor_std, innovation_gate=innovation_gate,
                          tube=tube, tube_s=tube_s)
            self.bank = [self._design_for(member_human(core.nominal, {"body_mass": float(mk)}), design)
                         for mk in self.masses]

        if not (is_number(preview_s) and 0 <= preview_s <= 5.0):
            raise ValueError(f"preview_s={preview_s!r} must be in [0, 5] s (0: no road knowledge)")
        self.preview_s = float(preview_s)
        if self.preview_s > 0:
            horizon_s = self.preview_s
        n_periods = int(round(float(horizon_s) / self.dt)) if is_number(horizon_s) else 0
        if not 1 <= n_periods <= 500:
            raise ValueError(f"horizon_s={horizon_s!r} must hold 1-500 control periods of {self.dt:g} s")
        blocks = tuple(int(b) for b in (blocks or _default_blocks(n_periods)))
        if any(b < 1 for b in blocks) or sum(blocks) != n_periods:
            raise ValueError(f"blocks={blocks} must be whole numbers >= 1 summing to the horizon's {n_periods} periods")
        if not (is_number(travel_limit) and 0 < travel_limit <= 1):
            raise ValueError(f"travel_limit={travel_limit!r} must be a fraction of the stroke in (0, 1]")
        if not (is_number(slack_weight) and slack_weight > 0):
            raise ValueError(f"slack_weight={slack_weight!r} must be > 0")
        if not (is_number(tube) and 0 <= tube <= 10):
            raise ValueError(f"tube={tube!r} must be in [0, 10] (r.m.s. travel prediction errors; 0: off)")
        if not (is_number(tube_s) and tube_s >= self.dt):
            raise ValueError(f"tube_s={tube_s!r} must be at least one control period ({self.dt:g} s)")
        self.horizon_s, self.blocks = n_periods * self.dt, blocks
        self.travel_limit, self.slack_weight = float(travel_limit), float(slack_weight)
        self.tube, self.tube_s = float(tube), float(tube_s)
        self._ratio: np.ndarray | None = None  # this call's travel limit per row, in units of limit_m (the tube)
        self._pred: np.ndarray | None = None  # the plan's travel at the end of this period, per row
        m, nx, nf, dt = self.model, self.nx, self.nf, self.dt
        wm = weighted_model(m)
        Cz, Dz, Ct = self._design
        if self.preview_s > 0:  # X = (plant, filters); the road heights a known input, linear over a period
            n = nx + nf
            Ad, Bd = zoh(wm.A, wm.B, dt)
            E1, E2 = wm.E[:, :2], wm.E[:, 2:]  # heights, rates
            G1, G2 = _hold_integrals(wm.A, E1, dt)
            G1r, _ = _hold_integrals(wm.A, E2, dt)
            Ew0, Ew1 = G1 - G2 - G1r / dt, G2 + G1r / dt  # X_{k+1} = Ad X_k + Bd u_k + Ew0 w_k + Ew1 w_{k+1}
            Meq = -np.linalg.pinv(wm.A) @ E1  # the equilibrium on a constant road w: X = Meq w
        else:  # X = (plant, filters, road heights front/rear), the road decaying
            n = nx + nf + 2
            A = np.zeros((n, n))
            A[:nx + nf, :nx + nf] = wm.A
            # the plan expects the road to stay where the filter puts it (the filter's leak, which keeps its road
            # estimate observable, is not a property of the road ahead): a uniform shift of the road level
            # with the whole vehicle is then an equilibrium of the planning model, and draws no force
            A[:nx + nf, nx + nf:] = wm.E[:, :2] - PLAN_LEAK * wm.E[:, 2:]
            A[nx + nf:, nx + nf:] = -PLAN_LEAK * np.eye(2)
            Ad, Bd = zoh(A, np.vstack([wm.B, np.zeros((2, 1))]), dt)
            Cz, Ct = np.hstack([Cz, np.zeros((Cz.shape[0], 2))]), np.hstack([Ct, np.zeros((1, 2))])
            Ew0 = Ew1 = Meq = None
        Q = (Cz.T @ Cz + self.q_travel * Ct.T @ Ct) * dt
        S = (Cz.T @ Dz) * dt
        R = (Dz.T @ Dz + self.r_force / self.fmax ** 2) * dt
        P = solve_discrete_are(Ad, Bd, Q + 1e-12 * np.eye(n), R, s=S)
        self.plan_model = {"Ad": Ad, "Bd": Bd, "Q": Q, "S": S, "R": R, "P": P}  # stage cost X'QX + 2X'Su + u'Ru
        c = _condense(Ad, Bd, Q, S, R, P, Ct, blocks, Ew0, Ew1, Meq)
        self._H, self._F, self._Fw = c["H"], c["F"], c["Fw"]  # plan's linear term: F X0 + Fw W
        self._Hinv_F = np.linalg.solve(self._H, self._F)  # the unconstrained plan: v = -(Hinv_F X0 + Hinv_Fw W)
        self._Hinv_Fw = None if self._Fw is None else np.linalg.solve(self._H, self._Fw)
        self._trv_x, self._trv_v, self._trv_w = c["trv_x"], c["trv_v"], c["trv_w"]  # travel at periods 1..N
        self.limit_m = self.travel_limit * self.stroke
        nv, N = len(blocks), n_periods
        # the QP with the slack s >= 0, scaled: forces in units of force_max, the slack and travel in units of the
        # limit; rows  trv_v v - s <= 1 - trv0  and  trv_v v + s >= -1 - trv0
        fm, lm = self.fmax, self.limit_m
        self._Hq = np.zeros((nv + 1, nv + 1))
        self._Hq[:nv, :nv] = self._H * fm * fm
        self._Hq[nv, nv] = self.slack_weight
        rows = self._trv_v * (fm / lm)
        self._Aq = np.vstack([np.hstack([rows, -np.ones((N, 1))]), np.hstack([rows, np.ones((N, 1))])])
        self.nv = nv
        self._t_k = dt * np.arange(N + 1)  # the road's sample times over the horizon (preview)
        self.wheelbase = float(core.sim.vehicle_params[member].wheelbase)
        self.solves = 0  # QPs solved (members whose unconstrained plan broke a limit)
        self.failures = 0  # QPs the solver could not solve (the clipped unconstrained plan was applied)
        if self.preview_s > 0:
            cls = road_class or core.rand.road_classes[0]
            cls = "C" if str(cls).lower() == "flat" else str(cls).upper()
            self._preview_estimator(2 * math.pi ** 2 * road_mod.ROAD_CLASSES[cls] * road_mod.N0 ** 2
                                    * float(np.max(core.sim.speed)))

    def road_preview(self) -> np.ndarray:
        """(B, 2 (N + 1)) the road heights under the front and rear wheels at the horizon's periods (m), front and
        rear alternating: the preview sensor's reading (the rear wheel's from the front wheel's past)."""
        core = self.core
        rows = self.rows if self.rows is not None else np.arange(core.n)
        ahead = core.sim.speed[rows, None] * self._t_k[None, :]
        k = self._t_k.size
        # through the environment's preview sensor (its noise and reach): the front wheel's, then the rear's
        z = core.preview_reading(np.hstack([ahead, ahead - self.wheelbase]), rows)
        W = np.empty((rows.size, 2 * k))
        W[:, 0::2], W[:, 1::2] = z[:, :k], z[:, k:]
        return W

    def _preview_estimator(self, S_w: float) -> None:
        """The Kalman filter of a preview seat: the plant alone, the road heights under the wheels a known input
        (as in the plan, linear over a period), the road-rate noise of the class kept as the model's error."""
        from scipy.linalg import solve_discrete_are

        m, dt = self.model, self.dt
        self.Ap, self.Bp = zoh(m.A, m.Bu, dt)
        G1, G2 = _hold_integrals(m.A, m.Bw, dt)
        G1r, _ = _hold_integrals(m.A, m.Bwd, dt)
        self.Ep0, self.Ep1 = G1 - G2 - G1r / dt, G2 + G1r / dt
        Qw = m.Bwd @ (S_w * dt * np.eye(2)) @ m.Bwd.T + 1e-12 * np.eye(self.nx)
        std = SENSOR_NOISE_STD * max(self.core.cfg.sensor_noise, 0.2)
        Rv = np.diag(np.asarray(std, float) ** 2)
        Pk = solve_discrete_are(self.Ap.T, m.Cy.T, Qw, Rv)
        self.Lp = Pk @ m.Cy.T @ np.linalg.inv(m.Cy @ Pk @ m.Cy.T + Rv)

    def _design_for(self, human, design: dict) -> MPC:
        """One design of the occupant bank: this seat for ``human`` alone (``design``: the bank's arguments)."""
        return MPC(self.core, human=human, occupant_masses_kg=None, **design)

    def design_index(self, n: int) -> np.ndarray:
        """For each of the ``n`` rows of a call, the bank design nearest its occupant's body mass (the seat's
        weight adjustment measures it: ``core.occupant_mass_kg``)."""
        return nearest_design(self.core, self.masses, n, self.rows)

    def state_size(self) -> int:
        return super().state_size() + 2  # and the tube's: the plan's travel for now, the mean square of its error

    def act(self, obs, state, residual=None):
        if self.bank is not None:  # each row by the design for its occupant, each design on its rows alone
            idx = self.design_index(obs.shape[0])
            f = np.empty(obs.shape[0])
            for k in np.unique(idx):
                sel = np.flatnonzero(idx == k)
                design = self.bank[k]
                design.rows = sel if self.rows is None else self.rows[sel]
                f[sel], state[sel] = design.act(obs[sel], state[sel], None if residual is None else residual[sel])
            return f, state
        ip = self.ne + self.nf + 1
        err = obs[:, 2] - state[:, ip]  # the travel now against what the last plan said it would be
        state[:, ip + 1] += min(self.dt / self.tube_s, 1.0) * (err * err - state[:, ip + 1])
        self._ratio = np.clip(1.0 - self.tube * np.sqrt(state[:, ip + 1]) / self.limit_m, TUBE_MIN, 1.0)
        self._pred = None
        f, state = self._act_planned(obs, state, residual)
        state[:, ip] = 0.0 if self._pred is None else self._pred
        return f, state

    def _act_planned(self, obs, state, residual):
        if self.preview_s == 0:
            return super().act(obs, state, residual)
        m, nx, ne, nf = self.model, self.nx, self.ne, self.nf
        xe = state[:, :nx]
        xf = state[:, ne:ne + nf]
        u_prev = state[:, ne + nf]
        self._W = W = self.road_preview()  # the road from now over the horizon
        innov = obs[:, :4] - rows_times(xe, m.Cy.T) - u_prev[:, None] * m.Dy[:, 0] - rows_times(W[:, :2], m.Dw.T)
        xe = xe + rows_times(innov, self.Lp.T)
        f, state[:, ne:ne + nf] = self._control(np.hstack([xe, W[:, :2]]), xf, obs, residual)
        state[:, :nx] = (rows_times(xe, self.Ap.T) + f[:, None] * self.Bp[:, 0] + rows_times(W[:, :2], self.Ep0.T)
                         + rows_times(W[:, 2:4], self.Ep1.T))
        state[:, nx:ne] = W[:, :2]
        state[:, ne + nf] = f
        return f / self.fmax, state

    def _control(self, xe: np.ndarray, xf: np.ndarray, obs: np.ndarray, residual):
        nx = self.nx
        if self._Fw is None:
            X0 = np.hstack([xe[:, :nx], xf, xe[:, nx:]])
            v = -rows_times(X0, self._Hinv_F.T)
            trv0 = rows_times(X0, self._trv_x.T)
            W = None
        else:
            X0 = np.hstack([xe[:, :nx], xf])
            W = self._W
            v = -(rows_times(X0, self._Hinv_F.T) + rows_times(W, self._Hinv_Fw.T))
            trv0 = rows_times(X0, self._trv_x.T) + rows_times(W, self._trv_w.T)
        travel = trv0 + rows_times(v, self._trv_v.T)
        ratio = np.ones(len(v)) if self._ratio is None else self._ratio
        bad = (np.max(np.abs(v), axis=1) > self.fmax) | (np.max(np.abs(travel), axis=1) > self.limit_m * ratio)
        for b in np.flatnonzero(bad):
            fv = rows_times(X0[b:b + 1], self._F.T)[0]
            if W is not None:
                fv = fv + rows_times(W[b:b + 1], self._Fw.T)[0]
            v[b] = self._solve(fv, trv0[b], float(ratio[b]))
        self._pred = trv0[:, 0] + v @ self._trv_v[0]
        f = v[:, 0]
        if residual is not None:
            f = np.clip(f + residual * self.fmax, -self.fmax, self.fmax)
        xf_next = (rows_times(np.hstack([xe[:, :nx], xf]), self.Ad.T) + f[:, None] * self.Bd[:, 0])[:, nx:]
        return f, xf_next

    def _solve(self, fv: np.ndarray, trv0: np.ndarray, ratio: float = 1.0) -> np.ndarray:
        """One member's constrained plan (v, one force per block, N) by DAQP, its travel within ``ratio`` times
        the limit (the tube); the unconstrained plan clipped to the force limit if the solver fails (counted in
        ``self.failures``)."""
        import daqp

        nv, N, lim, fmax = self.nv, len(trv0), self.limit_m, self.fmax
        f = np.concatenate([fv * fmax, [0.0]])
        r = trv0 / lim
        upper = np.concatenate([np.ones(nv), [1e30], ratio - r, np.full(N, 1e30)])
        lower = np.concatenate([-np.ones(nv), [0.0], np.full(N, -1e30), -ratio - r])
        x, _, flag, _ = daqp.solve(self._Hq, f, self._Aq, upper, lower, np.zeros(nv + 1 + 2 * N, dtype=np.intc))
        self.solves += 1
        if flag < 1:
            self.failures += 1
            return np.clip(-np.linalg.solve(self._H, fv), -fmax, fmax)
        return np.asarray(x[:nv]) * fmax


class MPCPreview(MPC):
    """:class:`MPC` with 0.5 s of road preview (``preview_s``; the horizon is the preview).

    Its Kalman filter is the plant's alone, the road under the wheels a known input (the LQG's filter guesses
    the road as leaky integrated noise; overwritten by the known road, that filter diverged). ``q_travel`` 30
    was chosen over 3 / 10 / 30 on the MPC's tuning conditions (mean ratio to passive 0.292 / 0.281 / 0.280;
    5 end-stop contacts on E at 80 km/h where the passive seat has 6, none elsewhere; a 0.8-stroke limit
    gives 2 contacts there at 0.289), its blocks by :func:`_preview_blocks`. ``tube`` 2 (0.7.0): on the MPC's
    tuning conditions (examples/tune_mpc.py's: roads C and E at 40, 80, 110 km/h, 55 and 100 kg, road seeds 100
    and 101) a tube of 0 / 1 / 2 / 3 prediction-error r.m.s. gives 26 / 8 / 3 / 2 end-stop contacts (passive 96)
    at mean ratios to passive 0.2855 / 0.2864 / 0.2884 / 0.2911; 2 is the knee (a tenth of the contacts for 1 %).
    Slack weights of 1e3-1e5 and travel weights of 30-300 left the 26 contacts as they were."""

    def __init__(self, core, r_force: float = 0.05, q_travel: float = 30.0, blocks: tuple[int, ...] | None = None,
                 travel_limit: float = 0.9, slack_weight: float = 1e3, preview_s: float = 0.5, member: int = 0,
                 road_class: str | None = "C", sensor_std=None, human=None, occupant_masses_kg=OCCUPANT_MASSES_KG,
                 tube: float = 2.0, tube_s: float = 1.0):
        if not (is_number(preview_s) and preview_s > 0):
            raise ValueError(f"preview_s={preview_s!r} must be > 0 s (the no-preview seat is 'mpc')")
        if blocks is None:
            blocks = _preview_blocks(int(round(preview_s * core.cfg.control_hz)))
        super().__init__(core, r_force=r_force, q_travel=q_travel, blocks=blocks, travel_limit=travel_limit,
                         slack_weight=slack_weight, preview_s=preview_s, member=member, road_class=road_class,
                         sensor_std=sensor_std, human=human, occupant_masses_kg=occupant_masses_kg, tube=tube,
                         tube_s=tube_s)


class RoadRelativeLQG(MPC):
    """The LQG in road-relative coordinates: the LQ gain of the no-road MPC's planning model, whose state carries
    the Kalman filter's road heights, so a uniform shift of the road level (an equilibrium of the model) draws no
    force, unlike the absolute-coordinate :class:`LQG` (5.8 kN/m on the road level). No innovation gate (it made
    a no-road filter diverge on road E) and no end-stop clamp after the gain: the travel weight ``q_travel``
    keeps the stroke. ``q_travel`` 1e4 is the smallest of 1e3 / 3e3 / 1e4 with no more end-stop contacts than the
    passive seat on any of the MPC's tuning conditions (roads C and E at 40 and 80 km/h, road seeds 100-102;
    contacts on E at 80 km/h 392 / 185 / 0 against the passive seat's 6; mean ratio to passive 0.834 at 1e4):
    without a constraint in the plan, a light travel weight drives a saturated limit cycle on rough roads."""

    def __init__(self, core, r_force: float = 0.05, q_travel: float = 1e4, member: int = 0,
                 road_class: str | None = "C", sensor_std=None, human=None, occupant_masses_kg=OCCUPANT_MASSES_KG):
        super().__init__(core, r_force=r_force, q_travel=q_travel, horizon_s=1.0 / core.cfg.control_hz, blocks=(1,),
                         member=member, road_class=road_class, sensor_std=sensor_std, human=human,
                         occupant_masses_kg=occupant_masses_kg)
        pm = self.plan_model
        A, B, P, R, S = pm["Ad"], pm["Bd"], pm["P"], pm["R"], pm["S"]
        self.K_road = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A + S.T)  # (1, plant + filters + road)

    def _design_for(self, human, design: dict) -> RoadRelativeLQG:
        return RoadRelativeLQG(self.core, r_force=design["r_force"], q_travel=design["q_travel"],
                               member=design["member"], road_class=design["road_class"],
                               sensor_std=design["sensor_std"], human=human, occupant_masses_kg=None)

    def _control(self, xe: np.ndarray, xf: np.ndarray, obs: np.ndarray, residual):
        nx = self.nx
        f = -rows_times(np.hstack([xe[:, :nx], xf, xe[:, nx:]]), self.K_road.T)[:, 0]
        if residual is not None:
            f = f + residual * self.fmax
        f = np.clip(f, -self.fmax, self.fmax)
        xf_next = (rows_times(np.hstack([xe[:, :nx], xf]), self.Ad.T) + f[:, None] * self.Bd[:, 0])[:, nx:]
        return f, xf_next


def _hold_integrals(A: np.ndarray, E: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """For ``x' = A x + E w(t)`` over one period: ``G1 = int_0^dt e^{A(dt - s)} ds E`` (a held input) and
    ``G2 = int_0^dt e^{A(dt - s)} (s / dt) ds E`` (a ramp from 0 to 1): one matrix exponential."""
    from scipy.linalg import expm

    n, m = A.shape[0], E.shape[1]
    M = np.zeros((n + 2 * m, n + 2 * m))
    M[:n, :n] = A * dt
    M[:n, n:n + m] = E * dt
    M[n:n + m, n + m:] = np.eye(m)
    X = expm(M)
    return X[:n, n:n + m], X[:n, n + m:]


def _condense(Ad, Bd, Q, S, R, P, Ct, blocks, Ew0=None, Ew1=None, Meq=None) -> dict:
    """The receding-horizon problem over ``sum(blocks)`` periods in the forces of the blocks ``v``:
    cost ``1/2 v' H v + (F X0 + Fw W)' v`` (+ constant) and the travel at the ends of periods 1..N,
    ``trv_x X0 + trv_v v + trv_w W``. ``W`` (2 (N + 1),): known road heights, front and rear at each period's
    start, entering as ``Ew0 w_k + Ew1 w_{k+1}``; the terminal cost about the equilibrium ``Meq w_N`` (None:
    no known road)."""
    N, n = sum(blocks), Ad.shape[0]
    T = np.zeros((N, len(blocks)))
    k = 0
    for j, b in enumerate(blocks):
        T[k:k + b, j] = 1.0
        k += b
    known = Ew0 is not None
    nw = 2 * (N + 1) if known else 0
    Phi, Gam, Lam = np.eye(n), np.zeros((n, N)), np.zeros((n, nw))
    H, F, Fw = np.zeros((N, N)), np.zeros((N, n)), np.zeros((N, nw))
    trv_x, trv_u, trv_w = [], [], []
    s = S[:, 0]
    for k in range(N + 1):
        if k == N:  # terminal cost about the road's equilibrium at the horizon's end
            Dev = Lam.copy()
            if known:
                Dev[:, 2 * N:2 * N + 2] -= Meq
            H += Gam.T @ P @ Gam
            F += Gam.T @ P @ Phi
            Fw += Gam.T @ P @ Dev
            break
        H += Gam.T @ Q @ Gam
        H[:, k] += Gam.T @ s
        H[k, :] += s @ Gam
        H[k, k] += R[0, 0]
        F += Gam.T @ Q @ Phi
        F[k, :] += s @ Phi
        Fw += Gam.T @ Q @ Lam
        Fw[k, :] += s @ Lam
        # one period on: X_{k+1} = Ad X_k + Bd u_k (+ Ew0 w_k + Ew1 w_{k+1})
        Phi, Gam, Lam = Ad @ Phi, Ad @ Gam, Ad @ Lam
        Gam[:, k] += Bd[:, 0]
        if known:
            Lam[:, 2 * k:2 * k + 2] += Ew0
            Lam[:, 2 * k + 2:2 * k + 4] += Ew1
        trv_x.append((Ct @ Phi)[0])
        trv_u.append((Ct @ Gam)[0])
        trv_w.append((Ct @ Lam)[0])
    Hv = T.T @ H @ T
    return {"H": 0.5 * (Hv + Hv.T), "F": T.T @ F, "Fw": T.T @ Fw if known else None,
            "trv_x": np.array(trv_x), "trv_v": np.array(trv_u) @ T, "trv_w": np.array(trv_w) if known else None}


def _preview_blocks(n: int) -> tuple[int, ...]:
    """Move blocking of a preview seat over ``n`` periods: 10 single periods, 5 of two, then blocks of five (the last
    what is left): finer than :func:`_default_blocks` where the known road makes the plan's shape worth it (on
    the tuning conditions 0.266 against 0.280 of passive; no finer blocking did better: all 50 periods 0.266)."""
    out, k = [], 0
    for size, count in ((1, 10), (2, 5), (5, n)):
        for _ in range(count):
            if k >= n:
                return tuple(out)
            out.append(min(size, n - k))
            k += out[-1]
    return tuple(out)


def _default_blocks(n: int) -> tuple[int, ...]:
    """Move blocking for a horizon of ``n`` periods: 1, 1, 2, 2, 4, 4, 8, ... periods, the last block what is left."""
    out, size, k = [], 1, 0
    while k < n:
        for _ in range(2):
            if k >= n:
                break
            b = min(size, n - k)
            out.append(b)
            k += b
        size *= 2
    return tuple(out)


class AdaptiveLQG(Controller):
    """A constraint-aware LQG: the comfort LQG where the stroke allows, the passive seat where it does not.

    The force is the blend ``(1 - w) F_lqg + w F_damper`` of the LQG's (travel weight
    ``q_travel``) and a damper's on the measured travel rate, ``F_damper = -damping *
    travel_rate`` (N s/m, on top of the seat's own damper; default 0: the fallback is the seat's
    own passive suspension). The schedule ``w`` in [0, 1] is the largest of three indicators,
    each 0 below its ``*_soft`` and 1 above its ``*_stiff`` threshold, linear in between:

    * **road roughness**: the r.m.s. of the floor's vertical acceleration over the last ``hold_s``
      (an exponential window; ``rms_soft``, ``rms_stiff`` in m/s^2; off by default: the range tuning
      found it adds nothing to the other two);
    * **stroke demand**: the r.m.s. of the floor's vertical displacement above ``highpass_hz``
      (twice leaky-integrated floor accelerometer, same window) as a fraction of the stroke
      (``disp_soft``, ``disp_stiff``): an isolating seat needs about that much travel, and at low
      speed a rough road asks for stroke long before the floor accelerates much;
    * **stroke used**: the peak travel as a fraction of the stroke, held with a decay time
      ``travel_hold_s`` (``travel_soft``, ``travel_stiff``): the safety net when a rough stretch
      arrives faster than the windows see it.

    With ``q_travel_stiff``, the LQG's gain is also scheduled, before any fallback: interpolated from the
    soft design's (``q_travel``) to a stiffer one's (``q_travel_stiff``) as the stroke-demand indicator
    rises from ``stiffen_soft`` to ``stiffen_stiff`` (fractions of the stroke), so that a moderately
    rough road meets a stiffer LQG rather than the passive seat.

    ``math.inf`` as a soft threshold switches that indicator off. Thresholds may be arrays with
    one value per environment copy (batched tuning, :func:`agents.tune_over_roads`). A residual
    policy's action fades with ``1 - w`` (``act_with_residual``; ``fade_residual=False``: it does not):
    where the schedule has fallen back to the passive seat, so has the residual. The Kalman estimate sees the blended force;
    the end-stop guard and the innovation gate stay on.

    **Stop assist** (``stop_assist``, a fraction of the stroke; off by default): beyond it the actuator pushes
    back, ramping to its full force at the stop, plus ``assist_damping`` (N s/m) on outward travel: a virtual
    bump stop. Measured under the uncertainty of service (agents.service, 123 runs a road): with 0.7 and
    2000 N s/m end-stop contacts fall from 3.2 per run to none on road E and from 0.07 to none on D, but the
    ride index rises 5 % on E (1.968 against 1.874, above the passive seat's 1.875) and 27 % on C: the r.m.s.
    ride index counts an elastomer impact for less than the push that avoids it.

    **Occupant-aware**: the LQG is designed for the occupant's body mass, as a seat's weight adjustment
    measures it (``core.occupant_mass_kg``): one design per mass of ``occupant_masses_kg`` (kg, the
    occupant scaled from the environment's nominal one, :func:`ridegym.simulation.member_human`), each
    copy driven by the design nearest its occupant (``None``: one design, for ``member``'s occupant).
    One LQG for the 77 kg seed occupant drives a 55 kg or a 100 kg occupant into the end-stops on road C
    at 80 km/h (ride index up to 2.3 times the passive seat's); the bank removes that.

    Meant to run on the tuned passive seat's hardware (``SeatParams(damping=<tuned>)``), so that
    ``w = 1`` *is* that passive seat: the actuator then applies no force. (A damper emulated
    through the actuator, ``damping > 0`` on a softer seat, acts with the 10 ms zero-order hold
    plus the 8 ms actuator lag, 55 degrees of phase at the 12 Hz wheel hop, and loses 2.6 % to
    the real damper on roads D-E.) The defaults are tuned over the whole operating range
    (``examples/tune_adaptive_lqg.py``: roads A-E x 30-120 km/h x occupants of 55-100 kg on road seed 1;
    docs/TRAINING.md, session 6, for the figures).
    """

    may_be_infinite = ("rms_soft", "rms_stiff", "disp_soft", "disp_stiff", "travel_soft", "travel_stiff")
    OCCUPANT_MASSES_KG = OCCUPANT_MASSES_KG

    def __init__(self, core, r_force: float = 0.001, q_travel: float = 50.0, damping: float = 0.0,
                 rms_soft=math.inf, rms_stiff=math.inf, hold_s: float = 2.0, disp_soft=0.3, disp_stiff=0.6,
                 highpass_hz: float = 0.3, travel_soft=0.7, travel_stiff=0.95, travel_hold_s: float = 3.0,
                 member: int = 0, road_class: str | None = "C", sensor_std=None,
                 endstop_guard: float | None = 0.85, innovation_gate: float | None = 3.0,
                 occupant_masses_kg=OCCUPANT_MASSES_KG, fade_residual: bool = True,
                 q_travel_stiff: float | None = None, stiffen_soft=0.1, stiffen_stiff=0.3,
                 stop_assist: float | None = None, assist_damping: float = 0.0):
        super().__init__(core)
        if stop_assist is not None and not (0.0 <= stop_assist < 1.0):
            raise ValueError(f"stop_assist={stop_assist!r} must be a fraction of the stroke in [0, 1) or None")
        if not (math.isfinite(assist_damping) and assist_damping >= 0):
            raise ValueError(f"assist_damping={assist_damping!r} must be >= 0 N s/m")
        if not (math.isfinite(damping) and damping >= 0):
            raise ValueError(f"damping={damping!r} must be >= 0 N s/m")
        self.thresholds = {}
        for name, lo, hi, unit in (("rms", rms_soft, rms_stiff, "floor acceleration r.m.s., m/s^2"),
                                   ("disp", disp_soft, disp_stiff, "floor displacement r.m.s. / stroke"),
                                   ("travel", travel_soft, travel_stiff, "peak travel / stroke")):
            lo_a, hi_a = np.asarray(lo, float), np.asarray(hi, float)
            on = np.isfinite(lo_a)
            if np.any(np.isnan(lo_a)) or np.any(lo_a < 0) or np.any(on & ~(hi_a > lo_a)) or np.any(np.isnan(hi_a)):
                raise ValueError(f"need 0 <= {name}_soft < {name}_stiff ({unit}; soft = inf: off), got "
                                 f"{lo!r}, {hi!r}")
            with np.errstate(invalid="ignore"):
                self.thresholds[name] = (lo_a, np.where(on, hi_a - lo_a, 1.0))
        for name, v in (("hold_s", hold_s), ("travel_hold_s", travel_hold_s), ("highpass_hz", highpass_hz)):
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name}={v!r} must be > 0")
        if q_travel_stiff is not None and not (math.isfinite(q_travel_stiff) and q_travel_stiff >= q_travel):
            raise ValueError(f"q_travel_stiff={q_travel_stiff!r} must be >= q_travel={q_travel!r} (or None)")
        lo_a, hi_a = np.asarray(stiffen_soft, float), np.asarray(stiffen_stiff, float)
        if np.any(~np.isfinite(lo_a)) or np.any(lo_a < 0) or np.any(~(hi_a > lo_a)):
            raise ValueError(f"need 0 <= stiffen_soft < stiffen_stiff (floor displacement r.m.s. / stroke), got "
                             f"{stiffen_soft!r}, {stiffen_stiff!r}")
        self.thresholds["stiffen"] = (lo_a, hi_a - lo_a)
        lqg = dict(r_force=r_force, q_travel=q_travel, member=member, road_class=road_class, sensor_std=sensor_std,
                   endstop_guard=endstop_guard, innovation_gate=innovation_gate, q_travel_stiff=q_travel_stiff)
        if occupant_masses_kg is None:
            self.masses = None
            self.bank = [_BlendedLQG(core, **lqg)]
        else:
            self.masses = _occupant_masses(occupant_masses_kg)
            self.bank = [_BlendedLQG(core, human=member_human(core.nominal, {"body_mass": float(mk)}), **lqg)
                         for mk in self.masses]
        for lqg in self.bank:
            lqg.assist = None if stop_assist is None else (float(stop_assist), float(assist_damping))
        first = self.bank[0]
        self.stroke, self.nx, self.model = first.stroke, first.nx, first.model
        self.damping = float(damping)
        self.decay = math.exp(-self.dt / float(hold_s))
        self.travel_decay = math.exp(-self.dt / float(travel_hold_s))
        self.leak = math.exp(-2 * math.pi * float(highpass_hz) * self.dt)
        self.fade_residual = bool(fade_residual)
        self.rows: np.ndarray | None = None  # which members of the core the rows of a call are (None: all)
        self.occupant_mass: np.ndarray | None = None  # the rows' occupants (kg), overriding the core's and rows

    def supported_seats(self):
        return ("active",)

    def design_index(self, n: int) -> np.ndarray:
        """For each of the ``n`` rows of a call, the bank design nearest its occupant's body mass."""
        if self.masses is None:
            return np.zeros(n, int)
        return nearest_design(self.core, self.masses, n, self.rows, self.occupant_mass)

    N_SCHEDULE = 6  # floor mean square acceleration, velocity, displacement, its mean square, travel peak, fill

    def state_size(self) -> int:
        return self.bank[0].state_size() + self.N_SCHEDULE

    def _ramp(self, name: str, value: np.ndarray) -> np.ndarray:
        lo, span = self.thresholds[name]
        with np.errstate(invalid="ignore"):
            return np.nan_to_num(np.clip((value - lo) / span, 0.0, 1.0), nan=0.0)

    def schedule(self, obs: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Advance the schedule's states ``s`` (N, 6) with the observations; the fallback blend ``w`` (N,) and
        the gain schedule's stiffening ``stiff`` (N,), both in [0, 1].

        The exponential windows are bias-corrected (divided by their fill, ``1 - decay^n`` after ``n`` steps),
        so the r.m.s. values are right from the first step of an episode, not ramping up from 0."""
        a = obs[:, 1]
        s[:, 5] = self.decay * s[:, 5] + (1.0 - self.decay)  # 1 - decay^n: the windows' fill
        s[:, 0] = self.decay * s[:, 0] + (1.0 - self.decay) * a ** 2
        s[:, 1] = self.leak * s[:, 1] + a * self.dt
        s[:, 2] = self.leak * s[:, 2] + s[:, 1] * self.dt
        s[:, 3] = self.decay * s[:, 3] + (1.0 - self.decay) * s[:, 2] ** 2
        s[:, 4] = np.maximum(np.abs(obs[:, 2]) / self.stroke, self.travel_decay * s[:, 4])
        fill = s[:, 5]
        disp = np.sqrt(s[:, 3] / fill) / self.stroke
        w = np.maximum(self._ramp("rms", np.sqrt(s[:, 0] / fill)), self._ramp("disp", disp))
        return np.maximum(w, self._ramp("travel", s[:, 4])), self._ramp("stiffen", disp)

    def act_with_residual(self, obs, state, residual):
        return self.act(obs, state, residual=np.asarray(residual, float))

    def act(self, obs, state, residual=None):
        k = self.N_SCHEDULE
        w, stiff = self.schedule(obs, state[:, -k:])
        f_damper = -self.damping * obs[:, 3]
        if residual is not None and self.fade_residual:
            residual = residual * (1.0 - w)
        action = np.zeros(obs.shape[0])
        idx = self.design_index(obs.shape[0])
        for j in np.unique(idx):
            rows = np.flatnonzero(idx == j)
            lqg = self.bank[j]
            lqg.blend = (w[rows], f_damper[rows], stiff[rows])
            inner = state[rows, :-k]
            a, inner = lqg.act(obs[rows], inner, None if residual is None else residual[rows])
            state[rows, :-k] = inner
            action[rows] = a
        return action, state


class _BlendedLQG(LQG):
    """The LQG whose force is blended with a damper's, ``(1 - w) F_lqg + w F_damper`` (``blend = (w, F_damper,
    s)``, set by :class:`AdaptiveLQG` before each step), its gain interpolated from the soft design's to the
    stiff one's (``q_travel_stiff``) by ``s`` in [0, 1]."""

    blend: tuple = (0.0, 0.0, 0.0)
    assist: tuple | None = None  # (start, damping): the stop assist, set by AdaptiveLQG

    def __init__(self, core, q_travel_stiff: float | None = None, **kwargs):
        super().__init__(core, **kwargs)
        self.K_stiff = None if q_travel_stiff is None else self._gain(float(q_travel_stiff))

    def _apply(self, x, xf, obs, residual):
        f, xf_next = super()._apply(x, xf, obs, residual)
        if self.assist is None:
            return f, xf_next
        start, c = self.assist
        u = obs[:, 2] / self.stroke
        v = obs[:, 3]
        over = np.clip((np.abs(u) - start) / (1.0 - start), 0.0, 1.0)
        outward = (u * v) > 0
        push = -np.sign(u) * over * self.fmax - np.where(outward & (over > 0), c * v, 0.0)
        f2 = np.clip(f + push, -self.fmax, self.fmax)
        xf_next = (rows_times(np.hstack([x, xf]), self.Ad.T) + f2[:, None] * self.Bd[:, 0])[:, self.nx:]
        return f2, xf_next

    def _force(self, x, xf):
        w, f_damper, stiff = self.blend
        f = super()._force(x, xf)
        if self.K_stiff is not None:
            f = f + stiff * (-rows_times(np.hstack([x, xf]), self.K_stiff.T)[:, 0] - f)
        return (1.0 - w) * f + w * f_damper


_TABLE = {"passive": Passive, "skyhook": Skyhook, "groundhook": Groundhook, "hybrid": Hybrid, "lqr": LQR,
          "lqg": LQG, "adaptive_lqg": AdaptiveLQG, "mpc": MPC, "mpc_preview": MPCPreview,
          "lqg_road": RoadRelativeLQG}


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
