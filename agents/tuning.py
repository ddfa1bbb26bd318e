"""Tuning the classic seats for comfort on the nominal human: passive damping, skyhook gain, LQ weights.

Each tuner scores a grid of candidates in one batch (one simulation or one
vector-environment rollout) on the nominal human and rules out every candidate
that reaches the end-stops; :func:`tune_seats` tunes all of them over several
tuning roads at once (the report's baselines).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Sequence

import numpy as np

from ridegym.seat import SeatParams
from ridegym.simulation import simulate

from .controllers import Controller, Skyhook, controller_class, env_requirements
from .evaluation import make_env, rollout


def tune_skyhook(env_id: str = "ridegym/ActiveSeat-v0", gains=None, duration_s: float = 20.0,
                 seed: int = 0, **env_kwargs) -> tuple[float, dict[float, float]]:
    """Pick the skyhook gain with the lowest ride index on the nominal human (one batched run).

    Candidates that hit the end-stops are ruled out. Returns (best gain, {gain: ride index}).
    """
    gains = np.asarray(gains if gains is not None else np.geomspace(250.0, 16000.0, 13), float)
    env = make_env(env_id, gains.size, duration_s=duration_s, randomize=False, **env_kwargs)
    ctrl = _PerMemberSkyhook(env, gains)
    res = rollout(env, ctrl, episodes=gains.size, seed=seed, window_s=(min(5.0, duration_s / 4), None),
                  options={"road_seed": seed})
    scores = {float(g): (r if h == 0 else math.inf) for g, r, h in
              zip(gains, res["ride_index"], res["end_stop_hits"])}
    best = min(scores, key=scores.get)
    return best, scores


def tune_lq(env_id: str = "ridegym/ActiveSeat-v0", r_force=(0.001,),
            q_travel=tuple(np.geomspace(50.0, 2e4, 14)), kind: str = "lqg", duration_s: float = 20.0, seed: int = 0,
            **env_kwargs) -> tuple[dict, dict]:
    """Grid-search the LQ weights (r_force, q_travel) on the nominal human; end-stop hits rule out.

    The force weight matters little next to the travel weight (the force limit is
    enforced by saturation), so the default grid scans the travel weight only.
    """
    grid = [(float(r), float(q)) for r in r_force for q in q_travel]
    if kind not in ("lqg", "lqr"):
        raise ValueError(f"kind={kind!r}: choose 'lqg' or 'lqr'")
    env_kwargs = {**env_kwargs, **env_requirements(kind)}
    env = make_env(env_id, len(grid), duration_s=duration_s, randomize=False, **env_kwargs)
    cls = controller_class(kind)
    ctrls = [cls(env.core, r_force=r, q_travel=q) for r, q in grid]
    res = rollout(env, _Stack(ctrls), episodes=len(grid), seed=seed, window_s=(min(5.0, duration_s / 4), None),
                  options={"road_seed": seed})
    scores = {g: (r if h == 0 else math.inf) for g, r, h in zip(grid, res["ride_index"], res["end_stop_hits"])}
    best = min(scores, key=scores.get)
    return {"r_force": float(best[0]), "q_travel": float(best[1])}, scores


class _PerMemberSkyhook(Controller):
    """Skyhook with one gain per environment copy (for tuning in one batch)."""

    def __init__(self, env, gains):
        self._sky = Skyhook(env.core)
        super().__init__(env.core)
        self.gains = np.asarray(gains, float)

    def state_size(self) -> int:
        return 2

    def act(self, obs, state):
        vs, _ = self._sky.velocities(obs, state)
        return self._sky.force_to_action(-self.gains * vs, obs), state


class _Stack(Controller):
    """Different controllers for the members of one batch (same state size)."""

    def __init__(self, ctrls):
        super().__init__(ctrls[0].core)
        self.ctrls = ctrls

    def state_size(self) -> int:
        return self.ctrls[0].state_size()

    def act(self, obs, state):
        out = np.zeros(obs.shape[0])
        for i, c in enumerate(self.ctrls):
            a, s = c.act(obs[i:i + 1], state[i:i + 1])
            out[i] = a[0]
            state[i] = s[0]
        return out, state


def tune_passive(dampings=None, road: str = "C", speed_kmh: float = 60.0, duration_s: float = 50.0,
                 seed: int = 0, vehicle=None, seat_params=None) -> tuple[float, dict[float, float]]:
    """The passive seat's damping (N s/m) with the lowest ride index on the nominal human (one batch).

    Candidates that hit the end-stops are ruled out. Returns (best damping, {damping: ride index}).
    ``vehicle``: a preset name or VehicleParams (default the sedan); ``seat_params``: the seat's other values.
    """
    c = np.asarray(dampings if dampings is not None else np.geomspace(100.0, 6400.0, 13), float)
    if c.ndim != 1 or c.size == 0 or np.any(~np.isfinite(c)) or np.any(c <= 0):
        raise ValueError(f"dampings={dampings!r} must be positive N s/m values")
    r = simulate(road=road, speed_kmh=speed_kmh, duration_s=duration_s, seat="passive", seed=seed,
                 params={"seat.damping": c}, window_s=(min(5.0, duration_s / 4), duration_s),
                 record=False, vehicle=vehicle, seat_params=seat_params)
    scores = {float(ci): (float(ri) if h == 0 else math.inf) for ci, ri, h in
              zip(c, r.ride_index, r.end_stop_hits)}
    best = min(scores, key=scores.get)
    return best, scores


def _best(score_sets: list[dict]) -> float:
    """The gain with the lowest mean ride index over all tuning roads, none with end-stop hits."""
    gains = list(score_sets[0])
    mean = {g: float(np.mean([s[g] for s in score_sets])) for g in gains}  # inf where any road hit a stop
    best = min(mean, key=mean.get)
    if not math.isfinite(mean[best]):
        raise RuntimeError("every candidate gain hits the end-stops on some tuning road")
    return best


def tune_seats(road: str = "C", speed_kmh: float = 60.0, duration_s: float = 50.0,
               seeds: Sequence[int] = (0,), vehicle=None, seat_params=None) -> dict:
    """Comfort-tuned gains of the passive, skyhook, LQG and LQR seats on the nominal human.

    Each gain minimises the mean ride index over the tuning roads ``seeds``
    (class ``road``), with no end-stop hit allowed on any of them, on ``vehicle`` (a preset name;
    default the sedan) with ``seat_params`` (default SeatParams()). Returns
    ``{"passive": {"damping"}, "skyhook": {"c_sky"}, "lqg"/"lqr": {"r_force", "q_travel"},
    "tuning_road_seeds"}`` (SI: N s/m).
    """
    base = dict(road=road, speed_kmh=speed_kmh, duration_s=duration_s, vehicle=vehicle, seat_params=seat_params)
    out = {"passive": {"damping": _best([tune_passive(seed=s, **base)[1] for s in seeds])},
           "skyhook": {"c_sky": _best([tune_skyhook(seed=s, **base)[1] for s in seeds])}}
    for kind in ("lqg", "lqr"):
        r, q = _best([tune_lq(kind=kind, seed=s, **base)[1] for s in seeds])
        out[kind] = {"r_force": r, "q_travel": q}
    out["tuning_road_seeds"] = list(seeds)
    return out


def tune_over_roads(kind: str, grid: Sequence[dict], roads: str | Sequence[str] = "ABCDE", speed_kmh: float = 60.0,
                    duration_s: float = 50.0, seed: int = 0, passive_damping: float | None = None,
                    **env_kwargs) -> tuple[dict, dict]:
    """The gains of ``kind`` (a controller name) over the whole range of roads, not one.

    Every candidate of ``grid`` (a list of gain dicts) drives the nominal human on every road of
    ``roads`` (road seed ``seed``, the environments' roads) in one batch per road, next to the
    passive seat with ``passive_damping`` (N s/m; default the seat's own) on the same roads. A
    candidate qualifies if it is no worse than that passive seat on any road and hits no end-stop
    on roads A-C; of those, the one with the lowest mean of ride index / passive ride index over
    the roads wins (if none qualifies, the lowest such mean). Returns (best gains, ``{"passive":
    {road: ride index}, "candidates": [{"gains", "ride_index", "end_stop_hits", "score",
    "qualifies"}, ...]}``).
    """
    roads = [str(r).upper() for r in roads]
    cls = controller_class(kind)
    env_kwargs = {**env_kwargs, **env_requirements(kind)}
    seat = env_kwargs.pop("seat_params", None) or SeatParams()
    passive_seat = seat if passive_damping is None else replace(seat, damping=float(passive_damping))
    window = (min(5.0, duration_s / 4), None)
    passive, rows = {}, [{"gains": dict(g), "ride_index": {}, "end_stop_hits": {}} for g in grid]
    for road in roads:
        base = dict(duration_s=duration_s, randomize=False, road=road, speed_kmh=speed_kmh, **env_kwargs)
        ref = rollout(make_env("ridegym/ActiveSeat-v0", 1, seat_params=passive_seat, **base), "passive", episodes=1,
                      seed=seed, window_s=window, options={"road_seed": seed})
        passive[road] = float(ref["ride_index"][0])
        env = make_env("ridegym/ActiveSeat-v0", len(rows), seat_params=seat, **base)
        ctrls = [cls(env.core, **row["gains"]) for row in rows]
        res = rollout(env, _Stack(ctrls), episodes=len(rows), seed=seed, window_s=window,
                      options={"road_seed": seed})
        for row, ri, h in zip(rows, res["ride_index"], res["end_stop_hits"]):
            row["ride_index"][road], row["end_stop_hits"][road] = float(ri), int(h)
    for row in rows:
        row["score"] = float(np.mean([row["ride_index"][r] / passive[r] for r in roads]))
        row["qualifies"] = all(row["ride_index"][r] <= passive[r] for r in roads) and all(
            row["end_stop_hits"][r] == 0 for r in roads if r in "ABC")
    pool = [r for r in rows if r["qualifies"]] or rows
    best = min(pool, key=lambda r: r["score"])
    return dict(best["gains"]), {"passive": passive, "candidates": rows}
