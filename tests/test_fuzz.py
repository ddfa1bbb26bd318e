"""Property-based fuzzing (hypothesis) of the API, the environments and the command line.

Whatever the input: a clear ValueError (naming something), or a result that is finite or flagged
with a reason; never another exception, a hang, a silent NaN or a traceback on the command line.
Sized to run in about a minute; benchmarks/fuzz.py is the long run.
"""

import contextlib
import io
import math

import gymnasium as gym
import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import ridegym  # noqa: E402
from ridegym.apps import cli  # noqa: E402

FUZZ = settings(max_examples=400, deadline=None, suppress_health_check=list(HealthCheck), derandomize=True)

weird_numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-10 ** 12, 10 ** 12),
    st.sampled_from([0, -1, 1e-12, 1e30, "abc", None, [], [1.0, 2.0], np.int64(3), np.float32(0.5), True]))
small_positive = st.floats(0.05, 0.6)


def _assert_result_is_finite_or_flagged(r):
    for b in range(r.batch_size):
        if not math.isfinite(float(r.ride_index[b])):
            assert r.diverged[b] and r.messages, "a non-finite ride index must be flagged with a reason"


@FUZZ
@given(speed=st.one_of(weird_numbers, st.floats(1.0, 200.0)), duration=st.one_of(weird_numbers, small_positive),
       seed=st.one_of(weird_numbers, st.integers(0, 100)), road=st.sampled_from(["A", "C", "E", "flat", "Q", "", 3]),
       seat=st.sampled_from(["rigid", "passive", "active", "semiactive", "floating"]),
       name=st.sampled_from(["k1", "c3", "kT2", "seat.damping", "seat.actuator_tau", "vehicle.tyre_front", "zz"]),
       value=st.one_of(weird_numbers, st.floats(1e-3, 1e6)))
def test_simulate_gives_a_clear_error_or_a_finite_or_flagged_result(speed, duration, seed, road, seat, name, value):
    try:
        r = ridegym.simulate(road=road, speed_kmh=speed, duration_s=duration, seed=seed, seat=seat,
                             params={name: value}, window_s=None)
    except ValueError as e:
        assert str(e)
        return
    _assert_result_is_finite_or_flagged(r)


@FUZZ
@given(kwargs=st.fixed_dictionaries({}, optional={
    "duration_s": st.one_of(weird_numbers, small_positive), "control_hz": st.sampled_from([100, 50, 300, 0, "x"]),
    "sensor_noise": st.one_of(weird_numbers, st.floats(0, 2)), "preview_m": st.sampled_from([(), (1.0,), (-1.0,)]),
    "road": st.sampled_from(["C", "D", "flat", "Z"]), "obs": st.sampled_from(["sensors", "full", "pixels"]),
    "randomize": st.sampled_from([True, False, {"sigma": 0.2}, {"mass_sigma": 0.3}, {"sigma": -1}, "yes"]),
    "combine": st.sampled_from(["rss", "sum", "max"])}),
    actions=st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=1, max_size=8))
def test_environments_give_clear_errors_or_finite_observations_and_rewards(kwargs, actions):
    try:
        env = gym.make("ridegym/ActiveSeat-v0", **kwargs)
        obs, info = env.reset(seed=0)
    except ValueError as e:
        assert str(e)
        return
    for a in actions:
        with np.errstate(over="ignore"):
            act = np.array([a], np.float32)
        obs, r, term, trunc, info = env.step(act)
        assert np.all(np.isfinite(obs)) and math.isfinite(r)
        if math.isnan(a):  # infinities are clipped to the force limit; NaN ends the episode, flagged
            assert term and info["diverged"]
        if term or trunc:
            obs, info = env.reset()


CLI_WORDS = ["simulate", "human", "rollout", "uq", "report", "train", "reproduce", "--speed", "--duration",
             "--window", "--set", "--json", "--seed", "--road", "--seat", "--controller", "--gain", "--episodes",
             "--order", "--cov", "--uncertain", "--method", "--samples", "--out", "--quick", "--policy", "-1", "0",
             "1e9", "nan", "abc", "k1=1e30", "c1=abc", "foo=1", "C", "Z", "active", "skyhook", "lqg", "/nonexistent",
             "0.3", "2", "k1,c3", "qmc"]


@FUZZ
@given(words=st.lists(st.sampled_from(CLI_WORDS), min_size=1, max_size=7))
def test_the_command_line_answers_every_input_with_a_status_and_at_most_one_line_of_error(words):
    words = list(words)
    # keep every run short: long durations, big studies and whole reports are for the long fuzz run
    if any(w in ("report", "train", "reproduce") for w in words) and "--out" not in words:
        words += ["--out", "/nonexistent/dir/x"]
    if "simulate" in words or "rollout" in words or "uq" in words:
        words += ["--duration", "0.3", "--window", "0", "0.3"] if "simulate" in words else ["--duration", "0.3"]
    if words[0] in ("report", "reproduce", "train") and "--cov" not in words:
        words += ["--cov", "-1"]  # refused before any compute
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = cli.main(words)
        except SystemExit as e:  # argparse: usage errors and -h
            code = e.code
    lines = [ln for ln in err.getvalue().splitlines() if ln.strip() and not ln.startswith(("ridegym: warning",
                                                                                      "ridegym: compiling"))]
    assert "Traceback" not in err.getvalue()
    if code not in (0, None):
        assert len(lines) == 1 and lines[0].startswith("ridegym: "), lines
    assert not any("internal error" in ln for ln in lines), lines


# ---------------------------------------------------------------- issue 22: every input checked at the edge
def _cases():
    from agents.rl.config import TrainConfig, default_config
    from agents.studies.benchmark import benchmark
    from ridegym import comfort, road

    cfg = default_config().to_dict()
    yield "seat kind: a passive seat with a force", lambda: ridegym.simulate(seat="passive", actuator_force=1500.0)
    yield "seat kind: an active seat with a damping command", lambda: ridegym.simulate(seat="active",
                                                                                       seat_damping=3000.0)
    yield "seat kind: a rigid seat with a force", lambda: ridegym.simulate(seat="rigid", actuator_force=10.0)
    yield "work: dt 1 ns", lambda: ridegym.simulate(dt_s=1e-9, record=False)
    yield "memory: an hour's bound", lambda: ridegym.bound(duration_s=3600, window_s=(5, 3600))
    yield "speed: environments beyond the simulator's limit", lambda: gym.make(
        "ridegym/ActiveSeat-v0", randomize={"speed_kmh": (400, 5000)})
    yield "memory: a 40,000 s episode at 400 km/h", lambda: gym.make("ridegym/ActiveSeat-v0", duration_s=40_000.0,
                                                                      speed_kmh=400.0, randomize=False)
    yield "road: 1e-12 m spacing", lambda: road.from_arrays([0, 1e-12, 100], [0, 0, 0], dx_m=1e-12)
    yield "road: dx 0", lambda: road.from_arrays([0, 1, 100], [0, 0, 0], dx_m=0)
    yield "road: dx NaN", lambda: road.from_arrays([0, 1, 100], [0, 0, 0], dx_m=float("nan"))
    yield "road: flat with dx 0", lambda: road.flat(100, 0)
    yield "road: a 1e9 m bump", lambda: road.bump(length_m=1e9)
    for key, value in (("env", "x"), ("algo_kwargs", {"n_steps": -1}), ("torch_threads", -1), ("zero_init", "yes"),
                       ("algo_kwargs", {"policy_kwargs": {"net_arch": "x"}})):
        yield f"config: {key} = {value!r}", lambda key=key, value=value: TrainConfig.from_dict({**cfg, key: value})
    yield "type: a string speed", lambda: ridegym.simulate(speed_kmh="60")
    yield "type: a bool stiffness", lambda: ridegym.HumanParams(k1=True)
    yield "type: a bool parameter", lambda: ridegym.simulate(params={"kT2": True})
    yield "type: a bytes parameter", lambda: ridegym.simulate(params={"k3": b"1"})
    yield "vehicle: a seat 1 km above the CG", lambda: ridegym.VehicleParams(seat_height=1000.0)
    yield "vehicle: a 1.5 kg body", lambda: ridegym.VehicleParams(body_mass=1.5)
    yield "comfort: NaN in weight", lambda: comfort.weight(np.array([0.0, np.nan, 1.0]), 1000.0, "Wb")
    yield "comfort: t0 NaN", lambda: comfort.ride_index(np.zeros((5, 100)), 1000.0, window_s=None, t0=float("nan"))
    yield "comfort: no ride values", lambda: comfort.band_probabilities([])
    yield "comfort: NaN ride values", lambda: comfort.band_probabilities([0.3, float("nan")])
    yield "benchmark: 0 bootstrap resamples", lambda: benchmark("/tmp/never", policies=["rl"], reps=0)


@pytest.mark.parametrize("label, call", list(_cases()), ids=[c[0] for c in _cases()])
def test_bad_input_is_refused_at_the_edge_with_a_clear_error(label, call):
    """The input classes of issue 22's fuzz run: each a ValueError that names what is wrong, before any compute
    (each call returns within seconds)."""
    import time

    t0 = time.perf_counter()
    with pytest.raises(ValueError) as e:
        call()
    assert str(e.value) and time.perf_counter() - t0 < 10.0, label


@pytest.mark.parametrize("argv", [
    ["reproduce", "--out", "/proc/x"], ["design", "--out", "/proc/x.json"], ["report", "--out", "/proc/r"],
    ["simulate", "--plot", "", "--duration", "1", "--window", "0", "1"], ["bound", "--out", ""],
    ["uq", "--checkpoint", ""], ["simulate", "--duration", "1", "--window", "0", "1", "--plot", "/dev/null/x.png"],
    ["benchmark", "--out", "/dev/null/b", "--no-train", "--policy", "rl"], ["train", "--out", "/proc/t"],
])
def test_an_output_target_that_cannot_be_written_fails_in_the_first_seconds(argv):
    import time

    err = io.StringIO()
    t0 = time.perf_counter()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = cli.main(argv)
    assert code == 2 and time.perf_counter() - t0 < 2.0, err.getvalue()
    assert err.getvalue().startswith("ridegym: error: --")
