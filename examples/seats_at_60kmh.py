"""Every seat at issue 13's own condition: 60 km/h on each road class's own roughness.

    python examples/seats_at_60kmh.py [--roads CDE]

The report scores the seats under the whole uncertainty of service (40-80 km/h, roughness anywhere in
the class; agents.Service). Issue 13's acceptance is stated at 60 km/h. This study holds the speed at
60 km/h and the roughness at the class's geometric mean. It keeps the occupants (55-100 kg, statures
1.55-1.90 m, the 12 stiffness and damping values at 5 %) and road seeds 0-2: 81 runs a road, each seat in
one batch (agents.service_study). Per seat and road it prints the mean ride index and mean + 3 sigma
(m/s^2), P(end-stop contact) and the contacts per run. Writes examples/out/seats_at_60kmh.json.
About 1 minute on 2 cores.
"""
import argparse
import json
import os
import time

from agents.seats.tuning import seat_setup, shipped_gains
from agents.studies.service import Service, service_study
from ridegym.files import atomic_write_text
from ridegym.progress import heartbeat

SEATS = ("passive", "adaptive_lqg", "rl", "agents/policies/rl-preview", "skyhook", "lqr", "lqg")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--roads", default="CDE", help="road classes (default CDE)")
    args = ap.parse_args()
    service = Service(speed_kmh=(60.0, 60.0), roughness=False)
    gains = shipped_gains()
    here = os.path.dirname(os.path.abspath(__file__))
    out = {"service": service.describe(), "runs_per_road": service.n_runs(), "seats": {}}
    t0 = time.perf_counter()
    for seat in SEATS:
        path = os.path.join(here, "..", seat) if "/" in seat else seat
        s = seat_setup(path, gains, "sedan")
        res = service_study(s["controller"], args.roads, service, env_kwargs=s["env_kwargs"],
                            controller_kwargs=s["controller_kwargs"])
        name = os.path.basename(seat)
        out["seats"][name] = {road: {k: r.row[k] for k in ("mean", "mean_plus_3std", "p_endstop", "hits_per_run")}
                              for road, r in res.items()}
        print(f"{name:<13}", " | ".join(f"{road} {r.row['mean']:.4f} / {r.row['mean_plus_3std']:.4f}, "
                                        f"P(end-stop) {r.row['p_endstop']:.2f}, {r.row['hits_per_run']:.2f} per run"
                                        for road, r in res.items()), flush=True)
    out["wall_s"] = round(time.perf_counter() - t0, 1)
    os.makedirs(os.path.join(here, "out"), exist_ok=True)
    atomic_write_text(os.path.join(here, "out", "seats_at_60kmh.json"), json.dumps(out, indent=1))
    print(f"{out['wall_s']} s; examples/out/seats_at_60kmh.json")


if __name__ == "__main__":
    with heartbeat("examples/seats_at_60kmh.py"):  # a line every 10 s of silence in a log
        main()
