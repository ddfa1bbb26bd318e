"""0.7's ``agents.evaluation``, now :mod:`agents.seats.rollout` (issue 24): its public names, re-exported."""

from agents.seats.rollout import load_policy, make_env, rollout, single_blas_thread, window_argument, window_start

__all__ = ["make_env", "load_policy", "rollout", "single_blas_thread", "window_start", "window_argument"]
