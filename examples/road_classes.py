"""Ride index over ISO 8608 classes A-E at 60 km/h, rigid seat, full and partial coupling.

    python examples/road_classes.py [--seeds 5]

Each class is one batched call over the road seeds; prints mean over seeds.
"""

import argparse

import numpy as np

import ridegym
from ridegym.progress import heartbeat


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=1, help="road realisations per class")
    ap.add_argument("--human", default="nonlinear", choices=("nonlinear", "linear"))
    args = ap.parse_args()
    seeds = list(range(args.seeds))
    print(f"{'class':>5} {'full':>9} {'partial':>9} {'partial/full':>13}  comfort (full)")
    for cls in "ABCDE":
        full = ridegym.simulate(road=cls, seed=seeds, coupling="full", human=args.human, record=False)
        part = ridegym.simulate(road=cls, seed=seeds, coupling="partial", human=args.human, record=False)
        f, p = float(np.mean(full.ride_index)), float(np.mean(part.ride_index))
        print(f"{cls:>5} {f:9.4f} {p:9.4f} {p / f - 1:+12.2%}  {ridegym.comfort.comfort_label(f)}")
    print("ride index in m/s^2 (BS 6841, root-sum-of-squares of five components, 5-50 s window)")


if __name__ == "__main__":
    with heartbeat("examples/road_classes.py"):  # a line every 10 s of silence in a log
        main()
