"""Damper velocity histograms and the section 6.3 analysis: zone shares, shape, 20 % rule verdicts.

The histogram of a damper's velocity over a lap (thesis section 6.3, Appendix B.5) is a share of
**time** per velocity bin. Velocities are at the damper, bump (compression) positive.

Bins
    Default 4 mm/s wide with centres -290 ... 290 mm/s (B.5); bin edges lie midway between
    centres, so 0 is an edge. The two end bins gather everything beyond the range
    (``CornerHistogram.beyond_low_pct`` / ``beyond_high_pct`` say how much).
Weights
    Each velocity value is weighted by the time it covers (see :mod:`dampviz.velocity`): with
    the forward difference a value covers its own interval. Shares of uneven logs are therefore
    shares of time.
Zones (``counting="time"``, the default)
    LS bump 0 < v <= v_zone, LS rebound -v_zone <= v < 0, HS bump v > v_zone, HS rebound
    v < -v_zone; values with v == 0 exactly count half to LS bump and half to LS rebound (and,
    in the bins, half to each bin next to 0). The four shares sum to 100.
``counting="thesis"``
    Appendix B.5 exactly: one count per sample (no time weight), forward difference with the last
    sample's velocity set to 0, MATLAB ``hist`` semantics (edges midway between the centres,
    i.e. whole mm/s, lower edge inclusive as ``histc``, open end bins), LS bump
    0 <= v < v_zone, LS rebound -v_zone <= v < 0, HS bump v >= v_zone, HS rebound v < -v_zone
    (the script's ``hist(vel, lsb)`` bin 2), compared in mm/s as the script does. The zone edges
    are taken as exactly 0 and v_zone, as NOTES.md reads the script (MATLAB's colon arithmetic
    may put them an ulp off). NaN values are not counted (as ``hist``); dropouts are not masked.
    FL is read from column 7, not column 2 as the printed script does (a bug).
v_zone
    Per axle; default the roll velocity at the damper of section 6.1
    (:func:`dampviz.roll.roll_damper_velocity`: 15.2 mm/s front, 24.1 mm/s rear for the thesis
    car), or from the log's own lateral acceleration (same method), or the damper's knee, or a
    typed value (see :func:`resolve_zones`).
Targets
    Front by default (section 6.3): LS bump and LS rebound each 20 +- 2.5 % of the lap,
    |LS bump - LS rebound| <= 3 points, |skewness| <= 0.3. The rear has "no published rule"
    unless targets are given.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numba
import numpy as np
import pandas as pd
from scipy.special import ndtr

from .cornermap import CornerMapping
from .damper import ADJUSTER_LABELS, ADJUSTERS, AXLE_OF
from .errors import DampvizError
from .logs import CORNERS
from .velocity import VELOCITY_METHODS, damper_velocity
from .selection import selection_text

__all__ = ["HistogramTargets", "Check", "Suggestion", "CornerVerdict", "NormalFit",
           "CornerHistogram", "HistogramSet", "CornerComparison", "HistogramComparison",
           "ALatRise", "damper_histogram", "damper_histograms_by_lap",
           "damper_histograms_by_segment", "histogram_verdict", "compare_histograms",
           "compare_logs", "resolve_zones", "default_zone_m_s", "a_lat_rise",
           "zone_from_a_lat", "histogram_bins", "DEFAULT_TARGETS", "ADJUSTERS",
           "histogram_table", "write_histogram_table_csv", "HISTOGRAM_TABLE_COLUMNS",
           "Band", "BandCheck", "BandVerdict", "HistogramBand", "band_of", "band_verdict",
           "histogram_band", "BAND_CONFIDENCE", "BAND_METRICS"]

AXLE = AXLE_OF
_ADJ_LABEL = ADJUSTER_LABELS
_METRICS = ("ls_bump_pct", "ls_rebound_pct", "ls_difference_pct", "skewness")
_MIN_EFFECT = {"ls_bump_pct": 0.05, "ls_rebound_pct": 0.05, "ls_difference_pct": 0.05,
               "skewness": 0.005}


# ------------------------------------------------------------------------------------------
# targets and verdicts
# ------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class HistogramTargets:
    """Targets of the histogram analysis (section 6.3), in % of the lap and skewness [-].

    Parameters
    ----------
    ls_bump_pct, ls_rebound_pct : float
        Target share of LS bump / LS rebound [% of time] (front default 20, section 6.3).
    ls_bump_tol_pct, ls_rebound_tol_pct : float
        Tolerance either side [percentage points] (default 2.5).
    max_ls_difference_pct : float
        Largest |LS bump - LS rebound| [percentage points] (default 3).
    max_abs_skewness : float
        Largest |skewness| of the time-weighted velocity distribution [-] (default 0.3).
    source : str
        Where the targets come from.
    """

    ls_bump_pct: float = 20.0
    ls_bump_tol_pct: float = 2.5
    ls_rebound_pct: float = 20.0
    ls_rebound_tol_pct: float = 2.5
    max_ls_difference_pct: float = 3.0
    max_abs_skewness: float = 0.3
    source: str = "section 6.3 rule for the front (20 % LS bump and rebound, symmetric bell)"

    def __post_init__(self):
        for name in ("ls_bump_pct", "ls_rebound_pct"):
            v = getattr(self, name)
            if not (np.isfinite(v) and 0.0 <= v <= 100.0):
                raise DampvizError(f"{name} must be in 0..100 %, got {v}")
        for name in ("ls_bump_tol_pct", "ls_rebound_tol_pct", "max_ls_difference_pct",
                     "max_abs_skewness"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0.0):
                raise DampvizError(f"{name} must be >= 0, got {v}")


DEFAULT_TARGETS = {"front": HistogramTargets(), "rear": None}
NO_RULE = "no published rule (section 6.3): shares shown without a verdict"


@dataclass(frozen=True)
class Check:
    """One target check: ``status`` is "pass", "low" or "high"."""

    name: str
    value: float
    target: float
    lo: float
    hi: float
    status: str
    unit: str = "%"


@dataclass(frozen=True)
class Suggestion:
    """A suggested click change.

    ``clicks`` counts steps **harder** (> 0 harder, < 0 softer). Because click 0 is fully
    closed (the hardest), the change of the click *number* is the opposite sign: use
    :attr:`click_delta` to apply it (``new_click = click + s.click_delta``).
    """

    check: str
    adjuster: str
    clicks: int
    text: str
    from_resimulation: bool
    expected_change: float | None = None

    @property
    def click_delta(self):
        """Change of the click number that carries the suggestion out (click 0 = hardest) [-]."""
        return -self.clicks


@dataclass(frozen=True)
class CornerVerdict:
    """Pass/low/high per check and suggested directions for one corner.

    ``status`` is "pass", "fail", "incomplete" (a check could not be evaluated, e.g. the
    skewness of a stationary log) or "no rule"; ``direction`` is the first suggestion's text
    ("" when everything passes).
    """

    corner: str
    status: str
    checks: tuple = ()
    suggestions: tuple = ()
    direction: str = ""
    note: str = ""

    def check(self, name):
        """The :class:`Check` called ``name``."""
        for c in self.checks:
            if c.name == name:
                return c
        raise DampvizError(f"no check named {name!r}; have {[c.name for c in self.checks]}")


def _band_check(name, value, target, tol):
    lo, hi = target - tol, target + tol
    status = "low" if value < lo else ("high" if value > hi else "pass")
    return Check(name, float(value), float(target), float(lo), float(hi), status)


def _parse_sensitivity(sens, corner):
    """-> {adjuster: {metric: delta per click harder}} for ``corner``, flat or nested input."""
    if sens is None:
        return None
    if not isinstance(sens, Mapping):
        raise DampvizError(f"sensitivity must be a dict adjuster -> change per click harder, got "
                           f"{type(sens).__name__}")
    keys = set(sens)
    if keys & (set(CORNERS) | {"front", "rear"}):
        inner = sens.get(corner, sens.get(AXLE[corner]))
        if inner is None:
            return None
        sens = inner
    out = {}
    for adj, val in sens.items():
        if adj not in ADJUSTERS:
            raise DampvizError(f"sensitivity adjuster must be one of {ADJUSTERS}, got {adj!r}")
        if isinstance(val, Mapping):
            d = {}
            for m, x in val.items():
                if m not in _METRICS:
                    raise DampvizError(f"sensitivity metric must be one of {_METRICS}, got {m!r}")
                d[m] = float(x)
            if "ls_difference_pct" not in d and "ls_bump_pct" in d and "ls_rebound_pct" in d:
                d["ls_difference_pct"] = d["ls_bump_pct"] - d["ls_rebound_pct"]
        else:
            x = float(val)
            if "bump" in adj:
                d = {"ls_bump_pct": x, "ls_difference_pct": x}
            else:
                d = {"ls_rebound_pct": x, "ls_difference_pct": -x}
        if not all(np.isfinite(v) for v in d.values()):
            raise DampvizError(f"sensitivity of {adj} must be finite, got {val}")
        out[adj] = d
    return out


def _clicks_text(adj, clicks, resim):
    """Suggestion text. Only a re-simulated sensitivity gives a click count: without one the
    direction is the usual response and no count is claimed (it also suits direct mode and
    uploaded logs, which have no clicks to count)."""
    harder = clicks > 0
    more = f"{'more' if harder else 'less'} {_ADJ_LABEL[adj]} damping"
    if not resim:
        return f"{more} ({'harder' if harder else 'softer'}; usual response, not re-simulated)"
    n = abs(clicks)
    return f"{more} ({n} click{'s' if n != 1 else ''} {'harder' if harder else 'softer'})"


def histogram_verdict(h, targets=None, sensitivity=None):
    """Verdict of one corner's histogram against the targets, with a suggested direction.

    Parameters
    ----------
    h : CornerHistogram
    targets : HistogramTargets or None
        None gives status "no rule" (the rear, section 6.3).
    sensitivity : dict, optional
        Measured change per click **harder** from a re-simulation:
        ``{adjuster: delta_pct}`` (the change of that adjuster's own LS share, i.e. LS bump share
        for "ls_bump"/"hs_bump", LS rebound share for the rebound adjusters), or
        ``{adjuster: {"ls_bump_pct": .., "ls_rebound_pct": .., "skewness": ..}}``; optionally
        keyed by corner or axle first. Without it the direction is the usual response (harder LS
        damping raises that LS share) and says it was not re-simulated.

    Returns
    -------
    CornerVerdict
    """
    if targets is None:
        return CornerVerdict(corner=h.corner, status="no rule", note=NO_RULE)
    tg = targets
    diff = h.ls_bump_pct - h.ls_rebound_pct
    checks = (
        _band_check("ls_bump_pct", h.ls_bump_pct, tg.ls_bump_pct, tg.ls_bump_tol_pct),
        _band_check("ls_rebound_pct", h.ls_rebound_pct, tg.ls_rebound_pct,
                    tg.ls_rebound_tol_pct),
        _band_check("ls_difference_pct", diff, 0.0, tg.max_ls_difference_pct),
        (Check(**{**_band_check("skewness", h.skewness, 0.0, tg.max_abs_skewness).__dict__,
                  "unit": "-"}) if np.isfinite(h.skewness) else
         Check("skewness", math.nan, 0.0, -tg.max_abs_skewness, tg.max_abs_skewness, "n/a", "-")),
    )
    sens = _parse_sensitivity(sensitivity, h.corner)
    # most violated first (excess over the band, in tolerances)
    failing = [c for c in checks if c.status not in ("pass", "n/a")]
    failing.sort(key=lambda c: -(max(c.lo - c.value, c.value - c.hi)
                                 / max(c.hi - c.target, 1e-9)))
    sugg = []
    for c in failing:
        need = c.target - c.value
        if sens is not None:
            cands = [(adj, d[c.name]) for adj, d in sens.items()
                     if c.name in d and abs(d[c.name]) >= _MIN_EFFECT[c.name]]
            if not cands:
                sugg.append(Suggestion(c.name, "", 0, f"no measured click moves {c.name} "
                                       f"(re-simulated sensitivities below "
                                       f"{_MIN_EFFECT[c.name]} per click)", True))
                continue
            adj, s = max(cands, key=lambda a: abs(a[1]))
            n = max(1, int(round(abs(need) / abs(s))))
            clicks = n if need * s > 0 else -n
            sugg.append(Suggestion(c.name, adj, clicks, _clicks_text(adj, clicks, True), True,
                                   expected_change=float(clicks * s)))
        else:
            if c.name == "ls_bump_pct":
                adj, clicks = "ls_bump", (1 if need > 0 else -1)
            elif c.name == "ls_rebound_pct":
                adj, clicks = "ls_rebound", (1 if need > 0 else -1)
            elif c.name == "ls_difference_pct":
                # raise the smaller share toward its target, or lower the larger one
                if diff > 0:
                    adj, clicks = (("ls_rebound", 1) if h.ls_rebound_pct < tg.ls_rebound_pct
                                   else ("ls_bump", -1))
                else:
                    adj, clicks = (("ls_bump", 1) if h.ls_bump_pct < tg.ls_bump_pct
                                   else ("ls_rebound", -1))
            else:
                sugg.append(Suggestion(c.name, "", 0, "histogram skewed "
                                       f"({'bump' if c.value > 0 else 'rebound'} tail); "
                                       "re-simulate clicks to find which adjuster corrects it",
                                       False))
                continue
            sugg.append(Suggestion(c.name, adj, clicks, _clicks_text(adj, clicks, False), False))
    status = "pass" if not failing else "fail"
    if status == "pass" and any(c.status == "n/a" for c in checks):
        status = "incomplete"      # e.g. a stationary log: no spread, no skewness to judge
    direction = next((s.text for s in sugg if s.adjuster), sugg[0].text if sugg else "")
    note = tg.source
    return CornerVerdict(corner=h.corner, status=status, checks=checks, suggestions=tuple(sugg),
                         direction=direction, note=note)


# ------------------------------------------------------------------------------------------
# zones
# ------------------------------------------------------------------------------------------
def default_zone_m_s(car=None):
    """v_zone per axle from the roll velocity of section 6.1 [m/s at the damper].

    Calls :func:`dampviz.roll.roll_damper_velocity` (15.2 mm/s front, 24.1 mm/s rear for the
    thesis car, eqs. 6.7-6.15).
    """
    from .roll import roll_damper_velocity
    from .vehicle import Vehicle
    r = roll_damper_velocity(car if car is not None else Vehicle.v8_supercar())
    return {"front": float(r.damper_velocity_front_m_s), "rear": float(r.damper_velocity_rear_m_s)}


@dataclass(frozen=True)
class ALatRise:
    """Peak lateral acceleration and its rise time found in a log (section 6.1 method).

    Attributes: ``a_lat_max_g`` [g] (magnitude), ``t_rise_s`` [s] (0 to peak, from the 10-90 %
    build-up), ``t_peak_s``, ``t_zero_s`` [s], ``smooth_s`` [s], and ``zone_front_m_s``,
    ``zone_rear_m_s``: the roll velocities at the damper that follow [m/s].
    """

    a_lat_max_g: float
    t_rise_s: float
    t_peak_s: float
    t_zero_s: float
    smooth_s: float
    zone_front_m_s: float = math.nan
    zone_rear_m_s: float = math.nan


def _moving_mean(t, a, width):
    """Time-based centred moving mean (exact for uneven samples, trapezoidal integral)."""
    if width <= 0:
        return a.copy()
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * np.diff(t))])
    lo = np.clip(t - width / 2, t[0], t[-1])
    hi = np.clip(t + width / 2, t[0], t[-1])
    span = hi - lo
    out = (np.interp(hi, t, cum) - np.interp(lo, t, cum)) / np.where(span > 0, span, 1.0)
    return np.where(span > 0, out, a)


def a_lat_rise(log, smooth_s=0.2):
    """Peak |a_lat| of a log and the time it took to build from 0 g (section 6.1).

    The thesis reads the peak "in the linear range" and the time from 0 g off the logged trace
    (Table 6-1: 1.38 g in 1.46 s). Here the trace is smoothed with a centred moving mean of
    ``smooth_s`` (to drop kerb spikes and noise), the largest |a_lat| is the peak, and the
    build-up before it is timed between its 10 % and 90 % crossings, scaled to 0-100 %
    (t_rise = (t_90 - t_10) / 0.8). For the linear build-up of the thesis this is exactly the
    time from 0 g, and unlike the raw 0 g crossing it is not lengthened by the smoothing or by
    a slow start of the corner.

    Parameters
    ----------
    log : DamperLog
        Must have the channel ``a_lat_g`` [g].
    smooth_s : float
        Width of the moving mean [s]; 0 disables it.

    Returns
    -------
    ALatRise
        ``t_zero_s`` is the extrapolated 0 g time, t_10 - 0.125 (t_90 - t_10).
    """
    a = log.channel("a_lat_g")
    if a is None:
        raise DampvizError(f"log {log.source!r} has no a_lat_g channel; v_zone cannot come from "
                           f"its lateral acceleration (use the roll default or a value)")
    if not (np.isfinite(smooth_s) and smooth_s >= 0):
        raise DampvizError(f"smooth_s must be >= 0 s, got {smooth_s}")
    t = log.time_s
    ok = np.isfinite(a)
    if ok.sum() < 3:
        raise DampvizError(f"log {log.source!r}: a_lat_g has fewer than 3 valid samples")
    t, a = t[ok], a[ok]
    s = _moving_mean(t, a, float(smooth_s))
    k = int(np.argmax(np.abs(s)))
    peak = float(abs(s[k]))
    if peak == 0:
        raise DampvizError(f"log {log.source!r}: a_lat_g is zero throughout")
    y = s[:k + 1] * np.sign(s[k])                   # positive toward the peak

    def crossing(level):
        below = np.flatnonzero(y[:k] < level)
        if below.size == 0:
            raise DampvizError(f"log {log.source!r}: a_lat_g does not build up from below "
                               f"{level:.3g} g before its peak of {peak:.3g} g at t = "
                               f"{t[k]:.3f} s; the rise time is undefined")
        j = int(below[-1])
        return t[j] + (level - y[j]) * (t[j + 1] - t[j]) / (y[j + 1] - y[j])

    t10 = crossing(0.1 * peak)
    t90 = crossing(0.9 * peak)
    rise = (t90 - t10) / 0.8
    return ALatRise(a_lat_max_g=peak, t_rise_s=float(rise), t_peak_s=float(t[k]),
                    t_zero_s=float(t10 - 0.125 * (t90 - t10)), smooth_s=float(smooth_s))


def zone_from_a_lat(log, car=None, smooth_s=0.2, mass="total"):
    """v_zone per axle from the log's own a_lat peak and rise time, by section 6.1's method.

    Parameters
    ----------
    log : DamperLog
        Must have an ``a_lat_g`` channel [g].
    car : Vehicle, optional
        Vehicle for eqs. 6.7-6.15; default the thesis' V8 Supercar.
    smooth_s : float
        Moving-mean width applied to a_lat before the peak and rise are found [s].
    mass : {"total", "sprung"}
        Mass in eq. 6.7 (see :func:`dampviz.roll.roll_gradient_rad_per_g`).

    Returns
    -------
    ALatRise
        With ``zone_front_m_s`` / ``zone_rear_m_s`` [m/s at the damper] filled in from
        :func:`dampviz.roll.roll_damper_velocity`.
    """
    from .roll import roll_damper_velocity
    from .vehicle import Vehicle
    r = a_lat_rise(log, smooth_s=smooth_s)
    rv = roll_damper_velocity(car if car is not None else Vehicle.v8_supercar(),
                              a_lat_max_g=r.a_lat_max_g, t_rise_s=r.t_rise_s, mass=mass)
    return ALatRise(**{**r.__dict__, "zone_front_m_s": float(rv.damper_velocity_front_m_s),
                       "zone_rear_m_s": float(rv.damper_velocity_rear_m_s)})


def _pair(v, what):
    if isinstance(v, (tuple, list)):
        if len(v) != 2:
            raise DampvizError(f"{what} must be a value or (bump, rebound), got {v}")
        b, r = float(v[0]), float(v[1])
    else:
        b = r = float(v)
    for x in (b, r):
        if not (np.isfinite(x) and x > 0):
            raise DampvizError(f"{what} must be > 0 m/s at the damper, got {v}")
    return b, r


def resolve_zones(zone_m_s=None, log=None, car=None, dampers=None, corners=CORNERS):
    """v_zone per corner: ``{corner: (v_bump_m_s, v_rebound_m_s, source)}`` at the damper.

    Parameters
    ----------
    zone_m_s : None, "roll", "a_lat", "knee", float, (bump, rebound) or dict
        None / "roll": section 6.1 roll velocity of ``car`` (:func:`default_zone_m_s`).
        "a_lat": the same method on the log's own a_lat (:func:`zone_from_a_lat`).
        "knee": each damper's knee velocities (``dampers``: a Setup, or a dict corner or axle ->
        Damper at the damper). A number [m/s] for all corners, or a dict keyed by "front"/"rear"
        or corner with numbers or (bump, rebound) pairs.
    log : DamperLog, optional
        Needed for "a_lat".
    car : Vehicle, optional
        For "roll" and "a_lat" (default the thesis car).
    dampers : Setup or dict, optional
        For "knee".
    """
    out = {}
    if zone_m_s is None or (isinstance(zone_m_s, str) and zone_m_s == "roll"):
        z = default_zone_m_s(car)
        for c in corners:
            out[c] = (z[AXLE[c]], z[AXLE[c]], "roll velocity, section 6.1")
        return out
    if isinstance(zone_m_s, str):
        if zone_m_s == "a_lat":
            if log is None:
                raise DampvizError("zone_m_s='a_lat' needs the log")
            r = zone_from_a_lat(log, car)
            for c in corners:
                z = r.zone_front_m_s if AXLE[c] == "front" else r.zone_rear_m_s
                out[c] = (z, z, f"roll velocity from the log's a_lat ({r.a_lat_max_g:.2f} g in "
                                f"{r.t_rise_s:.2f} s), section 6.1")
            return out
        if zone_m_s == "knee":
            if dampers is None:
                raise DampvizError("zone_m_s='knee' needs dampers= (a Setup or dict corner -> "
                                   "Damper at the damper)")
            for c in corners:
                if hasattr(dampers, "corner"):
                    d = dampers.corner(c).damper_at_damper
                elif isinstance(dampers, Mapping):
                    d = dampers.get(c, dampers.get(AXLE[c]))
                else:
                    raise DampvizError(f"dampers must be a Setup or a dict, got "
                                       f"{type(dampers).__name__}")
                if d is None or not hasattr(d, "v_knee_bump"):
                    raise DampvizError(f"dampers has no Damper for {c}")
                out[c] = (*_pair((d.v_knee_bump, d.v_knee_rebound), f"knee of {c}"),
                          "damper knee")
            return out
        raise DampvizError(f"zone_m_s must be None, 'roll', 'a_lat', 'knee', a number or a dict, "
                           f"got {zone_m_s!r}")
    if isinstance(zone_m_s, Mapping):
        for c in corners:
            v = zone_m_s.get(c, zone_m_s.get(AXLE[c]))
            if v is None:
                raise DampvizError(f"zone_m_s has no value for {c} (keys {list(zone_m_s)}); "
                                   f"give 'front'/'rear' or corner keys")
            out[c] = (*_pair(v, f"zone_m_s[{c}]"), "given")
        return out
    b, r = _pair(zone_m_s, "zone_m_s")
    return {c: (b, r, "given") for c in corners}


# ------------------------------------------------------------------------------------------
# results
# ------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)                 # holds arrays
class NormalFit:
    """Normal distribution fitted to the time-weighted velocities (moments = MLE).

    ``percent``: its share per histogram bin [%] (the end bins take the tails) for the overlay;
    ``ls_bump_pct``/``ls_rebound_pct``: its zone shares; ``misfit_pct``: half the sum of
    |histogram - normal| [percentage points] (0 = a perfect bell).
    """

    mean_m_s: float
    std_m_s: float
    percent: np.ndarray
    ls_bump_pct: float
    ls_rebound_pct: float
    misfit_pct: float

    def pdf_per_m_s(self, v_m_s):
        """Density of the fit [1/(m/s)] at ``v_m_s`` [m/s] (for a smooth overlay curve)."""
        v = np.asarray(v_m_s, dtype=float)
        if not self.std_m_s > 0:
            return np.zeros_like(v)
        z = (v - self.mean_m_s) / self.std_m_s
        return np.exp(-0.5 * z * z) / (self.std_m_s * math.sqrt(2 * math.pi))


@dataclass(frozen=True, eq=False)                 # holds arrays
class CornerHistogram:
    """Histogram and zone shares of one corner's damper velocity (at the damper, bump +).

    Attributes
    ----------
    corner, axle : str
    centres_m_s, edges_m_s : ndarray
        Bin centres [m/s]; edges [m/s] (len + 1) with the nominal outer edges; the end bins also
        hold everything beyond them (``end_bins_gather`` is True).
    percent : ndarray
        Share of time per bin [%], sums to 100 (per sample for ``counting="thesis"``).
    beyond_low_pct, beyond_high_pct : float
        Share beyond the nominal outer edges, included in the end bins [%].
    ls_bump_pct, ls_rebound_pct, hs_bump_pct, hs_rebound_pct : float
        Zone shares [%], sum to 100. ``zero_pct`` is the share with v == 0 exactly (split half
        and half between the LS zones).
    v_zone_bump_m_s, v_zone_rebound_m_s : float
        Zone limits at the damper [m/s]; ``zone_source`` says where they came from.
    mean_m_s, median_m_s, std_m_s, rms_m_s : float
        Time-weighted statistics [m/s].
    skewness : float
        Time-weighted skewness m3 / m2^1.5 [-].
    bump_rebound_ratio : float
        Time in bump / time in rebound [-] (v == 0 split half and half).
    normal : NormalFit
    total_time_s : float
        Time covered by the values used [s]; ``n_values`` their number.
    method, counting : str
    verdict : CornerVerdict or None
    """

    corner: str
    axle: str
    centres_m_s: np.ndarray
    edges_m_s: np.ndarray
    percent: np.ndarray
    beyond_low_pct: float
    beyond_high_pct: float
    ls_bump_pct: float
    ls_rebound_pct: float
    hs_bump_pct: float
    hs_rebound_pct: float
    zero_pct: float
    v_zone_bump_m_s: float
    v_zone_rebound_m_s: float
    zone_source: str
    mean_m_s: float
    median_m_s: float
    std_m_s: float
    rms_m_s: float
    skewness: float
    bump_rebound_ratio: float
    normal: NormalFit
    total_time_s: float
    n_values: int
    method: str
    counting: str
    verdict: CornerVerdict | None = None
    end_bins_gather: bool = True

    @property
    def v_zone_m_s(self):
        """The zone limit [m/s] (bump side; equal to the rebound side unless set apart)."""
        return self.v_zone_bump_m_s

    @property
    def end_bin_note(self):
        """Text for the plot: the end bins hold everything beyond the range."""
        lo = self.edges_m_s[1] * 1e3
        hi = self.edges_m_s[-2] * 1e3
        return (f"end bins include all v < {lo:g} mm/s ({self.percent[0]:.2f} %) and "
                f"v >= {hi:g} mm/s ({self.percent[-1]:.2f} %)")

    @property
    def overflow_bins(self):
        """Boolean mask of the bins that also gather everything beyond the range (both ends)."""
        m = np.zeros(self.centres_m_s.size, dtype=bool)
        if self.end_bins_gather and m.size:
            m[0] = m[-1] = True
        return m

    @property
    def bin_labels_mm_s(self):
        """A label per bin [mm/s]: the centre, and "< x" / ">= x" for the overflow bins."""
        lab = [f"{c * 1e3:g}" for c in self.centres_m_s]
        if self.end_bins_gather and lab:
            lab[0] = f"< {self.edges_m_s[1] * 1e3:g}"
            lab[-1] = f">= {self.edges_m_s[-2] * 1e3:g}"
        return lab

    @property
    def shares(self):
        """The four zone shares as a dict [%]."""
        return {"ls_bump_pct": self.ls_bump_pct, "ls_rebound_pct": self.ls_rebound_pct,
                "hs_bump_pct": self.hs_bump_pct, "hs_rebound_pct": self.hs_rebound_pct}


@dataclass(frozen=True, eq=False)
class HistogramSet(CornerMapping):
    """Mapping corner -> :class:`CornerHistogram` with the settings used."""

    corners: dict
    method: str
    counting: str
    bin_m_s: float
    range_m_s: float
    windows: tuple
    source: str = ""
    selection: str = "whole log"
    included_s: float = math.nan
    total_s: float = math.nan

    @property
    def included_text(self):
        """What the histograms include, e.g. "41.2 s of 75.0 s"."""
        return f"{self.included_s:.1f} s of {self.total_s:.1f} s"

    @property
    def bins_m_s(self):
        """corner -> (bin width, range) [m/s at the damper]."""
        return {c: (float(h.edges_m_s[1] - h.edges_m_s[0]), float(-h.centres_m_s[0]))
                for c, h in self.corners.items()}


def histogram_bins(bin_m_s=0.004, range_m_s=0.290):
    """Bin centres and nominal edges [m/s]: centres -range, -range + bin, ..., +range (B.5).

    ``2*range/bin`` must be a whole number. The default gives 146 centres -290 ... 290 mm/s and
    an edge at 0.

    Parameters
    ----------
    bin_m_s : float
        Bin width, damper velocity at the damper [m/s], > 0 (B.5: 0.004).
    range_m_s : float
        Centre of the outermost bins [m/s], > 0 (B.5: 0.290); the end bins also gather all
        values beyond.

    Returns
    -------
    centres, edges : ndarray
        Bin centres (n,) and nominal edges (n + 1,) [m/s].
    """
    if not (np.isfinite(bin_m_s) and bin_m_s > 0):
        raise DampvizError(f"bin_m_s must be > 0 m/s, got {bin_m_s}")
    if not (np.isfinite(range_m_s) and range_m_s > 0):
        raise DampvizError(f"range_m_s must be > 0 m/s, got {range_m_s}")
    n = 2.0 * range_m_s / bin_m_s
    k = int(round(n))
    if k < 2 or abs(n - k) > 1e-6 * max(1.0, n):
        raise DampvizError(f"2*range_m_s/bin_m_s must be a whole number >= 2 (centres from "
                           f"-range to +range in steps of bin), got {n:g}")
    # edges bin*(j - (k+1)/2): symmetric, and exactly 0 in the middle when k+1 is even
    edges = bin_m_s * (np.arange(k + 2) - (k + 1) / 2.0)
    centres = 0.5 * (edges[:-1] + edges[1:])
    return centres, edges


def _wmedian(v, w, idx, nb):
    """Weighted median; only the values of the histogram bin holding the 50 % point are sorted.

    Where the cumulative weight reaches exactly one half between two values, their midpoint.
    """
    bw = np.bincount(idx, weights=w, minlength=nb)
    cum = np.cumsum(bw)
    half = 0.5 * cum[-1]
    j = min(int(np.searchsorted(cum, half, side="left")), nb - 1)
    while bw[j] == 0 and j < nb - 1:
        j += 1
    before = cum[j - 1] if j > 0 else 0.0
    m = idx == j
    vs, ws = v[m], w[m]
    o = np.argsort(vs)
    vs = vs[o]
    c = before + np.cumsum(ws[o])
    k = min(int(np.searchsorted(c, half, side="left")), vs.size - 1)
    if np.isclose(c[k], half, rtol=1e-12, atol=0):
        if k + 1 < vs.size:
            return 0.5 * float(vs[k] + vs[k + 1])
        later = v[idx > j]
        if later.size:
            return 0.5 * float(vs[k] + later.min())
    return float(vs[k])


def _bin_index(inner, v):
    """``np.searchsorted(inner, v, side="right")`` for equally spaced ``inner`` edges, by
    arithmetic (5x faster on a long log) with one correction step, so values on an edge land
    exactly as searchsorted puts them."""
    nb = inner.size + 1
    if inner.size < 2:
        return np.searchsorted(inner, v, side="right")
    step = (inner[-1] - inner[0]) / (inner.size - 1)
    k = np.floor((v - inner[0]) / step).astype(np.int64) + 1
    np.clip(k, 0, nb - 1, out=k)
    low = (k > 0) & (v < inner[np.maximum(k - 1, 0)])
    k[low] -= 1
    high = (k < nb - 1) & (v >= inner[np.minimum(k, nb - 2)])
    k[high] += 1
    return k


@numba.njit(cache=True)
def _time_pass(v, w, inner, j0, lo_edge, hi_edge, zb, zr):
    """Bins, zone sums and raw sums of time-weighted velocities in one pass.

    The bin of each value is ``searchsorted(inner, v, side="right")`` (arithmetic with the
    correction of :func:`_bin_index`); v == 0 on the edge ``inner[j0]`` counts half to each
    side. Returns (bin index, weight per bin, sums): total, w(v == 0), LS bump (0 < v <= zb),
    LS rebound (-zr <= v < 0), HS bump (v > zb), HS rebound (v < -zr), beyond low
    (v < lo_edge), beyond high (v >= hi_edge), sum w v, sum w v^2, w(v > 0), w(v < 0).
    """
    n = v.size
    nb = inner.size + 1
    idx = np.empty(n, np.int64)
    ww = np.zeros(nb)
    s = np.zeros(12)
    step = (inner[-1] - inner[0]) / (inner.size - 1) if inner.size > 1 else 1.0
    for i in range(n):
        x = v[i]
        wi = w[i]
        if inner.size > 1:
            k = int(np.floor((x - inner[0]) / step)) + 1
            if k < 0:
                k = 0
            elif k > nb - 1:
                k = nb - 1
            if k > 0 and x < inner[k - 1]:
                k -= 1
            elif k < nb - 1 and x >= inner[k]:
                k += 1
        else:
            k = 1 if inner.size == 1 and x >= inner[0] else 0
        idx[i] = k
        s[0] += wi
        if x == 0.0:
            s[1] += wi
            if j0 >= 0:
                ww[j0] += 0.5 * wi
                ww[j0 + 1] += 0.5 * wi
            else:
                ww[k] += wi
        else:
            ww[k] += wi
            if x > 0.0:
                s[10] += wi
                if x <= zb:
                    s[2] += wi
                else:
                    s[4] += wi
            else:
                s[11] += wi
                if x >= -zr:
                    s[3] += wi
                else:
                    s[5] += wi
        if x < lo_edge:
            s[6] += wi
        elif x >= hi_edge:
            s[7] += wi
        s[8] += wi * x
        s[9] += wi * x * x
    return idx, ww, s


@numba.njit(cache=True)
def _central_moments(v, w, mu):
    """sum w (v - mu)^2 and sum w (v - mu)^3."""
    m2 = 0.0
    m3 = 0.0
    for i in range(v.size):
        d = v[i] - mu
        m2 += w[i] * d * d
        m3 += w[i] * d * d * d
    return m2, m3


def _window_weights(a, b, windows):
    """Length of [a_i, b_i] inside the union of ``windows`` [s]: F(b) - F(a), F(x) being the
    measure of the union below x (piecewise linear), so many windows cost one interpolation."""
    win = sorted((float(w0), float(w1)) for w0, w1 in windows if w1 > w0)
    merged = []
    for w0, w1 in win:
        if merged and w0 <= merged[-1][1]:
            merged[-1] = (merged[-1][0], max(merged[-1][1], w1))
        else:
            merged.append((w0, w1))
    if not merged:
        return np.zeros_like(a)
    w = np.asarray(merged)
    length = w[:, 1] - w[:, 0]
    cum = np.concatenate([[0.0], np.cumsum(length)])
    xs = np.column_stack([w[:, 0], w[:, 1]]).ravel()
    ys = np.column_stack([cum[:-1], cum[1:]]).ravel()
    return np.clip(np.interp(b, xs, ys) - np.interp(a, xs, ys), 0.0, None)


def _corner_hist(corner, v, w, zb, zr, zsrc, centres, edges, method, counting):
    inner = edges[1:-1]
    nb = centres.size
    total = float(w.sum())
    if not total > 0:
        raise DampvizError(f"corner {corner}: no valid velocity values in the selection "
                           f"(all NaN or zero time)")
    if counting == "thesis":
        vm = v * 1e3                                  # the script works in mm/s
        zbm = round(zb * 1e3, 9)
        zrm = round(zr * 1e3, 9)
        b_mm = round((edges[1] - edges[0]) * 1e3, 9)
        e_mm = b_mm * (np.arange(1, nb) - nb / 2.0)   # hist(vel, -290:4:290): integer edges
        idx = np.searchsorted(e_mm, vm, side="right")  # lower edge inclusive (histc)
        cnt = np.bincount(idx, minlength=nb).astype(float)
        # hist(vel, lsb) bin 2 is 0 <= v < v_zone; hist(vel, lsr) bin 2 is -v_zone <= v < 0
        ls_b = np.count_nonzero((vm >= 0.0) & (vm < zbm))
        ls_r = np.count_nonzero((vm >= -zrm) & (vm < 0.0))
        hs_b = np.count_nonzero(vm >= zbm)
        hs_r = np.count_nonzero(vm < -zrm)
        n = float(vm.size)
        percent = cnt / n * 100.0
        zones = np.array([ls_b, ls_r, hs_b, hs_r], float) / n * 100.0
        zero = np.count_nonzero(vm == 0) / n * 100.0
        lo_edge, hi_edge = edges[0] * 1e3, edges[-1] * 1e3
        beyond = (np.count_nonzero(vm < lo_edge) / n * 100.0,
                  np.count_nonzero(vm >= hi_edge) / n * 100.0)
    if counting == "thesis":
        wt = np.ones_like(v)
        mu = float(np.average(v, weights=wt))
        d = v - mu
        m2 = float(np.average(d * d, weights=wt))
        m3 = float(np.average(d * d * d, weights=wt))
        med = _wmedian(v, wt, np.searchsorted(inner, v, side="right"), nb)
        rms = math.sqrt(float(np.average(v * v, weights=wt)))
        t_pos = float(wt[v > 0].sum()) + 0.5 * float(wt[v == 0].sum())
        t_neg = float(wt[v < 0].sum()) + 0.5 * float(wt[v == 0].sum())
    else:
        # one compiled pass for the bins, zones and sums, one for the central moments
        j0 = np.flatnonzero(inner == 0.0)
        idx, ww, s = _time_pass(v, w, inner, int(j0[0]) if j0.size else -1,
                                float(edges[0]), float(edges[-1]), float(zb), float(zr))
        tot = s[0]
        percent = ww / tot * 100.0
        w0 = s[1]
        zones = np.array([s[2] + w0 / 2.0, s[3] + w0 / 2.0, s[4], s[5]]) / tot * 100.0
        zero = w0 / tot * 100.0
        beyond = (s[6] / tot * 100.0, s[7] / tot * 100.0)
        mu = s[8] / tot
        m2, m3 = (x / tot for x in _central_moments(v, w, mu))
        med = _wmedian(v, w, idx, nb)
        rms = math.sqrt(max(s[9] / tot, 0.0))
        t_pos = s[10] + 0.5 * w0
        t_neg = s[11] + 0.5 * w0
    sd = math.sqrt(m2)
    skew = m3 / m2 ** 1.5 if m2 > 0 else math.nan
    ratio = t_pos / t_neg if t_neg > 0 else math.inf
    if sd > 0:
        cdf = ndtr((np.concatenate([[-np.inf], edges[1:-1], [np.inf]]) - mu) / sd)
        npct = np.diff(cdf) * 100.0
        n_lsb = float(ndtr((zb - mu) / sd) - ndtr(-mu / sd)) * 100.0
        n_lsr = float(ndtr(-mu / sd) - ndtr((-zr - mu) / sd)) * 100.0
    else:
        npct = np.zeros(nb)
        npct[min(int(np.searchsorted(inner, mu, side="right")), nb - 1)] = 100.0
        n_lsb = n_lsr = math.nan
    normal = NormalFit(mean_m_s=mu, std_m_s=sd, percent=npct, ls_bump_pct=n_lsb,
                       ls_rebound_pct=n_lsr, misfit_pct=float(0.5 * np.abs(percent - npct).sum()))
    return CornerHistogram(
        corner=corner, axle=AXLE[corner], centres_m_s=centres, edges_m_s=edges, percent=percent,
        beyond_low_pct=beyond[0], beyond_high_pct=beyond[1], ls_bump_pct=float(zones[0]),
        ls_rebound_pct=float(zones[1]), hs_bump_pct=float(zones[2]),
        hs_rebound_pct=float(zones[3]), zero_pct=float(zero), v_zone_bump_m_s=zb,
        v_zone_rebound_m_s=zr, zone_source=zsrc, mean_m_s=mu, median_m_s=med, std_m_s=sd,
        rms_m_s=rms, skewness=skew, bump_rebound_ratio=ratio, normal=normal,
        total_time_s=total if counting != "thesis" else float(v.size), n_values=int(v.size),
        method=method, counting=counting)


def _targets_for(targets, corner):
    if targets is None:
        return None
    if isinstance(targets, HistogramTargets):
        return targets
    if isinstance(targets, Mapping):
        if corner in targets:
            return targets[corner]
        return targets.get(AXLE[corner])
    raise DampvizError(f"targets must be HistogramTargets, a dict axle/corner -> "
                       f"HistogramTargets or None, or None; got {type(targets).__name__}")


def damper_histogram(log, method="forward", zone_m_s=None, bin_m_s=0.004, range_m_s=0.290, *,
                     counting="time", corners=CORNERS, lap=None, segment=None, t_range_s=None,
                     car=None, dampers=None, targets="default", sensitivity=None,
                     window_ms=25.0, polyorder=2, max_gap_s=None, velocity=None,
                     min_speed_kmh=None, exclude_s=None):
    """Damper velocity histograms and zone shares per corner (section 6.3, Appendix B.5).

    Parameters
    ----------
    log : DamperLog
        Positions at the damper [m], bump positive.
    method : {"forward", "central", "savgol", "logged"}
        Velocity method (:func:`dampviz.velocity.damper_velocity`).
    zone_m_s : see :func:`resolve_zones`
        v_zone at the damper [m/s]; default the section 6.1 roll velocity (15.2 / 24.1 mm/s).
    bin_m_s, range_m_s : float or dict
        Bin width and the centre of the outermost bins [m/s] (B.5: 0.004 and 0.290); a dict
        keyed by "front"/"rear" (or corner) sets them per axle (see :func:`histogram_bins`).
    counting : {"time", "thesis"}
        "time": time-weighted shares (the default). "thesis": B.5 exactly (per sample; forward
        difference only).
    corners : sequence of str
    lap, segment, t_range_s, min_speed_kmh, exclude_s
        Selection (see :meth:`DamperLog.windows`; ``min_speed_kmh`` [km/h] leaves out the
        time below that vehicle speed, ``exclude_s`` a list of (start, end) [s] ranges, e.g. an
        accepted :func:`dampviz.trim.propose_trim`): the weights are the parts of each
        value's time span inside the selection.
    car : Vehicle, optional
        For the roll / a_lat zone.
    dampers : Setup or dict, optional
        For ``zone_m_s="knee"``.
    targets : "default", None, HistogramTargets or dict axle/corner -> HistogramTargets or None
        "default": the front rule of section 6.3 and no rule for the rear.
    sensitivity : dict, optional
        Measured change per click harder (see :func:`histogram_verdict`).
    window_ms, polyorder, max_gap_s
        Passed to :func:`dampviz.velocity.damper_velocity`.
    velocity : DataFrame, optional
        A precomputed :func:`damper_velocity` result to reuse.

    Returns
    -------
    HistogramSet
        Mapping corner -> :class:`CornerHistogram` (with ``.verdict``); ``included_s`` /
        ``total_s`` say how much of the log the selection holds ("41.2 s of 75.0 s").
    """
    if counting not in ("time", "thesis"):
        raise DampvizError(f"counting must be 'time' or 'thesis', got {counting!r}")
    if method not in VELOCITY_METHODS:
        raise DampvizError(f"method must be one of {VELOCITY_METHODS}, got {method!r}")
    if counting == "thesis" and method != "forward":
        raise DampvizError(f"counting='thesis' reproduces Appendix B.5, which uses the forward "
                           f"difference; got method={method!r}")
    corners = tuple(corners)
    bad = [c for c in corners if c not in CORNERS]
    if bad:
        raise DampvizError(f"corners must be among {CORNERS}, got {bad}")
    bins = {}
    for c in corners:
        try:
            bins[c] = histogram_bins(_per_corner(bin_m_s, c, "bin_m_s"),
                                     _per_corner(range_m_s, c, "range_m_s"))
        except DampvizError as exc:
            if not (isinstance(bin_m_s, Mapping) or isinstance(range_m_s, Mapping)):
                raise
            raise DampvizError(f"{AXLE[c]} axle ({c}): {exc}") from None
    zones = resolve_zones(zone_m_s, log=log, car=car, dampers=dampers, corners=corners)
    tg_all = DEFAULT_TARGETS if isinstance(targets, str) and targets == "default" else targets
    if isinstance(targets, str) and targets != "default":
        raise DampvizError(f"targets must be 'default', None, HistogramTargets or a dict, got "
                           f"{targets!r}")
    windows = tuple(log.windows(lap=lap, segment=segment, t_range_s=t_range_s,
                                min_speed_m_s=(None if min_speed_kmh is None
                                               else float(min_speed_kmh) / 3.6),
                                exclude_s=exclude_s))
    if not windows:
        raise DampvizError(f"log {log.source!r}: the selection lap={lap!r} segment={segment!r} "
                           f"t_range_s={t_range_s!r} is empty")
    if velocity is None:
        velocity = damper_velocity(log, method=method, window_ms=window_ms, polyorder=polyorder,
                                   max_gap_s=(np.inf if counting == "thesis" and max_gap_s is None
                                              else max_gap_s), corners=corners)
    out = {}
    t = velocity.index.to_numpy(dtype=float)
    if counting == "thesis":
        inside = np.zeros(t.size, dtype=bool)
        for w0, w1 in windows:
            inside |= (t >= w0) & (t <= w1)
        w_all = inside.astype(float)
    else:
        w_all = _window_weights(velocity["t_start_s"].to_numpy(), velocity["t_end_s"].to_numpy(),
                                windows)
    for c in corners:
        v = velocity[c].to_numpy(dtype=float).copy()
        if counting == "thesis":
            v[-1] = 0.0                                   # B.5: vel(tot) = 0
        m = (w_all > 0) & np.isfinite(v)
        zb, zr, src = zones[c]
        h = _corner_hist(c, v[m], w_all[m], zb, zr, src, *bins[c], method, counting)
        verdict = histogram_verdict(h, _targets_for(tg_all, c), sensitivity)
        out[c] = _with(h, verdict=verdict)
    return HistogramSet(corners=out, method=method, counting=counting,
                        bin_m_s=_uniform_or_axle(bin_m_s), range_m_s=_uniform_or_axle(range_m_s),
                        windows=windows, source=log.source,
                        selection=selection_text(lap, segment, t_range_s, min_speed_kmh, exclude_s),
                        included_s=float(sum(b - a for a, b in windows)),
                        total_s=float(log.duration_s))


def _per_corner(value, corner, what):
    """A float, or the entry of a dict keyed by corner or axle, for ``corner``."""
    if isinstance(value, Mapping):
        v = value.get(corner, value.get(AXLE[corner]))
        if v is None:
            raise DampvizError(f"{what} has no value for {corner} (keys {list(value)}); give "
                               f"'front'/'rear' or corner keys")
        return float(v)
    return float(value)


def _uniform_or_axle(value):
    """A float stays a float; a dict is kept as {key: float}."""
    if isinstance(value, Mapping):
        return {str(k): float(v) for k, v in value.items()}
    return float(value)


def _with(obj, **changes):
    import dataclasses
    return dataclasses.replace(obj, **changes)


def damper_histograms_by_lap(log, **kwargs):
    """:func:`damper_histogram` for each lap of ``log.laps``: dict lap name -> HistogramSet."""
    if log.laps is None or len(log.laps) == 0:
        raise DampvizError(f"log {log.source!r} has no laps (no beacon markers / lap channel)")
    return {str(n): damper_histogram(log, lap=i, **kwargs)
            for i, n in enumerate(log.laps["name"])}


def damper_histograms_by_segment(log, by="name", **kwargs):
    """:func:`damper_histogram` per track segment: dict name (or kind) -> HistogramSet.

    ``by="kind"`` groups the segments by their ``kind`` column (e.g. "corner", "straight").
    """
    if log.segments is None or len(log.segments) == 0:
        raise DampvizError(f"log {log.source!r} has no segments (only the simulated lap has "
                           f"them, from the track file)")
    if by not in ("name", "kind"):
        raise DampvizError(f"by must be 'name' or 'kind', got {by!r}")
    if by == "kind" and "kind" not in log.segments.columns:
        raise DampvizError(f"log {log.source!r}: segments have no 'kind' column")
    keys = list(dict.fromkeys(log.segments[by].astype(str)))
    return {k: damper_histogram(log, segment=k, **kwargs) for k in keys}


# ------------------------------------------------------------------------------------------
# comparison
# ------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)                 # holds arrays
class CornerComparison:
    """Two histograms of one corner: ``diff_percent`` = b - a per bin [percentage points];
    ``zone_diff_pct`` and ``stat_diff`` hold b - a of the zone shares and statistics."""

    corner: str
    centres_m_s: np.ndarray
    percent_a: np.ndarray
    percent_b: np.ndarray
    diff_percent: np.ndarray
    zone_diff_pct: dict
    stat_diff: dict
    a: CornerHistogram
    b: CornerHistogram


@dataclass(frozen=True, eq=False)
class HistogramComparison(CornerMapping):
    """Mapping corner -> :class:`CornerComparison` with the two labels."""

    corners: dict
    label_a: str
    label_b: str


def compare_histograms(a, b, label_a="A", label_b="B"):
    """Overlay and difference of two :class:`HistogramSet` with the same bins (b - a)."""
    if any(not np.array_equal(a[c].centres_m_s, b[c].centres_m_s) for c in a if c in b):
        raise DampvizError(f"histograms {label_a!r} and {label_b!r} have different bins "
                           f"(bin_m_s {a.bin_m_s} vs {b.bin_m_s}, range_m_s {a.range_m_s} vs "
                           f"{b.range_m_s}); compute both with the same bins")
    out = {}
    for c in a:
        if c not in b:
            continue
        ha, hb = a[c], b[c]
        out[c] = CornerComparison(
            corner=c, centres_m_s=ha.centres_m_s, percent_a=ha.percent, percent_b=hb.percent,
            diff_percent=hb.percent - ha.percent,
            zone_diff_pct={k: hb.shares[k] - ha.shares[k] for k in ha.shares},
            stat_diff={k: getattr(hb, k) - getattr(ha, k)
                       for k in ("mean_m_s", "median_m_s", "std_m_s", "rms_m_s", "skewness",
                                 "bump_rebound_ratio")},
            a=ha, b=hb)
    if not out:
        raise DampvizError("the two histogram sets have no corner in common")
    return HistogramComparison(corners=out, label_a=label_a, label_b=label_b)


def compare_logs(log_a, log_b, label_a=None, label_b=None, **kwargs):
    """Histograms of two logs (or two simulated setups) with the same settings, compared."""
    ha = damper_histogram(log_a, **kwargs)
    hb = damper_histogram(log_b, **kwargs)
    return compare_histograms(ha, hb, label_a or log_a.source or "A",
                              label_b or log_b.source or "B")


# ------------------------------------------------------------------------------------------
# per-corner table
# ------------------------------------------------------------------------------------------
HISTOGRAM_TABLE_COLUMNS = ("corner", "ls_bump_pct", "hs_bump_pct", "ls_rebound_pct",
                           "hs_rebound_pct", "bump_rebound_ratio", "rms_mm_s", "skewness",
                           "included_s")


def histogram_table(hist):
    """One row per corner of a :class:`HistogramSet`: shares, ratio, RMS, skewness, time.

    Parameters
    ----------
    hist : HistogramSet

    Returns
    -------
    pandas.DataFrame
        Columns :data:`HISTOGRAM_TABLE_COLUMNS`: ``corner`` (FL, FR, RL, RR first, in that
        order), the LS/HS bump and rebound shares [% of the time], ``bump_rebound_ratio`` (time
        in bump / time in rebound [-]), ``rms_mm_s`` (RMS damper velocity at the damper
        [mm/s]), ``skewness`` [-] and ``included_s``: the time the histogram holds [s] (for
        ``counting="thesis"``, the selection's length).
    """
    if not isinstance(hist, HistogramSet):
        raise DampvizError(f"histogram_table needs a HistogramSet (from damper_histogram), got "
                           f"{type(hist).__name__}")
    rows = []
    for c in [k for k in CORNERS if k in hist.corners]:
        h = hist[c]
        inc = h.total_time_s if h.counting == "time" else hist.included_s
        rows.append((c, h.ls_bump_pct, h.hs_bump_pct, h.ls_rebound_pct, h.hs_rebound_pct,
                     h.bump_rebound_ratio, h.rms_m_s * 1e3, h.skewness, inc))
    return pd.DataFrame(rows, columns=list(HISTOGRAM_TABLE_COLUMNS))


def write_histogram_table_csv(hist, path=None, decimals=3):
    """Write :func:`histogram_table` as CSV (comma separated, header row, "." decimals).

    Parameters
    ----------
    hist : HistogramSet or DataFrame
        A histogram set, or a table from :func:`histogram_table`.
    path : str or PathLike, optional
        File to write; None returns the text only.
    decimals : int
        Decimals of the numbers.

    Returns
    -------
    str
        The CSV text (also written to ``path`` when given).
    """
    table = hist if isinstance(hist, pd.DataFrame) else histogram_table(hist)
    missing = [c for c in HISTOGRAM_TABLE_COLUMNS if c not in table.columns]
    if missing:
        raise DampvizError(f"histogram table lacks column(s) {missing}")
    text = table[list(HISTOGRAM_TABLE_COLUMNS)].to_csv(index=False, lineterminator="\n",
                                                       float_format=f"%.{int(decimals)}f")
    if path is not None:
        with open(path, "w", newline="", encoding="utf-8") as fh:
            fh.write(text)
    return text


# ------------------------------------------------------------------------------------------
# bands over road realisations
# ------------------------------------------------------------------------------------------
#: Confidence of the bands over road seeds [-] (two-sided Student-t interval of the mean).
BAND_CONFIDENCE = 0.95
#: The metrics a histogram band holds, per corner.
BAND_METRICS = ("ls_bump_pct", "ls_rebound_pct", "hs_bump_pct", "hs_rebound_pct",
                "ls_difference_pct", "skewness")


@dataclass(frozen=True)
class Band:
    """Mean of a metric over road realisations and the confidence interval of that mean.

    ``half_width`` = t_{(1+c)/2, n-1} * s / sqrt(n), s the sample standard deviation of the
    ``n`` values (one per road seed) and c the ``confidence``: the interval mean +-
    half_width covers the metric's mean over all roads of the class with probability c (for
    normally distributed values). With one value the half-width is 0 and the band is that
    value.

    Attributes
    ----------
    mean, half_width, std : float
        In the metric's unit.
    n : int
    confidence : float
    values : tuple of float
    """

    mean: float
    half_width: float
    std: float
    n: int
    confidence: float
    values: tuple

    @property
    def lo(self) -> float:
        """Lower end of the band."""
        return self.mean - self.half_width

    @property
    def hi(self) -> float:
        """Upper end of the band."""
        return self.mean + self.half_width

    def covers(self, x: float) -> bool:
        """True if ``x`` lies inside the band."""
        return self.lo <= x <= self.hi

    def text(self, fmt: str = ".1f", unit: str = "") -> str:
        """"19.6 ± 0.4 %" (or the value alone for one seed)."""
        if self.n < 2:
            return f"{self.mean:{fmt}}{unit}"
        return f"{self.mean:{fmt}} ± {self.half_width:{fmt}}{unit}"


def band_of(values, confidence: float = BAND_CONFIDENCE) -> Band:
    """The :class:`Band` of ``values`` (one per road seed).

    Parameters
    ----------
    values : sequence of float
        Finite values, at least one.
    confidence : float
        Two-sided confidence of the interval of the mean, in (0, 1) [-].
    """
    from scipy.stats import t as student_t

    x = np.asarray(list(values), dtype=float)
    if x.ndim != 1 or x.size < 1 or not np.all(np.isfinite(x)):
        raise DampvizError(f"a band needs one or more finite values, got {x.tolist()!r}")
    if not (isinstance(confidence, (int, float)) and 0.0 < confidence < 1.0):
        raise DampvizError(f"confidence must be in (0, 1), got {confidence!r}")
    n = int(x.size)
    mean = float(x.mean())
    if n < 2:
        return Band(mean, 0.0, 0.0, 1, float(confidence), tuple(x.tolist()))
    std = float(x.std(ddof=1))
    half = float(student_t.ppf(0.5 + 0.5 * confidence, n - 1) * std / math.sqrt(n))
    return Band(mean, half, std, n, float(confidence), tuple(x.tolist()))


@dataclass(frozen=True)
class BandCheck:
    """A target check on a band: ``status`` "pass" (the band lies inside the target band),
    "fail" (entirely outside it) or "marginal" (it straddles a limit)."""

    name: str
    band: Band
    lo: float
    hi: float
    status: str
    unit: str = "%"


@dataclass(frozen=True)
class BandVerdict:
    """The section 6.3 verdict of one corner over road realisations.

    ``status``: "fail" if any check's band lies outside its limits, else "marginal" if any
    straddles one, else "pass"; "no rule" without targets. With one seed every band is a
    single value and the statuses are the single lap's pass/fail.
    """

    corner: str
    status: str
    checks: tuple = ()
    note: str = ""

    def check(self, name):
        """The :class:`BandCheck` called ``name``."""
        for c in self.checks:
            if c.name == name:
                return c
        raise DampvizError(f"no check named {name!r}; have {[c.name for c in self.checks]}")


def _band_status(band: Band, lo: float, hi: float) -> str:
    if band.lo >= lo and band.hi <= hi:
        return "pass"
    if band.hi < lo or band.lo > hi:
        return "fail"
    return "marginal"


def band_verdict(corner: str, bands: Mapping, targets) -> BandVerdict:
    """Verdict of one corner's metric bands against the section 6.3 targets.

    Parameters
    ----------
    corner : str
    bands : dict
        Metric -> :class:`Band` (``ls_bump_pct``, ``ls_rebound_pct``, ``ls_difference_pct``,
        ``skewness``).
    targets : HistogramTargets or None
        None: "no rule".
    """
    if targets is None:
        return BandVerdict(corner=corner, status="no rule", note=NO_RULE)
    tg = targets
    limits = (("ls_bump_pct", tg.ls_bump_pct - tg.ls_bump_tol_pct,
               tg.ls_bump_pct + tg.ls_bump_tol_pct, "%"),
              ("ls_rebound_pct", tg.ls_rebound_pct - tg.ls_rebound_tol_pct,
               tg.ls_rebound_pct + tg.ls_rebound_tol_pct, "%"),
              ("ls_difference_pct", -tg.max_ls_difference_pct, tg.max_ls_difference_pct, "%"),
              ("skewness", -tg.max_abs_skewness, tg.max_abs_skewness, "-"))
    checks = tuple(BandCheck(name, bands[name], float(lo), float(hi),
                             _band_status(bands[name], lo, hi), unit)
                   for name, lo, hi, unit in limits)
    st = [c.status for c in checks]
    status = "fail" if "fail" in st else ("marginal" if "marginal" in st else "pass")
    n = checks[0].band.n
    note = (f"{tg.source}; over {n} road seeds, {100 * checks[0].band.confidence:.0f} % band "
            f"of the mean" if n > 1 else tg.source)
    return BandVerdict(corner=corner, status=status, checks=checks, note=note)


@dataclass(frozen=True, eq=False)
class HistogramBand:
    """Zone shares, skewness and verdicts of one setup over several road realisations.

    Attributes
    ----------
    corners : dict
        Corner -> metric -> :class:`Band` (:data:`BAND_METRICS`: the four zone shares [% of
        the lap], their LS difference [percentage points] and the skewness [-]).
    verdicts : dict
        Corner -> :class:`BandVerdict`.
    seeds : tuple of int
        The road seeds (one histogram set each).
    confidence : float
    histograms : tuple of HistogramSet
        One per seed, in ``seeds`` order.
    """

    corners: dict
    verdicts: dict
    seeds: tuple
    confidence: float
    histograms: tuple

    def band(self, corner: str, metric: str) -> Band:
        """The band of ``metric`` at ``corner``."""
        if corner not in self.corners:
            raise DampvizError(f"no corner {corner!r}; have {list(self.corners)}")
        if metric not in BAND_METRICS:
            raise DampvizError(f"metric must be one of {list(BAND_METRICS)}, got {metric!r}")
        return self.corners[corner][metric]


def histogram_band(histograms, seeds=None, targets="default",
                   confidence: float = BAND_CONFIDENCE) -> HistogramBand:
    """Bands of the zone shares and skewness over the histograms of several road realisations.

    Parameters
    ----------
    histograms : sequence of HistogramSet
        One per road seed, the same corners in each (:func:`damper_histogram` of each seed's
        simulated lap).
    seeds : sequence of int, optional
        Their seeds, for the record (default 0, 1, ...).
    targets : "default", None, HistogramTargets or dict axle/corner -> HistogramTargets
        As :func:`damper_histogram`.
    confidence : float
        Of the bands (:func:`band_of`).

    Returns
    -------
    HistogramBand
    """
    hists = tuple(histograms)
    if not hists or not all(isinstance(h, HistogramSet) for h in hists):
        raise DampvizError("histogram_band needs one or more HistogramSets (one per road seed)")
    seeds = tuple(range(len(hists))) if seeds is None else tuple(int(s) for s in seeds)
    if len(seeds) != len(hists):
        raise DampvizError(f"{len(seeds)} seeds for {len(hists)} histogram sets")
    corners = [c for c in hists[0].corners]
    if any(list(h.corners) != corners for h in hists):
        raise DampvizError("the histogram sets hold different corners")
    tg_all = DEFAULT_TARGETS if isinstance(targets, str) and targets == "default" else targets
    out, verdicts = {}, {}
    for c in corners:
        vals = {m: [] for m in BAND_METRICS}
        for h in hists:
            hc = h[c]
            for m in BAND_METRICS:
                vals[m].append(hc.ls_bump_pct - hc.ls_rebound_pct if m == "ls_difference_pct"
                               else getattr(hc, m))
        out[c] = {m: band_of(v, confidence) for m, v in vals.items()
                  if np.all(np.isfinite(v))}
        if len(out[c]) < len(BAND_METRICS):
            raise DampvizError(f"corner {c}: a metric is not finite on some seed (a stationary "
                               f"damper has no skewness)")
        verdicts[c] = band_verdict(c, out[c], _targets_for(tg_all, c))
    return HistogramBand(corners=out, verdicts=verdicts, seeds=seeds,
                         confidence=float(confidence), histograms=hists)
