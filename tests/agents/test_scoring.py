"""Seats under uncertainty: seat scores and time-resolved gPC."""

import numpy as np
import pytest

from agents import SeatUnderUncertainty, open_loop, score, time_resolved
from ridegym.seat import SeatParams
from uq import Uncertain, gpc


def test_score_open_and_closed_loop_seats():
    rigid = score("rigid", ["k1"], duration_s=8.0, window_s=(2.0, None), road_seeds=(0, 1))
    # the score is the gPC of the open-loop model on each road, averaged over the roads
    per_road = [gpc(open_loop(road="C", duration_s=8.0, window_s=(2.0, 8.0), seed=s),
                    [Uncertain("k1", 66.6e3, 0.05)], order=2) for s in (0, 1)]
    assert rigid["mean"] == pytest.approx(np.mean([g.mean for g in per_road]), rel=1e-12)
    assert rigid["std"] == pytest.approx(np.sqrt(np.mean([g.std ** 2 for g in per_road])), rel=1e-12)
    assert rigid["road_to_road_std"] == pytest.approx(np.std([g.mean for g in per_road], ddof=1), rel=1e-12)
    assert rigid["mean_plus_3std"] == pytest.approx(rigid["mean"] + 3 * rigid["std"])
    sky = score("skyhook", ["k1"], duration_s=8.0, window_s=(2.0, None), road_seeds=(0,),
                controller_kwargs={"c_sky": 1400.0})
    assert len(sky["per_road"]) == 1 and sky["n_runs"] == 3
    assert sky["mean"] < 0.85 * per_road[0].mean  # an active seat beats the rigid one on the same road
    assert 0 < sky["force_rms_n"] < sky["force_max_n"] <= SeatParams().force_max + 1e-9
    # the result type the service study holds too: max_travel_m is the largest peak of any run in both
    assert isinstance(sky, SeatUnderUncertainty) and sky.loo_error is not None
    assert sky.max_travel_m == sky["per_road"][0]["max_travel_m"]["max"] >= sky.mean_max_travel_m > 0


def test_time_resolved_gpc_matches_its_nodes_and_mean():
    tr = time_resolved([Uncertain("k1", 66.6e3, 0.05)], order=2, duration_s=4.0)
    # 3 nodes, 3 terms: the surrogate interpolates every node's history
    T = tr["coefficients"]
    assert T.shape[0] == 3 and T.shape[1] == tr["t"].size
    samples = tr["pdf_samples"](2.0, 5000)
    k = int(round(2.0 / 1e-3))
    assert np.mean(samples) == pytest.approx(tr["mean"][k], abs=3 * tr["std"][k] / np.sqrt(5000) + 1e-12)
