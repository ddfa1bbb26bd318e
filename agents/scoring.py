"""0.7's ``agents.scoring``, now :mod:`agents.studies.uncertainty` (issue 24): its public names, re-exported."""

from agents.studies.uncertainty import (
    OPEN_LOOP_SEATS,
    OUTPUTS,
    ClosedLoop,
    OpenLoop,
    closed_loop,
    convergence,
    open_loop,
    score,
    tied,
    time_resolved,
)

__all__ = ["OUTPUTS", "OpenLoop", "tied", "open_loop", "ClosedLoop", "closed_loop", "OPEN_LOOP_SEATS",
           "score", "time_resolved", "convergence"]
