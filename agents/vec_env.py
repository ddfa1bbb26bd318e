"""0.7's ``agents.vec_env``, now :mod:`agents.training.envs` (issue 24): its public names (its ``__all__``), re-exported."""

import importlib

from agents.training.envs import *  # noqa: F403

__all__ = list(importlib.import_module("agents.training.envs").__all__)
