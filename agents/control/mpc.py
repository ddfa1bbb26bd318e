"""Model-predictive seats: a QP over the next second (no road) or half second (road preview) every step.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ridegym import road as road_mod
from ridegym.checks import is_number
from ridegym.envs.core import SENSOR_NOISE_STD
from ridegym.plant import weighted_model, zoh
from ridegym.simulation import member_human

from . import mpc_step
from .base import rows_times
from .lq import LQG, OCCUPANT_MASSES_KG, nearest_design, occupant_masses

TUBE_MIN = 0.5
"""The tube never shrinks an MPC's travel limit below this fraction of it."""

FILTER_SENSOR_FLOOR = 1.0
"""The no-road MPC's Kalman filter assumes sensor noise of at least this many times the production sensors'
(``SENSOR_NOISE_STD``; the LQG's floor is 0.2), even in a noise-free simulation. A filter that trusts its sensors
more follows its own model, and with it a wrong occupant or actuator, into instability: at 0.2 the MPC rode at up
to 13 times the passive seat's ride index with an occupant its seat did not weigh (88-100 kg on the 66 kg design)
and up to 29 times with an actuator 50-200 % slower than its model (an LQG has no guaranteed margins: Doyle 1978). At 1 it beats the
passive seat on all 20 such conditions and costs 0.3 % on the nominal held-out ones (0.9.5, docs/CHANGES.md)."""

PLAN_LEAK = 1e-3
"""The decay (1/s) of the road heights in the no-road planning model: so slow that the road level is, for the plan,
where the Kalman filter puts it (a tiny leak keeps the Riccati equation's unit-circle modes off the circle)."""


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
    class's ISO 8608 intensity); it assumes at least the production sensors' noise
    (:data:`FILTER_SENSOR_FLOOR`), so that a model error does not destabilise it. **Road knowledge**, ``preview_s``:

    * 0 (``"mpc"``): none. The prediction carries the filter's road heights, expected to stay where they
      are (the ``leak`` pulls them back to zero), so a uniform shift of the road level is an equilibrium of
      the model it plans on: the seat does not push to follow the long waves, as the absolute-coordinate
      LQG does (its 5.8 kN/m gain on the road level).
    * > 0 (``"mpc_preview"``, 0.5 s): the road heights under the front wheel over the next ``preview_s``
      (read through the environment's preview sensor, ``core.preview_reading``: ideal by default,
      ``preview_sensor=PreviewSensor.production()`` for a production camera's noise, latency and range) and
      under the rear wheel, which the front wheel has already passed; the prediction takes them as a known input
      (linear between the periods), and the terminal cost is taken about the equilibrium on the road at the
      horizon's end. The plan's horizon is at least the preview; beyond it the road is held at its last previewed
      height (:data:`PLAN_BEYOND_PREVIEW_S`).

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

    ``filter_noise`` scales the preview filter's process noise (a multiple of the road class's road-rate intensity;
    1 here, 4096 in :class:`MPCPreview`; no effect without preview, whose filter estimates the road itself).

    **The tube** (``tube``, ``tube_s``): the travel limit of the plan shrinks by ``tube`` times the running
    r.m.s. (over ``tube_s``) of the error of its own one-period travel prediction (the travel measured a period
    later against the plan's), never below :data:`TUBE_MIN` of it: the plan keeps its limit, but the plant,
    whose occupant's stiffness and damping, nonlinearity and tyre lift-off it does not know, does not follow it
    exactly; on a rough road the errors grow (docs/DESIGN_NOTES.md) and so does the margin. 0 (the no-road seat's default) switches it off.

    **Gains**: ``q_travel`` 30 (a light travel weight: the stroke is the constraint's job), the 1 s horizon
    of the no-road seat, the soft travel limit at 0.9 of the stroke (0.95 for the preview seat, 0.9.2): chosen by
    ``examples/tune_mpc.py`` on conditions apart from the benchmark's, the report's and the examples'
    (docs/CHANGES.md, 0.6.1 and 0.9.2);
    ``r_force`` 0.05 as the LQ seats and the bound.
    """

    def __init__(self, core, *, r_force: float = 0.05, q_travel: float = 30.0, horizon_s: float | None = None,
                 blocks: tuple[int, ...] | None = None, travel_limit: float = 0.9, slack_weight: float = 1e3,
                 preview_s: float = 0.0, member: int = 0, road_class: str | None = "C", sensor_std=None,
                 innovation_gate: float | None = None, human=None, occupant_masses_kg=OCCUPANT_MASSES_KG,
                 tube: float = 0.0, tube_s: float = 1.0, filter_noise: float = 1.0):
        if not (is_number(filter_noise) and 1e-3 <= filter_noise <= 1e9):
            raise ValueError(f"filter_noise={filter_noise!r} must be in [1e-3, 1e9] (a multiple of the road class's "
                             "road-rate intensity)")
        self.filter_noise = float(filter_noise)
        if sensor_std is None and not preview_s:  # the preview seat's own filter keeps its tuning (_preview_estimator)
            sensor_std = SENSOR_NOISE_STD * max(core.cfg.sensor_noise, FILTER_SENSOR_FLOOR)
        super().__init__(core, r_force=r_force, q_travel=q_travel, member=member, road_class=road_class,
                         sensor_std=sensor_std, endstop_guard=None,
                         innovation_gate=innovation_gate, human=human)
        self.rows: np.ndarray | None = None  # which members of the core the rows of a call are (None: all)
        self.bank: list | None = None
        self.masses: np.ndarray | None = None
        if occupant_masses_kg is not None and human is None:
            self.masses = occupant_masses(occupant_masses_kg)
            design = dict(r_force=r_force, q_travel=q_travel, horizon_s=horizon_s, blocks=blocks,
                          travel_limit=travel_limit, slack_weight=slack_weight, preview_s=preview_s, member=member,
                          road_class=road_class, sensor_std=sensor_std, innovation_gate=innovation_gate,
                          tube=tube, tube_s=tube_s, filter_noise=filter_noise)
            self.bank = [self._design_for(member_human(core.nominal, {"body_mass": float(mk)}), design)
                         for mk in self.masses]

        n_periods, blocks = self._horizon(preview_s, horizon_s, blocks, travel_limit, slack_weight, tube, tube_s)
        self.horizon_s, self.blocks = n_periods * self.dt, blocks
        self.travel_limit, self.slack_weight = float(travel_limit), float(slack_weight)
        self.tube, self.tube_s = float(tube), float(tube_s)
        self._ratio: np.ndarray | None = None  # this call's travel limit per row, in units of limit_m (the tube)
        Ad, Bd, Q, S, R, P, Ct, Ew0, Ew1, Meq = self._planning_model()
        self.plan_model = {"Ad": Ad, "Bd": Bd, "Q": Q, "S": S, "R": R, "P": P}  # stage cost X'QX + 2X'Su + u'Ru
        c = _condense(Ad, Bd, Q, S, R, P, Ct, blocks, Ew0=Ew0, Ew1=Ew1, Meq=Meq)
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
        self._t_k = self.dt * np.arange(N + 1)  # the road's sample times over the horizon (preview)
        self._interleave = np.stack([np.arange(N + 1), N + 1 + np.arange(N + 1)], axis=1).ravel()  # front, rear
        self._preview_key: bytes | None = None  # the speeds of road_preview's cached distances
        self._preview_distances = np.empty((0, 2 * (N + 1)))
        self.wheelbase = float(core.wheelbase)
        self.solves = 0  # QPs solved (members whose unconstrained plan broke a limit)
        self.failures = 0  # QPs the solver could not solve (the clipped unconstrained plan was applied)
        if self.preview_s > 0:
            cls = road_class or core.rand.road_classes[0]
            cls = "C" if str(cls).lower() == "flat" else str(cls).upper()
            self._preview_estimator(self.filter_noise * 2 * math.pi ** 2 * road_mod.ROAD_CLASSES[cls] * road_mod.N0 ** 2
                                    * float(np.max(core.speed_ms)))
        self._qp: Any = None  # the DAQP workspace, a daqp.Model (made at the first solve)
        self._compile_step()

    def _horizon(self, preview_s, horizon_s, blocks, travel_limit, slack_weight, tube, tube_s) -> tuple[int, tuple]:
        """Check the horizon's options (units and ranges in the class docstring); set ``preview_s``; return the
        horizon's control periods and its move blocks."""
        if not (is_number(preview_s) and 0 <= preview_s <= 5.0):
            raise ValueError(f"preview_s={preview_s!r} must be in [0, 5] s (0: no road knowledge)")
        self.preview_s = float(preview_s)
        if horizon_s is None:  # the default: 1 s without road knowledge, the preview with it
            horizon_s = self.preview_s if self.preview_s > 0 else 1.0
        elif self.preview_s > 0 and is_number(horizon_s) and horizon_s < self.preview_s - 1e-9:
            raise ValueError(f"horizon_s={horizon_s!r} must be at least the preview, preview_s={self.preview_s:g} s "
                             "(beyond the preview the plan holds the road at its last previewed height)")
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
        return n_periods, blocks

    def _planning_model(self):
        """The planning model at the control period, X = (plant, weighting filters) with the road ahead a known
        input (preview) or (plant, filters, road heights) with the road decaying (none), and its stage cost
        X'QX + 2X'Su + u'Ru with the terminal Riccati weight P: (Ad, Bd, Q, S, R, P, Ct, Ew0, Ew1, Meq), the road
        terms None without preview."""
        from scipy.linalg import solve_discrete_are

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
            Ew0 = Ew1 = Meq = None  # no road preview: no road terms
        Q = (Cz.T @ Cz + self.q_travel * Ct.T @ Ct) * dt
        S = (Cz.T @ Dz) * dt
        R = (Dz.T @ Dz + self.r_force / self.fmax ** 2) * dt
        P = solve_discrete_are(Ad, Bd, Q + 1e-12 * np.eye(n), R, s=S)
        return Ad, Bd, Q, S, R, P, Ct, Ew0, Ew1, Meq

    def road_preview(self) -> np.ndarray:
        """(B, 2 (N + 1)) the road heights under the front and rear wheels at the horizon's periods (m), front and
        rear alternating: the preview sensor's reading (the rear wheel's from the front wheel's past)."""
        core = self.core
        v = core.speed_ms if self.rows is None else core.speed_ms[self.rows]
        key = v.tobytes()
        if key != self._preview_key:  # the distances of the horizon's periods at these speeds (m), made once
            ahead = v[:, None] * self._t_k[None, :]
            # through the environment's preview sensor (its noise and reach): the front wheel's, then the rear's; a
            # plan longer than the preview holds each wheel's road at the last previewed height (the best guess of
            # a road whose heights integrate white noise)
            front, rear = ahead, ahead - self.wheelbase
            if self._t_k[-1] > self.preview_s + 1e-9:
                reach = v[:, None] * self.preview_s
                front, rear = np.minimum(front, reach), np.minimum(rear, reach)
            self._preview_key, self._preview_distances = key, np.ascontiguousarray(np.hstack([front, rear]))
        z = core.preview_reading(self._preview_distances, self.rows)
        return z[:, self._interleave]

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
        assert self.masses is not None  # a bank (occupant_masses_kg given)
        return nearest_design(self.core, self.masses, n, self.rows, self.occupant_mass)

    def state_size(self) -> int:
        return super().state_size() + 2  # and the tube's: the plan's travel for now, the mean square of its error

    def act(self, obs: np.ndarray, state: np.ndarray, residual: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        if self.bank is None:
            return self._step(np.asarray(obs, float), state, residual)
        # each row by the design for its occupant, each design on its rows alone
        idx = self.design_index(obs.shape[0])
        if idx.size and np.all(idx == idx[0]):  # one design for all (a single occupant, or one mass class)
            design = self.bank[idx[0]]
            design.rows = self.rows
            return design._step(np.asarray(obs, float), state, residual)
        f = np.empty(obs.shape[0])
        for k in np.unique(idx):
            sel = np.flatnonzero(idx == k)
            design = self.bank[k]
            design.rows = sel if self.rows is None else self.rows[sel]
            f[sel], state[sel] = design._step(np.asarray(obs[sel], float), state[sel],
                                              None if residual is None else residual[sel])
        return f, state

    def _step(self, obs: np.ndarray, state: np.ndarray, residual: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """One control step of this design on all ``obs``'s rows (see :mod:`agents.control.mpc_step`): the tube,
        the estimate's update, the plan (a QP where the unconstrained plan breaks a limit), the time update."""
        n = obs.shape[0]
        work = state if state.flags.c_contiguous and state.dtype == np.float64 else np.ascontiguousarray(state, float)
        W = self.road_preview() if self.preview_s > 0 else np.empty((n, 0))
        nv, N = self.nv, self._trv_v.shape[0]
        v, trv0, fv = np.empty((n, nv)), np.empty((n, N)), np.empty((n, nv))
        e_post, ratio, bad = np.empty((n, self._layout[0])), np.empty(n), np.empty(n, dtype=np.bool_)
        mpc_step.plan_rows(np.ascontiguousarray(obs[:, :4]), np.ascontiguousarray(obs[:, 2]), work, W,
                           (self._layout, self._tube_args, self._meas, self._plan), (v, trv0, fv, e_post, ratio, bad))
        self._ratio = ratio
        for b in np.flatnonzero(bad):
            v[b] = self._solve(fv[b], trv0[b], float(ratio[b]))
        action = np.empty(n)
        res = np.zeros(n) if residual is None else np.ascontiguousarray(residual, float).reshape(n)
        mpc_step.finish_rows(work, W, (self._layout, self.fmax, self._trv_v0, self._dyn), (v, trv0, e_post), res,
                             residual is not None, action)
        if work is not state:
            state[:] = work
        return action, state

    def __getstate__(self) -> dict:
        """Picklable (a copy, a subprocess): without the DAQP workspace, which the next solve makes again."""
        return {**self.__dict__, "_qp": None}

    def _compile_step(self) -> None:
        """The matrices of :mod:`agents.control.mpc_step`'s two halves, C-contiguous (see there)."""
        nx, nf, ne = self.nx, self.nf, self.ne
        c = np.ascontiguousarray
        if self.preview_s > 0:
            m = self.model
            ne_m, tail = nx, 0
            self._meas = (c(m.Cy), c(m.Dy[:, 0]), c(m.Dw), np.full(4, np.inf), c(self.Lp))
            Am, Bm, E0, E1 = self.Ap, self.Bp[:, 0], self.Ep0, self.Ep1
            assert self._Fw is not None and self._Hinv_Fw is not None and self._trv_w is not None  # a known road
            Fw, HiFw, trv_w = self._Fw, self._Hinv_Fw, self._trv_w
        else:
            ne_m, tail = ne, ne - nx
            gate = (np.full(4, np.inf) if self.gate_sigmas is None else self.gate_sigmas * self.innovation_sd)
            self._meas = (c(self.Ce), c(self.De[:, 0]), np.zeros((4, 2)), c(gate, float), c(self.L))
            Am, Bm, E0, E1 = self.Ae, self.Be[:, 0], np.zeros((ne, 2)), np.zeros((ne, 2))
            Fw = HiFw = np.zeros((self.nv, 0))
            trv_w = np.zeros((self._trv_v.shape[0], 0))
        self._plan = tuple(c(M.T) for M in (self._Hinv_F, HiFw, self._trv_x, self._trv_v, trv_w, self._F, Fw))
        self._dyn = (c(self.Ad[nx:, :]), c(self.Bd[nx:, 0]), c(Am), c(Bm), c(E0), c(E1))
        self._trv_v0 = c(self._trv_v[0])
        self._layout = np.array([ne_m, nx, nf, ne + nf, ne + nf + 1, tail], dtype=np.int64)
        self._tube_args = np.array([self.tube, min(self.dt / self.tube_s, 1.0), self.limit_m, TUBE_MIN, self.fmax])

    def _solve(self, fv: np.ndarray, trv0: np.ndarray, ratio: float = 1.0) -> np.ndarray:
        """One member's constrained plan (v, one force per block, N) by DAQP, its travel within ``ratio`` times
        the limit (the tube); the unconstrained plan clipped to the force limit if the solver fails (counted in
        ``self.failures``). One DAQP workspace per design, its matrices factorised once; every solve starts from
        an empty active set, so a member's plan does not depend on what the workspace solved before."""
        nv, N, lim, fmax = self.nv, len(trv0), self.limit_m, self.fmax
        if self._qp is None:
            import daqp

            self._qp_f = np.zeros(nv + 1)
            self._qp_upper = np.concatenate([np.ones(nv), [1e30], np.zeros(N), np.full(N, 1e30)])
            self._qp_lower = np.concatenate([-np.ones(nv), [0.0], np.full(N, -1e30), np.zeros(N)])
            self._qp_sense = np.zeros(nv + 1 + 2 * N, dtype=np.intc)
            self._qp = daqp.Model()
            self._qp.setup(self._Hq, self._qp_f, self._Aq, self._qp_upper, self._qp_lower, self._qp_sense)
        self._qp_f[:nv] = fv * fmax
        r = trv0 / lim
        self._qp_upper[nv + 1:nv + 1 + N] = ratio - r
        self._qp_lower[nv + 1 + N:] = -ratio - r
        self.solves += 1
        flag = -1  # a problem DAQP refuses (a non-finite estimate: update < 0) is a failure, not the last answer
        if np.all(np.isfinite(self._qp_f)) and np.all(np.isfinite(r)) and self._qp.update(
                f=self._qp_f, bupper=self._qp_upper, blower=self._qp_lower, sense=self._qp_sense) >= 0:
            x, _, flag, _ = self._qp.solve()
        if flag < 1:
            self.failures += 1
            return np.clip(-np.linalg.solve(self._H, fv), -fmax, fmax)
        return np.asarray(x[:nv]) * fmax


PLAN_BEYOND_PREVIEW_S = 0.25
"""How far the preview MPC plans beyond its preview (s): there the road is held at its last previewed height (mean
ratio to passive 0.2852 against 0.2884 with the plan ending at the 0.5 s preview, on the MPC's tuning
conditions; 0.5 s beyond gave 0.2848 at twice the compute; docs/DESIGN_NOTES.md)."""


class MPCPreview(MPC):
    """:class:`MPC` with 0.5 s of road preview (``preview_s``), planning ``beyond_s`` further (default
    :data:`PLAN_BEYOND_PREVIEW_S`; 0: the plan ends at the preview), the road there held at its last previewed
    height.

    Its Kalman filter is the plant's alone, the road under the wheels a known input (the LQG's filter guesses
    the road as leaky integrated noise; overwritten by the known road, that filter diverged). Its process noise is
    ``filter_noise`` (4096) times the road class's road-rate intensity: with the road known, what the filter's model
    misses is mostly the occupant it does not know (stiffness, damping, nonlinearity), far more than the road
    between two samples; on the MPC's tuning conditions 4096 gave a mean ratio to passive of 0.273 and no end-stop
    contact, against 0.280 and 9 contacts at 1 (0.9.3). ``q_travel`` 30 and ``tube`` 2 were chosen on the same
    conditions (``examples/tune_mpc.py``), its blocks by :func:`_preview_blocks`; docs/DESIGN_NOTES.md has the
    figures."""

    def __init__(self, core, *, r_force: float = 0.05, q_travel: float = 30.0, blocks: tuple[int, ...] | None = None,
                 travel_limit: float = 0.95, slack_weight: float = 1e3, preview_s: float = 0.5, member: int = 0,
                 road_class: str | None = "C", sensor_std=None, human=None, occupant_masses_kg=OCCUPANT_MASSES_KG,
                 tube: float = 2.0, tube_s: float = 1.0, beyond_s: float = PLAN_BEYOND_PREVIEW_S,
                 filter_noise: float = 4096.0):
        if not (is_number(preview_s) and preview_s > 0):
            raise ValueError(f"preview_s={preview_s!r} must be > 0 s (the no-preview seat is 'mpc')")
        if not (is_number(beyond_s) and 0 <= beyond_s <= 5.0):
            raise ValueError(f"beyond_s={beyond_s!r} must be in [0, 5] s beyond the preview")
        horizon_s = float(preview_s) + float(beyond_s)
        if blocks is None:
            blocks = _preview_blocks(int(round(horizon_s * core.cfg.control_hz)))
        super().__init__(core, r_force=r_force, q_travel=q_travel, horizon_s=horizon_s, blocks=blocks,
                         travel_limit=travel_limit,
                         slack_weight=slack_weight, preview_s=preview_s, member=member, road_class=road_class,
                         sensor_std=sensor_std, human=human, occupant_masses_kg=occupant_masses_kg, tube=tube,
                         tube_s=tube_s, filter_noise=filter_noise)


class RoadRelativeLQG(MPC):
    """The LQG in road-relative coordinates: the LQ gain of the no-road MPC's planning model, whose state carries
    the Kalman filter's road heights, so a uniform shift of the road level (an equilibrium of the model) draws no
    force, unlike the absolute-coordinate :class:`LQG` (5.8 kN/m on the road level). No innovation gate (it made
    a no-road filter diverge on road E) and no end-stop clamp after the gain: the travel weight ``q_travel``
    keeps the stroke. ``q_travel`` 1e4 is the smallest of 1e3 / 3e3 / 1e4 with no more end-stop contacts than the
    passive seat on any of the MPC's tuning conditions (roads C and E at 40 and 80 km/h, road seeds 100-102;
    contacts on E at 80 km/h 392 / 185 / 0 against the passive seat's 6; mean ratio to passive 0.834 at 1e4):
    without a constraint in the plan, a light travel weight drives a saturated limit cycle on rough roads."""

    def __init__(self, core, *, r_force: float = 0.05, q_travel: float = 1e4, member: int = 0,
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

    def _step(self, obs: np.ndarray, state: np.ndarray, residual: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        return LQG.act(self, obs, state, residual)  # the LQG's step with this class's law; no plan, no tube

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


def _condense(Ad, Bd, Q, S, R, P, Ct, blocks, *, Ew0=None, Ew1=None, Meq=None) -> dict:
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
    out: list[int] = []
    k = 0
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


__all__ = ["TUBE_MIN", "FILTER_SENSOR_FLOOR", "PLAN_LEAK", "PLAN_BEYOND_PREVIEW_S", "MPC", "MPCPreview", "RoadRelativeLQG"]
