"""Damper setups of a car (clicks per corner, or direct coefficients), their per-corner readouts, and the setup sheet CSV.

A :class:`Setup` holds the vehicle, a damper model per axle and the four clicks of FL, FR, RL
and RR (left and right linked by default, any corner may differ), or, in *direct* mode, a
:class:`~dampviz.damper.Damper` per corner entered in N*s/m (so that the thesis' tables can be
typed in as printed). Every corner derives its coefficients and knees at the damper and at the
wheel (eqs. 1.5, 1.6), the wheel rate and the damping ratio of each of Table 7-2's four zones
(eq. 1.3 with the corner's sprung mass).

Setup sheet CSV (``Setup.to_csv`` / ``Setup.from_csv``)
--------------------------------------------------------
Plain CSV, ``.`` decimal point, no index column, UTF-8 (with a BOM only when a text field is not
ASCII, so that Excel reads it right), two blocks separated by an empty line:

1. ``key,value`` header rows: ``dampviz_setup_sheet,1``, ``vehicle`` (its name), ``mode``
   (clicks|direct), ``created_utc``, ``notes``, per axle ``front_model``, ``front_model_file``,
   ``front_model_sha256`` (and ``rear_*``), then every vehicle parameter as
   ``vehicle.<field>``.
2. one row per corner with the columns of :data:`SHEET_COLUMNS` (units in the names), then any
   analysis results as ``result_<label>`` columns.

Floats are written with ``repr`` (shortest exact form), so ``Setup.from_csv(p) == s``. The
damper-side columns rule: clicks (clicks mode) or ``c_*_damper_ns_m`` and
``v_knee_*_damper_m_s`` (direct mode). Every derived column (wheel values, MR, wheel rate,
damping ratios) is checked against them on reading, so an edit in a derived column is an error
naming its line and field rather than being silently ignored. Text that a spreadsheet would
read as a formula (starting with ``= + - @``) is written with a leading ``'``, removed on reading.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from .clicks import (DamperModel, _decode, _number, check_click, check_format_line,
                     normalise_text, read_csv_blocks)
from .conversions import critical_damping_wheel
from .damper import ADJUSTERS, Damper
from .errors import DampvizError
from .vehicle import Vehicle, SCHEMA_VERSION as VEHICLE_SCHEMA_VERSION

__all__ = ["Setup", "CornerSetup", "AdjusterReadout", "SetupSheet", "read_setup_sheet",
           "read_setup_sheet_text", "histogram_result_columns", "CORNERS", "AXLE_OF",
           "SHEET_COLUMNS", "SHEET_VERSION", "DICT_VERSION"]

CORNERS = ("FL", "FR", "RL", "RR")
AXLE_OF = {"FL": "front", "FR": "front", "RL": "rear", "RR": "rear"}
SHEET_VERSION = 1
DICT_VERSION = 1
_ZONE_LABEL = {"ls_bump": "LS bump", "hs_bump": "HS bump", "ls_rebound": "LS rebound",
               "hs_rebound": "HS rebound"}

_CLICK_COLS = tuple(f"{a}_click" for a in ADJUSTERS)
_C_DAMPER_COLS = tuple(f"c_{a}_damper_ns_m" for a in ADJUSTERS)
_C_WHEEL_COLS = tuple(f"c_{a}_wheel_ns_m" for a in ADJUSTERS)
_KNEE_DAMPER_COLS = ("v_knee_bump_damper_m_s", "v_knee_rebound_damper_m_s")
_KNEE_WHEEL_COLS = ("v_knee_bump_wheel_m_s", "v_knee_rebound_wheel_m_s")
_ZETA_COLS = tuple(f"zeta_{a}" for a in ADJUSTERS)
#: Columns of a setup sheet's corner table, in order (then optional ``result_*`` columns).
SHEET_COLUMNS = (("corner", "axle") + _CLICK_COLS + _C_DAMPER_COLS + _C_WHEEL_COLS
                 + _KNEE_DAMPER_COLS + _KNEE_WHEEL_COLS + ("mr", "k_wheel_n_m") + _ZETA_COLS)
_RTOL = 1e-9      # consistency of derived sheet columns (they are written exactly)


# --- per-corner objects ------------------------------------------------------------------------
@dataclass(frozen=True)
class AdjusterReadout:
    """One adjuster's readout on a corner: click, coefficient at the damper and wheel, ratio.

    Attributes
    ----------
    adjuster : str
        "ls_bump", "hs_bump", "ls_rebound" or "hs_rebound".
    click : int or None
        None in direct mode.
    c_damper_ns_m : float
        Coefficient at the damper [N*s/m].
    c_wheel_ns_m : float
        Coefficient at the wheel, c_damper*MR^2 (eq. 1.5) [N*s/m].
    zeta : float
        Damping ratio c_wheel/(2*sqrt(k_wheel*m_corner)) (eq. 1.3) [-].
    """

    adjuster: str
    click: int | None
    c_damper_ns_m: float
    c_wheel_ns_m: float
    zeta: float

    def text(self):
        """A one-line readout, e.g. ``12 clicks → 9674 N·s/m at the damper · 3840 at the wheel
        · ζ 0.44`` (no click part in direct mode)."""
        head = "" if self.click is None else f"{self.click} clicks → "
        return (f"{head}{self.c_damper_ns_m:.0f} N·s/m at the damper · "
                f"{self.c_wheel_ns_m:.0f} at the wheel · ζ {self.zeta:.2f}")


@dataclass(frozen=True)
class CornerSetup:
    """One corner of a :class:`Setup`: its damper and everything derived from it.

    Attributes
    ----------
    corner : {"FL", "FR", "RL", "RR"}
    vehicle : Vehicle
    damper_at_damper : Damper
        The damper AT THE DAMPER (coefficients [N*s/m], knees [m/s]).
    clicks : dict or None
        adjuster -> click, None in direct mode.
    model : DamperModel or None
        The axle's damper model, None in direct mode.
    """

    corner: str
    vehicle: Vehicle
    damper_at_damper: Damper
    clicks: dict | None = None
    model: DamperModel | None = None

    @property
    def axle(self):
        """"front" or "rear"."""
        return AXLE_OF[self.corner]

    @property
    def mr(self):
        """Motion ratio of the corner, damper travel per wheel travel [-]."""
        return self.vehicle.mr(self.axle)

    @property
    def k_wheel_n_m(self):
        """Suspension wheel rate at the wheel [N/m]."""
        return self.vehicle.k_wheel(self.axle)

    @property
    def m_corner_kg(self):
        """Sprung mass of the corner (eq. 1.3's m_1/4) [kg]."""
        return self.vehicle.corner_sprung_mass_kg(self.axle)

    @property
    def c_critical_wheel_ns_m(self):
        """Critical damping at the wheel, 2*sqrt(k_wheel*m_corner) [N*s/m]."""
        return float(critical_damping_wheel(self.vehicle, self.axle))

    @property
    def damper_at_wheel(self):
        """The damper seen at the wheel (coefficients x MR^2, knees / MR; eqs. 1.5, 1.6)."""
        return self.damper_at_damper.at_wheel(self.mr)

    @property
    def knees_m_s(self):
        """Knee velocities [m/s]: dict with keys ``bump_damper``, ``rebound_damper``,
        ``bump_wheel``, ``rebound_wheel``."""
        d, w = self.damper_at_damper, self.damper_at_wheel
        return {"bump_damper": d.v_knee_bump, "rebound_damper": d.v_knee_rebound,
                "bump_wheel": w.v_knee_bump, "rebound_wheel": w.v_knee_rebound}

    @property
    def damping_ratios(self):
        """adjuster -> damping ratio of that zone at the wheel (eq. 1.3, Table 7-2) [-]."""
        w, cc = self.damper_at_wheel, self.c_critical_wheel_ns_m
        return {a: w.coefficient(a) / cc for a in ADJUSTERS}

    def __hash__(self):
        clicks = None if self.clicks is None else tuple(sorted(self.clicks.items()))
        return hash((self.corner, self.vehicle, self.damper_at_damper, clicks, self.model))

    def readout(self):
        """adjuster -> :class:`AdjusterReadout` (click, at the damper, at the wheel, zeta)."""
        d, w, z = self.damper_at_damper, self.damper_at_wheel, self.damping_ratios
        return {a: AdjusterReadout(a, None if self.clicks is None else self.clicks[a],
                                   d.coefficient(a), w.coefficient(a), z[a]) for a in ADJUSTERS}


# --- the setup -------------------------------------------------------------------------------------
def _check_vehicle(car):
    if not isinstance(car, Vehicle):
        raise DampvizError(f"car must be a dampviz Vehicle, got {type(car).__name__}")
    return car


def _check_model(model, axle):
    if not isinstance(model, DamperModel):
        raise DampvizError(f"{axle}_model must be a DamperModel, got {type(model).__name__}")
    return model


def _targets(target):
    if target in ("front", "rear"):
        return [c for c in CORNERS if AXLE_OF[c] == target]
    if target in CORNERS:
        return [target]
    raise DampvizError(f"target must be 'front', 'rear' or one of {list(CORNERS)}, got "
                       f"{target!r}")


def _check_corner_keys(corners):
    if corners is None:
        return {}
    if not isinstance(corners, Mapping):
        raise DampvizError(f"corners must be a dict corner -> ..., got {type(corners).__name__}")
    unknown = sorted(set(corners) - set(CORNERS), key=str)
    if unknown:
        raise DampvizError(f"unknown corner(s) {unknown}; use {list(CORNERS)}")
    return dict(corners)


@dataclass(frozen=True)
class Setup:
    """Dampers of a whole car: the vehicle, a damper model per axle, and clicks per corner.

    Build with :meth:`from_clicks` or :meth:`direct`; read with :meth:`from_csv` /
    :meth:`from_dict`. Immutable: ``with_*`` methods return new setups. ``==`` compares the
    vehicle, the models (by content) and every corner.

    Attributes
    ----------
    vehicle : Vehicle
    front_model, rear_model : DamperModel or None
        None in direct mode.
    corners : tuple of CornerSetup
        FL, FR, RL, RR.
    """

    vehicle: Vehicle
    front_model: DamperModel | None
    rear_model: DamperModel | None
    corners: tuple

    # --- construction -------------------------------------------------------------------------
    @classmethod
    def from_clicks(cls, car, front_model, rear_model, front=None, rear=None, corners=None):
        """A clicks-mode setup.

        Parameters
        ----------
        car : Vehicle
        front_model, rear_model : DamperModel
            The damper model of each axle (they may differ).
        front, rear : dict, optional
            adjuster -> click for both corners of the axle; missing adjusters (or ``{}``) take
            the model's default clicks.
        corners : dict, optional
            corner -> {adjuster: click} overriding single corners, e.g. ``{"FL": {"ls_bump": 5}}``
            (other adjusters of that corner keep its axle's clicks).

        Clicks outside a model's range, non-integers and unknown adjusters raise.
        """
        car = _check_vehicle(car)
        models = {"front": _check_model(front_model, "front"),
                  "rear": _check_model(rear_model, "rear")}
        axle_clicks = {"front": dict(front or {}), "rear": dict(rear or {})}
        over = _check_corner_keys(corners)
        built = []
        for c in CORNERS:
            axle = AXLE_OF[c]
            clicks = dict(axle_clicks[axle])
            extra = over.get(c, {})
            if not isinstance(extra, Mapping):
                raise DampvizError(f"corners[{c!r}] must be a dict adjuster -> click, got "
                                   f"{type(extra).__name__}")
            clicks.update(extra)
            clicks = models[axle].check_clicks(clicks, where=f"{c}: ")
            damper = models[axle].damper(**clicks)
            built.append(CornerSetup(c, car, damper, clicks, models[axle]))
        return cls(car, models["front"], models["rear"], tuple(built))

    @classmethod
    def direct(cls, car, front, rear, corners=None, at="damper"):
        """A direct-mode setup: a :class:`Damper` per axle (and optionally per corner), no clicks.

        Parameters
        ----------
        car : Vehicle
        front, rear : Damper
            Dampers of both corners of each axle.
        corners : dict, optional
            corner -> Damper for single corners.
        at : {"damper", "wheel"}
            Where the given dampers act: "damper" (Tables 6-5, 6-7 to 6-9) or "wheel"
            (Table 6-6); wheel values are converted with the axle's MR (eqs. 1.5, 1.6).
        """
        car = _check_vehicle(car)
        if at not in ("damper", "wheel"):
            raise DampvizError(f"at must be 'damper' or 'wheel', got {at!r}")
        over = _check_corner_keys(corners)
        built = []
        for c in CORNERS:
            axle = AXLE_OF[c]
            d = over.get(c, front if axle == "front" else rear)
            if not isinstance(d, Damper):
                raise DampvizError(f"direct setup: the damper of {c} must be a Damper, got "
                                   f"{type(d).__name__}")
            if at == "wheel":
                d = d.at_damper(car.mr(axle))
            built.append(CornerSetup(c, car, d, None, None))
        return cls(car, None, None, tuple(built))

    def __post_init__(self):
        if len(self.corners) != 4 or tuple(c.corner for c in self.corners) != CORNERS:
            raise DampvizError(f"a Setup needs the corners {list(CORNERS)} in order")
        modes = {c.clicks is None for c in self.corners}
        if len(modes) != 1:
            raise DampvizError("a Setup is either all clicks or all direct, not mixed")

    # --- queries ---------------------------------------------------------------------------------
    @property
    def mode(self):
        """"clicks" or "direct"."""
        return "direct" if self.corners[0].clicks is None else "clicks"

    def corner(self, name):
        """The :class:`CornerSetup` of ``name`` ("FL", "FR", "RL" or "RR")."""
        if name not in CORNERS:
            raise DampvizError(f"corner must be one of {list(CORNERS)}, got {name!r}")
        return self.corners[CORNERS.index(name)]

    def model(self, axle):
        """The damper model of ``axle`` (None in direct mode)."""
        if axle not in ("front", "rear"):
            raise DampvizError(f"axle must be 'front' or 'rear', got {axle!r}")
        return self.front_model if axle == "front" else self.rear_model

    @property
    def dampers_at_damper(self):
        """corner -> Damper AT THE DAMPER (the form ``simulate_full_car`` takes)."""
        return {c.corner: c.damper_at_damper for c in self.corners}

    @property
    def dampers_at_wheel(self):
        """corner -> Damper at the wheel."""
        return {c.corner: c.damper_at_wheel for c in self.corners}

    @property
    def linked(self):
        """True if FL equals FR and RL equals RR (left and right linked)."""
        a = {c.corner: (c.clicks, c.damper_at_damper) for c in self.corners}
        return a["FL"] == a["FR"] and a["RL"] == a["RR"]

    def readout(self, corner):
        """adjuster -> :class:`AdjusterReadout` of ``corner`` (click, at the damper, at the wheel,
        zeta), the numbers behind the dashboard's slider readout."""
        return self.corner(corner).readout()

    # --- modified copies --------------------------------------------------------------------------
    def with_clicks(self, target, adjuster, click):
        """A copy with ``adjuster`` set to ``click`` on ``target`` ("front", "rear" or a corner).

        "front"/"rear" set both corners of the axle. Raises in direct mode and for a click outside
        the model's range.

        Parameters
        ----------
        target : {"front", "rear", "FL", "FR", "RL", "RR"}
        adjuster : {"ls_bump", "hs_bump", "ls_rebound", "hs_rebound"}
        click : int
            Clicks from fully closed (0 = hardest) [clicks].

        Returns
        -------
        Setup
        """
        if self.mode != "clicks":
            raise DampvizError("with_clicks needs a clicks-mode setup (this one is direct); use "
                               "with_damper")
        if adjuster not in ADJUSTERS:
            raise DampvizError(f"adjuster must be one of {list(ADJUSTERS)}, got {adjuster!r}")
        names = _targets(target)
        new = []
        for c in self.corners:
            if c.corner in names:
                clicks = dict(c.clicks)
                clicks[adjuster] = click
                clicks = c.model.check_clicks(clicks, where=f"{c.corner}: ")
                c = dataclasses.replace(c, clicks=clicks, damper_at_damper=c.model.damper(**clicks))
            new.append(c)
        return dataclasses.replace(self, corners=tuple(new))

    def with_corner_clicks(self, target, clicks):
        """A copy with several clicks (adjuster -> click) set on ``target`` at once."""
        s = self
        for a, k in dict(clicks).items():
            s = s.with_clicks(target, a, k)
        return s

    def with_damper(self, target, damper, at="damper"):
        """Direct mode: a copy with ``damper`` on ``target`` ("front", "rear" or a corner)."""
        if self.mode != "direct":
            raise DampvizError("with_damper needs a direct-mode setup (this one uses clicks); "
                               "use with_clicks")
        if not isinstance(damper, Damper):
            raise DampvizError(f"damper must be a Damper, got {type(damper).__name__}")
        names = _targets(target)
        new = []
        for c in self.corners:
            if c.corner in names:
                d = damper.at_damper(c.mr) if at == "wheel" else damper
                c = dataclasses.replace(c, damper_at_damper=d)
            new.append(c)
        return dataclasses.replace(self, corners=tuple(new))

    def with_vehicle(self, car):
        """A copy on another vehicle (same clicks or dampers at the damper)."""
        car = _check_vehicle(car)
        return dataclasses.replace(self, vehicle=car, corners=tuple(
            dataclasses.replace(c, vehicle=car) for c in self.corners))

    def with_model(self, axle, model, clicks=None):
        """A copy with another damper model on ``axle``, at ``clicks`` (default: its defaults)."""
        if self.mode != "clicks":
            raise DampvizError("with_model needs a clicks-mode setup")
        if axle not in ("front", "rear"):
            raise DampvizError(f"axle must be 'front' or 'rear', got {axle!r}")
        model = _check_model(model, axle)
        front = model if axle == "front" else self.front_model
        rear = model if axle == "rear" else self.rear_model
        kw = {c.corner: c.clicks for c in self.corners if c.axle != axle}
        kw.update({c: dict(clicks or {}) for c in CORNERS if AXLE_OF[c] == axle})
        return Setup.from_clicks(self.vehicle, front, rear, corners=kw)

    def reset(self, target="all"):
        """A copy with the model default clicks on ``target`` ("all", "front", "rear", a corner)."""
        if self.mode != "clicks":
            raise DampvizError("reset needs a clicks-mode setup")
        names = list(CORNERS) if target == "all" else _targets(target)
        kw = {c.corner: (c.model.default_clicks if c.corner in names else c.clicks)
              for c in self.corners}
        return Setup.from_clicks(self.vehicle, self.front_model, self.rear_model, corners=kw)

    # --- dict (JSON) -----------------------------------------------------------------------------
    def to_dict(self, include_models=True):
        """A JSON-safe dict that :meth:`from_dict` turns back into an equal setup.

        Parameters
        ----------
        include_models : bool
            True (default): each damper model's CSV text is embedded (a few kB), so the dict is
            self-contained; False: models are referenced by file name, model name and SHA-256 and
            :meth:`from_dict` needs a ``models=`` resolver (as :meth:`from_csv`).
        """
        models = {}
        for axle in ("front", "rear"):
            m = self.model(axle)
            if m is None:
                models[axle] = None
                continue
            models[axle] = {"file": m.source, "name": m.name, "sha256": m.content_hash}
            if include_models:
                models[axle]["text"] = m.text
        corners = {}
        for c in self.corners:
            if c.clicks is None:
                corners[c.corner] = {"damper_at_damper": dict(zip(
                    ("c_ls_bump", "c_hs_bump", "c_ls_rebound", "c_hs_rebound", "v_knee_bump",
                     "v_knee_rebound"), c.damper_at_damper.params()))}
            else:
                corners[c.corner] = {"clicks": {a: int(c.clicks[a]) for a in ADJUSTERS}}
        return {"dampviz_setup": DICT_VERSION, "mode": self.mode,
                "vehicle": self.vehicle.to_dict(), "models": models, "corners": corners}

    def to_json(self, include_models=True):
        """:meth:`to_dict` as JSON text."""
        return json.dumps(self.to_dict(include_models=include_models))

    @classmethod
    def from_dict(cls, data, models=None, allow_model_mismatch=False):
        """Rebuild a setup from :meth:`to_dict` output.

        Embedded model text is used as is (its hash is checked). Models given by reference are
        resolved through ``models`` as in :meth:`from_csv`.
        """
        src = "setup dict"
        if not isinstance(data, Mapping):
            raise DampvizError(f"{src}: must be a dict, got {type(data).__name__}")
        if data.get("dampviz_setup") != DICT_VERSION:
            raise DampvizError(f"{src}: field 'dampviz_setup' must be {DICT_VERSION}, got "
                               f"{data.get('dampviz_setup')!r}")
        for key in ("mode", "vehicle", "models", "corners"):
            if key not in data:
                raise DampvizError(f"{src}: missing field {key!r}")
        car = Vehicle.from_dict(data["vehicle"], source=f"{src} field 'vehicle'")
        mode = data["mode"]
        corners = data["corners"]
        if not isinstance(corners, Mapping) or set(corners) != set(CORNERS):
            raise DampvizError(f"{src}: field 'corners' must have exactly the corners "
                               f"{list(CORNERS)}, got {sorted(corners) if isinstance(corners, Mapping) else corners!r}")
        if mode == "direct":
            dampers = {}
            for c in CORNERS:
                d = corners[c].get("damper_at_damper") if isinstance(corners[c], Mapping) else None
                if not isinstance(d, Mapping):
                    raise DampvizError(f"{src}: corners.{c}: missing field 'damper_at_damper'")
                try:
                    dampers[c] = Damper(**d)
                except TypeError as exc:
                    raise DampvizError(f"{src}: corners.{c}.damper_at_damper: {exc}") from None
            return cls.direct(car, dampers["FL"], dampers["RL"], corners=dampers)
        if mode != "clicks":
            raise DampvizError(f"{src}: field 'mode' must be 'clicks' or 'direct', got {mode!r}")
        resolved = {}
        for axle in ("front", "rear"):
            ref = data["models"].get(axle) if isinstance(data["models"], Mapping) else None
            if not isinstance(ref, Mapping):
                raise DampvizError(f"{src}: models.{axle}: missing model reference")
            if ref.get("text") is not None:
                m = DamperModel.from_csv_text(ref["text"], source=ref.get("file") or "setup dict")
                if ref.get("sha256") and m.content_hash != ref["sha256"] \
                        and not allow_model_mismatch:
                    raise DampvizError(f"{src}: models.{axle}: the embedded model text does not "
                                       f"match its sha256 {ref['sha256']}")
                resolved[axle] = m
            else:
                resolved[axle], _ = _resolve_model(axle, ref.get("file", ""), ref.get("name", ""),
                                                   ref.get("sha256", ""), models,
                                                   allow_model_mismatch, src)
                if resolved[axle] is None:
                    raise DampvizError(f"{src}: models.{axle}: damper model "
                                       f"{ref.get('file')!r} is not available")
        kw = {}
        for c in CORNERS:
            k = corners[c].get("clicks") if isinstance(corners[c], Mapping) else None
            if not isinstance(k, Mapping):
                raise DampvizError(f"{src}: corners.{c}: missing field 'clicks'")
            kw[c] = dict(k)
        return cls.from_clicks(car, resolved["front"], resolved["rear"], corners=kw)

    @classmethod
    def from_json(cls, text, models=None, allow_model_mismatch=False):
        """:meth:`from_dict` of JSON text."""
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise DampvizError(f"setup JSON: line {exc.lineno}, column {exc.colno}: {exc.msg}") \
                from None
        return cls.from_dict(data, models=models, allow_model_mismatch=allow_model_mismatch)

    # --- setup sheet CSV -----------------------------------------------------------------------
    def to_csv(self, path=None, results=None, notes="", created_utc=None):
        """Write the setup sheet (module docstring) and return its text.

        Parameters
        ----------
        path : str or Path, optional
            File to write; only the text is returned if None.
        results : dict, optional
            Analysis results, one ``result_<label>`` column each. ``label`` -> a scalar (same on
            every corner), {"front": .., "rear": ..} or {corner: ..}; numbers or text. Put units
            and the method in the labels, e.g. ``{"R": {"front": 2.11, "rear": 3.49},
            "R_method": "thesis", "cpl_n": 1234.5, "hist_ls_bump_pct": {"FL": 20.1, ...}}``
            (:func:`histogram_result_columns` builds the histogram ones).
        notes : str
            Free text (may span lines).
        created_utc : datetime or str, optional
            Time stamp; default now (UTC).
        """
        if created_utc is None:
            created_utc = datetime.now(timezone.utc)
        if isinstance(created_utc, datetime):
            created_utc = created_utc.astimezone(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
        res_cols = _result_columns(results)
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\r\n")
        w.writerow(["dampviz_setup_sheet", SHEET_VERSION])
        w.writerow(["vehicle", _text_out(self.vehicle.name)])
        w.writerow(["mode", self.mode])
        w.writerow(["created_utc", str(created_utc)])
        w.writerow(["notes", _text_out(str(notes))])
        for axle in ("front", "rear"):
            m = self.model(axle)
            w.writerow([f"{axle}_model", "" if m is None else _text_out(m.name)])
            w.writerow([f"{axle}_model_file", "" if m is None else _text_out(m.source)])
            w.writerow([f"{axle}_model_sha256", "" if m is None else m.content_hash])
        for key, value in self.vehicle.to_dict().items():
            if key == "schema_version":
                continue
            if key == "name":
                continue       # the 'vehicle' row
            w.writerow([f"vehicle.{key}", "" if value is None else repr(float(value))])
        w.writerow([])
        w.writerow(list(SHEET_COLUMNS) + [f"result_{k}" for k in res_cols])
        for c in self.corners:
            d, wh, z = c.damper_at_damper, c.damper_at_wheel, c.damping_ratios
            clicks = ["" if c.clicks is None else str(int(c.clicks[a])) for a in ADJUSTERS]
            row = ([c.corner, c.axle] + clicks
                   + [repr(d.coefficient(a)) for a in ADJUSTERS]
                   + [repr(wh.coefficient(a)) for a in ADJUSTERS]
                   + [repr(d.v_knee_bump), repr(d.v_knee_rebound), repr(wh.v_knee_bump),
                      repr(wh.v_knee_rebound), repr(float(c.mr)), repr(float(c.k_wheel_n_m))]
                   + [repr(float(z[a])) for a in ADJUSTERS]
                   + [_cell_out(res_cols[k][c.corner]) for k in res_cols])
            w.writerow(row)
        text = buf.getvalue()
        if path is not None:
            enc = "utf-8" if text.isascii() else "utf-8-sig"
            try:
                with open(path, "w", encoding=enc, newline="") as fh:
                    fh.write(text)
            except OSError as exc:
                raise DampvizError(f"{path}: cannot write setup sheet ({exc.strerror})") from None
        return text

    @classmethod
    def from_csv(cls, path, models=None, allow_model_mismatch=False):
        """Read a setup sheet; see :func:`read_setup_sheet` (this returns only the setup)."""
        return read_setup_sheet(path, models=models,
                                allow_model_mismatch=allow_model_mismatch).setup

    @classmethod
    def from_csv_text(cls, text, source="setup.csv", models=None, allow_model_mismatch=False):
        """Read setup sheet text (an upload); see :func:`read_setup_sheet_text`."""
        return read_setup_sheet_text(text, source=source, models=models,
                                     allow_model_mismatch=allow_model_mismatch).setup


# --- results columns ----------------------------------------------------------------------------
def histogram_result_columns(histograms, prefix="hist"):
    """Result columns for :meth:`Setup.to_csv` from damper histograms.

    Parameters
    ----------
    histograms : mapping
        corner -> histogram result with ``ls_bump_pct``, ``ls_rebound_pct``, ``hs_bump_pct`` and
        ``hs_rebound_pct`` [%] (as :func:`dampviz.damper_histogram` returns).
    prefix : str
        Label prefix.

    Returns
    -------
    dict
        ``{"hist_ls_bump_pct": {corner: value}, ...}``.
    """
    out = {}
    for zone in ("ls_bump", "hs_bump", "ls_rebound", "hs_rebound"):
        out[f"{prefix}_{zone}_pct"] = {c: float(getattr(h, f"{zone}_pct"))
                                       for c, h in histograms.items()}
    return out


def _result_columns(results):
    if results is None:
        return {}
    if not isinstance(results, Mapping):
        raise DampvizError(f"results must be a dict label -> value, got {type(results).__name__}")
    cols = {}
    for label, value in results.items():
        if not isinstance(label, str) or not label or any(ch in label for ch in ",\"\r\n"):
            raise DampvizError(f"result label must be a non-empty string without commas, quotes "
                               f"or line breaks, got {label!r}")
        if isinstance(value, Mapping):
            keys = set(value)
            if keys <= {"front", "rear"}:
                per = {c: value.get(AXLE_OF[c]) for c in CORNERS}
            elif keys <= set(CORNERS):
                per = {c: value.get(c) for c in CORNERS}
            else:
                raise DampvizError(f"results[{label!r}]: keys must be 'front'/'rear' or corners "
                                   f"{list(CORNERS)}, got {sorted(keys, key=str)}")
        else:
            per = {c: value for c in CORNERS}
        for c, v in per.items():
            if v is not None and not isinstance(v, (str, int, float, np.integer, np.floating)):
                raise DampvizError(f"results[{label!r}] for {c}: must be a number or text, got "
                                   f"{type(v).__name__}")
        cols[label] = per
    return cols


def _cell_out(v):
    if v is None:
        return ""
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v))
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    return _text_out(v)


def _text_out(s):
    return "'" + s if s[:1] in ("=", "+", "-", "@") else s


def _text_in(s):
    return s[1:] if s[:1] == "'" and s[1:2] in ("=", "+", "-", "@") else s


# --- reading a sheet -------------------------------------------------------------------------------
@dataclass(frozen=True)
class SetupSheet:
    """A setup sheet as read: the setup and the sheet's own metadata.

    Attributes
    ----------
    setup : Setup
    notes : str
    created_utc : str
    results : dict
        label -> {corner: float, str or None} of the ``result_*`` columns.
    source : str
        File name.
    warnings : tuple of str
        What an ``allow_model_mismatch`` override changed.
    """

    setup: Setup
    notes: str
    created_utc: str
    results: dict
    source: str
    warnings: tuple = ()


def read_setup_sheet(path, models=None, allow_model_mismatch=False):
    """Read a setup sheet file written by :meth:`Setup.to_csv`.

    Parameters
    ----------
    path : str or Path
    models : None, str, Path, mapping or iterable of DamperModel
        Where to find the damper models the sheet names: None = the shipped ``data/dampers``;
        a directory; a mapping (file name or model name) -> DamperModel (or a path to one);
        or DamperModels. A model is matched by file name, then by model name, and must have the
        sheet's SHA-256.
    allow_model_mismatch : bool
        Override: a model whose hash differs is used anyway with the sheet's clicks (its
        coefficients, not the sheet's, then apply); if a model is missing, the sheet is read in
        direct mode from its damper-side columns. Each override is listed in ``warnings``.

    Returns
    -------
    SetupSheet

    Raises
    ------
    DampvizError
        Naming the file, line and field: not a setup sheet, missing columns, unknown or missing
        corners, non-numeric values, clicks out of range, derived columns inconsistent with the
        damper-side ones, a model not available or with another hash (without the override).
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise DampvizError(f"{path}: cannot read setup sheet ({exc.strerror})") from None
    return read_setup_sheet_text(_decode(data, path.name), source=path.name, models=models,
                                 allow_model_mismatch=allow_model_mismatch)


def _float_cell(text, source, line, field, unit, allow_empty=False):
    return _number(text, source, line, field, unit, allow_empty=allow_empty, label="field")


def _parse_result(text):
    if text == "":
        return None
    try:
        return float(text)
    except ValueError:
        return _text_in(text)


def _model_candidates(models):
    """Yield (key, loader) pairs; loader() -> DamperModel."""
    if models is None or isinstance(models, (str, Path)):
        files = DamperModel.available(models)
        return [(name, (lambda p=p: DamperModel.from_csv(p))) for name, p in files.items()]
    if isinstance(models, DamperModel):
        models = [models]
    if isinstance(models, Mapping):
        out = []
        for key, value in models.items():
            if isinstance(value, DamperModel):
                out.append((key, (lambda v=value: v)))
            elif isinstance(value, (str, Path)):
                out.append((key, (lambda v=value: DamperModel.from_csv(v))))
            else:
                raise DampvizError(f"models[{key!r}] must be a DamperModel or a path, got "
                                   f"{type(value).__name__}")
        return out
    out = []
    for value in models:
        if not isinstance(value, DamperModel):
            raise DampvizError(f"models must hold DamperModels, got {type(value).__name__}")
        out.append((value.source, (lambda v=value: v)))
    return out


def _resolve_model(axle, file_name, model_name, sha, models, allow_mismatch, where):
    """Find the model; returns (model or None, warning or None). None only with the override."""
    cands = _model_candidates(models)
    chosen = None
    for key, load in cands:                       # 1. by file name (the key)
        if key == file_name:
            chosen = load()
            break
    if chosen is None:                            # 2. by model name, or the model's own file
        for key, load in cands:
            if key == model_name:
                chosen = load()
                break
            try:
                m = load()
            except DampvizError:
                continue                          # a broken file elsewhere in the directory
            if m.name == model_name or m.source == file_name:
                chosen = m
                break
    if chosen is None:
        msg = (f"{where}: {axle} damper model {model_name!r} (file {file_name!r}, sha256 "
               f"{sha[:12]}...) is not available")
        if allow_mismatch:
            return None, msg + "; read in direct mode from the sheet's damper-side columns"
        raise DampvizError(msg + "; load it, pass models=..., or allow_model_mismatch=True to "
                                 "read the sheet's coefficients in direct mode")
    if chosen.content_hash != sha:
        msg = (f"{where}: {axle} damper model {model_name!r} (file {file_name!r}) differs from "
               f"the one the sheet was written with: sha256 {chosen.content_hash[:12]}... "
               f"instead of {sha[:12]}...")
        if not allow_mismatch:
            raise DampvizError(msg + "; pass allow_model_mismatch=True to use it anyway")
        return chosen, msg + "; used anyway with the sheet's clicks"
    return chosen, None


def _close(a, b):
    return math.isclose(a, b, rel_tol=_RTOL, abs_tol=1e-12)


def read_setup_sheet_text(text, source="setup.csv", models=None, allow_model_mismatch=False):
    """Parse setup sheet text; see :func:`read_setup_sheet`. Errors name ``source``."""
    if isinstance(text, bytes):
        text = _decode(text, source)
    header, (hline, cols), rows = read_csv_blocks(normalise_text(text), source)
    check_format_line(header, source, "dampviz_setup_sheet", SHEET_VERSION, "a setup sheet")
    meta, vfields = {}, {}
    known = {"vehicle", "mode", "created_utc", "notes"} | {
        f"{a}_model{s}" for a in ("front", "rear") for s in ("", "_file", "_sha256")}
    vnames = {f.name for f in dataclasses.fields(Vehicle)} - {"name"}
    for line, key, value in header[1:]:
        if key.startswith("vehicle."):
            fname = key[len("vehicle."):]
            if fname not in vnames:
                raise DampvizError(f"{source}: line {line}: unknown vehicle field {fname!r}")
            target = vfields
        elif key in known:
            fname, target = key, meta
        else:
            raise DampvizError(f"{source}: line {line}: unknown header field {key!r}")
        if fname in target:
            raise DampvizError(f"{source}: line {line}: duplicate header field {key!r}")
        target[fname] = (line, value)
    for key in ("vehicle", "mode"):
        if key not in meta:
            raise DampvizError(f"{source}: missing header field {key!r}")
    # vehicle
    vdict = {"schema_version": VEHICLE_SCHEMA_VERSION, "name": _text_in(meta["vehicle"][1])}
    for fname, (line, value) in vfields.items():
        vdict[fname] = _float_cell(value.strip(), source, line, f"vehicle.{fname}", "SI",
                                   allow_empty=True)
    try:
        car = Vehicle.from_dict(vdict, source=f"{source}: vehicle block")
    except DampvizError as exc:
        msg = str(exc)
        for fname, (line, _) in vfields.items():
            if f"'{fname}'" in msg:
                msg = msg.replace(f"{source}: vehicle block", f"{source}: line {line} "
                                  f"(vehicle.{fname})", 1)
                break
        raise DampvizError(msg) from None
    mode_line, mode = meta["mode"][0], meta["mode"][1].strip()
    if mode not in ("clicks", "direct"):
        raise DampvizError(f"{source}: line {mode_line}, field 'mode': must be 'clicks' or "
                           f"'direct', got {mode!r}")
    # table
    missing = [c for c in SHEET_COLUMNS if c not in cols]
    if missing:
        raise DampvizError(f"{source}: line {hline}: missing column(s) {missing}")
    dup = sorted({c for c in cols if cols.count(c) > 1})
    if dup:
        raise DampvizError(f"{source}: line {hline}: duplicate column(s) {dup}")
    unknown = [c for c in cols if c not in SHEET_COLUMNS and not c.startswith("result_")]
    if unknown:
        raise DampvizError(f"{source}: line {hline}: unknown column(s) {unknown} (analysis "
                           f"results go in result_<label> columns)")
    res_labels = [c for c in cols if c.startswith("result_")]
    table = {}
    for line, cells in rows:
        if len(cells) > len(cols) and any(cells[len(cols):]):
            raise DampvizError(f"{source}: line {line}: {len(cells)} fields, the header has "
                               f"{len(cols)}")
        cells = cells + [""] * (len(cols) - len(cells))
        row = dict(zip(cols, cells))
        corner = row["corner"]
        if corner not in CORNERS:
            raise DampvizError(f"{source}: line {line}, field 'corner': unknown corner "
                               f"{corner!r}; use {list(CORNERS)}")
        if corner in table:
            raise DampvizError(f"{source}: line {line}, field 'corner': duplicate corner "
                               f"{corner} (first on line {table[corner][0]})")
        if row["axle"] != AXLE_OF[corner]:
            raise DampvizError(f"{source}: line {line}, field 'axle': {corner} is on the "
                               f"{AXLE_OF[corner]} axle, got {row['axle']!r}")
        table[corner] = (line, row)
    absent = [c for c in CORNERS if c not in table]
    if absent:
        last = rows[-1][0] if rows else hline
        raise DampvizError(f"{source}: line {last}, field 'corner': missing corner row(s) "
                           f"{absent} (the corner table of line {hline} ends here)")
    # models
    warnings = []
    resolved = {}
    if mode == "clicks":
        for axle in ("front", "rear"):
            f = meta.get(f"{axle}_model_file", (None, ""))[1]
            n = _text_in(meta.get(f"{axle}_model", (None, ""))[1])
            h = meta.get(f"{axle}_model_sha256", (None, ""))[1].strip()
            if not (f or n) or not h:
                raise DampvizError(f"{source}: clicks mode needs header fields {axle}_model, "
                                   f"{axle}_model_file and {axle}_model_sha256")
            m, warn = _resolve_model(axle, _text_in(f), n, h, models, allow_model_mismatch,
                                     source)
            resolved[axle] = m
            if warn:
                warnings.append(warn)
        if resolved["front"] is None or resolved["rear"] is None:
            mode = "direct"
    mismatch = any("differs" in w for w in warnings)
    # corners
    dampers, clicks = {}, {}
    for c in CORNERS:
        line, row = table[c]
        axle = AXLE_OF[c]
        vals = {col: _float_cell(row[col], source, line, col, "N*s/m")
                for col in _C_DAMPER_COLS}
        knees = {col: _float_cell(row[col], source, line, col, "m/s")
                 for col in _KNEE_DAMPER_COLS}
        given_clicks = [row[col] for col in _CLICK_COLS]
        if mode == "clicks":
            m = resolved[axle]
            k = {}
            for a, col in zip(ADJUSTERS, _CLICK_COLS):
                text_k = row[col]
                try:
                    value = int(text_k)
                except ValueError:
                    raise DampvizError(f"{source}: line {line}, field '{col}': {text_k!r} is not "
                                       f"an integer click") from None
                try:
                    k[a] = check_click(a, value, m.ranges[a])
                except DampvizError as exc:
                    raise DampvizError(f"{source}: line {line}, field '{col}': {exc} of model "
                                       f"{m.name!r}") from None
            clicks[c] = k
            d = m.damper(**k)
            if not mismatch:
                for a, col in zip(ADJUSTERS, _C_DAMPER_COLS):
                    if not _close(vals[col], d.coefficient(a)):
                        raise DampvizError(
                            f"{source}: line {line}, field '{col}': {vals[col]!r} N*s/m differs "
                            f"from {d.coefficient(a)!r} that model {m.name!r} gives at "
                            f"{a} click {k[a]}; in clicks mode the clicks rule")
                for col, kv in zip(_KNEE_DAMPER_COLS, (d.v_knee_bump, d.v_knee_rebound)):
                    if not _close(knees[col], kv):
                        raise DampvizError(f"{source}: line {line}, field '{col}': {knees[col]!r} "
                                           f"m/s differs from the model's knee {kv!r}")
        else:
            if any(given_clicks) and not resolved:
                bad = _CLICK_COLS[[bool(x) for x in given_clicks].index(True)]
                raise DampvizError(f"{source}: line {line}, field '{bad}': the sheet is in "
                                   f"direct mode, so the click columns must be empty")
            try:
                d = Damper(*(vals[col] for col in _C_DAMPER_COLS),
                           *(knees[col] for col in _KNEE_DAMPER_COLS))
            except DampvizError as exc:
                raise DampvizError(f"{source}: line {line}: {exc}") from None
        dampers[c] = d
        if not mismatch:           # after an accepted model change the sheet's values are stale
            _check_derived(source, line, row, d, car, axle)
    if mode == "clicks":
        setup = Setup.from_clicks(car, resolved["front"], resolved["rear"], corners=clicks)
    else:
        setup = Setup.direct(car, dampers["FL"], dampers["RL"], corners=dampers)
    results = {lab[len("result_"):]: {c: _parse_result(table[c][1][lab]) for c in CORNERS}
               for lab in res_labels}
    notes = _text_in(meta.get("notes", (None, ""))[1])
    return SetupSheet(setup=setup, notes=notes, created_utc=meta.get("created_utc", (0, ""))[1],
                      results=results, source=source, warnings=tuple(warnings))


def _check_derived(source, line, row, d, car, axle):
    """Every derived column must match what the damper-side values give (exact round trip)."""
    mr = car.mr(axle)
    wh = d.at_wheel(mr)
    cc = float(critical_damping_wheel(car, axle))
    expect = {}
    for a, cw, z in zip(ADJUSTERS, _C_WHEEL_COLS, _ZETA_COLS):
        expect[cw] = (wh.coefficient(a), "N*s/m")
        expect[z] = (wh.coefficient(a) / cc, "-")
    expect[_KNEE_WHEEL_COLS[0]] = (wh.v_knee_bump, "m/s")
    expect[_KNEE_WHEEL_COLS[1]] = (wh.v_knee_rebound, "m/s")
    expect["mr"] = (mr, "-")
    expect["k_wheel_n_m"] = (car.k_wheel(axle), "N/m")
    for col, (value, unit) in expect.items():
        got = _float_cell(row[col], source, line, col, unit)
        if not _close(got, value):
            raise DampvizError(f"{source}: line {line}, field '{col}': {got!r} {unit} is not "
                               f"consistent with the damper-side columns and the vehicle "
                               f"(expected {value!r}); edit the clicks / damper columns or the "
                               f"vehicle block instead")
