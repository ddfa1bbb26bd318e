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
    lines = [ln for ln in err.getvalue().splitlines() if ln.strip() and not ln.startswith("ridegym: warning")]
    assert "Traceback" not in err.getvalue()
    if code not in (0, None):
        assert len(lines) == 1 and lines[0].startswith("ridegym: "), lines
    assert not any("internal error" in ln for ln in lines), lines
