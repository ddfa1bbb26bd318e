"""Tune the adaptive LQG over the whole operating range (the source of its defaults).

    python examples/tune_adaptive_lqg.py [--quick]

Candidates: travel weight x the three schedule indicators' thresholds (agents.AdaptiveLQG).
Conditions: roads A-E x 30, 60, 90, 120 km/h x occupants of 55 kg, 77 kg (the seed's) and
100 kg, on road seed 1 (not the report's road seed 0), 30 s, on the tuned passive seat's
hardware (damping 1131 N s/m); each candidate is compared with that passive seat on the same
condition (agents.tune_over_roads). The LQG's Kalman filter assumes road class C (the seat
does not know the road). Writes examples/out/tune_adaptive_lqg.json. About 8 minutes on
2 cores (--quick: 2 speeds, the seed's occupant, 8 candidates).
"""
import argparse
import itertools
import json
import math
import os
import time

from agents.seats.tuning import tune_over_roads
from ridegym import SeatParams
from ridegym.progress import heartbeat


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="a smaller grid of conditions (a smoke test)")
    quick = ap.parse_args().quick
    OFF = (math.inf, math.inf)
    q_travel = (100.0,) if quick else (50.0, 100.0, 200.0)
    rms = ((1.1, 2.0), OFF) if quick else ((1.1, 2.0), (1.5, 3.0), OFF)
    disp = ((0.4, 0.8), OFF) if quick else ((0.3, 0.6), (0.4, 0.8), OFF)
    travel = ((0.6, 0.9), (0.7, 0.95)) if quick else ((0.5, 0.8), (0.6, 0.9), (0.7, 0.95))
    grid = [{"q_travel": q, "rms_soft": r[0], "rms_stiff": r[1], "disp_soft": d[0], "disp_stiff": d[1],
             "travel_soft": t[0], "travel_stiff": t[1], "road_class": "C"} for q, r, d, t in itertools.product(q_travel, rms, disp, travel)]
    t0 = time.perf_counter()
    best, out = tune_over_roads("adaptive_lqg", grid, roads="ABCDE", speed_kmh=(60, 120) if quick else (30, 60, 90, 120),
                                seed=1, duration_s=30.0, seat_params=SeatParams(damping=1131.37),
                                humans=(None,) if quick else (None, {"body_mass": 55.0}, {"body_mass": 100.0}))
    wall = time.perf_counter() - t0
    cands = sorted(out["candidates"], key=lambda c: (not c["qualifies"], c["score"]))
    print(f"{len(grid)} candidates x {len(out['conditions'])} conditions in {wall:.0f} s")
    for c in cands[:10]:
        print(f"{'ok ' if c['qualifies'] else 'no '} mean ratio {c['score']:.3f} worst {c['worst_ratio']:.3f} "
              f"hits {sum(c['end_stop_hits'].values())}  {c['gains']}")
    print("best:", best)
    os.makedirs("examples/out", exist_ok=True)
    with open("examples/out/tune_adaptive_lqg.json", "w") as f:
        json.dump({"best": best, "wall_s": wall, **out}, f, indent=1, default=str)


if __name__ == "__main__":
    with heartbeat("examples/tune_adaptive_lqg.py"):  # a line every 10 s of silence in a log
        main()
