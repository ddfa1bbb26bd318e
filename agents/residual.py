"""0.7's ``agents.residual``, now :mod:`agents.rl.residual` (issue 24): its public names, re-exported."""

from agents.rl.residual import augment, augmented_obs_dim, residual_observation, residual_step, residual_weight, washout

__all__ = ["augmented_obs_dim", "augment", "residual_weight", "washout", "residual_observation", "residual_step"]
