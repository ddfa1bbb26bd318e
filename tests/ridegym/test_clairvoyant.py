"""The clairvoyant bound: optimal on the linear model, reproduced in the nonlinear simulator, unbeaten."""

import numpy as np
import pytest

import ridegym
from agents import rollout


@pytest.fixture(scope="module")
def short_bound():
    return ridegym.bound(road="C", seed=0, duration_s=8.0, window_s=(2.0, 8.0))


def test_bound_replays_in_the_nonlinear_simulator_within_3_percent(short_bound):
    b = short_bound
    assert b.converged and b.primal_residual < 1e-3
    assert b.force.shape == (800,) and np.max(np.abs(b.force)) <= ridegym.SeatParams().force_max + 1e-9
    assert np.max(np.abs(b.travel)) <= 0.95 * 0.040 * (1 + 1e-3)
    rep = b.replay()
    assert rep.end_stop_hits[0] == 0
    assert rep.ride_index[0] == pytest.approx(b.ride_index, rel=0.03)
    assert b.window_s == (2.0, 8.0) and b.dt_s == pytest.approx(0.01)


def test_no_causal_seat_beats_the_bound(short_bound):
    """The LQG tuned on this road and the passive seat score far above the limit on the same run."""
    kw = dict(duration_s=8.0, randomize=False, road="C")
    for c, ck in (("lqg", {"q_travel": 199.27, "r_force": 1e-3}), ("passive", {}), ("skyhook", {})):
        r = rollout("ridegym/ActiveSeat-v0", c, episodes=1, seed=0, env_kwargs=kw, controller_kwargs=ck,
                    window_s=(2.0, None), options={"road_seed": 0})
        assert r["ride_index"][0] > short_bound.ride_index, c


def test_a_tighter_stroke_costs_comfort():
    """The stroke is the binding constraint: halving it raises the limit; the bad inputs are refused."""
    kw = dict(road="C", seed=0, duration_s=4.0, window_s=(1.0, 4.0))
    full = ridegym.bound(**kw)
    half = ridegym.bound(**kw, stroke_fraction=0.475)
    assert half.ride_index > full.ride_index
    assert np.max(np.abs(half.travel)) <= 0.475 * 0.040 * (1 + 1e-3)
    with pytest.raises(ValueError, match="control_hz"):
        ridegym.bound(**kw, control_hz=300.0)
    with pytest.raises(ValueError, match="stroke_fraction"):
        ridegym.bound(**kw, stroke_fraction=1.5)


def test_defect_correction_makes_the_rough_road_bound_replay_exactly():
    """On road E the linear-model optimum rides the stroke's edge; in the nonlinear simulator it misses its
    own ride index and may touch a stop. One defect correction (the nonlinear minus the linear response
    as a known offset, solved again) makes the replay reproduce the bound within the refine tolerance."""
    kw = dict(road="E", seed=0, duration_s=10.0, window_s=(2.0, 10.0))
    plain = ridegym.bound(**kw, refine=0)
    rp = plain.replay()
    assert plain.refinements == 0
    refined = ridegym.bound(**kw)
    rr = refined.replay()
    assert refined.refinements >= 1
    assert abs(rp.ride_index[0] / plain.ride_index - 1) > 0.005 or rp.end_stop_hits[0] > 0  # what it corrects
    assert rr.ride_index[0] == pytest.approx(refined.ride_index, rel=0.005)
    assert rr.end_stop_hits[0] == 0
    assert np.max(np.abs(refined.travel)) <= 0.95 * 0.040 * (1 + 1e-3)
