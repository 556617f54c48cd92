/* dampviz: the tab's session in the browser -- persistence, undo/redo, theme.
 *
 * Clientside callbacks (dash_clientside.dampviz.*, registered in dampviz/dashboard/persistence.py):
 * nothing here sends a request on a slider move. The saved state lives in the dcc.Store
 * "store-persist" (sessionStorage, so per tab); at page load "boot" reads it straight from
 * sessionStorage and hands it to the server once, which validates it through the core and sets
 * the controls; until that answer is in, nothing is written back (so a reload never overwrites
 * the saved state with the page's defaults).
 */
(function () {
    "use strict";
    var PERSIST_ID = "store-persist";
    // the view options' ids are the persist callback's inputs after the first nine
    // (persistence.VIEW_CONTROLS, in that order): read from its callback context, not listed here
    var STEPS = 200;
    var boot = {ready: false};
    var H = {past: [], future: [], cur: null, curObj: null, shown: [null, null], echo: {}};
    var ECHO_MS = 15000;     // an undo's answer from the server arrives within this time

    function nu() { return window.dash_clientside.no_update; }

    /* JSON with sorted keys: the identity of a session (canon in dampviz.js, looked up when
     * called, so the order the two files load in does not matter) */
    function canon(x) { return window.dash_clientside.dampviz.canon(x); }

    function buttons() {
        var next = [H.past.length === 0, H.future.length === 0];
        if (next[0] === H.shown[0] && next[1] === H.shown[1]) { return [nu(), nu()]; }
        H.shown = next;
        return next;
    }

    /* two sessions that differ in click values only */
    function clicksOnly(a, b) {
        if (!a || !b || !a.clicks || !b.clicks) { return false; }
        function strip(x) {
            var y = JSON.parse(JSON.stringify(x));
            Object.keys(y.clicks.corners || {}).forEach(function (k) {
                y.clicks.corners[k].clicks = null; });
            return canon(y);
        }
        return strip(a) === strip(b);
    }

    function triggered(prop) {
        var c = window.dash_clientside.callback_context;
        return (c.triggered || []).some(function (t) { return t.prop_id === prop; });
    }

    /* the saved state of a slider move written in the next idle moment: the move's session
     * reaches the session store and the view's gate after the view's repaint (the relay,
     * htmltext.Relay), and this store (sessionStorage, the whole state serialised) later
     * still, so that a key pressed meanwhile finds the page free. The newest state wins. */
    var later = {value: null, timer: null};
    function saveSoon(p) {
        later.value = p;
        if (later.timer !== null) { return; }
        var idle = window.requestIdleCallback || function (f) { return setTimeout(f, 50); };
        later.timer = idle(function () {
            later.timer = null;
            var v = later.value;
            later.value = null;
            if (v !== null) { window.dash_clientside.set_props(PERSIST_ID, {data: v}); }
        }, {timeout: 400});
    }

    /* a saved view keeps a typed field that shows a rounded number (imperial v_zone) at the exact
     * value behind it (store-field-si: {id: {si [mm/s], shown, units}}), in the saved units
     * switch's units, so that a reload or a session file brings back the exact value; a field
     * edited since (it no longer shows the number it was written with) is saved as shown */
    function exactFields(view, fsi, C) {
        var units = view[C.UNITS_ID] || "si";
        Object.keys(fsi || {}).forEach(function (id) {
            var m = fsi[id], v = view[id];
            if (!m || typeof v !== "number" || typeof m.si !== "number" || m.units !== units ||
                    typeof m.shown !== "number" ||
                    Math.abs(m.shown - v) > 1e-9 * Math.max(1, Math.abs(v))) { return; }
            view[id] = units === "imperial" ? m.si / C.MM_PER_IN : m.si;
        });
    }

    var api = {
        boot: function () {
            var saved = null;
            try { saved = JSON.parse(window.sessionStorage.getItem(PERSIST_ID)); } catch (e) {
                saved = null;
            }
            if (saved && typeof saved === "object" && saved.session) { return saved; }
            boot.ready = true;                 // nothing saved: start writing at once
            return nu();
        },

        persist: function (s, o, baseline, pins, logKey, logName, models, notes, restored,
                           kept) {
            var ctx = window.dash_clientside.callback_context || {}, AT = 10;
            var VIEW_IDS = (ctx.inputs_list || []).slice(AT).map(function (x) { return x.id; });
            var n = VIEW_IDS.length, args = Array.prototype.slice.call(arguments);
            var prev = args[args.length - 1];           // the record this one replaces
            var fsi = args.length >= AT + n + 2 ? args[AT + n] : null;    // store-field-si
            if (triggered("store-restored.data")) { boot.ready = true; }
            if (!boot.ready || !s) { return nu(); }
            var view = {};
            VIEW_IDS.forEach(function (id, i) { view[id] = args[AT + i] === undefined ? null :
                                                              args[AT + i]; });
            exactFields(view, fsi, this || {});
            var log = null;
            if (logKey) {
                var name = logName;
                if (!name && prev && prev.log && prev.log.key === logKey) { name = prev.log.filename; }
                log = {key: logKey, filename: name || "log"};
            }
            return {format: "dampviz-session", version: 1, session: s, options: o || null,
                    baseline: baseline || null, baselines: pins || null,
                    notes: notes || "", log: log,
                    log_compare: kept && kept.key ? {key: kept.key, filename: kept.name || "log"}
                                                  : null,
                    uploaded: models || {}, view: view};
        },

        /* a step of the history: the session and the baseline slots (a pin, an unpin and a
         * clear are undone like a slider move) */
        record: function (s, restored, pins) {
            if (!s) { return [nu(), nu()]; }
            var st = {s: s, p: pins || null};
            if (triggered("store-restored.data") && restored && restored.source === "tab") {
                H.past = []; H.future = [];
                H.cur = canon(st); H.curObj = st;
                return buttons();
            }
            s = st;
            var key = canon(st), now = Date.now();
            Object.keys(H.echo).forEach(function (k) {
                if (now - H.echo[k] > ECHO_MS) { delete H.echo[k]; }
            });
            if (H.cur === null) { H.cur = key; H.curObj = s; return buttons(); }
            if (key === H.cur) { delete H.echo[key]; return [nu(), nu()]; }
            // the server's answer to an earlier undo/redo press (several pressed quickly): the
            // history already moved on, so it is not a new change
            if (H.echo[key]) { delete H.echo[key]; return [nu(), nu()]; }
            H.past.push(H.curObj);
            if (H.past.length > STEPS) { H.past.shift(); }
            H.future = [];
            H.cur = key; H.curObj = s;
            return buttons();
        },

        /* persist and record in one callback: the state saved on every change but the page's
         * first call, the undo history on changes of the session (or a restore). A slider move
         * saves its state a moment later (saveSoon) */
        persistRecord: function (s) {
            var c = window.dash_clientside.callback_context, t = c.triggered || [];
            var args = arguments;
            if (later.value !== null) {             // the previous record, not saved yet
                args = Array.prototype.slice.call(arguments);
                args[args.length - 1] = later.value;
            }
            var p = t.length ? api.persist.apply(this, args) : nu();
            if (p !== nu() && triggered("store-setup.data") && t.length === 1 &&
                    typeof window.dash_clientside.set_props === "function") {
                saveSoon(p);
                p = nu();
            } else if (p !== nu()) {
                later.value = null;                 // saved now: a held one is older
            }
            var r = (!t.length || triggered("store-setup.data") || triggered("store-restored.data")
                     || triggered("store-baselines.data"))
                ? api.record(s, arguments[8], arguments[3]) : [nu(), nu()];
            return [p, r[0], r[1]];
        },

        /* undo/redo: a change of clicks only is undone in the browser (the session and the
         * sliders set here, no request); anything else goes to the server as a proposed session,
         * which sets every control that follows from it */
        step: function (nu1, nr1, axleVals, cornerVals) {
            var undo = triggered("button-undo.n_clicks");
            var from = undo ? H.past : H.future, to = undo ? H.future : H.past;
            var none = [nu(), nu(), nu(), nu(), nu(), nu(), nu()];
            if (!from.length) { return none; }
            var st = from.pop(), prevSt = H.curObj;
            to.push(prevSt);
            H.cur = canon(st); H.curObj = st;
            var b = buttons();
            var target = st.s, prev = prevSt.s;
            var pinsSame = canon(st.p) === canon(prevSt.p);
            var pins = pinsSame ? nu() : st.p;
            if (canon(prev) === canon(target)) {        // a pin, an unpin or a clear
                return [nu(), b[0], b[1], nu(), nu(), nu(), pins];
            }
            if (clicksOnly(prev, target)) {
                var c = window.dash_clientside.callback_context, first = {front: "FL", rear: "RL"};
                var k = target.clicks.corners;
                var axles = c.states_list[0].map(function (x) {
                    return k[first[x.id.axle]].clicks[x.id.adjuster]; });
                var cors = c.states_list[1].map(function (x) {
                    return k[x.id.corner].clicks[x.id.adjuster]; });
                return [nu(), b[0], b[1], target, axles, cors, pins];
            }
            // the server sets the session later: the slots (set now) are no new change either
            H.echo[H.cur] = Date.now();
            if (!pinsSame) { H.echo[canon({s: prev, p: st.p})] = Date.now(); }
            return [{session: target, nonce: Date.now()}, b[0], b[1], nu(), nu(), nu(), pins];
        },

        newSession: function (n) {
            if (!n) { return nu(); }
            boot.ready = false;
            try {
                window.sessionStorage.removeItem(PERSIST_ID);
                window.sessionStorage.removeItem(PERSIST_ID + "-timestamp");
            } catch (e) { /* storage unavailable: the reload still starts afresh */ }
            window.location.reload();
            return nu();
        },

        toggleTheme: function (n, theme) {
            return theme === "dark" ? "light" : "dark";
        },

        applyTheme: function (theme) {
            var dark = theme === "dark";
            document.documentElement.setAttribute("data-theme", dark ? "dark" : "light");
            return [dark ? "Light theme" : "Dark theme", dark ? "true" : "false"];
        },

        depth: function () { return H.past.length; },

        axleCards: function (perCorner) {
            var on = Array.isArray(perCorner) && perCorner.indexOf("on") >= 0;
            return {display: on ? "none" : "block"};
        }
    };

    window.dash_clientside = window.dash_clientside || {};
    window.dash_clientside.dampviz = Object.assign(window.dash_clientside.dampviz || {}, api);

    /* Ctrl+Z / Ctrl+Shift+Z (and Ctrl+Y): undo and redo the setup, except in text fields,
     * where the browser's own text undo applies */
    document.addEventListener("keydown", function (e) {
        if (!(e.ctrlKey || e.metaKey) || e.altKey) { return; }
        var k = (e.key || "").toLowerCase();
        if (k !== "z" && k !== "y") { return; }
        var t = e.target, tag = t && t.tagName ? t.tagName.toLowerCase() : "";
        if (tag === "textarea" || t.isContentEditable ||
            (tag === "input" && !/^(checkbox|radio|button|file|range)$/.test(t.type || ""))) {
            return;
        }
        var id = (k === "y" || e.shiftKey) ? "button-redo" : "button-undo";
        var b = document.getElementById(id);
        e.preventDefault();
        if (b && !b.disabled) { b.click(); }
    });
})();
