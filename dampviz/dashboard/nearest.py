"""Set the nearest clicks to a linear optimum: the click of each adjuster whose coefficient at
the wheel is nearest the optimum, both corners of an axle alike, proposed through the
confirmation step (:mod:`proposal`). Shared by the views that find a linear optimum (the R map's
joint optimum, the rig's CPL optimum)."""
from __future__ import annotations

import numpy as np
from dash import set_props

import dampviz as dv
from dampviz.errors import DampvizError

from . import ids, proposal
from . import session as sess
from .figunits import num, relabel


def nearest_click(model, adjuster, mr, c_wheel_ns_m):
    """The click of ``adjuster`` whose coefficient AT THE WHEEL (coefficient at the damper ×
    MR², eq. 1.5) is nearest ``c_wheel_ns_m`` [N·s/m]; returns (click, its coefficient at the
    wheel [N·s/m], inside), ``inside`` False when the value lies outside the click range (the
    click is then the end of the range nearest it)."""
    lo, hi = model.ranges[adjuster]
    clicks = np.arange(int(lo), int(hi) + 1)
    c = np.array([model.coefficient(adjuster, int(k)) for k in clicks]) * mr ** 2
    i = int(np.argmin(np.abs(c - c_wheel_ns_m)))
    inside = bool(c.min() <= c_wheel_ns_m <= c.max())
    return int(clicks[i]), float(c[i]), inside


def nearest_clicks_session(s, c_wheel_ns_m, what, units="si"):
    """The session with every adjuster of each axle at the click nearest the linear optimum
    ``c_wheel_ns_m`` = {axle: c [N·s/m at the wheel]} (a linear damper has one coefficient for
    LS and HS, bump and rebound); both corners of an axle alike. Returns (session, note,
    warning or ""), the warning naming the adjusters whose range does not reach the optimum
    (the coefficients in N·s/m or lbf·s/in, ``units``)."""
    cu = relabel("N·s/m", {"damping"}, units or "si")

    def c(v):
        return num(v, "damping", units or "si")
    if s.get("mode") != "clicks":
        raise DampvizError(f"{what}: the damper mode is direct (no clicks); switch the left "
                           f"column to clicks to set the nearest clicks")
    setup = sess.setups_of(s)["clicks"]
    notes, outside = [], []
    for axle in dv.AXLES:
        c_opt = sess.number(c_wheel_ns_m[axle], f"{axle} optimum [N·s/m at the wheel]", 1e-6)
        model, mr = setup.model(axle), setup.vehicle.mr(axle)
        got = []
        for a in dv.ADJUSTERS:
            k, c_k, inside = nearest_click(model, a, mr, c_opt)
            setup = setup.with_clicks(axle, a, k)
            got.append(str(k))
            if not inside:
                lo, hi = model.ranges[a]
                c_rng = [model.coefficient(a, int(x)) * mr ** 2 for x in (lo, hi)]
                outside.append(f"{axle} {dv.ADJUSTER_LABELS[a]} ({c(min(c_rng))}–"
                               f"{c(max(c_rng))} {cu} at the wheel: set to click {k}, "
                               f"{c(c_k)} {cu})")
        notes.append(f"{axle} {c(c_opt)} {cu} → clicks {'/'.join(got)}")
    note = (f"{what}: " + "; ".join(notes) + " (LS bump/HS bump/LS rebound/HS rebound at the "
            "wheel; nothing pinned)")
    warning = ""
    if outside:
        warning = (f"{what}: the optimum is outside the click range of " + "; ".join(outside))
    new = sess.with_setups(s, clicks=setup, per_corner=s["per_corner"])
    return new, note, warning


def nearest_outputs(s, c_wheel_ns_m, what, units="si"):
    """(store-pending data, note) of a "Set nearest clicks" button; the out-of-range warning
    (or nothing) in the banner."""
    new, note, warning = nearest_clicks_session(s, c_wheel_ns_m, what, units)
    set_props(ids.ALERT_ERROR, {"children": warning})
    return proposal.proposed(new, what), note
