"""0.7's ``agents.scoring``, now :mod:`agents.studies.uncertainty` (issue 24): its public names (its ``__all__``), re-exported."""

import importlib

from agents.studies.uncertainty import *  # noqa: F403

__all__ = list(importlib.import_module("agents.studies.uncertainty").__all__)
