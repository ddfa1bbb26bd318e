"""0.7's ``agents.validation``, now :mod:`agents.training.validation` (issue 24): its public names (its ``__all__``), re-exported."""

import importlib

from agents.training.validation import *  # noqa: F403

__all__ = list(importlib.import_module("agents.training.validation").__all__)
