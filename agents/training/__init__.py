"""Training with stable-baselines3: the training environments, validation and checkpoints, the training loop.

``envs`` < ``validation`` < ``loop``. It loads stable-baselines3 and torch.
"""

from agents.rl.config import TrainConfig, build_base, default_config

from .envs import RELATIVE_FLOOR, RELATIVE_WARMUP_S, ActionRecord, BaseControllerVecEnv, make_training_env
from .loop import StepLines, check_same_recipe, checkpoints, run_finished, train
from .validation import (
    CURVE_FIELDS,
    RESUME_ACTIONS,
    RESUME_RNG,
    ValidationCallback,
    passive_reference,
    plot_curve,
    qualifies,
    read_curve,
    restore_rng,
    save_resume_state,
    validate_policy,
    validation_members,
    write_curve,
)

__all__ = ["TrainConfig", "default_config", "build_base", "RELATIVE_FLOOR", "RELATIVE_WARMUP_S",
           "BaseControllerVecEnv", "ActionRecord", "make_training_env", "validation_members",
           "passive_reference", "validate_policy", "qualifies", "ValidationCallback", "RESUME_ACTIONS",
           "RESUME_RNG", "save_resume_state", "restore_rng", "CURVE_FIELDS", "read_curve", "write_curve",
           "plot_curve", "checkpoints", "run_finished", "check_same_recipe", "StepLines", "train"]
