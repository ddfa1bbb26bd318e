"""Tune and compare the classic seat controllers (issue 3's baseline table).

    python examples/baselines.py [--episodes 20] [--duration 50]

Tunes the skyhook gain and the LQ weights on the nominal human (50 s, road C,
60 km/h, no end-stop hits allowed), then evaluates passive, skyhook, LQG and
full-state LQR over 50 s on the nominal human and on ``--episodes`` humans
with the 12 stiffness and damping values drawn at 5 % (the same humans and
roads for every controller: episode i is seeded i).
"""

import argparse
import time

import numpy as np

from agents import rollout, tune_lq, tune_skyhook
from ridegym.progress import heartbeat


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--duration", type=float, default=50.0)
    ap.add_argument("--road", default="C")
    ap.add_argument("--speed", type=float, default=60.0)
    args = ap.parse_args()
    t0 = time.perf_counter()
    base = dict(road=args.road, speed_kmh=args.speed)
    c_sky, _ = tune_skyhook(duration_s=args.duration, **base)
    lqg_w, _ = tune_lq(kind="lqg", duration_s=args.duration, **base)
    lqr_w, _ = tune_lq(kind="lqr", duration_s=args.duration, **base)
    print(f"tuned on the nominal human: skyhook c_sky = {c_sky:.0f} N s/m; LQG {lqg_w}; LQR {lqr_w} "
          f"({time.perf_counter() - t0:.1f} s)")
    table = [("passive", {}, {}), ("skyhook", {"c_sky": c_sky}, {}), ("lqg", lqg_w, {}),
             ("lqr", lqr_w, {"obs": "full"})]
    print(f"{'controller':<10} {'nominal':>9} {'random mean':>12} {'std':>8} {'max':>8} "
          f"{'hits':>5} {'F rms N':>8} {'travel mm':>10}")
    for name, ck, ek in table:
        nom = rollout("ridegym/ActiveSeat-v0", name, episodes=1, seed=0, controller_kwargs=ck,
                      env_kwargs=dict(duration_s=args.duration, randomize=False, **base, **ek))
        rnd = rollout("ridegym/ActiveSeat-v0", name, episodes=args.episodes, seed=0, controller_kwargs=ck,
                      env_kwargs=dict(duration_s=args.duration, randomize=True, **base, **ek))
        r = np.array(rnd["ride_index"])
        print(f"{name:<10} {nom['ride_index'][0]:9.4f} {r.mean():12.4f} {r.std(ddof=1):8.4f} {r.max():8.4f} "
              f"{sum(rnd['end_stop_hits']):5d} {np.mean(rnd['force_rms_n']):8.0f} "
              f"{1e3 * max(rnd['max_travel_m']):10.1f}")
    print(f"ride index in m/s^2 over {5:g}-{args.duration:g} s; road {args.road}, {args.speed:g} km/h; "
          f"total wall {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    with heartbeat("examples/baselines.py"):  # a line every 10 s of silence in a log
        main()
