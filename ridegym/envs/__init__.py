"""Gymnasium environments for active and semi-active seat control.

Registered when ``ridegym`` is imported::

    import gymnasium, ridegym
    env = gymnasium.make("ridegym/ActiveSeat-v0")
    envs = gymnasium.make_vec("ridegym/ActiveSeat-v0", num_envs=256)   # native batched

or without the import, ``gymnasium.make("ridegym:ridegym/ActiveSeat-v0")``.
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

from .active_seat import ActiveSeatEnv
from .core import CoreConfig, DomainRandomization, PreviewSensor, SeatControlCore
from .semi_active_seat import SemiActiveSeatEnv
from .vector import SeatVectorEnv

ENV_SEATS = {"ridegym/ActiveSeat-v0": "active", "ridegym/SemiActiveSeat-v0": "semiactive"}
"""The registered environment ids and the seat each one drives."""
ENV_IDS = tuple(ENV_SEATS)
_ENTRY = {"active": "ActiveSeatEnv", "semiactive": "SemiActiveSeatEnv"}


def register_envs() -> None:
    """Register the environments with Gymnasium (done on ``import ridegym``; idempotent)."""
    for env_id, seat in ENV_SEATS.items():
        if env_id not in registry:
            register(id=env_id, entry_point=f"ridegym.envs:{_ENTRY[seat]}",
                     vector_entry_point="ridegym.envs.vector:make_vector_" + seat)



def __getattr__(name):  # stable-baselines3 (and torch) load only when asked for
    if name == "SB3SeatVecEnv":
        from .sb3 import SB3SeatVecEnv

        return SB3SeatVecEnv
    raise AttributeError(name)


__all__ = ["ActiveSeatEnv", "SemiActiveSeatEnv", "SeatVectorEnv", "SB3SeatVecEnv", "DomainRandomization",
           "CoreConfig", "PreviewSensor", "SeatControlCore", "register_envs", "ENV_IDS", "ENV_SEATS"]
