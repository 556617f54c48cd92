"""Evaluation criterion R (tyre load fluctuation, eqs. 4.1-4.7): thesis band method and exact spectral method.

Two methods, and every result says which produced it:

``method="thesis"``
    Eqs. 4.4-4.7 exactly as the Appendix B.3/B.4 script computes them: one band of width h around
    each grid frequency, the band RMS road displacement Z1 by the exact integral of eq. 4.4, the
    unsprung displacement Z2 = |H_u(f_n)|*Z1 (magnitudes only: the phase is dropped) and
    R = k_t*sqrt(sum (Z1 - Z2)^2) / W, with the script's own static-load normalisation
    W = (m_half*wdf + m_uF)*g at the front and (m_half*(1-wdf) + m_uR)*g at the rear
    (NOTES.md). Table 4-2 reproduces with the ``thesis-script`` road and g = 9.18 (the script's
    typo for 9.81; the optima do not depend on g).
``method="spectral"``
    The phase-aware tyre-load fluctuation: the tyre force is (k_t + j w c_t)*(z_road - z_u), so
    sigma_F^2 = integral |k_t + j 2 pi f c_t|^2 |1 - H_u(f)|^2 G(f) df (trapezoidal on the grid)
    and R = sigma_F / (static corner load m_total*share/2*g). For the quarter car the static load
    is (m_1/4 + m_u)*g, eq. 4.1, which is the same corner load.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
import pandas as pd

from .errors import DampvizError
from .frf import quarter_car_frf
from .road import RoadPSD, road_psd
from .vehicle import G_STANDARD

__all__ = [
    "CriterionResult", "CriterionSweep", "CriterionMap", "evaluation_criterion",
    "quarter_car_criterion", "criterion_sweep", "criterion_map", "optimise_linear_damping",
    "default_f_grid", "METHODS",
]

METHODS = ("thesis", "spectral")
METHOD_LABELS = {
    "thesis": "thesis band method (eqs. 4.4-4.7, phase dropped, Appendix B normalisation)",
    "spectral": "spectral method (phase-aware |1 - H_u|^2 G(f), static corner load)",
}


def default_f_grid():
    """The thesis' grid: 0 to 24 Hz in steps of 0.01 Hz (``hz = 1:0.01:25; f = hz - 1``) [Hz]."""
    return np.arange(0, 2401) * 0.01


def _method(method):
    if method not in METHODS:
        raise DampvizError(f"method must be 'thesis' or 'spectral', got {method!r}")
    return method


def _grid(f_hz):
    f = default_f_grid() if f_hz is None else np.asarray(f_hz, dtype=float).ravel()
    if f.size < 2 or np.any(~np.isfinite(f)) or np.any(f < 0) or np.any(np.diff(f) <= 0):
        raise DampvizError("f_hz must be an increasing grid of >= 2 frequencies >= 0 Hz")
    return f


def _road(road):
    if road is None:
        return road_psd("thesis-script")
    if isinstance(road, str):
        return road_psd(road)
    if not isinstance(road, RoadPSD):
        raise DampvizError(f"road must be a RoadPSD or a preset name, got {type(road).__name__}")
    return road


def _damping_array(c, name):
    """Damping at the wheel as a float array, finite and >= 0 [N*s/m]; the message names the
    first bad value (not the whole array)."""
    try:
        arr = np.asarray(c, dtype=float)
    except (TypeError, ValueError):
        raise DampvizError(f"{name} must be a number or an array of numbers [N*s/m], got "
                           f"{c!r}") from None
    bad = ~np.isfinite(arr) | (arr < 0)
    if np.any(bad):
        first = float(arr[bad].ravel()[0])
        raise DampvizError(f"{name} must be finite and >= 0 N*s/m, got {first!r}"
                           + (f" ({int(bad.sum())} of {arr.size} values bad)" if arr.ndim else ""))
    return arr


def _g(g):
    if not (np.isfinite(g) and g > 0):
        raise DampvizError(f"g must be > 0 m/s^2, got {g}")
    return float(g)


def _band_edges(f):
    """Band edges around each grid point: half a step either side on a uniform grid (the
    thesis' h = 0.01 Hz bands, the first one [-h/2, h/2] around f = 0); on an uneven grid the
    midpoints between neighbours, so the bands tile the range without gaps or overlaps [Hz]."""
    mid = 0.5 * (f[1:] + f[:-1])
    return np.concatenate([[f[0] - (mid[0] - f[0])], mid, [f[-1] + (f[-1] - mid[-1])]])


def _band_weights(f, road):
    """Thesis band weights Z1bar^2 (eq. 4.4): the exact road mean square in each band [m^2]."""
    e = _band_edges(f)
    return road.band_ms(e[:-1], e[1:])


def _trapz_weights(f):
    w = np.zeros_like(f)
    d = np.diff(f)
    w[:-1] += d / 2.0
    w[1:] += d / 2.0
    return w


# --- compiled kernel --------------------------------------------------------------------------
@numba.njit(cache=True, fastmath=False)
def _pair_sums(cf, cr, w, road_r, band_w, spec_w, p, spectral):  # pragma: no cover - compiled
    """The thesis band terms and the spectral integrand of both tyres for one damping pair
    (cf, cr at the wheel [N*s/m]): (thesis front, thesis rear, spectral front, spectral rear).
    p as :func:`_half_car_r_sums`."""
    tf_ = 0.0
    tr_ = 0.0
    sf_ = 0.0
    sr_ = 0.0
    m_uf, m_ur, m_s, inertia, lf, lr, ksf, ksr, ktf, ktr, ctf, ctr = (
        p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9], p[10], p[11])
    for k in range(w.size):
        wk = w[k]
        w2 = wk * wk
        s_f = complex(ksf, wk * cf)
        s_r = complex(ksr, wk * cr)
        t_f = complex(ktf, wk * ctf)
        t_r = complex(ktr, wk * ctr)
        u_f = 1.0 / (t_f + s_f - m_uf * w2)
        u_r = 1.0 / (t_r + s_r - m_ur * w2)
        p_f = s_f * s_f * u_f
        p_r = s_r * s_r * u_r
        b11 = s_f + s_r - p_f - p_r - m_s * w2
        b12 = (p_f - s_f) * lf + (s_r - p_r) * lr
        b22 = (s_f - p_f) * lf * lf + (s_r - p_r) * lr * lr - inertia * w2
        rr = road_r[k]
        q_f = s_f * u_f * t_f
        q_r = s_r * u_r * t_r * rr
        r1 = q_f + q_r
        r2 = lr * q_r - lf * q_f
        inv_det = 1.0 / (b11 * b22 - b12 * b12)
        heave = (r1 * b22 - b12 * r2) * inv_det
        pitch = (b11 * r2 - b12 * r1) * inv_det
        z_f = u_f * (t_f + s_f * (heave - lf * pitch))
        z_r = u_r * (t_r * rr + s_r * (heave + lr * pitch))
        if spectral:
            d_f = t_f * (1.0 - z_f)
            d_r = t_r * (rr - z_r)
            sf_ += spec_w[k] * (d_f.real * d_f.real + d_f.imag * d_f.imag)
            sr_ += spec_w[k] * (d_r.real * d_r.real + d_r.imag * d_r.imag)
        else:
            a_f = 1.0 - abs(z_f)
            a_r = 1.0 - abs(z_r)
            tf_ += band_w[k] * a_f * a_f
            tr_ += band_w[k] * a_r * a_r
    return tf_, tr_, sf_, sr_


@numba.njit(cache=True, fastmath=False, parallel=True)
def _half_car_r_sums(cf, cr, w, road_r, band_w, spec_w, p, spectral):  # pragma: no cover - compiled
    """For each damping pair, sum the thesis band terms and the spectral integrand for both tyres.

    p = (m_uF, m_uR, m_half, I, lf, lr, ksF, ksR, ktF, ktR, ctF, ctR).
    Returns (N, 4): thesis front, thesis rear, spectral front, spectral rear (un-normalised).
    """
    n = cf.size
    out = np.zeros((n, 4))
    for i in numba.prange(n):
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = _pair_sums(
            cf[i], cr[i], w, road_r, band_w, spec_w, p, spectral)
    return out


@numba.njit(cache=True, fastmath=False)
def _half_car_r_sums_few(cf, cr, w, road_r, band_w, spec_w, p, spectral):  # pragma: no cover
    """:func:`_half_car_r_sums` in one thread, for a few pairs: the same arithmetic (one
    :func:`_pair_sums` per pair) without starting the parallel loop's threads, which costs
    about 15 ms per call on a busy 2-core machine against 0.3 ms for one pair's sums."""
    n = cf.size
    out = np.zeros((n, 4))
    for i in range(n):
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = _pair_sums(
            cf[i], cr[i], w, road_r, band_w, spec_w, p, spectral)
    return out


#: Fewer damping pairs than this are summed in one thread (:func:`_half_car_r_sums_few`).
PARALLEL_MIN_PAIRS = 16


def _params(car):
    return np.array([car.m_u_front_kg, car.m_u_rear_kg, car.m_half_kg, car.i_pitch_half_kg_m2,
                     car.l_front_m, car.l_rear_m, car.k_wheel_front_n_m, car.k_wheel_rear_n_m,
                     car.k_tyre_front_n_m, car.k_tyre_rear_n_m, car.c_tyre_front_ns_m,
                     car.c_tyre_rear_ns_m])


def thesis_static_load_n(car, axle, g):
    """Appendix B's normalising load: (m_half*wdf + m_uF)*g front, (m_half*(1-wdf) + m_uR)*g
    rear [N]. Used only by ``method="thesis"`` (NOTES.md)."""
    share = car.axle_share(axle)
    return (car.m_half_kg * share + car.m_u(axle)) * g


@dataclass(frozen=True)
class CriterionResult:
    """Evaluation criterion R per tyre.

    Attributes
    ----------
    front, rear : float or ndarray
        R of the front and rear tyre [-], shaped like the broadcast damping inputs.
    method : str
        "thesis" or "spectral".
    method_label : str
        What the method does, for display.
    road : RoadPSD
    g : float
        Gravity used in the normalisation [m/s^2].
    static_load_front_n, static_load_rear_n : float
        The normalising static loads [N].
    sigma_front_n, sigma_rear_n : float or ndarray
        Tyre-load fluctuation before normalisation [N] (thesis: k_t*sqrt(sum (Z1-Z2)^2)).
    c_front_wheel, c_rear_wheel : ndarray
        Damping at the wheel [N*s/m].
    speed_m_s : float or None
    """

    front: object
    rear: object
    method: str
    method_label: str
    road: RoadPSD
    g: float
    static_load_front_n: float
    static_load_rear_n: float
    sigma_front_n: object
    sigma_rear_n: object
    c_front_wheel: np.ndarray
    c_rear_wheel: np.ndarray
    speed_m_s: float | None = None


def evaluation_criterion(car, c_front_wheel, c_rear_wheel, road=None, method="thesis",
                         g=G_STANDARD, f_hz=None, speed_m_s=None):
    """Evaluation criterion R of the half car's front and rear tyres (eqs. 4.1-4.7).

    Parameters
    ----------
    car : Vehicle
    c_front_wheel, c_rear_wheel : float or ndarray
        Damping at the wheel [N*s/m]; broadcast together (N values -> N results in one call).
    road : RoadPSD or str, optional
        Road PSD; default ``road_psd("thesis-script")``.
    method : {"thesis", "spectral"}
        See the module docstring.
    g : float
        Gravity for the normalisation [m/s^2]; default 9.81 (Table 4-2 reproduces with 9.18).
    f_hz : ndarray, optional
        Frequency grid [Hz]; default 0-24 Hz in 0.01 Hz steps.
    speed_m_s : float, optional
        Car speed [m/s]; delays the rear road input by wheelbase/speed. None (default, the
        thesis): the same input at both wheels.

    Returns
    -------
    CriterionResult

    Examples
    --------
    >>> import dampviz as dv
    >>> r = evaluation_criterion(dv.Vehicle.v8_supercar(), 4000.0, 3000.0)
    >>> round(float(r.front), 3), round(float(r.rear), 3)
    (1.989, 3.325)
    """
    method = _method(method)
    g = _g(g)
    road = _road(road)
    f = _grid(f_hz)
    cf = _damping_array(c_front_wheel, "c_front_wheel")
    cr = _damping_array(c_rear_wheel, "c_rear_wheel")
    if speed_m_s is not None and not (np.isfinite(speed_m_s) and speed_m_s > 0):
        raise DampvizError(f"speed_m_s must be > 0 m/s or None, got {speed_m_s}")
    try:
        cf_b, cr_b = np.broadcast_arrays(cf, cr)
    except ValueError:
        raise DampvizError(f"c_front_wheel and c_rear_wheel must broadcast together, got shapes "
                           f"{cf.shape} and {cr.shape}") from None
    shape = cf_b.shape
    w = 2.0 * np.pi * f
    road_r = (np.ones_like(w, dtype=complex) if speed_m_s is None
              else np.exp(-1j * w * car.wheelbase_m / speed_m_s))
    band_w = _band_weights(f, road) if method == "thesis" else np.zeros_like(f)
    spec_w = _trapz_weights(f) * road.psd(f) if method == "spectral" else np.zeros_like(f)
    kernel = _half_car_r_sums if cf_b.size >= PARALLEL_MIN_PAIRS else _half_car_r_sums_few
    sums = kernel(np.ascontiguousarray(cf_b.ravel()),
                            np.ascontiguousarray(cr_b.ravel()), w, road_r, band_w, spec_w,
                            _params(car), method == "spectral")
    if method == "thesis":
        sig_f = car.k_tyre_front_n_m * np.sqrt(sums[:, 0])
        sig_r = car.k_tyre_rear_n_m * np.sqrt(sums[:, 1])
        w_f = thesis_static_load_n(car, "front", g)
        w_r = thesis_static_load_n(car, "rear", g)
    else:
        sig_f = np.sqrt(sums[:, 2])
        sig_r = np.sqrt(sums[:, 3])
        w_f = car.static_corner_load_n("front", g)
        w_r = car.static_corner_load_n("rear", g)

    def shaped(x):
        x = x.reshape(shape)
        return float(x) if x.ndim == 0 else x

    return CriterionResult(front=shaped(sig_f / w_f), rear=shaped(sig_r / w_r), method=method,
                           method_label=METHOD_LABELS[method], road=road, g=g,
                           static_load_front_n=w_f, static_load_rear_n=w_r,
                           sigma_front_n=shaped(sig_f), sigma_rear_n=shaped(sig_r),
                           c_front_wheel=cf, c_rear_wheel=cr, speed_m_s=speed_m_s)


def quarter_car_criterion(car, c_wheel, road=None, method="thesis", axle="front", g=G_STANDARD,
                          f_hz=None):
    """Evaluation criterion R of the quarter car, eq. 4.1 (thesis) or its spectral form.

    Parameters
    ----------
    car : Vehicle
    c_wheel : float or ndarray
        Damping at the wheel [N*s/m].
    road : RoadPSD or str, optional
        Default ``road_psd("thesis-script")``.
    method : {"thesis", "spectral"}
    axle : {"front", "rear"}
    g : float
        [m/s^2].
    f_hz : ndarray, optional
        Default 0-24 Hz in 0.01 Hz steps.

    Returns
    -------
    float or ndarray
        R, shaped like ``c_wheel``. Normalised by (m_1/4 + m_u)*g (eq. 4.1), the corner load.
    """
    method = _method(method)
    g = _g(g)
    road = _road(road)
    f = _grid(f_hz)
    q = quarter_car_frf(car, c_wheel, f, axle=axle)
    load = (car.corner_sprung_mass_kg(axle) + car.m_u(axle)) * g
    if method == "thesis":
        z1 = np.sqrt(_band_weights(f, road))
        sigma = car.k_tyre(axle) * np.sqrt(np.sum((z1 - np.abs(q.unsprung) * z1) ** 2, axis=-1))
    else:
        t = car.k_tyre(axle) + 1j * 2 * np.pi * f * car.c_tyre(axle)
        integrand = np.abs(t * q.tyre_deflection) ** 2 * road.psd(f)
        sigma = np.sqrt(np.sum(integrand * _trapz_weights(f), axis=-1))
    r = sigma / load
    return float(r) if np.ndim(r) == 0 else r


@dataclass(frozen=True)
class CriterionSweep:
    """R over a damping sweep.

    Attributes
    ----------
    c_grid : ndarray
        Swept damping at the wheel [N*s/m].
    swept : str
        "both" (equal front and rear), "front" (rear held) or "rear" (front held).
    held_c_wheel : float or None
        Damping of the held axle at the wheel [N*s/m].
    front, rear : ndarray
        R of each tyre along the sweep.
    c_opt_front, c_opt_rear : float
        Damping at the minimum R of each tyre [N*s/m].
    r_min_front, r_min_rear : float
    method : str
    """

    c_grid: np.ndarray
    swept: str
    held_c_wheel: float | None
    front: np.ndarray
    rear: np.ndarray
    c_opt_front: float
    c_opt_rear: float
    r_min_front: float
    r_min_rear: float
    method: str
    method_label: str


def criterion_sweep(car, c_grid=None, road=None, method="thesis", swept="both",
                    held_c_wheel=None, g=G_STANDARD, f_hz=None, speed_m_s=None,
                    refine_step=None):
    """R of both tyres along a damping sweep, equal or with one axle held.

    Parameters
    ----------
    car : Vehicle
    c_grid : ndarray, optional
        Damping values at the wheel [N*s/m]; default 1000-8000 in steps of 20 (Appendix B).
    swept : {"both", "front", "rear"}
        "both": front = rear = c; "front": sweep the front with the rear held at
        ``held_c_wheel``; "rear": the other way round.
    held_c_wheel : float
        Damping of the held axle at the wheel [N*s/m] (required unless swept="both").
    refine_step : float, optional
        Coarse-then-fine search [N*s/m]: after the sweep over ``c_grid``, every ``refine_step``
        within one coarse step either side of each tyre's coarse optimum is added, so a coarse
        grid (say every 100 N*s/m) finds the optimum to ``refine_step`` (say 10) at a fraction of
        the cost of a uniform fine grid. R is smooth in c (eq. 4.5), so the refined points lie on
        the same curve. The result holds the union of both grids, sorted.

    Returns
    -------
    CriterionSweep
    """
    c = (np.arange(1000.0, 8001.0, 20.0) if c_grid is None
         else _damping_array(c_grid, "c_grid").ravel())
    if c.size < 1:
        raise DampvizError("c_grid must hold at least one damping value")
    if swept == "both":
        cf, cr, held = c, c, None
    elif swept in ("front", "rear"):
        if held_c_wheel is None:
            raise DampvizError(f"swept='{swept}' needs held_c_wheel [N*s/m]")
        held_arr = _damping_array(held_c_wheel, "held_c_wheel")
        if held_arr.ndim != 0:
            raise DampvizError(f"held_c_wheel must be one damping value [N*s/m], got shape "
                               f"{held_arr.shape}")
        held = float(held_arr)
        cf, cr = (c, np.full_like(c, held)) if swept == "front" else (np.full_like(c, held), c)
    else:
        raise DampvizError(f"swept must be 'both', 'front' or 'rear', got {swept!r}")
    kw = dict(road=road, method=method, g=g, f_hz=f_hz, speed_m_s=speed_m_s)
    res = evaluation_criterion(car, cf, cr, **kw)
    front, rear = np.asarray(res.front, float), np.asarray(res.rear, float)
    if refine_step is not None:
        c, front, rear = _refine(car, c, front, rear, swept, held, refine_step, kw)
    i_f = int(np.argmin(front))
    i_r = int(np.argmin(rear))
    return CriterionSweep(c_grid=c, swept=swept, held_c_wheel=held, front=front,
                          rear=rear, c_opt_front=float(c[i_f]), c_opt_rear=float(c[i_r]),
                          r_min_front=float(front[i_f]), r_min_rear=float(rear[i_r]),
                          method=res.method, method_label=res.method_label)


def _refine(car, c, front, rear, swept, held, step, kw):
    """Add every ``step`` [N*s/m] within one coarse grid step of each tyre's coarse optimum
    (only the swept tyre's when one axle is held) to a sweep; returns (c, front, rear) sorted."""
    step = float(_damping_array(step, "refine_step"))
    if not step > 0:
        raise DampvizError(f"refine_step must be > 0 N*s/m, got {step!r}")
    order = np.argsort(c)
    c, front, rear = c[order], front[order], rear[order]
    fine = []
    for r, tyre in ((front, "front"), (rear, "rear")):
        if swept not in ("both", tyre):
            continue
        i = int(np.argmin(r))
        lo = c[max(i - 1, 0)] if c.size > 1 else c[i] - step
        hi = c[min(i + 1, c.size - 1)] if c.size > 1 else c[i] + step
        fine.append(np.arange(lo, hi + 0.5 * step, step))
    extra = np.setdiff1d(np.concatenate(fine), c)
    extra = extra[extra > 0]
    if extra.size == 0:
        return c, front, rear
    held_arr = np.full_like(extra, held if held is not None else 0.0)
    ef, er = {"both": (extra, extra), "front": (extra, held_arr),
              "rear": (held_arr, extra)}[swept]
    more = evaluation_criterion(car, ef, er, **kw)
    c_all = np.concatenate([c, extra])
    order = np.argsort(c_all)
    return (c_all[order], np.concatenate([front, np.asarray(more.front, float)])[order],
            np.concatenate([rear, np.asarray(more.rear, float)])[order])


@dataclass(frozen=True)
class CriterionMap:
    """R over a (c_front, c_rear) grid.

    Attributes
    ----------
    c_front_grid, c_rear_grid : ndarray
        Damping at the wheel [N*s/m].
    front, rear : ndarray
        R, shape (len(c_rear_grid), len(c_front_grid)): rows are rear values.
    method : str
    """

    c_front_grid: np.ndarray
    c_rear_grid: np.ndarray
    front: np.ndarray
    rear: np.ndarray
    method: str
    method_label: str

    @property
    def total(self):
        """Sum of the front and rear R, a single figure of merit for the map [-]."""
        return self.front + self.rear


def criterion_map(car, c_front_grid=None, c_rear_grid=None, road=None, method="thesis",
                  g=G_STANDARD, f_hz=None, speed_m_s=None, n=71):
    """R of both tyres over a 2-D grid of front and rear damping (default 71 x 71).

    Parameters
    ----------
    c_front_grid, c_rear_grid : ndarray, optional
        Damping at the wheel [N*s/m]; default ``n`` values from 1000 to 8000.

    Returns
    -------
    CriterionMap
    """
    if (c_front_grid is None or c_rear_grid is None) and not (
            isinstance(n, (int, np.integer)) and not isinstance(n, bool) and n >= 2):
        raise DampvizError(f"n (grid points per axis) must be an integer >= 2, got {n!r}")
    cfg = (np.linspace(1000.0, 8000.0, n) if c_front_grid is None
           else _damping_array(c_front_grid, "c_front_grid").ravel())
    crg = (np.linspace(1000.0, 8000.0, n) if c_rear_grid is None
           else _damping_array(c_rear_grid, "c_rear_grid").ravel())
    for name, grid in (("c_front_grid", cfg), ("c_rear_grid", crg)):
        if grid.size < 1:
            raise DampvizError(f"{name} must hold at least one damping value [N*s/m]")
    cf, cr = np.meshgrid(cfg, crg)
    res = evaluation_criterion(car, cf, cr, road=road, method=method, g=g, f_hz=f_hz,
                               speed_m_s=speed_m_s)
    return CriterionMap(c_front_grid=cfg, c_rear_grid=crg, front=res.front, rear=res.rear,
                        method=res.method, method_label=res.method_label)


def optimise_linear_damping(car, road=None, method="thesis", c_grid=None, g=G_STANDARD,
                            f_hz=None, speed_m_s=None, max_rows=10):
    """The iterative optimisation of section 4.3, as a table shaped like Table 4-2.

    Row 1 sweeps equal front and rear damping. Row 2 holds the rear at row 1's rear optimum and
    sweeps the front; the rows then alternate (hold the axle just optimised, sweep the other)
    until the swept axle's optimum no longer changes, or ``max_rows`` rows.

    Parameters
    ----------
    car : Vehicle
    road, method, g, f_hz, speed_m_s
        As :func:`evaluation_criterion`.
    c_grid : ndarray, optional
        Damping values at the wheel [N*s/m]; default 1000-8000 step 20 (Appendix B).
    max_rows : int
        At most this many rows (10).

    Returns
    -------
    pandas.DataFrame
        Columns: ``analysis``, ``c_front_opt_ns_m``, ``c_rear_opt_ns_m`` (NaN where that axle was
        held), ``r_front_min``, ``r_rear_min`` (NaN where not optimised), ``c_front_wheel_ns_m``,
        ``c_rear_wheel_ns_m`` (the setting after the row), ``method``.
    """
    if not (isinstance(max_rows, int) and max_rows >= 1):
        raise DampvizError(f"max_rows must be an integer >= 1, got {max_rows!r}")
    kw = dict(road=road, method=method, g=g, f_hz=f_hz, speed_m_s=speed_m_s)
    rows = []
    s = criterion_sweep(car, c_grid, swept="both", **kw)
    c_f, c_r = s.c_opt_front, s.c_opt_rear
    rows.append(dict(analysis="Equal damping front and rear", c_front_opt_ns_m=c_f,
                     c_rear_opt_ns_m=c_r, r_front_min=s.r_min_front, r_rear_min=s.r_min_rear,
                     c_front_wheel_ns_m=c_f, c_rear_wheel_ns_m=c_r, method=s.method))
    axle = "front"
    last = {"front": c_f, "rear": c_r}
    for k in range(2, max_rows + 1):
        held = c_r if axle == "front" else c_f
        s = criterion_sweep(car, c_grid, swept=axle, held_c_wheel=held, **kw)
        if axle == "front":
            c_f = s.c_opt_front
            row = dict(analysis=f"Optimise front, iteration {k - 1}", c_front_opt_ns_m=c_f,
                       c_rear_opt_ns_m=np.nan, r_front_min=s.r_min_front, r_rear_min=np.nan)
        else:
            c_r = s.c_opt_rear
            row = dict(analysis=f"Optimise rear, iteration {k - 1}", c_front_opt_ns_m=np.nan,
                       c_rear_opt_ns_m=c_r, r_front_min=np.nan, r_rear_min=s.r_min_rear)
        row.update(c_front_wheel_ns_m=c_f, c_rear_wheel_ns_m=c_r, method=s.method)
        rows.append(row)
        new = c_f if axle == "front" else c_r
        if k > 2 and new == last[axle]:
            break
        last[axle] = new
        axle = "rear" if axle == "front" else "front"
    return pd.DataFrame(rows)
