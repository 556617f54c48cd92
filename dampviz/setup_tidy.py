"""The tidy setup table: one long table, one row per setup, corner and adjuster, that ``pd.read_csv`` reads as is.

The exact setup sheet (:meth:`dampviz.Setup.to_csv`) holds several blocks in one file, so that it
reads back into the very setup; this table is the other export, for pandas, a spreadsheet's
pivot table or a plot: a single header row and one row per (setup, corner, adjuster), the current
setup first and then every pinned baseline. ``pd.read_csv(path)`` gives :data:`TIDY_COLUMNS`
with these meanings:

===============  ====================================================================
column           meaning
===============  ====================================================================
``slot``         which setup the row belongs to: ``current`` (the one on the sliders) or
                 the baseline slot ``A``, ``B`` or ``C``
``corner``       ``FL``, ``FR``, ``RL``, ``RR``
``axle``         ``front`` or ``rear``
``adjuster``     ``ls_bump``, ``hs_bump``, ``ls_rebound``, ``hs_rebound``
``clicks``       the adjuster's click, counted from fully closed (0 = hardest); empty for a
                 setup typed as coefficients (direct mode)
``c_at_damper``  the zone's damping coefficient at the damper, in ``unit``
``c_at_wheel``   the same at the wheel, c_at_damper * MR^2 (eq. 1.5), in ``unit``
``unit``         ``N·s/m`` (SI) or ``lbf·s/in`` (imperial) for both coefficients
``zeta``         the zone's damping ratio at the wheel, eq. 1.3 (dimensionless)
===============  ====================================================================

Coefficients are rounded to 0.1 N·s/m (0.001 lbf·s/in), zeta to 3 decimals. The file is UTF-8
with a BOM (Excel then reads "N·s/m" right; pandas skips the BOM), ``,`` between cells, ``.``
decimals and CRLF line ends.
"""

from __future__ import annotations

import io

import pandas as pd

from . import units as _units
from .damper import ADJUSTERS, AXLE_OF
from .errors import DampvizError

__all__ = ["TIDY_COLUMNS", "TIDY_SLOTS", "tidy_setup_table", "write_setup_tidy_csv"]

#: The tidy table's columns, in order (see the module docstring).
TIDY_COLUMNS = ("slot", "corner", "axle", "adjuster", "clicks", "c_at_damper", "c_at_wheel",
                "unit", "zeta")
#: The values of ``slot``: the current setup, then the baseline slots.
TIDY_SLOTS = ("current", "A", "B", "C")
#: decimal places of the coefficients per unit system, and of zeta
_C_DECIMALS = {"si": 1, "imperial": 3}
_ZETA_DECIMALS = 3


def _check_setup(s, what):
    # what the table reads of a setup (dampviz.Setup has it); checked by shape rather than by
    # importing Setup, so that setup.py -> setup_tidy.py stays a one-way arrow
    if not all(hasattr(s, name) for name in ("corners", "readout", "with_clicks", "dampers_at_wheel")):
        raise DampvizError(f"{what} must be a Setup, got {type(s).__name__}")
    return s


def tidy_setup_table(setup, baselines=None, units="si") -> pd.DataFrame:
    """The setup (and its baselines) as one long table, one row per slot, corner and adjuster.

    Parameters
    ----------
    setup : Setup
        The current setup (``slot`` "current").
    baselines : dict, optional
        ``{"A": Setup, "B": .., "C": ..}``: the pinned baselines (keys among "A", "B", "C"; a
        None value, an empty slot, is left out), after the current setup in slot order.
    units : {"si", "imperial"}
        The coefficients in N·s/m or lbf·s/in (named in the ``unit`` column).

    Returns
    -------
    pandas.DataFrame
        Columns :data:`TIDY_COLUMNS`; 16 rows per setup. ``clicks`` is an integer column
        (pandas' nullable ``Int64``, empty in direct mode).
    """
    _check_setup(setup, "setup")
    units = _units.check_system(units)
    factor, unit = _units.display("damping", units)
    bases = {} if baselines is None else baselines
    if not isinstance(bases, dict):
        raise DampvizError(f"baselines must be a dict slot -> Setup, got {type(bases).__name__}")
    bad = [k for k in bases if k not in TIDY_SLOTS[1:]]
    if bad:
        raise DampvizError(f"baseline slots must be among {list(TIDY_SLOTS[1:])}, got {bad!r}")
    slots = [("current", setup)] + [(k, _check_setup(bases[k], f"baselines[{k!r}]"))
                                     for k in TIDY_SLOTS[1:] if bases.get(k) is not None]
    rows = []
    d = _C_DECIMALS[units]
    for slot, s in slots:
        for cs in s.corners:
            ro = cs.readout()
            for a in ADJUSTERS:
                r = ro[a]
                rows.append((slot, cs.corner, AXLE_OF[cs.corner], a, r.click,
                             round(r.c_damper_ns_m * factor, d), round(r.c_wheel_ns_m * factor, d),
                             unit, round(r.zeta, _ZETA_DECIMALS)))
    df = pd.DataFrame(rows, columns=list(TIDY_COLUMNS))
    df["clicks"] = df["clicks"].astype("Int64")
    return df


def write_setup_tidy_csv(setup, path_or_buffer=None, baselines=None, units="si") -> str:
    """Write :func:`tidy_setup_table` as CSV (UTF-8 with a BOM, CRLF) and return its text.

    Parameters
    ----------
    setup, baselines, units
        As :func:`tidy_setup_table`.
    path_or_buffer : str, Path or text buffer, optional
        Where to write; only the text is returned if None.

    Returns
    -------
    str
        The CSV text, starting with the BOM character U+FEFF.
    """
    df = tidy_setup_table(setup, baselines=baselines, units=units)
    buf = io.StringIO()
    df.to_csv(buf, index=False, lineterminator="\r\n")
    text = "\ufeff" + buf.getvalue()
    if path_or_buffer is None:
        return text
    if hasattr(path_or_buffer, "write"):
        path_or_buffer.write(text)
        return text
    try:
        with open(path_or_buffer, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
    except OSError as exc:
        raise DampvizError(f"{path_or_buffer}: cannot write the tidy setup CSV "
                           f"({exc.strerror})") from None
    return text
