"""Damper travel: time-weighted travel histograms per corner at the damper, and bump-stop contact (time and count).

Travel
    The damper travel of a corner is its logged position **at the damper** minus its **static
    position**, bump (compression) positive [m]. Each sample stands for its own time (from the
    midpoint of its previous interval to the midpoint of its next, not across a dropout, cut to
    the selection), so the histogram's shares are shares of **time** also on uneven logs.
Static position (``reference``)
    ``"logged"`` (default)
        The log's zero is the static ride position. This is what loggers zeroed on the setup pad
        record, and dampviz's simulated lap. When the log holds the car standing still and its
        dampers then sit more than 2 mm from zero, the result says so (``notes``).
    ``"stationary"``
        Per corner, the median position while the car stands still: the stretches that
        :func:`dampviz.trim.propose_trim` finds from the dampers' own activity (at least 2 s
        with every damper's moving standard deviation below 0.2 mm, judged at about 50 Hz).
        Refused when the log has none. (A car standing on air jacks hangs at full droop: use a typed position then.)
    ``"median"``
        Per corner, the time-weighted median position over the selection: the *dynamic* ride
        position (under downforce, braking and cornering), not the static one.
    a number or a dict
        The static position typed [m, in the log's position at the damper]: one for all
        corners, or keyed by corner or by axle ("front"/"rear").
Bump-stop contact
    A corner is in **contact** where its travel from static exceeds the axle's bump-stop gap at
    the damper (:attr:`dampviz.Vehicle.bump_stop_gap_damper_front_m`): travel > gap. Its start
    and end are the crossings of the gap, interpolated linearly between the samples on either
    side (so a 77 Hz log does not quantise a 40 ms hit to whole samples). One **contact** is
    one such stretch; stretches less than 20 ms apart (``merge_s``) are one contact (a rubber
    that comes free for a few ms, or sensor noise at the gap, is one hit), and a dropout or the
    edge of the selection ends one. ``contact_time_s`` is the time above the gap,
    ``contact_pct`` that time as a share of the corner's included time.
    With no gap (``None``, the default of every vehicle) contact is not evaluated.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .cornermap import CornerMapping
from .damper import AXLE_OF, CORNERS
from .errors import DampvizError
from .histogram import _window_weights
from .selection import selection_text, window_index
from .velocity import _cells, gap_mask

__all__ = ["CornerTravel", "TravelHistogramSet", "travel_histogram", "TRAVEL_REFERENCES",
           "contact_events"]

TRAVEL_REFERENCES = ("logged", "stationary", "median")
_MAX_BINS = 4000
_ZERO_NOTE_M = 0.002       # a still car this far from the logged zero gets a note [m]


@dataclass(frozen=True, eq=False)                 # holds arrays
class CornerTravel:
    """Travel histogram and bump-stop contact of one corner, at the damper.

    Attributes
    ----------
    corner, axle : str
    centres_m, edges_m : ndarray
        Bin centres (n,) and edges (n + 1,) of the travel from static [m at the damper, bump +].
        Values beyond the outer edges are gathered in the end bins (``beyond_low_pct`` /
        ``beyond_high_pct`` say how much).
    percent : ndarray
        Share of the corner's included time per bin [%], sums to 100.
    static_m : float
        The static position, in the log's position [m at the damper].
    reference : str
        How ``static_m`` was chosen, in words.
    min_m, max_m, mean_m : float
        Extremes and time-weighted mean of the travel from static [m].
    p01_m, p99_m : float
        Time-weighted 1st and 99th percentiles of the travel [m] (to the bin, interpolated).
    beyond_low_pct, beyond_high_pct : float
        Share of time beyond the outer edges [%].
    bump_stop_gap_m : float or None
        Bump-stop gap at the damper [m]; None: not known, contact not evaluated.
    contact_count : int or None
        Number of contacts (travel > gap).
    contact_time_s : float or None
        Time above the gap [s] (inside a merged contact, only the time above the gap).
    contact_pct : float or None
        ``contact_time_s`` as a share of ``total_time_s`` [%].
    contact_events : ndarray (K, 3)
        Per contact: start [s], end [s], deepest travel beyond the gap [m].
    max_beyond_gap_m : float or None
        Deepest travel beyond the gap [m] (0 when there is no contact).
    total_time_s : float
        Time the histogram covers [s].
    """

    corner: str
    axle: str
    centres_m: np.ndarray
    edges_m: np.ndarray
    percent: np.ndarray
    static_m: float
    reference: str
    min_m: float
    max_m: float
    mean_m: float
    p01_m: float
    p99_m: float
    beyond_low_pct: float
    beyond_high_pct: float
    bump_stop_gap_m: float | None
    contact_count: int | None
    contact_time_s: float | None
    contact_pct: float | None
    contact_events: np.ndarray
    max_beyond_gap_m: float | None
    total_time_s: float

    @property
    def contact_text(self):
        """One line for the histogram tab, in mm and s."""
        if self.bump_stop_gap_m is None:
            return (f"{self.corner}: no bump-stop gap set for the {self.axle} axle "
                    f"(vehicle panel): contact not evaluated")
        gap = f"gap {self.bump_stop_gap_m * 1e3:.4g} mm at the damper"
        if not self.contact_count:
            return (f"{self.corner}: no bump-stop contact ({gap}; "
                    f"largest travel {self.max_m * 1e3:.1f} mm)")
        n = self.contact_count
        return (f"{self.corner}: {n} bump-stop contact{'s' if n != 1 else ''}, "
                f"{self.contact_time_s:.2f} s ({self.contact_pct:.2f} % of "
                f"{self.total_time_s:.1f} s), up to {self.max_beyond_gap_m * 1e3:.1f} mm beyond "
                f"the {gap}")


@dataclass(frozen=True, eq=False)
class TravelHistogramSet(CornerMapping):
    """Mapping corner -> :class:`CornerTravel`, with the settings used.

    ``bin_m`` [m], the common ``edges_m`` of every corner [m], the selection's ``windows``
    ((t0, t1), ...) [s], ``included_s`` / ``total_s`` [s] and ``notes`` (the static reference
    questioned, ...).
    """

    corners: dict
    bin_m: float
    edges_m: np.ndarray
    reference: str
    windows: tuple
    source: str = ""
    selection: str = "whole log"
    included_s: float = math.nan
    total_s: float = math.nan
    notes: tuple = ()

    @property
    def included_text(self):
        """What the histograms include, e.g. "41.2 s of 75.0 s"."""
        return f"{self.included_s:.1f} s of {self.total_s:.1f} s"


def _per_corner(value, corner, what, unit="m"):
    """A number, or a dict's entry for the corner or its axle; None passes through."""
    if isinstance(value, Mapping):
        v = value.get(corner, value.get(AXLE_OF[corner]))
        if v is None and corner not in value and AXLE_OF[corner] not in value:
            raise DampvizError(f"{what} has no value for {corner} (keys {list(value)}); give "
                               f"'front'/'rear' or corner keys")
        value = v
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise DampvizError(f"{what} for {corner} must be a number [{unit}], got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise DampvizError(f"{what} for {corner} must be finite [{unit}], got {value}")
    return value


def _weighted_median(x, w):
    o = np.argsort(x, kind="stable")
    c = np.cumsum(w[o])
    return float(x[o][min(int(np.searchsorted(c, 0.5 * c[-1])), x.size - 1)])


def _quantile_from_hist(edges, counts, q):
    """Quantile ``q`` of binned weights, linear inside the bin [same unit as edges]."""
    c = np.cumsum(counts)
    target = q * c[-1]
    j = min(int(np.searchsorted(c, target, side="left")), counts.size - 1)
    before = c[j - 1] if j > 0 else 0.0
    frac = 0.0 if counts[j] <= 0 else (target - before) / counts[j]
    return float(edges[j] + frac * (edges[j + 1] - edges[j]))


def contact_events(t, travel, gap_m, brk, weight, merge_s=0.02):
    """Contacts of one corner: stretches where ``travel`` > ``gap_m``.

    Parameters
    ----------
    t : ndarray (N,)
        Sample times [s].
    travel : ndarray (N,)
        Travel from static [m], NaN in dropouts.
    gap_m : float
        Bump-stop gap [m].
    brk : ndarray of bool (N - 1,)
        True where the interval i..i+1 must not be crossed (a dropout in time, a selection
        edge); NaN samples break too.
    weight : ndarray (N,)
        Each sample's time inside the selection [s]; samples with 0 are not counted.
    merge_s : float
        Contacts less than this apart [s] (without a break between them) count as one: a
        bump rubber that comes free for a few ms, or a sensor's noise at the gap, is one hit.

    Returns
    -------
    ndarray (K, 3)
        Per contact: start, end [s] and the deepest travel beyond the gap [m]. The ends are
        the linearly interpolated crossings of the gap, or the sample's own cell edge where
        the neighbour lies across a break. The time above the gap inside a merged contact
        counts; the short stretches below it between do not (see ``above_s``, the second
        value returned).
    float
        Summed time above the gap [s].
    """
    n = t.size
    fin = np.isfinite(travel)
    brk = brk | ~fin[:-1] | ~fin[1:]                       # a NaN dropout is a break too
    inside = fin & (weight > 0)
    on = inside & (travel > gap_m)
    if not on.any():
        return np.zeros((0, 3)), 0.0
    cont = ~brk & on[:-1] & on[1:]                         # sample i joins i + 1
    starts = np.flatnonzero(on & ~np.concatenate([[False], cont]))
    ends = np.flatnonzero(on & ~np.concatenate([cont, [False]]))
    mid = 0.5 * (t[1:] + t[:-1])
    # start: interpolated up-crossing when the previous sample is usable, else the cell edge
    prev_ok = (starts > 0) & ~brk[np.maximum(starts - 1, 0)]
    prev_in = prev_ok & inside[np.maximum(starts - 1, 0)]
    sp = np.maximum(starts - 1, 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        t_up = t[sp] + (gap_m - travel[sp]) / (travel[starts] - travel[sp]) * (t[starts] - t[sp])
    t0 = np.where(prev_in, t_up, np.where(prev_ok, mid[sp], t[starts]))
    nxt_ok = (ends < n - 1) & ~brk[np.minimum(ends, n - 2)]
    en = np.minimum(ends + 1, n - 1)
    nxt_in = nxt_ok & inside[en]
    with np.errstate(invalid="ignore", divide="ignore"):
        t_dn = t[ends] + (gap_m - travel[ends]) / (travel[en] - travel[ends]) * (t[en] - t[ends])
    t1 = np.where(nxt_in, t_dn, np.where(nxt_ok, mid[np.minimum(ends, n - 2)], t[ends]))
    deep = np.fmax.reduceat(np.where(on, travel, np.nan), starts) - gap_m
    above = float(np.sum(t1 - t0))
    # merge contacts closer than merge_s with no break between them
    if starts.size > 1 and merge_s > 0:
        brk_cum = np.concatenate([[0], np.cumsum(brk)])
        joined = ((t0[1:] - t1[:-1]) < merge_s) & (brk_cum[starts[1:]] == brk_cum[ends[:-1]])
        group = np.concatenate([[0], np.cumsum(~joined)])
        k = int(group[-1]) + 1
        g0 = np.full(k, np.inf)
        g1 = np.full(k, -np.inf)
        gd = np.full(k, -np.inf)
        np.minimum.at(g0, group, t0)
        np.maximum.at(g1, group, t1)
        np.maximum.at(gd, group, deep)
        t0, t1, deep = g0, g1, gd
    return np.column_stack([t0, t1, deep]), above


def _still_stretches(log, rate_hz=50.0):
    """:func:`dampviz.trim.propose_trim`'s stretches of a car standing still, judged on the log
    decimated to about ``rate_hz`` (a 2 s stretch and a 1 s activity window need no more; a
    20 min, 1 kHz log then costs about 30 ms instead of 0.6 s)."""
    from .trim import propose_trim
    k = max(1, int(round(1.0 / (log.dt_median_s * rate_hz))))
    small = log if k == 1 else type(log)(log.time_s[::k], log.position_m.iloc[::k],
                                          source=log.source)
    return propose_trim(small).exclude_s


def _static(log, corner, x, w, reference, still, typed):
    """(static position [m], words)."""
    if typed is not None:
        return typed, f"static position typed: {typed * 1e3:.4g} mm"
    if reference == "logged":
        return 0.0, "static = the log's zero (logger zeroed at static ride height)"
    if reference == "median":
        ok = np.isfinite(x) & (w > 0)
        return (_weighted_median(x[ok], w[ok]),
                "static = median over the selection (the dynamic ride position)")
    # stationary
    m = np.zeros(x.size, dtype=bool)
    for a, b in still:
        m |= (log.time_s >= a) & (log.time_s <= b)
    m &= np.isfinite(x)
    if not m.any():
        raise DampvizError(f"log {log.source!r}, corner {corner}: no position logged while the "
                           f"car stands still")
    secs = sum(b - a for a, b in still)
    return float(np.median(x[m])), f"static = median while standing still ({secs:.1f} s)"


def travel_histogram(log, car=None, bump_stop_gap_m="car", reference="logged", *, static_m=None,
                     bin_m=0.001, range_m=None, corners=CORNERS, lap=None, segment=None,
                     t_range_s=None, min_speed_kmh=None, exclude_s=None, max_gap_s=None,
                     merge_s=0.02):
    """Damper-travel histograms per corner at the damper, with bump-stop contact.

    Parameters
    ----------
    log : DamperLog
        Damper positions at the damper [m], bump positive.
    car : Vehicle, optional
        Gives the bump-stop gaps (``bump_stop_gap_damper_front_m`` / ``_rear_m``).
    bump_stop_gap_m : "car", None, float or dict
        Bump-stop gap at the damper from static [m], >= 0: "car" (default) takes the car's
        (none without a car), None evaluates no contact, a number holds for every corner, a
        dict is keyed by axle or corner (a None entry: that corner is not evaluated).
    reference : {"logged", "stationary", "median"}
        How the static position is chosen (module docstring); ``static_m`` overrides it.
    static_m : float or dict, optional
        The static position typed [m in the log's position at the damper], for all corners or
        keyed by corner or axle.
    bin_m : float
        Bin width [m at the damper], default 1 mm. Bin edges are multiples of it, so the static
        position (0) is an edge.
    range_m : (float, float), optional
        Outer edges of the histogram [m of travel]; values beyond go to the end bins. Default:
        the smallest multiple of ``bin_m`` holding every corner's travel (the same for all
        corners, so they overlay).
    corners : sequence of str
    lap, segment, t_range_s, min_speed_kmh, exclude_s
        Selection, as :func:`dampviz.damper_histogram`.
    max_gap_s : float, optional
        Longest sample interval that is not a dropout [s] (:func:`dampviz.velocity.gap_mask`).
    merge_s : float
        Contacts closer together than this [s] count as one (:func:`contact_events`), default
        20 ms.

    Returns
    -------
    TravelHistogramSet

    Examples
    --------
    >>> import numpy as np, dampviz as dv
    >>> t = np.arange(0.0, 10.0, 0.001)
    >>> x = 0.030 * np.sin(2 * np.pi * 1.0 * t)          # 30 mm, 1 Hz
    >>> h = dv.travel_histogram(dv.DamperLog(t, {c: x for c in dv.CORNERS}), bump_stop_gap_m=0.015)
    >>> h["FL"].contact_count, round(h["FL"].contact_pct, 1)      # 1/3 of each cycle above 15 mm
    (10, 33.3)
    """
    corners = tuple(corners)
    bad = [c for c in corners if c not in CORNERS]
    if bad or not corners:
        raise DampvizError(f"corners must be among {CORNERS} (at least one), got {list(corners)}")
    if static_m is None and reference not in TRAVEL_REFERENCES:
        raise DampvizError(f"reference must be one of {TRAVEL_REFERENCES} (or give static_m), "
                           f"got {reference!r}")
    if isinstance(bin_m, bool) or not isinstance(bin_m, (int, float)) \
            or not (math.isfinite(bin_m) and bin_m > 0):
        raise DampvizError(f"bin_m must be a number > 0 m, got {bin_m!r}")
    gaps = {}
    for c in corners:
        if isinstance(bump_stop_gap_m, str):
            if bump_stop_gap_m != "car":
                raise DampvizError(f"bump_stop_gap_m must be 'car', None, a number [m] or a "
                                   f"dict, got {bump_stop_gap_m!r}")
            g = None if car is None else car.bump_stop_gap_damper_m(AXLE_OF[c])
        else:
            g = _per_corner(bump_stop_gap_m, c, "bump_stop_gap_m")
        if g is not None and g < 0:
            raise DampvizError(f"bump_stop_gap_m for {c} must be >= 0 m (from static), got {g}")
        gaps[c] = g
    windows = log.windows(lap=lap, segment=segment, t_range_s=t_range_s,
                          min_speed_m_s=None if min_speed_kmh is None
                          else float(min_speed_kmh) / 3.6, exclude_s=exclude_s)
    selection = selection_text(lap, segment, t_range_s, min_speed_kmh, exclude_s)
    if not windows:
        raise DampvizError(f"log {log.source!r}: the selection ({selection}) is empty")
    t = log.time_s
    gap = gap_mask(t, max_gap_s)
    a, b = _cells(t, gap)
    w_sel = _window_weights(a, b, windows)
    wid = window_index(t, windows)
    brk = gap | (wid[1:] != wid[:-1]) | (wid[1:] < 0) | (wid[:-1] < 0)
    still = ()
    notes = []
    if static_m is None and reference in ("stationary", "logged"):
        still = _still_stretches(log)
        if reference == "stationary" and not still:
            raise DampvizError(f"log {log.source!r}: reference='stationary' needs the car "
                               f"standing still for at least 2 s (every damper within 0.2 mm); "
                               f"the log has no such stretch. Use reference='logged' or type "
                               f"the static positions (static_m)")
    travel, weights, refs = {}, {}, {}
    for c in corners:
        x = log.position_m[c].to_numpy(dtype=float)
        w = np.where(np.isfinite(x), w_sel, 0.0)
        if not w.sum() > 0:
            raise DampvizError(f"log {log.source!r}, corner {c}: no position in the selection "
                               f"({selection})")
        typed = None if static_m is None else _per_corner(static_m, c, "static_m")
        s0, words = _static(log, c, x, w, reference, still, typed)
        if reference == "logged" and typed is None and still:
            m = np.zeros(x.size, dtype=bool)
            for t0, t1 in still:
                m |= (t >= t0) & (t <= t1)
            m &= np.isfinite(x)
            if m.any() and abs(float(np.median(x[m]))) > _ZERO_NOTE_M:
                notes.append(f"{c}: the car stands still at {float(np.median(x[m])) * 1e3:.1f} "
                             f"mm from the logged zero; if the logger is not zeroed at static, "
                             f"use the stationary reference")
        travel[c], weights[c], refs[c] = x - s0, w, (s0, words)
    if range_m is None:
        lo = min(float(np.nanmin(np.where(weights[c] > 0, travel[c], np.nan))) for c in corners)
        hi = max(float(np.nanmax(np.where(weights[c] > 0, travel[c], np.nan))) for c in corners)
        k0, k1 = math.floor(lo / bin_m), math.floor(hi / bin_m) + 1
    else:
        lo, hi = (float(v) for v in range_m)
        if not (math.isfinite(lo) and math.isfinite(hi) and hi > lo):
            raise DampvizError(f"range_m must be (low, high) with high > low [m], got {range_m}")
        k0, k1 = math.floor(lo / bin_m + 1e-9), math.ceil(hi / bin_m - 1e-9)
    if k1 - k0 > _MAX_BINS:
        raise DampvizError(f"{k1 - k0} bins of {bin_m * 1e3:g} mm from {k0 * bin_m * 1e3:g} to "
                           f"{k1 * bin_m * 1e3:g} mm: at most {_MAX_BINS}; use a wider bin_m "
                           f"(or a range_m)")
    edges = np.arange(k0, k1 + 1) * bin_m
    centres = 0.5 * (edges[:-1] + edges[1:])
    out = {}
    for c in corners:
        x, w = travel[c], weights[c]
        ok = w > 0
        xs, ws = x[ok], w[ok]
        total = float(ws.sum())
        idx = np.clip(np.floor(xs / bin_m).astype(np.int64) - k0, 0, centres.size - 1)
        counts = np.bincount(idx, weights=ws, minlength=centres.size)
        below = float(ws[xs < edges[0]].sum())
        above = float(ws[xs >= edges[-1]].sum())
        g = gaps[c]
        if g is None:
            events, n, ct, cp, deep = np.zeros((0, 3)), None, None, None, None
        else:
            events, ct = contact_events(t, x, g, brk, w, merge_s)
            events.setflags(write=False)
            n = int(events.shape[0])
            cp = ct / total * 100.0
            deep = float(events[:, 2].max()) if n else 0.0
        s0, words = refs[c]
        out[c] = CornerTravel(
            corner=c, axle=AXLE_OF[c], centres_m=centres, edges_m=edges,
            percent=counts / total * 100.0, static_m=float(s0), reference=words,
            min_m=float(xs.min()), max_m=float(xs.max()),
            mean_m=float(np.sum(xs * ws) / total),
            p01_m=_quantile_from_hist(edges, counts, 0.01),
            p99_m=_quantile_from_hist(edges, counts, 0.99),
            beyond_low_pct=below / total * 100.0, beyond_high_pct=above / total * 100.0,
            bump_stop_gap_m=g, contact_count=n, contact_time_s=ct, contact_pct=cp,
            contact_events=events, max_beyond_gap_m=deep, total_time_s=total)
    ref_text = ("typed static positions" if static_m is not None else
                {"logged": "the log's zero", "stationary": "the car standing still",
                 "median": "the median over the selection"}[reference])
    edges.setflags(write=False)
    return TravelHistogramSet(corners=out, bin_m=float(bin_m), edges_m=edges, reference=ref_text,
                              windows=tuple(windows), source=log.source, selection=selection,
                              included_s=float(sum(b1 - a1 for a1, b1 in windows)),
                              total_s=float(log.duration_s), notes=tuple(notes))
