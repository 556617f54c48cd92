"""Complex frequency response functions of the SDOF, quarter-car and half-car ride models (thesis ch. 2).

Every FRF is complex (magnitude and phase) and broadcasts: damping arrays of shape S and a
frequency array of shape F give results of shape ``S + F`` in one array expression, with no
Python loop over either.

Conventions: displacements positive up; pitch positive nose-down, so the body's front suspension
point moves ``z5 - l_F*theta`` and the rear ``z5 + l_R*theta`` (eqs. 2.31-2.34). Damping and spring
rates here are **at the wheel**. Pitch FRFs are in rad per metre of road input.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .errors import DampvizError

__all__ = [
    "sdof_frf", "quarter_car_frf", "half_car_frf", "half_car_matrices", "half_car_modes",
    "QuarterCarFRF", "HalfCarFRF", "Modes",
]


def _freq(f_hz):
    f = np.asarray(f_hz, dtype=float)
    if np.any(~np.isfinite(f)) or np.any(f < 0):
        raise DampvizError("frequencies f_hz must be finite and >= 0 Hz")
    return f


def _damping(c, name):
    c = np.asarray(c, dtype=float)
    if np.any(~np.isfinite(c)) or np.any(c < 0):
        raise DampvizError(f"damping {name} must be finite and >= 0 N*s/m, got {c}")
    return c


def _outer(c, f):
    """Reshape ``c`` (shape S) and ``f`` (shape F) so they broadcast to S + F."""
    return c.reshape(c.shape + (1,) * f.ndim), f


def sdof_frf(m_kg, k_n_m, c_ns_m, f_hz):
    """Base-excitation transmissibility of a spring-mass-damper, eq. 2.7.

    H(w) = (k + j w c) / (k - m w^2 + j w c); its modulus is eq. 2.13.

    Parameters
    ----------
    m_kg : float
        Mass [kg].
    k_n_m : float
        Spring rate [N/m].
    c_ns_m : float or ndarray
        Damping coefficient [N*s/m], shape S.
    f_hz : float or ndarray
        Frequency [Hz], shape F.

    Returns
    -------
    complex ndarray
        Z2/Z1, shape S + F.
    """
    if not m_kg > 0 or not k_n_m > 0:
        raise DampvizError(f"sdof_frf needs m_kg > 0 and k_n_m > 0, got {m_kg}, {k_n_m}")
    c, f = _outer(_damping(c_ns_m, "c_ns_m"), _freq(f_hz))
    w = 2.0 * np.pi * f
    return (k_n_m + 1j * w * c) / (k_n_m - m_kg * w ** 2 + 1j * w * c)


@dataclass(frozen=True)
class QuarterCarFRF:
    """Quarter-car FRFs (eqs. 2.29 and 2.30), complex, shape ``c_wheel.shape + f_hz.shape``.

    Attributes
    ----------
    f_hz : ndarray
        Frequencies [Hz].
    c_wheel : ndarray
        Suspension damping at the wheel [N*s/m].
    axle : str
    sprung, unsprung : complex ndarray
        Z_sprung/Z_road and Z_unsprung/Z_road [m/m].
    """

    f_hz: np.ndarray
    c_wheel: np.ndarray
    axle: str
    sprung: np.ndarray
    unsprung: np.ndarray

    @property
    def suspension_travel(self):
        """Suspension compression at the wheel per road input, z_u - z_s [m/m] (bump +)."""
        return self.unsprung - self.sprung

    @property
    def tyre_deflection(self):
        """Tyre compression per road input, z_road - z_u [m/m]: the phase-aware 1 - H_u."""
        return 1.0 - self.unsprung


def quarter_car_frf(car, c_wheel, f_hz, axle="front"):
    """Quarter-car FRFs of the sprung and unsprung masses, eqs. 2.21, 2.29 and 2.30.

    The sprung mass is the corner's sprung mass (static corner load / g - m_u: 345 kg front,
    285 kg rear for the thesis car); k_s is the wheel rate and k_t, c_t the tyre's.

    Parameters
    ----------
    car : Vehicle
    c_wheel : float or ndarray
        Suspension damping at the wheel [N*s/m], shape S.
    f_hz : float or ndarray
        Frequencies [Hz], shape F.
    axle : {"front", "rear"}

    Returns
    -------
    QuarterCarFRF
        ``sprung`` and ``unsprung`` of shape S + F.
    """
    c, f = _outer(_damping(c_wheel, "c_wheel"), _freq(f_hz))
    m_s = car.corner_sprung_mass_kg(axle)
    m_u = car.m_u(axle)
    k_s, k_t, c_t = car.k_wheel(axle), car.k_tyre(axle), car.c_tyre(axle)
    w = 2.0 * np.pi * f
    s = k_s + 1j * w * c                     # suspension impedance
    t = k_t + 1j * w * c_t                   # tyre impedance
    body = -m_s * w ** 2 + s
    det = (-m_u * w ** 2 + t + s) * body - s ** 2          # eq. 2.28
    unsprung = body * t / det                             # eq. 2.30
    sprung = s * t / det                                  # eq. 2.29
    return QuarterCarFRF(f_hz=np.asarray(f_hz, dtype=float), c_wheel=np.asarray(c_wheel, float),
                         axle=axle, sprung=sprung, unsprung=unsprung)


@dataclass(frozen=True)
class HalfCarFRF:
    """Half-car FRFs (eqs. 2.42-2.55), complex, shape ``broadcast(c_front, c_rear) + f_hz.shape``.

    Attributes
    ----------
    f_hz : ndarray
        Frequencies [Hz].
    c_front_wheel, c_rear_wheel : ndarray
        Damping at the wheel [N*s/m].
    speed_m_s : float or None
        None: the same road input at both wheels (the thesis); else the rear input is the front
        input delayed by wheelbase/speed.
    front_unsprung, rear_unsprung, heave : complex ndarray
        Displacement per road displacement at the front wheel [m/m].
    pitch : complex ndarray
        Pitch angle per road displacement [rad/m], nose-down positive.
    """

    f_hz: np.ndarray
    c_front_wheel: np.ndarray
    c_rear_wheel: np.ndarray
    speed_m_s: float | None
    front_unsprung: np.ndarray
    rear_unsprung: np.ndarray
    heave: np.ndarray
    pitch: np.ndarray
    rear_input: np.ndarray

    def unsprung(self, axle):
        """The unsprung FRF of ``axle`` [m/m]."""
        if axle == "front":
            return self.front_unsprung
        if axle == "rear":
            return self.rear_unsprung
        raise DampvizError(f"axle must be 'front' or 'rear', got {axle!r}")

    def tyre_deflection(self, axle):
        """Tyre compression per front road input, z_road - z_u at ``axle`` [m/m] (phase-aware)."""
        road = 1.0 if axle == "front" else self.rear_input
        return road - self.unsprung(axle)


def _half_car_solve(car, c_f, c_r, f, speed_m_s):
    """Closed-form solve of eq. 2.53: each unsprung mass couples only to the body, so it is
    eliminated exactly (Schur complement) and a 2x2 body system remains."""
    w = 2.0 * np.pi * f
    w2 = w * w
    jw = 1j * w
    lf, lr = car.l_front_m, car.l_rear_m
    s_f = car.k_wheel_front_n_m + jw * c_f          # front suspension impedance
    s_r = car.k_wheel_rear_n_m + jw * c_r
    t_f = car.k_tyre_front_n_m + jw * car.c_tyre_front_ns_m   # eq. 2.54
    t_r = car.k_tyre_rear_n_m + jw * car.c_tyre_rear_ns_m     # eq. 2.55
    u_f = 1.0 / (-car.m_u_front_kg * w2 + t_f + s_f)          # 1 / a11
    u_r = 1.0 / (-car.m_u_rear_kg * w2 + t_r + s_r)           # 1 / a22
    if speed_m_s is None:
        road_r = np.ones_like(w, dtype=complex)
    else:
        road_r = np.exp(-jw * car.wheelbase_m / speed_m_s)
    p_f = s_f * s_f * u_f
    p_r = s_r * s_r * u_r
    b11 = -car.m_half_kg * w2 + s_f + s_r - p_f - p_r
    b12 = -s_f * lf + s_r * lr + p_f * lf - p_r * lr
    b22 = -car.i_pitch_half_kg_m2 * w2 + (s_f - p_f) * lf * lf + (s_r - p_r) * lr * lr
    q_f = s_f * u_f * t_f
    q_r = s_r * u_r * t_r * road_r
    r1 = q_f + q_r
    r2 = -lf * q_f + lr * q_r
    det = b11 * b22 - b12 * b12
    heave = (r1 * b22 - b12 * r2) / det
    pitch = (b11 * r2 - b12 * r1) / det
    z_f = u_f * (t_f + s_f * (heave - lf * pitch))
    z_r = u_r * (t_r * road_r + s_r * (heave + lr * pitch))
    return z_f, z_r, heave, pitch, road_r


def half_car_frf(car, c_front_wheel, c_rear_wheel, f_hz, speed_m_s=None):
    """Half-car FRFs: front and rear unsprung, heave and pitch (eqs. 2.42-2.55), solved exactly.

    Front and rear damping are independent and tyre damping is included. The system of eq. 2.53
    is solved in closed form by eliminating the unsprung masses (not by the cofactor expansions
    of eqs. 2.56-2.60), which is exact and vectorises over damping and frequency.

    Parameters
    ----------
    car : Vehicle
    c_front_wheel, c_rear_wheel : float or ndarray
        Suspension damping at the wheel [N*s/m]; broadcast together to shape S.
    f_hz : float or ndarray
        Frequencies [Hz], shape F.
    speed_m_s : float, optional
        Car speed [m/s]. None (default, the thesis' assumption) feeds the same road input to both
        wheels; a speed delays the rear input by wheelbase/speed (factor exp(-j w L / V)).

    Returns
    -------
    HalfCarFRF
        Complex FRFs of shape S + F, per unit road displacement at the front wheel.
    """
    c_f = _damping(c_front_wheel, "c_front_wheel")
    c_r = _damping(c_rear_wheel, "c_rear_wheel")
    if speed_m_s is not None and not (np.isfinite(speed_m_s) and speed_m_s > 0):
        raise DampvizError(f"speed_m_s must be > 0 m/s or None, got {speed_m_s}")
    c_f, c_r = np.broadcast_arrays(c_f, c_r)
    f = _freq(f_hz)
    cf, _ = _outer(c_f, f)
    cr, _ = _outer(c_r, f)
    z_f, z_r, heave, pitch, road_r = _half_car_solve(car, cf, cr, f, speed_m_s)
    return HalfCarFRF(f_hz=f, c_front_wheel=np.asarray(c_front_wheel, float),
                      c_rear_wheel=np.asarray(c_rear_wheel, float), speed_m_s=speed_m_s,
                      front_unsprung=z_f, rear_unsprung=z_r, heave=heave, pitch=pitch,
                      rear_input=road_r)


def half_car_matrices(car, c_front_wheel, c_rear_wheel):
    """Mass, damping and stiffness matrices of the half car, DOF order (z3, z4, z5, theta).

    These are the real matrices behind eqs. 2.43-2.52: A(w) = K - w^2 M + j w C. Tyre terms are
    included, so the system is grounded through the tyres.

    Parameters
    ----------
    car : Vehicle
    c_front_wheel, c_rear_wheel : float
        Suspension damping at the wheel [N*s/m], finite and >= 0.

    Returns
    -------
    M, C, K : ndarray (4, 4)
        [kg, kg*m^2], [N*s/m, N*s, N*m*s], [N/m, N, N*m].
    """
    c_front_wheel = float(_damping(c_front_wheel, "c_front_wheel"))
    c_rear_wheel = float(_damping(c_rear_wheel, "c_rear_wheel"))
    lf, lr = car.l_front_m, car.l_rear_m

    def build(s_f, s_r, t_f, t_r):
        return np.array([
            [t_f + s_f, 0.0, -s_f, s_f * lf],
            [0.0, t_r + s_r, -s_r, -s_r * lr],
            [-s_f, -s_r, s_f + s_r, -s_f * lf + s_r * lr],
            [s_f * lf, -s_r * lr, -s_f * lf + s_r * lr, s_f * lf ** 2 + s_r * lr ** 2],
        ])

    m = np.diag([car.m_u_front_kg, car.m_u_rear_kg, car.m_half_kg, car.i_pitch_half_kg_m2])
    k = build(car.k_wheel_front_n_m, car.k_wheel_rear_n_m, car.k_tyre_front_n_m,
              car.k_tyre_rear_n_m)
    c = build(c_front_wheel, c_rear_wheel, car.c_tyre_front_ns_m,
              car.c_tyre_rear_ns_m)
    return m, c, k


_DOF_NAMES = ("front wheel hop", "rear wheel hop", "heave", "pitch")


@dataclass(frozen=True)
class Modes:
    """Modal properties of the half car.

    Attributes
    ----------
    names : tuple of str
        Dominant DOF of each mode (from the undamped mode shape's kinetic energy).
    undamped_hz : ndarray
        Undamped natural frequencies from eig(K, M) [Hz], ascending.
    damped_hz : ndarray
        Damped natural frequency of each mode [Hz]; NaN where the mode is overdamped.
    damping_ratio : ndarray
        Modal damping ratio [-]; >= 1 where overdamped.
    overdamped : ndarray of bool
        True where the mode has real eigenvalues (no oscillation, so no frequency).
    """

    names: tuple
    undamped_hz: np.ndarray
    damped_hz: np.ndarray
    damping_ratio: np.ndarray
    overdamped: np.ndarray


def half_car_modes(car, c_front_wheel, c_rear_wheel):
    """Undamped and damped modes of the half car.

    Undamped natural frequencies come from the generalised eigenproblem eig(K, M). Damped
    frequencies and damping ratios come from the eigenvalues lambda of the first-order
    state-space matrix: f_d = |Im lambda| / 2 pi and zeta = -Re lambda / |lambda|. A mode whose
    eigenvalues are real is reported as overdamped, with no frequency.

    Parameters
    ----------
    car : Vehicle
    c_front_wheel, c_rear_wheel : float
        Damping at the wheel [N*s/m].

    Returns
    -------
    Modes
    """
    m, c, k = half_car_matrices(car, c_front_wheel, c_rear_wheel)
    w2, shapes = scipy.linalg.eigh(k, m)
    undamped_hz = np.sqrt(w2) / (2.0 * np.pi)
    energy = (shapes ** 2) * np.diag(m)[:, None]
    names = tuple(_DOF_NAMES[i] for i in np.argmax(energy, axis=0))

    n = m.shape[0]
    minv = np.linalg.inv(m)
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ k, -minv @ c]])
    lam, vec = np.linalg.eig(a)
    # associate each mode with the undamped mode whose shape it resembles most (MAC)
    damped_hz = np.full(n, np.nan)
    zeta = np.full(n, np.nan)
    overdamped = np.zeros(n, dtype=bool)
    disp = vec[:n, :]
    disp = disp / np.linalg.norm(disp, axis=0)
    mac = np.abs(shapes.T @ disp) ** 2 / (np.linalg.norm(shapes, axis=0)[:, None] ** 2)
    oscill = np.abs(lam.imag) > 1e-9 * np.maximum(np.abs(lam), 1.0)
    for i in range(n):
        cand = np.where(oscill & (lam.imag > 0))[0]
        if cand.size:
            best = cand[np.argmax(mac[i, cand])]
            if mac[i, best] > 0.5:
                damped_hz[i] = lam[best].imag / (2.0 * np.pi)
                zeta[i] = -lam[best].real / abs(lam[best])
                mac[:, best] = -1.0          # each eigenvalue pair is used once
                continue
        overdamped[i] = True
        # no complex pair: estimate the modal damping ratio by projecting C on the undamped
        # mode shape (exact for proportional damping), phi'C phi / (2 w phi'M phi)
        phi = shapes[:, i]
        zeta[i] = (phi @ c @ phi) / (2.0 * np.sqrt(w2[i]) * (phi @ m @ phi))
    return Modes(names=names, undamped_hz=undamped_hz, damped_hz=damped_hz,
                 damping_ratio=zeta, overdamped=overdamped)
