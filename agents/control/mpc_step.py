"""The model-predictive seats' arithmetic of one control step, compiled (numba), row by row.

A step of :class:`agents.control.mpc.MPC` has two halves around its QP solves:

* :func:`plan_rows`, per row: the tube's running mean square of the travel prediction error, the Kalman filter's
  measurement update, the unconstrained plan and its travel over the horizon, and whether that plan breaks a
  limit (then the QP's linear term, for the solver);
* :func:`finish_rows`, per row: the first period's force (with a residual, saturated), the plan's travel a period
  ahead, the design filters' and the estimate's time update.

Each row is taken alone, in a fixed order of operations, so a member's numbers do not depend on its batch (as
:func:`agents.control.base.rows_times`). Arrays are float64 and C-contiguous; shapes are given with each argument
(``n`` rows, ``ne`` estimate, ``nx`` plant, ``nf`` design filters, ``nw`` known road heights (0 without preview),
``nv`` plan variables, ``N`` horizon periods).
"""

from __future__ import annotations

import numpy as np
from numba import njit

_FM = {"contract", "nsz"}  # let the row loops use SIMD sums (no assumption on inf or NaN: the gate may be inf)


@njit(cache=True, fastmath=_FM)
def _dot(M: np.ndarray, i: int, x: np.ndarray) -> float:
    s = 0.0
    for j in range(x.size):
        s += M[i, j] * x[j]
    return s


@njit(cache=True, fastmath=_FM)
def _accumulate(acc: np.ndarray, MT: np.ndarray, x: np.ndarray) -> None:
    """``acc += MT.T @ x``, ``MT`` (len(x), len(acc)) the transposed matrix: each entry of ``acc`` sums over ``x``
    in order, the entries side by side (SIMD lanes), so every entry's rounding is the same in any lane."""
    for j in range(x.size):
        xj = x[j]
        for i in range(acc.size):
            acc[i] += MT[j, i] * xj


@njit(cache=True, fastmath=_FM)
def plan_rows(obs4: np.ndarray, travel_now: np.ndarray, state: np.ndarray, W: np.ndarray, design: tuple,
              out: tuple) -> None:
    """The first half of a step, in place; ``design`` = (layout, tube, meas, plan), ``out`` = (v, trv0, fv, e_post,
    ratio, bad).

    ``obs4`` (n, 4) the sensors; ``travel_now`` (n,) the travel measured (m); ``state`` (n, S) the controller's
    state (its tube slots updated here); ``W`` (n, nw) the known road; ``layout`` (6,) int: ne_m (the estimate's
    size in the state), nx, nf, the state's column of the last force, of the plan's predicted travel (the mean
    square of its error is the next column), and the number of estimate entries at the plan state's tail (the
    road heights of the no-road filter, 0 with preview); ``tube`` (5,): the tube's weight, its averaging factor
    (dt / tube_s, at most 1), the travel limit (m), the smallest ratio, the force limit (N).
    ``meas`` = (C (4, ne_m), D (4,), Dw (4, 2), gate (4,) (inf: none), L (ne_m, 4)): the measurement update
    ``e += L clip(y - C e - D u_prev - Dw w0, -gate, gate)``, ``w0`` the first two of ``W`` (zeros without it).
    ``plan`` = (HiF, HiFw, trv_x, trv_v, trv_w, F, Fw), each transposed (``HiF.T`` (np, nv), ``HiFw.T`` (nw, nv),
    ``trv_x.T`` (np, N), ``trv_v.T`` (nv, N), ``trv_w.T`` (nw, N), ``F.T`` (np, nv), ``Fw.T`` (nw, nv)): the
    unconstrained plan ``v = -(HiF X0 + HiFw W)``, the travel ``trv_x X0 + trv_w W + trv_v v`` and the QP's
    linear term ``F X0 + Fw W``, ``X0`` = (plant estimate, filters, the estimate's tail).

    Out: ``v`` (n, nv), ``trv0`` (n, N) the travel with no force, ``fv`` (n, nv) (rows that break a limit only),
    ``e_post`` (n, ne_m), ``ratio`` (n,) the tube's travel limit in units of the limit, ``bad`` (n,) whether the
    unconstrained plan breaks the force or the (tube's) travel limit."""
    layout, tube, meas, plan = design
    v, trv0, fv, e_post, ratio, bad = out
    C, D, Dw, gate, L = meas
    HiFT, HiFwT, trv_xT, trv_vT, trv_wT, FT, FwT = plan
    ne_m, nx, nf, iu, ip, ntail = layout[0], layout[1], layout[2], layout[3], layout[4], layout[5]
    weight, avg, limit, rmin, fmax = tube[0], tube[1], tube[2], tube[3], tube[4]
    n, nw, nv, N = state.shape[0], W.shape[1], v.shape[1], trv0.shape[1]
    innov = np.empty(4)
    X0 = np.empty(nx + nf + ntail)
    acc_v, acc_t = np.empty(nv), np.empty(N)
    for b in range(n):
        err = travel_now[b] - state[b, ip]
        state[b, ip + 1] += avg * (err * err - state[b, ip + 1])
        r = 1.0 - weight * np.sqrt(state[b, ip + 1]) / limit
        ratio[b] = min(max(r, rmin), 1.0)
        u_prev = state[b, iu]
        for i in range(4):
            s = obs4[b, i] - D[i] * u_prev
            for j in range(ne_m):
                s -= C[i, j] * state[b, j]
            if nw > 0:
                s -= Dw[i, 0] * W[b, 0] + Dw[i, 1] * W[b, 1]
            innov[i] = min(max(s, -gate[i]), gate[i])
        for j in range(ne_m):
            e_post[b, j] = state[b, j] + _dot(L, j, innov)
        for j in range(nx):
            X0[j] = e_post[b, j]
        for j in range(nf):
            X0[nx + j] = state[b, ne_m + (2 if nw > 0 else 0) + j]
        for j in range(ntail):
            X0[nx + nf + j] = e_post[b, nx + j]
        acc_v[:] = 0.0
        _accumulate(acc_v, HiFT, X0)
        _accumulate(acc_v, HiFwT, W[b])
        worst_f = 0.0
        for i in range(nv):
            v[b, i] = -acc_v[i]
            worst_f = max(worst_f, abs(acc_v[i]))
        acc_t[:] = 0.0
        _accumulate(acc_t, trv_xT, X0)
        _accumulate(acc_t, trv_wT, W[b])
        trv0[b] = acc_t
        _accumulate(acc_t, trv_vT, v[b])
        worst_t = 0.0
        for k in range(N):
            worst_t = max(worst_t, abs(acc_t[k]))
        bad[b] = worst_f > fmax or worst_t > limit * ratio[b]
        if bad[b]:
            acc_v[:] = 0.0
            _accumulate(acc_v, FT, X0)
            _accumulate(acc_v, FwT, W[b])
            fv[b] = acc_v


@njit(cache=True, fastmath=_FM)
def finish_rows(state: np.ndarray, W: np.ndarray, design: tuple, planned: tuple, residual: np.ndarray,
                has_residual: bool, action: np.ndarray) -> None:
    """The second half of a step, in place: ``action`` (n,) the force in units of ``fmax`` and the new ``state``;
    ``design`` = (layout, fmax, trv_v0, dyn), ``planned`` = (v, trv0, e_post).

    ``v`` (n, nv) the plans (solved where they broke a limit), ``trv0`` (n, N) and ``e_post`` (n, ne_m) from
    :func:`plan_rows`, ``trv_v0`` (nv,) the plan's travel a period ahead per variable, ``residual`` (n,) in units of
    ``fmax`` (read if ``has_residual``); ``dyn`` = (Afd (nf, nx + nf), Bfd (nf,), Am (ne_m, ne_m), Bm (ne_m,),
    E0 (ne_m, 2), E1 (ne_m, 2)): the design filters' step ``xf <- Afd (x, xf) + Bfd f`` and the estimate's
    ``e <- Am e + Bm f + E0 w0 + E1 w1`` (w0, w1: the road at this period's start and end, the first four of ``W``;
    with preview the state keeps w0 after the estimate)."""
    layout, fmax, trv_v0, dyn = design
    v, trv0, e_post = planned
    Afd, Bfd, Am, Bm, E0, E1 = dyn
    ne_m, nx, nf, iu, ip = layout[0], layout[1], layout[2], layout[3], layout[4]
    n, nw, nv = state.shape[0], W.shape[1], v.shape[1]
    off = ne_m + (2 if nw > 0 else 0)  # the filters' first column
    xf = np.empty(nf)
    for b in range(n):
        f = v[b, 0]
        if has_residual:
            f = min(max(f + residual[b] * fmax, -fmax), fmax)
        pred = trv0[b, 0]
        for i in range(nv):
            pred += trv_v0[i] * v[b, i]
        for j in range(nf):
            s = Bfd[j] * f
            for i in range(nx):
                s += Afd[j, i] * e_post[b, i]
            for i in range(nf):
                s += Afd[j, nx + i] * state[b, off + i]
            xf[j] = s
        for j in range(nf):
            state[b, off + j] = xf[j]
        for j in range(ne_m):
            s = Bm[j] * f + _dot(Am, j, e_post[b])
            if nw > 0:
                s += E0[j, 0] * W[b, 0] + E0[j, 1] * W[b, 1] + E1[j, 0] * W[b, 2] + E1[j, 1] * W[b, 3]
            state[b, j] = s
        if nw > 0:
            state[b, ne_m] = W[b, 0]
            state[b, ne_m + 1] = W[b, 1]
        state[b, iu] = f
        state[b, ip] = pred
        action[b] = f / fmax


__all__ = ["plan_rows", "finish_rows"]
