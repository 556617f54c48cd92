"""Seven-post shaker rig on the full car: contact patch load (CPL) by a linear frequency-domain method and by time-domain simulation, damping sweeps, the section 5.2 iteration and click steps.

Definitions (used everywhere in dampviz)
----------------------------------------
The rig drives the four posts with a linear sine sweep ("chirp") from ``f_min_hz`` to ``f_max_hz``
at constant peak post velocity: the post amplitude is A(f) = min(v_peak/(2*pi*f), A_max)
(defaults 0.5-16 Hz, v_peak = 250 mm/s, A_max = 25 mm; thesis section 5.2 and Figure 5-2). The
post pattern per mode (FL, FR, RL, RR) is

* ``heave``: (+1, +1, +1, +1), all four posts in phase (the thesis' mode);
* ``pitch``: (+1, +1, -1, -1), front against rear;
* ``roll``: (+1, -1, +1, -1), left against right;
* ``warp``: (+1, -1, -1, +1), the diagonals.

For each tyre, with L(t) its contact patch load and L_static its static corner load
(``car.static_corner_load_n(axle)``) plus its share of the constant downforce:

* **CPL_rms** [N] = RMS over the sweep of L(t) - L_static;
* **CPL_%** = 100 * CPL_rms / L_static;
* the **minimum** contact patch load over the sweep [N] and the **share of time airborne** [%];
* the **jacking** of each damper: mean damper position over the sweep minus its static position
  (at the damper, bump positive) [m].

The axle value is the mean of its two tyres' values.

*Linear method* (frequency domain, linear dampers at the wheel): the tyre load amplitude is
F(f) = |k_t + j*2*pi*f*c_t| * |1 - H_u(f)| * A(f), with H_u the wheel's response to its own post in
the mode's pattern, solved from the full car's (K + jwC - w^2 M) X = F (which for heave is exactly
the half car of eqs. 2.42-2.55), and CPL_rms = sqrt( integral F(f)^2/2 df / (f_max - f_min) ) by
the trapezoidal rule. A linear sweep spends equal time at every frequency, so this is the RMS of
the time-domain method in the quasi-stationary limit. A linear model never leaves the road: the
minimum load is L_static - max F, the airborne share is the linear estimate (the share of each
cycle with L_static - F*sin < 0, averaged over the sweep), and the jacking is 0.

*Time-domain method*: the chirp is simulated on the full car (:func:`dampviz.simulate_full_car`)
with the setup's non-linear 4-way dampers (or linear ones), the tyres can lift off, and every
quantity above is computed from the time history.

dampviz's rig is its own model, not the commercial (ChassisSim) rig of the thesis: its optima need
not equal Table 5-1's.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from numba import njit

from .damper import AXLE_OF, TARGET_CORNERS
from .errors import DampvizError
from .fullcar import (CORNERS, _history_columns, _run, _tyre_deflection_linear,
                      damper_params_at_wheel, full_car_model)

__all__ = ["RIG_MODES", "CPL_DEFINITION", "TABLE_5_1_NOTE", "RigResult", "CplSweep",
           "CplIteration", "CplClickSteps", "seven_post_cpl", "cpl_sweep", "cpl_iteration",
           "cpl_click_steps", "thesis_table_5_1", "rig_posts"]

#: Post amplitude pattern (FL, FR, RL, RR) per rig mode.
RIG_MODES = {"heave": (1.0, 1.0, 1.0, 1.0), "pitch": (1.0, 1.0, -1.0, -1.0),
             "roll": (1.0, -1.0, 1.0, -1.0), "warp": (1.0, -1.0, -1.0, 1.0)}

CPL_DEFINITION = (
    "CPL_rms [N] = RMS over the sweep of the tyre's contact patch load minus its static value "
    "(static corner load plus its share of the downforce); CPL_% = 100 * CPL_rms / static load; "
    "axle value = mean of its two tyres. Linear method: "
    "F(f) = |k_t + j2*pi*f*c_t|*|1 - H_u(f)|*A(f), "
    "CPL_rms = sqrt(trapz(F^2/2, f)/(f_max - f_min)). Time method: from the simulated chirp.")

TABLE_5_1_NOTE = (
    "dampviz's seven-post rig is its own full-car model (linear or time-domain), not the "
    "commercial ChassisSim rig used in the thesis, whose CPL definition is not public; its "
    "optima and CPL values need not equal Table 5-1's (thesis: 2700/2300, 3000/2300, 3000/2000, "
    "3200/2000 N*s/m at the wheel, CPL about 130).")

# Reduced bases (7, n) for left/right-symmetric cars; wheels first, so that the elimination has
# no fill-in between the wheel rows. Symmetric: front wheels together, axle heave, heave, pitch.
# Antisymmetric: front wheels opposite, axle roll, body roll.
_SYM_BASIS = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, 0, 0], [1, 0, 0, 0], [1, 0, 0, 0],
                       [0, 1, 0, 0], [0, 0, 0, 0]], dtype=float)
_ANTI_BASIS = np.array([[0, 0, 0], [0, 0, 0], [0, 0, 1], [1, 0, 0], [-1, 0, 0], [0, 0, 0],
                        [0, 1, 0]], dtype=float)
_ORDINALS = ("first", "second", "third", "fourth", "fifth", "sixth", "seventh", "eighth",
             "ninth", "tenth")


# ------------------------------------------------------------------------------------------
# results
# ------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class RigResult:
    """Seven-post rig result (see the module docstring for the CPL definitions).

    Attributes
    ----------
    mode, method : str
        Rig mode ("heave", "pitch", "roll", "warp") and method ("linear", "time").
    cpl_front_n, cpl_rear_n : float or ndarray
        Axle CPL_rms, mean of the two tyres [N]; arrays of the broadcast damping shape for a
        linear sweep.
    cpl_front_pct, cpl_rear_pct : float or ndarray
        Axle CPL_% [%].
    cpl_per_tyre_n : ndarray, shape (..., 4)
        CPL_rms of FL, FR, RL, RR [N].
    static_load_n : ndarray, shape (4,)
        Static tyre loads with downforce [N].
    min_load_n, airborne_pct, jacking_m : ndarray, shape (..., 4)
        Minimum contact patch load [N], share of the sweep airborne [%], mean damper position
        shift AT THE DAMPER (bump positive) [m].
    per_tyre : pandas.DataFrame
        One row per tyre (scalar damping; indexed by corner) or per (damping, tyre) for a sweep,
        with ``static_load_n, cpl_rms_n, cpl_pct, min_load_n, airborne_pct, jacking_m``.
    f_hz : ndarray, shape (nf,)
        Frequencies of the amplitude curves [Hz] (the integration grid for the linear method, the
        centre frequencies of the analysis windows for the time method).
    amplitude_per_tyre_n : ndarray, shape (..., nf, 4)
        CPL amplitude per frequency [N]: F(f) (linear), or for the time method the amplitude of
        the load at the chirp's own phase in each 0.25 Hz window (least-squares lock-in fit of
        a*cos + b*sin; harmonics from non-linearity are left out).
    amplitude_front_n, amplitude_rear_n : ndarray, shape (..., nf)
        Axle means of ``amplitude_per_tyre_n`` [N].
    c_front_wheel_ns_m, c_rear_wheel_ns_m : float, ndarray or None
        Linear damping at the wheel, or None when a setup was simulated.
    history : pandas.DataFrame or None
        The time method's simulated history (columns of :func:`dampviz.simulate_full_car`).
    """

    mode: str
    method: str
    cpl_front_n: object
    cpl_rear_n: object
    cpl_front_pct: object
    cpl_rear_pct: object
    cpl_per_tyre_n: np.ndarray
    static_load_n: np.ndarray
    min_load_n: np.ndarray
    airborne_pct: np.ndarray
    jacking_m: np.ndarray
    per_tyre: pd.DataFrame
    f_hz: np.ndarray
    amplitude_per_tyre_n: np.ndarray
    amplitude_front_n: np.ndarray
    amplitude_rear_n: np.ndarray
    c_front_wheel_ns_m: object
    c_rear_wheel_ns_m: object
    f_min_hz: float
    f_max_hz: float
    v_peak_m_s: float
    a_max_m: float
    downforce_front_n: float
    downforce_rear_n: float
    duration_s: object = None
    dt_s: object = None
    history: object = field(default=None, repr=False)
    definition: str = CPL_DEFINITION


@dataclass(frozen=True, eq=False)
class CplSweep:
    """Linear CPL over damping values (one axle swept, or both equal).

    Attributes
    ----------
    swept : str
        "both" (equal front and rear), "front" (rear held) or "rear" (front held).
    c_front_wheel_ns_m, c_rear_wheel_ns_m : ndarray (n,)
        Damping at the wheel of each point [N*s/m].
    cpl_front_n, cpl_rear_n, cpl_front_pct, cpl_rear_pct : ndarray (n,)
        Axle CPL_rms [N] and CPL_% [%].
    optimum_front_ns_m, optimum_rear_ns_m : float
        Swept damping value [N*s/m] that minimises the front / rear CPL on the grid.
    min_cpl_front_n, min_cpl_rear_n : float
        The minima [N].
    result : RigResult
        The underlying linear rig result (amplitudes per frequency for each point).
    """

    swept: str
    mode: str
    c_front_wheel_ns_m: np.ndarray
    c_rear_wheel_ns_m: np.ndarray
    cpl_front_n: np.ndarray
    cpl_rear_n: np.ndarray
    cpl_front_pct: np.ndarray
    cpl_rear_pct: np.ndarray
    optimum_front_ns_m: float
    optimum_rear_ns_m: float
    min_cpl_front_n: float
    min_cpl_rear_n: float
    result: RigResult = field(repr=False)


@dataclass(frozen=True, eq=False)
class CplIteration:
    """The iterative procedure of thesis section 5.2, as a table shaped like Table 5-1.

    Attributes
    ----------
    table : pandas.DataFrame
        Columns ``analysis, c_front_opt_wheel_ns_m, c_rear_opt_wheel_ns_m, cpl_front_n,
        cpl_rear_n, cpl_front_pct, cpl_rear_pct``; row 0 is the equal-damping sweep (each axle at
        its own optimum, as in Table 5-1's first row), later rows the CPLs at the chosen pair.
    note : str
        :data:`TABLE_5_1_NOTE`: dampviz's rig is not the commercial one.
    sweeps : tuple of CplSweep
        The sweeps behind each row.
    """

    table: pd.DataFrame
    note: str
    sweeps: tuple = field(repr=False)


@dataclass(frozen=True, eq=False)
class CplClickSteps:
    """Time-domain CPL of a clicked setup over the click steps of one adjuster.

    Attributes
    ----------
    target, adjuster : str
        What was clicked ("front", "rear" or a corner) and which adjuster.
    clicks : ndarray of int
        The clicks simulated (0 = fully closed = hardest).
    current_click : int or None
        The setup's own click of that adjuster (at the first corner of ``target``).
    cpl_front_n, cpl_rear_n, cpl_front_pct, cpl_rear_pct : ndarray
        Axle CPL_rms [N] and CPL_% [%] per click.
    delta_front_n, delta_rear_n : ndarray
        Change from the current click [N] (NaN if the current click is not in ``clicks``).
    airborne_pct : ndarray, shape (n, 4)
        Share of the sweep airborne per tyre [%].
    jacking_m : ndarray, shape (n, 4)
        Mean damper position shift at the damper [m].
    """

    target: str
    adjuster: str
    mode: str
    clicks: np.ndarray
    current_click: object
    cpl_front_n: np.ndarray
    cpl_rear_n: np.ndarray
    cpl_front_pct: np.ndarray
    cpl_rear_pct: np.ndarray
    delta_front_n: np.ndarray
    delta_rear_n: np.ndarray
    airborne_pct: np.ndarray
    jacking_m: np.ndarray

    def effect(self, direction):
        """CPL change (front, rear) [N] of one click ``"harder"`` (click - 1) or ``"softer"``
        (click + 1) from the current click, or None where that click was not simulated."""
        if direction not in ("harder", "softer"):
            raise DampvizError(f"direction must be 'harder' or 'softer', got {direction!r}")
        if self.current_click is None:
            return None
        target = self.current_click - 1 if direction == "harder" else self.current_click + 1
        hit = np.nonzero(self.clicks == target)[0]
        if hit.size == 0:
            return None
        i = hit[0]
        return float(self.delta_front_n[i]), float(self.delta_rear_n[i])


# ------------------------------------------------------------------------------------------
# validation helpers
# ------------------------------------------------------------------------------------------
def _finite_positive(name, value, unit):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise DampvizError(f"{name} must be a number [{unit}], got {value!r}")
    value = float(value)
    if not (math.isfinite(value) and value > 0):
        raise DampvizError(f"{name} must be > 0 {unit}, got {value}")
    return value


def _check_sweep(f_min_hz, f_max_hz, v_peak_m_s, a_max_m, mode, downforce_front_n,
                 downforce_rear_n):
    f_min = _finite_positive("f_min_hz", f_min_hz, "Hz")
    f_max = _finite_positive("f_max_hz", f_max_hz, "Hz")
    if not f_min < f_max:
        raise DampvizError(f"f_min_hz must be < f_max_hz, got f_min_hz={f_min} >= "
                           f"f_max_hz={f_max}")
    v = _finite_positive("v_peak_m_s (peak post velocity)", v_peak_m_s, "m/s")
    a = _finite_positive("a_max_m (amplitude cap)", a_max_m, "m")
    if mode not in RIG_MODES:
        raise DampvizError(f"unknown rig mode {mode!r}; expected one of {list(RIG_MODES)}")
    for name, val in (("downforce_front_n", downforce_front_n),
                      ("downforce_rear_n", downforce_rear_n)):
        if isinstance(val, bool) or not isinstance(val, (int, float, np.floating, np.integer)) \
                or not math.isfinite(val):
            raise DampvizError(f"{name} must be a finite number [N], got {val!r}")
    return f_min, f_max, v, a


def _amplitude(f_hz, v_peak, a_max):
    """Post amplitude A(f) = min(v_peak/(2 pi f), A_max) [m]."""
    return np.minimum(v_peak / (2.0 * np.pi * np.asarray(f_hz, dtype=float)), a_max)


def _axle_means(x):
    """(..., 4) -> front mean, rear mean."""
    return 0.5 * (x[..., 0] + x[..., 1]), 0.5 * (x[..., 2] + x[..., 3])


def _scalar(x):
    return float(x) if np.ndim(x) == 0 else x


def _per_tyre_frame(static, cpl, mins, air, jack, c_f=None, c_r=None):
    cols = ("static_load_n", "cpl_rms_n", "cpl_pct", "min_load_n", "airborne_pct", "jacking_m")
    if cpl.ndim == 1:
        data = {"static_load_n": static, "cpl_rms_n": cpl, "cpl_pct": 100.0 * cpl / static,
                "min_load_n": mins, "airborne_pct": air, "jacking_m": jack}
        return pd.DataFrame(data, index=pd.Index(list(CORNERS), name="corner"))[list(cols)]
    n = cpl.reshape(-1, 4).shape[0]
    frame = {
        "c_front_wheel_ns_m": np.repeat(np.broadcast_to(c_f, cpl.shape[:-1]).ravel(), 4),
        "c_rear_wheel_ns_m": np.repeat(np.broadcast_to(c_r, cpl.shape[:-1]).ravel(), 4),
        "corner": np.tile(np.array(CORNERS), n),
        "static_load_n": np.tile(static, n),
        "cpl_rms_n": cpl.reshape(-1),
        "cpl_pct": (100.0 * cpl / static).reshape(-1),
        "min_load_n": mins.reshape(-1),
        "airborne_pct": air.reshape(-1),
        "jacking_m": jack.reshape(-1),
    }
    return pd.DataFrame(frame)


# ------------------------------------------------------------------------------------------
# the rig
# ------------------------------------------------------------------------------------------
def rig_posts(mode="heave", f_min_hz=0.5, f_max_hz=16.0, v_peak_m_s=0.25, a_max_m=0.025,
              duration_s=30.0, dt_s=1e-3):
    """Post displacements of the rig's linear chirp.

    Parameters
    ----------
    mode : {"heave", "pitch", "roll", "warp"}
    f_min_hz, f_max_hz : float
        Sweep start and end frequency [Hz].
    v_peak_m_s : float
        Peak post velocity [m/s]; the amplitude is A(f) = min(v_peak/(2 pi f), a_max_m).
    a_max_m : float
        Amplitude cap [m].
    duration_s, dt_s : float
        Sweep duration and sample interval [s].

    Returns
    -------
    t_s : ndarray (T,)
        Time [s].
    f_inst_hz : ndarray (T,)
        Instantaneous frequency f_min + (f_max - f_min) t / duration [Hz].
    posts_m : ndarray (T, 4)
        Post displacements FL, FR, RL, RR, up positive [m]: pattern * A(f(t)) * sin(phase(t)).
    """
    f_min, f_max, v, a = _check_sweep(f_min_hz, f_max_hz, v_peak_m_s, a_max_m, mode, 0.0, 0.0)
    dur = _finite_positive("duration_s", duration_s, "s")
    dt = _finite_positive("dt_s", dt_s, "s")
    n = int(round(dur / dt)) + 1
    if n < 3:
        raise DampvizError(f"duration_s/dt_s must give at least 3 samples, got {n}")
    t = np.arange(n) * dt
    f_inst = f_min + (f_max - f_min) * t / dur
    phase = 2.0 * np.pi * (f_min * t + 0.5 * (f_max - f_min) * t * t / dur)
    x = _amplitude(f_inst, v, a) * np.sin(phase)
    posts = x[:, None] * np.asarray(RIG_MODES[mode])[None, :]
    return t, f_inst, posts


@njit(cache=True)
def _linear_integrals(defl, scale, f, static):
    """amp = defl*scale (nb, nf, 4); CPL_rms = sqrt(trapz(amp^2/2)/(f_max-f_min)); the largest
    amplitude; the linear airborne share [%] = trapz(arccos(static/amp)/pi where amp > static)."""
    nb, nf, nt = defl.shape
    amp = np.empty((nb, nf, nt))
    cpl = np.empty((nb, nt))
    amax = np.empty((nb, nt))
    air = np.empty((nb, nt))
    span = f[nf - 1] - f[0]
    for ib in range(nb):
        for i in range(nt):
            acc = 0.0
            acc_air = 0.0
            top = 0.0
            prev_sq = 0.0
            prev_air = 0.0
            for jf in range(nf):
                x = defl[ib, jf, i] * scale[jf, i]
                amp[ib, jf, i] = x
                sq = 0.5 * x * x
                sh = math.acos(static[i] / x) / math.pi if x > static[i] else 0.0
                if x > top:
                    top = x
                if jf > 0:
                    h = f[jf] - f[jf - 1]
                    acc += 0.5 * h * (sq + prev_sq)
                    acc_air += 0.5 * h * (sh + prev_air)
                prev_sq = sq
                prev_air = sh
            cpl[ib, i] = math.sqrt(acc / span)
            amax[ib, i] = top
            air[ib, i] = 100.0 * acc_air / span
    return amp, cpl, amax, air


def _linear_cpl(car, c_corners, mode, f_min, f_max, v, a, df_f, df_r, n_f, symmetric):
    """Linear method. c_corners (nb, 4). Returns f, amplitude (nb, nf, 4), cpl (nb, 4), static."""
    model = full_car_model(car)
    static = model.static_tyre_loads(df_f, df_r)
    if np.any(static <= 0):
        raise DampvizError(f"static tyre loads with downforce must be > 0 N, got {static} "
                           f"(downforce_front_n={df_f}, downforce_rear_n={df_r})")
    f = np.linspace(f_min, f_max, n_f)
    f_knee = v / (2.0 * np.pi * a)
    if f_min < f_knee < f_max:
        f = np.union1d(f, [f_knee])
    pattern = np.asarray(RIG_MODES[mode])
    basis = None
    if symmetric:
        basis = _SYM_BASIS if mode in ("heave", "pitch") else _ANTI_BASIS
    defl = _tyre_deflection_linear(model, c_corners, f, pattern, basis)
    w = 2.0 * np.pi * f
    kt = np.abs(model.k_tyre_n_m[None, :] + 1j * w[:, None] * model.c_tyre_ns_m[None, :])
    amp, cpl, amp_max, air = _linear_integrals(defl, kt * _amplitude(f, v, a)[:, None], f,
                                               static)
    return f, amp, cpl, static - amp_max, air, static


@functools.lru_cache(maxsize=8)
def _chirp(mode, f_min, f_max, v, a, duration_s, dt_s):
    """:func:`rig_posts` kept per sweep, as read-only arrays (every run of the time-domain rig
    on the same sweep drives the same posts)."""
    t, f_inst, posts = rig_posts(mode, f_min, f_max, v, a, duration_s, dt_s)
    for x in (t, f_inst, posts):
        x.setflags(write=False)
    return t, f_inst, posts


@functools.lru_cache(maxsize=8)
def _sweep_lock_in(f_min, f_max, v, a, duration_s, dt_s, window_hz):
    """:func:`_lock_in_terms` of a sweep, kept (they do not depend on the load history)."""
    t, f_inst, _ = _chirp("heave", f_min, f_max, v, a, duration_s, dt_s)
    out = _lock_in_terms(t, f_inst, f_min, f_max, duration_s, window_hz)
    for x in out[1:]:
        x.setflags(write=False)
    return out


def _lock_in_terms(t, f_inst, f_min, f_max, duration_s, window_hz):
    """What :func:`_windowed_amplitude` needs of the sweep alone: the number of windows, their
    edges, each sample's window, cos and sin of the phase, the windows' sums of c*c, s*s and
    c*s and the determinant of the 2x2 normal equations (NaN where singular)."""
    n_win = max(1, int(round((f_max - f_min) / window_hz)))
    edges = np.linspace(f_min, f_max, n_win + 1)
    idx = np.clip(np.searchsorted(edges, f_inst, side="right") - 1, 0, n_win - 1)
    phase = 2.0 * np.pi * (f_min * t + 0.5 * (f_max - f_min) * t * t / duration_s)
    c, s = np.cos(phase), np.sin(phase)
    scc = np.bincount(idx, c * c, n_win)
    sss = np.bincount(idx, s * s, n_win)
    scs = np.bincount(idx, c * s, n_win)
    det = scc * sss - scs * scs
    det = np.where(np.abs(det) > 1e-12 * np.maximum(scc * sss, 1e-300), det, np.nan)
    return n_win, edges, idx, c, s, scc, sss, scs, det


def _windowed_amplitude(t, f_inst, dev, f_min, f_max, duration_s, window_hz, terms=None):
    """Amplitude of the chirp's fundamental in each frequency window: least-squares fit of
    a*cos(phase) + b*sin(phase) to the load deviation (lock-in), sqrt(a^2 + b^2) [N].
    ``terms``: the sweep's :func:`_lock_in_terms` when already known."""
    if terms is None:
        terms = _lock_in_terms(t, f_inst, f_min, f_max, duration_s, window_hz)
    n_win, edges, idx, c, s, scc, sss, scs, det = terms
    amp = np.empty((n_win, dev.shape[1]))
    for i in range(dev.shape[1]):
        scy = np.bincount(idx, c * dev[:, i], n_win)
        ssy = np.bincount(idx, s * dev[:, i], n_win)
        a = (sss * scy - scs * ssy) / det
        b = (scc * ssy - scs * scy) / det
        amp[:, i] = np.hypot(a, b)
    return 0.5 * (edges[:-1] + edges[1:]), amp


def _time_cpl(car, dp, mode, f_min, f_max, v, a, df_f, df_r, duration_s, dt_s, keep_history,
              window_hz=0.25):
    sweep = (f_min, f_max, v, a, float(duration_s), float(dt_s))
    t, f_inst, posts = _chirp(mode, *sweep)
    model = full_car_model(car)
    raw = _run(car, dp, posts, float(dt_s), None, df_f, df_r, model=model)
    dev = raw.load - raw.static_load_n
    cpl = np.sqrt(np.mean(dev ** 2, axis=0))
    mins = raw.load.min(axis=0)
    dur = t[-1]
    air = 100.0 * raw.air_time_s / dur
    # jacking: mean damper position minus static, less the quasi-static response to the chirp's
    # own (small, non-zero) mean post displacement, which a linear car follows exactly
    p_mean = posts.mean(axis=0)
    q_qs = np.linalg.solve(model.k_matrix, model.j_tyre.T @ (model.k_tyre_n_m * p_mean))
    jack = raw.pos.mean(axis=0) - raw.static_pos_m - model.mr * (model.j_susp @ q_qs)
    f_c, amp = _windowed_amplitude(t, f_inst, dev, f_min, f_max, duration_s, window_hz,
                                   _sweep_lock_in(*sweep, float(window_hz)))
    history = None
    if keep_history:
        cols = _history_columns(raw, posts.copy())          # the cached sweep is read-only
        cols["f_inst_hz"] = f_inst.copy()
        history = pd.DataFrame(cols, index=pd.Index(t.copy(), name="time_s"))
    return f_c, amp, cpl, mins, air, jack, raw.static_load_n, history


def seven_post_cpl(car, c_front_wheel=None, c_rear_wheel=None, *, setup=None, mode="heave",
                   method="linear", f_min_hz=0.5, f_max_hz=16.0, v_peak_m_s=0.25,
                   a_max_m=0.025, downforce_front_n=0.0, downforce_rear_n=0.0, duration_s=30.0,
                   dt_s=1e-3, n_f=401, keep_history=True) -> RigResult:
    """Contact patch load (CPL) of the simulated seven-post rig (thesis section 5.2).

    CPL_rms [N] is the RMS over the sweep of each tyre's load minus its static value (static
    corner load plus its downforce share), CPL_% = 100*CPL_rms/static, the axle value is the mean
    of its two tyres; see the module docstring for the full definitions and the two methods.

    Parameters
    ----------
    car : Vehicle
    c_front_wheel, c_rear_wheel : float or ndarray, optional
        Linear damping AT THE WHEEL [N*s/m], > 0. Arrays broadcast (a linear sweep; method
        "linear" only). Give both, or ``setup``, not both.
    setup : Setup, optional
        A clicked (or direct) setup: its per-corner non-linear 4-way dampers (at the damper,
        converted through MR). ``setup.vehicle`` must equal ``car``. With method "linear" its
        dampers must be linear (use their ``equivalent_linear`` coefficients otherwise).
    mode : {"heave", "pitch", "roll", "warp"}
        Post pattern: all in phase, front vs rear, left vs right, diagonals.
    method : {"linear", "time"}
        Frequency-domain formula or time-domain simulation of the chirp.
    f_min_hz, f_max_hz : float
        Sweep range [Hz], 0 < f_min < f_max (Figure 5-2: up to 16 Hz).
    v_peak_m_s : float
        Peak post velocity [m/s] (thesis: 250 mm/s).
    a_max_m : float
        Post amplitude cap [m]; A(f) = min(v_peak/(2 pi f), a_max).
    downforce_front_n, downforce_rear_n : float
        Constant downforce on each axle [N] (the thesis' 150 km/h matters only through it).
    duration_s, dt_s : float
        Time method: sweep duration (>= 30 s recommended) and sample/step interval [s].
    n_f : int
        Linear method: number of frequency points of the trapezoidal rule (the amplitude-cap
        corner frequency v_peak/(2 pi a_max) is added to the grid).
    keep_history : bool
        Time method: keep the simulated history in ``result.history``.

    Returns
    -------
    RigResult

    Examples
    --------
    >>> import dampviz as dv
    >>> cpl = seven_post_cpl(dv.Vehicle.v8_supercar(), c_front_wheel=4000.0, c_rear_wheel=3000.0)
    >>> round(cpl.cpl_front_n), round(cpl.cpl_rear_n)       # heave, linear method [N]
    (968, 1167)
    """
    f_min, f_max, v, a = _check_sweep(f_min_hz, f_max_hz, v_peak_m_s, a_max_m, mode,
                                      downforce_front_n, downforce_rear_n)
    if method not in ("linear", "time"):
        raise DampvizError(f"unknown method {method!r}; expected 'linear' or 'time'")
    has_c = c_front_wheel is not None or c_rear_wheel is not None
    if setup is not None and has_c:
        raise DampvizError("give either setup= or c_front_wheel/c_rear_wheel, not both")
    if setup is None and (c_front_wheel is None or c_rear_wheel is None):
        raise DampvizError("give setup= or both c_front_wheel and c_rear_wheel (linear damping "
                           "at the wheel [N*s/m]); neither was complete")
    df_f, df_r = float(downforce_front_n), float(downforce_rear_n)
    common = dict(mode=mode, method=method, f_min_hz=f_min, f_max_hz=f_max, v_peak_m_s=v,
                  a_max_m=a, downforce_front_n=df_f, downforce_rear_n=df_r)

    c_f = c_r = None
    if setup is not None:
        dp = damper_params_at_wheel(car, setup)
    else:
        c_f = np.asarray(c_front_wheel, dtype=float)
        c_r = np.asarray(c_rear_wheel, dtype=float)
        for name, c in (("c_front_wheel", c_f), ("c_rear_wheel", c_r)):
            if np.any(~np.isfinite(c)) or np.any(c <= 0):
                raise DampvizError(f"damping coefficient {name} must be > 0 N*s/m, got {c}")
        try:
            c_f, c_r = np.broadcast_arrays(c_f, c_r)
        except ValueError:
            raise DampvizError(f"c_front_wheel and c_rear_wheel must broadcast together, got "
                               f"shapes {np.shape(c_front_wheel)} and "
                               f"{np.shape(c_rear_wheel)}") from None
        dp = None

    if method == "linear":
        if setup is not None:
            lin = np.all(dp[:, :4] == dp[:, :1], axis=1)
            if not np.all(lin):
                bad = [c for c, ok in zip(CORNERS, lin) if not ok]
                raise DampvizError(f"method='linear' needs linear dampers; setup corners {bad} "
                                   f"are non-linear: use method='time', or pass their "
                                   f"equivalent_linear() coefficients at the wheel as "
                                   f"c_front_wheel/c_rear_wheel")
            c_corners = dp[:, 0][None, :]
            symmetric = dp[0, 0] == dp[1, 0] and dp[2, 0] == dp[3, 0]
            shape = ()
        else:
            shape = c_f.shape
            cf, cr = c_f.ravel(), c_r.ravel()
            c_corners = np.stack([cf, cf, cr, cr], axis=1)
            symmetric = True
        if not (isinstance(n_f, (int, np.integer)) and n_f >= 3):
            raise DampvizError(f"n_f must be an integer >= 3, got {n_f!r}")
        f, amp, cpl, mins, air, static = _linear_cpl(car, c_corners, mode, f_min, f_max, v, a,
                                                     df_f, df_r, int(n_f), symmetric)
        amp = amp.reshape(shape + amp.shape[1:])
        cpl = cpl.reshape(shape + (4,))
        mins = mins.reshape(shape + (4,))
        air = air.reshape(shape + (4,))
        jack = np.zeros_like(cpl)
        history = None
        duration = dt = None
    else:
        if setup is None:
            if c_f.ndim != 0:
                raise DampvizError(f"method='time' takes scalar c_front_wheel and c_rear_wheel, "
                                   f"got shapes {c_f.shape} and {c_r.shape}")
            dp = damper_params_at_wheel(car, {"front": float(c_f), "rear": float(c_r)})
        duration = _finite_positive("duration_s", duration_s, "s")
        dt = _finite_positive("dt_s", dt_s, "s")
        f, amp, cpl, mins, air, jack, static, history = _time_cpl(
            car, dp, mode, f_min, f_max, v, a, df_f, df_r, duration, dt, keep_history)

    front, rear = _axle_means(cpl)
    a_front, a_rear = _axle_means(amp)
    pf = 100.0 * cpl[..., :2] / static[:2]
    pr = 100.0 * cpl[..., 2:] / static[2:]
    per_tyre = _per_tyre_frame(static, cpl, mins, air, jack, c_f, c_r)
    return RigResult(
        cpl_front_n=_scalar(front), cpl_rear_n=_scalar(rear),
        cpl_front_pct=_scalar(pf.mean(axis=-1)), cpl_rear_pct=_scalar(pr.mean(axis=-1)),
        cpl_per_tyre_n=cpl, static_load_n=static, min_load_n=mins, airborne_pct=air,
        jacking_m=jack, per_tyre=per_tyre, f_hz=f, amplitude_per_tyre_n=amp,
        amplitude_front_n=a_front, amplitude_rear_n=a_rear,
        c_front_wheel_ns_m=None if c_f is None else _scalar(c_f),
        c_rear_wheel_ns_m=None if c_r is None else _scalar(c_r),
        duration_s=duration, dt_s=dt, history=history, **common)


# ------------------------------------------------------------------------------------------
# sweeps, iteration, clicks
# ------------------------------------------------------------------------------------------
def cpl_sweep(car, c_wheel_ns_m, hold=None, c_hold_wheel_ns_m=None, mode="heave",
              **rig_kwargs) -> CplSweep:
    """Linear CPL over damping values at the wheel (thesis Figures 5-3 to 5-6).

    Parameters
    ----------
    car : Vehicle
    c_wheel_ns_m : array_like (n,)
        Swept damping at the wheel [N*s/m].
    hold : {None, "front", "rear"}
        None: front and rear equal to each swept value (Figure 5-3). "rear": the rear is held at
        ``c_hold_wheel_ns_m`` and the front swept (Figure 5-4); "front": the front is held and the
        rear swept (Figure 5-5).
    c_hold_wheel_ns_m : float
        The held axle's damping at the wheel [N*s/m] (required with ``hold``).
    mode : str
        Rig mode, see :func:`seven_post_cpl`.
    **rig_kwargs
        Passed to :func:`seven_post_cpl` (sweep range, velocity, downforce, n_f).

    Returns
    -------
    CplSweep
    """
    c = np.atleast_1d(np.asarray(c_wheel_ns_m, dtype=float))
    if c.ndim != 1 or c.size < 1:
        raise DampvizError(f"c_wheel_ns_m must be a 1-D array of damping values, got shape "
                           f"{c.shape}")
    if hold is None:
        if c_hold_wheel_ns_m is not None:
            raise DampvizError("c_hold_wheel_ns_m needs hold='front' or hold='rear'")
        c_f, c_r, swept = c, c, "both"
    elif hold in ("front", "rear"):
        if c_hold_wheel_ns_m is None:
            raise DampvizError(f"hold={hold!r} needs c_hold_wheel_ns_m [N*s/m]")
        held = np.full_like(c, _finite_positive("c_hold_wheel_ns_m", c_hold_wheel_ns_m,
                                                "N*s/m"))
        if hold == "front":
            c_f, c_r, swept = held, c, "rear"
        else:
            c_f, c_r, swept = c, held, "front"
    else:
        raise DampvizError(f"hold must be None, 'front' or 'rear', got {hold!r}")
    res = seven_post_cpl(car, c_f, c_r, mode=mode, method="linear", **rig_kwargs)
    cf_n, cr_n = np.asarray(res.cpl_front_n), np.asarray(res.cpl_rear_n)
    i_f, i_r = int(np.argmin(cf_n)), int(np.argmin(cr_n))
    swept_values = c
    return CplSweep(swept=swept, mode=mode, c_front_wheel_ns_m=c_f, c_rear_wheel_ns_m=c_r,
                    cpl_front_n=cf_n, cpl_rear_n=cr_n,
                    cpl_front_pct=np.asarray(res.cpl_front_pct),
                    cpl_rear_pct=np.asarray(res.cpl_rear_pct),
                    optimum_front_ns_m=float(swept_values[i_f]),
                    optimum_rear_ns_m=float(swept_values[i_r]),
                    min_cpl_front_n=float(cf_n[i_f]), min_cpl_rear_n=float(cr_n[i_r]),
                    result=res)


def cpl_iteration(car, c_values_wheel_ns_m=None, n_iterations=3, mode="heave",
                  **rig_kwargs) -> CplIteration:
    """The iterative CPL procedure of thesis section 5.2, returned like Table 5-1.

    Step 0 sweeps equal front and rear damping and takes each axle's optimum (Figure 5-3). Then,
    alternately, the rear is held and the front optimised (Figures 5-4, 5-6), or the front held
    and the rear optimised (Figure 5-5), ``n_iterations`` times. dampviz's rig is not the
    commercial one, so the optima need not equal Table 5-1's (see :data:`TABLE_5_1_NOTE`).

    Parameters
    ----------
    car : Vehicle
    c_values_wheel_ns_m : array_like, optional
        Damping grid at the wheel [N*s/m]; default 500...8000 in steps of 20.
    n_iterations : int
        Number of one-axle optimisations after the equal-damping step (thesis: 3).
    mode : str
        Rig mode (thesis: heave).
    **rig_kwargs
        Passed to :func:`seven_post_cpl`.

    Returns
    -------
    CplIteration
    """
    if not (isinstance(n_iterations, (int, np.integer)) and 0 <= n_iterations <= len(_ORDINALS)):
        raise DampvizError(f"n_iterations must be an integer in [0, {len(_ORDINALS)}], got "
                           f"{n_iterations!r}")
    grid = (np.arange(500.0, 8000.0 + 1e-9, 20.0) if c_values_wheel_ns_m is None
            else np.asarray(c_values_wheel_ns_m, dtype=float))
    sweeps = []
    s0 = cpl_sweep(car, grid, mode=mode, **rig_kwargs)
    sweeps.append(s0)
    c_f, c_r = s0.optimum_front_ns_m, s0.optimum_rear_ns_m
    i_f = int(np.argmin(s0.cpl_front_n))
    i_r = int(np.argmin(s0.cpl_rear_n))
    rows = [("Equal damping coefficient front and rear", c_f, c_r, s0.min_cpl_front_n,
             s0.min_cpl_rear_n, float(s0.cpl_front_pct[i_f]), float(s0.cpl_rear_pct[i_r]))]
    for it in range(n_iterations):
        if it % 2 == 0:
            s = cpl_sweep(car, grid, hold="rear", c_hold_wheel_ns_m=c_r, mode=mode,
                          **rig_kwargs)
            c_f = s.optimum_front_ns_m
            i = int(np.argmin(s.cpl_front_n))
            label = f"Optimise front, {_ORDINALS[it]} iteration"
        else:
            s = cpl_sweep(car, grid, hold="front", c_hold_wheel_ns_m=c_f, mode=mode,
                          **rig_kwargs)
            c_r = s.optimum_rear_ns_m
            i = int(np.argmin(s.cpl_rear_n))
            label = f"Optimise rear, {_ORDINALS[it]} iteration"
        sweeps.append(s)
        rows.append((label, c_f, c_r, float(s.cpl_front_n[i]), float(s.cpl_rear_n[i]),
                     float(s.cpl_front_pct[i]), float(s.cpl_rear_pct[i])))
    table = pd.DataFrame(rows, columns=["analysis", "c_front_opt_wheel_ns_m",
                                        "c_rear_opt_wheel_ns_m", "cpl_front_n", "cpl_rear_n",
                                        "cpl_front_pct", "cpl_rear_pct"])
    table.attrs["note"] = TABLE_5_1_NOTE
    table.attrs["mode"] = mode
    return CplIteration(table=table, note=TABLE_5_1_NOTE, sweeps=tuple(sweeps))


def thesis_table_5_1() -> pd.DataFrame:
    """Table 5-1 as printed in the thesis (ChassisSim's rig; its CPL unit is not stated), for
    display next to :func:`cpl_iteration`'s table."""
    rows = [("Equal damping coefficient front and rear", 2700.0, 2300.0, 129.6, 132.2),
            ("Optimise front, first iteration", 3000.0, 2300.0, 129.5, 131.7),
            ("Optimise rear, second iteration", 3000.0, 2000.0, 129.5, 131.6),
            ("Optimise front, third iteration", 3200.0, 2000.0, 129.6, 131.5)]
    return pd.DataFrame(rows, columns=["analysis", "c_front_opt_wheel_ns_m",
                                       "c_rear_opt_wheel_ns_m", "cpl_front", "cpl_rear"])




def _adjuster_range(setup, target, adjuster):
    """(lo, hi) of an adjuster from the setup's damper model, if the setup exposes it."""
    axle = AXLE_OF[TARGET_CORNERS[target][0]]
    for attr in (f"{axle}_model", "models"):
        m = getattr(setup, attr, None)
        if isinstance(m, dict):
            m = m.get(axle)
        if m is not None and hasattr(m, "ranges"):
            return m.ranges[adjuster]
    return None


def cpl_click_steps(setup, target, adjuster, clicks=None, mode="heave", **rig_kwargs):
    """Time-domain CPL of a clicked setup over the click steps of one adjuster.

    Each click is simulated on the full car with the non-linear dampers (:func:`seven_post_cpl`,
    method "time"), so the dashboard can show which way each click helps.

    Parameters
    ----------
    setup : Setup
        A setup made from clicks (``Setup.from_clicks``).
    target : {"front", "rear", "FL", "FR", "RL", "RR"}
        Which dampers the adjuster moves (an axle moves both its corners).
    adjuster : {"ls_bump", "hs_bump", "ls_rebound", "hs_rebound"}
    clicks : sequence of int, optional
        Clicks to simulate (0 = fully closed = hardest). Default: the adjuster's whole range
        from the setup's damper model.
    mode : str
        Rig mode.
    **rig_kwargs
        Passed to :func:`seven_post_cpl` (sweep range, velocity, downforce, duration_s, dt_s).

    Returns
    -------
    CplClickSteps
    """
    if target not in TARGET_CORNERS:
        raise DampvizError(f"target must be one of {list(TARGET_CORNERS)}, got {target!r}")
    adjusters = ("ls_bump", "hs_bump", "ls_rebound", "hs_rebound")
    if adjuster not in adjusters:
        raise DampvizError(f"adjuster must be one of {list(adjusters)}, got {adjuster!r}")
    first = setup.corner(TARGET_CORNERS[target][0])
    current = None if first.clicks is None else int(first.clicks[adjuster])
    if current is None:
        raise DampvizError("cpl_click_steps needs a setup made from clicks (Setup.from_clicks); "
                           "this one is in direct mode")
    if clicks is None:
        rng = _adjuster_range(setup, target, adjuster)
        if rng is None:
            raise DampvizError("clicks must be given: the setup does not expose its damper "
                               "model's click range")
        clicks = np.arange(int(rng[0]), int(rng[1]) + 1)
    clicks = np.asarray(clicks)
    if clicks.ndim != 1 or clicks.size == 0 or not np.issubdtype(clicks.dtype, np.integer):
        raise DampvizError(f"clicks must be a non-empty 1-D sequence of integers, got {clicks!r}")
    rig_kwargs = dict(rig_kwargs)
    rig_kwargs["keep_history"] = False
    out = {k: [] for k in ("f", "r", "pf", "pr", "air", "jack")}
    for click in clicks:
        s = setup.with_clicks(target, adjuster, int(click))
        res = seven_post_cpl(s.vehicle, setup=s, mode=mode, method="time", **rig_kwargs)
        out["f"].append(res.cpl_front_n)
        out["r"].append(res.cpl_rear_n)
        out["pf"].append(res.cpl_front_pct)
        out["pr"].append(res.cpl_rear_pct)
        out["air"].append(res.airborne_pct)
        out["jack"].append(res.jacking_m)
    cf, cr = np.array(out["f"]), np.array(out["r"])
    hit = np.nonzero(clicks == current)[0]
    if hit.size:
        d_f, d_r = cf - cf[hit[0]], cr - cr[hit[0]]
    else:
        d_f = d_r = np.full(cf.shape, np.nan)
    return CplClickSteps(target=target, adjuster=adjuster, mode=mode, clicks=clicks.astype(int),
                         current_click=current, cpl_front_n=cf, cpl_rear_n=cr,
                         cpl_front_pct=np.array(out["pf"]), cpl_rear_pct=np.array(out["pr"]),
                         delta_front_n=d_f, delta_rear_n=d_r, airborne_pct=np.array(out["air"]),
                         jacking_m=np.array(out["jack"]))
