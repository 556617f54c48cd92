"""Full-car (7-DOF) ride model with a rear live axle: matrices, frequency response and a compiled time-domain integrator.

Degrees of freedom (``q``, all measured from the static ride position of the car at rest without
downforce; displacements up positive, pitch nose-down positive, roll right side down positive):

====  ==================  ================================================================
 q    column              meaning
====  ==================  ================================================================
 0    ``heave_m``         sprung-mass heave at the CoG [m], mass 2*m_half
 1    ``pitch_rad``       sprung-mass pitch [rad], inertia 2*I_half (eq. 2.34 doubled)
 2    ``roll_rad``        sprung-mass roll about the CoG [rad], inertia ``i_roll_kg_m2``
 3    ``z_u_FL_m``        front-left wheel hop [m] (independent double wishbone)
 4    ``z_u_FR_m``        front-right wheel hop [m]
 5    ``axle_heave_m``    rear live-axle heave [m], mass 2*m_u_rear (thesis section 1.3.3)
 6    ``axle_roll_rad``   rear live-axle roll (tramp) [rad], inertia ``i_axle_roll_effective``
====  ==================  ================================================================

Geometry.  With b = track/2 and s = (rear spring spacing)/2 the body points are
``z_body_F{L,R} = heave - l_F*pitch ± b*roll`` (left +, right -) and
``z_body_R{L,R} = heave + l_R*pitch ± s*roll``; the wheels under the rear tyres are
``axle_heave ± b*axle_roll`` and the rear spring/damper units sit on the axle at ``± s``.

Suspension units.  The deflection at each unit, bump (compression) positive, is the wheel-side point
minus the body point, "at the wheel" for the front (wheel-rate model) and at the unit's station on
the axle for the rear (in heave the same as at the wheel; with the default spacing = track it is the
wheel in roll too).  The spring acts with the wheel rate ``k_wheel_*``; the damper travel is
MR times that deflection, so a damper given at the damper acts with c_wheel = c_damper*MR^2 and
v_knee_wheel = v_knee_damper/MR (eqs. 1.5, 1.6).  Anti-roll bars add
``k_arb*(delta_left - delta_right)`` to the left wheel and minus that to the right, with the wheel
travels taken at the wheels.

Tyres.  Point-follower springs (and dampers) under each wheel.  A tyre's total load is the static
corner load ``car.static_corner_load_n(axle)`` plus its deflection force plus any load transfer put
straight into it (``loads["tyre_n"]``); it cannot pull: when the load would go below zero it is
zero and the tyre is airborne.

The time-domain integrator is a classical fixed-step RK4 compiled with numba (``cache=True``, so the
compiled code is stored on disk in ``dampviz/__pycache__``).  Inputs sampled at ``dt_s`` are
linearly interpolated inside each sample interval; the integration step is ``dt_s/n_sub`` with
``n_sub`` chosen so that the step is at most ``max_step_s`` (default 1 ms) and small enough for
the stiffest mode: |lambda|_max * step <= :data:`RK4_STABILITY_RADIUS` (2) for the linearised car
with each corner's largest damping coefficient.  Classical RK4 is stable for every eigenvalue in
the left half-disk of radius 2.6 (its stability boundary crosses the real axis at -2.785 and the
imaginary axis at +-2.83), so 2 keeps a margin for the piecewise-linear dampers switching between
zones.  A run's cost is bounded: one run may take at most
:data:`dampviz.limits.MAX_RK4_STEPS` steps (samples x sub-steps), and a run that would need more
(a very stiff damper on a light wheel, a long run with a fine step) is refused with a message
naming the stiffest mode, before any integration (:func:`integration_cost`).  Inside the
plausibility ranges of :mod:`dampviz.limits` a simulated lap and a 30 s rig chirp at the defaults
stay within the bound.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from numba import njit

from .errors import DampvizError
from .frf import modes_from_matrices
from .limits import MAX_RK4_STEPS, WHEEL_LIMITS

__all__ = ["CORNERS", "DOF_NAMES", "MODE_DOF_NAMES", "FullCarModel", "FullCarFrf",
           "IntegrationCost", "full_car_model", "full_car_frf", "full_car_modes",
           "damper_params_at_wheel", "integration_cost", "simulate_full_car",
           "RK4_STABILITY_RADIUS"]

from .damper import CORNERS  # noqa: E402 (defined once, in damper.py)
DOF_NAMES = ("heave_m", "pitch_rad", "roll_rad", "z_u_FL_m", "z_u_FR_m", "axle_heave_m",
             "axle_roll_rad")
#: The DOFs as the modes name them (:func:`full_car_modes`), in the order of :data:`DOF_NAMES`.
#: the coordinates the full car's modes are named in: the body's three, the front wheels in phase
#: (hop) and in anti-phase (tramp), and the rear axle's hop and tramp (the front wheels'
#: displacements are FL = hop + tramp, FR = hop - tramp)
MODE_DOF_NAMES = ("heave", "pitch", "roll", "front wheel hop", "front wheel tramp",
                  "rear axle hop", "rear axle tramp")
_AXLE_OF = {"FL": "front", "FR": "front", "RL": "rear", "RR": "rear"}
_LOAD_KEYS = ("heave_n", "pitch_nm", "roll_nm", "tyre_n")


# ------------------------------------------------------------------------------------------
# linear part of the model
# ------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class FullCarModel:
    """Mass, stiffness and kinematics of the 7-DOF full car (damping excluded).

    Attributes
    ----------
    m_diag : ndarray, shape (7,)
        Diagonal mass matrix [kg, kg*m^2] in the order of :data:`DOF_NAMES`.
    j_susp : ndarray, shape (4, 7)
        Deflection of each suspension unit (FL, FR, RL, RR; bump positive, at the wheel for the
        front, at the unit's station on the axle for the rear) per unit of each DOF [m/m, m/rad].
    j_tyre : ndarray, shape (4, 7)
        Vertical displacement of the wheel under each tyre per unit of each DOF.
    k_susp_n_m : ndarray, shape (4,)
        Suspension rate at the wheel (front) / at the unit station (rear) [N/m].
    k_arb : ndarray, shape (4, 4)
        Anti-roll-bar stiffness in unit deflections [N/m].
    k_tyre_n_m, c_tyre_ns_m : ndarray, shape (4,)
        Tyre rate [N/m] and tyre damping [N*s/m].
    mr : ndarray, shape (4,)
        Motion ratio of each unit: damper travel per unit of the deflection in ``j_susp`` [-].
    static_tyre_load_n : ndarray, shape (4,)
        Static corner loads without downforce [N].
    k_matrix : ndarray, shape (7, 7)
        Stiffness matrix: springs, anti-roll bars and tyres [N/m ...].
    c_tyre_matrix : ndarray, shape (7, 7)
        Damping matrix of the tyres alone [N*s/m ...].
    """

    m_diag: np.ndarray
    j_susp: np.ndarray
    j_tyre: np.ndarray
    k_susp_n_m: np.ndarray
    k_arb: np.ndarray
    k_tyre_n_m: np.ndarray
    c_tyre_ns_m: np.ndarray
    mr: np.ndarray
    static_tyre_load_n: np.ndarray
    k_matrix: np.ndarray
    c_tyre_matrix: np.ndarray
    l_front_m: float
    l_rear_m: float

    def damping_matrix(self, c_wheel_ns_m) -> np.ndarray:
        """Damping matrix for linear dampers ``c_wheel_ns_m`` (4,) at the wheel (front) / unit
        station (rear) [N*s/m], tyre damping included."""
        c = np.asarray(c_wheel_ns_m, dtype=float)
        return self.j_susp.T @ (c[:, None] * self.j_susp) + self.c_tyre_matrix

    def generalized_force(self, heave_n=0.0, pitch_nm=0.0, roll_nm=0.0, downforce_front_n=0.0,
                          downforce_rear_n=0.0) -> np.ndarray:
        """Generalised force vector (7,) of sprung-mass loads and downforce [N, N*m].

        Parameters
        ----------
        heave_n : float
            Force on the sprung mass at the CoG, up positive [N].
        pitch_nm, roll_nm : float
            Pitch moment (nose-down +) and roll moment (right side down +) [N*m].
        downforce_front_n, downforce_rear_n : float
            Downforce at the front and rear axle lines, down positive [N].
        """
        f = np.zeros(7)
        f[0] = heave_n - downforce_front_n - downforce_rear_n
        f[1] = pitch_nm + downforce_front_n * self.l_front_m - downforce_rear_n * self.l_rear_m
        f[2] = roll_nm
        return f

    def static_deflection(self, downforce_front_n=0.0, downforce_rear_n=0.0) -> np.ndarray:
        """Static equilibrium q0 (7,) under constant downforce: solves K q0 = F [m, rad].

        Parameters
        ----------
        downforce_front_n, downforce_rear_n : float
            Downforce at the front and rear axle lines [N].
        """
        f = self.generalized_force(downforce_front_n=downforce_front_n,
                                   downforce_rear_n=downforce_rear_n)
        return np.linalg.solve(self.k_matrix, f)

    def static_tyre_loads(self, downforce_front_n=0.0, downforce_rear_n=0.0) -> np.ndarray:
        """Static tyre loads (4,) FL, FR, RL, RR with downforce [N].

        The static corner loads ``car.static_corner_load_n(axle)`` plus each tyre's share of
        the downforce.

        Parameters
        ----------
        downforce_front_n, downforce_rear_n : float
            Downforce at the front and rear axle lines [N].
        """
        q0 = self.static_deflection(downforce_front_n, downforce_rear_n)
        return self.static_tyre_load_n - self.k_tyre_n_m * (self.j_tyre @ q0)


def full_car_model(car) -> FullCarModel:
    """Build the linear matrices of the 7-DOF full car from a :class:`~dampviz.Vehicle`.

    Parameters
    ----------
    car : Vehicle
        Sprung mass 2*m_half, pitch inertia 2*I_half, roll inertia ``i_roll_kg_m2``, front wheels
        m_u_front each, rear live axle 2*m_u_rear with roll inertia
        ``i_axle_roll_effective_kg_m2``; wheel rates, tyre rates and damping per axle; MR per axle;
        anti-roll bars at the wheel; rear spring spacing.

    Returns
    -------
    FullCarModel
    """
    b = car.track_m / 2.0
    s = car.rear_spring_spacing_effective_m / 2.0
    lf, lr = car.l_front_m, car.l_rear_m
    m_diag = np.array([2.0 * car.m_half_kg, 2.0 * car.i_pitch_half_kg_m2, car.i_roll_kg_m2,
                       car.m_u_front_kg, car.m_u_front_kg, 2.0 * car.m_u_rear_kg,
                       car.i_axle_roll_effective_kg_m2])
    # suspension deflection (bump +) = wheel-side point - body point
    j_susp = np.array([
        [-1.0, lf, -b, 1.0, 0.0, 0.0, 0.0],    # FL: z_FL - (z - lf*th + b*phi)
        [-1.0, lf, b, 0.0, 1.0, 0.0, 0.0],     # FR: z_FR - (z - lf*th - b*phi)
        [-1.0, -lr, -s, 0.0, 0.0, 1.0, s],     # RL: (za + s*pa) - (z + lr*th + s*phi)
        [-1.0, -lr, s, 0.0, 0.0, 1.0, -s],     # RR: (za - s*pa) - (z + lr*th - s*phi)
    ])
    j_tyre = np.array([
        [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, b],
        [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, -b],
    ])
    k_susp = np.array([car.k_wheel_front_n_m] * 2 + [car.k_wheel_rear_n_m] * 2)
    # anti-roll bars: rate at the wheel per unit of left-right wheel travel difference; the rear
    # wheel travel difference is (b/s) times the difference at the unit stations
    k_arb = np.zeros((4, 4))
    pair = np.array([[1.0, -1.0], [-1.0, 1.0]])
    k_arb[:2, :2] = car.k_arb_front_n_m * pair
    k_arb[2:, 2:] = car.k_arb_rear_n_m * (b / s) ** 2 * pair
    k_t = np.array([car.k_tyre_front_n_m] * 2 + [car.k_tyre_rear_n_m] * 2)
    c_t = np.array([car.c_tyre_front_ns_m] * 2 + [car.c_tyre_rear_ns_m] * 2)
    mr = np.array([car.mr_front] * 2 + [car.mr_rear] * 2)
    f0 = np.array([car.static_corner_load_n(_AXLE_OF[c]) for c in CORNERS])
    k_matrix = (j_susp.T @ ((k_susp[:, None] * np.eye(4) + k_arb) @ j_susp)
                + j_tyre.T @ (k_t[:, None] * j_tyre))
    c_tyre_matrix = j_tyre.T @ (c_t[:, None] * j_tyre)
    return FullCarModel(m_diag=m_diag, j_susp=j_susp, j_tyre=j_tyre, k_susp_n_m=k_susp,
                        k_arb=k_arb, k_tyre_n_m=k_t, c_tyre_ns_m=c_t, mr=mr,
                        static_tyre_load_n=f0, k_matrix=k_matrix, c_tyre_matrix=c_tyre_matrix,
                        l_front_m=lf, l_rear_m=lr)


# ------------------------------------------------------------------------------------------
# frequency domain
# ------------------------------------------------------------------------------------------
@njit(cache=True)
def _gauss_solve(a, rhs, x, inv_diag):
    """Solve a x = rhs in place (complex, Gaussian elimination with partial pivoting); the pivots'
    inverses are formed as conj(d)/|d|^2 (cheaper than complex division)."""
    n = a.shape[0]
    for col in range(n):
        piv = col
        best = abs(a[col, col].real) + abs(a[col, col].imag)
        for r in range(col + 1, n):
            val = abs(a[r, col].real) + abs(a[r, col].imag)
            if val > best:
                best = val
                piv = r
        if piv != col:
            for s in range(n):
                tmp = a[col, s]
                a[col, s] = a[piv, s]
                a[piv, s] = tmp
            tmp = rhs[col]
            rhs[col] = rhs[piv]
            rhs[piv] = tmp
        d = a[col, col]
        mag2 = d.real * d.real + d.imag * d.imag
        inv = complex(d.real / mag2, -d.imag / mag2)
        inv_diag[col] = inv
        for r in range(col + 1, n):
            fac = a[r, col]
            if fac.real == 0.0 and fac.imag == 0.0:
                continue
            fac = fac * inv
            for s in range(col, n):
                a[r, s] -= fac * a[col, s]
            rhs[r] -= fac * rhs[col]
    for r in range(n - 1, -1, -1):
        v = rhs[r]
        for s in range(r + 1, n):
            v -= a[r, s] * x[s]
        x[r] = v * inv_diag[r]


@njit(cache=True)
def _assemble(k_r, cm, m_r, rhs_k, rhs_c, om, a, rhs):
    n = k_r.shape[0]
    for r in range(n):
        for s in range(n):
            a[r, s] = complex(k_r[r, s] - om * om * m_r[r, s], om * cm[r, s])
        rhs[r] = complex(rhs_k[r], om * rhs_c[r])


@njit(cache=True)
def _damping_row(c0_r, cu_r, c_row, cm):
    n = c0_r.shape[0]
    for r in range(n):
        for s in range(n):
            v = c0_r[r, s]
            for i in range(cu_r.shape[0]):
                v += c_row[i] * cu_r[i, r, s]
            cm[r, s] = v


@njit(cache=True)
def _frf_solve(k_r, c0_r, cu_r, m_r, c_batch, w, rhs_k, rhs_c):
    """Solve (K + jw(C0 + sum_i c_i Cu_i) - w^2 M) X = (Fk + jw Fc) for a batch of damping rows
    and frequencies. Returns X (nb, nf, n)."""
    n = k_r.shape[0]
    nb = c_batch.shape[0]
    nf = w.shape[0]
    out = np.empty((nb, nf, n), np.complex128)
    a = np.empty((n, n), np.complex128)
    rhs = np.empty(n, np.complex128)
    cm = np.empty((n, n))
    x = np.empty(n, np.complex128)
    inv_diag = np.empty(n, np.complex128)
    for ib in range(nb):
        _damping_row(c0_r, cu_r, c_batch[ib], cm)
        for jf in range(nf):
            _assemble(k_r, cm, m_r, rhs_k, rhs_c, w[jf], a, rhs)
            _gauss_solve(a, rhs, x, inv_diag)
            for r in range(n):
                out[ib, jf, r] = x[r]
    return out


@njit(cache=True)
def _frf_tyre_deflection(k_r, c0_r, cu_r, m_r, c_batch, w, rhs_k, rhs_c, jt_r, posts):
    """|post_i - wheel_i| per unit pattern amplitude, shape (nb, nf, 4), for the same systems as
    :func:`_frf_solve`; jt_r (4, n) maps the reduced DOFs to the wheel under each tyre."""
    n = k_r.shape[0]
    nb = c_batch.shape[0]
    nf = w.shape[0]
    out = np.empty((nb, nf, 4))
    a = np.empty((n, n), np.complex128)
    rhs = np.empty(n, np.complex128)
    cm = np.empty((n, n))
    x = np.empty(n, np.complex128)
    inv_diag = np.empty(n, np.complex128)
    for ib in range(nb):
        _damping_row(c0_r, cu_r, c_batch[ib], cm)
        for jf in range(nf):
            _assemble(k_r, cm, m_r, rhs_k, rhs_c, w[jf], a, rhs)
            _gauss_solve(a, rhs, x, inv_diag)
            for i in range(4):
                z = complex(posts[i], 0.0)
                for r in range(n):
                    z -= jt_r[i, r] * x[r]
                out[ib, jf, i] = abs(z)
    return out


def _reduced_system(model: FullCarModel, posts, basis):
    t = np.eye(7) if basis is None else np.asarray(basis, dtype=float)
    js = model.j_susp
    cu = np.stack([np.outer(js[i], js[i]) for i in range(4)])
    c = np.ascontiguousarray
    k_r = c(t.T @ model.k_matrix @ t)
    c0_r = c(t.T @ model.c_tyre_matrix @ t)
    cu_r = c(np.einsum("ja,ijk,kb->iab", t, cu, t))
    m_r = c(t.T @ np.diag(model.m_diag) @ t)
    rhs_k = c(t.T @ (model.j_tyre.T @ (model.k_tyre_n_m * posts)))
    rhs_c = c(t.T @ (model.j_tyre.T @ (model.c_tyre_ns_m * posts)))
    return t, k_r, c0_r, cu_r, m_r, rhs_k, rhs_c


def _tyre_deflection_linear(model: FullCarModel, c_corners, f_hz, posts, basis=None):
    """|post - wheel| (nb, nf, 4) per unit pattern amplitude, for linear dampers c_corners
    (nb, 4) at the wheel, solved on ``basis`` (7, n) (identity if None)."""
    posts = np.asarray(posts, dtype=float)
    t, k_r, c0_r, cu_r, m_r, rhs_k, rhs_c = _reduced_system(model, posts, basis)
    w = np.ascontiguousarray(2.0 * np.pi * np.asarray(f_hz, dtype=float))
    return _frf_tyre_deflection(k_r, c0_r, cu_r, m_r,
                                np.ascontiguousarray(c_corners, dtype=float), w, rhs_k, rhs_c,
                                np.ascontiguousarray(model.j_tyre @ t), posts)


def _solve_linear(model: FullCarModel, c_corners, f_hz, posts, basis=None):
    """Complex DOF response q (nb, nf, 7) per unit post pattern ``posts`` (4,) for linear dampers
    ``c_corners`` (nb, 4) at the wheel, projected on ``basis`` (7, n) (identity if None)."""
    posts = np.asarray(posts, dtype=float)
    t, k_r, c0_r, cu_r, m_r, rhs_k, rhs_c = _reduced_system(model, posts, basis)
    w = np.ascontiguousarray(2.0 * np.pi * np.asarray(f_hz, dtype=float))
    xr = _frf_solve(k_r, c0_r, cu_r, m_r, np.ascontiguousarray(c_corners, dtype=float), w,
                    rhs_k, rhs_c)
    return xr @ t.T


@dataclass(frozen=True, eq=False)
class FullCarFrf:
    """Frequency response of the full car to a post pattern of unit amplitude.

    Attributes
    ----------
    f_hz : ndarray, shape (nf,)
        Frequencies [Hz].
    posts : ndarray, shape (4,)
        Post amplitudes FL, FR, RL, RR of the pattern [m per m].
    q : ndarray, complex, shape (..., nf, 7)
        DOF responses per m of post amplitude, in the order of :data:`DOF_NAMES`.
    wheel : ndarray, complex, shape (..., nf, 4)
        Wheel displacement under each tyre per m (H_u of each corner when its post is 1).
    tyre_force_n_per_m : ndarray, complex, shape (..., nf, 4)
        Dynamic tyre load per m, (k_t + jw c_t)(post - wheel) [N/m].
    suspension : ndarray, complex, shape (..., nf, 4)
        Suspension deflection at the wheel / unit station per m, bump positive [m/m].
    """

    f_hz: np.ndarray
    posts: np.ndarray
    q: np.ndarray
    wheel: np.ndarray
    tyre_force_n_per_m: np.ndarray
    suspension: np.ndarray


def _corner_coefficients(c_wheel):
    """(…, 4) array of linear wheel coefficients from a float, dict or array."""
    if isinstance(c_wheel, dict):
        by = _check_corner_keys(c_wheel, "c_wheel")
        c = np.array([float(c_wheel[k if by == "corners" else _AXLE_OF[k]]) for k in CORNERS])
    else:
        c = np.asarray(c_wheel, dtype=float)
        if c.ndim == 0:
            c = np.full(4, float(c))
        elif c.shape[-1] != 4:
            raise DampvizError(f"c_wheel must be a float, a dict of corners or an array whose last "
                               f"axis has length 4 (FL, FR, RL, RR), got shape {c.shape}")
    if np.any(~np.isfinite(c)) or np.any(c < 0):
        raise DampvizError(f"damping coefficient c_wheel must be finite and >= 0 N*s/m, got {c}")
    return c


def full_car_frf(car, c_wheel, f_hz, posts=(1.0, 1.0, 1.0, 1.0)) -> FullCarFrf:
    """Complex FRFs of the 7-DOF full car with linear dampers, by solving (K + jwC - w^2 M) X = F.

    The full-car analogue of the half-car system of eqs. 2.42-2.55: with ``posts`` all 1 and equal
    left/right damping it reproduces the half car (sprung mass 2*m_half, pitch inertia 2*I_half).

    Parameters
    ----------
    car : Vehicle
    c_wheel : float, dict or ndarray (..., 4)
        Linear damping coefficients at the wheel (rear: at the unit station) for FL, FR, RL, RR
        [N*s/m]. A float applies to every corner.
    f_hz : float or ndarray (nf,)
        Frequencies [Hz].
    posts : sequence of 4 floats
        Post (road) amplitude pattern FL, FR, RL, RR [m per m], e.g. (1, 1, 1, 1) heave,
        (1, -1, 1, -1) roll.

    Returns
    -------
    FullCarFrf
    """
    model = full_car_model(car)
    c = _corner_coefficients(c_wheel)
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    if f.ndim != 1 or np.any(~np.isfinite(f)) or np.any(f < 0):
        raise DampvizError(f"f_hz must be a 1-D array of finite frequencies >= 0 Hz, got {f_hz}")
    p = np.asarray(posts, dtype=float)
    if p.shape != (4,) or np.any(~np.isfinite(p)):
        raise DampvizError(f"posts must be 4 finite amplitudes (FL, FR, RL, RR), got {posts}")
    lead = c.shape[:-1]
    q = _solve_linear(model, c.reshape(-1, 4), f, p).reshape(lead + (f.size, 7))
    wheel = q @ model.j_tyre.T
    susp = q @ model.j_susp.T
    w = 2.0 * np.pi * f[:, None]
    tyre = (model.k_tyre_n_m + 1j * w * model.c_tyre_ns_m) * (p - wheel)
    return FullCarFrf(f_hz=f, posts=p, q=q, wheel=wheel, tyre_force_n_per_m=tyre,
                      suspension=susp)


def full_car_modes(car, c_wheel):
    """Modes of the 7-DOF full car with linear dampers, from the eigenvalues of its state matrix.

    The full-car counterpart of :func:`dampviz.half_car_modes`: M, K of :func:`full_car_model`
    and C = J_s^T diag(c) J_s + C_tyre, through :func:`dampviz.modes_from_matrices`. Each
    complex-conjugate pair of eigenvalues lambda is an oscillating mode (damped frequency
    Im lambda / 2 pi, zeta = -Re lambda / |lambda|); a pair of real eigenvalues l1, l2 is an
    overdamped mode, with the zeta of the single-DOF system of the same poles,
    -(l1 + l2) / (2 sqrt(l1 l2)) >= 1. Modes are named by their kinetic-energy shares over
    :data:`MODE_DOF_NAMES` (heave, pitch, roll, the front wheels' hop and tramp, the rear axle's
    hop and tramp): the front wheels' two coordinates are taken in phase and in anti-phase
    (q = T q', M' = T^T M T, C' = T^T C T, K' = T^T K T: the same eigenvalues), so that a mode
    moving both front wheels together is named "front wheel hop", not for one wheel.

    Parameters
    ----------
    car : Vehicle
    c_wheel : float, dict or sequence of 4 floats
        Linear damping at the wheel (rear: at the unit station) for FL, FR, RL, RR [N*s/m]; a
        dict keyed by corner or by axle ("front", "rear"); a float applies to every corner.

    Returns
    -------
    Modes
        Seven modes in ascending natural frequency; ``dof_names`` are :data:`MODE_DOF_NAMES`.
    """
    c = _corner_coefficients(c_wheel)
    if c.shape != (4,):
        raise DampvizError(f"c_wheel must give one coefficient per corner (FL, FR, RL, RR), "
                           f"got shape {c.shape}")
    model = full_car_model(car)
    t = np.eye(7)
    t[3:5, 3:5] = [[1.0, 1.0], [1.0, -1.0]]         # (FL, FR) = (hop + tramp, hop - tramp)
    m_t = t.T @ np.diag(model.m_diag) @ t           # diagonal: the front wheels weigh the same
    return modes_from_matrices(m_t, t.T @ model.damping_matrix(c) @ t,
                               t.T @ model.k_matrix @ t, MODE_DOF_NAMES)


# ------------------------------------------------------------------------------------------
# dampers
# ------------------------------------------------------------------------------------------
def _check_corner_keys(d, what):
    keys = set(d)
    if keys == set(CORNERS):
        return "corners"
    if keys == {"front", "rear"}:
        return "axles"
    raise DampvizError(f"{what} must have the keys FL, FR, RL, RR (or front, rear), got "
                       f"{sorted(map(str, keys))}")


def _damper_tuple(d, where):
    """The 6 parameters of a duck-typed Damper (``.params()`` or the attributes)."""
    if hasattr(d, "params"):
        vals = tuple(float(v) for v in d.params())
    else:
        names = ("c_ls_bump", "c_hs_bump", "c_ls_rebound", "c_hs_rebound", "v_knee_bump",
                 "v_knee_rebound")
        try:
            vals = tuple(float(getattr(d, n)) for n in names)
        except AttributeError:
            raise DampvizError(f"damper {where} must be a Damper (with .params()) or a float "
                               f"coefficient at the wheel, got {type(d).__name__}") from None
    if len(vals) != 6 or not all(math.isfinite(v) and v > 0 for v in vals):
        raise DampvizError(f"damper {where}: the 6 parameters (c_ls_bump, c_hs_bump, "
                           f"c_ls_rebound, c_hs_rebound, v_knee_bump, v_knee_rebound) must be "
                           f"finite and > 0, got {vals}")
    return vals


def damper_params_at_wheel(car, dampers) -> np.ndarray:
    """Damper parameters per corner at the wheel, as the (4, 6) array the kernel uses.

    Parameters
    ----------
    car : Vehicle
    dampers : dict or Setup
        ``{"FL": d, "FR": d, "RL": d, "RR": d}`` (or ``{"front": d, "rear": d}``) where ``d`` is a
        Damper AT THE DAMPER (converted here: c_wheel = c_damper*MR^2, eq. 1.5; v_knee_wheel =
        v_knee_damper/MR, eq. 1.6) or a float, a linear coefficient AT THE WHEEL [N*s/m].
        A Setup gives each corner's ``damper_at_damper`` and ``mr``; its vehicle must equal ``car``.

    Returns
    -------
    ndarray, shape (4, 6)
        Rows FL, FR, RL, RR; columns c_ls_bump, c_hs_bump, c_ls_rebound, c_hs_rebound [N*s/m],
        v_knee_bump, v_knee_rebound [m/s], all at the wheel (rear: at the unit station).
    """
    out = np.empty((4, 6))
    if hasattr(dampers, "corner") and hasattr(dampers, "vehicle"):
        if dampers.vehicle != car:
            raise DampvizError("setup.vehicle differs from car: pass setup.vehicle as car")
        for i, name in enumerate(CORNERS):
            cs = dampers.corner(name)
            d = _damper_tuple(cs.damper_at_damper, f"setup corner {name}")
            mr = float(cs.mr)
            out[i] = (d[0] * mr ** 2, d[1] * mr ** 2, d[2] * mr ** 2, d[3] * mr ** 2,
                      d[4] / mr, d[5] / mr)
        return _check_wheel_range(out, "setup corner")
    if not isinstance(dampers, dict):
        raise DampvizError(f"dampers must be a dict of corners or a Setup, got "
                           f"{type(dampers).__name__}")
    kind = _check_corner_keys(dampers, "dampers")
    for i, name in enumerate(CORNERS):
        axle = _AXLE_OF[name]
        d = dampers[name] if kind == "corners" else dampers[axle]
        if isinstance(d, (int, float, np.floating, np.integer)) and not isinstance(d, bool):
            c = float(d)
            if not (math.isfinite(c) and c > 0):
                raise DampvizError(f"dampers[{name!r}]: linear coefficient at the wheel must be "
                                   f"> 0 N*s/m, got {d}")
            out[i] = (c, c, c, c, 1.0, 1.0)
        else:
            p = _damper_tuple(d, f"dampers[{name!r}]")
            mr = car.mr(axle)
            out[i] = (p[0] * mr ** 2, p[1] * mr ** 2, p[2] * mr ** 2, p[3] * mr ** 2,
                      p[4] / mr, p[5] / mr)
    return _check_wheel_range(out, "dampers")


_ZONES = ("c_ls_bump", "c_hs_bump", "c_ls_rebound", "c_hs_rebound")


def _check_wheel_range(dp, what):
    """Every zone's coefficient at the wheel inside ``c_wheel_ns_m`` of dampviz.limits."""
    limit = WHEEL_LIMITS["c_wheel_ns_m"]
    for i, corner in enumerate(CORNERS):
        for j, zone in enumerate(_ZONES):
            if not limit.lo <= dp[i, j] <= limit.hi:
                where = f"{what} {corner}" if what == "setup corner" else f"{what}[{corner!r}]"
                limit.check(float(dp[i, j]), f"{where}: {zone} at the wheel")
    return dp


# ------------------------------------------------------------------------------------------
# time domain kernel
# ------------------------------------------------------------------------------------------
@njit(cache=True)
def _damper_force(v, p):
    """4-way piecewise-linear damper force [N] at velocity v [m/s], parameters p (6,); continuous
    at the knees: above the knee F = c_ls*v_knee + c_hs*(v - v_knee). Bump (v > 0) positive."""
    if v >= 0.0:
        if v <= p[4]:
            return p[0] * v
        return p[0] * p[4] + p[1] * (v - p[4])
    u = -v
    if u <= p[5]:
        return -p[2] * u
    return -(p[2] * p[5] + p[3] * (u - p[5]))


@njit(cache=True)
def _input(posts, loads_b, loads_t, has_loads, k, alpha, inv_dt, p, pd, fb, ft):
    """Linear interpolation of the inputs inside sample interval k at fraction alpha."""
    k1 = k + 1
    for i in range(4):
        d = posts[k1, i] - posts[k, i]
        p[i] = posts[k, i] + alpha * d
        pd[i] = d * inv_dt
    if has_loads:
        for i in range(3):
            fb[i] = loads_b[k, i] + alpha * (loads_b[k1, i] - loads_b[k, i])
        for i in range(4):
            ft[i] = loads_t[k, i] + alpha * (loads_t[k1, i] - loads_t[k, i])


@njit(cache=True)
def _eval(q, qd, p, pd, fb, ft, m_inv, js, jt, ks, karb, kt, ct, f0, dp, f_const,
          ds, dv, fs, load, qdd):
    """Accelerations qdd of the 7 DOFs; fills unit deflections ds, velocities dv, unit forces fs
    and tyre loads (clipped at 0)."""
    for i in range(4):
        a = 0.0
        b = 0.0
        for j in range(7):
            a += js[i, j] * q[j]
            b += js[i, j] * qd[j]
        ds[i] = a
        dv[i] = b
    for i in range(4):
        f = ks[i] * ds[i]
        for k in range(4):
            f += karb[i, k] * ds[k]
        fs[i] = f + _damper_force(dv[i], dp[i])
    for j in range(7):
        qdd[j] = f_const[j]
    qdd[0] += fb[0]
    qdd[1] += fb[1]
    qdd[2] += fb[2]
    for i in range(4):
        zw = 0.0
        vw = 0.0
        for j in range(7):
            zw += jt[i, j] * q[j]
            vw += jt[i, j] * qd[j]
        # ft: load put straight into the tyre by the links; the same force pushes the wheel down,
        # so it cancels in the wheel's balance until the tyre would have to pull
        tl = f0[i] + kt[i] * (p[i] - zw) + ct[i] * (pd[i] - vw) + ft[i]
        if tl < 0.0:
            tl = 0.0
        load[i] = tl
        g = tl - f0[i] - ft[i]
        for j in range(7):
            qdd[j] += jt[i, j] * g - js[i, j] * fs[i]
    for j in range(7):
        qdd[j] *= m_inv[j]


@njit(cache=True, nogil=True)  # nogil: dampviz.lap_time_sweep runs laps in threads
def _simulate_kernel(posts, loads_b, loads_t, has_loads, dt_in, n_sub, q0, m_inv, js, jt, ks,
                     karb, kt, ct, f0, dp, mr, f_const):
    """Fixed-step RK4 over T samples (n_sub steps per sample). Returns the recorded DOFs (T, 7),
    damper positions and velocities at the damper (T, 4), tyre loads (T, 4), airborne flags (T, 4)
    and the airborne time per tyre (4,) [s]."""
    n_t = posts.shape[0]
    out_q = np.empty((n_t, 7))
    out_pos = np.empty((n_t, 4))
    out_vel = np.empty((n_t, 4))
    out_load = np.empty((n_t, 4))
    out_air = np.zeros((n_t, 4), np.bool_)
    air_t = np.zeros(4)
    q = q0.copy()
    qd = np.zeros(7)
    p = np.zeros(4)
    pd = np.zeros(4)
    fb = np.zeros(3)
    ft = np.zeros(4)
    ds = np.empty(4)
    dv = np.empty(4)
    fs = np.empty(4)
    load = np.empty(4)
    a1 = np.empty(7)
    a2 = np.empty(7)
    a3 = np.empty(7)
    a4 = np.empty(7)
    v2 = np.empty(7)
    v3 = np.empty(7)
    v4 = np.empty(7)
    qs = np.empty(7)
    h = dt_in / n_sub
    inv_dt = 1.0 / dt_in
    for k in range(n_t):
        last = k == n_t - 1
        kk = k - 1 if last else k
        for m in range(n_sub):
            al = m / n_sub
            _input(posts, loads_b, loads_t, has_loads, kk, 1.0 if last else al, inv_dt,
                   p, pd, fb, ft)
            _eval(q, qd, p, pd, fb, ft, m_inv, js, jt, ks, karb, kt, ct, f0, dp, f_const,
                  ds, dv, fs, load, a1)
            if m == 0:
                for j in range(7):
                    out_q[k, j] = q[j]
                for i in range(4):
                    out_pos[k, i] = mr[i] * ds[i]
                    out_vel[k, i] = mr[i] * dv[i]
                    out_load[k, i] = load[i]
                    out_air[k, i] = load[i] <= 0.0
            if last:
                break
            for i in range(4):
                if load[i] <= 0.0:
                    air_t[i] += h
            # stage 2
            _input(posts, loads_b, loads_t, has_loads, k, (m + 0.5) / n_sub, inv_dt,
                   p, pd, fb, ft)
            for j in range(7):
                qs[j] = q[j] + 0.5 * h * qd[j]
                v2[j] = qd[j] + 0.5 * h * a1[j]
            _eval(qs, v2, p, pd, fb, ft, m_inv, js, jt, ks, karb, kt, ct, f0, dp, f_const,
                  ds, dv, fs, load, a2)
            # stage 3
            for j in range(7):
                qs[j] = q[j] + 0.5 * h * v2[j]
                v3[j] = qd[j] + 0.5 * h * a2[j]
            _eval(qs, v3, p, pd, fb, ft, m_inv, js, jt, ks, karb, kt, ct, f0, dp, f_const,
                  ds, dv, fs, load, a3)
            # stage 4
            _input(posts, loads_b, loads_t, has_loads, k, (m + 1.0) / n_sub, inv_dt,
                   p, pd, fb, ft)
            for j in range(7):
                qs[j] = q[j] + h * v3[j]
                v4[j] = qd[j] + h * a3[j]
            _eval(qs, v4, p, pd, fb, ft, m_inv, js, jt, ks, karb, kt, ct, f0, dp, f_const,
                  ds, dv, fs, load, a4)
            for j in range(7):
                q[j] += h / 6.0 * (qd[j] + 2.0 * v2[j] + 2.0 * v3[j] + v4[j])
                qd[j] += h / 6.0 * (a1[j] + 2.0 * a2[j] + 2.0 * a3[j] + a4[j])
    return out_q, out_pos, out_vel, out_load, out_air, air_t


# ------------------------------------------------------------------------------------------
# public time-domain entry point
# ------------------------------------------------------------------------------------------
#: |lambda|*h allowed for the stiffest mode of the linearised car; classical RK4 is stable in the
#: left half-disk of radius 2.6, the margin covers the dampers' switching between zones [-].
RK4_STABILITY_RADIUS = 2.0


@dataclass(frozen=True)
class IntegrationCost:
    """Cost of one time-domain run of the full car, known before it runs.

    Attributes
    ----------
    n_substeps : int
        RK4 steps per input sample.
    step_s : float
        RK4 step dt_s/n_substeps [s].
    n_steps : int
        RK4 steps of the whole run, (samples - 1)*n_substeps.
    lambda_max_1_s : float
        Largest |eigenvalue| of the linearised car with each corner's largest damping [1/s].
    stiffest_dof : str
        The DOF (:data:`DOF_NAMES`) that dominates that mode.
    max_steps : int
        The bound :data:`dampviz.limits.MAX_RK4_STEPS`.
    """

    n_substeps: int
    step_s: float
    n_steps: int
    lambda_max_1_s: float
    stiffest_dof: str
    max_steps: int = MAX_RK4_STEPS

    @property
    def within_bound(self) -> bool:
        """True if the run may go ahead (``n_steps <= max_steps``)."""
        return self.n_steps <= self.max_steps


def _cost(model, dp, dt_s, n_samples, max_step_s):
    """:class:`IntegrationCost` of the linearised car with each corner's largest coefficient."""
    c_max = dp[:, :4].max(axis=1)
    c = model.damping_matrix(c_max)
    m_inv = 1.0 / model.m_diag
    a = np.zeros((14, 14))
    a[:7, 7:] = np.eye(7)
    a[7:, :7] = -m_inv[:, None] * model.k_matrix
    a[7:, 7:] = -m_inv[:, None] * c
    lam_all, vec = np.linalg.eig(a)
    i = int(np.argmax(np.abs(lam_all)))
    lam = float(np.abs(lam_all[i]))
    # the dominating DOF, by kinetic energy share of the mode (velocity half of the vector)
    energy = model.m_diag * np.abs(vec[7:, i]) ** 2
    dof = DOF_NAMES[int(np.argmax(energy))]
    h = min(max_step_s, RK4_STABILITY_RADIUS / lam) if lam > 0 else max_step_s
    n_sub = max(1, int(math.ceil(dt_s / h * (1.0 - 1e-12))))
    return IntegrationCost(n_substeps=n_sub, step_s=dt_s / n_sub,
                           n_steps=max(n_samples - 1, 0) * n_sub, lambda_max_1_s=lam,
                           stiffest_dof=dof)


def _stable_substeps(model, dp, dt_s, max_step_s):
    """Number of RK4 steps per sample so that h <= max_step_s and
    |lambda|_max*h <= RK4_STABILITY_RADIUS for the linearised system with each corner's largest
    damping coefficient."""
    return _cost(model, dp, dt_s, 2, max_step_s).n_substeps


_DOF_WHAT = {"heave_m": "the sprung mass (m_half_kg)",
             "pitch_rad": "the pitch inertia (i_pitch_half_kg_m2)",
             "roll_rad": "the roll inertia (i_roll_kg_m2)",
             "z_u_FL_m": "the front unsprung mass (m_u_front_kg)",
             "z_u_FR_m": "the front unsprung mass (m_u_front_kg)",
             "axle_heave_m": "the rear axle mass (m_u_rear_kg)",
             "axle_roll_rad": "the rear axle roll inertia (i_axle_roll_kg_m2)"}


def _refuse(cost, n_samples, dt_s, dp, max_step_s):
    c_max = float(dp[:, :4].max())
    if cost.step_s * cost.lambda_max_1_s < 0.5 * RK4_STABILITY_RADIUS:
        # the step is set by max_step_s, not by stability: say so
        raise DampvizError(
            f"time-domain run refused: {n_samples} samples of {dt_s * 1e3:.4g} ms with "
            f"max_step_s = {max_step_s:g} s need {cost.n_steps} RK4 steps, more than the bound "
            f"of {cost.max_steps}; use a larger max_step_s (default 1 ms) or a shorter run")
    raise DampvizError(
        f"time-domain run refused: {n_samples} samples of {dt_s * 1e3:.4g} ms need "
        f"{cost.n_substeps} RK4 steps each, {cost.n_steps} in all, more than the bound of "
        f"{cost.max_steps}. The stiffest mode (|lambda| = {cost.lambda_max_1_s:.4g} 1/s, mostly "
        f"{_DOF_WHAT[cost.stiffest_dof]}) needs steps of at most "
        f"{RK4_STABILITY_RADIUS / cost.lambda_max_1_s * 1e3:.3g} ms. Lower the damping at the "
        f"wheel (largest now {c_max:.4g} N*s/m), raise that mass or inertia, or shorten the run.")


def integration_cost(car, dampers, dt_s, n_samples, *, max_step_s=1e-3) -> IntegrationCost:
    """What a run of :func:`simulate_full_car` will cost, without running it.

    Parameters
    ----------
    car : Vehicle
    dampers : dict or Setup
        As for :func:`simulate_full_car`.
    dt_s : float
        Sample interval of the inputs [s].
    n_samples : int
        Number of input samples T.
    max_step_s : float
        Largest RK4 step [s].

    Returns
    -------
    IntegrationCost
        ``n_steps = (T - 1)*n_substeps``; the run is refused if it exceeds ``max_steps``.
    """
    dp = damper_params_at_wheel(car, dampers)
    if not (isinstance(dt_s, (int, float)) and math.isfinite(dt_s) and dt_s > 0):
        raise DampvizError(f"dt_s must be > 0 s, got {dt_s!r}")
    if isinstance(n_samples, bool) or not isinstance(n_samples, (int, np.integer)) \
            or n_samples < 2:
        raise DampvizError(f"n_samples must be an integer >= 2, got {n_samples!r}")
    if not (math.isfinite(max_step_s) and max_step_s > 0):
        raise DampvizError(f"max_step_s must be > 0 s, got {max_step_s}")
    return _cost(full_car_model(car), dp, float(dt_s), int(n_samples), max_step_s)


def _prepare_loads(loads, n_t):
    if loads is None:
        return np.zeros((1, 3)), np.zeros((1, 4)), False
    if not isinstance(loads, dict):
        raise DampvizError(f"loads must be a dict with keys among {list(_LOAD_KEYS)}, got "
                           f"{type(loads).__name__}")
    unknown = sorted(set(loads) - set(_LOAD_KEYS))
    if unknown:
        raise DampvizError(f"loads: unknown key(s) {unknown}; known: {list(_LOAD_KEYS)}")
    lb = np.zeros((n_t, 3))
    lt = np.zeros((n_t, 4))
    for i, key in enumerate(_LOAD_KEYS[:3]):
        if key in loads:
            arr = np.asarray(loads[key], dtype=float)
            if arr.shape != (n_t,):
                raise DampvizError(f"loads[{key!r}] must have shape ({n_t},) like posts_m, got "
                                   f"{arr.shape}")
            lb[:, i] = arr
    if "tyre_n" in loads:
        arr = np.asarray(loads["tyre_n"], dtype=float)
        if arr.shape != (n_t, 4):
            raise DampvizError(f"loads['tyre_n'] must have shape ({n_t}, 4) like posts_m, got "
                               f"{arr.shape}")
        lt[:] = arr
    if not (np.all(np.isfinite(lb)) and np.all(np.isfinite(lt))):
        raise DampvizError("loads must be finite (no NaN or inf)")
    return lb, lt, True


@dataclass(frozen=True, eq=False)
class _RawSim:
    q: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    load: np.ndarray
    air: np.ndarray
    air_time_s: np.ndarray
    n_sub: int
    static_load_n: np.ndarray
    static_pos_m: np.ndarray


def _run(car, dp, posts, dt_s, loads=None, downforce_front_n=0.0, downforce_rear_n=0.0,
         max_step_s=1e-3, model=None):
    """Validated call of the compiled kernel; returns raw arrays (used by the rig)."""
    if model is None:
        model = full_car_model(car)
    posts = np.ascontiguousarray(posts, dtype=float)
    if posts.ndim != 2 or posts.shape[1] != 4 or posts.shape[0] < 2:
        raise DampvizError(f"posts_m must have shape (T, 4) with T >= 2 (FL, FR, RL, RR), got "
                           f"{posts.shape}")
    if not np.all(np.isfinite(posts)):
        raise DampvizError("posts_m must be finite (no NaN or inf)")
    if isinstance(dt_s, bool) or not isinstance(dt_s, (int, float, np.integer, np.floating)):
        raise DampvizError(f"dt_s must be a number [s], got {dt_s!r}")
    if not (math.isfinite(dt_s) and dt_s > 0):
        raise DampvizError(f"dt_s must be > 0 s, got {dt_s}")
    dt_s = float(dt_s)
    if not (math.isfinite(max_step_s) and max_step_s > 0):
        raise DampvizError(f"max_step_s must be > 0 s, got {max_step_s}")
    for name, val in (("downforce_front_n", downforce_front_n),
                      ("downforce_rear_n", downforce_rear_n)):
        if not math.isfinite(val):
            raise DampvizError(f"{name} must be finite [N], got {val}")
    static = model.static_tyre_loads(downforce_front_n, downforce_rear_n)
    if np.any(static <= 0):
        raise DampvizError(f"static tyre loads with downforce must be > 0 N, got {static}")
    lb, lt, has = _prepare_loads(loads, posts.shape[0])
    cost = _cost(model, dp, dt_s, posts.shape[0], max_step_s)
    if not cost.within_bound:
        _refuse(cost, posts.shape[0], dt_s, dp, max_step_s)
    n_sub = cost.n_substeps
    q0 = model.static_deflection(downforce_front_n, downforce_rear_n)
    f_const = model.generalized_force(downforce_front_n=downforce_front_n,
                                      downforce_rear_n=downforce_rear_n)
    res = _simulate_kernel(posts, lb, lt, has, float(dt_s), n_sub, q0, 1.0 / model.m_diag,
                           model.j_susp, model.j_tyre, model.k_susp_n_m, model.k_arb,
                           model.k_tyre_n_m, model.c_tyre_ns_m, model.static_tyre_load_n,
                           np.ascontiguousarray(dp, dtype=float), model.mr, f_const)
    q, pos, vel, load, air, air_t = res
    return _RawSim(q=q, pos=pos, vel=vel, load=load, air=air, air_time_s=air_t, n_sub=n_sub,
                   static_load_n=static, static_pos_m=model.mr * (model.j_susp @ q0))


def _history_columns(raw, posts_m=None):
    """The time-history columns of a run: DOFs, then (if given) ``post_{corner}_m``, then per
    corner damper position and velocity (at the damper, bump +), tyre load and airborne flag."""
    cols = {name: raw.q[:, j] for j, name in enumerate(DOF_NAMES)}
    groups = ([] if posts_m is None else [("post_{}_m", posts_m)]) + [
        ("damper_pos_{}_m", raw.pos), ("damper_vel_{}_m_s", raw.vel),
        ("tyre_load_{}_n", raw.load), ("airborne_{}", raw.air)]
    for pattern, arr in groups:
        for i, c in enumerate(CORNERS):
            cols[pattern.format(c)] = arr[:, i]
    return cols


def simulate_full_car(car, dampers, posts_m, dt_s, loads=None, downforce_front_n=0.0,
                      downforce_rear_n=0.0, *, max_step_s=1e-3) -> pd.DataFrame:
    """Simulate the 7-DOF full car over post (road) inputs with the non-linear 4-way dampers.

    Fixed-step RK4 (compiled, cached on disk) with the inputs linearly interpolated between
    samples. The car starts at rest in its static equilibrium under the constant downforce.

    Parameters
    ----------
    car : Vehicle
    dampers : dict or Setup
        Corner ("FL", "FR", "RL", "RR", or "front"/"rear") -> Damper AT THE DAMPER (converted
        through MR inside, eqs. 1.5 and 1.6) or a float, a linear coefficient AT THE WHEEL
        [N*s/m]; or a Setup (its ``vehicle`` must equal ``car``).
    posts_m : ndarray, shape (T, 4)
        Road / post displacement under FL, FR, RL, RR, up positive [m], sampled every ``dt_s``.
    dt_s : float
        Sample interval of the inputs and outputs [s].
    loads : dict, optional
        Arrays of length T: ``"heave_n"`` force on the sprung mass (up +) [N], ``"pitch_nm"``
        (nose-down +) [N*m], ``"roll_nm"`` (right-down +) [N*m], which act through the springs
        and dampers; and ``"tyre_n"`` (T, 4) [N], load transfer put straight into each tyre
        (geometric and unsprung load transfer): it is added to the tyre load, and the same force
        acts down on the wheel through the links, so it moves no DOF while the tyre stays on the
        road; its reaction is carried by the lateral forces, not by the springs. If it would make
        the load negative the tyre lifts off and the links pull the wheel up.
    downforce_front_n, downforce_rear_n : float
        Constant downforce on the front and rear axle [N]; the static loads include it.
    max_step_s : float
        Largest RK4 step [s] (default 1 ms = 1 kHz); smaller if stability needs it.

    Returns
    -------
    pandas.DataFrame
        Indexed by ``time_s``; columns ``heave_m, pitch_rad, roll_rad, z_u_FL_m, z_u_FR_m,
        axle_heave_m, axle_roll_rad`` (from the static position without downforce),
        ``damper_pos_{corner}_m`` (AT THE DAMPER, bump positive, 0 = static without downforce),
        ``damper_vel_{corner}_m_s`` (AT THE DAMPER, bump positive), ``tyre_load_{corner}_n``
        (total, >= 0) and ``airborne_{corner}`` (bool). ``df.attrs`` holds ``airborne_time_s``
        (dict corner -> time off the road [s], counted per integration step), ``n_substeps``,
        ``step_s``, ``static_tyre_load_n`` and ``static_damper_pos_m`` (dicts per corner).
    """
    dp = damper_params_at_wheel(car, dampers)
    raw = _run(car, dp, posts_m, dt_s, loads, downforce_front_n, downforce_rear_n, max_step_s)
    n_t = raw.q.shape[0]
    cols = _history_columns(raw)
    index = pd.Index(np.arange(n_t) * float(dt_s), name="time_s")
    df = pd.DataFrame(cols, index=index, copy=False)
    df.attrs["airborne_time_s"] = {c: float(raw.air_time_s[i]) for i, c in enumerate(CORNERS)}
    df.attrs["n_substeps"] = raw.n_sub
    df.attrs["step_s"] = float(dt_s) / raw.n_sub
    df.attrs["static_tyre_load_n"] = {c: float(raw.static_load_n[i])
                                      for i, c in enumerate(CORNERS)}
    df.attrs["static_damper_pos_m"] = {c: float(raw.static_pos_m[i])
                                       for i, c in enumerate(CORNERS)}
    return df
