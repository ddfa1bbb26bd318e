"""The clairvoyant limit on the report's road (nominal human, 50 s), roads A-E, against the seats.

    python examples/bound_roads.py

Prints per road: the bound and its nonlinear replay, the passive seat (1131 N s/m), the LQG (q_travel 199),
the adaptive LQG, the shipped RL seat, and their normalised scores (passive - seat) / (passive - bound).
"""
import time

import ridegym
from agents import rollout
from ridegym.progress import heartbeat


def main() -> None:
    for road in "ABCDE":
        t0 = time.perf_counter()
        b = ridegym.bound(road=road, seed=0, duration_s=50.0)
        tb = time.perf_counter() - t0
        rep = b.replay()
        kw = dict(duration_s=50.0, randomize=False, road=road)
        lqg = rollout("ridegym/ActiveSeat-v0", "lqg", episodes=1, seed=0, env_kwargs=kw, options={"road_seed": 0},
                      controller_kwargs={"q_travel": 199.27, "r_force": 1e-3})["ride_index"][0]
        pas = rollout("ridegym/ActiveSeat-v0", "passive", episodes=1, seed=0, env_kwargs={**kw, "seat_params": ridegym.SeatParams(damping=1131.37)},
                      options={"road_seed": 0})["ride_index"][0]
        ad = rollout("ridegym/ActiveSeat-v0", "adaptive_lqg", episodes=1, seed=0, env_kwargs=kw, options={"road_seed": 0})["ride_index"][0]
        rl = rollout("ridegym/ActiveSeat-v0", "rl", episodes=1, seed=0, env_kwargs=kw, options={"road_seed": 0})["ride_index"][0]
        print(f"road {road}: bound {b.ride_index:.4f} (replay {rep.ride_index[0]:.4f}, {int(rep.end_stop_hits[0])} hits, "
              f"max travel {1e3 * rep.max_travel_m[0]:.1f} mm, converged {b.converged} in {b.iterations} it, {tb:.0f} s) | "
              f"passive {pas:.4f} | lqg {lqg:.4f} | adaptive {ad:.4f} | rl {rl:.4f} | "
              f"score lqg {(pas - lqg) / (pas - b.ride_index):.2f} adaptive {(pas - ad) / (pas - b.ride_index):.2f} rl {(pas - rl) / (pas - b.ride_index):.2f}", flush=True)


if __name__ == "__main__":
    with heartbeat("examples/bound_roads.py"):  # a line every 10 s of silence in a log
        main()
