/* dampviz: what is drawn only when it is seen: graphs (a dcc.Graph with the class
 * "lazy-graph", style.graph(..., lazy=True)) and parts computed only on screen (below).
 *
 * A slider move redraws every figure of the open tab that changed. A graph below the fold (the
 * histogram tab's travel and per-lap parts, the R map) cannot be seen, yet its Plotly.react
 * costs the main thread 60-200 ms before the graph on screen has painted. So Plotly.react on a
 * lazy graph that is not within a tenth of a window height of the viewport (or sits in a closed
 * <details>) is held: the newest figure is kept, and drawn when the graph comes near the
 * viewport (IntersectionObserver). The promise dcc.Graph waits on resolves then. Graphs
 * without the class draw as before. Plotly is wrapped once, when it has loaded.
 *
 * A graph beside the one a view is about (class "second-graph", style.graph(...,
 * second=True): the rig's CPL sweep beside its CPL plot) draws one frame later: its
 * Plotly.react waits for the next animation frame (the newest figure kept), so the main graph
 * paints first instead of waiting on both.
 *
 * A panel mounted only while open (a <details> with data-open-store, the vehicle panel's
 * fields) tells its store when it opens or closes (at the end).
 */
(function () {
    "use strict";
    if (typeof window === "undefined" || typeof document === "undefined" ||
            typeof IntersectionObserver === "undefined") { return; }
    var MARGIN = 0.1;           // "near": within a tenth of a window height of the viewport
    var held = new Map();       // graph div -> {self, args, promise, resolve, reject}

    function near(box) {
        var r = box.getBoundingClientRect(), h = window.innerHeight || 800;
        return r.width > 0 && r.height > 0 && r.bottom > -MARGIN * h && r.top < (1 + MARGIN) * h;
    }

    var waiting = new Map();    // second graph's div -> {self, args, promise, resolve, reject}
    var react0 = null;          // Plotly.react itself

    function later(self, args, box) {
        var w = waiting.get(box);
        if (!w) {
            w = {};
            w.promise = new Promise(function (res, rej) { w.resolve = res; w.reject = rej; });
            waiting.set(box, w);
            requestAnimationFrame(function () {
                setTimeout(function () {        // after the frame that painted the main graph
                    waiting.delete(box);
                    Promise.resolve().then(function () { return react0.apply(w.self, w.args); })
                        .then(w.resolve, w.reject);
                }, 0);
            });
        }
        w.self = self;
        w.args = Array.prototype.slice.call(args);
        return w.promise;
    }

    function install() {
        var P = window.Plotly;
        if (!P || typeof P.react !== "function") { return false; }
        if (P.__dampvizLazy) { return true; }
        var react = P.react;
        react0 = react;
        var seen = new IntersectionObserver(function (entries) {
            entries.forEach(function (e) {
                if (!e.isIntersecting) { return; }
                var box = e.target, h = held.get(box);
                seen.unobserve(box);
                if (!h) { return; }
                held.delete(box);
                Promise.resolve().then(function () { return react.apply(h.self, h.args); })
                    .then(h.resolve, h.reject);
            });
        }, {rootMargin: (100 * MARGIN) + "% 0px"});
        P.react = function (gd) {
            var second = gd && gd.closest ? gd.closest(".second-graph") : null;
            if (second) { return later(this, arguments, second); }
            var box = gd && gd.closest ? gd.closest(".lazy-graph") : null;
            if (!box || near(box)) {
                var h0 = box && held.get(box);
                if (h0) {                       // drawn now: the held figure is older
                    held.delete(box);
                    seen.unobserve(box);
                    var p0 = react.apply(this, arguments);
                    Promise.resolve(p0).then(h0.resolve, h0.reject);
                    return p0;
                }
                return react.apply(this, arguments);
            }
            var h = held.get(box);
            if (!h) {
                h = {};
                h.promise = new Promise(function (res, rej) { h.resolve = res; h.reject = rej; });
                held.set(box, h);
                seen.observe(box);
            }
            h.self = this;
            h.args = Array.prototype.slice.call(arguments);
            return h.promise;
        };
        P.__dampvizLazy = true;
        return true;
    }

    if (!install()) {
        var tries = 0, timer = setInterval(function () {
            if (install() || ++tries > 600) { clearInterval(timer); }
        }, 25);
    }

    /* Parts whose server outputs are computed only while on screen: an element with
     * data-seen-store="<store id>" and data-seen-key="<key>" (the histogram tab's travel and
     * laps parts, a <details> each). The store gets {key: true/false, ...} whenever a part
     * comes on or goes off screen (or its <details> opens or closes); the view answers a part
     * off screen with no_update and computes it when it is seen (one request then, none per
     * slider move). Parts are looked for as tabs mount them. */
    var parts = new Map();          // element -> on screen (bool)
    var sent = {};                  // store id -> the last data written
    function report(store) {
        if (!window.dash_clientside || typeof window.dash_clientside.set_props !== "function") {
            return;
        }
        var data = {};
        parts.forEach(function (on, el) {
            if (el.isConnected && el.getAttribute("data-seen-store") === store) {
                data[el.getAttribute("data-seen-key")] = on && (el.tagName !== "DETAILS" || el.open);
            }
        });
        var text = JSON.stringify(data);
        if (sent[store] === text) { return; }
        sent[store] = text;
        window.dash_clientside.set_props(store, {data: data});
    }
    var onScreen = new IntersectionObserver(function (entries) {
        var stores = {};
        entries.forEach(function (e) {
            parts.set(e.target, e.isIntersecting);
            stores[e.target.getAttribute("data-seen-store")] = true;
        });
        Object.keys(stores).forEach(report);
    }, {rootMargin: (100 * MARGIN) + "% 0px"});
    document.addEventListener("toggle", function (e) {
        if (e.target && parts.has(e.target)) { report(e.target.getAttribute("data-seen-store")); }
    }, true);
    /* Panels whose contents exist only while they are open: a <details> with
     * data-open-store="<store id>" (the vehicle panel's fields). The store gets true or false
     * on every toggle (a click, the keyboard, a callback's "open"), and a server callback fills
     * or empties the contents: folded, they cost the renderer nothing on a slider move. */
    document.addEventListener("toggle", function (e) {
        var el = e.target;
        var store = el && el.getAttribute ? el.getAttribute("data-open-store") : null;
        if (!store || !window.dash_clientside ||
            typeof window.dash_clientside.set_props !== "function") { return; }
        window.dash_clientside.set_props(store, {data: !!el.open});
    }, true);
    setInterval(function () {
        parts.forEach(function (_on, el) { if (!el.isConnected) { parts.delete(el); } });
        document.querySelectorAll("[data-seen-store]").forEach(function (el) {
            if (!parts.has(el)) { parts.set(el, false); onScreen.observe(el); }
        });
    }, 300);
}());
