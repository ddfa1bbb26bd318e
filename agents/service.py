"""0.7's ``agents.service``, now :mod:`agents.studies.service` (issue 24): its public names, re-exported."""

from agents.studies.service import (
    GROUPS,
    METRICS,
    STRONG,
    Service,
    ServicePlan,
    ServiceResult,
    check_roads,
    occupant_option,
    plan,
    run_members,
    service_study,
    uniform_between,
)

__all__ = ["STRONG", "GROUPS", "METRICS", "uniform_between", "Service", "occupant_option", "ServiceResult",
           "ServicePlan", "check_roads", "plan", "run_members", "service_study"]
