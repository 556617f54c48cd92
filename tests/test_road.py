"""Road PSDs: Tamboli presets, exact band integrals, ISO 8608 classes and the spatial-temporal conversion."""
import numpy as np
import pytest
from scipy import integrate

import dampviz as dv
from dampviz.road import ISO8608_CLASSES


def test_tamboli_presets():
    assert (dv.road_psd("highway").a, dv.road_psd("highway").b) == (4.85e-4, 0.19)
    assert (dv.road_psd("city").a, dv.road_psd("city").b) == (23.0244e-4, 0.213)
    road = dv.road_psd("thesis-script")
    assert (road.a, road.b) == (46.85e-4, 0.19)
    assert road.psd(0.0) == pytest.approx(46.85e-4)
    np.testing.assert_allclose(road.psd(np.array([1.0, 10.0])), 46.85e-4 * np.exp(-0.19 * np.array([1.0, 10.0])))


def test_tamboli_band_is_exact_integral_eq_4_4():
    road = dv.road_psd("highway")
    for lo, hi in [(-0.005, 0.005), (3.995, 4.005), (0.0, 24.0)]:
        ref, _ = integrate.quad(road.psd, lo, hi, epsabs=0, epsrel=1e-13)
        assert road.band_ms(lo, hi) == pytest.approx(ref, rel=1e-10)
    assert road.band_rms(0, 24) == pytest.approx(np.sqrt(road.band_ms(0, 24)))
    # the script's Z1bar expression, f = 5, h = 0.01
    a, b, f, h = 4.85e-4, 0.19, 5.0, 0.01
    assert road.band_rms(f - h / 2, f + h / 2) == pytest.approx(
        np.sqrt(-(a / b) * (np.exp(-b * (f + h / 2)) - np.exp(-b * (f - h / 2)))), rel=1e-12)


def test_iso8608_class_values():
    expected = [16, 64, 256, 1024, 4096, 16384, 65536, 262144]
    for cls, g in zip("ABCDEFGH", expected):
        assert ISO8608_CLASSES[cls] == pytest.approx(g * 1e-6, rel=1e-15)
        assert dv.iso8608_spatial_psd(0.1, cls) == pytest.approx(g * 1e-6, rel=1e-15)
    assert dv.iso8608_spatial_psd(0.2, "A") == pytest.approx(16e-6 / 4, rel=1e-14)
    assert dv.iso8608_spatial_psd(0.005, "A") == 0.0 and dv.iso8608_spatial_psd(3.0, "A") == 0.0


@pytest.mark.parametrize("cls", list("ABCDEFGH"))
def test_iso8608_band_rms_equals_closed_form(cls):
    g0 = ISO8608_CLASSES[cls]
    closed = g0 * 0.1 ** 2 * (1 / 0.011 - 1 / 2.83)          # integral of Gd(n) over the band
    spatial, _ = integrate.quad(lambda n: dv.iso8608_spatial_psd(n, cls), 0.011, 2.83,
                                epsabs=0, epsrel=1e-12, points=[0.1, 1.0])
    assert spatial == pytest.approx(closed, rel=1e-9)
    speed = 40.0
    road = dv.road_psd("iso8608", road_class=cls, speed_m_s=speed)
    # the temporal PSD carries the same variance: integral G(f) df over f = n*V
    temporal, _ = integrate.quad(road.psd, 0.011 * speed, 2.83 * speed, epsabs=0, epsrel=1e-12,
                                 points=[4.0, 40.0])
    assert temporal == pytest.approx(closed, rel=1e-9)
    assert road.band_ms(0.0, 1000.0) == pytest.approx(closed, rel=1e-12)
    assert road.band_rms(0.0, 1000.0) == pytest.approx(np.sqrt(closed), rel=1e-12)


def test_iso_temporal_conversion():
    road = dv.road_psd("iso8608", road_class="b", speed_m_s=25.0)
    assert road.road_class == "B"
    assert road.psd(2.5) == pytest.approx(dv.iso8608_spatial_psd(0.1, "B") / 25.0, rel=1e-14)


def test_bad_roads():
    with pytest.raises(ValueError, match="unknown road PSD 'gravel'"):
        dv.road_psd("gravel")
    with pytest.raises(ValueError, match="road_class must be one of A-H, got 'Z'"):
        dv.road_psd("iso8608", road_class="Z", speed_m_s=10.0)
    with pytest.raises(ValueError, match="needs speed_m_s > 0"):
        dv.road_psd("iso8608", road_class="A", speed_m_s=-1.0)
    with pytest.raises(ValueError, match="needs a > 0"):
        dv.road_psd("tamboli", a=-1.0, b=0.2)
    with pytest.raises(ValueError, match="f_hi_hz >= f_lo_hz"):
        dv.road_psd("city").band_ms(2.0, 1.0)
