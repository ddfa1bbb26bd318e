"""The uncertainty of service: its statistics against independent estimates and physical scalings, and the
robust passive design."""

import math

import numpy as np
import pytest

from agents.studies.design import robust_passive_design
from agents.studies.result import SeatUnderUncertainty
from agents.studies.service import GROUPS, Service, plan, run_members, service_study
from ridegym import road as road_mod
from ridegym.seat import SeatParams
from uq import Uncertain, fit, index_set, multi_indices, nodes

SMALL = dict(duration_s=8.0, window_s=(2.0, None))


def test_index_set_keeps_the_weak_inputs_linear_and_alone():
    full = multi_indices(4, 2)
    a = index_set(4, 2, linear=[2, 3])
    assert len(a) == 1 + 4 + 3  # constant, 4 linear terms, the 3 quadratic terms of inputs 0 and 1
    for row in a:
        if row[2] or row[3]:
            assert row.sum() == 1
    assert {tuple(r) for r in a} <= {tuple(r) for r in full}
    assert np.array_equal(index_set(4, 2), full)


def test_group_variance_adds_up_and_moments_given_is_exact():
    """A known polynomial: the groups' variances are its terms', and the mean/variance with one input fixed are
    the analytic ones."""
    unc = [Uncertain("a", 1.0, 0.2, "uniform"), Uncertain("b", 1.0, 0.1, "normal"), Uncertain("c", 2.0, 0.1)]
    xi = nodes(unc, 2, "regression", oversampling=3.0)
    y = 1.0 + 2.0 * xi[0] + 0.5 * xi[1] * xi[2] + 0.3 * xi[2] ** 2
    g = fit(y, xi, unc, 2, "regression")
    gv = g.group_variance({"A": ["a"], "BC": ["b", "c"]})
    assert sum(gv.values()) == pytest.approx(g.std ** 2, rel=1e-10)
    var_a = 4.0 / 3.0  # Var(2 xi), xi ~ U(-1, 1)
    assert gv["A"] == pytest.approx(var_a, rel=1e-8) and gv["interaction"] == pytest.approx(0.0, abs=1e-10)
    m, v = g.moments_given(["a"], np.array([[0.5]]))
    # E over b, c of 1 + 2 (0.5) + 0.5 b c + 0.3 c^2 = 2 + 0.3; Var = 0.25 + 0.09 * 2
    assert m[0] == pytest.approx(2.3, rel=1e-8) and v[0] == pytest.approx(0.25 + 0.18, rel=1e-8)


def test_road_roughness_scales_the_road_and_a_passive_seat_with_it():
    """Gd(n0) four times the class's: the same phases, twice the heights; the passive seat's ride index about
    doubles (the nonlinear human keeps it from exactly 2)."""
    _, z1 = road_mod.iso8608("C", 100.0, seed=3)
    _, z4 = road_mod.iso8608("C", 100.0, seed=3, gd0=4 * road_mod.ROAD_CLASSES["C"])
    assert np.allclose(z4, 2.0 * z1, rtol=0, atol=1e-15)
    assert road_mod.class_bounds("C") == (0.5 * road_mod.ROAD_CLASSES["C"], 2.0 * road_mod.ROAD_CLASSES["C"])
    base = {"road": "C", "road_seed": 2, "speed_kmh": 60.0, "human": {}}
    vals = run_members("passive", [dict(base), dict(base, road_gd=4 * road_mod.ROAD_CLASSES["C"])],
                       max_speed_kmh=60.0, **SMALL)
    assert vals["ride_index"][1] / vals["ride_index"][0] == pytest.approx(2.0, rel=0.01)
    with pytest.raises(ValueError, match="road_gd"):
        run_members("passive", [dict(base, road_gd=-1.0)], max_speed_kmh=60.0, **SMALL)


def test_service_study_mean_agrees_with_monte_carlo():
    """The service gPC's mean and sigma for one road seed against plain Monte Carlo over the same input
    distribution (200 random draws): within the Monte Carlo interval."""
    svc = Service(order=2, road_seeds=(5, 6), human_cov=0.0, oversampling=2.0)
    p = plan(["C"], svc)
    vals = run_members("passive", p.members, max_speed_kmh=80.0, **SMALL)
    res = p.statistics(vals)["C"]
    g = res.surrogates[0]
    rng = np.random.default_rng(0)
    n = 200
    draws = {"body_mass": rng.uniform(55, 100, n), "stature": rng.uniform(1.55, 1.90, n),
             "speed_kmh": rng.uniform(40, 80, n), "road_gd_ratio": np.exp(rng.uniform(-math.log(2), math.log(2), n))}
    from agents.studies.service import occupant_option
    from ridegym.human import HumanParams

    members = [{"human": occupant_option(draws, i, HumanParams()), "road": "C", "road_seed": 5,
                "speed_kmh": float(draws["speed_kmh"][i]),
                "road_gd": road_mod.ROAD_CLASSES["C"] * float(draws["road_gd_ratio"][i])} for i in range(n)]
    mc = run_members("passive", members, max_speed_kmh=80.0, **SMALL)["ride_index"]
    half = 1.96 * mc.std(ddof=1) / math.sqrt(n)
    assert abs(g.mean - mc.mean()) < half
    assert g.std == pytest.approx(mc.std(ddof=1), rel=0.2)


def test_service_statistics_follow_from_the_runs():
    svc = Service(order=1, road_seeds=(0, 1), human_cov=0.0, oversampling=1.2)
    p = plan(["D"], svc)
    vals = run_members("passive", p.members, max_speed_kmh=80.0, **SMALL)
    row = p.statistics(vals)["D"].row
    hits = vals["end_stop_hits"][:-1]
    assert row["p_endstop"] == pytest.approx(np.mean(hits > 0)) and row["end_stop_hits"] == int(hits.sum())
    lo, hi = row["p_endstop_ci"]
    assert lo <= row["p_endstop"] <= hi
    assert sum(v ** 2 for v in row["std_by_group"].values()) == pytest.approx(row["std"] ** 2, rel=1e-9)
    assert set(row["std_by_group"]) == set(GROUPS) | {"interaction"}
    means = np.array(row["seed_means"])
    assert row["mean"] == pytest.approx(means.mean()) and row["std_realisation"] == pytest.approx(means.std(ddof=1))
    assert row["nominal"]["ride_index"] == pytest.approx(vals["ride_index"][-1])
    # the typed result, the one agents.score returns: max_travel_m the largest peak of any run, in both
    st = p.statistics(vals, seat="passive")["D"].stats
    travel = vals["max_travel_m"][:-1]
    assert isinstance(st, SeatUnderUncertainty) and (st.seat, st.road) == ("passive", "D")
    assert st.max_travel_m == row["max_travel_m"] == travel.max() > st.mean_max_travel_m == pytest.approx(travel.mean())
    assert st.mean_plus_3std == pytest.approx(row["mean_plus_3std"]) and st["p_endstop"] == row["p_endstop"]


def test_service_refuses_bad_ranges():
    with pytest.raises(ValueError, match="body_mass_kg"):
        Service(body_mass_kg=(100, 55))
    with pytest.raises(ValueError, match="nothing varies"):
        Service(body_mass_kg=(70, 70), stature_m=(1.7, 1.7), speed_kmh=(60, 60), human_cov=0.0, roughness=False)
    with pytest.raises(ValueError, match="oversampling"):
        Service(oversampling=1.0)
    with pytest.raises(ValueError, match="roads \\['Z'\\]"):
        plan(["Z"])


def test_a_fixed_occupant_size_is_the_occupant_of_every_run():
    """A range of one value is that occupant, not the reference one: every run's human is scaled to it."""
    from ridegym.human import HumanParams, scaled

    p = plan(["c"], Service(body_mass_kg=(90, 90), order=1, road_seeds=(0, 1), human_cov=0.0))
    assert p.roads == ["C"]
    want = scaled(90.0, None, base=HumanParams())
    node = p.members[0]["human"]
    assert node["body_mass"] == 90.0 and node["k1"] == pytest.approx(want.k1)
    with pytest.raises(ValueError, match="road_seeds"):
        Service(road_seeds=(1,))
    with pytest.raises(ValueError, match="human_cov"):
        Service(human_cov=-0.1)


def test_robust_design_is_no_worse_than_the_nominal_under_service():
    """A small rerun of ``ridegym design``: the robust design's mean + 3 sigma under service is at most the
    nominal design's (the nominal design is one of its candidates), it meets the end-stop bound, and the
    nominal design is the better one in the nominal condition."""
    svc = Service(order=1, road_seeds=(0, 1), human_cov=0.0, oversampling=1.2)
    box = {"stiffness": (6e3, 20e3), "damping": (400.0, 2000.0)}
    r = robust_passive_design("C", svc, box=box, duration_s=8.0, grid=2, max_evaluations=3)
    nom, rob = r["nominal"], r["robust"]
    assert rob["mean_plus_3std"] <= nom["mean_plus_3std"] + 1e-12
    assert rob["travel_quantile_m"] <= 0.98 * SeatParams().stroke
    assert nom["nominal"] <= rob["nominal"] * (1 + 1e-9) or nom["z"] == rob["z"]
    for d in (nom, rob):
        assert box["stiffness"][0] - 1e-6 <= d["stiffness"] <= box["stiffness"][1] + 1e-6
        assert box["damping"][0] - 1e-6 <= d["damping"] <= box["damping"][1] + 1e-6
    # its statistics are those of a service study of that seat
    again = service_study("passive", "C", svc, env_kwargs={"seat_params": SeatParams(stiffness=rob["stiffness"],
                                                                                       damping=rob["damping"])},
                          **SMALL)["C"].row
    assert again["mean_plus_3std"] == pytest.approx(rob["mean_plus_3std"], rel=1e-9)


def test_a_member_drives_the_road_simulate_drives_at_its_speed():
    """A road of one class and seed is one realisation at a given speed, whatever the other members' speeds (the
    environment sizes each member's road by its own speed, as ``simulate`` does): the nominal member of a study
    and the clairvoyant bound see the same road."""
    from ridegym import simulate

    sp = SeatParams(damping=1131.37)
    m = {"road": "C", "road_seed": 0, "speed_kmh": 60.0, "human": {}}
    v = run_members("passive", [m, dict(m, speed_kmh=80.0)], duration_s=8.0, window_s=(2.0, None), max_speed_kmh=80.0,
                    env_kwargs={"seat_params": sp})["ride_index"]
    for speed, got in zip((60.0, 80.0), v):
        ref = simulate("C", speed, 8.0, seat="passive", seed=0, seat_params=sp, window_s=(2.0, 8.0)).ride_index[0]
        assert got == pytest.approx(ref, rel=1e-9)


def test_robust_skyhook_gain_is_the_best_that_keeps_the_end_stop_bound():
    """A small rerun of ``ridegym design --seats skyhook``: the robust gain is the lowest mean + 3 sigma of the
    evaluated gains that meet the end-stop bound (the nominal gain among them), both lie in the range."""
    from agents.studies.design import robust_gain_design

    svc = Service(order=1, road_seeds=(0, 1), human_cov=0.0, oversampling=1.2)
    r = robust_gain_design("skyhook", "C", svc, bounds=(300.0, 3000.0), duration_s=8.0, grid=3, max_evaluations=2)
    nom, rob = r["nominal"], r["robust"]
    limit = 0.98 * SeatParams().stroke
    assert rob["feasible"] and rob["travel_quantile_m"] <= limit
    # the best mean + 3 sigma of every evaluated gain that keeps the bound; the nominal gain was among them
    feasible = [h for h in r["search"]["history"]["robust"] if h["travel_quantile_m"] <= limit]
    assert rob["mean_plus_3std"] == min(h["mean_plus_3std"] for h in feasible)
    assert any(h["c_sky"] == nom["c_sky"] for h in r["search"]["history"]["robust"])
    assert rob["mean_plus_3std"] <= nom["mean_plus_3std"] + 1e-12 or nom["travel_quantile_m"] > limit
    assert all(300.0 - 1e-6 <= d["c_sky"] <= 3000.0 + 1e-6 for d in (nom, rob))
    with pytest.raises(ValueError, match="seat='magic'"):
        robust_gain_design("magic")


def test_the_shipped_designs_are_robust():
    """agents/configs/robust_designs.json (``ridegym design``): for every seat the robust design's mean + 3 sigma
    under service is at most the nominal design's unless the nominal one breaks the end-stop bound, and for the
    passive seat on its road (D, where the stroke binds) strictly below it, with fewer end-stop contacts."""
    from agents.studies.design import load_design

    d = load_design()
    assert d is not None and set(d["designs"]) >= {"passive", "skyhook", "lqg"}, "rerun ridegym design"
    for seat, r in d["designs"].items():
        p_max = r["search"]["p_endstop_max"]
        # the robust design is the best of the designs that keep the end-stop bound: no worse than the nominal
        # one unless the nominal one breaks the bound (it then buys its lower spread with end-stop contacts)
        assert r["robust"]["mean_plus_3std"] <= r["nominal"]["mean_plus_3std"] + 1e-12 or \
            r["nominal"]["p_endstop"] > p_max, seat
        if r["robust"].get("feasible", True):
            assert r["robust"]["p_endstop"] <= p_max + 0.02, seat
    pas = d["designs"]["passive"]
    assert pas["road"] == "D" and pas["robust"]["mean_plus_3std"] < pas["nominal"]["mean_plus_3std"]
    assert pas["robust"]["p_endstop"] < pas["nominal"]["p_endstop"]


def test_a_surrogate_is_trusted_only_where_it_predicts_the_runs_it_was_not_fitted_to():
    """The LOO rule on synthetic runs (no simulation): a ride index linear in the inputs is fitted exactly
    (trusted: percentiles from the surrogate), pure noise is not (flagged: percentiles, mean and sigma from the
    runs themselves)."""
    from agents.studies.service import LOO_MAX, METRICS

    svc = Service(order=1, road_seeds=(0, 1, 2), human_cov=0.0, oversampling=3.0)
    p = plan(["C"], svc)
    n = len(p.members)
    runs = np.zeros(n)
    per = p.M
    for s in range(3):  # 0.3 + a linear function of the standard inputs, a seed-dependent offset
        runs[s * per:(s + 1) * per] = 0.3 + 0.01 * s + 0.02 * p.xi[0] - 0.01 * p.xi[1]
    base = {m: np.zeros(n) for m in METRICS}
    smooth = p.statistics({**base, "ride_index": runs})["C"].row
    assert smooth["surrogate_ok"] and smooth["loo_error"] < 1e-6 and smooth["percentile_source"] == "gpc"
    noise = runs.copy()
    noise[:-1] = 0.3 + 0.05 * np.random.default_rng(0).random(n - 1)
    rough = p.statistics({**base, "ride_index": noise})["C"].row
    assert not rough["surrogate_ok"] and rough["loo_error"] > LOO_MAX and rough["percentile_source"] == "runs"
    y = noise[:-1]
    assert rough["percentiles"]["P95"] == pytest.approx(np.percentile(y, 95))
    assert rough["std_mc"] == pytest.approx(np.std(y, ddof=1)) and rough["ride_index_runs"] == list(y)
