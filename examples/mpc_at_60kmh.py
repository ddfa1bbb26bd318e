"""The model-predictive seats at 60 km/h on roads C-E against the passive seat and the clairvoyant limit.

    python examples/mpc_at_60kmh.py [--roads CDE] [--seeds 0,1,2] [--duration 50]

The condition of issue 23's acceptance: 60 km/h, road seeds 0-2, the nominal occupant, 50 s runs scored over
5-50 s, each road at its class's geometric-mean roughness. Seats: the passive seat (1131 N s/m, the tuned
damper), the shipped LQG and adaptive LQG, the road-relative LQG (``lqg_road``), the MPC on the sensors with no road knowledge (``mpc``) and with
0.5 s of road preview (``mpc_preview``), both on the default active-seat hardware (500 N s/m, as the bound).
Per seat and road: the mean ride index (m/s^2), the normalised score (passive - seat) / (passive - bound)
averaged over the seeds, end-stop contacts summed over the seeds; and each MPC's compute time per control
step and member (its ``act`` alone). The bounds (``ridegym.bound``, replayed) are solved once and cached in
examples/out/bounds_60kmh.json. About 6 minutes the first time on 2 cores, 1 minute after.
"""
import argparse
import json
import os
import time

import numpy as np

import ridegym
from agents import rollout
from agents.seats.tuning import seat_setup, shipped_gains
from ridegym import SeatParams
from ridegym.files import atomic_write_text
from ridegym.progress import heartbeat
from ridegym.simulation import STEP_METHOD

HERE = os.path.dirname(os.path.abspath(__file__))


def bound_key(road, seed, duration):
    """The cache key of a bound: the run and the step method (a bound of another integrator misses)."""
    return f"{road}#{seed}@60x{duration:g},{STEP_METHOD}"


def bounds(roads, seeds, duration, cache):
    data = json.load(open(cache)) if os.path.isfile(cache) else {}
    for road in roads:
        for s in seeds:
            key = bound_key(road, s, duration)
            if key not in data:
                t = time.perf_counter()
                b = ridegym.bound(road=road, seed=s, speed_kmh=60.0, duration_s=duration, window_s=(5.0, duration))
                data[key] = float(b.replay().ride_index[0])
                print(f"bound {key}: {data[key]:.4f} m/s^2 ({time.perf_counter() - t:.0f} s)", flush=True)
    os.makedirs(os.path.dirname(cache), exist_ok=True)
    atomic_write_text(cache, json.dumps(data, indent=1))
    return data


def timed(controller):
    """Wrap a controller's ``act`` to accumulate its wall time and member-steps."""
    act = controller.act
    controller.act_seconds, controller.member_steps = 0.0, 0

    def wrapped(obs, state, *a, **k):
        t = time.perf_counter()
        out = act(obs, state, *a, **k)
        controller.act_seconds += time.perf_counter() - t
        controller.member_steps += obs.shape[0]
        return out

    controller.act = wrapped
    return controller


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--roads", default="CDE")
    ap.add_argument("--seeds", default="0,1,2")
    ap.add_argument("--duration", type=float, default=50.0)
    args = ap.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")]
    lim = bounds(args.roads, seeds, args.duration, os.path.join(HERE, "out", "bounds_60kmh.json"))
    gains = shipped_gains()
    seats = {"passive": ("passive", {}, {"seat_params": SeatParams(damping=1131.37)})}
    for name in ("lqg", "adaptive_lqg"):
        s = seat_setup(name, gains, "sedan")
        seats[name] = (s["controller"], s["controller_kwargs"] or {}, s["env_kwargs"])
    seats["lqg_road"] = ("lqg_road", {}, {})
    seats["mpc"] = ("mpc", {}, {})
    seats["mpc_preview"] = ("mpc_preview", {}, {})
    out = {"condition": {"speed_kmh": 60.0, "seeds": seeds, "duration_s": args.duration, "window_s": [5.0, args.duration]},
           "bound": lim, "seats": {}}
    from agents.control.registry import make_controller

    for road in args.roads:
        opts = [{"road": road, "road_seed": s, "speed_kmh": 60.0} for s in seeds]
        rows = {}
        for name, (ctrl, ck, ek) in seats.items():
            env = dict(duration_s=args.duration, randomize=False, **ek)
            holder = {}

            def factory(e, ctrl=ctrl, ck=ck, holder=holder):
                holder["c"] = timed(make_controller(ctrl, e, **ck))
                return holder["c"]

            r = rollout("ridegym/ActiveSeat-v0", factory, episodes=len(seeds), seed=0, env_kwargs=env,
                        member_options=opts, window_s=(5.0, args.duration))
            c = holder["c"]
            rows[name] = {"ride_index": [float(x) for x in r["ride_index"]], "contacts": int(sum(r["end_stop_hits"])),
                          "act_ms_per_member_step": 1e3 * c.act_seconds / max(c.member_steps, 1)}
        p = np.array(rows["passive"]["ride_index"])
        b = np.array([lim[bound_key(road, s, args.duration)] for s in seeds])
        for name, row in rows.items():
            ri = np.array(row["ride_index"])
            row["score"] = float(np.mean((p - ri) / (p - b)))
            row["worse_than_passive_runs"] = int(np.sum(ri > p))
            print(f"{road}  {name:<13} ride {ri.mean():.4f}  score {row['score']:+.3f}  contacts {row['contacts']}"
                  f"  worse than passive in {row['worse_than_passive_runs']} of {len(seeds)}"
                  f"  act {row['act_ms_per_member_step']:.3f} ms/member-step", flush=True)
        print(f"{road}  bound         ride {b.mean():.4f}", flush=True)
        out["seats"][road] = rows
    os.makedirs(os.path.join(HERE, "out"), exist_ok=True)
    atomic_write_text(os.path.join(HERE, "out", "mpc_at_60kmh.json"), json.dumps(out, indent=1))
    print("examples/out/mpc_at_60kmh.json")


if __name__ == "__main__":
    with heartbeat("examples/mpc_at_60kmh.py"):  # a line every 10 s of silence in a log
        main()
