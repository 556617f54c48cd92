"""The display units (dampviz.units): exact factors, labels, round trips, scalars and arrays."""
import numpy as np
import pytest

from dampviz import units as u
from dampviz.errors import DampvizError


def test_exact_definitions():
    assert u.M_PER_IN == 0.0254 and u.MM_PER_IN == 25.4
    assert u.N_PER_LBF == 4.4482216152605
    assert u.KG_PER_LB == 0.45359237
    assert u.NS_M_PER_LBF_S_IN == pytest.approx(175.1268352464763, rel=1e-12)
    assert u.N_M_PER_LBF_IN == u.NS_M_PER_LBF_S_IN


@pytest.mark.parametrize("quantity,si,shown,label", [
    ("velocity", 0.0254, 1.0, "in/s"),            # 25.4 mm/s = 1 in/s
    ("force", 1000.0, 224.80894309971, "lbf"),     # 1000 N = 224.809 lbf
    ("damping", 175.12683524647638, 1.0, "lbf·s/in"),
    ("spring_rate", 175.12683524647638, 1.0, "lbf/in"),
    ("mass", 0.45359237, 1.0, "lb"),
    ("length", 0.0254, 1.0, "in"),
])
def test_imperial_values(quantity, si, shown, label):
    assert u.to_display(si, quantity, "imperial") == pytest.approx(shown, rel=1e-12)
    assert u.label(quantity, "imperial") == label


@pytest.mark.parametrize("quantity,si,shown,label", [
    ("velocity", 0.0254, 25.4, "mm/s"), ("force", 1000.0, 1000.0, "N"),
    ("damping", 2000.0, 2000.0, "N·s/m"), ("spring_rate", 120e3, 120.0, "N/mm"),
    ("mass", 300.0, 300.0, "kg"), ("length", 0.05, 50.0, "mm")])
def test_si_values(quantity, si, shown, label):
    assert u.to_display(si, quantity, "si") == pytest.approx(shown, rel=1e-14)
    assert u.display(quantity, "si")[1] == label


@pytest.mark.parametrize("quantity", sorted(u.QUANTITIES))
@pytest.mark.parametrize("system", u.SYSTEMS)
def test_round_trip_scalar_and_array(quantity, system):
    x = np.array([-0.3, 0.0, 1e-3, 12.5, 4e4])
    back = u.from_display(u.to_display(x, quantity, system), quantity, system)
    np.testing.assert_allclose(back, x, rtol=1e-14)
    assert isinstance(u.to_display(1.0, quantity, system), float)
    assert u.from_display(u.to_display(0.1, quantity, system), quantity, system) == \
        pytest.approx(0.1, rel=1e-14)


def test_bad_names():
    with pytest.raises(DampvizError, match="units must be"):
        u.display("velocity", "furlongs")
    with pytest.raises(DampvizError, match="unknown display quantity"):
        u.display("acceleration", "si")


def test_car_speed_in_km_h_and_mph_exactly():
    """1 mph is 1609.344 m per hour by definition: 0.44704 m/s, 1.609344 km/h."""
    from dampviz import units as U
    assert U.display("speed", "si") == (3.6, "km/h")
    f, lab = U.display("speed", "imperial")
    assert lab == "mph" and f == pytest.approx(1 / 0.44704, rel=1e-15)
    assert U.to_display(100 / 3.6, "speed", "imperial") == pytest.approx(62.137119223733395,
                                                                         rel=1e-12)
    assert U.KMH_PER_MPH == pytest.approx(3.6 * U.M_S_PER_MPH, rel=1e-15)
    v = np.array([0.0, 10.0, 41.6667])
    np.testing.assert_allclose(U.from_display(U.to_display(v, "speed", "imperial"), "speed",
                                              "imperial"), v, rtol=1e-15)


def test_track_distances_in_m_and_ft_exactly():
    assert u.display("distance", "si") == (1.0, "m")
    assert u.to_display(0.3048, "distance", "imperial") == pytest.approx(1.0, rel=1e-15)
    assert u.to_display(1609.344, "distance", "imperial") == pytest.approx(5280.0, rel=1e-14)
