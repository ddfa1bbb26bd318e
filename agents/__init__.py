"""Seat controllers and their evaluation.

Every controller has the stable-baselines3 ``predict`` call, so a trained
policy and a classic controller are evaluated alike::

    from agents import rollout
    rollout("ridegym/ActiveSeat-v0", "skyhook", episodes=20, seed=0,
            env_kwargs={"duration_s": 50, "randomize": True})
"""

from .controllers import (CONTROLLERS, LQG, LQR, Controller, Groundhook, Hybrid, Passive, Skyhook,
                          linear_model, make_controller)
from .evaluation import load_policy, make_env, rollout, tune_lq, tune_skyhook

__all__ = ["CONTROLLERS", "Controller", "Passive", "Skyhook", "Groundhook", "Hybrid", "LQR", "LQG",
           "linear_model", "make_controller", "rollout", "load_policy", "make_env", "tune_skyhook", "tune_lq"]
