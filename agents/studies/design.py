"""Robust seat design: the passive seat's spring and damper chosen under the uncertainty of service.

The seed paper's point is that uncertainty belongs in the design loop. The default road is D, where the stroke
binds a passive seat in service (on road C the nominal design is already nearly robust: docs/DESIGN_NOTES.md).
:func:`robust_passive_design`
chooses the passive suspension's stiffness ``k`` (N/m) and damping ``c`` (N s/m) to minimise the mean + 3 sigma
of the BS 6841 ride index under :class:`agents.studies.service.Service` (occupant, speed, roughness, road
realisation), subject to a bound on the probability of any end-stop contact, and compares it with the
*nominal* design, the best ``(k, c)`` for the nominal condition alone (the model's reference occupant,
the class's roughness, the nominal speed and road seed).

Method (the gPC inside the optimisation loop, as in the seed paper's robust-design setting):

1. every candidate design runs the whole service study on the road (the same nodes, seeds and roads for every
   design: common random numbers, so the objective is a smooth, noise-free function of the design); its
   regression gPC over the uncertain inputs gives the mean and sigma, the runs give the end-stop bound;
2. the end-stop bound as a smooth quantity: ``P(max travel > stroke) <= p_endstop_max`` exactly when the
   (1 - ``p_endstop_max``) quantile of the runs' maximum travel is below the stroke (the probability itself is
   a step function of the design); it is held below :data:`TRAVEL_MARGIN` of the stroke;
3. a ``grid`` x ``grid`` grid over the design box (its edges included) and the nominal design run in one
   batch (so the robust design is never worse than the nominal one under service); the best feasible
   design starts :func:`scipy.optimize.minimize` (COBYLA, in the design's standard coordinates [-1, 1]^2,
   at most ``max_evaluations`` further designs, each one service study) on mean + 3 sigma subject to the bound;
4. the nominal design the same way, on the nominal run alone (a finer grid: one run per design), its
   ride index subject to the nominal run's travel staying below 95 % of the stroke;
5. both designs' service statistics are those of real runs (no surrogate of the design space); the report
   runs them again on its own road.

``ridegym design`` runs it and writes ``--out`` (default ./robust_designs.json); the report reads the shipped
:data:`DESIGN_FILE` (and reruns the two designs' service studies on its own road), which only an explicit
``--out agents/configs/robust_designs.json`` replaces. SI units inside; the file and the CLI say N/m and N s/m.
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from agents.studies.service import Service, check_roads, plan, run_members, uniform_between
from ridegym.files import write_json
from ridegym.human import HumanParams, body_mass, stature
from ridegym.seat import SeatParams
from uq import Uncertain

DESIGN_FILE = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "configs", "robust_designs.json")
TRAVEL_MARGIN = 0.98
"""The end-stop bound's quantile is held below 98 % of the stroke: a run's maximum travel is sampled at the
output rate, its end-stop contacts at the integrator's steps, so a quantile just below the stroke can hide one."""
DESIGN_BOX = {"stiffness": (4.0e3, 30.0e3), "damping": (300.0, 3000.0)}
"""The passive seat's design box: spring N/m (an isolation frequency of about 1.1-3 Hz with the
reference occupant; softer springs need more stroke than a car seat has), damper N s/m."""


def _box_uncertain(box: Mapping[str, tuple[float, float]]) -> list[Uncertain]:
    out = []
    for name in ("stiffness", "damping"):
        try:
            lo, hi = (float(x) for x in box[name])
        except (KeyError, TypeError, ValueError):
            raise ValueError(f"design box needs {name}=(low, high), got {dict(box)!r}") from None
        if not (0 < lo < hi and math.isfinite(hi)):
            raise ValueError(f"design box {name}={box[name]!r} must be (low, high) with 0 < low < high")
        out.append(uniform_between(f"seat.{name}", lo, hi))
    return out


def _check_search(p_endstop_max, max_evaluations) -> None:
    if not (0 <= p_endstop_max < 1):
        raise ValueError(f"p_endstop_max={p_endstop_max!r} must be in [0, 1)")
    if not (isinstance(max_evaluations, int) and max_evaluations >= 0):
        raise ValueError(f"max_evaluations={max_evaluations!r} must be an integer >= 0")


def _service_record(row: dict, travels: np.ndarray, p_endstop_max: float) -> dict:
    """What a search keeps of one candidate's service study: its statistics, its nominal run, and the
    (1 - ``p_endstop_max``) quantile of the runs' maximum travel (the end-stop bound's smooth stand-in)."""
    return {"travel_quantile_m": float(np.quantile(travels, 1 - p_endstop_max)),
            **{k: row[k] for k in ("mean", "std", "mean_plus_3std", "p_endstop", "ci_mean")},
            "nominal": row["nominal"]["ride_index"], "nominal_max_travel_m": row["nominal"]["max_travel_m"]}


def _search(problems: dict, grid_of: Callable[[str, int, dict], list],
            refine: Callable[..., list[dict]] | None) -> dict[str, dict]:
    """The skeleton both design searches share. For each problem in order (``"nominal"``, then ``"robust"``:
    ``(batch, n_grid, objective, constraint)``, ``batch`` evaluating a list of candidates to records, the constraint
    met where >= 0): its grid (``grid_of(name, n_grid, chosen so far)``), the best feasible record, then
    ``refine(name, batch, n_grid, objective, constraint, best)``'s further records (None: the grid only). Where no
    candidate is feasible, the one that comes closest, marked ``feasible: False``."""
    chosen: dict[str, dict] = {}
    for name, (batch, n_grid, obj, con) in problems.items():
        recs = batch(grid_of(name, n_grid, chosen))
        feas = [r for r in recs if con(r) >= 0]
        if not feas:  # the bound cannot be met in the box: the design that comes closest, marked so
            chosen[name] = dict(max(recs, key=con), feasible=False)
            continue
        best = min(feas, key=obj)
        if refine is not None:
            feas = [r for r in refine(name, batch, n_grid, obj, con, best) + [best] if con(r) >= 0]
            best = min(feas, key=obj)
        chosen[name] = dict(best, feasible=True)
    return chosen


def _box_grid(name: str, n_grid: int, chosen: dict) -> list[np.ndarray]:
    """The passive search's starting grid on the unit box, ``n_grid`` points a side; the robust problem's has the
    nominal design too (so that the robust design is never worse under service)."""
    axis = np.linspace(-1.0, 1.0, n_grid)
    starts = [np.array([a, b]) for a in axis for b in axis]
    if name == "robust":
        starts.append(np.array(chosen["nominal"]["z"]))
    return starts


def _box_refine(max_evaluations: int) -> Callable[..., list[dict]] | None:
    """The passive search's refinement: COBYLA on the unit box from the best grid design, at most
    ``max_evaluations`` designs (each evaluated once); None for none."""
    if max_evaluations <= 0:
        return None

    def refine(name: str, batch, n_grid: int, obj, con, best: dict) -> list[dict]:
        from scipy.optimize import minimize

        cache: dict = {}

        def one(z):
            key = tuple(np.round(np.clip(z, -1, 1), 9))
            if key not in cache:
                cache[key] = batch([np.array(key)])[0]
            return cache[key]

        minimize(lambda z: obj(one(z)), np.array(best["z"]), method="COBYLA", bounds=[(-1, 1), (-1, 1)],
                 constraints=[{"type": "ineq", "fun": lambda z: con(one(z))}],
                 options={"maxiter": max_evaluations, "rhobeg": 1.0 / (n_grid - 1)})
        return list(cache.values())

    return refine


def _designs(road: str, nominal: dict, robust: dict, search: dict, **about: Any) -> dict:
    """A design search's result: the road, ``about`` (the seat and its gain), both designs, the robust one's price
    on the nominal run and gain under service, and the ``search``'s record."""
    return {"road": road, **about, "nominal": nominal, "robust": robust,
            "price_nominal": robust["nominal"] / nominal["nominal"] - 1,
            "gain_mean_plus_3std": 1 - robust["mean_plus_3std"] / nominal["mean_plus_3std"], "search": search}


def robust_passive_design(road: str = "D", service: Service | None = None, *,
                          box: Mapping[str, tuple[float, float]] | None = None, p_endstop_max: float = 0.01,
                          duration_s: float = 30.0, nominal_speed_kmh: float = 60.0, nominal_road_seed: int = 0,
                          grid: int = 4, max_evaluations: int = 20, progress: bool = False) -> dict:
    """The nominal and the robust passive designs on ``road`` (module docstring); JSON-ready. ``progress``: a line
    on stderr per batch of service studies (the search takes minutes).

    Returns ``{"nominal": {...}, "robust": {...}, "search": {...}}``: each design's ``stiffness`` (N/m),
    ``damping`` (N s/m), ``feasible`` (False: no design in the box meets its constraint, this one comes closest)
    and its service statistics (mean, sigma, mean + 3 sigma and its 95 % interval's
    mean, end-stop probability, the nominal run's ride index and travel).
    """
    t0 = time.perf_counter()
    service = service or Service()
    road = check_roads([road])[0]
    box = dict(box or DESIGN_BOX)
    _check_search(p_endstop_max, max_evaluations)
    if not (isinstance(grid, int) and 2 <= grid <= 9):
        raise ValueError(f"grid={grid!r} must be an integer in [2, 9] (design points a side)")
    window0 = min(5.0, duration_s / 4)
    dv = _box_uncertain(box)
    stroke = SeatParams().stroke
    p = plan([road], service, nominal_speed_kmh, nominal_road_seed)
    vmax = max(service.speed_kmh[1], nominal_speed_kmh)
    run: dict[str, Any] = dict(duration_s=duration_s, window_s=(window0, None), max_speed_kmh=vmax)
    n_node = p.per_road - 1

    def seat(z: Sequence[float]) -> SeatParams:
        return SeatParams(stiffness=float(dv[0].to_physical(z[0])), damping=float(dv[1].to_physical(z[1])))

    history: dict[str, list] = {"robust": [], "nominal": []}

    def service_batch(zs: Sequence[Sequence[float]]) -> list[dict]:
        members = [dict(m, seat=seat(z)) for z in zs for m in p.members]
        vals = run_members("passive", members, **run)
        out = []
        for j, z in enumerate(zs):
            row = p.statistics(vals, offset=j * p.per_road)[road].row
            travels = vals["max_travel_m"][j * p.per_road:j * p.per_road + n_node]
            rec = {"stiffness": seat(z).stiffness, "damping": seat(z).damping, "z": [float(v) for v in z],
                   **_service_record(row, travels, p_endstop_max)}
            history["robust"].append(rec)
            out.append(rec)
        _say(progress, t0, f"passive on road {road}: {len(history['robust'])} designs under service")
        return out

    def nominal_batch(zs: Sequence[Sequence[float]]) -> list[dict]:
        members = [dict(p.members[-1], seat=seat(z)) for z in zs]
        vals = run_members("passive", members, **run)
        out = []
        for j, z in enumerate(zs):
            rec = {"stiffness": seat(z).stiffness, "damping": seat(z).damping, "z": [float(v) for v in z],
                   "nominal": float(vals["ride_index"][j]), "nominal_max_travel_m": float(vals["max_travel_m"][j])}
            history["nominal"].append(rec)
            out.append(rec)
        return out

    problems = {
        "nominal": (nominal_batch, 3 * grid + 1, lambda r: r["nominal"],
                    lambda r: 0.95 * stroke - r["nominal_max_travel_m"]),
        "robust": (service_batch, grid, lambda r: r["mean_plus_3std"],
                   lambda r: TRAVEL_MARGIN * stroke - r["travel_quantile_m"])}
    chosen = _search(problems, _box_grid, _box_refine(max_evaluations))
    final = next(r for r in history["robust"] if r["z"] == chosen["nominal"]["z"])
    nominal = {**final, "nominal": chosen["nominal"]["nominal"], "feasible": chosen["nominal"]["feasible"]}
    robust = chosen["robust"]
    out = _designs(road, nominal, robust, {
        "method": "service gPC per design inside scipy.optimize (COBYLA) from a grid (agents.design)",
        "box": {k: list(v) for k, v in box.items()}, "p_endstop_max": p_endstop_max, "grid": grid,
        "max_evaluations": max_evaluations, "service": service.describe(), "duration_s": duration_s,
        "window_s": [window0, duration_s], "service_designs": len(history["robust"]),
        "nominal_designs": len(history["nominal"]), "runs": len(history["robust"]) * p.per_road + len(history["nominal"]),
        "nominal_condition": {"speed_kmh": nominal_speed_kmh, "road_seed": nominal_road_seed,
                              "body_mass_kg": body_mass(HumanParams()), "stature_m": stature(HumanParams())},
        "history": history})
    for name in ("nominal", "robust"):
        out[name]["on_box_edge"] = [n for n, v in zip(("stiffness", "damping"), out[name]["z"]) if abs(v) > 0.999]
    out["search"]["wall_s"] = round(time.perf_counter() - t0, 1)
    return out


GAIN_BOX = {"skyhook": ("c_sky", (200.0, 8000.0)), "lqg": ("q_travel", (10.0, 1.0e5)),
            "mpc": ("q_travel", (3.0, 1000.0)), "mpc_preview": ("q_travel", (3.0, 1000.0))}
"""The active seats' design variable and its range (searched on a log scale): the skyhook's sky damping
(N s/m), the LQG's and the MPCs' travel weight (-)."""
DESIGN_ROADS = {"passive": "D", "skyhook": "C", "lqg": "C", "mpc": "E", "mpc_preview": "E"}
"""Each seat's default design road: where its end-stop bound binds (the passive seat's on D; the skyhook and
the LQG, on their default hardware, cannot keep the stroke on D in service at any gain; the MPCs keep it up to
E, where their travel weight trades comfort against the stroke)."""


def _say(progress: bool, t0: float, what: str) -> None:
    """One progress line on stderr with the time since ``t0`` (s)."""
    if progress:
        import sys

        print(f"design: {what} ({time.perf_counter() - t0:.0f} s)", file=sys.stderr, flush=True)


def _gain_range(seat: str, bounds: tuple[float, float] | None, grid: int) -> tuple[str, float, float]:
    """The gain searched for ``seat`` and its range (``bounds``, default :data:`GAIN_BOX`'s), checked with the grid."""
    if seat not in GAIN_BOX:
        raise ValueError(f"seat={seat!r}: choose one of {', '.join(GAIN_BOX)} (or robust_passive_design)")
    gain, box = GAIN_BOX[seat]
    lo, hi = (float(x) for x in (bounds or box))
    if not (0 < lo < hi and math.isfinite(hi)):
        raise ValueError(f"bounds={bounds!r} must be (low, high) with 0 < low < high")
    if not (isinstance(grid, int) and 2 <= grid <= 15):
        raise ValueError(f"grid={grid!r} must be an integer in [2, 15]")
    return gain, lo, hi


def robust_gain_design(seat: str = "skyhook", road: str = "D", service: Service | None = None, *,
                       bounds: tuple[float, float] | None = None, p_endstop_max: float = 0.01,
                       duration_s: float = 30.0, nominal_speed_kmh: float = 60.0, nominal_road_seed: int = 0,
                       grid: int = 5, max_evaluations: int = 8, progress: bool = False) -> dict:
    """The nominal and the robust gain of an active seat (``"skyhook"``: ``c_sky``; ``"lqg"``, ``"mpc"``,
    ``"mpc_preview"``: ``q_travel``; its other gains the shipped ones or the seat's defaults) on ``road``, the
    same way as :func:`robust_passive_design`: a grid of
    ``grid`` gains (log-spaced over ``bounds``, default :data:`GAIN_BOX`) then :func:`scipy.optimize.minimize_scalar`
    (bounded, at most ``max_evaluations`` more), each candidate one service study. JSON-ready."""
    from scipy.optimize import minimize_scalar

    from agents.seats.tuning import shipped_gains

    t0 = time.perf_counter()
    service = service or Service()
    road = check_roads([road])[0]
    _check_search(p_endstop_max, max_evaluations)
    gain, lo, hi = _gain_range(seat, bounds, grid)
    window0 = min(5.0, duration_s / 4)
    stroke = SeatParams().stroke
    base = dict(shipped_gains().get(seat) or {})
    p = plan([road], service, nominal_speed_kmh, nominal_road_seed)
    run: dict[str, Any] = dict(duration_s=duration_s, window_s=(window0, None),
               max_speed_kmh=max(service.speed_kmh[1], nominal_speed_kmh))
    n_node = p.per_road - 1
    history: dict[str, list] = {"robust": [], "nominal": []}
    cache: dict = {"robust": {}, "nominal": {}}

    def evaluate(name: str, u: float) -> dict:  # each gain's service study (robust) or nominal run, once
        u = float(np.clip(u, math.log(lo), math.log(hi)))
        if u not in cache[name]:
            kw = {**base, gain: math.exp(u)}
            if name == "robust":
                vals = run_members(seat, p.members, controller_kwargs=kw, **run)
                rec = {gain: math.exp(u), "u": u,
                       **_service_record(p.statistics(vals)[road].row, vals["max_travel_m"][:n_node], p_endstop_max)}
            else:
                vals = run_members(seat, [p.members[-1]], controller_kwargs=kw, **run)
                rec = {gain: math.exp(u), "u": u, "nominal": float(vals["ride_index"][0]),
                       "nominal_max_travel_m": float(vals["max_travel_m"][0])}
            cache[name][u] = rec
            history[name].append(rec)
            if name == "robust":
                _say(progress, t0, f"{seat} on road {road}: {gain} {math.exp(u):.4g}, mean + 3 sigma "
                                   f"{rec['mean_plus_3std']:.4f} ({len(history['robust'])} studies)")
        return cache[name][u]

    problems = {"nominal": (lambda us: [evaluate("nominal", u) for u in us], 2 * grid + 1, lambda r: r["nominal"],
                            lambda r: 0.95 * stroke - r["nominal_max_travel_m"]),
                "robust": (lambda us: [evaluate("robust", u) for u in us], grid, lambda r: r["mean_plus_3std"],
                           lambda r: TRAVEL_MARGIN * stroke - r["travel_quantile_m"])}

    def grid_of(name: str, n: int, chosen: dict) -> list:
        us = list(np.linspace(math.log(lo), math.log(hi), n))
        return us + [chosen["nominal"]["u"]] if name == "robust" else us

    def refine(name: str, batch: Callable[..., list[dict]], n: int, obj: Callable[[dict], float],
               con: Callable[[dict], float], best: dict) -> list[dict]:
        step = (math.log(hi) - math.log(lo)) / (n - 1)
        worst = max(obj(r) for r in cache[name].values())
        minimize_scalar(lambda u: obj(evaluate(name, u)) if con(evaluate(name, u)) >= 0 else 2 * worst + 1.0, method="bounded",
                        bounds=(max(math.log(lo), best["u"] - step), min(math.log(hi), best["u"] + step)),
                        options={"maxiter": max_evaluations, "xatol": 0.01})
        return list(cache[name].values())

    chosen = _search(problems, grid_of, refine if max_evaluations > 0 else None)
    nominal = {**evaluate("robust", chosen["nominal"]["u"]), "nominal": chosen["nominal"]["nominal"],
               "feasible": chosen["nominal"]["feasible"]}
    robust = chosen["robust"]
    for d in (nominal, robust):
        d["on_box_edge"] = [gain] if min(abs(d["u"] - math.log(lo)), abs(d["u"] - math.log(hi))) < 1e-6 else []
    return _designs(road, nominal, robust, {
        "method": "service gPC per gain inside scipy.optimize.minimize_scalar from a log grid (agents.design)",
        "bounds": [lo, hi], "p_endstop_max": p_endstop_max, "grid": grid, "max_evaluations": max_evaluations,
        "service": service.describe(), "duration_s": duration_s, "window_s": [window0, duration_s],
        "runs": len(history["robust"]) * p.per_road + len(history["nominal"]), "history": history,
        "wall_s": round(time.perf_counter() - t0, 1)},
        seat=seat, gain=gain, fixed_gains={k: v for k, v in base.items() if k != gain})


def write_design(result: dict, path: str = DESIGN_FILE, command: str = "ridegym design") -> None:
    """Write the designs (seat -> :func:`robust_passive_design` / :func:`robust_gain_design` result) as the
    design file (atomically)."""
    write_json(path, {"source": command, "designs": result})


def load_design(path: str = DESIGN_FILE) -> dict | None:
    """The shipped designs, ``{"source", "designs": {seat: result}}`` (None if there is no design file or it holds
    no design); ValueError for a file that is not a design file."""
    if not os.path.isfile(path):
        return None
    with open(path) as f:
        data = json.load(f)
    if not isinstance(data, dict) or not isinstance(data.get("designs"), dict):
        raise ValueError(f"{path} is not a design file of this ridegym (no 'designs' table): rerun ridegym design")
    return data if data["designs"] else None


def merge_design(result: dict, path: str = DESIGN_FILE) -> dict:
    """The designs of the file at ``path`` (if any) with ``result``'s seats replaced: designing one seat keeps
    the others'."""
    try:
        old = load_design(path)
    except ValueError:
        old = None
    return {**((old or {}).get("designs") or {}), **result}


__all__ = ["DESIGN_FILE", "TRAVEL_MARGIN", "DESIGN_BOX", "robust_passive_design", "GAIN_BOX", "DESIGN_ROADS",
           "robust_gain_design", "write_design", "load_design", "merge_design"]
