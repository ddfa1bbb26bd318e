"""Seat control laws, each a module, with the stable-baselines3 ``predict`` interface.

``base`` (the :class:`Controller` interface) < ``classic`` (passive, skyhook, groundhook, hybrid) < ``lq`` (LQR,
LQG) < ``mpc`` (the model-predictive seats) | ``adaptive`` (the adaptive LQG) < ``registry`` (by name).
"""

from .adaptive import AdaptiveLQG, AdaptiveLQGGains
from .base import Controller, rows_times
from .classic import Groundhook, Hybrid, Passive, Skyhook
from .lq import LQG, LQR, OCCUPANT_MASSES_KG, nearest_design, occupant_masses
from .mpc import MPC, PLAN_LEAK, TUBE_MIN, MPCPreview, RoadRelativeLQG
from .registry import CONTROLLERS, controller_class, env_requirements, make_controller

__all__ = ["Controller", "rows_times", "Passive", "Skyhook", "Groundhook", "Hybrid", "LQR", "LQG",
           "OCCUPANT_MASSES_KG", "nearest_design", "occupant_masses", "MPC", "MPCPreview", "RoadRelativeLQG",
           "TUBE_MIN", "PLAN_LEAK", "AdaptiveLQG", "AdaptiveLQGGains", "CONTROLLERS", "controller_class", "env_requirements",
           "make_controller"]
