"""The report's clairvoyant limits, solved once per condition and kept in a table.

A bound (:func:`ridegym.bound`) takes 10-25 s to solve on two cores, and the report's default conditions do
not change between runs, so their bounds ship in ``ridegym/apps/data/bounds.json`` (written by
``python tools/solve_bounds.py``, which solves the report's default and quick conditions). A condition is
looked up by a key of everything the bound depends on (road, seed, speed, duration, window, vehicle and the
method's version :data:`METHOD_VERSION`); one that is not in the table is solved now. A test solves one
table entry again and compares.
"""

from __future__ import annotations

import hashlib
import json
import os

from ridegym.clairvoyant import METHOD_VERSION, bound
from ridegym.files import atomic_write_text
TABLE = os.path.join(os.path.dirname(__file__), "data", "bounds.json")


def key(road: str, seed: int, speed_kmh: float, duration_s: float, window_s, vehicle: str) -> str:
    blob = json.dumps({"road": road, "seed": int(seed), "speed_kmh": float(speed_kmh),
                       "duration_s": float(duration_s), "window_s": [float(w) for w in window_s],
                       "vehicle": vehicle, "version": METHOD_VERSION}, sort_keys=True)
    return f"{road}@{speed_kmh:g}#{seed},{duration_s:g}s,{vehicle}:{hashlib.sha1(blob.encode()).hexdigest()[:12]}"


def load_table(path: str = TABLE) -> dict:
    if not os.path.isfile(path):
        return {}
    with open(path) as f:
        return json.load(f)


def solve(road: str, seed: int, speed_kmh: float, duration_s: float, window_s, vehicle: str) -> dict:
    """Solve one condition's bound and replay it: the table's entry."""
    b = bound(road=road, seed=seed, speed_kmh=speed_kmh, duration_s=duration_s, window_s=tuple(window_s),
              vehicle=vehicle)
    return {"seat": "bound", "road": road, **b.summary(), "human": "nominal (the seed's)"}


def ceiling(road: str, seed: int, speed_kmh: float, duration_s: float, window_s, vehicle: str,
            table: dict | None = None) -> dict:
    """The bound of one condition: from the table if it holds the condition (``"source": "table"``), else
    solved now (``"source": "solved"``)."""
    table = load_table() if table is None else table
    k = key(road, seed, speed_kmh, duration_s, window_s, vehicle)
    if k in table:
        return dict(table[k], source="table")
    return dict(solve(road, seed, speed_kmh, duration_s, window_s, vehicle), source="solved")


def write_table(entries: dict, path: str = TABLE) -> None:
    atomic_write_text(path, json.dumps(entries, indent=1, sort_keys=True) + "\n")
