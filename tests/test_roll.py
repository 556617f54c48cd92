"""Section 6.1 roll velocities (eqs. 6.1-6.15)."""
import numpy as np
import pytest

import dampviz as dv


def test_section_6_1_reproduces():
    rv = dv.roll_damper_velocity(dv.Vehicle.v8_supercar())
    assert rv.roll_gradient_rad_per_g == pytest.approx(0.0319, abs=5e-5)
    assert rv.roll_max_rad == pytest.approx(0.0440, abs=5e-5)
    assert rv.spring_deflection_m == pytest.approx(0.0352, abs=5e-5)
    assert rv.wheel_velocity_m_s == pytest.approx(0.0241, abs=5e-5)
    assert rv.damper_velocity_front_m_s == pytest.approx(0.0152, abs=5e-5)
    assert rv.damper_velocity_rear_m_s == pytest.approx(0.0241, abs=5e-5)
    assert rv.damper_velocity_m_s("front") == rv.damper_velocity_front_m_s


def test_eq_6_7_closed_form_and_sprung_variant():
    car = dv.Vehicle()
    expected = 19.6 * 1526 * 0.3 / (110000 * 1.6 ** 2)
    assert dv.roll_gradient_rad_per_g(car) == pytest.approx(expected, rel=1e-12)
    sprung = dv.roll_damper_velocity(car, mass="sprung")
    assert sprung.roll_gradient_rad_per_g == pytest.approx(expected * 1260 / 1526, rel=1e-12)
    # larger peak and quicker rise scale as expected
    rv = dv.roll_damper_velocity(car, a_lat_max_g=1.51, t_rise_s=1.8)
    assert rv.wheel_velocity_m_s == pytest.approx(0.8 * np.tan(expected * 1.51) / 1.8, rel=1e-12)


def test_bad_roll_inputs():
    with pytest.raises(ValueError, match="t_rise_s must be > 0 s"):
        dv.roll_damper_velocity(dv.Vehicle(), t_rise_s=0.0)
    with pytest.raises(ValueError, match="a_lat_max_g must be > 0 g"):
        dv.roll_damper_velocity(dv.Vehicle(), a_lat_max_g=-1.0)
    with pytest.raises(ValueError, match="mass must be 'total'"):
        dv.roll_damper_velocity(dv.Vehicle(), mass="unsprung")
    with pytest.raises(ValueError, match=r"gravity g must be finite and > 0 m/s\^2, got 0"):
        dv.roll_damper_velocity(dv.Vehicle(), g=0.0)
    with pytest.raises(ValueError, match="roll-centre height h_rc_m must be < h_cog_m"):
        dv.Vehicle().replace(h_rc_m=0.6)
