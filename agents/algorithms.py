"""0.7's ``agents.algorithms``, now :mod:`agents.rl.algorithms` (issue 24): its public names, re-exported."""

from agents.rl.algorithms import SeatPPO, algo_class

__all__ = ["SeatPPO", "algo_class"]
