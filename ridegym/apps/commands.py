"""What each ``ridegym`` command does: one ``cmd_NAME(args) -> int`` per subcommand, given the parsed
arguments of :func:`ridegym.apps.cli.build_parser`, with the small parsers of its option values.

Units at this edge: speed in km/h, everything else SI (m, s, N, N/m, N s/m).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from agents import CONTROLLERS, closed_loop, open_loop, rollout
from uq import Uncertain, gpc, mcs, n_terms

from .. import comfort, human, road
from .. import vehicle as vehicle_mod
from ..files import save_figure
from ..progress import is_terminal
from ..simulation import nominal_value, simulate
from .report import report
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


def cmd_simulate(args: argparse.Namespace) -> int:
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


def cmd_vehicle(args: argparse.Namespace) -> int:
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


def cmd_bound(args: argparse.Namespace) -> int:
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


def cmd_human(args: argparse.Namespace) -> int:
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


def cmd_rollout(args: argparse.Namespace) -> int:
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


def cmd_uq(args: argparse.Namespace) -> int:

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


def cmd_reproduce(args: argparse.Namespace) -> int:
    res = reproduce(args.out, quick=args.quick, progress=_progress())
    print(f"report written to {args.out}/report.md ({res['wall_time_s']:.0f} s)")
    for k, v in res["table3"].items():
        print(f"  {k:<4} mean {v['mean']:.4f} sd {v['std']:.3e}   (paper {v['paper_mean']:.4f}, {v['paper_std']:.2e})")
    return 0


def cmd_train(args: argparse.Namespace) -> int:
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


def cmd_benchmark(args: argparse.Namespace) -> int:
    from agents.rl.config import TrainConfig, default_config
    from agents.studies.benchmark import benchmark, format_table, held_out_conditions, plot_benchmark
    from uq import stop_processes

    recipe = None
    if not args.no_train:
        recipe = TrainConfig.from_toml(args.config) if args.config else default_config("ppo")
        if args.timesteps is not None:
            recipe.timesteps = args.timesteps
        recipe.validate()
    if args.conditions == "mismatch":
        from agents.studies.mismatch import MISMATCH_SPEEDS_KMH, mismatch_conditions

        speeds = _float_list(args.speeds, "--speeds") if args.speeds else MISMATCH_SPEEDS_KMH
        conds = mismatch_conditions([k.strip() for k in args.mismatch.split(",") if k.strip()], _roads(args.roads),
                                    speeds, _float_list(args.masses, "--masses"))
    else:
        conds = held_out_conditions(_roads(args.roads), _float_list(args.speeds or "40,80,110", "--speeds"),
                                    _float_list(args.masses, "--masses"))
    workers = args.workers
    if workers is not None and workers < 1:
        raise ValueError(f"--workers {workers} must be >= 1")
    pool, disconnect = _benchmark_executor(args)
    try:
        seats = [x.strip() for x in args.seats.split(",") if x.strip()]
        res = benchmark(args.out, recipe, _int_list(args.seeds), policies=args.policy or (), conditions=conds,
                        classic=seats,
                        duration_s=args.duration, executor=pool, train_executor=pool, reps=args.reps,
                        progress=not args.json)
    except BaseException:  # Ctrl-C, SIGTERM or an error: the workers are stopped, not awaited
        if pool is not None and disconnect is None:
            stop_processes(pool)
            pool = None
        raise
    finally:
        if disconnect is not None:  # a Dask cluster: its unfinished tasks are released with the client
            disconnect()
        elif pool is not None:
            pool.shutdown(cancel_futures=True)
    plot_benchmark(res, os.path.join(args.out, "benchmark.png"))
    print(json.dumps({k: res[k] for k in ("best_classic", "verdict", "wall_s") if k in res}) if args.json
          else format_table(res) + f"\n{args.out}/benchmark.json, {args.out}/benchmark.png")
    return 0


def _benchmark_executor(args: argparse.Namespace) -> tuple[Any, Callable[[], None] | None]:
    """``ridegym benchmark``'s executor and, for a Dask cluster, the function that disconnects from it: the
    local process pool of ``--workers`` (None: run here), or the cluster of ``--executor dask --scheduler``."""
    from uq import dask_executor, local_processes

    if args.executor == "dask":
        if not args.scheduler:
            raise ValueError("--executor dask needs --scheduler ADDRESS (a Dask scheduler, e.g. tcp://127.0.0.1:8786)")
        if args.workers is not None:
            raise ValueError(f"--workers {args.workers} is for --executor local; a Dask cluster has its own workers")
        args.out = os.path.abspath(args.out)  # the workers write the seeds' runs there: a shared file system
        args.policy = [os.path.abspath(x) for x in args.policy or ()]
        return dask_executor(args.scheduler)
    if args.scheduler:
        raise ValueError(f"--scheduler {args.scheduler} needs --executor dask")
    return (local_processes(args.workers) if args.workers and args.workers > 1 else None), None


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


def cmd_report(args: argparse.Namespace) -> int:
    seats = [x.strip() for x in args.seats.split(",") if x.strip()]
    res = report(args.out, seats=seats, policies=args.policy or (), roads=_roads(args.roads), speed_kmh=args.speed,
                 service=_service(args), duration_s=args.duration, focus_road=args.focus_road,
                 road_seed=args.seed, quick=args.quick, progress=True,
                 tuning_seeds=_int_list(args.tuning_seeds) if args.tuning_seeds else None,
                 trust_policies=args.trust_policy, vehicle=args.vehicle, labels=_labels(args),
                 argv=["report", *(args.argv or [])], calibrate=args.calibrate, design=not args.no_design,
                 workers=args.workers, human=args.human)
    focus = res["settings"]["focus_road"]
    cal = res["provenance"].get("simulate_500x50s_s")
    print(f"report written to {args.out}/report.md and report.html ({res['wall_time_s']:.0f} s"
          + (f"; a 500 x 50 s simulate batch: {cal:.1f} s, ratio {res['wall_time_s'] / cal:.1f}" if cal else "")
          + f"); road {focus} under the uncertainty of service:")
    print(f"  {'seat':<14} {'mean':>8} {'P95':>8} {'sigma':>8} {'P(stop)':>8} {'occupant':>9}  (ride index, m/s^2; "
          f"occupant: its share of the variance; runs: a flagged gPC, the runs' own)")
    for r in res["rows"]:
        if r["road"] == focus and r["seat"] != "bound":
            ok = r.get("surrogate_ok", True)
            mean, std = (r["mean"], r["std"]) if ok else (r["mean_mc"], r["std_mc"])
            share = f"{100 * r['variance_share']['occupant']:8.1f}%" if ok else "    runs"
            print(f"  {r['seat']:<14} {mean:8.4f} {r['percentiles']['P95']:8.4f} {std:8.4f} {r['p_endstop']:8.3f} "
                  f"{share}")
        elif r["road"] == focus:
            print(f"  {'bound':<14} {r['mean']:8.4f}  (nominal condition)")
    v = res.get("verdict") or {}
    for rd, x in (v.get("roads") or {}).items():
        print(f"  verdict, road {rd}: {x['seat']} (P95 {x['P95']:.4f}, P(stop) {x['p_endstop']:.3f})"
              + ("" if x["keeps_bound"] else ": no suspended seat keeps the end-stop bound"))
    if v.get("overall"):
        print(f"  verdict over the service range: {v['overall']['seat']}")
    d = res.get("design")
    for seat, e in ((d or {}).get("seats") or {}).items():
        nom, rob = e["designs"]["nominal"], e["designs"]["robust"]
        flag = "" if nom.get("surrogate_ok", True) and rob.get("surrogate_ok", True) else " (a gPC flagged)"
        print(f"  {seat} design on road {e['road']}: mean+3sd nominal {nom['mean_plus_3std']:.4f} (P(stop) "
              f"{nom['p_endstop']:.3f}), robust {rob['mean_plus_3std']:.4f} (P(stop) {rob['p_endstop']:.3f}){flag}; "
              f"nominal condition {100 * e['price_nominal']:+.1f} %")
    for c in res["checks"]:
        mark = c.get("status") or ("info" if c["pass"] is None else ("PASS" if c["pass"] else "FAIL"))
        print(f"  {mark}: {c['check']}: {c['detail']}")
    for w in res["warnings"]:
        print(f"  end-stop warning: {w}")
    return 0


def cmd_design(args: argparse.Namespace) -> int:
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


__all__ = ["cmd_simulate", "cmd_vehicle", "cmd_bound", "cmd_human", "cmd_rollout", "cmd_uq", "cmd_reproduce",
           "cmd_train", "cmd_benchmark", "cmd_report", "cmd_design"]
