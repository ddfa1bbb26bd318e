"""The robust-seat evaluation report (``ridegym report``): seats compared under human uncertainty.

For every seat (rigid; passive suspension with its damping tuned for comfort on
the nominal human; skyhook, LQG and full-state LQR tuned the same way; the
shipped RL policy; any policy the user names) and every road class, the gPC
module (:func:`agents.score`) computes the mean and sigma of the BS 6841 ride index
under uncertainty about the occupant (default: the 12 stiffness and damping
values, Gaussian, sigma 5 %), mean + 3 sigma, the probability of each comfort
band (from the surrogate), Sobol indices, seat travel, end-stop hits, r.m.s.
and peak force and mean power. All seats see the same road realisation (road
seed) and the same humans (gPC nodes).

The report folder::

    report.md, report.html   the report (HTML self-contained: figures inlined)
    results.json             settings, tuned gains, one row per seat and road, checks
    fig_ride_index.png       ride index with 3-sigma bars over the comfort bands, per road and seat
    fig_pdfs.png             ride-index PDFs on the focus road (surrogate samples, KDE)
    fig_psd.png              PSD of the Wb-weighted hip vertical acceleration, nominal human
    fig_time.png             time-history excerpt: weighted acceleration, travel, force
    fig_sobol.png            total Sobol indices per seat on the focus road

:func:`evaluate_seats` runs the study and returns its data; :func:`write_report`
renders the data into the folder (figures, one :class:`~ridegym.apps.document.Document`
rendered to report.md and report.html, results.json); :func:`report` does both.

Units: SI throughout (ride index m/s^2, travel mm in tables, force N, power W);
speed in km/h at this edge. Every file is written atomically.
"""

from __future__ import annotations

import json
import math
import os
import time
from typing import Sequence

import numpy as np

from agents import load_policy, make_env, rollout, score, tune_seats
from agents.policy import default_policy_path, policy_info
from agents.tuning import RATIO_TOLERANCE, seat_setup, shipped_gains
from ridegym.clairvoyant import bound
from ridegym import vehicle as vehicle_mod
from ridegym.checks import integer, number
from ridegym.comfort import COMFORT_BANDS, band_probabilities, comfort_label
from ridegym.files import atomic_write_text, replace_folder, save_figure
from ridegym.human import STIFFNESS_DAMPING
from ridegym.road import ROAD_CLASSES
from ridegym.seat import SeatParams

from .document import Document

DEFAULT_SEATS = ("rigid", "passive", "skyhook", "lqg", "lqr", "adaptive_lqg", "rl")
CLASSIC_ACTIVE = ("skyhook", "lqg", "lqr", "adaptive_lqg")
"""The classic active seats (the checks' "best classic active seat" is the best of those present)."""
BAND_COLOURS = ("#edf8e9", "#c7e9c0", "#fff3b0", "#fdd0a2", "#fdae6b", "#fc9272")
PDF_SAMPLES = 20000  # surrogate draws per seat for the band probabilities and the PDFs


def _seat_setup(seat: str, gains: dict, trust: bool = False, vehicle: str = "sedan") -> dict:
    """Arguments of :func:`agents.score` for one seat (:func:`agents.tuning.seat_setup`) on ``vehicle``."""
    return seat_setup(seat, gains, vehicle, trust)


def seat_label(seat: str) -> str:
    if seat in DEFAULT_SEATS:
        return seat
    return os.path.basename(os.path.normpath(seat))


def _nominal_run(seat: str, gains: dict, road: str, speed_kmh: float, duration_s: float, seed: int,
                 trust: bool = False, vehicle: str = "sedan") -> dict:
    """One nominal-human run with time histories (for the PSD and time-history figures)."""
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


def _check_arguments(seats, roads, focus_road: str, speed_kmh: float, cov: float, tuning_seeds, order, duration_s,
                     robust_cov, road_seed, trust: bool = False) -> tuple:
    """Validated (seats, roads, focus road, tuning seeds), before any compute; ValueError naming the bad value.

    Every policy is loaded once (into a small environment) so that a damaged or mismatched one fails now,
    not after minutes of simulation."""
    integer("order", order, 1, 6)
    number("duration_s", duration_s, 4.0, 3600.0, unit="s (the window starts at a quarter of it, at most 5 s)")
    number("robust_cov", robust_cov, 0.0, 0.5, low_open=True)
    integer("road_seed", road_seed, 0)
    if tuning_seeds is not None:
        tuning_seeds = [integer("tuning seed", x, 0) for x in tuning_seeds]
        if not tuning_seeds:
            raise ValueError("tuning_seeds must name at least one road seed")
    roads = [str(r).upper() for r in roads]
    bad = [r for r in roads if r not in ROAD_CLASSES]
    if bad or not roads:
        raise ValueError(f"roads {bad or roads}: choose ISO 8608 classes from {', '.join(ROAD_CLASSES)}")
    if focus_road.upper() not in roads:
        raise ValueError(f"focus road {focus_road!r} must be one of the report's roads {roads}")
    if not (math.isfinite(speed_kmh) and 0 < speed_kmh <= 200):
        raise ValueError(f"speed {speed_kmh!r} km/h must be in (0, 200]")
    if not (math.isfinite(cov) and 0 < cov < 0.5):
        raise ValueError(f"cov={cov!r} must be in (0, 0.5)")
    for s in seats:
        if s not in DEFAULT_SEATS and not os.path.exists(s):
            raise ValueError(f"seat {s!r}: choose from {', '.join(DEFAULT_SEATS)} or give a policy folder/zip")
    if len({seat_label(s) for s in seats}) != len(seats):
        raise ValueError(f"seats {seats}: two seats have the same name")
    for s in seats:
        if s not in DEFAULT_SEATS or s == "rl":
            load_policy(s, make_env("ridegym/ActiveSeat-v0", 1, duration_s=1.0, randomize=False), trust=trust)
    return list(seats), roads, focus_road.upper(), tuning_seeds


class _Progress:
    """A tqdm bar over the study's stages (or nothing)."""

    def __init__(self, total: int, enabled: bool):
        self.bar = None
        if enabled:
            from tqdm.auto import tqdm

            self.bar = tqdm(total=total, desc="report", leave=False)

    def tick(self, what: str) -> None:
        if self.bar is not None:
            self.bar.set_postfix_str(what)
            self.bar.update(1)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _score_row(seat: str, road: str, r: dict, samples: np.ndarray) -> dict:
    """One results row from :func:`agents.score`'s output and the surrogate's samples."""
    pr = r["per_road"][0]
    return {"seat": seat_label(seat), "road": road, "mean": r["mean"], "std": r["std"],
            "mean_plus_3std": r["mean_plus_3std"], "comfort": comfort_label(r["mean"]),
            "p_bands": band_probabilities(samples), "sobol_total": pr["sobol_total"],
            "loo_error": pr["loo_error"], "n_runs": r["n_runs"],
            "max_travel_m": r["max_travel_worst_m"], "mean_max_travel_m": r["max_travel_m"],
            "end_stop_hits": r["end_stop_hits"], "force_rms_n": r["force_rms_n"],
            "force_max_n": r["force_max_n"], "power_mean_w": r["power_mean_w"]}


def evaluate_seats(seats: Sequence[str] = DEFAULT_SEATS, roads: str | Sequence[str] = "ABCDE",
                   speed_kmh: float = 60.0, cov: float = 0.05, uncertain: Sequence[str] | None = None,
                   order: int = 2, duration_s: float = 50.0, focus_road: str = "C", robust_cov: float = 0.15,
                   road_seed: int = 0, tuning_seeds: Sequence[int] | None = None,
                   progress: bool = False, trust_policies: bool = False, vehicle: str = "sedan") -> dict:
    """The report's study: tune the classic seats, score every seat on every road, nominal runs, on
    ``vehicle`` (a preset name, :data:`ridegym.vehicle.PRESETS`).

    Returns the results (``settings``, ``gains``, ``rows``, ``robustness``,
    ``checks``, ``warnings``; JSON-ready) and, under ``"data"``, what the figures
    need (surrogate samples on the focus road, nominal time histories).
    """
    tuning_seeds = None if tuning_seeds is None else list(tuning_seeds)
    seats, roads, focus_road, tuning_seeds = _check_arguments(seats, roads, focus_road, speed_kmh, cov, tuning_seeds,
                                                              order, duration_s, robust_cov, road_seed, trust_policies)
    uncertain = list(uncertain or STIFFNESS_DAMPING)
    window0 = min(5.0, duration_s / 4)
    robust_pair = "rl" in seats and "skyhook" in seats
    bar = _Progress(1 + len(seats) * len(roads) + len(seats) + 2 * robust_pair + len(roads), progress)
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
    common = dict(uncertain=uncertain, speed_kmh=speed_kmh, duration_s=duration_s, order=order,
                  road_seeds=(road_seed,), window_start_s=window0)
    rows, samples = [], {}
    for road in roads:
        for seat in seats:
            r = score(cov=cov, road=road, **common, **_seat_setup(seat, gains, trust_policies, vehicle))
            s = r["per_road"][0]["surrogate"].sample(PDF_SAMPLES, seed=1)
            rows.append(_score_row(seat, road, r, s))
            if road == focus_road:
                samples[seat_label(seat)] = s
            bar.tick(f"{seat_label(seat)} road {road}")
    nominal = {}
    for seat in seats:
        nominal[seat_label(seat)] = _nominal_run(seat, gains, focus_road, speed_kmh, duration_s, road_seed,
                                                 trust_policies, vehicle)
        bar.tick(f"{seat_label(seat)} time history")
    robust = None
    if robust_pair:
        robust = {}
        for seat in ("rl", "skyhook"):
            r = score(cov=robust_cov, road=focus_road, **common, **_seat_setup(seat, gains, vehicle=vehicle))
            robust[seat] = {"mean": r["mean"], "std": r["std"], "mean_plus_3std": r["mean_plus_3std"],
                            "end_stop_hits": r["end_stop_hits"], "cov": robust_cov}
            bar.tick(f"{seat} at sigma {robust_cov:g}")
    ceiling = {}
    for road in roads:
        ceiling[road] = _ceiling(road, speed_kmh, duration_s, road_seed, window0, vehicle)
        rows.append(_bound_row(ceiling[road]))
        bar.tick(f"bound road {road}")
    bar.close()
    settings = {"roads": roads, "speed_kmh": speed_kmh, "uncertain": uncertain, "cov": cov, "dist": "normal",
                "gpc_order": order, "gpc_grid": "regression" if len(uncertain) > 3 else "collocation",
                "duration_s": duration_s, "window_s": [window0, duration_s], "road_seed": road_seed,
                "focus_road": focus_road, "vehicle": vehicle,
                "units": "SI (ride index m/s^2, travel m, force N, power W)"}
    res = {"settings": settings, "gains": gains, "rows": rows, "robustness": robust,
           "bound": {"roads": ceiling, "scores": _scores(rows, ceiling)},
           "fmax_n": float(SeatParams().force_max),
           "checks": _checks(rows, focus_road, robust, roads, [seat_label(x) for x in seats if x not in DEFAULT_SEATS]),
           "rl_policy": _policy_card() if "rl" in seats else None}
    res["warnings"] = _warnings(res)
    res["data"] = {"samples": samples, "nominal": nominal}
    return res


def report(out_dir: str, seats: Sequence[str] = DEFAULT_SEATS, policies: Sequence[str] = (),
           roads: str | Sequence[str] = "ABCDE", speed_kmh: float = 60.0, cov: float = 0.05,
           uncertain: Sequence[str] | None = None, order: int | None = None, duration_s: float | None = None,
           focus_road: str = "C", robust_cov: float = 0.15, road_seed: int = 0, quick: bool = False,
           tuning_seeds: Sequence[int] | None = None, progress: bool = True, trust_policies: bool = False,
           vehicle: str = "sedan") -> dict:
    """Write the robust-seat evaluation report into ``out_dir``; returns its results dictionary.

    ``quick``: gPC of order 1 (26 runs per seat and road for the 12 parameters)
    over 20 s instead of order 2 (182 runs) over 50 s. ``robust_cov``: the
    sigma of the robustness check (RL against skyhook beyond the training spread).
    The classic seats' gains: by default the shipped ones, tuned over the operating range on the sedan
    (:func:`agents.tuning.shipped_gains`; on another vehicle they are tuned on the evaluation road
    instead); with ``tuning_seeds``, tuned on the nominal human over those road seeds of the focus road
    (``[road_seed]``: the evaluation road itself, the best hit-free gains in hindsight). ``trust_policies``: user policies may unpickle
    (legacy folders; see :mod:`agents.policy`). The folder is written as a whole: into a new folder
    beside it, then swapped in (:func:`write_report`).
    """
    t_start = time.perf_counter()
    order = (1 if quick else 2) if order is None else order
    duration_s = (20.0 if quick else 50.0) if duration_s is None else duration_s
    res = evaluate_seats(list(seats) + list(policies), roads, speed_kmh, cov, uncertain, order, duration_s, focus_road,
                         robust_cov, road_seed, tuning_seeds, progress, trust_policies, vehicle)
    res["settings"]["quick"] = quick
    write_report(res, out_dir, t_start)
    return res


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
        atomic_write_text(os.path.join(folder, "results.json"), json.dumps(res, indent=1, default=_json))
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
        with open(trained) as f:
            card.update(json.load(f))
    return card


def _ceiling(road: str, speed_kmh: float, duration_s: float, seed: int, window0: float, vehicle: str) -> dict:
    """The clairvoyant limit (``ridegym.bound``) of the nominal human on the report's road, and its replay."""
    b = bound(road=road, seed=seed, speed_kmh=speed_kmh, duration_s=duration_s, window_s=(window0, duration_s),
              vehicle=vehicle)
    rep = b.replay()
    return {"seat": "bound", "road": road, "ride_index": b.ride_index, "replayed": float(rep.ride_index[0]),
            "replayed_end_stop_hits": int(rep.end_stop_hits[0]), "max_travel_m": float(rep.max_travel_m[0]),
            "converged": b.converged, "human": "nominal (the seed's)"}


def _bound_row(lim: dict) -> dict:
    """The results row of the clairvoyant limit on one road (seat ``bound``): the nominal human only, so no
    spread; ``mean`` is the optimum on the (defect-corrected) linear model, ``replayed`` its force in the
    nonlinear simulator."""
    return {"seat": "bound", "road": lim["road"], "mean": lim["ride_index"], "std": 0.0,
            "mean_plus_3std": lim["ride_index"], "replayed": lim["replayed"],
            "end_stop_hits": lim["replayed_end_stop_hits"], "max_travel_m": lim["max_travel_m"], "n_runs": 1,
            "human": lim["human"]}


def _scores(rows: list[dict], ceiling: dict) -> dict:
    """Normalised score per seat and road: (passive - seat) / (passive - bound), from the rows' means;
    0 is the tuned passive seat, 1 the clairvoyant limit."""
    out: dict = {}
    for r in rows:
        if r["seat"] == "bound":
            continue
        pas = _row(rows, "passive", r["road"])
        lim = ceiling.get(r["road"])
        if pas is None or lim is None or not pas["mean"] > lim["ride_index"]:
            continue
        out.setdefault(r["seat"], {})[r["road"]] = (pas["mean"] - r["mean"]) / (pas["mean"] - lim["ride_index"])
    return out


def _row(rows, seat, road):
    for r in rows:
        if r["seat"] == seat and r["road"] == road:
            return r
    return None


def _checks(rows: list[dict], road: str, robust: dict | None, roads: Sequence[str] = (),
            policies: Sequence[str] = ()) -> list[dict]:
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
    if robust and _row(rows, "rl", road):
        a, b = robust["rl"], robust["skyhook"]
        check(f"rl better than skyhook for humans at sigma {100 * a['cov']:.0f} %",
              a["mean"] < b["mean"] and a["mean_plus_3std"] < b["mean_plus_3std"],
              f"mean {a['mean']:.4f} vs {b['mean']:.4f}; mean + 3 sigma {a['mean_plus_3std']:.4f} vs "
              f"{b['mean_plus_3std']:.4f} m/s^2; rl hits {a['end_stop_hits']}")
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
               "fig_sobol.png": _fig_sobol(rows, labels, focus)}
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
    ax.set_title("Ride index under human uncertainty, per road class and seat")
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
    """PSD of the Wb-weighted hip vertical acceleration of each seat's nominal run."""
    import matplotlib.pyplot as plt
    from scipy.signal import welch

    fig, ax = plt.subplots(figsize=(8, 4))
    for j, lab in enumerate(labels):
        run = nominal[lab]
        t = run["t"]
        sel = t >= min(5.0, t[-1] / 4)
        f, p = welch(run["wb_hip"][sel], fs=1.0 / (t[1] - t[0]), nperseg=4096)
        ax.loglog(f[1:], p[1:], color=f"C{j}", label=f"{lab} ({run['ride_index']:.3f} m/s$^2$)", lw=1)
    ax.set_xlim(0.3, 80)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("PSD of Wb-weighted hip z acc. ((m/s$^2$)$^2$/Hz)")
    ax.set_title(f"Weighted seat acceleration spectra, nominal human, road {focus}")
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
    fig.suptitle(f"Time-history excerpt, nominal human, road {focus}")
    fig.tight_layout()
    return fig


def _fig_sobol(rows, labels, focus):
    """Total Sobol indices of the human parameters per seat on the focus road."""
    import matplotlib.pyplot as plt

    names = list(rows[0]["sobol_total"])
    fig, ax = plt.subplots(figsize=(9, 4))
    w = 0.8 / len(labels)
    for j, lab in enumerate(labels):
        st = _row(rows, lab, focus)["sobol_total"]
        ax.bar(np.arange(len(names)) - 0.4 + w * (j + 0.5), [st[n] for n in names], w, label=lab, color=f"C{j}")
    ax.set_xticks(range(len(names)), names)
    ax.set_ylabel("total Sobol index")
    ax.set_title(f"Which human parameters drive the ride-index spread (road {focus})")
    ax.legend(fontsize=8, ncol=len(labels))
    fig.tight_layout()
    return fig


# ----------------------------------------------------------------- document
def _headline(res) -> tuple[list[str], list[list[str]]]:
    focus = res["settings"]["focus_road"]
    head = ["seat", "mean (m/s^2)", "sigma", "mean + 3 sigma", "vs passive", "comfort (mean)", "P(not uncomf.)",
            "max travel (mm)", "end-stop hits", "F rms (N)", "F peak (N)", "power (W)"]
    pas = _row(res["rows"], "passive", focus)
    body = []
    for r in res["rows"]:
        if r["road"] != focus:
            continue
        vs = f"{100 * (r['mean'] / pas['mean'] - 1):+.1f} %" if pas else ""
        if r["seat"] == "bound":
            body.append(["bound (clairvoyant, nominal human)", f"{r['mean']:.4f}", "-", "-", vs, comfort_label(r["mean"]),
                         "-", f"{1e3 * r['max_travel_m']:.1f}", f"{r['end_stop_hits']} (replayed)", "-", "-", "-"])
            continue
        body.append([r["seat"], f"{r['mean']:.4f}", f"{r['std']:.2e}", f"{r['mean_plus_3std']:.4f}", vs, r["comfort"],
                     f"{r['p_bands']['not uncomfortable']:.3f}", f"{1e3 * r['max_travel_m']:.1f}",
                     str(r["end_stop_hits"]), f"{r['force_rms_n']:.0f}", f"{r['force_max_n']:.0f}",
                     f"{r['power_mean_w']:.1f}"])
    return head, body


def _all_roads(res) -> tuple[list[str], list[list[str]]]:
    roads = res["settings"]["roads"]
    seats = list(dict.fromkeys(r["seat"] for r in res["rows"]))
    head = ["seat"] + [f"road {r}" for r in roads]

    def cell(row):
        if row is None:
            return ""
        hits = f" ({row['end_stop_hits']} hits)" if row["end_stop_hits"] else ""
        if row["seat"] == "bound":
            return f"{row['mean']:.3f} (replayed {row['replayed']:.3f}{hits})"
        return f"{row['mean']:.3f} +- {3 * row['std']:.3f}{hits}"

    body = [[s] + [cell(_row(res["rows"], s, r)) for r in roads] for s in seats]
    return head, body


def _warnings(res) -> list[str]:
    """Seats that reach the end-stops on some road (their gains were tuned on the focus road)."""
    out = []
    for r in res["rows"]:
        if r["end_stop_hits"] and r["seat"] != "bound":
            out.append(f"{r['seat']} on road {r['road']}: {r['end_stop_hits']} end-stop hits over {r['n_runs']} "
                       f"runs, maximum travel {1e3 * r['max_travel_m']:.0f} mm, ride index {r['mean']:.3f} m/s^2")
    return out


def _intro(res) -> str:
    s = res["settings"]
    g = res["gains"]
    return (f"Vehicle {s.get('vehicle', 'sedan')} (ridegym.vehicle). "
            f"Roads {', '.join(s['roads'])} (ISO 8608) at {s['speed_kmh']:g} km/h, road seed {s['road_seed']} for "
            f"every seat; {s['duration_s']:g} s runs, ride index over {s['window_s'][0]:g}-{s['window_s'][1]:g} s "
            f"(BS 6841, root-sum-of-squares of the five weighted components). Human uncertainty: "
            f"{len(s['uncertain'])} parameters ({', '.join(s['uncertain'])}), Gaussian, sigma {100 * s['cov']:g} % "
            f"of nominal; gPC of order {s['gpc_order']} by {s['gpc_grid']}. " + _tuning_text(res)
            + (" Quick mode." if s["quick"] else ""))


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
    doc.heading(f"Headline: road {focus}")
    doc.table(*_headline(res))
    if res["checks"]:
        doc.heading("Checks (measured here, on every road)")
        doc.bullets([("info" if c["pass"] is None else ("PASS" if c["pass"] else "FAIL"),
                      f"{c['check']}: {c['detail']}") for c in res["checks"]])
    if res.get("rl_policy"):
        p = res["rl_policy"]
        doc.para("The shipped RL policy: " + ", ".join(f"{k} = {v}" for k, v in p.items()) + ".")
    doc.heading("All roads: mean +- 3 sigma (m/s^2)")
    doc.table(*_all_roads(res))
    if res["warnings"]:
        doc.para(f"End-stop warnings. The gains were tuned on road {focus}; on these roads the seat reaches its "
                 "end-stops (an LQ controller whose model knows no end-stops can then fall into a saturated "
                 "limit cycle, which is what a ride index far above the passive seat's means):")
        doc.bullets(res["warnings"])
    doc.image("fig_ride_index.png")
    if res.get("bound"):
        roads = res["settings"]["roads"]
        lim = res["bound"]["roads"]
        doc.heading("The ceiling: the clairvoyant limit and normalised scores")
        doc.para("The limit (ridegym.bound) is the best force any active seat could apply on the road, knowing it "
                 "in advance: the optimum on the linearised model with the weighting filters, travel within 95 % "
                 "of the stroke, force within its limit, for the nominal human. Its force replayed in the "
                 "nonlinear simulator gives the second line. Score = (passive - seat) / (passive - limit), from "
                 "the means above: 0 is the tuned passive seat, 1 the limit, below 0 worse than passive.")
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
    doc.heading("Spectra and time histories (nominal human)")
    doc.image("fig_psd.png")
    doc.image("fig_time.png")
    doc.heading("Sensitivity: total Sobol indices")
    doc.image("fig_sobol.png")
    if res["robustness"]:
        doc.heading("Robustness beyond the training spread")
        doc.table(["seat", "sigma", "mean", "sd", "mean + 3 sigma", "end-stop hits"],
                  [[k, f"{100 * v['cov']:.0f} %", f"{v['mean']:.4f}", f"{v['std']:.2e}",
                    f"{v['mean_plus_3std']:.4f}", str(v["end_stop_hits"])] for k, v in res["robustness"].items()])
    wall = res.get("wall_time_s")
    doc.para((f"Wall time {wall:.0f} s. " if wall is not None else "") + "Data: results.json.")
    return doc
