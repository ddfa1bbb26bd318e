"""The learned seat: training recipes, SB3 algorithms, residual control and policy folders.

``residual`` < ``config`` (recipes) < ``algorithms`` < ``policy`` (policy folders, loading without unpickling).
"""

from .algorithms import SeatPPO, algo_class
from .config import (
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
from .policy import (
    MODEL_ZIP_LIMITS,
    NORMALIZATION_FILE,
    SeatPolicy,
    convert_normalization,
    default_policy_path,
    is_policy_folder,
    load_model,
    normalization_dict,
    policy_env_kwargs,
    policy_env_kwargs_or_none,
    policy_info,
    save_policy,
)
from .residual import (
    augment,
    augmented_obs_dim,
    residual_begin,
    residual_observation,
    residual_step,
    residual_weight,
    washout,
)

__all__ = ["augmented_obs_dim", "augment", "residual_weight", "washout", "residual_begin", "residual_observation",
           "residual_step", "ALGOS", "EVAL_SELECT", "PAIRED_REWARDS", "TRAINING_ONLY", "CONFIG_DIR", "BASES",
           "TrainConfig", "default_config", "build_base", "selection_score", "SeatPPO", "algo_class",
           "SeatPolicy", "NORMALIZATION_FILE", "normalization_dict", "convert_normalization", "load_model",
           "MODEL_ZIP_LIMITS", "save_policy", "is_policy_folder", "default_policy_path", "policy_info",
           "policy_env_kwargs", "policy_env_kwargs_or_none"]
