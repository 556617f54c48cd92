"""Lap time that responds to the dampers: the quasi-steady lap with grip from the four tyres' loads.

The point-mass lap of :mod:`dampviz.lap` has a constant friction coefficient, so every damper
setup laps in the same time. Here the grip at each point of the lap comes from the four tyres'
dynamic loads through the load-sensitive tyre of :mod:`dampviz.tyre` (thesis eq. 1.7, Figure
1-6): a tyre whose load fluctuates gives less traction on average than at a steady load.

The chain (:func:`grip_lap`):

1. **Loads.** The 7-DOF full car (:func:`dampviz.lap.simulate_lap`) is run on the road and the
   load transfer of a speed profile. Its tyre loads F_z,i(t) hold the static load and downforce,
   the load transfer through the body's motion (springs, dampers, roll and pitch) and the
   road-induced fluctuation.
2. **Grip factor.** With r(F_z) = mu(F_z)/mu0 the tyre's relative friction, the grip of the car
   at time t, as a share of the point mass's mu0*(sum F_z), is

       f(t) = <sum_i r(F_z,i)*F_z,i> / <sum_i F_z,i>,

   the brackets a centred moving average over ``window_s`` (at least one wheel-hop period,
   so that the lap time follows the mean effect of the fluctuation, not its phase). The driven
   rear axle gets its own factor from RL and RR. f is mapped onto the distance nodes of the
   point-mass lap, which multiplies mu by it (:func:`dampviz.lap.point_mass_lap`'s
   ``grip_factor`` hook): a new speed profile.
3. **Fixed point.** The speed profile changes the load transfer and the road's frequency
   content, so 1 and 2 are repeated (each repeat is one full-car run) until no segment time
   changes by more than ``tol_s`` between passes; otherwise :class:`~dampviz.errors.
   DampvizError` names the segment that is still moving.

The **reference** is the same fixed point with the tyres at their quasi-static loads: static
load, downforce and the steady-state load transfer of the same accelerations (K q = F, no road,
no body dynamics). It does not depend on the dampers and is cached; ``time_lost_s`` per segment
is what the dampers and the road cost against it. With ``load_sensitivity = 0`` every factor is
exactly 1 and the lap is exactly :func:`dampviz.lap.point_mass_lap`.

:func:`lap_time_sweep` is the thesis' section 6.2 study (Figures 6-5, 6-6 and 6-9): all damping
coefficients (or one adjuster) scaled by factors, as direct coefficients.
"""

from __future__ import annotations

import functools
import math
import threading
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .damper import ADJUSTERS, AXLE_CORNERS, AXLE_OF
from .errors import DampvizError
from .fullcar import full_car_model, simulate_full_car
from .lap import (CORNERS, LapParameters, PointMassLap, _car_and_dampers, _lap_log,
                  default_track, lap_inputs, point_mass_lap)
from .logs import DamperLog
from .track import Track
from .tyre import Tyre, touring_car_slick
from .vehicle import Vehicle

__all__ = ["GripLap", "LapTimeSweep", "grip_lap", "lap_time_sweep", "wheel_hop_period_s",
           "quasi_static_tyre_loads", "SWEEP_SCALE_FIG_6_5"]

#: Figure 6-5's abscissa: damping from -50 % to +100 % of the CPL optimum, as factors.
SWEEP_SCALE_FIG_6_5 = tuple(float(x) for x in np.linspace(0.5, 2.0, 13))


def wheel_hop_period_s(car: Vehicle) -> float:
    """Longest wheel-hop period of the car, 2*pi*sqrt(m_u / (k_tyre + k_wheel)) [s].

    The unsprung mass on the tyre and the suspension spring (at the wheel), body fixed; the
    larger of front and rear.

    Parameters
    ----------
    car : Vehicle
    """
    periods = []
    for axle in ("front", "rear"):
        k = car.k_tyre(axle) + car.k_wheel(axle)
        periods.append(2.0 * math.pi * math.sqrt(car.m_u(axle) / k))
    return max(periods)


def quasi_static_tyre_loads(car: Vehicle, loads: dict) -> np.ndarray:
    """Tyre loads (T, 4) FL, FR, RL, RR of the steady state under the lap's loads [N].

    Solves K q = F(t) for the sprung-mass loads (heave, pitch and roll through the springs) and
    adds the loads put straight into the tyres: F_z = F_static + tyre_n - k_t*(J_t q). No road
    input and no inertia, so these are the loads the lap would give with perfectly controlled
    body and wheels (clipped at 0).

    Parameters
    ----------
    car : Vehicle
    loads : dict
        ``heave_n``, ``pitch_nm``, ``roll_nm`` (T,) and ``tyre_n`` (T, 4), as
        :func:`dampviz.lap.load_transfer` returns them [N, N*m].
    """
    model = full_car_model(car)
    n_t = np.asarray(loads["heave_n"]).shape[0]
    f = np.zeros((7, n_t))
    f[0] = loads["heave_n"]
    f[1] = loads["pitch_nm"]
    f[2] = loads["roll_nm"]
    q = np.linalg.solve(model.k_matrix, f)                     # (7, T)
    fz = (model.static_tyre_load_n[:, None] - model.k_tyre_n_m[:, None] * (model.j_tyre @ q)).T
    return np.maximum(fz + np.asarray(loads["tyre_n"], dtype=float), 0.0)


# ------------------------------------------------------------------------------------------
# grip factors
# ------------------------------------------------------------------------------------------
def _moving_average_periodic(x: np.ndarray, w: int) -> np.ndarray:
    """Centred moving average over w samples of a periodic series (axis 0)."""
    if w <= 1:
        return x
    n = x.shape[0]
    h = w // 2
    ext = np.concatenate([x[n - h - 1:], x, x[:w - h]])
    cs = np.cumsum(ext, axis=0)
    return (cs[w:w + n] - cs[:n]) / w


def _grip_factors(tyre: Tyre, fz: np.ndarray, distance_m: np.ndarray, window_n: int,
                  s_nodes: np.ndarray, length_m: float):
    """(f_all, f_rear) on the nodes, and the windowed f_all on the samples."""
    on = fz > 0.0
    rel = tyre.relative_mu(np.where(on, fz, tyre.fz0_n))
    num = np.where(on, rel * fz, 0.0)
    den = np.where(on, fz, 0.0)
    num_all = _moving_average_periodic(num.sum(axis=1), window_n)
    den_all = _moving_average_periodic(den.sum(axis=1), window_n)
    num_r = _moving_average_periodic(num[:, 2] + num[:, 3], window_n)
    den_r = _moving_average_periodic(den[:, 2] + den[:, 3], window_n)
    f_all = num_all / den_all
    with np.errstate(invalid="ignore", divide="ignore"):
        f_rear = np.where(den_r > 0.0, num_r / np.where(den_r > 0.0, den_r, 1.0), 1.0)
    if not (np.all(np.isfinite(f_all)) and np.all(f_all > 0)):
        raise DampvizError("grip factor not finite and positive: the car is off the ground for "
                           "longer than the averaging window")
    f_rear = np.maximum(f_rear, 1e-3)
    nodes_all = np.interp(s_nodes, distance_m, f_all, period=length_m)
    nodes_rear = np.interp(s_nodes, distance_m, f_rear, period=length_m)
    return nodes_all, nodes_rear, f_all


def _segment_times(lap: PointMassLap, track: Track) -> np.ndarray:
    """Time spent in each segment of the track [s]."""
    edges = [seg.s_start_m for seg in track.segments] + [track.length_m]
    t = np.interp(edges, lap.s_m, lap.t_s)
    return np.diff(t)


def _segment_of(distance_m: np.ndarray, track: Track) -> np.ndarray:
    starts = np.array([seg.s_start_m for seg in track.segments])
    return np.clip(np.searchsorted(starts, distance_m, side="right") - 1, 0, len(starts) - 1)


def _not_converged(track, seg_prev, seg_new, tol_s, passes, what):
    moved = np.abs(seg_new - seg_prev)
    i = int(np.argmax(moved))
    raise DampvizError(
        f"{what} did not converge in {passes} passes: segment '{track.segments[i].name}' still "
        f"moved {moved[i] * 1e3:.2f} ms between the last two passes (tolerance "
        f"{tol_s * 1e3:.2f} ms); raise max_passes or tol_s, or check the tyre and the setup")


# ------------------------------------------------------------------------------------------
# the reference: quasi-static loads, cached
# ------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class _Reference:
    lap: PointMassLap
    point_mass: PointMassLap
    fz_n: np.ndarray
    distance_m: np.ndarray
    passes: int
    f_all: np.ndarray
    f_rear: np.ndarray
    efficiency_pct: np.ndarray


@functools.lru_cache(maxsize=8)
def _reference(car, track, params, tyre, seed, fs, run_in_s, window_n, max_passes, tol_s):
    pm = point_mass_lap(car, track, params)
    s_nodes = pm.s_m[:-1]
    lap = pm
    seg = _segment_times(lap, track)
    for k in range(1, max_passes + 1):
        inp = lap_inputs(car, track, params, seed, fs, 0.0, False, run_in_s, lap=lap)
        n0 = inp.n_run_in
        fz = quasi_static_tyre_loads(car, inp.loads)[n0:]
        tyre.check_load_range(float(fz.max()), "the lap at quasi-static loads")
        dist = inp.distance_m[n0:]
        f_all, f_rear, _ = _grip_factors(tyre, fz, dist, window_n, s_nodes, track.length_m)
        new = point_mass_lap(car, track, params, grip_factor=f_all, grip_factor_rear=f_rear,
                             mu_x_ratio=tyre.mu_x_ratio)
        seg_new = _segment_times(new, track)
        if np.max(np.abs(seg_new - seg)) <= tol_s:
            n_seg = len(track.segments)
            _, eff, _ = _efficiencies(tyre, fz, _segment_of(dist, track), n_seg)
            return _Reference(lap=new, point_mass=pm, fz_n=fz, distance_m=dist, passes=k,
                              f_all=f_all, f_rear=f_rear, efficiency_pct=eff)
        if k == max_passes:
            _not_converged(track, seg, seg_new, tol_s, k, "the no-fluctuation reference")
        lap, seg = new, seg_new


# ------------------------------------------------------------------------------------------
# the grip-aware lap
# ------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class GripLap:
    """A lap whose grip comes from the four tyres' dynamic loads (:func:`grip_lap`).

    Attributes
    ----------
    lap_time_s : float
        Lap time with the load-sensitive tyres under their dynamic loads [s].
    reference_lap_time_s : float
        Lap time with the tyres at their quasi-static loads (no fluctuation, no body
        dynamics; does not depend on the dampers) [s].
    point_mass_lap_time_s : float
        Lap time of the constant-mu point mass (:func:`dampviz.lap.point_mass_lap`) [s].
    log : DamperLog
        The full-car run of the last pass, as :func:`dampviz.lap.simulate_lap` gives it
        (channels include ``tyre_load_{corner}_n`` and ``grip_factor``, the windowed f(t));
        built on first access. Its speed profile is the one that pass ran on, within
        ``tol_s`` per segment of ``lap``.
    grip_factor : ndarray
        The windowed grip factor f(t) at the log's samples [-].
    log_parts : tuple
        What ``log`` is built from.
    lap, reference : PointMassLap
        Speed profiles of the converged lap and of the reference.
    segments : pandas.DataFrame
        Per track segment: ``name``, ``kind``, ``time_s``, ``reference_time_s``,
        ``time_lost_s`` (= time_s - reference_time_s) [s], ``efficiency_pct`` (eq. 1.7 of
        the four tyres together: 100 * sum traction / sum load over the segment's samples) and
        ``efficiency_{corner}_pct``, ``reference_efficiency_pct`` [%].
    efficiency_pct : dict
        Corner ("FL".."RR", and "car") -> mean eq. 1.7 efficiency over the lap [%].
    converged : bool
        Always True for a returned result (non-convergence raises).
    passes : int
        Full-car runs used.
    pass_lap_times_s : tuple of float
        Lap time after each pass [s] (the first from the reference's speed profile, or
        from ``start``'s).
    max_segment_change_s : float
        Largest change of a segment time in the last pass [s] (<= ``tol_s``).
    tol_s : float
    window_s : float
        Averaging window of the grip factor [s].
    tyre : Tyre
    grip_factor_nodes, grip_factor_rear_nodes : ndarray
        The converged grip factors on the point-mass lap's distance nodes (whole car, driven
        axle) [-]; with ``inputs_key`` what ``start=`` of :func:`grip_lap` continues from.
    """

    lap_time_s: float
    reference_lap_time_s: float
    point_mass_lap_time_s: float
    log_parts: tuple = field(repr=False)
    grip_factor: np.ndarray = field(repr=False)
    lap: PointMassLap = field(repr=False)
    reference: PointMassLap = field(repr=False)
    segments: pd.DataFrame = field(repr=False)
    efficiency_pct: dict
    converged: bool
    passes: int
    pass_lap_times_s: tuple
    max_segment_change_s: float
    tol_s: float
    window_s: float
    tyre: Tyre
    grip_factor_nodes: np.ndarray = field(repr=False, default=None)
    grip_factor_rear_nodes: np.ndarray = field(repr=False, default=None)
    inputs_key: tuple = field(repr=False, default=())

    @functools.cached_property
    def log(self) -> DamperLog:
        """The full-car run of the last pass as a DamperLog, like
        :func:`dampviz.lap.simulate_lap`'s, with a ``grip_factor`` channel (built on first
        use: the lap time does not need it)."""
        setup, car, track, inp, res, seed, fs, road_scale, kerbs = self.log_parts
        log = _lap_log(setup, car, track, inp, res, seed, fs, road_scale, kerbs)
        channels = log.channels.copy()
        channels["grip_factor"] = self.grip_factor
        meta = dict(log.meta)
        meta.update({"grip_lap": True, "tyre": self.tyre.name,
                     "note": meta.get("note", "") + "; speed profile from the load-sensitive "
                     "tyres (dampviz.grip_lap)"})
        return DamperLog(time_s=log.time_s, position_m=log.position_m, channels=channels,
                         laps=log.laps, segments=log.segments, meta=meta, warnings=log.warnings,
                         source=log.source, lap_time_s=log.lap_time_s)

    @property
    def time_lost_s(self) -> float:
        """Lap time lost against the no-fluctuation reference [s]."""
        return self.lap_time_s - self.reference_lap_time_s

    @property
    def convergence(self) -> str:
        """One line on the fixed point."""
        return (f"converged in {self.passes} full-car passes: last change "
                f"{self.max_segment_change_s * 1e3:.3f} ms on a segment (tolerance "
                f"{self.tol_s * 1e3:.2f} ms); lap times per pass "
                + ", ".join(f"{t:.4f}" for t in self.pass_lap_times_s) + " s")


def _check_number(name, value, lo, hi, unit=""):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not math.isfinite(value) or not lo <= value <= hi:
        raise DampvizError(f"{name} must be a number in [{lo:g}, {hi:g}]{unit}, got {value!r}")
    return float(value)


def _efficiencies(tyre, fz, seg_idx, n_seg):
    """Per segment and corner: 100*sum traction / sum load; and over the lap."""
    trac = tyre.traction_n(fz)
    load = np.maximum(fz, 0.0)
    t_seg = np.zeros((n_seg, 4))
    l_seg = np.zeros((n_seg, 4))
    for j in range(4):
        t_seg[:, j] = np.bincount(seg_idx, trac[:, j], n_seg)
        l_seg[:, j] = np.bincount(seg_idx, load[:, j], n_seg)
    with np.errstate(invalid="ignore", divide="ignore"):
        per_corner = 100.0 * t_seg / l_seg
        car = 100.0 * t_seg.sum(axis=1) / l_seg.sum(axis=1)
    lap = {c: float(100.0 * trac[:, j].sum() / load[:, j].sum()) for j, c in enumerate(CORNERS)}
    lap["car"] = float(100.0 * trac.sum() / load.sum())
    return per_corner, car, lap


def grip_lap(setup, track: Track | None = None, *, tyre: Tyre | None = None,
             params: LapParameters | None = None, vehicle: Vehicle | None = None,
             seed: int = 0, sample_rate_hz: float = 250.0, road_scale: float = 1.0,
             kerbs: bool = True, window_s: float | None = None, max_passes: int = 5,
             tol_s: float = 2e-3, run_in_s: float = 2.0, relax: float = 0.9,
             max_step_s: float = 2e-3, start: GripLap | None = None) -> GripLap:
    """Lap time of a damper setup with load-sensitive tyres under their dynamic loads.

    See the module docstring for the model. The reference and the point-mass lap are cached
    per vehicle, track, parameters and tyre, so a damper change costs the full-car runs of
    the fixed point (usually 2) and one point-mass solve per run.

    Parameters
    ----------
    setup : Setup or dict
        A :class:`dampviz.Setup`, or a dict corner -> Damper AT THE DAMPER or float = linear
        coefficient AT THE WHEEL [N*s/m] with ``vehicle=`` (as :func:`dampviz.simulate_lap`).
    track : Track, optional
        Default :func:`dampviz.default_track`.
    tyre : Tyre, optional
        Default :func:`dampviz.tyre.touring_car_slick` for the vehicle, with mu0 =
        ``params.mu``. The lap's friction level is the tyre's ``mu0`` (it replaces
        ``params.mu``).
    params : LapParameters, optional
    vehicle : Vehicle, optional
        Only with a dict of dampers.
    seed : int
        Road seed.
    sample_rate_hz : float
        Sample rate of the full-car run's inputs and outputs [Hz]. 250 Hz (the RK4 step stays
        <= ``max_step_s``) costs about half of 500 Hz per pass; the lap-time differences
        between 0.5, 1 and 2 times the thesis' CPL-optimum damping came out within 3 % (0.6 ms
        of 22 ms) of 500 Hz's, which :func:`dampviz.simulate_lap` uses.
    road_scale : float
        Multiplier on the ISO 8608 roughness [-] (0 = smooth road, kerbs still apply).
    kerbs : bool
        Kerb strikes on.
    window_s : float, optional
        Averaging window of the grip factor [s]; default twice the car's longest wheel-hop
        period (:func:`wheel_hop_period_s`, 0.2 s for the thesis car); must be at least one
        wheel-hop period.
    max_passes : int
        Largest number of full-car runs of the fixed point (1...20).
    tol_s : float
        Convergence: no segment time changes by more than this between passes [s].
    run_in_s : float
        Settling time before the lap [s].
    relax : float
        Relaxation of the fixed point, in (0, 1] [-]: each pass moves the grip factors this
        share of the way to the new ones. The plain map (1) overshoots and oscillates (a slower
        lap loads the tyres less, which gives a faster one); on the synthetic circuit 0.9
        needed 2-3 passes where 1 needed 3-4.
    max_step_s : float
        Largest RK4 step of the full-car runs [s] (smaller where stability needs it). 2 ms
        halves the cost of :func:`dampviz.lap.simulate_lap`'s 1 ms; the lap time moved by
        less than 0.01 ms against 1 ms at 0.5, 1 and 2 times the thesis' CPL-optimum damping.
    start : GripLap, optional
        A converged lap of the same inputs (vehicle, track, tyre, parameters, road, rate) for
        another setup, e.g. the one before a click change: the fixed point starts from its
        speed profile and grip factors instead of the reference's. One full-car pass then
        usually meets ``tol_s`` (the same test: the lap from the new loads differs from the
        speed profile they were computed on by no more than ``tol_s`` per segment).

    Returns
    -------
    GripLap

    Raises
    ------
    DampvizError
        Bad input; tyre parameters that give non-positive traction at a load the car reaches
        (names ``load_sensitivity``); no convergence (names the segment).
    """
    car, dampers = _car_and_dampers(setup, vehicle)
    track = default_track() if track is None else track
    if not isinstance(track, Track):
        raise DampvizError(f"track must be a dampviz Track, got {type(track).__name__}")
    params = LapParameters() if params is None else params
    if not isinstance(params, LapParameters):
        raise DampvizError(f"params must be LapParameters, got {type(params).__name__}")
    tyre = touring_car_slick(car, mu0=params.mu) if tyre is None else tyre
    if not isinstance(tyre, Tyre):
        raise DampvizError(f"tyre must be a dampviz Tyre, got {type(tyre).__name__}")
    if tyre.mu0 != params.mu:
        params = params.replace(mu=tyre.mu0)
    fs = _check_number("sample_rate_hz", sample_rate_hz, 100.0, 20000.0, " Hz")
    hop = wheel_hop_period_s(car)
    window = 2.0 * hop if window_s is None else _check_number("window_s", window_s, 0.0, 10.0,
                                                              " s")
    if window < hop * (1.0 - 1e-9):
        raise DampvizError(f"window_s must be at least one wheel-hop period, {hop:.3f} s for "
                           f"this car, got {window:.3f} s")
    if isinstance(max_passes, bool) or not isinstance(max_passes, (int, np.integer)) \
            or not 1 <= max_passes <= 20:
        raise DampvizError(f"max_passes must be an integer in [1, 20], got {max_passes!r}")
    tol = _check_number("tol_s", tol_s, 1e-9, 1.0, " s")
    run_in = _check_number("run_in_s", run_in_s, 0.0, 60.0, " s")
    max_step_s = _check_number("max_step_s", max_step_s, 1e-5, 5e-3, " s")
    window_n = max(int(round(window * fs)), 1)
    relax = _check_number("relax", relax, 0.05, 1.0)

    ref = _reference(car, track, params, tyre, int(seed), fs, run_in, window_n,
                     int(max_passes), tol)
    s_nodes = ref.point_mass.s_m[:-1]
    key = (car, track, params, tyre, int(seed), fs, float(road_scale), bool(kerbs), window_n,
           run_in, max_step_s)
    lap = ref.lap
    f_prev, f_prev_rear = ref.f_all, ref.f_rear
    if start is not None:
        if not isinstance(start, GripLap):
            raise DampvizError(f"start must be a GripLap, got {type(start).__name__}")
        if start.inputs_key != key:
            raise DampvizError("start= is a lap of other inputs (vehicle, track, tyre, lap "
                               "parameters, road, sample rate or window); it can only continue "
                               "a lap of the same inputs")
        lap, f_prev, f_prev_rear = start.lap, start.grip_factor_nodes, start.grip_factor_rear_nodes
    seg = _segment_times(lap, track)
    times = []
    for k in range(1, int(max_passes) + 1):
        inp = lap_inputs(car, track, params, seed, fs, road_scale, kerbs, run_in, lap=lap)
        res = simulate_full_car(car, dampers, inp.posts_m, inp.dt_s, loads=inp.loads,
                                max_step_s=max_step_s)
        n0 = inp.n_run_in
        fz = np.column_stack([res[f"tyre_load_{c}_n"].to_numpy()[n0:] for c in CORNERS])
        tyre.check_load_range(float(fz.max()), "the simulated lap")
        dist = inp.distance_m[n0:]
        f_all, f_rear, f_t = _grip_factors(tyre, fz, dist, window_n, s_nodes, track.length_m)
        if relax != 1.0:
            f_all = f_prev + relax * (f_all - f_prev)
            f_rear = f_prev_rear + relax * (f_rear - f_prev_rear)
        f_prev, f_prev_rear = f_all, f_rear
        new = point_mass_lap(car, track, params, grip_factor=f_all, grip_factor_rear=f_rear,
                             mu_x_ratio=tyre.mu_x_ratio)
        seg_new = _segment_times(new, track)
        change = float(np.max(np.abs(seg_new - seg)))
        times.append(new.lap_time_s)
        done = change <= tol
        if not done and k == max_passes:
            _not_converged(track, seg, seg_new, tol, k, "the grip-aware lap")
        lap, seg = new, seg_new
        if done:
            break

    n_seg = len(track.segments)
    seg_idx = _segment_of(dist, track)
    per_corner, car_eff, lap_eff = _efficiencies(tyre, fz, seg_idx, n_seg)
    ref_car_eff = ref.efficiency_pct
    seg_ref = _segment_times(ref.lap, track)
    table = {"name": [s.name for s in track.segments], "kind": [s.kind for s in track.segments],
             "time_s": seg, "reference_time_s": seg_ref, "time_lost_s": seg - seg_ref,
             "efficiency_pct": car_eff, "reference_efficiency_pct": ref_car_eff}
    for j, c in enumerate(CORNERS):
        table[f"efficiency_{c}_pct"] = per_corner[:, j]
    f_t.setflags(write=False)
    return GripLap(lap_time_s=float(lap.lap_time_s),
                   reference_lap_time_s=float(ref.lap.lap_time_s),
                   point_mass_lap_time_s=float(ref.point_mass.lap_time_s),
                   log_parts=(setup, car, track, inp, res, int(seed), fs, float(road_scale),
                              bool(kerbs)), grip_factor=f_t, lap=lap,
                   reference=ref.lap, segments=pd.DataFrame(table), efficiency_pct=lap_eff,
                   converged=True, passes=k, pass_lap_times_s=tuple(times),
                   max_segment_change_s=change, tol_s=tol, window_s=window_n / fs, tyre=tyre,
                   grip_factor_nodes=f_prev, grip_factor_rear_nodes=f_prev_rear, inputs_key=key)


# ------------------------------------------------------------------------------------------
# the lap-time study of section 6.2 (Figures 6-5, 6-6, 6-9)
# ------------------------------------------------------------------------------------------
_AXLE_CORNERS = {**AXLE_CORNERS, "all": CORNERS}


@dataclass(frozen=True, eq=False)
class LapTimeSweep:
    """Lap time against damping scaled by factors (:func:`lap_time_sweep`).

    Attributes
    ----------
    scale : ndarray
        Factors on the damping coefficients [-] (1 = the setup).
    lap_time_s : ndarray
        Lap time with all damping coefficients (both axles, bump and rebound, low and high
        speed) scaled, one per factor [s] (Figure 6-5).
    by_adjuster : dict
        Adjuster spec -> lap times with only that coefficient scaled [s] (Figures 6-6, 6-9).
    reference_lap_time_s : float
        The no-fluctuation reference (independent of the dampers) [s].
    passes : ndarray
        Full-car passes per point of ``lap_time_s``.
    fastest_scale : float
        Factor of the fastest lap of ``lap_time_s``.
    """

    scale: np.ndarray
    lap_time_s: np.ndarray
    by_adjuster: dict
    reference_lap_time_s: float
    passes: np.ndarray
    fastest_scale: float

    def spread_s(self, lo: float = 0.8, hi: float = 1.5) -> float:
        """Largest minus smallest lap time for factors in [lo, hi] [s] (the thesis: < 0.1 s
        between -20 % and +50 %)."""
        sel = (self.scale >= lo - 1e-12) & (self.scale <= hi + 1e-12)
        if not np.any(sel):
            raise DampvizError(f"no sweep factor in [{lo}, {hi}]")
        t = self.lap_time_s[sel]
        return float(t.max() - t.min())


_GROUPS = {"ls": ("ls_bump", "ls_rebound"), "hs": ("hs_bump", "hs_rebound")}


def _parse_adjuster(spec):
    """'ls_bump' (all corners), 'front.ls_bump', 'rear.hs' (bump and rebound) ->
    (corners, adjusters)."""
    if not isinstance(spec, str):
        raise DampvizError(f"adjuster must be a string such as 'ls_bump' or 'front.ls', "
                           f"got {spec!r}")
    axle, _, adj = spec.rpartition(".")
    axle = axle or "all"
    if axle not in _AXLE_CORNERS or not (adj in ADJUSTERS or adj in _GROUPS):
        raise DampvizError(f"adjuster {spec!r}: expected one of {list(ADJUSTERS)} or 'ls'/'hs' "
                           f"(bump and rebound), optionally prefixed 'front.' or 'rear.'")
    return _AXLE_CORNERS[axle], _GROUPS.get(adj, (adj,))


def _base_dampers(setup, vehicle):
    """Vehicle and dict corner -> Damper at the damper of a Setup or dict."""
    car, _ = _car_and_dampers(setup, vehicle)
    out = {}
    for c in CORNERS:
        d = setup.corner(c).damper_at_damper if hasattr(setup, "corner") else setup[c]
        if isinstance(d, (int, float, np.integer, np.floating)) and not isinstance(d, bool):
            raise DampvizError(f"lap_time_sweep needs Dampers at every corner; corner {c} is a "
                               f"linear coefficient {float(d):g} N*s/m at the wheel: pass "
                               f"Damper.linear(c_wheel / MR^2) at the damper instead")
        out[c] = d
    if hasattr(setup, "corner"):
        for c in CORNERS:
            mr = float(setup.corner(c).mr)
            axle = AXLE_OF[c]
            if not math.isclose(mr, car.mr(axle)):
                raise DampvizError(f"corner {c}: motion ratio {mr} differs from the vehicle's "
                                   f"{car.mr(axle)}; the sweep scales coefficients at the damper "
                                   f"with the vehicle's motion ratio")
    return car, out


def _scaled(base, corners, adjusters, s):
    out = dict(base)
    for c in corners:
        out[c] = base[c].replace(**{f"c_{a}": getattr(base[c], f"c_{a}") * s for a in adjusters})
    return out


def lap_time_sweep(setup, scale=SWEEP_SCALE_FIG_6_5, adjusters=None, progress=None,
                   track: Track | None = None, workers: int = 2, **grip_kwargs) -> LapTimeSweep:
    """Lap time against damping scaled by factors, the study of thesis section 6.2.

    Figure 6-5 scales the front and rear damping of the CPL optimum together from -50 % to
    +100 %; Figures 6-6 and 6-9 vary one coefficient (front low speed, then front high speed).
    Here every coefficient of the setup's dampers AT THE DAMPER (c_ls_bump, c_hs_bump,
    c_ls_rebound, c_hs_rebound; knee velocities kept) is multiplied by the factor, as a direct
    coefficient: not snapped to clicks, and it may lie outside the click map. Each point is a
    :func:`grip_lap`. Each sweep starts at the factor nearest 1 and walks up and down from it,
    every point continuing the converged lap of its neighbour (``start=``, usually one
    full-car pass instead of two); the walks run in ``workers`` threads (the compiled kernels
    release the GIL).

    Parameters
    ----------
    setup : Setup or dict
        As :func:`grip_lap` (dict: corner -> Damper at the damper, with ``vehicle=``).
    scale : sequence of float
        Factors [-], each in (0, 10]; default Figure 6-5's 0.5...2.0 in 13 steps.
    adjusters : sequence of str, optional
        Also sweep these one at a time: an adjuster of :data:`dampviz.ADJUSTERS` on all four
        corners ("ls_bump") or on one axle ("front.ls_bump", "rear.hs_rebound"); "ls" or "hs"
        scales bump and rebound together ("front.ls" is Figure 6-6's variable, "front.hs"
        Figure 6-9's).
    progress : callable, optional
        ``progress(done, total)`` after each lap (called from the worker threads, one at a
        time).
    track : Track, optional
    workers : int
        Threads (1...8).
    **grip_kwargs
        Passed to :func:`grip_lap` (tyre, params, vehicle, seed, road_scale, ...).

    Returns
    -------
    LapTimeSweep
    """
    scale = np.asarray(scale, dtype=float)
    if scale.ndim != 1 or scale.size < 1 or not np.all(np.isfinite(scale)) \
            or np.any(scale <= 0) or np.any(scale > 10):
        raise DampvizError(f"scale must be a 1-D sequence of factors in (0, 10], got "
                           f"{np.asarray(scale).tolist()!r}")
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) \
            or not 1 <= workers <= 8:
        raise DampvizError(f"workers must be an integer in [1, 8], got {workers!r}")
    if progress is not None and not callable(progress):
        raise DampvizError(f"progress must be callable(done, total), got {progress!r}")
    specs = [] if adjusters is None else list(adjusters)
    parsed = [_parse_adjuster(a) for a in specs]
    car, base = _base_dampers(setup, grip_kwargs.pop("vehicle", None))
    track = default_track() if track is None else track
    jobs = [(CORNERS, ADJUSTERS)] + parsed
    total = len(jobs) * scale.size
    times = np.full((len(jobs), scale.size), np.nan)
    passes = np.zeros((len(jobs), scale.size), dtype=int)
    order = np.argsort(scale, kind="stable")
    pos0 = int(np.argmin(np.abs(scale[order] - 1.0)))     # each job starts nearest 1.0
    lock = threading.Lock()
    stop = threading.Event()
    done = 0

    def record(j, i, r):
        nonlocal done
        with lock:
            times[j, i] = r.lap_time_s
            passes[j, i] = r.passes
            done += 1
            if progress is not None:
                progress(done, total)

    def lap(j, i, start=None):
        corners, adjs = jobs[j]
        return grip_lap(_scaled(base, corners, adjs, float(scale[i])), track, vehicle=car,
                        start=start, **grip_kwargs)

    # the first point of each job, cold, in this thread (the first fills the reference cache);
    # a job whose first factor is 1 is the setup itself
    seeds = []
    for j in range(len(jobs)):
        i = int(order[pos0])
        r = seeds[0] if (j > 0 and scale[i] == 1.0) else lap(j, i)
        seeds.append(r)
        record(j, i, r)

    def chain(j, idx):
        """Points of one job walked away from its first one, each continuing the last."""
        prev = seeds[j]
        for i in idx:
            if stop.is_set():
                return
            prev = lap(j, int(i), start=prev)
            record(j, int(i), prev)

    chains = [(j, idx) for j in range(len(jobs))
              for idx in (order[pos0 + 1:], order[:pos0][::-1]) if len(idx)]
    if workers == 1 or not chains:
        for j, idx in chains:
            chain(j, idx)
    else:
        with ThreadPoolExecutor(max_workers=int(workers)) as pool:
            futures = [pool.submit(chain, j, idx) for j, idx in chains]
            try:
                for fut in futures:
                    fut.result()
            except BaseException:
                stop.set()
                raise
    ref_time = [seeds[0].reference_lap_time_s]
    i_best = int(np.argmin(times[0]))
    return LapTimeSweep(scale=scale, lap_time_s=times[0],
                        by_adjuster={spec: times[k + 1] for k, spec in enumerate(specs)},
                        reference_lap_time_s=float(ref_time[0]), passes=passes[0],
                        fastest_scale=float(scale[i_best]))
