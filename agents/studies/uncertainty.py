"""Seats under uncertainty: models from physical parameter arrays to seat outputs, and seat scores.

* :class:`OpenLoop` (rigid and passive seats: one batched :func:`ridegym.simulate`)
  and :class:`ClosedLoop` (a controller or policy in closed loop: one batch of
  the vector environment) turn a dict of parameter arrays into the outputs of
  :data:`OUTPUTS`, one run per node: the models the generic UQ of :mod:`uq`
  (gPC, Monte Carlo, studies) evaluates. Both are picklable, so studies can
  send their batches to other processes.
* :func:`score`: mean, sigma and mean + 3 sigma of a seat's ride index under
  human uncertainty on common roads, with travel, hits, force and power.
* :func:`time_resolved`: gPC of an acceleration history (seed Fig. 8);
  :func:`convergence`: a surrogate's moments against its order.

Every metric follows the simulator's window rule (ride index, travel, hits,
force and power over the same analysis window, for every seat).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from agents.seats.rollout import rollout, window_argument, window_start
from agents.studies.result import SeatUnderUncertainty
from ridegym.comfort import DEFAULT_WINDOW
from ridegym.human import STIFFNESS_DAMPING
from ridegym.simulation import nominal_value, simulate
from uq import GPCResult, Uncertain, design_matrix, evaluate, fit, gpc, nodes
from uq.montecarlo import MCResult, draw_standard

OUTPUTS = ("ride_index", "max_travel_m", "force_rms_n", "end_stop_hits", "force_max_n", "power_mean_w")
"""What a model can return per run: ride index (m/s^2), maximum suspension travel
(m), r.m.s. and peak actuator force (N), end-stop hits (count) and mean
actuator power (W, positive: the actuator delivers energy)."""


def _check_outputs(output) -> None:
    names = (output,) if isinstance(output, str) else tuple(output)
    bad = [n for n in names if n not in OUTPUTS]
    if bad or not names:
        raise ValueError(f"output={output!r}: choose from {', '.join(OUTPUTS)} (a name or a tuple)")


def _select(values, output) -> np.ndarray:
    """One output (n,) or several stacked (n, k)."""
    if isinstance(output, str):
        return np.asarray(values[output], float)
    return np.stack([np.asarray(values[n], float) for n in output], axis=1)


class OpenLoop:
    """Rigid or passive seat: a batch of nodes in one call of :func:`ridegym.simulate` (picklable).

    Every node sees the same road (``seed``): the spread is the human's alone.
    ``output``: one of :data:`OUTPUTS` or a tuple of them (then the call returns
    (n, k)). ``tie``: parameter -> the parameters that take its value (``{"k1": ("k2",)}``:
    one thigh stiffness for both thigh springs). ``kwargs`` go to :func:`ridegym.simulate`
    (``seat_params``, ``vehicle``, ...).
    """

    def __init__(self, road: str = "C", speed_kmh: float = 60.0, seat: str = "rigid", duration_s: float = 50.0,
                 window_s="auto", seed: int = 0, human: str = "nonlinear", coupling: str = "full",
                 output: str = "ride_index", tie: Mapping[str, Sequence[str]] | None = None, **kwargs: Any):
        _check_outputs(output)
        self.kw = dict(road=road, speed_kmh=speed_kmh, duration_s=duration_s, seat=seat, human=human,
                       coupling=coupling, seed=seed,
                       window_s=window_s if isinstance(window_s, str) else tuple(window_s) if window_s else None,
                       **kwargs)
        self.output = output
        self.tie = {k: tuple(v) for k, v in (tie or {}).items()}

    def describe(self) -> dict:
        return {"open_loop": self.kw, "output": self.output, "tie": self.tie}

    def __call__(self, params: Mapping[str, np.ndarray]) -> np.ndarray:
        r = simulate(params=tied(params, self.tie), record=False, **self.kw)
        if r.diverged.any():
            raise RuntimeError("; ".join(r.messages))
        return _select({n: getattr(r, n) for n in OUTPUTS}, self.output)


def tied(params: Mapping[str, Any], tie: Mapping[str, Sequence[str]] | None) -> dict:
    """``params`` with each tied partner that ``params`` does not set given its leader's value
    (``tie``: leader -> partners)."""
    out = dict(params)
    for leader, partners in (tie or {}).items():
        if leader in params:
            for p in partners:
                if p not in params:
                    out[p] = params[leader]
    return out


def open_loop(**kwargs: Any) -> OpenLoop:
    """:class:`OpenLoop` with the given settings."""
    return OpenLoop(**kwargs)


class ClosedLoop:
    """A controlled seat (controller name or SB3 policy file) in closed loop at every node (picklable).

    All nodes of a batch run as one batch of the vector environment, each with its
    human fixed (``reset(options={"human": ...})``) and the same road seed.
    """

    def __init__(self, controller: str, env_id: str = "ridegym/ActiveSeat-v0", road: str = "C",
                 speed_kmh: float = 60.0, duration_s: float = 50.0,
                 window_s: tuple[float, float | None] | None | str = DEFAULT_WINDOW, seed: int = 0,
                 env_kwargs: Mapping[str, Any] | None = None, controller_kwargs: Mapping[str, Any] | None = None,
                 output: str = "ride_index", *, window_start_s: float | None = None):
        _check_outputs(output)
        self.controller, self.env_id, self.road, self.speed = controller, env_id, road, speed_kmh
        window_s = window_argument(window_s, window_start_s)
        self.duration, self.w0, self.seed, self.output = (duration_s, window_start(window_s, duration_s), seed,
                                                          output)
        self.env_kwargs = dict(env_kwargs or {})
        self.controller_kwargs = dict(controller_kwargs or {})

    def describe(self) -> dict:
        return {k: (v if isinstance(v, (str, int, float, dict)) else repr(v)) for k, v in vars(self).items()}

    def __call__(self, params: Mapping[str, np.ndarray]) -> np.ndarray:
        names = list(params)
        n = len(np.atleast_1d(params[names[0]]))
        member_options = [{"human": {k: float(np.atleast_1d(params[k])[i]) for k in names},
                           "road_seed": self.seed, "road": self.road, "speed_kmh": self.speed} for i in range(n)]
        res = rollout(self.env_id, self.controller, episodes=n, seed=self.seed, window_s=(self.w0, None),
                      env_kwargs=dict(duration_s=self.duration, randomize=False, road=self.road,
                                      speed_kmh=self.speed, **self.env_kwargs),
                      controller_kwargs=self.controller_kwargs, member_options=member_options)
        return _select(res, self.output)


def closed_loop(controller: Any, **kwargs: Any) -> ClosedLoop:
    """:class:`ClosedLoop` for ``controller``."""
    return ClosedLoop(controller, **kwargs)


OPEN_LOOP_SEATS = ("rigid", "passive")


def _uncertain(uncertain, cov: float, dist: str) -> list[Uncertain]:
    if uncertain is None:
        uncertain = STIFFNESS_DAMPING
    out = []
    for u in uncertain:
        out.append(u if isinstance(u, Uncertain) else Uncertain(u, nominal_value(u), cov, dist))
    if not out:
        raise ValueError("give at least one uncertain parameter")
    return out


def _model(controller, output, road, speed_kmh, duration_s, seed, w0, env_kwargs, controller_kwargs):
    if controller in OPEN_LOOP_SEATS:
        extra = {k: v for k, v in (env_kwargs or {}).items()
                 if k in ("seat_params", "vehicle_params", "vehicle", "human")}
        return OpenLoop(road=road, speed_kmh=speed_kmh, seat=controller, duration_s=duration_s,
                        window_s=(w0, duration_s), seed=seed, output=output, **extra)
    return ClosedLoop(controller, road=road, speed_kmh=speed_kmh, duration_s=duration_s,
                      window_s=(w0, None), seed=seed, env_kwargs=env_kwargs, output=output,
                      controller_kwargs=controller_kwargs)


def _road_statistics(vals: np.ndarray, xi: np.ndarray, unc: list[Uncertain], method: str, order: int,
                     grid: str) -> dict:
    """Mean, sigma, max and sum of every output over one road's runs (gPC surrogate or Monte Carlo),
    with the ride index's Sobol indices and leave-one-out error (gPC) or confidence intervals (MC)."""
    stats: dict[str, Any] = {}
    for j, out in enumerate(OUTPUTS):
        res: GPCResult | MCResult = (fit(vals[:, j], xi, unc, order, grid) if method == "gpc"
                                     else MCResult([u.name for u in unc], vals[:, j], xi, False))
        stats[out] = {"mean": res.mean, "std": res.std, "max": float(np.max(vals[:, j])),
                      "sum": float(np.sum(vals[:, j]))}
        if out != "ride_index":
            continue
        stats["n_runs"] = res.n_runs
        if isinstance(res, GPCResult):
            stats.update(sobol_total=res.sobol_total(), sobol_first=res.sobol_first(), loo_error=res.loo_error,
                         surrogate=res)
        else:
            stats.update(ci_mean=res.ci_mean, ci_std=res.ci_std)
    return stats


def score(controller: Any = "rigid", uncertain: Sequence[str | Uncertain] | None = None, *, cov: float = 0.05,
          dist: str = "normal", road: str = "C", speed_kmh: float = 60.0, duration_s: float = 50.0,
          method: str = "gpc", order: int = 2, grid: str | None = None, samples: int = 500,
          road_seeds: Sequence[int] = (0,), window_s: tuple[float, float | None] | None | str = DEFAULT_WINDOW,
          env_kwargs: Mapping[str, Any] | None = None, controller_kwargs: Mapping[str, Any] | None = None,
          window_start_s: float | None = None, **run: Any) -> SeatUnderUncertainty:
    """Mean and sigma of the ride index (and the seat statistics over the runs) for one seat: a
    :class:`agents.studies.result.SeatUnderUncertainty` (typed; it reads as the dict it was before 0.8.1, with
    ``per_road``, ``road_to_road_std``, ``method``, ``uncertain`` and ``road_seeds`` as further keys).

    ``controller``: ``"rigid"`` or ``"passive"`` (open loop), a controller name
    (``skyhook``, ``lqg``, ``lqr``, ...) or an SB3 policy file run in closed loop at
    every node. ``uncertain``: parameter names (default: the 12 stiffness and
    damping values) or :class:`Uncertain` objects. Seats are compared on common
    road realisations: for each seed in ``road_seeds`` every node drives the same
    road; the human-uncertainty statistics are averaged over the roads and the
    road-to-road spread of the mean is reported separately. ``controller_kwargs``
    set the controller's gains (e.g. ``{"c_sky": 1414}``); ``window_s``: the analysis window, to the run's end
    (:func:`agents.seats.rollout.window_start`; ``window_start_s`` is its deprecated form); ``run`` goes to
    :func:`uq.evaluate` (``executor``, ``batch_size``, ``checkpoint``, ``progress``).
    """
    if method not in ("gpc", "mcs"):
        raise ValueError(f"method={method!r}: choose 'gpc' or 'mcs'")
    unc = _uncertain(uncertain, cov, dist)
    w0 = window_start(window_argument(window_s, window_start_s), duration_s)
    grid = grid or ("collocation" if len(unc) <= 3 else "regression")
    per_road = []
    for s in road_seeds:
        model = _model(controller, OUTPUTS, road, speed_kmh, duration_s, s, w0, env_kwargs,
                       controller_kwargs)
        xi = nodes(unc, order, grid) if method == "gpc" else draw_standard(unc, samples, s)
        phys = {u.name: u.to_physical(xi[d]) for d, u in enumerate(unc)}
        vals = evaluate(model, phys, desc=f"{controller} road seed {s}", **run)
        per_road.append(_road_statistics(vals, xi, unc, method, order, grid))
    means = np.array([r["ride_index"]["mean"] for r in per_road])
    stds = np.array([r["ride_index"]["std"] for r in per_road])
    worst_travel = float(max(r["max_travel_m"]["max"] for r in per_road))
    loo = [r["loo_error"] for r in per_road if "loo_error" in r]
    return SeatUnderUncertainty(
        seat=controller if isinstance(controller, str) else type(controller).__name__, road=road,
        mean=float(means.mean()), std=float(math.sqrt(np.mean(stds ** 2))),
        n_runs=int(sum(r["n_runs"] for r in per_road)), max_travel_m=worst_travel,
        mean_max_travel_m=float(np.mean([r["max_travel_m"]["mean"] for r in per_road])),
        force_rms_n=float(np.mean([r["force_rms_n"]["mean"] for r in per_road])),
        force_max_n=float(max(r["force_max_n"]["max"] for r in per_road)),
        power_mean_w=float(np.mean([r["power_mean_w"]["mean"] for r in per_road])),
        end_stop_hits=int(round(sum(r["end_stop_hits"]["sum"] for r in per_road))),
        loo_error=float(np.max(loo)) if loo else None,
        details={"speed_kmh": speed_kmh, "method": method, "uncertain": [u.name for u in unc],
                 "road_to_road_std": float(np.std(means, ddof=1)) if means.size > 1 else 0.0,
                 "max_travel_worst_m": worst_travel,  # 0.8's name of max_travel_m
                 "per_road": per_road, "road_seeds": list(road_seeds)})


def time_resolved(unc: Sequence[Uncertain], order: int = 2, component: int = 0, *, road: str = "C",
                  speed_kmh: float = 60.0, duration_s: float = 25.0, seed: int = 0, seat: str = "rigid",
                  human: str = "nonlinear", tie: Mapping[str, Sequence[str]] | None = None) -> dict:
    """gPC coefficients a_j(t) of a measurement-point acceleration history (seed Eq. 8, Fig. 8).

    ``component``: 0 hip vertical, 1 hip fore-aft, 2 trunk pitch, 3/4 backrest x/z; ``tie`` as in
    :class:`OpenLoop`.
    Returns the time, the coefficients (S+1, N), mean and sigma histories, and a
    function ``pdf_samples(t_s, n)`` drawing surrogate values at one instant (Fig. 9).
    """
    xi = nodes(unc, order, "collocation")
    phys = {u.name: u.to_physical(xi[d]) for d, u in enumerate(unc)}
    r = simulate(road=road, speed_kmh=speed_kmh, duration_s=duration_s, seat=seat, human=human,
                         seed=seed, params=tied(phys, tie), window_s=None, record=True)
    Y = r.accelerations[:, component, :]  # (M, N)
    g0 = fit(Y[:, 0], xi, unc, order, "collocation")
    T = design_matrix(unc, order, xi, g0.alphas)
    coef, *_ = np.linalg.lstsq(T, Y, rcond=None)  # (S+1, N)
    std = np.sqrt(np.sum(coef[1:] ** 2, axis=0))

    def pdf_samples(t_s: float, n: int = 20000, seed: int = 0) -> np.ndarray:
        k = int(round(t_s / r.config["dt_s"]))
        if not 0 <= k < coef.shape[1]:
            raise ValueError(f"t_s={t_s} is outside the record [0, {duration_s})")
        res = GPCResult(g0.names, order, "collocation", g0.alphas, coef[:, k], xi, Y[:, k], math.nan, list(unc))
        return res.sample(n, seed=seed)

    return {"t": r.t, "coefficients": coef, "mean": coef[0], "std": std, "nodes_response": Y,
            "pdf_samples": pdf_samples}


def convergence(model: Any, unc: Sequence[Uncertain], orders: Sequence[int] = (1, 2, 3, 4), method: str = "collocation",
                **run: Any) -> list:
    """Mean, sigma and LOO error of the gPC surrogate for increasing order p."""
    out = []
    for p in orders:
        g = gpc(model, unc, order=p, method=method, **run)
        out.append({"order": p, "mean": g.mean, "std": g.std, "loo_error": g.loo_error, "n_runs": g.n_runs})
    return out


__all__ = ["OUTPUTS", "OpenLoop", "tied", "open_loop", "ClosedLoop", "closed_loop", "OPEN_LOOP_SEATS",
           "score", "time_resolved", "convergence"]
