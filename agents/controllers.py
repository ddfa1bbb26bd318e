"""0.7's ``agents.controllers``, now the package :mod:`agents.control` (issue 24): its public names, re-exported."""

from agents.control.adaptive import AdaptiveLQG
from agents.control.base import Controller, rows_times
from agents.control.classic import Groundhook, Hybrid, Passive, Skyhook
from agents.control.lq import LQG, LQR, OCCUPANT_MASSES_KG, nearest_design
from agents.control.mpc import MPC, PLAN_LEAK, TUBE_MIN, MPCPreview, RoadRelativeLQG
from agents.control.registry import CONTROLLERS, controller_class, env_requirements, make_controller

__all__ = ["CONTROLLERS", "rows_times", "Controller", "Passive", "Skyhook", "Groundhook", "Hybrid", "LQR",
           "LQG", "TUBE_MIN", "PLAN_LEAK", "OCCUPANT_MASSES_KG", "nearest_design", "MPC", "MPCPreview",
           "RoadRelativeLQG", "AdaptiveLQG", "controller_class", "env_requirements", "make_controller"]
