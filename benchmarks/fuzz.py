"""The long fuzz run: targeted reproductions of known defects, random API, environment and CLI inputs, faults.

    python benchmarks/fuzz.py [--api 2000] [--env 400] [--cli 150] [--edge 300] [--seed 0]

Every case ends in one of: ``ok`` (a finite result, or a non-finite one flagged with a reason),
``clear error`` (a ValueError, or for the CLI a non-zero exit with one ``ridegym:`` line on
stderr), ``crash`` (any other exception), ``hang`` (past the time limit), ``silent NaN`` (a
non-finite number nobody flagged), ``traceback`` (a CLI run that printed one), ``nonsense`` (an input
that should have been refused and was accepted: a bool or bytes as a number, a force on a passive seat, a
damaged policy folder that loads, a batched member that differs from the same episode alone) or ``late``
(an output target refused only after more than 2 s). The summary counts them per category; all but the
first two should be 0.

The ``--edge`` classes are those of issue 22 (inputs checked at the edge): damaged policy folders, output
targets, seat kinds, number types, road profiles, comfort helpers given NaN, and batch independence of
every seat kind.
"""

from __future__ import annotations

import argparse
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import warnings
from collections import Counter

import numpy as np

from ridegym.progress import heartbeat

CASE_LIMIT_S = 60.0


class _Hang(Exception):
    pass


def _alarm(signum, frame):
    raise _Hang()


def _outcome_of_result(r) -> str:
    for b in range(r.batch_size):
        if not math.isfinite(float(r.ride_index[b])) and not (r.diverged[b] and r.messages):
            return "silent NaN"
    return "ok"


def run_case(fn) -> tuple[str, str]:
    """(outcome, detail) of one in-process case, with a time limit."""
    signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, CASE_LIMIT_S)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            out = fn()
        return out if isinstance(out, tuple) else (out, "")
    except ValueError as e:
        return ("clear error", str(e)) if str(e) else ("crash", "empty ValueError")
    except _Hang:
        return "hang", f"over {CASE_LIMIT_S:g} s"
    except Exception as e:  # noqa: BLE001 (this is what the fuzz run counts)
        return "crash", f"{type(e).__name__}: {e}"
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)


def run_cli(argv: list[str], timeout: float = CASE_LIMIT_S) -> tuple[str, str]:
    try:
        p = subprocess.run([sys.executable, "-m", "ridegym.apps.cli", *argv], capture_output=True, text=True,
                           timeout=timeout)
    except subprocess.TimeoutExpired:
        return "hang", " ".join(argv)
    err = [ln for ln in p.stderr.splitlines() if ln.strip() and not ln.startswith(("ridegym: warning", "ridegym: compiling"))]
    if "Traceback" in p.stderr:
        return "traceback", p.stderr.strip().splitlines()[-1]
    if p.returncode == 0:
        return ("silent NaN", p.stdout[:200]) if ("NaN" in p.stdout or "null" in p.stdout) else ("ok", "")
    if len(err) == 1 and err[0].startswith("ridegym: ") and "internal error" not in err[0]:
        return "clear error", err[0]
    return "crash", " | ".join(err)[:300]


# ---------------------------------------------------------------- targeted
def targeted() -> list[tuple[str, object]]:
    """The defects a fuzz run of the landed tree found (issue 11), each as its reproduction."""
    import gymnasium as gym

    import ridegym
    from ridegym import comfort, road

    def sim(**kw):
        return lambda: _outcome_of_result(ridegym.simulate(**kw))

    def env_reset(options):
        def f():
            env = gym.make("ridegym/ActiveSeat-v0")
            env.reset(seed=0, options=options)
            return "ok"
        return f

    def batch_independence():
        h = ridegym.HumanParams()
        cT2 = np.full(17, h.cT2)
        cT2[5] = 600.0
        a = ridegym.simulate(duration_s=6, window_s=(1, 6), params={"cT2": cT2}).ride_index
        b = ridegym.simulate(duration_s=6, window_s=(1, 6), params={"cT2": np.full(17, h.cT2)}).ride_index
        d = float(np.max(np.abs(np.delete(a, 5) / np.delete(b, 5) - 1)))
        return ("ok", f"others shift by {d:.1e}") if d == 0 else ("crash", f"others shift by {d:.1e}")

    return [
        ("1 c1=8.9e11 (hung)", sim(params={"c1": 8.9e11})),
        ("1 reset seat actuator_tau=1e-12 (hung)", env_reset({"seat": ridegym.SeatParams(actuator_tau=1e-12)})),
        ("1 vehicle.tyre_front=1.01e14 (298 m/s^2 unflagged)", sim(params={"vehicle.tyre_front": 1.01e14})),
        ("2 duration_s=1e-4, window None (silent NaN)", sim(duration_s=1e-4, window_s=None)),
        ("2 window (5.9995, 6) (silent NaN)", sim(duration_s=6, window_s=(5.9995, 6))),
        ("2 offline ride_index of NaN (silent NaN)",
         lambda: _finite(comfort.ride_index(np.full((5, 10000), np.nan), 1000.0, window_s=None).overall)),
        ("4 road not starting at 0 (3.88 m/s^2)",
         lambda: ("ok", f"ride index {ridegym.simulate(road=road.from_arrays([0, 200], [0.5, 0.5]), duration_s=6, window_s=(1, 6)).ride_index[0]:.3g}")),
        ("4 bump 1000 m (2346 m/s^2, no warning)", lambda: _warns(lambda: road.bump(height_m=1000.0))),
        ("4 speed 1e6 km/h (23 s, 5 GB)", sim(speed_kmh=1e6)),
        ("4 seed=1.5 (became 1)", sim(seed=1.5)),
        ("4 human c1=1e30 (apparent mass 3.6e22 kg)", lambda: ridegym.HumanParams(c1=1e30) and "ok"),
        ("5 numpy scalars refused", sim(duration_s=np.int64(6), window_s=(1, 6), dt_s=np.float32(1e-3))),
        ("5 params k1='abc' (no name)", sim(params={"k1": "abc"})),
        ("5 params k1=[] (IndexError)", sim(params={"k1": []})),
        ("5 road=[] (IndexError)", sim(road=[])),
        ("5 SB3SeatVecEnv(0) (IndexError)", lambda: __import__("ridegym.envs.sb3", fromlist=["x"]).SB3SeatVecEnv(0)),
        ("5 theta2_ref=0 (Singular matrix)", sim(params={"theta2_ref": 0.0})),
        ("5 wrong-shaped action (reshape error)", lambda: _step(np.zeros(3))),
        ("6 batch members independent (5.2e-8)", batch_independence),
    ]


def _finite(x):
    return "ok" if np.all(np.isfinite(x)) else "silent NaN"


def _warns(fn):
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        fn()
    return ("ok", f"warning: {w[0].message}") if w else ("silent NaN", "no warning")


def _step(action):
    import gymnasium as gym

    env = gym.make("ridegym/ActiveSeat-v0", duration_s=1.0)
    env.reset(seed=0)
    env.step(action)
    return "ok"


CLI_TARGETED = [
    ["simulate", "--duration", "6", "--window", "0", "6", "--set", "c1=1e12"],
    ["simulate", "--set", "vehicle.k_front=1e14"],
    ["simulate", "--speed", "1e9"],
    ["rollout", "--controller", "skyhook", "--gain", "foo=1", "--episodes", "1", "--duration", "2"],
    ["report", "--quick", "--order", "-1", "--out", "/tmp/ridegym-fuzz-never"],
    ["report", "--quick", "--order", "0", "--out", "/tmp/ridegym-fuzz-never"],
    ["report", "--duration", "0", "--out", "/tmp/ridegym-fuzz-never"],
    ["report", "--policy", "/etc/hostname", "--out", "/tmp/ridegym-fuzz-never"],
]


# ------------------------------------------------------------------ random
def random_api_case(rng: np.random.Generator):
    import ridegym

    pick = lambda xs: xs[int(rng.integers(len(xs)))]  # noqa: E731
    weird = [0, -1, 1e-12, 1e30, math.nan, math.inf, "abc", None, [], [1.0, 2.0], np.int64(3), True]
    kw = {}
    kw["speed_kmh"] = pick(weird) if rng.random() < 0.2 else float(rng.uniform(5, 200))
    kw["duration_s"] = pick(weird) if rng.random() < 0.2 else float(rng.uniform(0.05, 2.0))
    kw["window_s"] = None if rng.random() < 0.7 else pick([(0, 1), (1, 0), (0.5, 5.0), ("a", 1), (0.0, 0.0005)])
    kw["seed"] = pick(weird) if rng.random() < 0.1 else int(rng.integers(0, 1000))
    kw["road"] = pick(["A", "B", "C", "D", "E", "F", "flat", "Q", 3])
    kw["seat"] = pick(["rigid", "passive", "active", "semiactive", "bad"])
    kw["human"] = pick(["nonlinear", "linear", "nonlinear", "x"])
    names = ridegym.parameter_names() + ["zz", "seat.zz"]
    params = {}
    for _ in range(int(rng.integers(0, 4))):
        name = pick(names)
        if rng.random() < 0.3:
            params[name] = pick(weird)
        elif rng.random() < 0.5:
            nominal = ridegym.nominal_value(name) if name not in ("zz", "seat.zz") else 1.0
            params[name] = float(nominal * 10 ** rng.uniform(-3, 3) * (1 if rng.random() < 0.9 else -1))
        else:
            params[name] = list(rng.uniform(0.5, 1.5, 3) * 1e3)
    kw["params"] = params
    return lambda: _outcome_of_result(ridegym.simulate(**kw)), repr(kw)[:200]


def random_env_case(rng: np.random.Generator):
    import gymnasium as gym

    pick = lambda xs: xs[int(rng.integers(len(xs)))]  # noqa: E731
    kw = {}
    for key, choices in (("duration_s", [0.1, 0.5, 1.0, -1.0, math.nan, "x", np.int64(1)]),
                         ("control_hz", [100, 50, 300, 1000, 0]), ("sensor_noise", [0.0, 0.5, 2.0, -1.0]),
                         ("preview_m", [(), (1.0,), (2.0, 5.0), (-1.0,)]), ("road", ["C", "E", "flat", "Z"]),
                         ("obs", ["sensors", "full", "pixels"]), ("seat", ["active", "semiactive", "passive", "x"]),
                         ("randomize", [True, False, {"sigma": 0.3}, {"mass_sigma": 0.3, "posture_sigma_deg": 2.0},
                                        {"road_classes": ("A", "E")}, {"sigma": -1}]),
                         ("combine", ["rss", "sum", "max"]), ("speed_kmh", [30.0, 120.0, 0.0, 600.0])):
        if rng.random() < 0.4:
            kw[key] = pick(choices)
    env_id = pick(["ridegym/ActiveSeat-v0", "ridegym/SemiActiveSeat-v0"])
    actions = [pick([0.0, 0.5, -1.0, 2.0, math.nan, math.inf]) if rng.random() < 0.1 else float(rng.uniform(-1, 1))
               for _ in range(60)]

    def f():
        env = gym.make(env_id, **kw)
        obs, _ = env.reset(seed=int(rng.integers(1000)))
        for a in actions:
            obs, r, term, trunc, info = env.step(np.array([a], np.float32))
            if not (np.all(np.isfinite(obs)) and math.isfinite(r)):
                return "silent NaN", f"obs or reward not finite after action {a}"
            if term or trunc:
                obs, _ = env.reset()
        return "ok"

    return f, f"{env_id} {kw!r}"[:200]


def random_cli_case(rng: np.random.Generator) -> list[str]:
    pick = lambda xs: xs[int(rng.integers(len(xs)))]  # noqa: E731
    cmd = pick(["simulate", "human", "rollout", "uq", "report", "train", "reproduce", "nothing"])
    values = ["-1", "0", "1e9", "nan", "inf", "abc", "0.3", "2", "C", "Z", "flat"]
    opts = {"simulate": ["--speed", "--seed", "--road", "--seat", "--set", "--dt", "--combine"],
            "human": ["--set"], "rollout": ["--controller", "--gain", "--episodes", "--road", "--speed", "--seed"],
            "uq": ["--method", "--uncertain", "--cov", "--order", "--samples", "--grid", "--seat", "--controller"],
            "report": ["--order", "--cov", "--roads", "--seats", "--policy", "--speed", "--duration"],
            "train": ["--timesteps", "--n-envs", "--config", "--algo"], "reproduce": ["--out"], "nothing": ["--x"]}[cmd]
    argv = [cmd]
    for _ in range(int(rng.integers(0, 4))):
        o = pick(opts)
        v = pick(values + ["k1=1e30", "c1=abc", "foo=1", "k1=7e4", "skyhook", "lqg", "rl", "/etc/hostname", "k1,c3"])
        argv += [o, v]
    if cmd in ("simulate",):
        argv += ["--duration", "1", "--window", "0", "1"]
    elif cmd in ("rollout", "uq"):
        argv += ["--duration", "1"]
    elif cmd in ("report", "train", "reproduce"):
        argv += ["--out", "/nonexistent/ridegym-fuzz", "--cov" if cmd == "report" else "--seed", "-1"]
    return argv


# ------------------------------------------------------- edge classes (issue 22)
def _refused(fn) -> tuple[str, str]:
    """A case whose input must be refused: a ValueError is right, acceptance is nonsense."""
    try:
        fn()
    except ValueError as e:
        return ("clear error", str(e)[:150]) if str(e) else ("crash", "empty ValueError")
    return "nonsense", "accepted"


def edge_policy_case(rng: np.random.Generator, work: str):
    """A copy of the shipped policy with one random damage: it must load and run, or be one clear error."""
    import json
    import zipfile

    from agents.rl.policy import default_policy_path

    damages = ["missing stats", "inf var", "nan mean", "negative var", "neg clip", "short mean", "stats list",
               "trained list", "zip bomb", "encrypted", "nan weight", "config garbage", "none"]
    damage = damages[int(rng.integers(len(damages)))]

    def f():
        folder = tempfile.mkdtemp(prefix="pol-", dir=work)
        shutil.rmtree(folder)
        shutil.copytree(default_policy_path(), folder)
        stats = os.path.join(folder, "normalization.json")
        d = json.load(open(stats))
        i = int(rng.integers(len(d["obs_mean"])))
        if damage == "missing stats":
            os.remove(stats)
        elif damage in ("inf var", "nan mean", "negative var", "neg clip", "short mean"):
            key, value = {"inf var": ("obs_var", math.inf), "nan mean": ("obs_mean", math.nan),
                          "negative var": ("obs_var", -1.0), "neg clip": ("clip_obs", -5.0),
                          "short mean": ("obs_mean", None)}[damage]
            if value is None:
                d[key] = d[key][:-1]
            elif key == "clip_obs":
                d[key] = value
            else:
                d[key][i] = value
            open(stats, "w").write(json.dumps(d))
        elif damage == "stats list":
            open(stats, "w").write("[1]")
        elif damage == "trained list":
            open(os.path.join(folder, "TRAINED.json"), "w").write("[1]")
        elif damage == "config garbage":
            text = open(os.path.join(folder, "config.toml")).read()
            key = ["n_envs = 16", "residual_scale = 0.3", "algo = \"ppo\""][int(rng.integers(3))]
            text = text.replace(key, key.split(" = ")[0] + " = " + ["'many'", "-1", "[1, 2]"][int(rng.integers(3))])
            open(os.path.join(folder, "config.toml"), "w").write(text)
        elif damage in ("zip bomb", "nan weight", "encrypted"):
            path = os.path.join(folder, "model.zip")
            raw = open(path, "rb").read()
            if damage == "encrypted":
                raw = bytearray(raw)
                for sig, off in ((b"PK\x03\x04", 6), (b"PK\x01\x02", 8)):
                    j = raw.find(sig)
                    while j >= 0:
                        raw[j + off] |= 0x01
                        j = raw.find(sig, j + 4)
                open(path, "wb").write(bytes(raw))
            else:
                import io as _io

                import torch
                with zipfile.ZipFile(_io.BytesIO(raw)) as zin, zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zo:
                    for item in zin.namelist():
                        data = zin.read(item)
                        if damage == "nan weight" and item == "policy.pth":
                            sd = torch.load(_io.BytesIO(data), weights_only=True)
                            k = sorted(sd)[int(rng.integers(len(sd)))]
                            sd[k].view(-1)[0] = math.nan
                            buf = _io.BytesIO()
                            torch.save(sd, buf)
                            data = buf.getvalue()
                        zo.writestr(item, data)
                    if damage == "zip bomb":
                        zo.writestr("padding", b"\0" * (64 * 1024 ** 2))
        from agents import rollout

        def run():
            r = rollout("ridegym/ActiveSeat-v0", folder, episodes=1, seed=0, env_kwargs={"duration_s": 1.0},
                        window_s=(0.2, 1.0))
            if not all(math.isfinite(x) for x in r["ride_index"]):
                raise RuntimeError("non-finite ride index")

        if damage in ("none", "trained list"):  # TRAINED.json is for the report's record, not for running
            run()
            return "ok", damage
        outcome, detail = _refused(run)
        return outcome, f"{damage}: {detail}"

    return f, f"policy folder: {damage}"


def edge_type_case(rng: np.random.Generator):
    """A number given as a bool, bytes or string is refused; a numpy number works like a Python one."""
    import gymnasium as gym

    import ridegym

    kinds = [("bool", True), ("bytes", b"1"), ("str", "60"), ("np.float32", np.float32(0.5)),
             ("np.int64", np.int64(3)), ("np.float64", np.float64(2.0))]
    kind, value = kinds[int(rng.integers(len(kinds)))]
    where = ["simulate speed", "simulate param", "HumanParams", "SeatParams", "VehicleParams", "env travel_margin",
             "env reset seed"][int(rng.integers(7))]
    bad = kind in ("bool", "bytes", "str")

    def f():
        if where == "simulate speed":
            call = lambda: ridegym.simulate(speed_kmh=value * 20 if not bad else value, duration_s=0.5,  # noqa: E731
                                            window_s=None)
        elif where == "simulate param":
            call = lambda: ridegym.simulate(params={"k1": value if bad else ridegym.HumanParams().k1 * float(value)},  # noqa: E731
                                            duration_s=0.5, window_s=None)
        elif where == "HumanParams":
            call = lambda: ridegym.HumanParams(k1=value if bad else ridegym.HumanParams().k1 * float(value))  # noqa: E731
        elif where == "SeatParams":
            call = lambda: ridegym.SeatParams(damping=value if bad else 400.0 * value)  # noqa: E731
        elif where == "VehicleParams":
            call = lambda: ridegym.VehicleParams(seat_height=value if bad else 0.1 * float(value))  # noqa: E731
        elif where == "env travel_margin":
            call = lambda: gym.make("ridegym/ActiveSeat-v0", duration_s=0.5,  # noqa: E731
                                    travel_margin=value if bad else float(value) / 4.0).reset(seed=0)
        else:
            call = lambda: gym.make("ridegym/ActiveSeat-v0", duration_s=0.5).reset(  # noqa: E731
                seed=value if bad or kind == "np.int64" else int(value))
        if bad:
            return _refused(call)
        call()
        return "ok", ""

    return f, f"type: {kind} in {where}"


def edge_road_case(rng: np.random.Generator):
    """A user road with random spacing, step and amplitude: a road, a warning for a big relief, or a clear error."""
    from ridegym import road

    n = int(rng.integers(2, 6))
    x = np.sort(rng.uniform(0, 200, n)) * (10 ** rng.uniform(-12, 0) if rng.random() < 0.15 else 1.0)
    x[0] = 0.0 if rng.random() < 0.8 else x[0]
    z = rng.normal(0, 10 ** rng.uniform(-3, 3.5), n)
    dx = [0.0, math.nan, -0.1, 1e-9, 1e6][int(rng.integers(5))] if rng.random() < 0.3 else [None, 0.05, 0.01][
        int(rng.integers(3))]

    def f():
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            r = road.from_arrays(list(x), list(z), **({} if dx is None else {"dx_m": dx}))
        # a step or spike beyond the bump range within 2 m passes only with a warning (grades and hills pass)
        xs = r.x0 + r.dx * np.arange(len(r.z))
        spans = [r.z[(xs >= a) & (xs <= a + 2.0)] for a in x]
        steep = max((float(np.ptp(v)) for v in spans if v.size), default=0.0)
        if steep > road.BUMP_MAX_M * 1.01 and not w:
            return "nonsense", f"{steep:.3g} m within 2 m without a warning"
        return "ok", type(r).__name__

    return f, f"road: x={np.round(x, 3).tolist()} relief≈{float(np.max(np.abs(z))):.3g} dx={dx}"


def edge_seat_kind_case(rng: np.random.Generator):
    """A seat command that the seat kind does not take (a force on a passive or rigid seat, a damping
    command on an active or rigid one) is refused."""
    import ridegym

    seat = ["rigid", "passive", "active", "semiactive"][int(rng.integers(4))]
    command = ["actuator_force", "seat_damping"][int(rng.integers(2))]
    value = float(rng.uniform(10, 3000))
    takes = (seat == "active" and command == "actuator_force") or (seat == "semiactive" and command == "seat_damping")

    def f():
        call = lambda: ridegym.simulate(seat=seat, duration_s=0.5, window_s=None, **{command: value})  # noqa: E731
        if takes:
            return _outcome_of_result(call())
        return _refused(call)

    return f, f"seat kind: {seat} with {command}={value:.0f}"


def edge_comfort_case(rng: np.random.Generator):
    """A comfort helper given a NaN or an infinity: a clear error, never a silent NaN."""
    from ridegym import comfort

    bad = [math.nan, math.inf, -math.inf][int(rng.integers(3))]
    sig = rng.normal(size=(5, 400))
    sig[0 if rng.random() < 0.5 else int(rng.integers(5)), int(rng.integers(400))] = bad
    which = ["weight", "ride_index", "ride_index t0", "band_probabilities"][int(rng.integers(4))]

    def f():
        if which == "weight":
            row = int(np.argmax(~np.isfinite(sig).all(axis=1)))
            return _refused(lambda: comfort.weight(sig[row], 1000.0, "Wb"))
        if which == "ride_index":
            return _refused(lambda: comfort.ride_index(sig, 1000.0, window_s=None))
        if which == "ride_index t0":
            return _refused(lambda: comfort.ride_index(np.abs(sig) * 0 + 1, 1000.0, window_s=None, t0=bad))
        return _refused(lambda: comfort.band_probabilities([0.3, bad, 0.5]))

    return f, f"comfort: {which} with {bad}"


def edge_batch_case(rng: np.random.Generator):
    """Member i of a batched rollout equals the same episode alone, to the last bit, for every seat kind."""
    from agents import rollout
    from agents.rl.policy import default_policy_path

    seats = ["passive", "skyhook", "groundhook", "hybrid", "lqr", "lqg", "adaptive_lqg", "lqg_road", "mpc",
             "mpc_preview", "rl"]
    seat = seats[int(rng.integers(len(seats)))]
    n = int(rng.integers(2, 6))
    seed = int(rng.integers(1000))
    env = dict(duration_s=2.0, randomize=True, road=["B", "C", "D", "E"][int(rng.integers(4))],
               speed_kmh=float(rng.uniform(30, 120)))

    def f():
        who = default_policy_path() if seat == "rl" else seat
        batch = rollout("ridegym/ActiveSeat-v0", who, episodes=n, seed=seed, env_kwargs=env, window_s=(0.2, 2.0))
        alone = rollout("ridegym/ActiveSeat-v0", who, episodes=1, seed=seed + n - 1, env_kwargs=env,
                        window_s=(0.2, 2.0))
        a, b = batch["ride_index"][-1], alone["ride_index"][0]
        return ("ok", "") if a == b else ("nonsense", f"member {a!r} vs alone {b!r} ({a / b - 1:.1e})")

    return f, f"batch: {seat} {n} members seed {seed} {env}"


OUTPUT_TARGETS = [["reproduce", "--out", "{bad}"], ["design", "--out", "{bad}.json"], ["report", "--out", "{bad}"],
                  ["simulate", "--duration", "1", "--window", "0", "1", "--plot", "{bad}.png"], ["bound", "--out", "{bad}"],
                  ["uq", "--checkpoint", "{bad}"], ["train", "--out", "{bad}"],
                  ["benchmark", "--out", "{bad}", "--no-train", "--policy", "rl"]]
BAD_TARGETS = ["/proc/x", "", "/dev/null/x", "/etc/hostname/x", "/proc/self/x/y"]  # unwritable even for root


def edge_output_case(rng: np.random.Generator) -> tuple[list[str], str]:
    argv = OUTPUT_TARGETS[int(rng.integers(len(OUTPUT_TARGETS)))]
    bad = BAD_TARGETS[int(rng.integers(len(BAD_TARGETS)))]
    return [a.replace("{bad}", bad) if "{bad}" in a and bad else (a if "{bad}" not in a else "")
            for a in argv], bad


def run_output_case(argv: list[str]) -> tuple[str, str]:
    """An unwritable output target must be refused, by the CLI's own error, within 2 s of the start."""
    t0 = time.perf_counter()
    outcome, detail = run_cli(argv, timeout=30.0)
    took = time.perf_counter() - t0
    if outcome == "clear error" and took > 2.0 + _startup_s():
        return "late", f"{detail} after {took:.1f} s"
    if outcome == "ok":
        return "nonsense", "an unwritable target accepted"
    return outcome, detail


_STARTUP: list[float] = []


def _startup_s() -> float:
    """The interpreter's own start and ridegym's import (measured once), which the 2 s do not count."""
    if not _STARTUP:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", "import ridegym.apps.cli"], capture_output=True)
        _STARTUP.append(time.perf_counter() - t0)
    return _STARTUP[0]


# ------------------------------------------------------------------ faults
def fault_sigterm_uq() -> tuple[str, str]:
    """SIGTERM during a multi-batch `ridegym uq`: the workers and the resource tracker must go too."""
    p = subprocess.Popen([sys.executable, "-m", "ridegym.apps.cli", "uq", "--method", "mcs", "--samples", "2000",
                          "--batch-size", "200", "--duration", "50"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    time.sleep(15)
    children = _children(p.pid)
    p.send_signal(signal.SIGTERM)
    try:
        _, err = p.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        p.kill()
        return "hang", "did not stop within 20 s of SIGTERM"
    time.sleep(2)
    alive = [c for c in children if _alive(c)]
    if alive:
        return "crash", f"{len(alive)} of {len(children)} child processes orphaned"
    return "ok", f"exit {p.returncode}, {len(children)} children stopped; stderr: {err.strip()[-60:]}"


def fault_kill_report() -> tuple[str, str]:
    """SIGKILL during a rerun of `report` into an existing folder: the old report must stay whole."""
    out = tempfile.mkdtemp(prefix="ridegym-fuzz-report-")
    args = ["report", "--quick", "--seats", "rigid,passive", "--roads", "C", "--out", out]
    subprocess.run([sys.executable, "-m", "ridegym.apps.cli", *args], capture_output=True, timeout=600)
    before = sorted(os.listdir(out))
    p = subprocess.Popen([sys.executable, "-m", "ridegym.apps.cli", *args], stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL)
    time.sleep(8)
    p.kill()
    p.wait()
    after = sorted(os.listdir(out))
    shutil.rmtree(out, ignore_errors=True)
    ok = before == after and "MANIFEST.json" in after
    return ("ok" if ok else "crash"), f"files before {len(before)}, after {len(after)}, manifest kept: {ok}"


def _children(pid: int) -> list[int]:
    out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(pid)], capture_output=True, text=True).stdout
    return [int(x) for x in out.split()]


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    with open(f"/proc/{pid}/stat") as f:
        return f.read().split()[2] != "Z"


# -------------------------------------------------------------------- main
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--api", type=int, default=2000, help="random simulate() cases")
    ap.add_argument("--env", type=int, default=400, help="random environment configurations (60 steps each)")
    ap.add_argument("--cli", type=int, default=150, help="random command lines (subprocesses)")
    ap.add_argument("--edge", type=int, default=300, help="cases of the edge classes of issue 22 (a seventh each "
                    "policy folders and batch members, the rest spread over the other classes)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-faults", action="store_true", help="skip the SIGTERM and SIGKILL fault cases")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    counts: dict[str, Counter] = {}
    bad: list[str] = []

    def record(category, outcome, detail, what):
        counts.setdefault(category, Counter())[outcome] += 1
        if outcome not in ("ok", "clear error"):
            bad.append(f"[{category}] {outcome}: {what} -> {detail}")

    print("targeted reproductions (issue 11):")
    for name, fn in targeted():
        outcome, detail = run_case(fn)
        record("targeted API", outcome, detail, name)
        print(f"  {name:55s} {outcome}: {detail[:150]}")
    for a in CLI_TARGETED:
        t0 = time.perf_counter()
        outcome, detail = run_cli(a)
        record("targeted CLI", outcome, detail, " ".join(a))
        print(f"  ridegym {' '.join(a):53s} {outcome} ({time.perf_counter() - t0:.1f} s): {detail[:120]}")
    t0 = time.perf_counter()
    for _ in range(args.api):
        fn, what = random_api_case(rng)
        record("random API", *run_case(fn), what)
    print(f"random API cases: {args.api} in {time.perf_counter() - t0:.0f} s")
    t0 = time.perf_counter()
    for _ in range(args.env):
        fn, what = random_env_case(rng)
        record("random env", *run_case(fn), what)
    print(f"random environment cases: {args.env} in {time.perf_counter() - t0:.0f} s")
    t0 = time.perf_counter()
    for _ in range(args.cli):
        a = random_cli_case(rng)
        record("random CLI", *run_cli(a), " ".join(a))
    print(f"random CLI cases: {args.cli} in {time.perf_counter() - t0:.0f} s")
    t0 = time.perf_counter()
    work = tempfile.mkdtemp(prefix="ridegym-fuzz-edge-")
    try:
        makers = [lambda: edge_policy_case(rng, work), lambda: edge_type_case(rng), lambda: edge_road_case(rng),
                  lambda: edge_seat_kind_case(rng), lambda: edge_comfort_case(rng), lambda: edge_batch_case(rng)]
        for k in range(args.edge):
            which = k % (len(makers) + 1)
            if which == len(makers):
                argv, _ = edge_output_case(rng)
                record("edge CLI", *run_output_case(argv), " ".join(argv))
                continue
            fn, what = makers[which]()
            record(f"edge {what.split(':')[0]}", *run_case(fn), what)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"edge cases (issue 22): {args.edge} in {time.perf_counter() - t0:.0f} s")
    if not args.no_faults:
        for name, fn in (("SIGTERM during uq", fault_sigterm_uq), ("SIGKILL during report rerun", fault_kill_report)):
            outcome, detail = fn()
            record("faults", outcome, detail, name)
            print(f"  {name}: {outcome}: {detail}")
    kinds = ("ok", "clear error", "crash", "hang", "silent NaN", "traceback", "nonsense", "late")
    print(f"\n{'category':14s} {'cases':>6s} " + " ".join(f"{k:>11s}" for k in kinds))
    total = Counter()
    for cat, c in counts.items():
        total.update(c)
        print(f"{cat:14s} {sum(c.values()):6d} " + " ".join(f"{c[k]:11d}" for k in kinds))
    print(f"{'all':14s} {sum(total.values()):6d} " + " ".join(f"{total[k]:11d}" for k in kinds))
    for line in bad[:40]:
        print(line)
    return 1 if bad else 0


if __name__ == "__main__":
    with heartbeat("benchmarks/fuzz.py"):  # a line every 10 s of silence in a log
        code = main()
    sys.exit(code)
