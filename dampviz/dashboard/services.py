"""Memoised core calls behind the views: metrics, sweeps, FRFs, the simulated lap and log summaries.

Every function takes what the browser holds (the session and options dicts of :mod:`session`,
upload keys, view choices), validates it through :mod:`session`, and returns the core's result
objects or small plain dicts. Results are memoised in the registry of :mod:`memo` (bounded in
bytes, keyed by the digest of the inputs they depend on; one per gunicorn worker, and the small
results also in the workers' shared tier). A result never comes from the browser. No dash
import here.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

import dampviz as dv
from dampviz.errors import DampvizError
from dampviz.units import SYSTEMS, display, label

from . import cache
from . import session as sess
from .logfiles import LOG_CHANNELS_KEPT, load_log, reduce_log  # noqa: F401 (API)
from .memo import memoized, register

F_LOG = np.geomspace(0.3, 30.0, 240)
F_LIN = np.linspace(0.05, 25.0, 240)
SWEEP_STEP = 100.0          # R and CPL sweeps every 100 N·s/m at the wheel ...
REFINE_STEP = 10.0          # ... the R optimum refined to 10 N·s/m (criterion_sweep)


MB = 2 ** 20
#: the R and CPL sweeps and the linear rig results (one memo: their keys name their kind)
_SWEEPS = register("sweeps", max_bytes=16 * MB, shared=True)
#: velocity method of the histograms and of the "motion" equivalent linear (one computation)
VELOCITY_METHOD = "forward"


@memoized("setup", max_bytes=32 * MB)
def setup_of(s):
    """The session's live Setup, validated once per distinct session."""
    return sess.setup_of(s)


# ------------------------------------------------------------------------------------------------
# fast metrics: equivalent linear damping, R, linear CPL
# ------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Metrics:
    """Derived numbers of one setup under one set of options.

    c_eq : {"front", "rear"} -> equivalent linear damping at the wheel [N·s/m] (axle mean)
    eq_source : "motion", "gaussian", "self-consistent" (or "direct" for linear direct dampers)
    v_rms_m_s : {"front", "rear"} -> RMS damper velocity at the damper the coefficients are
        taken at [m/s], or None
    eq_label : short text naming the source (shown in every frequency-domain view), velocities
        in mm/s and the road in km/h; ``eq_label_imperial`` the same in in/s and mph
        (:func:`eq_text` picks one)
    r : CriterionResult-like {"front", "rear"} R [-] and r_method_label
    cpl : {"front", "rear", "front_pct", "rear_pct"} linear heave CPL_rms [N], [% of static]
    """

    vehicle: object
    mode: str
    c_eq: dict
    eq_source: str
    v_rms_m_s: dict | None
    r: dict
    r_method_label: str
    cpl: dict
    road_label: str
    eq_label: str = ""
    eq_label_imperial: str = ""


def equivalent_linear(setup, opts, s=None):
    """Per axle: the equivalent linear coefficient AT THE WHEEL (mean of the two corners).

    Returns (c_eq, source, {axle: RMS damper velocity at the damper [m/s]} or None,
    {"si" | "imperial": label}).
    The "motion" source reads the damper velocities of the histogram source named in
    ``opts.eq_log`` (the simulated lap of ``s``'s setup, or the uploaded log) through
    :func:`motion_linear`; the "gaussian" source the typed RMS per axle; "self-consistent"
    the road."""
    if opts.eq_source == "motion":
        me, what = motion_linear(setup, opts.eq_log)
        c_eq = {axle: me.c_wheel_ns_m(axle) for axle in dv.AXLES}
        v = {axle: me.v_rms_damper_m_s(axle) for axle in dv.AXLES}
        return c_eq, "motion", v, {u: (
            f"equivalent linear from the damper velocities of {what} (RMS "
            f"{_vel(v['front'], u)} / {_vel(v['rear'], u)} {label('velocity', u)} at the "
            f"damper, front / rear)") for u in SYSTEMS}
    car = setup.vehicle
    road = opts.road_psd() if opts.eq_source == "self-consistent" else None
    out, v_rms = {}, {}
    for axle in dv.AXLES:
        cs, vs = [], []
        for k in dv.AXLE_CORNERS[axle]:
            d = setup.corner(k).damper_at_damper
            eq = (d.equivalent_linear(car=car, road=road, axle=axle) if road is not None
                  else d.equivalent_linear(v_rms_m_s=opts.v_rms_mm_s[axle] / 1000.0))
            cs.append(dv.c_wheel_from_damper(eq.c_ns_m, car.mr(axle)))
            vs.append(float(eq.v_rms_m_s))
        out[axle] = float(np.mean(cs))
        v_rms[axle] = float(np.sqrt(np.mean(np.square(vs))))
    if road is not None:
        labels = {u: (f"equivalent linear, self-consistent on the road {opts.road_title(u)} (RMS"
                      f" {_vel(v_rms['front'], u)} / {_vel(v_rms['rear'], u)} "
                      f"{label('velocity', u)} at the damper)") for u in SYSTEMS}
    else:
        typed = {a: opts.v_rms_mm_s[a] / 1000.0 for a in dv.AXLES}
        labels = {u: (f"equivalent linear for a Gaussian velocity of "
                      f"{_vel(typed['front'], u, 'g')} / {_vel(typed['rear'], u, 'g')} "
                      f"{label('velocity', u)} RMS at the damper (front / rear, typed)")
                  for u in SYSTEMS}
    return out, opts.eq_source, v_rms, labels


def _vel(v_m_s, units, fmt=None):
    """A damper velocity [m/s] as the labels show it: mm/s to 1 mm/s, in/s to 0.01 in/s
    (``fmt`` "g": as typed, to 6 significant digits)."""
    f = display("velocity", units)[0] * v_m_s
    if fmt == "g":
        return f"{f:.6g}"
    return f"{f:.0f}" if units == "si" else f"{f:.2f}"


def eq_text(m, units="si") -> str:
    """The equivalent-linear source of a :class:`Metrics` named in full, in ``units``."""
    return m.eq_label_imperial if units == "imperial" and m.eq_label_imperial else m.eq_label


def eq_short(m, units="si") -> str:
    """A few words naming the equivalent-linear source of a :class:`Metrics` (figure titles),
    velocities in mm/s or in/s (``units``)."""
    if m.eq_source == "motion":
        return "c_eq from the car's own motion"
    if m.eq_source == "self-consistent":
        return "c_eq self-consistent on the road"
    if m.v_rms_m_s:
        return (f"c_eq Gaussian {_vel(m.v_rms_m_s['front'], units)} / "
                f"{_vel(m.v_rms_m_s['rear'], units)} {label('velocity', units)} RMS")
    return "c_eq " + m.eq_source


def _live(setup):
    """What a lap depends on: the live setup (vehicle, dampers; click models by hash)."""
    return setup.to_dict(include_models=False)


@memoized("lap", max_bytes=64 * MB, key=_live)
def _lap_of(setup):
    return dv.simulate_lap(setup)


@memoized("lap-velocity", max_bytes=64 * MB, key=_live)
def _lap_velocity_of(setup):
    return dv.damper_velocity(_lap_of(setup), method=VELOCITY_METHOD)


def lap_velocity(setup):
    """(simulated lap, its damper velocities) of a setup: the lap run the histograms use, and one
    differentiation shared by the histograms and the "motion" equivalent linear."""
    return _lap_of(setup), _lap_velocity_of(setup)


@memoized("upload-velocity", max_bytes=64 * MB, key=str)
def _log_velocity_of(key):
    return dv.damper_velocity(load_log(key), method=VELOCITY_METHOD)


def log_velocity(key):
    """(reduced uploaded log, its damper velocities) of an upload key."""
    return load_log(key), _log_velocity_of(key)


def _motion_key(setup, eq_log):
    use_log = eq_log["source"] == "log" and bool(eq_log["log_key"])
    return (setup.to_dict(include_models=False), eq_log["source"],
            eq_log["log_key"] if use_log else None, eq_log["pick"])


@memoized("motion", max_bytes=4 * MB, key=_motion_key, shared=True)
def motion_linear(setup, eq_log):
    """The "motion" equivalent linear coefficients of ``setup``'s dampers (MotionEquivalentLinear)
    for the damper velocities of the histogram source ``eq_log`` (:func:`session.eq_log_of`):
    the simulated lap of this setup, or the uploaded log, over the histogram's lap/segment.
    Memoised; the lap is the histograms' own run (no second simulation). Returns (result, text
    naming the log and selection). Without an uploaded log the simulated lap is used and the
    text says so."""
    src, key = eq_log["source"], eq_log["log_key"]
    if src == "log" and bool(key):
        lg, vel = log_velocity(key)
        what = f"uploaded log {cache.anonymous_name(key.split('#', 1)[0])}"
    else:
        lg, vel = lap_velocity(setup)
        what = "the simulated lap" + (" (no log uploaded yet)" if src == "log" else "")
    pick = _checked_pick(eq_log["pick"], pick_options(lg))
    me = dv.motion_equivalent_linear(setup, lg, method=VELOCITY_METHOD, velocity=vel,
                                     **pick_kwargs(pick))
    return me, what + ("" if pick == "all" else f", {me.selection}")


def _metrics(setup, opts):
    car = setup.vehicle
    c_eq, src, v_rms, eq_labels = equivalent_linear(setup, opts)
    road = opts.road_psd()
    r = dv.evaluation_criterion(car, c_eq["front"], c_eq["rear"], road=road,
                                method=opts.r_method, g=opts.g)
    rig = dv.seven_post_cpl(car, c_front_wheel=c_eq["front"], c_rear_wheel=c_eq["rear"],
                            mode="heave", method="linear")
    return Metrics(vehicle=car, mode=setup.mode, c_eq=c_eq, eq_source=src, v_rms_m_s=v_rms,
                   r={"front": float(r.front), "rear": float(r.rear), "method": r.method},
                   r_method_label=r.method_label, road_label=road.label,
                   cpl={"front": float(rig.cpl_front_n), "rear": float(rig.cpl_rear_n),
                        "front_pct": float(rig.cpl_front_pct),
                        "rear_pct": float(rig.cpl_rear_pct)}, eq_label=eq_labels["si"],
                   eq_label_imperial=eq_labels["imperial"])


@memoized("metrics", max_bytes=8 * MB, shared=True)
def metrics(s, options) -> Metrics:
    """Metrics of a session under options (both validated), memoised."""
    return _metrics(setup_of(s), sess.options_of(options))


# ------------------------------------------------------------------------------------------------
# sweeps and frequency responses (plain numbers in, memoised)
# ------------------------------------------------------------------------------------------------
def sweep_top(c_eq):
    """Upper end of the damping sweeps [N·s/m at the wheel]: 8000, or 25 % beyond the current
    coefficient (rounded up to 1000) so the current point is on the curve."""
    return float(np.ceil(max(8000.0, 1.25 * max(c_eq["front"], c_eq["rear"])) / 1000.0) * 1000.0)


def r_sweeps(m: Metrics, options):
    """(front sweep with the rear held, rear sweep with the front held), coarse then fine."""
    opts = sess.options_of(options)
    top = sweep_top(m.c_eq)
    grid = np.arange(500.0, top + 1.0, SWEEP_STEP)
    out = []
    for swept, held in (("front", m.c_eq["rear"]), ("rear", m.c_eq["front"])):
        key = ("r", m.vehicle.to_dict(), options, swept, held, top)
        out.append(_SWEEPS.get(key, lambda swept=swept, held=held: dv.criterion_sweep(
            m.vehicle, grid, road=opts.road_psd(), method=opts.r_method, swept=swept,
            held_c_wheel=held, g=opts.g, refine_step=REFINE_STEP)))
    return tuple(out)


def cpl_sweeps(m: Metrics, mode):
    """(grid, front CPL_rms with the rear held, rear CPL_rms with the front held) [N·s/m], [N]."""
    top = sweep_top(m.c_eq)
    grid = np.arange(500.0, top + 1.0, SWEEP_STEP)

    def one(swept, held):
        other = np.full_like(grid, held)
        if swept == "front":
            r = dv.seven_post_cpl(m.vehicle, c_front_wheel=grid, c_rear_wheel=other, mode=mode,
                                  method="linear")
            return np.asarray(r.cpl_front_n)
        r = dv.seven_post_cpl(m.vehicle, c_front_wheel=other, c_rear_wheel=grid, mode=mode,
                              method="linear")
        return np.asarray(r.cpl_rear_n)
    curves = [_SWEEPS.get(("cpl", m.vehicle.to_dict(), mode, sw, h, top),
                          lambda sw=sw, h=h: one(sw, h))
              for sw, h in (("front", m.c_eq["rear"]), ("rear", m.c_eq["front"]))]
    return grid, curves[0], curves[1]


def rig_linear(m: Metrics, mode):
    """Linear seven-post rig result of the metrics' equivalent coefficients."""
    key = ("rig", m.vehicle.to_dict(), m.c_eq, mode)
    return _SWEEPS.get(key, lambda: dv.seven_post_cpl(
        m.vehicle, c_front_wheel=m.c_eq["front"], c_rear_wheel=m.c_eq["rear"], mode=mode,
        method="linear"))


@memoized("rig-time", max_bytes=4 * MB, key=lambda setup, mode: (_live(setup), mode),
          shared=True)
def rig_time(setup, mode):
    """(time-domain seven-post result of ``setup``'s clicked non-linear dampers in rig ``mode``,
    its compute time [ms]), memoised per setup and mode: the rig tab shows it on every move."""
    t0 = time.perf_counter()
    r = dv.seven_post_cpl(setup.vehicle, setup=setup, mode=mode, method="time")
    # the table's numbers only (the full result holds ~6 MB of time histories)
    small = RigTimeSummary(per_tyre=r.per_tyre, cpl_front_n=float(r.cpl_front_n),
                           cpl_rear_n=float(r.cpl_rear_n),
                           cpl_front_pct=float(r.cpl_front_pct),
                           cpl_rear_pct=float(r.cpl_rear_pct))
    return small, 1000.0 * (time.perf_counter() - t0)


@dataclass(frozen=True)
class RigTimeSummary:
    """What the rig tab's time-domain table shows of a seven-post run: the per-tyre table and
    the axle CPL_rms [N] and [% of the static load]."""

    per_tyre: object
    cpl_front_n: float
    cpl_rear_n: float
    cpl_front_pct: float
    cpl_rear_pct: float


def frf(m: Metrics, xscale):
    """(f_hz, {dof: complex FRF}, Modes) of the metrics' vehicle and coefficients."""
    if xscale not in ("log", "linear"):
        raise DampvizError(f"frequency scale must be 'log' or 'linear', got {xscale!r}")
    return _frf(m, xscale)


@memoized("frf", max_bytes=8 * MB, key=lambda m, xscale: (m.vehicle.to_dict(), m.c_eq, xscale),
          shared=True)
def _frf(m, xscale):
    f = F_LOG if xscale == "log" else F_LIN
    car, c_f, c_r = m.vehicle, m.c_eq["front"], m.c_eq["rear"]
    half = dv.half_car_frf(car, c_f, c_r, f)
    series = {"front_unsprung": half.front_unsprung, "rear_unsprung": half.rear_unsprung,
              "heave": half.heave, "pitch": half.pitch}
    for axle, c in (("front", c_f), ("rear", c_r)):
        q = dv.quarter_car_frf(car, c, f, axle=axle)
        series[f"qc_{axle}_sprung"] = q.sprung
        series[f"qc_{axle}_unsprung"] = q.unsprung
    return f, series, dv.half_car_modes(car, c_f, c_r)


# ------------------------------------------------------------------------------------------------
# histograms: the simulated lap or an uploaded log
# ------------------------------------------------------------------------------------------------
ZONE_KINDS = ("roll", "a_lat", "knee", "value")
def default_zone_mm_s(car=None) -> dict:
    """Section 6.1 roll velocity per axle [mm/s at the damper], rounded to 0.1."""
    z = dv.histogram.default_zone_m_s(car)
    return {axle: round(1000.0 * z[axle], 1) for axle in dv.AXLES}


def zone_arg(kind, front_mm_s=None, rear_mm_s=None):
    """``zone_m_s`` of dv.damper_histogram from the v_zone selector: "roll" (section 6.1),
    "a_lat" (the log's lateral acceleration), "knee" (the dampers' knees) or "value" (typed per
    axle [mm/s at the damper] -> {"front": m/s, "rear": m/s})."""
    if kind in (None, "roll", "a_lat", "knee"):
        return kind or "roll"
    if kind != "value":
        raise DampvizError(f"v_zone must be one of {', '.join(ZONE_KINDS)}, got {kind!r}")
    out = {}
    for axle, v in (("front", front_mm_s), ("rear", rear_mm_s)):
        if v is None:
            raise DampvizError(f"v_zone 'value' needs a {axle} value between 0.1 and 1000 mm/s "
                               f"at the damper")
        out[axle] = sess.number(v, f"v_zone {axle} [mm/s at the damper]", 0.1, 1000.0) / 1000.0
    return out


def pick_kwargs(pick):
    """damper_histogram selection from the lap/segment picker value."""
    if pick in (None, "all"):
        return {}
    if not isinstance(pick, str) or ":" not in pick:
        raise DampvizError(f"lap/segment choice must be 'all', 'lap:<name>' or 'segment:<name>', "
                           f"got {pick!r}")
    kind, name = pick.split(":", 1)
    if kind in ("lap", "segment"):
        return {kind: name}
    raise DampvizError(f"unknown lap/segment choice {pick!r}")


def pick_options(lg):
    opts = [{"label": "whole log / lap", "value": "all"}]
    if lg.laps is not None:
        opts += [{"label": f"lap: {n}", "value": f"lap:{n}"} for n in lg.laps["name"]]
    if lg.segments is not None:
        seg = lg.segments
        if "kind" in seg.columns:
            opts += [{"label": f"all {k}s", "value": f"segment:{k}"}
                     for k in sorted(set(seg["kind"]))]
        opts += [{"label": f"segment: {n}", "value": f"segment:{n}"} for n in seg["name"]]
    return opts


def zone_kwargs(lg, zone, car, dampers):
    """damper_histogram zone arguments, and a warning when the log has no a_lat for "a_lat"."""
    if zone == "a_lat" and lg.channel("a_lat_g") is None:
        return {"zone_m_s": "roll", "car": car}, [
            f"{lg.source or 'this log'} has no a_lat_g channel: v_zone from the roll velocity "
            f"of section 6.1 instead"]
    return {"zone_m_s": zone, "car": car, "dampers": dampers}, []


def verdict_dict(v):
    """Plain CornerVerdict (status, direction, checks, suggestions)."""
    if v is None:
        return None
    return {"status": v.status, "direction": v.direction, "note": v.note,
            "checks": [{"name": c.name, "value": float(c.value), "lo": float(c.lo),
                        "hi": float(c.hi), "status": c.status, "unit": c.unit}
                       for c in v.checks],
            "suggestions": [{"text": sg.text, "resim": bool(sg.from_resimulation)}
                            for sg in v.suggestions]}


def histogram_summary(hist, source, extra=None) -> dict:
    """Plain summary of a HistogramSet: per corner bins, fit, shares, verdict; zones."""
    out = {"source": source, "selection": getattr(hist, "selection", ""), "corners": {},
           "zones": {}}
    for corner in dv.CORNERS:
        h = hist[corner]
        out["corners"][corner] = {
            "centres_m_s": np.round(np.asarray(h.centres_m_s, float), 6).tolist(),
            "percent": np.round(np.asarray(h.percent, float), 4).tolist(),
            "fit_percent": np.round(np.asarray(h.normal.percent, float), 4).tolist(),
            "fit": {"mean_m_s": float(h.normal.mean_m_s), "std_m_s": float(h.normal.std_m_s)},
            "shares": {"ls_bump": float(h.ls_bump_pct), "ls_rebound": float(h.ls_rebound_pct),
                       "hs_bump": float(h.hs_bump_pct), "hs_rebound": float(h.hs_rebound_pct)},
            "skewness": float(h.skewness), "rms_m_s": float(h.rms_m_s),
            "beyond_pct": float(h.beyond_low_pct + h.beyond_high_pct),
            "verdict": verdict_dict(h.verdict)}
        out["zones"][corner] = [float(h.v_zone_rebound_m_s), float(h.v_zone_bump_m_s)]
        out["zone_source"] = h.zone_source
    out.update(extra or {})
    return out


def _checked_pick(pick, options):
    """The picker value if the data has it, else "all" (a pick of another source)."""
    return pick if pick in {o["value"] for o in options} else "all"


def simulated_lap(s):
    """The built-in lap simulated with the session's setup (memoised per setup)."""
    return _lap_of(setup_of(s))


def next_setup(s, last_move):
    """The setup one more click the way the last slider move went (``last_move`` =
    {"target": axle or corner, "adjuster", "step": +1 or -1}, a hint from the browser), or
    None where there is none (direct mode, the end of the range, a malformed hint, and a move
    that undid the one before on the same slider, ``"back": true``: two clicks compared, both
    answered already, not a walk)."""
    if not isinstance(last_move, dict) or set(last_move) - {"back"} != {"target", "adjuster",
                                                                       "step"}:
        return None
    if "back" in last_move:                 # true: a comparison; anything else: malformed
        return None
    target, adj, step = last_move["target"], last_move["adjuster"], last_move["step"]
    if target not in (*dv.AXLES, *dv.CORNERS) or adj not in dv.ADJUSTERS or step not in (1, -1) \
            or isinstance(step, bool):
        return None
    setup = setup_of(s)
    if setup.mode != "clicks":
        return None
    corner = dv.AXLE_CORNERS[target][0] if target in dv.AXLES else target
    try:
        return setup.with_clicks(target, adj, setup.corner(corner).clicks[adj] + step)
    except DampvizError:                    # beyond the model's range
        return None


def warm():
    """Load (or compile) the numba kernels through the default session's live views' numbers,
    so the first user never waits for a compile."""
    s = sess.default_session()
    o = dict(sess.DEFAULT_OPTIONS)
    m = metrics(s, o)
    r_sweeps(m, o)
    cpl_sweeps(m, "heave")
    frf(m, "log")
    lap_velocity(setup_of(s))
    rig_time(setup_of(s), "heave")
    lap_time(s)             # the grip lap's no-fluctuation reference is cached per vehicle


# ------------------------------------------------------------------------------------------------
# lap time with load-sensitive tyres: small numbers memoised, never the GripLap
# ------------------------------------------------------------------------------------------------
#: lap times and sweeps as plain dicts of a few kB (a GripLap, ~10 MB: never kept)
_LAPTIME = register("laptime", max_bytes=8 * MB, shared=True)


def _lap_key(s):
    """What a grip lap depends on: the live setup (vehicle, dampers; click models by hash)."""
    return ("griplap", _live(setup_of(s)))


def lap_tolerance_s(r) -> float:
    """The lap time's own tolerance [s]: ``GripLap.lap_time_tol_s``, or the fixed point's
    segment tolerance where one pass left nothing to estimate it from."""
    tol = float(r.lap_time_tol_s)
    return tol if np.isfinite(tol) else float(r.tol_s)


def laptime_summary(r, compute_ms=None) -> dict:
    """Plain numbers of a :class:`dampviz.GripLap`: lap times [s], per segment time, time lost
    against the no-fluctuation reference [s] and eq. 1.7 efficiencies [%], per tyre efficiency
    over the lap [%], and the convergence line."""
    seg = r.segments
    track = r.log_parts[2]
    rows = []
    for k, row in enumerate(seg.to_dict("records")):
        ts = track.segments[k]
        rows.append({"name": row["name"], "kind": row["kind"],
                     "s_start_m": float(ts.s_start_m), "s_end_m": float(ts.s_end_m),
                     "time_s": float(row["time_s"]), "time_lost_s": float(row["time_lost_s"]),
                     "efficiency_pct": float(row["efficiency_pct"]),
                     "reference_efficiency_pct": float(row["reference_efficiency_pct"]),
                     **{f"efficiency_{c}_pct": float(row[f"efficiency_{c}_pct"])
                        for c in dv.CORNERS}})
    return {"lap_time_s": float(r.lap_time_s), "reference_lap_time_s": float(
                r.reference_lap_time_s), "point_mass_lap_time_s": float(r.point_mass_lap_time_s),
            "time_lost_s": float(r.time_lost_s), "passes": int(r.passes),
            "tol_s": float(r.tol_s), "lap_time_tol_s": lap_tolerance_s(r),
            "window_s": float(r.window_s), "tyre": r.tyre.name,
            "convergence": r.convergence, "segments": rows,
            "efficiency_pct": {k: float(v) for k, v in r.efficiency_pct.items()},
            "compute_ms": compute_ms}


def lap_time(s) -> dict:
    """:func:`laptime_summary` of ``dv.grip_lap`` of the session's setup, memoised per setup.

    Always a cold fixed point (no ``start=``), so a setup's lap time does not depend on which
    setup was computed before it, nor on which worker process computes it."""
    def compute():
        t0 = time.perf_counter()
        r = dv.grip_lap(setup_of(s))
        return laptime_summary(r, 1000.0 * (time.perf_counter() - t0))
    return _LAPTIME.get(_lap_key(s), compute)


#: the lap-time view's sweep: Figure 6-5's factors, and the adjusters one may add (Figures
#: 6-6 and 6-9 are front low and front high speed)
SWEEP_ADJUSTERS = {"front.ls": "front low speed (Fig. 6-6)", "front.hs":
                   "front high speed (Fig. 6-9)", "rear.ls": "rear low speed",
                   "rear.hs": "rear high speed"}


def sweep_adjusters(adjusters):
    """The checked sweep adjusters, validated, in :data:`SWEEP_ADJUSTERS` order."""
    adjusters = [] if adjusters is None else adjusters
    if not isinstance(adjusters, (list, tuple)) or any(a not in SWEEP_ADJUSTERS
                                                       for a in adjusters):
        raise DampvizError(f"sweep adjusters must be a list of {sorted(SWEEP_ADJUSTERS)}, got "
                           f"{adjusters!r}")
    return [a for a in SWEEP_ADJUSTERS if a in adjusters]


def lap_time_sweep(s, adjusters=(), progress=None, scale=dv.SWEEP_SCALE_FIG_6_5) -> dict:
    """``dv.lap_time_sweep`` of the session's setup as plain numbers: {"scale", "lap_time_s",
    "by_adjuster": {spec: [s]}, "reference_lap_time_s", "fastest_scale", "passes",
    "compute_ms"}. ``progress(done, total)`` after each lap. Memoised per setup and adjusters
    (a repeated request only reports its end)."""
    adj = sweep_adjusters(list(adjusters))
    scale = [float(x) for x in scale]
    key = ("lapsweep", _live(setup_of(s)), adj, scale)

    def compute():
        t0 = time.perf_counter()
        sw = dv.lap_time_sweep(setup_of(s), scale=scale, adjusters=adj or None,
                               progress=progress, workers=2)
        return {"scale": sw.scale.tolist(), "lap_time_s": sw.lap_time_s.tolist(),
                "by_adjuster": {k: np.asarray(v).tolist() for k, v in sw.by_adjuster.items()},
                "reference_lap_time_s": float(sw.reference_lap_time_s),
                "fastest_scale": float(sw.fastest_scale), "passes": sw.passes.tolist(),
                "adjusters": adj, "compute_ms": 1000.0 * (time.perf_counter() - t0)}
    out = _LAPTIME.get(key, compute)
    if progress is not None:
        n = len(out["scale"]) * (1 + len(adj))
        progress(n, n)
    return out


@memoized("track-map", max_bytes=4 * MB)
def track_map(ds_m=5.0):
    """(s, x, y) of the default track's map [m] (:meth:`dampviz.Track.xy_m`), computed once."""
    return dv.default_track().xy_m(ds_m)


def _zeta_key(s, options):
    return (sess.fingerprint(s), sess.fingerprint(options))


@memoized("zeta", max_bytes=4 * MB, key=_zeta_key)
def damping_ratios(s, options):
    """The damping-ratio summary (:func:`dampviz.damping_ratios`) of a session: each corner's ζ
    per zone (eq. 1.3) and the full car's body modes at the session's equivalent linear
    coefficients (the strip's c_eq, from the chosen source), memoised."""
    m = metrics(s, options)
    return dv.damping_ratios(setup_of(s), dict(m.c_eq), m.eq_label)
