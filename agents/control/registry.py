"""Controllers by name: the names, their classes, what each needs of the environment.
"""

from __future__ import annotations

from typing import Any

from .adaptive import AdaptiveLQG
from .base import Controller
from .classic import Groundhook, Hybrid, Passive, Skyhook
from .lq import LQG, LQR
from .mpc import MPC, MPCPreview, RoadRelativeLQG

CONTROLLERS = ("passive", "skyhook", "groundhook", "hybrid", "lqr", "lqg", "adaptive_lqg", "mpc", "mpc_preview",
               "lqg_road")


_TABLE: dict[str, type[Controller]] = {"passive": Passive, "skyhook": Skyhook, "groundhook": Groundhook, "hybrid": Hybrid, "lqr": LQR,
          "lqg": LQG, "adaptive_lqg": AdaptiveLQG, "mpc": MPC, "mpc_preview": MPCPreview,
          "lqg_road": RoadRelativeLQG}


def controller_class(name: str) -> type[Controller]:
    """The controller class of a name in :data:`CONTROLLERS`."""
    if name not in _TABLE:
        raise ValueError(f"unknown controller {name!r}; choose one of {', '.join(CONTROLLERS)} or a policy file")
    return _TABLE[name]


def env_requirements(controller: Any) -> dict[str, Any]:
    """Environment options a controller needs: ``{"obs": "full"}`` for the full-state LQR, else ``{}``.

    ``controller``: a name or anything else (policies and objects need nothing)."""
    if isinstance(controller, str) and controller in _TABLE and _TABLE[controller].needs_full_obs:
        return {"obs": "full"}
    return {}


def make_controller(name: str, env: Any, **kwargs: Any) -> Controller:
    """A controller by name: passive, skyhook, groundhook, hybrid, lqr, lqg."""
    return controller_class(name).for_env(env, **kwargs)


__all__ = ["CONTROLLERS", "controller_class", "env_requirements", "make_controller"]
