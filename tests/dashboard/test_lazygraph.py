"""assets/lazygraph.js, run in Node.js: a graph beside the one a view is about (class
"second-graph", the rig's CPL sweep) draws one animation frame after it, its newest figure
only; any other graph draws at once."""

from __future__ import annotations

import json

from dampviz.dashboard import style

from clientside import ASSETS, need_node, run

pytestmark = need_node

SETUP = r"""
global.IntersectionObserver = function () { this.observe = function () {};
                                            this.unobserve = function () {}; };
global.setInterval = function () { return 0; };     // the parts' scan: not under test here
var frames = [];
global.requestAnimationFrame = function (f) { frames.push(f); };
var calls = [];
window.innerHeight = 800;
window.Plotly = {react: function (gd, fig) {
    calls.push([gd.id, fig]); return Promise.resolve(gd.id + ":" + fig); }};
function div(id, cls) {
    return {id: id, closest: function (sel) { return sel === "." + cls ? this : null; },
            getBoundingClientRect: function () {
                return {width: 100, height: 100, top: 0, bottom: 100}; }};
}
"""


def test_a_second_graph_draws_one_frame_after_the_main_one_with_its_newest_figure():
    out = run(f"""
    vm.runInThisContext(fs.readFileSync({json.dumps(str(ASSETS / "lazygraph.js"))}, 'utf8'));
    var P = window.Plotly, main = div("graph-rig", "graph"), side = div("sweep", "second-graph");
    var m = P.react(main, "m1");
    var s1 = P.react(side, "s1"), s2 = P.react(side, "s2");
    var sync = calls.slice(), nFrames = frames.length;
    frames.splice(0).forEach(function (f) {{ f(); }});
    var afterFrame = calls.slice();
    setTimeout(function () {{
        Promise.all([m, s1, s2]).then(function (v) {{
            out({{sync: sync, frames: nFrames, afterFrame: afterFrame, calls: calls,
                  resolved: v, one: s1 === s2}});
        }});
    }}, 20);
    """, extra=SETUP, files=())
    assert out["sync"] == [["graph-rig", "m1"]]          # the main graph at once, not the side
    assert out["frames"] == 1                            # one frame asked for both side calls
    assert out["afterFrame"] == [["graph-rig", "m1"]]    # and then a task after that frame
    assert out["calls"] == [["graph-rig", "m1"], ["sweep", "s2"]]     # the newest figure once
    assert out["resolved"] == ["graph-rig:m1", "sweep:s2", "sweep:s2"] and out["one"]


def test_the_rig_sweep_is_the_only_second_graph_and_a_second_graph_is_marked_so():
    assert "second-graph" in style.graph("g", second=True).className.split()
    assert "second-graph" not in style.graph("g").className.split()
    from dampviz.dashboard import create_app
    app = create_app(warm=False)
    found = []

    def walk(c):
        if getattr(c, "className", None) and "second-graph" in str(c.className).split():
            found.append(c.id)
        kids = getattr(c, "children", None)
        for k in kids if isinstance(kids, (list, tuple)) else [kids]:
            if hasattr(k, "to_plotly_json"):
                walk(k)
    layout = app.layout() if callable(app.layout) else app.layout
    walk(layout)
    assert found == ["graph-rig-sweep"]


def test_a_panel_with_an_open_store_tells_it_on_every_toggle_and_nothing_else_does():
    out = run(f"""
    var listeners = [];
    document.addEventListener = function (type, f, capture) {{
        listeners.push([type, f, capture]); }};
    var sets = [];
    window.dash_clientside.set_props = function (id, props) {{ sets.push([id, props]); }};
    vm.runInThisContext(fs.readFileSync({json.dumps(str(ASSETS / "lazygraph.js"))}, 'utf8'));
    function details(store, open) {{
        return {{open: open, getAttribute: function (k) {{
            return k === "data-open-store" ? store : null; }}}};
    }}
    var toggles = listeners.filter(function (l) {{ return l[0] === "toggle"; }});
    function fire(el) {{ toggles.forEach(function (l) {{ l[1]({{target: el}}); }}); }}
    fire(details("store-vehicle-open", true));
    fire(details("store-vehicle-open", false));
    fire(details(null, true));                      // another <details>: not reported
    out({{sets: sets, capture: toggles.map(function (l) {{ return l[2]; }})}});
    """, extra=SETUP, files=())
    assert out["sets"] == [["store-vehicle-open", {"data": True}],
                           ["store-vehicle-open", {"data": False}]]
    assert all(out["capture"])                       # toggle does not bubble: caught on the way
