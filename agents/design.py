"""0.7's ``agents.design``, now :mod:`agents.studies.design` (issue 24): its public names (its ``__all__``), re-exported."""

import importlib

from agents.studies.design import *  # noqa: F403

__all__ = list(importlib.import_module("agents.studies.design").__all__)
