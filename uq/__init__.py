"""Uncertainty quantification of the ride index: gPC surrogates and Monte Carlo.

Any seat, trained or passive, gets the mean and standard deviation of its
BS 6841 ride index under uncertainty about who sits on it::

    from uq import Uncertain, gpc, mcs, open_loop
    model = open_loop(road="C", seat="rigid")
    unc = [Uncertain("k1", 66.6e3, cov=0.05)]
    g = gpc(model, unc, order=2)          # 3 runs, one batched simulation
    m = mcs(model, unc, samples=2000)     # 2000 runs, one batched simulation
    g.mean, g.std, m.ci_mean, m.ci_std, g.sobol_total()

Every run of a study goes through the batched simulator.
"""

from .gpc import DISTRIBUTIONS, GPCResult, Uncertain, fit, gpc, multi_indices, n_terms, nodes
from .model import ClosedLoop, OpenLoop, closed_loop, nominal_value, open_loop
from .study import evaluate
from .score import convergence, score, time_resolved
from .montecarlo import MCResult, draw_standard, mcs

__all__ = ["Uncertain", "GPCResult", "MCResult", "gpc", "mcs", "fit", "nodes", "multi_indices", "n_terms",
           "draw_standard", "open_loop", "closed_loop", "OpenLoop", "ClosedLoop", "nominal_value",
           "evaluate", "score", "time_resolved", "convergence", "DISTRIBUTIONS"]
