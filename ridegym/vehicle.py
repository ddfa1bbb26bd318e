"""Pitch-plane half-car of a large sedan, at constant speed.

Body heave ``z_c`` (up +) and pitch ``theta_c`` (nose up +) about the sprung
mass CG, front and rear unsprung masses, linear suspension springs and
dampers, point-contact tyres that can leave the road (the tyre force cannot
pull). The rear wheel sees the front wheel's road delayed by
wheelbase / speed. Coordinates are deviations from the static equilibrium of the
loaded vehicle.

The seat is mounted ``seat_x`` ahead of the CG (negative: behind) and its pan
``seat_height`` above it: the floor under the seat moves vertically by
``z_c + seat_x theta_c`` and fore-aft by ``-seat_height theta_c`` (small
angles; the floor's own rotation is not passed to the seat, the pitch rates
being of order 0.01 rad).

Full coupling: the occupant's and seat's forces act back on the body as a
vertical force and a pitch moment (seed Eq. 7, Fig. 6) and their weight is part
of the static load; partial coupling: the vehicle drives the occupant only.

================  ===========  ==================================================
parameter         default      source
================  ===========  ==================================================
body_mass         1794 kg      half-car sedan of the H-infinity suspension
pitch_inertia     3443 kg m^2  literature (e.g. Du & Zhang 2008), FACTS s. 4
cg_to_front       1.271 m      same; wheelbase 2.984 m, E-class-like
cg_to_rear        1.713 m      same
unsprung_front    87.15 kg     same
unsprung_rear     140.04 kg    same
k_front, k_rear   66824, 18615 N/m, same
c_front, c_rear   1190, 1000   N s/m, same
tyre_front/rear   101115 N/m   same source, unconfirmed (FACTS: 101-200 kN/m)
seat_x            -0.18 m      assumed: driver's H-point 1.45 m behind the front axle
seat_height       0.25 m       assumed: seat pan above the sprung-mass CG
================  ===========  ==================================================
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from . import kernel
from .checks import check_fields


@dataclass(frozen=True)
class VehicleParams:
    """Half-car parameters, SI units (see the module table for sources)."""

    body_mass: float = 1794.0
    pitch_inertia: float = 3443.0
    cg_to_front: float = 1.271
    cg_to_rear: float = 1.713
    unsprung_front: float = 87.15
    unsprung_rear: float = 140.04
    k_front: float = 66824.0
    k_rear: float = 18615.0
    c_front: float = 1190.0
    c_rear: float = 1000.0
    tyre_front: float = 101115.0
    tyre_rear: float = 101115.0
    seat_x: float = -0.18
    seat_height: float = 0.25

    def __post_init__(self) -> None:
        check_fields(self, "vehicle", positive=tuple(f.name for f in fields(self)
                                                    if f.name not in ("seat_x", "seat_height")),
                     signed=("seat_x", "seat_height"))
        if not -self.cg_to_rear < self.seat_x < self.cg_to_front:
            raise ValueError(f"vehicle seat_x={self.seat_x} must lie between the axles "
                             f"({-self.cg_to_rear}, {self.cg_to_front}) m")

    @property
    def wheelbase(self) -> float:
        return self.cg_to_front + self.cg_to_rear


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
    p[kernel.P_XI] = v.seat_x
    p[kernel.P_HS] = v.seat_height
    L = v.wheelbase
    # static axle loads of body plus carried mass, plus the unsprung weight
    front = (v.body_mass * v.cg_to_rear + carried_mass * (v.cg_to_rear + v.seat_x)) / L
    rear = (v.body_mass * v.cg_to_front + carried_mass * (v.cg_to_front - v.seat_x)) / L
    p[kernel.P_FTF0] = (front + v.unsprung_front) * gravity
    p[kernel.P_FTR0] = (rear + v.unsprung_rear) * gravity
    return p
