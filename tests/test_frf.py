"""FRFs against closed forms (eqs. 2.13, 2.29, 2.30), independent linear solves, limits and modes."""
import numpy as np
import pytest
import scipy.linalg

import dampviz as dv

CAR = dv.Vehicle.v8_supercar()


def test_sdof_matches_eq_2_13():
    m, k = 345.0, 55000.0
    c = np.array([500.0, 3484.0, 6098.0])
    f = np.linspace(0, 30, 3001)
    h = dv.sdof_frf(m, k, c, f)
    assert h.shape == (3, 3001)
    w = 2 * np.pi * f
    closed = np.sqrt((k ** 2 + (w * c[:, None]) ** 2) / ((k - m * w ** 2) ** 2 + (c[:, None] * w) ** 2))
    np.testing.assert_allclose(np.abs(h), closed, rtol=1e-12)
    # eq. 2.7 as written, scalar path
    assert dv.sdof_frf(m, k, 3484.0, 2.5) == pytest.approx(
        (k + 1j * 5 * np.pi * 3484) / (k - m * (5 * np.pi) ** 2 + 1j * 5 * np.pi * 3484), rel=1e-14)


def _quarter_solve(m_s, m_u, k_s, k_t, c_s, c_t, f):
    w = 2 * np.pi * f
    a = np.array([[-m_u * w ** 2 + k_t + k_s + 1j * w * (c_t + c_s), -k_s - 1j * w * c_s],
                  [-k_s - 1j * w * c_s, -m_s * w ** 2 + k_s + 1j * w * c_s]])   # eq. 2.21
    return np.linalg.solve(a, np.array([k_t + 1j * w * c_t, 0.0]))


@pytest.mark.parametrize("axle", ["front", "rear"])
def test_quarter_car_matches_eq_2_21_solve(axle):
    car = CAR.replace(c_tyre_front_ns_m=150.0, c_tyre_rear_ns_m=90.0)
    c = np.array([1500.0, 4000.0])
    f = np.array([0.7, 1.9, 6.0, 11.3, 20.0])
    q = dv.quarter_car_frf(car, c, f, axle=axle)
    assert q.unsprung.shape == (2, 5)
    for i, ci in enumerate(c):
        for j, fj in enumerate(f):
            z2, z3 = _quarter_solve(car.corner_sprung_mass_kg(axle), car.m_u(axle), car.k_wheel(axle),
                                    car.k_tyre(axle), ci, car.c_tyre(axle), fj)
            assert q.unsprung[i, j] == pytest.approx(z2, rel=1e-12)
            assert q.sprung[i, j] == pytest.approx(z3, rel=1e-12)


def test_quarter_car_matches_appendix_b1_expression():
    # B.1's |G| expression with ms = 345.234 (the corner sprung mass), mu = 50, c = 3484
    ms, mu, ks, ku, c = CAR.corner_sprung_mass_kg("front"), 50.0, 55000.0, 305000.0, 3484.0
    f = np.arange(0, 1501) * 0.01
    w = 2 * np.pi * f
    g = np.abs(((-ms * w ** 2 + ks + c * 1j * w) * ku) /
               ((-mu * w ** 2 + ku + ks + 1j * w * c) * (-ms * w ** 2 + ks + c * 1j * w) - (ks + c * 1j * w) ** 2))
    np.testing.assert_allclose(np.abs(dv.quarter_car_frf(CAR, c, f).unsprung), g, rtol=1e-12)


def _half_matrix(car, cf, cr, w):
    """Eqs. 2.43-2.52 typed in from the thesis, independently of dampviz.frf."""
    lf, lb = car.l_front_m, car.l_rear_m
    k1s, k2s, k1u, k2u = car.k_wheel_front_n_m, car.k_wheel_rear_n_m, car.k_tyre_front_n_m, car.k_tyre_rear_n_m
    c1u, c2u = car.c_tyre_front_ns_m, car.c_tyre_rear_ns_m
    j = 1j
    a11 = -car.m_u_front_kg * w ** 2 + k1u + k1s + j * w * (c1u + cf)
    a22 = -car.m_u_rear_kg * w ** 2 + k2u + k2s + j * w * (c2u + cr)
    a33 = -car.m_half_kg * w ** 2 + k1s + k2s + j * w * (cf + cr)
    a44 = -car.i_pitch_half_kg_m2 * w ** 2 + k1s * lf ** 2 + k2s * lb ** 2 + j * w * (cf * lf ** 2 + cr * lb ** 2)
    a13 = -k1s - j * w * cf
    a14 = k1s * lf + j * w * cf * lf
    a23 = -k2s - j * w * cr
    a24 = -k2s * lb - j * w * cr * lb
    a34 = -k1s * lf + k2s * lb + j * w * (cr * lb - cf * lf)
    return np.array([[a11, 0, a13, a14], [0, a22, a23, a24], [a13, a23, a33, a34], [a14, a24, a34, a44]])


@pytest.mark.parametrize("speed", [None, 40.0])
def test_half_car_matches_independent_solve_of_eq_2_53(speed):
    car = CAR.replace(c_tyre_front_ns_m=200.0, c_tyre_rear_ns_m=100.0)
    pts = [(4250.0, 3000.0, 0.3), (1000.0, 8000.0, 1.8), (3000.0, 3000.0, 4.4), (6000.0, 2000.0, 12.5),
           (2500.0, 3500.0, 23.9)]
    for cf, cr, fr in pts:
        w = 2 * np.pi * fr
        a = _half_matrix(car, cf, cr, w)
        z2 = 1.0 if speed is None else np.exp(-1j * w * car.wheelbase_m / speed)
        rhs = np.array([car.k_tyre_front_n_m + 1j * w * 200.0, (car.k_tyre_rear_n_m + 1j * w * 100.0) * z2, 0, 0])
        x = np.linalg.solve(a, rhs)
        h = dv.half_car_frf(car, cf, cr, fr, speed_m_s=speed)
        got = np.array([h.front_unsprung, h.rear_unsprung, h.heave, h.pitch])
        np.testing.assert_allclose(got, x, rtol=1e-10)


def test_half_car_matrices_agree_with_eq_2_53():
    m, c, k = dv.half_car_matrices(CAR, 4250.0, 3000.0)
    w = 2 * np.pi * 3.3
    np.testing.assert_allclose(k - w ** 2 * m + 1j * w * c, _half_matrix(CAR, 4250.0, 3000.0, w), rtol=1e-14)


def test_broadcasting_scalar_and_array_paths_agree():
    f = np.arange(0, 2401) * 0.01
    cf = np.array([2000.0, 4250.0, 7000.0])
    cr = np.array([3000.0])
    h = dv.half_car_frf(CAR, cf, cr, f)
    assert h.front_unsprung.shape == (3, 2401)
    for i, c in enumerate(cf):
        hi = dv.half_car_frf(CAR, c, 3000.0, f)
        np.testing.assert_allclose(h.rear_unsprung[i], hi.rear_unsprung, rtol=1e-14)
        np.testing.assert_allclose(h.pitch[i], hi.pitch, rtol=1e-14, atol=1e-300)
    grid = dv.half_car_frf(CAR, cf[:, None], np.array([1000.0, 3000.0])[None, :], f[:7])
    assert grid.heave.shape == (3, 2, 7)


def test_static_limits():
    f = np.array([0.0, 1e-5])
    q = dv.quarter_car_frf(CAR, 4000.0, f, axle="rear")
    np.testing.assert_allclose(q.sprung, 1.0, atol=1e-8)
    np.testing.assert_allclose(q.unsprung, 1.0, atol=1e-8)
    h = dv.half_car_frf(CAR, 4250.0, 3000.0, f)
    for arr in (h.front_unsprung, h.rear_unsprung, h.heave):
        np.testing.assert_allclose(arr, 1.0, atol=1e-8)
    np.testing.assert_allclose(h.pitch, 0.0, atol=1e-8)
    np.testing.assert_allclose(dv.sdof_frf(345.0, 55000.0, 3000.0, f), 1.0, atol=1e-8)


def test_modes_undamped_match_eig():
    m, c, k = dv.half_car_matrices(CAR, 3000.0, 3000.0)
    ref = np.sort(np.sqrt(np.real(scipy.linalg.eigvals(k, m)))) / (2 * np.pi)
    modes = dv.half_car_modes(CAR, 3000.0, 3000.0)
    np.testing.assert_allclose(modes.undamped_hz, ref, rtol=1e-10)
    assert modes.undamped_names == ("heave", "pitch", "rear wheel hop", "front wheel hop")
    assert modes.dominant == ("heave", "pitch", "rear wheel hop", "front wheel hop")
    # the third mode holds 48 % rear wheel and 45 % pitch energy: named for both
    assert modes.names == ("heave", "pitch", "rear wheel hop / pitch", "front wheel hop")
    # state-space eigenvalues, checked independently
    n = 4
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(m, k), -np.linalg.solve(m, c)]])
    lam = np.linalg.eigvals(a)
    pos = np.sort(lam[lam.imag > 0].imag) / (2 * np.pi)
    np.testing.assert_allclose(np.sort(modes.damped_hz), pos, rtol=1e-9)


def test_light_damping_peaks_sit_at_damped_modes():
    c = 500.0
    modes = dv.half_car_modes(CAR, c, c)
    f = np.arange(0.2, 20.0, 0.0005)
    h = dv.half_car_frf(CAR, c, c, f)
    fd = dict(zip(modes.names, modes.damped_hz))

    def peak_near(arr, f0):
        sel = (f > 0.8 * f0) & (f < 1.2 * f0)
        return f[sel][np.argmax(np.abs(arr[sel]))]

    assert peak_near(h.heave, fd["heave"]) == pytest.approx(fd["heave"], rel=0.01)
    assert peak_near(h.pitch, fd["pitch"]) == pytest.approx(fd["pitch"], rel=0.01)
    assert peak_near(h.front_unsprung, fd["front wheel hop"]) == pytest.approx(fd["front wheel hop"], rel=0.01)
    assert peak_near(h.rear_unsprung, fd["rear wheel hop"]) == pytest.approx(fd["rear wheel hop"], rel=0.01)
    # light damping: the damped frequencies sit close to the undamped ones
    np.testing.assert_allclose(modes.damped_hz, modes.undamped_hz, rtol=0.01)
    assert not modes.overdamped.any()


def test_overdamped_modes_have_no_frequency():
    modes = dv.half_car_modes(CAR, 60000.0, 60000.0)
    assert modes.overdamped.sum() == 2
    assert np.isnan(modes.damped_hz[modes.overdamped]).all()
    assert (modes.damping_ratio[modes.overdamped] > 1).all()
    assert np.isfinite(modes.damped_hz[~modes.overdamped]).all()


def _direct_state_eigenvalues(m, c, k):
    n = m.shape[0]
    minv = np.linalg.inv(m)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -minv @ k
    a[n:, n:] = -minv @ c
    return scipy.linalg.eigvals(a)


def _check_against_eig(modes, lam, n):
    tol = 1e-7 * np.abs(lam)
    cplx = lam[lam.imag > tol]
    real = lam[np.abs(lam.imag) <= tol].real
    osc = ~modes.overdamped
    assert len(modes.names) == n
    assert osc.sum() == cplx.size
    assert modes.overdamped.sum() * 2 == real.size
    order = np.argsort(cplx.imag)
    np.testing.assert_allclose(np.sort(modes.damped_hz[osc]), cplx.imag[order] / (2 * np.pi),
                               rtol=1e-8)
    zeta_ref = (-cplx.real / np.abs(cplx))[order]
    np.testing.assert_allclose(modes.damping_ratio[osc][np.argsort(modes.damped_hz[osc])],
                               zeta_ref, rtol=1e-8, atol=1e-12)
    assert np.isnan(modes.damped_hz[modes.overdamped]).all()
    # every eigenvalue appears in exactly one mode
    got = np.sort_complex(np.round(modes.eigenvalues.ravel(), 6))
    np.testing.assert_allclose(got, np.sort_complex(np.round(lam, 6)), rtol=1e-6, atol=1e-6)
    for (l1, l2), z, od in zip(modes.eigenvalues, modes.damping_ratio, modes.overdamped):
        if od:       # equivalent SDOF of a real pair: l1*l2 = wn^2, -(l1 + l2) = 2 zeta wn
            assert z == pytest.approx(-(l1 + l2).real / (2 * np.sqrt((l1 * l2).real)), rel=1e-12)
            assert z >= 1.0
    np.testing.assert_allclose(modes.energy_shares.sum(axis=1), 1.0, rtol=1e-12)
    assert (np.diff(modes.natural_hz) >= 0).all()


@pytest.mark.parametrize("c_front", [0.0, 800.0, 2500.0, 4250.0, 8175.0, 20000.0, 60000.0])
@pytest.mark.parametrize("c_rear", [0.0, 1500.0, 3000.0, 3133.0, 12000.0, 60000.0])
def test_half_car_modes_are_every_state_eigenvalue_pair(c_front, c_rear):
    car = CAR.replace(c_tyre_front_ns_m=100.0) if c_front == 0.0 else CAR
    m, c, k = dv.half_car_matrices(car, c_front, c_rear)
    modes = dv.half_car_modes(car, c_front, c_rear)
    _check_against_eig(modes, _direct_state_eigenvalues(m, c, k), 4)
    # each eigenvalue is a root of det(M s^2 + C s + K) (eq. 2.53 with j w -> s)
    for lam in modes.eigenvalues.ravel():
        d = np.linalg.det(m * lam ** 2 + c * lam + k)
        scale = np.prod(np.abs(np.diag(m)) * abs(lam) ** 2 + np.abs(np.diag(k)))
        assert abs(d) < 1e-9 * scale


@pytest.mark.parametrize("axle", ["front", "rear"])
@pytest.mark.parametrize("c_wheel", [0.0, 300.0, 1500.0, 3000.0, 4250.0, 9000.0, 30000.0])
def test_quarter_car_modes_match_the_characteristic_quartic(axle, c_wheel):
    car = CAR.replace(c_tyre_front_ns_m=50.0, c_tyre_rear_ns_m=80.0)
    modes = dv.quarter_car_modes(car, c_wheel, axle)
    m_s, m_u = car.corner_sprung_mass_kg(axle), car.m_u(axle)
    k_s, k_t, c_t = car.k_wheel(axle), car.k_tyre(axle), car.c_tyre(axle)
    # det([[m_u s^2 + (c+c_t) s + k_s+k_t, -(c s + k_s)], [-(c s + k_s), m_s s^2 + c s + k_s]])
    p_u = np.array([m_u, c_wheel + c_t, k_s + k_t])
    p_s = np.array([m_s, c_wheel, k_s])
    p_c = np.array([c_wheel, k_s])
    lam = np.roots(np.polysub(np.polymul(p_u, p_s), np.polymul(p_c, p_c)))
    _check_against_eig(modes, lam, 2)
    m, c, k = dv.quarter_car_matrices(car, c_wheel, axle)
    np.testing.assert_allclose(np.sort_complex(_direct_state_eigenvalues(m, c, k)),
                               np.sort_complex(lam), rtol=1e-7)


def test_quarter_car_light_damping_is_the_uncoupled_pair():
    modes = dv.quarter_car_modes(CAR, 1e-3, "front")
    m_s, m_u = CAR.corner_sprung_mass_kg("front"), CAR.m_u_front_kg
    k_s, k_t = CAR.k_wheel_front_n_m, CAR.k_tyre_front_n_m
    # undamped two-mass frequencies: roots of m_s m_u w^4 - (m_s (k_s+k_t) + m_u k_s) w^2 + k_s k_t
    w2 = np.sort(np.roots([m_s * m_u, -(m_s * (k_s + k_t) + m_u * k_s), k_s * k_t]).real)
    np.testing.assert_allclose(modes.damped_hz, np.sqrt(w2) / (2 * np.pi), rtol=1e-9)
    assert modes.names == ("body bounce", "wheel hop")
    assert (modes.damping_ratio < 1e-5).all()


def test_issue_numbers_at_4250_3000():
    """The expert review's eigenvalues: three oscillating modes and one real pair."""
    modes = dv.half_car_modes(CAR, 4250.0, 3000.0)
    osc = ~modes.overdamped
    np.testing.assert_allclose(modes.damped_hz[osc], [1.92, 7.83, 9.71], atol=0.005)
    np.testing.assert_allclose(modes.damping_ratio[osc], [0.35, 0.24, 0.45], atol=0.005)
    assert modes.overdamped.sum() == 1
    assert modes.names[osc.nonzero()[0][0]] == "heave"
    # the real pair is the (overdamped) pitch mode, so the 7.83 Hz mode (48 % pitch, 40 % rear
    # wheel energy) is first named for the rear wheel: every DOF names one mode first
    assert modes.dominant[1] == "pitch" and modes.names[1] == "pitch"
    assert modes.dominant[2] == "pitch" and modes.names[2] == "rear wheel hop / pitch"
    assert sorted(n.split(" / ")[0] for n in modes.names) == sorted(modes.dof_names)


def test_issue_numbers_at_8175_3133():
    """The least-damped high-frequency mode, dropped before: 7.67 Hz, zeta 0.16, mixed."""
    modes = dv.half_car_modes(CAR, 8175.0, 3133.0)
    i = int(np.nanargmin(np.where(modes.damped_hz > 5.0, modes.damping_ratio, np.nan)))
    assert modes.damped_hz[i] == pytest.approx(7.67, abs=0.005)
    assert modes.damping_ratio[i] == pytest.approx(0.16, abs=0.005)
    assert modes.share(i, "pitch") == pytest.approx(0.52, abs=0.005)
    assert modes.share(i, "rear wheel hop") == pytest.approx(0.29, abs=0.005)
    assert modes.names[i] == "pitch / rear wheel hop"
    assert modes.label(i) == "pitch / rear wheel hop, 7.67 Hz, zeta 0.16"
    assert (~modes.overdamped).sum() == 3
    with pytest.raises(ValueError, match="dof must be one of"):
        modes.share(i, "roll")


def test_bad_inputs():
    with pytest.raises(ValueError, match="damping c_front_wheel must be finite and >= 0"):
        dv.half_car_frf(CAR, -1.0, 3000.0, [1.0])
    with pytest.raises(ValueError, match="frequencies f_hz must be finite and >= 0"):
        dv.quarter_car_frf(CAR, 3000.0, [-1.0])
    with pytest.raises(ValueError, match="speed_m_s must be > 0"):
        dv.half_car_frf(CAR, 3000.0, 3000.0, [1.0], speed_m_s=0.0)
    with pytest.raises(ValueError, match="axle must be 'front' or 'rear'"):
        dv.quarter_car_frf(CAR, 3000.0, [1.0], axle="left")
    with pytest.raises(ValueError, match="sdof_frf needs m_kg > 0"):
        dv.sdof_frf(0.0, 1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="damping c_front_wheel must be finite and >= 0"):
        dv.half_car_modes(CAR, -500.0, 500.0)
    with pytest.raises(ValueError, match="damping c_rear_wheel must be finite and >= 0"):
        dv.half_car_matrices(CAR, 500.0, np.nan)
    with pytest.raises(ValueError, match="damping c_wheel must be finite and >= 0"):
        dv.quarter_car_modes(CAR, -1.0, "rear")


@pytest.mark.parametrize("c_f, c_r", [(3000.0, 3000.0), (4250.0, 3000.0), (8175.0, 3133.0),
                                      (7790.0, 2604.0), (20000.0, 500.0)])
def test_every_dof_names_one_mode_first(c_f, c_r):
    """The first names are the assignment of modes to DOFs with the largest summed kinetic-energy
    share: checked against every permutation (4! of them)."""
    import itertools
    modes = dv.half_car_modes(CAR, c_f, c_r)
    sh = modes.energy_shares
    best = max(itertools.permutations(range(4)), key=lambda p: sum(sh[i, p[i]] for i in range(4)))
    first = tuple(n.split(" / ")[0] for n in modes.names)
    assert first == tuple(modes.dof_names[j] for j in best)
    assert sorted(first) == sorted(modes.dof_names)            # each DOF first exactly once
    for i, n in enumerate(modes.names):                        # a second name: a large share
        if " / " in n:
            assert modes.share(i, n.split(" / ")[1]) >= 0.2

