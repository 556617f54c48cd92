"""A finished figure in the units of the units switch (``radio-units``).

The figure builders draw in SI display units (mm/s, N, N·s/m); :func:`in_units` rescales a
built figure's x / y (/ z) values, the shapes and annotations placed in data coordinates, the
axis titles and the hover templates to imperial (in/s, lbf, lbf·s/in), with the exact factors of
:mod:`dampviz.units`. In SI it returns the figure untouched. Text with numbers written into it
(titles, subtitles) is not rewritten here: the callers build it in the chosen units.
"""

from __future__ import annotations

import re

import numpy as np

from dampviz.units import check_system, display

#: display quantity -> (its SI display unit on the figures, SI display value per SI value,
#: extra decimals of a hovered value in imperial)
_SI_SHOWN = {"velocity": ("mm/s", 1000.0, 2), "force": ("N", 1.0, 0),
             "damping": ("N·s/m", 1.0, 1), "spring_rate": ("N/mm", 1e-3, 0)}
#: a unit label as a whole word (not inside "N·s/m", "Nowlan" or "kN")
_WORD = r"(?<![\w·/]){}(?![\w·/])"


def factor(quantity, units):
    """(imperial per SI-display value, SI label, imperial label) of a quantity shown as
    :data:`_SI_SHOWN` says (e.g. velocity: in/s per mm/s)."""
    si_label, si_scale, _ = _SI_SHOWN[quantity]
    f, label = display(quantity, units)
    return f / si_scale, si_label, label


def relabel(text, quantities, units):
    """``text`` with the SI labels of ``quantities`` replaced by those of ``units``."""
    if not text or units == "si":
        return text
    for q in sorted(quantities, key=lambda q: -len(_SI_SHOWN[q][0])):   # N·s/m before N
        _, si_label, label = factor(q, units)
        text = re.sub(_WORD.format(re.escape(si_label)), label, text)
    return text


def _hover(text, axes, units):
    """A hover template with the imperial labels, and more decimals where a value got small."""
    if not text:
        return text
    for letter, q in axes.items():
        extra = _SI_SHOWN[q][2]
        if extra:
            text = re.sub(r"%\{" + letter + r":\.(\d)f\}",
                          lambda m: "%{" + letter + f":.{int(m.group(1)) + extra}f" + "}", text)
    return relabel(text, set(axes.values()), units)


def _scaled(values, f):
    if values is None or isinstance(values, str):
        return values
    a = np.asarray(values, dtype=float) * f
    return a.tolist() if isinstance(values, (list, tuple)) else a


def in_units(fig, units, x=None, y=None, z=None):
    """``fig`` (a :class:`style.Figure` or plain dict) in ``units``.

    Parameters
    ----------
    fig : dict
        {"data": [...], "layout": {...}}, drawn in SI display units.
    units : {"si", "imperial"}
    x, y, z : str, optional
        The display quantity ("velocity", "force", "damping", "spring_rate") of the first x
        axis, the first y axis and of contour z values; None: left as it is.

    Returns
    -------
    dict
        The same figure object, rescaled in place (SI: untouched).
    """
    if check_system(units) == "si" or not (x or y or z):
        return fig
    axes = {k: q for k, q in (("x", x), ("y", y), ("z", z)) if q}
    f = {k: factor(q, units)[0] for k, q in axes.items()}
    for tr in fig["data"]:
        on = {"x": tr.get("xaxis", "x") == "x", "y": tr.get("yaxis", "y") == "y", "z": True}
        for k in axes:
            if on[k] and k in tr:
                tr[k] = _scaled(tr[k], f[k])
        if "hovertemplate" in tr:
            tr["hovertemplate"] = _hover(tr["hovertemplate"], axes, units)
    lay = fig["layout"]
    for k, name in (("x", "xaxis"), ("y", "yaxis")):
        ax = lay.get(name)
        if k in axes and isinstance(ax, dict):
            title = ax.get("title")
            if isinstance(title, dict) and title.get("text"):
                ax["title"] = dict(title, text=relabel(title["text"], {axes[k]}, units))
            if isinstance(ax.get("range"), (list, tuple)):
                ax["range"] = _scaled(ax["range"], f[k])
    for item in list(lay.get("shapes") or []) + list(lay.get("annotations") or []):
        for k in ("x", "y"):
            if k in axes and item.get(f"{k}ref") == k:
                for key in (f"{k}0", f"{k}1", k):
                    if isinstance(item.get(key), (int, float)):
                        item[key] = item[key] * f[k]
    return fig


def num(value, quantity, units, decimals=0):
    """A value [its SI display unit, :data:`_SI_SHOWN`] as text in ``units`` (no label): in
    imperial with the quantity's extra decimals (3000 N·s/m -> "17.1" lbf·s/in)."""
    if check_system(units) == "si":
        return f"{value:.{decimals}f}"
    return f"{value * factor(quantity, units)[0]:.{decimals + _SI_SHOWN[quantity][2]}f}"
