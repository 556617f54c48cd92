"""Server time of the dashboard's callbacks, measured with real HTTP callback requests.

Usage::

    python benchmarks/bench_callbacks.py [--url http://127.0.0.1:8050] [--repeat 30] [--alternate]

Without ``--url`` it starts ``app.py`` on a free port in a subprocess. It reads the page layout
(``/_dash-layout``) and the callback graph (``/_dash-dependencies``) like the browser does, then
replays a front-LS-bump slider move as the browser makes it: the session is changed in the
browser (no request), then each view's callback is posted to ``/_dash-update-component`` with
the view's gate holding the new session (in the browser only the open tab's view is posted, and
its answer carries the summary strip and the readouts; "summary + readouts" is the strip alone,
the optimiser tab's callback, posted first, so that it pays for the lap re-simulation and the
views after it find the strip's numbers memoised). It prints the median and the 95th percentile of each callback's
round-trip time (on localhost this is the server time plus ~1 ms).

Each move sets a click value not used before in the run, so no memoised result is reused except
the ones a real slider move reuses (the held-axle sweeps). Every view is timed as if its tab were
open. ``benchmarks/bench_browser.py`` measures the whole move in a real browser.

Targets: <= 100 ms per view callback, <= 250 ms where the lap is re-simulated.
"""

from __future__ import annotations

import argparse
import json
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path

import requests

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
SLIDER = {"adjuster": "ls_bump", "axle": "front", "type": "click"}


def _sid(cid):
    return json.dumps(cid, sort_keys=True, separators=(",", ":")) if isinstance(cid, dict) else cid


def _walk(node, out):
    if isinstance(node, list):
        for n in node:
            _walk(n, out)
        return
    if not isinstance(node, dict) or "props" not in node:
        return
    props = node["props"]
    if props.get("id") is not None:
        out[_sid(props["id"])] = props
    for v in props.values():
        if isinstance(v, (dict, list)):
            _walk(v, out)


class Client:
    """Builds and posts callback requests from the served layout and dependencies."""

    def __init__(self, url):
        self.url = url.rstrip("/")
        self.http = requests.Session()
        self.http.get(self.url + "/").raise_for_status()
        self.deps = self.http.get(self.url + "/_dash-dependencies").json()
        self.props = {}
        _walk(self.http.get(self.url + "/_dash-layout").json(), self.props)

    def _expand(self, spec, with_value=True):
        sid = spec["id"]
        if sid.startswith("{"):
            pat = json.loads(sid)
            out = []
            for key, props in self.props.items():
                cid = props["id"]
                if isinstance(cid, dict) and set(cid) == set(pat) and all(
                        v == ["ALL"] or v == cid[k] for k, v in pat.items()):
                    item = {"id": cid, "property": spec["property"]}
                    if with_value:
                        item["value"] = props.get(spec["property"])
                    out.append(item)
            return out
        item = {"id": sid, "property": spec["property"]}
        if with_value:
            item["value"] = self.props.get(sid, {}).get(spec["property"])
        return item

    def callback(self, output_startswith):
        return next(d for d in self.deps if not d.get("clientside_function") and (
            d["output"].startswith(output_startswith)
            or d["output"].startswith(".." + output_startswith)))

    def units(self, units):
        """The session bar's units switch (every gate carries it)."""
        self.props.setdefault("radio-units", {"id": "radio-units"})["value"] = units

    def move(self, value):
        """What the browser does for a slider move: the front LS bump click of FL and FR in the
        session, and the session copied into every view's gate."""
        s = json.loads(json.dumps(self.props["store-setup"]["data"]))
        for corner in ("FL", "FR"):
            s["clicks"]["corners"][corner]["clicks"]["ls_bump"] = value
        self.props["store-setup"]["data"] = s
        units = self.props.get("radio-units", {}).get("value", "si")
        # the histogram view's own choices travel in its gate (views.histchoices.view_inputs),
        # and in every gate for the summary strip, with the last move and "compare with"
        from dampviz.dashboard.histchoices import view_inputs
        from dampviz.dashboard.views.strip import strip_list
        choices = [self.props.get(i.component_id, {}).get(i.component_property)
                   for i in view_inputs()]
        strip = strip_list(lambda cid, prop: self.props.get(cid, {}).get(prop))
        for view in ("frf", "criterion", "rig", "curves", "hist", "sheet", "optimise"):
            self.props.setdefault(f"gate-{view}", {"id": f"gate-{view}"})["data"] = {
                "setup": s, "baseline": None, "baselines": [], "units": units,
                "options": self.props["store-options"]["data"], "strip": strip}
        self.props["gate-hist"]["data"]["view"] = choices

    def post(self, output_startswith, changed):
        """Post one callback with the current prop values; apply its answer; return seconds."""
        cb = self.callback(output_startswith)
        out = cb["output"]
        parts = out[2:-2].split("...") if out.startswith("..") else [out]
        outputs = []
        for part in parts:
            cid, prop = part.rsplit(".", 1)
            outputs.append(self._expand({"id": cid.split("@")[0], "property": prop}, False))
        body = {"output": out, "outputs": outputs if out.startswith("..") else outputs[0],
                "inputs": [self._expand(s) for s in cb["inputs"]],
                "state": [self._expand(s) for s in cb["state"]], "changedPropIds": changed}
        t0 = time.perf_counter()
        r = self.http.post(self.url + "/_dash-update-component", json=body)
        dt = time.perf_counter() - t0
        if r.status_code not in (200, 204):
            raise RuntimeError(f"{output_startswith}: HTTP {r.status_code}: {r.text[:300]}")
        if r.status_code == 200:
            ans = r.json()
            side = ans.get("sideUpdate") or {}
            if side.get("alert-error", {}).get("children"):
                raise RuntimeError(f"{output_startswith}: {side['alert-error']['children']}")
            for cid, props in ans.get("response", {}).items():
                self.props.setdefault(cid, {"id": cid}).update(props)
        return dt


# one slider move: the browser writes the session (clientside) and the open tab's gate, then
# posts the open view's callback, which answers the summary strip and the readouts too (the
# strip alone: the optimiser tab's callback, which has no live view)
CHAIN = [
    # (name, output prefix, changed prop ids, gate of the view)
    ("summary + readouts", "summary-strip.children", ["gate-optimise.data"], "optimise"),
    ("FRF", "graph-frf.figure", ["gate-frf.data"], "frf"),
    ("R curves", "graph-criterion.figure", ["gate-criterion.data"], "criterion"),
    ("rig (linear + time table)", "graph-rig.figure", ["gate-rig.data"], "rig"),
    ("damper curves", "graph-damper-curves.figure", ["gate-curves.data"], "curves"),
    ("histograms (lap)", "graph-histogram.figure", ["gate-hist.data"], "hist"),
    ("setup table", "table-setup.children", ["gate-sheet.data"], "sheet"),
]


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--url", default=None)
    ap.add_argument("--repeat", type=int, default=25)
    ap.add_argument("--alternate", action="store_true",
                    help="alternate between two click values (a move back and forth): after "
                         "the first two, every answer is the memoised one; the time left is "
                         "Dash's dispatch and the answer's JSON")
    args = ap.parse_args(argv)
    proc = None
    url = args.url
    if url is None:
        port = _free_port()
        proc = subprocess.Popen([sys.executable, str(ROOT / "app.py"), "--port", str(port)],
                                cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        url = f"http://127.0.0.1:{port}"
        for _ in range(200):
            try:
                requests.get(url, timeout=1)
                break
            except requests.ConnectionError:
                time.sleep(0.1)
    try:
        client = Client(url)
        times = {name: [] for name, _, _, _ in CHAIN}
        lo, hi = 0, 30                                         # front LS bump range
        warm = [hi, hi - 1, hi - 2]
        moves = [lo + (i % (hi - lo - 2)) for i in range(args.repeat)]   # values not warmed
        if args.alternate:
            moves = [hi - (i % 2) for i in range(args.repeat)]
        for i, value in enumerate(warm + moves):
            client.move(value)
            for name, prefix, changed, _gate in CHAIN:
                dt = client.post(prefix, changed)
                if i >= 3:
                    times[name].append(dt)
        how = "alternating between two clicks" if args.alternate else "a new click every move"
        print(f"callback round trips, {args.repeat} slider moves (front LS bump, {how}), {url}")
        print(f"{'callback':<22}{'median ms':>10}{'p95 ms':>10}{'target ms':>11}")
        for name, _, _, _ in CHAIN:
            t = sorted(times[name])
            med = statistics.median(t) * 1000.0
            p95 = t[min(len(t) - 1, int(round(0.95 * (len(t) - 1))))] * 1000.0
            target = 250 if name in ("histograms (lap)", "summary + readouts") else 100
            print(f"{name:<22}{med:>10.1f}{p95:>10.1f}{target:>11d}")
    finally:
        if proc is not None:
            proc.terminate()
            proc.wait(timeout=10)


if __name__ == "__main__":
    main()
