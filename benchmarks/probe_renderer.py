"""Where the browser's time goes on one slider move: what the Dash renderer and React do, per
tab, beside the bare app (benchmarks/bare_app.py). A diagnosis, not a timing: it counts.

For each tab (and the bare app), after two warm-up moves, it moves the front LS bump slider
``--moves`` times (right, left, ...) and prints per move (median):

- ``renders``: React components that rendered (a fiber whose render ran in the commit; found
  with React's devtools hook, the way React DevTools finds them), ``dash renders`` among them
  (layout components re-rendered: a wrapper and the component it draws count once, per commit),
  and ``commits`` (React commits);
- ``notifications``: Redux store notifications, and ``passes`` among them: the changes outside
  the layout (a callback's step, loading, paths), after each of which react-redux runs every
  mounted component's selector at once unless a render is already pending (a layout change
  schedules the app's render, and the selectors wait for it): an upper bound of such passes;
- ``mounted``: Dash layout components mounted on the tab;
- ``store update``: what one store update the renderer does outside a render costs the page
  [ms] (a copy of the paths set 30 times after the moves: react-redux then runs every mounted
  component's selector at once, as it does on each step of a callback's way through the
  renderer: requested, prioritized, executing, loading, executed, stored);
- the move's timeline [ms from the key press]: the request sent, its response handled (the
  fetch resolved: later than the server's answer when the main thread is busy meanwhile),
  ``Plotly.react`` called on the view's graph, and the graph's last DOM change;
- where the request's time goes, from the browser's Resource Timing (the network stack's clock,
  not the page's main thread): ``server`` [ms], the request sent to its first byte back (the
  server's work and the HTTP exchange), and ``main thread busy`` [ms], its last byte received
  to the renderer handling it (the page was busy with other work meanwhile); and how long
  ``Plotly.react`` ran (its synchronous part) [ms].

Usage::

    python benchmarks/probe_renderer.py [--tabs tab-hist,tab-rig] [--moves 6] [--root REPO]

What it found (see docs/developing.md, "Speed"): the dashboard's extra time per move over the
bare app sits in the renderer's callback machinery before the request and while it is in
flight, not in the number of mounted components nor in the text outputs.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_browser as bb  # noqa: E402

GRAPH = {"bare": "graph-bare", "tab-frf": "graph-frf", "tab-criterion": "graph-criterion",
         "tab-rig": "graph-rig", "tab-curves": "graph-damper-curves",
         "tab-hist": "graph-histogram"}

#: installed before the page's scripts: React calls the devtools hook on every commit
HOOK_JS = r"""
window.__probe = {on: false, commits: 0, renders: 0, wrappers: 0};
window.__REACT_DEVTOOLS_GLOBAL_HOOK__ = {
  supportsFiber: true, renderers: new Map(),
  inject: function (r) { var id = this.renderers.size + 1; this.renderers.set(id, r); return id; },
  onScheduleFiberRoot: function () {}, onCommitFiberUnmount: function () {},
  onPostCommitFiberRoot: function () {},
  onCommitFiberRoot: function (_id, root) {
    var P = window.__probe; if (!P.on) { return; } P.commits++; var seen = {};
    (function walk(f) {
      while (f) {
        var a = f.alternate;   // 1 = PerformedWork; a subtree React did not clone was not visited
        if ((f.flags & 1) && typeof f.type !== 'string' && f.type &&
            (!a || f.memoizedProps !== a.memoizedProps || f.memoizedState !== a.memoizedState)) {
          P.renders++;
          if (f.memoizedProps && f.memoizedProps.componentPath) {
            seen[String(f.memoizedProps.componentPath)] = 1;
          }
        }
        if (f.child && (!a || f.child !== a.child)) { walk(f.child); }
        f = f.sibling;
      }
    })(root.current.child);
    P.wrappers += Object.keys(seen).length;
  }
};
"""

#: after the page loaded: store notifications, the request/response times, the graph's DOM
ARM_JS = r"""
var P = window.__probe, st = window.store, gid = arguments[0];
if (!P.armed) {
  P.armed = true; P.notes = 0; P.passes = 0; P.t0 = 0; P.fetch = null; P.resp = null; P.dom = null;
  var prev = st.getState();
  st.subscribe(function () {
    var now = st.getState();
    if (P.on) {
      P.notes++;
      // a change the app container does not map (not the layout): every selector runs now
      if (now !== prev && now.layout === prev.layout) { P.passes++; }
    }
    prev = now;
  });
  document.addEventListener('keydown', function () { P.t0 = performance.now(); }, true);
  var of = window.fetch;
  window.fetch = function (u) {
    if (P.on && String(u).indexOf('_dash-update-component') >= 0) {
      if (P.fetch === null) { P.fetch = performance.now() - P.t0; }
      var p = of.apply(this, arguments);
      p.then(function () { P.resp = performance.now() - P.t0; });
      return p;
    }
    return of.apply(this, arguments);
  };
  // Plotly.react on the watched graph: when it was called and how long its synchronous part ran
  if (window.Plotly && !window.Plotly.__probed) {
    var react = window.Plotly.react;
    window.Plotly.__probed = true;
    window.Plotly.react = function (gd) {
      var t = performance.now(), out = react.apply(this, arguments);
      var el = typeof gd === 'string' ? document.getElementById(gd) : gd;
      if (P.on && el && el.closest && el.closest('#' + CSS.escape(P.gid))) {
        P.react = t - P.t0; P.reactMs = performance.now() - t;
      }
      return out;
    };
  }
  var g = document.getElementById(gid);
  if (g) {
    new MutationObserver(function () { if (P.on) { P.dom = performance.now() - P.t0; } })
      .observe(g, {subtree: true, childList: true, attributes: true, characterData: true});
  }
}
P.on = true; P.commits = 0; P.renders = 0; P.wrappers = 0; P.notes = 0; P.passes = 0;
P.fetch = null; P.gid = gid;
P.resp = null; P.dom = null; P.react = null; P.reactMs = null;
performance.clearResourceTimings();
return 1;
"""

#: one store update outside a render: every mounted wrapper's selector runs [ms per update]
UPDATE_JS = r"""
var st = window.store, n = 30, t0 = performance.now();
for (var i = 0; i < n; i++) {
  st.dispatch({type: 'SET_PATHS', payload: Object.assign({}, st.getState().paths)});
}
return (performance.now() - t0) / n;
"""

READ_JS = r"""
var P = window.__probe; P.on = false;
var root = document.getElementById('react-entry-point');
var k = Object.keys(root).find(function (x) { return x.indexOf('__reactContainer') === 0; });
var paths = {};      // one wrapper per layout path (its component also gets the path)
(function walk(f) { while (f) { if (f.memoizedProps && f.memoizedProps.componentPath &&
   f.type && typeof f.type !== 'string') { paths[String(f.memoizedProps.componentPath)] = 1; }
   if (f.child) { walk(f.child); } f = f.sibling; } })(root[k]);
var mounted = Object.keys(paths).length;
// the move's last callback request, as the network stack saw it (the page's clock)
var net = performance.getEntriesByType('resource').filter(function (e) {
  return e.name.indexOf('_dash-update-component') >= 0; }).pop();
var server = net ? net.responseStart - net.requestStart : null;
var busy = net && P.resp !== null ? P.resp - (net.responseEnd - P.t0) : null;
return {commits: P.commits, renders: P.renders, wrappers: P.wrappers, notes: P.notes,
        passes: P.passes, server: server, busy: busy, react: P.react, reactMs: P.reactMs,
        fetch: P.fetch, resp: P.resp, dom: P.dom, mounted: mounted};
"""


def probe(driver, url, tab, moves):
    """Per-move counts and times on ``tab`` ("bare": the bare app at ``url``)."""
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    from selenium.webdriver.support.ui import WebDriverWait

    driver.get(url)
    # a first start compiles the kernels in the background: wait for the page's layout
    WebDriverWait(driver, 180).until(lambda d: d.find_elements(
        By.ID, "slider-bare" if tab == "bare" else tab))
    bb._settle(driver, timeout=120)
    if tab != "bare":
        driver.find_element(By.ID, tab).click()
        time.sleep(1.0)
        bb._settle(driver)
    slider_id = "slider-bare" if tab == "bare" else bb.SLIDER_ID
    thumb = driver.find_element(By.CSS_SELECTOR, f"[id='{slider_id}'] [role=slider]")
    for key in (Keys.ARROW_RIGHT, Keys.ARROW_LEFT):          # both setups computed once
        thumb.send_keys(key)
        time.sleep(0.3)
        bb._settle(driver)
    rows = []
    for i in range(moves):
        driver.execute_script(ARM_JS, GRAPH.get(tab, ""))
        thumb.send_keys(Keys.ARROW_RIGHT if i % 2 == 0 else Keys.ARROW_LEFT)
        time.sleep(0.4)
        bb._settle(driver)
        rows.append(driver.execute_script(READ_JS))
    update_ms = [driver.execute_script(UPDATE_JS) for _ in range(3)]
    for r in rows:
        r["update"] = statistics.median(update_ms)
    return rows


def _med(rows, key):
    vals = [r[key] for r in rows if r.get(key) is not None]
    return statistics.median(vals) if vals else float("nan")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tabs", default="tab-frf,tab-rig,tab-hist")
    ap.add_argument("--moves", type=int, default=6)
    ap.add_argument("--root", default=str(Path(__file__).resolve().parents[1]))
    ap.add_argument("--raw", action="store_true", help="also print every move's numbers")
    args = ap.parse_args(argv)
    tabs = ["bare", *[t for t in args.tabs.split(",") if t]]
    print("| tab | mounted | store update [ms] | renders | dash renders | commits | notifications |"
          " passes | request sent [ms] | server [ms] | main thread busy [ms] "
          "| response handled [ms] | Plotly.react called [ms] | Plotly.react ran [ms] "
          "| graph's last DOM change [ms] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    servers = {}
    try:
        for kind in ("bare", "app"):
            port = bb._free_port()
            servers[kind] = (bb._start_server(kind, args.root, port), port)
        for tab in tabs:
            kind = "bare" if tab == "bare" else "app"
            d = bb._driver()
            try:
                d.execute_cdp_cmd("Page.addScriptToEvaluateOnNewDocument", {"source": HOOK_JS})
                rows = probe(d, f"http://127.0.0.1:{servers[kind][1]}/", tab, args.moves)
            finally:
                d.quit()
            print(f"| {tab} | {_med(rows, 'mounted'):.0f} | {_med(rows, 'update'):.2f} | "
                  f"{_med(rows, 'renders'):.0f} | "
                  f"{_med(rows, 'wrappers'):.0f} | {_med(rows, 'commits'):.0f} | "
                  f"{_med(rows, 'notes'):.0f} | {_med(rows, 'passes'):.0f} | "
                  f"{_med(rows, 'fetch'):.0f} | {_med(rows, 'server'):.1f} | "
                  f"{_med(rows, 'busy'):.1f} | {_med(rows, 'resp'):.0f} | "
                  f"{_med(rows, 'react'):.0f} | {_med(rows, 'reactMs'):.0f} | "
                  f"{_med(rows, 'dom'):.0f} |", flush=True)
            if args.raw:
                print(json.dumps(rows))
    finally:
        for proc, _port in servers.values():
            bb._stop(proc)


if __name__ == "__main__":
    main()
