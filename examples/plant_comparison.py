"""The seats on the new default vehicle against the old textbook set, and the tractor on its own ground.

    python examples/plant_comparison.py [--duration 50] [--old-policy DIR]

Nominal human (the seed's), road seed 0, window from 5 s. For the sedan and the textbook set:
rigid, passive, LQG and the RL policy on roads A-E at 60 km/h, the passive seat's damping and the
LQG's travel weight tuned on road C of that vehicle (``agents.tune_passive``, ``agents.tune_lq``; no
end-stop hit allowed), the SEAT value
(ISO 10326-1) and the floor's weighted r.m.s. on road C. The RL policy is the shipped one on the
sedan and ``--old-policy`` (the policy of ridegym 0.2, trained on the textbook set;
``agents/policies/rl-textbook``) on the textbook set. The tractor: rigid, passive and LQG seats
(stroke +-50 mm, gains tuned on road D at 10 km/h) on roads D and E at 10 km/h.
"""

import argparse
import time

import numpy as np

from agents import rollout, tune_lq, tune_passive
from ridegym import SeatParams, simulate, vehicle
from ridegym.progress import heartbeat


def _row(name, env_kw, seat, road, duration, gains, policy, seat_params):
    kw = dict(duration_s=duration, randomize=False, road=road, **env_kw)
    if seat == "rigid":
        r = simulate(road=road, duration_s=duration, window_s=(5.0, duration), seat="rigid",
                     speed_kmh=kw["speed_kmh"], vehicle=kw["vehicle"])
        return r.ride_index[0], 0, r.seat_value_pct[0]
    if seat == "passive":
        r = simulate(road=road, duration_s=duration, window_s=(5.0, duration), seat="passive",
                     speed_kmh=kw["speed_kmh"], vehicle=kw["vehicle"],
                     seat_params=SeatParams(**{**seat_params, "damping": gains["passive"]["damping"]}))
        return r.ride_index[0], int(r.end_stop_hits[0]), r.seat_value_pct[0]
    ctrl, ck = ("lqg", {k: gains["lqg"][k] for k in ("r_force", "q_travel")}) if seat == "lqg" else (policy, {})
    res = rollout("ridegym/ActiveSeat-v0", ctrl, episodes=1, seed=0, controller_kwargs=ck,
                  env_kwargs={**kw, "seat_params": SeatParams(**seat_params)}, window_s=(5.0, None),
                  options={"road_seed": 0})
    return res["ride_index"][0], res["end_stop_hits"][0], res["seat_value_pct"][0]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=50.0)
    ap.add_argument("--old-policy", default="agents/policies/rl-textbook")
    ap.add_argument("--vehicles", default="sedan,textbook,tractor")
    args = ap.parse_args()
    t0 = time.perf_counter()
    cases = [("sedan", "rl", "ABCDE", 60.0, "C", {}), ("textbook", args.old_policy, "ABCDE", 60.0, "C", {}),
             ("tractor", None, "DE", 10.0, "D", {"stroke": vehicle.operation("tractor").seat_stroke_m})]
    for veh, policy, roads, speed, tune_road, seat_params in cases:
        if veh not in args.vehicles.split(","):
            continue
        sp = SeatParams(**seat_params)
        base = dict(road=tune_road, speed_kmh=speed, duration_s=args.duration, vehicle=veh, seat_params=sp)
        lqg, _ = tune_lq(kind="lqg", q_travel=tuple(np.geomspace(50.0, 2e5, 21)), **base)
        gains = {"passive": {"damping": tune_passive(**base)[0]}, "lqg": lqg}
        print(f"\n{veh}: {speed:g} km/h; tuned on road {tune_road}: passive damping "
              f"{gains['passive']['damping']:.0f} N s/m, LQG q_travel {gains['lqg']['q_travel']:.0f}"
              + (f"; seat stroke +-{1e3 * sp.stroke:.0f} mm" if seat_params else ""))
        seats = ["rigid", "passive", "lqg"] + (["rl"] if policy else [])
        print(f"  {'road':<5s}" + "".join(f"{s:>22s}" for s in seats))
        for road in roads:
            cells = []
            for seat in seats:
                ri, hits, sv = _row(veh, dict(speed_kmh=speed, vehicle=veh), seat, road, args.duration, gains,
                                    policy, seat_params)
                cells.append(f"{ri:8.4f} ({hits:3d} h, {sv:4.0f} %)")
            print(f"  {road:<5s}" + "".join(f"{c:>22s}" for c in cells), flush=True)
    print(f"\nride index m/s^2 (end-stop hits, SEAT value %); nominal human, road seed 0, "
          f"{args.duration:g} s from 5 s; wall {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    with heartbeat("examples/plant_comparison.py"):  # a line every 10 s of silence in a log
        main()
