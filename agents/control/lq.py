"""Linear-quadratic seats on the linearised coupled plant: the full-state LQR and the Kalman-filter LQG.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ridegym import kernel
from ridegym import road as road_mod
from ridegym.envs.core import SENSOR_NOISE_STD, SeatControlCore
from ridegym.plant import linear_model, weighted_model, zoh

from .base import Controller, rows_times


# ------------------------------------------------------------ model-based
class _LQBase(Controller):
    """LQR gain on the model augmented with the weighting filters, at the control period."""

    def __init__(self, core, *, r_force: float = 0.05, q_travel: float = 2e4, member: int = 0,
                 endstop_guard: float | None = 0.85, human=None):
        super().__init__(core)
        self.stroke = float(core.stroke[member])
        if endstop_guard is not None and not (0 < endstop_guard <= 1.5):
            raise ValueError(f"endstop_guard={endstop_guard!r} must be a fraction of the stroke in (0, 1.5] or None")
        self.guard = None if endstop_guard is None else float(endstop_guard)
        if not (r_force > 0 and q_travel >= 0):
            raise ValueError(f"need r_force > 0 and q_travel >= 0, got {r_force}, {q_travel}")
        self.r_force, self.q_travel = float(r_force), float(q_travel)
        # the controller's model: the plant's parameters of ``member`` (privileged knowledge)
        m = linear_model(human if human is not None else core.human_params(member), core.seat_params(member),
                         core.vehicle_params(member), core.cfg.seat, core.cfg.coupling)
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

    def act(self, obs: np.ndarray, state: np.ndarray, residual: np.ndarray | None = None
            ) -> tuple[np.ndarray, np.ndarray]:
        """One control step, with a residual (fractions of the force limit) added before the saturation."""
        raise NotImplementedError

    def act_with_residual(self, obs: np.ndarray, state: np.ndarray, residual: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.act(obs, state, residual=np.asarray(residual, float))

    def _apply(self, x: np.ndarray, xf: np.ndarray, obs: np.ndarray, residual) -> tuple[np.ndarray, np.ndarray]:
        """The force of plant state ``x`` and filter state ``xf`` (plus a residual, saturated, guarded)
        and the design filters' state over the coming step with that force: (force N, new xf)."""
        f = self._limited(self._force(x, xf), obs, residual)
        return f, self._filters_next(x, xf, f)

    def _limited(self, f: np.ndarray, obs: np.ndarray, residual: np.ndarray | None) -> np.ndarray:
        """The law's force ``f`` (N,) plus ``residual`` (fractions of the force limit), saturated and guarded."""
        if residual is not None:
            f = f + residual * self.fmax
        f = np.clip(f, -self.fmax, self.fmax)
        if self.guard is not None:
            f = self._guarded(f, obs)
        return f

    def _filters_next(self, x: np.ndarray, xf: np.ndarray, f: np.ndarray) -> np.ndarray:
        """The design filters' state after one step from plant state ``x``, filter state ``xf``, force ``f``."""
        return (rows_times(np.hstack([x, xf]), self.Ad.T) + f[:, None] * self.Bd[:, 0])[:, self.nx:]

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

    def act(self, obs: np.ndarray, state: np.ndarray, residual: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        k = 5 + self.core.extra_obs_size
        x = obs[:, k:k + kernel.NY] - self.model.x0
        f, state[:] = self._apply(x, state, obs, residual)
        return f / self.fmax, state


class LQG(_LQBase):
    """LQR gain on a steady-state Kalman estimate from the sensor observations."""

    def __init__(self, core, *, r_force: float = 0.05, q_travel: float = 2e4, member: int = 0,
                 road_class: str | None = None, sensor_std=None, endstop_guard: float | None = 0.85,
                 innovation_gate: float | None = 3.0, human=None):
        super().__init__(core, r_force=r_force, q_travel=q_travel, member=member, endstop_guard=endstop_guard,
                         human=human)
        if innovation_gate is not None and not (math.isfinite(innovation_gate) and innovation_gate > 0):
            raise ValueError(f"innovation_gate={innovation_gate!r} must be a number of sigmas > 0 or None")
        self.gate_sigmas = None if innovation_gate is None else float(innovation_gate)
        from scipy.linalg import solve_discrete_are

        m = self.model
        nx = self.nx
        cls = road_class or core.rand.road_classes[0]
        cls = "C" if str(cls).lower() == "flat" else str(cls).upper()
        v = float(np.max(core.speed_ms))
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

    def _measured(self, obs: np.ndarray, state: np.ndarray) -> np.ndarray:
        """The estimate (N, ne) updated with the sensors taken after the last step (``state`` is not changed)."""
        ne, nf = self.ne, self.nf
        xe = state[:, :ne]
        u_prev = state[:, ne + nf]
        innov = obs[:, :4] - rows_times(xe, self.Ce.T) - u_prev[:, None] * self.De[:, 0]
        if self.gate_sigmas is not None:  # an end-stop contact is an outlier of the linear model
            lim = self.gate_sigmas * self.innovation_sd
            innov = np.clip(innov, -lim, lim)
        return xe + rows_times(innov, self.L.T)

    def _time_update(self, state: np.ndarray, xe: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Propagate the estimate ``xe`` over the step with the force applied ``f`` (N): the action, the state."""
        ne, nf = self.ne, self.nf
        state[:, :ne] = rows_times(xe, self.Ae.T) + f[:, None] * self.Be[:, 0]
        state[:, ne + nf] = f
        return f / self.fmax, state

    def act(self, obs: np.ndarray, state: np.ndarray, residual: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        xe = self._measured(obs, state)
        f, state[:, self.ne:self.ne + self.nf] = self._control(xe, state[:, self.ne:self.ne + self.nf], obs, residual)
        return self._time_update(state, xe, f)

    def _one_law(self) -> bool:
        """Whether the force is this class's LQ law (``_force``, ``_limited``): then a residual step's halves
        evaluate it once. A subclass that plans instead (``act``, ``_control``, ``_apply``: the MPCs) takes the generic
        halves, which run its ``act`` twice."""
        return (type(self).act is LQG.act and type(self)._control is LQG._control
                and type(self)._apply is _LQBase._apply)

    def residual_begin(self, obs: np.ndarray, state: np.ndarray, action: bool = True) -> tuple[np.ndarray | None, Any]:
        """The measurement update and the LQ law's force, once for both halves of a residual step (see
        :meth:`Controller.residual_begin`); ``action=False``: without the residual-free action (None)."""
        if not self._one_law():
            return Controller.residual_begin(self, obs, state)
        xe = self._measured(obs, state)
        f_law = self._force(xe[:, :self.nx], state[:, self.ne:self.ne + self.nf])
        return (self._limited(f_law, obs, None) / self.fmax if action else None), (obs, xe, f_law)

    def residual_end(self, pending: Any, state: np.ndarray, residual: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        if not self._one_law():
            return Controller.residual_end(self, pending, state, residual)
        obs, xe, f_law = pending
        ne, nf = self.ne, self.nf
        f = self._limited(f_law, obs, residual)
        state[:, ne:ne + nf] = self._filters_next(xe[:, :self.nx], state[:, ne:ne + nf], f)
        return self._time_update(state, xe, f)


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


def occupant_masses(masses: Sequence[float] | np.ndarray) -> np.ndarray:
    m = np.asarray(masses, float)
    if m.ndim != 1 or m.size == 0 or not np.all(np.isfinite(m)) or np.any(m <= 0) or np.any(np.diff(m) <= 0):
        raise ValueError(f"occupant_masses_kg={masses!r} must be increasing masses > 0 kg")
    return m


__all__ = ["LQR", "LQG", "OCCUPANT_MASSES_KG", "nearest_design", "occupant_masses"]
