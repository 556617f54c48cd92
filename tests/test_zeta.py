"""Tests of dampviz.zeta: corner damping ratios against Tables 7-1/7-2, body-mode ratios against
independent two-DOF computations of a car whose heave, pitch and roll decouple exactly."""

import math

import numpy as np
import pytest

import dampviz as dv
from dampviz.damper import NOWLAN_ZETA_RANGES
from dampviz.fullcar import MODE_DOF_NAMES, full_car_modes
from dampviz.zeta import BODY_MODES, body_mode_zetas, corner_zetas, damping_ratios

CAR = dv.Vehicle.v8_supercar()
A = dv.ADJUSTERS
T65_FRONT = (30857, 3004, 11410, 2667)          # Table 6-5, at the damper
T65_REAR = (3733, 3396, 2716, 1051)
T69_FRONT = (23000, 8062, 23000, 10000)         # Table 6-9, at the damper
T72_LAPTIME = (1.41, 0.14, 0.52, 0.12)          # Table 7-2, lap time optimisation
T72_HISTOGRAM = (1.05, 0.37, 1.05, 0.46)        # Table 7-2, damper histogram


def damper(coeffs):
    return dv.Damper(*map(float, coeffs), 0.1, 0.05)


# --- corner ratios, eq. 1.3 --------------------------------------------------------------------
@pytest.mark.parametrize("front, expected", [(T65_FRONT, T72_LAPTIME),
                                             (T69_FRONT, T72_HISTOGRAM)])
def test_corner_zetas_reproduce_table_7_2(front, expected):
    setup = dv.Setup.direct(CAR, damper(front), damper(T65_REAR))
    zs = corner_zetas(setup)
    assert [z.corner for z in zs] == list(dv.CORNERS)
    for cz in zs[:2]:
        for a, want in zip(A, expected):
            assert cz.zeta[a] == pytest.approx(want, abs=0.005), (cz.corner, a)
    # rear: the same formula with the rear's 284.8 kg corner and MR 1
    rl = zs[2]
    assert rl.m_corner_kg == pytest.approx(1526 * 0.482 / 2 - 83, rel=1e-12)
    assert rl.zeta["ls_bump"] == pytest.approx(3733 / (2 * math.sqrt(55000 * rl.m_corner_kg)),
                                               rel=1e-12)


@pytest.mark.parametrize("axle, c_wheel, want", [
    ("front", 4250, 0.49), ("front", 3200, 0.37), ("front", 3840, 0.44),
    ("rear", 3000, 0.38), ("rear", 2000, 0.25), ("rear", 2400, 0.30)])
def test_corner_zetas_reproduce_table_7_1(axle, c_wheel, want):
    lin = dv.Damper.linear(float(c_wheel))
    other = dv.Damper.linear(3000.0)
    setup = dv.Setup.direct(CAR, lin if axle == "front" else other,
                            lin if axle == "rear" else other, at="wheel")
    cz = corner_zetas(setup)[0 if axle == "front" else 2]
    for a in A:
        assert cz.zeta[a] == pytest.approx(want, abs=0.005)
        assert cz.c_wheel_ns_m[a] == pytest.approx(c_wheel, rel=1e-12)


def test_nowlan_ranges_only_at_the_front_and_verdicts():
    setup = dv.Setup.direct(CAR, damper(T69_FRONT), damper(T65_REAR))
    zs = corner_zetas(setup)
    assert zs[0].ranges == NOWLAN_ZETA_RANGES
    assert zs[0].ranges["ls_bump"] == (0.5, 1.2) and zs[0].ranges["hs_bump"] == (0.3, 0.4)
    assert zs[0].ranges["ls_rebound"] == (0.3, 0.7) and zs[0].ranges["hs_rebound"] == (0.3, 0.4)
    assert zs[2].ranges is None and zs[3].ranges is None
    # Table 6-9 front: 1.05 / 0.37 / 1.05 / 0.46 against 0.5-1.2 / 0.3-0.4 / 0.3-0.7 / 0.3-0.4
    assert [zs[0].verdict(a) for a in A] == ["in range", "in range", "high", "high"]
    assert zs[2].verdict("ls_bump") is None
    # Table 6-5 front: 1.41 / 0.14 / 0.52 / 0.12
    lap = corner_zetas(dv.Setup.direct(CAR, damper(T65_FRONT), damper(T65_REAR)))
    assert [lap[1].verdict(a) for a in A] == ["high", "low", "in range", "low"]
    with pytest.raises(ValueError, match="adjuster must be one of"):
        zs[0].verdict("bump")


def test_verdict_reads_the_shown_two_decimals():
    # 0.2996 shows as 0.30: in the 0.3-0.4 range, not "low"
    cc = float(dv.critical_damping_wheel(CAR, "front"))
    c_wheel = 0.2996 * cc
    setup = dv.Setup.direct(CAR, dv.Damper.linear(c_wheel), dv.Damper.linear(3000.0), at="wheel")
    assert corner_zetas(setup)[0].verdict("hs_bump") == "in range"
    c_wheel = 0.294 * cc
    setup = dv.Setup.direct(CAR, dv.Damper.linear(c_wheel), dv.Damper.linear(3000.0), at="wheel")
    assert corner_zetas(setup)[0].verdict("hs_bump") == "low"


def test_corner_zetas_agree_with_the_setup_readout():
    setup = dv.Setup.direct(CAR, damper(T65_FRONT), damper(T65_REAR))
    for cz in corner_zetas(setup):
        ro = setup.readout(cz.corner)
        for a in A:
            assert cz.zeta[a] == pytest.approx(ro[a].zeta, rel=1e-14)


# --- body modes: an independent two-DOF computation ---------------------------------------------
def symmetric_car(**over):
    """A car whose heave, pitch and roll decouple exactly: l_F = l_R, equal corners front and
    rear, rear units at the wheels, axle roll inertia 2*m_u*(track/2)^2, no anti-roll bars."""
    m_half, m_u = 600.0, 50.0
    kw = dict(m_half_kg=m_half, m_u_front_kg=m_u, m_u_rear_kg=m_u, m_total_kg=2 * m_half + 4 * m_u,
              weight_dist_front=0.5, l_front_m=1.4, l_rear_m=1.4, i_pitch_half_kg_m2=600.0,
              i_roll_kg_m2=400.0, k_wheel_front_n_m=60000.0, k_wheel_rear_n_m=60000.0,
              k_tyre_front_n_m=300000.0, k_tyre_rear_n_m=300000.0, i_axle_roll_kg_m2=None,
              rear_spring_spacing_m=None, track_m=1.6)
    kw.update(over)
    return dv.Vehicle(**kw)


def two_dof_poles(m_u, m_s, k_s, k_t, c):
    """The four poles of a body m_s on a spring k_s and damper c over a wheel m_u on a tyre k_t,
    as roots of det(M s^2 + C s + K) (a quartic), without any state matrix."""
    a = np.array([m_u, c, k_s + k_t])      # m_u s^2 + c s + (k_s + k_t)
    b = np.array([m_s, c, k_s])            # m_s s^2 + c s + k_s
    off = np.array([c, k_s])               # -(c s + k_s)
    return np.roots(np.polysub(np.polymul(a, b), np.polymul(off, off)))


def pole_pairs(poles, m_u, m_s, k_s, k_t, c):
    """The quartic's poles as two modes, each (zeta, natural_hz, overdamped, body share): a
    complex-conjugate pair, or the two real poles; the body's kinetic-energy share from the null
    vector of the 2x2 dynamic matrix at each pole (averaged over a real pair)."""
    def share(s):
        a00 = m_u * s ** 2 + c * s + k_s + k_t
        a01 = -(c * s + k_s)
        x_u, x_s = a01, -a00                     # a00*x_u + a01*x_s = 0
        e_u, e_s = m_u * abs(x_u) ** 2, m_s * abs(x_s) ** 2
        return e_s / (e_u + e_s)
    cpx = poles[poles.imag > 1e-9]
    real = np.sort(poles[np.abs(poles.imag) <= 1e-9].real)
    out = [(-lam.real / abs(lam), abs(lam) / (2 * math.pi), False, share(lam)) for lam in cpx]
    if real.size == 2:
        l1, l2 = real
        wn = math.sqrt(l1 * l2)
        out.append((-(l1 + l2) / (2 * wn), wn / (2 * math.pi), True,
                    0.5 * (share(l1) + share(l2))))
    if len(out) != 2:
        raise AssertionError(f"unexpected pole pattern {poles}")
    return sorted(out, key=lambda r: -r[3])      # the body's mode first


def equivalents(car, c):
    """(motion -> (m_u, m_s, k_s, k_t, c)) of the decoupled two-DOF systems of a symmetric car
    with c at every wheel: heave per corner; pitch and roll as rotations (4 corners at l or b)."""
    m_u, k_s, k_t = car.m_u_front_kg, car.k_wheel_front_n_m, car.k_tyre_front_n_m
    l, b = car.l_front_m, car.track_m / 2
    return {"heave": (m_u, 2 * car.m_half_kg / 4, k_s, k_t, c),
            "pitch": (4 * m_u * l ** 2, 2 * car.i_pitch_half_kg_m2, 4 * k_s * l ** 2,
                      4 * k_t * l ** 2, 4 * c * l ** 2),
            "roll": (4 * m_u * b ** 2, car.i_roll_kg_m2, 4 * k_s * b ** 2, 4 * k_t * b ** 2,
                     4 * c * b ** 2)}


@pytest.mark.parametrize("c", [800.0, 2500.0, 4000.0, 6000.0])
def test_body_modes_match_decoupled_two_dof_systems(c):
    car = symmetric_car()
    body, modes = body_mode_zetas(car, c)
    assert [b.motion for b in body] == list(BODY_MODES)
    for b in body:
        eq = equivalents(car, c)[b.motion]
        (zeta, fn, od, sh), other = pole_pairs(two_dof_poles(*eq), *eq)
        assert b.overdamped is od
        assert b.zeta == pytest.approx(zeta, rel=1e-8), b.motion
        assert b.natural_hz == pytest.approx(fn, rel=1e-8), b.motion
        assert b.share == pytest.approx(sh, rel=1e-6)
        if not od:
            assert b.damped_hz == pytest.approx(fn * math.sqrt(1 - zeta ** 2), rel=1e-8)
        # a second mode with much of this motion is listed, the wheels' mode is not
        if other[3] >= 0.5:
            assert len(b.others) == 1
            assert b.others[0][0] == pytest.approx(other[0], rel=1e-8)
            assert b.others[0][1] is other[2]
        else:
            assert b.others == ()


def test_overdamped_body_mode_named_clearly():
    car = symmetric_car(i_roll_kg_m2=150.0)       # a light roll inertia: roll overdamps first
    c = 9000.0
    body, _ = body_mode_zetas(car, c)
    roll = body[BODY_MODES.index("roll")]
    eq = equivalents(car, c)["roll"]
    (zeta, fn, od, _sh), other = pole_pairs(two_dof_poles(*eq), *eq)
    assert od and roll.overdamped
    assert roll.zeta == pytest.approx(zeta, rel=1e-8) and roll.zeta >= 1.0
    assert math.isnan(roll.damped_hz)
    assert roll.natural_hz == pytest.approx(fn, rel=1e-8)
    text = roll.text()
    assert text.count("overdamped") == 1
    # the body also rolls on its tyres with the wheels (an oscillating mode, listed after)
    assert not other[2] and other[3] >= 0.5
    f_d = other[1] * math.sqrt(1 - other[0] ** 2)
    assert text == (f"roll: overdamped (no oscillation), ζ {zeta:.2f}; "
                    f"also {f_d:.2f} Hz, ζ {other[0]:.2f}")
    heave = body[0]
    assert not heave.overdamped and heave.text().startswith("heave: ") and " Hz, ζ " in heave.text()


def test_heave_tends_to_eq_1_3_where_its_assumptions_hold():
    # eq. 1.3 assumes a stiff tyre and a body much heavier than the wheel: then the heave mode's
    # zeta is the corner's ratio
    car = symmetric_car(m_u_front_kg=10.0, m_u_rear_kg=10.0, m_half_kg=1400.0,
                        m_total_kg=2840.0, k_wheel_front_n_m=20000.0, k_wheel_rear_n_m=20000.0,
                        k_tyre_front_n_m=1e6, k_tyre_rear_n_m=1e6)
    c = 0.4 * float(dv.critical_damping_wheel(car, "front"))
    heave = body_mode_zetas(car, c)[0][0]
    assert heave.zeta == pytest.approx(0.4, rel=0.03)


def test_thesis_car_body_modes():
    # 4250 / 3000 N*s/m at the wheel (Table 7-1, evaluation criterion): heave and roll oscillate,
    # the light pitch inertia of Table 3-1 (2 x 250 kg m^2) makes pitch overdamped, as in the half
    # car (half_car_modes' docstring: "one overdamped pitch pair")
    body, modes = body_mode_zetas(CAR, {"front": 4250.0, "rear": 3000.0})
    heave, pitch, roll = body
    assert modes.dof_names == MODE_DOF_NAMES and len(modes.names) == 7
    assert heave.damped_hz == pytest.approx(1.92, abs=0.01) and not heave.overdamped
    assert pitch.overdamped and pitch.zeta > 1
    assert not roll.overdamped and 0.1 < roll.zeta < 1
    half = dv.half_car_modes(CAR, 4250.0, 3000.0)
    i_heave = half.names.index("heave")
    assert heave.zeta == pytest.approx(half.damping_ratio[i_heave], rel=0.05)
    # the axle dict and the corner dict give the same modes
    same = full_car_modes(CAR, {"FL": 4250.0, "FR": 4250.0, "RL": 3000.0, "RR": 3000.0})
    np.testing.assert_allclose(same.damping_ratio, modes.damping_ratio, rtol=1e-12)


def test_damping_ratios_summary():
    setup = dv.Setup.direct(CAR, damper(T69_FRONT), damper(T65_REAR))
    dr = damping_ratios(setup, {"front": 3800.0, "rear": 2600.0}, eq_label="typed")
    assert dr.c_eq_wheel_ns_m == {"FL": 3800.0, "FR": 3800.0, "RL": 2600.0, "RR": 2600.0}
    assert dr.corner("FR").zeta["ls_bump"] == pytest.approx(1.05, abs=0.005)
    assert dr.body_mode("heave").motion == "heave" and dr.eq_label == "typed"
    out = dr.outside_ranges()
    assert [(c, a, v) for c, a, v, _z, _r in out] == [
        ("FL", "ls_rebound", "high"), ("FL", "hs_rebound", "high"),
        ("FR", "ls_rebound", "high"), ("FR", "hs_rebound", "high")]
    rows = dr.rows()
    assert len(rows) == 16 + 3
    assert rows[8]["corner"] == "RL" and rows[8]["range_low"] is None
    assert rows[-1]["kind"] == "body" and rows[-1]["motion"] == "roll"
    with pytest.raises(ValueError, match="corner must be one of"):
        dr.corner("front")
    with pytest.raises(ValueError, match="motion must be one of"):
        dr.body_mode("yaw")


def test_bad_coefficients_raise():
    setup = dv.Setup.direct(CAR, damper(T69_FRONT), damper(T65_REAR))
    with pytest.raises(ValueError, match="c_wheel must be finite and >= 0"):
        damping_ratios(setup, -1.0)
    with pytest.raises(ValueError, match="c_wheel must have the keys"):
        damping_ratios(setup, {"FL": 1.0})
    with pytest.raises(ValueError, match="one coefficient per corner"):
        body_mode_zetas(CAR, np.ones((2, 4)))
    with pytest.raises(ValueError, match="eq_label must be a string"):
        damping_ratios(setup, 3000.0, eq_label=3)


def test_full_car_modes_in_front_hop_and_tramp_keep_the_eigenvalues():
    """The front wheels' in-phase/anti-phase coordinates change the names, not the poles: the
    eigenvalues are those of the corner coordinates' state matrix (computed here on its own),
    and a mode moving both front wheels alike is named for the front wheels' hop."""
    from dampviz.fullcar import full_car_model
    c = {"FL": 7790.0, "FR": 7790.0, "RL": 2604.0, "RR": 2604.0}
    modes = full_car_modes(CAR, c)
    model = full_car_model(CAR)
    m = np.diag(model.m_diag)
    damp = model.damping_matrix(np.array([c[k] for k in ("FL", "FR", "RL", "RR")]))
    a = np.block([[np.zeros((7, 7)), np.eye(7)],
                  [-np.linalg.solve(m, model.k_matrix), -np.linalg.solve(m, damp)]])
    want = np.sort_complex(np.linalg.eigvals(a))
    got = np.sort_complex(np.concatenate([[e[0], e[1]] for e in modes.eigenvalues]))
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)
    assert modes.dof_names[3:5] == ("front wheel hop", "front wheel tramp")
    first = [n.split(" / ")[0] for n in modes.names]
    assert sorted(first) == sorted(modes.dof_names)           # each coordinate first once
    # left-right symmetric car: a mode is in phase or anti-phase at the front, never one wheel
    for i in range(7):
        hop, tramp = modes.share(i, "front wheel hop"), modes.share(i, "front wheel tramp")
        assert min(hop, tramp) < 1e-9, (modes.names[i], hop, tramp)
