"""Batch studies: every setup x track x road as a simulated lap, on a local process pool or a Dask cluster.

:func:`study` evaluates each combination on dampviz's simulated lap (:func:`dampviz.grip_lap`,
whose log :func:`dampviz.simulate_lap` returns) and returns one DataFrame row per combination, in
input order (setups outermost, then tracks, then roads). The rows hold the inputs (setup name,
track name, road name, the 16 clicks) and the metrics, never a time or a host, so the same study
gives an identical DataFrame (``DataFrame.equals``) serially, on a local pool or on any cluster
of the same software.

Metrics (:data:`METRICS`), all from the same run: ``lap_time_s`` is the grip-aware lap's time
(``dv.grip_lap(setup).lap_time_s``: the load-sensitive tyres under the run's loads), the
histogram columns are that run's section 6.3 shares, and ``<corner>_tyre_load_rms_pct`` is the
RMS of the tyre load about its quasi-static load (static load, downforce and the steady load
transfer of the same accelerations: the grip lap's own definition of fluctuation), in % of the
static corner load. With ``seeds=`` every combination runs on each road seed and the metric
columns hold the mean over the seeds, each with a ``<column>_pm`` column: the half-width of its
95 % band (:func:`dampviz.band_of`).

Study file (``python -m dampviz.study STUDY.json``)
---------------------------------------------------
A JSON object (paths relative to the file, then to the repository's ``data/`` folders)::

    {
      "dampviz_study": 1,
      "vehicle": "v8_supercar.json",              optional, default the thesis car
      "front_model": "example_front.csv",         damper models (data/dampers or a path)
      "rear_model": "example_rear.csv",
      "setups": [                                 each: name + clicks over the model defaults
        {"name": "default"},
        {"name": "soft front LS", "front": {"ls_bump": 6, "ls_rebound": 6}},
        {"name": "FL odd", "corners": {"FL": {"hs_bump": 12}}}
      ],
      "grid": {"front.ls_bump": [2, 4, 6], "rear.hs_rebound": [16, 18]},
                                                  optional: every combination, added after
                                                  "setups", named "grid 1", "grid 2", ...
      "tracks": ["synthetic_raceway.json"],       optional, default the shipped circuit
      "roads": [{"name": "seed 0", "seed": 0},    optional, default the track's own road
                {"name": "rough", "seed": 1, "road_scale": 1.5, "kerbs": true}],
      "metrics": ["histogram", "tyre_load"]       optional, default DEFAULT_METRICS
    }
"""

from __future__ import annotations

import concurrent.futures
import itertools
import math
import os
import sys
import types
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .clicks import DAMPER_DIR, DamperModel
from .damper import ADJUSTERS
from .errors import DampvizError
from .histogram import HistogramTargets, band_of, damper_histogram, histogram_band
from .lap import default_track
from .laptime import grip_lap
from .limits import MAX_STUDY_COMBINATIONS, MAX_STUDY_FILE_BYTES, MAX_STUDY_JSON_DEPTH
from .realisations import check_seeds
from .setup import AXLE_OF, CORNERS, Setup
from .textfiles import decode_text, load_json
from .track import Track
from .vehicle import Vehicle

__all__ = ["StudyRoad", "METRICS", "DEFAULT_METRICS", "study", "study_from_file",
           "read_study_file", "local_cluster", "LOCAL_CLUSTER_CONFIG", "main"]

_DATA = Path(__file__).resolve().parent.parent / "data"
STUDY_VERSION = 1


@dataclass(frozen=True)
class StudyRoad:
    """The road of one study column: the track's ISO 8608 road with a seed and a scale.

    Parameters
    ----------
    name : str
        Label in the result.
    seed : int
        Road seed (:func:`dampviz.simulate_lap`).
    road_scale : float
        Multiplier on the roughness, 0 = smooth [-].
    kerbs : bool
        Include the track's kerb strikes.
    """

    name: str = "track road"
    seed: int = 0
    road_scale: float = 1.0
    kerbs: bool = True

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise DampvizError(f"road name must be a non-empty string, got {self.name!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise DampvizError(f"road {self.name!r}: seed must be an integer >= 0, got "
                               f"{self.seed!r}")
        if isinstance(self.road_scale, bool) or not isinstance(self.road_scale, (int, float)) \
                or not (math.isfinite(self.road_scale) and 0 <= self.road_scale <= 100):
            raise DampvizError(f"road {self.name!r}: road_scale must be in [0, 100], got "
                               f"{self.road_scale!r}")
        if not isinstance(self.kerbs, bool):
            raise DampvizError(f"road {self.name!r}: kerbs must be true or false, got "
                               f"{self.kerbs!r}")


#: Metric groups and the columns they add (per corner where the name has ``<c>``).
METRICS = {
    "lap_time": ("lap_time_s",),
    "histogram": ("<c>_ls_bump_pct", "<c>_ls_rebound_pct", "<c>_hs_bump_pct",
                  "<c>_hs_rebound_pct", "<c>_skewness"),
    "front_rule": ("front_rule_pass",),
    "damper_velocity": ("<c>_v_rms_damper_m_s",),
    "tyre_load": ("<c>_tyre_load_rms_pct", "<c>_tyre_load_min_n"),
}
#: Metrics computed when ``metrics`` is None: all of :data:`METRICS`.
DEFAULT_METRICS = tuple(METRICS)


def _metric_columns(metrics, banded=False):
    cols = []
    for m in metrics:
        for name in METRICS[m]:
            names = [name.replace("<c>", c) for c in CORNERS] if "<c>" in name else [name]
            for n in names:
                cols.append(n)
                if banded and n != "front_rule_pass":
                    cols.append(f"{n}_pm")
            if banded and m == "front_rule":
                cols.append("front_rule_verdict")
    return cols


def _lap_metrics(setup, track, road, seed, metrics):
    """One lap -> dict column -> value, and its histogram set (or None)."""
    lap = grip_lap(setup, track, seed=seed, road_scale=road.road_scale, kerbs=road.kerbs)
    log = lap.log
    out = {}
    if "lap_time" in metrics:
        out["lap_time_s"] = float(lap.lap_time_s)
    h = None
    if "histogram" in metrics or "front_rule" in metrics:
        h = damper_histogram(log, car=setup.vehicle, targets={"front": HistogramTargets(),
                                                               "rear": None})
        if "histogram" in metrics:
            for c in CORNERS:
                for m in ("ls_bump_pct", "ls_rebound_pct", "hs_bump_pct", "hs_rebound_pct",
                          "skewness"):
                    out[f"{c}_{m}"] = float(getattr(h[c], m))
        if "front_rule" in metrics:
            out["front_rule_pass"] = all(h[c].verdict.status == "pass"
                                         for c in CORNERS if AXLE_OF[c] == "front")
    if "damper_velocity" in metrics:
        for c in CORNERS:
            v = np.asarray(log.channels[f"vel_{c}_m_s"], dtype=float)
            out[f"{c}_v_rms_damper_m_s"] = float(np.sqrt(np.mean(v * v)))
    if "tyre_load" in metrics:
        for c in CORNERS:
            load = np.asarray(log.channels[f"tyre_load_{c}_n"], dtype=float)
            qs = np.asarray(log.channels[f"tyre_load_qs_{c}_n"], dtype=float)
            static = setup.vehicle.static_corner_load_n(AXLE_OF[c])
            out[f"{c}_tyre_load_rms_pct"] = float(100.0 * np.sqrt(np.mean((load - qs) ** 2))
                                                  / static)
            out[f"{c}_tyre_load_min_n"] = float(np.min(load))
    return out, h


def _evaluate(setup, track, road, metrics, seeds=None):
    """One combination -> dict column -> value (runs in a worker). With ``seeds``, the mean
    over the seeds and the half-width of each metric's band (``<column>_pm``)."""
    if seeds is None:
        return _lap_metrics(setup, track, road, road.seed, metrics)[0]
    runs = [_lap_metrics(setup, track, road, seed, metrics) for seed in seeds]
    out = {}
    for col in runs[0][0]:
        if col == "front_rule_pass":
            continue
        band = band_of([r[0][col] for r in runs])
        out[col], out[f"{col}_pm"] = band.mean, band.half_width
    if "front_rule" in metrics:
        hb = histogram_band([r[1] for r in runs], seeds,
                            targets={"front": HistogramTargets(), "rear": None})
        st = [hb.verdicts[c].status for c in CORNERS if AXLE_OF[c] == "front"]
        out["front_rule_verdict"] = ("fail" if "fail" in st else
                                     "marginal" if "marginal" in st else "pass")
        out["front_rule_pass"] = out["front_rule_verdict"] == "pass"
    return out


#: glibc ``mallopt`` parameters (malloc.h): M_TRIM_THRESHOLD, M_MMAP_THRESHOLD.
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3
#: Freed heap a worker keeps for the next lap instead of returning it to the OS [bytes].
_WORKER_TRIM_THRESHOLD = 256 * 1024 * 1024
#: Allocations served from the heap rather than by mmap up to this size [bytes] (glibc's
#: largest allowed value on 64-bit; a lap's arrays are a few MB).
_WORKER_MMAP_THRESHOLD = 32 * 1024 * 1024
_tuned_pid = None


def _tune_worker_process():
    """Once per worker process (Dask worker or pool process, never the caller's process): let
    glibc keep a lap's freed arrays in the heap for the next lap.

    A Dask nanny starts its workers with ``MALLOC_TRIM_THRESHOLD_=65536`` (the
    ``distributed.nanny.pre-spawn-environ`` default, so idle workers give memory back). Setting
    it also freezes glibc's mmap threshold at 128 kB, so every array of a lap (a few MB each) is
    mmap-ed, page-faulted in zeroed and unmapped again: measured ~6800 page faults and ~25 ms of
    system time per lap on top of ~150 ms, and slower user code on the cold pages. With these
    two thresholds a worker reuses its heap (~15 faults per lap). Memory only, never the numbers:
    the results are bit-identical. A no-op where glibc's ``mallopt`` is not available.
    """
    global _tuned_pid
    pid = os.getpid()
    if _tuned_pid == pid:
        return
    _tuned_pid = pid
    try:
        import ctypes
        mallopt = ctypes.CDLL(None).mallopt          # glibc; absent on macOS, musl, Windows
    except (OSError, AttributeError):
        return
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    mallopt(_M_TRIM_THRESHOLD, _WORKER_TRIM_THRESHOLD)
    mallopt(_M_MMAP_THRESHOLD, _WORKER_MMAP_THRESHOLD)


def _evaluate_chunk(tasks):
    """Several combinations in one worker call (cuts the per-task overhead)."""
    _tune_worker_process()
    return [_evaluate(*t) for t in tasks]


def _chunk_sizes(total, workers, largest=16):
    """Chunk sizes for ``total`` combinations on ``workers`` workers: at most ``largest`` (one
    task's overhead, ~25 ms of unpickling the damper models and Dask's bookkeeping, spread over
    many laps), shrinking towards the end ("guided": each chunk at most the remaining laps /
    (2 * workers)), so the workers finish within about one lap of each other instead of one
    idling while the other runs a last chunk of 16 laps."""
    sizes = []
    left = total
    while left > 0:
        size = max(1, min(largest, left // (2 * workers)))
        sizes.append(size)
        left -= size
    return sizes


def _check_inputs(setups, tracks, roads, metrics):
    if isinstance(setups, Setup):
        setups = [setups]
    if isinstance(setups, dict):
        named = list(setups.items())
    else:
        try:
            named = [(f"setup {i + 1}", s) for i, s in enumerate(setups)]
        except TypeError:
            raise DampvizError(f"setups must be a sequence (or dict name -> Setup) of dampviz "
                               f"Setups, got {type(setups).__name__}") from None
    if not named:
        raise DampvizError("setups is empty: a study needs at least one Setup")
    for name, s in named:
        if not isinstance(s, Setup) or s.mode != "clicks":
            raise DampvizError(f"setups[{name!r}] must be a clicks-mode dampviz Setup, got "
                               f"{type(s).__name__}" + (" in direct mode" if isinstance(s, Setup)
                                                        else ""))
    tracks = [default_track()] if tracks is None else (
        [tracks] if isinstance(tracks, Track) else list(tracks))
    if not tracks:
        raise DampvizError("tracks is empty: pass None for the default track")
    for t in tracks:
        if not isinstance(t, Track):
            raise DampvizError(f"tracks must hold dampviz Tracks, got {type(t).__name__}")
    roads = [StudyRoad()] if roads is None else (
        [roads] if isinstance(roads, StudyRoad) else list(roads))
    if not roads:
        raise DampvizError("roads is empty: pass None for the track's own road")
    roads = [r if isinstance(r, StudyRoad) else _road_from_dict(r, f"roads[{i}]")
             for i, r in enumerate(roads)]
    metrics = DEFAULT_METRICS if metrics is None else (
        (metrics,) if isinstance(metrics, str) else tuple(metrics))
    unknown = [m for m in metrics if m not in METRICS]
    if unknown or not metrics:
        raise DampvizError(f"unknown metric(s) {unknown}; known: {list(METRICS)}")
    return named, tracks, roads, metrics


def _road_from_dict(d, where):
    if not isinstance(d, dict):
        raise DampvizError(f"{where} must be a StudyRoad or an object with name, seed, "
                           f"road_scale, kerbs; got {type(d).__name__}")
    unknown = sorted(set(d) - {"name", "seed", "road_scale", "kerbs"})
    if unknown:
        raise DampvizError(f"{where} has unknown field(s) {unknown}; known: name, seed, "
                           f"road_scale, kerbs")
    return StudyRoad(**d)


#: Dask settings of :func:`local_cluster`: monitoring only (never what a task computes). Dask's
#: defaults (a statistical profiler sampling every worker every 10 ms, event-loop ticks every
#: 20 ms, system and memory monitors at 500 ms / 100 ms) cost an idle 2-worker LocalCluster
#: ~17 % of one core (client + scheduler + nannies ~7 %, each worker ~5 %), measured on the
#: 2-core machine; with these ~3.5 %, which the laps get instead.
LOCAL_CLUSTER_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "200ms",
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.worker.memory.monitor-interval": "1s",
}


def local_cluster(n_workers=None, **kwargs):
    """A Dask ``LocalCluster`` for :func:`study` on this machine: ``n_workers`` single-threaded
    worker processes (default the CPU count; the lap is single-threaded numba), no dashboard,
    and :data:`LOCAL_CLUSTER_CONFIG` (less monitoring). ``kwargs`` go to ``LocalCluster``.

    Use it as ``with local_cluster(2) as cluster, Client(cluster) as client:
    study(..., client=client)``; start it once for many studies (start-up takes seconds).
    """
    try:
        import dask
        from dask.distributed import LocalCluster
    except ImportError:  # pragma: no cover - dask is a pinned requirement
        raise DampvizError("a Dask cluster needs dask[distributed] (pip install -r "
                           "requirements.txt)") from None
    if n_workers is not None and (isinstance(n_workers, bool) or not isinstance(n_workers, int)
                                  or n_workers < 1):
        raise DampvizError(f"n_workers must be an integer >= 1, got {n_workers!r}")
    opts = {"n_workers": n_workers or os.cpu_count() or 1, "threads_per_worker": 1,
            "processes": True, "dashboard_address": None}
    opts.update(kwargs)
    with dask.config.set(LOCAL_CLUSTER_CONFIG):    # the nannies pass it on to their workers
        return LocalCluster(**opts)


def _client_of(client):
    """None, "serial", a dask Client or a scheduler address -> (kind, client, owned)."""
    if client is None or client == "serial":
        return ("pool" if client is None else "serial"), None, False
    try:
        from dask.distributed import Client
    except ImportError:  # pragma: no cover - dask is a pinned requirement
        raise DampvizError("a Dask client or scheduler address needs dask[distributed] "
                           "(pip install -r requirements.txt)") from None
    if isinstance(client, str):
        try:
            return "dask", Client(client, timeout="20s"), True
        except OSError as exc:
            raise DampvizError(f"cannot reach the Dask scheduler at {client!r}: {exc}") from None
    if isinstance(client, Client):
        return "dask", client, False
    raise DampvizError(f"client must be None (local process pool), 'serial', a "
                       f"dask.distributed.Client or a scheduler address 'tcp://host:8786', got "
                       f"{type(client).__name__}")


def study(setups, tracks=None, roads=None, metrics=None, client=None, *, n_workers=None,
          chunk_size=None, progress=None, seeds=None) -> pd.DataFrame:
    """Simulate every setup x track x road and collect the metrics in one DataFrame.

    Parameters
    ----------
    setups : sequence of Setup, or dict name -> Setup
        Clicks-mode setups (named "setup 1", ... from a sequence).
    tracks : sequence of Track, optional
        Default: the shipped circuit (:func:`dampviz.default_track`).
    roads : sequence of StudyRoad (or dicts of its fields), optional
        Default: the track's own road (seed 0, scale 1, kerbs).
    metrics : sequence of str, optional
        Groups of :data:`METRICS` (default all): ``lap_time`` (lap_time_s [s]: the grip-aware
        lap time, ``dv.grip_lap``), ``histogram`` (per corner LS/HS bump/rebound shares [% of
        the lap] and skewness [-], section 6.3, at the damper), ``front_rule`` (both front
        corners pass the 20 % rule), ``damper_velocity`` (RMS damper velocity AT THE DAMPER
        [m/s]), ``tyre_load`` (RMS of the tyre load about its quasi-static load [% of the
        static corner load] and the minimum tyre load [N]). All from the same lap.
    client : None, "serial", dask.distributed.Client or str
        None: a local process pool (``n_workers`` processes, default the CPU count); "serial":
        this process; a Client or a scheduler address ("tcp://host:8786"): that Dask cluster.
    n_workers : int, optional
        Local pool size.
    chunk_size : int, optional
        Combinations per task (default: at most 16, shrinking towards the end of the study so
        the workers finish together; see :func:`_chunk_sizes`). Never changes the results.
    progress : callable, optional
        ``progress(done, total)`` after each finished task.
    seeds : int or sequence of int, optional
        Road seeds (a number n: 0 ... n-1). None (default): each road's own seed, one lap per
        combination. Given: each combination runs on every seed (the road's seed is not
        used) and each metric column holds the mean over the seeds, followed by
        ``<column>_pm``, the half-width of its 95 % band; ``front_rule_pass`` is then True
        only where both front corners' band verdicts pass, and ``front_rule_verdict`` says
        "pass", "marginal" (a band straddles a limit) or "fail".

    Returns
    -------
    pandas.DataFrame
        One row per combination in input order (setup, then track, then road): ``setup``,
        ``track``, ``road``, ``<corner>_<adjuster>`` clicks, then the metric columns. No time or
        host columns: the same study gives an identical frame wherever it ran.
    """
    named, tracks, roads, metrics = _check_inputs(setups, tracks, roads, metrics)
    seeds = None if seeds is None else check_seeds(seeds)
    if n_workers is not None and (isinstance(n_workers, bool) or not isinstance(n_workers, int)
                                  or n_workers < 1):
        raise DampvizError(f"n_workers must be an integer >= 1, got {n_workers!r}")
    if progress is not None and not callable(progress):
        raise DampvizError("progress must be callable or None")
    combos = [(name, s, t, r) for (name, s) in named for t in tracks for r in roads]
    tasks = [(s, t, r, metrics, seeds) for _, s, t, r in combos]
    kind, dask_client, owned = _client_of(client)
    total = len(tasks)
    try:
        if kind == "serial":
            results = []
            for task in tasks:
                results.append(_evaluate(*task))
                if progress is not None:
                    progress(len(results), total)
        else:
            if kind == "pool":
                workers = n_workers or os.cpu_count() or 1
            else:
                workers = max(len(dask_client.scheduler_info().get("workers", {})), 1)
            if chunk_size is None:
                sizes = _chunk_sizes(total, workers)
            elif isinstance(chunk_size, bool) or not isinstance(chunk_size, int) \
                    or chunk_size < 1:
                raise DampvizError(f"chunk_size must be an integer >= 1, got {chunk_size!r}")
            else:
                sizes = [chunk_size] * math.ceil(total / chunk_size)
            # consecutive combinations (one setup's tracks and roads, then the next setup's), so
            # a worker's lap caches stay warm
            starts = list(itertools.accumulate([0] + sizes[:-1]))
            chunks = [tasks[i:i + n] for i, n in zip(starts, sizes)]
            results = [None] * len(chunks)
            done = 0
            if kind == "pool":
                with concurrent.futures.ProcessPoolExecutor(
                        max_workers=workers, initializer=_tune_worker_process) as ex:
                    futs = {ex.submit(_evaluate_chunk, c): i for i, c in enumerate(chunks)}
                    for f in concurrent.futures.as_completed(futs):
                        results[futs[f]] = f.result()
                        done += len(chunks[futs[f]])
                        if progress is not None:
                            progress(done, total)
            else:
                from dask.distributed import as_completed
                futs = dask_client.map(_evaluate_chunk, chunks, pure=False)
                index = {f.key: i for i, f in enumerate(futs)}
                for f in as_completed(futs):
                    i = index[f.key]
                    results[i] = f.result()
                    done += len(chunks[i])
                    if progress is not None:
                        progress(done, total)
            results = [row for chunk in results for row in chunk]
    finally:
        if owned:
            dask_client.close()
    return _frame(combos, results, metrics, banded=seeds is not None)


def _frame(combos, results, metrics, banded=False):
    rows = []
    for (name, s, t, r), res in zip(combos, results):
        row = {"setup": name, "track": t.name, "road": r.name}
        for c in CORNERS:
            clicks = s.corner(c).clicks
            for a in ADJUSTERS:
                row[f"{c}_{a}"] = int(clicks[a])
        row.update(res)
        rows.append(row)
    cols = (["setup", "track", "road"] + [f"{c}_{a}" for c in CORNERS for a in ADJUSTERS]
            + _metric_columns(metrics, banded))
    df = pd.DataFrame(rows, columns=cols)
    for c in cols[3:3 + 16]:
        df[c] = df[c].astype("int64")
    if "front_rule_pass" in df:
        df["front_rule_pass"] = df["front_rule_pass"].astype(bool)
    return df


# ------------------------------------------------------------------------------------------
# study files and the command line
# ------------------------------------------------------------------------------------------
def _resolve(path_text, base, folder, where):
    if not isinstance(path_text, str) or not path_text:
        raise DampvizError(f"{where} must be a file name, got {path_text!r}")
    for cand in (base / path_text, _DATA / folder / path_text, Path(path_text)):
        if cand.is_file():
            return cand
    raise DampvizError(f"{where}: file {path_text!r} not found (looked next to the study file "
                       f"and in data/{folder})")


def _clicks_of(entry, where):
    out = {}
    for key in ("front", "rear"):
        if key in entry:
            if not isinstance(entry[key], dict):
                raise DampvizError(f"{where}.{key} must be an object adjuster -> click")
            out[key] = dict(entry[key])
    if "corners" in entry:
        if not isinstance(entry["corners"], dict):
            raise DampvizError(f"{where}.corners must be an object corner -> {{adjuster: click}}")
        out["corners"] = {c: dict(v) for c, v in entry["corners"].items()}
    return out


def _combinations_asked(data) -> int:
    """How many laps a parsed study file asks for (setups + grid) x tracks x roads, counted
    from the lists' lengths, before anything is built."""
    def n(v):
        return len(v) if isinstance(v, list) and v else 1
    grid = data.get("grid")
    n_grid = math.prod(n(v) for v in grid.values()) if isinstance(grid, dict) and grid else 0
    entries = data.get("setups", [] if grid else [{}])
    n_setups = (len(entries) if isinstance(entries, list) else 1) + n_grid
    return n_setups * n(data.get("tracks")) * n(data.get("roads"))


def read_study_file(path, max_combinations=MAX_STUDY_COMBINATIONS):
    """Parse a study file (module docstring) -> dict with ``setups`` (name -> Setup),
    ``tracks``, ``roads``, ``metrics`` ready for :func:`study`.

    The file is UTF-8 (a byte-order mark is ignored) or UTF-16/32, at most
    :data:`dampviz.limits.MAX_STUDY_FILE_BYTES`; a study that asks for more than
    ``max_combinations`` laps (setups x tracks x roads) is refused before any setup is built."""
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > MAX_STUDY_FILE_BYTES:
            raise DampvizError(f"{path}: {size} bytes is too large for a study file (at most "
                               f"{MAX_STUDY_FILE_BYTES // (1024 * 1024)} MB)")
        raw = path.read_bytes()
    except OSError as exc:
        raise DampvizError(f"{path}: cannot read the study file: {exc.strerror or exc}") \
            from None
    data = load_json(decode_text(raw, str(path)), str(path), max_depth=MAX_STUDY_JSON_DEPTH,
                     what="study file")
    src = str(path)
    if not isinstance(data, dict):
        raise DampvizError(f"{src}: a study file is a JSON object")
    asked = _combinations_asked(data)
    if asked > max_combinations:
        raise DampvizError(f"{src}: the study asks for {asked:,} laps (setups x tracks x roads); "
                           f"at most {max_combinations:,} are run (make the grid smaller or "
                           f"split the study)")
    if data.get("dampviz_study") != STUDY_VERSION:
        raise DampvizError(f"{src}: field 'dampviz_study' must be {STUDY_VERSION}, got "
                           f"{data.get('dampviz_study')!r}")
    known = {"dampviz_study", "vehicle", "front_model", "rear_model", "setups", "grid",
             "tracks", "roads", "metrics", "notes"}
    unknown = sorted(set(data) - known)
    if unknown:
        raise DampvizError(f"{src}: unknown field(s) {unknown}; known: {sorted(known)}")
    base = path.resolve().parent
    car = (Vehicle.from_json(_resolve(data["vehicle"], base, "vehicles", f"{src}: vehicle"))
           if "vehicle" in data else Vehicle.v8_supercar())
    models = {}
    for axle in ("front", "rear"):
        key = f"{axle}_model"
        name = data.get(key, f"example_{axle}.csv")
        models[axle] = DamperModel.from_csv(_resolve(name, base, "dampers", f"{src}: {key}"))
    setups = {}

    def add(name, clicks, where):
        if name in setups:
            raise DampvizError(f"{where}: setup name {name!r} appears twice")
        try:
            setups[name] = Setup.from_clicks(car, models["front"], models["rear"], **clicks)
        except DampvizError as exc:
            raise DampvizError(f"{where}: {exc}") from None

    entries = data.get("setups", [] if "grid" in data else [{"name": "default"}])
    if not isinstance(entries, list):
        raise DampvizError(f"{src}: field 'setups' must be a list")
    for i, entry in enumerate(entries):
        where = f"{src}: setups[{i}]"
        if not isinstance(entry, dict):
            raise DampvizError(f"{where} must be an object with name and clicks")
        bad = sorted(set(entry) - {"name", "front", "rear", "corners"})
        if bad:
            raise DampvizError(f"{where} has unknown field(s) {bad}; known: name, front, rear, "
                               f"corners")
        add(str(entry.get("name", f"setup {i + 1}")), _clicks_of(entry, where), where)
    if "grid" in data:
        grid = data["grid"]
        if not isinstance(grid, dict) or not grid:
            raise DampvizError(f"{src}: field 'grid' must be an object 'axle.adjuster' -> list "
                               f"of clicks")
        keys = []
        for key, values in grid.items():
            axle, _, adj = key.partition(".")
            if axle not in ("front", "rear") or adj not in ADJUSTERS:
                raise DampvizError(f"{src}: grid key {key!r} must be 'front.<adjuster>' or "
                                   f"'rear.<adjuster>' with an adjuster of {list(ADJUSTERS)}")
            if not isinstance(values, list) or not values:
                raise DampvizError(f"{src}: grid[{key!r}] must be a non-empty list of clicks")
            keys.append((axle, adj, values))
        for n, combo in enumerate(itertools.product(*[v for _, _, v in keys]), start=1):
            clicks = {"front": {}, "rear": {}}
            for (axle, adj, _), k in zip(keys, combo):
                clicks[axle][adj] = k
            add(f"grid {n}", clicks, f"{src}: grid combination {n}")
    tracks = None
    if "tracks" in data:
        if not isinstance(data["tracks"], list) or not data["tracks"]:
            raise DampvizError(f"{src}: field 'tracks' must be a non-empty list of track files")
        tracks = [Track.from_file(_resolve(t, base, "tracks", f"{src}: tracks[{i}]"))
                  for i, t in enumerate(data["tracks"])]
    roads = None
    if "roads" in data:
        if not isinstance(data["roads"], list) or not data["roads"]:
            raise DampvizError(f"{src}: field 'roads' must be a non-empty list")
        roads = []
        for i, r in enumerate(data["roads"]):
            try:
                roads.append(_road_from_dict(r, f"{src}: roads[{i}]"))
            except DampvizError as exc:
                msg = str(exc)
                raise DampvizError(msg if msg.startswith(src) else f"{src}: roads[{i}]: {msg}") \
                    from None
    metrics = data.get("metrics")
    if metrics is not None and (not isinstance(metrics, list) or any(
            m not in METRICS for m in metrics) or not metrics):
        raise DampvizError(f"{src}: field 'metrics' must be a non-empty list of {list(METRICS)},"
                           f" got {metrics!r}")
    return {"setups": setups, "tracks": tracks, "roads": roads, "metrics": metrics}


def study_from_file(path, client=None, **kwargs) -> pd.DataFrame:
    """:func:`study` of a study file (:func:`read_study_file`)."""
    return study(**read_study_file(path), client=client, **kwargs)


class _CallableModule(types.ModuleType):
    """``import dampviz.study`` binds the package attribute ``dampviz.study`` to this module
    (the import system does that after the module runs), hiding the function of the same
    name; calling the module calls :func:`study`, so ``dv.study(...)`` works either way."""

    def __call__(self, *args, **kwargs):
        return study(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule


if __name__ == "__main__":  # pragma: no cover - exercised through subprocess in the tests
    # ``python -m dampviz.study STUDY.json ...`` is the command line of dampviz.study_cli (which
    # imports this module as dampviz.study, so that worker processes find its functions by that
    # name, not __main__); imported by name so that this module never imports its own CLI
    import importlib
    sys.exit(importlib.import_module("dampviz.study_cli").main())
