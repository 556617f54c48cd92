"""Click optimiser: searches the integer clicks of a setup under the section 6.3 histogram rule for low CPL, R and lap time.

The objective (:class:`ClickObjective`)
---------------------------------------
Constraints: every front corner's section 6.3 verdict (:func:`dampviz.histogram_verdict`) is
"pass" under ``front_targets`` (default :class:`dampviz.HistogramTargets`: LS bump and LS rebound
20 +- 2.5 % of the lap, their difference within 3 points, |skewness| <= 0.3), and the rear
corners' too when ``rear_targets`` are given. The histogram is that of the simulated lap
(:func:`dampviz.simulate_lap`) over a set of road seeds (default 0, 1, 2): each metric is its
mean over the seeds, so a candidate is not feasible by one road realisation's luck. The result
also gives each verdict's band over the seeds (:class:`dampviz.BandVerdict`: "marginal" where
the band straddles a limit).

Minimised: a weighted sum of terms, each divided by its value on a reference setup (the start of
the search unless another is given), so every term is 1 on the reference and a weight says how
much a relative change of that term is worth:

* ``cpl``: mean over the four tyres of CPL_rms / static load on the simulated seven-post rig
  (:func:`dampviz.seven_post_cpl`, ``method="time"``: the clicked non-linear dampers in the
  time domain, in ``rig_mode``); it does not depend on the road seed;
* ``r``: mean over the two axles of the evaluation criterion R (eqs. 4.1-4.7,
  :func:`dampviz.evaluation_criterion`, ``r_method`` on ``road``), each axle's damping being the
  mean of its two corners' equivalent linear coefficients at the wheel (self-consistent on the
  same road by default, :meth:`dampviz.Damper.equivalent_linear`); spectral, no seed;
* ``lap_time``: the grip-aware lap time (:func:`dampviz.grip_lap`), the mean over the seeds.

The default road is the dashboard's: ISO 8608 class A at 150 km/h; the defaults of every field
are the dashboard's defaults, so the API and the dashboard optimise the same objective.

Ranking: a feasible candidate beats an infeasible one; two feasible ones are ranked by the
objective; two infeasible ones by their constraint violation (the sum over failing checks of the
distance outside the band, in band half-widths; a check that cannot be evaluated counts 1), then
by the objective. The start is candidate 0, so the result is never worse than the start. The
best is the best of the evaluated candidates by these numbers alone; ``tol`` only decides which
moves the search takes.

The search (:func:`optimise_clicks`)
------------------------------------
A compass search over the click lattice with line search, the lap simulated only where it can
decide something (:class:`_Search`). Every click vector is evaluated at most once (cached), in
two stages: the objective (the rig, R and the lap time) and, when needed, the laps (the
verdicts).

* While the best is infeasible (e.g. the lap-time optimum of Table 6-5), linearised joint moves
  of several adjusters towards the bands (Gauss-Newton steps on the histogram checks) come
  first; then every candidate needs its laps, and the first single-click move that lowers the
  violation is taken and continued along its line.
* While the best is feasible, each free adjuster in turn is moved one click (first in the
  direction that last helped it; at first the one its objective fell in at the start's
  simulated neighbours) and, while the objective keeps falling, further along that line:
  objective only, up to the click where the histogram checks, extrapolated from the best and
  its first click, are predicted to leave their band (further only if that click's laps
  pass). Of the points that beat the best by more than ``tol``, the farthest feasible one is
  found by simulating the farthest point's laps and, if it fails, bracketing the boundary on
  the line (the histogram shares move monotonically along a line, and its start is feasible):
  each step simulates the click where the checks, interpolated between the bracket's ends,
  cross their limits and the click after it, with a bisection after a step that does not
  halve the bracket.

The search ends when a whole round over the free adjusters finds no better point (a local
optimum of the lattice for single-click moves), or after ``max_candidates`` click vectors.

The result (:class:`OptimiseResult`) says which adjusters of the best sit at a click stop (the
end of their range), the gain with its band over the seeds and whether it is within the road's
noise, and the start's and the best's laps over the seeds (lap time and tyre-load fluctuation,
paired by seed).
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import dataclasses
import importlib.util
import math
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
import pandas as pd

from .criterion import METHODS as R_METHODS, evaluation_criterion
from .damper import ADJUSTER_LABELS, ADJUSTERS
from .errors import DampvizError
from .histogram import (Band, HistogramTargets, histogram_band,
                        histogram_verdict)
from .laptime import LAP_MODES, grip_lap, simulated_lap_histogram
from .realisations import DEFAULT_SEEDS, check_seeds, paired_band
from .rig import RIG_MODES, seven_post_cpl
from .road import RoadPSD, road_psd
from .setup import AXLE_OF, CORNERS, Setup

__all__ = ["ClickObjective", "ClickEvaluation", "OptimiseProgress", "OptimiseResult",
           "OptimiseCancelled", "optimise_clicks", "laptime_available", "DEFAULT_ROAD",
           "DEFAULT_ROAD_SPEED_KMH"]

_TERMS = ("cpl", "r", "lap_time")
_EQ_SOURCES = ("self-consistent", "gaussian")
_CHECKS = ("ls_bump_pct", "ls_rebound_pct", "ls_difference_pct", "skewness")
#: The default road of R and of the equivalent linear damping: the dashboard's default road.
DEFAULT_ROAD = "iso8608-A"
#: Its speed [km/h] (the ISO 8608 spatial PSD becomes a temporal one at this speed).
DEFAULT_ROAD_SPEED_KMH = 150.0


def laptime_available() -> bool:
    """True when :mod:`dampviz.laptime` (with ``grip_lap``) can be imported."""
    return importlib.util.find_spec("dampviz.laptime") is not None


class OptimiseCancelled(Exception):
    """Raise from a ``progress`` callback to stop :func:`optimise_clicks` (the best candidate
    found so far is returned, with ``cancelled=True``). Not a ValueError: it is not bad input."""


def _weight(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not math.isfinite(value):
        raise DampvizError(f"ClickObjective: {name} must be a finite number >= 0, got {value!r}")
    if value < 0:
        raise DampvizError(f"ClickObjective: {name} must be >= 0 (a weight), got {value!r}")
    return float(value)


def _targets(name, value):
    if value is None or isinstance(value, HistogramTargets):
        return value
    if isinstance(value, Mapping):
        known = {f.name for f in dataclasses.fields(HistogramTargets)}
        unknown = sorted(set(value) - known)
        if unknown:
            raise DampvizError(f"ClickObjective: {name} has unknown field(s) {unknown}; known: "
                               f"{sorted(known)}")
        try:
            return HistogramTargets(**value)
        except DampvizError as exc:
            raise DampvizError(f"ClickObjective: {name}: {exc}") from None
    raise DampvizError(f"ClickObjective: {name} must be a HistogramTargets, a dict of its fields "
                       f"or None, got {type(value).__name__}")


def _road_of(road, speed_kmh) -> RoadPSD:
    """A RoadPSD from a preset name, "iso8608-<class>" (at ``speed_kmh``) or a RoadPSD."""
    if isinstance(road, RoadPSD):
        return road
    if isinstance(road, str):
        if road.startswith("iso8608-"):
            return road_psd("iso8608", road_class=road[len("iso8608-"):],
                            speed_m_s=float(speed_kmh) / 3.6)
        return road_psd(road)
    raise DampvizError(f"ClickObjective: road must be a preset name or a RoadPSD, got "
                       f"{type(road).__name__}")


@dataclass(frozen=True)
class ClickObjective:
    """What :func:`optimise_clicks` minimises and the constraints it must meet.

    Every term is divided by its value on a reference setup (the optimiser's start unless
    another is given), so the objective of the reference is the sum of the weights and a weight
    is what a relative change of its term is worth: with the defaults (``cpl_weight = r_weight =
    1``) an objective of 0.95 means the mean of the two relative changes is -5 %. The defaults
    are the dashboard's.

    Parameters
    ----------
    cpl_weight : float
        Weight of the rig term: mean over the four tyres of CPL_rms / static load on the
        time-domain seven-post rig with the clicked non-linear dampers (module docstring of
        :mod:`dampviz.rig`), relative to the reference [-]. Default 1: the rig's measure of
        grip over bumps counts fully.
    r_weight : float
        Weight of the road term: mean over the axles of R (eqs. 4.1-4.7), relative to the
        reference [-]. Default 1: the road's tyre-load fluctuation counts as much as the rig's.
    lap_time_weight : float
        Weight of the grip-aware lap time (:func:`dampviz.grip_lap`, mean over ``seeds``)
        relative to the reference's [-]. Default 0. Lap time changes little in relative terms
        (a lap is about 70 s; the dampers move it by tens of milliseconds, the road and kerbs
        cost about 0.5 s against the reference), so a small weight cannot move the objective:
        :func:`optimise_clicks` refuses a weight whose term could not move the objective by
        ``tol`` and says which weight would.
    rig_mode : {"heave", "pitch", "roll", "warp"}
        Post pattern of the rig (thesis section 5.2: heave).
    rig_duration_s, rig_dt_s : float
        Sweep duration and time step of the time-domain rig [s] (defaults of
        :func:`dampviz.seven_post_cpl`: 30 s, 1 ms).
    r_method : {"thesis", "spectral"}
        R method (:mod:`dampviz.criterion`). Default "spectral" (phase-aware, static corner load).
    road : str or RoadPSD
        Road of R and of the self-consistent equivalent linear damping: a RoadPSD, a preset name
        of :func:`dampviz.road_psd` ("thesis-script", "highway", "city") or "iso8608-<class>"
        at ``road_speed_kmh``. Default :data:`DEFAULT_ROAD` (ISO 8608 class A, the dashboard's).
    road_speed_kmh : float
        Speed of an "iso8608-<class>" road [km/h] (default 150, the dashboard's).
    eq_source : {"self-consistent", "gaussian"}
        How a corner's non-linear damper becomes the linear coefficient R needs: the
        coefficient consistent with the velocity it causes on ``road`` (default), or the
        Gaussian equivalent at ``eq_v_rms_m_s``.
    eq_v_rms_m_s : float
        RMS damper velocity AT THE DAMPER for ``eq_source="gaussian"`` [m/s].
    front_targets : HistogramTargets, dict or None
        Section 6.3 targets every front corner must pass (default :class:`HistogramTargets`);
        None drops the front constraint.
    rear_targets : HistogramTargets, dict or None
        Targets for the rear corners (default None: section 6.3 has no rear rule).
    sample_rate_hz : float
        Sample rate of the simulated laps [Hz].
    seeds : int or sequence of int, optional
        Road seeds of the laps (the verdicts and the lap time); default
        :data:`dampviz.DEFAULT_SEEDS` (0, 1, 2). Each metric of a verdict is its mean over the
        seeds.
    seed : int, optional
        One seed only (``seeds=(seed,)``): the single-lap objective. Not with ``seeds``.
    lap_mode : {"live", "full"}
        Which lap the verdicts read (:func:`dampviz.simulate_lap`): "live" (default, the
        dashboard's per-move lap, the first pass of the grip-aware lap, whose zone shares agree
        with the converged lap's within 0.5 percentage points) or "full" (three times the cost).
    """

    cpl_weight: float = 1.0
    r_weight: float = 1.0
    lap_time_weight: float = 0.0
    rig_mode: str = "heave"
    rig_duration_s: float = 30.0
    rig_dt_s: float = 1e-3
    r_method: str = "spectral"
    road: object = DEFAULT_ROAD
    road_speed_kmh: float = DEFAULT_ROAD_SPEED_KMH
    eq_source: str = "self-consistent"
    eq_v_rms_m_s: float = 0.05
    front_targets: object = field(default_factory=HistogramTargets)
    rear_targets: object = None
    sample_rate_hz: float = 500.0
    seeds: object = None
    seed: object = None
    lap_mode: str = "live"

    def __post_init__(self):
        w = [_weight(n, getattr(self, n)) for n in ("cpl_weight", "r_weight", "lap_time_weight")]
        if not any(x > 0 for x in w):
            raise DampvizError("ClickObjective: the weights cpl_weight, r_weight and "
                               "lap_time_weight are all zero: there is nothing to minimise")
        if w[2] > 0 and not laptime_available():
            raise DampvizError(f"ClickObjective: lap_time_weight={w[2]} needs "
                               "dampviz.laptime.grip_lap, which this dampviz does not have; "
                               "use lap_time_weight=0")
        for name, allowed in (("rig_mode", RIG_MODES), ("r_method", R_METHODS),
                              ("eq_source", _EQ_SOURCES), ("lap_mode", LAP_MODES)):
            if getattr(self, name) not in allowed:
                raise DampvizError(f"ClickObjective: {name} must be one of {list(allowed)}, "
                                   f"got {getattr(self, name)!r}")
        for name in ("rig_duration_s", "rig_dt_s", "eq_v_rms_m_s", "sample_rate_hz",
                     "road_speed_kmh"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (
                    math.isfinite(v) and v > 0):
                raise DampvizError(f"ClickObjective: {name} must be a finite number > 0, got "
                                   f"{v!r}")
        object.__setattr__(self, "_road_psd", _road_of(self.road, self.road_speed_kmh))
        object.__setattr__(self, "front_targets", _targets("front_targets", self.front_targets))
        object.__setattr__(self, "rear_targets", _targets("rear_targets", self.rear_targets))
        for name, v in zip(("cpl_weight", "r_weight", "lap_time_weight"), w):
            object.__setattr__(self, name, v)
        object.__setattr__(self, "seeds", self._resolve_seeds())

    def _resolve_seeds(self) -> tuple:
        if self.seed is not None and self.seeds is not None:
            raise DampvizError("ClickObjective: give seeds= or seed=, not both")
        try:
            if self.seed is not None:
                return check_seeds([self.seed])
            return DEFAULT_SEEDS if self.seeds is None else check_seeds(self.seeds)
        except DampvizError as exc:
            raise DampvizError(f"ClickObjective: {exc}") from None

    # --- what the objective needs ----------------------------------------------------------
    @property
    def weights(self) -> dict:
        """term -> weight (``cpl``, ``r``, ``lap_time``)."""
        return {"cpl": self.cpl_weight, "r": self.r_weight, "lap_time": self.lap_time_weight}

    @property
    def road_psd(self) -> RoadPSD:
        """The road of R and of the equivalent linear damping."""
        return self._road_psd

    @property
    def seed_dependent(self) -> bool:
        """True when a term of the objective depends on the road seed (the lap time)."""
        return self.lap_time_weight > 0

    @property
    def constrained_corners(self) -> tuple:
        """Corners whose section 6.3 verdict must pass."""
        out = ()
        if self.front_targets is not None:
            out += ("FL", "FR")
        if self.rear_targets is not None:
            out += ("RL", "RR")
        return out

    def targets_of(self, corner):
        """The HistogramTargets ``corner`` must meet (None: no constraint)."""
        return self.front_targets if AXLE_OF[corner] == "front" else self.rear_targets

    def evaluate(self, setup, track=None, reference=None) -> "ClickEvaluation":
        """Every term, the verdicts and the objective of one setup (a fresh simulation).

        Parameters
        ----------
        setup : Setup
            A clicks-mode setup.
        track : Track, optional
            Default :func:`dampviz.default_track`.
        reference : Setup or ClickEvaluation, optional
            Normalising setup (its terms divide this one's); default ``setup`` itself (objective
            = sum of the weights). Pass ``result.start`` to score a setup on the objective an
            :class:`OptimiseResult` used.

        Returns
        -------
        ClickEvaluation
        """
        if not isinstance(setup, Setup):
            raise DampvizError(f"setup must be a dampviz Setup, got {type(setup).__name__}")
        ev = _Evaluator(self, setup.vehicle, track)
        terms, extra = ev.terms(setup)
        verdicts = ev.verdicts(setup)
        if reference is None:
            ref = terms
        elif isinstance(reference, ClickEvaluation):
            ref = reference.terms
        elif isinstance(reference, Setup):
            ref = ev.terms(reference)[0]
        else:
            raise DampvizError(f"reference must be a Setup or a ClickEvaluation, got "
                               f"{type(reference).__name__}")
        return ev.make(setup, terms, extra, verdicts, ref)


@dataclass(frozen=True, eq=False)
class ClickEvaluation:
    """One candidate setup under a :class:`ClickObjective`.

    Attributes
    ----------
    clicks : dict
        corner -> adjuster -> click.
    objective : float
        sum of ``parts`` [-].
    parts : dict
        term -> weight * term / reference term [-] (terms with weight 0 are left out).
    terms : dict
        Raw terms: ``cpl`` (mean CPL_rms / static load of the four tyres [-]), ``r`` (mean of
        ``r_front``, ``r_rear`` [-]), ``r_front``, ``r_rear``, ``lap_time_s`` [s] (mean over the
        seeds; NaN where the weight is 0).
    reference_terms : dict
        The reference's raw terms.
    cpl_per_tyre_n : ndarray or None
        Rig CPL_rms of FL, FR, RL, RR [N] (None when ``cpl_weight`` is 0).
    static_load_n : ndarray or None
        Their static loads [N].
    c_eq_wheel_ns_m : dict or None
        Axle -> equivalent linear damping AT THE WHEEL used for R [N*s/m].
    verdicts : dict or None
        Constrained corner -> :class:`dampviz.histogram.CornerVerdict` of the metrics' means
        over the seeds; None when the laps were not simulated (a pruned candidate).
    violation : float
        Constraint violation (0 when feasible; NaN when not simulated) [band half-widths].
    feasible : bool or None
        None when not simulated.
    verdict_bands : dict or None
        Constrained corner -> :class:`dampviz.BandVerdict` over the seeds ("marginal" where a
        band straddles a limit); None when not simulated.
    lap_time_per_seed_s : tuple or None
        The grip-aware lap time on each seed [s] (with a lap-time weight).
    """

    clicks: dict
    objective: float
    parts: dict
    terms: dict
    reference_terms: dict
    cpl_per_tyre_n: object
    static_load_n: object
    c_eq_wheel_ns_m: object
    verdicts: object
    violation: float
    feasible: object
    verdict_bands: object = None
    lap_time_per_seed_s: object = None

    def objective_per_seed(self, n_seeds: int) -> np.ndarray:
        """The objective on each seed [-]: the seed-free parts plus that seed's lap-time part."""
        base = sum(v for k, v in self.parts.items() if k != "lap_time")
        if "lap_time" not in self.parts or self.lap_time_per_seed_s is None:
            return np.full(n_seeds, float(base))
        w_over_t0 = self.parts["lap_time"] / self.terms["lap_time_s"]
        return base + w_over_t0 * np.asarray(self.lap_time_per_seed_s, dtype=float)


@dataclass(frozen=True)
class OptimiseProgress:
    """State passed to the ``progress`` callback after every candidate.

    Attributes
    ----------
    candidates : int
        Click vectors evaluated so far.
    evaluations : int
        Candidates whose laps were simulated so far (each on every seed of the objective).
    best_objective : float
    best_feasible : bool
    best_clicks : dict
        corner -> adjuster -> click of the best so far.
    elapsed_s : float
        Wall time since the start [s].
    max_candidates : int
        The search's budget of candidates.
    """

    candidates: int
    evaluations: int
    best_objective: float
    best_feasible: bool
    best_clicks: dict
    elapsed_s: float
    max_candidates: int


@dataclass(frozen=True, eq=False)
class OptimiseResult:
    """Result of :func:`optimise_clicks`.

    Attributes
    ----------
    setup : Setup
        The best setup found.
    objective : float
        Its objective [-] (relative to the start: the start's is the sum of the weights).
    objective_parts : dict
        term -> its share of ``objective``.
    start_objective : float
        The start's objective on the same objective [-].
    feasible : bool
        Whether the best meets every constraint.
    table : pandas.DataFrame
        Every evaluated candidate, row 0 the start: clicks (``<target>_<adjuster>``), terms,
        parts, objective, violation, feasible (NA where the laps were not simulated),
        ``lap_simulated``, ``status``: "start", "best" (the best by the numbers: feasible
        first, then the lowest objective, with no tolerance), "path" (taken by the search on
        its way), "feasible" / "infeasible" (simulated, not taken), "not simulated" (its
        objective alone ruled it out). ``table.attrs["tol"]`` is the search's tolerance.
    path : tuple of int
        Rows of ``table`` the best went through, from 0 to the best.
    evaluations : int
        Candidates whose laps were simulated (each on every seed: ``lap_runs`` laps in all).
    verdicts : dict
        Constrained corner -> CornerVerdict of the best (on the metrics' means over the seeds).
    best, start : ClickEvaluation
    candidates : int
        Click vectors evaluated (``len(table)``).
    cancelled : bool
        True if the progress callback stopped the search.
    message : str
        What happened: which constraint could not be met, the adjusters at a stop, the gain
        and whether it is within the road's noise.
    elapsed_s : float
        [s]
    objective_used : ClickObjective
    at_stop : dict
        Target ("front"/"rear" or a corner) -> adjuster -> "hardest" (click 0, fully closed)
        or "softest" (the last click) for every adjuster of the best at the end of its range.
    gain_band : Band
        Start objective minus best objective over the seeds, paired by seed [-]; its
        half-width is 0 when no term depends on the seed.
    lap_changes : dict
        Best minus start on the grip-aware lap over the same seeds, paired by seed:
        ``lap_time_s`` [s], ``front_tyre_load_rms_pct`` and ``rear_tyre_load_rms_pct``
        (tyre-load fluctuation about the quasi-static load, mean of the axle's two tyres
        [percentage points of the static load]) as :class:`dampviz.Band`. Empty when the
        search was cancelled before any move.
    within_noise : bool
        True when the gain cannot be told from the road's randomness: with a seed-dependent
        term, when ``gain_band`` covers 0; otherwise (the rig and R do not depend on the seed)
        when every band of ``lap_changes`` covers 0, so the simulated lap cannot see it.
    tol : float
        The search's tolerance [-].
    lap_runs : int
        Laps simulated for the verdicts: ``evaluations`` times the seeds, plus any a worker
        thread ran ahead for a candidate the search then did not need.
    phases : dict
        Step of the search ("start", "restore feasibility", "compass", "pick best", "lap
        summary") -> what it cost: ``candidates`` (new click vectors), ``lap_sets``
        (candidates whose laps it read), ``laps`` (live laps simulated for verdicts),
        ``rig_runs`` (time-domain rig runs), ``wall_s`` and ``cpu_s`` (this process, all
        threads) [s]; "lap summary" also ``grip_laps`` (converged grip-aware laps of the start
        and the best for :attr:`lap_changes`).
    """

    setup: Setup
    objective: float
    objective_parts: dict
    start_objective: float
    feasible: bool
    table: pd.DataFrame
    path: tuple
    evaluations: int
    verdicts: dict
    best: ClickEvaluation
    start: ClickEvaluation
    candidates: int
    cancelled: bool
    message: str
    elapsed_s: float
    objective_used: ClickObjective
    at_stop: dict = field(default_factory=dict)
    gain_band: Band = None
    lap_changes: dict = field(default_factory=dict)
    within_noise: bool = False
    tol: float = math.nan
    lap_runs: int = 0
    phases: dict = field(default_factory=dict)

    @property
    def gain(self) -> float:
        """Start objective minus best objective [-] (> 0: better)."""
        return self.start_objective - self.objective

    @property
    def verdict_bands(self) -> dict:
        """Constrained corner -> BandVerdict of the best over the seeds."""
        return dict(self.best.verdict_bands or {})


# ------------------------------------------------------------------------------------------
# evaluation
# ------------------------------------------------------------------------------------------
def _violation(verdicts):
    total = 0.0
    for v in verdicts.values():
        for c in v.checks:
            if c.status == "pass":
                continue
            if not math.isfinite(c.value):
                total += 1.0
                continue
            half = max(c.hi - c.target, 1e-9)
            total += max(c.lo - c.value, c.value - c.hi, 0.0) / half
    return float(total)


def _mean_histogram(corner, hists):
    """The section 6.3 metrics of ``corner`` averaged over the seeds' histogram sets, in the
    form :func:`dampviz.histogram_verdict` reads."""
    return SimpleNamespace(corner=corner, **{
        m: float(np.mean([getattr(h[corner], m) for h in hists]))
        for m in ("ls_bump_pct", "ls_rebound_pct", "skewness")})


class _Evaluator:
    """Runs the simulations of one objective on one vehicle and track, cached per damper."""

    def __init__(self, objective, car, track, threads=1):
        self.obj = objective
        self.car = car
        self.track = track
        self.threads = threads
        self._ceq = {}
        self.laps = 0
        self.rigs = 0
        self._lock = threading.Lock()

    def _c_eq_wheel(self, corner_setup):
        key = (corner_setup.axle, corner_setup.damper_at_damper)
        if key not in self._ceq:
            o, d = self.obj, corner_setup.damper_at_damper
            if o.eq_source == "gaussian":
                eq = d.equivalent_linear(v_rms_m_s=o.eq_v_rms_m_s)
            else:
                eq = d.equivalent_linear(car=self.car, road=o.road_psd, axle=corner_setup.axle)
            self._ceq[key] = float(eq.c_ns_m) * corner_setup.mr ** 2     # eq. 1.5
        return self._ceq[key]

    def terms(self, setup):
        """Raw terms (no lap simulation for the verdicts) and the arrays behind them."""
        o = self.obj
        nan = math.nan
        terms = {"cpl": nan, "r": nan, "r_front": nan, "r_rear": nan, "lap_time_s": nan}
        extra = {"cpl_per_tyre_n": None, "static_load_n": None, "c_eq_wheel_ns_m": None,
                 "lap_time_per_seed_s": None}
        if o.cpl_weight > 0:
            rig = seven_post_cpl(self.car, setup=setup, mode=o.rig_mode, method="time",
                                 duration_s=o.rig_duration_s, dt_s=o.rig_dt_s,
                                 keep_history=False)
            with self._lock:
                self.rigs += 1
            cpl = np.asarray(rig.cpl_per_tyre_n, dtype=float)
            static = np.asarray(rig.static_load_n, dtype=float)
            terms["cpl"] = float(np.mean(cpl / static))
            extra["cpl_per_tyre_n"], extra["static_load_n"] = cpl, static
        if o.r_weight > 0:
            c = {axle: float(np.mean([self._c_eq_wheel(cs) for cs in setup.corners
                                      if cs.axle == axle])) for axle in ("front", "rear")}
            r = evaluation_criterion(self.car, c["front"], c["rear"], road=o.road_psd,
                                     method=o.r_method)
            terms["r_front"], terms["r_rear"] = float(r.front), float(r.rear)
            terms["r"] = 0.5 * (terms["r_front"] + terms["r_rear"])
            extra["c_eq_wheel_ns_m"] = c
        if o.lap_time_weight > 0:
            per_seed = tuple(float(grip_lap(setup, self.track, seed=k,
                                            sample_rate_hz=o.sample_rate_hz).lap_time_s)
                             for k in o.seeds)
            terms["lap_time_s"] = float(np.mean(per_seed))
            extra["lap_time_per_seed_s"] = per_seed
        return terms, extra

    def verdicts(self, setup):
        """(verdicts on the seeds' means, band verdicts) of the constrained corners: one lap
        per seed."""
        corners = self.obj.constrained_corners
        if not corners:
            return {}, {}
        def one(k):        # damper_histogram of simulate_lap's log, from its positions alone
            return simulated_lap_histogram(setup, self.track, self.obj.sample_rate_hz, seed=k,
                                           mode=self.obj.lap_mode, corners=corners)

        seeds = self.obj.seeds
        if self.threads > 1 and len(seeds) > 1:        # the kernel releases the GIL
            with concurrent.futures.ThreadPoolExecutor(min(self.threads, len(seeds))) as pool:
                hists = list(pool.map(one, seeds))
        else:
            hists = [one(k) for k in seeds]
        with self._lock:
            self.laps += len(hists)
        targets = {c: self.obj.targets_of(c) for c in corners}
        verdicts = {c: histogram_verdict(_mean_histogram(c, hists), targets[c])
                    for c in corners}
        bands = histogram_band(hists, self.obj.seeds, targets=targets).verdicts
        return verdicts, bands

    def score(self, terms, ref):
        parts = {}
        keys = {"cpl": "cpl", "r": "r", "lap_time": "lap_time_s"}
        for name, w in self.obj.weights.items():
            if w > 0:
                x, x0 = terms[keys[name]], ref[keys[name]]
                if not (math.isfinite(x0) and x0 > 0):
                    raise DampvizError(f"the reference's {name} term must be > 0 to normalise "
                                       f"by, got {x0}")
                parts[name] = w * x / x0
        return float(sum(parts.values())), parts

    def make(self, setup, terms, extra, verdicts, ref):
        objective, parts = self.score(terms, ref)
        if verdicts is None:
            violation, feasible, v, bands = math.nan, None, None, None
        else:
            v, bands = verdicts
            violation = _violation(v)
            feasible = violation == 0.0 and all(x.status == "pass" for x in v.values())
        return ClickEvaluation(
            clicks={cs.corner: dict(cs.clicks) for cs in setup.corners}, objective=objective,
            parts=parts, terms=dict(terms), reference_terms=dict(ref), verdicts=v,
            violation=violation, feasible=feasible, verdict_bands=bands, **extra)


# ------------------------------------------------------------------------------------------
# the search
# ------------------------------------------------------------------------------------------
def _parse_locked(locked, targets):
    """-> set of (target, adjuster) held fixed."""
    if isinstance(locked, str):
        locked = (locked,)
    try:
        items = list(locked)
    except TypeError:
        raise DampvizError(f"locked must be a sequence of adjusters, got {locked!r}") from None
    out = set()
    for item in items:
        if isinstance(item, str):
            where, _, adj = item.rpartition(".")
        elif isinstance(item, tuple) and len(item) == 2:
            where, adj = item
        else:
            raise DampvizError(f"locked entries are 'ls_bump', 'front.ls_bump', 'FL.ls_bump' or "
                               f"('front', 'ls_bump'), got {item!r}")
        if adj not in ADJUSTERS:
            raise DampvizError(f"locked: adjuster must be one of {list(ADJUSTERS)}, got {adj!r} "
                               f"(in {item!r})")
        if where == "":
            hit = list(targets)
        elif where in ("front", "rear"):
            hit = [t for t in targets if t == where or (t in CORNERS and AXLE_OF[t] == where)]
        elif where in CORNERS:
            hit = [t for t in targets if t == where or t == AXLE_OF[where]]
        else:
            raise DampvizError(f"locked: target must be 'front', 'rear' or one of "
                               f"{list(CORNERS)}, got {where!r} (in {item!r})")
        out.update((t, adj) for t in hit)
    return out


def _check_values(e):
    """(values, lo, hi, half-widths) of every constrained check of an evaluation."""
    rows = [(c.value, c.lo, c.hi, max(c.hi - c.target, 1e-9))
            for v in e.verdicts.values() for c in v.checks]
    return np.array(rows, dtype=float).T


def _click_differences(x0, n_free, full_cache, value_of):
    """Change of ``value_of(evaluation)`` (a number or an array; None where it is not known)
    per click of each of the ``n_free`` adjusters at ``x0``, from the evaluated single-click
    neighbours: central differences, one-sided where one neighbour is known, 0 where none is;
    shape (n_free, ...)."""
    v0 = np.asarray(value_of(full_cache[x0]), dtype=float)
    grads = []
    for j in range(n_free):
        pts = {}
        for d in (-1, 1):
            x = list(x0)
            x[j] += d
            e = full_cache.get(tuple(x))
            v = None if e is None else value_of(e)
            if v is not None:
                pts[d] = np.asarray(v, dtype=float)
        if len(pts) == 2:
            g = 0.5 * (pts[1] - pts[-1])
        elif len(pts) == 1:
            (d, v), = pts.items()
            g = d * (v - v0)
        else:
            g = np.zeros_like(v0)
        grads.append(g)
    return np.array(grads, dtype=float)


def _jacobian(x0, free, full_cache):
    """Change of every constrained check per click of each free adjuster at ``x0``, from the
    simulated single-click neighbours (central or one-sided differences) [check unit/click],
    shape (n_free, n_checks)."""
    g = _click_differences(x0, len(free), full_cache,
                           lambda e: _check_values(e)[0] if e.verdicts else None)
    return np.where(np.isfinite(g), g, 0.0)


def _objective_gradient(x0, free, full_cache):
    """Change of the objective per click of each free adjuster at ``x0`` from its evaluated
    single-click neighbours (central or one-sided differences; 0 where none) [-/click]."""
    return _click_differences(x0, len(free), full_cache, lambda e: e.objective)


def _joint_moves(x0, v0, grads, free, ranges, full_cache, radius=2, n_vars=5, n_tries=3,
                 margin=0.5):
    """Candidate joint moves from an infeasible ``x0``: with the checks linearised
    (``grads``, :func:`_jacobian`), every move of up to ``radius`` clicks on the ``n_vars`` most
    effective adjusters is scored by its predicted violation against bands narrowed by
    ``margin`` of their half-width, and the ``n_tries`` best predicted moves (fewest clicks
    first among ties) are returned, best first."""
    _, lo, hi, half = _check_values(full_cache[x0])
    if not np.all(np.isfinite(v0)):
        return []
    effect = np.abs(grads / half).sum(axis=1)
    pick = [int(j) for j in np.argsort(-effect)[:n_vars] if effect[j] > 0]
    if not pick:
        return []
    steps = np.arange(-radius, radius + 1)
    grid = np.array(np.meshgrid(*[steps] * len(pick), indexing="ij")).reshape(len(pick), -1).T
    target = np.array(x0)[pick]
    los = np.array([ranges[free[j]][0] for j in pick])
    his = np.array([ranges[free[j]][1] for j in pick])
    grid = grid[np.all((target + grid >= los) & (target + grid <= his), axis=1)]
    grid = grid[np.any(grid != 0, axis=1)]
    pred = v0 + grid @ grads[pick]
    # aim inside the bands by ``margin`` of their half-width: the checks are not linear
    lo_m, hi_m = lo + margin * half, hi - margin * half
    viol = (np.maximum(np.maximum(lo_m - pred, pred - hi_m), 0.0) / half).sum(axis=1)
    order = np.lexsort((np.abs(grid).sum(axis=1), viol))
    out = []
    for i in order[:n_tries]:
        x = list(x0)
        for j, dj in zip(pick, grid[i]):
            x[j] += int(dj)
        out.append(tuple(x))
    return out


def _crossing(e_in, e_out, k_in, k_out):
    """The last click in (k_in, k_out) predicted feasible on a line whose click ``k_in`` is
    feasible (``e_in``) and ``k_out`` is not (``e_out``): every check that fails at ``k_out``
    interpolated linearly between the two, the earliest crossing of a limit rounded down;
    None when a value is not finite or no failing check crosses a limit in between."""
    v_in, lo, hi, _ = _check_values(e_in)
    v_out = _check_values(e_out)[0]
    if not (np.all(np.isfinite(v_in)) and np.all(np.isfinite(v_out))):
        return None
    t = []
    for a, b, l, h in zip(v_in, v_out, lo, hi):
        limit = l if b < l else h if b > h else None
        if limit is not None and a != b and l <= a <= h:
            t.append((limit - a) / (b - a))
    if not t:
        return None
    k = k_in + int(math.floor(min(t) * (k_out - k_in)))
    return min(max(k, k_in + 1), k_out - 1)


def _sort_key(e):
    """Ranking: feasible first, then objective; infeasible by violation, then objective."""
    if e.feasible:
        return (0, 0.0, e.objective)
    return (1, e.violation, e.objective)


def _beats(e, best, tol):
    """True if ``e`` ranks better than ``best``; between two feasible candidates the objective
    must be lower by more than ``tol``."""
    if e.feasible and best.feasible:
        return e.objective < best.objective - tol
    return _sort_key(e) < _sort_key(best)


class _Search:
    """The state of one :func:`optimise_clicks` search over the click vectors ``x`` of the
    free adjusters: the caches of evaluated candidates, the worker pool, progress and the
    path. Its steps are :meth:`restore_feasibility` and :meth:`compass`."""

    def __init__(self, setup, objective, track, free, ranges, progress, max_candidates,
                 threads, tol):
        self.setup, self.obj, self.free, self.ranges = setup, objective, free, ranges
        self.progress, self.max_candidates, self.tol = progress, max_candidates, tol
        self.t0 = time.perf_counter()
        self.ev = _Evaluator(objective, setup.vehicle, track, threads)
        self.x0 = self._x_of(setup)
        self.order = []            # click vectors in the order first evaluated
        self.obj_cache = {}        # x -> (setup, terms, extra, objective)
        self.full_cache = {}       # x -> ClickEvaluation with verdicts
        self.best_x = self.x0
        self.path = [self.x0]
        self.ref_terms = {}
        self.cancelled = False
        self.lap_sets = 0
        self.pool = concurrent.futures.ThreadPoolExecutor(threads) if threads > 1 else None
        self.pending_terms, self.pending_laps = {}, {}
        self.phases = {}
        self.start_laps = {}       # seed -> future of the start's _lap_row
        self.background = None     # one worker thread for the start's lap summary

    # --- candidates ----------------------------------------------------------------------
    def _x_of(self, setup):
        return tuple(int(setup.corner(_first_corner(t)).clicks[a]) for t, a in self.free)

    def setup_of(self, x):
        """The setup of click vector ``x``, from the evaluated one nearest to it (a setup is a
        function of its clicks alone, so the path does not matter; fewer dampers to build)."""
        near, s = self.x0, self.setup
        for y, hit in list(self.obj_cache.items()):
            if sum(a != b for a, b in zip(y, x)) < sum(a != b for a, b in zip(near, x)):
                near, s = y, hit[0]
        for (t, a), k, k0 in zip(self.free, x, near):
            if k != k0:
                s = s.with_clicks(t, a, k)
        return s

    def _terms(self, x):
        s = self.setup_of(x)
        return (s,) + self.ev.terms(s)

    def _verdicts(self, s):
        out = self.ev.verdicts(s)
        if self.obj.constrained_corners:
            with self.ev._lock:
                self.lap_sets += 1
        return out

    def prefetch(self, x, lap=False):
        """Start the rig and R (and with ``lap`` the laps) of ``x`` in a worker thread; the
        search reads them in its own order, so threads change the time, never the result."""
        if self.pool is None:
            return
        if x not in self.obj_cache and x not in self.pending_terms:
            self.pending_terms[x] = self.pool.submit(self._terms, x)
        if lap and self.obj.constrained_corners and x not in self.full_cache \
                and x not in self.pending_laps:
            self.pending_laps[x] = self.pool.submit(self._verdicts, self.setup_of(x))

    def objective_of(self, x):
        """Objective without the laps of the verdicts (the rig, R and the lap time)."""
        if x not in self.obj_cache:
            fut = self.pending_terms.pop(x, None)
            s, terms, extra = fut.result() if fut is not None else self._terms(x)
            if not self.ref_terms:
                self.ref_terms.update(terms)
            self.obj_cache[x] = (s, terms, extra, self.ev.score(terms, self.ref_terms)[0])
            self.order.append(x)
            self.report()
        return self.obj_cache[x][3]

    def full(self, x):
        """Objective and the verdicts of the laps."""
        if x not in self.full_cache:
            fut = self.pending_laps.pop(x, None)
            if fut is None and x not in self.obj_cache and self.pool is not None:
                self.prefetch(x)                   # the rig in a thread while the laps run here
            if fut is not None:
                verdicts = fut.result()
            else:
                verdicts = self._verdicts(self.obj_cache[x][0] if x in self.obj_cache
                                          else self.setup_of(x))
            self.objective_of(x)
            s, terms, extra, _ = self.obj_cache[x]
            self.full_cache[x] = self.ev.make(s, terms, extra, verdicts, self.ref_terms)
            if x != self.x0 and self.obj.constrained_corners:
                self.report()
        return self.full_cache[x]

    def prefetch_start_laps(self):
        """The start's converged grip laps of the result's lap summary (:func:`_lap_changes`)
        in a worker thread, where the search leaves a core free; they continue the start's
        live laps, and a memoised lap is the same lap whenever it is computed."""
        if self.pool is not None:
            self.background = concurrent.futures.ThreadPoolExecutor(1)
            for k in self.obj.seeds:
                self.start_laps[k] = self.background.submit(_lap_row, self.setup, self.obj,
                                                            self.ev.track, k)

    # --- bookkeeping ---------------------------------------------------------------------
    @contextlib.contextmanager
    def phase(self, name):
        """Count what the step ``name`` costs (:attr:`OptimiseResult.phases`)."""
        n0, s0, l0, r0 = len(self.order), self.lap_sets, self.ev.laps, self.ev.rigs
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            yield
        finally:
            self.phases[name] = {
                "candidates": len(self.order) - n0, "lap_sets": self.lap_sets - s0,
                "laps": self.ev.laps - l0, "rig_runs": self.ev.rigs - r0,
                "wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0}

    def report(self):
        if self.progress is None or self.cancelled or self.best_x not in self.full_cache:
            return
        b = self.full_cache[self.best_x]
        info = OptimiseProgress(candidates=len(self.order), evaluations=self.lap_sets,
                                best_objective=b.objective, best_feasible=bool(b.feasible),
                                best_clicks=b.clicks, elapsed_s=time.perf_counter() - self.t0,
                                max_candidates=self.max_candidates)
        try:
            stop = self.progress(self.lap_sets, b.objective, info)
        except OptimiseCancelled:
            stop = True
        if stop:
            self.cancelled = True

    def stop(self):
        return self.cancelled or len(self.order) >= self.max_candidates

    def accept(self, x):
        self.best_x = x
        self.path.append(x)

    def best(self):
        return self.full_cache[self.best_x]

    def close(self):
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)
        if self.background is not None:         # the result may still read its laps
            self.background.shutdown(wait=self.cancelled, cancel_futures=self.cancelled)

    # --- moves ---------------------------------------------------------------------------
    def ok(self, x, than):
        """Does ``x`` rank better than ``than`` (a ClickEvaluation)? Its laps are simulated
        only when its objective could make it win."""
        if than.feasible and not self.objective_of(x) < than.objective:
            return False
        return _sort_key(self.full(x)) < _sort_key(than)

    def _along(self, base, j, d, k):
        x = list(base)
        x[j] += d * k
        return tuple(x)

    def line_search(self, j, d, lo, hi):
        """Best point along adjuster ``j`` in direction ``d`` from the best; None if none
        beats the best (by more than ``tol`` when both are feasible)."""
        base = self.best_x
        best = self.full_cache[base]
        k_max = (hi - base[j]) if d > 0 else (base[j] - lo)
        if k_max < 1:
            return None
        if not best.feasible:
            return self._line_infeasible(base, j, d, k_max, best)
        o1 = self.objective_of(self._along(base, j, d, 1))
        if not o1 < best.objective:
            return None
        # a first click that gains more than tol is checked on its laps at once (the usual
        # case at an active constraint); a smaller gain only once the line is worth it
        if o1 < best.objective - self.tol and not self.full(self._along(base, j, d, 1)).feasible:
            return None
        # where click 1's laps are known, the objective's line search stops at the click the
        # checks, extrapolated from the best and click 1, leave their band (the constraint
        # then decides the line), and goes on only if that click is feasible after all
        cap = self._predicted_exit(base, j, d, k_max)
        k_good, k_in = self._gallop(base, j, d, k_max if cap is None else cap), 1
        if cap is not None and k_good == cap < k_max and \
                self.full(self._along(base, j, d, cap)).feasible:
            k_good, k_in = self._gallop(base, j, d, k_max, k_from=cap), cap
        if not self.objective_of(self._along(base, j, d, k_good)) < best.objective - self.tol:
            return None
        if not self.full(self._along(base, j, d, 1)).feasible:
            return None
        k_good = self._farthest_feasible(base, j, d, k_good, k_in)
        e = self.full_cache[self._along(base, j, d, k_good)]
        return self._along(base, j, d, k_good) if _beats(e, best, self.tol) else None

    def _line_infeasible(self, base, j, d, k_max, best):
        """Every step needs its laps: continue one click at a time while the rank improves."""
        k = 0
        while k < k_max and not self.stop() and self.ok(self._along(base, j, d, k + 1),
                                                        self.full_cache[self._along(base, j,
                                                                                    d, k)]):
            k += 1
        e = self.full_cache.get(self._along(base, j, d, k))
        return self._along(base, j, d, k) if k and _beats(e, best, self.tol) else None

    def _predicted_exit(self, base, j, d, k_max):
        """The first click along the line predicted infeasible (in 2..k_max): every check
        extrapolated linearly from the best and its (feasible) click 1 to its band's limit;
        None when click 1's laps are not known or no check is predicted to leave its band."""
        e0, e1 = self.full_cache[base], self.full_cache.get(self._along(base, j, d, 1))
        if e1 is None or not e1.feasible or not e0.verdicts or k_max < 2:
            return None
        v0 = _check_values(e0)[0]
        v1, lo, hi, _ = _check_values(e1)
        if not (np.all(np.isfinite(v0)) and np.all(np.isfinite(v1))):
            return None
        steps = [((hi_ - b) if b > a else (lo_ - b)) / (b - a)
                 for a, b, lo_, hi_ in zip(v0, v1, lo, hi) if b != a]
        if not steps:
            return None
        k = 1 + int(math.floor(min(steps))) + 1
        return min(max(k, 2), k_max)

    def _gallop(self, base, j, d, k_max, k_from=1):
        """Objective only: gallop k_from + 1, 2, 4, ... and bisect to the line's lowest
        objective (``k_from`` is a point of the line already known to be better than its
        start). While one probe runs, the probe after it (should this one be better) runs in
        a worker thread."""
        k_good, k_bad, step = k_from, None, 1
        obj = self.objective_of
        while k_bad is None and k_good < k_max and not self.stop():
            k = min(k_good + step, k_max)
            if k + 2 * step <= k_max:     # the next probe if this one is better, in a thread
                self.prefetch(self._along(base, j, d, k + 2 * step))
            if obj(self._along(base, j, d, k)) < obj(self._along(base, j, d, k_good)):
                k_good, step = k, 2 * step
            else:
                k_bad = k
        while k_bad is not None and k_bad - k_good > 1 and not self.stop():
            k = (k_good + k_bad) // 2
            if obj(self._along(base, j, d, k)) < obj(self._along(base, j, d, k_good)):
                k_good = k
            else:
                k_bad = k
        return k_good

    def _farthest_feasible(self, base, j, d, k_good, k_in=1):
        """The farthest feasible point up to ``k_good`` (click ``k_in`` is feasible): the boundary
        between the last feasible and the first infeasible click, bracketed by laps (the
        shares move monotonically along a line, so there is one boundary and any bracketing
        finds it). Each step aims at the click where the checks, interpolated linearly
        between the bracket's ends, cross their limits (:func:`_crossing`; the checks are
        nearly linear in the clicks, so this usually lands on the boundary at once) and
        simulates that click and the next (the next in a worker thread); a step that does
        not halve the bracket is followed by a bisection, so it never takes more steps than
        bisection's twice."""
        if k_good > k_in and not self.full(self._along(base, j, d, k_good)).feasible:
            k_out = k_good
            bisect = False
            while k_out - k_in > 1 and not self.cancelled:
                width = k_out - k_in
                k = None if bisect else _crossing(self.full_cache[self._along(base, j, d, k_in)],
                                                  self.full_cache[self._along(base, j, d, k_out)],
                                                  k_in, k_out)
                k = (k_in + k_out) // 2 if k is None else k
                if k + 1 < k_out:
                    self.prefetch(self._along(base, j, d, k + 1), lap=True)
                if self.full(self._along(base, j, d, k)).feasible:
                    k_in = k
                    if k + 1 < k_out and not self.cancelled:
                        if self.full(self._along(base, j, d, k + 1)).feasible:
                            k_in = k + 1
                        else:
                            k_out = k + 1
                else:
                    k_out = k
                bisect = not bisect and 2 * (k_out - k_in) > width
            k_good = k_in
        return k_good

    # --- the two phases ------------------------------------------------------------------
    def _neighbours(self, base):
        """One single-click neighbour per free adjuster (harder first where it can)."""
        near = []
        for j in range(len(self.free)):
            lo, hi = self.ranges[self.free[j]]
            for d in (-1, 1) if base[j] - 1 >= lo else (1,):
                x = list(base)
                x[j] += d
                if lo <= x[j] <= hi:
                    near.append(tuple(x))
                    break
        return near

    def restore_feasibility(self):
        """From an infeasible start: linearised joint moves towards the bands (Gauss-Newton
        steps on the histogram checks; the change per click from one lap set per free
        adjuster, then kept up to date by Broyden's rank-one update from every step taken,
        re-measured when a step fails)."""
        radius, jac, fresh = 4, None, False
        while not self.best().feasible and radius >= 1 and not self.stop():
            base = self.best_x
            v0 = _check_values(self.full_cache[base])[0]
            if jac is None:
                near = self._neighbours(base)
                for x in near:
                    self.prefetch(x, lap=True)
                for x in near:
                    if self.stop():
                        break
                    self.full(x)
                jac, fresh = _jacobian(base, self.free, self.full_cache), True
            moved = False
            for x in _joint_moves(base, v0, jac, self.free, self.ranges, self.full_cache,
                                  radius=radius, n_tries=1):
                if self.stop():
                    break
                e = self.full(x)
                dx = np.array(x, dtype=float) - np.array(base, dtype=float)
                dv = _check_values(e)[0] - v0
                if np.all(np.isfinite(dv)):
                    jac = jac + np.outer(dx, dv - dx @ jac) / float(dx @ dx)
                if _beats(e, self.best(), self.tol):
                    self.accept(x)
                    moved = True
            # the best of the differences themselves may be better still
            top = min(self.full_cache, key=lambda x: _sort_key(self.full_cache[x]))
            if _beats(self.full_cache[top], self.best(), self.tol):
                self.accept(top)
                moved = True
            if moved:
                fresh = False
            elif fresh:
                radius //= 2
            else:
                jac = None                     # re-measure at this point before shrinking

    def compass(self):
        """Rounds of line searches over the free adjusters until a round finds nothing."""
        # the first line along each adjuster goes the way its objective fell between the
        # start and its single-click neighbours where they were simulated (harder otherwise)
        g = _objective_gradient(self.x0, self.free, self.full_cache)
        last_dir = [1 if gj < 0 else -1 for gj in g]
        improved = True
        while improved and not self.stop():
            improved = False
            for j in range(len(self.free)):
                if self.stop():
                    break
                if self._round_step(j, last_dir):
                    improved = True
            if not improved and not self.stop() and not self.best().feasible:
                improved = self._joint_step()

    def _round_step(self, j, last_dir):
        lo, hi = self.ranges[self.free[j]]
        if self.best().feasible:
            for jj, d in ((j, -last_dir[j]), (j + 1, None)):
                # the other direction's first click, and the next adjuster's (needed unless
                # this step moves the best: always in the round that ends the search)
                if jj < len(self.free):
                    x = list(self.best_x)
                    x[jj] += last_dir[jj] if d is None else d
                    if self.ranges[self.free[jj]][0] <= x[jj] <= self.ranges[self.free[jj]][1]:
                        self.prefetch(tuple(x))
        for d in (last_dir[j], -last_dir[j]):
            if self.stop():
                break
            x = self.line_search(j, d, lo, hi)
            if x is None:
                continue
            self.accept(x)
            last_dir[j] = d
            return True
        return False

    def _joint_step(self):
        """Stuck while infeasible: a move of several adjusters at once, chosen on the
        linearised histogram checks of the single-click neighbours."""
        bx = self.best_x
        for x in _joint_moves(bx, _check_values(self.full_cache[bx])[0],
                              _jacobian(bx, self.free, self.full_cache), self.free,
                              self.ranges, self.full_cache):
            if self.stop():
                break
            if _beats(self.full(x), self.best(), self.tol):
                self.accept(x)
                return True
        return False

    def pick_best(self):
        """The best simulated candidate by the numbers alone (no tolerance): the search's
        tolerance decides which moves it takes, never which of the evaluated candidates wins.
        Without constraints every evaluated candidate is feasible and counts."""
        if not self.obj.constrained_corners:
            for x in list(self.order):
                self.full(x)                       # no laps: the verdicts are empty
        top = min(self.full_cache, key=lambda x: _sort_key(self.full_cache[x]))
        if _sort_key(self.full_cache[top]) < _sort_key(self.best()):
            self.accept(top)


def _first_corner(target):
    return target if target in CORNERS else ("FL" if target == "front" else "RL")


# ------------------------------------------------------------------------------------------
# the driver
# ------------------------------------------------------------------------------------------
def _check_arguments(setup, objective, per_corner, progress, max_candidates, threads, tol):
    objective = ClickObjective() if objective is None else objective
    if not isinstance(objective, ClickObjective):
        raise DampvizError(f"objective must be a ClickObjective, got {type(objective).__name__}")
    if not isinstance(setup, Setup):
        raise DampvizError(f"setup must be a dampviz Setup, got {type(setup).__name__}")
    if setup.mode != "clicks":
        raise DampvizError("optimise_clicks needs a clicks-mode setup (Setup.from_clicks); this "
                           "one is direct")
    if not isinstance(per_corner, bool):
        raise DampvizError(f"per_corner must be True or False, got {per_corner!r}")
    if progress is not None and not callable(progress):
        raise DampvizError(f"progress must be callable or None, got {type(progress).__name__}")
    if isinstance(max_candidates, bool) or not isinstance(max_candidates, int) \
            or max_candidates < 1:
        raise DampvizError(f"max_candidates must be an integer >= 1, got {max_candidates!r}")
    if isinstance(threads, bool) or not isinstance(threads, int) or not 1 <= threads <= 64:
        raise DampvizError(f"threads must be an integer in [1, 64], got {threads!r}")
    if tol is None:
        tol = 1e-3 * sum(objective.weights.values())
    if isinstance(tol, bool) or not isinstance(tol, (int, float)) or not (
            math.isfinite(tol) and tol >= 0):
        raise DampvizError(f"tol must be a finite number >= 0, got {tol!r}")
    return objective, float(tol)


def _free_adjusters(setup, per_corner, locked):
    """(targets, free (target, adjuster) pairs, their click ranges)."""
    if per_corner:
        targets = CORNERS
    else:
        if not setup.linked:
            raise DampvizError("optimise_clicks per axle needs left and right linked (FL = FR, "
                               "RL = RR); this setup differs left to right: pass "
                               "per_corner=True")
        targets = ("front", "rear")
    held = _parse_locked(locked, targets)
    free = [(t, a) for t in targets for a in ADJUSTERS if (t, a) not in held]
    if not free:
        raise DampvizError(f"every adjuster is locked ({len(held)} of {len(targets) * 4}): "
                           f"nothing to optimise")
    ranges = {(t, a): setup.model(AXLE_OF[_first_corner(t)]).ranges[a] for t, a in free}
    return targets, free, ranges


def _check_lap_time_reach(setup, objective, track, tol):
    """Refuse a lap-time weight whose term cannot move the objective by ``tol``: the grip lap
    is never faster than its no-fluctuation reference, so the term can fall by at most
    weight * (time lost to the reference) / lap time."""
    w = objective.lap_time_weight
    if not w > 0:
        return
    laps = [grip_lap(setup, track, seed=k, sample_rate_hz=objective.sample_rate_hz)
            for k in objective.seeds]
    lost = max(lap.time_lost_s for lap in laps)
    t = float(np.mean([lap.lap_time_s for lap in laps]))
    reach = w * lost / t
    if reach <= tol:
        need = tol * t / max(lost, 1e-12)
        raise DampvizError(
            f"lap_time_weight={w:g}: the lap-time term can lower the objective by at most "
            f"{reach:.5f} (the start loses {lost * 1e3:.0f} ms to the no-fluctuation reference "
            f"on a {t:.1f} s lap, and no damper setup is faster than the reference), less than "
            f"the search tolerance {tol:.5f}: it cannot change the result. Use a "
            f"lap_time_weight above {need:.0f} (or 0), or a smaller tol")


def optimise_clicks(setup, objective=None, track=None, per_corner=False, locked=(),
                    progress=None, *, max_candidates=400, tol=None, threads=2
                    ) -> OptimiseResult:
    """Search the integer clicks of ``setup`` for the best setup under ``objective``.

    See the module docstring for the objective, the ranking and the search (a compass search
    with line extension over the click lattice, laps simulated only for candidates that could
    win).

    Parameters
    ----------
    setup : Setup
        Clicks-mode start. Per axle (``per_corner=False``) its left and right corners must be
        linked.
    objective : ClickObjective, optional
        Default ``ClickObjective()`` (CPL and R equally weighted on the dashboard's ISO 8608
        road, the front 20 % rule on the mean of three road seeds).
    track : Track, optional
        Default :func:`dampviz.default_track`.
    per_corner : bool
        False: one click per axle and adjuster (8 variables); True: per corner (16).
    locked : sequence
        Adjusters held at the start's clicks: "ls_bump" (everywhere), "front.ls_bump",
        "FL.ls_bump" or ("rear", "hs_rebound"). Per axle, locking a corner locks its axle.
    progress : callable, optional
        Called after every candidate as ``progress(evaluations, best_objective, state)`` with
        the candidates whose laps were simulated so far, the best objective so far and an
        :class:`OptimiseProgress`. Return True (or raise :class:`OptimiseCancelled`) to stop:
        the best found so far is returned with ``cancelled=True``. Other exceptions propagate.
    max_candidates : int
        Budget of click vectors [-].
    tol : float, optional
        A move between feasible candidates is taken only if it lowers the objective by more
        than ``tol`` [-]. Default 1e-3 of the sum of the weights (0.1 % of the start's
        objective): smaller gains are below what a test could confirm, and chasing them costs
        laps each. 0 follows every gain. The best of the evaluated candidates is then picked by
        the numbers alone.
    threads : int
        Worker threads for simulations the search will read anyway (the rig while laps run,
        the neighbours of a Gauss-Newton step, the other direction's first click). The
        full-car kernel releases the GIL, so 2 uses both cores of a 2-core machine. The result
        is the same for any value.

    Returns
    -------
    OptimiseResult

    Raises
    ------
    DampvizError
        Bad input; a lap-time weight whose term cannot move the objective by ``tol``.
    """
    objective, tol = _check_arguments(setup, objective, per_corner, progress, max_candidates,
                                      threads, tol)
    targets, free, ranges = _free_adjusters(setup, per_corner, locked)
    _check_lap_time_reach(setup, objective, track, tol)
    search = _Search(setup, objective, track, free, ranges, progress, max_candidates, threads,
                     tol)
    try:
        with search.phase("start"):
            search.full(search.x0)
            search.report()
            search.prefetch_start_laps()
        with search.phase("restore feasibility"):
            search.restore_feasibility()
        with search.phase("compass"):
            search.compass()
        with search.phase("pick best"):
            search.pick_best()
    finally:
        search.close()
    return _result(search, targets)


def _at_stop(search) -> dict:
    """Target -> adjuster -> "hardest"/"softest" for the best's adjusters at a range end."""
    out = {}
    for (t, a), k in zip(search.free, search.best_x):
        lo, hi = search.ranges[(t, a)]
        if k in (lo, hi):
            out.setdefault(t, {})[a] = "hardest" if k == lo else "softest"
    return out


def _stop_text(at_stop, search) -> str:
    if not at_stop:
        return ""
    parts = []
    for t, adjs in at_stop.items():
        for a, end in adjs.items():
            k = search.ranges[(t, a)][0 if end == "hardest" else 1]
            parts.append(f"{t} {ADJUSTER_LABELS[a]} at click {k} "
                         f"({'fully closed, the hardest' if end == 'hardest' else 'the softest'})")
    return ("; at a click stop (the optimum may lie beyond the adjuster's range): "
            + ", ".join(parts))


def _lap_row(setup, objective, track, k):
    """On road seed ``k``: lap time [s] and the front and rear tyre-load fluctuation about
    the quasi-static load, mean of the axle's tyres [% of the static load]."""
    lap = grip_lap(setup, track, seed=k, sample_rate_hz=objective.sample_rate_hz)
    log = lap.log
    row = {"lap_time_s": lap.lap_time_s}
    for axle in ("front", "rear"):
        static = setup.vehicle.static_corner_load_n(axle)
        vals = []
        for c in (("FL", "FR") if axle == "front" else ("RL", "RR")):
            d = np.asarray(log.channels[f"tyre_load_{c}_n"]) - np.asarray(
                log.channels[f"tyre_load_qs_{c}_n"])
            vals.append(100.0 * math.sqrt(float(np.mean(d * d))) / static)
        row[f"{axle}_tyre_load_rms_pct"] = float(np.mean(vals))
    return row


def _lap_changes(search, best_setup):
    """Best minus start on the grip-aware lap over the objective's seeds, paired by seed (the
    laps in the search's threads: the result does not depend on them)."""
    if search.best_x == search.x0:
        return {}
    seeds = search.obj.seeds
    jobs = [(s, k) for s in (search.setup, best_setup) for k in seeds]

    def row(job):
        fut = search.start_laps.get(job[1]) if job[0] is search.setup else None
        if fut is not None and not fut.cancelled():
            return fut.result()
        return _lap_row(job[0], search.obj, search.ev.track, job[1])

    if search.ev.threads > 1:
        with concurrent.futures.ThreadPoolExecutor(search.ev.threads) as pool:
            rows = list(pool.map(row, jobs[len(seeds):])) + [row(j) for j in jobs[:len(seeds)]]
        rows = rows[len(seeds):] + rows[:len(seeds)]
    else:
        rows = [row(j) for j in jobs]
    a, b = rows[:len(seeds)], rows[len(seeds):]
    return {k: paired_band([r[k] for r in a], [r[k] for r in b]) for k in a[0]}


def _gain_text(search, gain_band, changes, within_noise) -> str:
    n = len(search.obj.seeds)
    if search.obj.seed_dependent:
        g = f"gain {gain_band.text('.4f')} over {n} road seeds"
    else:
        g = (f"gain {gain_band.mean:.4f} (the rig and R do not depend on the road seed)")
    if changes:
        lt = changes["lap_time_s"]
        fr = changes["front_tyre_load_rms_pct"]
        g += (f"; on the simulated lap over seeds {', '.join(map(str, search.obj.seeds))}: "
              f"lap time {lt.mean * 1e3:+.1f} ± {lt.half_width * 1e3:.1f} ms, front tyre-load "
              f"fluctuation {fr.mean:+.2f} ± {fr.half_width:.2f} points")
    return g + ("; within noise" if within_noise else "")


def _result(search, targets) -> OptimiseResult:
    best_x, x0 = search.best_x, search.x0
    best, start = search.full_cache[best_x], search.full_cache[x0]
    best_setup = search.obj_cache[best_x][0]
    n = len(search.obj.seeds)
    gain_band = paired_band(best.objective_per_seed(n), start.objective_per_seed(n))
    with search.phase("lap summary"):
        changes = {} if search.cancelled else _lap_changes(search, best_setup)
    search.phases["lap summary"]["grip_laps"] = 0 if not changes else 2 * n
    if search.obj.seed_dependent:
        within_noise = gain_band.covers(0.0)
    else:
        within_noise = bool(changes) and all(b.covers(0.0) for b in changes.values())
    at_stop = _at_stop(search)
    if best.feasible:
        message = (f"feasible optimum after {len(search.order)} candidates ({search.lap_sets} "
                   f"simulated on {n} road seed{'s' if n != 1 else ''}): objective "
                   f"{best.objective:.4f} (start {start.objective:.4f}); "
                   + _gain_text(search, gain_band, changes, within_noise))
    else:
        failing = sorted({f"{c} {ch.name}" for c, v in (best.verdicts or {}).items()
                          for ch in v.checks if ch.status != "pass"})
        message = (f"no candidate met every constraint ({len(search.order)} candidates, "
                   f"{search.lap_sets} simulated on {n} road seeds); the least violating one "
                   f"still fails: {', '.join(failing)} (violation {best.violation:.3f} band "
                   f"half-widths)")
    message += _stop_text(at_stop, search)
    marginal = sorted(c for c, v in (best.verdict_bands or {}).items() if v.status == "marginal")
    if marginal and best.feasible:
        message += (f"; marginal over the seeds at {', '.join(marginal)} (a band straddles a "
                    f"limit)")
    if search.cancelled:
        message = "cancelled: " + message
    elif len(search.order) >= search.max_candidates:
        message = f"stopped at max_candidates={search.max_candidates}: " + message
    return OptimiseResult(
        setup=best_setup, objective=best.objective, objective_parts=dict(best.parts),
        start_objective=start.objective, feasible=bool(best.feasible),
        table=_table(search, targets), path=_path_rows(search), evaluations=search.lap_sets,
        verdicts=dict(best.verdicts or {}), best=best, start=start,
        candidates=len(search.order), cancelled=search.cancelled, message=message,
        elapsed_s=time.perf_counter() - search.t0, objective_used=search.obj, at_stop=at_stop,
        gain_band=gain_band, lap_changes=changes, within_noise=within_noise, tol=search.tol,
        lap_runs=search.ev.laps, phases=dict(search.phases))


def _path_rows(search):
    rows = {x: i for i, x in enumerate(search.order)}
    return tuple(rows[x] for x in search.path)


def _status(x, search, on_path):
    if x == search.x0:
        return "start"
    if x == search.best_x:
        return "best"
    if x in on_path:
        return "path"
    if x in search.full_cache:
        return "feasible" if search.full_cache[x].feasible else "infeasible"
    return "not simulated"


def _table(search, targets):
    on_path = set(search.path)
    recs = []
    for x in search.order:
        s, terms, extra, obj = search.obj_cache[x]
        e = search.full_cache.get(x)
        if e is None:
            e = search.ev.make(s, terms, extra, None, search.ref_terms)
        r = {f"{t}_{a}": int(e.clicks[_first_corner(t)][a]) for t in targets for a in ADJUSTERS}
        r.update({"objective": e.objective,
                  **{f"part_{n}": e.parts.get(n, math.nan) for n in _TERMS},
                  **e.terms, "violation": e.violation,
                  "feasible": pd.NA if e.feasible is None else bool(e.feasible),
                  "lap_simulated": x in search.full_cache and bool(search.obj.constrained_corners),
                  "status": _status(x, search, on_path)})
        recs.append(r)
    df = pd.DataFrame(recs)
    df["feasible"] = df["feasible"].astype("boolean")
    df.index.name = "candidate"
    df.attrs["tol"] = search.tol
    df.attrs["seeds"] = tuple(search.obj.seeds)
    return df
