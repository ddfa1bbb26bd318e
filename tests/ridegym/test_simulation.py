"""The coupled simulator: equilibrium, energy, linear vs nonlinear, accuracy, batching."""

import math

import numpy as np
import pytest

import ridegym
from ridegym import HumanParams, SeatParams, VehicleParams, comfort, human, kernel, rig
from ridegym.simulation import Simulator, simulate

UNDAMPED = {n: 0.0 for n in ("c1", "c2", "c3", "c4", "cT1", "cT2")}


def _free_vibration(dt, duration=10.0):
    """Undamped, unforced human on a still rigid seat, started off its equilibrium."""
    sim = Simulator.build(rig=rig.still(), duration_s=duration, params=UNDAMPED, dt_s=dt, window_s=None)
    sim.Y[:, 5:10] += [0.004, -0.006, 0.03, -0.04, 0.06]
    n = sim.n_steps
    every = max(1, int(round(1e-3 / dt)))
    rec = np.zeros((1, kernel.NREC, n // every))
    sim.step(n, record=rec, rec_every=every)
    q = rec[0, kernel.REC_Q:kernel.REC_Q + 5].T
    qd = rec[0, kernel.REC_QD:kernel.REC_QD + 5].T
    h = ridegym.HumanParams(**UNDAMPED)
    E = human.energy(q, qd, h)
    E_eq = human.energy(h.q_ref, np.zeros(5), h)
    return (E - E_eq), int(sim.substeps[0])


def test_energy_conserved_without_damping():
    e, substeps = _free_vibration(1e-4)
    assert substeps == 1
    drift = np.abs(e - e[0]).max() / e[0]
    assert e[0] > 1.0  # a real, nonlinear excursion (J)
    assert drift < 1e-6


def test_energy_drift_shrinks_at_rk4_order():
    d = []
    for dt in (2e-3, 1e-3):
        e, substeps = _free_vibration(dt)
        assert substeps == 1
        d.append(np.abs(e - e[0]).max() / e[0])
    assert d[0] / d[1] > 2 ** 4 * 0.8  # fourth order (or better for an oscillator's energy)


@pytest.mark.parametrize("seat", ["rigid", "passive"])
@pytest.mark.parametrize("model", ["nonlinear", "linear"])
def test_static_equilibrium_on_flat_road(seat, model):
    r = simulate(road="flat", duration_s=10.0, window_s=(0, 10), seat=seat, human=model, record=True)
    assert np.abs(r.accelerations).max() < 1e-9
    assert np.abs(r.body_z).max() < 1e-12
    assert r.seat_load[0].mean() == pytest.approx(51.14 * human.GRAVITY, rel=1e-9)


def _nonlinear_vs_linear(amplitude_m):
    motion = rig.sine(4.0, amplitude_m=amplitude_m)
    a = simulate(rig=motion, duration_s=12, window_s=(4, 12), human="nonlinear", record=True)
    b = simulate(rig=motion, duration_s=12, window_s=(4, 12), human="linear", record=True)
    s = slice(4000, None)
    da = a.accelerations[0, :, s] - b.accelerations[0, :, s]
    rel = np.sqrt(np.mean(da ** 2, axis=1) / np.mean(b.accelerations[0, :, s] ** 2, axis=1))
    return a.ride_index[0] / b.ride_index[0] - 1, rel


def test_linear_and_nonlinear_agree_at_small_amplitude():
    d_ride, rel = _nonlinear_vs_linear(2e-5)
    assert abs(d_ride) < 0.01
    assert rel.max() < 0.01


def test_linear_and_nonlinear_differ_at_large_amplitude():
    """The model's nonlinearity is geometric (angles, centripetal terms): the difference of the
    time histories grows in proportion to the amplitude, and is several per cent near 1 g."""
    _, small = _nonlinear_vs_linear(1e-3)
    _, large = _nonlinear_vs_linear(0.015)
    assert large.max() > 0.03
    np.testing.assert_allclose(large / small, 15.0, rtol=0.2)


@pytest.mark.slow  # about a minute: CI runs it (pytest -m slow)
def test_ride_index_matches_tight_solve_ivp():
    from scipy.integrate import solve_ivp

    sim = Simulator.build(road="C", duration_s=10.0, window_s=(2.0, 10.0), seed=4)
    rk4 = Simulator.build(road="C", duration_s=10.0, window_s=(2.0, 10.0), seed=4)
    rk4.step(rk4.n_steps)
    f = sim.rhs_function(0)

    t_out = np.arange(sim.n_steps) * sim.dt
    sol = solve_ivp(f, (0, t_out[-1]), sim.Y[0].copy(), method="DOP853", rtol=1e-10, atol=1e-12,
                    t_eval=t_out, max_step=5e-4)
    assert sol.success
    acc = np.empty((5, t_out.size))
    a5 = np.empty(5)
    for k in range(t_out.size):
        y = sol.y[:, k]
        acc[:, k] = (kernel.measurement_accelerations(y, f(t_out[k], y), sim.P[0], False, a5), a5)[1]
    ref = comfort.ride_index(acc, sim.fs, window_s=(2.0, 10.0))
    got = rk4.ride()
    assert got.overall[0] == pytest.approx(ref.overall, rel=0.005)
    for name in comfort.COMPONENT_NAMES:
        assert got.components[name][0] == pytest.approx(ref.components[name], rel=0.005)


def test_batch_equals_single_runs_and_seeds_reproduce():
    k1 = np.array([55e3, 66.6e3, 80e3])
    seeds = [0, 1, 2]
    batch = simulate(road="C", duration_s=12, window_s=(4, 12), seed=seeds, params={"k1": k1})
    assert batch.ride_index.shape == (3,)
    for i in range(3):
        single = simulate(road="C", duration_s=12, window_s=(4, 12), seed=seeds[i], params={"k1": k1[i]})
        assert single.ride_index[0] == pytest.approx(batch.ride_index[i], rel=1e-12)
    again = simulate(road="C", duration_s=12, window_s=(4, 12), seed=seeds, params={"k1": k1})
    np.testing.assert_array_equal(again.ride_index, batch.ride_index)
    other = simulate(road="C", duration_s=12, window_s=(4, 12), seed=5)
    assert other.ride_index[0] != batch.ride_index[1]


def test_ride_index_scales_with_road_class():
    """A nearly linear system: each ISO class doubles the road r.m.s. and so the ride index."""
    r = simulate(road=["B", "C"], seed=[0, 0], duration_s=20, window_s=(5, 20))
    assert r.ride_index[1] / r.ride_index[0] == pytest.approx(2.0, rel=0.05)


def test_partial_coupling_vehicle_ignores_the_occupant():
    kw = dict(road="C", duration_s=8, window_s=(2, 8), record=True)
    p1 = simulate(coupling="partial", params={"k1": 50e3}, **kw)
    p2 = simulate(coupling="partial", params={"k1": 90e3}, **kw)
    f1 = simulate(coupling="full", params={"k1": 50e3}, **kw)
    f2 = simulate(coupling="full", params={"k1": 90e3}, **kw)
    np.testing.assert_array_equal(p1.body_z, p2.body_z)
    assert np.abs(f1.body_z - f2.body_z).max() > 1e-6
    assert np.abs(f1.body_z - p1.body_z).max() > 1e-5


def test_actuator_first_order_lag_and_saturation():
    sp = ridegym.SeatParams()
    r = simulate(rig=rig.still(), seat="active", duration_s=0.2, window_s=None, actuator_force=400.0,
                 record=True)
    k = int(round(sp.actuator_tau / 1e-3))
    assert r.actuator_force[0, k] == pytest.approx(400.0 * (1 - math.exp(-1)), rel=0.01)
    sat = simulate(rig=rig.still(), seat="active", duration_s=0.2, window_s=None, actuator_force=1e5,
                   record=True)
    assert sat.actuator_force[0].max() <= sp.force_max * (1 + 1e-9)
    assert sat.actuator_force[0, -1] == pytest.approx(sp.force_max, rel=1e-6)


def test_rig_sine_reproduces_apparent_mass():
    """Time-domain seat load over seat acceleration at 5 Hz = the frequency-domain apparent mass."""
    f, A = 5.0, 2e-4
    r = simulate(rig=rig.sine(f, amplitude_m=A), duration_s=8, window_s=(3, 8), human="linear", record=True)
    t = r.t
    sel = t >= 3
    load = r.seat_load[0, sel] - 51.14 * human.GRAVITY
    # the seat pushes the body up with -load; the seat acceleration is -w^2 A sin(wt)
    w = 2 * np.pi * f
    basis = np.exp(1j * w * t[sel])
    F = 2 * np.mean(-load * np.conj(basis))
    acc = 2 * np.mean(-w * w * A * np.sin(w * t[sel]) * np.conj(basis))
    assert abs(F / acc) == pytest.approx(abs(human.apparent_mass(f)), rel=0.01)


def test_diverged_member_is_flagged_and_others_go_on():
    sim = Simulator.build(road="C", duration_s=2.0, window_s=(0.5, 2.0), params={"cT2": [200.0, 2e4]})
    # fault injection: the stiff second member's head-neck mode (-2.8e5 1/s) taken from the exponential part
    # of its step is unstable at 1 ms in RK4's
    sim.P[1, kernel.P_NEXP] = 0
    sim.step(sim.n_steps)
    assert list(sim.diverged) == [False, True]
    rv = sim.ride()
    assert math.isfinite(rv.overall[0]) and math.isnan(rv.overall[1])
    assert 0 < sim.fail_t[1] < 2.0


def test_stiff_members_get_enough_substeps():
    r = simulate(road="C", duration_s=2.0, window_s=(0.5, 2.0), params={"cT2": [200.0, 2e4]})
    assert not r.diverged.any()


def test_fast_real_modes_are_taken_exactly_in_one_step():
    """The step-size rule leaves a fast, real mode to the exponential part of the step (kernel._advance_member):
    a head damper 100 times the nominal (head-neck mode -2.8e5 1/s) or an actuator lag of 10 us takes one step per
    1 ms and gives what the finely stepped classic RK4 gives (the same member with its modes taken away and 256
    RK4 steps per 1 ms: the reference)."""
    cases = [({"cT2": 2e4}, "rigid"), ({"seat.actuator_tau": 1e-5}, "active")]
    for params, seat in cases:
        kw = dict(road="C", duration_s=2.0, window_s=(0.5, 2.0), seat=seat, params=params)
        sim = Simulator.build(**kw)
        assert sim.substeps[0] == 1 and sim.P[0, kernel.P_NEXP] >= 1, params
        ref = Simulator.build(**kw)
        ref.P[0, kernel.P_NEXP] = 0
        ref.substeps[:] = 256
        for s in (sim, ref):
            for _ in range(20):  # a commanded actuator force, changed every 0.1 s
                s.step(100, force=300.0 * np.sin(s.n * s.dt * 7.0))
        assert not sim.diverged.any() and not ref.diverged.any()
        assert sim.ride().overall[0] == pytest.approx(ref.ride().overall[0], rel=2e-4), params
        assert sim.statistics()["max_travel_m"][0] == pytest.approx(ref.statistics()["max_travel_m"][0], rel=1e-3,
                                                                    abs=1e-9)


def test_the_default_window_follows_the_run():
    """The default analysis window (``"auto"``) is 5 s to the end of the run, or from a tenth of a run shorter than
    50 s: a 10 s run is scored over 1-10 s (the same ride index as that window given), a 50 s run over 5-50 s; the
    offline ride index of a record takes the same default from its length."""
    from ridegym import comfort

    short = simulate(duration_s=10.0)
    assert short.ride_index[0] == simulate(duration_s=10.0, window_s=(1.0, 10.0)).ride_index[0]
    assert comfort.default_window(50.0) == (5.0, 50.0) and comfort.default_window(10.0) == (1.0, 10.0)
    r = simulate(duration_s=8.0, record=True)
    offline = comfort.ride_index(r.accelerations, 1.0 / float(r.t[1] - r.t[0])).overall
    assert offline[0] == pytest.approx(r.ride_index[0], rel=1e-9)
    fs = 1.0 / float(r.t[1] - r.t[0])
    w0 = comfort.default_window(8.0)[0]
    assert comfort.ride_index(r.accelerations, fs, window_s=(w0, None)).overall[0] == pytest.approx(offline[0])
    for bad in [(1.0, 5.0, 9.0), (1.0,)]:  # a malformed window is refused, naming it
        with pytest.raises(ValueError, match="must be \\(start, end\\)"):
            comfort.ride_index(r.accelerations, fs, window_s=bad)
    from agents.studies.uncertainty import open_loop

    k1 = np.array([HumanParams().k1])
    assert open_loop(duration_s=10.0)({"k1": k1})[0] == short.ride_index[0]


def test_the_closed_loop_seats_take_the_same_window_keyword():
    """``window_s`` is one keyword with one default for the open- and the closed-loop seats: a closed-loop
    passive seat over a 10 s run is scored from 1 s like the open-loop one; an episode's window runs to its end
    (another end is refused, naming it); 0.7's ``window_start_s`` still works, with a DeprecationWarning."""
    from agents.seats.rollout import window_start
    from agents.studies.uncertainty import closed_loop

    assert closed_loop("passive", duration_s=10.0).w0 == 1.0 == window_start("auto", 10.0)
    assert window_start((2.0, 10.0), 10.0) == window_start((2.0, None), 10.0) == 2.0
    assert window_start(None, 10.0) == 0.0
    with pytest.raises(ValueError, match=r"window_s=\(2.0, 7.0\).*10 s"):
        window_start((2.0, 7.0), 10.0)
    with pytest.warns(DeprecationWarning, match="window_start_s"):
        assert closed_loop("passive", duration_s=10.0, window_start_s=2.0).w0 == 2.0


@pytest.mark.parametrize("kwargs,match", [
    (dict(road="Q"), "road class 'Q'"),
    (dict(speed_kmh=0.0), "speed_kmh"),
    (dict(duration_s=10.0, window_s=(5.0, 50.0)), "shorter than the analysis window"),
    (dict(duration_s=10.0, window_s="all"), "or 'auto'"),
    (dict(params={"k9": 1.0}), "unknown parameter 'k9'"),
    (dict(params={"k1": -3.0}), "k1=-3.0"),
    (dict(params={"k1": float("nan")}), "finite"),
    (dict(params={"k1": [1e4, 2e4], "k3": [1e4, 2e4, 3e4]}), "one batch length"),
    (dict(seat="hammock"), "unknown seat 'hammock'"),
    (dict(human="rigid"), "unknown human model"),
    (dict(coupling="loose"), "unknown coupling"),
])
def test_bad_input_names_the_value(kwargs, match):
    with pytest.raises(ValueError, match=match):
        simulate(**kwargs)


def test_rig_acceleration_input_is_integrated_to_the_right_motion():
    """A measured sine acceleration becomes the right displacement and velocity (amplitude, phase)."""
    fs, f, A = 1000.0, 3.0, 2.0
    t = np.arange(int(20 * fs)) / fs
    motion = rig.time_series(t, z=A * np.sin(2 * np.pi * f * t), kind="acceleration")
    tm = t[5000:15000]
    z, zd, _, _ = motion.evaluate(tm)
    w = 2 * np.pi * f
    basis = np.exp(-1j * w * tm)
    Z = 2 * np.mean(z * basis)  # complex amplitude at f
    V = 2 * np.mean(zd * basis)
    assert Z == pytest.approx(-A / w ** 2 * np.mean(2 * np.sin(w * tm) * basis), rel=0.01)
    assert V == pytest.approx(-A / w * np.mean(2 * np.cos(w * tm) * basis), rel=0.01)


def test_sweep_and_passive_seat_isolate_above_resonance():
    """A suspended seat transmits less than a rigid one well above its ~2 Hz resonance."""
    sweep = rig.sweep(6.0, 10.0, 10.0, amplitude_m=1e-3)
    rigid = simulate(rig=sweep, duration_s=10, window_s=(2, 10), seat="rigid")
    passive = simulate(rig=sweep, duration_s=10, window_s=(2, 10), seat="passive")
    assert passive.components["hip_vertical"][0] < 0.5 * rigid.components["hip_vertical"][0]
    assert passive.max_travel_m[0] > 0 and passive.end_stop_hits[0] == 0


def test_batch_members_do_not_depend_on_each_other():
    """Each member takes its own RK4 steps: a stiff neighbour changes nothing of the others."""
    h = ridegym.HumanParams()
    stiff = np.full(9, h.cT2)
    stiff[4] = 600.0
    a = simulate(duration_s=4.0, window_s=(1.0, 4.0), params={"cT2": stiff})
    b = simulate(duration_s=4.0, window_s=(1.0, 4.0), params={"cT2": np.full(9, h.cT2)})
    np.testing.assert_array_equal(np.delete(a.ride_index, 4), np.delete(b.ride_index, 4))
    alone = simulate(duration_s=4.0, window_s=(1.0, 4.0), params={"cT2": [600.0]})
    assert alone.ride_index[0] == a.ride_index[4]


@pytest.mark.parametrize("params,culprit", [
    ({"c1": 1e7}, "c1=1e+07"),
    ({"seat.stiffness": 1e14}, "seat.stiffness=1e+14"),
    ({"vehicle.tyre_front": 1.01e14}, "vehicle.tyre_front=1.01e+14"),
])
def test_too_stiff_members_are_refused_naming_the_parameter(params, culprit):
    import time

    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="too stiff") as e:
        simulate(seat="active", duration_s=6.0, window_s=(0.0, 6.0), params=params)
    assert culprit in str(e.value) and time.perf_counter() - t0 < 5.0


def test_long_runs_return_to_python_between_chunks(monkeypatch):
    """Kernel calls are bounded in work, so a signal is handled within one chunk."""
    from ridegym import simulator

    calls = []
    monkeypatch.setattr(simulator, "WORK_PER_CALL", 2_000)  # the stepping policy lives with the Simulator
    for name in ("advance", "advance_serial"):  # serial or parallel, by the thread policy
        real = getattr(kernel, name)
        monkeypatch.setattr(kernel, name, lambda *a, real=real: (calls.append(a[7][1]), real(*a))[1])  # schedule = (step0, nsteps, ...)
    sim = Simulator.build(road="C", duration_s=2.0, window_s=(0.5, 2.0), params={"k1": [66.6e3] * 4})
    sim.step(sim.n_steps)
    assert len(calls) > 1 and sum(calls) == sim.n_steps
    assert max(calls) * int(sim.substeps.sum()) <= 2_000
    ref = simulate(road="C", duration_s=2.0, window_s=(0.5, 2.0), params={"k1": [66.6e3] * 4})
    np.testing.assert_array_equal(sim.ride().overall, ref.ride_index)  # chunking changes nothing


@pytest.mark.parametrize("kwargs,match", [
    (dict(duration_s=1e-4, window_s=None), "shorter than one output step"),
    (dict(duration_s=6.0, window_s=(5.9995, 6.0)), "holds no output sample"),
    (dict(seed=1.5), "seed=1.5 must be an integer"),
    (dict(speed_kmh=1e6), "speed_kmh"),
    (dict(params={"k1": "abc"}), "parameter k1='abc'"),
    (dict(params={"k1": []}), "parameter k1 is an empty array"),
    (dict(road=[]), "road=\\[\\]"),
    (dict(params={"c1": 1e30}), "physical range"),
    (dict(params={"theta2_ref": 0.0}), "no static equilibrium"),
])
def test_bad_input_is_refused_with_the_value(kwargs, match):
    with pytest.raises(ValueError, match=match):
        simulate(**kwargs)


def test_numpy_scalars_are_numbers():
    a = simulate(duration_s=np.int64(3), window_s=(1, 3), dt_s=np.float32(1e-3), speed_kmh=np.float32(60))
    b = simulate(duration_s=3.0, window_s=(1.0, 3.0), dt_s=float(np.float32(1e-3)), speed_kmh=60.0)
    assert a.ride_index[0] == b.ride_index[0]


def test_user_roads_start_at_rest_height():
    from ridegym import road

    with pytest.warns(UserWarning, match="shifted by -100"):
        high = simulate(road=road.from_arrays([0.0, 50.0, 400.0], [100.0, 100.02, 100.0]), duration_s=6.0,
                        window_s=(1.0, 6.0))
    low = simulate(road=road.from_arrays([0.0, 50.0, 400.0], [0.0, 0.02, 0.0]), duration_s=6.0, window_s=(1.0, 6.0))
    assert high.ride_index[0] == pytest.approx(low.ride_index[0], rel=1e-9)  # the elevation is no step
    flat = simulate(road=road.from_arrays([0.0, 400.0], [0.5, 0.5]), duration_s=6.0, window_s=(1.0, 6.0))
    assert flat.ride_index[0] < 1e-9
    with pytest.warns(UserWarning, match="documented range"):
        road.bump(height_m=1.0)


def test_actuator_force_time_series_is_replayed_sample_by_sample():
    """A force history (K samples over the run) is held sample by sample: a constant history is the held
    force; a two-level one equals stepping the simulator by hand; the record is whole."""
    kw = dict(road="C", duration_s=2.0, window_s=(0.5, 2.0), seat="active")
    held = simulate(**kw, actuator_force=200.0)
    const = simulate(**kw, actuator_force=np.full(200, 200.0))
    assert const.ride_index[0] == pytest.approx(held.ride_index[0], rel=1e-12)
    np.testing.assert_allclose(const.travel, held.travel, rtol=1e-10, atol=1e-15)
    two = np.r_[np.full(100, -300.0), np.full(100, 300.0)]
    rep = simulate(**kw, actuator_force=two)
    sim = Simulator.build(**kw)
    sim.step(1000, force=-300.0)
    sim.step(1000, force=300.0)
    # to rounding: a fresh numba build (fastmath) may round a chunked run differently in the last bits
    assert rep.ride_index[0] == pytest.approx(sim.ride().overall[0], rel=1e-12)
    assert np.all(np.isfinite(rep.travel))
    with pytest.raises(ValueError, match="K must divide 2000"):
        simulate(**kw, actuator_force=np.zeros(300))
    with pytest.raises(ValueError, match=r"shape \(2, K\)"):
        simulate(**kw, seed=[0, 1], actuator_force=np.zeros((3, 10)))


def test_results_are_bit_identical_whatever_the_number_of_threads():
    """The thread policy (ridegym.threads): serial and parallel kernels, any number of threads, the same numbers
    to the last bit, for a batch large enough to run in parallel and for one member alone, on every seat kind
    with both human models (an inlined loop body compiled twice did differ, for the nonlinear human)."""
    import numba

    from ridegym import threads

    before = threads.get_num_threads()
    try:
        for seat in ("rigid", "passive", "active", "semiactive"):
            for model in ("nonlinear", "linear"):
                kw = dict(road="E", duration_s=1.5, window_s=(0.25, 1.5), seat=seat, human=model,
                          actuator_force=300.0 if seat == "active" else None,
                          params={"k1": np.linspace(50e3, 90e3, 64), "c3": np.linspace(600.0, 1300.0, 64)})
                out = []
                for n in (1, min(2, numba.config.NUMBA_NUM_THREADS)):
                    threads.set_num_threads(n)
                    assert threads.use_parallel(64, 64 * 2 * 1500) == (n > 1)
                    r = simulate(**kw)
                    out.append((r.ride_index, r.max_travel_m))
                np.testing.assert_array_equal(out[0][0], out[1][0])
                np.testing.assert_array_equal(out[0][1], out[1][1])
                alone = simulate(**dict(kw, params={"k1": 50e3, "c3": 600.0}))
                assert alone.ride_index[0] == out[1][0][0], (seat, model)
    finally:
        threads.set_num_threads(before)


def test_a_physical_thigh_or_backrest_damper_never_gives_silent_nonsense():
    """The step-size rule follows the coupled plant's fastest mode (seat-thigh, end-stops engaged): every thigh
    (c2) and lower-backrest (c4) damper accepted, 56 values a decade over the bands where the parts' rule
    failed (2e4-1e6 N s/m), on every seat, gives a physical result on a flat road or a flagged divergence."""
    from ridegym.simulation import member_substeps

    values = np.logspace(4.3, 6.0, int(1.7 * 56) + 1)
    for kind in ("rigid", "passive", "active", "semiactive"):
        for name in ("c2", "c4"):
            ok = []
            for v in values:
                try:
                    member_substeps(HumanParams(**{name: float(v)}), SeatParams(), VehicleParams(), kind, 1e-3)
                    ok.append(v)
                except ValueError as e:  # too stiff to integrate: a clear error, naming the damper
                    assert name in str(e)
            r = simulate(road="flat", duration_s=0.5, window_s=None, seat=kind, params={name: np.array(ok)},
                         record=False)
            silent = ~r.diverged & ~(r.ride_index < 1e-3)
            assert not silent.any(), (kind, name, np.array(ok)[silent])


def test_a_state_outside_the_physical_envelope_is_flagged():
    """A bounded numerical instability stays finite; the envelope check stops it and says so (here forced by a
    step the rule refuses: a stiff thigh damper's coupled seat-thigh mode, -6.3e3 1/s, taken from the exponential
    part of the step and left to two RK4 steps per 1 ms, what the parts' rule once chose)."""
    r = simulate(road="flat", duration_s=1.0, window_s=None, seat="passive", params={"c2": 22283.0})
    assert not r.diverged[0] and r.ride_index[0] < 1e-3
    sim = Simulator.build(road="flat", duration_s=1.0, window_s=None, seat="passive", params={"c2": 22283.0})
    e, size = kernel.P_EXP, kernel.EXP_BLOCK
    assert sim.substeps[0] == 1 and sim.P[0, kernel.P_NEXP] == 2 and sim.P[0, e] < -6e3
    sim.P[0, e:e + size] = sim.P[0, e + size:e + 2 * size].copy()  # only the head-neck mode is kept
    sim.P[0, kernel.P_NEXP] = 1
    sim.substeps[:] = 2
    sim.step(sim.n_steps)
    assert sim.diverged[0] and sim.status[0] == kernel.STATUS_NONPHYSICAL and sim.fail_t[0] < 1.0


def test_step_observes_into_what_observe_gives():
    """``step(..., observe_into=)`` (the environments' control step): the sensors from the same kernel call are
    the ones a separate ``observe`` reads, bit for bit; a wrong buffer is refused before any step."""
    kw = dict(road="C", duration_s=2.0, window_s=None, seat="semiactive", params={"k1": [50e3, 70e3, 90e3]})
    a, b = Simulator.build(**kw), Simulator.build(**kw)
    damping = np.array([400.0, 1500.0, 2900.0])
    fused, alone = np.zeros((3, 6)), np.zeros((3, 6))
    for _ in range(30):
        a.step(10, damping=damping, observe_into=fused)
        b.step(10, damping=damping)
        b.observe(np.zeros(3), damping, alone)
        np.testing.assert_array_equal(fused, alone)
    np.testing.assert_array_equal(a.Y, b.Y)
    n = a.n
    for bad in (np.zeros((2, 6)), np.zeros((3, 6), np.float32), np.zeros((6, 3)).T, [[0.0] * 6] * 3):
        with pytest.raises(ValueError, match="out must be"):
            a.step(10, observe_into=bad)
    assert a.n == n
