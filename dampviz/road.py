"""Road displacement power spectral densities: Tamboli's exponential PSD (eq. 4.2) and ISO 8608 classes.

All PSDs are one-sided, in m^2/Hz of temporal frequency (ISO 8608 spatial PSDs in m^3, i.e.
m^2 per cycle/m). Band mean-squares are exact integrals (eq. 4.4), not Riemann sums.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import DampvizError

__all__ = ["RoadPSD", "road_psd", "iso8608_spatial_psd", "ISO8608_CLASSES", "TAMBOLI_PRESETS"]

# Table 4-1 (a [m^2/Hz], b [s]), plus the Appendix B script's a = 46.85e-4 (NOTES.md)
TAMBOLI_PRESETS = {
    "highway": (4.85e-4, 0.19),
    "city": (23.0244e-4, 0.213),
    "thesis-script": (46.85e-4, 0.19),
}

# ISO 8608 Gd(n0) [m^3] at n0 = 0.1 cycles/m, waviness w = 2
ISO8608_CLASSES = {cls: 16e-6 * 4.0 ** i for i, cls in enumerate("ABCDEFGH")}
ISO8608_N0 = 0.1            # [cycles/m]
ISO8608_N_MIN = 0.011       # [cycles/m]
ISO8608_N_MAX = 2.83        # [cycles/m]


def _class(road_class):
    key = str(road_class).upper()
    if key not in ISO8608_CLASSES:
        raise DampvizError(f"ISO 8608 road_class must be one of A-H, got {road_class!r}")
    return key


def iso8608_spatial_psd(n_cyc_m, road_class):
    """ISO 8608 spatial displacement PSD Gd(n) = Gd(n0)*(n/n0)^-2 [m^3].

    Parameters
    ----------
    n_cyc_m : float or ndarray
        Spatial frequency [cycles/m].
    road_class : str
        "A" ... "H" (Gd(n0) = 16, 64, ..., 262144 x 1e-6 m^3).

    Returns
    -------
    float or ndarray
        Gd(n) [m^3]; zero outside the standard's band 0.011 <= n <= 2.83 cycles/m.
    """
    g0 = ISO8608_CLASSES[_class(road_class)]
    n = np.asarray(n_cyc_m, dtype=float)
    inside = (n >= ISO8608_N_MIN) & (n <= ISO8608_N_MAX)
    with np.errstate(divide="ignore"):
        out = np.where(inside, g0 * (np.where(inside, n, 1.0) / ISO8608_N0) ** -2, 0.0)
    return float(out) if out.ndim == 0 else out


@dataclass(frozen=True)
class RoadPSD:
    """A road displacement PSD in temporal frequency.

    Attributes
    ----------
    name : str
        Preset name ("highway", "city", "thesis-script") or "iso8608".
    kind : {"tamboli", "iso8608"}
    a : float
        Tamboli roughness coefficient [m^2/Hz] (NaN for ISO).
    b : float
        Tamboli wavelength coefficient [s] (NaN for ISO).
    road_class : str or None
        ISO 8608 class.
    speed_m_s : float or None
        Speed converting the ISO spatial PSD to temporal [m/s].
    """

    name: str
    kind: str
    a: float = float("nan")
    b: float = float("nan")
    road_class: str | None = None
    speed_m_s: float | None = None

    @property
    def label(self):
        """Human-readable description with units."""
        if self.kind == "tamboli":
            return f"{self.name}: G(f) = {self.a:.4g}·exp(−{self.b:g}·f) m²/Hz"
        return f"ISO 8608 class {self.road_class} at {self.speed_m_s:g} m/s"

    def psd(self, f_hz):
        """One-sided displacement PSD G(f) [m^2/Hz] at temporal frequency ``f_hz`` [Hz].

        Tamboli: G(f) = a*exp(-b*f), eq. 4.2. ISO 8608: G(f) = Gd(f/V)/V.
        """
        f = np.asarray(f_hz, dtype=float)
        if self.kind == "tamboli":
            out = self.a * np.exp(-self.b * f)
        else:
            v = self.speed_m_s
            out = iso8608_spatial_psd(f / v, self.road_class) / v
        return float(out) if np.ndim(out) == 0 else out

    def band_ms(self, f_lo_hz, f_hi_hz):
        """Exact mean-square displacement between ``f_lo_hz`` and ``f_hi_hz`` [m^2], eq. 4.4 squared.

        Tamboli: (a/b)*(exp(-b f_lo) - exp(-b f_hi)), also for f_lo < 0 as the thesis' band
        around f = 0 needs. ISO 8608: the closed form of the n^-2 law clipped to its band.

        Parameters
        ----------
        f_lo_hz, f_hi_hz : float or ndarray
            Band edges in temporal frequency [Hz], broadcast together, f_hi >= f_lo.

        Returns
        -------
        float or ndarray
            Mean-square road displacement in the band [m^2].
        """
        lo = np.asarray(f_lo_hz, dtype=float)
        hi = np.asarray(f_hi_hz, dtype=float)
        if np.any(hi < lo):
            raise DampvizError("band_ms needs f_hi_hz >= f_lo_hz")
        if self.kind == "tamboli":
            out = (self.a / self.b) * (np.exp(-self.b * lo) - np.exp(-self.b * hi))
        else:
            v = self.speed_m_s
            g0 = ISO8608_CLASSES[self.road_class]
            n_lo = np.clip(lo / v, ISO8608_N_MIN, ISO8608_N_MAX)
            n_hi = np.clip(hi / v, ISO8608_N_MIN, ISO8608_N_MAX)
            # integral of g0*(n/n0)^-2 dn = g0*n0^2*(1/n_lo - 1/n_hi)
            out = g0 * ISO8608_N0 ** 2 * (1.0 / n_lo - 1.0 / n_hi)
        return float(out) if np.ndim(out) == 0 else out

    def band_rms(self, f_lo_hz, f_hi_hz):
        """Exact RMS road displacement in a band, eq. 4.4.

        Parameters
        ----------
        f_lo_hz, f_hi_hz : float or ndarray
            Band edges [Hz], f_hi >= f_lo.

        Returns
        -------
        float or ndarray
            sqrt(:meth:`band_ms`) [m].
        """
        return np.sqrt(self.band_ms(f_lo_hz, f_hi_hz))


def road_psd(name="thesis-script", road_class=None, speed_m_s=None, a=None, b=None):
    """Build a road PSD.

    Parameters
    ----------
    name : str
        "highway" or "city" (Table 4-1), "thesis-script" (a = 46.85e-4 m^2/Hz, b = 0.19, the
        Appendix B script that reproduces Table 4-2), "tamboli" with explicit ``a`` and ``b``,
        or "iso8608" with ``road_class`` and ``speed_m_s``.
        The Tamboli presets are very rough roads: they rank damping values but are no track
        surface (a smooth circuit is ISO class A-B).
    road_class : str, optional
        ISO 8608 class "A".."H".
    speed_m_s : float, optional
        Speed for the ISO spatial-to-temporal conversion [m/s].
    a : float, optional
        Tamboli roughness [m^2/Hz].
    b : float, optional
        Tamboli wavelength distribution [s].

    Returns
    -------
    RoadPSD
    """
    if name in TAMBOLI_PRESETS:
        a0, b0 = TAMBOLI_PRESETS[name]
        return RoadPSD(name=name, kind="tamboli", a=a0, b=b0)
    if name == "tamboli":
        if a is None or b is None or not a > 0 or not b > 0:
            raise DampvizError(f"road 'tamboli' needs a > 0 m^2/Hz and b > 0 s, got a={a}, b={b}")
        return RoadPSD(name=name, kind="tamboli", a=float(a), b=float(b))
    if name == "iso8608":
        cls = _class(road_class)
        if speed_m_s is None or not np.isfinite(speed_m_s) or not speed_m_s > 0:
            raise DampvizError(f"road 'iso8608' needs speed_m_s > 0 m/s, got {speed_m_s}")
        return RoadPSD(name=name, kind="iso8608", road_class=cls, speed_m_s=float(speed_m_s))
    raise DampvizError(f"unknown road PSD {name!r}; use one of "
                       f"{sorted(TAMBOLI_PRESETS) + ['tamboli', 'iso8608']}")
