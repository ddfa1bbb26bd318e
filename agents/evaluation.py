"""0.7's ``agents.evaluation``, now :mod:`agents.seats.rollout` (issue 24): its public names (its ``__all__``), re-exported."""

import importlib

from agents.seats.rollout import *  # noqa: F403

__all__ = list(importlib.import_module("agents.seats.rollout").__all__)
