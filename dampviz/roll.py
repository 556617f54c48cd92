"""Roll gradient and roll-induced damper velocities, section 6.1 (eqs. 6.1-6.15).

The thesis takes moments about the roll centre with the springs of both axles in parallel
(k_s = k_s1 + k_s2, eq. 6.1) and the **total** mass m_T (eq. 6.7); the moment arm is
H = CoGH - RCH (eq. 6.3 writes 0.295 for RCH, a typo for Table 6-1's 0.195). Physically only the
sprung mass rolls on the springs, so ``mass="sprung"`` uses m_s = m_total - 2 m_uF - 2 m_uR
instead; the thesis' simplification is the default so that section 6.1 reproduces.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import DampvizError

__all__ = ["RollVelocity", "roll_damper_velocity", "roll_gradient_rad_per_g"]

G_ROLL = 9.8  # [m/s^2] eq. 6.4 writes 9.8


@dataclass(frozen=True)
class RollVelocity:
    """Roll figures of section 6.1.

    Attributes
    ----------
    roll_gradient_rad_per_g : float
        Roll angle per g of lateral acceleration [rad/g], eq. 6.7.
    roll_max_rad : float
        Roll at the peak lateral acceleration [rad], eq. 6.9.
    spring_deflection_m : float
        Spring deflection at the wheel at peak roll, (T/2)*tan(roll) [m], eq. 6.10.
    wheel_velocity_m_s : float
        Roll velocity at the wheel, deflection / rise time [m/s], eq. 6.12.
    damper_velocity_front_m_s, damper_velocity_rear_m_s : float
        Roll velocity at the damper, wheel velocity * MR [m/s], eqs. 6.14-6.15.
    mass : str
        "total" (the thesis, m_T) or "sprung" (m_s).
    a_lat_max_g, t_rise_s : float
        Inputs used [g], [s].
    """

    roll_gradient_rad_per_g: float
    roll_max_rad: float
    spring_deflection_m: float
    wheel_velocity_m_s: float
    damper_velocity_front_m_s: float
    damper_velocity_rear_m_s: float
    mass: str
    a_lat_max_g: float
    t_rise_s: float

    def damper_velocity_m_s(self, axle):
        """Roll velocity at the damper of ``axle`` [m/s]."""
        if axle not in ("front", "rear"):
            raise DampvizError(f"axle must be 'front' or 'rear', got {axle!r}")
        return self.damper_velocity_front_m_s if axle == "front" else self.damper_velocity_rear_m_s


def _roll_mass(car, mass):
    if mass == "total":
        return car.m_total_kg
    if mass == "sprung":
        return car.m_total_kg - 2.0 * car.m_u_front_kg - 2.0 * car.m_u_rear_kg
    raise DampvizError(f"mass must be 'total' (thesis) or 'sprung', got {mass!r}")


def roll_gradient_rad_per_g(car, mass="total", g=G_ROLL):
    """Roll gradient, eq. 6.7: theta/a_lat = 2*g*m*H / (k_s*T^2) [rad/g].

    Parameters
    ----------
    car : Vehicle
        Uses the wheel rates at the wheel (k_s = k_s1 + k_s2, eq. 6.1), track T and
        H = h_cog - h_rc.
    mass : {"total", "sprung"}
        m_T as in the thesis, or the sprung mass.
    g : float
        [m/s^2]; the thesis writes 9.8.
    """
    if not (np.isfinite(g) and g > 0):
        raise DampvizError(f"gravity g must be finite and > 0 m/s^2, got {g}")
    m = _roll_mass(car, mass)
    k_s = car.k_wheel_front_n_m + car.k_wheel_rear_n_m          # eq. 6.1
    arm = car.h_cog_m - car.h_rc_m
    return 2.0 * g * m * arm / (k_s * car.track_m ** 2)


def roll_damper_velocity(car, a_lat_max_g=None, t_rise_s=None, mass="total", g=G_ROLL):
    """Roll-induced velocities at the wheel and at the dampers, section 6.1.

    Parameters
    ----------
    car : Vehicle
    a_lat_max_g : float, optional
        Peak lateral acceleration in the linear range [g]; default ``car.a_lat_max_g`` (1.38).
    t_rise_s : float, optional
        Time from 0 to that peak [s]; default ``car.t_to_a_lat_max_s`` (1.46).
    mass : {"total", "sprung"}
        See :func:`roll_gradient_rad_per_g`.

    Returns
    -------
    RollVelocity
        For the thesis car: 0.0319 rad/g, 0.0440 rad, 35.2 mm, 24.1 mm/s at the wheel,
        15.2 mm/s at the front damper (MR 0.63) and 24.1 mm/s at the rear (MR 1).

    Notes
    -----
    Like the thesis, this neglects the anti-roll bars and the tyre deflection; the full-car
    model (:func:`dampviz.simulate_full_car`) includes both.
    """
    a = car.a_lat_max_g if a_lat_max_g is None else float(a_lat_max_g)
    t = car.t_to_a_lat_max_s if t_rise_s is None else float(t_rise_s)
    if not (np.isfinite(a) and a > 0):
        raise DampvizError(f"a_lat_max_g must be > 0 g, got {a}")
    if not (np.isfinite(t) and t > 0):
        raise DampvizError(f"t_rise_s must be > 0 s, got {t}")
    grad = roll_gradient_rad_per_g(car, mass=mass, g=g)
    roll = grad * a                                   # eq. 6.9
    defl = float(car.track_m / 2.0 * np.tan(roll))    # eq. 6.10
    v_wheel = defl / t                                # eq. 6.12
    return RollVelocity(roll_gradient_rad_per_g=grad, roll_max_rad=roll,
                        spring_deflection_m=defl, wheel_velocity_m_s=v_wheel,
                        damper_velocity_front_m_s=v_wheel * car.mr_front,
                        damper_velocity_rear_m_s=v_wheel * car.mr_rear, mass=mass,
                        a_lat_max_g=a, t_rise_s=t)
