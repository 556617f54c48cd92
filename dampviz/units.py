"""Display units: SI (mm/s, N, N·s/m, N/mm, kg, mm) or imperial (in/s, lbf, lbf·s/in, lbf/in,
lb, in), car speeds in km/h or mph.

Everything inside dampviz is SI (m/s, N, N·s/m, N/m, kg, m); only what is shown or exported is
scaled. :func:`display` gives, for a quantity and a unit system, the factor from the SI value to
the shown value and the unit's label; :func:`to_display` and :func:`from_display` apply it.
The factors are exact (the inch is 0.0254 m, the pound-force 4.4482216152605 N, the pound
0.45359237 kg by definition).
"""

from __future__ import annotations

import numpy as np

from .errors import DampvizError

__all__ = ["M_PER_IN", "MM_PER_IN", "N_PER_LBF", "KG_PER_LB", "NS_M_PER_LBF_S_IN",
           "N_M_PER_LBF_IN", "M_PER_FT", "M_S_PER_MPH", "KMH_PER_MPH", "SYSTEMS", "QUANTITIES", "display", "label", "to_display",
           "from_display", "check_system"]

#: one inch [m] (exact)
M_PER_IN = 0.0254
#: one inch [mm] (exact)
MM_PER_IN = 25.4
#: one pound-force [N] (exact: 0.45359237 kg * 9.80665 m/s2)
N_PER_LBF = 4.4482216152605
#: one pound (mass) [kg] (exact)
KG_PER_LB = 0.45359237
#: one foot [m] (exact)
M_PER_FT = 0.3048
#: one mile per hour [m/s] (exact: 1609.344 m per hour)
M_S_PER_MPH = 0.44704
#: one mile per hour [km/h] (exact)
KMH_PER_MPH = 1.609344
#: one lbf·s/in [N·s/m]
NS_M_PER_LBF_S_IN = N_PER_LBF / M_PER_IN
#: one lbf/in [N/m]
N_M_PER_LBF_IN = N_PER_LBF / M_PER_IN

#: the unit systems of the switch
SYSTEMS = ("si", "imperial")

#: quantity -> {system: (shown value per SI value, unit label)}; SI values are m/s, N, N·s/m,
#: N/m, kg, m
QUANTITIES = {
    "velocity": {"si": (1000.0, "mm/s"), "imperial": (1.0 / M_PER_IN, "in/s")},
    "force": {"si": (1.0, "N"), "imperial": (1.0 / N_PER_LBF, "lbf")},
    "damping": {"si": (1.0, "N·s/m"), "imperial": (1.0 / NS_M_PER_LBF_S_IN, "lbf·s/in")},
    "spring_rate": {"si": (1e-3, "N/mm"), "imperial": (1.0 / N_M_PER_LBF_IN, "lbf/in")},
    "mass": {"si": (1.0, "kg"), "imperial": (1.0 / KG_PER_LB, "lb")},
    "length": {"si": (1000.0, "mm"), "imperial": (1.0 / M_PER_IN, "in")},
    "speed": {"si": (3.6, "km/h"), "imperial": (1.0 / M_S_PER_MPH, "mph")},
    "distance": {"si": (1.0, "m"), "imperial": (1.0 / M_PER_FT, "ft")},
}


def check_system(units):
    """``units`` if it is "si" or "imperial", else DampvizError."""
    if units not in SYSTEMS:
        raise DampvizError(f"units must be 'si' or 'imperial', got {units!r}")
    return units


def display(quantity, units="si"):
    """Factor and label of a quantity shown in a unit system.

    Parameters
    ----------
    quantity : {"velocity", "force", "damping", "spring_rate", "mass", "length", "speed", "distance"}
        What is shown; its SI value is in m/s, N, N·s/m, N/m, kg, m, m/s or m ("speed": a car's
        speed, shown in km/h or mph; "velocity": a damper's, in mm/s or in/s; "length": a
        suspension's, in mm or in; "distance": along or across a track, in m or ft).
    units : {"si", "imperial"}

    Returns
    -------
    (float, str)
        (shown value per SI value [shown unit / SI unit], the shown unit's label), e.g.
        ``display("velocity", "imperial")`` -> (39.37..., "in/s"): 0.0254 m/s shows 1 in/s.
    """
    if quantity not in QUANTITIES:
        raise DampvizError(f"unknown display quantity {quantity!r}; one of {sorted(QUANTITIES)}")
    return QUANTITIES[quantity][check_system(units)]


def label(quantity, units="si"):
    """The unit label of a quantity in a unit system (e.g. "in/s")."""
    return display(quantity, units)[1]


def _out(x):
    return float(x) if np.ndim(x) == 0 else x


def to_display(value_si, quantity, units="si"):
    """An SI value in the shown unit.

    Parameters
    ----------
    value_si : float or array_like
        The value in SI [m/s, N, N·s/m, N/m, kg or m, after ``quantity``].
    quantity, units : str
        As :func:`display`.

    Returns
    -------
    float or ndarray
        The value in the shown unit [mm/s or in/s, N or lbf, ...].
    """
    return _out(np.asarray(value_si, dtype=float) * display(quantity, units)[0])


def from_display(value_shown, quantity, units="si"):
    """A shown value back in SI (inverse of :func:`to_display`).

    Parameters
    ----------
    value_shown : float or array_like
        The value in the shown unit [mm/s or in/s, N or lbf, ...].
    quantity, units : str
        As :func:`display`.

    Returns
    -------
    float or ndarray
        The value in SI [m/s, N, N·s/m, N/m, kg or m].
    """
    return _out(np.asarray(value_shown, dtype=float) / display(quantity, units)[0])
