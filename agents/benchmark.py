"""0.7's ``agents.benchmark``, now :mod:`agents.studies.benchmark` (issue 24): its public names (its ``__all__``), re-exported."""

import importlib

from agents.studies.benchmark import *  # noqa: F403

__all__ = list(importlib.import_module("agents.studies.benchmark").__all__)
