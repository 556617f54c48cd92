/* dampviz's Relay component (dampviz/dashboard/htmltext.py). The answer callback writes into
 * its `pending` prop, which no callback reads:
 *   - `session` and `move`: a slider move's session;
 *   - `later`: [[id, property, value], ...], the outputs the answer callback does not declare
 *     (the slider readouts) and, when it redraws a graph, its outputs but the figures
 *     (framework.after_paint: the text around the graph);
 *   - `now`: the answer redrew no graph, so `later` is written at once.
 * Once the page has painted (the first timer after the next animation frame) the relay writes
 * the `later` values with dash_clientside.set_props and copies the latest session to its `data`
 * prop. The browser's reactions read `data`, so the session, the undo history and the saved
 * state follow the view's repaint instead of delaying it, and so does the renderer's work for
 * the text outputs.
 * A newer `pending` before that replaces the older one's session (it holds every move); its
 * `later` values join the queue, a newer value of an output replacing the older one, so that
 * no answer's text is lost: the next request's sent store already counts them as shown. */
(function () {
    "use strict";
    var R = window.React;
    var waiting = 0;                    // hand-ons scheduled, not yet made

    /* is the component `id` on the page (a corner readout is not once per corner is off)? */
    function mounted(id) {
        var api = window.dash_component_api;
        if (!api || typeof api.getLayout !== "function") { return true; }
        try {
            var c = api.getLayout(id);
            return !!(c && c.props && api.stringifyId(c.props.id) === api.stringifyId(id));
        } catch (e) { return false; }
    }

    /* write the queued outputs, in the order they came (a component gone meanwhile is left) */
    function write(box) {
        var todo = Array.from(box.later.values());
        box.later = new Map();
        todo.forEach(function (e) {
            if (!mounted(e[0])) { return; }
            var props = {};
            props[e[1]] = e[2];
            try { window.dash_clientside.set_props(e[0], props); } catch (err) {
                if (window.console) { window.console.warn("dampviz relay:", err); }
            }
        });
    }

    /* ... then hand the session on */
    function flush(box, setProps) {
        var carry = box.carry;
        box.carry = null;
        write(box);
        if (carry) { setProps({data: carry}); }
    }

    function Relay(props) {
        var pending = props.pending, setProps = props.setProps;
        var box = R.useRef({later: new Map(), carry: null});
        R.useEffect(function () {
            if (pending === undefined || pending === null) { return undefined; }
            var b = box.current;
            (pending.later || []).forEach(function (e) {
                var k = JSON.stringify([e[0], e[1]]);
                b.later.delete(k);          // re-inserted: the newest value keeps its order
                b.later.set(k, e);
            });
            if (pending.session) { b.carry = {session: pending.session, move: pending.move}; }
            if (pending.now) { write(b); }  // an answer that redrew no graph: nothing to wait for
            if (!b.later.size && !b.carry) { return undefined; }
            var gone = false, timer = null;
            waiting += 1;
            var frame = window.requestAnimationFrame(function () {
                timer = window.setTimeout(function () {
                    if (!gone) { gone = true; waiting -= 1; flush(b, setProps); }
                }, 0);
            });
            return function () {
                if (!gone) { gone = true; waiting -= 1; }
                window.cancelAnimationFrame(frame);
                if (timer !== null) { window.clearTimeout(timer); }
            };
        }, [pending]);
        return null;
    }
    window.dampviz = window.dampviz || {};
    window.dampviz.Relay = Relay;
    /* true when nothing waits to be handed on (the browser tests wait for it, as for the
     * renderer's callbacks) */
    window.dampviz.relayIdle = function () { return waiting === 0; };
})();
