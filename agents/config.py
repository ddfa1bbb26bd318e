"""0.7's ``agents.config``, now :mod:`agents.rl.config` (issue 24): its public names (its ``__all__``), re-exported."""

import importlib

from agents.rl.config import *  # noqa: F403

__all__ = list(importlib.import_module("agents.rl.config").__all__)
