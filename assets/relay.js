/* dampviz's Relay component (dampviz/dashboard/htmltext.py): a slider move's session, which
 * the answer callback writes into `pending`, handed on to `data` once the page has painted
 * (the first timer after the next animation frame). The browser's reactions read `data`, so
 * the session, the undo history and the saved state follow the view's repaint instead of
 * delaying it. A newer `pending` before that replaces the older one: it holds every move. */
(function () {
    "use strict";
    var R = window.React;
    var waiting = 0;                    // hand-ons scheduled, not yet made
    function Relay(props) {
        var pending = props.pending, setProps = props.setProps;
        R.useEffect(function () {
            if (pending === undefined || pending === null) { return undefined; }
            var gone = false, timer = null;
            waiting += 1;
            var frame = window.requestAnimationFrame(function () {
                timer = window.setTimeout(function () {
                    if (!gone) { gone = true; waiting -= 1; setProps({data: pending}); }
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
    /* true when no move waits to be handed on (the browser tests wait for it, as for the
     * renderer's callbacks) */
    window.dampviz.relayIdle = function () { return waiting === 0; };
})();
