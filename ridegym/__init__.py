"""ridegym: active seat control and robust ride comfort.

A coupled vehicle-seat-occupant simulator (ISO 8608 roads, a pitch-plane
half-car, rigid/passive/active/semi-active seats and the nonlinear 5-DOF seated
human of Bae & Kang), the BS 6841 ride index, and the Gymnasium environments
``ridegym/ActiveSeat-v0`` and ``ridegym/SemiActiveSeat-v0`` (registered on
import). Controllers, training and seat scoring live in :mod:`agents`, generic
uncertainty quantification in :mod:`uq`, the command line and the reports in
:mod:`ridegym.apps`; docs/ARCHITECTURE.md draws the layers.
"""

from . import comfort, human, rig, road, seat, vehicle
from .clairvoyant import BoundResult, bound
from .envs import register_envs
from .human import HumanParams
from .seat import SeatParams
from .simulation import CHANNELS, SimResult, Simulator, nominal_value, parameter_names, simulate
from .threads import get_num_threads, set_num_threads
from .vehicle import VehicleParams

register_envs()

__all__ = [
    "comfort", "human", "rig", "road", "seat", "vehicle", "HumanParams", "SeatParams",
    "VehicleParams", "SimResult", "Simulator", "simulate", "parameter_names", "nominal_value", "CHANNELS",
    "register_envs", "bound", "BoundResult", "set_num_threads", "get_num_threads",
]

try:  # one source: pyproject.toml's version, as the install recorded it
    from importlib.metadata import PackageNotFoundError as _NotInstalled
    from importlib.metadata import version as _version

    __version__ = _version("ridegym")
except _NotInstalled:  # run from a source tree that was never installed
    __version__ = "unknown (not installed)"
