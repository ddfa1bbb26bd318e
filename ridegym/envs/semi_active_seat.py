"""``ridegym/SemiActiveSeat-v0``: the suspended seat with a controllable damper."""

from __future__ import annotations

from .base import SeatEnvBase


class SemiActiveSeatEnv(SeatEnvBase):
    """
    ## Description

    The car, road, occupant and seat of ``ridegym/ActiveSeat-v0``, with the
    actuator replaced by a controllable damper between floor and seat frame.
    Such a device can only dissipate: its force is always ``-c v_rel``.

    ## Action Space

    | Num | Action            | Min | Max | Unit |
    |-----|-------------------|-----|-----|------|
    | 0   | damping command   | -1  | 1   | maps linearly to [c_min, c_max] = [100, 3000] N s/m |

    ## Observation Space, Rewards, Starting State, Episode End, Arguments

    As ``ridegym/ActiveSeat-v0`` (see :class:`ridegym.envs.active_seat.ActiveSeatEnv`);
    ``info["damping"]`` is the damping applied (N s/m) and ``info["actuator_force"]`` is 0.

    ## Version History

    * v0: initial release.
    """

    _seat = "semiactive"


__all__ = ["SemiActiveSeatEnv"]
