"""0.7's ``agents.policy``, now :mod:`agents.rl.policy` (issue 24): its public names (its ``__all__``), re-exported."""

import importlib

from agents.rl.policy import *  # noqa: F403

__all__ = list(importlib.import_module("agents.rl.policy").__all__)
