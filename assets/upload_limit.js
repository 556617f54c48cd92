/* dampviz: say so when the browser refuses an upload that is over the size limit.
 *
 * dcc.Upload(max_size=...) drops an oversized file in the browser without telling anyone (no
 * property changes, so no callback runs). This listener sees the same file first (capture phase,
 * file-picker "change" and drag-and-drop "drop"), and when it is over the limit written in
 * #upload-limit[data-max-bytes] it puts a message in #alert-error through Dash's
 * dash_clientside.set_props. The upload itself stays refused, so the previous state stays.
 */
(function () {
    "use strict";

    function limitBytes() {
        var el = document.getElementById("upload-limit");
        var v = el ? Number(el.getAttribute("data-max-bytes")) : NaN;
        return isFinite(v) && v > 0 ? v : null;
    }

    function mb(n) {
        return (n / 1048576).toFixed(n < 10 * 1048576 ? 1 : 0);
    }

    function check(files, target) {
        var max = limitBytes();
        if (!max || !files || !target || !target.closest || !target.closest(".upload-mini")) {
            return;
        }
        for (var i = 0; i < files.length; i++) {
            if (files[i].size > max) {
                var msg = files[i].name + ": file is " + mb(files[i].size) + " MB, larger than " +
                    "the upload limit of " + mb(max) + " MB; it was not loaded and nothing changed";
                var dc = window.dash_clientside;
                if (dc && dc.set_props) {
                    dc.set_props("alert-error", {children: msg});
                } else {
                    var el = document.getElementById("alert-error");
                    if (el) { el.textContent = msg; }
                }
                return;
            }
        }
    }

    document.addEventListener("change", function (e) {
        var t = e.target;
        if (t && t.type === "file") { check(t.files, t); }
    }, true);
    document.addEventListener("drop", function (e) {
        if (e.dataTransfer) { check(e.dataTransfer.files, e.target); }
    }, true);
})();
