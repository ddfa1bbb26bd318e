"""Tune the model-predictive seats over the operating range (the source of their defaults).

    python examples/tune_mpc.py [--quick]

Candidates: the no-road MPC's travel weight ``q_travel`` (10, 30, 100), its force weight ``r_force`` (0.02
beside the LQ seats' 0.05) and its horizon (1 s beside 0.5 s); the preview MPC's soft travel limit
``travel_limit`` (0.95, 0.9, 0.8 of the stroke; 0.95 is the clairvoyant bound's own margin) and its Kalman filter's
process noise ``filter_noise`` (1, 16, 256, 1024, 4096 times the road class's road-rate intensity). Conditions: roads C and E at 40, 80 and 110 km/h, road
seeds 100 and 101 (the benchmark's are 3001-3015, the report's 0-2, the 60 km/h example's 0-2), occupants of
55 kg and 100 kg (the ends of the operating range; each seat drives them by its occupant bank), 30 s scored
from 5 s, on the default active-seat hardware; each candidate beside the tuned passive seat (1131 N s/m) on
the same condition (agents.tune_over_roads). A candidate qualifies if it is no worse than passive anywhere,
touches no end-stop on C and has no more contacts than passive on E; of those, the lowest mean ratio of ride
index to passive wins. Writes examples/out/tune_mpc.json. About 8 minutes on 2 cores (--quick: 40 and
110 km/h, seed 100; --only mpc or --only mpc_preview: one seat).
"""
import argparse
import json
import os
import time

from agents.seats.tuning import tune_over_roads
from ridegym.progress import heartbeat


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="40 and 110 km/h, road seed 100 only")
    ap.add_argument("--only", choices=("mpc", "mpc_preview"), help="tune one seat")
    args = ap.parse_args()
    quick = args.quick
    speeds = (40.0, 110.0) if quick else (40.0, 80.0, 110.0)
    seeds = (100,) if quick else (100, 101)
    humans = ({"body_mass": 55.0}, {"body_mass": 100.0})
    grids = {"mpc": [{"q_travel": q} for q in (10.0, 30.0, 100.0)] + [{"q_travel": 30.0, "r_force": 0.02},
                                                                         {"q_travel": 30.0, "horizon_s": 1.0}],
             "mpc_preview": [{"travel_limit": t, "filter_noise": 1.0} for t in (0.95, 0.9, 0.8)]
             + [{"travel_limit": 0.95, "filter_noise": q} for q in (16.0, 256.0, 1024.0, 4096.0)]}
    if args.only:
        grids = {k: v for k, v in grids.items() if k == args.only}
    out = {}
    if os.path.isfile("examples/out/tune_mpc.json"):  # the other seat's results stay
        with open("examples/out/tune_mpc.json") as f:
            out = json.load(f)
    for kind, grid in grids.items():
        t0 = time.perf_counter()
        _, res = tune_over_roads(kind, grid, roads="CE", speed_kmh=speeds, seed=seeds, duration_s=30.0,
                                 passive_damping=1131.37, humans=humans)
        ph = res["passive_end_stop_hits"]
        for c in res["candidates"]:
            extra = {k: h - ph[k] for k, h in c["end_stop_hits"].items() if h > ph[k]}
            c["extra_end_stop_hits"] = extra
            c["admissible"] = c["qualifies"] and not extra
        pool = [c for c in res["candidates"] if c["admissible"]] or res["candidates"]
        best = min(pool, key=lambda c: c["score"])
        out[kind] = {"best": best["gains"], "wall_s": time.perf_counter() - t0, **res}
        print(f"{kind}: {len(grid)} candidates x {len(res['conditions'])} conditions in {out[kind]['wall_s']:.0f} s")
        for c in res["candidates"]:
            print(f"  {'ok ' if c['admissible'] else 'no '} mean ratio {c['score']:.3f} worst {c['worst_ratio']:.3f} "
                  f"contacts {sum(c['end_stop_hits'].values())} (passive {sum(ph.values())}), beyond passive "
                  f"{c['extra_end_stop_hits'] or 'none'}  {c['gains']}")
        print(f"  best: {best['gains']}")
    os.makedirs("examples/out", exist_ok=True)
    tmp = "examples/out/tune_mpc.json.tmp"
    with open(tmp, "w") as f:
        json.dump(out, f, indent=1, default=str)
    os.replace(tmp, "examples/out/tune_mpc.json")


if __name__ == "__main__":
    with heartbeat("examples/tune_mpc.py"):  # a line every 10 s of silence in a log
        main()
