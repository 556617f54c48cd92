"""What the dashboard's unit tests share: the app (built once per module), its test client,
the default session and options, gates as the browser fills them, a hand-made callback
request. Imported by the test modules of tests/dashboard/ (fixtures included)."""

import base64
from pathlib import Path

import pytest

import dampviz as dv
from dampviz.dashboard import services
from dampviz.dashboard import session as sess
from dampviz.dashboard import histchoices

from conftest import (callback_request, component_texts as _texts, open_panels,  # noqa: F401
                      strip_request)


ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def app():
    import app as appmod
    from dampviz.dashboard import warmup

    built = appmod.create_app()
    assert warmup.wait(300)                 # the kernels loaded in the background first
    return built


@pytest.fixture(scope="module")
def client(app):
    return app.server.test_client()


@pytest.fixture(scope="module")
def s():
    return sess.default_session()


@pytest.fixture()
def o():
    return dict(sess.DEFAULT_OPTIONS)


def with_clicks(s, target, adj, click):
    """The session with one click changed (the core's Setup.with_clicks)."""
    return sess.with_setups(s, clicks=services.setup_of(s).with_clicks(target, adj, click))


def gate(s, o, b=None):
    return {"setup": s, "baseline": b, "options": o}


HIST_CHOICES = tuple(i.component_id for i in histchoices.view_inputs())


def hist_gate(s, o, b=None, **choices):
    """The histogram view's gate: the session and its own choices (source, log key, lap/segment,
    v_zone kind, typed front/rear v_zone), which travel in the gate."""
    view = {"radio-hist-source": "lap", "store-log-key": None, "select-hist-segment": "all",
            "radio-hist-zone": "roll", "input-hist-zone-front": 15.2,
            "input-hist-zone-rear": 24.1, "radio-velocity-method": "forward", "store-trim": None,
            "input-trim-min-speed": None, "input-hist-bin-front": 4, "input-hist-bin-rear": 4,
            "input-hist-range-front": 290, "input-hist-range-rear": 290, "store-log-name": None,
            "radio-hist-compare": "none", "store-log-compare": None,
            "store-hist-field-units": "si", "store-field-si": None}
    view.update({k.replace("_", "-"): v for k, v in choices.items()})
    return dict(gate(s, o, b), view=[view[k] for k in HIST_CHOICES])


def _models():
    return (dv.DamperModel.from_csv(ROOT / "data/dampers/example_front.csv"),
            dv.DamperModel.from_csv(ROOT / "data/dampers/example_rear.csv"))


# ---- the session: Setup.to_dict in the browser, validated by the core -------------------------


def _post(app, client, output, values, changed):
    if output == "summary-strip.children":        # the strip: the session in a view's gate
        values, changed = strip_request(app, values)
    body = callback_request(app, output, layout=open_panels(app.layout()), values=values,
                            changed=changed)
    r = client.post("/_dash-update-component", json=body)
    assert r.status_code == 200, r.get_data(as_text=True)[:300]
    return r.get_json()


def _data_url(raw: bytes) -> str:
    return "data:application/octet-stream;base64," + base64.b64encode(raw).decode()
