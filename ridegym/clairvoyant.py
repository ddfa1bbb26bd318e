"""The clairvoyant limit: the best force history any active seat could apply on one run.

:func:`bound` knows the whole road in advance and solves, on the linearised coupled model
(:func:`ridegym.plant.linear_model`, the linear human, no end-stops) with the BS 6841 weighting
filters in it (:func:`ridegym.comfort.weighting_state_space`, band limit included, as the simulator
weights),

    minimise    integral over the analysis window of ||z(t)||^2 dt   (z: the five weighted,
                factored accelerations, so that the ride index is sqrt(mean ||z||^2), rss)
    subject to  |travel(t_k)| <= stroke_fraction * stroke,  |u_k| <= force_max,

for the actuator command ``u`` held over each control period (the actuator's first-order lag is
part of the model). This is a convex quadratic programme with one state constraint and box
bounds. It is solved by ADMM (the alternating direction method of multipliers): each iteration
is one linear-quadratic problem with the road as a known disturbance, solved exactly by a
Riccati recursion (O(N n^2); the recursion is compiled), then a projection onto the box.
(A general QP solver on the dense condensed problem took minutes for 10 s of road here:
docs/FACTS.md section 8.) The cost is the exact integral over each period (Van Loan), with
the road held at its mid-period value.

No causal controller can beat the optimum on the linear model; replayed in the nonlinear
simulator (``simulate(seat="active", actuator_force=result.force, ...)``,
:meth:`BoundResult.replay`) it reproduces its ride index closely as long as the travel stays
off the end-stops (the margin ``stroke_fraction``). Where it does not (rough roads), the
defect corrections of :func:`bound` (``refine``) make the model the nonlinear plant's along
the optimum's own trajectory, so the result is then the optimum of that corrected model, with a
slightly tighter stroke if a contact had to be removed: a limit in the same sense, not a
certified one (a seat could in principle score a little above 1 there).
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np
from numba import njit
from scipy.linalg import expm

from . import comfort, kernel, simulation
from .checks import integer, is_number, number
from .human import HumanParams
from .plant import linear_model, weighted_model
from .seat import SeatParams
from .simulation import SimResult, Simulator, simulate
from .vehicle import VehicleParams


@dataclass
class BoundResult:
    """The clairvoyant optimum of one run.

    ride_index: its ride index on the (defect-corrected) linear model, m/s^2 (BS 6841 rss of the five components,
    over ``window_s``); force (K,): the actuator command, N, one value per control period
    ``dt_s`` (K = duration / dt_s); travel (K,): the predicted suspension travel at the start of
    each period, m; converged: whether ADMM met its tolerance; iterations (all ADMM iterations);
    primal_residual (the largest constraint violation, in units of the limits); ``run``: the
    arguments to replay it; refinements: the defect corrections made (see :func:`bound`).
    """

    ride_index: float
    force: np.ndarray
    travel: np.ndarray
    window_s: tuple[float, float]
    dt_s: float
    converged: bool
    iterations: int
    primal_residual: float
    run: dict = field(default_factory=dict)
    refinements: int = 0

    def replay(self) -> SimResult:
        """The force history replayed in the nonlinear simulator, on the same road, human and seat."""
        return simulate(seat="active", actuator_force=self.force[None], record=False, **self.run)

    def summary(self) -> dict:
        """JSON-ready: the limit and its replay (ride index, end-stop hits, maximum travel), converged,
        refinements; what a cache of bounds keeps (:data:`METHOD_VERSION` keys it)."""
        rep = self.replay()
        return {"ride_index": self.ride_index, "replayed": float(rep.ride_index[0]),
                "replayed_end_stop_hits": int(rep.end_stop_hits[0]), "max_travel_m": float(rep.max_travel_m[0]),
                "converged": bool(self.converged), "refinements": int(self.refinements)}


METHOD_VERSION = "bound-refine-1"
"""Part of every cached bound's key (the benchmark's, the report's table): a change of the bound's method makes
old caches miss, not mislead."""


def bound_key(road: str, seed: int, speed_kmh: float, duration_s: float, window_s: Sequence[float], vehicle: str,
              human: dict | None = None) -> str:
    """The one cache key of a bound: a readable ``road@speed#seed,duration,vehicle`` and a hash of everything the
    bound depends on (the run, the window, the vehicle preset, the occupant's parameters if not the nominal one,
    :data:`METHOD_VERSION`, the simulator's step ``simulation.STEP_METHOD``). The report's table and the benchmark's
    cache both use it."""
    spec = {"road": road, "seed": int(seed), "speed_kmh": float(speed_kmh), "duration_s": float(duration_s),
            "window_s": [float(w) for w in window_s], "vehicle": vehicle, "version": METHOD_VERSION,
            "step": simulation.STEP_METHOD}
    if human:
        spec["human"] = {k: float(v) for k, v in human.items()}
    blob = json.dumps(spec, sort_keys=True)
    return f"{road}@{speed_kmh:g}#{seed},{duration_s:g}s,{vehicle}:{hashlib.sha1(blob.encode()).hexdigest()[:12]}"


BOUND_MEMORY_LIMIT_BYTES = 4 * 1024 ** 3
"""The most memory one :func:`bound` may plan to use (its Riccati pass keeps one state-size matrix per control
step: about 0.4 GiB for 50 s at 100 Hz); a longer run is refused before any work, naming the estimate."""


def _check_memory(N: int, n: int, outputs: int, duration_s: float, control_hz: float) -> None:
    """Refuse a bound whose Riccati pass (a state-size matrix and gain per control step, ``N`` of them) and
    defects (``outputs`` weighted outputs per control step) would take over :data:`BOUND_MEMORY_LIMIT_BYTES`."""
    need = 8.0 * N * (n * n + 6 * n + outputs + 8)
    if need > BOUND_MEMORY_LIMIT_BYTES:
        raise ValueError(f"bound() over duration_s={duration_s:g} s at control_hz={control_hz:g} needs about "
                         f"{need / 2**30:.1f} GiB (its Riccati pass stores a {n}x{n} matrix per control step); "
                         f"the limit is {BOUND_MEMORY_LIMIT_BYTES / 2**30:g} GiB: solve shorter runs (the bound of a "
                         f"long run is that of its pieces to within the edges)")


def _problem(sim: Simulator, human: HumanParams, seat: SeatParams, coupling: str, control_hz: float, N: int,
             sub: int, window: tuple[int, int]):
    """The linear model of the run ``sim`` and its blocked problem over ``N`` control periods of ``sub`` output
    steps, the cost counted on the periods ``window`` (first, end): (weighted model, fine model, road inputs,
    :class:`_Blocked`, the cost's linear terms qr0, rr0)."""
    k0, k1 = window
    h = 1.0 / control_hz
    v = sim.vehicle_params[0]
    m = linear_model(human, seat, v, "active", coupling)
    wm = weighted_model(m, band_limit=True)  # X = (plant, filters); inputs u, road heights front/rear, their rates
    if np.any(wm.Dz != 0):
        raise ValueError("bound() needs a force that reaches the accelerations through the actuator's lag only "
                         "(seat actuator_tau > 0)")
    nx, n = wm.nx, wm.A.shape[0]
    _check_memory(N, n, sub * wm.Cz.shape[0], N / control_hz, control_hz)
    fine = _fine(wm.A, wm.B, wm.E, sim.dt)
    inputs = _road_inputs(sim, v.wheelbase, sim.dt, N * sub)
    Ad, Bd, Qxx, Qxu, Quu, e_end, qr0, rr0 = _blocked_model(fine, wm.Cz, sim.dt, sub, inputs)
    w = np.zeros(N)
    w[k0:min(k1, N)] = 1.0
    Ct = np.zeros(n)
    Ct[:nx] = m.Cy[2]  # travel
    # a vanishing force cost keeps the subproblems well posed (the accelerations do not feel the force
    # directly: the actuator lag is in between): 1e-6 (m/s^2)^2 s at the force limit, every period
    qp = _Blocked(A=Ad, B=Bd, Qxx=Qxx, Qxu=Qxu, Quu=Quu, e=e_end, Ct=Ct, w=w, fmax=seat.force_max,
                  reg=1e-6 * h / seat.force_max ** 2)
    return wm, fine, inputs, qp, qr0, rr0


def bound(road: str = "C", seed: int = 0, speed_kmh: float = 60.0, duration_s: float = 50.0, *,
          human: HumanParams | None = None, seat: SeatParams | None = None, vehicle: str | VehicleParams | None = None,
          window_s: tuple[float, float] | str = "auto", control_hz: float = 100.0, stroke_fraction: float = 0.95,
          coupling: str = "full", max_iterations: int = 3000, tolerance: float = 1e-3,
          rho0: float = 1e-3, refine: int = 3, refine_tolerance: float = 0.005) -> BoundResult:
    """The non-causal optimal actuator force of one run (see the module docstring).

    ``road``, ``seed``, ``speed_kmh``, ``duration_s``, ``window_s``: the run, as in
    :func:`ridegym.simulate` (the same road realisation); ``human``, ``seat``, ``vehicle``: the
    plant (defaults: the seed's human, the default active seat, the sedan); ``control_hz``: the
    rate at which the force may change; ``stroke_fraction``: the travel limit as a fraction of
    the stroke (a margin for the nonlinear human and the sampling); ``tolerance``: ADMM's
    stopping test on the constraint violation (units of the limits) and on the change of the
    constrained values; ``rho0``: ADMM's first penalty weight (balanced against the residuals every
    25 iterations).

    ``refine``: at most this many defect corrections with the nonlinear simulator. Where the
    optimum replayed in the nonlinear simulator misses its own ride index by more than
    ``refine_tolerance`` (relative) or touches an end-stop (the rough roads: the nonlinear human and
    the stroke's edge), the difference between the nonlinear and the linear responses to that force
    (weighted accelerations and travel, sample by sample) is added to the linear model as a known
    offset and the problem is solved again, warm-started (iterative learning control's fixed point);
    a replay that touches a stop between the control instants also takes 3 % off the travel limit.
    The ride index is then that of the corrected model, which the replay reproduces; ``refine=0``
    gives the plain linear-model optimum.
    """
    human = human or HumanParams()
    seat = seat or SeatParams()
    control_hz = number("control_hz", control_hz, 0, 1000.0, low_open=True, unit="Hz")
    stroke_fraction = number("stroke_fraction", stroke_fraction, 0, 1.0, low_open=True)
    max_iterations = integer("max_iterations", max_iterations, 1)
    refine = integer("refine", refine, 0, 20)
    refine_tolerance = number("refine_tolerance", refine_tolerance, 0, 1.0, low_open=True)
    window = comfort.resolve_window(window_s, float(duration_s)) if is_number(duration_s) else window_s
    if window is None:
        raise ValueError("window_s=None: the bound needs an analysis window (start, end) in s, or 'auto'")
    run: dict[str, Any] = dict(road=road, seed=seed, speed_kmh=speed_kmh, duration_s=duration_s, window_s=tuple(window),
               human_params=human, seat_params=seat, vehicle=vehicle, coupling=coupling)
    sim = Simulator.build(seat="active", **run)
    if sim.B != 1:
        raise ValueError("bound() solves one run: give one road, one seed and one speed")
    h = 1.0 / control_hz
    per = h / sim.dt
    if abs(per - round(per)) > 1e-9:
        raise ValueError(f"control_hz={control_hz:g} must divide the physics rate {sim.fs:g} Hz")
    N = int(round(duration_s * control_hz))
    start_s, end_s = cast(tuple[float, float], tuple(window))  # Simulator.build checked it
    k0, k1 = int(math.ceil(start_s * control_hz - 1e-9)), int(math.ceil(end_s * control_hz - 1e-9))
    sub = int(round(per))
    wm, fine, inputs, qp, qr0, rr0 = _problem(sim, human, seat, coupling, control_hz, N, sub, (k0, k1))
    w, Ct = qp.w, qp.Ct
    lim, fmax = stroke_fraction * seat.stroke, seat.force_max
    zoff, toff = np.zeros((N * sub, wm.Cz.shape[0])), np.zeros(N)  # defects of the linear model (refinement)
    admm, ric = {"s": np.zeros((N, 2)), "lam": np.zeros((N, 2)), "rho": rho0}, {"rho": None}
    iterations, refinements = 0, 0
    while True:
        qo, ro = _offset_terms(fine, wm.Cz, sim.dt, sub, zoff)
        qr, rr = (qr0 + qo) * w[:, None], (rr0 + ro) * w
        X, U, it, prim, converged = _admm(qp, qr, rr, lim, toff, admm, ric, max_iterations, tolerance)
        iterations += it
        U = np.clip(U, -fmax, fmax)
        z_lin = _outputs(fine, wm.Cz, sub, inputs, U)
        cost = float(np.mean(np.sum((z_lin + zoff)[k0 * sub:min(k1, N) * sub] ** 2, axis=1)))
        ride = math.sqrt(max(cost, 0.0))
        if refinements >= refine:
            break
        rep = simulate(seat="active", actuator_force=U[None], record=True, **run)
        hits = int(rep.end_stop_hits[0])
        miss = abs(float(rep.ride_index[0]) - ride) / ride if ride > 0 else float(rep.ride_index[0] > 0)
        if miss <= refine_tolerance and hits == 0:
            break
        if hits:  # a contact between the control instants: a little more margin, as well as the correction
            lim *= 0.97
        z_nl = rep.channels["weighted"][0].T * comfort.FACTORS  # (N sub, 5), factored as Cz is
        zoff = z_nl[:N * sub] - z_lin
        toff = rep.channels["travel"][0][:N * sub:sub] - X[:N] @ Ct
        refinements += 1
    return BoundResult(ride_index=ride, force=U.copy(), travel=X[:N] @ Ct + toff,
                       window_s=(k0 * h, min(k1, N) * h), dt_s=h, converged=converged, iterations=iterations,
                       primal_residual=prim, run=run, refinements=refinements)


@dataclass(frozen=True)
class _Blocked:
    """The blocked linear-quadratic problem of one run (:func:`_blocked_model`): the period's transition ``A``
    (n, n) and ``B`` (n, 1), the cost's quadratic blocks ``Qxx``, ``Qxu``, ``Quu``, the road's effect ``e`` (N, n)
    on each next state, the travel row ``Ct`` (n,), the window's weights ``w`` (N,), the force limit ``fmax`` (N)
    and the force regularisation ``reg``."""

    A: np.ndarray
    B: np.ndarray
    Qxx: np.ndarray
    Qxu: np.ndarray
    Quu: np.ndarray
    e: np.ndarray
    Ct: np.ndarray
    w: np.ndarray
    fmax: float
    reg: float


def _admm(qp: _Blocked, qr, rr, lim, toff, st, ric, max_iterations, tolerance):
    """ADMM on the blocked model from the warm start ``st`` (``s``, ``lam``, ``rho``; updated in place), the
    travel constraint ``|Ct X + toff| <= lim`` and the force box. ``ric`` caches the Riccati recursion of
    the current penalty. Returns (X, U, iterations, primal residual, converged)."""
    s, lam, rho = st["s"], st["lam"], st["rho"]
    Ct, fmax, N = qp.Ct, qp.fmax, qp.w.size
    if ric.get("rho") != rho or ric.get("lim") != lim:
        ric.update(rho=rho, lim=lim, value=_riccati(qp, rho, lim))
    converged = False
    off = np.stack([toff / lim, np.zeros(N)], axis=1)
    for it in range(1, max_iterations + 1):
        X, U = _lq_solve(qp, ric["value"], qr, rr, s - lam - off, rho, lim)
        c = np.stack([X[:N] @ Ct / lim, U / fmax], axis=1) + off
        s_old = s
        s = np.clip(c + lam, -1.0, 1.0)
        lam = lam + c - s
        prim = float(np.max(np.abs(c - s)))
        dual = float(np.max(np.abs(s - s_old)))
        if it > 1 and prim < tolerance and dual < tolerance:
            converged = True
            break
        if it % 25 == 0 and (prim > 10 * dual or dual > 10 * prim):  # balance the residuals
            f = 4.0 if prim > dual else 0.25
            rho *= f
            lam /= f
            ric.update(rho=rho, lim=lim, value=_riccati(qp, rho, lim))
    st.update(s=s, lam=lam, rho=rho)
    return X, U, it, prim, converged


def _offset_terms(fine, Cz, dt, sub, zoff):
    """The linear cost terms (qr (N, n), rr (N,)) of an output offset ``zoff`` (N sub, p) added to ``Cz x`` at
    every output sample (the 1/2-quadratic convention of :func:`_blocked_model`)."""
    A1, B1, _ = fine
    n = A1.shape[0]
    N = zoff.shape[0] // sub
    if not np.any(zoff):
        return np.zeros((N, n)), np.zeros(N)
    zo = zoff.reshape(N, sub, -1)
    Aj, Bj = np.eye(n), np.zeros((n, 1))
    qr, rr = np.zeros((N, n)), np.zeros(N)
    for j in range(sub):
        c = zo[:, j] @ Cz * dt  # (N, n)
        qr += 2.0 * c @ Aj
        rr += 2.0 * (c @ Bj)[:, 0]
        Aj, Bj = A1 @ Aj, A1 @ Bj + B1
    return qr, rr


def _outputs(fine, Cz, sub, road, U):
    """The weighted outputs ``Cz x`` (N sub, p) of the linear model driven by ``U`` held ``sub`` steps, sampled
    before each output step as the cost sums them."""
    A1, B1, E1 = fine
    u = np.repeat(U, sub)
    return _simulate_linear(np.ascontiguousarray(A1), np.ascontiguousarray(B1[:, 0]), np.ascontiguousarray(E1),
                            np.ascontiguousarray(Cz), u, np.ascontiguousarray(road))


@njit(cache=True)
def _simulate_linear(A1, b1, E1, Cz, u, road):
    n = A1.shape[0]
    out = np.zeros((u.size, Cz.shape[0]))
    x = np.zeros(n)
    for i in range(u.size):
        out[i] = Cz @ x
        x = A1 @ x + b1 * u[i] + E1 @ road[i]
    return out


def _fine(Ac, Bc, Ec, dt):
    """Zero-order-hold model at the output step ``dt``: (A1, B1, E1)."""
    n = Ac.shape[0]
    m = Bc.shape[1] + Ec.shape[1]
    F = np.zeros((n + m, n + m))
    F[:n, :n], F[:n, n:] = Ac, np.hstack([Bc, Ec])
    E = expm(F * dt)
    return E[:n, :n], E[:n, n:n + Bc.shape[1]], E[:n, n + Bc.shape[1]:]


def _blocked_model(fine, Cz, dt, sub, road):
    """The model over one control period of ``sub`` output steps with the force held ("move blocking"),
    and its cost: the sum over the period's output samples of ||z||^2 dt, as the simulator's
    accumulators sum it. ``fine``: the model at the output step (:func:`_fine`); ``road`` (N sub, 4):
    the road inputs at every output step.

    Returns the period's transition (A, b), the cost's quadratic blocks (Qxx, Qxu, Quu) and, per
    period k, the road's effect on the next state ``e`` (N, n) and the cost's linear terms
    (qr (N, n), rr (N,)) (in the 1/2-quadratic convention of the LQ recursion)."""
    A1, B1, E1 = fine
    n = A1.shape[0]
    N = road.shape[0] // sub
    Czz = Cz.T @ Cz * dt
    Aj, Bj = np.eye(n), np.zeros((n, 1))
    Qxx, Qxu, Quu = np.zeros((n, n)), np.zeros((n, 1)), np.zeros((1, 1))
    rj = road.reshape(N, sub, -1)
    e = np.zeros((N, n))  # the road's state perturbation inside each period, from zero
    qr, rr = np.zeros((N, n)), np.zeros(N)
    for j in range(sub):
        Qxx += Aj.T @ Czz @ Aj
        Qxu += Aj.T @ Czz @ Bj
        Quu += Bj.T @ Czz @ Bj
        ce = e @ Czz  # (N, n)
        qr += 2.0 * ce @ Aj
        rr += 2.0 * (ce @ Bj)[:, 0]
        e = e @ A1.T + rj[:, j] @ E1.T
        Aj, Bj = A1 @ Aj, A1 @ Bj + B1
    return Aj, Bj, 2.0 * Qxx, 2.0 * Qxu, 2.0 * Quu, e, qr, rr


def _road_inputs(sim: Simulator, wheelbase: float, h: float, N: int) -> np.ndarray:
    """(N, 4) front and rear road heights (m) and rates (m/s) in the middle of each of N steps of ``h``."""
    roads = sim.roads
    if roads is None:
        raise ValueError("the bound needs a road (the simulator was built without one)")
    z = roads.z[roads.index[0]]
    v = float(sim.speed[0])
    t = (np.arange(N) + 0.5) * h
    x_rear = sim.P[0, kernel.P_XSTART] + v * t
    xs = roads.x0 + roads.dx * np.arange(z.size)
    slope = np.diff(z) / roads.dx
    out = np.empty((N, 4))
    for j, x in enumerate((x_rear + wheelbase, x_rear)):
        out[:, j] = np.interp(x, xs, z)
        u = np.clip(((x - roads.x0) / roads.dx).astype(np.int64), 0, z.size - 2)
        inside = (x > xs[0]) & (x < xs[-1])
        out[:, 2 + j] = np.where(inside, slope[u], 0.0) * v
    return out


def _riccati(qp: _Blocked, rho: float, lim: float):
    """The time-varying Riccati recursion of the ADMM subproblem (its quadratic part only):
    value matrices P (N+1, n, n), gains K (N, n) and the input Hessians Huu (N,)."""
    A, B, Qxx, Qxu, Quu, Ct, w, fmax, reg = qp.A, qp.B, qp.Qxx, qp.Qxu, qp.Quu, qp.Ct, qp.w, qp.fmax, qp.reg
    N, n = w.size, A.shape[0]
    Qc = rho * np.outer(Ct, Ct) / lim ** 2
    Rc = rho / fmax ** 2
    P = np.zeros((N + 1, n, n))
    K = np.zeros((N, n))
    Huu = np.zeros(N)
    b = B[:, 0]
    Pk = np.zeros((n, n))
    for k in range(N - 1, -1, -1):
        wk = w[k]
        Pb = Pk @ b
        huu = wk * Quu[0, 0] + 2.0 * reg + Rc + b @ Pb
        hux = wk * Qxu[:, 0] + A.T @ Pb
        Kk = hux / huu
        Pk = wk * Qxx + Qc + A.T @ Pk @ A - np.outer(hux, Kk)
        Pk = 0.5 * (Pk + Pk.T)
        P[k], K[k], Huu[k] = Pk, Kk, huu
    return P, K, Huu


def _lq_solve(qp: _Blocked, riccati, qr, rr, target, rho: float, lim: float):
    """The ADMM subproblem: the LQ optimum with the road known (its effect ``qp.e`` on each next state) and
    the constraint targets ``target``."""
    P, K, Huu = riccati
    q = qr - rho * np.outer(target[:, 0], qp.Ct) / lim
    ru = rr - rho * target[:, 1] / qp.fmax
    return _affine_pass(qp.A, np.ascontiguousarray(qp.B[:, 0]), np.ascontiguousarray(qp.e), P, K, Huu, q, ru)


@njit(cache=True)
def _affine_pass(A, b, Er, P, K, Huu, q, ru):
    """Backward pass of the affine terms, then the forward rollout from rest: (X (N+1, n), U (N,)).

    Stage cost 1/2 X'QX + X'S u + 1/2 R u^2 + q'X + ru u, next state A X + b u + Er_k; the
    quadratic part (P, K = Hux / Huu, Huu) comes from :func:`_riccati`."""
    N, n = q.shape
    p = np.zeros(n)
    kff = np.zeros(N)
    AT = A.T.copy()
    for k in range(N - 1, -1, -1):
        g = P[k + 1] @ Er[k] + p
        kff[k] = (ru[k] + b @ g) / Huu[k]
        p = q[k] + AT @ g - K[k] * (Huu[k] * kff[k])
    X = np.zeros((N + 1, n))
    U = np.zeros(N)
    for k in range(N):
        U[k] = -(K[k] @ X[k]) - kff[k]
        X[k + 1] = A @ X[k] + b * U[k] + Er[k]
    return X, U


__all__ = ["BoundResult", "METHOD_VERSION", "bound_key", "BOUND_MEMORY_LIMIT_BYTES", "bound"]
