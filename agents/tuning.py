"""0.7's ``agents.tuning``, now :mod:`agents.seats.tuning` (issue 24): its public names (its ``__all__``), re-exported."""

import importlib

from agents.seats.tuning import *  # noqa: F403

__all__ = list(importlib.import_module("agents.seats.tuning").__all__)
