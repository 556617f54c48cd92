/* dampviz: keyboard and screen-reader help.
 *
 * - every slider thumb gets the accessible name of its row ("Front LS bump, clicks from closed"),
 *   written by dampviz/dashboard/controls.py into data-thumb-label;
 * - the view tabs are a keyboard tab list: Tab reaches the selected tab, the arrow keys, Home and
 *   End move between tabs and open them, Enter or Space opens the focused tab;
 * - controls that use a term of art (R, CPL, zeta, v_zone, equivalent linear, knee) get a tooltip
 *   (title) where they have none.
 * A MutationObserver keeps this true as Dash re-renders (tabs mount their content on opening).
 */
(function () {
    "use strict";

    var TIPS = [
        ["#radio-r-method", "R: the evaluation criterion of thesis ch. 4, the tyre load " +
            "fluctuation on the road PSD over the static corner load (lower is better); " +
            "'thesis': the band method of eqs. 4.4-4.7 as Appendix B computes it, 'spectral': " +
            "the phase-aware integral"],
        ["#radio-g", "g: gravity in the static corner load of R (9.18 m/s² is the Appendix B " +
            "script's value, with which Table 4-2 reproduces)"],
        ["#radio-eq-source", "equivalent linear: the linear damping coefficient [N·s/m] that " +
            "dissipates the same energy as the bilinear damper at the RMS damper velocity"],
        ["#input-v-rms", "RMS damper velocity [mm/s] at which the equivalent linear coefficient " +
            "of the Gaussian source is taken"],
        ["#input-v-rms-rear", "rear RMS damper velocity [mm/s] of the Gaussian equivalent linear"],
        ["#radio-hist-zone", "v_zone: the damper velocity [mm/s] that splits low speed from high " +
            "speed in the histogram (section 6.1 roll velocity, lateral acceleration, the knee, " +
            "or a typed value)"],
        ["#input-hist-zone-front", "front v_zone [mm/s at the damper]: low/high speed split"],
        ["#input-hist-zone-rear", "rear v_zone [mm/s at the damper]: low/high speed split"],
        ["#radio-mode", "clicks: the damper models' click maps; direct: damping coefficients " +
            "[N·s/m] and knees typed directly"],
        ["#check-per-corner", "set each corner's clicks on its own (the axle cards are hidden " +
            "meanwhile)"],
        ["#radio-direct-at", "coefficients at the damper or at the wheel (wheel = damper × MR²)"],
        ["#button-rig-clicksteps", "CPL: contact patch load variation on the seven-post rig, " +
            "for one click of each adjuster"],
        ["#button-rig-iteration", "the section 5.2 procedure on the rig: CPL against " +
            "damping, step by step (Table 5-1)"],
        ["#button-rig-time", "CPL (contact patch load variation) from a time-domain rig run"],
        ["#radio-rig-mode", "rig excitation: heave, pitch, roll or warp"],
        ["#button-r-map", "map of R (evaluation criterion) over front and rear damping"],
        ["#radio-curves-at", "force against velocity at the damper or at the wheel; the knee is " +
            "the velocity where the low-speed slope turns into the high-speed one"],
        ["#summary-strip", "R: evaluation criterion (thesis ch. 4, tyre load fluctuation over " +
            "static corner load, lower is better); CPL: contact patch " +
            "load variation [N]; ζ: damping ratio c / (2·√(k·m))"],
        ["#table-setup", "ζ: damping ratio c / (2·√(k·m)); knee: velocity [mm/s] where the low-" +
            "speed slope ends; MR: motion ratio (damper travel / wheel travel)"]
    ];

    function nameThumbs(root) {
        root.querySelectorAll(".slider-row[data-thumb-label]").forEach(function (row) {
            var label = row.getAttribute("data-thumb-label");
            row.querySelectorAll("[role='slider']").forEach(function (t) {
                if (t.getAttribute("aria-label") !== label) { t.setAttribute("aria-label", label); }
            });
        });
    }

    function tabsOf(root) {
        var bar = root.querySelector("#tabs-views");
        if (!bar) { return []; }
        return Array.prototype.slice.call(bar.querySelectorAll(".tab"));
    }

    function markTabs(root) {
        var tabs = tabsOf(root);
        if (!tabs.length) { return; }
        var list = tabs[0].parentElement;
        if (list && list.getAttribute("role") !== "tablist") {
            list.setAttribute("role", "tablist");
            list.setAttribute("aria-label", "views");
        }
        tabs.forEach(function (t) {
            var sel = t.classList.contains("tab--selected");
            if (t.getAttribute("role") !== "tab") { t.setAttribute("role", "tab"); }
            if (t.getAttribute("aria-selected") !== String(sel)) {
                t.setAttribute("aria-selected", String(sel));
            }
            var ti = sel ? "0" : "-1";
            if (t.getAttribute("tabindex") !== ti) { t.setAttribute("tabindex", ti); }
        });
    }

    function addTips(root) {
        TIPS.forEach(function (tip) {
            root.querySelectorAll(tip[0]).forEach(function (el) {
                if (!el.getAttribute("title")) { el.setAttribute("title", tip[1]); }
            });
        });
    }

    function rowLabel(el) {
        var row = el.closest(".sel-row, .veh-row, .direct-row, .mode-row, .view-controls");
        var lab = row ? row.querySelector(".sel-label, .veh-label, .direct-label") : null;
        return lab && lab.textContent.trim() ? lab.textContent.trim() : null;
    }

    /* the radio buttons of one dcc.RadioItems form a named radio group (the checkboxes of a
     * dcc.Checklist a named group); each button is named by its option text; number and file
     * inputs carry no autocomplete (not valid on them) */
    function groupRadios(root) {
        root.querySelectorAll("input[type='radio'], input[type='checkbox']").forEach(function (r) {
            // a dropdown's own options are a real listbox (dcc.Dropdown): leave their roles alone
            if (r.closest(".dash-dropdown-content")) { return; }
            var opt = r.closest("[role='option']");
            var text = ((opt || r.parentElement || {}).textContent || "").trim();
            if (opt) {
                opt.removeAttribute("role");
                opt.removeAttribute("aria-selected");
                opt.removeAttribute("aria-disabled");
            }
            if (text && !r.getAttribute("aria-label")) { r.setAttribute("aria-label", text); }
            var g = (opt || r).parentElement ? (opt || r).parentElement.closest("[id]") : null;
            var role = r.type === "radio" ? "radiogroup" : "group";
            if (!g || g.getAttribute("role") === role) { return; }
            g.setAttribute("role", role);
            if (!g.getAttribute("aria-label")) {
                g.setAttribute("aria-label", rowLabel(g) || g.id.replace(/[-_]/g, " "));
            }
        });
        root.querySelectorAll("input[type='file'][autocomplete], input[type='number'][autocomplete]")
            .forEach(function (f) { f.removeAttribute("autocomplete"); });
        root.querySelectorAll("input[type='file']").forEach(function (f) {
            var box = f.closest("[id]");
            if (box && !f.getAttribute("aria-label")) {
                f.setAttribute("aria-label", (box.textContent || box.id).trim());
            }
        });
    }

    /* every input without a label gets an accessible name: its row's label (and axle), else its
     * placeholder, else its id in words */
    function nameInputs(root) {
        root.querySelectorAll("input:not([type='radio']):not([type='checkbox']):not([type='file'])" +
                              ", select, textarea").forEach(function (el) {
            if (el.getAttribute("aria-label") || el.getAttribute("aria-labelledby") ||
                el.closest("label") || el.getAttribute("role") === "combobox" &&
                el.closest(".dash-dropdown, .Select")) { return; }
            if (el.id && document.querySelector("label[for='" + el.id.replace(/'/g, "\\'") + "']")) {
                return;
            }
            var name = rowLabel(el) || el.getAttribute("placeholder");
            if (!name) {
                var prev = el.previousElementSibling;
                name = prev && prev.textContent.trim() ? prev.textContent.trim() : null;
            }
            if (!name) { name = (el.id || "value").replace(/[{}":,_-]+/g, " ").trim(); }
            if (el.classList.contains("front")) { name += ", front"; }
            if (el.classList.contains("rear")) { name += ", rear"; }
            var unit = el.nextElementSibling && el.nextElementSibling.classList &&
                el.nextElementSibling.classList.contains("unit") ?
                el.nextElementSibling.textContent.trim() : "";
            el.setAttribute("aria-label", unit ? name + " [" + unit + "]" : name);
        });
    }

    function update() {
        if (!document.documentElement.getAttribute("lang")) {
            document.documentElement.setAttribute("lang", "en");
        }
        nameInputs(document);
        groupRadios(document);
        nameThumbs(document);
        markTabs(document);
        addTips(document);
    }

    document.addEventListener("keydown", function (e) {
        var t = e.target;
        if (!t || !t.classList || !t.classList.contains("tab") || !t.closest("#tabs-views")) {
            return;
        }
        var tabs = tabsOf(document), i = tabs.indexOf(t), j = -1;
        if (e.key === "ArrowRight") { j = (i + 1) % tabs.length; }
        else if (e.key === "ArrowLeft") { j = (i - 1 + tabs.length) % tabs.length; }
        else if (e.key === "Home") { j = 0; }
        else if (e.key === "End") { j = tabs.length - 1; }
        else if (e.key === "Enter" || e.key === " ") { j = i; }
        if (j < 0) { return; }
        e.preventDefault();
        tabs[j].click();
        tabs[j].focus();
    });

    /* after the page has painted and gone idle, not in the frame that paints a slider move's
     * graph: the update walks the whole document */
    var pending = false;
    var later = window.requestIdleCallback ?
        function (fn) { window.requestIdleCallback(fn, {timeout: 400}); } :
        function (fn) { window.setTimeout(fn, 100); };
    var obs = new MutationObserver(function () {
        if (pending) { return; }
        pending = true;
        later(function () { pending = false; update(); });
    });
    function start() {
        update();
        obs.observe(document.body, {childList: true, subtree: true, attributes: true,
                                    attributeFilter: ["class"]});
    }
    if (document.readyState === "loading") {
        document.addEventListener("DOMContentLoaded", start);
    } else {
        start();
    }
})();
