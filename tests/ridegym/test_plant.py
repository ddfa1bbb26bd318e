"""The plant as data: packing, the step-size rule and the linearised coupled model against the simulator."""

import numpy as np
import pytest
from scipy import signal

from ridegym import kernel, road
from ridegym.human import HumanParams
from ridegym.plant import fastest_rate, linear_model, pack_member, zoh
from ridegym.seat import SeatParams
from ridegym.simulation import simulate
from ridegym.vehicle import VehicleParams


@pytest.mark.parametrize("vehicle", ["sedan", "tractor", "textbook"])
def test_linear_model_reproduces_the_simulator_at_small_amplitude(vehicle):
    """A 2 mm bump at 30 km/h: the simulator (linear or nonlinear human, passive seat away from its
    stops) and the linear model driven by the same wheel inputs (heights and their rates, which act
    through the tyre damping) give the same five comfort accelerations (measured: within 3e-4 of the
    peak), with axle suspension (sedan, textbook) and without (tractor: the tyres act on the body)."""
    h, s, v = HumanParams(), SeatParams(), VehicleParams.preset(vehicle)
    m = linear_model(h, s, v, "passive", "full")
    assert np.all(np.real(np.linalg.eigvals(m.A)) < 0)  # the coupled system is stable
    prof = road.bump(height_m=0.002, width_m=0.5, position_m=5.0, length_m=40.0, dx_m=0.005)
    speed = 30.0 / 3.6
    slope_x = 0.5 * (prof.x[1:] + prof.x[:-1])
    slope = np.diff(prof.z) / np.diff(prof.x)
    for human in ("linear", "nonlinear"):
        r = simulate(road=prof, speed_kmh=30.0, duration_s=3.0, seat="passive", human=human, window_s=None,
                     record=True, vehicle=vehicle)
        assert r.end_stop_hits[0] == 0
        x_rear = prof.x0 + speed * r.t
        xs = (x_rear + v.wheelbase, x_rear)
        w = np.stack([np.interp(x, prof.x, prof.z) for x in xs]
                     + [speed * np.interp(x, slope_x, slope) for x in xs], axis=1)
        sys = signal.StateSpace(m.A, np.hstack([m.Bw, m.Bwd]), m.Ca, np.zeros((5, 4)))
        _, acc, _ = signal.lsim(sys, w, r.t, interp=True)
        sim_acc = r.accelerations[0].T  # (n, 5)
        peak = np.max(np.abs(sim_acc), axis=0)
        assert np.all(peak > 5e-3)  # the bump is felt at every point
        err = np.max(np.abs(acc - sim_acc), axis=0)
        assert np.all(err < 1e-3 * peak), (human, err / peak)


def test_pack_member_loads_the_tyres_with_what_the_body_carries():
    h, s, v = HumanParams(), SeatParams(), VehicleParams()
    full = pack_member(h, s, v, "passive", "full")
    part = pack_member(h, s, v, "passive", "partial")
    g = h.gravity
    carried = (full[kernel.P_FTF0] + full[kernel.P_FTR0] - part[kernel.P_FTF0] - part[kernel.P_FTR0]) / g
    assert carried == pytest.approx(h.mass + s.mass, rel=1e-12)
    total = (part[kernel.P_FTF0] + part[kernel.P_FTR0]) / g
    assert total == pytest.approx(v.body_mass + v.unsprung_front + v.unsprung_rear, rel=1e-12)
    rigid = pack_member(h, s, v, "rigid", "full")
    assert (rigid[kernel.P_FTF0] + rigid[kernel.P_FTR0] - part[kernel.P_FTF0] - part[kernel.P_FTR0]) / g == \
        pytest.approx(h.mass, rel=1e-12)


def test_fastest_rate_sees_the_stiff_head_neck_mode_and_the_actuator():
    h, s = HumanParams(), SeatParams()
    lam = fastest_rate(h, s, "rigid")
    assert 2.0e3 < lam < 4.0e3  # the overdamped head-neck mode, about 2.8e3 1/s
    assert fastest_rate(h, SeatParams(actuator_tau=1e-4), "active") == pytest.approx(1e4)


def test_zoh_of_a_scalar_lag():
    Ad, Bd = zoh(np.array([[-2.0]]), np.array([[2.0]]), 0.1)
    assert Ad[0, 0] == pytest.approx(np.exp(-0.2), rel=1e-12)
    assert Bd[0, 0] == pytest.approx(1 - np.exp(-0.2), rel=1e-12)
