"""Tests of dampviz.optimise: the click optimiser and its objective."""

from pathlib import Path

import numpy as np
import pytest

import dampviz as dv
from dampviz import optimise as opt

ROOT = Path(__file__).resolve().parent.parent
FRONT_6_5 = {"ls_bump": 1, "hs_bump": 22, "ls_rebound": 11, "hs_rebound": 25}   # Table 6-5


@pytest.fixture(scope="module")
def car():
    return dv.Vehicle.v8_supercar()


@pytest.fixture(scope="module")
def models():
    return (dv.DamperModel.from_csv(ROOT / "data" / "dampers" / "example_front.csv"),
            dv.DamperModel.from_csv(ROOT / "data" / "dampers" / "example_rear.csv"))


@pytest.fixture(scope="module")
def setup_6_9(car, models):
    # the example models' defaults: Table 6-9 at the front, Table 6-5 at the rear
    return dv.Setup.from_clicks(car, *models)


@pytest.fixture(scope="module")
def setup_6_5(setup_6_9):
    return setup_6_9.with_corner_clicks("front", FRONT_6_5)


@pytest.fixture(scope="module")
def result_6_5(setup_6_5):
    # the default targets (section 6.3 front rule with the bell-shape check); a 10 s rig sweep
    # keeps the test short (the comparison below uses this same objective)
    return dv.optimise_clicks(setup_6_5, dv.ClickObjective(rig_duration_s=10.0))


R_ONLY = dict(cpl_weight=0.0, r_weight=1.0, front_targets=None, eq_source="gaussian")


# ------------------------------------------------------------------------------------------
# bad input: refused before any simulation
# ------------------------------------------------------------------------------------------
@pytest.fixture
def no_work(monkeypatch):
    def boom(*a, **k):
        raise AssertionError("a simulation ran before the input was checked")
    monkeypatch.setattr(opt, "simulated_lap_histogram", boom)
    monkeypatch.setattr(opt, "seven_post_cpl", boom)
    monkeypatch.setattr(opt, "evaluation_criterion", boom)


@pytest.mark.parametrize("kwargs, pattern", [
    (dict(cpl_weight=0.0, r_weight=0.0), r"weights .* are all zero"),
    (dict(cpl_weight=-1.0), r"cpl_weight must be >= 0 \(a weight\), got -1.0"),
    (dict(r_weight=-0.5), r"r_weight must be >= 0"),
    (dict(r_weight=float("nan")), r"r_weight must be a finite number"),
    (dict(lap_time_weight=-2.0), r"lap_time_weight must be >= 0"),
    (dict(rear_targets={"ls_bump_pct": 120.0}),
     r"rear_targets: ls_bump_pct must be in 0\.\.100 %, got 120"),
    (dict(rear_targets={"ls_rebound_pct": -5.0}), r"rear_targets: ls_rebound_pct must be in"),
    (dict(rear_targets={"ls_bump": 20.0}), r"rear_targets has unknown field\(s\) \['ls_bump'\]"),
    (dict(rig_mode="bounce"), r"rig_mode must be one of"),
    (dict(r_method="exact"), r"r_method must be one of"),
    (dict(eq_source="dyno"), r"eq_source must be one of"),
    (dict(road=3.0), r"road must be a preset name or a RoadPSD"),
])
def test_impossible_objectives_are_refused(kwargs, pattern, no_work):
    with pytest.raises(ValueError, match=pattern):
        dv.ClickObjective(**kwargs)


def test_rear_target_out_of_range_as_histogram_targets():
    with pytest.raises(ValueError, match=r"ls_bump_pct must be in 0\.\.100 %"):
        dv.ClickObjective(rear_targets=dv.HistogramTargets(ls_bump_pct=101.0))


def test_lap_time_weight_without_the_laptime_module(monkeypatch):
    monkeypatch.setattr(opt, "laptime_available", lambda: False)
    with pytest.raises(ValueError, match=r"lap_time_weight=1.0 needs dampviz\.laptime"):
        dv.ClickObjective(lap_time_weight=1.0)
    assert dv.ClickObjective(lap_time_weight=0.0).lap_time_weight == 0.0


@pytest.mark.parametrize("locked", [
    ("ls_bump", "hs_bump", "ls_rebound", "hs_rebound"),
    ["front.ls_bump", "front.hs_bump", "front.ls_rebound", "front.hs_rebound",
     ("rear", "ls_bump"), ("rear", "hs_bump"), "RL.ls_rebound", "RR.hs_rebound"],
])
def test_all_locked_is_refused_before_any_work(setup_6_9, locked, no_work):
    with pytest.raises(ValueError, match=r"every adjuster is locked \(8 of 8\): nothing to"):
        dv.optimise_clicks(setup_6_9, locked=locked)


@pytest.mark.parametrize("kwargs, pattern", [
    (dict(locked=("front.lsbump",)), r"adjuster must be one of .* got 'lsbump'"),
    (dict(locked=("middle.ls_bump",)), r"target must be 'front', 'rear' or one of"),
    (dict(locked=(3,)), r"locked entries are"),
    (dict(objective="fast"), r"objective must be a ClickObjective, got str"),
    (dict(per_corner=1), r"per_corner must be True or False"),
    (dict(progress=5), r"progress must be callable"),
    (dict(max_candidates=0), r"max_candidates must be an integer >= 1"),
    (dict(tol=-1e-3), r"tol must be a finite number >= 0"),
])
def test_bad_arguments(setup_6_9, kwargs, pattern, no_work):
    with pytest.raises(ValueError, match=pattern):
        dv.optimise_clicks(setup_6_9, **kwargs)


def test_direct_and_unlinked_setups_are_refused(car, setup_6_9, no_work):
    d = dv.Damper(9674.0, 9674.0, 9674.0, 9674.0, 0.1, 0.05)
    with pytest.raises(ValueError, match=r"needs a clicks-mode setup"):
        dv.optimise_clicks(dv.Setup.direct(car, d, d))
    odd = setup_6_9.with_clicks("FL", "ls_bump", 6)
    with pytest.raises(ValueError, match=r"left and right linked .* pass per_corner=True"):
        dv.optimise_clicks(odd)


# ------------------------------------------------------------------------------------------
# a purely linear problem: R only, click maps with equal LS and HS coefficients
# ------------------------------------------------------------------------------------------
def _linear_model():
    # log-linear 20000 -> 1000 N*s/m at the damper over clicks 0..30, the same table for all
    # four adjusters; knees at 3 m/s, far above any damper velocity (and 4.8 m/s at the wheel
    # through MR 0.63, inside the plausible knee range), so the damper is linear
    # in each direction and its Gaussian equivalent coefficient is (c_bump + c_rebound) / 2
    c = 20000.0 * (1000.0 / 20000.0) ** (np.arange(31) / 30.0)
    table = {a: [float(x) for x in c] for a in dv.ADJUSTERS}
    model = dv.DamperModel.build("linear test", "dampviz tests", table, 3.0, 3.0,
                                 {a: 0 for a in dv.ADJUSTERS}, example=True)
    return model, c


def test_linear_problem_lands_within_one_click_of_the_criterion_sweep_optimum(car):
    model, c_damper = _linear_model()
    start = dv.Setup.from_clicks(car, model, model)          # every click 0: the hardest
    objective = dv.ClickObjective(**R_ONLY)
    res = dv.optimise_clicks(start, objective, tol=0.0)
    assert res.feasible and res.evaluations == 0              # no constraint: no lap needed
    assert res.objective < res.start_objective
    # the criterion sweep over both axles (criterion_map) of the same objective: R of each
    # axle relative to the start's, summed (the half car couples the axles, so the joint
    # optimum is not the per-axle iteration of section 4.3)
    def argmin_map(grid_f, grid_r):
        cmap = dv.criterion_map(car, grid_f, grid_r, method="spectral")
        total = cmap.front / res.start.terms["r_front"] + cmap.rear / res.start.terms["r_rear"]
        i_r, i_f = np.unravel_index(np.argmin(total), total.shape)
        assert 0 < i_f < grid_f.size - 1 and 0 < i_r < grid_r.size - 1    # inside the map
        return grid_f[i_f], grid_r[i_r]

    c_f, c_r = argmin_map(np.arange(1000.0, 8001.0, 100.0), np.arange(1000.0, 8001.0, 100.0))
    grid_f, grid_r = np.arange(c_f - 100, c_f + 101, 10.0), np.arange(c_r - 100, c_r + 101, 10.0)
    i_f, i_r = [int(np.argmin(np.abs(g - v))) for g, v in zip((grid_f, grid_r),
                                                              argmin_map(grid_f, grid_r))]
    opt_wheel = {"front": grid_f[i_f], "rear": grid_r[i_r]}
    for axle in ("front", "rear"):
        c_wheel = c_damper * car.mr(axle) ** 2
        k_star = int(np.argmin(np.abs(c_wheel - opt_wheel[axle])))
        lo, hi = c_wheel[min(k_star + 1, 30)], c_wheel[max(k_star - 1, 0)]
        got = res.best.c_eq_wheel_ns_m[axle]
        clicks = res.setup.corner("FL" if axle == "front" else "RL").clicks
        expect = 0.5 * (c_wheel[clicks["ls_bump"]] + c_wheel[clicks["ls_rebound"]])
        assert got == pytest.approx(expect, rel=1e-9)          # exactly the linear mean
        assert lo <= got <= hi, (axle, got, lo, hi, opt_wheel[axle])


def test_progress_reports_and_cancels(car):
    model, _ = _linear_model()
    start = dv.Setup.from_clicks(car, model, model)
    seen = []

    def stop_at_five(evaluations, best, info):
        seen.append((evaluations, best, info))
        return info.candidates >= 5

    res = dv.optimise_clicks(start, dv.ClickObjective(**R_ONLY), progress=stop_at_five)
    assert res.cancelled and res.candidates == 5 and res.message.startswith("cancelled")
    assert [s[2].candidates for s in seen] == [1, 2, 3, 4, 5]   # no lap: one call each
    bests = [s[1] for s in seen]
    assert all(b2 <= b1 for b1, b2 in zip(bests, bests[1:]))
    assert isinstance(seen[-1][2], dv.OptimiseProgress) and seen[-1][2].best_feasible

    def raise_at_three(evaluations, best, info):
        if info.candidates >= 3:
            raise dv.OptimiseCancelled
    res = dv.optimise_clicks(start, dv.ClickObjective(**R_ONLY), progress=raise_at_three)
    assert res.cancelled and res.candidates == 3
    assert res.objective <= res.start_objective

    def broken(evaluations, best, info):
        raise RuntimeError("callback bug")
    with pytest.raises(RuntimeError, match="callback bug"):
        dv.optimise_clicks(start, dv.ClickObjective(**R_ONLY), progress=broken)


def test_per_corner_and_locked(car):
    model, _ = _linear_model()
    start = dv.Setup.from_clicks(car, model, model)
    res = dv.optimise_clicks(start, dv.ClickObjective(**R_ONLY), per_corner=True,
                             locked=("FL.ls_bump", "rear.hs_bump", "hs_rebound"),
                             max_candidates=60)
    clicks = {c: res.setup.corner(c).clicks for c in ("FL", "FR", "RL", "RR")}
    assert clicks["FL"]["ls_bump"] == 0
    assert clicks["RL"]["hs_bump"] == 0 and clicks["RR"]["hs_bump"] == 0
    assert all(clicks[c]["hs_rebound"] == 0 for c in clicks)
    assert clicks["FR"]["ls_bump"] > 0                         # FR moves without FL
    assert "FL_ls_bump" in res.table and "front_ls_bump" not in res.table
    assert res.objective <= res.start_objective


# ------------------------------------------------------------------------------------------
# from the thesis' lap-time optimum (Table 6-5)
# ------------------------------------------------------------------------------------------
def test_from_table_6_5_the_optimum_passes_and_beats_table_6_9(result_6_5, setup_6_9,
                                                               setup_6_5):
    res = result_6_5
    assert not res.start.feasible                              # 6-5 fails the 20 % rule
    assert res.feasible, res.message
    assert set(res.verdicts) == {"FL", "FR"}
    assert all(v.status == "pass" for v in res.verdicts.values())
    for v in res.verdicts.values():
        assert 17.5 <= v.check("ls_bump_pct").value <= 22.5
        assert 17.5 <= v.check("ls_rebound_pct").value <= 22.5
        assert abs(v.check("ls_difference_pct").value) <= 3.0
    objective = res.objective_used
    e_6_9 = objective.evaluate(setup_6_9, reference=res.start)
    # no worse than Table 6-9 on the same objective: by rank (feasible first), and by value
    # whenever Table 6-9 is feasible too (its FR LS bump share sits near the band's edge)
    assert opt._sort_key(res.best) <= opt._sort_key(e_6_9)
    if e_6_9.feasible:
        assert res.objective <= e_6_9.objective
    # the start's objective on the same objective is the sum of the weights
    assert res.start_objective == pytest.approx(2.0, abs=1e-12)


def test_best_numbers_equal_a_fresh_re_simulation(result_6_5):
    res = result_6_5
    fresh = res.objective_used.evaluate(res.setup, reference=res.start)
    assert fresh.objective == res.objective
    assert fresh.parts == res.objective_parts
    assert fresh.terms == res.best.terms
    np.testing.assert_array_equal(fresh.cpl_per_tyre_n, res.best.cpl_per_tyre_n)
    for c in ("FL", "FR"):
        assert [ch.value for ch in fresh.verdicts[c].checks] == \
            [ch.value for ch in res.verdicts[c].checks]


def test_result_table_and_path(result_6_5):
    res = result_6_5
    t = res.table
    assert t.iloc[0]["status"] == "start" and len(t) == res.candidates
    assert res.path[0] == 0 and res.path[-1] == t["objective"].index[
        (t["front_ls_bump"] == res.setup.corner("FL").clicks["ls_bump"])
        & (t["rear_hs_rebound"] == res.setup.corner("RL").clicks["hs_rebound"])
        & (t["objective"] == res.objective)][0]
    assert int(t["lap_simulated"].sum()) == res.evaluations
    assert res.lap_runs == 3 * res.evaluations                 # three road seeds each
    assert t["status"].isin(["path", "best"]).sum() == len(res.path) - 1
    assert (t["status"] == "best").sum() == 1 and t.iloc[res.path[-1]]["status"] == "best"
    # the marks follow the numbers shown: no simulated feasible row has a lower objective than
    # the best, whatever the search's tolerance (stated in the table's attrs)
    sim = t[t["lap_simulated"] & t["feasible"].fillna(False).astype(bool)]
    assert sim["objective"].min() == res.objective
    assert t.attrs["tol"] == res.tol == pytest.approx(2e-3)
    assert set(t["status"]) <= {"start", "best", "path", "feasible", "infeasible",
                                "not simulated"}
    sim_inf = t[t["lap_simulated"] & ~t["feasible"].fillna(True).astype(bool)]
    assert (sim_inf["status"].isin(["infeasible", "path", "start"])).all()


def test_unreachable_rear_target_is_reported(setup_6_9):
    objective = dv.ClickObjective(rear_targets={"ls_bump_pct": 90.0, "ls_rebound_pct": 5.0})
    res = dv.optimise_clicks(setup_6_9, objective, max_candidates=3)
    assert not res.feasible
    assert "no candidate met every constraint" in res.message
    assert "RL ls_bump_pct" in res.message and "RR ls_bump_pct" in res.message
    assert set(res.verdicts) == {"FL", "FR", "RL", "RR"}


def test_lap_time_term_is_the_grip_lap(setup_6_9):
    laptime = pytest.importorskip("dampviz.laptime")
    objective = dv.ClickObjective(cpl_weight=0.0, r_weight=0.0, lap_time_weight=20.0,
                                  front_targets=None)
    harder = setup_6_9.with_clicks("front", "ls_bump", 2)
    e = objective.evaluate(harder, reference=setup_6_9)
    # the mean over the objective's road seeds (0, 1, 2) of the grip-aware lap time
    t = np.mean([laptime.grip_lap(harder, seed=k).lap_time_s for k in (0, 1, 2)])
    t0 = np.mean([laptime.grip_lap(setup_6_9, seed=k).lap_time_s for k in (0, 1, 2)])
    assert e.terms["lap_time_s"] == pytest.approx(t, rel=1e-15)
    assert e.reference_terms["lap_time_s"] == pytest.approx(t0, rel=1e-15)
    assert e.lap_time_per_seed_s == tuple(laptime.grip_lap(harder, seed=k).lap_time_s
                                          for k in (0, 1, 2))
    assert e.objective == pytest.approx(20.0 * t / t0, rel=1e-14)
    assert set(e.parts) == {"lap_time"} and e.verdicts == {} and e.feasible


def test_threads_change_nothing_but_the_time(setup_6_9):
    # an infeasible start: the Gauss-Newton differences run their laps in worker threads
    objective = dv.ClickObjective(rig_duration_s=5.0,
                                  rear_targets={"ls_bump_pct": 90.0, "ls_rebound_pct": 5.0})
    one = dv.optimise_clicks(setup_6_9, objective, max_candidates=6, threads=1)
    two = dv.optimise_clicks(setup_6_9, objective, max_candidates=6, threads=2)
    assert one.table.equals(two.table) and one.path == two.path
    assert one.evaluations == int(one.table["lap_simulated"].sum())
    with pytest.raises(ValueError, match=r"threads must be an integer in \[1, 64\]"):
        dv.optimise_clicks(setup_6_9, objective, threads=0)


# ------------------------------------------------------------------------------------------
# honest output: stops, the default road, the lap-time weight, seeds and noise
# ------------------------------------------------------------------------------------------
def test_default_objective_is_the_dashboards(no_work):
    o = dv.ClickObjective()
    assert o.road == "iso8608-A" and o.road_speed_kmh == 150.0
    assert o.road_psd == dv.road_psd("iso8608", road_class="A", speed_m_s=150.0 / 3.6)
    assert o.seeds == (0, 1, 2) and o.lap_mode == "live"
    assert dv.ClickObjective(seed=4).seeds == (4,)
    assert dv.ClickObjective(seeds=5).seeds == (0, 1, 2, 3, 4)
    assert dv.ClickObjective(road="thesis-script").road_psd == dv.road_psd("thesis-script")
    with pytest.raises(ValueError, match="seeds= or seed=, not both"):
        dv.ClickObjective(seed=1, seeds=(1, 2))
    with pytest.raises(ValueError, match="ClickObjective: seeds must be distinct"):
        dv.ClickObjective(seeds=(1, 1))
    with pytest.raises(ValueError, match="lap_mode must be one of"):
        dv.ClickObjective(lap_mode="fast")


def test_a_result_at_a_click_stop_is_flagged(car):
    # every click of this map is harder than R's optimum (about 4000 / 3300 N*s/m at the
    # wheel): R alone drives the LS adjusters to their softest click, a stop (the knees at
    # 1 m/s, the top of the plausible knee range, leave the HS adjusters almost without effect:
    # they are locked)
    c = 40000.0 * (15000.0 / 40000.0) ** (np.arange(11) / 10.0)
    table = {a: [float(x) for x in c] for a in dv.ADJUSTERS}
    model = dv.DamperModel.build("too hard", "dampviz tests", table, 1.0, 1.0,
                                 {a: 0 for a in dv.ADJUSTERS}, example=True)
    start = dv.Setup.from_clicks(car, model, model)
    res = dv.optimise_clicks(start, dv.ClickObjective(**R_ONLY), locked=("hs_bump", "hs_rebound"),
                             tol=0.0)
    free = [(t, a) for t in ("front", "rear") for a in ("ls_bump", "ls_rebound")]
    for t, a in free:
        assert res.setup.corner("FL" if t == "front" else "RL").clicks[a] == 10
    assert res.at_stop == {t: {a: "softest" for tt, a in free if tt == t}
                           for t in ("front", "rear")}
    assert "front LS bump at click 10 (the softest)" in res.message
    assert "click stop" in res.message
    # the locked HS adjusters sit at click 0 but are not free: not reported
    assert all(set(adjs) == {"ls_bump", "ls_rebound"} for adjs in res.at_stop.values())
    # an interior optimum (the linear maps of 31 clicks) has no stop to report
    model, _ = _linear_model()
    inner = dv.optimise_clicks(dv.Setup.from_clicks(car, model, model),
                               dv.ClickObjective(**R_ONLY), locked=("hs_bump", "hs_rebound"),
                               tol=0.0)
    assert inner.at_stop == {} and "click stop" not in inner.message


def test_a_lap_time_weight_that_cannot_move_the_objective_is_refused(setup_6_9):
    # the start loses about 0.45 s to the no-fluctuation reference on a 70.6 s lap (most of it
    # the tyres' force rebuild after load drops), so weight 0.2 can lower the objective by at
    # most about 0.0013, below the tolerance 1e-3 * 2.2
    with pytest.raises(ValueError, match=r"lap_time_weight=0.2: the lap-time term can lower the "
                                         r"objective by at most .* less than the search "
                                         r"tolerance .* Use a lap_time_weight above \d+"):
        dv.optimise_clicks(setup_6_9, dv.ClickObjective(lap_time_weight=0.2))


def test_default_run_reports_gain_band_noise_and_lap_changes(setup_6_9):
    res = dv.optimise_clicks(setup_6_9, dv.ClickObjective(rig_duration_s=10.0),
                             max_candidates=40)
    assert res.objective_used.seeds == (0, 1, 2)
    # the rig and R do not depend on the seed: the gain's band has no width
    assert res.gain_band.half_width == 0.0
    assert res.gain_band.mean == pytest.approx(res.gain, abs=1e-12)
    assert set(res.verdict_bands) == {"FL", "FR"}
    assert all(v.status in ("pass", "marginal") for v in res.verdict_bands.values()) or \
        not res.feasible
    if res.path[-1] != 0:
        assert set(res.lap_changes) == {"lap_time_s", "front_tyre_load_rms_pct",
                                        "rear_tyre_load_rms_pct"}
        lt = res.lap_changes["lap_time_s"]
        laps = [dv.grip_lap(s, seed=k).lap_time_s for s in (res.setup, setup_6_9)
                for k in (0, 1, 2)]
        assert lt.mean == pytest.approx(np.mean(laps[:3]) - np.mean(laps[3:]), abs=1e-12)
        assert res.within_noise == all(b.covers(0.0) for b in res.lap_changes.values())
        assert "on the simulated lap over seeds 0, 1, 2" in res.message
        assert ("within noise" in res.message) == res.within_noise


# ------------------------------------------------------------------------------------------
# the search's shortcuts find what the plain search finds
# ------------------------------------------------------------------------------------------
def _histogram_of_the_whole_log(setup, track, sample_rate_hz, seed, mode, corners):
    log = dv.simulate_lap(setup, track, sample_rate_hz, seed=seed, mode=mode)
    return dv.damper_histogram(log, corners=corners, car=setup.vehicle, targets=None)


def _plain_bisection(self, base, j, d, k_good, k_in=1):
    # the boundary by plain bisection between click 1 and k_good (the search before the
    # interpolated bracket)
    if k_good > 1 and not self.full(self._along(base, j, d, k_good)).feasible:
        k_in, k_out = 1, k_good
        while k_out - k_in > 1 and not self.cancelled:
            k = (k_in + k_out) // 2
            if self.full(self._along(base, j, d, k)).feasible:
                k_in = k
            else:
                k_out = k
        k_good = k_in
    return k_good


def test_the_fast_search_finds_what_the_plain_search_finds(setup_6_9, monkeypatch):
    """From the default setup, which fails the bell-shape check on the mean of three seeds (so
    the corrective phase runs): the shortcuts (verdicts from the damper positions alone, the
    line's feasibility boundary bracketed at the interpolated crossing, the objective's
    gallop stopped where the checks are predicted to leave their band, the first direction
    from the start's neighbours, worker threads) find the same optimum as the plain search
    (every verdict from simulate_lap's whole log, plain bisection, the gallop to the line's
    lowest objective, harder first, one thread). With the default 30 s rig the benchmark
    (benchmarks/bench_optimise.py) finds 1.9610 at front 4/27/5/14, rear 6/3/2/10 both
    ways, from 164 candidates and 222 laps down to 121 and 168."""
    objective = dv.ClickObjective(rig_duration_s=10.0)
    fast = dv.optimise_clicks(setup_6_9, objective)
    with monkeypatch.context() as m:
        m.setattr(opt, "simulated_lap_histogram", _histogram_of_the_whole_log)
        m.setattr(opt._Search, "_farthest_feasible", _plain_bisection)
        m.setattr(opt._Search, "_predicted_exit", lambda self, *a: None)
        m.setattr(opt, "_objective_gradient", lambda x0, free, cache: np.zeros(len(free)))
        plain = dv.optimise_clicks(setup_6_9, objective, threads=1)
    assert not fast.start.feasible and not plain.start.feasible
    assert fast.phases["restore feasibility"]["lap_sets"] > 0
    assert fast.feasible and plain.feasible
    for c in dv.CORNERS:
        assert fast.setup.corner(c).clicks == plain.setup.corner(c).clicks
    assert fast.objective == plain.objective
    assert fast.objective_parts == plain.objective_parts
    assert {c: v.status for c, v in fast.verdict_bands.items()} == \
        {c: v.status for c, v in plain.verdict_bands.items()}
    assert fast.at_stop == plain.at_stop and fast.within_noise == plain.within_noise
    for k, band in fast.lap_changes.items():
        assert band.mean == plain.lap_changes[k].mean
    # the cost per step adds up to the totals
    assert sum(p["candidates"] for p in fast.phases.values()) == fast.candidates
    assert sum(p["lap_sets"] for p in fast.phases.values()) == fast.evaluations
    assert sum(p["laps"] for p in fast.phases.values()) == fast.lap_runs


def test_the_optimisers_histogram_is_the_simulated_logs(setup_6_9):
    from dampviz.laptime import simulated_lap_histogram
    for mode in ("live", "full"):
        a = simulated_lap_histogram(setup_6_9, seed=1, mode=mode, corners=("FL", "FR"))
        b = _histogram_of_the_whole_log(setup_6_9, None, 500.0, 1, mode, ("FL", "FR"))
        assert a.source == b.source and a.included_s == b.included_s
        for c in ("FL", "FR"):
            for m in ("ls_bump_pct", "ls_rebound_pct", "hs_bump_pct", "hs_rebound_pct",
                      "skewness"):
                assert getattr(a[c], m) == getattr(b[c], m), (mode, c, m)
            assert np.array_equal(a[c].percent, b[c].percent)
    with pytest.raises(ValueError, match="mode must be one of"):
        simulated_lap_histogram(setup_6_9, mode="fast")
    with pytest.raises(ValueError, match="corners must be among"):
        simulated_lap_histogram(setup_6_9, corners=("XX",))
