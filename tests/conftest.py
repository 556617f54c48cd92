"""Shared pytest setup: headless Debian Chromium for dash_duo, and a private upload cache.

The browser tests use Debian's ``chromium`` and ``chromium-driver`` packages
(``/usr/bin/chromium`` and ``/usr/bin/chromedriver``; ``scripts/test.sh`` installs them where they
are missing). Selenium is pointed at that chromedriver through ``SE_CHROMEDRIVER``, so Selenium
Manager never tries to download a driver.
"""

import os
import shutil
import tempfile

import pytest

_CHROMIUM = os.environ.get("DASH_TEST_CHROMEPATH") or shutil.which("chromium") or "/usr/bin/chromium"
_DRIVER = os.environ.get("SE_CHROMEDRIVER") or shutil.which("chromedriver") or "/usr/bin/chromedriver"
os.environ["SE_CHROMEDRIVER"] = _DRIVER
os.environ.setdefault("SE_OFFLINE", "true")
os.environ.setdefault("DAMPVIZ_CACHE_DIR", tempfile.mkdtemp(prefix="dampviz-test-cache-"))
# no ring of neighbours prefetched after every answer without a hint: the tests' requests would
# leave seconds of laps running behind them (tests/dashboard/test_prefetch.py turns it on)
os.environ.setdefault("DAMPVIZ_PREFETCH_NEIGHBOURS", "0")



def relay_later(body):
    """A callback response's JSON ``body`` as the browser ends up showing it: the outputs the
    answer handed to the relay (``relay-move.pending.later``: the text around a redrawn graph,
    which ``assets/relay.js`` writes once the page has painted) merged into ``response``, the
    newer value of an output winning, as the relay's queue does. Changed in place, returned."""
    import json

    resp = body.get("response") if isinstance(body, dict) else None
    pending = ((resp or {}).get("relay-move") or {}).get("pending")
    if not isinstance(pending, dict):
        return body
    for cid, prop, value in pending.get("later") or []:
        key = json.dumps(cid, sort_keys=True, separators=(",", ":")) if isinstance(cid, dict) \
            else cid
        resp.setdefault(key, {})[prop] = value
    return body


def _relaying_test_client():
    """Flask's test client, whose callback responses are read as the browser shows them
    (:func:`relay_later`): the tests that post callback requests check what the engineer sees.
    ``tests/dashboard/test_framework.py`` checks the split itself on a raw response."""
    import json

    import flask
    from flask.testing import FlaskClient

    class RelayingClient(FlaskClient):
        def open(self, *args, **kwargs):
            r = super().open(*args, **kwargs)
            if r.status_code == 200 and r.is_json and \
                    r.request.path.endswith("_dash-update-component"):
                body = r.get_json()
                if "later" in (((body.get("response") or {}).get("relay-move") or {})
                               .get("pending") or {}):
                    r.set_data(json.dumps(relay_later(body)))
            return r

    flask.Flask.test_client_class = RelayingClient


_relaying_test_client()

CHROME_ARGS = ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
               "--disable-background-networking", "--window-size=1920,1080")


def chrome_options():
    """ChromeOptions for Debian's Chromium, headless (also used for a second browser session)."""
    from selenium.webdriver.chrome.options import Options

    options = Options()
    options.binary_location = _CHROMIUM
    for arg in CHROME_ARGS:
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "SEVERE"})
    return options


def pytest_setup_options():
    """dash[testing] hook: the options of the browser that dash_duo starts."""
    return chrome_options()


# --- hand-made callback requests (the same JSON the browser posts to /_dash-update-component) ----
def _id_str(cid):
    import json

    return json.dumps(cid, sort_keys=True, separators=(",", ":")) if isinstance(cid, dict) else cid


def _matches(pattern, cid):
    if not isinstance(cid, dict) or set(pattern) != set(cid):
        return False
    return all(v == ["ALL"] or v == cid[k] for k, v in pattern.items())


def layout_values(layout):
    """{(id string, prop): value} and the list of ids of every component of a layout tree."""
    comps = {}
    for comp in [layout, *(c for _, c in layout._traverse_with_paths())]:
        cid = getattr(comp, "id", None)
        if cid is not None:
            comps[_id_str(cid)] = comp
    return comps


def open_panels(layout):
    """``layout`` as the browser shows it with the vehicle panel open and the direct rows
    mounted (both exist only then: dampviz/dashboard/controls.py), for a request that carries
    their fields. Returns ``layout``, changed in place."""
    from dampviz.dashboard import controls, ids

    comps = layout_values(layout)
    s = comps[ids.STORE_SETUP].data
    comps[ids.VEHICLE_GRID].children = controls.vehicle_rows(s["clicks"]["vehicle"])
    comps[ids.DIRECT_ROWS].children = controls.direct_rows(s)
    return layout


def callback_request(app, output_startswith, layout=None, values=None, changed=None):
    """Build the request body of the callback with an output starting with
    ``output_startswith`` from a fresh layout, with ``values`` {(id, prop): value} overriding
    the layout's values and ``changed`` the list of "id.prop" that triggered it. A view's
    output names the answer callback (the one server callback of every view, on the sliders
    and the views' kicks: dampviz/dashboard/framework.py); a trigger ``gate-<name>.data`` there
    is that view's gate written (as its kick is)."""
    import json

    values = values or {}
    layout = layout or app.layout()
    comps = layout_values(layout)
    servers = [c for c in app._callback_list if not c.get("clientside_function")]

    def parts(c):
        out = c["output"]
        return out[2:-2].split("...") if out.startswith("..") else [out]

    answer = [c for c in servers if any(i["id"] == "kick" for i in c["inputs"])]
    part = output_startswith[2:] if output_startswith.startswith("..") else output_startswith
    # a view's text output the answer callback does not declare (the relay writes it: the
    # answer's ``later``, read back by the relaying test client) names the answer too
    relayed = app.dampviz.relayed
    cb = next((c for c in answer if any(p.startswith(part) for p in parts(c))), None) or \
        next((c for c in servers if c["output"].startswith(output_startswith)
              or c["output"].startswith(".." + output_startswith)), None) or \
        next(c for c in answer if any(r.startswith(part) for r in relayed))

    def val(cid_s, prop):
        if (cid_s, prop) in values:
            return values[(cid_s, prop)]
        comp = comps.get(cid_s)
        v = getattr(comp, prop, None) if comp is not None else None
        return v

    def expand(spec, with_value=True):
        sid = spec["id"]
        if sid.startswith("{"):
            pattern = json.loads(sid)
            out = []
            for cs, comp in comps.items():
                cid = getattr(comp, "id")
                if _matches(pattern, cid):
                    item = {"id": cid, "property": spec["property"]}
                    if with_value:
                        item["value"] = val(cs, spec["property"])
                    out.append(item)
            return out
        item = {"id": sid, "property": spec["property"]}
        if with_value:
            item["value"] = val(sid, spec["property"])
        return item

    outputs = []
    out_str = cb["output"]
    parts = out_str[2:-2].split("...") if out_str.startswith("..") else [out_str]
    for part in parts:
        cid, prop = part.rsplit(".", 1)
        outputs.append(expand({"id": cid, "property": prop}, with_value=False))
    body = {"output": out_str, "outputs": outputs if out_str.startswith("..") else outputs[0],
            "inputs": [expand(s) for s in cb["inputs"]],
            "state": [expand(s) for s in cb["state"]],
            "changedPropIds": changed or []}
    from plotly.io.json import to_json_plotly

    return json.loads(to_json_plotly(body))


def strip_request(app, values=None, **gate_keys):
    """(values, changed) for :func:`callback_request` of the summary strip as the browser asks
    for it: in the optimise tab's gate, whose one server callback answers the strip alone (every
    other view's answer carries it too). ``values`` may give the session stores
    ({("store-setup" | "store-options" | "store-baseline", "data"): value}); the rest of the
    gate (the histogram choices, the last move, the "compare with" choice) is the layout's;
    ``gate_keys`` override the gate's keys."""
    from dampviz.dashboard import ids
    from dampviz.dashboard.views.strip import strip_list

    values = values or {}
    comps = layout_values(app.layout())

    def val(cid, prop):
        if (cid, prop) in values:
            return values[(cid, prop)]
        return getattr(comps.get(cid), prop, None)

    strip = strip_list(val)
    b = val(ids.STORE_BASELINE, "data")
    g = {"setup": val(ids.STORE_SETUP, "data"), "baseline": b,
         "baselines": [{"slot": "A", "session": b, "label": ""}] if b else [], "units": "si", "options": val(ids.STORE_OPTIONS, "data"),
         "strip": strip}
    g.update(gate_keys)
    return {(ids.gate("optimise"), "data"): g}, [f"{ids.gate('optimise')}.data"]


def hist_summary(s, o, pick="all", zone="roll", source="lap", log_key=None):
    """The histogram summary the histogram view and the strip show (``logdata.histograms``)
    for a lap/segment ``pick`` and a ``zone`` ("roll", "a_lat", "knee" or {"front": m/s,
    "rear": m/s} at the damper), the other choices at the view's defaults."""
    from dampviz.dashboard import logdata
    from dampviz.dashboard.histchoices import hist_view

    if isinstance(zone, dict):
        kind, zf, zr = "value", zone["front"] * 1000.0, zone["rear"] * 1000.0
    else:
        kind, zf, zr = zone, None, None
    return logdata.histograms(s, o, hist_view(source, log_key, pick, kind, zf, zr))


# ---- the app for the tests that post callback requests by HTTP ---------------------------------
@pytest.fixture(scope="module")
def app():
    """The dashboard (numba kernels not warmed first: the tests warm what they use)."""
    from dampviz.dashboard import create_app

    return create_app(warm=False)


@pytest.fixture(scope="module")
def client(app):
    return app.server.test_client()


def print_slowest(request, label, times):
    """Print the slowest of ``times`` [(seconds, what)] past pytest's capture (a module's
    report of its callback requests against the 3 s budget)."""
    if not times:
        return
    t, what = max(times)
    line = (f"\n[{label}] {len(times)} callback requests, slowest {t:.2f} s ({what}); "
            f"the budget is 3 s")
    cap = request.config.pluginmanager.getplugin("capturemanager")
    if cap is None:
        print(line)
    else:
        with cap.global_and_fixture_disabled():
            print(line)


def component_nodes(tree):
    """Every component in a tree, in order: dash components, or their JSON (dicts with
    ``props``, as a callback's response carries them), followed through ``children``."""
    if isinstance(tree, (list, tuple)):
        for t in tree:
            yield from component_nodes(t)
        return
    if hasattr(tree, "to_plotly_json"):
        yield tree
        yield from component_nodes(getattr(tree, "children", None))
    elif isinstance(tree, dict) and isinstance(tree.get("props"), dict):
        yield tree
        yield from component_nodes(tree["props"].get("children"))


def component_texts(node):
    """Every text in a component tree (strings, lists, children), in order."""
    if isinstance(node, str):
        yield node
    elif isinstance(node, (list, tuple)):
        for n in node:
            yield from component_texts(n)
    elif hasattr(node, "children"):
        yield from component_texts(node.children)
