"""What a slider move costs the engineer, measured in headless Chromium against the real server,
beside a bare Dash app of the same shape in the same run.

Usage::

    python benchmarks/bench_browser.py [--moves 20] [--loads 5] [--server app|gunicorn|both]
                                       [--root DIR] [--fresh] [--pins 0..3] [--no-bare]
                                       [--tabs tab-hist,tab-frf] [--repeat N] [--beside]

First the bare app (``benchmarks/bare_app.py``: one 700 px graph, four 73-bin bar traces on a
2 x 2 grid, 4 rectangles, 4 annotations, ``uirevision``, one server callback on a slider) is
started and measured the same way, as the floor Dash, Plotly and this machine set. Then for each
server (``python app.py`` and ``gunicorn app:server -w 2``) it starts the app on a free local
port from ``--root`` (default: this repository), opens it at 1920x1080 in Debian's headless
Chromium, and measures:

* page load (``--loads`` times, the median printed): navigation start to the last callback
  response of the first view, once the summary strip and the FRF graph have painted and the
  page has been quiet;
* per tab: ``--moves`` arrow-key presses on the front LS bump slider (alternating right and
  left, each after the page has settled; with ``--fresh`` one way, after typing another total
  mass per tab, so that every move is a setup the server has to compute: the lap
  re-simulated), and for each the time from the key press to the last callback response it
  caused; the time to the **repaint**: the first animation frame after the last DOM change
  inside the view's graph (``graph-frf``, ``graph-criterion``, ``graph-rig``,
  ``graph-damper-curves``, ``graph-histogram``; the whole page on the lap-time and sheet
  tabs), once nothing has changed there for 500 ms; the number of callback requests
  (``/_dash-update-component``) it made; and, to show where the wait goes, the time from the
  key press to the first request leaving and the median time a request is in flight. The
  repaint's median and p95 are printed beside the bare app's, as ratios.

With ``--beside`` the bare app stays open in its own Chromium and is moved ``--moves`` times
again just before each tab; each tab's ratio to that run is printed too. The machine's speed
drifts over the minutes a repeat takes (the bare app here measured 47 ms in one repeat and 106
in the next): a tab compared with a bare run a minute away inherits that drift, one compared
with the run beside it does not (though on that machine the two ratios spread alike: most of the
spread was from move to move).

The requests are counted by a wrapper around ``window.fetch`` and the DOM changes by a
MutationObserver, both installed before the page's own scripts run (Chrome DevTools
``Page.addScriptToEvaluateOnNewDocument``), so nothing in the app is changed for the benchmark.
Prints medians and p95; nothing is asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TABS = (("tab-frf", "FRF", "graph-frf"), ("tab-criterion", "Evaluation criterion R", "graph-criterion"),
        ("tab-rig", "Seven-post rig", "graph-rig"), ("tab-curves", "Damper curves",
                                                     "graph-damper-curves"),
        ("tab-hist", "Histograms", "graph-histogram"), ("tab-laptime", "Lap time", None),
        ("tab-sheet", "Setup sheet", None))
SLIDER_ID = json.dumps({"adjuster": "ls_bump", "axle": "front", "type": "click"},
                       sort_keys=True, separators=(",", ":"))
QUIET_MS = 500          # no request in flight and no DOM change for this long = settled

# counts every callback request and remembers when each one started and ended (page clock, ms);
# watches the DOM inside one element (window.__watch(id); the whole page without an id): the
# time of its last change and of the first animation frame after it (the repaint)
COUNTER_JS = r"""
(function () {
  window.__cb = [];
  window.__kd = null;
  window.__mut = 0;
  window.__paint = 0;
  var obs = null;
  function changed() {
    window.__mut = performance.now();
    requestAnimationFrame(function () { window.__paint = performance.now(); });
  }
  window.__watch = function (id) {
    if (obs) { obs.disconnect(); }
    var el = (id && document.getElementById(id)) || document.body;
    obs = new MutationObserver(changed);
    obs.observe(el, {subtree: true, childList: true, attributes: true, characterData: true});
    return !!(id && document.getElementById(id));
  };
  document.addEventListener('keydown', function () { window.__kd = performance.now(); }, true);
  var orig = window.fetch;
  window.fetch = function (url, opts) {
    var u = String(url && url.url ? url.url : url);
    if (u.indexOf('_dash-update-component') < 0) { return orig.apply(this, arguments); }
    var rec = {t0: performance.now(), t1: null, out: ''};
    try { rec.out = JSON.parse(opts.body).output; } catch (e) {}
    window.__cb.push(rec);
    return orig.apply(this, arguments).then(function (r) {
      return r.clone().text().then(function () { rec.t1 = performance.now(); return r; });
    }, function (e) { rec.t1 = performance.now(); throw e; });
  };
})();
"""

STATE_JS = r"""
var cb = window.__cb || [], pending = 0, last = 0;
for (var i = 0; i < cb.length; i++) {
  if (cb[i].t1 === null) pending++;
  last = Math.max(last, cb[i].t1 || cb[i].t0);
}
return {n: cb.length, pending: pending, last: last, now: performance.now(), kd: window.__kd,
        mut: window.__mut, paint: window.__paint};
"""


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _driver():
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service

    opts = Options()
    opts.binary_location = os.environ.get("DASH_TEST_CHROMEPATH") or shutil.which("chromium") \
        or "/usr/bin/chromium"
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
              "--disable-background-networking", "--window-size=1920,1080"):
        opts.add_argument(a)
    drv = os.environ.get("SE_CHROMEDRIVER") or shutil.which("chromedriver") or \
        "/usr/bin/chromedriver"
    d = webdriver.Chrome(options=opts, service=Service(executable_path=drv))
    d.execute_cdp_cmd("Page.addScriptToEvaluateOnNewDocument", {"source": COUNTER_JS})
    return d


def _start_server(kind, root, port):
    py = sys.executable
    if kind == "app":
        cmd = [py, "app.py", "--port", str(port)]
    elif kind == "bare":
        cmd = [py, str(Path(__file__).with_name("bare_app.py")), "--port", str(port)]
    else:
        gunicorn = str(Path(py).with_name("gunicorn"))
        cmd = [gunicorn, "app:server", "-w", "2", "-b", f"127.0.0.1:{port}", "--timeout", "120"]
    env = dict(os.environ, PYTHONPATH=str(root))
    proc = subprocess.Popen(cmd, cwd=root, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    import urllib.request

    for _ in range(240):
        try:
            urllib.request.urlopen(f"http://127.0.0.1:{port}/_dash-layout", timeout=30).read()
            return proc
        except OSError:
            time.sleep(0.5)
    proc.terminate()
    raise RuntimeError(f"{kind} server did not start on port {port}")


def _stop(proc):
    import signal

    try:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=20)
    except (ProcessLookupError, subprocess.TimeoutExpired):
        os.killpg(proc.pid, signal.SIGKILL)


def _settle(driver, since_n=0, timeout=60.0):
    """Wait until no callback is in flight, none started and the watched DOM has not changed
    for QUIET_MS (seen twice in a row: the renderer may be busy painting before it sends a
    chained request); return the state."""
    t_end = time.time() + timeout
    calm = None
    while time.time() < t_end:
        s = driver.execute_script(STATE_JS)
        if s["pending"] == 0 and s["n"] >= since_n and s["now"] - max(s["last"], s["mut"],
                                                                        s["paint"]) > QUIET_MS:
            if calm is not None and calm["n"] == s["n"] and calm["mut"] == s["mut"]:
                return s
            calm = s
        else:
            calm = None
        time.sleep(0.05)
    raise TimeoutError("page did not settle")


def _painted(driver, graph_id):
    return driver.execute_script(
        "var g = document.getElementById(arguments[0]); if (!g) return false;"
        "var p = g.querySelector('.js-plotly-plot'); return !!(p && p.data && p.data.length);",
        graph_id)


def _page_load(driver, url, graph="graph-frf", ready="FL LS bump"):
    """Navigation start to the later of the last callback response and the first view painted
    (``ready`` shown and ``graph`` drawn), once the page has settled [ms]."""
    driver.get(url)
    t_end = time.time() + 90
    shown = 0.0
    while time.time() < t_end:
        text = driver.execute_script("return document.body ? document.body.textContent : '';")
        if ready in text and _painted(driver, graph):
            shown = driver.execute_script("return performance.now();")
            break
        time.sleep(0.05)
    s = _settle(driver)
    return max(s["last"], shown)    # page clock starts at navigation start


MASS_ID = json.dumps({"field": "m_total_kg", "type": "vehicle-field"}, sort_keys=True,
                     separators=(",", ":"))


def _new_vehicle(driver, tab_index):
    """Type another total mass into the vehicle panel (1526 kg + the tab's index) and wait:
    every setup of the next moves is then one the server has not computed yet."""
    from selenium.webdriver.common.keys import Keys

    driver.execute_script("document.getElementById('details-vehicle').open = true;")
    t_end = time.time() + 30         # the panel's fields are mounted once it has opened
    box = None
    while box is None and time.time() < t_end:
        box = driver.execute_script("return document.getElementById(arguments[0]);", MASS_ID)
        time.sleep(0.05)
    if box is None:
        raise RuntimeError("the vehicle panel's fields did not appear")
    box.clear()
    box.send_keys(str(1526 + tab_index + 1), Keys.ENTER)
    _settle(driver)


def _pin(driver, n):
    """Pin ``n`` baselines (A, B, C), each two clicks of the front HS bump apart, so that every
    view draws them on the moves that follow."""
    from selenium.webdriver.common.keys import Keys

    hs = json.dumps({"adjuster": "hs_bump", "axle": "front", "type": "click"}, sort_keys=True,
                    separators=(",", ":"))
    for slot in "ABC"[:n]:
        pin = json.dumps({"slot": slot, "type": "button-pin-slot"}, sort_keys=True,
                         separators=(",", ":"))
        driver.execute_script("document.getElementById(arguments[0]).click();", pin)
        _settle(driver)
        thumb = driver.execute_script(
            "return document.getElementById(arguments[0]).querySelector('[role=\"slider\"]');",
            hs)
        thumb.send_keys(Keys.ARROW_RIGHT, Keys.ARROW_RIGHT)
        _settle(driver)


def _moves(driver, tab_id, n, fresh=False, tab_index=0, graph_id=None, slider_id=SLIDER_ID):
    """``n`` arrow-key moves of the slider ``slider_id`` on the tab ``tab_id`` (None: the page
    has no tabs), the repaint watched inside ``graph_id`` (None: the whole page)."""
    from selenium.webdriver.common.keys import Keys

    if tab_id is not None:
        driver.find_element("id", tab_id).click()
        _settle(driver)
    if fresh:
        _new_vehicle(driver, tab_index)
    if graph_id is not None and not driver.execute_script("return window.__watch(arguments[0]);",
                                                          graph_id):
        raise RuntimeError(f"{graph_id} is not on the page")
    if graph_id is None:
        driver.execute_script("window.__watch(null);")
    _settle(driver)
    thumb = driver.execute_script(
        "var e = document.getElementById(arguments[0]);"
        "return e ? e.querySelector('[role=\"slider\"]') : null;", slider_id)
    times, paints, counts, sent, flight = [], [], [], [], []
    for k in range(n):
        before = driver.execute_script(STATE_JS)["n"]
        if fresh:       # one way, a click the server has not seen on this vehicle each time
            key = Keys.ARROW_RIGHT if tab_index % 2 == 0 else Keys.ARROW_LEFT
        else:
            key = Keys.ARROW_RIGHT if k % 2 == 0 else Keys.ARROW_LEFT
        thumb.send_keys(key)
        s = _settle(driver, since_n=before + 1)
        recs = driver.execute_script(
            "return window.__cb.slice(arguments[0]).map(function (r) { return [r.t0, r.t1]; });",
            before)
        new = [t1 for _t0, t1 in recs]
        counts.append(len(new))
        last = max(t for t in new if t is not None)
        # where the wait goes: the browser's work before the first request leaves, and the
        # requests in flight (the server's time, the transfer and the renderer's queue)
        sent.append(min(t0 for t0, _t1 in recs) - s["kd"])
        flight.append(statistics.median(t1 - t0 for t0, t1 in recs if t1 is not None))
        times.append(last - s["kd"])
        paints.append(s["paint"] - s["kd"])
    return times, paints, counts, sent, flight


def _p95(xs):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(0.95 * (len(xs) - 1))))]


def _row(label, times, paints, counts, sent, flight):
    return (label, statistics.median(counts), max(counts), statistics.median(times), _p95(times),
            statistics.median(paints), _p95(paints), statistics.median(sent),
            statistics.median(flight))


class BareApp:
    """The bare app's server and its own Chromium, open for a whole repeat: measured once at
    the start (:meth:`load`, :meth:`row`) and again beside each tab (``--beside``), so that a
    tab's ratio compares two apps moved within the same minute."""

    def __enter__(self):
        import bare_app

        self._app = bare_app
        self.port = _free_port()
        self.proc = _start_server("bare", ROOT, self.port)
        self.driver = _driver()
        self.url = f"http://127.0.0.1:{self.port}/"
        return self

    def __exit__(self, *exc):
        self.driver.quit()
        _stop(self.proc)

    def load(self, loads=3):
        """The median page load [ms] of ``loads`` (after one warm load)."""
        _page_load(self.driver, self.url, graph=self._app.GRAPH_ID, ready="")
        return statistics.median(_page_load(self.driver, self.url, graph=self._app.GRAPH_ID,
                                            ready="") for _ in range(loads))

    def row(self, moves, label="bare Dash app"):
        """A table row of ``moves`` key presses on the bare app's slider."""
        res = _moves(self.driver, None, moves, graph_id=self._app.GRAPH_ID,
                     slider_id=self._app.SLIDER_ID)
        return _row(label, *res)


def run(kind, root, moves, fresh=False, pins=0, raw=False, loads=5, tabs=None, beside=None):
    """Page loads [ms] and a row per tab; ``beside`` (a :class:`BareApp`): the bare app is moved
    ``moves`` times just before each tab, and that row follows the tab's in ``rows[i][1]``."""
    port = _free_port()
    proc = _start_server(kind, root, port)
    driver = _driver()
    try:
        url = f"http://127.0.0.1:{port}/"
        _page_load(driver, url)                     # warm: first load after start
        load_ms = [_page_load(driver, url) for _ in range(loads)]
        _pin(driver, pins)
        rows = []
        for i, (tab_id, label, graph) in enumerate(TABS):
            if tabs and tab_id not in tabs:
                continue
            near = beside.row(moves) if beside is not None else None
            times, paints, counts, sent, flight = _moves(driver, tab_id, moves, fresh, i, graph)
            rows.append((_row(label, times, paints, counts, sent, flight), near))
            if raw:
                print(f"  {label}: key → repaint per move [ms] "
                      + " ".join(f"{t:.0f}" for t in paints)
                      + "\n  " + " " * len(label) + "  of which key → request sent      "
                      + " ".join(f"{t:.0f}" for t in sent), flush=True)
        return load_ms, rows
    finally:
        driver.quit()
        _stop(proc)


def _table(rows, bare=None):
    """``rows``: (row, the bare app's row measured just before it or None); ``bare``: the bare
    app's row measured first in this repeat."""
    near = any(n is not None for _r, n in rows)
    print("| tab | requests/move (median, max) | key → last response median | p95 "
          "| key → repaint median | p95 | × bare median | × bare p95 | key → request sent "
          "| request in flight |" + (" bare beside: repaint median | × bare beside median "
                                     "| × bare beside p95 |" if near else ""))
    print("|---|---|---|---|---|---|---|---|---|---|" + ("---|---|---|" if near else ""))
    for row, b2 in rows:
        label, c_med, c_max, t_med, t_p95, p_med, p_p95, sent, flight = row
        ratio = (f"{p_med / bare[5]:.2f} | {p_p95 / bare[6]:.2f}" if bare else "– | –")
        extra = ""
        if near:
            extra = (f" {b2[5]:.0f} ms | {p_med / b2[5]:.2f} | {p_p95 / b2[6]:.2f} |"
                     if b2 is not None else " – | – | – |")
        print(f"| {label} | {c_med:g}, {c_max} | {t_med:.0f} ms | {t_p95:.0f} ms "
              f"| {p_med:.0f} ms | {p_p95:.0f} ms | {ratio} | {sent:.0f} ms | {flight:.0f} ms |"
              + extra)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--moves", type=int, default=20)
    ap.add_argument("--loads", type=int, default=5, help="page loads measured (median printed)")
    ap.add_argument("--server", choices=("app", "gunicorn", "both"), default="both")
    ap.add_argument("--root", default=str(ROOT), help="repository to serve (default: this one)")
    ap.add_argument("--fresh", action="store_true",
                    help="every move a setup the server has not computed (another vehicle mass "
                         "per tab, the slider moved one way): the lap re-simulated on each move")
    ap.add_argument("--pins", type=int, default=0, choices=(0, 1, 2, 3),
                    help="pin this many baselines (A, B, C) first: every view then draws them")
    ap.add_argument("--raw", action="store_true",
                    help="also print every move's times, in order (which moves make the p95)")
    ap.add_argument("--no-bare", action="store_true", help="leave the bare app out")
    ap.add_argument("--tabs", default="",
                    help="comma-separated tab ids to measure (default: all), e.g. tab-hist,tab-frf")
    ap.add_argument("--against", default="",
                    help="a second repository (e.g. an export of main) measured in the same run, "
                         "after --root on odd repeats and before it on even ones (A/B)")
    ap.add_argument("--beside", action="store_true",
                    help="also move the bare app (kept open) just before each tab and print "
                         "each tab's ratio to that run beside the first one")
    ap.add_argument("--repeat", type=int, default=1,
                    help="measure everything this many times (the bare app each time)")
    args = ap.parse_args(argv)
    if args.fresh and args.moves > 25:
        ap.error("--fresh walks the front LS bump one way per tab: at most 25 moves")
    tabs = {t.strip() for t in args.tabs.split(",") if t.strip()} or None
    roots = [Path(args.root).resolve()] + ([Path(args.against).resolve()] if args.against else [])
    for rep in range(args.repeat):
        if args.repeat > 1 or args.against:
            print(f"\n=== repeat {rep + 1} of {args.repeat}")
        _once(args, tabs, roots if rep % 2 == 0 else roots[::-1])
    return 0


def _once(args, tabs, roots):
    if args.no_bare:
        return _measure(args, tabs, roots, None, None)
    with BareApp() as app:
        bare_load, bare = app.load(), app.row(args.moves)
        print(f"\nbare Dash app (benchmarks/bare_app.py): page load {bare_load:.0f} ms")
        _table([(bare, None)], bare)
        if args.beside:                     # kept open, moved again before each tab
            return _measure(args, tabs, roots, bare, app)
    return _measure(args, tabs, roots, bare, None)     # closed first, as before --beside


def _measure(args, tabs, roots, bare, beside):
    kinds = ("app", "gunicorn") if args.server == "both" else (args.server,)
    for root in roots:
        for kind in kinds:
            load_ms, rows = run(kind, root, args.moves, args.fresh, args.pins, args.raw,
                                args.loads, tabs, beside)
            name = "python app.py" if kind == "app" else "gunicorn app:server -w 2"
            how = ("every move a new setup" if args.fresh else
                   "alternating right/left: after the first two, the server has both setups")
            pinned = f", {args.pins} baselines pinned" if args.pins else ""
            where = f" [{root}]" if len(roots) > 1 else ""
            print(f"\n{name}{where}: page load to a painted first view median "
                  f"{statistics.median(load_ms):.0f} ms (of {len(load_ms)}: "
                  f"{', '.join(f'{t:.0f}' for t in load_ms)}; {args.moves} moves per tab, "
                  f"{how}{pinned})")
            _table(rows, bare)


if __name__ == "__main__":
    sys.exit(main())
