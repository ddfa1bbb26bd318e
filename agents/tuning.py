"""0.7's ``agents.tuning``, now :mod:`agents.seats.tuning` (issue 24): its public names, re-exported."""

from agents.seats.tuning import (
    LQ_TRAVEL_GRID,
    RATIO_TOLERANCE,
    SHIPPED_GAINS_FILE,
    seat_setup,
    shipped_gains,
    tune_lq,
    tune_over_roads,
    tune_passive,
    tune_seats,
    tune_skyhook,
    write_gains,
)

__all__ = ["SHIPPED_GAINS_FILE", "shipped_gains", "write_gains", "seat_setup", "tune_skyhook",
           "LQ_TRAVEL_GRID", "tune_lq", "tune_passive", "tune_seats", "tune_over_roads", "RATIO_TOLERANCE"]
