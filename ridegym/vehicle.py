"""Pitch-plane half-car at constant speed, with presets of real vehicles.

Body heave ``z_c`` (up +) and pitch ``theta_c`` (nose up +) about the sprung
mass CG, front and rear unsprung masses, linear suspension springs and
dampers, point-contact tyres (spring and damper) that can leave the road (the
tyre force cannot pull). The rear wheel sees the front wheel's road delayed by
wheelbase / speed. Coordinates are deviations from the static equilibrium of the
loaded vehicle. A half-car lumps the two corners of an axle: every per-axle value
(unsprung mass, spring, damper, tyre) is twice the corner's, and the body's mass
and pitch inertia are the whole vehicle's.

``rigid_axles=True`` (agricultural tractors): there is no axle suspension; the
wheels move with the body, the tyres act on it directly at the axles and the
unsprung masses are part of the rigid body (``k_*``, ``c_*`` are then unused).

The seat is mounted ``seat_x`` ahead of the CG (negative: behind) and its pan
``seat_height`` above it (negative: below): the floor under the seat moves
vertically by ``z_c + seat_x theta_c`` and fore-aft by ``-seat_height theta_c``
(small angles; the body pitches about its CG in this model, so ``seat_height``
sets how much pitch becomes fore-aft motion at the seat).

Full coupling: the occupant's and seat's forces act back on the body as a
vertical force and a pitch moment (seed Eq. 7, Fig. 6) and their weight is part
of the static load; partial coupling: the vehicle drives the occupant only.

Presets (:func:`preset`, ``VehicleParams.preset(name)``, ``vehicle="sedan"`` in
``simulate``, the environments and the CLI; :data:`PRESETS`). Modes from
:func:`modes` (``ridegym vehicle --preset NAME``), empty vehicle; the literature
band each must land in (docs/FACTS.md section 4; Gillespie, *Fundamentals of
Vehicle Dynamics*; TRL report SR12):

===========  ==============================  ===========================  ======================
preset       what                            modes (Hz, damping ratio)    literature band
===========  ==============================  ===========================  ======================
sedan        large (E-class) sedan, default  bounce 1.14 (0.25), pitch    body 1-1.5 Hz, 0.2-0.4;
                                             1.41 (0.29), wheel hop 12.0  wheel hop 10-15 Hz
                                             and 12.0 (0.31, 0.30)
suv          large SUV: heavier, seat higher bounce 1.23 (0.24), pitch    same
             above the CG                    1.41 (0.24), wheel hop 11.6
                                             and 11.7 (0.33, 0.34)
tractor      agricultural tractor, no axle   bounce 2.58 (0.054), pitch   2-4 Hz, low damping
             suspension, tyres only          2.90 (0.058)
textbook     the set earlier versions used   0.74 (0.10), 1.02 (0.034),   none: kept for comparison
             (see below)                     wheel hop 4.67 rear, 7.04
                                             front (0.13, 0.16)
===========  ==============================  ===========================  ======================

Sources and assumptions, per preset (SI; per axle unless stated):

* ``sedan``: body 1650 kg, pitch inertia 2765 kg m^2, CG 1.40 m behind the front
  axle, wheelbase 3.05 m: the sprung mass and geometry commonly quoted for CarSim's
  E-class sedan (the seed paper's vehicle). Unsprung 45 kg per corner (35-50 kg,
  FACTS s. 4); tyre 230 kN/m per corner (200-260 kN/m) with 150 N s/m of tyre
  damping per corner (assumed, radial tyres). Springs set for ride frequencies
  of 1.10 Hz front, 1.25 Hz rear (rear higher, Olley's flat-ride rule), dampers for
  a damping ratio of 0.3 per axle (design choice inside the real bands). Seat:
  driver's H-point 1.45 m behind the front axle, seat pan 0.43 m above the road
  with the CG at 0.53 m (typical sedan heights; assumed).
* ``suv``: body 2200 kg, pitch inertia 4000 kg m^2, wheelbase 2.90 m, CG 1.40 m
  behind the front axle; unsprung 60 kg and tyre 280 kN/m per corner; ride
  frequencies 1.20 / 1.35 Hz, damping ratio 0.3 (assumed, representative of
  large SUVs). Seat pan 0.15 m above the CG (command seating position: more
  fore-aft motion from pitch than in the sedan).
* ``tractor``: a 4.5 t, 100 kW-class two-wheel-drive tractor (assumed, inside the
  ranges of tractor ride models): body 4100 kg plus front axle 150 kg and rear axle
  and wheels 250 kg, pitch inertia 5400 kg m^2, wheelbase 2.60 m with 60 % of the
  weight on the rear axle; front tyres 220 kN/m and 1.5 kN s/m, rear tyres
  400 kN/m and 2.5 kN s/m per tyre (tyre damping ratio about 0.05). Seat 0.70 m
  ahead of the rear axle, pan 0.55 m above the CG. Operation (:data:`OPERATION`):
  off-road, ISO 8608 classes D-F at 5-15 km/h, seat stroke +-50 mm (off-road seats
  have 75-100 mm of travel).
* ``textbook``: the widely copied half-car of H-infinity suspension papers (body
  1794 kg, pitch inertia 3443 kg m^2, a 1.271 / b 1.713 m, unsprung 87.15 / 140.04
  kg, springs 66824 / 18615 N/m, dampers 1190 / 1000 N s/m, tyre 101115 N/m; seat
  0.18 m behind the CG, 0.25 m above it): its rear wheel hop at 4.6 Hz sits on the
  occupant's 4 Hz resonance; no real car rides like it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from . import kernel
from .checks import check_fields

VEHICLE_RANGE: dict[str, float] = {
    "body_mass": 60e3, "pitch_inertia": 5e5, "cg_to_front": 6.0, "cg_to_rear": 6.0,
    "unsprung_front": 3000.0, "unsprung_rear": 3000.0, "seat_x": 6.0, "seat_height": 3.0,
}
"""The largest physically meaningful magnitude of the vehicle's mass and geometry fields (SI): up to a
loaded three-axle lorry's body (60 t) and a 12 m wheelbase; the seat within 3 m of the CG's height."""

VEHICLE_MINIMUM: dict[str, float] = {"body_mass": 100.0, "unsprung_front": 5.0, "unsprung_rear": 5.0,
                                     "cg_to_front": 0.2, "cg_to_rear": 0.2, "pitch_inertia": 10.0}
"""The smallest: a body that carries its occupant (100 kg), wheels of at least 5 kg, axles 0.2 m from the CG."""


@dataclass(frozen=True)
class VehicleParams:
    """Half-car parameters, SI units, per axle (see the module table for the presets' sources).

    The defaults are the ``sedan`` preset.
    """

    body_mass: float = 1650.0
    pitch_inertia: float = 2765.0
    cg_to_front: float = 1.40
    cg_to_rear: float = 1.65
    unsprung_front: float = 90.0
    unsprung_rear: float = 90.0
    k_front: float = 47000.0
    k_rear: float = 52000.0
    c_front: float = 3700.0
    c_rear: float = 3570.0
    tyre_front: float = 460e3
    tyre_rear: float = 460e3
    tyre_damping_front: float = 300.0
    tyre_damping_rear: float = 300.0
    seat_x: float = -0.05
    seat_height: float = -0.10
    rigid_axles: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.rigid_axles, bool):
            raise ValueError(f"vehicle parameter rigid_axles={self.rigid_axles!r} must be True or False")
        springs = ("k_front", "k_rear", "c_front", "c_rear")
        check_fields(self, "vehicle",
                     positive=tuple(f.name for f in fields(self) if f.name not in (
                         "seat_x", "seat_height", "rigid_axles", "tyre_damping_front", "tyre_damping_rear")
                         and not (self.rigid_axles and f.name in springs)),
                     signed=("seat_x", "seat_height"), upper=VEHICLE_RANGE, lower=VEHICLE_MINIMUM)
        if not -self.cg_to_rear < self.seat_x < self.cg_to_front:
            raise ValueError(f"vehicle seat_x={self.seat_x} must lie between the axles "
                             f"({-self.cg_to_rear}, {self.cg_to_front}) m")

    @property
    def wheelbase(self) -> float:
        return self.cg_to_front + self.cg_to_rear

    @classmethod
    def preset(cls, name: str) -> VehicleParams:
        """A named vehicle: one of :data:`PRESETS` (``"sedan"``, ``"suv"``, ``"tractor"``, ``"textbook"``)."""
        return preset(name)


PRESETS: dict[str, VehicleParams] = {
    "sedan": VehicleParams(),
    "suv": VehicleParams(body_mass=2200.0, pitch_inertia=4000.0, cg_to_front=1.40, cg_to_rear=1.50,
                         unsprung_front=120.0, unsprung_rear=120.0, k_front=73000.0, k_rear=88500.0,
                         c_front=5150.0, c_rear=5400.0, tyre_front=560e3, tyre_rear=560e3,
                         tyre_damping_front=400.0, tyre_damping_rear=400.0, seat_x=-0.05, seat_height=0.15),
    "tractor": VehicleParams(body_mass=4100.0, pitch_inertia=5400.0, cg_to_front=1.56, cg_to_rear=1.04,
                             unsprung_front=150.0, unsprung_rear=250.0, k_front=0.0, k_rear=0.0,
                             c_front=0.0, c_rear=0.0, tyre_front=440e3, tyre_rear=800e3,
                             tyre_damping_front=3000.0, tyre_damping_rear=5000.0, seat_x=-0.34,
                             seat_height=0.55, rigid_axles=True),
    "textbook": VehicleParams(body_mass=1794.0, pitch_inertia=3443.0, cg_to_front=1.271, cg_to_rear=1.713,
                              unsprung_front=87.15, unsprung_rear=140.04, k_front=66824.0, k_rear=18615.0,
                              c_front=1190.0, c_rear=1000.0, tyre_front=101115.0, tyre_rear=101115.0,
                              tyre_damping_front=0.0, tyre_damping_rear=0.0, seat_x=-0.18, seat_height=0.25),
}
"""The named vehicles (module docstring: what each is and where its values come from)."""


@dataclass(frozen=True)
class Operation:
    """Where a vehicle is driven: ISO 8608 road classes, speed range (km/h), a nominal case and the seat
    stroke (m, +-) its suspended seats have."""

    road_classes: tuple[str, ...]
    speed_kmh: tuple[float, float]
    nominal_road: str
    nominal_speed_kmh: float
    seat_stroke_m: float


OPERATION: dict[str, Operation] = {
    "sedan": Operation(("A", "B", "C", "D", "E"), (30.0, 120.0), "C", 60.0, 0.040),
    "suv": Operation(("A", "B", "C", "D", "E"), (30.0, 120.0), "C", 60.0, 0.040),
    "tractor": Operation(("D", "E", "F"), (5.0, 15.0), "E", 10.0, 0.050),
    "textbook": Operation(("A", "B", "C", "D", "E"), (30.0, 120.0), "C", 60.0, 0.040),
}
"""Each preset's operating range (the tractor's is off-road; docs/FACTS.md section 4)."""

STUDY_SPEED_KMH: tuple[float, float] = (5.0, 200.0)
"""The speeds (km/h) a study takes (a service range, a nominal or an evaluation speed, a benchmark condition):
every preset's operating range and beyond, for the speeds of a sensitivity study. The simulator itself takes
up to ``ridegym.batch.MAX_SPEED_KMH``."""


def preset(name: str) -> VehicleParams:
    """The vehicle called ``name`` (:data:`PRESETS`); ValueError naming the choices otherwise."""
    try:
        return PRESETS[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown vehicle {name!r}; choose one of {', '.join(PRESETS)}") from None


def as_vehicle(vehicle: str | VehicleParams | None) -> VehicleParams:
    """A VehicleParams from a preset name, a VehicleParams, or None (the default, ``sedan``)."""
    if vehicle is None:
        return VehicleParams()
    if isinstance(vehicle, VehicleParams):
        return vehicle
    if isinstance(vehicle, str):
        return preset(vehicle)
    raise ValueError(f"vehicle={vehicle!r} must be a preset name ({', '.join(PRESETS)}) or a VehicleParams")


def operation(name: str) -> Operation:
    """The operating range of a preset (:data:`OPERATION`)."""
    preset(name)
    return OPERATION[name]


def rigid_mass_matrix(v: VehicleParams) -> np.ndarray:
    """Heave-pitch mass matrix (2, 2) of body and axles moving as one (``rigid_axles``), about the CG."""
    a, b = v.cg_to_front, v.cg_to_rear
    c = a * v.unsprung_front - b * v.unsprung_rear
    return np.array([[v.body_mass + v.unsprung_front + v.unsprung_rear, c],
                     [c, v.pitch_inertia + a * a * v.unsprung_front + b * b * v.unsprung_rear]])


def pack(v: VehicleParams, p: np.ndarray | None = None, carried_mass: float = 0.0,
         gravity: float = 9.81) -> np.ndarray:
    """Write the vehicle's part of the compiled parameter vector ``p`` (new if None) and return it.

    ``carried_mass`` (kg) rides on the seat mounting (occupant and seat frame in
    full coupling) and loads the tyres statically; ``gravity`` in m/s^2.
    """
    p = np.zeros(kernel.NP) if p is None else p
    p[kernel.P_MB] = v.body_mass
    p[kernel.P_IB] = v.pitch_inertia
    p[kernel.P_A] = v.cg_to_front
    p[kernel.P_B] = v.cg_to_rear
    p[kernel.P_MUF] = v.unsprung_front
    p[kernel.P_MUR] = v.unsprung_rear
    p[kernel.P_KSF] = v.k_front
    p[kernel.P_KSR] = v.k_rear
    p[kernel.P_CSF] = v.c_front
    p[kernel.P_CSR] = v.c_rear
    p[kernel.P_KTF] = v.tyre_front
    p[kernel.P_KTR] = v.tyre_rear
    p[kernel.P_CTF] = v.tyre_damping_front
    p[kernel.P_CTR] = v.tyre_damping_rear
    p[kernel.P_XI] = v.seat_x
    p[kernel.P_HS] = v.seat_height
    p[kernel.P_RIGID] = 1.0 if v.rigid_axles else 0.0
    Mi = np.linalg.inv(rigid_mass_matrix(v))
    p[kernel.P_RI11], p[kernel.P_RI12], p[kernel.P_RI22] = Mi[0, 0], Mi[0, 1], Mi[1, 1]
    L = v.wheelbase
    # static axle loads of body plus carried mass, plus the unsprung weight
    front = (v.body_mass * v.cg_to_rear + carried_mass * (v.cg_to_rear + v.seat_x)) / L
    rear = (v.body_mass * v.cg_to_front + carried_mass * (v.cg_to_front - v.seat_x)) / L
    p[kernel.P_FTF0] = (front + v.unsprung_front) * gravity
    p[kernel.P_FTR0] = (rear + v.unsprung_rear) * gravity
    return p


# ------------------------------------------------------------------ analysis
DOF_NAMES = ("body heave", "body pitch", "front wheel", "rear wheel")


def matrices(v: VehicleParams, carried_mass: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mass, damping and stiffness matrices (M, C, K) of the linear half-car on its tyres.

    Coordinates (z_c m, theta_c rad, z_uf m, z_ur m), or (z_c, theta_c) with rigid axles.
    ``carried_mass`` (kg): a point mass fixed to the floor at the seat (an occupant on a rigid seat).
    """
    a, b = v.cg_to_front, v.cg_to_rear
    if v.rigid_axles:
        M = rigid_mass_matrix(v)
        T = np.array([[1.0, a], [1.0, -b]])  # tyre points' motion from (z_c, theta_c)
        K = T.T @ np.diag([v.tyre_front, v.tyre_rear]) @ T
        C = T.T @ np.diag([v.tyre_damping_front, v.tyre_damping_rear]) @ T
        r = np.array([1.0, v.seat_x])
    else:
        M = np.diag([v.body_mass, v.pitch_inertia, v.unsprung_front, v.unsprung_rear])
        S = np.array([[-1.0, -a, 1.0, 0.0], [-1.0, b, 0.0, 1.0]])  # suspension deflections
        W = np.array([[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])  # tyre points
        K = S.T @ np.diag([v.k_front, v.k_rear]) @ S + W.T @ np.diag([v.tyre_front, v.tyre_rear]) @ W
        C = (S.T @ np.diag([v.c_front, v.c_rear]) @ S
             + W.T @ np.diag([v.tyre_damping_front, v.tyre_damping_rear]) @ W)
        r = np.array([1.0, v.seat_x, 0.0, 0.0])
    M = M + carried_mass * np.outer(r, r)
    return M, C, K


@dataclass(frozen=True)
class Mode:
    """One vibration mode of the vehicle: ``name`` (bounce, pitch, front / rear wheel hop),
    undamped natural frequency (Hz), damped frequency (Hz), damping ratio, and the share of the
    mode's kinetic energy in each degree of freedom (``energy``, in :data:`DOF_NAMES` order)."""

    name: str
    frequency_hz: float
    damped_frequency_hz: float
    damping_ratio: float
    energy: tuple[float, ...]


def modes(vehicle: str | VehicleParams | None = None, carried_mass: float = 0.0) -> list[Mode]:
    """The vehicle's modes from its linear model, in ascending frequency.

    Each undamped mode is named by where its kinetic energy lies: a wheel's mode
    is its wheel hop; of the two body modes, the one with the larger heave share is
    the bounce, the other the pitch. Damping ratios come from the damped
    eigenproblem, each eigenvector matched to the undamped mode it is closest to.
    """
    from scipy.linalg import eig, eigh

    v = as_vehicle(vehicle)
    M, C, K = matrices(v, carried_mass)
    n = M.shape[0]
    w2, V = eigh(K, M)
    energy = (V * (M @ V)).T  # row j: the kinetic energy shares of mode j (columns sum to 1)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam, R = eig(A)
    up = np.imag(lam) > 0
    lam, R = lam[up], R[:n, up]
    zeta, fd = np.ones(n), np.zeros(n)  # a mode with no oscillating eigenvalue is overdamped
    for k in range(lam.size):
        # M-weighted correlation of the complex mode shape with each undamped mode
        corr = np.abs(V.T @ M @ R[:, k]) / np.linalg.norm(R[:, k])
        j = int(np.argmax(corr))
        zeta[j] = -np.real(lam[k]) / abs(lam[k])
        fd[j] = np.imag(lam[k]) / (2 * math.pi)
    names = []
    body = []
    for j in range(n):
        e = energy[j]
        if n == 4 and max(e[2], e[3]) > max(e[0], e[1]):
            names.append("front wheel hop" if e[2] > e[3] else "rear wheel hop")
        else:
            names.append("")
            body.append(j)
    if len(body) == 2:
        j0, j1 = body
        bounce = j0 if energy[j0][0] >= energy[j1][0] else j1
        for j in body:
            names[j] = "bounce" if j == bounce else "pitch"
    full = np.zeros((n, 4))
    full[:, :n] = energy
    return [Mode(names[j], float(np.sqrt(w2[j]) / (2 * math.pi)), float(fd[j]), float(zeta[j]),
                 tuple(float(x) for x in full[j])) for j in range(n)]


__all__ = ["VEHICLE_RANGE", "VEHICLE_MINIMUM", "VehicleParams", "PRESETS", "Operation", "OPERATION",
           "STUDY_SPEED_KMH", "preset",
           "as_vehicle", "operation", "rigid_mass_matrix", "pack", "DOF_NAMES", "matrices", "Mode", "modes"]
