"""The SI value behind a typed field that shows a rounded number (issue 26, imperial done
right).

The histogram's velocity fields (v_zone, bins, ranges), the Gaussian source's RMS fields, the
road speed and the log's "exclude below" speed show mm/s and km/h, or in/s and mph. A units
flip writes each field rounded to its unit's resolution (:data:`dampviz.units.RESOLUTION`: in/s
to 0.01, mph to 1; mm/s to 0.1, km/h to 1) and keeps, in ``store-field-si``, the exact value
the field stands for [mm/s or km/h] with the number it shows: whoever reads a field
(:func:`field_si`, the options' reaction in :mod:`controls`) takes that exact value while the
field still shows that number, and converts the number exactly once it was edited. So 150 km/h
shows as 93 mph, the analysis keeps 150 km/h, and flipping back shows 150 km/h again; typing
93 mph makes it 149.67 km/h.
"""

from __future__ import annotations

import math

from dampviz.units import KMH_PER_MPH, MM_PER_IN, RESOLUTION

__all__ = ["field_si", "shown_rounded", "resolutions", "write"]


def resolutions(per):
    """{"si": [...], "imperial": [...]} display resolutions of fields whose SI unit per
    imperial one is ``per`` (mm per in: velocities; km/h per mph: speeds)."""
    out = {"si": [], "imperial": []}
    for p in per:
        q = "speed" if abs(p - KMH_PER_MPH) < 1e-9 else "velocity"
        if q == "velocity" and abs(p - MM_PER_IN) > 1e-9:
            raise ValueError(f"no display resolution for a field of factor {p!r}")
        for u in out:
            out[u].append(RESOLUTION[q][u])
    return out


def shown_rounded(value, res):
    """``value`` [shown unit] rounded to the resolution ``res`` as the browser rounds it (values
    under ten steps keep two significant digits; the JS twin is ``roundRes`` in
    assets/dampviz.js, and that of :func:`field_si` is ``siOf``)."""
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
        return value
    d = max(0, -int(math.floor(math.log10(res) + 1e-9)))
    a = abs(value)
    if a and a < 10 * res:
        d = max(d, 1 - int(math.floor(math.log10(a))))
    return round(float(value), d)


def field_si(field_id, shown, field_units, memo, per):
    """The SI display value [mm/s or km/h] behind field ``field_id`` that shows ``shown`` in
    ``field_units``: the remembered exact value while the field still shows the number it was
    written with, else ``shown`` converted (``per``: SI unit per imperial one). Anything not a
    number passes on for the checks to name."""
    if isinstance(shown, bool) or not isinstance(shown, (int, float)):
        return shown
    m = (memo or {}).get(field_id) if isinstance(memo, dict) else None
    if isinstance(m, dict) and m.get("units") == (field_units or "si") and \
            isinstance(m.get("si"), (int, float)) and isinstance(m.get("shown"), (int, float)) \
            and abs(float(m["shown"]) - float(shown)) <= 1e-9 * max(1.0, abs(float(shown))):
        return float(m["si"])
    return shown * per if field_units == "imperial" else shown


def write(field_id, si, field_units, memo, per):
    """(the number field ``field_id`` shows for the exact SI display value ``si`` [mm/s or
    km/h] in ``field_units``, the field store ``memo`` with that pair kept): what a server
    callback that sets such a field writes (a session restore, a vehicle change), as the
    units flip in the browser does. ``per``: SI unit per imperial one. An empty field (None)
    forgets its entry; anything not a number passes on unchanged."""
    memo = dict(memo) if isinstance(memo, dict) else {}
    if si is None or isinstance(si, bool) or not isinstance(si, (int, float)) \
            or not math.isfinite(si):
        memo.pop(field_id, None)
        return si, memo
    units = "imperial" if field_units == "imperial" else "si"
    res = resolutions((per,))[units][0]
    shown = shown_rounded(si / per if units == "imperial" else float(si), res)
    memo[field_id] = {"si": float(si), "shown": shown, "units": units}
    return shown, memo
