"""What one browser session holds, and its one way into the core.

The browser keeps two plain-JSON stores and nothing derived:

* the **session** (``store-setup``): the setups as :meth:`dampviz.Setup.to_dict` (damper models
  by reference), one for click mode and one for direct mode so that switching modes loses
  neither, plus which mode is live and the selector keys of the vehicle and models::

      {"mode": "clicks" | "direct", "clicks": Setup.to_dict, "direct": Setup.to_dict,
       "model_keys": {"front": key, "rear": key}, "vehicle_key": key,
       "per_corner": bool, "direct_at": "damper" | "wheel"}

* the **options** (``store-options``): road, R method, g and the equivalent-linear source (for
  the "motion" source also which log it reads: the histogram view's source, log key and
  lap/segment, so the frequency-domain views and the histograms use the same velocities).

:func:`setup_of` and :func:`options_of` are the only readers: they validate once, through the
core (``Setup.from_dict``, ``Vehicle.from_dict``), and refuse unknown keys, so nothing the
browser sends can carry a derived number. Every change of a setup is a core ``Setup`` operation
(:func:`apply`). No dash import here.
"""

from __future__ import annotations

import base64
import binascii
import copy
import json
import math
from dataclasses import dataclass

import dampviz as dv
from dampviz.damper import TABLE_6_2_KNEES_M_S
from dampviz.errors import DampvizError
from dampviz.limits import short_repr as _short
from dampviz.logs import display_name
from dampviz.textfiles import decode_text
from dampviz.units import KMH_PER_MPH

from . import cache, files, schema

SESSION_KEYS = frozenset(("mode", "clicks", "direct", "model_keys", "vehicle_key", "per_corner",
                          "direct_at"))
OPTION_KEYS = frozenset(("road", "road_speed_kmh", "r_method", "g", "v_rms_front_mm_s",
                         "v_rms_rear_mm_s", "eq_source", "eq_log", "rear_targets"))
EQ_SOURCES = ("motion", "gaussian", "self-consistent")
DAMPER_PARAMS = ("c_ls_bump", "c_hs_bump", "c_ls_rebound", "c_hs_rebound", "v_knee_bump",
                 "v_knee_rebound")
ROAD_OPTIONS = [
    {"label": "thesis script (Tamboli, Appendix B)", "value": "thesis-script"},
    {"label": "highway (Tamboli, Table 4-1)", "value": "highway"},
    {"label": "city (Tamboli, Table 4-1)", "value": "city"},
] + [{"label": f"ISO 8608 class {c}", "value": f"iso8608-{c}"} for c in "ABCDEFGH"]
ROAD_VALUES = frozenset(o["value"] for o in ROAD_OPTIONS)
#: roads given as temporal PSDs (Tamboli): the car's speed does not enter them
SPEED_FREE_ROADS = frozenset(("thesis-script", "highway", "city"))
#: the histogram source the "motion" equivalent linear reads: {"source": "lap" | "log",
#: "log_key": upload key or None, "pick": lap/segment picker value}
DEFAULT_EQ_LOG = {"source": "lap", "log_key": None, "pick": "all"}
#: a track road (ISO 8608 class A at the typed speed), the exact spectral R, g = 9.81 and the
#: equivalent linear damping from the car's own damper velocities
DEFAULT_OPTIONS = {"road": "iso8608-A", "road_speed_kmh": 150.0, "r_method": "spectral",
                   "g": 9.81, "v_rms_front_mm_s": 50.0, "v_rms_rear_mm_s": 50.0,
                   "eq_source": "motion", "eq_log": DEFAULT_EQ_LOG, "rear_targets": None}
#: the "Thesis (Appendix B)" preset: the B.3/B.4 script's road, its g = 9.18 and the thesis'
#: R method, with which Table 4-2 reproduces (NOTES.md)
THESIS_PRESET = {"road": "thesis-script", "g": 9.18, "r_method": "thesis"}
#: Table 4-2's linear optimum at the wheel [N·s/m], the direct mode's starting point
DIRECT_DEFAULT_C_WHEEL = {"front": 4250.0, "rear": 3000.0}


def number(value, name, lo=None, hi=None, integer=False):
    """``value`` as a float (int with ``integer``) within [lo, hi]; raises naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise DampvizError(f"{name} must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise DampvizError(f"{name} must be finite, got {value!r}")
    if integer and v != int(v):
        raise DampvizError(f"{name} must be an integer number of clicks, got {value!r}")
    if lo is not None and v < lo:
        raise DampvizError(f"{name} must be >= {lo:g}, got {value!r}")
    if hi is not None and v > hi:
        raise DampvizError(f"{name} must be <= {hi:g}, got {value!r}")
    return int(v) if integer else v


def _only_keys(d, allowed, what):
    if not isinstance(d, dict):
        raise DampvizError(f"{what} must be an object, got {type(d).__name__}")
    unknown = sorted(set(d) - allowed)
    if unknown:
        raise DampvizError(f"{what}: unknown field(s) {unknown}; the browser holds only "
                           f"{sorted(allowed)} (derived numbers are computed on the server)")
    missing = sorted(allowed - set(d))
    if missing:
        raise DampvizError(f"{what}: missing field(s) {missing}")


# ------------------------------------------------------------------------------------------------
# options
# ------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Options:
    """Validated analysis options of a session (road, R method, g, equivalent linear)."""

    road: str
    road_speed_kmh: float
    r_method: str
    g: float
    v_rms_mm_s: dict
    eq_source: str
    eq_log: dict
    rear_targets: tuple | None

    @property
    def speed_applies(self) -> bool:
        """True when the road is spatial (ISO 8608), so the typed speed enters it."""
        return self.road not in SPEED_FREE_ROADS

    def road_psd(self):
        """The core's road PSD of the road selector."""
        if self.road.startswith("iso8608-"):
            return dv.road_psd("iso8608", road_class=self.road[-1],
                               speed_m_s=self.road_speed_kmh / 3.6)
        return dv.road_psd(self.road)

    def road_title(self, units="si"):
        """Short road name; ISO roads with the speed in km/h as typed, or in mph (4 significant
        digits) when ``units`` is "imperial"."""
        if self.road.startswith("iso8608-"):
            if units == "imperial":
                return (f"ISO 8608 class {self.road[-1]} at "
                        f"{self.road_speed_kmh / KMH_PER_MPH:.4g} mph")
            return f"ISO 8608 class {self.road[-1]} at {self.road_speed_kmh:g} km/h"
        return self.road_psd().label.split(":")[0]

    def method_title(self, units="si"):
        return (f"method “{self.r_method}”, road {self.road_title(units)}, "
                f"g = {self.g:g} m/s²")

    def histogram_targets(self):
        """``targets`` of dv.damper_histogram: section 6.3 at the front, the typed ones (or no
        rule) at the rear."""
        rt = self.rear_targets
        rear = None if rt is None else dv.HistogramTargets(
            ls_bump_pct=rt[0], ls_rebound_pct=rt[1],
            source=f"user targets for the rear ({rt[0]:g} % LS bump, {rt[1]:g} % LS rebound)")
        return {"front": dv.HistogramTargets(), "rear": rear}


def options_of(d) -> Options:
    """Validate the options store (its size first: :data:`schema.OPTIONS_BOUND`); raises
    DampvizError naming the bad field."""
    schema.bounded(d, "options", schema.OPTIONS_BOUND)
    _only_keys(d, OPTION_KEYS, "options")
    if d["road"] not in ROAD_VALUES:
        raise DampvizError(f"unknown road PSD {d['road']!r}")
    if d["r_method"] not in ("thesis", "spectral"):
        raise DampvizError(f"R method must be 'thesis' or 'spectral', got {d['r_method']!r}")
    if d["g"] not in (9.81, 9.18):
        raise DampvizError(f"g must be 9.81 or 9.18 m/s^2 (the thesis script's value), "
                           f"got {d['g']!r}")
    if d["eq_source"] not in EQ_SOURCES:
        raise DampvizError(f"equivalent linear source must be one of {', '.join(EQ_SOURCES)}, "
                           f"got {d['eq_source']!r}")
    eq_log = eq_log_of(d["eq_log"])
    rt = d["rear_targets"]
    if rt is not None:
        if not isinstance(rt, (list, tuple)) or len(rt) != 2:
            raise DampvizError(f"rear targets must be [LS bump %, LS rebound %] or null, got {rt!r}")
        rt = tuple(number(v, n, 0.0, 100.0) for n, v in
                   zip(("rear LS bump target [%]", "rear LS rebound target [%]"), rt))
    return Options(road=d["road"],
                   road_speed_kmh=number(d["road_speed_kmh"], "road speed [km/h]", 1.0, 400.0),
                   r_method=d["r_method"], g=float(d["g"]),
                   v_rms_mm_s={axle: number(d[f"v_rms_{axle}_mm_s"],
                                            f"{axle} RMS damper velocity [mm/s at the damper]",
                                            1.0, 1000.0) for axle in dv.AXLES},
                   eq_source=d["eq_source"], eq_log=eq_log, rear_targets=rt)


def eq_log_of(d) -> dict:
    """Validate the options' ``eq_log`` (which histogram source the "motion" source reads)."""
    _only_keys(d, frozenset(DEFAULT_EQ_LOG), "options eq_log")
    if d["source"] not in ("lap", "log"):
        raise DampvizError(f"eq_log source must be 'lap' or 'log', got {d['source']!r}")
    key = d["log_key"]
    if key is not None and not isinstance(key, str):
        raise DampvizError(f"eq_log log_key must be an upload key or null, got {_short(key)}")
    schema.text(key, "eq_log log_key", schema.MAX_LOG_KEY_CHARS, allow_none=True)
    pick = d["pick"]
    if pick is not None and not isinstance(pick, str):
        raise DampvizError(f"eq_log pick must be a lap/segment choice or null, got "
                           f"{_short(pick)}")
    schema.text(pick, "eq_log pick", schema.MAX_PICK_CHARS, allow_none=True)
    return {"source": d["source"], "log_key": key, "pick": pick or "all"}


def thesis_preset(d) -> dict:
    """The options ``d`` with the "Thesis (Appendix B)" preset applied (road, g, R method)."""
    return dict(d, **THESIS_PRESET)


# ------------------------------------------------------------------------------------------------
# the session <-> Setup
# ------------------------------------------------------------------------------------------------
def _models_of(s):
    keys = s.get("model_keys")
    if not isinstance(keys, dict) or set(keys) != set(dv.AXLES):
        raise DampvizError(f"session: model_keys must name a model for front and rear, got "
                           f"{_short(keys)}")
    for axle in dv.AXLES:
        schema.text(keys[axle], f"session: model_keys.{axle}", schema.MAX_KEY_CHARS)
    return {axle: files.load_model(keys[axle]) for axle in dv.AXLES}


def setups_of(s) -> dict:
    """{"clicks": Setup, "direct": Setup} of a session, validated by the core (its size first:
    :data:`schema.SESSION_BOUND`)."""
    schema.bounded(s, "session", schema.SESSION_BOUND)
    _only_keys(s, SESSION_KEYS, "session")
    schema.text(s["vehicle_key"], "session: vehicle_key", schema.MAX_KEY_CHARS, allow_none=True)
    if s["mode"] not in ("clicks", "direct"):
        raise DampvizError(f"mode must be 'clicks' or 'direct', got {s['mode']!r}")
    if s["direct_at"] not in ("damper", "wheel"):
        raise DampvizError(f"direct values must be 'at the damper' or 'at the wheel', got "
                           f"{s['direct_at']!r}")
    if not isinstance(s["per_corner"], bool):
        raise DampvizError(f"per_corner must be true or false, got {s['per_corner']!r}")
    models = _models_of(s)
    clicks = dv.Setup.from_dict(s["clicks"], models=[models["front"], models["rear"]])
    direct = dv.Setup.from_dict(s["direct"])
    if clicks.mode != "clicks" or direct.mode != "direct":
        raise DampvizError("session: 'clicks' must hold a click setup and 'direct' a direct one")
    if clicks.vehicle != direct.vehicle:
        raise DampvizError("session: the click and direct setups must share the vehicle")
    return {"clicks": clicks, "direct": direct}


def setup_of(s):
    """The live :class:`dampviz.Setup` of a session (validated by the core)."""
    return setups_of(s)[s["mode"]]


def session_of(clicks, direct, model_keys, vehicle_key, mode="clicks", per_corner=False,
               direct_at="wheel") -> dict:
    """The session dict of two setups (click and direct) and the selector keys."""
    return {"mode": mode, "clicks": clicks.to_dict(include_models=False),
            "direct": direct.to_dict(include_models=False), "model_keys": dict(model_keys),
            "vehicle_key": vehicle_key, "per_corner": bool(per_corner), "direct_at": direct_at}


def default_direct(car):
    """Direct-mode start: Table 4-2's linear optimum at the wheel, Table 6-2's knees at the
    damper."""
    dampers = {}
    for axle in dv.AXLES:
        c = dv.c_damper_from_wheel(DIRECT_DEFAULT_C_WHEEL[axle], car.mr(axle))
        kb, kr = TABLE_6_2_KNEES_M_S[axle]
        dampers[axle] = dv.Damper(c, c, c, c, kb, kr)
    return dv.Setup.direct(car, front=dampers["front"], rear=dampers["rear"])


def default_session(vehicle_key=files.DEFAULT_VEHICLE_KEY) -> dict:
    """A fresh session: the default vehicle, the default models at their default clicks."""
    car = files.load_vehicle(vehicle_key)
    keys = {axle: files.default_model_key(axle) for axle in dv.AXLES}
    clicks = dv.Setup.from_clicks(car, files.load_model(keys["front"]),
                                  files.load_model(keys["rear"]))
    return session_of(clicks, default_direct(car), keys, vehicle_key)


def with_setups(s, clicks=None, direct=None, **changes) -> dict:
    """A copy of the session with new setups and/or fields."""
    new = copy.deepcopy(s)
    if clicks is not None:
        new["clicks"] = clicks.to_dict(include_models=False)
    if direct is not None:
        new["direct"] = direct.to_dict(include_models=False)
    new.update(changes)
    return new


def clicks_of(s) -> dict:
    """corner -> adjuster -> click of the session's click setup (plain ints)."""
    return {k: dict(s["clicks"]["corners"][k]["clicks"]) for k in dv.CORNERS}


def ranges_of(s) -> dict:
    """axle -> adjuster -> [lo, hi] click range of the session's models."""
    models = _models_of(s)
    return {axle: {a: [int(v) for v in models[axle].ranges[a]] for a in dv.ADJUSTERS}
            for axle in dv.AXLES}


def direct_display(s) -> dict:
    """axle -> param -> value shown in the direct inputs: coefficients [N·s/m] and knees [mm/s],
    at the damper or at the wheel as the session says (eqs. 1.5, 1.6 via Damper.at_wheel)."""
    setup = setups_of(s)["direct"]
    out = {}
    for axle, corner in (("front", "FL"), ("rear", "RL")):
        c = setup.corner(corner)
        d = c.damper_at_wheel if s["direct_at"] == "wheel" else c.damper_at_damper
        out[axle] = {p: round(v * (1000.0 if p.startswith("v_") else 1.0), 3)
                     for p, v in zip(DAMPER_PARAMS, d.params())}
    return out


def label_of(s) -> str:
    """Short text of a session's setup for the baseline label."""
    if s["mode"] == "direct":
        return "direct mode"
    c = clicks_of(s)
    return ("front " + "/".join(str(c["FL"][a]) for a in dv.ADJUSTERS) +
            ", rear " + "/".join(str(c["RL"][a]) for a in dv.ADJUSTERS))


def fingerprint(*parts) -> str:
    """Canonical JSON of plain parts (the memo key of what a result depends on)."""
    return json.dumps(parts, sort_keys=True, separators=(",", ":"), default=repr)


# ------------------------------------------------------------------------------------------------
# changes: each one a core Setup operation
# ------------------------------------------------------------------------------------------------
def set_mode(s, mode):
    if mode not in ("clicks", "direct"):
        raise DampvizError(f"mode must be 'clicks' or 'direct', got {mode!r}")
    return with_setups(s, mode=mode)


def slider_move(s, slider, value, last=None):
    """A click slider moved: (the session with ``value`` on its axle's corners or its corner,
    the move ``{"target", "adjuster", "step"}``), or (None, None) where the session already
    shows ``value`` there (a slider the server wrote; an axle slider shows its axle's first
    corner). The move carries ``"back": True`` when it undoes ``last`` (the move before) on
    the same slider. The answer callback moves the session so (:func:`sliders_move`) and hands
    it to the browser's stores through the relay.

    Parameters
    ----------
    s : dict
        The session before the move.
    slider : dict
        The slider's id: ``{"type": "click", "axle" | "corner", "adjuster"}``.
    value : int
        The click the slider shows now [clicks from closed].
    last : dict or None
        The move before (the last-move store).
    """
    if not isinstance(slider, dict) or not isinstance(s, dict):
        raise DampvizError("slider move: a click slider's id and the session are needed")
    adj = slider.get("adjuster")
    if "axle" in slider:
        corners = [k for k, a in dv.AXLE_OF.items() if a == slider["axle"]]
    else:
        corners = [slider.get("corner")] if slider.get("corner") in dv.CORNERS else []
    if not corners or adj not in dv.ADJUSTERS:
        raise DampvizError(f"slider move: not a click slider: {_short(slider)}")
    if not isinstance(value, int) or isinstance(value, bool):
        raise DampvizError(f"slider move: {adj} must be a whole number of clicks, got "
                           f"{_short(value)}")
    try:
        shown = [s["clicks"]["corners"][k]["clicks"][adj] for k in corners]
    except (KeyError, TypeError):
        raise DampvizError("slider move: the session has no clicks for that slider") from None
    if not all(isinstance(v, int) for v in shown):
        raise DampvizError(f"slider move: the session's {adj} clicks are not whole numbers")
    if shown[0] == value:                   # an axle slider shows its axle's first corner
        return None, None
    target = slider.get("axle") or slider["corner"]
    move = {"target": target, "adjuster": adj, "step": 1 if value > shown[0] else -1}
    if isinstance(last, dict) and last.get("target") == target and \
            last.get("adjuster") == adj and last.get("step") == -move["step"]:
        move["back"] = True
    new = copy.deepcopy(s)
    for k in corners:
        new["clicks"]["corners"][k]["clicks"][adj] = value
    return new, move


def shown_sliders(*groups):
    """Every click slider's (id, value) from a callback context's lists of the slider patterns
    (``inputs_list`` or ``states_list`` entries: lists of ``{"id", "value"}``), as
    :func:`sliders_move` and :func:`sync_sliders` read them."""
    return [(x["id"], x.get("value")) for group in groups
            for x in (group if isinstance(group, list) else [group]) if isinstance(x, dict)]


def sliders_move(s, slider, value, sliders, last=None):
    """A click slider moved, with every click slider as the browser shows them:
    :func:`slider_move` for ``slider``, then :func:`sync_sliders` for the others. A request
    the browser superseded by a newer one (the renderer keeps only the newest of a callback)
    never reached the session, so the newer one carries its move in its slider's value.
    Returns (session, move) of ``slider``, or (None, None) where the session shows ``value``
    there.

    Parameters
    ----------
    s : dict
        The session before the move.
    slider : dict
        The id of the slider that moved.
    value : int
        The click it shows now [clicks from closed].
    sliders : list of (dict, int)
        Every click slider's (id, value) as the request carries them.
    last : dict or None
        The move before (the last-move store).

    Examples
    --------
    >>> s = default_session()
    >>> fl = s["clicks"]["corners"]["FL"]["clicks"]
    >>> front = {"type": "click", "axle": "front", "adjuster": "ls_bump"}
    >>> rear = {"type": "click", "axle": "rear", "adjuster": "ls_bump"}
    >>> rl = s["clicks"]["corners"]["RL"]["clicks"]["ls_bump"]
    >>> new, move = sliders_move(s, front, fl["ls_bump"] + 1,
    ...                          [(front, fl["ls_bump"] + 1), (rear, rl + 1)])
    >>> new["clicks"]["corners"]["RR"]["clicks"]["ls_bump"] - rl, move["step"]
    (1, 1)
    """
    new, move = slider_move(s, slider, value, last)
    if new is None:
        return None, None
    return (sync_sliders(new, sliders) or new), move


def sync_sliders(s, sliders):
    """The session with the clicks the shown click sliders hold, or None where it holds them
    already. Only the sliders the engineer sees count: the axle sliders, or the corner
    sliders while per corner is on (the hidden axle sliders keep what they showed), and none
    in direct mode. An axle slider shows its axle's first corner, so the axle's other corner
    keeps a click of its own until that slider moves.

    Parameters
    ----------
    s : dict
        The session.
    sliders : list of (dict, int)
        Every click slider's (id, value) [clicks from closed], as a request carries them.

    Examples
    --------
    >>> s = default_session()
    >>> rear = {"type": "click", "axle": "rear", "adjuster": "hs_bump"}
    >>> rl = s["clicks"]["corners"]["RL"]["clicks"]["hs_bump"]
    >>> sync_sliders(s, [(rear, rl)]) is None
    True
    >>> sync_sliders(s, [(rear, rl - 1)])["clicks"]["corners"]["RR"]["clicks"]["hs_bump"] - rl
    -1
    """
    if not isinstance(s, dict) or s.get("mode") != "clicks":
        return None
    kind = "corner" if s.get("per_corner") else "axle"
    new = None
    for slider, value in sliders:
        if isinstance(slider, dict) and kind in slider and value is not None:
            again, _ = slider_move(new or s, slider, value)
            if again is not None:
                new = again
    return new


def set_per_corner(s, on):
    return with_setups(s, per_corner=bool(on))


def set_direct_at(s, at):
    """Show the direct values at the damper or at the wheel (the setup itself is unchanged)."""
    if at not in ("damper", "wheel"):
        raise DampvizError(f"direct values must be 'at the damper' or 'at the wheel', got {at!r}")
    return with_setups(s, direct_at=at)


def set_direct_value(s, axle, param, shown):
    """One direct-mode input changed: ``shown`` in the input's units (N·s/m, knees mm/s), at the
    damper or at the wheel as the session shows them."""
    if axle not in dv.AXLES or param not in DAMPER_PARAMS:
        raise DampvizError(f"unknown direct-mode input {axle!r} {param!r}")
    v = number(shown, f"direct {axle} {param}", 1e-6, 1e7)
    setup = setups_of(s)["direct"]
    c = setup.corner(dv.AXLE_CORNERS[axle][0])
    at = s["direct_at"]
    d = c.damper_at_wheel if at == "wheel" else c.damper_at_damper
    params = dict(zip(DAMPER_PARAMS, d.params()))
    params[param] = v / 1000.0 if param.startswith("v_") else v
    return with_setups(s, direct=setup.with_damper(axle, dv.Damper(**params), at=at))


def reset(s):
    """The "Reset" button: the models' default clicks, or the direct-mode defaults."""
    setups = setups_of(s)
    if s["mode"] == "clicks":
        return with_setups(s, clicks=setups["clicks"].reset())
    return with_setups(s, direct=default_direct(setups["direct"].vehicle))


def set_model(s, axle, key):
    """Another damper model on an axle, at its default clicks."""
    if axle not in dv.AXLES:
        raise DampvizError(f"axle must be 'front' or 'rear', got {axle!r}")
    clicks = setups_of(s)["clicks"].with_model(axle, files.load_model(key))
    return with_setups(s, clicks=clicks, model_keys=dict(s["model_keys"], **{axle: key}))


def set_vehicle(s, car, vehicle_key=None):
    """Both setups on another vehicle (same clicks, same dampers at the damper)."""
    setups = setups_of(s)
    changes = {} if vehicle_key is None else {"vehicle_key": vehicle_key}
    return with_setups(s, clicks=setups["clicks"].with_vehicle(car),
                       direct=setups["direct"].with_vehicle(car), **changes)


def set_vehicle_field(s, field, value_si):
    """One vehicle field changed [SI]; the core validates it and names the field."""
    car = setup_of(s).vehicle.replace(**{field: number(value_si, field)})
    return set_vehicle(s, car)


def imported(s, setup, model_keys, vehicle_key):
    """The session that shows an imported Setup: its vehicle, models and clicks (or dampers)."""
    setups = setups_of(s)
    car = setup.vehicle
    if setup.mode == "direct":
        return with_setups(s, clicks=setups["clicks"].with_vehicle(car), direct=setup,
                           mode="direct", direct_at="damper", vehicle_key=vehicle_key)
    return with_setups(s, clicks=setup, direct=setups["direct"].with_vehicle(car), mode="clicks",
                       model_keys=dict(model_keys), vehicle_key=vehicle_key,
                       per_corner=not setup.linked)


# ------------------------------------------------------------------------------------------------
# the tab's saved state (sessionStorage) and session files
# ------------------------------------------------------------------------------------------------
#: what a saved session holds (the browser's persisted store and a session file)
#: the baseline slots, in the order they are drawn and listed
SLOTS = ("A", "B", "C")
STATE_FORMAT = "dampviz-session"
STATE_VERSION = 1
STATE_KEYS = frozenset(("format", "version", "session", "options", "baseline", "baseline_label",
                        "baselines", "notes", "log", "log_compare", "uploaded", "view"))
FILE_KEYS = STATE_KEYS | {"uploads", "saved_utc"}
#: longest notes text kept [characters]
MAX_NOTES = 4000


def _plain_view_value(k, v):
    if v is None or isinstance(v, (str, bool, int, float)):
        return v
    if isinstance(v, list) and all(isinstance(x, str) for x in v):
        return v
    raise DampvizError(f"saved view option {k!r}: expected a plain value, got {type(v).__name__}")


def check_state(d, view_keys, what="saved session") -> dict:
    """The saved state ``d`` with its plain fields checked (format, version, types, the view
    options named in ``view_keys``); the setups, options and uploads are validated by
    :func:`restore_plan`. Raises DampvizError naming the field."""
    if not isinstance(d, dict):
        raise DampvizError(f"{what}: expected a JSON object, got {type(d).__name__}")
    if len(d) > len(FILE_KEYS):
        raise DampvizError(f"{what}: {len(d)} fields; a session has at most {len(FILE_KEYS)}")
    for field in STATE_KEYS & set(d):               # the size of each field before its content
        schema.bounded(d[field], f"{what}: {field!r}", schema.STATE_BOUND)
    if d.get("format") != STATE_FORMAT:
        raise DampvizError(f"{what}: not a dampviz session (format {d.get('format')!r}, "
                           f"expected {STATE_FORMAT!r})")
    if d.get("version") != STATE_VERSION:
        raise DampvizError(f"{what}: session version {d.get('version')!r} is not supported "
                           f"(expected {STATE_VERSION})")
    unknown = sorted(set(d) - FILE_KEYS)
    if unknown:
        raise DampvizError(f"{what}: unknown field(s) {unknown}")
    if not isinstance(d.get("session"), dict):
        raise DampvizError(f"{what}: 'session' must be an object (the setups)")
    notes = d.get("notes") or ""
    if not isinstance(notes, str) or len(notes) > MAX_NOTES:
        raise DampvizError(f"{what}: notes must be text of at most {MAX_NOTES} characters")
    log, kept = (_check_log(d.get(k), k, what) for k in ("log", "log_compare"))
    up = uploaded_of(d.get("uploaded"), f"{what}: 'uploaded'")
    view = d.get("view") or {}
    if not isinstance(view, dict):
        raise DampvizError(f"{what}: 'view' must be an object")
    view = {k: _plain_view_value(k, v) for k, v in view.items() if k in view_keys}
    label = d.get("baseline_label")
    return {"session": d["session"], "options": d.get("options"), "baseline": d.get("baseline"),
            "baseline_label": label if isinstance(label, str) else None,
            "baselines": _check_pins(d.get("baselines"), d.get("baseline"), label, what),
            "notes": notes,
            "log": log, "log_compare": kept,
            "uploaded": up, "view": view}


#: the upload kind of each list of ``uploaded`` (the vehicles and models a session lists)
_UPLOADED_KINDS = {"vehicles": "vehicle", "models": "model"}


def uploaded_of(up, what="uploaded files") -> dict:
    """The session's list of uploaded vehicles and damper models (``store-models``),
    ``{"vehicles": {key: label}, "models": {key: label}}``, checked: at most
    :data:`schema.MAX_UPLOADS_PER_KIND` of each, every key an upload key of its kind, every
    label text of at most :data:`schema.MAX_LABEL_CHARS` characters. Returns a fresh copy."""
    up = {} if up is None else up
    if not isinstance(up, dict) or set(up) - set(_UPLOADED_KINDS):
        raise DampvizError(f"{what} must be {{vehicles: {{key: label}}, models: {{key: label}}}}")
    out = {}
    for field, kind in _UPLOADED_KINDS.items():
        items = up.get(field) or {}
        if not isinstance(items, dict):
            raise DampvizError(f"{what}: {field} must be an object key -> label")
        if len(items) > schema.MAX_UPLOADS_PER_KIND:
            raise DampvizError(f"{what}: {len(items)} uploaded {field}; a session keeps at most "
                               f"{schema.MAX_UPLOADS_PER_KIND} entries of each (start a new "
                               f"session for more)")
        for key, label in items.items():
            try:
                ok = cache.check_key(key)[0] == kind
            except DampvizError:
                ok = False
            if not ok or not isinstance(label, str):
                raise DampvizError(f"{what} must be {{vehicles: {{key: label}}, models: {{key: "
                                   f"label}}}} with {kind} upload keys and text labels, got "
                                   f"{field} {_short(key, 30)}: {_short(label, 30)}")
            schema.text(label, f"{what}: the label of {key[:20]}…", schema.MAX_LABEL_CHARS)
        out[field] = dict(items)
    return out


def keep_recent(up) -> dict:
    """``up`` (checked by :func:`uploaded_of`) with at most :data:`schema.MAX_UPLOADS_PER_KIND`
    entries of each kind: the newest (the last added) are kept."""
    n = schema.MAX_UPLOADS_PER_KIND
    return {field: dict(list(items.items())[-n:]) for field, items in up.items()}


def _check_log(log, field, what):
    """A saved log reference (the log shown, or the one kept for comparison): None or
    {"key": "upload:<sha256>…", "filename"}."""
    if log is None:
        return None
    if not (isinstance(log, dict) and isinstance(log.get("key"), str)
            and log["key"].startswith("upload:")
            and len(log["key"]) <= schema.MAX_LOG_KEY_CHARS):
        raise DampvizError(f"{what}: {field!r} must be null or {{key: 'upload:<sha256>', "
                           f"filename}}, got {_short(log)}")
    return {"key": log["key"], "filename": str(log.get("filename") or "log")[:200]}


def _check_pins(pins, baseline, label, what) -> dict:
    """The baseline slots of a saved state: {"A"|"B"|"C": {"session", "label"} | None}. A state
    saved before the slots existed (one "baseline") gives it as slot A."""
    if pins is None:
        pins = {"A": {"session": baseline, "label": label if isinstance(label, str) else
                      "baseline restored"}} if isinstance(baseline, dict) else {}
    if not isinstance(pins, dict) or set(pins) - set(SLOTS):
        raise DampvizError(f"{what}: 'baselines' must be an object with slots {list(SLOTS)}")
    out = {}
    for slot in SLOTS:
        p = pins.get(slot)
        if p is not None and not (isinstance(p, dict) and isinstance(p.get("session"), dict)
                                  and isinstance(p.get("label", ""), str)):
            raise DampvizError(f"{what}: baseline {slot} must be null or {{session, label}}")
        out[slot] = None if p is None else {"session": p["session"],
                                            "label": p.get("label", "")[:200]}
    return out


def upload_keys(state) -> dict:
    """key -> file name (or label) of every upload a checked state refers to."""
    out = {}
    for field in ("log", "log_compare"):
        if state.get(field):
            out[state[field]["key"]] = state[field]["filename"]
    for kind in ("vehicles", "models"):
        out.update(state["uploaded"][kind])
    return out


def content_key(key):
    """The upload a key reads: a log read with a channel mapping is
    ``<content key>#map=<mapping JSON>``; the mapping is validated by the core when read."""
    return key.split("#", 1)[0] if isinstance(key, str) else key


def _cached(key):
    return cache.has(content_key(key))


#: most uploads a session file carries (the log, the kept log, the vehicles and models)
MAX_FILE_UPLOADS = 2 + 2 * schema.MAX_UPLOADS_PER_KIND


def put_uploads(uploads, what="session file", wanted=None, added=None) -> None:
    """Put the uploads a session file carries by content back into the server cache; each key
    must be the hash of its content (``<kind>:<sha256>``). Every entry is checked before the
    first is stored; with ``wanted`` (the keys the state refers to) only those are stored, and
    ``added`` (a list) receives the keys that were new to the cache (removed again by the
    caller if the restore is refused)."""
    if not isinstance(uploads, dict):
        raise DampvizError(f"{what}: 'uploads' must be an object key -> {{filename, base64}}")
    if len(uploads) > MAX_FILE_UPLOADS:
        raise DampvizError(f"{what}: {len(uploads)} uploads; a session file carries at most "
                           f"{MAX_FILE_UPLOADS}")
    checked = []
    for key, item in uploads.items():
        if not isinstance(item, dict) or not isinstance(key, str) or ":" not in key \
                or len(key) > schema.MAX_LOG_KEY_CHARS:
            raise DampvizError(f"{what}: upload {_short(key, 40)} must be {{filename, base64}} "
                               f"or {{filename, missing: true}}")
        if item.get("missing"):
            continue
        name = display_name(item.get("filename"), "upload")
        data = item.get("base64") or ""
        if not isinstance(data, str) or len(data) * 3 // 4 > cache.MAX_UPLOAD_BYTES + 3:
            raise DampvizError(f"{what}: upload {name!r} is not base64 text within the upload "
                               f"limit")
        try:
            raw = base64.b64decode(data, validate=True)
        except (binascii.Error, ValueError, TypeError):
            raise DampvizError(f"{what}: upload {name!r} is not valid base64") from None
        if len(raw) > cache.MAX_UPLOAD_BYTES:
            raise DampvizError(f"{what}: upload {name!r} is larger than the upload limit")
        kind = key.split(":", 1)[0]
        if kind not in cache.KINDS or \
                f"{kind}:{cache.content_digest(raw)}" != content_key(key):
            raise DampvizError(f"{what}: upload {name!r}: its content does not match its key "
                               f"{key[:24]}…")
        checked.append((kind, raw, key))
    for kind, raw, key in checked:
        if wanted is not None and key not in wanted:
            continue                                    # carried but not used: not stored
        new = not cache.has(content_key(key))
        cache.put_bytes(kind, raw)
        if new and added is not None:
            added.append(content_key(key))


def restore_plan(state, fallback) -> dict:
    """What the dashboard shows of a checked saved ``state`` (:func:`check_state`), validated
    through the core: the session (or ``fallback`` where its files are gone), options, baseline,
    uploads still in the server cache, the log and the notes; ``"missing"`` lists one sentence
    per upload the server no longer has, asking for the file again."""
    missing = {k: n for k, n in upload_keys(state).items() if not _cached(k)}
    notes = [f"“{n}” is no longer on the server: upload it again" for n in missing.values()]
    uploaded = {kind: {k: v for k, v in state["uploaded"][kind].items() if k not in missing}
                for kind in ("vehicles", "models")}

    def gone(s):
        return isinstance(s, dict) and (s.get("vehicle_key") in missing or any(
            k in missing for k in (s.get("model_keys") or {}).values()))
    session = state["session"]
    if gone(session):
        session = fallback
        notes.append("the setup used a file the server no longer has: the default setup is shown")
    setups_of(session)
    baselines = {}
    for slot, pin in state["baselines"].items():
        if pin is not None and gone(pin["session"]):
            pin = None
            notes.append(f"baseline {slot} used a file the server no longer has: it was cleared")
        if pin is not None:
            setups_of(pin["session"])
        baselines[slot] = pin
    baseline = state["baseline"]
    if gone(baseline):
        baseline = None
    if baseline is not None:
        setups_of(baseline)
    opts = state["options"] if isinstance(state["options"], dict) else {}
    opts = {**DEFAULT_OPTIONS, **{k: v for k, v in opts.items() if k in OPTION_KEYS}}
    options_of(opts)
    log, kept = (state.get(f) if state.get(f) and state[f]["key"] not in missing else None
                 for f in ("log", "log_compare"))
    return {"session": session, "baseline": baseline, "baselines": baselines,
            "baseline_label": state["baseline_label"] if baseline is not None else None,
            "options": opts, "uploaded": uploaded, "log": log, "log_compare": kept,
            "notes": state["notes"],
            "view": state["view"], "missing": notes}


def session_file(state, view_keys, saved_utc) -> dict:
    """A session file (JSON-ready): the saved state and every upload it refers to, by content,
    or named as missing where the server no longer has it."""
    st = check_state(state, view_keys)
    uploads = {}
    for key, name in upload_keys(st).items():
        try:
            raw, filename = cache.get_bytes(content_key(key))
            uploads[key] = {"filename": filename,
                            "base64": base64.b64encode(raw).decode("ascii")}
        except DampvizError:
            uploads[key] = {"filename": name, "missing": True}
    return {"format": STATE_FORMAT, "version": STATE_VERSION, "saved_utc": saved_utc,
            **{k: v for k, v in st.items()}, "uploads": uploads}


def read_session_file(raw, filename, view_keys, added=None) -> dict:
    """Parse and check a session file's bytes (its size first: at most
    :data:`schema.MAX_SESSION_FILE_STRINGS` strings, then :data:`schema.STATE_BOUND` per
    field); the uploads the state refers to go back into the server cache (``added``, a list,
    receives the keys that were new). Returns the checked state (for :func:`restore_plan`)."""
    name = display_name(filename, "session.json")
    if schema.count_strings(raw) > schema.MAX_SESSION_FILE_STRINGS:
        raise DampvizError(f"{name}: holds more than {schema.MAX_SESSION_FILE_STRINGS} entries; "
                           f"a session file holds a few hundred (this one was not written by "
                           f"dampviz, or was altered)")
    try:
        d = json.loads(decode_text(raw, name))
    except json.JSONDecodeError as err:
        raise DampvizError(f"{name}: not a dampviz session file (JSON: {err})") from None
    except RecursionError:
        raise DampvizError(f"{name}: not a dampviz session file (nested far too deeply)") \
            from None
    state = check_state(d, view_keys, what=name)
    put_uploads(d.get("uploads") or {}, what=name, wanted=set(upload_keys(state)), added=added)
    return state
