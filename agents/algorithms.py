"""0.7's ``agents.algorithms``, now :mod:`agents.rl.algorithms` (issue 24): its public names (its ``__all__``), re-exported."""

import importlib

from agents.rl.algorithms import *  # noqa: F403

__all__ = list(importlib.import_module("agents.rl.algorithms").__all__)
