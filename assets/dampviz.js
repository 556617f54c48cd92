/* dampviz: the dashboard's clientside callbacks and reactions (dash_clientside.dampviz.*).
 *
 * Every function here is called through a ClientsideFunction("dampviz", name) registered in
 * Python: the browser's reactions (composed into one clientside callback by "composed", see
 * dampviz/dashboard/reactions.py) and a few display-only callbacks. None sends a request.
 *
 * Constants that Python defines (unit factors, slot names, a few ids, labels, the gates' spec)
 * come from the store "store-client" ({consts, reactions}), made when the app is built:
 *   - a reaction gets the consts as `this` (the composed callback calls it so);
 *   - a standalone callback gets the store's data as its last argument (K(arguments)).
 * Node tests (tests/dashboard/test_clientside.py) load this file and call these functions.
 */
(function () {
    "use strict";
    var D = {};

    function nu() { return window.dash_clientside.no_update; }

    /* the consts of a standalone callback: its last argument is the client store's data */
    function K(args) {
        var cfg = args[args.length - 1];
        return (cfg && cfg.consts) || {};
    }

    /* JSON with sorted keys (undefined as null): the identity of a session or a record */
    function canon(x) {
        if (x === undefined || x === null || typeof x !== "object") {
            return JSON.stringify(x === undefined ? null : x);
        }
        if (Array.isArray(x)) { return "[" + x.map(canon).join(",") + "]"; }
        return "{" + Object.keys(x).sort().map(function (k) {
            return JSON.stringify(k) + ":" + canon(x[k]);
        }).join(",") + "}";
    }
    D.canon = canon;

    /* a finite number converted by factor f to `digits` significant digits; anything else as it is */
    function scaled(v, f, digits) {
        return typeof v === "number" && isFinite(v) ? Number((v * f).toPrecision(digits)) : v;
    }

    /* v rounded to the resolution res as dampviz.dashboard.fieldsi.shown_rounded rounds it
     * (values under ten steps keep two significant digits) */
    function roundRes(v, res) {
        if (typeof v !== "number" || !isFinite(v)) { return v; }
        var d = Math.max(0, -Math.floor(Math.log10(res) + 1e-9)), a = Math.abs(v);
        if (a && a < 10 * res) { d = Math.max(d, 1 - Math.floor(Math.log10(a))); }
        return Number(v.toFixed(d));
    }

    /* the SI value [mm/s or km/h] behind field id showing v in units, as fieldsi.field_si:
     * the remembered exact value while the field still shows the number it was written with */
    function siOf(id, v, units, memo, per) {
        if (typeof v !== "number" || !isFinite(v)) { return v; }
        var m = memo && memo[id];
        if (m && m.units === units && typeof m.si === "number" &&
            Math.abs(m.shown - v) <= 1e-9 * Math.max(1, Math.abs(v))) { return m.si; }
        return units === "imperial" ? v * per : v;
    }

    // --------------------------------------------------------------------------------------
    // the composed callback (dampviz/dashboard/reactions.py)
    // --------------------------------------------------------------------------------------
    function parse(pid) {
        var i = pid.lastIndexOf("}.");
        if (pid.charAt(0) !== "{" || i < 0) { return null; }
        try { return {id: JSON.parse(pid.slice(0, i + 1)), prop: pid.slice(i + 2)}; }
        catch (e) { return null; }
    }

    function hit(d, pid) {
        if (d.id !== undefined) { return pid === d.id + "." + d.prop; }
        var p = parse(pid);
        if (!p || p.prop !== d.prop || typeof p.id !== "object") { return false; }
        return Object.keys(d.pattern).every(function (k) {
            return d.pattern[k] === "*" ? (k in p.id) : p.id[k] === d.pattern[k]; });
    }

    function same(a, b) {                      // a plain value written again unchanged
        return a === b || ((a === null || a === undefined) && (b === null || b === undefined));
    }

    function sameDeep(a, b) {                  // any value written again unchanged
        return same(a, b) || (a !== null && b !== null && typeof a === "object" &&
                              typeof b === "object" && canon(a) === canon(b));
    }

    /* Run the reactions of the spec (the client store's "reactions", the last argument): a
     * reaction runs when one of its inputs triggered the call (or on the first call, if it
     * asks), sees its own callback context, and what it writes reaches the later ones. An
     * output nothing listens to (the spec's "side", reactions.py) is not a declared output:
     * it is written with set_props, and only when its value changes. A call that changes no
     * declared output prevents the update (no store update at all). */
    D.composed = function () {
        var dc = window.dash_clientside, outer = dc.callback_context;
        var vals = Array.prototype.slice.call(arguments);
        var cfg = vals[vals.length - 1] || {}, R = cfg.reactions || [], consts = cfg.consts || {};
        var lists = outer.inputs_list.concat(outer.states_list || []);
        var trig = (outer.triggered || []).filter(function (t) { return t.prop_id !== "."; });
        var first = !trig.length;              // the page's first call
        var out = [], side = {}, sideOrder = [];
        R.forEach(function (r) {
            var mine = trig.filter(function (t) {
                return r.ins.some(function (i) { return hit(r.desc[i], t.prop_id); }); });
            if (!(mine.length || (first && r.initial))) {
                for (var k = 0; k < r.nout; k++) {
                    if (!(r.side && r.side[k])) { out.push(dc.no_update); }
                }
                return;
            }
            var own = r.args.map(function (i) { return vals[i]; });
            var ownLists = r.args.map(function (i) { return lists[i]; });
            dc.callback_context = {
                triggered: mine, triggered_id: mine.length ? (parse(mine[0].prop_id) || {id:
                    mine[0].prop_id.slice(0, mine[0].prop_id.lastIndexOf("."))}).id : null,
                inputs_list: ownLists.slice(0, r.nin), states_list: ownLists.slice(r.nin),
                inputs: outer.inputs, states: outer.states, outputs_list: outer.outputs_list};
            var res, fn = dc[r.ns][r.fn];
            try { res = fn.apply(consts, own); } finally { dc.callback_context = outer; }
            if (res === dc.PreventUpdate || res === undefined) { res = null; }
            var list = r.nout === 1 ? [res] : res;
            for (var j = 0; j < r.nout; j++) {
                var v = list ? list[j] : dc.no_update;
                var a = r.feeds[j], so = r.side && r.side[j];
                if (a >= 0 && v !== dc.no_update && (so ? sameDeep(v, vals[a]) :
                        (v === null || typeof v !== "object") && same(v, vals[a]))) {
                    v = dc.no_update;
                }
                if (!so) {
                    out.push(v);
                } else if (v !== dc.no_update) {
                    if (!side[so[0]]) { side[so[0]] = {}; sideOrder.push(so[0]); }
                    side[so[0]][so[1]] = v;
                }
                if (a >= 0 && v !== dc.no_update) {
                    vals[a] = v;
                    lists[a] = Object.assign({}, lists[a], {value: v});
                    trig.push({prop_id: r.outkeys[j], value: v});
                }
            }
        });
        sideOrder.forEach(function (id) { dc.set_props(id, side[id]); });
        if (out.every(function (v) { return v === dc.no_update; })) { throw dc.PreventUpdate; }
        return out;
    };

    // --------------------------------------------------------------------------------------
    // reactions (this = the consts)
    // --------------------------------------------------------------------------------------
    /* the gates (dampviz/dashboard/gates.py): the open tab's gate gets the session, baselines,
     * options, units, what the strip reads ("strip") and its own choices ("view"); its kick
     * store the open view's name and a new count, unless a slider move made this change (a[7],
     * the last move, among the triggers), which the answer callback answers (framework.py).
     * Output: the gates, in the spec's order, then the kick. */
    var kicks = 0;
    D.router = function () {
        var a = arguments, spec = this.gates, slots = this.SLOTS;
        var setup = a[0], baseline = a[1] === undefined ? null : a[1], pins = a[2] || {};
        var options = a[3], units = a[4] === "imperial" ? "imperial" : "si", tab = a[5];
        var baselines = slots.filter(function (k) {
            return pins[k] && pins[k].session; }).map(function (k) {
            return {slot: k, session: pins[k].session, label: pins[k].label || ""}; });
        // a[6]: the kernels' flag (warmup.py): it only wakes the open tab's gate
        var c = window.dash_clientside.callback_context, moveId = this.MOVE_PROP;
        var moved = ((c && c.triggered) || []).some(function (t) { return t.prop_id === moveId; });
        var at = 8, nown = spec.reduce(function (n, v) { return n + v[1]; }, 0);
        // what the summary strip reads beside the session (it rides on every view's answer)
        var strip = Array.prototype.slice.call(a, 8 + nown);
        var gates = spec.map(function (v) {
            var own = Array.prototype.slice.call(a, at, at + v[1]);
            at += v[1];
            if (v[0] !== tab) { return nu(); }
            var g = {setup: setup, baseline: baseline, baselines: baselines, units: units,
                     options: options, strip: strip};
            if (v[1] > 0) { g.view = own; }
            return g;
        });
        var open = spec.filter(function (v, i) { return gates[i] !== nu(); })[0];
        var kick = nu();
        if (open && !moved) {
            kicks += 1;
            kick = {view: open[2], n: kicks};
        }
        return gates.concat([kick]);
    };

    /* a slider moved: the session and the move the answer callback made of it
     * (session.sliders_move, framework.py), handed on by the relay once the view is drawn.
     * A session the shown sliders contradict (the axle sliders, or the corner sliders in per
     * corner mode) is an answer that landed after a newer one: not written; with no answer in
     * flight, the open view is kicked, and its answer takes the sliders' clicks
     * (session.sync_sliders) */
    var resyncs = 0;
    D.moved = function (m, _axles, _corners, tab) {
        if (!m || typeof m !== "object" || !m.session) { return [nu(), nu()]; }
        var s = m.session, c = window.dash_clientside.callback_context || {};
        var lists = c.states_list || [], AXLE = this.AXLE_OF || {};
        var shown = (s.per_corner ? lists[1] : lists[0]) || [];
        var corners = (s.clicks && s.clicks.corners) || {};
        var off = s.mode === "clicks" && shown.some(function (x) {
            var id = x.id || {}, k = id.corner || Object.keys(AXLE).filter(function (q) {
                return AXLE[q] === id.axle; })[0];
            var held = corners[k] && corners[k].clicks ? corners[k].clicks[id.adjuster]
                                                       : undefined;
            return typeof x.value === "number" && held !== undefined && held !== x.value;
        });
        if (!off) { return [s, m.move || nu()]; }
        var busy = typeof document !== "undefined" && typeof document.querySelector === "function"
            && document.querySelector('[data-dash-is-loading="true"]');
        var open = (this.gates || []).filter(function (g) { return g[0] === tab; })[0];
        if (!busy && open && typeof window.dash_clientside.set_props === "function") {
            resyncs += 1;
            window.dash_clientside.set_props(this.KICK_ID,
                                             {data: {view: open[2], n: "resync-" + resyncs}});
        }
        return [nu(), nu()];
    };

    /* the baseline slots: "Pin as baseline" fills the reference slot, "pin B" fills B, "x"
     * clears one, "Clear baselines" all */
    D.pins = function (pin, clear, slotPins, slotClears, s, pins, ref) {
        var c = window.dash_clientside.callback_context, trig = c.triggered_id;
        var SLOTS = this.SLOTS, I = this.PIN_IDS, out = {};
        SLOTS.forEach(function (k) { out[k] = (pins && pins[k]) || null; });
        if (trig === I.BUTTON_CLEAR_PIN) { SLOTS.forEach(function (k) { out[k] = null; }); return out; }
        if (!s || !trig) { return nu(); }
        var slot = null, value = c.triggered[0] && c.triggered[0].value;
        if (!value) { return nu(); }
        if (trig === I.BUTTON_PIN) { slot = SLOTS.indexOf(ref) >= 0 ? ref : SLOTS[0]; }
        else if (typeof trig === "object" && SLOTS.indexOf(trig.slot) >= 0) {
            if (trig.type === I.UNPIN_SLOT) { out[trig.slot] = null; return out; }
            slot = trig.slot;
        }
        if (!slot) { return nu(); }
        var ADJ = this.ADJUSTERS, k = s.clicks.corners;
        var what = s.mode === "direct" ? "direct mode" :
            "front " + ADJ.map(function (a) { return k.FL.clicks[a]; }).join("/") +
            ", rear " + ADJ.map(function (a) { return k.RL.clicks[a]; }).join("/");
        var t = new Date().toTimeString().slice(0, 8);
        out[slot] = {session: JSON.parse(JSON.stringify(s)),
                     label: "baseline pinned " + t + " (" + what + ")"};
        return out;
    };

    /* the reference baseline (the strip's and the exports' "baseline") and every slot's label */
    D.pinsShow = function (pins, ref) {
        var SLOTS = this.SLOTS, DASH = this.SLOT_DASH_NAMES;
        pins = pins || {};
        var pinned = SLOTS.filter(function (k) { return pins[k] && pins[k].session; });
        if (!pinned.length) { return [null, "no baseline pinned"]; }
        var r = pinned.indexOf(ref) >= 0 ? ref : pinned[0];
        var lines = pinned.map(function (k) {
            return k + " (" + DASH[k] + (k === r ? ", reference" : "") + "): " + pins[k].label; });
        return [pins[r].session, lines.join("\n")];
    };

    /* the lap-time number and the sweep marked stale once the setup or baseline moved */
    D.laptimeStale = function (setup, baseline, lt, sweep) {
        function live(s) { return s ? {mode: s.mode, setup: s[s.mode]} : null; }
        var note = "", cls = "sum-item laptime", sweepNote = "", sweepCls = "";
        if (lt && (canon(lt.lap) !== canon(live(setup)) ||
                   canon(lt.base) !== canon(live(baseline)))) {
            note = "stale: the setup or baseline moved, press Lap time";
            cls += " stale";
        }
        if (sweep && canon(sweep.lap) !== canon(live(setup))) {
            sweepNote = "stale: the setup moved since this sweep was run; press “Run sweep” again";
            sweepCls = "stale-note";
        }
        return [note, cls, sweepNote, sweepCls];
    };

    /* the rig's tables marked stale once what they were computed for moved */
    D.rigStale = function (g, mode, steps, iter) {
        if (!g || !g.setup) { return [nu(), nu(), nu(), nu(), nu(), nu()]; }
        var setup = g.setup, direct = setup.mode === "direct";
        var stepsNote = "", iterNote = "";
        if (direct) {
            stepsNote = "CPL per click: direct mode has no clicks (the coefficients are typed). " +
                        "Switch to clicks to see which way one click helps.";
        } else if (steps && canon(steps) !== canon({clicks: setup.clicks, rig_mode: mode})) {
            stepsNote = "stale: the setup or rig mode changed since this was computed; press the " +
                        "button again";
        }
        if (iter && canon(iter) !== canon({vehicle: setup.clicks.vehicle, rig_mode: mode})) {
            iterNote = "stale: the vehicle or rig mode changed since this was computed; press the " +
                       "button again";
        }
        var cls = function (note) { return note ? "stale-note" : ""; };
        return [stepsNote, cls(stepsNote), {display: direct ? "none" : "block"}, direct,
                iterNote, cls(iterNote)];
    };

    /* the optimiser's result against the sliders */
    D.optimiseStale = function (g, result) {
        var setup = g && g.setup, ADJ = this.ADJUSTERS, CORNERS = this.CORNERS;
        if (!result || !setup || !setup.clicks) { return ["", ""]; }
        var moved = CORNERS.some(function (k) { return ADJ.some(function (a) {
            return setup.clicks.corners[k].clicks[a] !== result.start[k][a]; }); });
        if (!moved) { return ["", ""]; }
        var same = ADJ.every(function (a) { return CORNERS.every(function (k) {
            return setup.clicks.corners[k].clicks[a] === result.clicks[k][a]; }); });
        if (same) { return ["the sliders show this optimum", ""]; }
        return ["the sliders moved since this optimisation started from them; “Apply” still " +
                "sets the optimum’s clicks (and pins the setup on screen as the baseline)",
                "stale-note"];
    };

    /* the histogram's click suggestion marked stale once the setup moved (the gate carries the
     * setup only while the tab is open: compared with the setup it carried last, so opening
     * the tab again does not call an unchanged setup "changed") */
    var lastHistSetup;
    D.histSetupStale = function (g) {
        if (!g || !g.setup) { return nu(); }
        var key = JSON.stringify(g.setup.mode === "direct" ? g.setup.direct : g.setup.clicks);
        var last = lastHistSetup;
        lastHistSetup = key;
        if (last === undefined || last === key) { return nu(); }
        return "setup changed: press the button to re-simulate the click sensitivities";
    };

    /* the road-seed band's poll switched off when the histogram view's setup changes (compared
     * with the setup it saw last; nothing is sent): dcc.Interval drops its timer, and the view's
     * answer switches it on again with a fresh one (histband.py), so no tick falls in a burst of
     * moves and the first comes POLL_MS after the last answer. A slider move's gate comes after
     * its answer (the relay), which set the poll for the new setup: the poll stays as it is,
     * its timer restarted (dcc.Interval starts afresh only when its period changes: 1 ms more
     * or less) */
    var lastBandSetup;
    D.bandPollOff = function (g, _last, period) {
        var key = g && g.setup ? JSON.stringify(g.setup) : null;
        if (key === null || key === lastBandSetup) { return [nu(), nu()]; }
        lastBandSetup = key;
        var c = window.dash_clientside.callback_context, move = this.MOVE_PROP;
        var moved = ((c && c.triggered) || []).some(function (t) { return t.prop_id === move; });
        if (!moved) { return [true, nu()]; }
        var P = this.BAND_POLL_MS;
        return [nu(), period === P ? P + 1 : P];
    };

    // --------------------------------------------------------------------------------------
    // standalone callbacks (their last argument is the client store: K(arguments))
    // --------------------------------------------------------------------------------------
    /* the option controls gathered into the options store (validated on the server) */
    D.options = function (road, speed, method, g, vrms, vrmsRear, eq, histSource, logKey, pick,
                          bump, reb, o, fieldUnits, memo) {
        var C = K(arguments), I = C.OPTION_FIELDS, targets = null;
        // the RMS fields show mm/s or in/s, the speed field km/h or mph: the options hold SI; a
        // field still showing the rounded number a units flip wrote stands for the exact value
        // behind it (fieldsi.py)
        fieldUnits = fieldUnits === "imperial" ? "imperial" : "si";
        function exact(v) { return typeof v === "number" ? Number(v.toPrecision(9)) : v; }
        vrms = exact(siOf(I.vf, vrms, fieldUnits, memo, C.MM_PER_IN));
        vrmsRear = exact(siOf(I.vr, vrmsRear, fieldUnits, memo, C.MM_PER_IN));
        speed = exact(siOf(I.sp, speed, fieldUnits, memo, C.KMH_PER_MPH));
        var none = function (v) { return v === null || v === undefined; };
        if (!none(bump) && !none(reb)) {
            targets = [bump, reb];
        } else if (!(none(bump) && none(reb))) {
            return nu();                       // wait for the second value
        }
        return {road: road, road_speed_kmh: speed, r_method: method, g: g, v_rms_front_mm_s: vrms,
                v_rms_rear_mm_s: vrmsRear, eq_source: eq, rear_targets: targets,
                eq_log: {source: histSource || "lap", log_key: logKey || null, pick: pick || "all"}};
    };

    /* the thesis preset: road, g and R method in one click */
    D.thesisPreset = function () {
        var p = K(arguments).THESIS_PRESET;
        return [p.road, p.g, p.r_method];
    };

    /* the speed field off (with the reason) for the temporal roads */
    D.roadSpeed = function (road) {
        var C = K(arguments), off = C.SPEED_FREE_ROADS.indexOf(road) >= 0;
        return [off, off ? C.SPEED_NOTE : ""];
    };

    /* the typed RMS fields off unless the Gaussian source is chosen */
    D.rmsFields = function (eq) {
        var off = eq !== "gaussian";
        return [off, off];
    };

    /* the vehicle panel's and direct fields' labels in the units the fields show */
    D.panelLabels = function (shown) {
        var L = K(arguments).PANEL_LABELS, c = window.dash_clientside.callback_context;
        var l = L[shown === "imperial" ? "imperial" : "si"], o = c.outputs_list;
        return [o[0].map(function (x) { return l.direct[x.id.param]; }),
                o[1].map(function (x) { return l.vehicle[x.id.field]; })];
    };

    /* a click on the banner dismisses it */
    D.clearText = function () { return ""; };

    /* Print on the sheet tab */
    D.print = function (n) {
        if (n) { window.print(); }
        return nu();
    };

    D.sweepCancelled = function () {
        return "cancelled: the sweep stopped; the figure keeps the last finished sweep";
    };

    D.hide = function () { return {display: "none"}; };

    /* the buttons that start kernel work (warmup.KERNEL_BUTTONS): disabled while the kernels
       are prepared ("store-kernels" false), enabled once they are ready; one value per output */
    D.whilePreparing = function (ready) {
        var ctx = window.dash_clientside.callback_context || {};
        var n = (ctx.outputs_list || []).length;
        var out = [];
        for (var i = 0; i < n; i++) { out.push(!ready); }
        return out;
    };

    /* a mapped corner's units follow its kind (position: mm, m, in; velocity: mm/s, m/s, in/s) */
    D.mapUnits = function (kind, unit) {
        var R = K(arguments).ROLE_UNITS, u = kind === "velocity" ? R.velocity : R.position;
        var opts = u.map(function (x) { return {label: x, value: x}; });
        return [opts, u.indexOf(unit) >= 0 ? unit : null];
    };

    /* keep the log shown for the comparison: its key and name, and compare with it */
    D.keepLog = function (n, key, name) {
        if (!n || !key) { return [nu(), nu(), "upload a log first: there is no log to keep"]; }
        var shown = name || "log";
        return [{key: key, name: shown}, "kept", "kept: " + shown];
    };

    /* laps and segments belong to one source: switching it goes back to the whole log */
    D.pickReset = function (source, pick) { return pick === "all" ? nu() : "all"; };

    /* the trim store: the strip's x range, the proposal accepted (a second click takes it
     * back), "whole log" (a new log key is the server's: logdata.carry_trim) */
    D.trim = function (relayout, nAccept, nClear, proposal, trim) {
        var I = K(arguments).TRIM_IDS;
        var trig = (window.dash_clientside.callback_context.triggered || [{}])[0].prop_id || "";
        var t = trim ? JSON.parse(JSON.stringify(trim)) : {t_range: null, exclude: null};
        delete t.note;
        if (trig.indexOf(I.BUTTON_TRIM_CLEAR) === 0) {
            return {t_range: null, exclude: null, base: t.base || null};
        }
        if (trig.indexOf(I.BUTTON_TRIM_ACCEPT) === 0) {
            if (!proposal || !proposal.exclude_s || !proposal.exclude_s.length) { return nu(); }
            var on = JSON.stringify(t.exclude || null) === JSON.stringify(proposal.exclude_s);
            t.exclude = on ? null : proposal.exclude_s;
            return t;
        }
        if (!relayout) { return nu(); }
        if (relayout["xaxis.autorange"]) { t.t_range = null; return t; }
        var a = relayout["xaxis.range[0]"], b = relayout["xaxis.range[1]"];
        if (a === undefined && relayout["xaxis.range"]) {
            a = relayout["xaxis.range"][0]; b = relayout["xaxis.range"][1];
        }
        if (a === undefined || b === undefined) { return nu(); }
        t.t_range = [Math.round(Number(a) * 1000) / 1000, Math.round(Number(b) * 1000) / 1000];
        return t;
    };

    /* the proposal's button: the question, or, once accepted, that it is */
    D.acceptLabel = function (trim, proposal) {
        if (!proposal || !proposal.text) { return ["", "btn"]; }
        var on = trim && JSON.stringify(trim.exclude || null) === JSON.stringify(proposal.exclude_s);
        if (on) {
            return ["\u2713 excluded " + proposal.excluded_s.toFixed(1) + " s standing still (click " +
                    "to take it back)", "btn accepted"];
        }
        return [proposal.text, "btn"];
    };

    /* the accepted exclusions shaded on the log's time strip */
    D.trimShade = function (trim, fig) {
        if (!fig || !fig.layout) { return nu(); }
        var f = Object.assign({}, fig, {layout: Object.assign({}, fig.layout)});
        f.layout.shapes = ((trim && trim.exclude) || []).map(function (w) {
            return {type: "rect", xref: "x", yref: "paper", x0: w[0], x1: w[1], y0: 0, y1: 1,
                    fillcolor: "rgba(96,112,128,0.22)", line: {width: 0}, layer: "below"};
        });
        return f;
    };

    /* MoTeC's customary 25 mm/s as a typed v_zone, in the units the fields show */
    D.motecZone = function (n, fu, memo) {
        var M = K(arguments).MOTEC_ZONE, u = fu === "imperial" ? "imperial" : "si";
        var v = M[u], m = Object.assign({}, memo || {});   /* shown rounded, 25 mm/s behind it */
        M.ids.forEach(function (id) { m[id] = {si: M.si, shown: v, units: u}; });
        return ["value", v, v, m];
    };

    /* the velocity and speed fields in the switch's units: a flip writes each field rounded to
     * its unit's resolution and keeps the exact SI value behind it in the field store
     * (fieldsi.py), so a flip never changes what a field stands for; their labels and steps
     * follow; the store says which units they show */
    D.fieldUnits = function (units, shown) {
        var F = K(arguments).HIST_FIELDS, a = arguments, n = F.per.length;
        units = units === "imperial" ? "imperial" : "si";
        shown = shown === "imperial" ? "imperial" : "si";
        var u = units === "imperial" ? "in/s" : "mm/s", sp = units === "imperial" ? "mph" : "km/h";
        var labels = F.labels.map(function (l) { return l.replace("{u}", u).replace("{s}", sp); });
        var steps = units === "imperial" ? F.per.map(function () { return "any"; }) : F.steps;
        var memo = Object.assign({}, a[2 + n] || {}), out = [];
        for (var i = 2; i < 2 + n; i++) {
            var v = a[i], k = i - 2;
            if (units === shown || typeof v !== "number" || !isFinite(v)) {
                out.push(units === shown ? nu() : v);
                continue;
            }
            var si = siOf(F.ids[k], v, shown, memo, F.per[k]);
            var w = roundRes(units === "imperial" ? si / F.per[k] : si, F.res[units][k]);
            memo[F.ids[k]] = {si: si, shown: w, units: units};
            out.push(w);
        }
        return out.concat([units === shown ? nu() : units], labels, steps,
                          [units === shown ? nu() : memo]);
    };

    /* the log's time strip in the switch's units: positions in mm or in, the speed in km/h or mph */
    D.stripUnits = function (units, fig) {
        var C = K(arguments);
        units = units === "imperial" ? "imperial" : "si";
        if (!fig || !fig.layout || !fig.layout.meta) { return nu(); }
        var was = fig.layout.meta.units === "imperial" ? "imperial" : "si";
        if (was === units) { return nu(); }
        var f = units === "imperial" ? 1 / C.MM_PER_IN : C.MM_PER_IN;
        var lu = units === "imperial" ? "in" : "mm", ld = units === "imperial" ? 3 : 1;
        var sf = units === "imperial" ? 1 / C.KMH_PER_MPH : C.KMH_PER_MPH;
        var su = units === "imperial" ? "mph" : "km/h";
        var out = Object.assign({}, fig, {layout: Object.assign({}, fig.layout)});
        out.data = fig.data.map(function (t) {
            if (!t.y) { return t; }
            var c = Object.assign({}, t);
            if (t.yaxis === "y2") {
                c.y = Array.prototype.map.call(t.y, function (v) { return v === null ? v : v * sf; });
                c.hovertemplate = (t.hovertemplate || "").replace(/ (km\/h|mph)</, " " + su + "<");
                return c;
            }
            c.y = Array.prototype.map.call(t.y, function (v) { return v === null ? v : v * f; });
            c.hovertemplate = (t.hovertemplate || "").replace(/%\{y:\.\d+f\} (mm|in)/,
                                                             "%{y:." + ld + "f} " + lu);
            return c;
        });
        out.layout.meta = {units: units};
        out.layout.yaxis = Object.assign({}, fig.layout.yaxis,
            {title: Object.assign({}, (fig.layout.yaxis || {}).title,
                                  {text: "position [" + lu + "]<br>bump +"})});
        if (fig.layout.yaxis2) {
            out.layout.yaxis2 = Object.assign({}, fig.layout.yaxis2,
                {title: Object.assign({}, fig.layout.yaxis2.title, {text: "speed [" + su + "]"})});
        }
        return out;
    };

    /* the histogram's click suggestion marked stale once a choice moved: the choices compared
     * in SI (the velocity fields in mm/s, the speed in km/h), so a units flip is no change;
     * the first call (page load) only remembers them */
    var lastHistChoices;
    D.histChoicesStale = function () {
        var a = Array.prototype.slice.call(arguments), S = K(a).HIST_STALE;
        a.pop();
        var fu = a.pop(), C = K(arguments);
        var key = JSON.stringify(a.map(function (v, i) {
            var per = 1;
            if (fu === "imperial") {
                per = S.velocity.indexOf(i) >= 0 ? C.MM_PER_IN : (i === S.speed ? C.KMH_PER_MPH : 1);
            }
            return scaled(v, per, 6); }));
        var last = lastHistChoices;
        lastHistChoices = key;
        if (last === undefined || last === key) { return nu(); }
        return "the histogram choices changed (source, trim, zone, bins or velocity): press the " +
            "button to re-simulate the click sensitivities";
    };

    /* the report's page, once in its hidden frame (report-frame, views/sheet.py), goes to the
     * browser's print dialog: A4, "Save as PDF" (issue 26) */
    D.printFrame = function (doc) {
        if (!doc) { return nu(); }
        var f = document.getElementById("report-frame");
        setTimeout(function () {
            try { f.contentWindow.focus(); f.contentWindow.print(); } catch (e) { /* none */ }
        }, 800);
        return nu();
    };

    window.dash_clientside = window.dash_clientside || {};
    window.dash_clientside.dampviz = Object.assign(window.dash_clientside.dampviz || {}, D);
}());
