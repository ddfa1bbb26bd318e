"""The benchmark protocol for seat controllers (``ridegym benchmark``): several training seeds, held-out
conditions over the operating range, normalised scores against the passive seat and the clairvoyant
limit, and the interquartile mean with a bootstrap confidence interval (rliable).

The protocol, in order:

1. **Conditions** (:func:`held_out_conditions`): every road class at several speeds, each with its own
   occupant (body mass over the adult range, the 12 stiffness and damping values drawn at 5 %) and its
   own road realisation, none of which any training or validation run saw (road seeds from 3001).
2. **Limit**: the clairvoyant bound (:func:`ridegym.bound`) of each condition, on the same road and
   occupant (its replay in the nonlinear simulator is recorded beside it).
3. **Seats**: the classic seats (tuned gains, :func:`agents.seats.tuning.seat_setup`) and each seed's policy
   (``OUT/seed_K/best``, trained here with the recipe unless already there) drive every condition. A seed
   with no qualifying validation checkpoint is scored at its least-contact checkpoint
   (:func:`fallback_checkpoint`) and marked ``qualified_checkpoint: false``: it still counts.
4. **Scores**: ``(passive - seat) / (passive - bound)`` per condition: 0 is the tuned passive seat, 1 the
   limit, below 0 worse than passive. Per seat the interquartile mean (IQM) over seeds and conditions,
   with a 95 % stratified-bootstrap confidence interval (rliable's ``get_interval_estimates``: runs
   resampled within each condition; a classic seat has one run, so its interval is its point).

Everything runs through a ``concurrent.futures`` executor when one is given (the local process pool
:func:`uq.local_processes`, or a Dask client's executor), one task per bound, per (seat, speed) batch
and per training seed. ``benchmark.json`` in ``OUT`` keeps the settings, per-condition numbers, per-seed
scores and the aggregates; it is written atomically, and the bounds are cached in ``OUT/bounds.json``
(a rerun with the same conditions does not solve them again). Units: SI (ride index m/s^2), speeds
km/h, body mass kg.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from typing import Any

import numpy as np

from agents.rl.config import TrainConfig
from agents.seats.catalogue import ACTIVE_REFERENCES, PREVIEW_SEATS
from agents.seats.rollout import rollout
from agents.seats.tuning import SeatSetup, seat_setup
from ridegym.checks import integer, number
from ridegym.clairvoyant import bound_key
from ridegym.files import finite_json, write_json
from ridegym.human import STIFFNESS_DAMPING, HumanParams
from ridegym.road import check_classes
from ridegym.seat import SeatParams, as_seat_params
from ridegym.simulation import member_human
from ridegym.vehicle import STUDY_SPEED_KMH

DEFAULT_SPEEDS_KMH = (40.0, 80.0, 110.0)
DEFAULT_BODY_MASS_KG = (55.0, 77.5, 100.0)
WINDOW_START_S = 5.0


def held_out_conditions(roads: str | Sequence[str] = "ABCDE", speeds_kmh: Sequence[float] = DEFAULT_SPEEDS_KMH,
                        body_mass_kg: Sequence[float] = DEFAULT_BODY_MASS_KG, cov: float = 0.05,
                        road_seed0: int = 3001, seed: int = 0) -> list[dict]:
    """The benchmark's conditions: every road class at every speed (km/h), the body masses (kg) rotated
    over them (condition i gets mass ``(i_road + i_speed) % len``, so every road meets every mass), the
    occupant scaled to that mass (:func:`ridegym.human.scaled`: stiffness and damping with the mass, so the
    resonances stay where the literature puts them) and its 12 stiffness and damping values then perturbed
    by Gaussian factors ``1 + cov * xi`` from ``numpy.random.default_rng(seed)``,
    road seeds ``road_seed0, road_seed0 + 1, ...``. Returns dicts ``{"road", "speed_kmh", "road_seed",
    "human": {name: value}}`` (the human as the environments' reset option takes it)."""
    roads = check_classes(roads)
    speeds = [float(v) for v in speeds_kmh]
    lo, hi = STUDY_SPEED_KMH
    if not speeds or any(not (math.isfinite(v) and lo <= v <= hi) for v in speeds):
        raise ValueError(f"speeds_kmh={list(speeds_kmh)} must be speeds in [{lo:g}, {hi:g}] km/h")
    masses = [float(m) for m in body_mass_kg]
    if not masses or any(not (math.isfinite(m) and 30 <= m <= 200) for m in masses):
        raise ValueError(f"body_mass_kg={list(body_mass_kg)} must be masses in [30, 200] kg")
    if not (math.isfinite(cov) and 0 <= cov < 0.5):
        raise ValueError(f"cov={cov!r} must be in [0, 0.5)")
    rng = np.random.default_rng(seed)
    out: list[dict[str, Any]] = []
    for i, road in enumerate(roads):
        for j, v in enumerate(speeds):
            mass = masses[(i + j) % len(masses)]
            scaled = member_human(HumanParams(), {"body_mass": mass})
            human = {"body_mass": mass, **{n: float(getattr(scaled, n) * (1 + cov * rng.standard_normal()))
                                           for n in STIFFNESS_DAMPING}}
            out.append({"road": road, "speed_kmh": v, "road_seed": int(road_seed0 + len(out)), "human": human})
    return out


def condition_name(c: dict) -> str:
    tail = f",{c['mismatch']}" if c.get("mismatch") else ""
    return f"{c['road']}@{c['speed_kmh']:g}km/h,{c['human']['body_mass']:g}kg#{c['road_seed']}{tail}"


def _plant_seat(c: dict, seat: SeatParams | None) -> SeatParams | None:
    """The seat a condition's plant has: ``seat`` (None: the default active seat) with the condition's actuator lag
    (:mod:`agents.studies.mismatch`), or None where the condition changes nothing."""
    tau = c.get("plant", {}).get("actuator_tau_s")
    return None if tau is None else dataclasses.replace(seat or SeatParams(), actuator_tau=float(tau))


# ------------------------------------------------------------------ tasks (module level: picklable)
def _bound_task(c: dict, duration_s: float, vehicle) -> dict:
    from ridegym.clairvoyant import bound

    return bound(road=c["road"], seed=c["road_seed"], speed_kmh=c["speed_kmh"], duration_s=duration_s,
                 human=member_human(HumanParams(), c["human"]), seat=_plant_seat(c, None), vehicle=vehicle,
                 window_s=(WINDOW_START_S, duration_s)).summary()


def _seat_task(setup: SeatSetup, conds: list[dict], duration_s: float) -> dict:
    """One seat on conditions that share a speed (one batch: every member on its own road and occupant, with its
    condition's mismatch of the plant, :mod:`agents.studies.mismatch`, as reset options that change the plant and
    not the controllers' models)."""
    v = conds[0]["speed_kmh"]
    env = dict(setup.env_kwargs, duration_s=duration_s, randomize=False, road=conds[0]["road"], speed_kmh=v)
    seat = as_seat_params(env.get("seat_params"))
    members = []
    for c in conds:
        plant = c.get("plant", {})
        m = {"road": c["road"], "road_seed": c["road_seed"], "speed_kmh": v, "human": c["human"],
             "weighed_kg": plant.get("weighed_kg"), "seat": _plant_seat(c, seat), "sensor_noise": plant.get("sensor_noise")}
        members.append({k: x for k, x in m.items() if x is not None})
    res = rollout("ridegym/ActiveSeat-v0", setup.controller, episodes=len(conds), seed=0,
                  window_s=(WINDOW_START_S, None), env_kwargs=env, controller_kwargs=setup.controller_kwargs,
                  member_options=members)
    return {"ride_index": [float(x) for x in res["ride_index"]],
            "end_stop_hits": [int(h) for h in res["end_stop_hits"]],
            "max_travel_m": [float(x) for x in res["max_travel_m"]]}


def _train_task(cfg_dict: dict, out: str) -> str:
    """Train one seed into ``out`` (resume it if interrupted, reuse it if finished); the policy to score."""
    from agents.training.loop import check_same_recipe, run_finished, train

    cfg = TrainConfig.from_dict(cfg_dict)
    own = os.path.join(out, "config.toml")
    if os.path.isfile(own):  # a run to reuse or resume must be of this recipe
        check_same_recipe(cfg, out)
    if not run_finished(out, cfg.timesteps):
        train(cfg, out, resume=os.path.isfile(own) and os.path.isdir(os.path.join(out, "checkpoints")),
              progress=False)
    best = os.path.join(out, "best")
    if not os.path.isfile(os.path.join(best, "model.zip")):
        return fallback_checkpoint(out, cfg.eval_select, cfg.n_envs)
    return best


def fallback_checkpoint(out: str, select: str, n_envs: int = 1) -> str:
    """The policy of a run in which no validation checkpoint qualified (each had more end-stop contacts than
    the passive seat): of its saved checkpoints and its final model, the one with the fewest contacts beyond
    the passive seat's, then the best validation score (``select``, :func:`agents.rl.config.selection_score`).

    A checkpoint ``checkpoints/step_N`` takes the validation row taken within ``n_envs`` steps after it (one
    step of the batched environments): for PPO, whose policy changes only at its updates, the same
    parameters unless an update fell in between; for SAC and TD3, which update every few steps, nearly the
    same. The final model (``out/model.zip``) takes the last row, taken when the run ended. A seed that failed
    so still counts in the statistics (leaving it out would flatter the recipe); its benchmark row says it did
    not qualify. ValueError when no saved policy was validated."""
    from agents.rl.config import selection_score
    from agents.training.loop import checkpoints
    from agents.training.validation import read_curve

    rows = read_curve(os.path.join(out, "validation.csv"))

    def candidate(row: dict, folder: str) -> tuple[int, float, str] | None:
        try:
            score = selection_score(row, select)
        except (KeyError, TypeError, ValueError):  # a row without the selection's numbers
            return None
        if not math.isfinite(score):
            return None
        return (int(row["end_stop_hits"]) - int(row.get("passive_hits") or 0), score, folder)

    tried = []
    for steps, folder in checkpoints(out):
        near = [r for r in rows if 0 <= int(r["timesteps"]) - steps <= n_envs]
        if near:
            tried.append(candidate(near[0], folder))
    if rows and os.path.isfile(os.path.join(out, "model.zip")):
        tried.append(candidate(rows[-1], out))
    found = [f for f in tried if f is not None]
    if not found:
        raise ValueError(f"{out}: no validation checkpoint qualified and no saved policy was validated; see "
                         f"{out}/validation.csv")
    return min(found)[2]


def _policy_names(policies: Sequence[str], classic: Sequence[str], trained: bool) -> list[str]:
    """Each policy folder's seat name: its folder's name, or its last two path parts where that is taken (by
    a classic seat, the recipe's ``"rl"`` or another policy: their runs would be pooled or replaced).
    ValueError where both are taken."""
    taken = {"passive", "bound", *classic, *(("rl",) if trained else ())}
    names = []
    for p in policies:
        parts = os.path.normpath(p).split(os.sep)
        name = next((n for n in (parts[-1], "/".join(parts[-2:])) if n not in taken), None)
        if name is None:
            raise ValueError(f"policy {p!r}: its name {parts[-1]!r} is taken (a classic seat, the recipe's \"rl\" "
                             f"or another policy); copy or link it under another folder name")
        taken.add(name)
        names.append(name)
    return names


def _qualified(path: str) -> bool:
    """Whether a seed trained here is scored at its qualifying best validation checkpoint (``best/``) rather
    than at :func:`fallback_checkpoint`'s."""
    return os.path.basename(os.path.normpath(path)) == "best"


def _run(executor: Executor | None, fn, jobs: list[tuple], done=None) -> list:
    """``fn(*job)`` for every job, in order (through ``executor`` if given); ``done(i, result)`` is called as each
    finishes, so that a caller can keep what an interrupted run had finished."""
    if executor is None:
        results = (fn(*j) for j in jobs)
    else:
        futures = [executor.submit(fn, *j) for j in jobs]
        results = (f.result() for f in futures)
    out = []
    for i, r in enumerate(results):
        out.append(r)
        if done is not None:
            done(i, r)
    return out


# ------------------------------------------------------------------ scores


def _bound_key(c: dict, duration_s: float, vehicle) -> str:
    """A condition's bound in the cache: :func:`ridegym.clairvoyant.bound_key` with its occupant."""
    key = bound_key(c["road"], c["road_seed"], c["speed_kmh"], duration_s, (WINDOW_START_S, duration_s),
                    vehicle or "sedan", human=c["human"])
    tau = c.get("plant", {}).get("actuator_tau_s")  # the one mismatch that changes what is possible
    return key if tau is None else f"{key},actuator_tau={float(tau):g}s"


def _rliable_available() -> None:
    import importlib.util

    if importlib.util.find_spec("rliable") is None:
        raise ImportError("the benchmark's statistics need rliable: pip install \"ridegym[benchmark]\"")


def normalised_scores(seat: np.ndarray, passive: np.ndarray, limit: np.ndarray) -> np.ndarray:
    """``(passive - seat) / (passive - limit)`` elementwise (0: the passive seat, 1: the limit). Conditions
    where the limit is not below the passive seat have no score (NaN)."""
    seat, passive, limit = (np.asarray(a, float) for a in (seat, passive, limit))
    gap = passive - limit
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(gap > 0, (passive - seat) / gap, np.nan)


def iqm_with_ci(scores: dict[str, np.ndarray], reps: int = 2000, seed: int = 0) -> dict[str, dict]:
    """Interquartile mean and its 95 % stratified-bootstrap confidence interval (rliable) per seat.

    ``scores``: seat -> (runs, conditions) normalised scores. Returns seat -> ``{"iqm", "ci": [lo, hi]}``.
    Needs the ``benchmark`` extra (``pip install "ridegym[benchmark]"``)."""
    try:
        from rliable import library as rly
        from rliable import metrics
    except ImportError as e:
        raise ImportError("the benchmark's statistics need rliable: pip install \"ridegym[benchmark]\"") from e
    clean = {k: np.asarray(v, float) for k, v in scores.items()}
    for k, v in clean.items():
        if v.ndim != 2 or not np.all(np.isfinite(v)):
            raise ValueError(f"scores of {k!r} must be a finite (runs, conditions) array")
    import warnings

    with warnings.catch_warnings():  # rliable passes a RandomState on to arch, which warns about it
        warnings.simplefilter("ignore", FutureWarning)
        point, interval = rly.get_interval_estimates(
            clean, lambda x: np.array([metrics.aggregate_iqm(x)]), reps=reps,
            random_state=np.random.RandomState(seed))
    return {k: {"iqm": float(point[k][0]), "ci": [float(interval[k][0, 0]), float(interval[k][1, 0])]}
            for k in clean}


# ------------------------------------------------------------------ the protocol
def benchmark(out: str, recipe: TrainConfig | None = None, seeds: Sequence[int] = (0, 1, 2), *,
              policies: Sequence[str] = (),
              classic: Sequence[str] = ACTIVE_REFERENCES,
              gains: dict | None = None, conditions: list[dict] | None = None, duration_s: float = 30.0,
              vehicle: str | None = None, executor: Executor | None = None, train_executor: Executor | None = None,
              reps: int = 2000, progress: bool = True) -> dict:
    """Run the benchmark protocol (module docstring) into the folder ``out``; returns ``benchmark.json``'s content.

    ``recipe``: the training configuration whose ``seeds`` are trained (``out/seed_K``; a finished seed is
    reused, an interrupted one resumed); ``policies``: policy folders scored as given instead (or as
    well); ``classic``: classic and model-based seats to compare (default
    :data:`agents.seats.catalogue.ACTIVE_REFERENCES`); ``gains``: their
    tuned gains (default :func:`agents.seats.tuning.shipped_gains`, tuned over the operating range: the report's);
    ``conditions``:
    default :func:`held_out_conditions`; ``executor``: runs the bounds and the seat batches;
    ``train_executor``: runs the training seeds (default: one after the other here).
    """
    from agents.seats.tuning import shipped_gains

    t0 = time.perf_counter()
    if recipe is None and not policies:
        raise ValueError("give a training recipe (with seeds) or policy folders to benchmark")
    _rliable_available()  # before hours of training, not after
    allowed = ACTIVE_REFERENCES
    bad = [c for c in classic if c not in allowed]
    if bad:
        raise ValueError(f"classic seats {bad}: choose from {', '.join(allowed)} (the passive seat is always there)")
    seeds = [integer("seed", s, 0) for s in seeds] if recipe is not None else []
    reps = integer("reps", reps, 100)  # bootstrap resamples: fewer give no confidence interval worth the name
    duration_s = number("duration_s", duration_s, 6.0, 3600.0, unit="s (scored from 5 s)")
    conditions = conditions if conditions is not None else held_out_conditions()
    if not conditions:
        raise ValueError("no conditions to benchmark on")
    policy_names = _policy_names(policies, classic, recipe is not None)
    os.makedirs(out, exist_ok=True)
    say = (lambda m: print(f"benchmark: {m} ({time.perf_counter() - t0:.0f} s)", flush=True)) if progress else \
        (lambda m: None)

    limits = _bounds(out, conditions, duration_s, vehicle, executor, say)

    runs = _policies(out, recipe, seeds, dict(zip(policy_names, policies)), train_executor, say)

    gains = gains or shipped_gains()
    setups = {"passive": [seat_setup("passive", gains, vehicle)]}
    setups.update({name: [seat_setup(name, gains, vehicle)] for name in classic})
    setups.update({name: [seat_setup(p, gains, vehicle) for p in paths] for name, paths in runs.items()})
    ride, hits = _evaluate(setups, conditions, duration_s, executor, say)

    # 4. scores and statistics
    passive = ride["passive"][0]
    limit = np.array([b["ride_index"] for b in limits])
    scores = {name: normalised_scores(r, passive, limit) for name, r in ride.items() if name != "passive"}
    valid = np.all(np.isfinite(np.vstack(list(scores.values()))), axis=0)
    if not valid.any():
        raise ValueError("no condition has its clairvoyant bound below the passive seat: nothing to score")
    agg = iqm_with_ci({k: v[:, valid] for k, v in scores.items()}, reps=reps)
    trained = len(seeds) if recipe is not None else 0
    per_seat = {name: _seat_summary(agg[name], s, ride[name], hits[name], hits["passive"][0], valid,
                                    runs.get(name), trained if name == "rl" else 0)
                for name, s in scores.items()}
    best_classic, best_safe = _best_references(classic, per_seat)
    names = [condition_name(c) for c in conditions]
    result = {
        "protocol": "agents.benchmark (normalised score (passive - seat) / (passive - bound); IQM over runs x "
                    "conditions, 95 % stratified bootstrap CI, rliable; admissible: no more end-stop contacts "
                    "than the passive seat on any condition)",
        "settings": {"duration_s": duration_s, "window_s": [WINDOW_START_S, duration_s], "vehicle": vehicle or "sedan",
                     "seeds": seeds, "policies": list(policies), "classic": list(classic), "reps": reps,
                     "recipe": recipe.to_dict() if recipe is not None else None},
        "gains": gains, "conditions": [dict(c, name=n) for c, n in zip(conditions, names)],
        "passive": {"ride_index": passive.tolist(), "end_stop_hits": hits["passive"][0].tolist()},
        "bound": limits, "seats": per_seat, "best_classic": best_classic, "best_admissible_classic": best_safe,
        "scored_conditions": int(valid.sum()), "wall_s": round(time.perf_counter() - t0, 1),
        "verdict": {name: _verdict(per_seat, name, best_classic, best_safe) for name in runs}}
    result = finite_json(result)  # what is written, returned
    write_json(os.path.join(out, "benchmark.json"), result)
    say("done")
    return result


def _policies(out: str, recipe: TrainConfig | None, seeds: list[int], given: dict[str, str],
              train_executor: Executor | None, say: Callable[[str], None]) -> dict[str, list[str]]:
    """Step 2: the policy folders of each learned seat: the recipe's ``seeds`` trained into ``out/seed_K`` (a
    finished seed reused, an interrupted one resumed) as ``"rl"``, and the ``given`` folders by name."""
    runs: dict[str, list[str]] = {}
    if recipe is not None:
        folders = [os.path.join(out, f"seed_{s}") for s in seeds]
        seed_jobs = [({**recipe.to_dict(), "seed": s}, d) for s, d in zip(seeds, folders)]
        say(f"training {len(seeds)} seeds (reused where finished)")
        runs["rl"] = _run(train_executor, _train_task, seed_jobs)
    runs.update({name: [path] for name, path in given.items()})
    return runs


def _best_references(classic: Sequence[str], per_seat: dict) -> tuple[str | None, str | None]:
    """The best classic seat by IQM, and the best admissible one, among those on the learned seats' information:
    like with like (the preview MPC, which sees the road ahead, is no reference for a policy that does not)."""
    same_info = [c for c in classic if c not in PREVIEW_SEATS]
    best = max(same_info, key=lambda c: per_seat[c]["iqm"], default=None)
    safe = [c for c in same_info if per_seat[c]["admissible"]]
    return best, max(safe, key=lambda c: per_seat[c]["iqm"], default=None)


def _bounds(out: str, conditions: list[dict], duration_s: float, vehicle: str | None, executor: Executor | None,
            say: Callable[[str], None]) -> list[dict]:
    """Step 1: the clairvoyant bound of each condition, cached in ``out/bounds.json`` (each as it comes, so that an
    interrupted run keeps them) under its whole condition and the method's version."""
    cache_file = os.path.join(out, "bounds.json")
    cache = {}
    if os.path.isfile(cache_file):
        with open(cache_file) as f:
            cache = json.load(f)
    keys = [_bound_key(c, duration_s, vehicle) for c in conditions]
    todo = [(c, k) for c, k in zip(conditions, keys) if k not in cache]
    if todo:
        say(f"solving {len(todo)} clairvoyant bounds")

        def keep(i: int, b: dict) -> None:
            cache[todo[i][1]] = b
            write_json(cache_file, cache)
            say(f"bound {i + 1} of {len(todo)}")

        _run(executor, _bound_task, [(c, duration_s, vehicle) for c, _ in todo], done=keep)
    return [cache[k] for k in keys]


def _evaluate(setups: dict[str, list], conditions: list[dict], duration_s: float, executor: Executor | None,
              say: Callable[[str], None]) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Step 3: every seat on every condition, one batch per (seat, speed); the ride indices and end-stop contacts,
    (runs, conditions) per seat."""
    speeds = sorted({c["speed_kmh"] for c in conditions})
    groups = [[i for i, c in enumerate(conditions) if c["speed_kmh"] == v] for v in speeds]
    jobs: list[tuple] = []
    where: list[tuple] = []
    for name, runs_of in setups.items():
        for k, setup in enumerate(runs_of):
            for g in groups:
                jobs.append((setup, [conditions[i] for i in g], duration_s))
                where.append((name, k, g))
    say(f"{len(jobs)} evaluation batches ({len(setups)} seats, {len(conditions)} conditions)")
    ride = {name: np.full((len(r), len(conditions)), np.nan) for name, r in setups.items()}
    hits = {name: np.zeros((len(r), len(conditions)), int) for name, r in setups.items()}
    results = _run(executor, _seat_task, jobs, done=lambda i, r: say(f"evaluation batch {i + 1} of {len(jobs)} "
                                                                      f"({where[i][0]})"))
    for (name, k, g), res in zip(where, results):
        ride[name][k, g] = res["ride_index"]
        hits[name][k, g] = res["end_stop_hits"]
    return ride, hits


def _seat_summary(agg: dict, s: np.ndarray, ride: np.ndarray, hits: np.ndarray, passive_hits: np.ndarray,
                  valid: np.ndarray, paths: list[str] | None, trained: int) -> dict:
    """One seat's entry of ``benchmark.json``'s ``seats``: its IQM and CI (``agg``), mean, worst, admissibility
    (no more end-stop contacts than the passive seat anywhere) and a line per run (``paths``: its policy folders,
    the first ``trained`` of them trained here, whose qualified checkpoint is named)."""
    extra = hits - passive_hits[None, :]  # end-stop contacts beyond the passive seat's, per run and condition
    return {
        **agg, "mean": float(np.nanmean(s)), "worst": float(np.nanmin(s)),
        "admissible": bool(np.all(extra <= 0)),
        "per_run": [{"policy": (paths[k] if paths is not None else None),
                     "qualified_checkpoint": (_qualified(paths[k]) if paths is not None and k < trained else None),
                     "iqm": float(_iqm(s[k, valid])), "mean": float(np.nanmean(s[k])),
                     "worst": float(np.nanmin(s[k])), "admissible": bool(np.all(extra[k] <= 0)),
                     "extra_end_stop_hits": int(np.clip(extra[k], 0, None).sum())}
                    for k in range(s.shape[0])],
        "ride_index": ride.tolist(), "end_stop_hits": hits.tolist(), "scores": s.tolist()}


def _verdict(per_seat: dict, name: str, best_classic: str | None, best_safe: str | None) -> dict[str, Any]:
    """Does seat ``name`` beat the best classic seat on the same information (every run, and its CI above it), and
    the best admissible one; are all its runs admissible."""
    v: dict[str, Any] = {}
    for key, ref in (("best_classic", best_classic), ("best_admissible_classic", best_safe)):
        if ref is None:
            continue
        v[key] = {"seat": ref, "every_run_beats_it": all(r["iqm"] > per_seat[ref]["iqm"]
                                                         for r in per_seat[name]["per_run"]),
                  "ci_above_it": per_seat[name]["ci"][0] > per_seat[ref]["iqm"]}
    v["admissible_runs"] = sum(r["admissible"] for r in per_seat[name]["per_run"])
    v["passes"] = bool(best_classic is not None and v["best_classic"]["every_run_beats_it"]
                       and v["best_classic"]["ci_above_it"] and v["admissible_runs"] == len(per_seat[name]["per_run"]))
    return v


def _iqm(x: np.ndarray) -> float:
    from rliable import metrics

    return float(metrics.aggregate_iqm(np.asarray(x, float).ravel()))


def format_table(result: dict) -> str:
    """The benchmark's summary as a text table: per seat the IQM [95 % CI], mean, worst condition, per-run IQMs,
    end-stop contacts per run and whether it is admissible (never more contacts than the passive seat)."""
    lines = [f"{'seat':<14} {'IQM':>6} {'95 % CI':>16} {'mean':>6} {'worst':>6}  {'per run (IQM)':<20} hits/run  "
             "admissible"]
    for name, s in sorted(result["seats"].items(), key=lambda kv: -kv[1]["iqm"]):
        runs = " ".join(f"{r['iqm']:.3f}" + ("*" if r.get("qualified_checkpoint") is False else "")
                        for r in s["per_run"])
        h = np.asarray(s["end_stop_hits"]).sum(axis=1).mean()
        adm = f"{sum(r['admissible'] for r in s['per_run'])}/{len(s['per_run'])}"
        lines.append(f"{name:<14} {s['iqm']:6.3f} [{s['ci'][0]:6.3f}, {s['ci'][1]:6.3f}] {s['mean']:6.3f} "
                     f"{s['worst']:6.2f}  {runs:<20} {h:8.1f}  {adm}")
    ph = sum(result["passive"]["end_stop_hits"])
    lines.append(f"passive = 0 ({ph} end-stop contacts in all), clairvoyant bound = 1; {result['scored_conditions']} "
                 f"conditions; best classic seat: {result.get('best_classic')}; best admissible classic seat: "
                 f"{result.get('best_admissible_classic')}")
    if any(r.get("qualified_checkpoint") is False for s in result["seats"].values() for r in s["per_run"]):
        lines.append("* no validation checkpoint of this run qualified: scored at its least-contact checkpoint")
    for name, v in (result.get("verdict") or {}).items():
        for key in ("best_classic", "best_admissible_classic"):
            if key in v:
                lines.append(f"{name} against {v[key]['seat']}: every run beats it: {v[key]['every_run_beats_it']}; "
                             f"CI above it: {v[key]['ci_above_it']}")
        lines.append(f"{name}: admissible runs {v['admissible_runs']}; passes (beats the best classic seat on every "
                     f"run, CI above it, every run admissible): {v['passes']}")
    return "\n".join(lines)


def plot_benchmark(result: dict, path: str) -> None:
    """A figure of the scores: per seat its IQM with the 95 % CI (bar) and each run's IQM (dots), with the
    passive seat (0) and the clairvoyant limit (1) marked. Written atomically to ``path`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ridegym.files import save_figure

    seats = sorted(result["seats"], key=lambda k: result["seats"][k]["iqm"])
    fig, ax = plt.subplots(figsize=(6.5, 0.5 * len(seats) + 1.6))
    for i, name in enumerate(seats):
        s = result["seats"][name]
        lo, hi = s["ci"]
        ax.plot([lo, hi], [i, i], color="C0", lw=6, alpha=0.35, solid_capstyle="butt")
        ax.plot([s["iqm"]], [i], "o", color="C0")
        ax.plot([r["iqm"] for r in s["per_run"]], [i] * len(s["per_run"]), "k|", ms=12)
    ax.axvline(0.0, color="0.3", lw=1)
    ax.axvline(1.0, color="C3", lw=1, ls="--")
    ax.set_yticks(range(len(seats)), [n if result["seats"][n]["admissible"] else f"{n} *" for n in seats])
    ax.set_xlabel("normalised score: 0 = tuned passive seat, 1 = clairvoyant bound (-)\n"
                  "* more end-stop contacts than the passive seat on some condition (some run)", fontsize=9)
    ax.set_title(f"IQM over runs x {result['scored_conditions']} held-out conditions, 95 % bootstrap CI "
                 "(bar), each run (|)", fontsize=9)
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path)


__all__ = ["plot_benchmark", "held_out_conditions", "condition_name", "normalised_scores", "iqm_with_ci",
           "benchmark", "format_table", "DEFAULT_SPEEDS_KMH", "DEFAULT_BODY_MASS_KG", "WINDOW_START_S",
           "fallback_checkpoint"]
