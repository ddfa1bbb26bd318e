"""The ``ridegym`` command line.

Units at this edge: speed in km/h, everything else SI (m, s, N, N/m, N s/m).
Errors are printed as one line on stderr with exit status 2, no traceback.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys
import threading
import time
import warnings
from typing import Any

import numpy as np

from agents import CONTROLLERS, closed_loop, open_loop, rollout
from agents.rl.config import ALGOS
from agents.seats.catalogue import ACTIVE_REFERENCES
from uq import Uncertain, gpc, mcs, n_terms

from .. import comfort, human, road
from .. import vehicle as vehicle_mod
from ..envs import ENV_IDS
from ..files import check_output, save_figure
from ..plant import COUPLINGS
from ..progress import heartbeat, is_terminal
from ..seat import SEAT_KINDS
from ..simulation import HUMAN_MODELS, nominal_value, simulate
from .report import DEFAULT_SEATS, MODEL_SEATS, report
from .reproduce import reproduce


def _parse_set(items: list[str]) -> dict[str, float]:
    out = {}
    for item in items or []:
        if "=" not in item:
            raise ValueError(f"--set {item!r}: expected NAME=VALUE, e.g. --set k1=70000")
        name, value = item.split("=", 1)
        try:
            v = float(value)
        except ValueError:
            raise ValueError(f"--set {item!r}: value {value!r} is not a number") from None
        if not math.isfinite(v):
            raise ValueError(f"--set {item!r}: value must be finite")
        out[name.strip()] = v
    return out


def _progress() -> bool:
    """Progress bars only on a terminal (in a log, the lines of ridegym.progress)."""
    return is_terminal()


def _trust(args, controller: str | None) -> dict:
    """``{"trust": True}`` for a policy path with --trust-policy, else nothing."""
    if getattr(args, "trust_policy", False) and controller and controller not in CONTROLLERS:
        return {"trust": True}
    return {}


def _road_arg(text: str):
    if os.path.isfile(text):
        return road.from_csv(text)
    low = text.lower()
    if low == "bump":
        return road.bump()
    if low == "pothole":
        return road.pothole()
    return text


def _plot(res, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = res.t
    fig, axes = plt.subplots(4, 1, figsize=(10, 10), sharex=True)
    for i, c in enumerate(comfort.COMPONENTS):
        axes[0].plot(t, res.weighted[0, i] * c.factor, lw=0.6, label=f"{c.name} ({c.weighting} x {c.factor:g})")
    axes[0].set_ylabel("weighted acc. x factor\n(m/s$^2$)")
    axes[0].legend(fontsize=7, ncol=2, loc="upper right")
    where = ", ".join(res.config["road"]) if res.config["road"] else res.config["rig"]
    axes[0].set_title(f"ride index {res.ride_index[0]:.3f} m/s$^2$ ({res.comfort[0]})\n"
                      f"{where}, {res.config['speed_kmh']:g} km/h, {res.config['seat']} seat, "
                      f"{res.config['human']} human, {res.config['coupling']} coupling", fontsize=10)
    axes[1].plot(t, res.accelerations[0, 0], lw=0.6, label="hip vertical")
    axes[1].plot(t, res.accelerations[0, 1], lw=0.6, label="hip fore-aft")
    axes[1].set_ylabel("acceleration (m/s$^2$)")
    axes[1].legend(fontsize=7)
    axes[2].plot(t, res.seat_load[0], lw=0.6, label="occupant load on seat")
    axes[2].set_ylabel("force (N)")
    axes[2].legend(fontsize=7)
    axes[3].plot(t, 1e3 * res.floor_z[0], lw=0.6, label="floor vertical")
    axes[3].plot(t, 1e3 * res.travel[0], lw=0.6, label="seat travel")
    axes[3].set_ylabel("displacement (mm)")
    axes[3].set_xlabel("time (s)")
    axes[3].legend(fontsize=7)
    for ax in axes:
        w0, w1 = res.config["window_s"]
        ax.axvspan(w0, w1, color="0.95", zorder=-1)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path)


def _num(v, spec: str) -> str:
    """A number formatted, or "not finite" (a diverged run's values are None in the summary)."""
    return "not finite" if v is None else format(v, spec)


def cmd_simulate(args) -> int:
    params = _parse_set(args.set)
    t0 = time.perf_counter()
    res = simulate(road=_road_arg(args.road), speed_kmh=args.speed, duration_s=args.duration,
                   seat=args.seat, human=args.human, coupling=args.coupling, seed=args.seed,
                   params=params or None, window_s=_window(args),
                   combine=args.combine, dt_s=args.dt, record=bool(args.plot), vehicle=args.vehicle,
                   human_params=human.preset(args.human_preset), ride_components=args.ride_components)
    wall = time.perf_counter() - t0
    for m in res.messages:
        print(f"ridegym: warning: {m}", file=sys.stderr)
    if args.plot:
        _plot(res, args.plot)
    out = res.summary()
    out["wall_time_s"] = wall
    if args.json:
        print(json.dumps(out))
    else:
        print(f"road {out['road'][0] if out['road'] else out['rig']}, {args.speed:g} km/h, {args.vehicle}, "
              f"{args.seat} seat, {args.human} {args.human_preset} human, {args.coupling} coupling, "
              f"window {out['window_s'][0]:g}-{out['window_s'][1]:g} s")
        for c in comfort.WEIGHTED_CHANNELS:
            if c.name in out["components"]:
                print(f"  {c.name:<20s} {c.weighting}  x{c.factor:<5g} {_num(out['components'][c.name], '8.4f')} "
                      f"{c.unit if c.factor == 1 else 'm/s^2'}")
        print(f"  {'overall (' + args.combine + ')':<33s} {_num(out['ride_index'], '8.4f')} m/s^2  ({out['comfort']})")
        crest = [v for v in out["crest_factor"].values() if v is not None]
        print(f"  VDV overall {_num(out['vdv_overall'], '.3f')} m/s^1.75; max crest factor "
              f"{_num(max(crest) if crest else None, '.2f')}")
        fw = out["floor_wrms"]
        print(f"  floor under the seat (weighted r.m.s.): vertical {_num(fw['floor_vertical'], '.4f')}, "
              f"fore-aft {_num(fw['floor_fore_aft'], '.4f')} m/s^2, pitch {_num(fw['seat_pitch'], '.4f')} rad/s^2; "
              f"SEAT value {_num(out['seat_value_pct'], '.1f')} %")
        if args.seat != "rigid":
            travel = None if out["max_travel_m"] is None else 1e3 * out["max_travel_m"]
            print(f"  seat travel max {_num(travel, '.1f')} mm, end-stop hits {out['end_stop_hits']}")
        print(f"  wall time {wall:.2f} s" + (f"; plot written to {args.plot}" if args.plot else ""))
    return 1 if any(res.diverged) else 0


def cmd_vehicle(args) -> int:
    v = vehicle_mod.preset(args.preset)
    modes = vehicle_mod.modes(v)
    out = {"preset": args.preset, "modes": [{"name": m.name, "frequency_hz": m.frequency_hz,
                                             "damped_frequency_hz": m.damped_frequency_hz,
                                             "damping_ratio": m.damping_ratio} for m in modes]}
    if args.json:
        print(json.dumps(out))
        return 0
    op = vehicle_mod.OPERATION[args.preset]
    print(f"vehicle {args.preset}: body {v.body_mass:g} kg, pitch inertia {v.pitch_inertia:g} kg m^2, wheelbase "
          f"{v.wheelbase:.3f} m, {'rigid axles (tyres only)' if v.rigid_axles else 'suspended axles'}; "
          f"operation: roads {', '.join(op.road_classes)} at {op.speed_kmh[0]:g}-{op.speed_kmh[1]:g} km/h")
    print(f"  {'mode':<16s} {'undamped Hz':>11s} {'damped Hz':>10s} {'damping ratio':>14s}")
    for m in modes:
        print(f"  {m.name:<16s} {m.frequency_hz:11.3f} {m.damped_frequency_hz:10.3f} {m.damping_ratio:14.3f}")
    print("  (linear model of the empty vehicle; SI inside, Hz here)")
    return 0


def cmd_bound(args) -> int:
    from ..clairvoyant import bound
    from ..files import atomic_write_text

    t0 = time.perf_counter()
    b = bound(road=args.road, seed=args.seed, speed_kmh=args.speed, duration_s=args.duration,
              window_s=_window(args), vehicle=args.vehicle, stroke_fraction=args.stroke_fraction,
              human=human.preset(args.human_preset))
    wall = time.perf_counter() - t0
    rep = b.replay()
    out: dict[str, Any] = {"ride_index": b.ride_index, "replayed_ride_index": float(rep.ride_index[0]),
           "replayed_end_stop_hits": int(rep.end_stop_hits[0]), "replayed_max_travel_m": float(rep.max_travel_m[0]),
           "window_s": list(b.window_s), "force_dt_s": b.dt_s, "force_rms_n": float(np.sqrt(np.mean(b.force ** 2))),
           "converged": b.converged, "iterations": b.iterations, "refinements": b.refinements, "wall_time_s": wall,
           "units": {"ride_index": "m/s^2", "force": "N", "travel": "m"}}
    if args.out:
        t = b.dt_s * np.arange(b.force.size)
        atomic_write_text(args.out, "t_s,force_n,travel_m\n" + "".join(
            f"{ti:.6f},{fi:.9g},{xi:.9g}\n" for ti, fi, xi in zip(t, b.force, b.travel)))
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"clairvoyant limit: road {args.road} seed {args.seed}, {args.speed:g} km/h, {args.vehicle}, "
          f"window {b.window_s[0]:g}-{b.window_s[1]:g} s, travel within {100 * args.stroke_fraction:g} % of the stroke")
    model = f"the linear model, {b.refinements} defect correction(s)" if b.refinements else "the linear model"
    print(f"  ride index {b.ride_index:.4f} m/s^2 on {model}; replayed in the nonlinear simulator "
          f"{out['replayed_ride_index']:.4f} m/s^2 ({out['replayed_end_stop_hits']} end-stop hits, max travel "
          f"{1e3 * out['replayed_max_travel_m']:.1f} mm)")
    print(f"  force r.m.s. {out['force_rms_n']:.0f} N at {1 / b.dt_s:g} Hz; "
          f"{'converged' if b.converged else 'NOT converged'} in {b.iterations} iterations, {wall:.1f} s"
          + (f"; force history written to {args.out}" if args.out else ""))
    return 0


def cmd_human(args) -> int:
    base = human.preset(args.preset)
    if args.body_mass is not None or args.stature is not None:
        base = human.scaled(args.body_mass, args.stature, base)
    h = human.with_values(base, _parse_set(args.set))
    m = human.modes(h)
    F = human.static_forces(h)
    f = np.linspace(0.5, 20.0, 3901)
    am = np.abs(human.apparent_mass(f, h))
    k = int(np.argmax(am))
    out: dict[str, Any] = {
        "posture_deg": {"thigh": math.degrees(h.theta1_ref), "trunk": math.degrees(h.theta2_ref),
                        "head": math.degrees(h.theta3_ref)},
        "mass_kg": h.mass,  # the seated mass: the model's three bodies
        "body_mass_kg": human.body_mass(h),
        "static_spring_forces_n": {"k1": F[0], "k2": F[1], "k3": F[2], "k4": F[3]},
        "static_torques_nm": {"kT1": F[4], "kT2": F[5]},
        "natural_frequencies_hz": [float(x) for x in m.frequencies_hz],
        "damped_frequencies_hz": [float(x) for x in m.damped_frequencies_hz],
        "damping_ratios": [float(x) for x in m.damping_ratios],
        "apparent_mass_peak_hz": float(f[k]),
        "apparent_mass_peak_kg": float(am[k]),
    }
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"reference posture: thigh {out['posture_deg']['thigh']:.1f} deg, trunk "
          f"{out['posture_deg']['trunk']:.1f} deg, head {out['posture_deg']['head']:.1f} deg from the horizontal")
    print(f"body mass {human.body_mass(h):.1f} kg (modelled seated mass {h.mass:.2f} kg); "
          f"static spring forces (tension +) k1..k4 "
          + ", ".join(f"{x:.1f}" for x in F[:4]) + f" N; hip/neck torques {F[4]:.2f}, {F[5]:.2f} N m")
    print("undamped natural frequencies (rigid seat): " + ", ".join(f"{x:.2f}" for x in m.frequencies_hz) + " Hz")
    print("underdamped modes: " + ", ".join(f"{fd:.2f} Hz (zeta {z:.2f})" for fd, z in
                                           zip(m.damped_frequencies_hz, m.damping_ratios)))
    print(f"vertical apparent mass peak: {am[k]:.1f} kg at {f[k]:.2f} Hz ({am[k] / h.mass:.2f} x static)")
    return 0


def cmd_rollout(args) -> int:
    env_kwargs = dict(road=args.road, speed_kmh=args.speed, duration_s=args.duration,
                      randomize=bool(args.randomize), human=args.human, vehicle=args.vehicle)
    ctrl_kwargs = _trust(args, args.controller)
    for item in args.gain or []:
        k, v = _parse_set([item]).popitem()
        ctrl_kwargs[k] = v
    t0 = time.perf_counter()
    res = rollout(args.env, args.controller, episodes=args.episodes, seed=args.seed, env_kwargs=env_kwargs,
                  controller_kwargs=ctrl_kwargs,
                  window_s=_window(args) if args.window_start is None else (args.window_start, None))
    res["wall_time_s"] = time.perf_counter() - t0
    if args.json:
        print(json.dumps(res))
        return 0
    print(f"{args.controller} on {args.env}: road {args.road}, {args.speed:g} km/h, {args.duration:g} s, "
          f"{args.episodes} episode(s), {'randomised' if args.randomize else 'nominal'} human, seed {args.seed}")
    for i, r in enumerate(res["ride_index"]):
        print(f"  episode {i}: ride index {r:.4f} m/s^2, max travel {1e3 * res['max_travel_m'][i]:.1f} mm, "
              f"end-stop hits {res['end_stop_hits'][i]}, force r.m.s. {res['force_rms_n'][i]:.0f} N")
    print(f"  mean {res['ride_index_mean']:.4f} +- {res['ride_index_std']:.4f} m/s^2 "
          f"({comfort.comfort_label(res['ride_index_mean'])}); wall {res['wall_time_s']:.1f} s")
    return 0


def cmd_uq(args) -> int:

    names = [n.strip() for n in args.uncertain.split(",") if n.strip()]
    if not names:
        raise ValueError("--uncertain needs at least one parameter name, e.g. k1,k3")
    if not args.cov > 0:
        raise ValueError(f"--cov {args.cov} must be > 0")
    if args.order < 1:
        raise ValueError(f"--order {args.order} must be >= 1")
    unc = [Uncertain(n, nominal_value(n, args.vehicle), args.cov, args.dist) for n in names]
    model: Any
    if args.controller:
        model = closed_loop(args.controller, road=args.road, speed_kmh=args.speed, duration_s=args.duration,
                            seed=args.seed, window_s=_window(args),
                            controller_kwargs=_trust(args, args.controller) or None,
                            env_kwargs={"vehicle": args.vehicle})
    else:
        model = open_loop(road=args.road, speed_kmh=args.speed, seat=args.seat, duration_s=args.duration,
                          window_s=_window(args), seed=args.seed,
                          vehicle=args.vehicle)
    t0 = time.perf_counter()
    if args.method == "gpc":
        terms = n_terms(len(unc), args.order)
        if args.grid == "regression" and args.oversampling * terms < terms:
            raise ValueError(f"--oversampling {args.oversampling} gives fewer runs than the {terms} terms")
        surrogate = gpc(model, unc, order=args.order, method=args.grid, oversampling=args.oversampling,
                  batch_size=args.batch_size, progress=_progress(), checkpoint=args.checkpoint)
        out: dict[str, Any] = {"method": "gpc", "grid": args.grid, "order": args.order, "mean": surrogate.mean,
                               "std": surrogate.std, "n_runs": surrogate.n_runs, "sobol_first": surrogate.sobol_first(),
                               "sobol_total": surrogate.sobol_total(),
                               "loo_error": None if not np.isfinite(surrogate.loo_error) else surrogate.loo_error}
    else:
        need = 2
        if args.samples < need:
            raise ValueError(f"--samples {args.samples} must be >= {need}")
        res = mcs(model, unc, samples=args.samples, seed=args.seed, qmc=args.method == "qmc",
                  batch_size=args.batch_size, progress=_progress(), checkpoint=args.checkpoint)
        out = {"method": args.method, "mean": res.mean, "std": res.std, "n_runs": res.n_runs,
               "ci_mean": list(res.ci_mean), "ci_std": list(res.ci_std)}
    out.update(wall_time_s=time.perf_counter() - t0, uncertain=names, cov=args.cov, dist=args.dist,
               road=args.road, speed_kmh=args.speed, seat=args.controller or args.seat, units="m/s^2")
    if args.json:
        print(json.dumps(out))
    else:
        print(f"{out['method']} over {', '.join(names)} ({args.dist}, cov {args.cov:g}) on road {args.road} at "
              f"{args.speed:g} km/h, seat {out['seat']}: ride index mean {out['mean']:.5f}, std {out['std']:.3e} "
              f"m/s^2 from {out['n_runs']} runs in {out['wall_time_s']:.1f} s")
        for k in ("ci_mean", "ci_std", "sobol_first", "sobol_total", "loo_error"):
            if k in out:
                print(f"  {k}: {out[k]}")
    return 0


def cmd_reproduce(args) -> int:
    res = reproduce(args.out, quick=args.quick, progress=_progress())
    print(f"report written to {args.out}/report.md ({res['wall_time_s']:.0f} s)")
    for k, v in res["table3"].items():
        print(f"  {k:<4} mean {v['mean']:.4f} sd {v['std']:.3e}   (paper {v['paper_mean']:.4f}, {v['paper_std']:.2e})")
    return 0


def cmd_train(args) -> int:
    from agents.rl.config import TrainConfig, default_config
    from agents.training.loop import train

    if args.config:
        cfg = TrainConfig.from_toml(args.config)
    elif args.resume and os.path.isfile(os.path.join(args.out, "config.toml")):
        cfg = TrainConfig.from_toml(os.path.join(args.out, "config.toml"))
    else:
        cfg = default_config(args.algo or "ppo")
    if args.algo and args.algo != cfg.algo:
        if args.config:
            raise ValueError(f"--algo {args.algo} contradicts algo = {cfg.algo!r} in {args.config}")
        cfg = default_config(args.algo)
    for name, value in (("env_id", args.env), ("timesteps", args.timesteps), ("n_envs", args.n_envs),
                        ("seed", args.seed)):
        if value is not None:
            setattr(cfg, name, value)
    cfg.validate()
    print(f"training {cfg.algo} on {cfg.env_id} ({cfg.n_envs} environments, {cfg.timesteps} steps, seed "
          f"{cfg.seed}, base {cfg.base or 'none'}) into {args.out}", file=sys.stderr)
    res = train(cfg, args.out, resume=args.resume, progress=not (args.json and _progress()))  # lines in a log
    if args.json:
        print(json.dumps(res))
    else:
        what = {"mean": "ride index (m/s^2)", "mean+worst": "ride index mean + worst (m/s^2)",
                "ratio": "ride index / passive seat's", "ratio+worst": "ride index / passive seat's, mean + worst"}
        best = os.path.join(args.out, "best")
        if os.path.isfile(os.path.join(best, "model.zip")):
            where = f"policy folder {best} (final model in {args.out})"
        else:  # no validation checkpoint qualified (a short run, or every one had more contacts than passive)
            where = (f"no validation checkpoint qualified, so there is no {best}: the final model is the policy "
                     f"folder {args.out}")
        print(f"done: {res['timesteps']} steps in {res['wall_s']:.0f} s; best validation {what[res['select']]} "
              f"{res['best_score']}; {where}")
    return 0


def _roads(text: str) -> str:
    """``--roads`` as road letters: ``CDE``, ``C,D,E`` and ``C D E`` are the same."""
    return "".join(text.replace(",", " ").split())


def _float_list(text: str, what: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ValueError(f"{what} {text!r}: expected comma-separated numbers, e.g. 40,80,110") from None


def cmd_benchmark(args) -> int:
    from agents.rl.config import TrainConfig, default_config
    from agents.studies.benchmark import benchmark, format_table, held_out_conditions, plot_benchmark
    from uq import local_processes, stop_processes

    recipe = None
    if not args.no_train:
        recipe = TrainConfig.from_toml(args.config) if args.config else default_config("ppo")
        if args.timesteps is not None:
            recipe.timesteps = args.timesteps
        recipe.validate()
    conds = held_out_conditions(_roads(args.roads), _float_list(args.speeds, "--speeds"),
                                _float_list(args.masses, "--masses"))
    workers = args.workers
    if workers is not None and workers < 1:
        raise ValueError(f"--workers {workers} must be >= 1")
    pool = local_processes(workers) if workers and workers > 1 else None
    try:
        seats = [x.strip() for x in args.seats.split(",") if x.strip()]
        res = benchmark(args.out, recipe, _int_list(args.seeds), policies=args.policy or (), conditions=conds,
                        classic=seats,
                        duration_s=args.duration, executor=pool, train_executor=pool, reps=args.reps,
                        progress=not args.json)
    except BaseException:  # Ctrl-C, SIGTERM or an error: the workers are stopped, not awaited
        if pool is not None:
            stop_processes(pool)
            pool = None
        raise
    finally:
        if pool is not None:
            pool.shutdown(cancel_futures=True)
    plot_benchmark(res, os.path.join(args.out, "benchmark.png"))
    print(json.dumps({k: res[k] for k in ("best_classic", "verdict", "wall_s") if k in res}) if args.json
          else format_table(res) + f"\n{args.out}/benchmark.json, {args.out}/benchmark.png")
    return 0


def _int_list(text: str) -> list[int]:
    try:
        return [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ValueError(f"{text!r}: expected comma-separated integers, e.g. 101,102,103") from None


def _range_arg(text: str, name: str) -> tuple[float, float]:
    try:
        lo, hi = (float(x) for x in text.split(","))
    except ValueError:
        raise ValueError(f"--{name} {text!r}: expected LOW,HIGH, e.g. 55,100") from None
    return lo, hi


def _service(args):
    """The report's and design's :class:`agents.studies.service.Service` from the command line (None: the default)."""
    from .report import FULL, QUICK

    base = (QUICK if getattr(args, "quick", False) else FULL)["service"]
    kw = {}
    if args.mass_range:
        kw["body_mass_kg"] = _range_arg(args.mass_range, "mass-range")
    if args.speed_range:
        kw["speed_kmh"] = _range_arg(args.speed_range, "speed-range")
    if args.road_seeds:
        kw["road_seeds"] = tuple(_int_list(args.road_seeds))
    if args.cov is not None:
        kw["human_cov"] = args.cov
    if args.order is not None:
        kw["order"] = args.order
    if not kw:
        return base
    from dataclasses import replace

    return replace(base, **kw)


def _labels(args) -> dict:
    labels = list(args.label or [])
    pols = list(args.policy or [])
    if len(labels) > len(pols):
        raise ValueError(f"--label given {len(labels)} times for {len(pols)} --policy: one label per policy, "
                         f"in the same order")
    return dict(zip(pols, labels))


def cmd_report(args) -> int:
    seats = [x.strip() for x in args.seats.split(",") if x.strip()]
    res = report(args.out, seats=seats, policies=args.policy or (), roads=_roads(args.roads), speed_kmh=args.speed,
                 service=_service(args), duration_s=args.duration, focus_road=args.focus_road,
                 road_seed=args.seed, quick=args.quick, progress=True,
                 tuning_seeds=_int_list(args.tuning_seeds) if args.tuning_seeds else None,
                 trust_policies=args.trust_policy, vehicle=args.vehicle, labels=_labels(args),
                 argv=["report", *(args.argv or [])], calibrate=args.calibrate, design=not args.no_design)
    focus = res["settings"]["focus_road"]
    cal = res["provenance"].get("simulate_500x50s_s")
    print(f"report written to {args.out}/report.md and report.html ({res['wall_time_s']:.0f} s"
          + (f"; a 500 x 50 s simulate batch: {cal:.1f} s, ratio {res['wall_time_s'] / cal:.1f}" if cal else "")
          + f"); road {focus} under the uncertainty of service:")
    print(f"  {'seat':<14} {'mean':>8} {'sigma':>8} {'mean+3sd':>9} {'P(stop)':>8} {'occupant':>9}  (ride index, m/s^2;"
          f" occupant: its share of the variance)")
    for r in res["rows"]:
        if r["road"] == focus and r["seat"] != "bound":
            print(f"  {r['seat']:<14} {r['mean']:8.4f} {r['std']:8.4f} {r['mean_plus_3std']:9.4f} "
                  f"{r['p_endstop']:8.3f} {100 * r['variance_share']['occupant']:8.1f}%")
        elif r["road"] == focus:
            print(f"  {'bound':<14} {r['mean']:8.4f}  (nominal condition)")
    d = res.get("design")
    for seat, e in ((d or {}).get("seats") or {}).items():
        nom, rob = e["designs"]["nominal"], e["designs"]["robust"]
        print(f"  {seat} design on road {e['road']}: mean+3sd nominal {nom['mean_plus_3std']:.4f} (P(stop) "
              f"{nom['p_endstop']:.3f}), robust {rob['mean_plus_3std']:.4f} (P(stop) {rob['p_endstop']:.3f}); "
              f"nominal condition {100 * e['price_nominal']:+.1f} %")
    for c in res["checks"]:
        mark = "info" if c["pass"] is None else ("PASS" if c["pass"] else "FAIL")
        print(f"  {mark}: {c['check']}: {c['detail']}")
    for w in res["warnings"]:
        print(f"  end-stop warning: {w}")
    return 0


def cmd_design(args) -> int:
    from agents.studies.design import (
        DESIGN_ROADS,
        GAIN_BOX,
        merge_design,
        robust_gain_design,
        robust_passive_design,
        write_design,
    )

    seats = [x.strip() for x in args.seats.split(",") if x.strip()]
    bad = [x for x in seats if x != "passive" and x not in GAIN_BOX]
    if bad or not seats:
        raise ValueError(f"--seats {args.seats!r}: choose from passive, {', '.join(GAIN_BOX)}")
    svc = _service(args)
    if not 0 <= args.p_endstop < 1:
        raise ValueError(f"--p-endstop {args.p_endstop!r} must be in [0, 1)")
    if args.duration is not None and not 6.0 <= args.duration <= 3600.0:
        raise ValueError(f"--duration {args.duration:g} must be in [6, 3600] s (each run is scored from 5 s)")
    common = dict(p_endstop_max=args.p_endstop, duration_s=30.0 if args.duration is None else args.duration,
                  max_evaluations=args.evaluations)
    out = args.out
    results = {}
    for seat in seats:
        road = args.road or DESIGN_ROADS[seat]
        if seat == "passive":
            results[seat] = robust_passive_design(road, svc, grid=args.grid, progress=True, **common)
        else:
            results[seat] = robust_gain_design(seat, road, svc, progress=True,
                                               **{**common, "max_evaluations": min(args.evaluations, 8)})
        command = " ".join(["ridegym design", *(args.argv or [])])
        results[seat]["command"] = command
        # kept as it goes; the file's other seats stay
        write_design(merge_design(results, out), out, command="ridegym design (each seat's command is in its design)")
        r = results[seat]
        print(f"{seat} on road {road} ({r['search']['wall_s']:.0f} s, {r['search']['runs']} runs):", flush=True)
        for name in ("nominal", "robust"):
            d = r[name]
            what = (f"k {d['stiffness']:7.0f} N/m  c {d['damping']:6.0f} N s/m" if seat == "passive"
                    else f"{r['gain']} {d[r['gain']]:9.1f}")
            print(f"  {name:<8} {what}  nominal condition {d['nominal']:.4f}  mean {d['mean']:.4f}  sigma "
                  f"{d['std']:.4f}  mean+3sd {d['mean_plus_3std']:.4f}  P(end-stop) {d['p_endstop']:.3f}"
                  + (f"  (on the box edge: {', '.join(d['on_box_edge'])})" if d["on_box_edge"] else "")
                  + ("  (its end-stop bound cannot be met: the closest design)" if not d.get("feasible", True) else ""))
        print(f"  price of robustness in the nominal condition {100 * r['price_nominal']:+.1f} %; mean + 3 sigma "
              f"{-100 * r['gain_mean_plus_3std']:+.1f} %")
    print(f"designs written to {out}")
    return 0


def _window(args):
    """``--window START END`` as (start, end) s, or ``"auto"`` (ridegym.comfort.default_window) when not given."""
    return "auto" if args.window is None else (args.window[0], args.window[1])


def _add_run_arguments(p, road_help: str) -> None:
    """The arguments that name one run (road, seed, speed, duration, window, vehicle, human preset)."""
    p.add_argument("--road", default="C", help=road_help)
    p.add_argument("--seed", type=int, default=0, help="road seed")
    p.add_argument("--speed", type=float, default=60.0, help="speed in km/h (default 60)")
    p.add_argument("--duration", type=float, default=50.0, help="simulated time in s (default 50)")
    p.add_argument("--window", type=float, nargs=2, default=None, metavar=("START", "END"),
                   help="analysis window in s (default: from 5 s, or a tenth of the run if less, to its end)")
    p.add_argument("--vehicle", default="sedan", choices=tuple(vehicle_mod.PRESETS), help="vehicle preset")
    p.add_argument("--human-preset", default="bae-kang", choices=human.HUMAN_PRESETS,
                   help="occupant parameter set (default bae-kang, the seed paper's; ridegym.human.HUMAN_PRESETS)")


def _add_simulate(sub) -> None:
    s = sub.add_parser("simulate", help="simulate the coupled model and print its BS 6841 ride index")
    _add_run_arguments(s, "ISO 8608 class A-H, 'flat', 'bump', 'pothole' or a CSV file of x,z in m")
    s.add_argument("--seat", default="rigid", choices=SEAT_KINDS, help="seat kind (default rigid)")
    s.add_argument("--human", default="nonlinear", choices=HUMAN_MODELS,
                   help="occupant model: the nonlinear 5-DOF human or its linearisation (default nonlinear)")
    s.add_argument("--coupling", default="full", choices=COUPLINGS,
                   help="occupant-seat coupling: full (the occupant loads the seat) or partial (default full)")
    s.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="override a parameter in SI units (k1=70000, seat.damping=800, vehicle.body_mass=1700)")
    s.add_argument("--combine", default="rss", choices=("rss", "sum"),
                   help="overall ride value: root-sum-of-squares (BS 6841) or sum (seed paper)")
    s.add_argument("--dt", type=float, default=1e-3, help="output step in s (default 0.001)")
    s.add_argument("--ride-components", default="paper", choices=tuple(comfort.RIDE_COMPONENTS),
                   help="the seed's five components, or with BS 6841's seat pitch")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.add_argument("--plot", metavar="FILE.png", help="write a time-history figure")
    s.set_defaults(func=cmd_simulate)


def _add_bound(sub) -> None:
    b = sub.add_parser("bound", help="the clairvoyant limit of one run: the best force any active seat could apply")
    _add_run_arguments(b, "ISO 8608 class A-H")
    b.add_argument("--stroke-fraction", type=float, default=0.95, help="travel limit, fraction of the stroke")
    b.add_argument("--out", metavar="FILE.csv", help="write the force history (t_s, force_n, travel_m)")
    b.add_argument("--json", action="store_true", help="print the bound's summary as one JSON object")
    b.set_defaults(func=cmd_bound)


def _add_human(sub) -> None:
    v = sub.add_parser("vehicle", help="modes of a vehicle preset (bounce, pitch, wheel hop)")
    v.add_argument("--preset", default="sedan", choices=tuple(vehicle_mod.PRESETS),
                   help="vehicle preset (default sedan)")
    v.add_argument("--json", action="store_true", help='print {"modes": [{"name", "frequency_hz", ...}]}')
    v.set_defaults(func=cmd_vehicle)

    h = sub.add_parser("human", help="posture, static preloads, modes and apparent mass of the seated human")
    h.add_argument("--preset", default="bae-kang", choices=human.HUMAN_PRESETS,
                   help="occupant parameter set (default bae-kang, the seed paper's)")
    h.add_argument("--body-mass", type=float, help="scale the human to this body mass, kg")
    h.add_argument("--stature", type=float, help="scale the human to this stature, m")
    h.add_argument("--set", action="append", metavar="NAME=VALUE", help="override a human parameter (SI)")
    h.add_argument("--json", action="store_true", help="print the posture, static forces, modes and apparent-mass peak as one JSON object")
    h.set_defaults(func=cmd_human)


def _add_rollout(sub) -> None:
    r = sub.add_parser("rollout", help="run a seat controller in the environment and report its ride index")
    r.add_argument("--env", default="ridegym/ActiveSeat-v0", choices=ENV_IDS,
                   help="environment id (default ridegym/ActiveSeat-v0)")
    r.add_argument("--controller", default="passive",
                   help="passive, skyhook, groundhook, hybrid, lqg, lqr, rl, or a policy folder / SB3 zip")
    r.add_argument("--trust-policy", action="store_true",
                   help="allow a policy that needs unpickling (legacy vecnormalize.pkl): only for files you trust")
    r.add_argument("--gain", action="append", metavar="NAME=VALUE",
                   help="controller parameter, e.g. c_sky=1400 or q_travel=1000")
    r.add_argument("--road", default="C", help="ISO 8608 class A-H or flat (default C)")
    r.add_argument("--speed", type=float, default=60.0, help="km/h")
    r.add_argument("--duration", type=float, default=50.0, help="episode length, s")
    r.add_argument("--window", type=float, nargs=2, default=None, metavar=("START", "END"),
                   help="analysis window in s, END the episode's end (default: from 5 s, or a tenth of the run if "
                        "less, to its end)")
    r.add_argument("--window-start", type=float, default=None,
                   help="the window's start in s, to the episode's end (the short form of --window)")
    r.add_argument("--episodes", type=int, default=5, help="episodes, run as one batch (default 5)")
    r.add_argument("--seed", type=int, default=0, help="seed of the first episode (episode i: seed + i)")
    r.add_argument("--human", default="nonlinear", choices=HUMAN_MODELS, help="occupant model (default nonlinear)")
    r.add_argument("--vehicle", default="sedan", choices=tuple(vehicle_mod.PRESETS), help="vehicle preset")
    r.add_argument("--randomize", action="store_true", help="draw the human's stiffness and damping at 5 %%")
    r.add_argument("--json", action="store_true", help="print the per-episode results as one JSON object")
    r.set_defaults(func=cmd_rollout)


def _add_uq(sub) -> None:
    u = sub.add_parser("uq", help="mean and standard deviation of the ride index under parameter uncertainty")
    u.add_argument("--method", default="gpc", choices=("gpc", "mcs", "qmc"),
                   help="polynomial chaos, Monte Carlo or quasi-Monte Carlo (default gpc)")
    u.add_argument("--uncertain", default="k1",
                   help="comma-separated parameter names (k1,k3,c1,...; body_mass in kg)")
    u.add_argument("--cov", type=float, default=0.05, help="coefficient of variation (sigma / mean)")
    u.add_argument("--dist", default="normal", choices=("normal", "uniform"),
                   help="distribution of the uncertain parameters (default normal)")
    u.add_argument("--order", type=int, default=2, help="gPC order p")
    u.add_argument("--grid", default="collocation", choices=("collocation", "sparse", "regression"),
                   help="gPC nodes: tensor Gauss collocation, a sparse grid or least-squares regression "
                        "(default collocation)")
    u.add_argument("--oversampling", type=float, default=2.0, help="regression runs per term")
    u.add_argument("--samples", type=int, default=500, help="Monte Carlo runs")
    u.add_argument("--road", default="C", help="ISO 8608 class A-H or flat (default C)")
    u.add_argument("--speed", type=float, default=60.0, help="km/h")
    u.add_argument("--duration", type=float, default=50.0, help="s")
    u.add_argument("--window", type=float, nargs=2, default=None, metavar=("START", "END"),
                   help="analysis window in s (default: from 5 s, or a tenth of the run if less, to its end; "
                        "with --controller END is the run's end)")
    u.add_argument("--seat", default="rigid", choices=("rigid", "passive"),
                   help="seat kind without --controller (default rigid)")
    u.add_argument("--vehicle", default="sedan", choices=tuple(vehicle_mod.PRESETS), help="vehicle preset")
    u.add_argument("--controller", help="run a controlled active seat in closed loop: a controller name or policy")
    u.add_argument("--trust-policy", action="store_true",
                   help="allow a policy that needs unpickling (legacy vecnormalize.pkl): only for files you trust")
    u.add_argument("--seed", type=int, default=0, help="road seed (and Monte Carlo seed)")
    u.add_argument("--batch-size", type=int, default=None, help="runs per batched simulation (default: all)")
    u.add_argument("--checkpoint", metavar="FILE.npz", help="keep finished batches here and resume from them")
    u.add_argument("--json", action="store_true", help="print the statistics as one JSON object")
    u.set_defaults(func=cmd_uq)


def _add_train(sub) -> None:
    t = sub.add_parser("train", help="train a seat controller with stable-baselines3 (domain randomisation on)")
    t.add_argument("--algo", choices=ALGOS, help="algorithm (default: ppo, or the config's)")
    t.add_argument("--config", metavar="FILE.toml", help="training configuration (default agents/configs/ALGO.toml)")
    t.add_argument("--env", choices=ENV_IDS, help="environment id (default: the config's)")
    t.add_argument("--timesteps", type=int, help="total environment steps")
    t.add_argument("--n-envs", type=int, help="batched environment copies")
    t.add_argument("--seed", type=int, help="training seed (default: the config's)")
    t.add_argument("--out", required=True, metavar="DIR", help="run folder (models, config.toml, tb/, checkpoints/)")
    t.add_argument("--resume", action="store_true", help="continue from the newest checkpoint in --out")
    t.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    t.set_defaults(func=cmd_train)


def _add_benchmark(sub) -> None:
    b = sub.add_parser("benchmark", help="train (or load) N seeds of a recipe and score them against the classic "
                                         "seats on held-out conditions (IQM and bootstrap CI, rliable)")
    b.add_argument("--out", required=True, metavar="DIR", help="benchmark folder (seed_K/ runs, benchmark.json)")
    b.add_argument("--config", metavar="FILE.toml", help="training recipe (default agents/configs/ppo.toml)")
    b.add_argument("--seeds", default="0,1,2", help="training seeds (default 0,1,2)")
    b.add_argument("--timesteps", type=int, help="override the recipe's total environment steps")
    b.add_argument("--no-train", action="store_true", help="score only the --policy folders")
    b.add_argument("--seats", default=",".join(ACTIVE_REFERENCES),
                   help="classic and model-based seats to compare (the passive seat is always there; default all: "
                        f"{','.join(ACTIVE_REFERENCES)})")
    b.add_argument("--policy", action="append", metavar="PATH", help="also score this policy folder")
    b.add_argument("--roads", default="ABCDE", help="held-out road classes (default ABCDE)")
    b.add_argument("--speeds", default="40,80,110", help="held-out speeds, km/h (default 40,80,110)")
    b.add_argument("--masses", default="55,77.5,100", help="occupant body masses, kg (default 55,77.5,100)")
    b.add_argument("--duration", type=float, default=30.0, help="s per run (default 30; scored from 5 s)")
    b.add_argument("--reps", type=int, default=2000, help="bootstrap resamples (default 2000)")
    b.add_argument("--workers", type=int, help="local worker processes (default: run here)")
    b.add_argument("--json", action="store_true", help="print the verdict as one JSON object")
    b.set_defaults(func=cmd_benchmark)


def _add_service_arguments(p, quick: bool = True) -> None:
    p.add_argument("--mass-range", metavar="LO,HI", help="occupant body mass, kg, uniform (default 55,100)")
    p.add_argument("--speed-range", metavar="LO,HI", help="speed, km/h, uniform (default 40,80)")
    p.add_argument("--road-seeds", metavar="S1,S2,...", help="road realisations, the outer sample (default 0,1,2)")
    p.add_argument("--cov", type=float, help="sigma / mean of the 12 stiffness and damping values (default 0.05)")
    p.add_argument("--order", type=int, help="gPC order (default 2" + ("; 1 with --quick)" if quick else ")"))


def _add_report(sub) -> None:
    rep = sub.add_parser("report", help="robust-seat evaluation report: seats compared under the uncertainty of "
                                        "service")
    rep.add_argument("--out", default="seat-report", help="report folder (default seat-report)")
    rep.add_argument("--seats", default=",".join(DEFAULT_SEATS),
                     help=f"comma-separated: {', '.join(DEFAULT_SEATS)} (rl: the shipped policy); also "
                          f"{', '.join(MODEL_SEATS)} (the model-based seats, minutes each)")
    rep.add_argument("--policy", action="append", metavar="PATH",
                     help="also a trained policy (run folder or model.zip), scored and checked like the shipped one")
    rep.add_argument("--label", action="append", metavar="NAME",
                     help="the name of each --policy in the report, in order (default: the name in its "
                          "TRAINED.json, else its folder's)")
    rep.add_argument("--trust-policy", action="store_true",
                     help="allow user policies that need unpickling (legacy vecnormalize.pkl): only for files you trust")
    rep.add_argument("--roads", default="ABCDE", help="ISO 8608 classes (default ABCDE)")
    rep.add_argument("--focus-road", default="C", help="road of the headline table and the checks (the robust design runs on its own road, D)")
    rep.add_argument("--speed", type=float, default=60.0, help="km/h, the nominal condition (bound, figures)")
    rep.add_argument("--vehicle", default="sedan", choices=tuple(vehicle_mod.PRESETS),
                     help="vehicle preset (the RL policy was trained on the sedan)")
    _add_service_arguments(rep)
    rep.add_argument("--duration", type=float, help="s per run (default 30; 10 with --quick)")
    rep.add_argument("--seed", type=int, default=0, help="road seed of the nominal condition")
    rep.add_argument("--tuning-seeds", metavar="S1,S2,...",
                     help="tune the classic seats on these road seeds of the focus road (default: the shipped "
                          "gains, tuned over the operating range on the sedan; --seed's road for other vehicles)")
    rep.add_argument("--no-design", action="store_true", help="leave out the passive seat's robust design")
    rep.add_argument("--calibrate", action="store_true",
                     help="also time a 500 x 50 s simulate batch (outside the report's wall time): the machine's speed")
    rep.add_argument("--quick", action="store_true", help="order 1, 2 road seeds, 10 s runs: a smoke test in seconds")
    rep.set_defaults(func=cmd_report)


def _add_design(sub) -> None:
    d = sub.add_parser("design", help="robust seat design: the passive seat's spring and damper, the skyhook's and "
                                      "the LQG's gain, minimising mean + 3 sigma under the uncertainty of service")
    d.add_argument("--seats", default="passive,skyhook,lqg",
                   help="comma-separated: passive, skyhook, lqg, mpc, mpc_preview (the MPCs' travel weight)")
    d.add_argument("--road", help="ISO 8608 class (default: each seat's, agents.studies.design.DESIGN_ROADS: D for the "
                                  "passive seat, where its stroke binds; C for the skyhook and the LQG; E for the "
                                  "MPCs)")
    d.add_argument("--out", default="robust_designs.json",
                   help="design file (default robust_designs.json in the current folder; the report reads the "
                        "shipped agents/configs/robust_designs.json, which only an explicit --out replaces)")
    d.add_argument("--p-endstop", type=float, default=0.01, help="bound on the probability of an end-stop contact")
    d.add_argument("--duration", type=float, help="s per run (default 30)")
    d.add_argument("--grid", type=int, default=4, help="the passive seat's starting grid, designs a side (default 4)")
    d.add_argument("--evaluations", type=int, default=20,
                   help="optimiser evaluations after the grid (default 20; the gains' search takes at most 8)")
    _add_service_arguments(d, quick=False)
    d.set_defaults(func=cmd_design)


def _add_reproduce(sub) -> None:
    rp = sub.add_parser("reproduce", help="the seed paper's studies on our model: a report folder")
    rp.add_argument("--out", default="reproduce-report", help="report folder")
    rp.add_argument("--quick", action="store_true", help="small Monte Carlo and map grids")
    rp.set_defaults(func=cmd_reproduce)


class _Parser(argparse.ArgumentParser):
    """argparse with its errors as one line (``ridegym: error: ...``, exit status 2), like every other error."""

    def error(self, message):
        self.exit(2, f"ridegym: error: {self.prog}: {' '.join(message.split())} (see {self.prog.split()[0]} -h)\n")


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="ridegym", description=__doc__.splitlines()[0])
    from ridegym import __version__

    p.add_argument("--version", action="version", version=f"ridegym {__version__}", help="print the version and exit")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for add in (_add_simulate, _add_human, _add_rollout, _add_uq, _add_train, _add_benchmark, _add_report,
                _add_design, _add_reproduce, _add_bound):
        add(sub)
    return p


class Terminated(BaseException):
    """SIGTERM, raised where the process is so that every ``finally`` runs (worker pools shut down)."""


def _on_sigterm(signum, frame):
    raise Terminated()


def _one_line(e: BaseException) -> str:
    return " ".join(str(e).split()) or type(e).__name__


OUTPUTS: dict[str, dict[str, bool]] = {
    "simulate": {"plot": False}, "bound": {"out": False}, "uq": {"checkpoint": False}, "train": {"out": True},
    "benchmark": {"out": True}, "report": {"out": True}, "design": {"out": False}, "reproduce": {"out": True},
}
"""Each command's output arguments (dest -> is a folder), checked by :func:`ridegym.files.check_output` before
the command starts: a target that cannot be written fails in the first second, not after the compute."""


def _signal_cause(e: BaseException) -> type | None:
    """KeyboardInterrupt or Terminated if one of them caused ``e`` (numba's dispatcher turns a KeyboardInterrupt
    raised during a compiled call into "SystemError: ... returned a result with an exception set"), else None."""
    seen = set()
    link: BaseException | None = e
    while link is not None and id(link) not in seen:
        seen.add(id(link))
        if isinstance(link, (KeyboardInterrupt, Terminated)):
            return type(link) if isinstance(link, Terminated) else KeyboardInterrupt
        link = link.__cause__ or link.__context__
    return None


def main(argv: list[str] | None = None) -> int:
    """Run one command; every error is one line on stderr and a non-zero exit status.

    2: bad input (ValueError, a file that cannot be read); 1: an internal error (set
    RIDEGYM_DEBUG=1 for the traceback); 130: interrupted (Ctrl-C); 143: terminated (SIGTERM).
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    outputs = OUTPUTS.get(args.command, {})
    args.argv = list(sys.argv[2:] if argv is None else argv[1:])  # the command's own arguments (provenance)
    old = signal.signal(signal.SIGTERM, _on_sigterm) if threading.current_thread() is threading.main_thread() \
        else None
    show = warnings.formatwarning
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("default")
            warnings.formatwarning = lambda m, c, *a, **k: f"ridegym: warning: {_one_line(m)}\n"
            for dest, is_folder in outputs.items():  # every output target checked before any work
                if getattr(args, dest, None) is not None:
                    check_output(getattr(args, dest), f"--{dest}", folder=is_folder)
            with heartbeat(f"ridegym {args.command}", in_terminal=False):  # never 10 s silent in a log
                return args.func(args)
    except KeyboardInterrupt:
        print("ridegym: interrupted", file=sys.stderr)
        return 130
    except Terminated:
        print("ridegym: terminated", file=sys.stderr)
        return 143
    except Exception as e:
        signalled = _signal_cause(e)  # Ctrl-C inside a compiled call surfaces as the SystemError it caused
        if signalled is not None:
            print(f"ridegym: {'interrupted' if signalled is KeyboardInterrupt else 'terminated'}", file=sys.stderr)
            return 130 if signalled is KeyboardInterrupt else 143
        if isinstance(e, (ValueError, OSError)):
            print(f"ridegym: error: {_one_line(e)}", file=sys.stderr)
            return 2
        if os.environ.get("RIDEGYM_DEBUG"):  # a bug: still one line, unless asked for the traceback
            raise
        print(f"ridegym: internal error: {type(e).__name__}: {_one_line(e)} (RIDEGYM_DEBUG=1 shows the "
              f"traceback)", file=sys.stderr)
        return 1
    finally:
        warnings.formatwarning = show
        if old is not None:
            signal.signal(signal.SIGTERM, old)


if __name__ == "__main__":
    sys.exit(main())


__all__ = ["cmd_simulate", "cmd_vehicle", "cmd_bound", "cmd_human", "cmd_rollout", "cmd_uq", "cmd_reproduce",
           "cmd_train", "cmd_benchmark", "cmd_report", "cmd_design", "build_parser", "Terminated", "OUTPUTS",
           "main"]
