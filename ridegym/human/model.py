"""The nonlinear five-degree-of-freedom seated human (Bae & Kang 2018; seed paper section 2.1).

Generalised coordinates ``q = (x_h, z_h, theta1, theta2, theta3)``: hip joint
fore-aft (forward +) and vertical (up +) displacement in m, and the absolute
angles of thigh, trunk and head from the horizontal in rad (a point at distance
``s`` along segment i from its proximal joint is at ``joint + s (cos, sin)``).
Thigh and head hang off the hip and the top of the trunk.

Contacts (only the normal deflection of each spring counts, seed Fig. 2):

* ``k1, c1`` and ``k2, c2`` act vertically between the underside of the thigh
  at ``l1`` and ``l2`` from the hip and the seat pan;
* ``k3, c3`` and ``k4, c4`` act normal to the backrest at ``l3`` and ``l4``
  along the trunk's back; the backrest is part of the seat frame and moves with it;
* ``kT1, cT1`` (hip) and ``kT2, cT2`` (neck) are torsional.

Reference posture and static equilibrium
----------------------------------------
The paper tabulates neither its initial angles nor the spring preloads. We
choose a seated driver in a large sedan (SAE J826-style angles, documented
in docs/ARCHITECTURE.md): thigh 12 deg above the horizontal (cushion angle),
trunk reclined 22 deg from the vertical (``theta2 = 112 deg``) against a
backrest of the same inclination, head 5 deg behind the vertical
(``theta3 = 95 deg``). That posture is made an exact static equilibrium under
gravity: the spring forces carrying the body are those of a linear-elastic,
statically indeterminate support loaded by gravity (minimum complementary
energy, Menabrea), i.e. ``F = kappa B u`` with ``K_s u = Q_g``, and the spring
offsets and torsional rest angles are then set so that those forces act at the
reference posture. The pan springs carry the whole weight; with a frictionless
cushion (the paper's model) the backrest can carry no net normal force, only a
couple. Preloads are recomputed for every parameter set, so a randomised human
still sits in the same posture.

Units: SI inside. ``HumanParams.from_appendix_a()`` converts the paper's
Appendix A table (mm, kN/m, kN m/rad, kN s/m, kN m s/rad) once, here.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace

import numpy as np
from numpy.typing import ArrayLike

from .. import kernel
from ..checks import check_fields

GRAVITY = 9.80665  # m/s^2, standard gravity

STIFFNESS_DAMPING = ("k1", "k2", "k3", "k4", "kT1", "kT2", "c1", "c2", "c3", "c4", "cT1", "cT2")
"""Names of the human's stiffness and damping parameters (domain randomisation, UQ).

Twelve independent values: four translational springs and dampers, two torsional
springs and dampers. Appendix A gives pairs equal values (k1 = k2, k3 = k4,
c1 = c2, c3 = c4); here each is its own parameter. (The project's issues speak of
"16" such values but list these 12 names.)"""


PHYSICAL_RANGE = {
    **{n: 500.0 for n in ("m1", "m2", "m3")}, **{n: 50.0 for n in ("J1", "J2", "J3")},
    **{n: 3.0 for n in ("L_th", "L_tr", "L_h", "l1", "l2", "l3", "l4", "T_th", "T_tr")},
    **{n: 1e9 for n in ("k1", "k2", "k3", "k4")}, **{n: 1e8 for n in ("kT1", "kT2")},
    **{n: 1e7 for n in ("c1", "c2", "c3", "c4")}, **{n: 1e6 for n in ("cT1", "cT2")},
    **{n: 2 * math.pi for n in ("theta1_ref", "theta2_ref", "theta3_ref", "backrest_angle")}, "gravity": 100.0,
}
"""The largest physically meaningful value of each field (SI): about 1e4 x the seed's stiffness and damping,
10 x a heavy adult's segments. Beyond these the model is no longer a person (a 1e30 N s/m damper made the
apparent mass 3.6e22 kg); values outside are refused."""


@dataclass(frozen=True)
class HumanParams:
    """Parameters of the 5-DOF seated human, SI units (seed Appendix A defaults).

    Masses in kg, inertias in kg m^2 (about each segment's centre of mass),
    lengths in m, translational stiffness N/m, torsional N m/rad,
    translational damping N s/m, torsional N m s/rad, angles in rad.
    """

    m1: float = 10.49  # thigh mass
    m2: float = 33.98  # trunk mass
    m3: float = 6.67  # head mass
    J1: float = 0.23
    J2: float = 2.05
    J3: float = 0.03
    L_th: float = 0.5717  # thigh length
    L_tr: float = 0.5986  # trunk length (hip to neck)
    L_h: float = 0.2171  # head length
    l1: float = 0.0880  # thigh spring 1 along the thigh from the hip
    l2: float = 0.4598  # thigh spring 2
    l3: float = 0.1000  # backrest spring 3 along the trunk from the hip
    l4: float = 0.4789  # backrest spring 4
    T_th: float = 0.1562  # thigh thickness
    T_tr: float = 0.2240  # trunk thickness
    k1: float = 66.60e3
    k2: float = 66.60e3
    k3: float = 95.54e3
    k4: float = 95.54e3
    kT1: float = 1.42e3  # hip
    kT2: float = 1.12e3  # neck
    c1: float = 0.89e3
    c2: float = 0.89e3
    c3: float = 0.94e3
    c4: float = 0.94e3
    cT1: float = 0.30e3
    cT2: float = 0.20e3
    theta1_ref: float = math.radians(12.0)  # thigh angle of the reference posture
    theta2_ref: float = math.radians(112.0)  # trunk angle
    theta3_ref: float = math.radians(95.0)  # head angle
    backrest_angle: float | None = None  # backrest inclination; None: theta2_ref
    gravity: float = GRAVITY

    @classmethod
    def from_appendix_a(cls, **overrides: float) -> HumanParams:
        """Appendix A of the seed paper, converted from its mm / kN units to SI."""
        mm, kN = 1e-3, 1e3
        table = dict(
            m1=10.49, m2=33.98, m3=6.67, J1=0.23, J2=2.05, J3=0.03,
            L_tr=598.60 * mm, L_th=571.70 * mm, L_h=217.10 * mm, l1=88.00 * mm,
            l2=459.80 * mm, l3=100.00 * mm, l4=478.90 * mm, T_th=156.20 * mm,
            T_tr=224.00 * mm, k1=66.60 * kN, k2=66.60 * kN, k3=95.54 * kN, k4=95.54 * kN,
            kT1=1.42 * kN, kT2=1.12 * kN, c1=0.89 * kN, c2=0.89 * kN, c3=0.94 * kN,
            c4=0.94 * kN, cT1=0.30 * kN, cT2=0.20 * kN,
        )
        return replace(cls(**table), **overrides)

    def __post_init__(self) -> None:
        check_fields(self, "human",
                     positive=("m1", "m2", "m3", "J1", "J2", "J3", "L_th", "L_tr", "L_h", "gravity"),
                     signed=("theta1_ref", "theta2_ref", "theta3_ref", "backrest_angle"), upper=PHYSICAL_RANGE)

    @property
    def mass(self) -> float:
        """Total modelled mass (kg)."""
        return self.m1 + self.m2 + self.m3

    @property
    def q_ref(self) -> np.ndarray:
        """Reference posture (x_h, z_h, theta1, theta2, theta3)."""
        return np.array([0.0, 0.0, self.theta1_ref, self.theta2_ref, self.theta3_ref])


def _raw_vector(h: HumanParams) -> np.ndarray:
    p = np.zeros(kernel.NP)
    for i, name in enumerate(("m1", "m2", "m3", "J1", "J2", "J3", "L_th", "L_tr", "L_h", "l1", "l2",
                              "l3", "l4", "T_th", "T_tr", "k1", "k2", "k3", "k4", "kT1", "kT2",
                              "c1", "c2", "c3", "c4", "cT1", "cT2")):
        p[i] = getattr(h, name)
    p[kernel.P_BETA] = h.theta2_ref if h.backrest_angle is None else h.backrest_angle
    p[kernel.P_SINB] = math.sin(p[kernel.P_BETA])
    p[kernel.P_COSB] = math.cos(p[kernel.P_BETA])
    p[kernel.P_G] = h.gravity
    p[kernel.P_Q0:kernel.P_Q0 + 5] = h.q_ref
    p[kernel.P_LB] = 0.5 * (h.l3 + h.l4)
    a1, a2, a3 = 0.5 * h.m1 * h.L_th, (0.5 * h.m2 + h.m3) * h.L_tr, 0.5 * h.m3 * h.L_h
    p[kernel.P_A1], p[kernel.P_A2], p[kernel.P_A3] = a1, a2, a3
    p[kernel.P_A23] = 0.5 * h.m3 * h.L_tr * h.L_h
    p[kernel.P_MT] = h.mass
    p[kernel.P_INVMT] = 1.0 / h.mass
    # Schur complement of the (x, z) block of M: constant diagonal
    p[kernel.P_S11] = h.J1 + 0.25 * h.m1 * h.L_th ** 2 - a1 * a1 / h.mass
    p[kernel.P_S22] = h.J2 + 0.25 * h.m2 * h.L_tr ** 2 + h.m3 * h.L_tr ** 2 - a2 * a2 / h.mass
    p[kernel.P_S33] = h.J3 + 0.25 * h.m3 * h.L_h ** 2 - a3 * a3 / h.mass
    p[kernel.P_INVS11] = 1.0 / p[kernel.P_S11]
    return p


def _jacobians(q: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    geo = np.empty(4)
    jac = np.empty((4, 5))
    kernel.spring_kinematics(q, p, geo, jac)
    return geo, jac


_TORSION_JAC = np.array([[0.0, 0.0, -1.0, 1.0, 0.0], [0.0, 0.0, 0.0, -1.0, 1.0]])


def _gravity_force(q: np.ndarray, h: HumanParams) -> np.ndarray:
    """Generalised gravity force -dV_g/dq."""
    g = h.gravity
    return -g * np.array([0.0, h.mass, 0.5 * h.m1 * h.L_th * math.cos(q[2]),
                          (0.5 * h.m2 + h.m3) * h.L_tr * math.cos(q[3]),
                          0.5 * h.m3 * h.L_h * math.cos(q[4])])


def static_forces(h: HumanParams) -> np.ndarray:
    """Spring forces at the reference posture: 4 translational (N, tension +), 2 torques (N m).

    Linear-elastic statics of the indeterminate support (see the module docstring).
    """
    p = _raw_vector(h)
    q0 = h.q_ref
    _, jac = _jacobians(q0, p)
    J = np.vstack([jac, _TORSION_JAC])  # (6, 5)
    kappa = np.array([h.k1, h.k2, h.k3, h.k4, h.kT1, h.kT2])
    if np.any(kappa <= 0):
        raise ValueError("static equilibrium needs every stiffness k1..k4, kT1, kT2 > 0, got "
                         + ", ".join(f"{n}={v:g}" for n, v in zip(STIFFNESS_DAMPING[:6], kappa)))
    Ks = J.T @ (kappa[:, None] * J)
    try:
        u = np.linalg.solve(Ks, _gravity_force(q0, h))
    except np.linalg.LinAlgError:
        u = None
    if u is None or not np.all(np.isfinite(u)) or np.linalg.cond(Ks) > 1e14:
        raise ValueError(f"the posture theta1_ref={h.theta1_ref:.4g}, theta2_ref={h.theta2_ref:.4g}, "
                         f"theta3_ref={h.theta3_ref:.4g} rad (backrest {h.backrest_angle}) has no static "
                         f"equilibrium on the springs (their stiffness matrix is singular there); the "
                         f"reference posture is thigh 12, trunk 112, head 95 deg from the horizontal")
    return kappa * (J @ u)


@dataclass(frozen=True)
class Linearised:
    """Linearised human about the reference posture on a rigid seat.

    ``M dq'' + C dq' + K dq + Kb b + Cb b' = 0`` with ``b = (x_b, z_b)`` the
    seat displacement; K includes the geometric stiffness of the preloads
    and of gravity (second-order Taylor expansion of V).
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    Kb: np.ndarray
    Cb: np.ndarray
    jac: np.ndarray  # (4, 5) spring Jacobians at q0
    forces: np.ndarray  # (6,) static spring forces (N) and torques (N m), tension +
    E: np.ndarray  # (4, 2) d delta_i / d (x_b, z_b): how the seat's motion deflects each spring


def mass_matrix(q: np.ndarray, h: HumanParams) -> np.ndarray:
    """Mass matrix M(q) of Lagrange's equations (seed Eq. 2, Appendix B S_ij)."""
    a1 = 0.5 * h.m1 * h.L_th
    a2 = (0.5 * h.m2 + h.m3) * h.L_tr
    a3 = 0.5 * h.m3 * h.L_h
    M = np.zeros((5, 5))
    M[0, 0] = M[1, 1] = h.mass
    M[0, 2], M[1, 2] = -a1 * math.sin(q[2]), a1 * math.cos(q[2])
    M[0, 3], M[1, 3] = -a2 * math.sin(q[3]), a2 * math.cos(q[3])
    M[0, 4], M[1, 4] = -a3 * math.sin(q[4]), a3 * math.cos(q[4])
    M[2, 2] = h.J1 + 0.25 * h.m1 * h.L_th ** 2
    M[3, 3] = h.J2 + 0.25 * h.m2 * h.L_tr ** 2 + h.m3 * h.L_tr ** 2
    M[4, 4] = h.J3 + 0.25 * h.m3 * h.L_h ** 2
    M[3, 4] = 0.5 * h.m3 * h.L_tr * h.L_h * math.cos(q[4] - q[3])
    return np.triu(M) + np.triu(M, 1).T


def linearise(h: HumanParams) -> Linearised:
    """Taylor expansion of the equations of motion about the reference posture (seed 3.2)."""
    p = _raw_vector(h)
    q0 = h.q_ref
    _, jac = _jacobians(q0, p)
    F = static_forces(h)
    k = np.array([h.k1, h.k2, h.k3, h.k4])
    c = np.array([h.c1, h.c2, h.c3, h.c4])
    K = jac.T @ (k[:, None] * jac) + _TORSION_JAC.T @ (np.array([h.kT1, h.kT2])[:, None] * _TORSION_JAC)
    C = jac.T @ (c[:, None] * jac) + _TORSION_JAC.T @ (np.array([h.cT1, h.cT2])[:, None] * _TORSION_JAC)
    # geometric stiffness: preloads times the springs' curvature, and gravity's Hessian
    beta = p[kernel.P_BETA]
    th1, th2 = q0[2], q0[3]
    for i, li in enumerate((h.l1, h.l2)):
        K[2, 2] += F[i] * (0.5 * h.T_th * math.cos(th1) - li * math.sin(th1))
    for i, li in zip((2, 3), (h.l3, h.l4)):
        K[3, 3] += F[i] * (li * math.sin(th2 - beta) + 0.5 * h.T_tr * math.cos(th2 - beta))
    g = h.gravity
    K[2, 2] -= g * 0.5 * h.m1 * h.L_th * math.sin(q0[2])
    K[3, 3] -= g * (0.5 * h.m2 + h.m3) * h.L_tr * math.sin(q0[3])
    K[4, 4] -= g * 0.5 * h.m3 * h.L_h * math.sin(q0[4])
    E = np.array([[0.0, -1.0], [0.0, -1.0], [-math.sin(beta), math.cos(beta)],
                  [-math.sin(beta), math.cos(beta)]])  # d delta_i / d (x_b, z_b)
    Kb = jac.T @ (k[:, None] * E)
    Cb = jac.T @ (c[:, None] * E)
    return Linearised(M=mass_matrix(q0, h), C=C, K=K, Kb=Kb, Cb=Cb, jac=jac, forces=F, E=E)


def pack(h: HumanParams, p: np.ndarray | None = None) -> np.ndarray:
    """Write the human's part of the compiled parameter vector ``p`` (length ``NP``) and return it.

    ``p=None``: a new vector (zeros outside the human's slots). Like
    :func:`ridegym.seat.pack` and :func:`ridegym.vehicle.pack`.
    """
    v = _raw_vector(h)
    _pack_posture(h, v)
    if p is None:
        return v
    for sl in kernel.HUMAN_SLOTS:
        p[sl] = v[sl]
    return p


def _pack_posture(h: HumanParams, p: np.ndarray) -> None:
    """Spring offsets, rest angles and the linearised matrices about the reference posture."""
    q0 = h.q_ref
    geo, _ = _jacobians(q0, p)
    lin = linearise(h)
    F = lin.forces
    k = np.array([h.k1, h.k2, h.k3, h.k4])
    p[kernel.P_S1:kernel.P_S1 + 4] = geo - F[:4] / k
    p[kernel.P_PHI1] = q0[3] - q0[2] - F[4] / h.kT1
    p[kernel.P_PHI2] = q0[4] - q0[3] - F[5] / h.kT2
    Minv = np.linalg.inv(lin.M)
    p[kernel.P_AQ:kernel.P_AQ + 25] = (Minv @ lin.K).ravel()
    p[kernel.P_AV:kernel.P_AV + 25] = (Minv @ lin.C).ravel()
    p[kernel.P_AB:kernel.P_AB + 10] = (Minv @ lin.Kb).ravel()
    p[kernel.P_ABD:kernel.P_ABD + 10] = (Minv @ lin.Cb).ravel()
    p[kernel.P_B0:kernel.P_B0 + 20] = lin.jac.ravel()
    p[kernel.P_F0:kernel.P_F0 + 4] = F[:4]


def with_values(h: HumanParams, values: Mapping[str, float]) -> HumanParams:
    """A copy of ``h`` with some fields replaced; unknown names raise ValueError."""
    names = {f.name for f in fields(HumanParams)}
    bad = [n for n in values if n not in names]
    if bad:
        raise ValueError(f"unknown human parameter(s) {bad}; valid: {sorted(names)}")
    return replace(h, **{k: float(v) for k, v in values.items()})


# ------------------------------------------------------------------ analysis
@dataclass(frozen=True)
class Modes:
    """Modes of the linearised human on a rigid seat.

    frequencies_hz: undamped natural frequencies (5,), ascending;
    shapes: (5, 5) mass-normalised mode shapes, column j for mode j, in
    (x_h m, z_h m, theta1 rad, theta2 rad, theta3 rad);
    damped_frequencies_hz and damping_ratios from the damped eigenproblem.
    """

    frequencies_hz: np.ndarray
    shapes: np.ndarray
    damped_frequencies_hz: np.ndarray
    damping_ratios: np.ndarray


def modes(params: HumanParams | Mapping[str, float] | None = None) -> Modes:
    """Natural frequencies (Hz) and mode shapes of the linearised human on a rigid seat."""
    h = _as_params(params)
    lin = linearise(h)
    from scipy.linalg import eig, eigh

    w2, V = eigh(lin.K, lin.M)
    if np.any(w2 <= 0):
        raise ValueError(f"reference posture is not a stable equilibrium (eigenvalues {w2})")
    A = np.block([[np.zeros((5, 5)), np.eye(5)],
                  [-np.linalg.solve(lin.M, lin.K), -np.linalg.solve(lin.M, lin.C)]])
    lam = eig(A, right=False)
    lam = lam[np.imag(lam) > 0]
    order = np.argsort(np.abs(lam))
    lam = lam[order]
    wn = np.abs(lam)
    return Modes(frequencies_hz=np.sqrt(w2) / (2 * np.pi), shapes=V,
                 damped_frequencies_hz=np.imag(lam) / (2 * np.pi), damping_ratios=-np.real(lam) / wn)


def apparent_mass(f_hz: ArrayLike, params: HumanParams | Mapping[str, float] | None = None) -> np.ndarray:
    """Complex vertical apparent mass (kg) of the linearised human on a rigid seat.

    Total vertical force of seat pan and backrest on the body divided by the
    seat's vertical acceleration, for harmonic vertical seat motion. Tends to the
    total mass (51.14 kg by default) at low frequency.
    """
    h = _as_params(params)
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    if np.any(~np.isfinite(f)) or np.any(f <= 0):
        raise ValueError(f"frequencies must be finite and > 0 Hz, got {f_hz!r}")
    lin = linearise(h)
    k = np.array([h.k1, h.k2, h.k3, h.k4])
    c = np.array([h.c1, h.c2, h.c3, h.c4])
    E = lin.E
    b = np.array([0.0, 1.0])  # unit vertical seat displacement
    out = np.empty(f.shape, dtype=complex)
    for n, fn in enumerate(f):
        w = 2 * np.pi * fn
        Z = -w * w * lin.M + 1j * w * lin.C + lin.K
        Qa = np.linalg.solve(Z, -(lin.Kb + 1j * w * lin.Cb) @ b)
        d = lin.jac @ Qa + E @ b  # spring deflections
        fs = (k + 1j * w * c) * d
        fz_on_body = np.sum(fs * E[:, 1])  # force of the seat on the body, vertical
        out[n] = fz_on_body / (-w * w)
    return out if np.ndim(f_hz) else out[0]


def energy(q: np.ndarray, qd: np.ndarray, params: HumanParams | None = None,
           xb: float | np.ndarray = 0.0, zb: float | np.ndarray = 0.0) -> np.ndarray:
    """Mechanical energy T + V (J) of the human for seat displacement (xb, zb).

    ``q``, ``qd``: (..., 5). V holds the springs' strain energy and gravity;
    its zero is arbitrary, so compare energies, not values. An independent
    evaluation of the seed's Eq. 1 (it shares no code with the equations of
    motion), used to check energy conservation.
    """
    h = _as_params(params)
    q = np.asarray(q, float)
    qd = np.asarray(qd, float)
    x, z, t1, t2, t3 = np.moveaxis(q, -1, 0)
    xd, zd, w1, w2, w3 = np.moveaxis(qd, -1, 0)
    # centre-of-mass velocities (seed Eq. 1 positions, differentiated)
    v1x, v1z = xd - 0.5 * h.L_th * np.sin(t1) * w1, zd + 0.5 * h.L_th * np.cos(t1) * w1
    v2x, v2z = xd - 0.5 * h.L_tr * np.sin(t2) * w2, zd + 0.5 * h.L_tr * np.cos(t2) * w2
    v3x = xd - h.L_tr * np.sin(t2) * w2 - 0.5 * h.L_h * np.sin(t3) * w3
    v3z = zd + h.L_tr * np.cos(t2) * w2 + 0.5 * h.L_h * np.cos(t3) * w3
    T = 0.5 * (h.m1 * (v1x ** 2 + v1z ** 2) + h.m2 * (v2x ** 2 + v2z ** 2) + h.m3 * (v3x ** 2 + v3z ** 2)
               + h.J1 * w1 ** 2 + h.J2 * w2 ** 2 + h.J3 * w3 ** 2)
    z1 = z + 0.5 * h.L_th * np.sin(t1)
    z2 = z + 0.5 * h.L_tr * np.sin(t2)
    z3 = z + h.L_tr * np.sin(t2) + 0.5 * h.L_h * np.sin(t3)
    Vg = h.gravity * (h.m1 * z1 + h.m2 * z2 + h.m3 * z3)
    p = pack(h)
    beta = p[kernel.P_BETA]
    sb, cb = math.sin(beta), math.cos(beta)
    d1 = z - 0.5 * h.T_th * np.cos(t1) + h.l1 * np.sin(t1) - zb - p[kernel.P_S1]
    d2 = z - 0.5 * h.T_th * np.cos(t1) + h.l2 * np.sin(t1) - zb - p[kernel.P_S2]
    d3 = ((x - xb) * sb - (z - zb) * cb - h.l3 * np.sin(t2 - beta) - 0.5 * h.T_tr * np.cos(t2 - beta)
          - p[kernel.P_S3])
    d4 = ((x - xb) * sb - (z - zb) * cb - h.l4 * np.sin(t2 - beta) - 0.5 * h.T_tr * np.cos(t2 - beta)
          - p[kernel.P_S4])
    r1 = t2 - t1 - p[kernel.P_PHI1]
    r2 = t3 - t2 - p[kernel.P_PHI2]
    Vs = 0.5 * (h.k1 * d1 ** 2 + h.k2 * d2 ** 2 + h.k3 * d3 ** 2 + h.k4 * d4 ** 2
                + h.kT1 * r1 ** 2 + h.kT2 * r2 ** 2)
    return T + Vs + Vg


def _as_params(params) -> HumanParams:
    if params is None:
        return HumanParams()
    if isinstance(params, HumanParams):
        return params
    return with_values(HumanParams(), params)


__all__ = ["GRAVITY", "STIFFNESS_DAMPING", "PHYSICAL_RANGE", "HumanParams", "static_forces", "Linearised",
           "mass_matrix", "linearise", "pack", "with_values", "Modes", "modes", "apparent_mass", "energy"]
