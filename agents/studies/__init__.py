"""Seats under uncertainty: the UQ models of a seat (open and closed loop), in-service uncertainty, robust design and the multi-seed benchmark.

``result`` < ``uncertainty`` | ``service`` < ``design`` | ``benchmark``.
"""

from .benchmark import (
    DEFAULT_BODY_MASS_KG,
    DEFAULT_SPEEDS_KMH,
    WINDOW_START_S,
    benchmark,
    condition_name,
    fallback_checkpoint,
    format_table,
    held_out_conditions,
    iqm_with_ci,
    normalised_scores,
    plot_benchmark,
)
from .design import (
    DESIGN_BOX,
    DESIGN_FILE,
    DESIGN_ROADS,
    GAIN_BOX,
    TRAVEL_MARGIN,
    load_design,
    merge_design,
    robust_gain_design,
    robust_passive_design,
    write_design,
)
from .result import SeatUnderUncertainty
from .service import (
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
    service_studies,
    service_study,
    uniform_between,
)
from .uncertainty import (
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
           "score", "time_resolved", "convergence", "STRONG", "GROUPS", "METRICS", "uniform_between",
           "Service", "occupant_option", "ServiceResult", "ServicePlan", "check_roads", "plan", "run_members",
           "service_study", "service_studies", "DESIGN_FILE", "TRAVEL_MARGIN", "DESIGN_BOX", "robust_passive_design", "GAIN_BOX",
           "DESIGN_ROADS", "robust_gain_design", "write_design", "load_design", "merge_design",
           "DEFAULT_SPEEDS_KMH", "DEFAULT_BODY_MASS_KG", "WINDOW_START_S", "held_out_conditions",
           "condition_name", "fallback_checkpoint", "normalised_scores", "iqm_with_ci", "benchmark",
           "format_table", "plot_benchmark", "SeatUnderUncertainty"]
