"""0.7's ``agents.policy``, now :mod:`agents.rl.policy` (issue 24): its public names, re-exported."""

from agents.rl.policy import (
    MODEL_ZIP_LIMITS,
    NORMALIZATION_FILE,
    SeatPolicy,
    algo_class,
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

__all__ = ["algo_class", "SeatPolicy", "NORMALIZATION_FILE", "normalization_dict", "convert_normalization",
           "load_model", "MODEL_ZIP_LIMITS", "save_policy", "is_policy_folder", "default_policy_path",
           "policy_info", "policy_env_kwargs", "policy_env_kwargs_or_none"]
