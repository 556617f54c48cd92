"""Equivalent linear damping per corner from the damper velocities of a log (simulated or measured).

The frequency-domain views (FRFs, criterion R, modes, linear rig CPL) need one linear coefficient
per axle. The "motion" source takes it from the car's own motion: for each corner, the least-
squares slope through the origin of the corner's non-linear damper force against the damper
velocities of a log, c = sum(w F(v) v) / sum(w v^2) (:func:`dampviz.damper.samples_equivalent_linear`),
with each sample weighted by the time it stands for. The simulated lap and an uploaded log go
through the same function, so the views and the histograms use the same velocities.

Values are given at the damper (the damper's own coefficient, damper velocities) and at the wheel
(c_wheel = c_damper*MR^2, v_wheel = v_damper/MR, eqs. 1.5 and 1.6).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .damper import Damper, samples_equivalent_linear
from .errors import DampvizError
from .velocity import VELOCITY_METHODS, damper_velocity

__all__ = ["CornerEquivalentLinear", "MotionEquivalentLinear", "motion_equivalent_linear"]

from .damper import CORNERS  # noqa: E402 (defined once, in damper.py)
_AXLE_OF = {"FL": "front", "FR": "front", "RL": "rear", "RR": "rear"}


@dataclass(frozen=True)
class CornerEquivalentLinear:
    """Equivalent linear coefficient of one corner's damper for a log's velocities.

    Attributes
    ----------
    corner : str
        "FL", "FR", "RL" or "RR".
    mr : float
        Motion ratio of the corner [-] (damper travel per wheel travel).
    c_damper_ns_m : float
        Equivalent coefficient at the damper [N*s/m].
    c_wheel_ns_m : float
        The same at the wheel, c_damper*MR^2 [N*s/m].
    v_rms_damper_m_s : float
        Time-weighted RMS damper velocity at the damper [m/s].
    v_rms_wheel_m_s : float
        The same at the wheel, v_rms_damper/MR [m/s].
    rms_force_error_n : float
        RMS of F(v) - c*v at the damper over the samples [N].
    n_samples : int
        Velocity samples used.
    """

    corner: str
    mr: float
    c_damper_ns_m: float
    c_wheel_ns_m: float
    v_rms_damper_m_s: float
    v_rms_wheel_m_s: float
    rms_force_error_n: float
    n_samples: int


@dataclass(frozen=True)
class MotionEquivalentLinear:
    """Per-corner equivalent linear coefficients from a log ("motion" source).

    Attributes
    ----------
    corners : dict
        Corner -> :class:`CornerEquivalentLinear`.
    source : str
        The log's source (file name, or "simulated lap: <track>").
    method : str
        Velocity method (:func:`dampviz.velocity.damper_velocity`).
    selection : str
        "whole log" or the lap/segment/time window used.
    """

    corners: dict
    source: str
    method: str
    selection: str

    def corner(self, name) -> CornerEquivalentLinear:
        """The result of corner ``name``."""
        if name not in self.corners:
            raise DampvizError(f"corner must be one of {list(self.corners)}, got {name!r}")
        return self.corners[name]

    def c_wheel_ns_m(self, axle) -> float:
        """Mean of the axle's two corners, at the wheel [N*s/m] (for the half-car views)."""
        return float(np.mean([c.c_wheel_ns_m for c in self._axle(axle)]))

    def c_damper_ns_m(self, axle) -> float:
        """Mean of the axle's two corners, at the damper [N*s/m]."""
        return float(np.mean([c.c_damper_ns_m for c in self._axle(axle)]))

    def v_rms_damper_m_s(self, axle) -> float:
        """RMS damper velocity over the axle's two corners, at the damper [m/s]."""
        return float(np.sqrt(np.mean([c.v_rms_damper_m_s ** 2 for c in self._axle(axle)])))

    def label(self) -> str:
        """Short text naming the source, for the views' titles."""
        return f"equivalent linear from the damper velocities of {self.source} ({self.selection})"

    def _axle(self, axle):
        if axle not in ("front", "rear"):
            raise DampvizError(f"axle must be 'front' or 'rear', got {axle!r}")
        out = [c for name, c in self.corners.items() if _AXLE_OF[name] == axle]
        if not out:
            raise DampvizError(f"no {axle} corner in this result (corners {list(self.corners)})")
        return out


def _dampers_and_mr(setup, vehicle, corners):
    if hasattr(setup, "corner") and hasattr(setup, "vehicle"):
        car = setup.vehicle
        return ({c: setup.corner(c).damper_at_damper for c in corners},
                {c: car.mr(_AXLE_OF[c]) for c in corners})
    if isinstance(setup, dict):
        if vehicle is None:
            raise DampvizError("with a dict of dampers, pass vehicle= (a dampviz Vehicle) for "
                               "the motion ratios")
        missing = [c for c in corners if c not in setup]
        if missing:
            raise DampvizError(f"dampers dict is missing corner(s) {missing}")
        bad = [c for c in corners if not isinstance(setup[c], Damper)]
        if bad:
            raise DampvizError(f"dampers dict values must be dampviz Dampers at the damper; "
                               f"corner(s) {bad} are not")
        return ({c: setup[c] for c in corners}, {c: vehicle.mr(_AXLE_OF[c]) for c in corners})
    raise DampvizError(f"setup must be a dampviz Setup or a dict corner -> Damper, got "
                       f"{type(setup).__name__}")


def motion_equivalent_linear(setup, log, *, vehicle=None, method="forward", corners=CORNERS,
                             lap=None, segment=None, t_range_s=None, velocity=None):
    """Equivalent linear coefficient of each corner's damper for a log's damper velocities.

    For each corner, c = sum(w*F(v)*v) / sum(w*v^2) over the log's damper velocities v at the
    damper, F the corner's 4-way damper at the damper and w the time each sample stands for. This
    minimises the time-weighted mean-square force error; it is the "motion" source of the
    frequency-domain views: the simulated lap's velocities, or an uploaded log's.

    Parameters
    ----------
    setup : Setup or dict
        A :class:`dampviz.Setup` (its dampers at the damper and its vehicle's motion ratios), or
        a dict corner -> :class:`dampviz.Damper` at the damper, with ``vehicle=``.
    log : DamperLog
        Damper positions at the damper [m], bump positive (a simulated lap or a read log).
    vehicle : Vehicle, optional
        Motion ratios, with a dict of dampers.
    method : {"forward", "central", "savgol", "logged"}
        Velocity method, as the histograms (:func:`dampviz.velocity.damper_velocity`).
    corners : sequence of str
        Corners to compute.
    lap, segment, t_range_s : optional
        Selection, as :meth:`dampviz.logs.DamperLog.windows` (t_range_s [s]).
    velocity : DataFrame, optional
        A precomputed :func:`dampviz.velocity.damper_velocity` result of ``log`` to reuse (the
        histograms' own, so no second differentiation).

    Returns
    -------
    MotionEquivalentLinear
    """
    corners = tuple(corners)
    bad = [c for c in corners if c not in CORNERS]
    if bad or not corners:
        raise DampvizError(f"corners must be a non-empty selection of {CORNERS}, got {corners}")
    if method not in VELOCITY_METHODS:
        raise DampvizError(f"method must be one of {VELOCITY_METHODS}, got {method!r}")
    dampers, mrs = _dampers_and_mr(setup, vehicle, corners)
    windows = tuple(log.windows(lap=lap, segment=segment, t_range_s=t_range_s))
    if not windows:
        raise DampvizError(f"log {log.source!r}: the selection lap={lap!r} segment={segment!r} "
                           f"t_range_s={t_range_s!r} is empty")
    if velocity is None:
        velocity = damper_velocity(log, method=method, corners=corners)
    t0 = velocity["t_start_s"].to_numpy(dtype=float)
    t1 = velocity["t_end_s"].to_numpy(dtype=float)
    weight = velocity["weight_s"].to_numpy(dtype=float)
    mid = 0.5 * (t0 + t1)
    inside = np.zeros(mid.size, dtype=bool)
    for w0, w1 in windows:
        inside |= (mid >= w0) & (mid <= w1)
    out = {}
    for c in corners:
        v = velocity[c].to_numpy(dtype=float)
        ok = inside & np.isfinite(v) & np.isfinite(weight) & (weight > 0)
        if not np.any(ok):
            raise DampvizError(f"log {log.source!r}: corner {c} has no velocity samples in the "
                               f"selection")
        eq = samples_equivalent_linear(dampers[c], v[ok], weights=weight[ok])
        mr = float(mrs[c])
        out[c] = CornerEquivalentLinear(
            corner=c, mr=mr, c_damper_ns_m=float(eq.c_ns_m), c_wheel_ns_m=float(eq.c_ns_m) * mr * mr,
            v_rms_damper_m_s=float(eq.v_rms_m_s), v_rms_wheel_m_s=float(eq.v_rms_m_s) / mr,
            rms_force_error_n=float(eq.rms_force_error_n), n_samples=int(np.count_nonzero(ok)))
    sel = []
    if lap is not None:
        sel.append(f"lap {lap}")
    if segment is not None:
        sel.append(f"segment {segment}")
    if t_range_s is not None:
        sel.append(f"t {t_range_s[0]:g}..{t_range_s[1]:g} s")
    return MotionEquivalentLinear(corners=out, source=log.source, method=method,
                                  selection=", ".join(sel) or "whole log")
