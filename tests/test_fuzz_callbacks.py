"""Fuzz suite of the callbacks (issue 11): forged stores and payloads, extreme accepted inputs.

Every case is a ``/_dash-update-component`` request from the Flask test client, as the browser
(or someone writing requests by hand) would send it. A refused value must give a clear message
in ``alert-error`` (no exception class, server path or "internal error") and change nothing
(an empty response: every output keeps its state); no answer is a 500. Accepted extreme
inputs (direct mode at the largest allowed coefficients, the lightest allowed unsprung mass)
must answer; the slowest callback of the suite is printed at the end (the budget is 3 s).
"""

from __future__ import annotations

import copy
import json
import os
import re
import time

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dampviz.dashboard import cache, ids
from dampviz.dashboard import session as sess
from dampviz.limits import VEHICLE_LIMITS, WHEEL_LIMITS

from conftest import callback_request, print_slowest, strip_request

TIMES: list = []
CLASS_NAME = re.compile(r"\b[A-Z][A-Za-z]*(Error|Exception)\b")
S0 = sess.default_session()
O0 = dict(sess.DEFAULT_OPTIONS)
C_WHEEL = WHEEL_LIMITS["c_wheel_ns_m"]          # the accepted damping range at the wheel


@pytest.fixture(scope="module", autouse=True)
def report_slowest(request):
    yield
    print_slowest(request, "fuzz callbacks", TIMES)


def gate(s=None, o=None, b=None, view=None):
    g = {"setup": S0 if s is None else s, "baseline": b, "options": O0 if o is None else o}
    if view is not None:
        g["view"] = view
    return g


def post(app, client, output, values, changed, what=""):
    if output == "summary-strip.children":        # the strip: the session in a view's gate
        values, changed = strip_request(app, values)
    body = callback_request(app, output, values=values, changed=changed)
    t0 = time.perf_counter()
    r = client.post("/_dash-update-component", json=body)
    TIMES.append((time.perf_counter() - t0, what or output))
    assert r.status_code in (200, 204, 400), r.status_code
    assert "Traceback" not in r.get_data(as_text=True)
    return r


def assert_clean(msg):
    assert msg, "no message"
    assert "internal error" not in msg.lower(), msg
    assert not CLASS_NAME.search(msg), msg
    assert str(cache.cache_dir()) not in msg and "/tmp/" not in msg, msg
    assert not re.search(rf"\.{os.getpid()}\b", msg), msg


def refused(r):
    """The request was refused cleanly: a message, no output changed."""
    if r.status_code == 400:
        assert_clean(r.get_json()["error"])
        return
    if r.status_code == 204:
        return                                          # PreventUpdate: nothing changes
    ans = r.get_json()
    msg = ((ans.get("sideUpdate") or {}).get(ids.ALERT_ERROR) or {}).get("children")
    assert_clean(msg)
    assert ans.get("response") in ({}, None), list(ans.get("response") or {})


def forged(path, value):
    """The default session with one field (a path of keys) replaced."""
    s = copy.deepcopy(S0)
    node = s
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    return s


FL = ("clicks", "corners", "FL", "clicks", "ls_bump")
DFL = ("direct", "corners", "FL", "damper_at_damper")
FORGED_SESSIONS = {
    "none": None, "list": [1, 2], "text": "setup", "number": 3, "empty": {},
    "only-mode": {"mode": "clicks"}, "unknown-field": dict(S0, c_eq={"front": 1e6}),
    "mode-warp": dict(S0, mode="warp"), "per-corner-text": dict(S0, per_corner="yes"),
    "direct-at-moon": dict(S0, direct_at="moon"),
    "click-999": forged(FL, 999), "click-negative": forged(FL, -1), "click-text": forged(FL, "a"),
    "click-float": forged(FL, 1.5), "click-null": forged(FL, None), "click-huge-int": forged(FL, 10 ** 400),
    "click-list": forged(FL, [1]),
    "model-traversal": forged(("model_keys", "front"), "file:../../etc/passwd"),
    "model-missing-upload": forged(("model_keys", "front"), "model:" + "0" * 64),
    "model-wrong-kind": forged(("model_keys", "rear"), "vehicle:" + "0" * 64),
    "vehicle-missing-upload": forged(("vehicle_key",), "vehicle:" + "1" * 64),
    "vehicle-key-number": forged(("vehicle_key",), 7),
    "vehicle-key-5000": forged(("vehicle_key",), "file:" + "x" * 5000),
    "vehicle-mass-0.01": forged(("clicks", "vehicle", "m_u_front_kg"), 0.01),
    "vehicle-k-1e308": forged(("clicks", "vehicle", "k_wheel_front_n_m"), 1e308),
    "vehicle-schema-99": forged(("clicks", "vehicle", "schema_version"), 99),
    "vehicle-unknown": forged(("clicks", "vehicle", "turbo"), True),
    "direct-c-1e7": dict(forged(DFL + ("c_ls_bump",), 1e7), mode="direct"),
    "direct-c-negative": dict(forged(DFL + ("c_hs_bump",), -5.0), mode="direct"),
    "direct-c-text": dict(forged(DFL + ("c_ls_rebound",), "hard"), mode="direct"),
    "direct-knee-zero": dict(forged(DFL + ("v_knee_bump",), 0.0), mode="direct"),
    "direct-knee-huge": dict(forged(DFL + ("v_knee_rebound",), 1e300), mode="direct"),
    "direct-extra-param": dict(forged(DFL + ("c_magic",), 1.0), mode="direct"),
    "deep-nesting": forged(("clicks", "corners", "FL", "clicks"), json.loads("[" * 500 + "]" * 500)),
}
#: forged fields the strip never reads (the setup carries its vehicle): refused or harmless
SELECTOR_ONLY = {"vehicle-key-5000", "vehicle-key-number", "vehicle-missing-upload"}
FORGED_OPTIONS = {
    "g-1": dict(O0, g=1.0), "road-moon": dict(O0, road="moon"), "speed-negative":
        dict(O0, road_speed_kmh=-5), "speed-text": dict(O0, road_speed_kmh="fast"),
    "method-x": dict(O0, r_method="x"), "unknown-key": dict(O0, pwn=1),
    "eq-source-x": dict(O0, eq_source="x"), "options-list": [1], "options-none": None,
    "rear-targets-3": dict(O0, rear_targets=[1, 2, 3]),
}


@pytest.mark.parametrize("case", sorted(FORGED_SESSIONS))
def test_forged_session_in_the_summary_strip(app, client, case):
    r = post(app, client, "summary-strip.children",
             {(ids.STORE_SETUP, "data"): FORGED_SESSIONS[case]}, [f"{ids.STORE_SETUP}.data"],
             what=f"summary, session {case}")
    if case in SELECTOR_ONLY and r.status_code == 200 and not (
            r.get_json().get("sideUpdate") or {}).get(ids.ALERT_ERROR, {}).get("children"):
        return                      # the key only names the selector entry; the setup is whole
    refused(r)


@pytest.mark.parametrize("case", sorted(FORGED_OPTIONS))
def test_forged_options_in_the_summary_strip(app, client, case):
    r = post(app, client, "summary-strip.children",
             {(ids.STORE_OPTIONS, "data"): FORGED_OPTIONS[case]}, [f"{ids.STORE_OPTIONS}.data"],
             what=f"summary, options {case}")
    refused(r)


FORGED_GATES = {"text": "x", "list": [1], "no-options": {"setup": S0, "baseline": None},
                "extra-key": dict(gate(), extra=1), "bad-setup": gate(s={"mode": 1}),
                "bad-baseline": gate(b=[1]), "view-wrong-length": gate(view=[1, 2, 3, 4, 5, 6, 7])}


@pytest.mark.parametrize("view", ["frf", "rig", "curves", "hist"])
@pytest.mark.parametrize("case", sorted(FORGED_GATES))
def test_forged_gate(app, client, view, case):
    out = {"frf": "graph-frf.figure", "rig": "graph-rig.figure",
           "curves": "graph-damper-curves.figure", "hist": "graph-histogram.figure"}[view]
    if case == "view-wrong-length" and view != "hist":
        pytest.skip("only views with own choices read the view list")
    r = post(app, client, out, {(ids.gate(view), "data"): FORGED_GATES[case]},
             [f"{ids.gate(view)}.data"], what=f"{view} gate {case}")
    refused(r)


def test_malformed_request_bodies(client):
    for body in (b"{", b"[]", b"null", json.dumps({"output": 5}).encode(),
                 json.dumps({"output": "nope.children", "inputs": [], "changedPropIds": []}).encode(),
                 b"\xff\xfe\x00"):
        r = client.post("/_dash-update-component", data=body, content_type="application/json")
        assert r.status_code != 500 and 400 <= r.status_code < 500, (body, r.status_code)
        text = r.get_data(as_text=True)
        assert "Traceback" not in text
        if r.is_json and "error" in (r.get_json() or {}):
            assert_clean(r.get_json()["error"])


# --- extreme values that ARE accepted: answered in bounded time ------------------------------
def direct_at(c_wheel):
    s = dict(copy.deepcopy(S0), mode="direct")
    for k in ("FL", "FR", "RL", "RR"):
        d = s["direct"]["corners"][k]["damper_at_damper"]
        mr = S0["direct"]["vehicle"]["mr_front" if k[0] == "F" else "mr_rear"]
        for p in ("c_ls_bump", "c_hs_bump", "c_ls_rebound", "c_hs_rebound"):
            d[p] = c_wheel / mr ** 2
    return s


@pytest.mark.parametrize("c_wheel", [C_WHEEL.lo * 1.001, C_WHEEL.hi * 0.999])
@pytest.mark.parametrize("out,view", [("summary-strip.children", None),
                                      ("graph-rig.figure", "rig"), ("graph-frf.figure", "frf")])
def test_direct_mode_at_the_extreme_coefficients(app, client, c_wheel, out, view):
    s = direct_at(c_wheel)
    values = {(ids.STORE_SETUP, "data"): s}
    if view:
        values = {(ids.gate(view), "data"): gate(s=s)}
    r = post(app, client, out, values, [f"{list(values)[0][0]}.data"],
             what=f"{out} direct at {c_wheel:.0f} N*s/m at the wheel")
    assert r.status_code == 200
    ans = r.get_json()
    msg = ((ans.get("sideUpdate") or {}).get(ids.ALERT_ERROR) or {}).get("children")
    if msg:                                    # refused with a reason, never an internal error
        assert_clean(msg)
    else:
        assert ans["response"]


def test_lightest_allowed_unsprung_mass(app, client):
    s = forged(("clicks", "vehicle", "m_u_front_kg"), float(VEHICLE_LIMITS["m_u_front_kg"].lo))
    r = post(app, client, "summary-strip.children", {(ids.STORE_SETUP, "data"): s},
             [f"{ids.STORE_SETUP}.data"], what="summary, unsprung mass at its minimum")
    assert r.status_code == 200
    msg = ((r.get_json().get("sideUpdate") or {}).get(ids.ALERT_ERROR) or {}).get("children")
    if msg:
        assert_clean(msg)


# --- property-based: click payloads ---------------------------------------------------------
SETTINGS = settings(max_examples=25, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
CLICK = st.one_of(st.integers(-10 ** 6, 10 ** 6), st.floats(allow_nan=False), st.text(max_size=5),
                  st.none(), st.booleans(), st.lists(st.integers(), max_size=2))


@SETTINGS
@given(corner=st.sampled_from(["FL", "FR", "RL", "RR"]),
       adj=st.sampled_from(["ls_bump", "hs_bump", "ls_rebound", "hs_rebound", "zz"]),
       value=CLICK)
def test_click_payloads_property(app, client, corner, adj, value):
    s = copy.deepcopy(S0)
    s["clicks"]["corners"][corner]["clicks"][adj] = value
    r = post(app, client, "summary-strip.children", {(ids.STORE_SETUP, "data"): s},
             [f"{ids.STORE_SETUP}.data"], what="summary, click property")
    assert r.status_code in (200, 204, 400)
    if r.status_code == 200:
        ans = r.get_json()
        msg = ((ans.get("sideUpdate") or {}).get(ids.ALERT_ERROR) or {}).get("children")
        if msg:
            assert_clean(msg)
            assert ans.get("response") in ({}, None)
