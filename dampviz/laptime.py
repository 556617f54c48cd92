"""The simulated lap: the quasi-steady lap with grip from the four tyres' loads, its lap time and the lap-time sweep.

The point-mass lap of :mod:`dampviz.lap` has a constant friction coefficient, so every damper
setup laps in the same time. Here the grip at each point of the lap comes from the four tyres'
dynamic loads through the load-sensitive tyre of :mod:`dampviz.tyre` (thesis eq. 1.7, Figure
1-6): a tyre whose load fluctuates gives less traction on average than at a steady load. This
is dampviz's one simulated lap: :func:`simulate_lap` returns its log, so the histograms, the
verdicts, the "motion" equivalent linear coefficients, the lap time, :func:`dampviz.study` and
the optimiser all read the same run (one memoised result per setup, track and road).

The chain (:func:`grip_lap`):

1. **Loads.** The 7-DOF full car (:func:`dampviz.fullcar.simulate_full_car`) is run on the road
   and the load transfer of a speed profile. Its tyre loads F_z,i(t) hold the static load and
   downforce, the load transfer through the body's motion (springs, dampers, roll and pitch,
   with the transients of corner entry, exit and braking) and the road-induced fluctuation.
2. **Grip factor.** With r(F_z) = mu(F_z)/mu0 the tyre's relative friction, the grip of the car
   at time t, as a share of the point mass's mu0*(sum F_z), is

       f(t) = <sum_i r(F_z,i)*F_z,i> / <sum_i F_z,i>,

   the brackets a centred moving average over ``window_s`` (at least one wheel-hop period,
   so that the lap time follows the mean effect of the fluctuation, not its phase). The driven
   rear axle gets its own factor from RL and RR. Each tyre's traction r(F_z)*F_z is the force
   it can give only once rebuilt: after a load drop the force falls at once, after a rise it
   follows over the relaxation length (:mod:`dampviz.grip_transient`, ``relaxation_length_m``;
   0 = the quasi-steady tyre). f is mapped onto the distance nodes of the
   point-mass lap, which multiplies mu by it (:func:`dampviz.lap.point_mass_lap`'s
   ``grip_factor`` hook): a new speed profile.
3. **Fixed point.** The speed profile changes the load transfer and the road's frequency
   content, so 1 and 2 are repeated (each repeat is one full-car run) until no segment time
   changes by more than ``tol_s`` between passes; otherwise :class:`~dampviz.errors.
   DampvizError` names the segment that is still moving. The first pass runs on the
   reference's speed profile (below): it is the **live** mode of :func:`simulate_lap`, the
   dashboard's per-move lap, and the converged lap continues from it.

The **reference** is the same fixed point with the tyres at their quasi-static loads: static
load, downforce and the steady-state load transfer of the same accelerations (K q = F, no road,
no body dynamics). It does not depend on the dampers and is cached; ``time_lost_s`` per segment
is what the dampers and the road cost against it. With ``load_sensitivity = 0`` and
``relaxation_length_m = 0`` every factor is exactly 1 and the lap is exactly
:func:`dampviz.lap.point_mass_lap`.

:func:`lap_time_sweep` is the thesis' section 6.2 study (Figures 6-5, 6-6 and 6-9): all damping
coefficients (or one adjuster) scaled by factors, as direct coefficients.
"""

from __future__ import annotations

import functools
import math
import threading
from collections import OrderedDict
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .damper import ADJUSTERS, AXLE_CORNERS, AXLE_OF
from .errors import DampvizError
from .histogram import damper_histogram
from .grip_transient import RELAXATION_LENGTH_M, rebuilt_traction_n
from .fullcar import damper_params_at_wheel, full_car_model, simulate_full_car
from .lap import (CORNERS, LapParameters, PointMassLap, _car_and_dampers, _lap_log,
                  _setup_label, default_track, lap_inputs, point_mass_lap)
from .logs import DamperLog
from .track import Track
from .tyre import Tyre, touring_car_slick
from .vehicle import Vehicle

__all__ = ["GripLap", "LapTimeSweep", "grip_lap", "simulate_lap", "lap_time_sweep",
           "wheel_hop_period_s", "quasi_static_tyre_loads", "clear_lap_memo",
           "SWEEP_SCALE_FIG_6_5", "LAP_MODES", "RUNS_KEPT", "simulated_lap_histogram"]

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


@functools.lru_cache(maxsize=16)
def _quasi_static_of(car: Vehicle, inp) -> np.ndarray:
    """:func:`quasi_static_tyre_loads` of one LapInputs (read-only; cached per inputs)."""
    out = quasi_static_tyre_loads(car, inp.loads)
    out.setflags(write=False)
    return out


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
                  s_nodes: np.ndarray, length_m: float, rolled_m: np.ndarray | None = None,
                  sigma_m: float = 0.0):
    """(f_all, f_rear) on the nodes, and the windowed f_all on the samples.

    With ``sigma_m`` > 0 each tyre's traction is the force rebuilt over the relaxation length
    after a load drop (:func:`dampviz.grip_transient.rebuilt_traction_n`; ``rolled_m`` the
    distance rolled per sample [m])."""
    on = fz > 0.0
    rel = tyre.relative_mu(np.where(on, fz, tyre.fz0_n))
    num = np.where(on, rel * fz, 0.0)
    if sigma_m > 0.0:
        num = rebuilt_traction_n(num, rolled_m, sigma_m)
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
def _reference(car, track, params, tyre, fs, run_in_s, window_n, max_passes, tol_s, relax,
               sigma_m=0.0):
    """The no-fluctuation reference: the fixed point at quasi-static tyre loads (no road, so
    the same for every road seed), relaxed like the grip-aware lap's."""
    pm = point_mass_lap(car, track, params)
    s_nodes = pm.s_m[:-1]
    lap = pm
    seg = _segment_times(lap, track)
    f_prev = f_prev_rear = np.ones(s_nodes.size)
    for k in range(1, max_passes + 1):
        inp = lap_inputs(car, track, params, 0, fs, 0.0, False, run_in_s, lap=lap)
        n0 = inp.n_run_in
        fz = _quasi_static_of(car, inp)[n0:]
        tyre.check_load_range(float(fz.max()), "the lap at quasi-static loads")
        dist = inp.distance_m[n0:]
        f_all, f_rear, _ = _grip_factors(tyre, fz, dist, window_n, s_nodes, track.length_m,
                                         inp.speed_m_s[n0:] * inp.dt_s, sigma_m)
        if relax != 1.0 and k > 1:
            f_all = f_prev + relax * (f_all - f_prev)
            f_rear = f_prev_rear + relax * (f_rear - f_prev_rear)
        f_prev, f_prev_rear = f_all, f_rear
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
        The full-car run of the last pass, as :func:`simulate_lap` gives it (channels include
        ``tyre_load_{corner}_n``, ``tyre_load_qs_{corner}_n`` (the quasi-static load of the same
        speed profile) and ``grip_factor``, the windowed f(t)); built on first access and shared
        by every caller of the same lap (read it, do not modify it). Its speed profile is the
        one that pass ran on, within ``tol_s`` per segment of ``lap``.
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
    lap_time_tol_s : float
        The lap time's own tolerance [s]: the estimated distance of ``lap_time_s`` from the
        exact fixed point, |last change| * rho / (1 - rho) with rho the ratio of the last two
        changes of the lap time between passes (the map contracts geometrically; rho is
        capped at 0.9), or the last change itself when there is only one. Two laps of the same
        inputs differ in lap time meaningfully only beyond the sum of their tolerances.
    seed : int
        Road seed.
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
    lap_time_tol_s: float = math.nan
    seed: int = 0

    @functools.cached_property
    def log(self) -> DamperLog:
        """The full-car run of the last pass as a DamperLog, like :func:`simulate_lap`'s
        (built on first use: the lap time does not need it)."""
        return _pass_log(self.log_parts, self.grip_factor, self.tyre, converged=True,
                         grip_lap_time_s=self.lap_time_s)

    @property
    def time_lost_s(self) -> float:
        """Lap time lost against the no-fluctuation reference [s]."""
        return self.lap_time_s - self.reference_lap_time_s

    @property
    def convergence(self) -> str:
        """One line on the fixed point."""
        return (f"converged in {self.passes} full-car passes: last change "
                f"{self.max_segment_change_s * 1e3:.3f} ms on a segment (tolerance "
                f"{self.tol_s * 1e3:.2f} ms); lap time within +-{self.lap_time_tol_s * 1e3:.2f} "
                f"ms of the fixed point; lap times per pass "
                + ", ".join(f"{t:.4f}" for t in self.pass_lap_times_s) + " s")


def _pass_log(parts, grip_factor, tyre, converged, grip_lap_time_s=None) -> DamperLog:
    """The DamperLog of one pass: :func:`dampviz.lap._lap_log` of its run with the
    ``grip_factor`` and quasi-static tyre-load channels."""
    setup, car, track, inp, res, seed, fs, road_scale, kerbs = parts
    extra = {"grip_factor": grip_factor}
    fq = _quasi_static_of(car, inp)[inp.n_run_in:]
    for j, c in enumerate(CORNERS):
        extra[f"tyre_load_qs_{c}_n"] = fq[:, j]
    note = ("SIMULATED by dampviz.simulate_lap - not measured data; speed profile from the "
            "load-sensitive tyres " + ("(dampviz.grip_lap, converged)" if converged else
                                       "(first pass of dampviz.grip_lap, on the "
                                       "no-fluctuation reference's speed profile: the live "
                                       "mode)"))
    meta = {"grip_lap": True, "tyre": tyre.name, "converged": bool(converged), "note": note,
            "description": "SIMULATED lap (dampviz grip-aware quasi-steady lap + full-car "
                           "model), not measured data"}
    if grip_lap_time_s is not None:
        meta["grip_lap_time_s"] = float(grip_lap_time_s)
    return _lap_log(setup, car, track, inp, res, seed, fs, road_scale, kerbs,
                    extra_channels=extra, meta_update=meta)


def _check_number(name, value, lo, hi, unit=""):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not math.isfinite(value) or not lo <= value <= hi:
        raise DampvizError(f"{name} must be in [{lo:g}, {hi:g}]{unit}, got {value!r}")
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


@dataclass(frozen=True, eq=False)
class _Context:
    """The validated inputs of one grip-aware lap (everything but the speed profile)."""

    setup: object
    car: Vehicle
    dampers: object
    track: Track
    params: LapParameters
    tyre: Tyre
    seed: int
    fs: float
    road_scale: float
    kerbs: bool
    window_n: int
    run_in: float
    max_step_s: float
    max_passes: int
    tol: float
    relax: float
    sigma_m: float = 0.0

    @property
    def inputs_key(self) -> tuple:
        """What ``start=`` must share: every input but the dampers and the fixed point's."""
        return (self.car, self.track, self.params, self.tyre, self.seed, self.fs,
                self.road_scale, self.kerbs, self.window_n, self.run_in, self.max_step_s,
                self.sigma_m)

    @functools.cached_property
    def reference(self) -> "_Reference":
        return _reference(self.car, self.track, self.params, self.tyre, self.fs,
                          self.run_in, self.window_n, self.max_passes, self.tol, self.relax,
                          self.sigma_m)

    def memo_key(self) -> tuple:
        """The dampers as the kernel sees them (at the wheel) plus every other input."""
        dp = damper_params_at_wheel(self.car, self.dampers)
        return (dp.tobytes(), _setup_label(self.setup), self.inputs_key, self.max_passes,
                self.tol, self.relax)


def _context(setup, track, tyre, params, vehicle, seed, sample_rate_hz, road_scale, kerbs,
             window_s, max_passes, tol_s, run_in_s, relax, max_step_s,
             relaxation_length_m=RELAXATION_LENGTH_M) -> _Context:
    """Validate the inputs of :func:`grip_lap` (messages name the argument)."""
    car, dampers = _car_and_dampers(setup, vehicle)
    track = default_track() if track is None else track
    if not isinstance(track, Track):
        raise DampvizError(f"track must be a dampviz Track, got {type(track).__name__}")
    params = LapParameters.for_vehicle(car) if params is None else params
    if not isinstance(params, LapParameters):
        raise DampvizError(f"params must be LapParameters, got {type(params).__name__}")
    tyre = touring_car_slick(car, mu0=params.mu) if tyre is None else tyre
    if not isinstance(tyre, Tyre):
        raise DampvizError(f"tyre must be a dampviz Tyre, got {type(tyre).__name__}")
    if tyre.mu0 != params.mu:
        params = params.replace(mu=tyre.mu0)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise DampvizError(f"seed must be an integer >= 0, got {seed!r}")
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
    if not isinstance(kerbs, bool):
        raise DampvizError(f"kerbs must be True or False, got {kerbs!r}")
    road_scale = _check_number("road_scale", road_scale, 0.0, 100.0)
    return _Context(setup=setup, car=car, dampers=dampers, track=track, params=params,
                    tyre=tyre, seed=int(seed), fs=fs, road_scale=road_scale, kerbs=kerbs,
                    window_n=max(int(round(window * fs)), 1),
                    run_in=_check_number("run_in_s", run_in_s, 0.0, 60.0, " s"),
                    max_step_s=_check_number("max_step_s", max_step_s, 1e-5, 5e-3, " s"),
                    max_passes=int(max_passes), tol=_check_number("tol_s", tol_s, 1e-9, 1.0,
                                                                   " s"),
                    relax=_check_number("relax", relax, 0.05, 1.0),
                    sigma_m=_check_number("relaxation_length_m", relaxation_length_m, 0.0,
                                          2.0, " m"))


class _Run1:
    """One full-car run on a speed profile and the grip factors of its tyre loads (computed
    on first use: the histograms of the live lap do not need them)."""

    def __init__(self, ctx: "_Context", inp, res: pd.DataFrame, fz: np.ndarray):
        self.inp, self.res, self.fz = inp, res, fz
        self._ctx = ctx
        self._factors = None

    def _grip(self):
        f = self._factors
        if f is None:                   # two threads may both compute it: the same numbers
            ctx, inp = self._ctx, self.inp
            n0 = inp.n_run_in
            f = _grip_factors(ctx.tyre, self.fz, inp.distance_m[n0:], ctx.window_n,
                              ctx.reference.point_mass.s_m[:-1], ctx.track.length_m,
                              inp.speed_m_s[n0:] * inp.dt_s, ctx.sigma_m)
            f[2].setflags(write=False)
            self._factors = f
        return f

    @property
    def f_all(self) -> np.ndarray:
        """Grip factors on the nodes, before relaxation [-]."""
        return self._grip()[0]

    @property
    def f_rear(self) -> np.ndarray:
        """The driven axle's grip factors on the nodes, before relaxation [-]."""
        return self._grip()[1]

    @property
    def f_t(self) -> np.ndarray:
        """Windowed grip factor at the samples [-]."""
        return self._grip()[2]


@dataclass(frozen=True, eq=False)
class _Pass:
    """A run and the speed profile its loads give (after relaxation)."""

    run: _Run1
    f_all: np.ndarray          # relaxed grip factors on the nodes (what the new lap used)
    f_rear: np.ndarray
    new_lap: PointMassLap      # the speed profile from these loads
    seg_new: np.ndarray        # its segment times
    change_s: float            # largest segment-time change against the profile run on


def _full_car_run(ctx: _Context, inp) -> _Run1:
    """The full car on the inputs ``inp`` (the grip factors of its tyre loads on first use)."""
    res = simulate_full_car(ctx.car, ctx.dampers, inp.posts_m, inp.dt_s, loads=inp.loads,
                            max_step_s=ctx.max_step_s)
    n0 = inp.n_run_in
    fz = np.column_stack([res[f"tyre_load_{c}_n"].to_numpy()[n0:] for c in CORNERS])
    ctx.tyre.check_load_range(float(fz.max()), "the simulated lap")
    # the grip factors' own check, at once (they are computed on first use): some tyre on the
    # ground in every averaging window
    if not np.all(_moving_average_periodic((fz > 0.0).any(axis=1).astype(float),
                                           ctx.window_n) > 0.0):
        raise DampvizError("grip factor not finite and positive: the car is off the ground for "
                           "longer than the averaging window")
    return _Run1(ctx, inp, res, fz)


def _next_profile(ctx: _Context, run: _Run1, seg, f_prev, f_prev_rear) -> _Pass:
    """The speed profile the loads of ``run`` allow (grip factors relaxed by ``relax``)."""
    f_all, f_rear = run.f_all, run.f_rear
    if ctx.relax != 1.0:
        f_all = f_prev + ctx.relax * (f_all - f_prev)
        f_rear = f_prev_rear + ctx.relax * (f_rear - f_prev_rear)
    new = point_mass_lap(ctx.car, ctx.track, ctx.params, grip_factor=f_all,
                         grip_factor_rear=f_rear, mu_x_ratio=ctx.tyre.mu_x_ratio)
    seg_new = _segment_times(new, ctx.track)
    return _Pass(run=run, f_all=f_all, f_rear=f_rear, new_lap=new, seg_new=seg_new,
                 change_s=float(np.max(np.abs(seg_new - seg))))


def _inputs(ctx: _Context, lap: PointMassLap):
    return lap_inputs(ctx.car, ctx.track, ctx.params, ctx.seed, ctx.fs, ctx.road_scale,
                      ctx.kerbs, ctx.run_in, lap=lap)


@functools.lru_cache(maxsize=16)
def _first_inputs(ref, car, track, params, seed, fs, road_scale, kerbs, run_in):
    """Inputs of the first pass (the reference's speed profile with the road): the same for
    every setup of these inputs, so kept apart from :func:`lap_inputs`' small cache."""
    return lap_inputs(car, track, params, seed, fs, road_scale, kerbs, run_in, lap=ref.lap)


def _first_run(ctx: _Context) -> _Run1:
    """The run of pass 1 of the cold fixed point: the full car on the reference's profile."""
    inp = _first_inputs(ctx.reference, ctx.car, ctx.track, ctx.params, ctx.seed, ctx.fs,
                        ctx.road_scale, ctx.kerbs, ctx.run_in)
    return _full_car_run(ctx, inp)


def _lap_time_tolerance(times) -> float:
    """|last change| * rho / (1 - rho), rho = |last change / change before| (<= 0.9)."""
    if len(times) < 2:
        return math.nan
    d = np.abs(np.diff(times))
    if d.size == 1 or not d[-2] > 0:
        return float(d[-1])
    rho = min(float(d[-1] / d[-2]), 0.9)
    return float(d[-1] * rho / (1.0 - rho))


def _converge(ctx: _Context, first: _Run1 | None, start: "GripLap | None") -> GripLap:
    """Passes until no segment time moves by more than ``tol``; the :class:`GripLap`."""
    ref = ctx.reference
    if start is not None:
        lap, f_prev, f_prev_rear = start.lap, start.grip_factor_nodes, start.grip_factor_rear_nodes
        times = [start.lap_time_s]
    else:
        lap, f_prev, f_prev_rear = ref.lap, ref.f_all, ref.f_rear
        times = [ref.lap.lap_time_s]
    seg = _segment_times(lap, ctx.track)
    for k in range(1, ctx.max_passes + 1):
        run = first if (k == 1 and first is not None) else _full_car_run(ctx, _inputs(ctx, lap))
        p = _next_profile(ctx, run, seg, f_prev, f_prev_rear)
        f_prev, f_prev_rear = p.f_all, p.f_rear
        times.append(p.new_lap.lap_time_s)
        done = p.change_s <= ctx.tol
        if not done and k == ctx.max_passes:
            _not_converged(ctx.track, seg, p.seg_new, ctx.tol, k, "the grip-aware lap")
        lap, seg = p.new_lap, p.seg_new
        if done:
            break
    return _grip_lap_result(ctx, p, lap, seg, k, times)


def _grip_lap_result(ctx, p: _Pass, lap, seg, passes, times) -> GripLap:
    ref = ctx.reference
    n0 = p.run.inp.n_run_in
    dist = p.run.inp.distance_m[n0:]
    n_seg = len(ctx.track.segments)
    per_corner, car_eff, lap_eff = _efficiencies(ctx.tyre, p.run.fz,
                                                 _segment_of(dist, ctx.track), n_seg)
    seg_ref = _segment_times(ref.lap, ctx.track)
    table = {"name": [s.name for s in ctx.track.segments],
             "kind": [s.kind for s in ctx.track.segments],
             "time_s": seg, "reference_time_s": seg_ref, "time_lost_s": seg - seg_ref,
             "efficiency_pct": car_eff, "reference_efficiency_pct": ref.efficiency_pct}
    for j, c in enumerate(CORNERS):
        table[f"efficiency_{c}_pct"] = per_corner[:, j]
    return GripLap(lap_time_s=float(lap.lap_time_s),
                   reference_lap_time_s=float(ref.lap.lap_time_s),
                   point_mass_lap_time_s=float(ref.point_mass.lap_time_s),
                   log_parts=_log_parts(ctx, p.run), grip_factor=p.run.f_t, lap=lap,
                   reference=ref.lap, segments=pd.DataFrame(table), efficiency_pct=lap_eff,
                   converged=True, passes=passes, pass_lap_times_s=tuple(times[1:]),
                   max_segment_change_s=p.change_s, tol_s=ctx.tol,
                   window_s=ctx.window_n / ctx.fs, tyre=ctx.tyre,
                   grip_factor_nodes=p.f_all, grip_factor_rear_nodes=p.f_rear,
                   inputs_key=ctx.inputs_key, lap_time_tol_s=_lap_time_tolerance(times),
                   seed=ctx.seed)


def _log_parts(ctx, run: _Run1):
    return (ctx.setup, ctx.car, ctx.track, run.inp, run.res, ctx.seed, ctx.fs, ctx.road_scale,
            ctx.kerbs)


# ------------------------------------------------------------------------------------------
# one memoised run per setup, track and road
# ------------------------------------------------------------------------------------------
class _Run:
    """The simulated lap of one setup, track and road: its first pass (the live mode's log)
    and, on demand, the converged fixed point that continues from it."""

    def __init__(self, ctx: _Context):
        self.ctx = ctx
        self._lock = threading.Lock()
        self._first = None
        self._full = None
        self._live_log = None
        self._hists = {}

    def first(self) -> _Run1:
        with self._lock:
            if self._first is None:
                self._first = _first_run(self.ctx)
            return self._first

    def full(self) -> GripLap:
        first = self.first()
        with self._lock:
            if self._full is None:
                self._full = _converge(self.ctx, first, None)
            return self._full

    def live_log(self) -> DamperLog:
        first = self.first()
        with self._lock:
            if self._live_log is None:
                self._live_log = _pass_log(_log_parts(self.ctx, first), first.f_t,
                                           self.ctx.tyre, converged=False)
            return self._live_log


    def histograms(self, mode: str, corners: tuple):
        """:func:`dampviz.damper_histogram` of this lap's log (``mode`` as
        :func:`simulate_lap`) with its defaults, ``corners``, the setup's car and no targets,
        memoised; from the damper positions alone (the only channels the histogram reads), so
        the live mode needs neither the log's other channels nor the grip factors."""
        key = (mode, tuple(corners))
        with self._lock:
            hit = self._hists.get(key)
        if hit is not None:
            return hit
        parts = self.full().log_parts if mode == "full" else _log_parts(self.ctx, self.first())
        _setup, car, track, inp, res, *_ = parts
        n0 = inp.n_run_in
        pos = pd.DataFrame({c: np.asarray(res[f"damper_pos_{c}_m"], dtype=float)[n0:]
                            for c in CORNERS})
        log = DamperLog(time_s=inp.time_s[n0:], position_m=pos,
                        source=f"simulated lap: {track.name}")   # as lap._lap_log names it
        h = damper_histogram(log, corners=corners, car=car, targets=None)
        with self._lock:
            self._hists[key] = h
        return h


#: Simulated laps kept per process (each holds a full-car run, about 10 MB).
RUNS_KEPT = 8
_RUNS: "OrderedDict[tuple, _Run]" = OrderedDict()
_RUNS_LOCK = threading.Lock()


def _run_of(ctx: _Context) -> _Run:
    key = ctx.memo_key()
    with _RUNS_LOCK:
        run = _RUNS.get(key)
        if run is None:
            run = _RUNS[key] = _Run(ctx)
            while len(_RUNS) > RUNS_KEPT:
                _RUNS.popitem(last=False)
        else:
            _RUNS.move_to_end(key)
        return run


def clear_lap_memo() -> None:
    """Forget the memoised simulated laps (benchmarks time cold laps with it)."""
    with _RUNS_LOCK:
        _RUNS.clear()


def grip_lap(setup, track: Track | None = None, *, tyre: Tyre | None = None,
             params: LapParameters | None = None, vehicle: Vehicle | None = None,
             seed: int = 0, sample_rate_hz: float = 500.0, road_scale: float = 1.0,
             kerbs: bool = True, window_s: float | None = None, max_passes: int = 5,
             tol_s: float = 2e-3, run_in_s: float = 2.0, relax: float = 0.9,
             max_step_s: float = 2e-3, start: GripLap | None = None,
             relaxation_length_m: float = RELAXATION_LENGTH_M) -> GripLap:
    """Lap time of a damper setup with load-sensitive tyres under their dynamic loads.

    See the module docstring for the model. This is dampviz's simulated lap: its log is what
    :func:`simulate_lap` returns, so the histograms, verdicts, "motion" equivalent linear
    coefficients, :func:`dampviz.study` and the optimiser read the same run. One result is
    memoised per setup (its dampers as the full car sees them), track, road and settings
    (:data:`RUNS_KEPT` of them); the reference and the point-mass lap are cached per
    vehicle, track, parameters and tyre, so a damper change costs the full-car runs of the
    fixed point (usually 3) and one point-mass solve per run.

    Parameters
    ----------
    setup : Setup or dict
        A :class:`dampviz.Setup`, or a dict corner -> Damper AT THE DAMPER or float = linear
        coefficient AT THE WHEEL [N*s/m] with ``vehicle=`` (as :func:`simulate_lap`).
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
        Road seed (the road realisation: :func:`dampviz.lap.track_road_profile`).
    sample_rate_hz : float
        Sample rate of the full-car run's inputs and outputs [Hz] (500 Hz: the rate of the
        histograms, 2 ms per sample as the default RK4 step).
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
        Convergence: no segment time changes by more than this between passes [s]. The lap
        time itself converges much closer (``GripLap.lap_time_tol_s``: about 0.1-0.2 ms at the
        default, as the map contracts by about 6x per pass).
    run_in_s : float
        Settling time before the lap [s].
    relax : float
        Relaxation of the fixed point, in (0, 1] [-]: each pass moves the grip factors this
        share of the way to the new ones. The plain map (1) overshoots and oscillates (a slower
        lap loads the tyres less, which gives a faster one); on the synthetic circuit 0.9
        needed 2-3 passes where 1 needed 3-4.
    max_step_s : float
        Largest RK4 step of the full-car runs [s] (smaller where stability needs it).
    relaxation_length_m : float
        The tyre's relaxation length [m] (0...2): after a load drop its force is rebuilt over
        this rolled distance (:mod:`dampviz.grip_transient`, Pacejka 2012 ch. 7). Default
        :data:`dampviz.RELAXATION_LENGTH_M` (0.25 m, an assumption); 0 = quasi-steady tyre.
    start : GripLap, optional
        A converged lap of the same inputs (vehicle, track, tyre, parameters, road, rate) for
        another setup: the fixed point starts from its speed profile and grip factors instead
        of the reference's (usually one pass fewer). The result then depends on ``start``
        within the tolerance, so it is not memoised; without ``start`` every call of the same
        inputs returns the same lap.

    Returns
    -------
    GripLap

    Raises
    ------
    DampvizError
        Bad input; tyre parameters that give non-positive traction at a load the car reaches
        (names ``load_sensitivity``); no convergence (names the segment).
    """
    ctx = _context(setup, track, tyre, params, vehicle, seed, sample_rate_hz, road_scale,
                   kerbs, window_s, max_passes, tol_s, run_in_s, relax, max_step_s,
                   relaxation_length_m)
    if start is None:
        return _run_of(ctx).full()
    if not isinstance(start, GripLap):
        raise DampvizError(f"start must be a GripLap, got {type(start).__name__}")
    if start.inputs_key != ctx.inputs_key:
        raise DampvizError("start= is a lap of other inputs (vehicle, track, tyre, lap "
                           "parameters, road, sample rate or window); it can only continue a "
                           "lap of the same inputs")
    return _converge(ctx, None, start)


#: How :func:`simulate_lap` runs the lap: the converged grip-aware lap, or its first pass.
LAP_MODES = ("full", "live")


def simulated_lap_histogram(setup, track: Track | None = None, sample_rate_hz: float = 500.0,
                            seed: int = 0, *, mode: str = "full", corners=CORNERS):
    """``damper_histogram(simulate_lap(setup, track, sample_rate_hz, seed, mode=mode),
    corners=corners, car=<the setup's vehicle>, targets=None)``, the same numbers at less cost.

    The histogram reads only the damper positions of the log, so they alone are taken from
    the memoised run (in the live mode the log's other channels and the grip factors are then
    never built: about half the cost of a live lap's verdict); the result is memoised with the
    run. Used by the click optimiser, whose verdicts need a histogram set per candidate and
    road seed.

    Parameters
    ----------
    setup : Setup
        Clicks or direct; its vehicle is the histogram's ``car`` (the section 6.1 zone).
    track : Track, optional
        Default :func:`default_track`.
    sample_rate_hz : float
        [Hz].
    seed : int
        Road seed.
    mode : {"full", "live"}
        As :func:`simulate_lap`.
    corners : sequence of str
        Corners of the histogram set.

    Returns
    -------
    dampviz.histogram.HistogramSet
        Without verdict targets (``targets=None``).
    """
    if mode not in LAP_MODES:
        raise DampvizError(f"mode must be one of {list(LAP_MODES)}, got {mode!r}")
    bad = [c for c in corners if c not in CORNERS]
    if bad:
        raise DampvizError(f"corners must be among {CORNERS}, got {bad}")
    ctx = _context(setup, track, None, None, None, seed, sample_rate_hz, 1.0, True, None, 5,
                   2e-3, 2.0, 0.9, 2e-3)
    return _run_of(ctx).histograms(mode, tuple(corners))


def simulate_lap(setup, track: Track | None = None, sample_rate_hz: float = 500.0,
                 seed: int = 0, params: LapParameters | None = None,
                 vehicle: Vehicle | None = None, road_scale: float = 1.0, kerbs: bool = True,
                 run_in_s: float = 2.0, lap: PointMassLap | None = None, *,
                 mode: str = "full", tyre: Tyre | None = None,
                 relaxation_length_m: float = RELAXATION_LENGTH_M):
    """Simulate one flying lap of the full car and return it as a :class:`~dampviz.logs.DamperLog`.

    The lap is the grip-aware lap of :func:`grip_lap` (one memoised run per setup, track and
    road): its speed profile comes from the load-sensitive tyres under the loads of the same
    run, so the log, its histograms and verdicts, the "motion" equivalent linear coefficients
    and the lap time all belong to one lap.

    Parameters
    ----------
    setup : Setup or dict
        A :class:`dampviz.Setup` (its vehicle is used), or a dict corner ("FL".."RR") -> Damper at
        the damper or float = linear coefficient at the wheel [N*s/m], with ``vehicle=``.
    track : Track, optional
        Default: :func:`default_track` (synthetic, 3 km).
    sample_rate_hz : float
        Sample rate of the log [Hz].
    seed : int
        Road seed (realisation of the ISO 8608 road).
    params : LapParameters, optional
    vehicle : Vehicle, optional
        Only with a dict of dampers.
    road_scale : float
        Multiplier on the ISO 8608 roughness (0 = smooth) [-].
    kerbs : bool
        Include kerb strikes.
    run_in_s : float
        Settling time simulated before the lap and discarded [s].
    lap : PointMassLap, optional
        A given speed profile instead (for example :func:`dampviz.point_mass_lap`, the
        constant-grip lap): one full-car run on it at a 1 ms RK4 step, not memoised; ``mode``
        and ``tyre`` are then unused.
    mode : {"full", "live"}
        "full" (default): the converged grip-aware lap, the log of :func:`grip_lap`. "live":
        its first pass, one full-car run on the no-fluctuation reference's speed profile (a
        third of the cost; the dashboard's per-move lap). On the shipped track the live lap's
        zone shares agree with the full lap's within 0.3 percentage points
        (``tests/test_laptime.py``); its ``lap_time_s`` is the reference's speed profile's,
        not a lap time of the setup.
    tyre : Tyre, optional
        As :func:`grip_lap`.
    relaxation_length_m : float
        As :func:`grip_lap` [m].

    Returns
    -------
    DamperLog
        ``position_m``: damper positions at the damper, bump positive [m]; ``channels``:
        distance_m, speed_m_s, a_lat_g, a_long_g, vel_FL_m_s.. (damper velocity at the damper,
        from the model), tyre_load_FL_n.., tyre_load_qs_FL_n.. (quasi-static load of the same
        accelerations), grip_factor, road_FL_m.., heave_m, pitch_rad, roll_rad; ``segments``
        from the track; ``laps`` one lap; ``lap_time_s``; ``meta`` says it is simulated.
        Position 0 is the static ride position.
    """
    if lap is not None:
        return _simulate_on_profile(setup, track, sample_rate_hz, seed, params, vehicle,
                                    road_scale, kerbs, run_in_s, lap)
    if mode not in LAP_MODES:
        raise DampvizError(f"mode must be one of {list(LAP_MODES)}, got {mode!r}")
    ctx = _context(setup, track, tyre, params, vehicle, seed, sample_rate_hz, road_scale,
                   kerbs, None, 5, 2e-3, run_in_s, 0.9, 2e-3, relaxation_length_m)
    run = _run_of(ctx)
    return run.full().log if mode == "full" else run.live_log()


def _simulate_on_profile(setup, track, sample_rate_hz, seed, params, vehicle, road_scale,
                         kerbs, run_in_s, lap):
    """One full-car run on a given speed profile (``simulate_lap(..., lap=...)``)."""
    car, dampers = _car_and_dampers(setup, vehicle)
    track = default_track() if track is None else track
    params = LapParameters.for_vehicle(car) if params is None else params
    inp = lap_inputs(car, track, params, seed, sample_rate_hz, road_scale, kerbs, run_in_s,
                     lap=lap)
    res = simulate_full_car(car, dampers, inp.posts_m, inp.dt_s, loads=inp.loads)
    return _lap_log(setup, car, track, inp, res, seed, sample_rate_hz, road_scale, kerbs)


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
    lap_time_tol_s : ndarray
        Each point's own tolerance (``GripLap.lap_time_tol_s``) [s]; ``by_adjuster_tol_s``
        the same for ``by_adjuster``.
    """

    scale: np.ndarray
    lap_time_s: np.ndarray
    by_adjuster: dict
    reference_lap_time_s: float
    passes: np.ndarray
    fastest_scale: float
    lap_time_tol_s: np.ndarray = field(default=None, repr=False)
    by_adjuster_tol_s: dict = field(default=None, repr=False)

    def spread_s(self, lo: float = 0.8, hi: float = 1.5) -> float:
        """Largest minus smallest lap time for factors in [lo, hi] [s] (the thesis: < 0.1 s
        between -20 % and +50 %)."""
        sel = (self.scale >= lo - 1e-12) & (self.scale <= hi + 1e-12)
        if not np.any(sel):
            raise DampvizError(f"no sweep factor in [{lo}, {hi}]")
        t = self.lap_time_s[sel]
        return float(t.max() - t.min())

    def fastest_of(self, adjuster: str) -> float:
        """Factor of the fastest lap of the sweep of ``adjuster`` (a key of ``by_adjuster``)."""
        if adjuster not in self.by_adjuster:
            raise DampvizError(f"no sweep of {adjuster!r}; have {list(self.by_adjuster)}")
        return float(self.scale[int(np.argmin(self.by_adjuster[adjuster]))])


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


def _check_sweep_args(scale, workers, progress):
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
    return scale


def lap_time_sweep(setup, scale=SWEEP_SCALE_FIG_6_5, adjusters=None, progress=None,
                   track: Track | None = None, workers: int = 2, **grip_kwargs) -> LapTimeSweep:
    """Lap time against damping scaled by factors, the study of thesis section 6.2.

    Figure 6-5 scales the front and rear damping of the CPL optimum together from -50 % to
    +100 %; Figures 6-6 and 6-9 vary one coefficient (front low speed, then front high speed).
    Here every coefficient of the setup's dampers AT THE DAMPER (c_ls_bump, c_hs_bump,
    c_ls_rebound, c_hs_rebound; knee velocities kept) is multiplied by the factor, as a direct
    coefficient: not snapped to clicks, and it may lie outside the click map. Each point is a
    cold :func:`grip_lap` (the same lap, memoised, that the setup on its own gives, so a point
    does not depend on its neighbours); the points run in ``workers`` threads (the compiled
    kernels release the GIL).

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
        Passed to :func:`grip_lap` (tyre, params, vehicle, seed, road_scale, ...; not start).

    Returns
    -------
    LapTimeSweep
    """
    scale = _check_sweep_args(scale, workers, progress)
    if "start" in grip_kwargs:
        raise DampvizError("lap_time_sweep runs every point cold (start= is not taken)")
    specs = [] if adjusters is None else list(adjusters)
    parsed = [_parse_adjuster(a) for a in specs]
    car, base = _base_dampers(setup, grip_kwargs.pop("vehicle", None))
    track = default_track() if track is None else track
    jobs = [(CORNERS, ADJUSTERS)] + parsed
    total = len(jobs) * scale.size
    lock = threading.Lock()
    done = 0

    def lap(point):
        nonlocal done
        j, i = point
        corners, adjs = jobs[j]
        r = grip_lap(_scaled(base, corners, adjs, float(scale[i])), track, vehicle=car,
                     **grip_kwargs)
        with lock:
            done += 1
            if progress is not None:
                progress(done, total)
        return r

    # the setup itself first, in this thread (it fills the reference cache for the others)
    order = sorted(((j, i) for j in range(len(jobs)) for i in range(scale.size)),
                   key=lambda p: (abs(scale[p[1]] - 1.0), p[0]))
    results = {order[0]: lap(order[0])}
    if workers == 1:
        results.update({p: lap(p) for p in order[1:]})
    else:
        with ThreadPoolExecutor(max_workers=int(workers)) as pool:
            results.update(zip(order[1:], pool.map(lap, order[1:])))
    times = np.array([[results[(j, i)].lap_time_s for i in range(scale.size)]
                      for j in range(len(jobs))])
    tols = np.array([[results[(j, i)].lap_time_tol_s for i in range(scale.size)]
                     for j in range(len(jobs))])
    passes = np.array([results[(0, i)].passes for i in range(scale.size)], dtype=int)
    return LapTimeSweep(scale=scale, lap_time_s=times[0],
                        by_adjuster={spec: times[k + 1] for k, spec in enumerate(specs)},
                        reference_lap_time_s=float(results[order[0]].reference_lap_time_s),
                        passes=passes, fastest_scale=float(scale[int(np.argmin(times[0]))]),
                        lap_time_tol_s=tols[0],
                        by_adjuster_tol_s={spec: tols[k + 1] for k, spec in enumerate(specs)})
