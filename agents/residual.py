"""0.7's ``agents.residual``, now :mod:`agents.rl.residual` (issue 24): its public names (its ``__all__``), re-exported."""

import importlib

from agents.rl.residual import *  # noqa: F403

__all__ = list(importlib.import_module("agents.rl.residual").__all__)
