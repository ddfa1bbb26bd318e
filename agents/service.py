"""0.7's ``agents.service``, now :mod:`agents.studies.service` (issue 24): its public names (its ``__all__``), re-exported."""

import importlib

from agents.studies.service import *  # noqa: F403

__all__ = list(importlib.import_module("agents.studies.service").__all__)
