"""The lap-time view (issue 15): services, figure builders and callbacks, without a browser.

The numbers are checked against ``dv.grip_lap`` / ``dv.lap_time_sweep`` called directly (an
independent path: the services only reshape them) and against the track's own geometry.
"""

import json

import numpy as np
import plotly.graph_objects as go
import pytest
from dash import no_update

import dampviz as dv
from dampviz.dashboard import ids, services, style
from dampviz.dashboard import session as sess
from dampviz.dashboard.views import laptime

from conftest import callback_request

SCALE = (0.75, 1.0, 1.5)          # a short sweep: 3 laps per curve


def _fig(fig):
    """A builder's plain dict, validated by loading it into go.Figure."""
    assert isinstance(fig, dict) and set(fig) == {"data", "layout"}
    return go.Figure(fig)


@pytest.fixture(scope="module")
def s():
    return sess.default_session()


@pytest.fixture(scope="module")
def b(s):
    """A baseline two clicks softer at the front LS bump."""
    setup = services.setup_of(s)
    c = setup.corner("FL").clicks["ls_bump"]
    return sess.with_setups(s, clicks=setup.with_clicks("front", "ls_bump", c + 2))


@pytest.fixture(scope="module")
def cur(s):
    return services.lap_time(s)


@pytest.fixture(scope="module")
def base(b):
    return services.lap_time(b)


@pytest.fixture(scope="module")
def sweep(s):
    seen = []
    out = services.lap_time_sweep(s, ["front.ls"], progress=lambda d, n: seen.append((d, n)),
                                  scale=SCALE)
    return out, seen


# ---- services -----------------------------------------------------------------------------------
def test_lap_time_is_the_cores_grip_lap(s, cur):
    r = dv.grip_lap(services.setup_of(s))
    assert cur["lap_time_s"] == pytest.approx(r.lap_time_s, rel=0, abs=1e-12)
    assert cur["reference_lap_time_s"] == pytest.approx(r.reference_lap_time_s, abs=1e-12)
    assert cur["passes"] == r.passes and cur["convergence"] == r.convergence
    lost = [row["time_lost_s"] for row in cur["segments"]]
    np.testing.assert_allclose(lost, r.segments["time_lost_s"].to_numpy(), rtol=0, atol=1e-12)
    # the segments add up to the lap, and their losses to the lap's
    assert sum(row["time_s"] for row in cur["segments"]) == pytest.approx(cur["lap_time_s"],
                                                                         abs=1e-9)
    assert sum(lost) == pytest.approx(cur["time_lost_s"], abs=1e-9)
    assert set(cur["efficiency_pct"]) == {*dv.CORNERS, "car"}
    json.dumps(cur)                                   # plain numbers only (a few kB)
    assert len(json.dumps(cur)) < 20_000


def test_lap_time_is_memoised_per_setup_and_moves_with_the_dampers(s, cur, base):
    assert services.lap_time(json.loads(json.dumps(s))) is cur
    assert base["lap_time_s"] != cur["lap_time_s"]
    # the segments are the track's
    track = dv.default_track()
    assert [r["name"] for r in cur["segments"]] == [g.name for g in track.segments]
    assert cur["segments"][-1]["s_end_m"] == pytest.approx(track.length_m)


def test_sweep_is_the_cores_sweep_with_progress(s, cur, sweep):
    out, seen = sweep
    sw = dv.lap_time_sweep(services.setup_of(s), scale=SCALE, adjusters=["front.ls"])
    np.testing.assert_allclose(out["lap_time_s"], sw.lap_time_s, rtol=0, atol=1e-12)
    np.testing.assert_allclose(out["by_adjuster"]["front.ls"], sw.by_adjuster["front.ls"],
                               rtol=0, atol=1e-12)
    assert out["fastest_scale"] == sw.fastest_scale
    # the factor-1 point is the setup itself, computed cold like the strip's lap time
    assert out["lap_time_s"][1] == pytest.approx(cur["lap_time_s"], abs=1e-9)
    done = [d for d, _ in seen]
    assert done == sorted(done) and done[-1] == seen[-1][1] == 2 * len(SCALE)


def test_sweep_adjusters_are_checked():
    assert services.sweep_adjusters(["rear.hs", "front.ls"]) == ["front.ls", "rear.hs"]
    with pytest.raises(ValueError, match="sweep adjusters must be a list of"):
        services.sweep_adjusters(["front.banana"])
    with pytest.raises(ValueError, match="sweep adjusters must be a list of"):
        services.sweep_adjusters("front.ls")


# ---- figures ------------------------------------------------------------------------------------
def test_sweep_figure_marks_current_fastest_and_baseline(sweep, base):
    out, _ = sweep
    fig = _fig(laptime.sweep_figure(out, base))
    by_name = {t.name: t for t in fig.data}
    allc = by_name["all damping (Fig. 6-5)"]
    np.testing.assert_allclose(allc.x, 100.0 * (np.array(SCALE) - 1.0))
    np.testing.assert_allclose(allc.y, out["lap_time_s"], atol=1e-5)
    star = by_name["fastest, all damping (Fig. 6-5)"]
    i = int(np.argmin(out["lap_time_s"]))
    assert star.x[0] == pytest.approx(100.0 * (SCALE[i] - 1.0))
    assert star.marker.symbol == "star"
    now = by_name["current setup"]
    assert now.x == (0.0,) and now.y[0] == pytest.approx(out["lap_time_s"][1], abs=1e-5)
    assert "front low speed (Fig. 6-6)" in by_name
    line = fig.layout.shapes[0]
    assert line.y0 == line.y1 == pytest.approx(base["lap_time_s"])
    assert "[%]" in fig.layout.xaxis.title.text and "[s]" in fig.layout.yaxis.title.text
    assert all("%" in t.hovertemplate and " s" in t.hovertemplate for t in fig.data)
    # without a baseline: no line
    assert not _fig(laptime.sweep_figure(out)).layout.shapes


def test_track_map_colours_each_point_by_its_segments_time_lost(cur):
    s_m, x_m, y_m = services.track_map()
    fig = _fig(laptime.track_map_figure(cur, s_m, x_m, y_m))
    pts = next(t for t in fig.data if t.name == "time lost per segment")
    track = dv.default_track()
    k = track.segment_index(np.asarray(s_m)[:-1])          # the track's own segment lookup
    lost_ms = np.array([1000.0 * r["time_lost_s"] for r in cur["segments"]])
    np.testing.assert_allclose(np.asarray(pts.marker.color)[:-1], lost_ms[k], atol=0.006)
    assert pts.marker.colorbar.title.text == "time lost [ms]"
    assert "ms" in pts.hovertemplate and "%" in pts.hovertemplate
    assert fig.layout.yaxis.scaleanchor == "x"
    assert fig.layout.xaxis.title.text == "x [m]" and fig.layout.yaxis.title.text == "y [m]"
    # the units switch: the same map in feet (1 ft = 0.3048 m), the colours unchanged
    imp = _fig(laptime.track_map_figure(cur, s_m, x_m, y_m, "imperial"))
    ipts = next(t for t in imp.data if t.name == "time lost per segment")
    np.testing.assert_allclose(np.asarray(ipts.x) * 0.3048, np.asarray(pts.x), rtol=1e-3)
    assert list(ipts.marker.color) == list(pts.marker.color)
    assert imp.layout.xaxis.title.text == "x [ft]" and " ft<extra>" in ipts.hovertemplate
    corners = [r["name"] for r in cur["segments"] if r["kind"] == "corner"]
    assert [a.text for a in fig.layout.annotations] == corners
    # the map closes on itself (the track's geometry)
    assert np.hypot(x_m[-1] - x_m[0], y_m[-1] - y_m[0]) < 1.0


def test_efficiency_figure_is_per_segment_and_tyre(cur, base):
    fig = _fig(laptime.efficiency_figure(cur, base))
    bars = [t for t in fig.data if t.type == "bar"]
    assert [t.name.split(" ")[0] for t in bars] == list(dv.CORNERS)
    for t, c in zip(bars, dv.CORNERS):
        assert t.marker.color == style.CORNER_COLOURS[c]
        np.testing.assert_allclose(t.y, [r[f"efficiency_{c}_pct"] for r in cur["segments"]],
                                   atol=0.006)
        assert f"{cur['efficiency_pct'][c]:.1f} %" in t.name
    assert any(t.name == "whole car · baseline" for t in fig.data)
    assert fig.layout.yaxis.title.text == "tyre efficiency [%]"
    lo, hi = fig.layout.yaxis.range
    assert lo < min(min(t.y) for t in bars) and hi > max(max(t.y) for t in bars)


def test_strip_shows_lap_time_and_change_in_ms(cur, base):
    kids = laptime.strip_children(cur, base)
    assert kids[0].children == f"{cur['lap_time_s']:.3f} s"
    d = round(1000.0 * (cur["lap_time_s"] - base["lap_time_s"]), 1)
    assert kids[1].children.startswith(f" Δ {d + 0.0:+.1f} ms (")
    tol = laptime.change_tolerance_ms(cur, base)
    assert kids[1].className == ("delta zero" if abs(d) <= tol else
                                 "delta good" if d < 0 else "delta bad")
    assert laptime.strip_children(cur, cur)[1].className == "delta zero"
    assert len(laptime.strip_children(cur)) == 2                # no baseline: no change


# ---- callbacks ----------------------------------------------------------------------------------
def test_lap_time_button_fills_the_strip_and_records_what_for(app, client, s, b, cur, base):
    body = callback_request(app, ids.LAPTIME_STRIP + ".children", values={
        (ids.STORE_SETUP, "data"): s, (ids.STORE_BASELINE, "data"): b,
        (ids.BUTTON_LAPTIME, "n_clicks"): 1}, changed=[ids.BUTTON_LAPTIME + ".n_clicks"])
    r = client.post("/_dash-update-component", json=body)
    assert r.status_code == 200
    resp = r.get_json()["response"]
    text = json.dumps(resp[ids.LAPTIME_STRIP]["children"])
    assert f"{cur['lap_time_s']:.3f} s" in text and "ms" in text
    assert resp[ids.STORE_LAPTIME]["data"] == {"lap": laptime.live(s), "base": laptime.live(b)}


def test_lap_time_button_with_a_bad_setup_shows_the_message(app, client, s):
    bad = json.loads(json.dumps(s))
    bad["clicks"]["corners"]["FL"]["clicks"]["ls_bump"] = 999
    body = callback_request(app, ids.LAPTIME_STRIP + ".children", values={
        (ids.STORE_SETUP, "data"): bad, (ids.BUTTON_LAPTIME, "n_clicks"): 1},
        changed=[ids.BUTTON_LAPTIME + ".n_clicks"])
    r = client.post("/_dash-update-component", json=body)
    assert r.status_code == 200
    ans = r.get_json()
    assert "outside its range" in ans["sideUpdate"]["alert-error"]["children"]
    assert ans["response"] == {}


def _view(app, client, g):
    body = callback_request(app, ids.GRAPH_LAPTIME_MAP + ".figure",
                            values={(ids.gate(laptime.NAME), "data"): g},
                            changed=[ids.gate(laptime.NAME) + ".data"])
    r = client.post("/_dash-update-component", json=body)
    assert r.status_code == 200
    return r


def test_view_waits_for_the_button_then_draws_then_marks_stale(app, client, s, b, cur):
    o = dict(sess.DEFAULT_OPTIONS)
    r = _view(app, client, {"setup": s, "baseline": None, "options": o, "view": [None]})
    resp = r.get_json()["response"]
    assert "press “Lap time”" in resp[ids.LAPTIME_INFO]["children"]
    lt = {"lap": laptime.live(s), "base": None}
    resp = _view(app, client, {"setup": s, "baseline": None, "options": o,
                               "view": [lt]}).get_json()["response"]
    assert f"Lap {cur['lap_time_s']:.3f} s" in resp[ids.LAPTIME_INFO]["children"]
    _fig(resp[ids.GRAPH_LAPTIME_MAP]["figure"])
    _fig(resp[ids.GRAPH_LAPTIME_EFF]["figure"])
    # the sliders moved: the figures stay (not in the response), the info says so
    resp = _view(app, client, {"setup": b, "baseline": None, "options": o,
                               "view": [lt]}).get_json()["response"]
    # (and the record of what the browser shows, the sent store, and the relay, which writes
    # the info line at once: framework.py)
    assert set(resp) - {ids.SENT, ids.RELAY_MOVE} == {ids.LAPTIME_INFO}
    assert resp[ids.RELAY_MOVE]["pending"]["now"] is True
    assert "has moved since" in resp[ids.LAPTIME_INFO]["children"]


def test_view_rejects_a_forged_gate(app, client, s):
    r = _view(app, client, {"setup": s, "baseline": None, "options": {}, "view": [1, 2]})
    assert "view input must carry 1 view choices" in \
        r.get_json()["sideUpdate"]["alert-error"]["children"]


def test_sweep_job_reports_progress_and_errors(s, b):
    seen = []
    fig, rec, status = laptime.sweep_job(seen.append, s, b, [], scale=SCALE)
    _fig(fig)
    assert rec == {"lap": laptime.live(s), "adjusters": []}
    n = len(SCALE) + 1                                  # + the baseline's lap
    assert seen[0] == ["0", str(n), f"lap 0 of {n}"] and seen[-1][0] == str(n)
    assert [int(p[0]) for p in seen] == sorted(int(p[0]) for p in seen)
    assert status.startswith(f"{n} laps in ") and "fastest at" in status
    out = laptime.sweep_job(seen.append, s, None, ["front.banana"], scale=SCALE)
    assert out == (no_update, no_update, "the sweep failed: see the message above")
