"""The robust-seat evaluation report (``ridegym report``): seats compared under the uncertainty of service.

For every seat (rigid; passive suspension with its damping tuned for comfort; skyhook, LQG, full-state
LQR and the adaptive LQG, their gains tuned over the operating range; the shipped RL policy; any policy the
user names) and every road class, :func:`agents.studies.service.service_study` runs the seat under the uncertainty
it meets in service (:class:`agents.studies.service.Service`: occupant body mass and stature over the adult design
range, the 12 stiffness and damping values at 5 %, speed 40-80 km/h, the road's roughness within its ISO
8608 class through a regression gPC; the road realisation as an outer sample of seeds) and reports the
mean (with its interval over the road realisations), sigma, mean + 3 sigma, sigma split by group
(occupant, road, speed), the probability of any end-stop contact, VDV, crest factor, SEAT value, travel,
force and power. All seats see the same nodes and roads. Beside them: the clairvoyant limit per road
(nominal condition, :mod:`ridegym.apps.bounds`), and the passive seat's nominal and robust designs
(``ridegym design``, :mod:`agents.design`).

The report folder::

    report.md, report.html   the report (HTML self-contained: figures inlined, results.json linked)
    results.json             provenance (version, date, command), settings, gains, one row per seat and road,
                             checks
    fig_ride_index.png       ride index with 3-sigma bars over the comfort bands, per road and seat
    fig_pdfs.png             ride-index PDFs on the focus road (surrogate samples, KDE)
    fig_sigma.png            sigma split by group (occupant, road, speed) per seat on the focus road
    fig_psd.png              PSD of the Wb-weighted hip vertical acceleration, nominal condition
    fig_time.png             time-history excerpt: weighted acceleration, travel, force

:func:`evaluate_seats` runs the study and returns its data; :func:`write_report`
renders the data into the folder (figures, one :class:`~ridegym.apps.document.Document`
rendered to report.md and report.html, results.json); :func:`report` does both.

Units: SI throughout (ride index m/s^2, VDV m/s^1.75, travel mm in tables, force N, power W);
speed in km/h and body mass in kg at this edge. Every file is written atomically.
"""

from __future__ import annotations

import datetime
import json
import math
import os
import sys
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

import ridegym
from agents import load_policy, make_env, rollout, tune_seats
from agents.rl.policy import default_policy_path, policy_env_kwargs_or_none, policy_info
from agents.seats.catalogue import seat_names
from agents.seats.tuning import RATIO_TOLERANCE, seat_setup, shipped_gains
from agents.studies.design import load_design
from agents.studies.service import Service, service_study
from ridegym import vehicle as vehicle_mod
from ridegym.checks import integer, number
from ridegym.comfort import COMFORT_BANDS, band_probabilities, comfort_label
from ridegym.files import atomic_write_text, finite_json, read_json, replace_folder, save_figure
from ridegym.progress import Progress
from ridegym.road import check_classes
from ridegym.seat import SeatParams

from . import bounds as bounds_mod
from .document import Document

DEFAULT_SEATS = seat_names("reference", "classic", "learned")
"""The report's seats by default (the catalogue, agents.seats)."""
MODEL_SEATS = seat_names("model")
"""The model-based seats the report also knows by name (``--seats ...,mpc,mpc_preview``): not in the default list,
because the MPCs' service study costs 54 s (no road knowledge) and 73 s (0.5 s preview) on 2 cores."""
KNOWN_SEATS = seat_names()
CLASSIC_ACTIVE = seat_names("classic")
"""The classic active seats (the checks' "best classic active seat" is the best of those present)."""
BAND_COLOURS = ("#edf8e9", "#c7e9c0", "#fff3b0", "#fdd0a2", "#fdae6b", "#fc9272")
PDF_SAMPLES = 6000  # surrogate draws per seat and road for the band probabilities and the PDFs (+-0.7 %)
FULL: dict[str, Any] = {"duration_s": 30.0, "service": Service()}
"""The full report: 30 s runs (window 5-30 s), gPC of order 2, road seeds 0-2."""
QUICK: dict[str, Any] = {"duration_s": 10.0, "service": Service(order=1, road_seeds=(0, 1), oversampling=1.25)}
"""``--quick``: 10 s runs (window 2.5-10 s), gPC of order 1, road seeds 0-1: a smoke test, not a result."""


def _seat_setup(seat: str, gains: dict, trust: bool = False, vehicle: str = "sedan") -> dict:
    """Arguments of :func:`agents.studies.service.service_study` for one seat (:func:`agents.seats.tuning.seat_setup`)."""
    return seat_setup(seat, gains, vehicle, trust)


def seat_label(seat: str, labels: dict | None = None) -> str:
    """A seat's name in the report: a default seat's own; a policy's ``labels[seat]``, else the ``name`` in
    its TRAINED.json, else its folder's name."""
    if seat in KNOWN_SEATS:
        return seat
    if labels and seat in labels:
        return labels[seat]
    trained = os.path.join(seat, "TRAINED.json")
    if os.path.lexists(trained):
        name = read_json(trained, "a policy's TRAINED.json").get("name")  # a damaged card is a clear error
        if isinstance(name, str) and name.strip():
            return name.strip()
    return os.path.basename(os.path.normpath(seat))


def _nominal_run(seat: str, gains: dict, road: str, speed_kmh: float, duration_s: float, seed: int,
                 trust: bool = False, vehicle: str = "sedan") -> dict:
    """One nominal-condition run with time histories (for the PSD and time-history figures)."""
    setup = _seat_setup(seat, gains, trust, vehicle)
    env_kwargs = dict(setup["env_kwargs"], duration_s=duration_s, randomize=False, road=road, speed_kmh=speed_kmh)
    ctrl = setup["controller"]
    if seat in ("rigid", "passive"):
        env_kwargs["seat"] = seat
        ctrl = "passive"
    res = rollout("ridegym/ActiveSeat-v0", ctrl, episodes=1, seed=seed, env_kwargs=env_kwargs,
                  controller_kwargs=setup.get("controller_kwargs"), options={"road_seed": seed}, record=True)
    rec = res.pop("record")
    return {"t": rec["t"], "wb_hip": rec["weighted"][0, 0], "travel": rec["travel"][0],
            "force": rec["actuator_force"][0], "ride_index": res["ride_index"][0]}


def _check_arguments(seats, roads, focus_road: str, speed_kmh: float, duration_s, road_seed, tuning_seeds,
                     trust: bool = False, labels: dict | None = None) -> tuple:
    """Validated (seats, roads, focus road, tuning seeds), before any compute; ValueError naming the bad value.

    Every policy is loaded once (into a small environment) so that a damaged or mismatched one fails now,
    not after minutes of simulation."""
    number("duration_s", duration_s, 8.0, 3600.0, unit="s (the window starts at a quarter of it, at most 5 s)")
    integer("road_seed", road_seed, 0)
    if tuning_seeds is not None:
        tuning_seeds = [integer("tuning seed", x, 0) for x in tuning_seeds]
        if not tuning_seeds:
            raise ValueError("tuning_seeds must name at least one road seed")
    roads = check_classes(roads)
    if focus_road.upper() not in roads:
        raise ValueError(f"focus road {focus_road!r} must be one of the report's roads {roads}")
    if not (math.isfinite(speed_kmh) and 0 < speed_kmh <= 200):
        raise ValueError(f"speed {speed_kmh!r} km/h must be in (0, 200]")
    for s in seats:
        if s not in KNOWN_SEATS and not os.path.exists(s):
            if os.sep in s or s.endswith(".zip"):  # meant as a path: say what is missing
                parent = os.path.dirname(os.path.normpath(s))
                hint = (f"; {parent} is a training run whose validation never qualified a checkpoint: give the run "
                        f"folder itself" if os.path.basename(os.path.normpath(s)) == "best"
                        and os.path.isfile(os.path.join(parent, "model.zip")) else "")
                raise ValueError(f"policy {s!r}: no such folder or file{hint}")
            raise ValueError(f"seat {s!r}: choose from {', '.join(KNOWN_SEATS)} or give a policy folder/zip")
    names = [seat_label(s, labels) for s in seats]
    clash = sorted({n for n in names if names.count(n) > 1} | {n for s, n in zip(seats, names)
                                                               if s not in KNOWN_SEATS and n in KNOWN_SEATS})
    if clash:
        raise ValueError(f"seats {seats}: the name(s) {clash} are taken twice (give the policy a label)")
    for s in seats:
        if s not in KNOWN_SEATS:  # the shipped policy is checked by the tests
            own = policy_env_kwargs_or_none(s)  # its seat hardware and what it observes (preview)
            load_policy(s, make_env("ridegym/ActiveSeat-v0", 1, duration_s=1.0, randomize=False, **own), trust=trust)
    return list(seats), roads, focus_road.upper(), tuning_seeds




def _ceilings(roads, road_seed: int, speed_kmh: float, duration_s: float, window_s: tuple[float, float],
              vehicle: str, bar: Progress) -> dict:
    """Every road's clairvoyant limit at the nominal condition (from the shipped table where it has it), a stage
    of ``bar`` each."""
    ceiling, table = {}, bounds_mod.load_table()
    for road in roads:
        bar.start(f"bound road {road}")
        ceiling[road] = bounds_mod.ceiling(road, road_seed, speed_kmh, duration_s, window_s, vehicle, table)
        bar.tick(f"bound road {road} ({ceiling[road]['source']})")
    return ceiling


def _service_row(label: str, road: str, r) -> tuple[dict, np.ndarray]:
    """One results row from a :class:`agents.studies.service.ServiceResult`, and its surrogate's samples."""
    s = r.sample(PDF_SAMPLES, seed=1)
    return {"seat": label, "road": road, **r.row, "comfort": comfort_label(r.row["mean"]),
            "p_bands": band_probabilities(s)}, s


def evaluate_seats(seats: Sequence[str] = DEFAULT_SEATS, roads: str | Sequence[str] = "ABCDE",
                   speed_kmh: float = 60.0, service: Service | None = None, duration_s: float = 30.0,
                   focus_road: str = "C", road_seed: int = 0, tuning_seeds: Sequence[int] | None = None,
                   progress: bool = False, trust_policies: bool = False, vehicle: str = "sedan",
                   labels: dict | None = None, design: bool = True) -> dict:
    """The report's study on ``vehicle`` (a preset name, :data:`ridegym.vehicle.PRESETS`): every seat on every
    road under ``service`` (default :class:`agents.studies.service.Service`), the bounds, the nominal runs, the
    passive seat's nominal and robust designs (``design``; from the shipped table of ``ridegym design``).

    ``speed_kmh``, ``road_seed``: the nominal condition (the bound's, the figures'). ``labels``: policy path
    -> name. Returns the results (``settings``, ``gains``, ``rows``, ``bound``, ``design``, ``checks``,
    ``warnings``; JSON-ready) and, under ``"data"``, what the figures need.
    """
    service = service or Service()
    tuning_seeds = None if tuning_seeds is None else list(tuning_seeds)
    seats, roads, focus_road, tuning_seeds = _check_arguments(seats, roads, focus_road, speed_kmh, duration_s,
                                                              road_seed, tuning_seeds, trust_policies, labels)
    window0 = min(5.0, duration_s / 4)
    designs = load_design() if design and vehicle == "sedan" else None
    bar = Progress("report", 1 + 2 * len(seats) + len(roads) + 2 * len((designs or {}).get("designs") or {}),
                   progress)
    try:
        vehicle_mod.preset(vehicle)  # a bad name fails before any compute
        if tuning_seeds is None and vehicle == "sedan":  # the shipped gains, tuned over the operating range
            gains = shipped_gains()                        # (tools/tune_classic_seats.py, on the sedan)
            gains["tuning_road_seeds"] = None
        elif tuning_seeds is None:  # another vehicle: the shipped gains are the sedan's, so tune on this road
            tuning_seeds = [road_seed]
        if tuning_seeds is not None:
            gains = tune_seats(focus_road, speed_kmh, duration_s, tuning_seeds, vehicle=vehicle)
            gains["adaptive_lqg"] = dict(shipped_gains().get("adaptive_lqg") or {})
        bar.tick("tuning")
        study: dict[str, Any] = dict(service=service, duration_s=duration_s, window_s=(window0, None), nominal_speed_kmh=speed_kmh,
                     nominal_road_seed=road_seed)
        rows, samples, timing = [], {}, {}
        for seat in seats:
            label = seat_label(seat, labels)
            setup = _seat_setup(seat, gains, trust_policies, vehicle)
            bar.start(stage := f"{label}, {len(roads)} roads x {service.n_runs() + 1} runs")
            t0 = time.perf_counter()
            per_road = service_study(setup["controller"], roads, env_kwargs=setup["env_kwargs"],
                                     controller_kwargs=setup["controller_kwargs"], **study)
            timing[label] = round(time.perf_counter() - t0, 1)
            for road in roads:
                row, s = _service_row(label, road, per_road[road])
                rows.append(row)
                if road == focus_road:
                    samples[label] = s
            bar.tick(stage)
        nominal = {}
        for seat in seats:
            label = seat_label(seat, labels)
            bar.start(f"{label} time history")
            nominal[label] = _nominal_run(seat, gains, focus_road, speed_kmh, duration_s, road_seed, trust_policies,
                                          vehicle)
            bar.tick(f"{label} time history")
        ceiling = _ceilings(roads, road_seed, speed_kmh, duration_s, (window0, duration_s), vehicle, bar)
        rows += [_bound_row(ceiling[road]) for road in roads]
        design_res = None
        if designs:
            design_res = _design_rows(designs, roads, focus_road, study, gains, bar)
    finally:
        bar.close()
    settings = {"roads": roads, "speed_kmh": speed_kmh, "service": service.describe(),
                "duration_s": duration_s, "window_s": [window0, duration_s], "road_seed": road_seed,
                "focus_road": focus_road, "vehicle": vehicle, "seat_study_s": timing,
                "units": "SI (ride index m/s^2, VDV m/s^1.75, travel m, force N, power W); speed km/h, mass kg"}
    policies = [seat_label(x, labels) for x in seats if x not in KNOWN_SEATS]
    res: dict[str, Any] = {"settings": settings, "gains": gains, "rows": rows, "design": design_res,
           "bound": {"roads": ceiling, "scores": _scores(rows, ceiling)},
           "fmax_n": float(SeatParams().force_max),
           "checks": _checks(rows, focus_road, roads, policies),
           "rl_policy": _policy_card() if "rl" in seats else None}
    res["warnings"] = _warnings(res)
    res["data"] = {"samples": samples, "nominal": nominal}
    return res


def _design_rows(file: dict, roads: Sequence[str], focus_road: str, study: dict, gains: dict, bar) -> dict:
    """Every design of ``ridegym design``'s file (the passive seat's spring and damper, the skyhook's and the LQG's
    gain; nominal and robust) run again under this report's service study on its own road (the focus road if the
    report has not that road): the price of robustness in the nominal condition and its gain under uncertainty."""
    out: dict[str, Any] = {"source": file.get("source"), "seats": {},
           "commands": {k: v.get("command", "ridegym design") for k, v in (file.get("designs") or {}).items()}}
    for seat, d in (file.get("designs") or {}).items():
        road = d.get("road") if d.get("road") in roads else focus_road
        search = {k: v for k, v in (d.get("search") or {}).items() if k not in ("history", "grid_designs")}
        search["on_box_edge"] = sorted({e for n in ("nominal", "robust") for e in d[n].get("on_box_edge", [])})
        entry = {"road": road, "designed_on_road": d.get("road"), "search": search, "gain": d.get("gain"),
                 "designs": {}, "feasible": {n: bool(d[n].get("feasible", True)) for n in ("nominal", "robust")}}
        for name in ("nominal", "robust"):
            x = d[name]
            if seat == "passive":
                sp = SeatParams(stiffness=x["stiffness"], damping=x["damping"])
                r = service_study("passive", [road], env_kwargs={"seat_params": sp}, **study)[road]
                entry["designs"][name] = {"stiffness": x["stiffness"], "damping": x["damping"], **r.row}
            else:
                kw = {**dict(gains.get(seat) or {}), **(d.get("fixed_gains") or {}), d["gain"]: x[d["gain"]]}
                r = service_study(seat, [road], controller_kwargs=kw, **study)[road]
                entry["designs"][name] = {d["gain"]: x[d["gain"]], **r.row}
            bar.tick(f"{name} {seat} design")
        nom, rob = entry["designs"]["nominal"], entry["designs"]["robust"]
        entry["price_nominal"] = rob["nominal"]["ride_index"] / nom["nominal"]["ride_index"] - 1
        entry["gain_mean_plus_3std"] = 1 - rob["mean_plus_3std"] / nom["mean_plus_3std"]
        out["seats"][seat] = entry
    return out


def provenance(argv: Sequence[str] | None = None) -> dict:
    """Where a result came from: ridegym's version, the UTC date, the command line, the Python and platform."""
    import platform

    return {"ridegym_version": ridegym.__version__,
            "date_utc": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "command": " ".join(["ridegym", *argv]) if argv is not None else " ".join(sys.argv),
            "python": platform.python_version(), "platform": platform.platform(), "cpus": os.cpu_count()}


def report(out_dir: str, seats: Sequence[str] = DEFAULT_SEATS, policies: Sequence[str] = (),
           roads: str | Sequence[str] = "ABCDE", speed_kmh: float = 60.0, service: Service | None = None,
           duration_s: float | None = None, focus_road: str = "C", road_seed: int = 0, quick: bool = False,
           tuning_seeds: Sequence[int] | None = None, progress: bool = True, trust_policies: bool = False,
           vehicle: str = "sedan", labels: dict | None = None, argv: Sequence[str] | None = None,
           design: bool = True, calibrate: bool = False) -> dict:
    """Write the robust-seat evaluation report into ``out_dir``; returns its results dictionary.

    ``quick``: :data:`QUICK`'s settings instead of :data:`FULL`'s (``service`` and ``duration_s`` override
    either). The classic seats' gains: by default the shipped ones, tuned over the operating range on the
    sedan (:func:`agents.seats.tuning.shipped_gains`; on another vehicle they are tuned on the evaluation road
    instead); with ``tuning_seeds``, tuned on the nominal human over those road seeds of the focus road.
    ``policies``: user policy folders, scored and checked like the shipped one; ``labels``: path -> name.
    ``trust_policies``: user policies may unpickle (legacy folders; see :mod:`agents.policy`). ``argv``: the
    command line for the provenance. ``calibrate``: also time a 500 x 50 s :func:`ridegym.simulate` batch
    (the machine's speed, printed beside the report's wall time). The folder is written as a whole: into a
    new folder beside it, then swapped in (:func:`write_report`).
    """
    t_start = time.perf_counter()
    base = QUICK if quick else FULL
    service = service or base["service"]
    duration_s = base["duration_s"] if duration_s is None else duration_s
    res = evaluate_seats(list(seats) + list(policies), roads, speed_kmh, service, duration_s, focus_road,
                         road_seed, tuning_seeds, progress, trust_policies, vehicle, labels, design)
    res["settings"]["quick"] = quick
    res["provenance"] = provenance(argv)
    if calibrate:  # not part of the report's wall time
        t0 = time.perf_counter()
        res["provenance"]["simulate_500x50s_s"] = calibration()
        t_start += time.perf_counter() - t0
    write_report(res, out_dir, t_start)
    return res


def calibration() -> float:
    """Seconds for one batch of 500 runs of 50 s (passive seat, road C, 60 km/h) on this machine."""
    from ridegym import simulate

    t = time.perf_counter()
    simulate("C", np.full(500, 60.0), 50.0, seat="passive", seed=0)
    return round(time.perf_counter() - t, 1)


def write_report(res: dict, out_dir: str, t_start: float | None = None) -> None:
    """Render :func:`evaluate_seats`' results into ``out_dir``: figures, report.md, report.html, results.json.

    The files are built in a new folder beside ``out_dir`` and replace its contents in one step
    (:func:`ridegym.files.replace_folder`), with a ``MANIFEST.json`` of the complete set: an
    interrupted run leaves the old report whole. ``res["figures"]`` and ``res["wall_time_s"]``
    (from ``t_start``, a perf_counter time) are set here.
    """
    data = res.pop("data")

    def build(folder: str) -> None:
        res["figures"] = _figures(folder, res, data)
        res["wall_time_s"] = round(time.perf_counter() - t_start, 1) if t_start is not None else None
        atomic_write_text(os.path.join(folder, "results.json"),
                          json.dumps(finite_json(res), indent=1, default=_json, allow_nan=False))
        doc = _document(res)
        atomic_write_text(os.path.join(folder, "report.md"), doc.to_markdown())
        atomic_write_text(os.path.join(folder, "report.html"), doc.to_html(folder))

    replace_folder(out_dir, build)


def _json(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    return str(o)


def _policy_card() -> dict | None:
    try:
        info = policy_info(default_policy_path())
    except ValueError:
        return None
    card = {k: info[k] for k in ("algo", "timesteps", "n_envs", "seed", "base", "base_kwargs", "residual_scale")}
    trained = os.path.join(default_policy_path(), "TRAINED.json")
    if os.path.isfile(trained):
        card.update(read_json(trained, "the shipped policy's TRAINED.json"))
    return card


def _bound_row(lim: dict) -> dict:
    """The results row of the clairvoyant limit on one road (seat ``bound``): the nominal human only, so no
    spread; ``mean`` is the optimum on the (defect-corrected) linear model, ``replayed`` its force in the
    nonlinear simulator."""
    return {"seat": "bound", "road": lim["road"], "mean": lim["ride_index"], "std": 0.0,
            "mean_plus_3std": lim["ride_index"], "replayed": lim["replayed"],
            "end_stop_hits": lim["replayed_end_stop_hits"], "max_travel_m": lim["max_travel_m"], "n_runs": 1,
            "human": lim["human"]}


def _scores(rows: list[dict], ceiling: dict) -> dict:
    """Normalised score per seat and road: (passive - seat) / (passive - bound) at the bound's (nominal)
    condition, from the rows' nominal runs; 0 is the tuned passive seat, 1 the clairvoyant limit."""
    out: dict = {}
    for r in rows:
        if r["seat"] == "bound":
            continue
        pas = _row(rows, "passive", r["road"])
        lim = ceiling.get(r["road"])
        if pas is None or lim is None or not pas["nominal"]["ride_index"] > lim["ride_index"]:
            continue
        p, x = pas["nominal"]["ride_index"], r["nominal"]["ride_index"]
        out.setdefault(r["seat"], {})[r["road"]] = (p - x) / (p - lim["ride_index"])
    return out


def _row(rows, seat, road):
    for r in rows:
        if r["seat"] == seat and r["road"] == road:
            return r
    return None


def _checks(rows: list[dict], road: str, roads: Sequence[str] = (), policies: Sequence[str] = ()) -> list[dict]:
    """The acceptance checks, measured from the rows: the classic active seats and every policy (the shipped
    ``rl`` and the user's ``policies``, by label) against the passive seat on every road, the policies against
    every classic seat on the focus road ``road``."""
    out = []
    roads = list(roads) or [road]

    def check(name, ok, detail):
        out.append({"check": name, "pass": bool(ok), "detail": detail})

    def no_worse(seat_row, pas):
        return seat_row["mean"] <= pas["mean"] * (1 + RATIO_TOLERANCE)

    present = [c for c in CLASSIC_ACTIVE if _row(rows, c, road)]
    if present and _row(rows, "passive", road):
        cells, ok = [], True
        for rd in roads:
            pas = _row(rows, "passive", rd)
            best = min((_row(rows, c, rd) for c in present if _row(rows, c, rd)), key=lambda r: r["mean"])
            ok &= no_worse(best, pas)
            cells.append(f"{rd}: {best['seat']} {best['mean']:.4f} vs {pas['mean']:.4f}")
        check("the best classic active seat no worse than the tuned passive seat on every road", ok, "; ".join(cells))
    for pol in [p for p in ("rl", *policies) if _row(rows, p, road)]:
        out.extend(_policy_checks(rows, pol, road, roads, present, no_worse))
    return out


def _policy_checks(rows, pol: str, road: str, roads, classic, no_worse) -> list[dict]:
    out = []

    def check(name, ok, detail):
        out.append({"check": f"{pol}: {name}", "pass": bool(ok), "detail": detail})

    me = _row(rows, pol, road)
    pas = _row(rows, "passive", road)
    if pas:
        cells = [(rd, _row(rows, pol, rd), _row(rows, "passive", rd)) for rd in roads if _row(rows, pol, rd)]
        check("no worse than the tuned passive seat on every road", all(no_worse(a, b) for _, a, b in cells),
              "; ".join(f"{rd}: {a['mean']:.4f} vs {b['mean']:.4f}" for rd, a, b in cells))
        red = 1 - me["mean"] / pas["mean"]
        check(f"mean at least 30 % below the tuned passive seat on road {road}", red >= 0.30,
              f"{me['mean']:.4f} vs {pas['mean']:.4f} m/s^2: {100 * red:.1f} % lower")
    smooth = [rd for rd in roads if rd in "ABC" and _row(rows, pol, rd)]
    rough = [rd for rd in roads if rd not in "ABC" and _row(rows, pol, rd)]
    if smooth:
        check(f"no end-stop contact on roads {', '.join(smooth)}",
              all(_row(rows, pol, rd)["end_stop_hits"] == 0 for rd in smooth),
              "; ".join(f"{rd}: {_row(rows, pol, rd)['end_stop_hits']} hits" for rd in smooth)
              + f" over {me['n_runs']} runs each")
    if rough:
        per = {rd: _row(rows, pol, rd)["end_stop_hits"] / _row(rows, pol, rd)["n_runs"] for rd in rough}
        check(f"at most one end-stop contact per run on roads {', '.join(rough)}", all(v <= 1 for v in per.values()),
              "; ".join(f"{rd}: {v:.2f} per run" for rd, v in per.items()))
    for other in classic:
        o = _row(rows, other, road)
        check(f"below {other} on road {road} in mean and mean + 3 sigma",
              me["mean"] < o["mean"] and me["mean_plus_3std"] < o["mean_plus_3std"],
              f"mean {me['mean']:.4f} vs {o['mean']:.4f}; mean + 3 sigma {me['mean_plus_3std']:.4f} vs "
              f"{o['mean_plus_3std']:.4f} m/s^2")
    fmax = float(SeatParams().force_max)
    check("force within its limit", me["force_max_n"] <= fmax + 1e-6, f"peak {me['force_max_n']:.0f} N of {fmax:.0f} N")
    return out


# ------------------------------------------------------------------ figures
def _figures(out_dir: str, res: dict, data: dict) -> list[str]:
    """Write the report's figures; returns their file names."""
    import matplotlib

    matplotlib.use("Agg")
    rows, roads = [r for r in res["rows"] if r["seat"] != "bound"], res["settings"]["roads"]
    limits = {r["road"]: r["mean"] for r in res["rows"] if r["seat"] == "bound"}
    focus = res["settings"]["focus_road"]
    labels = list(dict.fromkeys(r["seat"] for r in rows))
    figures = {"fig_ride_index.png": _fig_ride_index(rows, roads, labels, limits),
               "fig_pdfs.png": _fig_pdfs(data["samples"], labels, focus),
               "fig_psd.png": _fig_psd(data["nominal"], labels, focus),
               "fig_time.png": _fig_time(data["nominal"], labels, focus),
               "fig_sigma.png": _fig_sigma(rows, labels, focus)}
    for name, fig in figures.items():
        save_figure(fig, os.path.join(out_dir, name))
    return list(figures)


def _fig_ride_index(rows, roads, labels, limits=None):
    """Ride index over roads, 3-sigma bars, comfort bands, the clairvoyant limit per road (``limits``)."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 4.8))
    lo_all = min([r["mean"] - 3 * r["std"] for r in rows] + list((limits or {}).values()))
    hi_all = max(r["mean"] + 3 * r["std"] for r in rows)
    ymin, ymax = max(0.02, 0.7 * lo_all), 1.4 * hi_all
    for (lo, hi, name), col in zip(COMFORT_BANDS, BAND_COLOURS):
        if hi > ymin and lo < ymax:
            ax.axhspan(max(lo, ymin), min(hi, ymax), color=col, zorder=0)
            ax.text(len(roads) - 0.45, math.sqrt(max(lo, ymin) * min(hi, ymax)), name, fontsize=7, va="center",
                    ha="right", color="0.35")
    w = 0.8 / len(labels)
    for j, lab in enumerate(labels):
        m = np.array([_row(rows, lab, rd)["mean"] for rd in roads])
        s = np.array([_row(rows, lab, rd)["std"] for rd in roads])
        x = np.arange(len(roads)) - 0.4 + w * (j + 0.5)
        ax.errorbar(x, m, yerr=3 * s, fmt="o", ms=4, capsize=3, label=lab, color=f"C{j}")
    if limits:
        xs = [i for i, rd in enumerate(roads) if rd in limits]
        ax.hlines([limits[roads[i]] for i in xs], [i - 0.42 for i in xs], [i + 0.42 for i in xs], colors="k",
                  linestyles="--", lw=1.2, label="bound (clairvoyant limit)")
    ax.set_yscale("log")
    ax.set_ylim(ymin, ymax)
    ax.set_xticks(range(len(roads)), [f"road {r}" for r in roads])
    ax.set_ylabel("BS 6841 ride index (m/s$^2$), mean +- 3 sigma")
    ax.legend(ncol=min(len(labels) + 1, 5), fontsize=8, loc="upper left")
    ax.set_title("Ride index under the uncertainty of service, per road class and seat")
    fig.tight_layout()
    return fig


def _fig_pdfs(samples, labels, focus):
    """Ride-index PDFs of the surrogates on the focus road (KDE of the samples)."""
    import matplotlib.pyplot as plt
    from scipy.stats import gaussian_kde

    fig, ax = plt.subplots(figsize=(8, 4))
    for j, lab in enumerate(labels):
        s = samples[lab]
        if np.std(s) > 0:
            xs = np.linspace(s.min(), s.max(), 300)
            dens = gaussian_kde(s)(xs)
            ax.plot(xs, dens, color=f"C{j}", label=lab)
            ax.fill_between(xs, dens, color=f"C{j}", alpha=0.15)
    ax.set_xlabel("ride index (m/s$^2$)")
    ax.set_ylabel("probability density (1/(m/s$^2$))")
    ax.set_title(f"Ride-index PDFs (gPC surrogate), road {focus}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def _fig_psd(nominal, labels, focus):
    """PSD of the Wb-weighted hip vertical acceleration of each seat's nominal run, over 0.5-40 Hz (the band
    where the weighted response lies; its vertical range from the seats' own spectra there)."""
    import matplotlib.pyplot as plt
    from scipy.signal import welch

    fig, ax = plt.subplots(figsize=(8, 4))
    lows, highs = [], []
    for j, lab in enumerate(labels):
        run = nominal[lab]
        t = run["t"]
        sel = t >= min(5.0, t[-1] / 4)
        f, p = welch(run["wb_hip"][sel], fs=1.0 / (t[1] - t[0]), nperseg=min(4096, int(sel.sum())))
        band = (f >= 0.5) & (f <= 40.0)
        if band.any() and np.any(p[band] > 0):
            lows.append(np.percentile(p[band][p[band] > 0], 2))
            highs.append(p[band].max())
        ax.loglog(f[1:], p[1:], color=f"C{j}", label=f"{lab} ({run['ride_index']:.3f} m/s$^2$)", lw=1)
    ax.set_xlim(0.5, 40.0)
    if lows:
        ax.set_ylim(0.5 * min(lows), 2.0 * max(highs))
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("PSD of Wb-weighted hip z acc. ((m/s$^2$)$^2$/Hz)")
    ax.set_title(f"Weighted seat acceleration spectra, nominal condition, road {focus}")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def _fig_time(nominal, labels, focus):
    """A 3 s excerpt of the nominal runs: weighted acceleration, travel (with the stops), force."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for j, lab in enumerate(labels):
        run = nominal[lab]
        t = run["t"]
        t0 = min(20.0, t[-1] - 3.0)
        sel = (t >= t0) & (t <= t0 + 3.0)
        axes[0].plot(t[sel], run["wb_hip"][sel], color=f"C{j}", lw=0.8, label=lab)
        axes[1].plot(t[sel], 1e3 * run["travel"][sel], color=f"C{j}", lw=0.8)
        axes[2].plot(t[sel], run["force"][sel], color=f"C{j}", lw=0.8)
    axes[0].set_ylabel("Wb-weighted hip\nz acc. (m/s$^2$)")
    axes[1].set_ylabel("seat travel (mm)")
    stroke_mm = 1e3 * SeatParams().stroke
    for y in (-stroke_mm, stroke_mm):
        axes[1].axhline(y, color="k", ls=":", lw=0.8)
    axes[2].set_ylabel("actuator force (N)")
    axes[2].set_xlabel("time (s)")
    axes[0].legend(ncol=len(labels), fontsize=7)
    fig.suptitle(f"Time-history excerpt, nominal condition, road {focus}")
    fig.tight_layout()
    return fig


def _fig_sigma(rows, labels, focus):
    """Sigma split by group (occupant, road, speed, interactions) per seat on the focus road: stacked variance
    shares scaled to sigma."""
    import matplotlib.pyplot as plt

    groups = ("occupant", "road", "speed", "interaction")
    colours = ("#4c72b0", "#dd8452", "#55a868", "#bbbbbb")
    fig, ax = plt.subplots(figsize=(9, 4))
    x = np.arange(len(labels))
    bottom = np.zeros(len(labels))
    for g, col in zip(groups, colours):
        # each group's part of sigma in proportion to its variance share (the shares add up to 1)
        part = np.array([_row(rows, lab, focus)["variance_share"][g] * _row(rows, lab, focus)["std"]
                         for lab in labels])
        ax.bar(x, part, 0.6, bottom=bottom, label=g, color=col)
        bottom += part
    ax.set_xticks(x, labels)
    ax.set_ylabel("sigma of the ride index (m/s$^2$),\nsplit by variance share")
    ax.set_title(f"What the ride-index spread comes from, road {focus} (occupant, road, speed)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


# ----------------------------------------------------------------- document
def _headline(res) -> tuple[list[str], list[list[str]]]:
    focus = res["settings"]["focus_road"]
    head = ["seat", "mean (m/s^2)", "95 % CI of mean", "sigma", "mean + 3 sigma", "vs passive", "comfort (mean)",
            "P(end-stop)", "max travel (mm)", "VDV (m/s^1.75)", "crest factor", "SEAT (%)", "F rms (N)",
            "power (W)"]
    pas = _row(res["rows"], "passive", focus)
    body = []
    for r in res["rows"]:
        if r["road"] != focus:
            continue
        if r["seat"] == "bound":
            vs = f"{100 * (r['mean'] / pas['nominal']['ride_index'] - 1):+.1f} %*" if pas else ""
            body.append(["bound (clairvoyant, nominal condition)", f"{r['mean']:.4f}", "-", "-", "-", vs,
                         comfort_label(r["mean"]), "-", f"{1e3 * r['max_travel_m']:.1f}", "-", "-", "-", "-", "-"])
            continue
        vs = f"{100 * (r['mean'] / pas['mean'] - 1):+.1f} %" if pas else ""
        body.append([r["seat"], f"{r['mean']:.4f}", f"{r['ci_mean'][0]:.4f}-{r['ci_mean'][1]:.4f}", f"{r['std']:.4f}",
                     f"{r['mean_plus_3std']:.4f}", vs, r["comfort"], f"{r['p_endstop']:.3f}",
                     f"{1e3 * r['max_travel_m']:.1f}", f"{r['vdv']:.3f}", f"{r['crest_factor']:.1f}",
                     f"{r['seat_value_pct']:.0f}", f"{r['force_rms_n']:.0f}", f"{r['power_mean_w']:.1f}"])
    return head, body


def _sigma_table(res) -> tuple[list[str], list[list[str]]]:
    """Sigma by group and the end-stop probability, every seat and road."""
    head = ["seat", "road", "sigma", "occupant", "road (roughness + realisation)", "speed", "interactions",
            "occupant share of variance", "P(end-stop) [95 % CI]", "hits per run", "LOO error"]
    body = []
    for r in res["rows"]:
        if r["seat"] == "bound":
            continue
        g, sh = r["std_by_group"], r["variance_share"]
        body.append([r["seat"], r["road"], f"{r['std']:.4f}", f"{g['occupant']:.4f}", f"{g['road']:.4f}",
                     f"{g['speed']:.4f}", f"{g['interaction']:.4f}", f"{100 * sh['occupant']:.1f} %",
                     f"{r['p_endstop']:.3f} [{r['p_endstop_ci'][0]:.3f}, {r['p_endstop_ci'][1]:.3f}]",
                     f"{r['hits_per_run']:.2f}", f"{r['loo_error']:.3f}"])
    return head, body


def _all_roads(res) -> tuple[list[str], list[list[str]]]:
    roads = res["settings"]["roads"]
    seats = list(dict.fromkeys(r["seat"] for r in res["rows"]))
    head = ["seat"] + [f"road {r}" for r in roads]

    def cell(row):
        if row is None:
            return ""
        if row["seat"] == "bound":
            hits = f", {row['end_stop_hits']} hits" if row["end_stop_hits"] else ""
            return f"{row['mean']:.3f} (replayed {row['replayed']:.3f}{hits})"
        p = f" (P(end-stop) {row['p_endstop']:.2f})" if row["p_endstop"] else ""
        return f"{row['mean']:.3f} +- {3 * row['std']:.3f}{p}"

    body = [[s] + [cell(_row(res["rows"], s, r)) for r in roads] for s in seats]
    return head, body


def _warnings(res) -> list[str]:
    """Seats that reach the end-stops on some road."""
    out = []
    for r in res["rows"]:
        if r["end_stop_hits"] and r["seat"] != "bound":
            out.append(f"{r['seat']} on road {r['road']}: end-stop contact in {100 * r['p_endstop']:.1f} % of the "
                       f"{r['n_runs']} runs ({r['hits_per_run']:.2f} hits per run), maximum travel "
                       f"{1e3 * r['max_travel_m']:.0f} mm, ride index {r['mean']:.3f} m/s^2")
    return out


def _intro(res) -> str:
    s = res["settings"]
    sv = s["service"]
    m, st, v = sv["body_mass_kg"]["range"], sv["stature_m"]["range"], sv["speed_kmh"]["range"]
    return (f"Vehicle {s.get('vehicle', 'sedan')} (ridegym.vehicle). Roads {', '.join(s['roads'])} (ISO 8608); "
            f"{s['duration_s']:g} s runs, ride index over {s['window_s'][0]:g}-{s['window_s'][1]:g} s (BS 6841, "
            f"root-sum-of-squares of the five weighted components). Every seat meets the uncertainty of service "
            f"(agents.service): occupant body mass uniform {m[0]:g}-{m[1]:g} kg and stature {st[0]:g}-{st[1]:g} m "
            f"(the occupant scaled, ridegym.human.scaled; a range of one value is that occupant), the 12 "
            f"stiffness and damping values " + (f"Gaussian at {100 * sv['stiffness_damping']['cov']:g} %"
                                                if sv['stiffness_damping']['cov'] > 0 else "fixed")
            + f", speed uniform {v[0]:g}-{v[1]:g} km/h, the road's Gd(n0) "
            f"{sv['road_gd']['dist']} ({sv['road_gd']['range']}), through a regression gPC of order "
            f"{sv['gpc_order']} ({sv['index_set']}); the road realisation is the outer sample, seeds "
            f"{', '.join(map(str, sv['road_seeds']))} (the 95 % interval of the mean is over them). The nominal "
            f"condition (the bound's, the figures'): the model's reference occupant, the class's roughness, "
            f"{s['speed_kmh']:g} km/h, road seed {s['road_seed']}. " + _tuning_text(res)
            + (" Quick mode: a smoke test, not a result." if s["quick"] else ""))


def _tuning_text(res) -> str:
    s, g = res["settings"], res["gains"]
    values = (f"passive damping {g['passive']['damping']:.0f} N s/m, skyhook c_sky {g['skyhook']['c_sky']:.0f} N s/m, "
              f"LQG q_travel {g['lqg']['q_travel']:.0f}, LQR q_travel {g['lqr']['q_travel']:.0f}; the adaptive LQG "
              f"(occupant-aware, falls back to the passive seat where the stroke runs short) with its defaults, on the "
              f"passive seat's damper")
    seeds = g.get("tuning_road_seeds")
    if seeds is None:
        n = len((g.get("tuning") or {}).get("conditions") or [])
        own = ", with the gains of the file's [adaptive_lqg] table" if g.get("adaptive_lqg") else ""
        return ("The classic seats' gains are the shipped ones (agents/configs/classic_seats.toml, "
                "tools/tune_classic_seats.py): the passive damper tuned for comfort on road C at 60 km/h, the active "
                f"seats tuned over the operating range ({n} conditions of road class, speed and occupant on a road "
                "seed that is not the report's), each no worse than the passive seat anywhere if any candidate is, "
                f"else the lowest mean ride index relative to it: {values}{own}.")
    hind = seeds == [s["road_seed"]]
    return (f"Seats tuned for comfort on the nominal human over road {s['focus_road']} seed(s) "
            f"{', '.join(map(str, seeds))} ({'the evaluation road itself: the best hit-free gains in hindsight' if hind else 'held out from the evaluation road'}; "
            f"lowest mean ride index, no end-stop hit allowed): {values}.")


def _document(res: dict) -> Document:
    """The report's text, tables and figures, in reading order (rendered to Markdown and HTML)."""
    focus = res["settings"]["focus_road"]
    doc = Document("Robust-seat evaluation report")
    doc.para(_intro(res))
    doc.heading(f"Headline: road {focus}, under the uncertainty of service")
    doc.table(*_headline(res))
    doc.para("Columns: mean, its 95 % interval over the road realisations, sigma and mean + 3 sigma of the ride "
             "index (m/s^2); vs passive: the mean against the tuned passive seat's (* the bound's against the "
             "passive seat's nominal run); comfort: BS 6841 / ISO 2631-1 Annex C band of the mean; P(end-stop): "
             "the probability of any end-stop contact in a run; max travel: the largest over all runs; VDV: "
             "vibration dose value of the five components (ISO 2631-1's measure where the crest factor exceeds "
             "9); crest factor: peak over r.m.s. of the weighted acceleration, the largest component's; SEAT: "
             "seat-surface over floor weighted vertical r.m.s. (ISO 10326-1); F rms: actuator force; power: "
             "mean actuator power (+: delivered).")
    if res["checks"]:
        doc.heading("Checks (measured here, on every road)")
        doc.bullets([("info" if c["pass"] is None else ("PASS" if c["pass"] else "FAIL"),
                      f"{c['check']}: {c['detail']}") for c in res["checks"]])
    if res.get("rl_policy"):
        p = res["rl_policy"]
        keep = {k: v for k, v in p.items() if k in ("algo", "timesteps", "n_envs", "seed", "base", "residual_scale",
                                                    "wall_s", "command", "note")}
        doc.para("The shipped RL policy (agents/policies/rl; TRAINED.json has the rest): "
                 + ", ".join(f"{k} = {v}" for k, v in keep.items()) + ".")
    doc.heading("All roads: mean +- 3 sigma (m/s^2)")
    doc.table(*_all_roads(res))
    if res["warnings"]:
        doc.para("End-stop warnings: on these roads the seat reaches its end-stops somewhere in the range of "
                 "service (an LQ controller whose model knows no end-stops can then fall into a saturated limit "
                 "cycle, which is what a ride index far above the passive seat's means):")
        doc.bullets(res["warnings"])
    doc.image("fig_ride_index.png")
    doc.heading("Where the spread comes from: sigma by group")
    doc.para("Sigma split by group (m/s^2): the square root of each group's closed Sobol variance (its inputs "
             "alone and among themselves), the road group including the road realisation's share (the variance "
             "of the seeds' means); interactions: the terms that mix groups. The variances add up to sigma's "
             "square. LOO error: the gPC's leave-one-out error relative to the variance, the worst seed's.")
    doc.table(*_sigma_table(res))
    doc.image("fig_sigma.png")
    if res.get("design") and res["design"].get("seats"):
        _design_section(doc, res["design"])
    if res.get("bound"):
        roads = res["settings"]["roads"]
        lim = res["bound"]["roads"]
        src = sorted({lim[r].get("source", "solved") for r in roads})
        doc.heading("The ceiling: the clairvoyant limit and normalised scores")
        doc.para("The limit (ridegym.bound) is the best force any active seat could apply on the road, knowing it "
                 "in advance: the optimum on the linearised model with the weighting filters, travel within 95 % "
                 "of the stroke, force within its limit, for the nominal condition. Its force replayed in the "
                 "nonlinear simulator gives the second line. Score = (passive - seat) / (passive - limit) at the "
                 "nominal condition (each seat's nominal run): 0 is the tuned passive seat, 1 the limit, below 0 "
                 "worse than passive. The limits come from "
                 + (" and ".join("the shipped table (ridegym/apps/data/bounds.json, tools/solve_bounds.py)"
                                 if x == "table" else "a solve in this run" for x in src)) + ".")
        head = ["", *[f"road {r}" for r in roads]]
        body = [["limit (linear model)", *[f"{lim[r]['ride_index']:.4f}" for r in roads]],
                ["limit replayed", *[f"{lim[r]['replayed']:.4f}" + (f" ({lim[r]['replayed_end_stop_hits']} hits)"
                                                                    if lim[r]["replayed_end_stop_hits"] else "")
                                     for r in roads]]]
        for seat, sc in res["bound"]["scores"].items():
            body.append([f"score: {seat}", *[f"{sc[r]:+.2f}" if r in sc else "" for r in roads]])
        doc.table(head, body)
    doc.heading("Ride-index distributions")
    doc.image("fig_pdfs.png")
    doc.heading(f"Comfort-band probabilities (road {focus})")
    names = [b[2] for b in COMFORT_BANDS]
    doc.table(["seat"] + names, [[r["seat"]] + [f"{r['p_bands'][n]:.3f}" for n in names]
                                 for r in res["rows"] if r["road"] == focus and r["seat"] != "bound"])
    doc.para("Bands of BS 6841 / ISO 2631-1 Annex C; they overlap in the standard, so each band here runs from "
             "its lower edge to the next band's lower edge.")
    doc.heading("Spectra and time histories (nominal condition)")
    doc.image("fig_psd.png")
    doc.image("fig_time.png")
    pv = res.get("provenance") or {}
    wall = res.get("wall_time_s")
    cal = pv.get("simulate_500x50s_s")
    doc.heading("Provenance")
    doc.para(f"ridegym {pv.get('ridegym_version', '?')}, {pv.get('date_utc', '?')}, command: "
             f"{pv.get('command', '?')}; Python {pv.get('python', '?')} on {pv.get('platform', '?')} "
             f"({pv.get('cpus', '?')} CPUs). "
             + (f"Wall time {wall:.0f} s" if wall is not None else "")
             + (f"; a 500 x 50 s simulate batch took {cal:.1f} s on this machine (ratio {wall / cal:.1f})"
                if cal and wall is not None else "") + ".")
    doc.link("results.json", "results.json", "Data, settings, seeds and provenance: ")
    return doc


def _design_section(doc: Document, d: dict) -> None:
    doc.heading("Robust design: nominal against robust, under the uncertainty of service")
    p_max = next(iter(d["seats"].values()))["search"].get("p_endstop_max", 0.01) if d["seats"] else 0.01
    doc.para("For each seat, the nominal design is the best for the nominal condition alone (its travel within 95 % "
             "of the stroke there); the robust design minimises mean + 3 sigma under the uncertainty of service "
             f"with the end-stop probability at most {p_max:g} (the {100 * (1 - p_max):g}th percentile of the runs' "
             "travel within 98 % of the stroke): a service gPC per candidate inside scipy.optimize (ridegym design, "
             "agents.design; the designs "
             "come from agents/configs/robust_designs.json, written by ridegym design: "
             + "; ".join(f"{k}: {v}" for k, v in d.get("commands", {}).items()) + "). "
             "Both are run here, under the same uncertainty and runs as the seats above, on the road they were "
             "designed for (the focus road if this report has not that road). A nominal design that breaks the "
             "end-stop bound can show a lower mean + 3 sigma than the robust one: it buys it with end-stop "
             "contacts (its P(end-stop) says how often). Design variables: the passive seat's spring k (N/m) and damper c (N s/m); the skyhook's "
             "sky damping c_sky (N s/m); the LQG's travel weight q_travel (its other gains the shipped ones).")
    head = ["seat (road)", "design", "design variables", "nominal condition (m/s^2)", "mean", "sigma",
            "mean + 3 sigma", "P(end-stop)"]
    body, notes = [], []
    for seat, e in d["seats"].items():
        for name in ("nominal", "robust"):
            x = e["designs"][name]
            var = (f"k {x['stiffness']:.0f}, c {x['damping']:.0f}" if seat == "passive"
                   else f"{e['gain']} {x[e['gain']]:.4g}")
            label = name if e["feasible"].get(name, True) else f"{name} (end-stop bound not met: the closest)"
            body.append([f"{seat} ({e['road']})", label, var, f"{x['nominal']['ride_index']:.4f}", f"{x['mean']:.4f}",
                         f"{x['std']:.4f}", f"{x['mean_plus_3std']:.4f}", f"{x['p_endstop']:.3f}"])
        edge = e["search"].get("on_box_edge") or []
        notes.append(f"{seat}: robustness costs {100 * e['price_nominal']:+.1f} % in the nominal condition and changes "
                     f"mean + 3 sigma by {-100 * e['gain_mean_plus_3std']:+.1f} %"
                     + (f" (on the design box's edge in {', '.join(edge)})" if edge else ""))
    doc.table(head, body)
    doc.bullets(notes)
