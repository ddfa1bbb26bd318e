"""0.7's ``agents.benchmark``, now :mod:`agents.studies.benchmark` (issue 24): its public names, re-exported."""

from agents.studies.benchmark import (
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

__all__ = ["DEFAULT_SPEEDS_KMH", "DEFAULT_BODY_MASS_KG", "WINDOW_START_S", "held_out_conditions",
           "condition_name", "fallback_checkpoint", "normalised_scores", "iqm_with_ci", "benchmark",
           "format_table", "plot_benchmark"]
