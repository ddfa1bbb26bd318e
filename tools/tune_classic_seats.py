"""Tune the classic seats over the operating range and write agents/configs/classic_seats.toml.

    python tools/tune_classic_seats.py [--quick] [--out FILE | --shipped]

Writes ``--out`` (default ./classic_seats.toml in the current folder); ``--shipped`` (a maintainer's explicit
choice) writes the shipped agents/configs/classic_seats.toml.

The report and the benchmark read the file (agents.seats.tuning.shipped_gains), so that neither tunes on
the road it scores, nor spends its run tuning. What is tuned, and on what:

* passive: the seat damper with the lowest ride index on road C at 60 km/h (road seed 0, 50 s,
  nominal human; agents.tune_passive): "the tuned passive seat", the reference of every score,
  and the hardware of the adaptive LQG and the RL seat;
* skyhook c_sky, LQG and LQR q_travel: agents.tune_over_roads over roads A-E x 30, 60, 120 km/h x
  occupants of 77 kg (the seed's) and 100 kg, road seed 1, 30 s, against that passive seat: the
  hit-free-on-A-C candidate no worse than passive anywhere, else the lowest mean ratio to passive;
* adaptive_lqg: its defaults (examples/tune_adaptive_lqg.py); the file's [adaptive_lqg] table would
  override them (empty: the defaults).

About 6 minutes on 2 cores (--quick: roads B and D at 60 km/h, two candidates each; for the test).
"""
import sys
import time

import numpy as np

from agents.seats.tuning import SHIPPED_GAINS_FILE, tune_over_roads, tune_passive, write_gains
from ridegym.progress import heartbeat


def main() -> None:
    quick = "--quick" in sys.argv
    out = SHIPPED_GAINS_FILE if "--shipped" in sys.argv else (
        sys.argv[sys.argv.index("--out") + 1] if "--out" in sys.argv else "classic_seats.toml")
    t0 = time.perf_counter()
    damping, _ = tune_passive(road="C", speed_kmh=60.0, duration_s=50.0, seed=0)
    cond = dict(roads="BD", speed_kmh=(60.0,), humans=(None,), duration_s=12.0) if quick else \
        dict(roads="ABCDE", speed_kmh=(30.0, 60.0, 120.0), humans=(None, {"body_mass": 100.0}), duration_s=30.0)
    grids = {"skyhook": [{"c_sky": float(c)} for c in (np.geomspace(250.0, 16000.0, 13) if not quick else (1000.0, 4000.0))],
             "lqg": [{"r_force": 1e-3, "q_travel": float(q)} for q in (np.geomspace(50.0, 2e4, 14) if not quick else (200.0, 2e4))],
             "lqr": [{"r_force": 1e-3, "q_travel": float(q)} for q in (np.geomspace(50.0, 2e4, 14) if not quick else (200.0, 2e4))]}
    gains = {"passive": {"damping": damping}}
    summary = {}
    for kind, grid in grids.items():
        best, res = tune_over_roads(kind, grid, seed=1, passive_damping=damping, **cond)
        row = next(c for c in res["candidates"] if c["gains"] == best)
        gains[kind] = best
        summary[kind] = {"qualifies": row["qualifies"], "mean_ratio": round(row["score"], 4),
                         "worst_ratio": round(row["worst_ratio"], 4)}
        print(f"{kind}: {best}  mean ride/passive {row['score']:.3f}, worst {row['worst_ratio']:.3f}, "
              f"{'qualifies' if row['qualifies'] else 'no candidate qualifies: lowest mean ratio'}", flush=True)
    write_gains(out, gains, {"conditions": res["conditions"], "summary": summary,
                             "wall_s": round(time.perf_counter() - t0, 1), "command": " ".join(sys.argv)})
    print(f"wrote {out} in {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    with heartbeat("tools/tune_classic_seats.py"):  # a line every 10 s of silence in a log
        main()
