"""No public call reaches compiled code with a wrong shape, dtype or count (issue 21).

The compiled kernels index without bounds checks, so a wrong shape that got through would read or write
past an array: a segfault, or worse, silently wrong numbers. The fuzz runs in a subprocess so that a crash
is a test failure (its exit status), not the end of the test run: every call must end in a clear
ValueError (or a result, where the input was valid after all).
"""

import json
import subprocess
import sys
import textwrap

SCRIPT = textwrap.dedent('''
    import itertools, json
    import numpy as np
    import ridegym
    from ridegym import comfort, road
    from ridegym.simulation import Simulator

    rng = np.random.default_rng(0)
    BAD = [np.zeros(0), np.zeros(3), np.zeros((2, 3)), np.zeros((1, 6), np.float32), np.ones((200000, 5)),
           np.zeros((3, 7)), np.array(["a", "b"]), np.array([True]), b"1", "x", None, True, [[1.0], [2.0, 3.0]],
           np.zeros((1, 6), order="F")[:, ::2], np.full(1, np.nan), 10 ** 12, -1, 1.5, np.int64(2)]
    outcomes = {"ok": 0, "ValueError": 0}
    unclear = []

    def attempt(label, f):
        try:
            f()
            outcomes["ok"] += 1
        except ValueError as e:
            assert str(e), label
            outcomes["ValueError"] += 1
        except Exception as e:  # anything else is not a clear error
            unclear.append(f"{label}: {type(e).__name__}: {e}"[:300])

    sims = {kind: Simulator.build(road="C", duration_s=1.0, window_s=None, seat=kind, params={"k1": [66e3, 70e3]})
            for kind in ("rigid", "active", "semiactive")}
    for (kind, sim), bad in itertools.product(sims.items(), BAD):
        good = np.zeros(sim.B)
        attempt(f"observe force {kind}", lambda: sim.observe(bad, good, np.zeros((sim.B, 6))))
        attempt(f"observe damping {kind}", lambda: sim.observe(good, bad, np.zeros((sim.B, 6))))
        attempt(f"observe out {kind}", lambda: sim.observe(good, good, bad))
        attempt(f"step count {kind}", lambda: sim.step(bad))
        attempt(f"step force {kind}", lambda: sim.step(1, force=bad))
        attempt(f"step damping {kind}", lambda: sim.step(1, damping=bad))
        attempt(f"step record {kind}", lambda: sim.step(1, record=bad if isinstance(bad, np.ndarray) else None))
        attempt(f"road_ahead {kind}", lambda: sim.road_ahead(bad))
        attempt(f"set_road {kind}", lambda: sim.set_road(0, bad))
    for bad in BAD:
        attempt("StreamingWeighting.step", lambda: comfort.StreamingWeighting(1000, n=1).step(bad))
        attempt("StreamingWeighting n", lambda: comfort.StreamingWeighting(1000, n=bad))
        attempt("overall_value", lambda: comfort.overall_value(bad))
        attempt("weight", lambda: comfort.weight(bad, 1000.0, "Wb"))
        attempt("ride_index", lambda: comfort.ride_index(bad, 1000.0, window_s=None))
        attempt("ride_from_moments", lambda: comfort.ride_from_moments(bad, bad, bad, bad, 1000.0))
        attempt("from_arrays", lambda: road.from_arrays(bad, bad))
        attempt("RoadProfile", lambda: road.RoadProfile(bad, 0.05))
        attempt("simulate params", lambda: ridegym.simulate(duration_s=0.2, window_s=None, params={"k1": bad}))
        attempt("simulate speed", lambda: ridegym.simulate(duration_s=0.2, window_s=None, speed_kmh=bad))
        attempt("simulate seed", lambda: ridegym.simulate(duration_s=0.2, window_s=None, seed=bad))
        attempt("simulate force", lambda: ridegym.simulate(duration_s=0.2, window_s=None, seat="active",
                                                           actuator_force=bad))
    print("RESULT" + json.dumps({"outcomes": outcomes, "unclear": unclear}))
''')


def test_no_public_call_crashes_on_wrong_shapes_dtypes_or_counts():
    p = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, f"the fuzz process ended with status {p.returncode}:\n{p.stderr[-3000:]}"
    res = json.loads([ln for ln in p.stdout.splitlines() if ln.startswith("RESULT")][-1][6:])
    assert res["outcomes"]["ValueError"] > 300, res["outcomes"]
    assert not res["unclear"], "\n".join(res["unclear"][:20])
