"""Solve the clairvoyant limits of the report's default and quick conditions into its table.

    python tools/solve_bounds.py [--quick-only] [--out FILE | --shipped]

Writes ``--out`` (default ./bounds.json in the current folder); ``--shipped`` (a maintainer's explicit choice)
writes the shipped table, ridegym/apps/data/bounds.json, that the report reads. Kept entries of other
conditions stay. About 10-25 s per condition
on two cores. Run it again after a change of the bound's method (ridegym.clairvoyant.METHOD_VERSION) or of
the report's defaults.
"""
import sys
import time

from ridegym.apps import bounds
from ridegym.apps.report import FULL, QUICK
from ridegym.progress import heartbeat


def main() -> None:
    if "--shipped" in sys.argv:
        out = bounds.TABLE
    else:
        out = sys.argv[sys.argv.index("--out") + 1] if "--out" in sys.argv else "bounds.json"
    table = bounds.load_table()  # the shipped entries, kept
    settings = [QUICK] if "--quick-only" in sys.argv else [FULL, QUICK]
    for st in settings:
        for road in "ABCDE":
            w = (min(5.0, st["duration_s"] / 4), st["duration_s"])
            k = bounds.key(road, 0, 60.0, st["duration_s"], w, "sedan")
            t = time.perf_counter()
            table[k] = bounds.solve(road, 0, 60.0, st["duration_s"], w, "sedan")
            bounds.write_table(table, out)
            print(k, round(table[k]["ride_index"], 5), "replayed", round(table[k]["replayed"], 5),
                  table[k]["replayed_end_stop_hits"], "hits", round(time.perf_counter() - t, 1), "s", flush=True)
    print(f"written to {out}")


if __name__ == "__main__":
    with heartbeat("tools/solve_bounds.py"):  # a line every 10 s of silence in a log
        main()
