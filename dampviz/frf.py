"""Complex frequency response functions of the SDOF, quarter-car and half-car ride models (thesis ch. 2).

Every FRF is complex (magnitude and phase) and broadcasts: damping arrays of shape S and a
frequency array of shape F give results of shape ``S + F`` in one array expression, with no
Python loop over either.

Conventions: displacements positive up; pitch positive nose-down, so the body's front suspension
point moves ``z5 - l_F*theta`` and the rear ``z5 + l_R*theta`` (eqs. 2.31-2.34). Damping and spring
rates here are **at the wheel**. Pitch FRFs are in rad per metre of road input.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from scipy.optimize import linear_sum_assignment

from .errors import DampvizError

__all__ = [
    "sdof_frf", "quarter_car_frf", "half_car_frf", "half_car_matrices", "half_car_modes",
    "QuarterCarFRF", "HalfCarFRF", "Modes", "quarter_car_matrices", "quarter_car_modes",
    "modes_from_matrices", "state_matrix", "MIXED_MODE_SHARE",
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

    Examples
    --------
    >>> import numpy as np
    >>> h = sdof_frf(300.0, 30000.0, 2000.0, np.array([0.0, 1.0]))
    >>> float(abs(h[0]))                      # at 0 Hz the mass follows the road
    1.0
    >>> round(float(abs(h[1])), 3)            # amplified below resonance (f_n = 1.59 Hz)
    1.473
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
_QUARTER_DOF_NAMES = ("wheel hop", "body bounce")
# A mode is named after its largest kinetic-energy share, and after the second largest too when
# that holds at least this share [-]: 52 % pitch and 29 % rear wheel is "pitch / rear wheel hop".
MIXED_MODE_SHARE = 0.2


@dataclass(frozen=True)
class Modes:
    """Modes of a linear ride model from the eigenvalues of its first-order state matrix.

    One entry per mode, in ascending natural frequency. A mode is a complex-conjugate pair of
    state eigenvalues lambda (oscillating: damped frequency |Im lambda|/2 pi, zeta =
    -Re lambda/|lambda|) or a pair of real eigenvalues (overdamped: no oscillation). A model with
    n DOFs has 2n eigenvalues and so n modes.

    Attributes
    ----------
    names : tuple of str
        The mode's name from its kinetic-energy shares: every DOF with at least
        :data:`MIXED_MODE_SHARE` of the energy, largest first, joined by " / " (a mixed mode
        reads "pitch / rear wheel hop").
    dominant : tuple of str
        The DOF with the largest energy share of each mode.
    damped_hz : ndarray
        Damped natural frequency |Im lambda|/2 pi [Hz]; NaN where the mode is overdamped.
    damping_ratio : ndarray
        zeta = -Re lambda / |lambda| [-] of an oscillating mode; for an overdamped mode with real
        eigenvalues l1, l2 the ratio of the equivalent single-DOF system,
        -(l1 + l2) / (2*sqrt(l1*l2)) (>= 1).
    overdamped : ndarray of bool
        True where the mode's eigenvalues are real.
    natural_hz : ndarray
        |lambda|/2 pi of an oscillating mode, sqrt(l1*l2)/2 pi of an overdamped one [Hz].
    eigenvalues : complex ndarray (n, 2)
        The mode's two state eigenvalues [1/s] (the conjugate pair, Im > 0 first; or the two real
        ones, slower first).
    energy_shares : ndarray (n, n_dof)
        Kinetic-energy share of each DOF in each mode, m_i*|phi_i|^2 / sum_j m_j*|phi_j|^2 of the
        eigenvector's displacement part phi (the mean of the two eigenvectors of an overdamped
        mode); rows sum to 1 [-].
    dof_names : tuple of str
        The DOFs, in the column order of ``energy_shares``.
    undamped_hz : ndarray
        Natural frequencies of the undamped system, eig(K, M) [Hz], ascending (not necessarily
        the same order as the damped modes).
    undamped_names : tuple of str
        Dominant DOF of each undamped mode shape (by kinetic energy).
    """

    names: tuple
    undamped_hz: np.ndarray
    damped_hz: np.ndarray
    damping_ratio: np.ndarray
    overdamped: np.ndarray
    dominant: tuple = ()
    natural_hz: np.ndarray = None
    eigenvalues: np.ndarray = None
    energy_shares: np.ndarray = None
    dof_names: tuple = ()
    undamped_names: tuple = ()

    @property
    def oscillating(self):
        """True where the mode oscillates (a complex eigenvalue pair) [bool ndarray]."""
        return ~self.overdamped

    def share(self, i, dof):
        """Kinetic-energy share of DOF ``dof`` (a name in :attr:`dof_names`) in mode ``i`` [-]."""
        if dof not in self.dof_names:
            raise DampvizError(f"dof must be one of {list(self.dof_names)}, got {dof!r}")
        return float(self.energy_shares[i, self.dof_names.index(dof)])

    def label(self, i):
        """Text for mode ``i``: name, damped frequency and zeta, e.g.
        "pitch / rear wheel hop, 7.67 Hz, zeta 0.16", or "... overdamped, zeta 1.13"."""
        if self.overdamped[i]:
            return f"{self.names[i]}, overdamped, zeta {self.damping_ratio[i]:.2f}"
        return f"{self.names[i]}, {self.damped_hz[i]:.2f} Hz, zeta {self.damping_ratio[i]:.2f}"

    def table(self):
        """Rows (name, damped_hz, zeta, overdamped, {dof: share}) for display and export."""
        return [(self.names[i], float(self.damped_hz[i]), float(self.damping_ratio[i]),
                 bool(self.overdamped[i]),
                 {d: float(self.energy_shares[i, j]) for j, d in enumerate(self.dof_names)})
                for i in range(len(self.names))]


def state_matrix(m, c, k):
    """First-order state matrix A of M q'' + C q' + K q = 0, state (q, q') [1/s, 1/s^2].

    A = [[0, I], [-M^-1 K, -M^-1 C]]; its eigenvalues are the system's poles.

    Parameters
    ----------
    m, c, k : ndarray (n, n)
        Mass, damping and stiffness matrices (M invertible) [SI].
    """
    m = np.asarray(m, dtype=float)
    n = m.shape[0]
    return np.block([[np.zeros((n, n)), np.eye(n)],
                     [-np.linalg.solve(m, np.asarray(k, float)),
                      -np.linalg.solve(m, np.asarray(c, float))]])


def _energy_shares(m_diag, phi):
    e = m_diag * np.abs(phi) ** 2
    return e / e.sum()


def _mode_names(shares, dof_names):
    """One name per mode (rows of ``shares``, kinetic-energy shares [-]): every DOF is the first
    name of exactly one mode, the assignment of modes to DOFs whose summed shares is largest
    (``scipy.optimize.linear_sum_assignment``, as the body modes of :mod:`dampviz.zeta`), and a
    mode's largest other share, when at least :data:`MIXED_MODE_SHARE`, follows after " / ".
    So a heavily damped car whose front wheel hop has become overdamped shows "heave" and
    "front wheel hop / heave", not "heave" twice."""
    shares = np.asarray(shares, dtype=float)
    rows, cols = linear_sum_assignment(shares, maximize=True)
    first = dict(zip(rows.tolist(), cols.tolist()))
    names = []
    for i, s in enumerate(shares):
        j = first.get(i, int(np.argmax(s)))
        parts = [dof_names[j]]
        rest = [k for k in np.argsort(-s, kind="stable") if k != j]
        if rest and s[rest[0]] >= MIXED_MODE_SHARE:
            parts.append(dof_names[rest[0]])
        names.append(" / ".join(parts))
    return tuple(names)


def _pair_real(lam_r, disp_r):
    """Pair the real eigenvalues so the summed shape similarity (MAC) of the pairs is largest."""
    idx = list(range(lam_r.size))
    unit = disp_r / np.linalg.norm(disp_r, axis=0)
    mac = np.abs(unit.T @ unit) ** 2

    def best(rest):
        if not rest:
            return 0.0, []
        first, others = rest[0], rest[1:]
        top = (-1.0, None)
        for j in others:
            score, pairs = best([r for r in others if r != j])
            score += mac[first, j]
            if score > top[0]:
                top = (score, [(first, j)] + pairs)
        return top

    return best(idx)[1]


def modes_from_matrices(m, c, k, dof_names):
    """Modes of M q'' + C q' + K q = 0 from the eigenvalues of its state matrix.

    Every complex-conjugate pair of eigenvalues of :func:`state_matrix` is an oscillating mode;
    real eigenvalues (which come in an even number) are paired into overdamped modes, each pair
    the two whose eigenvector shapes are most alike. Modes are named by kinetic-energy shares
    (:data:`MIXED_MODE_SHARE`).

    Parameters
    ----------
    m, c, k : ndarray (n, n)
        Diagonal mass matrix and damping and stiffness matrices [SI].
    dof_names : sequence of str
        Name of each DOF (n).

    Returns
    -------
    Modes
    """
    m = np.asarray(m, dtype=float)
    c = np.asarray(c, dtype=float)
    k = np.asarray(k, dtype=float)
    n = m.shape[0]
    dof_names = tuple(dof_names)
    m_diag = np.diag(m)
    w2, shapes = scipy.linalg.eigh(k, m)
    undamped_hz = np.sqrt(np.maximum(w2, 0.0)) / (2.0 * np.pi)
    undamped_names = tuple(dof_names[i] for i in
                           np.argmax(shapes ** 2 * m_diag[:, None], axis=0))

    lam, vec = np.linalg.eig(state_matrix(m, c, k))
    disp = vec[:n, :]
    tol = 1e-9 * np.maximum(np.abs(lam), 1.0)
    complex_up = np.where(lam.imag > tol)[0]
    real = np.where(np.abs(lam.imag) <= tol)[0]
    if real.size % 2 or complex_up.size + real.size // 2 != n:
        raise DampvizError(f"state matrix eigenvalues do not split into {n} modes "
                           f"({complex_up.size} complex pairs, {real.size} real)")
    rows = []
    for i in complex_up:
        li = lam[i]
        rows.append((abs(li), li.imag, -li.real / abs(li), False, (li, np.conj(li)),
                     _energy_shares(m_diag, disp[:, i])))
    lam_r = lam[real].real
    disp_r = disp[:, real].real
    for a, b in _pair_real(lam_r, disp_r):
        l1, l2 = sorted((lam_r[a], lam_r[b]), key=abs)
        wn = math.sqrt(l1 * l2)
        sh = 0.5 * (_energy_shares(m_diag, disp_r[:, a]) + _energy_shares(m_diag, disp_r[:, b]))
        rows.append((wn, np.nan, -(l1 + l2) / (2.0 * wn), True, (complex(l1), complex(l2)), sh))
    rows.sort(key=lambda r: r[0])
    shares = np.array([r[5] for r in rows])
    return Modes(
        names=_mode_names(shares, dof_names),
        undamped_hz=undamped_hz,
        damped_hz=np.array([r[1] for r in rows]) / (2.0 * np.pi),
        damping_ratio=np.array([r[2] for r in rows]),
        overdamped=np.array([r[3] for r in rows], dtype=bool),
        dominant=tuple(dof_names[int(np.argmax(s))] for s in shares),
        natural_hz=np.array([r[0] for r in rows]) / (2.0 * np.pi),
        eigenvalues=np.array([r[4] for r in rows], dtype=complex),
        energy_shares=shares, dof_names=dof_names, undamped_names=undamped_names)


def half_car_modes(car, c_front_wheel, c_rear_wheel):
    """Modes of the half car (eqs. 2.42-2.52): every complex eigenvalue pair is a mode.

    Damped frequencies and damping ratios come from the eigenvalues lambda of the first-order
    state matrix (:func:`state_matrix` of :func:`half_car_matrices`): f_d = Im lambda / 2 pi and
    zeta = -Re lambda / |lambda|. Only real eigenvalues are overdamped. Each mode is named by its
    kinetic-energy shares over front wheel hop, rear wheel hop, heave and pitch: each of the four
    is the first name of exactly one mode (the assignment with the largest summed shares), a
    mode with a second large share is named for both ("pitch / rear wheel hop"), and the shares
    are in :attr:`Modes.energy_shares`. Undamped frequencies from eig(K, M) are kept in
    :attr:`Modes.undamped_hz`.

    For the thesis car at 4250/3000 N*s/m at the wheel: 1.92 Hz (zeta 0.35, heave), 7.83 Hz
    (zeta 0.24, rear wheel hop / pitch: 40 % rear wheel, 48 % pitch energy, the body's pitch
    being the overdamped pair), 9.71 Hz (zeta 0.45, front / rear wheel hop) and one overdamped
    pitch pair.

    Parameters
    ----------
    car : Vehicle
    c_front_wheel, c_rear_wheel : float
        Damping at the wheel [N*s/m].

    Returns
    -------
    Modes
        Four modes, ascending natural frequency.
    """
    m, c, k = half_car_matrices(car, c_front_wheel, c_rear_wheel)
    return modes_from_matrices(m, c, k, _DOF_NAMES)


def quarter_car_matrices(car, c_wheel, axle="front"):
    """Mass, damping and stiffness matrices of the quarter car (eq. 2.21), DOF order
    (unsprung z_u, sprung z_s).

    Parameters
    ----------
    car : Vehicle
        The corner's sprung mass (static corner load / g - m_u), wheel rate and tyre.
    c_wheel : float
        Suspension damping at the wheel [N*s/m], finite and >= 0.
    axle : {"front", "rear"}

    Returns
    -------
    M, C, K : ndarray (2, 2)
        [kg], [N*s/m], [N/m].
    """
    c_wheel = float(_damping(c_wheel, "c_wheel"))
    m_s = car.corner_sprung_mass_kg(axle)
    k_s, k_t, c_t = car.k_wheel(axle), car.k_tyre(axle), car.c_tyre(axle)
    m = np.diag([car.m_u(axle), m_s])
    c = np.array([[c_t + c_wheel, -c_wheel], [-c_wheel, c_wheel]])
    k = np.array([[k_t + k_s, -k_s], [-k_s, k_s]])
    return m, c, k


def quarter_car_modes(car, c_wheel, axle="front"):
    """Modes of the quarter car (eq. 2.21): wheel hop and body bounce, from the state matrix.

    As :func:`half_car_modes`, for the two DOFs (unsprung "wheel hop", sprung "body bounce").

    Parameters
    ----------
    car : Vehicle
    c_wheel : float
        Suspension damping at the wheel [N*s/m].
    axle : {"front", "rear"}

    Returns
    -------
    Modes
        Two modes, ascending natural frequency.
    """
    m, c, k = quarter_car_matrices(car, c_wheel, axle)
    return modes_from_matrices(m, c, k, _QUARTER_DOF_NAMES)
