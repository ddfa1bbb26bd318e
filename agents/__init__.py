"""Seat controllers, their evaluation, tuning and training, and scoring under uncertainty.

Every controller has the stable-baselines3 ``predict`` call, so a trained
policy and a classic controller are evaluated alike::

    from agents import rollout
    rollout("ridegym/ActiveSeat-v0", "skyhook", episodes=20, seed=0,
            env_kwargs={"duration_s": 50, "randomize": True})

    from agents import score              # mean and sigma of a seat's ride index under human uncertainty
    score("lqg", road_seeds=(0, 1, 2), controller_kwargs={"q_travel": 500})

The packages, bottom to top, one domain each (each imports only those below it;
import-linter checks it, and each package's own modules too): ``control`` (the
control laws, a module each: ``classic``, ``lq``, ``mpc``, ``adaptive``; by name in
``registry``), ``rl`` (the learned seat: recipes, SB3 algorithms, residual control,
policy folders), ``seats`` (the seat catalogue, rollouts, tuning), ``training``
(training environments, validation and checkpoints, the loop) and ``studies`` (seats
under uncertainty: ``uncertainty``, ``service``, ``design``, ``benchmark``). 0.7's
module names (``agents.controllers``, ``agents.evaluation``, ...) still import, as
re-exports of the new modules.
Training (``agents.training``) loads stable-baselines3 and torch; import it explicitly.
"""

from agents.control.adaptive import AdaptiveLQG, AdaptiveLQGGains
from agents.control.base import Controller
from agents.control.classic import Groundhook, Hybrid, Passive, Skyhook
from agents.control.lq import LQG, LQR
from agents.control.mpc import MPC, MPCPreview, RoadRelativeLQG
from agents.control.registry import CONTROLLERS, env_requirements, make_controller
from agents.seats.catalogue import CATALOGUE, seat_names
from agents.seats.rollout import load_policy, make_env, rollout
from agents.seats.tuning import tune_lq, tune_over_roads, tune_passive, tune_seats, tune_skyhook
from agents.studies import (
    ClosedLoop,
    OpenLoop,
    SeatUnderUncertainty,
    closed_loop,
    convergence,
    open_loop,
    score,
    tied,
    time_resolved,
)

__all__ = ["CONTROLLERS", "Controller", "Passive", "Skyhook", "Groundhook", "Hybrid", "LQR", "LQG",
           "AdaptiveLQG", "AdaptiveLQGGains", "MPC", "MPCPreview", "RoadRelativeLQG", "env_requirements", "make_controller",
           "rollout", "load_policy", "make_env", "tune_passive", "tune_skyhook", "tune_lq", "tune_seats",
           "tune_over_roads", "score", "SeatUnderUncertainty", "open_loop", "closed_loop", "OpenLoop", "ClosedLoop", "convergence",
           "time_resolved", "tied", "CATALOGUE", "seat_names"]
