"""Held-out check of the adaptive LQG against the passive seat and the LQG at 30, 60 and 120 km/h.

    python examples/adaptive_lqg.py

16 humans at 5 % (rollout seed 1001, each on its own road), 30 s, window from 5 s, roads C-E. The
adaptive LQG runs on the tuned passive seat's hardware, as the report and the benchmark run it
(its fallback is that seat); its thresholds come from examples/tune_adaptive_lqg.py.
"""
import numpy as np

from agents import rollout
from ridegym import SeatParams
from ridegym.progress import heartbeat


def main() -> None:
    seats = [("passive 1131", "passive", {}, {"seat_params": SeatParams(damping=1131.37)}),
             ("lqg 199", "lqg", {"q_travel": 199.27, "r_force": 1e-3}, {}),
             ("adaptive", "adaptive_lqg", {}, {"seat_params": SeatParams(damping=1131.37)})]
    for speed in (30.0, 60.0, 120.0):
        for road in "CDE":
            cells = []
            for name, c, ck, ek in seats:
                r = rollout("ridegym/ActiveSeat-v0", c, episodes=16, seed=1001, controller_kwargs=ck,
                            env_kwargs=dict(duration_s=30.0, randomize=True, road=road, speed_kmh=speed, **ek),
                            window_s=(5.0, None))
                cells.append(f"{name}: {np.mean(r['ride_index']):.3f} ({sum(r['end_stop_hits'])} h)")
            print(f"{speed:5.0f} km/h road {road}: " + " | ".join(cells), flush=True)


if __name__ == "__main__":
    with heartbeat("examples/adaptive_lqg.py"):  # a line every 10 s of silence in a log
        main()
