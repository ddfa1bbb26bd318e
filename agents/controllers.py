"""0.7's ``agents.controllers``, now :mod:`agents.control` (issue 24): its public names (its ``__all__``), re-exported."""

import importlib

from agents.control import *  # noqa: F403

__all__ = list(importlib.import_module("agents.control").__all__)
