"""The seat catalogue, rollouts of any seat on the batched environments, and tuning over the operating range.

``catalogue`` (every named seat: family, what it knows, hardware) < ``rollout`` < ``tuning``.
"""

from .catalogue import (
    ACTIVE_REFERENCES,
    CATALOGUE,
    CLASSIC_SEATS,
    FAMILIES,
    MODEL_SEATS,
    PREVIEW_SEATS,
    Seat,
    seat_names,
)
from .rollout import load_policy, make_env, rollout, single_blas_thread, window_argument, window_start
from .tuning import (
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

__all__ = ["Seat", "CATALOGUE", "FAMILIES", "seat_names", "CLASSIC_SEATS", "MODEL_SEATS", "ACTIVE_REFERENCES",
           "PREVIEW_SEATS", "make_env", "load_policy", "rollout", "single_blas_thread", "window_start",
           "window_argument", "SHIPPED_GAINS_FILE", "shipped_gains", "write_gains", "seat_setup",
           "tune_skyhook", "LQ_TRAVEL_GRID", "tune_lq", "tune_passive", "tune_seats", "tune_over_roads",
           "RATIO_TOLERANCE"]
