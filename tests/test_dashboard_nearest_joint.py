"""The R view's "Set nearest clicks": both axles solved together (the R map's joint optimum),
the histogram verdict of the proposed clicks shown before "Apply" sets them (issue 23)."""

import json

import numpy as np
import pytest

import dampviz as dv
from dampviz.dashboard import ids, proposal, services
from dampviz.dashboard import session as sess
from dampviz.dashboard.views import criterion
from dampviz.dashboard import nearest

from conftest import callback_request


@pytest.fixture()
def s():
    return sess.default_session()


@pytest.fixture()
def o():
    return json.loads(json.dumps(sess.DEFAULT_OPTIONS))


def test_the_joint_optimum_is_the_minimum_of_both_tyres_r_together(s, o):
    j = criterion.r_joint_optimum(s, o)
    m = services.metrics(s, o)
    opts = sess.options_of(o)
    kw = dict(road=opts.road_psd(), method=opts.r_method, g=opts.g)
    # an independent computation: a fine map around it has no lower sum (to 1e-6 of R)
    gf = np.linspace(0.8 * j["front"], 1.2 * j["front"], 41)
    gr = np.linspace(0.8 * j["rear"], 1.2 * j["rear"], 41)
    cmap = dv.criterion_map(m.vehicle, c_front_grid=gf, c_rear_grid=gr, **kw)
    assert cmap.total.min() >= j["r_sum"] - 1e-6
    r = dv.evaluation_criterion(m.vehicle, j["front"], j["rear"], **kw)
    assert float(r.front) + float(r.rear) == pytest.approx(j["r_sum"], abs=1e-12)
    # not the optima of the sweeps, each found with the other axle held
    held = criterion.r_optimum(s, o)
    rh = dv.evaluation_criterion(m.vehicle, held["front"], held["rear"], **kw)
    assert float(rh.front) + float(rh.rear) >= j["r_sum"]


def test_the_button_proposes_the_joint_optimums_clicks_for_confirmation(app, client, s, o):
    cb = next(c for c in app._callback_list if not c.get("clientside_function")
              and any(i["id"] == ids.CRIT_NEAREST_BUTTON for i in c["inputs"]))
    body = callback_request(app, cb["output"], values={(ids.CRIT_NEAREST_BUTTON, "n_clicks"): 1},
                            changed=[f"{ids.CRIT_NEAREST_BUTTON}.n_clicks"])
    r = client.post("/_dash-update-component", json=body)
    assert r.status_code == 200, r.get_data(as_text=True)[:300]
    resp = r.get_json()["response"]
    pending = resp[ids.STORE_PENDING]["data"]
    # a proposal waiting for the confirmation dialog (which shows its histogram verdict)
    assert proposal.is_waiting(pending)
    note = resp[ids.CRIT_NEAREST_NOTE]["children"]
    assert "joint optimum" in note and "nothing pinned" in note
    # its clicks are the nearest to the joint optimum, not to the held-axle optima
    j = criterion.r_joint_optimum(s, o)
    want, _, _ = nearest.nearest_clicks_session(s, j, "x")
    assert sess.clicks_of(pending["session"]) == sess.clicks_of(want)
    lines = proposal.verdict_lines(pending["session"], o)
    assert {c for c, _st, _t in lines} >= {"FL", "FR"}
