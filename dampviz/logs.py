"""Damper logs: the DamperLog container, readers for B.5 / MoTeC i2 CSV / generic CSV, and writers.

Every reader returns one :class:`DamperLog`: time in s and the four damper positions **at the
damper** in m, **bump (compression) positive**. Other channels are kept in ``log.channels`` under
SI names (``speed_m_s``, ``a_lat_g``, ``a_long_g``, ``distance_m``, ``vel_FL_m_s`` ... at the
damper, ``tyre_load_FL_n`` ...); unrecognised channels keep their (de-duplicated) file names and
their file units (listed in ``log.meta["channel_units"]``).

Formats
-------
``"b5"``
    The simulator export read by the thesis' Appendix B.5 script: whitespace-separated numbers,
    time [s] in column 2 and the FL, FR, RL, RR damper positions [mm] in columns 7-10 (1-based).
    Lines starting with ``%`` or ``#`` are comments (MATLAB's ``load`` skips ``%`` lines). The
    thesis script reads FL from column 2 (a bug, see NOTES.md); dampviz reads column 7.
``"motec"``
    A MoTeC i2 "CSV File" export: quoted metadata block ("Format","MoTeC CSV File", "Venue",
    "Sample Rate", "Beacon Markers", ... with further key/value pairs in later columns), blank
    lines, the channel-name row (names may repeat, e.g. two "Time" channels, one in min), the
    units row, blank lines, and the data with every cell quoted. Units come from the units row.
    The beacon markers give the laps.
``"csv"``
    Any delimited file (``,`` ``;`` or tab) with a header row and optionally a units row. Columns
    are found by their names, or given with ``columns="time=t, FL=pot1, FR=pot2, RL=pot3, RR=pot4"``
    (or a dict); the position unit comes from the units row, from a ``[mm]``/``(mm)`` suffix of the
    name, or from ``position_unit``; ``flip={"FL"}`` inverts sensors mounted the other way round.
    A lap-number column ("Lap", "Lap Number") gives the laps.

Real logs
---------
* Non-uniform sampling and time offsets are kept as logged (``time_s`` is not shifted to 0).
* Rows with no time are dropped (with a warning); NaN positions are kept as NaN: they are gaps
  that the velocity and histogram code skip, never interpolate across.
* A time that does not strictly increase raises, naming the file line.
* A constant or stuck channel and a position quantisation that is coarser than the histogram bin
  (resolution / sample interval > bin, e.g. 0.01 mm at 1 kHz = 10 mm/s > 4 mm/s) give a
  :class:`LogWarning` (also stored in ``log.warnings``).
* Bad files raise :class:`~dampviz.errors.DampvizError` (a ValueError) naming the file, line and
  column. Files over ``max_bytes`` (default 200 MB) are refused before they are read.
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import io
import json
import math
import os
import re
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .clicks import escape_text_cell, unescape_text_cell
from .errors import DampvizError

__all__ = ["DamperLog", "LogWarning", "read_log", "read_log_bytes", "read_log_text",
           "write_log_b5", "write_log_motec_csv", "CORNERS", "MAX_BYTES_DEFAULT",
           "channel_corner_kind", "LogMapping", "LogInspection", "inspect_log",
           "log_header_key", "canonical_unit", "MAPPING_ROLES", "REQUIRED_ROLES", "ROLE_UNITS",
           "CORNER_KINDS", "SURE", "display_name"]

from .damper import CORNERS  # noqa: E402 (defined once, in damper.py)
MAX_BYTES_DEFAULT = 200_000_000          # [bytes] library default size limit
MAX_COLUMNS = 512                        # most columns a log may have (bounded work)
_QUANT_BIN_DEFAULT = 0.004               # [m/s] the B.5 histogram bin
_FORMATS = ("auto", "b5", "motec", "csv")


class LogWarning(UserWarning):
    """A log that reads but deserves a look (stuck channel, quantisation, dropped rows)."""


def _what(x):
    """Plain words for a wrong value's type (no Python class names in messages)."""
    if x is None:
        return "nothing"
    if isinstance(x, bool):
        return "true/false"
    if isinstance(x, (int, float, np.number)):
        return "a number"
    if isinstance(x, str):
        return "text"
    if isinstance(x, (list, tuple)):
        return "a list"
    if isinstance(x, Mapping):
        return "an object"
    return "a value of another kind"


# ------------------------------------------------------------------------------------------
# DamperLog
# ------------------------------------------------------------------------------------------
_INTERVAL_COLUMNS = ("name", "t_start_s", "t_end_s")


def _check_intervals(df, what):
    if df is None:
        return None
    if not isinstance(df, pd.DataFrame):
        raise DampvizError(f"DamperLog.{what} must be a DataFrame with columns name, t_start_s, "
                           f"t_end_s, got {_what(df)}")
    missing = [c for c in _INTERVAL_COLUMNS if c not in df.columns]
    if missing:
        raise DampvizError(f"DamperLog.{what} lacks column(s) {missing}; it needs "
                           f"name, t_start_s, t_end_s")
    out = df.reset_index(drop=True).copy()
    out["t_start_s"] = out["t_start_s"].astype(float)
    out["t_end_s"] = out["t_end_s"].astype(float)
    bad = np.flatnonzero(~(out["t_end_s"].to_numpy() > out["t_start_s"].to_numpy()))
    if bad.size:
        i = int(bad[0])
        raise DampvizError(f"DamperLog.{what} row {i} ({out['name'].iloc[i]!r}): t_end_s must be "
                           f"> t_start_s, got {out['t_start_s'].iloc[i]} .. "
                           f"{out['t_end_s'].iloc[i]}")
    return out


@dataclass(frozen=True, eq=False)
class DamperLog:
    """A damper log: time and the four damper positions, plus other channels.

    Parameters
    ----------
    time_s : array_like, shape (N,)
        Sample times [s], finite and strictly increasing (any offset; not shifted to 0).
    position_m : DataFrame or mapping
        Columns FL, FR, RL, RR: damper position **at the damper**, bump positive [m], length N.
        NaN marks a dropout (skipped by the analysis, never interpolated).
    channels : DataFrame, optional
        Other channels aligned with ``time_s`` (``speed_m_s``, ``a_lat_g``, ``a_long_g``,
        ``distance_m``, ``vel_FL_m_s`` (at the damper, bump +), ``tyre_load_FL_n`` ...).
    laps, segments : DataFrame, optional
        Columns ``name``, ``t_start_s``, ``t_end_s`` [s] (extra columns, e.g. a segment
        ``kind`` "corner"/"straight", are kept).
    meta : dict, optional
        File metadata (venue, sample rate, format, units, column mapping ...).
    warnings : tuple of str
        Warnings raised while reading.
    source : str
        File name or label ("simulated lap ...").
    lap_time_s : float, optional
        Lap time of a single-lap (simulated) log [s].
    """

    time_s: np.ndarray
    position_m: pd.DataFrame
    channels: pd.DataFrame | None = None
    laps: pd.DataFrame | None = None
    segments: pd.DataFrame | None = None
    meta: dict | None = None
    warnings: tuple = ()
    source: str = ""
    lap_time_s: float | None = None

    def __post_init__(self):
        t = np.asarray(self.time_s, dtype=float).reshape(-1)
        if t.size < 2:
            raise DampvizError(f"DamperLog {self.source!r}: time_s needs >= 2 samples, got "
                               f"{t.size}")
        if not np.all(np.isfinite(t)):
            i = int(np.flatnonzero(~np.isfinite(t))[0])
            raise DampvizError(f"DamperLog {self.source!r}: time_s must be finite, sample {i} "
                               f"is {t[i]}")
        dt = np.diff(t)
        if not np.all(dt > 0):
            i = int(np.flatnonzero(~(dt > 0))[0])
            raise DampvizError(f"DamperLog {self.source!r}: time_s must strictly increase; "
                               f"sample {i + 1} is {float(t[i + 1])!r} s after {float(t[i])!r} s")
        pos = self.position_m
        if not isinstance(pos, pd.DataFrame):
            pos = pd.DataFrame(pos)
        missing = [c for c in CORNERS if c not in pos.columns]
        if missing:
            raise DampvizError(f"DamperLog {self.source!r}: position_m lacks corner column(s) "
                               f"{missing}; it needs FL, FR, RL, RR")
        try:
            pos = pos[list(CORNERS)].astype(float).reset_index(drop=True)
        except (TypeError, ValueError) as exc:
            raise DampvizError(f"DamperLog {self.source!r}: position_m must hold numbers [m] "
                               f"({exc})") from None
        if np.isinf(pos.to_numpy()).any():
            i, j = map(int, np.argwhere(np.isinf(pos.to_numpy()))[0])
            raise DampvizError(f"DamperLog {self.source!r}: position_m[{CORNERS[j]!r}] sample "
                               f"{i} is infinite (NaN marks a gap; inf is not a position)")
        if len(pos) != t.size:
            raise DampvizError(f"DamperLog {self.source!r}: position_m has {len(pos)} rows, "
                               f"time_s has {t.size}")
        ch = self.channels
        if ch is not None:
            if not isinstance(ch, pd.DataFrame):
                ch = pd.DataFrame(ch)
            ch = ch.reset_index(drop=True)
            if len(ch) != t.size:
                raise DampvizError(f"DamperLog {self.source!r}: channels has {len(ch)} rows, "
                                   f"time_s has {t.size}")
        t.setflags(write=False)
        object.__setattr__(self, "time_s", t)
        object.__setattr__(self, "position_m", pos)
        object.__setattr__(self, "channels", ch)
        object.__setattr__(self, "laps", _check_intervals(self.laps, "laps"))
        object.__setattr__(self, "segments", _check_intervals(self.segments, "segments"))
        object.__setattr__(self, "meta", dict(self.meta or {}))
        object.__setattr__(self, "warnings", tuple(str(w) for w in self.warnings))
        object.__setattr__(self, "source", str(self.source))
        if self.lap_time_s is not None:
            object.__setattr__(self, "lap_time_s", float(self.lap_time_s))

    # --- convenience -------------------------------------------------------------------------
    @property
    def n_samples(self) -> int:
        """Number of samples."""
        return int(self.time_s.size)

    @property
    def duration_s(self) -> float:
        """Last minus first sample time [s]."""
        return float(self.time_s[-1] - self.time_s[0])

    @property
    def dt_median_s(self) -> float:
        """Median sample interval [s]."""
        return float(np.median(np.diff(self.time_s)))

    def channel(self, name):
        """The channel ``name`` as a float ndarray, or None when the log does not have it."""
        if self.channels is None or name not in self.channels.columns:
            return None
        return self.channels[name].to_numpy(dtype=float)

    def replace(self, **changes) -> "DamperLog":
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def windows(self, lap=None, segment=None, t_range_s=None, min_speed_m_s=None,
                exclude_s=None):
        """Time windows [(t0, t1), ...] [s] selected by lap, segment, range, speed, exclusions.

        Parameters
        ----------
        lap : str, int or list, optional
            Lap name(s) from ``log.laps`` or 0-based row index(es).
        segment : str or list, optional
            Segment name(s), or a value of the segments' ``kind`` column ("corner", "straight").
        t_range_s : (float, float), optional
            Explicit window [s].
        min_speed_m_s : float, optional
            Keep only the time where the vehicle speed (channel ``speed_m_s``) is at least this
            [m/s]: each sample's span (midpoint to midpoint) is kept or dropped by its speed;
            a sample without a speed value (NaN) is kept.
        exclude_s : sequence of (float, float), optional
            Time ranges to leave out [s] (e.g. a :func:`dampviz.trim.propose_trim` proposal).

        Returns
        -------
        list of (float, float)
            The intersection of the given selections (each a union of windows) minus the
            exclusions; the whole log when nothing is selected.
        """
        sel = [(float(self.time_s[0]), float(self.time_s[-1]))]
        if lap is not None:
            sel = _intersect(sel, _pick(self.laps, lap, "laps", self.source))
        if segment is not None:
            sel = _intersect(sel, _pick(self.segments, segment, "segments", self.source))
        if t_range_s is not None:
            a, b = (float(x) for x in t_range_s)
            if not b > a:
                raise DampvizError(f"t_range_s must be (start, end) with end > start, got "
                                   f"{t_range_s}")
            sel = _intersect(sel, [(a, b)])
        if min_speed_m_s is not None:
            sel = _intersect(sel, _speed_windows(self, float(min_speed_m_s)))
        if exclude_s is not None:
            sel = _subtract(sel, _as_ranges(exclude_s, "exclude_s"))
        return sel

    @property
    def span_s(self):
        """(first, last) sample time [s]."""
        return float(self.time_s[0]), float(self.time_s[-1])

    def select(self, lap=None, segment=None, t_range_s=None) -> "DamperLog":
        """The samples inside one contiguous selection (laps/segments clipped) as a new log."""
        win = self.windows(lap=lap, segment=segment, t_range_s=t_range_s)
        if not win:
            raise DampvizError(f"log {self.source!r}: the selection is empty")
        a, b = win[0][0], win[-1][1]
        m = (self.time_s >= a) & (self.time_s <= b)
        if m.sum() < 2:
            raise DampvizError(f"log {self.source!r}: fewer than 2 samples in {a}..{b} s")

        def clip(df):
            if df is None:
                return None
            d = df.copy()
            d["t_start_s"] = d["t_start_s"].clip(lower=a)
            d["t_end_s"] = d["t_end_s"].clip(upper=b)
            return d[d["t_end_s"] > d["t_start_s"]].reset_index(drop=True)

        ch = None if self.channels is None else self.channels[m]
        return dataclasses.replace(self, time_s=self.time_s[m], position_m=self.position_m[m],
                                   channels=ch, laps=clip(self.laps),
                                   segments=clip(self.segments))


def _pick(df, what, kind, source):
    if df is None or len(df) == 0:
        raise DampvizError(f"log {source!r} has no {kind}; cannot select {what!r}")
    items = what if isinstance(what, (list, tuple)) else [what]
    rows = []
    for it in items:
        if isinstance(it, (int, np.integer)) and not isinstance(it, bool):
            if not -len(df) <= it < len(df):
                raise DampvizError(f"log {source!r}: {kind} index {it} out of range "
                                   f"0..{len(df) - 1}")
            rows.append(df.iloc[int(it)])
            continue
        hit = df[df["name"].astype(str) == str(it)]
        if len(hit) == 0 and "kind" in df.columns:
            hit = df[df["kind"].astype(str) == str(it)]
        if len(hit) == 0:
            raise DampvizError(f"log {source!r}: no {kind[:-1]} named {it!r}; have "
                               f"{list(df['name'].astype(str))}")
        rows.extend(r for _, r in hit.iterrows())
    win = sorted((float(r["t_start_s"]), float(r["t_end_s"])) for r in rows)
    merged = []
    for a, b in win:
        if merged and a <= merged[-1][1]:
            merged[-1] = (merged[-1][0], max(merged[-1][1], b))
        else:
            merged.append((a, b))
    return merged


def _as_ranges(ranges, what):
    """[(a, b), ...] with b > a from pairs, checked."""
    out = []
    try:
        items = [tuple(r) for r in ranges]
    except TypeError:
        raise DampvizError(f"{what} must be a list of (start, end) pairs [s], got "
                           f"{_what(ranges)}") from None
    for r in items:
        if len(r) != 2:
            raise DampvizError(f"{what} must hold (start, end) pairs [s], got {r!r}")
        a, b = float(r[0]), float(r[1])
        if not (math.isfinite(a) and math.isfinite(b) and b > a):
            raise DampvizError(f"{what}: range ({a}, {b}) needs finite start < end [s]")
        out.append((a, b))
    return sorted(out)


def _subtract(sel, remove):
    """The windows ``sel`` with the ranges ``remove`` taken out."""
    out = []
    for a, b in sel:
        pieces = [(a, b)]
        for ra, rb in remove:
            nxt = []
            for pa, pb in pieces:
                if rb <= pa or ra >= pb:
                    nxt.append((pa, pb))
                    continue
                if ra > pa:
                    nxt.append((pa, ra))
                if rb < pb:
                    nxt.append((rb, pb))
            pieces = nxt
        out.extend(pieces)
    return sorted(out)


def _mask_windows(t, keep):
    """Windows covering the samples where ``keep`` is True, each sample's span running from
    the midpoint to its previous sample to the midpoint to its next (the log's ends at the
    ends)."""
    if not keep.any():
        return []
    mid = np.concatenate([[t[0]], 0.5 * (t[1:] + t[:-1]), [t[-1]]])
    k = keep.astype(np.int8)
    edges = np.diff(np.concatenate([[0], k, [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return [(float(mid[s]), float(mid[e])) for s, e in zip(starts, ends) if mid[e] > mid[s]]


def _speed_windows(log, min_speed_m_s):
    v = log.channel("speed_m_s")
    if v is None:
        have = [] if log.channels is None else list(log.channels.columns)
        raise DampvizError(f"log {log.source!r} has no vehicle speed channel (speed_m_s), so "
                           f"it cannot be trimmed by speed; map one (role 'speed'); it has "
                           f"{have}")
    if not (math.isfinite(min_speed_m_s) and min_speed_m_s >= 0):
        raise DampvizError(f"min_speed_m_s must be >= 0 m/s, got {min_speed_m_s}")
    return _mask_windows(log.time_s, ~(v < min_speed_m_s))


def _intersect(w1, w2):
    out = []
    for a1, b1 in w1:
        for a2, b2 in w2:
            a, b = max(a1, a2), min(b1, b2)
            if b > a:
                out.append((a, b))
    return sorted(out)


# ------------------------------------------------------------------------------------------
# channel names and units
# ------------------------------------------------------------------------------------------
_LENGTH_M = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "in": 0.0254, "inch": 0.0254, "inches": 0.0254,
             "um": 1e-6, "µm": 1e-6}
_VEL_M_S = {"m/s": 1.0, "mm/s": 1e-3, "in/s": 0.0254, "cm/s": 1e-2, "ips": 0.0254}
_TIME_S = {"s": 1.0, "sec": 1.0, "secs": 1.0, "second": 1.0, "seconds": 1.0, "ms": 1e-3,
           "min": 60.0, "mins": 60.0, "minute": 60.0, "minutes": 60.0, "h": 3600.0,
           "us": 1e-6, "µs": 1e-6}
_SPEED_M_S = {"m/s": 1.0, "km/h": 1 / 3.6, "kph": 1 / 3.6, "kmh": 1 / 3.6, "mph": 0.44704}
_ACC_G = {"g": 1.0, "G": 1.0, "m/s/s": 1 / 9.80665, "m/s^2": 1 / 9.80665, "m/s2": 1 / 9.80665,
          "m/s²": 1 / 9.80665}
_FORCE_N = {"n": 1.0, "kn": 1e3, "kgf": 9.80665, "lbf": 4.4482216152605}

# a unit written as the name's last "_" part: "travel_fl_mm", "time_ms", "speed_kmh", "accy_g"
_SUFFIX_UNITS = {"mm_s": "mm/s", "mms": "mm/s", "m_s": "m/s", "mps": "m/s", "in_s": "in/s",
                 "ips": "in/s", "km_h": "km/h", "kmh": "km/h", "kph": "km/h", "mph": "mph",
                 "m_s2": "m/s2", "ms2": "m/s2", "mps2": "m/s2", "mm": "mm", "cm": "cm", "m": "m",
                 "in": "in", "s": "s", "sec": "s", "ms": "ms", "min": "min", "g": "g"}
_SUFFIX_RE = re.compile(r"_(" + "|".join(sorted(_SUFFIX_UNITS, key=len, reverse=True)) + r")$",
                        re.IGNORECASE)

_CORNER_WORDS = {
    "FL": [("fl",), ("lf",), ("lhf",), ("front", "left"), ("left", "front"), ("f", "l")],
    "FR": [("fr",), ("rf",), ("rhf",), ("front", "right"), ("right", "front"), ("f", "r")],
    "RL": [("rl",), ("lr",), ("lhr",), ("rear", "left"), ("left", "rear"), ("r", "l")],
    "RR": [("rr",), ("rhr",), ("rear", "right"), ("right", "rear"), ("r", "r")],
}
_CORNER_CODES = ("fl", "fr", "rl", "rr", "lf", "rf", "lr", "lhf", "rhf", "lhr", "rhr")
_DEVICE = {"damper", "dampers", "damp", "susp", "suspension", "sus", "shock", "shocks", "strut",
           "dmp", "spring", "dpr", "shk"}               # not "wheel": "Wheel Speed FL" is no damper
# words that name a damper position sensor on their own ("fl_pot", "travel_fl", "LinPot RR")
_POS_SENSOR = {"travel", "trav", "stroke", "pot", "pots", "linpot", "potentiometer", "lvdt"}
_POS = {"pos", "position", "displacement", "disp", "deflection", "defl", "length"} | _POS_SENSOR
_VEL = {"vel", "velocity", "speed", "spd"}
_LOAD = {"load", "force"}
_TYRE = {"tyre", "tire", "wheel"}
_NOT_DAMPER = {"brake", "brakes", "throttle", "steer", "steering", "pedal", "clutch", "gear",
               "tps", "temp", "pressure", "press"}
_GLUE_WORDS = _DEVICE | _POS | _VEL | _LOAD | _TYRE | {"lin"}


def _suffix_unit(name):
    """The unit written as the name's last ``_`` part ("travel_fl_mm" -> "mm"), or ""."""
    m = _SUFFIX_RE.search(str(name).strip())
    return _SUFFIX_UNITS[m.group(1).lower()] if m else ""


def _split_glued(tok):
    """"damperfl" -> ["damper", "fl"], "flpot" -> ["fl", "pot"] (known word + corner code)."""
    for code in _CORNER_CODES:
        if tok.endswith(code) and tok[:-len(code)] in _GLUE_WORDS:
            return [tok[:-len(code)], code]
        if tok.startswith(code) and tok[len(code):] in _GLUE_WORDS:
            return [code, tok[len(code):]]
    return [tok]


def _tokens(name, strip_unit=True):
    s = re.sub(r"\[.*?\]|\(.*?\)", " ", str(name))           # drop "[mm]" / "(mm)" suffixes
    if strip_unit:
        s = _SUFFIX_RE.sub("", s.strip())                      # drop "_mm" / "_kmh" suffixes
    s = re.sub(r"([a-z])([A-Z])", r"\1 \2", s)               # DamperPosFL -> Damper Pos FL
    s = re.sub(r"([A-Za-z])(FL|FR|RL|RR|LF|RF|LR)$", r"\1 \2", s)
    out = []
    for t in re.split(r"[^0-9a-zA-Zµ]+", s.lower()):
        if t:
            out.extend(_split_glued(t))
    return out


def channel_corner_kind(name, unit=""):
    """Classify a channel name: ``(corner, kind)`` with kind "pos", "vel", "load" or None.

    Case-insensitive; recognises the usual logger conventions: MoTeC "Damper Pos FL",
    "Susp Pos FL"; AiM / Pi / 2D "DamperFL", "SUS_TRAVEL_FL", "Shock Pos LF", "DAMPER_FL";
    student loggers "damper_fl", "fl_pot", "travel_fl", "LinPot RR"; UK "Damper LHF"; the
    velocity forms "DamperVelFR", "Shock Speed RR"; "Tyre Load RR". A sensor word ("pot",
    "travel", "stroke", "lvdt") names a damper position by itself; "pos"/"vel" need a device
    word ("damper", "susp", "shock" ...). A name with only the device ("Damper FL") is a
    position if ``unit`` (or the name's ``[mm]`` / ``_mm`` suffix) is a length (mm, m, in)
    and a velocity if it is a speed (mm/s, m/s, in/s); otherwise its kind is None.
    """
    tok = _tokens(name)
    corner = None
    for c, forms in _CORNER_WORDS.items():
        for f in forms:
            n = len(f)
            if len(f) == 1:
                if f[0] in tok:
                    corner = c
            elif any(tuple(tok[i:i + n]) == f for i in range(len(tok) - n + 1)):
                # single letters only as the last two tokens ("damper pos f l")
                if f[0] in ("f", "r") and tuple(tok[-2:]) != f:
                    continue
                corner = c
            if corner:
                break
        if corner:
            break
    if corner is None:
        return None, None
    words = set(tok)
    if words & _NOT_DAMPER:
        return corner, None
    if words & _LOAD and words & (_TYRE | {"vertical"}):
        return corner, "load"
    if words & _POS_SENSOR and not words & (_VEL | _LOAD | _TYRE):
        return corner, "pos"
    if not words & _DEVICE:
        return corner, None
    if words & _VEL:
        return corner, "vel"
    if words & _POS:
        return corner, "pos"
    u = (unit or _unit_in_name(name)).strip().lower()
    if u in _LENGTH_M:
        return corner, "pos"
    if u in _VEL_M_S:
        return corner, "vel"
    return corner, None


_TIME_NAMES = {"time", "time s", "times", "elapsed time", "session time", "t", "timestamp",
               "log time", "seconds", "sec", "time sec", "elapsed", "time stamp", "timer",
               "sample time", "run time"}
# names of the other channels, glued (spaces, "_" and case dropped): "G Lat" -> "glat"
_OTHER_NAMES = {
    "speed_m_s": ({"groundspeed", "speed", "vehiclespeed", "vehspeed", "vehspd", "vspeed",
                   "gpsspeed", "speedgps", "carspeed", "corrspeed", "velocity", "vcar", "vveh",
                   "speedoverground", "sog", "roadspeed", "truespeed", "gspeed", "spd", "vspd"},
                  _SPEED_M_S, "km/h"),
    "a_lat_g": ({"gforcelat", "lateralg", "latg", "glat", "lataccel", "accellat", "latacc",
                 "acclat", "lateralacceleration", "lateralaccel", "lateralacc", "alat", "alatg",
                 "gforcelateral", "accellateral", "acclateral", "ay", "accy", "accely",
                 "accelerationy", "gy", "accelerometery", "imuaccy", "gsumlat", "glateral",
                 "latgforce", "gforcey"}, _ACC_G, "g"),
    "a_long_g": ({"gforcelong", "longitudinalg", "longg", "glong", "longaccel", "accellong",
                  "longacc", "acclong", "longitudinalacceleration", "longitudinalaccel", "along",
                  "alongg", "gforcelongitudinal", "accellongitudinal", "ax", "accx", "accelx",
                  "accelerationx", "gx", "accelerometerx", "imuaccx", "inlineacc", "glongitudinal",
                  "gforcex"}, _ACC_G, "g"),
    "distance_m": ({"distance", "lapdistance", "dist", "odometer", "lapdist", "tripdistance"},
                   _LENGTH_M | {"km": 1e3}, "m"),
    "lap_number": ({"lap", "lapnumber", "lapno", "lapnum", "lapcount", "laps", "lapnr",
                    "lapcounter", "lapindex", "currentlap", "beacon", "lapbeacon", "beaconlap"},
                   {"": 1.0, "#": 1.0, "lap": 1.0, "laps": 1.0, "count": 1.0}, ""),
}


def _norm(name):
    return " ".join(_tokens(name))


def _glued(name, strip_unit=True):
    return "".join(_tokens(name, strip_unit))


def _other_role(name, unit=""):
    """Which of :data:`_OTHER_NAMES` a column name is (or None). A name that matches only
    once its ``_unit`` suffix is dropped ("lat_g" -> "lat") counts only if that unit fits."""
    full = _glued(name, strip_unit=False)
    bare = _glued(name)
    suf = _suffix_unit(name)
    for key, (aliases, table, _) in _OTHER_NAMES.items():
        if full in aliases:
            return key
        if bare in aliases and bare != full and suf.lower() in {k.lower() for k in table}:
            return key
    return None


def _is_time_name(name):
    n = _norm(name)
    return n in _TIME_NAMES or n.startswith("time ") or _norm_full(name) in _TIME_NAMES


def _norm_full(name):
    return " ".join(_tokens(name, strip_unit=False))


def _unit_in_name(name):
    """Unit from a ``[mm]`` / ``(mm)`` suffix or a ``_mm`` last part of the name, or ""."""
    m = re.search(r"[\[(]\s*([^\])]+?)\s*[\])]\s*$", str(name))
    return m.group(1) if m else _suffix_unit(name)


def _factor(unit, table, what, where):
    u = (unit or "").strip()
    for key in (u, u.lower()):
        if key in table:
            return table[key]
    raise DampvizError(f"{where}: unit {unit!r} of {what} is not one of "
                       f"{sorted(set(table))}")


# ------------------------------------------------------------------------------------------
# channel mapping (the same roles, units, kinds and signs as the dashboard's mapping panel)
# ------------------------------------------------------------------------------------------
MAPPING_ROLES = ("time", "FL", "FR", "RL", "RR", "a_lat", "speed", "lap")
REQUIRED_ROLES = ("time",) + CORNERS
CORNER_KINDS = ("position", "velocity")
ROLE_UNITS = {"time": ("s", "ms", "min"), "position": ("mm", "m", "in"),
              "velocity": ("mm/s", "m/s", "in/s"), "a_lat": ("g", "m/s2"),
              "speed": ("km/h", "m/s", "mph"), "lap": ("",)}
_ROLE_KEY = {"a_lat": "a_lat_g", "speed": "speed_m_s", "lap": "lap_number"}   # -> reader key
_UNIT_TABLE = {"time": _TIME_S, "position": _LENGTH_M, "velocity": _VEL_M_S, "a_lat": _ACC_G,
               "speed": _SPEED_M_S}


def _unit_group(role, kind="position"):
    """The ROLE_UNITS key of a role: "position"/"velocity" for a corner, else the role."""
    return kind if role in CORNERS else role


def canonical_unit(unit, role, kind="position"):
    """The unit as one of :data:`ROLE_UNITS` for ``role`` ("MM" -> "mm", "m/s^2" -> "m/s2",
    "kph" -> "km/h", "G" -> "g"), or None when it is not one of them or is not a unit of it."""
    group = _unit_group(role, kind)
    table = _UNIT_TABLE.get(group)
    if table is None or unit is None:
        return None
    u = str(unit).strip()
    for key in (u, u.lower()):
        if key in table:
            f = table[key]
            hit = [c for c in ROLE_UNITS[group] if table.get(c) == f]
            return hit[0] if hit else None
    return None


@dataclass(frozen=True)
class LogMapping:
    """Which file column plays which role, in which unit, and (for a corner) kind and sign.

    The roles are those of the dashboard's mapping panel: ``time``, the four corners ``FL``,
    ``FR``, ``RL``, ``RR``, and the optional ``a_lat`` (lateral acceleration), ``speed``
    (vehicle speed) and ``lap`` (lap number or beacon count). Pass it to
    :func:`read_log` (``mapping=``); a notebook and the dashboard then read a log the same way.
    Column names must match the file's header exactly (a case-insensitive match is accepted
    when unique).

    Parameters
    ----------
    columns : dict role -> str
        The file column of each role; time and the four corners are required, a role that is
        absent (or None / "") is not read.
    units : dict role -> str, optional
        ``time``: "s", "ms", "min". A corner: "mm", "m", "in" for a position, "mm/s", "m/s",
        "in/s" for a velocity. ``a_lat``: "g", "m/s2". ``speed``: "km/h", "m/s", "mph".
        A role without a unit takes the file's (units row, ``[mm]`` / ``(mm)`` / ``_mm`` in
        the name); a corner or the time with none there either is an error.
    kinds : dict corner -> str, optional
        "position" (default) or "velocity": a velocity channel [at the damper] is kept as
        ``vel_<corner>_m_s`` and the position is its running integral (trapezoidal, 0 at the
        first sample), so every velocity method works and ``"logged"`` uses the channel.
    signs : dict corner -> int, optional
        1 (default) when the channel reads positive in bump, -1 when it reads positive in
        rebound (the sensor is mounted the other way round).

    Notes
    -----
    :meth:`to_dict` / :meth:`from_dict` give the JSON form the dashboard stores, one object per
    role: ``{"FL": {"column": "travel_fl", "unit": "mm", "kind": "position", "sign": 1}, ...}``;
    :func:`log_header_key` is the key it is remembered under. ``from_dict`` also takes the flat
    ``{"time": "t", "FL": "travel_fl", ...}``.
    """

    columns: dict
    units: dict = dataclasses.field(default_factory=dict)
    kinds: dict = dataclasses.field(default_factory=dict)
    signs: dict = dataclasses.field(default_factory=dict)

    def __post_init__(self):
        def as_dict(v, what):
            if v is None:
                return {}
            if not isinstance(v, Mapping):
                raise DampvizError(f"LogMapping.{what} must be a dict role -> value, got "
                                   f"{_what(v)}")
            return dict(v)

        cols = as_dict(self.columns, "columns")
        units, kinds, signs = (as_dict(self.units, "units"), as_dict(self.kinds, "kinds"),
                               as_dict(self.signs, "signs"))
        for what, d in (("columns", cols), ("units", units), ("kinds", kinds),
                        ("signs", signs)):
            bad = [k for k in d if k not in MAPPING_ROLES]
            if bad:
                raise DampvizError(f"channel mapping: role {bad[0]!r} in {what} is not one of "
                                   f"{', '.join(MAPPING_ROLES)}")
        clean = {}
        for r in MAPPING_ROLES:
            c = cols.get(r)
            if c is None or (isinstance(c, str) and not c.strip()):
                continue
            if not isinstance(c, str):
                raise DampvizError(f"channel mapping: the column for {r} must be a column name "
                                   f"(text), got {_what(c)} {c!r}")
            clean[r] = c
        for r in REQUIRED_ROLES:
            if r not in clean:
                raise DampvizError(f"channel mapping: no column selected for {r} (time and the "
                                   f"four corners FL, FR, RL, RR are required)")
        seen = {}
        for r, c in clean.items():
            if c in seen:
                raise DampvizError(f"channel mapping: {seen[c]} and {r} both use column {c!r}; "
                                   f"each role needs its own column")
            seen[c] = r
        k_out = {}
        for c in CORNERS:
            k = kinds.get(c) or "position"
            if k not in CORNER_KINDS:
                raise DampvizError(f"channel mapping: kind of {c} (column {clean[c]!r}) must be "
                                   f"'position' or 'velocity', got {k!r}")
            k_out[c] = k
        bad = [r for r in kinds if r not in CORNERS and kinds[r] is not None]
        if bad:
            raise DampvizError(f"channel mapping: only the corners have a kind, got one for "
                               f"{bad[0]}")
        s_out = {}
        for c in CORNERS:
            s = signs.get(c, 1)
            try:
                s_int = int(str(s).strip()) if not isinstance(s, bool) else None
            except ValueError:
                s_int = None
            if s_int not in (1, -1):
                raise DampvizError(f"channel mapping: sign of {c} (column {clean[c]!r}) must be "
                                   f"1 (bump positive) or -1, got {s!r}")
            s_out[c] = s_int
        bad = [r for r in signs if r not in CORNERS]
        if bad:
            raise DampvizError(f"channel mapping: only the corners have a sign, got one for "
                               f"{bad[0]}")
        u_out = {}
        for r, u in units.items():
            if u is None or (isinstance(u, str) and not u.strip()):
                continue
            if r not in clean:
                raise DampvizError(f"channel mapping: unit {u!r} given for {r}, which has no "
                                   f"column")
            kind = k_out.get(r, "position")
            cu = canonical_unit(u, r, kind)
            if cu is None:
                group = _unit_group(r, kind)
                what = f"{r} ({kind})" if r in CORNERS else r
                raise DampvizError(f"channel mapping: unit {u!r} of {what}, column "
                                   f"{clean[r]!r}, is not one of "
                                   f"{', '.join(ROLE_UNITS.get(group, ()))}")
            u_out[r] = cu
        object.__setattr__(self, "columns", clean)
        object.__setattr__(self, "units", u_out)
        object.__setattr__(self, "kinds", k_out)
        object.__setattr__(self, "signs", s_out)

    def to_dict(self):
        """JSON-ready form: role -> {"column", "unit", and for corners "kind", "sign"}."""
        out = {}
        for r in MAPPING_ROLES:
            if r not in self.columns:
                continue
            d = {"column": self.columns[r], "unit": self.units.get(r)}
            if r in CORNERS:
                d["kind"] = self.kinds[r]
                d["sign"] = self.signs[r]
            out[r] = d
        return out

    def to_json(self):
        """:meth:`to_dict` as JSON text."""
        return json.dumps(self.to_dict(), sort_keys=True)

    def __hash__(self):
        return hash(self.to_json())

    @classmethod
    def from_dict(cls, d):
        """A LogMapping from :meth:`to_dict`'s form or the flat ``{role: column}``."""
        if isinstance(d, LogMapping):
            return d
        if isinstance(d, str):
            try:
                d = json.loads(d)
            except json.JSONDecodeError:
                raise DampvizError("channel mapping: text is not JSON (expected an object "
                                   "role -> column or role -> {column, unit, kind, sign})") \
                    from None
        if not isinstance(d, Mapping):
            raise DampvizError(f"channel mapping must be a LogMapping or a dict, got "
                               f"{_what(d)}")
        cols, units, kinds, signs = {}, {}, {}, {}
        for r, v in d.items():
            if r not in MAPPING_ROLES:
                raise DampvizError(f"channel mapping: role {r!r} is not one of "
                                   f"{', '.join(MAPPING_ROLES)}")
            if isinstance(v, Mapping):
                extra = set(v) - {"column", "unit", "kind", "sign"}
                if extra:
                    raise DampvizError(f"channel mapping: {r} has unknown field(s) "
                                       f"{sorted(extra)}; use column, unit, kind, sign")
                cols[r] = v.get("column")
                if v.get("unit") is not None:
                    units[r] = v["unit"]
                if v.get("kind") is not None:
                    kinds[r] = v["kind"]
                if v.get("sign") is not None:
                    signs[r] = v["sign"]
            else:
                cols[r] = v
        return cls(columns=cols, units=units, kinds=kinds, signs=signs)

    def replace(self, **changes):
        """A copy with fields changed (validated again)."""
        return dataclasses.replace(self, **changes)


def log_header_key(columns):
    """The key a mapping is remembered under: a hash of the header's column names.

    Two files from the same logger set-up (the same channel names in the same order) get the
    same key, whatever their data. Surrounding spaces are ignored; case is kept.

    Parameters
    ----------
    columns : sequence of str
        The header's column names (:attr:`LogInspection.columns`).

    Returns
    -------
    str
        ``"hdr1-"`` followed by 16 hex digits.
    """
    names = [str(c).strip() for c in columns]
    digest = hashlib.sha256(json.dumps(names).encode("utf-8")).hexdigest()
    return "hdr1-" + digest[:16]


# ------------------------------------------------------------------------------------------
# reading: bytes, checks, detection
# ------------------------------------------------------------------------------------------
def _load(path_or_content, source, max_bytes):
    """Return (raw bytes, display name)."""
    if isinstance(path_or_content, (bytes, bytearray, memoryview)):
        raw = bytes(path_or_content)
        name = source or "<uploaded data>"
        if len(raw) > max_bytes:
            raise DampvizError(f"{name}: the file is {len(raw)} bytes, over the size limit "
                               f"max_bytes={max_bytes} (line 1, column 1 not read)")
        return raw, name
    if isinstance(path_or_content, str) and ("\n" in path_or_content
                                             or "\r" in path_or_content):
        raw = path_or_content.encode("utf-8")
        name = source or "<text>"
        if len(raw) > max_bytes:
            raise DampvizError(f"{name}: the text is {len(raw)} bytes, over the size limit "
                               f"max_bytes={max_bytes} (line 1, column 1 not read)")
        return raw, name
    if hasattr(path_or_content, "read"):
        raw = path_or_content.read(max_bytes + 1)
        if isinstance(raw, str):
            raw = raw.encode("utf-8")
        name = source or getattr(path_or_content, "name", "<stream>")
        if len(raw) > max_bytes:
            raise DampvizError(f"{name}: the stream is over the size limit max_bytes="
                               f"{max_bytes} (line 1, column 1 not read)")
        return raw, str(name)
    if not isinstance(path_or_content, (str, os.PathLike)):
        raise DampvizError(f"{source or 'log'}: expected a file path, bytes, text or a stream, "
                           f"got {_what(path_or_content)}")
    p = Path(os.fspath(path_or_content))
    name = source or str(p)
    if not p.is_file():
        raise DampvizError(f"{name}: no such file (line 0, column 0)")
    size = p.stat().st_size
    if size > max_bytes:
        raise DampvizError(f"{name}: the file is {size} bytes, over the size limit "
                           f"max_bytes={max_bytes} (line 1, column 1 not read)")
    return p.read_bytes(), name


def _utf16(raw, name):
    """UTF-16 text (with a byte order mark, or ASCII with every other byte 0) as UTF-8 bytes;
    other content unchanged. Returns (bytes, "UTF-16" or None)."""
    codec = None
    if raw[:2] in (b"\xff\xfe", b"\xfe\xff"):
        codec = "utf-16"
    else:
        s = raw[:4096]
        if len(s) >= 16:
            even, odd = s[0::2], s[1::2]
            z_even, z_odd = even.count(0) / len(even), odd.count(0) / len(odd)
            if z_odd > 0.6 and z_even < 0.05:
                codec = "utf-16-le"
            elif z_even > 0.6 and z_odd < 0.05:
                codec = "utf-16-be"
            if codec:                                 # text, not a binary pattern
                sample = s[:len(s) // 2 * 2].decode(codec, errors="replace")
                ok = sum(ch.isprintable() or ch in "\t\r\n" for ch in sample)
                if ok < 0.95 * len(sample):
                    codec = None
    if codec is None:
        return raw, None
    try:
        text = raw.decode(codec)
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise DampvizError(f"{name}: UTF-16 text that does not decode at byte {exc.start} "
                           f"(about line {line}); "
                           f"save the file as UTF-8 or UTF-16 again") from None
    return text.lstrip("\ufeff").encode("utf-8"), "UTF-16"


def _decode(raw, name):
    """(bytes, pandas encoding, text of the head, encoding name) for a log's content.

    UTF-16 is transcoded to UTF-8; UTF-8 (with or without a byte order mark) is read as such;
    anything else that is text is Windows-1252 (a superset of Latin-1's printable characters)
    or, if a byte is undefined there, Latin-1.
    """
    raw, u16 = _utf16(raw, name)
    _check_content(raw, name)
    try:
        raw.decode("utf-8")
        enc, enc_name = "utf-8-sig", u16 or "UTF-8"
    except UnicodeDecodeError:
        try:
            raw.decode("cp1252")
            enc, enc_name = "cp1252", "Windows-1252"
        except UnicodeDecodeError:
            enc, enc_name = "latin-1", "Latin-1"
    head = raw[:262144]
    if len(raw) > len(head):                          # drop the possibly partial last line
        cut = head.rfind(b"\n")
        if cut > 0:
            head = head[:cut + 1]
    text_head = head.decode(enc, errors="ignore")
    if text_head.startswith("\ufeff"):
        text_head = text_head[1:]
    return raw, enc, text_head, enc_name


def _check_content(raw, name):
    ext = os.path.splitext(name.lower())[1]
    if ext in (".ld", ".ldx"):
        raise DampvizError(f"{name}: MoTeC .ld/.ldx binary logs are not read yet (line 1, "
                           f"column 1); open the log in MoTeC i2 and export it with "
                           f"File > Export > CSV File, then load the CSV")
    if not raw or raw.isspace():                      # no 60 MB copy of the file
        raise DampvizError(f"{name}: the file is empty (line 1, column 1)")
    head = raw[:65536]
    nul = head.find(b"\x00")
    ctrl = sum(head.count(bytes([b])) for b in range(0, 32) if b not in (9, 10, 12, 13))
    if nul >= 0 or ctrl > 0.05 * len(head):
        pos = nul if nul >= 0 else 0
        line = head[:pos].count(b"\n") + 1
        col = pos - (head.rfind(b"\n", 0, pos) + 1) + 1
        hint = (" it looks like a MoTeC .ld log: export CSV from i2 for now"
                if head[:4] in (b"\x40\x00\x00\x00", b"\x10\x00\x00\x00") else
                " expected a text export (B.5 whitespace numbers, MoTeC i2 CSV or CSV)")
        raise DampvizError(f"{name}: binary file (byte {pos}: line {line}, column {col});"
                           f"{hint}")


def _is_num(s):
    s = s.strip().strip('"').strip()
    if not s:
        return False
    try:
        float(s)
    except ValueError:
        return False
    return True


def _detect(lines, name):
    """'motec', 'b5' or 'csv' from the first lines."""
    first = next((ln for ln in lines if ln.strip() and not ln.lstrip().startswith(("%", "#"))),
                 "")
    try:
        cells = next(csv.reader([first])) if first else []
    except csv.Error:
        raise DampvizError(f"{name}: line {lines.index(first) + 1}: a field of more than "
                           f"{_CSV_FIELD_LIMIT // 1024} kB (or an unclosed quote); a log row "
                           f"holds short numbers") from None
    if cells and cells[0].strip().strip('"').lower() == "format" and len(cells) > 1 \
            and "motec" in cells[1].lower():
        return "motec"
    toks = first.split()
    if toks and "," not in first and ";" not in first and all(_is_num(t) for t in toks):
        return "b5"
    return "csv"


# ------------------------------------------------------------------------------------------
# parsing the table
# ------------------------------------------------------------------------------------------
def _unclosed_quote_line(raw, skip):
    """1-based line where the quote that is never closed opens (after ``skip`` lines)."""
    open_at = None
    for k, line in enumerate(raw.split(b"\n")[skip:]):
        if line.count(b'"') % 2:
            open_at = None if open_at is not None else skip + k + 1
    return open_at if open_at is not None else skip + 1


def _first_row_fields(raw, skip, sep):
    """Number of fields of file line ``skip + 1`` (0 if there is none), without a copy."""
    start = 0
    for _ in range(skip):
        k = raw.find(b"\n", start)
        if k < 0:
            return 0
        start = k + 1
    end = raw.find(b"\n", start)
    row = raw[start:end if end >= 0 else len(raw)]
    if sep is None:
        return len(row.split())
    return row.count(sep.encode("ascii", "ignore") or b",") + 1


def _read_table(raw, enc, name, skip, names, sep, quoted, decimal="."):
    """Read the data rows with pandas' C parser. Row i is on file line skip + i + 1."""
    n_fields, line = _first_row_fields(raw, skip, sep), skip + 1
    if names is not None and len(names) > n_fields:
        n_fields, line = len(names), max(skip, 1)      # the header line holds the names
    if n_fields > MAX_COLUMNS:                      # refuse before parsing (bounded work)
        raise DampvizError(f"{name}: line {line}: {n_fields} columns; a log may have at "
                           f"most {MAX_COLUMNS} (export the time, damper and speed channels)")
    kw = dict(header=None, skiprows=skip, skip_blank_lines=False, engine="c",
              encoding=enc if enc != "utf-8-sig" else "utf-8-sig", decimal=decimal)
    if sep is None:
        kw["sep"] = r"\s+"
    else:
        kw["sep"] = sep
        kw["quotechar"] = '"'
    if names is not None:
        kw["names"] = names
        kw["index_col"] = False
    try:
        df = pd.read_csv(io.BytesIO(raw), **kw)
    except pd.errors.ParserError as exc:
        msg = str(exc)
        m = re.search(r"Expected (\d+) fields in line (\d+), saw (\d+)", msg)
        if m:
            raise DampvizError(f"{name}: line {m.group(2)}: {m.group(3)} fields where the "
                               f"header has {m.group(1)}; every row needs one field per "
                               f"column") from None
        m = re.search(r"EOF inside string starting at row (\d+)", msg)
        if m:
            raise DampvizError(f"{name}: line {_unclosed_quote_line(raw, skip)}: a quote that is "
                               f"never closed (the rest of the file would be one field)") \
                from None
        m = re.search(r"line (\d+)", msg)
        where = f"line {m.group(1)}" if m else f"after line {skip}"
        raise DampvizError(f"{name}: {where}: malformed row (unbalanced quotes or a column "
                           f"count that differs from the header)") from None
    except (UnicodeDecodeError, UnicodeError):
        raise DampvizError(f"{name}: the text is not valid {enc} after line {skip} (mixed "
                           f"encodings); save the file as UTF-8") from None
    except pd.errors.EmptyDataError:
        raise DampvizError(f"{name}: line {skip + 1}: no data rows after the header "
                           f"(empty file body)") from None
    if df.shape[1] > MAX_COLUMNS:                   # bounded work: every column is checked
        raise DampvizError(f"{name}: line {max(skip, 1)}: {df.shape[1]} columns; a log may have at "
                           f"most {MAX_COLUMNS} (export the time, damper and speed channels)")
    return df


def _numeric(df, name, first_line, colno, cols=None, strict=True, labels=None):
    """Check the columns are numbers; raise naming line and column at the first text cell."""
    out = {}
    dropped = []
    for c in (df.columns if cols is None else cols):
        s = df[c]
        if pd.api.types.is_numeric_dtype(s.dtype):
            out[c] = s.to_numpy(dtype=float)
            continue
        txt = s.astype(str).str.strip().str.strip('"').str.strip()
        conv = pd.to_numeric(txt.where(~s.isna(), "nan"), errors="coerce")
        bad = conv.isna() & ~s.isna() & (txt != "") & (txt.str.lower() != "nan")
        if not bad.any():
            out[c] = conv.to_numpy(dtype=float)
            continue
        if not strict:
            dropped.append(c)
            continue
        i = int(np.flatnonzero(bad.to_numpy())[0])
        role = f", mapped to {labels[c]}" if labels and c in labels else ""
        raise DampvizError(f"{name}: line {first_line + i}, column {colno[c]} ({c!r}{role}): "
                           f"expected a number, got text {_shorten(s.iloc[i], 40)!r}")
    return out, dropped


def _parse_b5(raw, enc, text_head, name, columns):
    lines = text_head.splitlines()
    skip = 0
    meta = {"format": "b5"}
    comment_names = None
    for ln in lines:
        st = ln.strip()
        if st.startswith(("%", "#")):
            body = st.lstrip("%#").strip()
            if body.startswith("dampviz-json:"):
                try:
                    meta["dampviz"] = json.loads(body[len("dampviz-json:"):])
                except json.JSONDecodeError as exc:
                    raise DampvizError(f"{name}: line {skip + 1}: the dampviz-json comment is "
                                       f"not valid JSON (at character {exc.pos})") from None
                except RecursionError:
                    raise DampvizError(f"{name}: line {skip + 1}: the dampviz-json comment is "
                                       f"nested too deeply") from None
                if not isinstance(meta["dampviz"], dict):
                    raise DampvizError(f"{name}: line {skip + 1}: the dampviz-json comment must "
                                       f"be an object {{...}}")
            elif body.lower().startswith("columns:"):
                comment_names = [c.strip() for c in body[8:].split(",")]
            skip += 1
        elif not st:
            skip += 1
        else:
            break
    first = lines[skip] if skip < len(lines) else ""
    for j, tok in enumerate(first.split()):
        if not _is_num(tok):
            raise DampvizError(f"{name}: line {skip + 1}, column {j + 1}: expected a number (B.5 "
                               f"format: whitespace-separated numbers), got text {tok[:40]!r}")
    df = _read_table(raw, enc, name, skip, None, None, False)
    ncol = df.shape[1]
    spec = {"time": 2, "FL": 7, "FR": 8, "RL": 9, "RR": 10}
    for k, v in (columns or {}).items():
        try:
            spec[k] = int(v)
        except (TypeError, ValueError):
            raise DampvizError(f"{name}: B.5 columns are 1-based numbers; mapping {k}={v!r} "
                               f"is not a number") from None
    for k, c in spec.items():
        if not 1 <= c <= ncol:
            raise DampvizError(f"{name}: line {skip + 1}, column {c} ({k}) is missing: the row "
                               f"has {ncol} columns and the B.5 format needs time in column 2 "
                               f"and FL, FR, RL, RR damper positions [mm] in columns 7-10")
    first_line = skip + 1
    df.columns = [f"col{j + 1}" for j in range(ncol)]
    colno = {f"col{j + 1}": j + 1 for j in range(ncol)}
    data, _ = _numeric(df, name, first_line, colno)
    role = {k: f"col{c}" for k, c in spec.items()}
    units = {role["time"]: "s"}
    for c in CORNERS:
        units[role[c]] = "mm"
    extra = {}
    if comment_names and len(comment_names) == ncol:
        for j, cn in enumerate(comment_names):
            if f"col{j + 1}" not in role.values():
                extra[f"col{j + 1}"] = cn
    return dict(data=data, units=units, role=role, first_line=first_line,
                colno={f"col{j + 1}": j + 1 for j in range(ncol)}, meta=meta, beacons=None,
                rename=extra, explicit_units={})


_CSV_FIELD_LIMIT = 131072                 # [characters] the csv module's default field limit


def _csv_rows(text_head, delim, name="", first_line=0):
    """Rows of the head of the file; a field over the csv module's limit is named."""
    reader = csv.reader(io.StringIO(text_head), delimiter=delim, quotechar='"')
    try:
        return list(reader)
    except csv.Error:
        raise DampvizError(f"{name}: line {first_line + reader.line_num}: a field of more than "
                           f"{_CSV_FIELD_LIMIT // 1024} kB (or an unclosed quote); a log row "
                           f"holds short numbers") from None


def _shorten(s, n=60):
    s = str(s)
    return s if len(s) <= n else s[:n - 1] + "…"


def _blank(row):
    return all(not c.strip() for c in row)


def _parse_motec(raw, enc, text_head, name, columns):
    rows = _csv_rows(text_head, ",", name)
    # the data start: first row whose cells are all numbers (empty allowed) after a units row
    data_idx = None
    for i, r in enumerate(rows):
        if _blank(r):
            continue
        cells = [c for c in r if c.strip()]
        if cells and all(_is_num(c) for c in cells) and i > 0:
            data_idx = i
            break
    nonblank = [i for i in range(data_idx if data_idx is not None else len(rows))
                if not _blank(rows[i])]
    if data_idx is None or not nonblank:
        raise DampvizError(f"{name}: line {len(rows) + 1}: no numeric data rows found after the "
                           f"MoTeC channel-name and units rows")
    # a data row with a text cell is not all-numeric, so it would pass for the units row (and
    # the units row for the names): a units row never holds a number, so such rows are data,
    # and the text cell is reported below with its line and column
    while len(nonblank) > 1 and any(_is_num(c) for c in rows[nonblank[-1]]):
        data_idx = nonblank.pop()
    i_units = nonblank[-1]
    i_names = nonblank[-2] if len(nonblank) > 1 else nonblank[-1]
    names_row, units_row = rows[i_names], rows[i_units]
    units_line = i_units + 1
    if _norm(units_row[0]) in _TIME_NAMES:      # no units row
        i_names, names_row, units_row = i_units, rows[i_units], [""] * len(rows[i_units])
        units_line = i_names + 1
    meta = {"format": "motec"}
    beacons = []
    for r in rows[:min(i_names, i_units)]:
        if _blank(r):
            continue
        key = r[0].strip()
        if key.lower() == "beacon markers":
            for c in r[1:]:
                for tok in re.split(r"[\s,;]+", c.strip()):
                    if tok:
                        try:
                            beacons.append(float(tok))
                        except ValueError:
                            raise DampvizError(f"{name}: line {rows.index(r) + 1}: beacon "
                                               f"marker {tok!r} is not a number") from None
            continue
        groups, cur = [], []
        for c in r:
            if c.strip():
                cur.append(c.strip())
            elif cur:
                groups.append(cur)
                cur = []
        if cur:
            groups.append(cur)
        for g in groups:
            meta[g[0]] = unescape_text_cell(" ".join(g[1:])) if len(g) > 1 else ""
    raw_names = [c.strip() for c in names_row]
    while raw_names and not raw_names[-1]:
        raw_names.pop()
    names = _dedupe(raw_names)
    units = {n: (units_row[j].strip() if j < len(units_row) else "")
             for j, n in enumerate(names)}
    # line numbers: csv rows map 1:1 to physical lines here (no quoted newlines in exports)
    skip = data_idx
    df = _read_table(raw, enc, name, skip, names, ",", True)
    first_line = skip + 1
    colno = {n: j + 1 for j, n in enumerate(names)}
    num, _ = _numeric(df, name, first_line, colno)
    return dict(data=num, units=units, role=None, first_line=first_line, colno=colno, meta=meta,
                beacons=beacons, rename={}, header_line=i_names + 1, units_line=units_line,
                explicit_units={})


def _dedupe(names):
    seen = {}
    out = []
    for j, n in enumerate(names):
        n = n or f"column {j + 1}"
        if n in seen:
            seen[n] += 1
            out.append(f"{n} ({seen[n]})")
        else:
            seen[n] = 1
            out.append(n)
    return out


_DECIMAL_COMMA = re.compile(r"^\s*[-+]?\d+,\d+([eE][-+]?\d+)?\s*$")


def _parse_csv(raw, enc, text_head, name, columns):
    lines = text_head.splitlines()
    hi = next((i for i, ln in enumerate(lines)
               if ln.strip() and not ln.lstrip().startswith(("#", "%"))), None)
    if hi is None:
        raise DampvizError(f"{name}: line 1: no header row found (only comments)")
    head = lines[hi]
    delim = max([",", ";", "\t"], key=head.count)
    if head.count(delim) == 0:
        raise DampvizError(f"{name}: line {hi + 1}: cannot find a delimiter (',', ';' or tab) "
                           f"in the header row {_shorten(head, 80)!r}")
    rows = _csv_rows("\n".join(lines[hi:hi + 50]), delim, name, hi)
    names = _dedupe([c.strip() for c in rows[0]])
    # decimal commas ("0,125;1,5"): only with a ';' or tab delimiter
    decimal = "."
    if delim != "," and any(_DECIMAL_COMMA.match(c) for r in rows[1:] for c in r):
        decimal = ","

    def isnum(c):
        return _is_num(c.replace(",", ".") if decimal == "," else c)

    units_row = None
    units_line = hi + 1
    k = 1
    while k < len(rows) and _blank(rows[k]):
        k += 1
    if k < len(rows) and not any(isnum(c) for c in rows[k]):
        units_row = rows[k]
        units_line = hi + k + 1
        k += 1
    while k < len(rows) and _blank(rows[k]):
        k += 1
    skip = hi + k
    units, origin = {}, {}
    for j, n in enumerate(names):
        u = units_row[j].strip() if units_row and j < len(units_row) else ""
        units[n], origin[n] = (u, "header") if u else (_unit_in_name(n), "name")
        if not units[n]:
            origin[n] = ""
    df = _read_table(raw, enc, name, skip, names, delim, True, decimal=decimal)
    colno = {n: j + 1 for j, n in enumerate(names)}
    meta = {"format": "csv", "delimiter": delim}
    if decimal == ",":
        meta["decimal"] = ","
    return dict(df=df, data=None, units=units, role=None, first_line=skip + 1, colno=colno,
                meta=meta, beacons=None, rename={}, header_line=hi + 1, units_line=units_line,
                explicit_units={}, unit_origin=origin)


# ------------------------------------------------------------------------------------------
# assembling the DamperLog
# ------------------------------------------------------------------------------------------
def _parse_mapping(columns, name):
    if columns is None:
        return {}
    if isinstance(columns, str):
        out = {}
        for part in re.split(r"[,;\n]", columns):
            if not part.strip():
                continue
            if "=" not in part:
                raise DampvizError(f"column mapping {part.strip()!r} must be key=column, e.g. "
                                   f"'time=Time, FL=Damper Pos FL'")
            k, v = part.split("=", 1)
            out[k.strip()] = v.strip()
        columns = out
    if not isinstance(columns, dict):
        raise DampvizError(f"columns must be a dict or 'key=column, ...' text, got "
                           f"{_what(columns)}")
    out = {}
    for k, v in columns.items():
        kk = str(k).strip()
        key = {"t": "time", "time_s": "time"}.get(kk.lower(), kk)
        if key.upper() in CORNERS:
            key = key.upper()
        elif key.lower() == "time":
            key = "time"
        out[key] = v
    return out


def _find_columns(names, units, mapping, name, header_line, skip_auto=(), skip_corners=()):
    """Role -> column name for time, the 4 corners and the known other channels."""
    role = {}
    for k, v in mapping.items():
        if k in ("time",) + CORNERS or k in _OTHER_NAMES or k.startswith(("vel_", "tyre_load_")):
            col = str(v)
            if col not in names:
                hit = [n for n in names if n.lower() == col.lower()]
                if not hit:
                    raise DampvizError(f"{name}: line {header_line}: column {col!r} (mapped to "
                                       f"{k}) not found in the header; columns are {names}")
                col = hit[0]
            role[k] = col
        else:
            raise DampvizError(f"column mapping key {k!r} is not one of time, FL, FR, RL, RR, "
                               f"{', '.join(_OTHER_NAMES)}, vel_FL.., tyre_load_FL..")
    if "time" not in role:
        cands = [n for n in names if _is_time_name(n)]
        if not cands:
            raise DampvizError(f"{name}: line {header_line}: missing column: no time channel "
                               f"(looked for 'Time', 'time_s', 't'); pass columns='time=...'")
        sec = [n for n in cands if units.get(n, "").lower() in ("s", "sec", "secs", "seconds")]
        role["time"] = (sec or cands)[0]
    found = {}
    for n in names:
        corner, kind = channel_corner_kind(n, units.get(n, ""))
        if corner and kind:
            found.setdefault((corner, kind), []).append(n)
    notes = []
    for c in CORNERS:
        if c in role or c in skip_corners:
            continue
        cands = found.get((c, "pos"), [])
        if not cands:
            raise DampvizError(f"{name}: line {header_line}: missing column: no damper position "
                               f"channel for {c} (looked for names like 'Damper Pos {c}', "
                               f"'Susp Pos {c}', 'SUS_TRAVEL_{c}'); columns are {names}; pass "
                               f"columns='{c}=...'")
        cands = sorted(cands, key=lambda n: (0 if "damper" in _norm(n) else 1))
        role[c] = cands[0]
        if len(cands) > 1:
            notes.append(f"{c}: several position channels {cands}; used {cands[0]!r}")
    for c in CORNERS:
        for kind, key in (("vel", f"vel_{c}"), ("load", f"tyre_load_{c}")):
            if key not in role and found.get((c, kind)):
                role[key] = found[(c, kind)][0]
    for key in _OTHER_NAMES:
        if key in role or key in skip_auto:
            continue
        hit = [n for n in names if _other_role(n, units.get(n, "")) == key
               and n not in role.values()]
        if hit:
            role[key] = hit[0]
    return role, notes


def _resolve_column(col, names, role, name, header_line):
    """The header's spelling of a mapped column (exact, or a unique case-insensitive match)."""
    if col in names:
        return col
    hit = [n for n in names if n.strip().lower() == str(col).strip().lower()]
    if len(hit) == 1:
        return hit[0]
    shown = [_shorten(n, 40) for n in names[:40]]
    raise DampvizError(f"{name}: line {header_line}: column {_shorten(col, 60)!r} (mapped to "
                       f"{role}) is not in the header; columns are {shown}")


def _integrate_velocity(t, v):
    """Running trapezoidal integral of a velocity [m/s] over time [s], 0 at the first sample;
    a NaN sample stays NaN and adds nothing (the position after it keeps its offset)."""
    inc = 0.5 * (v[1:] + v[:-1]) * np.diff(t)
    inc = np.where(np.isfinite(inc), inc, 0.0)
    x = np.concatenate([[0.0], np.cumsum(inc)])
    x[~np.isfinite(v)] = np.nan
    return x


_POSITION_LIMIT_M = 10.0                   # [m] largest |position| accepted at the damper


def _validate_upload(t, pos, corner_col, line_no, colno, name, min_samples):
    """All-or-nothing checks of a log before it is returned (see read_log's ``validate``)."""
    if t.size < min_samples:
        raise DampvizError(f"{name}: only {t.size} data rows with a time value; a log needs at "
                           f"least {min_samples} for the velocity and histogram views")
    span = float(t[-1] - t[0])
    if not (np.isfinite(span) and span <= 1e7):
        raise DampvizError(f"{name}: the time column spans {span:.4g} s; expected a log of at "
                           f"most 1e7 s (check the time unit)")
    constant = []
    for c in CORNERS:
        x = pos[c]
        col = corner_col[c]
        fin = np.isfinite(x)
        if np.isinf(x).any():
            i = int(np.flatnonzero(np.isinf(x))[0])
            raise DampvizError(f"{name}: line {int(line_no[i])}, column {colno.get(col, '?')} "
                               f"({col!r}, {c}): the value is not a finite number (infinite, "
                               f"or too large to be one)")
        if (np.abs(np.where(fin, x, 0.0)) > _POSITION_LIMIT_M).any():
            i = int(np.flatnonzero(np.isinf(x) | (np.abs(np.where(fin, x, 0.0))
                                                  > _POSITION_LIMIT_M))[0])
            raise DampvizError(f"{name}: line {int(line_no[i])}, column {colno.get(col, '?')} "
                               f"({col!r}, {c}): position {x[i]:.4g} m at the damper is outside "
                               f"+-{_POSITION_LIMIT_M:g} m (wrong unit, or not a position)")
        n_fin = int(fin.sum())
        if n_fin == 0:
            raise DampvizError(f"{name}: column {colno.get(col, '?')} ({col!r}, {c}) is empty: "
                               f"no numbers in any of the {t.size} rows")
        if np.ptp(x[fin]) == 0:
            constant.append(f"{c} {col!r}")
    if len(constant) == len(CORNERS):
        raise DampvizError(f"{name}: all four corner channels are constant ({', '.join(constant)}"
                           f"): nothing moves, so there is no damper velocity to analyse")


def read_log(path, format="auto", columns=None, position_unit=None, flip=None, *,
             source=None, max_bytes=MAX_BYTES_DEFAULT, quantisation_bin_m_s=_QUANT_BIN_DEFAULT,
             stuck_s=2.0, time_unit=None, mapping=None, validate=True, min_samples=3):
    """Read a damper log (B.5 simulator export, MoTeC i2 CSV export or generic CSV).

    Parameters
    ----------
    path : str, PathLike, bytes or file-like
        A file path; or the file's content as bytes (an upload), as text containing a line
        break, or a readable stream. Give ``source`` for a name to put in messages.
    format : {"auto", "b5", "motec", "csv"}
        "auto" detects from the first lines; the others override the detection.
    columns : dict or str, optional
        Column mapping ``{"time": ..., "FL": ..., "FR": ..., "RL": ..., "RR": ...}`` or the text
        ``"time=Time, FL=Pot 1, ..."``; may also name ``speed_m_s``, ``a_lat_g``, ``a_long_g``,
        ``distance_m``, ``vel_FL``... For B.5 the values are 1-based column numbers. Names not
        mapped are found automatically (case-insensitive common names).
    position_unit : {"m", "mm", "in", "cm"}, optional
        Unit of the damper positions in the file; overrides the units row / name suffix.
    flip : iterable of corners or dict corner->bool, optional
        Corners whose sensor reads positive in rebound; their sign is inverted (and so is the
        sign of their logged velocity channel).
    source : str, optional
        Name used in messages and ``log.source`` (default: the path).
    max_bytes : int
        Size limit [bytes]; larger files are refused before reading (default 200 MB).
    quantisation_bin_m_s : float
        Histogram bin [m/s] for the quantisation warning (default 0.004 = 4 mm/s).
    stuck_s : float
        A position channel that holds one exact value for longer than this [s] (and > 5 % of
        the log) is reported as stuck.
    time_unit : str, optional
        Unit of the time column, overriding the file's ("s", "ms", "min").
    mapping : LogMapping or dict, optional
        The column, unit, kind and sign of each role (see :class:`LogMapping`; the dashboard's
        mapping panel makes the same object). Instead of ``columns``, ``position_unit``,
        ``flip`` and ``time_unit``. With a mapping, a_lat, speed and lap are read only if it
        names them; other channels (damper velocities, a_long, distance) are still found by
        name. :func:`inspect_log` proposes one.
    validate : bool
        Check, before the log is returned, everything the analysis needs: at least
        ``min_samples`` rows, finite numbers (NaN gaps allowed), positions within +-10 m at the
        damper (a wrong unit shows here), a corner column that is not empty, not all four
        corners constant; a time that is finite and strictly increases is always checked.
        Uploads are accepted whole or not at all.
    min_samples : int
        Fewest data rows a log must have when ``validate`` is True.

    Returns
    -------
    DamperLog
        Positions at the damper in m, bump positive.

    Raises
    ------
    DampvizError
        Empty, binary, over-size or .ld file, missing column, text in a number cell, a time that
        does not strictly increase; the message names the file, line and column.
    """
    if format not in _FORMATS:
        raise DampvizError(f"format must be one of {_FORMATS}, got {format!r}")
    max_bytes = int(max_bytes)
    raw, name = _load(path, source, max_bytes)
    raw, enc, text_head, enc_name = _decode(raw, name)
    lines = text_head.splitlines()
    fmt = _detect(lines, name) if format == "auto" else format
    lmap = None
    if mapping is not None:
        if any(v is not None for v in (columns, position_unit, flip, time_unit)):
            raise DampvizError(f"{name}: give either mapping= or columns= / position_unit= / "
                               f"flip= / time_unit=, not both")
        lmap = LogMapping.from_dict(mapping)
    colmap = _parse_mapping(columns, name)
    parser = {"b5": _parse_b5, "motec": _parse_motec, "csv": _parse_csv}[fmt]
    if fmt == "b5" and lmap is None and any(not isinstance(v, (int, np.integer))
                                            and not str(v).isdigit() for v in colmap.values()):
        raise DampvizError(f"{name}: B.5 column mapping needs 1-based column numbers, got "
                           f"{colmap}")
    p = parser(raw, enc, text_head, name, colmap if fmt == "b5" and lmap is None else None)
    warn = []
    header_line = p.get("header_line", 1)
    units = dict(p["units"])
    kinds = {c: "position" for c in CORNERS}
    labels = {}
    if fmt == "b5" and lmap is None:
        role = p["role"]
        notes = []
    else:
        names = list(p["data"].keys()) if p["data"] is not None else list(p["df"].columns)
        if lmap is not None:
            given = {}
            for r, col in lmap.columns.items():
                col = _resolve_column(col, names, r, name, header_line)
                kind = lmap.kinds.get(r, "position")
                if r == "time" or (r in CORNERS and kind == "position"):
                    key = r
                elif r in CORNERS:
                    key = f"vel_{r}"
                else:
                    key = _ROLE_KEY[r]
                given[key] = col
                labels[col] = r
                if lmap.units.get(r):
                    units[col] = lmap.units[r]
            kinds.update(lmap.kinds)
            role, notes = _find_columns(names, units, given, name, header_line,
                                        skip_auto=tuple(_ROLE_KEY.values()),
                                        skip_corners=[c for c in CORNERS
                                                      if kinds[c] == "velocity"])
        else:
            role, notes = _find_columns(names, units, colmap, name, header_line)
    if p["data"] is None:                              # generic CSV: strict on used columns only
        used = list(dict.fromkeys(role.values()))
        data, _ = _numeric(p["df"], name, p["first_line"], p["colno"], cols=used,
                           labels=labels)
        rest = [c for c in p["df"].columns if c not in used]
        more, dropped = _numeric(p["df"], name, p["first_line"], p["colno"], cols=rest,
                                 strict=False)
        data.update(more)
        if dropped:
            warn.append(f"{name}: non-numeric column(s) {[_shorten(d) for d in dropped]} "
                        f"ignored")
    else:
        data = p["data"]
    first_line = p["first_line"]
    units_line = p.get("units_line", header_line)

    def unit_where(col, given=None):
        """Where a unit came from, for errors: the argument, or the units row's cell."""
        if given:
            return f"{name}: {given} argument"
        if labels.get(col) and lmap is not None and lmap.units.get(labels[col]):
            return f"{name}: channel mapping of {labels[col]}"
        return f"{name}: line {units_line}, column {p['colno'][col]}"

    # --- time ---------------------------------------------------------------------------------
    tcol = role["time"]
    t_unit = time_unit or units.get(tcol, "") or "s"
    t = data[tcol] * _factor(t_unit, _TIME_S, f"time column {tcol!r}",
                             unit_where(tcol, "time_unit" if time_unit else None))
    n_rows = t.size
    line_no = first_line + np.arange(n_rows)
    # blank lines / all-NaN rows, then rows with no time
    allnan = np.ones(n_rows, dtype=bool)
    for arr in data.values():
        allnan &= np.isnan(arr)
    keep = ~allnan
    no_time = keep & np.isnan(t)
    if no_time.any():
        warn.append(f"{name}: {int(no_time.sum())} row(s) without a time value dropped (first at "
                    f"line {int(line_no[no_time][0])})")
    order = sorted(data, key=lambda c: p["colno"].get(c, 0))
    cand = np.flatnonzero(keep & np.isnan(data[order[-1]])) if len(order) > 1 else []
    if len(cand):
        # rows that stop early (a truncated line): every cell present up to some column, none
        # after it. They are read as gaps like any NaN, but the user should know.
        present = np.column_stack([~np.isnan(data[c][cand]) for c in order])
        k = present.shape[1]
        last = k - 1 - np.argmax(present[:, ::-1], axis=1)
        short = present.sum(axis=1) == last + 1
        if short.any():
            j = int(np.flatnonzero(short)[0])
            warn.append(f"{name}: {int(short.sum())} row(s) end before the last column (first "
                        f"at line {int(line_no[cand[j]])}: {int(last[j]) + 1} of {k} fields; or "
                        f"their last cells are empty); the missing cells are read as gaps")
    keep &= ~np.isnan(t)
    if keep.sum() < 2:
        raise DampvizError(f"{name}: line {first_line}: fewer than 2 data rows with a time value "
                           f"(empty data block)")
    idx = np.flatnonzero(keep)
    t = t[idx]
    line_no = line_no[idx]
    tcolno = p["colno"][tcol]
    bad_t = np.flatnonzero(~np.isfinite(t))
    if bad_t.size:
        i = int(bad_t[0])
        raise DampvizError(f"{name}: line {int(line_no[i])}, column {tcolno} ({tcol!r}): time "
                           f"{float(t[i])!r} s is not a finite number")
    dt = np.diff(t)
    if not np.all(dt > 0):
        i = int(np.flatnonzero(~(dt > 0))[0])
        role_txt = ", mapped to time" if lmap is not None else ""
        raise DampvizError(f"{name}: line {int(line_no[i + 1])}, column {tcolno} "
                           f"({tcol!r}{role_txt}): time is not monotonic: "
                           f"{float(t[i + 1])!r} s follows {float(t[i])!r} s "
                           f"(line {int(line_no[i])})")
    # --- positions ----------------------------------------------------------------------------
    flips = ({c: lmap.signs[c] == -1 for c in CORNERS} if lmap is not None
             else _parse_flip(flip))
    pos = {}
    corner_col = {}
    for c in CORNERS:
        if kinds[c] == "velocity":
            col = role[f"vel_{c}"]
            corner_col[c] = col
            u = units.get(col, "") or _unit_in_name(col)
            if not u:
                raise DampvizError(f"{name}: line {header_line}, column {p['colno'][col]} "
                                   f"({col!r}, {c} velocity): the unit is not given (no units "
                                   f"row or [mm/s] suffix); give it in the mapping")
            f = _factor(u, _VEL_M_S, f"velocity column {col!r} (for {c})", unit_where(col))
            v = data[col][idx] * f * (-1.0 if flips.get(c) else 1.0)
            pos[c] = _integrate_velocity(t, v)
            warn.append(f"{name}: {c} position integrated from the logged velocity {col!r} "
                        f"(0 at the first sample)")
            continue
        col = role[c]
        corner_col[c] = col
        u = position_unit or units.get(col, "") or _unit_in_name(col)
        if not u:
            where = ("give the unit in the mapping" if lmap is not None
                     else "pass position_unit='mm', 'm' or 'in'")
            raise DampvizError(f"{name}: line {header_line}, column {p['colno'][col]} ({col!r}): "
                               f"the position unit is not given (no units row or [mm] suffix); "
                               f"{where}")
        f = _factor(u, _LENGTH_M, f"position column {col!r} (for {c})",
                    unit_where(col, "position_unit" if position_unit else None))
        pos[c] = data[col][idx] * f * (-1.0 if flips.get(c) else 1.0)
    if validate:
        _validate_upload(t, pos, corner_col, line_no, p["colno"], name, int(min_samples))
    # --- other channels -----------------------------------------------------------------------
    ch = {}
    ch_units = {}
    for key, col in role.items():
        if key == "time" or key in CORNERS:
            continue
        u = units.get(col, "") or _unit_in_name(col)
        if key in _OTHER_NAMES:
            table, default = _OTHER_NAMES[key][1], _OTHER_NAMES[key][2]
            ch[key] = data[col][idx] * _factor(u or default, table, f"channel {col!r}",
                                               unit_where(col))
            if not u and default:
                warn.append(f"{name}: channel {col!r} has no unit; assumed {default}")
        elif key.startswith("vel_"):
            c = key[4:]
            uu = u or (position_unit + "/s" if position_unit else "")
            if not uu:
                raise DampvizError(f"{name}: line {header_line}, column {p['colno'][col]} "
                                   f"({col!r}): damper velocity channel without a unit")
            ch[f"vel_{c}_m_s"] = (data[col][idx] * _factor(uu, _VEL_M_S, f"channel {col!r}",
                                                           unit_where(col))
                                  * (-1.0 if flips.get(c) else 1.0))
        elif key.startswith("tyre_load_"):
            ch[f"tyre_load_{key[10:]}_n"] = data[col][idx] * _factor(u or "N", _FORCE_N,
                                                                     f"channel {col!r}",
                                                                     unit_where(col))
        ch_units[col] = u
    used_cols = set(role.values())
    for col, arr in data.items():
        if col in used_cols:
            continue
        nm = p["rename"].get(col, col)
        if fmt == "b5" and (nm == "n" or np.all(np.isnan(arr))):
            continue                                   # sample counter / unused B.5 column
        if nm in ch:
            nm = f"{nm} ({col})"
        ch[nm] = arr[idx]
        ch_units[nm] = units.get(col, "")
    channels = pd.DataFrame(ch) if ch else None
    # --- laps from beacons --------------------------------------------------------------------
    laps = None
    meta = dict(p["meta"])
    segments = None
    lap_time = None
    if p.get("beacons"):
        laps = _laps_from_beacons(np.asarray(p["beacons"], float), t)
        if laps is not None and int(laps["complete"].sum()) == 1:
            one = laps[laps["complete"]].iloc[0]
            lap_time = float(one["t_end_s"] - one["t_start_s"])
    if laps is None and "lap_number" in ch:
        laps = _laps_from_numbers(ch["lap_number"], t)
    dvj = meta.pop("dampviz", None)
    if isinstance(dvj, dict):
        try:
            if dvj.get("laps"):
                laps = pd.DataFrame(dvj["laps"])
            if dvj.get("segments"):
                segments = pd.DataFrame(dvj["segments"])
            lap_time = dvj.get("lap_time_s")
            lap_time = None if lap_time is None else float(lap_time)
            extra = dvj.get("meta", {})
            meta.update(extra if isinstance(extra, dict) else {})
        except (TypeError, ValueError):
            raise DampvizError(f"{name}: the dampviz-json comment's laps, segments or "
                               f"lap_time_s are not in the dampviz layout (tables of name, "
                               f"t_start_s, t_end_s; a number)") from None
    if validate:
        for key in ("speed_m_s", "a_lat_g", "a_long_g") + tuple(f"vel_{c}_m_s" for c in CORNERS):
            arr = ch.get(key)
            if arr is not None and np.isinf(arr).any():
                col = role.get(key[:-4] if key.startswith("vel_") else key, key)
                i = int(np.flatnonzero(np.isinf(arr))[0])
                raise DampvizError(f"{name}: line {int(line_no[i])}, column "
                                   f"{p['colno'].get(col, '?')} ({col!r}): {arr[i]!r} is not a "
                                   f"finite number (or is too large for its unit)")
    meta.update({"encoding": enc_name, "header_key": log_header_key(p["colno"])})
    if lmap is not None:
        meta["mapping"] = lmap.to_dict()
    meta["corner_kinds"] = dict(kinds)
    meta.update({"columns": {k: v for k, v in role.items()}, "channel_units": ch_units,
                 "position_units": {c: position_unit or units.get(corner_col[c], "")
                                    for c in CORNERS},
                 "flipped": sorted(c for c, v in flips.items() if v), "source_format": fmt,
                 "t_offset_s": float(t[0])})
    for n in notes:
        warn.append(f"{name}: {n}")
    warn.extend(_quality_warnings(t, pos, corner_col, name, quantisation_bin_m_s, stuck_s))
    for w in warn:
        warnings.warn(w, LogWarning, stacklevel=2)
    return DamperLog(time_s=t, position_m=pd.DataFrame(pos), channels=channels, laps=laps,
                     segments=segments, meta=meta, warnings=tuple(warn), source=name,
                     lap_time_s=lap_time)


# ------------------------------------------------------------------------------------------
# inspecting a file before a mapping is chosen
# ------------------------------------------------------------------------------------------
SURE = 0.9                                # confidence from which a role counts as found


@dataclass(frozen=True, eq=False)
class LogInspection:
    """What a log file holds, and a proposed :class:`LogMapping`, before anything is read.

    Attributes
    ----------
    source, format : str
        File name; "b5", "motec" or "csv".
    columns : tuple of str
        Column names as in the header (de-duplicated: a repeated name gets " (2)").
    header_key : str
        :func:`log_header_key` of ``columns``: the key a chosen mapping is remembered under.
    units : dict column -> str
        Unit read from the file (units row, ``[mm]`` / ``(mm)`` / ``_mm`` in the name), "" if
        none.
    numeric : dict column -> bool
        Whether every cell of the column is a number (or empty).
    minimum, maximum : dict column -> float or None
        Smallest and largest value of each numeric column, in the file's unit.
    preview : DataFrame
        The first rows as read (numbers as numbers, text as text).
    n_rows : int
        Data rows.
    guess : dict
        The proposed mapping in :meth:`LogMapping.to_dict` form, with a role -> None for a
        role nothing was found for.
    confidence : dict role -> float
        0 (nothing found) ... 1 (a name that says what it is); below :data:`SURE` = a guess
        from the value ranges or a vague name.
    unit_source : dict role -> str
        "file" (units row or name), "guessed" (from the value range), "fixed" (the B.5 layout)
        or "" (no column).
    notes : tuple of str
        How each guess was made.
    encoding : str
        The text encoding read ("UTF-8", "UTF-16", "Windows-1252", "Latin-1").
    """

    source: str
    format: str
    columns: tuple
    header_key: str
    units: dict
    numeric: dict
    minimum: dict
    maximum: dict
    preview: pd.DataFrame
    n_rows: int
    guess: dict
    confidence: dict
    unit_source: dict
    notes: tuple = ()
    encoding: str = "UTF-8"

    @property
    def unsure_roles(self):
        """Roles whose column is a guess: the required ones below :data:`SURE`, and optional
        ones found only with a low confidence (an optional role found nowhere is not unsure)."""
        out = []
        for r in MAPPING_ROLES:
            c = self.confidence.get(r, 0.0)
            if (r in REQUIRED_ROLES and c < SURE) or (r not in REQUIRED_ROLES and 0 < c < SURE):
                out.append(r)
        return tuple(out)

    @property
    def guessed_units(self):
        """Roles whose unit had to be guessed (not read from the file)."""
        return tuple(r for r in MAPPING_ROLES if self.unit_source.get(r) == "guessed")

    @property
    def needs_review(self):
        """True when any role is unsure or any unit guessed: the mapping should be shown."""
        return bool(self.unsure_roles or self.guessed_units)

    @property
    def mapping(self):
        """The guess as a :class:`LogMapping`, or None when a required role is missing."""
        try:
            return LogMapping.from_dict({r: v for r, v in self.guess.items() if v})
        except DampvizError:
            return None

    def column_table(self):
        """One row per column: name, unit, numeric, min, max (for the mapping panel)."""
        return pd.DataFrame({"column": list(self.columns),
                             "unit": [self.units.get(c, "") for c in self.columns],
                             "numeric": [self.numeric.get(c, False) for c in self.columns],
                             "min": [self.minimum.get(c) for c in self.columns],
                             "max": [self.maximum.get(c) for c in self.columns]})

    def to_dict(self, n_preview=None):
        """JSON-ready form (preview rows as lists, NaN as None)."""
        pv = self.preview if n_preview is None else self.preview.head(n_preview)
        rows = [[None if (isinstance(v, float) and not math.isfinite(v)) else
                 (v.item() if hasattr(v, "item") else v) for v in r]
                for r in pv.itertuples(index=False, name=None)]

        def fin(d):
            return {k: (None if v is None or not math.isfinite(v) else float(v))
                    for k, v in d.items()}

        return {"source": self.source, "format": self.format, "columns": list(self.columns),
                "header_key": self.header_key, "units": dict(self.units),
                "numeric": dict(self.numeric), "min": fin(self.minimum),
                "max": fin(self.maximum), "preview": rows, "n_rows": int(self.n_rows),
                "guess": self.guess, "confidence": dict(self.confidence),
                "unit_source": dict(self.unit_source), "unsure_roles": list(self.unsure_roles),
                "guessed_units": list(self.guessed_units), "needs_review": self.needs_review,
                "notes": list(self.notes), "encoding": self.encoding}


def _guess_unit(role, kind, lo, hi):
    """A unit for a column from its value range (file units), when the file gives none."""
    span = hi - lo if lo is not None and hi is not None else float("nan")
    peak = max(abs(lo), abs(hi)) if lo is not None and hi is not None else float("nan")
    if not math.isfinite(span):
        return ROLE_UNITS[_unit_group(role, kind)][0]
    if role in CORNERS and kind == "position":
        # damper strokes are tens of mm: 0.02-0.1 in m, 0.8-4 in inches, 20-100 in mm
        return "m" if span < 0.3 else ("in" if span < 8.0 else "mm")
    if role in CORNERS:
        # damper velocities reach 0.2-2 m/s, 8-80 in/s, 200-2000 mm/s
        return "m/s" if peak < 4.0 else ("in/s" if peak < 100.0 else "mm/s")
    if role == "a_lat":
        return "g" if peak <= 5.0 else "m/s2"
    if role == "speed":
        # a lap reaches 150-300 km/h = 40-85 m/s = 95-190 mph; below 100 it is m/s
        return "m/s" if peak < 100.0 else "km/h"
    return ROLE_UNITS[_unit_group(role, kind)][0]


def _guess_time_unit(t):
    """'ms' when the median step is >= 0.5 (0.5 ms .. 1 s steps are 1-2000 Hz), else 's'."""
    fin = t[np.isfinite(t)]
    if fin.size < 2:
        return "s"
    d = np.diff(fin)
    d = d[d > 0]
    return "ms" if d.size and float(np.median(d)) >= 0.5 else "s"


def inspect_log(path, format="auto", *, source=None, max_bytes=MAX_BYTES_DEFAULT,
                n_preview=10):
    """Look at a log file without committing to a mapping: columns, preview, ranges, a guess.

    Parameters
    ----------
    path : str, PathLike, bytes or file-like
        As for :func:`read_log`.
    format : {"auto", "b5", "motec", "csv"}
    source : str, optional
        Name for messages.
    max_bytes : int
        Size limit [bytes].
    n_preview : int
        Rows in ``preview``.

    Returns
    -------
    LogInspection
        ``guess`` is the best mapping from the names (see :func:`channel_corner_kind`) and the
        value ranges: time is a time-like name or else the first strictly increasing column;
        the corners are position (or, failing that, velocity) channels by name, or else the
        first four other non-constant numeric columns in file order (confidence 0.3). Units
        come from the file where it gives them, else from the value range (marked "guessed").
        Signs are proposed as 1 (bump positive): the file cannot tell.
    """
    max_bytes = int(max_bytes)
    if format not in _FORMATS:
        raise DampvizError(f"format must be one of {_FORMATS}, got {format!r}")
    raw, name = _load(path, source, max_bytes)
    raw, enc, text_head, enc_name = _decode(raw, name)
    fmt = _detect(text_head.splitlines(), name) if format == "auto" else format
    parser = {"b5": _parse_b5, "motec": _parse_motec, "csv": _parse_csv}[fmt]
    p = parser(raw, enc, text_head, name, None)
    if p["data"] is None:
        num, dropped = _numeric(p["df"], name, p["first_line"], p["colno"], strict=False)
        cols = list(p["df"].columns)
        preview = p["df"].head(int(n_preview)).reset_index(drop=True)
        n_rows = len(p["df"])
    else:
        num, dropped = p["data"], []
        cols = list(num)
        preview = pd.DataFrame({c: num[c][:int(n_preview)] for c in cols})
        n_rows = len(next(iter(num.values()))) if num else 0
    units = {c: (p["units"].get(c, "") or "") for c in cols}
    origin = p.get("unit_origin") or {c: ("file" if units[c] else "") for c in cols}
    if fmt == "b5":
        origin = {c: ("fixed" if units[c] else "") for c in cols}
    lo, hi = {}, {}
    for c in cols:
        a = num.get(c)
        fin = a[np.isfinite(a)] if a is not None else np.empty(0)
        lo[c] = float(fin.min()) if fin.size else None
        hi[c] = float(fin.max()) if fin.size else None
    numeric = {c: c in num for c in cols}
    guess, conf, notes = {}, {r: 0.0 for r in MAPPING_ROLES}, []
    taken = set()

    def take(role, col, c, why, kind=None):
        guess[role] = {"column": col, "unit": None}
        if role in CORNERS:
            guess[role].update(kind=kind or "position", sign=1)
        conf[role] = c
        taken.add(col)
        notes.append(f"{role}: {col!r} ({why})")

    # --- time
    if fmt == "b5":
        for r, col in p["role"].items():
            take(r, col, 1.0, "B.5 layout", "position" if r in CORNERS else None)
    else:
        tn = [c for c in cols if numeric[c] and _is_time_name(c)]
        if tn:
            sec = [c for c in tn if canonical_unit(units[c], "time") == "s"]
            take("time", (sec or tn)[0], 1.0, "named as time")
        else:
            inc = [c for c in cols if numeric[c] and num[c].size > 1
                   and np.all(np.diff(num[c][np.isfinite(num[c])]) > 0)]
            if inc:
                take("time", inc[0], 0.5, "first column that always increases")
        # --- corners by name
        found = {}
        for c in cols:
            if not numeric[c] or c in taken:
                continue
            corner, kind = channel_corner_kind(c, units[c])
            if corner:
                found.setdefault(corner, []).append((c, kind))
        for corner in CORNERS:
            cands = found.get(corner, [])
            pos = [c for c, k in cands if k == "pos" and c not in taken]
            vel = [c for c, k in cands if k == "vel" and c not in taken]
            bare = [c for c, k in cands if k is None and c not in taken
                    and set(_tokens(c)) <= _DEVICE | set(_CORNER_CODES)]
            if pos:
                pos.sort(key=lambda n: 0 if "damper" in _norm(n) else 1)
                take(corner, pos[0], 1.0, "a damper position by name")
            elif vel:
                take(corner, vel[0], 1.0, "a damper velocity by name", "velocity")
            elif bare:
                take(corner, bare[0], 0.6, "a damper channel by name; position assumed")
        # --- optional roles by name
        for role, key in _ROLE_KEY.items():
            hit = [c for c in cols if numeric[c] and c not in taken
                   and _other_role(c, units[c]) == key]
            if hit:
                take(role, hit[0], 1.0, "named as " + role)
        # --- corners still missing: the next non-constant numeric columns in file order
        missing = [c for c in CORNERS if c not in guess]
        if missing:
            rest = [c for c in cols if numeric[c] and c not in taken and lo[c] is not None
                    and hi[c] > lo[c] and _other_role(c, units[c]) is None]
            for corner, col in zip(missing, rest):
                take(corner, col, 0.3, "guessed from the column order; check it")
    # --- units
    usrc = {r: "" for r in MAPPING_ROLES}
    for role, g in guess.items():
        col = g["column"]
        kind = g.get("kind", "position")
        if role == "lap":
            usrc[role] = "file"
            continue
        cu = canonical_unit(units.get(col, ""), role, kind)
        if not cu and role == "a_lat" and "g" in _tokens(col, strip_unit=False):
            cu = "g"                                   # "Lateral G", "G Lat": g by name
        if cu:
            g["unit"] = cu
            usrc[role] = origin.get(col) if origin.get(col) in ("fixed",) else "file"
        else:
            g["unit"] = (_guess_time_unit(num[col]) if role == "time"
                         else _guess_unit(role, kind, lo[col], hi[col]))
            usrc[role] = "guessed"
            if units.get(col):
                notes.append(f"{role}: the file's unit {units[col]!r} of {col!r} is not one of "
                             f"{', '.join(ROLE_UNITS[_unit_group(role, kind)])}; "
                             f"{g['unit']} guessed from the values")
    for r in MAPPING_ROLES:
        guess.setdefault(r, None)
    if dropped:
        notes.append(f"text column(s) {[_shorten(d, 40) for d in dropped]} cannot be mapped")
    return LogInspection(source=name, format=fmt, columns=tuple(cols),
                         header_key=log_header_key(cols), units=units, numeric=numeric,
                         minimum=lo, maximum=hi, preview=preview, n_rows=int(n_rows),
                         guess={r: guess[r] for r in MAPPING_ROLES}, confidence=conf,
                         unit_source=usrc, notes=tuple(notes), encoding=enc_name)


_NAME_MAX = 80                          # [characters] longest file name shown in messages


def display_name(filename, default="uploaded file"):
    """A file name safe to show: the last path part, no control characters, <= 80 characters.

    An upload's name comes from the client: it may be a path (``../../etc/x.csv``, ``C:\\x``),
    hold a NUL or a line break, be thousands of characters long, or not be text at all. This
    keeps the base name, drops control characters, shortens the middle of a long name and
    falls back to ``default`` for nothing usable (``..``, ``""``, a number, a list).
    """
    if not isinstance(filename, str):
        return default
    s = "".join(ch for ch in filename if ch.isprintable())
    s = re.split(r"[\\/]", s)[-1].strip()
    if s in ("", ".", ".."):
        return default
    if len(s) > _NAME_MAX:
        s = s[:_NAME_MAX // 2 - 1] + "…" + s[-(_NAME_MAX // 2 - 1):]
    return s


def read_log_bytes(data, filename, **kwargs):
    """:func:`read_log` on uploaded bytes; ``filename`` names the file in messages.

    The name is shown as :func:`display_name` gives it (base name only, no control
    characters, at most 80 characters); ``log.source`` holds that form.
    """
    name = display_name(filename)
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise DampvizError(f"{name}: uploaded data must be the file's bytes, got "
                           f"{_what(data)}")
    return read_log(bytes(data), source=name, **kwargs)


def read_log_text(text, filename="<text>", **kwargs):
    """:func:`read_log` on the file's text; ``filename`` names it in messages."""
    return read_log(str(text).encode("utf-8"), source=display_name(filename, "<text>"),
                    **kwargs)


def _parse_flip(flip):
    if flip is None:
        return {}
    if isinstance(flip, str):
        flip = [s.strip() for s in re.split(r"[,\s]+", flip) if s.strip()]
    if isinstance(flip, dict):
        items = {str(k).upper(): bool(v) for k, v in flip.items()}
    else:
        items = {str(k).upper(): True for k in flip}
    bad = [k for k in items if k not in CORNERS]
    if bad:
        raise DampvizError(f"flip corners must be among {CORNERS}, got {bad}")
    return items


def _laps_from_beacons(beacons, t):
    """Laps between beacon crossings; "Out lap" / "In lap" before the first / after the last."""
    dt = float(np.median(np.diff(t)))
    b = np.unique(beacons[np.isfinite(beacons)])
    tol = 2.0 * dt                                    # markers are written rounded
    b = b[(b >= t[0] - tol) & (b <= t[-1] + tol)]
    if b.size == 0:
        return None
    rows = []
    if b[0] > t[0] + tol:
        rows.append(("Out lap", float(t[0]), float(b[0]), False))
    for k in range(b.size - 1):
        rows.append((f"Lap {k + 1}", float(b[k]), float(b[k + 1]), True))
    if b[-1] < t[-1] - tol:
        rows.append(("In lap", float(b[-1]), float(t[-1]), False))
    if not rows:
        return None
    return pd.DataFrame(rows, columns=["name", "t_start_s", "t_end_s", "complete"])


def _laps_from_numbers(num, t):
    """Laps from a lap-number channel: a lap runs while the number stays the same."""
    ok = np.isfinite(num)
    if ok.sum() < 2:
        return None
    n, tt = num[ok], t[ok]
    change = np.flatnonzero(np.diff(n) != 0) + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [n.size - 1]])
    rows = []
    for k, (a, b) in enumerate(zip(starts, ends)):
        if tt[b] > tt[a]:
            v = n[a]
            label = f"Lap {int(v)}" if float(v).is_integer() else f"Lap {v:g}"
            rows.append((label, float(tt[a]), float(tt[b]), 0 < k < len(starts) - 1))
    if not rows:
        return None
    return pd.DataFrame(rows, columns=["name", "t_start_s", "t_end_s", "complete"])


def _quality_warnings(t, pos, role, name, bin_m_s, stuck_s):
    out = []
    dt_med = float(np.median(np.diff(t)))
    for c in CORNERS:
        x = pos[c]
        col = role[c]
        fin = x[np.isfinite(x)]
        if fin.size == 0:
            out.append(f"{name}: channel {col!r} ({c}) has no valid samples")
            continue
        if np.ptp(fin) == 0:
            out.append(f"{name}: channel {col!r} ({c}) is constant at {fin[0] * 1e3:g} mm: "
                       f"stuck or disconnected sensor?")
            continue
        d = np.diff(x)
        same = d == 0
        if same.any():
            # longest run of exactly repeated values, in time
            edges = np.diff(np.concatenate([[0], same.astype(np.int8), [0]]))
            starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
            dur = t[ends] - t[starts]
            k = int(np.argmax(dur))
            if dur[k] > stuck_s and dur[k] > 0.05 * (t[-1] - t[0]):
                out.append(f"{name}: channel {col!r} ({c}) is stuck at {x[starts[k]] * 1e3:g} mm "
                           f"for {dur[k]:.3g} s from t = {t[starts[k]]:.6g} s")
        scale = max(float(np.max(fin)), -float(np.min(fin)))
        ad = np.abs(d)
        ad[~(ad > 1e-9 * max(scale, 1e-12))] = np.inf          # zero steps and NaN out
        res = float(np.min(ad)) if ad.size else np.inf
        if np.isfinite(res) and bin_m_s:
            step = res / dt_med
            if step > bin_m_s:
                out.append(f"{name}: channel {col!r} ({c}) quantisation: resolution "
                           f"{res * 1e3:.4g} mm / sample interval {dt_med * 1e3:.4g} ms = "
                           f"{step * 1e3:.3g} mm/s per step, coarser than the {bin_m_s * 1e3:g} "
                           f"mm/s histogram bin (use a smoothing velocity method, e.g. savgol)")
    return out


# ------------------------------------------------------------------------------------------
# writers
# ------------------------------------------------------------------------------------------
_B5_EXTRA = ("distance_m", "speed_m_s", "a_lat_g", "a_long_g")   # columns 3-6


def _json_intervals(df):
    if df is None:
        return None
    d = df.copy()
    for c in d.columns:
        if d[c].dtype.kind in "biuf":
            d[c] = d[c].astype(float)
        else:
            d[c] = d[c].astype(str)
    return d.to_dict(orient="list")


def _json_meta(meta):
    out = {}
    for k, v in (meta or {}).items():
        try:
            json.dumps(v)
        except TypeError:
            continue
        out[k] = v
    return out


def write_log_b5(log, path, precision=6):
    """Write ``log`` in the Appendix B.5 simulator layout (whitespace-separated numbers).

    Columns (1-based): 1 sample number, 2 time [s], 3 distance [m], 4 speed [m/s],
    5 a_lat [g], 6 a_long [g], 7-10 FL, FR, RL, RR damper positions at the damper [mm], bump
    positive. Missing channels are written as NaN. Header lines start with ``%`` (skipped by
    MATLAB's ``load`` and by :func:`read_log`); one ``% dampviz-json:`` line keeps laps,
    segments, the lap time and the source label so that the file reads back to the same log.

    Parameters
    ----------
    log : DamperLog
    path : str or PathLike
    precision : int
        Decimals the numbers (time [s] and positions [mm]) are rounded to.
    """
    n = log.n_samples
    cols = {"n": np.arange(1, n + 1), "time_s": log.time_s}
    for k in _B5_EXTRA:
        v = log.channel(k)
        cols[k] = v if v is not None else np.full(n, np.nan)
    for c in CORNERS:
        cols[c] = log.position_m[c].to_numpy() * 1e3
    df = pd.DataFrame(cols)
    info = {"source": log.source, "lap_time_s": log.lap_time_s,
            "laps": _json_intervals(log.laps), "segments": _json_intervals(log.segments),
            "meta": {k: v for k, v in _json_meta(log.meta).items()
                     if k in ("label", "simulated", "track", "setup", "note", "venue")}}
    header = ["% dampviz export in the thesis Appendix B.5 layout (ChassisSim-style text)",
              "% source: " + " ".join(str(log.source).splitlines()),
              "% columns: n, time_s, distance_m, speed_m_s, a_lat_g, a_long_g, "
              "FL_mm, FR_mm, RL_mm, RR_mm",
              "% dampviz-json: " + json.dumps(info, allow_nan=True)]
    with open(path, "w", newline="\n", encoding="utf-8") as fh:
        fh.write("\n".join(header) + "\n")
        # rounding first and writing the shortest repr is 2-3x faster than float_format
        df.round(precision).to_csv(fh, sep=" ", header=False, index=False, na_rep="NaN",
                                   lineterminator="\n")


def write_log_motec_csv(log, path, venue="", vehicle="", driver="", comment="", precision=6):
    """Write ``log`` as a MoTeC i2 "CSV File" export.

    The layout follows i2's export: a quoted metadata block ("Format","MoTeC CSV File", Venue,
    Vehicle, Driver, Device, Comment, Log Date/Time, Sample Rate, Duration, Beacon Markers, with
    further key/value pairs in later columns), blank lines, the channel-name row, the units row,
    blank lines, and the data with every cell quoted. Channels: Time [s], Distance [m],
    Ground Speed [km/h], G Force Lat / G Force Long [G], Damper Pos FL..RR [mm] (at the damper,
    bump positive), Damper Vel FL..RR [mm/s] and Tyre Load FL..RR [N] when present. Beacon
    markers are the lap end times of ``log.laps``.

    Parameters
    ----------
    log : DamperLog
    path : str or PathLike
    venue, vehicle, driver, comment : str
        Metadata cells (comment defaults to ``log.source``).
    precision : int
        Decimals the numbers are rounded to.
    """
    t = log.time_s
    cols = [("Time", "s", t)]
    conv = [("distance_m", "Distance", "m", 1.0), ("speed_m_s", "Ground Speed", "km/h", 3.6),
            ("a_lat_g", "G Force Lat", "G", 1.0), ("a_long_g", "G Force Long", "G", 1.0)]
    for key, nm, u, f in conv:
        v = log.channel(key)
        if v is not None:
            cols.append((nm, u, v * f))
    for c in CORNERS:
        cols.append((f"Damper Pos {c}", "mm", log.position_m[c].to_numpy() * 1e3))
    for c in CORNERS:
        v = log.channel(f"vel_{c}_m_s")
        if v is not None:
            cols.append((f"Damper Vel {c}", "mm/s", v * 1e3))
    for c in CORNERS:
        v = log.channel(f"tyre_load_{c}_n")
        if v is not None:
            cols.append((f"Tyre Load {c}", "N", v))
    dt = float(np.median(np.diff(t)))
    beacons = []
    if log.laps is not None and len(log.laps):
        marks = np.unique(np.concatenate([log.laps["t_start_s"].to_numpy(),
                                          log.laps["t_end_s"].to_numpy()]))
        beacons = [f"{x:.6f}" for x in marks]
    q = lambda *cells: ",".join('"' + str(c).replace('"', "'") + '"' for c in cells)  # noqa: E731
    meta = [
        q("Format", "MoTeC CSV File", "", "", "Workbook", "dampviz"),
        # user text escaped against CSV injection (a leading = + - @ TAB CR LF gets a ')
        q("Venue", escape_text_cell(str(venue or log.meta.get("venue", ""))), "", "",
          "Worksheet", "Dampers"),
        q("Vehicle", escape_text_cell(str(vehicle)), "", "", "Vehicle Desc", ""),
        q("Driver", escape_text_cell(str(driver)), "", "", "Engine ID", ""),
        q("Device", "dampviz"),
        q("Comment", escape_text_cell(str(comment or log.source)), "", "", "Session", ""),
        q("Log Date", "", "", "", "Origin Time", f"{t[0]:.3f}", "s"),
        q("Log Time", "", "", "", "Start Time", f"{t[0]:.3f}", "s"),
        q("Sample Rate", f"{1.0 / dt:.3f}", "Hz", "", "End Time", f"{t[-1]:.3f}", "s"),
        q("Duration", f"{t[-1] - t[0]:.3f}", "s", "", "Start Distance", "0", "m"),
        q("Range", "entire outing", "", "", "End Distance", "0", "m"),
        q("Beacon Markers", *beacons),
    ]
    df = pd.DataFrame({f"c{j}": v for j, (_, _, v) in enumerate(cols)})
    with open(path, "w", newline="\n", encoding="utf-8") as fh:
        fh.write("\n".join(meta) + "\n\n\n")
        fh.write(q(*[c[0] for c in cols]) + "\n")
        fh.write(q(*[c[1] for c in cols]) + "\n\n\n")
        df.round(precision).to_csv(fh, header=False, index=False, quoting=csv.QUOTE_ALL,
                                   na_rep="", lineterminator="\n")
