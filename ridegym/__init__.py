"""ridegym: active seat control and robust ride comfort.

A coupled vehicle-seat-occupant simulator (ISO 8608 roads, a pitch-plane
half-car, rigid/passive/active seats and the nonlinear 5-DOF seated human of
Bae & Kang), the BS 6841 ride index, and (in later modules) Gymnasium
environments and polynomial-chaos uncertainty quantification.
"""

from . import comfort, human, rig, road, seat, vehicle
from .human import HumanParams
from .seat import SeatParams
from .simulation import SimResult, Simulator, parameter_names, simulate
from .vehicle import VehicleParams
from .envs import register_envs as _register_envs

_register_envs()

__all__ = [
    "comfort", "human", "rig", "road", "seat", "vehicle", "HumanParams", "SeatParams",
    "VehicleParams", "SimResult", "Simulator", "simulate", "parameter_names",
]
__version__ = "0.1.0"
