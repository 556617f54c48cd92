"""The histogram view's road-seed band (issue 23): computed in the background after the move's
answer, read by a poll that never computes, shown as mean ± half-width with band verdicts."""

import html
import re
import time

import pytest
from dash import no_update

import dampviz as dv
from dampviz.dashboard import services
from dampviz.dashboard import session as sess
from dampviz.dashboard.views import histband
from dampviz.dashboard.views import optimise as op


@pytest.fixture(scope="module")
def s():
    return sess.default_session()


def _text(children):
    if isinstance(children, str):             # the line's HTML text: what it shows
        return html.unescape(re.sub(r"<[^>]*>", "", children))
    if isinstance(children, (list, tuple)):
        return "".join(_text(c) for c in children)
    return _text(getattr(children, "children", "") or "")


def test_the_poll_never_computes_and_stays_on_until_the_band_is_held():
    other = op.session_with_clicks(sess.default_session(), {
        c: {**sess.clicks_of(sess.default_session())[c], "hs_rebound": 2} for c in dv.CORNERS})
    t0 = time.perf_counter()
    assert histband.ready(other) is None
    # the answer of a setup without its band: "computing…" and the poll switched on
    line, disabled = histband.update(other)
    assert "computing in the background" in _text(line) and disabled is False
    # a tick before the band is held: nothing new, the poll stays on (no tick counter, no
    # give-up: each setup change restarts it from the answer)
    assert histband.poll(1, {"setup": other}) == (no_update, False)
    assert histband.poll(99, {"setup": other}) == (no_update, False)
    assert time.perf_counter() - t0 < 1.0                     # no lap was simulated here
    assert histband.poll(1, None) == (no_update, True)
    # an uploaded log has no road seeds: no line, no poll
    assert histband.update(other, "log") == ("", True)


def test_a_failed_band_says_why_and_stops_the_poll(monkeypatch):
    bad = op.session_with_clicks(sess.default_session(), {
        c: {**sess.clicks_of(sess.default_session())[c], "hs_bump": 1} for c in dv.CORNERS})

    def boom(setup):
        raise RuntimeError("no lap for this road")
    monkeypatch.setattr(histband, "_compute", boom)
    # one band at a time per process: an earlier test's band (a whole lap per seed, numba
    # kernels compiled on a fresh machine) may still run, and this one starts after it
    deadline = time.time() + 300
    while histband.ready(bad) is None and time.time() < deadline:
        histband.schedule(bad)                   # outside a request: starts at once
        time.sleep(0.2)
    line, disabled = histband.poll(1, {"setup": bad})
    assert disabled is True and "band not available: no lap for this road" in _text(line)
    assert histband.update(bad)[1] is True


def test_the_band_is_computed_after_the_answer_and_matches_the_core(s):
    assert histband.schedule(s) in (True, False)   # outside a request: starts at once
    deadline = time.time() + 300
    while histband.ready(s) is None and time.time() < deadline:
        time.sleep(0.5)
    summary = histband.ready(s)
    assert summary is not None
    # the same numbers as the core's lap_realisations of the setup (an independent call)
    r = dv.lap_realisations(services.setup_of(s), seeds=dv.DEFAULT_SEEDS, mode="full",
                            corners=("FL", "FR"))
    for c in ("FL", "FR"):
        b = r.histograms.corners[c]
        assert summary["corners"][c]["ls_bump_pct"] == [pytest.approx(b["ls_bump_pct"].mean,
                                                                      abs=1e-12),
                                                        pytest.approx(b["ls_bump_pct"].half_width,
                                                                      abs=1e-12)]
        assert summary["corners"][c]["status"] == r.verdicts[c].status
    assert summary["seeds"] == list(dv.DEFAULT_SEEDS)
    line, disabled = histband.poll(3, {"setup": s})
    assert disabled is True
    text = _text(line)
    # a later answer of the same setup carries the band itself, the poll off
    uline, udisabled = histband.update(s)
    assert udisabled is True and _text(uline) == text
    assert "Over road seeds 0, 1, 2" in text
    for c in ("FL", "FR"):
        st = summary["corners"][c]["status"].upper()
        lb = summary["corners"][c]["ls_bump_pct"]
        assert f"{c} {st}" in text and f"LS bump {lb[0]:.1f} ± {lb[1]:.1f} %" in text
    assert histband.schedule(s) is False                        # held: nothing started


def test_a_marginal_band_reads_marginal():
    summary = {"seeds": [0, 1, 2], "confidence": 0.9, "corners": {
        c: {"ls_bump_pct": [17.6, 0.4], "ls_rebound_pct": [19.0, 0.3], "skewness": [0.1, 0.3],
            "status": "marginal"} for c in ("FL", "FR")}}
    line = histband.band_children(summary)
    text = _text(line)
    assert "FL MARGINAL" in text and "FR MARGINAL" in text
    assert "(90 % band of the mean)" in text
    # what the answer and the poll send: one HTML string (no components mounted per move)
    # that shows the same text, the verdict's colour class kept
    sent = histband.line(summary)
    assert isinstance(sent, str) and _text(sent) == text
    assert '<b class="warn">FL MARGINAL</b>' in sent
    panel = histband.panel().children[0]
    assert panel.to_plotly_json()["type"] == "HtmlBlock" and panel.id == "hist-band"


def test_a_tick_reads_the_band_of_the_clicks_the_sliders_show(s):
    """A tick sent after a key press, before the move's answer reached the gate: the band of
    the setup the sliders show, not of the gate's (the one before the move)."""
    deadline = time.time() + 300
    while histband.ready(s) is None and time.time() < deadline:
        histband.schedule(s)
        time.sleep(0.5)
    assert histband.ready(s) is not None                      # the gate's setup: band held
    fl = s["clicks"]["corners"]["FL"]["clicks"]["hs_rebound"]
    front = {"type": "click", "axle": "front", "adjuster": "hs_rebound"}
    moved = sess.sync_sliders(s, [(front, fl - 1)])
    assert histband.ready(moved) is None                      # the moved setup: not yet
    assert histband.poll(1, {"setup": s}, [(front, fl - 1)]) == (no_update, False)
    line, disabled = histband.poll(1, {"setup": s}, [(front, fl)])     # the sliders as s
    assert disabled is True and "Over road seeds" in _text(line)
