"""The coupled vehicle-seat-occupant plant as data, and its linearisation.

* :func:`pack_member`: the compiled parameter row (``kernel.NP``) of one
  human, seat and vehicle: the one place where the three dataclasses become the
  kernel's layout (the simulator, the environments and the linear model all use it).
* :func:`fastest_rate`: the largest eigenvalue magnitude a fixed-step
  integrator must keep stable for one member (the step-size rule).
* :func:`linear_model`: the linearised coupled model about the static
  equilibrium (finite differences of the compiled equations with the linear
  human, no end-stops), the model of the LQ controllers.
* :func:`zoh`: zero-order-hold discretisation of a continuous state space.

Everything is SI; states follow the table in :mod:`ridegym.kernel`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from dataclasses import fields as dataclass_fields
from typing import Any

import numpy as np

from . import comfort, kernel, threads
from . import human as human_mod
from . import seat as seat_mod
from . import vehicle as vehicle_mod
from .human import HumanParams
from .seat import SeatParams
from .vehicle import VehicleParams

COUPLINGS = ("full", "partial")


def pack_member(human: HumanParams, seat: SeatParams, vehicle: VehicleParams, seat_kind: str = "rigid",
                coupling: str = "full") -> np.ndarray:
    """The compiled parameter row (NP,) of one coupled model.

    In full coupling the occupant (and a suspended seat's frame) ride on the
    body, so they load the tyres statically; in partial coupling they do not.
    Speed and road start (``P_SPEED``, ``P_XSTART``) are left at 0 for the caller.
    """
    p = human_mod.pack(human)
    seat_mod.pack(seat, p)
    carried = 0.0
    if coupling == "full":
        carried = human.mass + (seat.mass if seat_kind != "rigid" else 0.0)
    vehicle_mod.pack(vehicle, p, carried, human.gravity)
    return p


def fastest_rate(human: HumanParams, seat: SeatParams, seat_kind: str,
                 vehicle: VehicleParams | None = None, coupling: str = "full", row: np.ndarray | None = None) -> float:
    """Largest |eigenvalue| (1/s) that the fixed-step integrator must keep stable.

    The coupled model's own modes, with the seat's end-stops engaged and free (the eigenvalues of
    :func:`coupled_jacobians`): the coupled seat-thigh mode of a stiff thigh damper and the body of a
    feather-weight vehicle are modes of the whole plant, not of any one part, and a rule built from the
    parts alone missed them (a c2 of 2.2e4 N s/m then ran, unstable, to a finite ride index of 7e4 m/s^2).
    The parts' own bounds are kept beside it as a floor: the human's linearised spectrum holds a stiff,
    overdamped head-neck mode (about -2.8e3 1/s for the nominal human: classic RK4 at exactly 1 ms sits on
    its stability limit); a suspended seat adds its frame's rates (springs, end-stops, dampers, actuator
    lag); the vehicle its wheel-hop rates. ``row``: the member's packed row if the caller has it
    (:func:`pack_member`); ``vehicle=None``: the default vehicle.
    """
    v = vehicle or VehicleParams()
    parts = _rates(human, seat, seat_kind, v, include_human=False)
    if row is None:
        row = pack_member(human, seat, v, seat_kind, coupling)
    lam = 0.0
    for A in coupled_jacobians(row, seat, seat_kind, coupling):
        if not np.all(np.isfinite(A)):
            return math.inf
        try:
            lam = max(lam, float(np.max(np.abs(np.linalg.eigvals(A)))))
        except np.linalg.LinAlgError:
            return math.inf
    lam = lam if math.isfinite(lam) else math.inf
    return max(lam, *parts.values())


EXP_MODE_MIN_HL = 1.0
"""A real mode with |lambda| dt above this (dt the output step) is one of the integrator's exponential modes
(:func:`integration_rate`), at most ``kernel.MAX_EXP_MODES`` of them, the fastest first."""


def integration_rate(human: HumanParams, seat: SeatParams, seat_kind: str, vehicle: VehicleParams | None,
                     coupling: str, row: np.ndarray, dt_s: float) -> float:
    """Choose the integrator's exponential modes of ``row`` (written into its ``kernel.P_NEXP`` block) and return
    the fastest rate (1/s) that its explicit part must then keep stable: the step-size rule.

    The step (``kernel._advance_member``) takes the fast, real modes of the coupled plant's linearisation at
    equilibrium exactly (the overdamped head-neck mode, about -2.8e3 1/s for the nominal human, the coupled
    seat-thigh mode of a stiff thigh damper, a fast actuator lag) and the rest, the nonlinearity included, by
    RK4's stages. What is left to keep stable is the spectrum of A - L for every state matrix of
    :func:`coupled_jacobians` (end-stops free and engaged, the lowest and the highest damping of a
    semi-active seat), L the exponential modes taken from the first; the parts' own rates (seat, vehicle) stay
    as a floor, as in :func:`fastest_rate` (not the actuator's: its lag is real and linear, an exponential mode
    when fast).
    """
    from scipy.linalg import eig

    v = vehicle or VehicleParams()
    mats = coupled_jacobians(row, seat, seat_kind, coupling, both_dampings=True)
    row[kernel.P_NEXP] = 0.0
    if not all(np.all(np.isfinite(A)) for A in mats):
        return math.inf
    try:
        lam, wl, vr = eig(mats[0], left=True, right=True)
    except (np.linalg.LinAlgError, ValueError):
        return math.inf
    y_eq = np.zeros(kernel.NY)
    y_eq[5:10] = row[kernel.P_Q0:kernel.P_Q0 + 5]
    L = np.zeros((kernel.NY, kernel.NY))
    fast = [i for i in np.argsort(-np.abs(lam))
            if abs(lam[i].imag) <= 1e-9 * abs(lam[i]) and abs(lam[i].real) * dt_s > EXP_MODE_MIN_HL]
    nm = 0
    for i in fast[:kernel.MAX_EXP_MODES]:
        vi, wi = vr[:, i].real.copy(), wl[:, i].real.copy()
        # rounding noise off: a structural zero stays zero (with partial coupling no human mode may move the body)
        vi[np.abs(vi) < 1e-12 * np.abs(vi).max()] = 0.0
        wi[np.abs(wi) < 1e-12 * np.abs(wi).max()] = 0.0
        scale = float(wi @ vi)
        if not abs(scale) > 1e-8 * np.linalg.norm(wi) * np.linalg.norm(vi):  # not a simple, well-posed mode
            continue
        wi = wi / scale
        base = kernel.P_EXP + nm * kernel.EXP_BLOCK
        row[base] = lam[i].real
        row[base + 1] = wi @ y_eq
        row[base + 2:base + 2 + kernel.NY] = vi
        row[base + 2 + kernel.NY:base + 2 + 2 * kernel.NY] = wi
        L += lam[i].real * np.outer(vi, wi)
        nm += 1
    row[kernel.P_NEXP] = nm
    rate = 0.0
    for A in mats:
        try:
            rate = max(rate, float(np.max(np.abs(np.linalg.eigvals(A - L)))))
        except np.linalg.LinAlgError:
            return math.inf
    parts = _rates(human, seat, seat_kind, v, include_human=False)
    parts.pop("actuator", None)  # a real, linear lag: an exponential mode when fast (the coupled spectrum has it)
    return max(rate if math.isfinite(rate) else math.inf, *parts.values())


def coupled_jacobians(row: np.ndarray, seat: SeatParams, seat_kind: str, coupling: str = "full",
                      both_dampings: bool = False) -> list[np.ndarray]:
    """The coupled model's state matrices (NY, NY) about its equilibrium (``kernel.state_jacobian``): with the
    seat's end-stops free and, for a suspended seat, engaged (their spring and damper added to the seat's),
    each at the seat's highest damping (``c_max`` for a semi-active seat); ``both_dampings``: a semi-active
    seat's free state matrix at its lowest damping ``c_min`` too (last)."""
    threads.announce_compile(kernel.advance_serial)  # the first compiled call of a process may be this one
    full = int(coupling == "full")
    if seat_kind == "rigid":
        A = np.zeros((kernel.NY, kernel.NY))
        kernel.state_jacobian(row, 0.0, kernel.SEAT_RIGID, full, A)
        return [A]
    c = max(seat.damping, seat.c_max) if seat_kind == "semiactive" else seat.damping
    free, contact = np.zeros((kernel.NY, kernel.NY)), np.zeros((kernel.NY, kernel.NY))
    kernel.state_jacobian(row, c, kernel.SEAT_SUSPENDED, full, free)
    engaged = row.copy()
    engaged[kernel.P_KS] += engaged[kernel.P_KES]
    kernel.state_jacobian(engaged, c + row[kernel.P_CES], kernel.SEAT_SUSPENDED, full, contact)
    out = [free, contact]
    if both_dampings and seat_kind == "semiactive":
        low = np.zeros((kernel.NY, kernel.NY))
        kernel.state_jacobian(row, min(seat.damping, seat.c_min), kernel.SEAT_SUSPENDED, full, low)
        out.append(low)
    return out


def _rates(human: HumanParams, seat: SeatParams, seat_kind: str, vehicle: VehicleParams,
           include_human: bool = True) -> dict[str, float]:
    """The fastest rates (1/s) of the plant's parts: ``human`` (unless not ``include_human``), ``seat``,
    ``actuator``, ``vehicle``."""
    out = {}
    if include_human:
        try:
            lin = human_mod.linearise(human)
            A = np.block([[np.zeros((5, 5)), np.eye(5)],
                          [-np.linalg.solve(lin.M, lin.K), -np.linalg.solve(lin.M, lin.C)]])
            lam = float(np.max(np.abs(np.linalg.eigvals(A))))
        except np.linalg.LinAlgError:
            lam = math.inf
        out["human"] = lam if math.isfinite(lam) else math.inf
    if seat_kind != "rigid":
        k = seat.stiffness + seat.endstop_k + human.k1 + human.k2
        c = max(seat.damping, seat.c_max) + seat.endstop_c + human.c1 + human.c2
        out["seat"] = max(math.sqrt(k / seat.mass), c / seat.mass)
        out["actuator"] = 1.0 / seat.actuator_tau
    v = vehicle
    if v.rigid_axles:  # body and axles on the tyres
        M, C, K = vehicle_mod.matrices(v)
        out["vehicle"] = float(np.max(np.abs(np.linalg.eigvals(np.block([
            [np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])))))
    else:
        out["vehicle"] = max(math.sqrt((v.tyre_front + v.k_front) / v.unsprung_front),
                             math.sqrt((v.tyre_rear + v.k_rear) / v.unsprung_rear),
                             (v.c_front + v.tyre_damping_front) / v.unsprung_front,
                             (v.c_rear + v.tyre_damping_rear) / v.unsprung_rear)
    return out


def stiffness_culprit(human: HumanParams, seat: SeatParams, seat_kind: str, vehicle: VehicleParams,
                      coupling: str = "full", dt_s: float | None = None) -> str:
    """The parameter that makes a member stiff: ``"c1=8.9e+11 (default 890)"``, for error messages.

    Each field that differs from its default is put back to the default in turn; the one whose
    reset lowers the fastest rate most is named (or the part of the plant, if no single field). The rate is
    the step-size rule's (:func:`integration_rate` at ``dt_s``), or the plant's fastest mode with no ``dt_s``.
    """
    def rate_of(h: HumanParams, s: SeatParams, v: VehicleParams) -> float:
        if dt_s is None:
            return fastest_rate(h, s, seat_kind, v, coupling)
        return integration_rate(h, s, seat_kind, v, coupling, pack_member(h, s, v, seat_kind, coupling), dt_s)

    base = rate_of(human, seat, vehicle)
    best, name = base, None
    for obj, prefix in ((human, ""), (seat, "seat."), (vehicle, "vehicle.")):
        default = type(obj)()
        for f in dataclass_fields(obj):
            value, ref = getattr(obj, f.name), getattr(default, f.name)
            if value == ref or not isinstance(value, (int, float)):
                continue
            trial: dict[str, Any] = {"human": human, "seat": seat, "vehicle": vehicle}
            key = "human" if prefix == "" else prefix[:-1]
            try:
                trial[key] = replace(obj, **{f.name: ref})
                rate = rate_of(trial["human"], trial["seat"], trial["vehicle"])
            except ValueError:
                continue
            if rate < best:
                best, name = rate, f"{prefix}{f.name}={value:.3g} (default {ref:.3g})"
    if name is None:  # no single field: name the stiff part and what differs from its defaults there
        rates = _rates(human, seat, seat_kind, vehicle)
        part = max(rates, key=lambda k: rates[k])
        parts: dict[str, tuple[Any, str]] = {"human": (human, ""), "seat": (seat, "seat."),
                                             "actuator": (seat, "seat."), "vehicle": (vehicle, "vehicle.")}
        obj, prefix = parts[part]
        default = type(obj)()
        changed = [f"{prefix}{f.name}={getattr(obj, f.name):.3g}" for f in dataclass_fields(obj)
                   if isinstance(getattr(obj, f.name), (int, float)) and getattr(obj, f.name) != getattr(default, f.name)]
        name = f"the {part}'s parameters" + (f" ({', '.join(changed[:6])} differ from the defaults)" if changed else "")
    return name


@dataclass
class LinearModel:
    """Linearised coupled model about the static equilibrium (deviation coordinates).

    ``x' = A x + Bu u + Bw w + Bwd w'``, ``w = (front, rear road height)`` (m) under the
    tyres and ``w'`` its rate (m/s; it enters through the tyre damping), ``u`` the
    actuator force command (N); accelerations at the five comfort points
    ``a = Ca x + Da u``; sensors ``y = Cy x + Dy u + Dw w + Dwd w'`` (seat acc, floor
    acc, travel, travel rate: the environment's first four observations; ``Dw``,
    ``Dwd`` are zero unless the tyres act on the body directly, ``rigid_axles``).
    ``x0`` is the equilibrium state (the human's reference angles).
    """

    A: np.ndarray
    Bu: np.ndarray
    Bw: np.ndarray
    Ca: np.ndarray
    Da: np.ndarray
    Cy: np.ndarray
    Dy: np.ndarray
    x0: np.ndarray
    Bwd: np.ndarray
    Dw: np.ndarray
    Dwd: np.ndarray


def linear_model(human: HumanParams, seat: SeatParams, vehicle: VehicleParams, seat_kind: str = "active",
                 coupling: str = "full", damping: float | None = None) -> LinearModel:
    """Finite-difference linearisation of the compiled equations (linear human, no end-stops).

    ``damping``: the seat damper (N s/m; default ``seat.damping``). Central
    differences of ``kernel.rhs`` about the equilibrium: exact for the model
    with the linear human, whose equations are linear away from the end-stops.
    """
    p = pack_member(human, seat, vehicle, seat_kind, coupling)
    x0 = np.zeros(kernel.NY)
    x0[5:10] = p[kernel.P_Q0:kernel.P_Q0 + 5]
    road = np.zeros((1, 4))
    floor = np.zeros((1, 4, 3))
    aux = np.zeros(kernel.NAUX)
    cs = float(seat.damping if damping is None else damping)
    seat_flag = kernel.SEAT_RIGID if seat_kind == "rigid" else kernel.SEAT_SUSPENDED
    full = int(coupling == "full")

    def outputs(x: np.ndarray, u: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        dy = np.empty(kernel.NY)
        kernel.rhs(0.0, 0, x, dy, p, (road, 0, -1e3, 1.0, floor, 0), u, cs,
                   (seat_flag, kernel.HUMAN_LINEAR, full, kernel.EXCITE_VEHICLE), aux)
        acc = np.empty(5)
        kernel.measurement_accelerations(x, dy, p, True, acc)
        xi = p[kernel.P_XI]
        zf, zfd = x[0] + xi * x[1], x[10] + xi * x[11]
        zfdd = dy[10] + xi * dy[11]
        seat_acc = dy[14] if seat_kind != "rigid" else zfdd
        return dy, acc, np.array([seat_acc, zfdd, x[4] - zf, x[14] - zfd])

    n = kernel.NY
    A, Ca, Cy = np.zeros((n, n)), np.zeros((5, n)), np.zeros((4, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = 1e-6
        d1, a1, s1 = outputs(x0 + e, 0.0)
        d0, a0, s0 = outputs(x0 - e, 0.0)
        A[:, j] = (d1 - d0) / 2e-6
        Ca[:, j] = (a1 - a0) / 2e-6
        Cy[:, j] = (s1 - s0) / 2e-6
    d1, a1, s1 = outputs(x0, 1.0)
    d0, a0, s0 = outputs(x0, -1.0)
    Bu, Da, Dy = (d1 - d0) / 2, (a1 - a0) / 2, (s1 - s0) / 2
    # the road acts through the tyre forces: k_t w + c_t w' on the wheel, or on the body at the axle
    Bw, Bwd = np.zeros((n, 2)), np.zeros((n, 2))
    if vehicle.rigid_axles:
        lever = np.array([[1.0, 1.0], [vehicle.cg_to_front, -vehicle.cg_to_rear]])  # (Fz, My) per tyre force
        Minv = np.array([[p[kernel.P_RI11], p[kernel.P_RI12]], [p[kernel.P_RI12], p[kernel.P_RI22]]])
        G = Minv @ lever
        Bw[10:12] = G * np.array([p[kernel.P_KTF], p[kernel.P_KTR]])
        Bwd[10:12] = G * np.array([p[kernel.P_CTF], p[kernel.P_CTR]])
        for j in (2, 3, 12, 13):  # no wheel states
            A[j, :] = 0.0
            A[j, j] = -1.0
    else:
        Bw[12, 0], Bw[13, 1] = p[kernel.P_KTF] / p[kernel.P_MUF], p[kernel.P_KTR] / p[kernel.P_MUR]
        Bwd[12, 0], Bwd[13, 1] = p[kernel.P_CTF] / p[kernel.P_MUF], p[kernel.P_CTR] / p[kernel.P_MUR]
    Dw, Dwd = np.zeros((4, 2)), np.zeros((4, 2))  # the floor-acceleration sensor's feedthrough
    Dw[1] = Bw[10] + p[kernel.P_XI] * Bw[11]
    Dwd[1] = Bwd[10] + p[kernel.P_XI] * Bwd[11]
    if seat_kind == "rigid":  # the seat frame states do not exist; the seat acceleration is the floor's
        Dw[0], Dwd[0] = Dw[1], Dwd[1]
        for j in (4, 14, 20):
            A[j, :] = 0.0
            A[j, j] = -1.0
    return LinearModel(A, Bu[:, None], Bw, Ca, Da[:, None], Cy, Dy[:, None], x0, Bwd, Dw, Dwd)


@dataclass
class WeightedModel:
    """The linear model with the BS 6841 weighting filters in series (the design model of the LQ seats and
    of the clairvoyant bound): ``X = (x, filter states)``, ``X' = A X + B u + E (w, w')``, and the five
    weighted accelerations times their axis factors ``z = Cz X + Dz u`` (so that the rss ride index is
    the r.m.s. of ||z||). ``nx``: the plant's states (the first ``nx`` of X)."""

    A: np.ndarray
    B: np.ndarray
    E: np.ndarray
    Cz: np.ndarray
    Dz: np.ndarray
    nx: int


def weighted_model(m: LinearModel, band_limit: bool = False) -> WeightedModel:
    """``m`` with the weightings of :func:`ridegym.comfort.weighting_state_space` (the 100 Hz band limit left out
    unless ``band_limit``: controller designs leave it out, the clairvoyant bound keeps it to match the
    simulator's weighted outputs sample by sample)."""
    Af, Bf, Cf, Df = comfort.weighting_state_space(exclude_lowpass=not band_limit)
    nx, nf = m.A.shape[0], Af.shape[0]
    A = np.block([[m.A, np.zeros((nx, nf))], [Bf @ m.Ca, Af]])  # plant, then filters driven by Ca x + Da u
    B = np.vstack([m.Bu, Bf @ m.Da])
    E = np.vstack([np.hstack([m.Bw, m.Bwd]), np.zeros((nf, 4))])
    return WeightedModel(A, B, E, np.hstack([Df @ m.Ca, Cf]), Df @ m.Da, nx)


def zoh(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold discretisation of ``x' = A x + B u`` at period ``dt`` (s): (Ad, Bd)."""
    from scipy.linalg import expm

    n, m = A.shape[0], B.shape[1]
    M = np.zeros((n + m, n + m))
    M[:n, :n] = A
    M[:n, n:] = B
    E = expm(M * dt)
    return E[:n, :n], E[:n, n:]


__all__ = ["COUPLINGS", "pack_member", "fastest_rate", "EXP_MODE_MIN_HL", "integration_rate",
           "coupled_jacobians", "stiffness_culprit", "LinearModel", "linear_model", "WeightedModel",
           "weighted_model", "zoh"]
