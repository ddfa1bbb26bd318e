"""0.7's ``agents.vec_env``, now :mod:`agents.training.envs` (issue 24): its public names, re-exported."""

from agents.training.envs import (
    RELATIVE_FLOOR,
    RELATIVE_WARMUP_S,
    ActionRecord,
    BaseControllerVecEnv,
    make_training_env,
)

__all__ = ["RELATIVE_FLOOR", "RELATIVE_WARMUP_S", "BaseControllerVecEnv", "ActionRecord", "make_training_env"]
