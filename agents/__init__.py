"""Seat controllers, their evaluation, tuning and training, and scoring under uncertainty.

Every controller has the stable-baselines3 ``predict`` call, so a trained
policy and a classic controller are evaluated alike::

    from agents import rollout
    rollout("ridegym/ActiveSeat-v0", "skyhook", episodes=20, seed=0,
            env_kwargs={"duration_s": 50, "randomize": True})

    from agents import score              # mean and sigma of a seat's ride index under human uncertainty
    score("lqg", road_seeds=(0, 1, 2), controller_kwargs={"q_travel": 500})

The modules, bottom to top (each imports only those below it; import-linter
checks it): ``seats`` (the seat catalogue: every named seat, its family, what it
knows, its hardware), ``controllers`` (the control laws), ``config`` (training
configuration), ``residual`` (residual-control steps), ``algorithms`` (SB3
classes), ``policy`` (policy folders), ``evaluation`` (rollouts),
``tuning``, ``vec_env`` and ``validation`` (training machinery), ``training``,
``scoring`` (seats under uncertainty).
Training (``agents.training``) loads stable-baselines3 and torch; import it explicitly.
"""

from .controllers import (
    CONTROLLERS,
    LQG,
    LQR,
    MPC,
    AdaptiveLQG,
    Controller,
    Groundhook,
    Hybrid,
    MPCPreview,
    Passive,
    RoadRelativeLQG,
    Skyhook,
    env_requirements,
    make_controller,
)
from .evaluation import load_policy, make_env, rollout
from .scoring import ClosedLoop, OpenLoop, closed_loop, convergence, open_loop, score, tied, time_resolved
from .seats import CATALOGUE, seat_names
from .tuning import tune_lq, tune_over_roads, tune_passive, tune_seats, tune_skyhook

__all__ = ["CONTROLLERS", "Controller", "Passive", "Skyhook", "Groundhook", "Hybrid", "LQR", "LQG", "AdaptiveLQG",
           "MPC", "MPCPreview", "RoadRelativeLQG",
           "env_requirements", "make_controller", "rollout", "load_policy", "make_env", "tune_passive",
           "tune_skyhook", "tune_lq", "tune_seats", "tune_over_roads", "score", "open_loop", "closed_loop", "OpenLoop",
           "ClosedLoop", "convergence", "time_resolved", "tied", "CATALOGUE", "seat_names"]
