"""Training with stable-baselines3: the training environments, validation and checkpoints, the training loop.

``envs`` < ``validation`` < ``loop``. It loads stable-baselines3 and torch. The package exports the names 0.7's
``agents.training`` module had and the main ones of its modules; the rest are in the modules.
"""

from agents.rl.config import TrainConfig, build_base, default_config

from .envs import ActionRecord, BaseControllerVecEnv, make_training_env
from .loop import StepLines, check_same_recipe, checkpoints, run_finished, train
from .validation import ValidationCallback, qualifies, read_curve, validate_policy, validation_members

__all__ = ["TrainConfig", "default_config", "build_base", "ActionRecord", "BaseControllerVecEnv", "make_training_env",
           "ValidationCallback", "qualifies", "read_curve", "validate_policy", "validation_members", "train",
           "checkpoints", "run_finished", "check_same_recipe", "StepLines"]
