"""Per-user dashboard state: the JSON held in ``dcc.Store``, its validation, and its conversion to
the numeric core's objects (Vehicle, DamperModel, Setup, road PSD).

The browser holds this state; the server holds none. Every function here is pure given its
arguments (model files are memoised by content, which is not user state).
"""

from __future__ import annotations

import copy
import functools
import math
from pathlib import Path

import numpy as np

import dampviz as dv
from dampviz.errors import DampvizError

from . import cache, ids

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "data"
DEFAULT_VEHICLE_KEY = "file:v8_supercar.json"
DAMPER_PARAMS = ("c_ls_bump", "c_hs_bump", "c_ls_rebound", "c_hs_rebound",
                 "v_knee_bump", "v_knee_rebound")

ROAD_OPTIONS = [
    {"label": "thesis script (Tamboli, Appendix B)", "value": "thesis-script"},
    {"label": "highway (Tamboli, Table 4-1)", "value": "highway"},
    {"label": "city (Tamboli, Table 4-1)", "value": "city"},
] + [{"label": f"ISO 8608 class {c}", "value": f"iso8608-{c}"} for c in "ABCDEFGH"]
ROAD_VALUES = {o["value"] for o in ROAD_OPTIONS}

FRF_DOF_LABELS = {
    "front_unsprung": "front unsprung",
    "rear_unsprung": "rear unsprung",
    "heave": "heave",
    "pitch": "pitch",
    "qc_front_sprung": "¼-car front sprung",
    "qc_front_unsprung": "¼-car front unsprung",
    "qc_rear_sprung": "¼-car rear sprung",
    "qc_rear_unsprung": "¼-car rear unsprung",
}

# (field, label, display unit, display = SI * scale)
VEHICLE_PANEL_FIELDS = [
    ("k_wheel_front_n_m", "wheel rate front", "N/mm", 1e-3),
    ("k_wheel_rear_n_m", "wheel rate rear", "N/mm", 1e-3),
    ("k_arb_front_n_m", "anti-roll bar front", "N/mm", 1e-3),
    ("k_arb_rear_n_m", "anti-roll bar rear", "N/mm", 1e-3),
    ("k_tyre_front_n_m", "tyre rate front", "N/mm", 1e-3),
    ("k_tyre_rear_n_m", "tyre rate rear", "N/mm", 1e-3),
    ("m_total_kg", "total mass", "kg", 1.0),
    ("m_half_kg", "half-car sprung mass", "kg", 1.0),
    ("m_u_front_kg", "unsprung mass front corner", "kg", 1.0),
    ("m_u_rear_kg", "unsprung mass rear corner", "kg", 1.0),
    ("weight_dist_front", "front weight share", "-", 1.0),
    ("mr_front", "motion ratio front", "-", 1.0),
    ("mr_rear", "motion ratio rear", "-", 1.0),
    ("h_cog_m", "CoG height", "mm", 1e3),
    ("h_rc_m", "roll-centre height", "mm", 1e3),
]
VEHICLE_PANEL_SCALE = {f: s for f, _, _, s in VEHICLE_PANEL_FIELDS}

# ------------------------------------------------------------------------------------------------
# which parts of the numeric core are installed
# ------------------------------------------------------------------------------------------------
_CORE_PARTS = {
    "foundation": ("half_car_frf", "quarter_car_frf", "half_car_modes", "road_psd",
                   "evaluation_criterion", "roll_damper_velocity"),
    "dampers": ("Damper", "DamperModel", "Setup"),
    "rig": ("seven_post_cpl",),
    "logs": ("read_log", "damper_histogram"),
    "lap": ("simulate_lap", "Track"),
}
_CORE_ISSUE = {"foundation": "issue 2", "dampers": "issue 3", "rig": "issue 4",
               "logs": "issue 5", "lap": "issue 5 (simulated lap)"}


def core_status() -> dict:
    """Which core parts are importable: {"foundation": bool, "dampers": ..., ...}."""
    return {part: all(hasattr(dv, n) for n in names) for part, names in _CORE_PARTS.items()}


def core_missing_text(part: str) -> str:
    names = ", ".join(f"dampviz.{n}" for n in _CORE_PARTS[part] if not hasattr(dv, n))
    return f"Not available yet: this view needs {names} ({_CORE_ISSUE[part]}), not installed."


def core_status_text() -> str:
    st = core_status()
    return "core: " + " · ".join(f"{k} {'✓' if v else '✗ (not installed)'}" for k, v in st.items())


def max_upload_bytes() -> int:
    return cache.MAX_UPLOAD_BYTES


# ------------------------------------------------------------------------------------------------
# files and models
# ------------------------------------------------------------------------------------------------
def _data_files(folder, pattern):
    d = DATA / folder
    return sorted(d.glob(pattern)) if d.is_dir() else []


def model_files():
    return _data_files("dampers", "*.csv")


def vehicle_files():
    return _data_files("vehicles", "*.json")


def file_options(uploaded: dict | None = None) -> dict:
    """Dropdown options of the vehicle and damper-model selectors (shipped files plus uploads)."""
    uploaded = uploaded or {}
    vehicles = []
    for p in vehicle_files():
        vehicles.append({"label": p.stem, "value": f"file:{p.name}"})
    models = [{"label": p.stem, "value": f"file:{p.name}"} for p in model_files()]
    for key, label in uploaded.get("vehicles", {}).items():
        vehicles.append({"label": label if "(from sheet" in label else f"{label} (uploaded)",
                         "value": key})
    for key, label in uploaded.get("models", {}).items():
        models.append({"label": f"{label} (uploaded)", "value": key})
    return {"vehicles": vehicles, "models": models}


def _path_of(key: str, folder: str) -> Path:
    if not isinstance(key, str):
        raise DampvizError(f"file key must be a string, got {key!r}")
    if key.startswith("file:"):
        name = key[5:]
        path = DATA / folder / name
        if "/" in name or "\\" in name or name.startswith(".") or not path.is_file():
            raise DampvizError(f"unknown {folder} file {name!r}")
        return path
    if key.startswith("upload:") or key.startswith("model:") or key.startswith("vehicle:"):
        return cache.materialise(key)
    raise DampvizError(f"unknown {folder} key {key!r}")


@functools.lru_cache(maxsize=64)
def _load_vehicle_cached(key: str, mtime: float):
    return dv.Vehicle.from_json(_path_of(key, "vehicles"))


def load_vehicle(key: str):
    """Vehicle of a selector key (a shipped JSON or an uploaded one)."""
    path = _path_of(key, "vehicles")
    return _load_vehicle_cached(key, path.stat().st_mtime)


@functools.lru_cache(maxsize=64)
def _load_model_cached(key: str, mtime: float):
    return dv.DamperModel.from_csv(_path_of(key, "dampers"))


def load_model(key: str):
    """DamperModel of a selector key (a shipped CSV or an uploaded one, by content hash)."""
    if not core_status()["dampers"]:
        raise DampvizError(core_missing_text("dampers"))
    path = _path_of(key, "dampers")
    return _load_model_cached(key, path.stat().st_mtime)


def _default_model_key(axle: str):
    files = model_files()
    if not files:
        return None
    # prefer a coefficient-table model named for the axle over a dyno-sheet one
    for p in sorted(files, key=lambda q: ("dyno" in q.stem.lower(), q.name)):
        if axle in p.stem.lower():
            return f"file:{p.name}"
    return f"file:{files[0].name}"


def model_ranges(model) -> dict:
    return {adj: [int(model.ranges[adj][0]), int(model.ranges[adj][1])] for adj in ids.ADJUSTERS}


# ------------------------------------------------------------------------------------------------
# the state dict
# ------------------------------------------------------------------------------------------------
def default_direct(car) -> dict:
    """Direct-mode defaults: Table 4-2's linear optimum at the wheel (front 4250, rear 3000 N·s/m),
    knees from Table 6-2 (at the damper) shown at the wheel."""
    out = {"at": "wheel"}
    for axle, c, kb, kr in (("front", 4250.0, 0.100, 0.050), ("rear", 3000.0, 0.050, 0.100)):
        mr = car.mr(axle)
        out[axle] = {"c_ls_bump": c, "c_hs_bump": c, "c_ls_rebound": c, "c_hs_rebound": c,
                     "v_knee_bump": kb / mr, "v_knee_rebound": kr / mr}
    return out


def default_state(vehicle_key: str = DEFAULT_VEHICLE_KEY, models: dict | None = None,
                  vehicle_dict: dict | None = None) -> dict:
    """The state of a fresh session: the default vehicle, the models' default clicks."""
    car = dv.Vehicle.from_dict(vehicle_dict, "vehicle") if vehicle_dict else load_vehicle(vehicle_key)
    dampers_ok = core_status()["dampers"]
    models = dict(models or {})
    ranges, clicks = {}, {}
    for axle in ids.AXLES:
        key = models.get(axle) or _default_model_key(axle)
        models[axle] = key
        if dampers_ok and key is not None:
            m = load_model(key)
            ranges[axle] = model_ranges(m)
            dflt = {adj: int(m.default_clicks[adj]) for adj in ids.ADJUSTERS}
        else:
            ranges[axle] = {adj: [0, 0] for adj in ids.ADJUSTERS}
            dflt = {adj: 0 for adj in ids.ADJUSTERS}
        for corner in ids.AXLE_CORNERS[axle]:
            clicks[corner] = dict(dflt)
    clicks_ok = dampers_ok and all(models[a] is not None for a in ids.AXLES)
    return {
        "vehicle_key": vehicle_key,
        "vehicle": car.to_dict(),
        "models": models,
        "ranges": ranges,
        "mode": "clicks" if clicks_ok else "direct",
        "per_corner": False,
        "clicks": clicks,
        "direct": default_direct(car),
        "road": "thesis-script",
        "road_speed_kmh": 150.0,
        "r_method": "thesis",
        "g": 9.81,
        "v_rms_mm_s": 50.0,
        "eq_source": "gaussian",
        "rear_targets": None,
    }


def _num(value, name, lo=None, hi=None, integer=False):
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


def check_state(st) -> dict:
    """Validate a state dict (it comes from the browser and may have been edited by hand).

    Returns the state unchanged; raises DampvizError naming the bad field.
    """
    if not isinstance(st, dict):
        raise DampvizError(f"setup state must be an object, got {type(st).__name__}")
    need = ("vehicle", "models", "ranges", "mode", "clicks", "direct", "road", "r_method")
    missing = [k for k in need if k not in st]
    if missing:
        raise DampvizError(f"setup state lacks {missing}")
    if st["mode"] not in ("clicks", "direct"):
        raise DampvizError(f"mode must be 'clicks' or 'direct', got {st['mode']!r}")
    if st["r_method"] not in ("thesis", "spectral"):
        raise DampvizError(f"R method must be 'thesis' or 'spectral', got {st['r_method']!r}")
    if st["road"] not in ROAD_VALUES:
        raise DampvizError(f"unknown road PSD {st['road']!r}")
    _num(st.get("road_speed_kmh", 150.0), "road speed [km/h]", 1.0, 400.0)
    if st.get("g", 9.81) not in (9.81, 9.18):
        raise DampvizError(f"g must be 9.81 or 9.18 m/s^2 (the thesis script's value), "
                           f"got {st.get('g')!r}")
    _num(st.get("v_rms_mm_s", 50.0), "RMS damper velocity [mm/s]", 1.0, 1000.0)
    if st.get("eq_source", "gaussian") not in ("gaussian", "self-consistent"):
        raise DampvizError(f"equivalent linear source must be 'gaussian' or 'self-consistent', "
                           f"got {st.get('eq_source')!r}")
    rt = st.get("rear_targets")
    if rt is not None:
        if not isinstance(rt, (list, tuple)) or len(rt) != 2:
            raise DampvizError(f"rear targets must be [LS bump %, LS rebound %] or null, got {rt!r}")
        for name, v in zip(("rear LS bump target [%]", "rear LS rebound target [%]"), rt):
            _num(v, name, 0.0, 100.0)
    if not isinstance(st["clicks"], dict) or set(st["clicks"]) != set(ids.CORNERS):
        raise DampvizError("clicks must hold the corners FL, FR, RL, RR")
    for corner, adjs in st["clicks"].items():
        axle = ids.CORNER_AXLE[corner]
        if not isinstance(adjs, dict) or set(adjs) != set(ids.ADJUSTERS):
            raise DampvizError(f"clicks[{corner}] must hold {list(ids.ADJUSTERS)}")
        for adj, v in adjs.items():
            lo, hi = st["ranges"][axle][adj]
            _num(v, f"{corner} {ids.ADJUSTER_LABELS[adj]} click", lo, hi, integer=True)
    d = st["direct"]
    if not isinstance(d, dict) or d.get("at") not in ("damper", "wheel"):
        raise DampvizError("direct mode needs 'at' = 'damper' or 'wheel'")
    for axle in ids.AXLES:
        for p in DAMPER_PARAMS:
            _num(d[axle][p], f"direct {axle} {p}", 1e-9, 1e7)
    return st


def histogram_targets(st):
    """``targets`` for dv.damper_histogram: the front rule of section 6.3, and at the rear the
    user's targets if set (else no rule)."""
    rt = st.get("rear_targets")
    front = dv.HistogramTargets()
    rear = None if rt is None else dv.HistogramTargets(
        ls_bump_pct=float(rt[0]), ls_rebound_pct=float(rt[1]),
        source=f"user targets for the rear ({rt[0]:g} % LS bump, {rt[1]:g} % LS rebound)")
    return {"front": front, "rear": rear}


def default_zone_mm_s(car=None) -> dict:
    """Section 6.1 roll velocity per axle [mm/s at the damper], rounded to 0.1 (the typed v_zone
    inputs start at these values)."""
    z = dv.histogram.default_zone_m_s(car)
    return {axle: round(1000.0 * z[axle], 1) for axle in ids.AXLES}


ZONE_KINDS = ("roll", "a_lat", "knee", "value")


def zone_arg(kind, front_mm_s=None, rear_mm_s=None):
    """``zone_m_s`` for dv.damper_histogram from the v_zone selector: "roll" (section 6.1, the
    default), "a_lat" (the log's own lateral acceleration), "knee" (the dampers' knees) or
    "value" (typed per axle [mm/s at the damper] -> {"front": m/s, "rear": m/s})."""
    if kind in (None, "roll", "a_lat", "knee"):
        return kind or "roll"
    if kind != "value":
        raise DampvizError(f"v_zone must be one of {', '.join(ZONE_KINDS)}, got {kind!r}")
    out = {}
    for axle, v in (("front", front_mm_s), ("rear", rear_mm_s)):
        if v is None:
            raise DampvizError(f"v_zone 'value' needs a {axle} value between 0.1 and 1000 mm/s "
                               f"at the damper")
        out[axle] = _num(v, f"v_zone {axle} [mm/s at the damper]", 0.1, 1000.0) / 1000.0
    return out


def vehicle_of(st):
    return dv.Vehicle.from_dict(st["vehicle"], source="vehicle panel")


def road_of(st):
    r = st["road"]
    if r.startswith("iso8608-"):
        return dv.road_psd("iso8608", road_class=r[-1], speed_m_s=st["road_speed_kmh"] / 3.6)
    return dv.road_psd(r)


def direct_dampers(st, car) -> dict:
    """Direct-mode Dampers AT THE DAMPER per axle."""
    d = st["direct"]
    out = {}
    for axle in ids.AXLES:
        damper = dv.Damper(**{p: float(d[axle][p]) for p in DAMPER_PARAMS})
        out[axle] = damper.at_damper(car.mr(axle)) if d["at"] == "wheel" else damper
    return out


def build_setup(st):
    """The core ``dv.Setup`` of a (validated) state."""
    if not core_status()["dampers"]:
        raise DampvizError(core_missing_text("dampers"))
    car = vehicle_of(st)
    if st["mode"] == "direct":
        dd = direct_dampers(st, car)
        return dv.Setup.direct(car, front=dd["front"], rear=dd["rear"])
    fm, rm = load_model(st["models"]["front"]), load_model(st["models"]["rear"])
    c = st["clicks"]
    corners = {k: dict(c[k]) for k in ("FR", "RR") if c[k] != c[{"FR": "FL", "RR": "RL"}[k]]}
    return dv.Setup.from_clicks(car, fm, rm, front=dict(c["FL"]), rear=dict(c["RL"]),
                                corners=corners or None)


def corner_dampers(st, car) -> dict:
    """corner -> Damper AT THE DAMPER, without building a Setup (fast path for the views)."""
    if st["mode"] == "direct":
        dd = direct_dampers(st, car)
        return {k: dd[ids.CORNER_AXLE[k]] for k in ids.CORNERS}
    out = {}
    for k in ids.CORNERS:
        model = load_model(st["models"][ids.CORNER_AXLE[k]])
        out[k] = model.damper(**st["clicks"][k])
    return out


def equivalent_linear(st, car, dampers=None) -> dict:
    """Per axle: the equivalent linear coefficient AT THE WHEEL used by the frequency-domain views.

    Gaussian velocity distribution of ``st['v_rms_mm_s']`` RMS at the damper (issue 3 source
    (a)); the axle value is the mean of its two corners. Returns
    {"front": c_wheel, "rear": c_wheel, "info": {...}}.
    """
    if not core_status()["dampers"]:
        if st["mode"] != "direct":
            raise DampvizError(core_missing_text("dampers"))
        d = st["direct"]
        out = {}
        for axle in ids.AXLES:
            c = float(d[axle]["c_ls_bump"])
            out[axle] = c if d["at"] == "wheel" else dv.c_wheel_from_damper(c, car.mr(axle))
        out["info"] = {"source": "direct linear (LS bump value)", "v_rms_m_s": None}
        return out
    dampers = dampers or corner_dampers(st, car)
    v_rms = st["v_rms_mm_s"] / 1000.0
    self_consistent = st.get("eq_source", "gaussian") == "self-consistent"
    road = road_of(st) if self_consistent else None
    out, info = {}, {}
    for axle in ids.AXLES:
        cs = []
        for k in ids.AXLE_CORNERS[axle]:
            eq = (dampers[k].equivalent_linear(car=car, road=road, axle=axle) if self_consistent
                  else dampers[k].equivalent_linear(v_rms_m_s=v_rms))
            cs.append(dv.c_wheel_from_damper(eq.c_ns_m, car.mr(axle)))
            info = {"source": eq.source, "v_rms_m_s": eq.v_rms_m_s}
        out[axle] = float(np.mean(cs))
    out["info"] = info
    return out


def readout_text(st, car, corner: str, adj: str) -> str:
    """"12 clicks → 9674 N·s/m at the damper · 3840 at the wheel · ζ 0.44"."""
    axle = ids.CORNER_AXLE[corner]
    click = st["clicks"][corner][adj]
    model = load_model(st["models"][axle])
    c_d = float(model.coefficient(adj, click))
    c_w = dv.c_wheel_from_damper(c_d, car.mr(axle))
    zeta = float(dv.damping_ratio(car, c_w, axle=axle))
    return (f"{click} clicks → {c_d:.0f} N·s/m at the damper · {c_w:.0f} at the wheel · "
            f"ζ {zeta:.2f}")


def with_clicks(st, target: str, adj: str, click) -> dict:
    """Copy of the state with one adjuster set on an axle (both corners) or one corner."""
    new = copy.deepcopy(st)
    corners = ids.AXLE_CORNERS[target] if target in ids.AXLES else (target,)
    axle = ids.CORNER_AXLE[corners[0]]
    lo, hi = st["ranges"][axle][adj]
    click = _num(click, f"{target} {ids.ADJUSTER_LABELS.get(adj, adj)} click", lo, hi,
                 integer=True)
    for k in corners:
        new["clicks"][k][adj] = click
    return new


def reset_clicks(st) -> dict:
    """The models' default clicks (the "Reset" button)."""
    new = copy.deepcopy(st)
    for axle in ids.AXLES:
        m = load_model(st["models"][axle])
        for k in ids.AXLE_CORNERS[axle]:
            new["clicks"][k] = {adj: int(m.default_clicks[adj]) for adj in ids.ADJUSTERS}
    return new


def with_model(st, axle: str, key: str) -> dict:
    """Copy of the state with another damper model on an axle (its default clicks)."""
    m = load_model(key)
    new = copy.deepcopy(st)
    new["models"][axle] = key
    new["ranges"][axle] = model_ranges(m)
    for k in ids.AXLE_CORNERS[axle]:
        new["clicks"][k] = {adj: int(m.default_clicks[adj]) for adj in ids.ADJUSTERS}
    return new


def with_vehicle_field(st, field: str, display_value) -> dict:
    """Copy of the state with one vehicle field changed from the panel's display units."""
    if field not in VEHICLE_PANEL_SCALE:
        raise DampvizError(f"unknown vehicle panel field {field!r}")
    v = _num(display_value, field) / VEHICLE_PANEL_SCALE[field]
    car = vehicle_of(st).replace(**{field: v})        # validates: raises naming the field
    new = copy.deepcopy(st)
    new["vehicle"] = car.to_dict()
    return new


def vehicle_edits(st) -> list:
    """The vehicle-panel fields whose value differs from the selected vehicle file:
    ``[(label, file value, current value, unit)]`` in display units ([] if the file is gone)."""
    try:
        ref = load_vehicle(st["vehicle_key"]).to_dict()
    except (DampvizError, KeyError, OSError):
        return []
    out = []
    for name, label, unit, _ in VEHICLE_PANEL_FIELDS:
        a, b = vehicle_display_value(ref, name), vehicle_display_value(st["vehicle"], name)
        if a != b:
            out.append((label, a, b, unit))
    return out


def vehicle_display_value(vdict: dict, field: str):
    v = vdict.get(field)
    if v is None:
        return None
    return round(float(v) * VEHICLE_PANEL_SCALE[field], 6)


def state_from_setup(setup, st, model_keys: dict) -> dict:
    """State that shows an imported Setup: its vehicle, models and clicks (or direct values).

    ``model_keys`` maps axle -> selector key of the model the sheet names.
    """
    new = copy.deepcopy(st)
    car = setup.vehicle
    new["vehicle"] = car.to_dict()
    fl = setup.corner("FL")
    if fl.clicks is None:
        new["mode"] = "direct"
        new["direct"] = {"at": "damper"}
        for axle, k in (("front", "FL"), ("rear", "RL")):
            d = setup.corner(k).damper_at_damper
            new["direct"][axle] = {p: float(getattr(d, p)) for p in DAMPER_PARAMS}
        return new
    new["mode"] = "clicks"
    for axle in ids.AXLES:
        key = model_keys[axle]
        m = load_model(key)
        new["models"][axle] = key
        new["ranges"][axle] = model_ranges(m)
    for k in ids.CORNERS:
        new["clicks"][k] = {adj: int(setup.corner(k).clicks[adj]) for adj in ids.ADJUSTERS}
    new["per_corner"] = any(new["clicks"][a] != new["clicks"][b] for a, b in (("FL", "FR"),
                                                                                ("RL", "RR")))
    return new
