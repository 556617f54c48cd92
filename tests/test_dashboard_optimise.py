"""Unit tests of the optimiser tab (issue 13): the request's validation (before any work starts),
the job with progress and cancel, the candidates table, "Apply", and the nearest clicks to a
linear optimum of the R and rig views."""

import json

import numpy as np
import pandas as pd
import pytest

import dampviz as dv
from conftest import callback_request
from dampviz.dashboard import ids
from dampviz.dashboard import session as sess
from dampviz.dashboard.views import criterion, rig
from dampviz.dashboard import nearest
from dampviz.dashboard.views import optimise as op

ALL4 = list(dv.ADJUSTERS)


@pytest.fixture()
def s():
    return sess.default_session()


@pytest.fixture()
def o():
    return json.loads(json.dumps(sess.DEFAULT_OPTIONS))


def _req(s, o, **kw):
    args = dict(w_cpl=1.0, w_r=1.0, w_lap=0.0, rig_mode="heave", rear_bump=None,
                rear_rebound=None, lock_front=[], lock_rear=[], budget=10)
    args.update(kw)
    return op.optimise_request(s, o, **args)


# --- the request ------------------------------------------------------------------------------
def test_a_good_request_is_plain_json_with_the_panel_values(s, o):
    req = _req(s, o, lock_front=["hs_rebound", "ls_bump"], rear_bump=30, rear_rebound=25.5,
               w_lap=2, budget=12)
    assert json.loads(json.dumps(req)) == req                  # what a dcc.Store can hold
    assert req["locked"] == {"front": ["ls_bump", "hs_rebound"], "rear": []}
    assert req["weights"] == {"cpl_weight": 1.0, "r_weight": 1.0, "lap_time_weight": 2.0}
    assert req["rear_targets"] == [30.0, 25.5] and req["max_candidates"] == 12
    assert req["per_corner"] is False and req["job"].isalnum()
    obj = op.objective_of(req)
    assert obj.rear_targets.ls_bump_pct == 30.0 and obj.rear_targets.ls_rebound_pct == 25.5
    assert obj.constrained_corners == ("FL", "FR", "RL", "RR")
    # the R method and road of the left column
    assert obj.r_method == sess.options_of(o).r_method and obj.rig_mode == "heave"
    assert obj.road == sess.options_of(o).road_psd()
    assert op._locked_list(req) == ["front.ls_bump", "front.hs_rebound"]


@pytest.mark.parametrize("kw,message", [
    (dict(lock_front=ALL4, lock_rear=ALL4), "every adjuster is locked"),
    (dict(w_cpl=0, w_r=0, w_lap=0), "all zero: there is nothing to minimise"),
    (dict(w_r=-1), "R weight must be >= 0"),
    (dict(w_cpl=None), "CPL weight is empty"),
    (dict(rear_bump=120, rear_rebound=20), r"rear LS bump target \[% of the lap\] must be <= 100"),
    (dict(rear_bump=20, rear_rebound=-5), r"rear LS rebound target .* must be >= 0"),
    (dict(rear_bump=20), "type both rear targets"),
    (dict(budget=0), r"budget \[candidates\] must be >= 1"),
    (dict(budget=2.5), "integer"),
    (dict(budget=None), "budget is empty"),
    (dict(rig_mode="bounce"), "rig mode must be one of"),
    (dict(lock_rear=["ls_bounce"]), "rear locks must be adjusters"),
])
def test_bad_objectives_are_refused_before_any_work(s, o, kw, message):
    with pytest.raises(dv.DampvizError, match=message):
        _req(s, o, **kw)


def test_direct_mode_is_refused(s, o):
    with pytest.raises(dv.DampvizError, match="damper mode is direct"):
        _req(sess.set_mode(s, "direct"), o)


def test_per_corner_sessions_optimise_per_corner(s, o):
    setup = sess.setups_of(s)["clicks"].with_clicks("FL", "ls_bump", 7)
    assert _req(sess.with_setups(s, clicks=setup), o)["per_corner"] is True
    assert _req(sess.set_per_corner(s, True), o)["per_corner"] is True


@pytest.mark.parametrize("values,message", [
    ({("input-optimise-w-cpl", "value"): 0, ("input-optimise-w-r", "value"): 0,
      ("input-optimise-w-lap", "value"): 0}, "nothing to minimise"),
    ({("input-optimise-w-r", "value"): -0.5}, "must be >= 0"),
    ({("check-optimise-lock-front", "value"): ALL4, ("check-optimise-lock-rear", "value"): ALL4},
     "every adjuster is locked"),
    ({("input-optimise-rear-ls-bump", "value"): 101,
      ("input-optimise-rear-ls-rebound", "value"): 20}, "must be <= 100"),
])
def test_the_optimise_button_answers_bad_input_in_the_banner(app, client, values, message):
    body = callback_request(app, ids.STORE_OPT_REQUEST,
                            values={("button-optimise", "n_clicks"): 1, **values},
                            changed=["button-optimise.n_clicks"])
    r = client.post("/_dash-update-component", json=body)
    assert r.status_code == 200
    got = r.get_json()
    assert message in got["sideUpdate"]["alert-error"]["children"]
    assert "response" not in got or ids.STORE_OPT_REQUEST not in got.get("response", {})


def test_the_optimise_button_writes_the_request(app, client):
    body = callback_request(app, ids.STORE_OPT_REQUEST,
                            values={("button-optimise", "n_clicks"): 1,
                                    ("input-optimise-budget", "value"): 5},
                            changed=["button-optimise.n_clicks"])
    r = client.post("/_dash-update-component", json=body)
    assert r.status_code == 200
    req = r.get_json()["response"][ids.STORE_OPT_REQUEST]["data"]
    assert req["max_candidates"] == 5 and req["weights"]["cpl_weight"] == 1.0


# --- the job: progress, cancel ----------------------------------------------------------------
def test_the_job_reports_progress_and_stops_on_cancel(s, o):
    req = _req(s, o, lock_rear=ALL4, lock_front=["hs_bump", "ls_rebound", "hs_rebound"],
               budget=50)
    seen = []
    res = op.run_optimisation(req, seen.append, cancelled=lambda: True)
    assert res.cancelled and res.candidates >= 1
    assert seen and all(len(p) == 3 for p in seen)
    assert seen[0][1] == "50" and int(seen[-1][0]) == res.candidates
    assert "best objective 2.0000" in seen[0][2]           # the start: the sum of the weights
    store = op.result_store(res, req)
    assert store["cancelled"] and store["clicks"] == sess.clicks_of(s)
    assert "cancelled: best so far" in op.status_text(res)
    # the table of a cancelled run still lists the start and marks the best
    html_text = str(op.candidates_table(res.table, res.path[-1]))
    assert "best" in html_text


def test_cancel_flags_live_in_the_job_cache():
    job = "abc123"
    assert not op._cancelled(job)
    op.request_cancel(job)
    assert op._cancelled(job)
    with pytest.raises(dv.DampvizError, match="unknown job"):
        op.request_cancel("../etc")


# --- the table ----------------------------------------------------------------------------------
def _table():
    df = pd.DataFrame({
        "front_ls_bump": [4, 5, 6, 3, 2], "front_hs_bump": [14] * 5, "front_ls_rebound": [4] * 5,
        "front_hs_rebound": [11] * 5, "rear_ls_bump": [2] * 5, "rear_hs_bump": [3] * 5,
        "rear_ls_rebound": [6] * 5, "rear_hs_rebound": [18] * 5,
        "objective": [2.0, 1.9, 1.5, 1.8, 1.2],
        "part_cpl": [1.0, 0.95, 0.7, 0.9, 0.6], "part_r": [1.0, 0.95, 0.8, 0.9, 0.6],
        "part_lap_time": [np.nan] * 5,
        "feasible": pd.array([True, True, False, pd.NA, True], dtype="boolean"),
        "status": ["start", "accepted", "not better", "not simulated", "accepted"]})
    df.index.name = "candidate"
    return df


def test_top_candidates_rank_feasible_first_then_by_objective():
    t = _table()
    assert op.top_candidates(t) == [4, 1, 0, 3, 2]        # feasible, unknown, infeasible
    assert op.top_candidates(t, 2) == [4, 1]


def test_candidates_table_lists_clicks_parts_feasibility_and_the_start():
    t = _table()
    div = op.candidates_table(t, best_row=4, n=2)
    rows = div.children[1].children[1].children
    first = [c.children for c in rows[0].children]
    assert first == ["4", "2/14/4/11", "2/3/6/18", "1.2000", "0.6000", "0.6000", "yes", "best"]
    assert [r.children[0].children for r in rows] == ["4", "1", "0"]    # the start added
    head = [h.children for h in div.children[1].children[0].children.children]
    assert "lap time part [-]" not in head and "cpl part [-]" in head
    assert op.click_columns(t) == ["front", "rear"]


# --- Apply ----------------------------------------------------------------------------------------
def _result(s, **clicks):
    c = sess.clicks_of(s)
    for k, v in clicks.items():
        corner, adj = k.split("__")
        c[corner][adj] = v
    return {"clicks": c, "start": sess.clicks_of(s), "vehicle": s["clicks"]["vehicle"],
            "model_keys": s["model_keys"], "objective": 1.9, "feasible": True,
            "cancelled": False}


def test_apply_pins_the_screen_and_moves_the_sliders_to_the_optimum(s):
    res = _result(s, FL__ls_bump=9, FR__ls_bump=9, RL__hs_rebound=3, RR__hs_rebound=3)
    new, base, label = op.apply_optimum(s, res)
    assert base == s and "baseline pinned" in label and "front 4/14/4/11" in label
    assert sess.clicks_of(new) == res["clicks"]
    assert new["mode"] == "clicks" and new["per_corner"] is False
    sess.setups_of(new)                                    # a valid session
    assert op.pending(new)["session"] == new


def test_apply_refuses_without_a_result_or_for_another_car(s):
    with pytest.raises(dv.DampvizError, match="nothing to apply"):
        op.apply_optimum(s, None)
    res = _result(s)
    res["model_keys"] = {"front": "file:other.csv", "rear": "file:example_rear.csv"}
    with pytest.raises(dv.DampvizError, match="another vehicle or other damper models"):
        op.apply_optimum(s, res)
    with pytest.raises(dv.DampvizError, match="click"):
        op.apply_optimum(s, _result(s, FL__ls_bump=99))   # outside the model's range


# --- nearest clicks to a linear optimum -----------------------------------------------------------
def _log_model():
    # 20000 -> 1000 N*s/m at the damper over clicks 0..30, log-linear, all four adjusters alike
    c = 20000.0 * (1000.0 / 20000.0) ** (np.arange(31) / 30.0)
    table = {a: [float(x) for x in c] for a in dv.ADJUSTERS}
    return dv.DamperModel.build("log test", "dampviz tests", table, 0.05, 0.05,
                                {a: 10 for a in dv.ADJUSTERS}, example=True), c


def test_nearest_click_is_the_nearest_coefficient_at_the_wheel():
    model, c = _log_model()
    mr = 0.63
    for k in (0, 7, 30):                                   # exactly a click's coefficient
        assert nearest.nearest_click(model, "ls_bump", mr, c[k] * mr ** 2) == (k, pytest.approx(
            c[k] * mr ** 2, rel=1e-12), True)
    # between clicks 11 and 12 (c falls with the click): 1 % of the gap from 12 -> 12, from 11 -> 11
    lo, hi = c[12] * mr ** 2, c[11] * mr ** 2
    assert nearest.nearest_click(model, "hs_bump", mr, lo + 0.01 * (hi - lo))[0] == 12
    assert nearest.nearest_click(model, "hs_bump", mr, hi - 0.01 * (hi - lo))[0] == 11
    # outside the range: the nearest end, flagged
    assert nearest.nearest_click(model, "ls_rebound", mr, 1e6)[::2] == (0, False)
    assert nearest.nearest_click(model, "ls_rebound", mr, 1.0)[::2] == (30, False)


def test_nearest_clicks_session_sets_both_corners_of_each_axle_and_warns_outside(s):
    setup = sess.setups_of(s)["clicks"]
    mr = {a: setup.vehicle.mr(a) for a in dv.AXLES}
    target = {"front": setup.model("front").coefficient("ls_bump", 12) * mr["front"] ** 2,
              "rear": setup.model("rear").coefficient("hs_rebound", 7) * mr["rear"] ** 2}
    new, note, warning = nearest.nearest_clicks_session(s, target, "test")
    c = sess.clicks_of(new)
    assert c["FL"] == c["FR"] and c["RL"] == c["RR"]
    assert c["FL"]["ls_bump"] == 12 and c["RL"]["hs_rebound"] == 7
    for axle, corner in (("front", "FL"), ("rear", "RL")):
        for a in dv.ADJUSTERS:                            # each click is the nearest one
            k = c[corner][a]
            model = setup.model(axle)
            lo, hi = model.ranges[a]
            err = [abs(model.coefficient(a, j) * mr[axle] ** 2 - target[axle])
                   for j in range(lo, hi + 1)]
            assert err[k - lo] == min(err)
    assert warning == "" and "nothing pinned" in note
    assert new["mode"] == "clicks"
    _, _, warning = nearest.nearest_clicks_session(s, {"front": 50000.0, "rear": 3000.0}, "test")
    assert "outside the click range of front LS bump" in warning and "rear" not in warning
    with pytest.raises(dv.DampvizError, match="damper mode is direct"):
        nearest.nearest_clicks_session(sess.set_mode(s, "direct"), target, "test")


def test_the_views_linear_optima_are_their_sweeps_minima(s, o):
    from dampviz.dashboard import services

    m = services.metrics(s, o)
    fs, rs = services.r_sweeps(m, o)
    r_opt = criterion.r_optimum(s, o)
    assert r_opt["front"] == fs.c_grid[int(np.argmin(fs.front))]
    assert r_opt["rear"] == rs.c_grid[int(np.argmin(rs.rear))]
    grid, front, rear = services.cpl_sweeps(m, "heave")
    c_opt = rig.cpl_optimum(s, o, "heave")
    assert front[list(grid).index(c_opt["front"])] == front.min()
    assert rear[list(grid).index(c_opt["rear"])] == rear.min()


def test_the_nearest_buttons_answer_through_store_pending(app, client):
    for button, note in ((ids.CRIT_NEAREST_BUTTON, ids.CRIT_NEAREST_NOTE),
                         (ids.RIG_NEAREST_BUTTON, ids.RIG_NEAREST_NOTE)):
        body = _for_button(app, button)
        r = client.post("/_dash-update-component", json=body)
        assert r.status_code == 200, r.get_data(as_text=True)[:300]
        resp = r.get_json()["response"]
        sess.setups_of(resp[ids.STORE_PENDING]["data"]["session"])
        assert "nothing pinned" in resp[note]["children"]


def _for_button(app, button):
    cb = next(c for c in app._callback_list if not c.get("clientside_function")
              and any(i["id"] == button for i in c["inputs"]))
    return callback_request(app, cb["output"], values={(button, "n_clicks"): 1},
                            changed=[f"{button}.n_clicks"])


def test_the_jobs_serial_r_kernel_equals_the_parallel_one():
    """The forked job's R kernel (no OpenMP) gives the core's numbers to the last bit."""
    from dampviz import criterion

    serial = op.fork_safe_kernels()["r_sums"]
    car = dv.Vehicle.v8_supercar()
    f = np.linspace(0.5, 30.0, 300)
    w = 2 * np.pi * f
    cf, cr = np.linspace(1000.0, 8000.0, 17), np.linspace(800.0, 6000.0, 17)
    args = (cf, cr, w, np.exp(-1j * w * 0.1), np.linspace(0, 1, 300), np.linspace(1, 2, 300),
            criterion._params(car))
    for spectral in (True, False):
        np.testing.assert_array_equal(serial(*args, spectral),
                                      criterion._half_car_r_sums(*args, spectral))


def test_the_job_outputs_and_a_tampered_request(s, o):
    from dash import no_update

    req = _req(s, o, lock_rear=ALL4, lock_front=["hs_bump", "ls_rebound", "hs_rebound"],
               budget=2)
    table, store, status, disabled = op.optimise_job_outputs(req, forked=False)
    assert disabled is False and status.startswith("optimum: objective 2.0000")
    assert store["clicks"] == sess.clicks_of(s) and "best" in str(table)
    bad = json.loads(json.dumps(req))
    bad["weights"]["r_weight"] = -3.0                    # the store came back from the browser
    assert op.optimise_job_outputs(bad, forked=False)[:2] == (no_update, no_update)
