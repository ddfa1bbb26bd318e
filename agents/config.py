"""0.7's ``agents.config``, now :mod:`agents.rl.config` (issue 24): its public names, re-exported."""

from agents.rl.config import (
    ALGOS,
    BASES,
    CONFIG_DIR,
    EVAL_SELECT,
    PAIRED_REWARDS,
    TRAINING_ONLY,
    TrainConfig,
    build_base,
    default_config,
    selection_score,
)

__all__ = ["ALGOS", "EVAL_SELECT", "PAIRED_REWARDS", "TRAINING_ONLY", "CONFIG_DIR", "BASES", "TrainConfig",
           "default_config", "build_base", "selection_score"]
