"""Tests of the seven-post rig: CPL by the linear and time-domain methods, sweeps, iteration, clicks."""

import numpy as np
import pytest

import dampviz as dv

CAR = dv.Vehicle.v8_supercar()
STATIC = np.array([CAR.static_corner_load_n("front")] * 2 + [CAR.static_corner_load_n("rear")] * 2)


def _cpl_from_frf(f, tyre_deflection, v=0.25, a_max=0.025, k_t=305000.0):
    amp = k_t * np.abs(tyre_deflection) * np.minimum(v / (2 * np.pi * f), a_max)
    return np.sqrt(np.trapezoid(amp ** 2 / 2, f) / (f[-1] - f[0]))


# --- linear method against independent computations -------------------------------------------
def test_linear_heave_cpl_equals_half_car_formula():
    res = dv.seven_post_cpl(CAR, 3000.0, 2300.0, mode="heave")
    h = dv.half_car_frf(CAR, 3000.0, 2300.0, res.f_hz)
    assert res.cpl_front_n == pytest.approx(_cpl_from_frf(res.f_hz, 1 - h.front_unsprung),
                                            rel=1e-10)
    assert res.cpl_rear_n == pytest.approx(_cpl_from_frf(res.f_hz, 1 - h.rear_unsprung),
                                           rel=1e-10)
    np.testing.assert_allclose(res.amplitude_front_n,
                               305000 * np.abs(1 - h.front_unsprung)
                               * np.minimum(0.25 / (2 * np.pi * res.f_hz), 0.025), rtol=1e-10)
    assert res.cpl_front_pct == pytest.approx(100 * res.cpl_front_n / STATIC[0], rel=1e-12)
    assert list(res.per_tyre.index) == ["FL", "FR", "RL", "RR"]
    np.testing.assert_allclose(res.per_tyre["cpl_rms_n"], res.cpl_per_tyre_n, rtol=1e-12)
    assert np.all(res.jacking_m == 0.0)


@pytest.mark.parametrize("mode", ["pitch", "roll", "warp"])
def test_linear_cpl_reduced_solve_equals_full_7dof_solve(mode):
    pattern = np.array(dv.RIG_MODES[mode])
    res = dv.seven_post_cpl(CAR, 3500.0, 2100.0, mode=mode)
    full = dv.full_car_frf(CAR, np.array([3500.0, 3500.0, 2100.0, 2100.0]), res.f_hz,
                           posts=pattern)
    for i in range(4):
        defl = (pattern[i] - full.wheel[:, i]) * pattern[i]
        assert res.cpl_per_tyre_n[i] == pytest.approx(_cpl_from_frf(res.f_hz, defl), rel=1e-10)


def test_linear_cpl_converges_in_the_frequency_grid():
    a = dv.seven_post_cpl(CAR, 3000.0, 2300.0)
    b = dv.seven_post_cpl(CAR, 3000.0, 2300.0, n_f=4001)
    assert a.cpl_front_n == pytest.approx(b.cpl_front_n, rel=1e-4)
    assert a.cpl_rear_n == pytest.approx(b.cpl_rear_n, rel=1e-4)


def test_linear_sweep_broadcasts_like_scalar_calls():
    c = np.array([1500.0, 3000.0, 6000.0])
    res = dv.seven_post_cpl(CAR, c, 2300.0)
    assert res.cpl_front_n.shape == (3,) and res.amplitude_rear_n.shape == (3, res.f_hz.size)
    for i, ci in enumerate(c):
        one = dv.seven_post_cpl(CAR, ci, 2300.0)
        assert res.cpl_front_n[i] == pytest.approx(one.cpl_front_n, rel=1e-12)
        assert res.cpl_rear_n[i] == pytest.approx(one.cpl_rear_n, rel=1e-12)
    assert len(res.per_tyre) == 12


def test_downforce_raises_static_load_and_lowers_cpl_pct():
    plain = dv.seven_post_cpl(CAR, 3000.0, 2300.0)
    aero = dv.seven_post_cpl(CAR, 3000.0, 2300.0, downforce_front_n=1000.0,
                             downforce_rear_n=1400.0)
    np.testing.assert_allclose(aero.static_load_n, STATIC + [500, 500, 700, 700], rtol=1e-12)
    # a linear car: downforce only shifts the equilibrium, CPL_rms is unchanged
    assert aero.cpl_front_n == pytest.approx(plain.cpl_front_n, rel=1e-12)
    assert aero.cpl_front_pct == pytest.approx(100 * plain.cpl_front_n / (STATIC[0] + 500),
                                               rel=1e-12)


# --- time domain ---------------------------------------------------------------------------------
@pytest.mark.parametrize("mode", ["heave", "roll"])
def test_time_domain_cpl_equals_linear_cpl(mode):
    lin = dv.seven_post_cpl(CAR, 3000.0, 2300.0, mode=mode)
    tim = dv.seven_post_cpl(CAR, 3000.0, 2300.0, mode=mode, method="time", duration_s=30.0)
    np.testing.assert_allclose(tim.cpl_per_tyre_n, lin.cpl_per_tyre_n, rtol=0.005)
    assert tim.cpl_front_n == pytest.approx(lin.cpl_front_n, rel=0.005)
    assert tim.cpl_rear_n == pytest.approx(lin.cpl_rear_n, rel=0.005)
    # windowed amplitudes follow the linear F(f) away from the amplitude-cap corner
    f = tim.f_hz
    ref = np.interp(f, lin.f_hz, lin.amplitude_front_n)
    sel = f > 4.0
    np.testing.assert_allclose(tim.amplitude_front_n[sel], ref[sel], rtol=0.03)
    assert np.max(np.abs(tim.jacking_m)) < 1e-5       # linear dampers: no jacking
    assert tim.history is not None and len(tim.history) == 30001


def test_time_domain_step_halving():
    a = dv.seven_post_cpl(CAR, 3000.0, 2300.0, method="time", dt_s=1e-3, keep_history=False)
    b = dv.seven_post_cpl(CAR, 3000.0, 2300.0, method="time", dt_s=5e-4, keep_history=False)
    np.testing.assert_allclose(a.cpl_per_tyre_n, b.cpl_per_tyre_n, rtol=0.005)


def test_roll_mode_rear_loads_in_anti_phase_on_the_axle_roll():
    res = dv.seven_post_cpl(CAR, 3000.0, 2300.0, mode="roll", method="time", duration_s=30.0)
    h = res.history
    d_rl = h["tyre_load_RL_n"] - res.static_load_n[2]
    d_rr = h["tyre_load_RR_n"] - res.static_load_n[3]
    assert np.corrcoef(d_rl, d_rr)[0, 1] < -0.9999
    assert np.max(np.abs(h["axle_heave_m"])) < 1e-12
    b = CAR.track_m / 2
    np.testing.assert_allclose(d_rl - d_rr, 305000.0 * (h["post_RL_m"] - h["post_RR_m"]
                                                        - 2 * b * h["axle_roll_rad"]),
                               rtol=1e-9, atol=1e-6)
    assert np.std(h["axle_roll_rad"]) * b > 0.1 * np.std(h["post_RL_m"])


def test_nonlinear_setup_lift_off_and_jacking():
    front = dv.Damper(9674.0, 4000.0, 12000.0, 5000.0, 0.100, 0.050)
    rear = dv.Damper(2600.0, 1500.0, 3200.0, 1800.0, 0.050, 0.100)
    setup = dv.Setup.direct(CAR, front=front, rear=rear)
    res = dv.seven_post_cpl(setup.vehicle, setup=setup, method="time", v_peak_m_s=0.6,
                            duration_s=30.0)
    assert np.all(np.isfinite(res.cpl_per_tyre_n))
    assert np.all(res.min_load_n == 0.0) and np.all(res.airborne_pct > 0.0)
    assert res.per_tyre.loc["FL", "airborne_pct"] == pytest.approx(res.airborne_pct[0])
    h = res.history
    assert np.all(np.isfinite(h.to_numpy(float)))
    for i, c in enumerate(("FL", "FR", "RL", "RR")):
        assert res.min_load_n[i] == h[f"tyre_load_{c}_n"].min()
    # more rebound than bump damping packs the suspension down (jacking into bump, > 0), and
    # more so with more rebound damping
    soft = dv.seven_post_cpl(CAR, setup=setup, method="time", keep_history=False)
    hard = dv.Setup.direct(CAR, front=front.replace(c_ls_rebound=20000.0, c_hs_rebound=10000.0),
                           rear=rear.replace(c_ls_rebound=6000.0, c_hs_rebound=4000.0))
    packed = dv.seven_post_cpl(CAR, setup=hard, method="time", keep_history=False)
    assert np.all(packed.jacking_m > 1e-3)
    assert np.all(packed.jacking_m > soft.jacking_m + 1e-3)
    assert res.c_front_wheel_ns_m is None
    # the linear method refuses non-linear dampers
    with pytest.raises(ValueError, match="method='linear' needs linear dampers"):
        dv.seven_post_cpl(setup.vehicle, setup=setup)


def test_linear_setup_equals_coefficients():
    setup = dv.Setup.direct(CAR, front=dv.Damper.linear(3000.0 / 0.63 ** 2),
                            rear=dv.Damper.linear(2300.0))
    a = dv.seven_post_cpl(CAR, setup=setup)
    b = dv.seven_post_cpl(CAR, 3000.0, 2300.0)
    np.testing.assert_allclose(a.cpl_per_tyre_n, b.cpl_per_tyre_n, rtol=1e-9)


def test_asymmetric_linear_setup_uses_the_full_car():
    setup = dv.Setup.direct(CAR, front=dv.Damper.linear(3000.0), rear=dv.Damper.linear(2300.0),
                            corners={"FL": dv.Damper.linear(4500.0)}, at="wheel")
    res = dv.seven_post_cpl(CAR, setup=setup, mode="heave")
    c = np.array([4500.0, 3000.0, 2300.0, 2300.0])
    full = dv.full_car_frf(CAR, c, res.f_hz)
    for i in range(4):
        assert res.cpl_per_tyre_n[i] == pytest.approx(
            _cpl_from_frf(res.f_hz, 1 - full.wheel[:, i]), rel=1e-10)
    assert res.cpl_per_tyre_n[0] != pytest.approx(res.cpl_per_tyre_n[1], rel=1e-3)
    tim = dv.seven_post_cpl(CAR, setup=setup, method="time", keep_history=False)
    np.testing.assert_allclose(tim.cpl_per_tyre_n, res.cpl_per_tyre_n, rtol=0.005)


# --- sweeps and the section 5.2 iteration ---------------------------------------------------
def test_cpl_sweep_optimum_is_the_grid_minimum():
    grid = np.arange(1000.0, 6001.0, 100.0)
    s = dv.cpl_sweep(CAR, grid)
    assert s.swept == "both"
    assert s.optimum_front_ns_m == grid[np.argmin(s.cpl_front_n)]
    assert s.min_cpl_rear_n == pytest.approx(s.cpl_rear_n.min())
    # a real interior minimum (underdamped and overdamped sides both rise)
    assert grid[0] < s.optimum_front_ns_m < grid[-1]
    held = dv.cpl_sweep(CAR, grid, hold="rear", c_hold_wheel_ns_m=2300.0)
    assert held.swept == "front" and np.all(held.c_rear_wheel_ns_m == 2300.0)
    i = 20
    one = dv.seven_post_cpl(CAR, grid[i], 2300.0)
    assert held.cpl_front_n[i] == pytest.approx(one.cpl_front_n, rel=1e-12)


def test_cpl_iteration_table_like_table_5_1():
    grid = np.arange(1000.0, 6001.0, 50.0)
    it = dv.cpl_iteration(CAR, grid, n_iterations=3)
    t = it.table
    assert list(t["analysis"]) == ["Equal damping coefficient front and rear",
                                   "Optimise front, first iteration",
                                   "Optimise rear, second iteration",
                                   "Optimise front, third iteration"]
    assert "not the commercial" in it.note and t.attrs["note"] == it.note
    # each step holds the other axle
    assert t.loc[1, "c_rear_opt_wheel_ns_m"] == t.loc[0, "c_rear_opt_wheel_ns_m"]
    assert t.loc[2, "c_front_opt_wheel_ns_m"] == t.loc[1, "c_front_opt_wheel_ns_m"]
    assert t.loc[3, "c_rear_opt_wheel_ns_m"] == t.loc[2, "c_rear_opt_wheel_ns_m"]
    # the row values are the rig's CPL at the chosen pair
    for k in (1, 2, 3):
        r = dv.seven_post_cpl(CAR, t.loc[k, "c_front_opt_wheel_ns_m"],
                              t.loc[k, "c_rear_opt_wheel_ns_m"])
        assert t.loc[k, "cpl_front_n"] == pytest.approx(r.cpl_front_n, rel=1e-12)
        assert t.loc[k, "cpl_rear_n"] == pytest.approx(r.cpl_rear_n, rel=1e-12)
    # optimising an axle never makes it worse than the pair it started from
    start = dv.seven_post_cpl(CAR, t.loc[0, "c_front_opt_wheel_ns_m"],
                              t.loc[0, "c_rear_opt_wheel_ns_m"])
    assert t.loc[1, "cpl_front_n"] <= start.cpl_front_n + 1e-9
    assert t.loc[2, "cpl_rear_n"] <= t.loc[1, "cpl_rear_n"] + 1e-9
    assert t.loc[3, "cpl_front_n"] <= t.loc[2, "cpl_front_n"] + 1e-9
    assert dv.thesis_table_5_1().shape == (4, 5)


def test_cpl_click_steps():
    front = dv.DamperModel.from_name("example_front.csv")
    rear = dv.DamperModel.from_name("example_rear.csv")
    setup = dv.Setup.from_clicks(CAR, front, rear)
    cur = setup.corner("FL").clicks["ls_bump"]
    lo, hi = front.ranges["ls_bump"]
    clicks = [k for k in (cur - 1, cur, cur + 1) if lo <= k <= hi]
    kw = dict(duration_s=30.0)
    steps = dv.cpl_click_steps(setup, "front", "ls_bump", clicks=clicks, **kw)
    assert steps.current_click == cur
    i_cur = clicks.index(cur)
    assert steps.delta_front_n[i_cur] == 0.0
    for i, k in enumerate(clicks):
        r = dv.seven_post_cpl(CAR, setup=setup.with_clicks("front", "ls_bump", k), method="time",
                              keep_history=False, **kw)
        assert steps.cpl_front_n[i] == pytest.approx(r.cpl_front_n, rel=1e-12)
        assert steps.cpl_rear_n[i] == pytest.approx(r.cpl_rear_n, rel=1e-12)
    if cur - 1 in clicks:
        eff = steps.effect("harder")
        assert eff[0] == pytest.approx(steps.cpl_front_n[clicks.index(cur - 1)]
                                       - steps.cpl_front_n[i_cur])
    # distinct clicks give distinct dampers, hence distinct CPL
    assert len(set(np.round(steps.cpl_front_n, 9))) == len(clicks)
    # default: the adjuster's whole range from the setup's damper model
    whole = dv.cpl_click_steps(setup, "RL", "hs_rebound", duration_s=2.0)
    lo, hi = rear.ranges["hs_rebound"]
    np.testing.assert_array_equal(whole.clicks, np.arange(lo, hi + 1))
    assert whole.cpl_rear_n.shape == whole.clicks.shape and np.all(np.isfinite(whole.cpl_rear_n))


# --- bad arguments -------------------------------------------------------------------------------
def test_bad_arguments():
    with pytest.raises(ValueError, match="f_min_hz must be < f_max_hz"):
        dv.seven_post_cpl(CAR, 3000.0, 2300.0, f_min_hz=16.0, f_max_hz=16.0)
    with pytest.raises(ValueError, match="f_min_hz must be < f_max_hz"):
        dv.seven_post_cpl(CAR, 3000.0, 2300.0, f_min_hz=10.0, f_max_hz=2.0)
    with pytest.raises(ValueError, match="f_min_hz must be > 0"):
        dv.seven_post_cpl(CAR, 3000.0, 2300.0, f_min_hz=0.0)
    with pytest.raises(ValueError, match=r"v_peak_m_s \(peak post velocity\) must be > 0"):
        dv.seven_post_cpl(CAR, 3000.0, 2300.0, v_peak_m_s=0.0)
    with pytest.raises(ValueError, match=r"v_peak_m_s \(peak post velocity\) must be > 0"):
        dv.seven_post_cpl(CAR, 3000.0, 2300.0, v_peak_m_s=-0.25, method="time")
    with pytest.raises(ValueError, match="unknown rig mode 'yaw'"):
        dv.seven_post_cpl(CAR, 3000.0, 2300.0, mode="yaw")
    with pytest.raises(ValueError, match="unknown method"):
        dv.seven_post_cpl(CAR, 3000.0, 2300.0, method="fft")
    setup = dv.Setup.direct(CAR, front=dv.Damper.linear(7000.0), rear=dv.Damper.linear(2300.0))
    with pytest.raises(ValueError, match="not both"):
        dv.seven_post_cpl(CAR, 3000.0, 2300.0, setup=setup)
    with pytest.raises(ValueError, match="not both"):
        dv.seven_post_cpl(CAR, c_front_wheel=3000.0, setup=setup)
    with pytest.raises(ValueError, match="neither was complete"):
        dv.seven_post_cpl(CAR)
    with pytest.raises(ValueError, match="neither was complete"):
        dv.seven_post_cpl(CAR, c_front_wheel=3000.0)
    with pytest.raises(ValueError, match="c_front_wheel must be > 0"):
        dv.seven_post_cpl(CAR, -1.0, 2300.0)
    # lift larger than the car's weight: no positive static load to normalise CPL_% by
    for method in ("linear", "time"):
        with pytest.raises(ValueError, match="static tyre loads with downforce must be > 0 N"):
            dv.seven_post_cpl(CAR, 3000.0, 2300.0, downforce_front_n=-2.0e4, method=method,
                              duration_s=1.0)
    with pytest.raises(ValueError, match="method='time' takes scalar"):
        dv.seven_post_cpl(CAR, [3000.0, 4000.0], 2300.0, method="time")
    with pytest.raises(ValueError, match="hold must be None, 'front' or 'rear'"):
        dv.cpl_sweep(CAR, [3000.0], hold="left")
    with pytest.raises(ValueError, match="needs c_hold_wheel_ns_m"):
        dv.cpl_sweep(CAR, [3000.0], hold="rear")
    with pytest.raises(ValueError, match="direct mode"):
        dv.cpl_click_steps(setup, "front", "ls_bump", clicks=[1, 2])


def test_the_kept_sweep_changes_no_number():
    # the time-domain rig keeps its sweep's posts and lock-in terms (read-only) across runs
    from dampviz import rig
    car = dv.Vehicle.v8_supercar()
    t, f_inst, posts = rig.rig_posts(duration_s=5.0)
    dev = np.sin(np.outer(t, [1.0, 2.0, 3.0, 4.0]))
    kept = rig._sweep_lock_in(0.5, 16.0, 0.25, 0.025, 5.0, 1e-3, 0.25)
    a = rig._windowed_amplitude(t, f_inst, dev, 0.5, 16.0, 5.0, 0.25)
    b = rig._windowed_amplitude(t, f_inst, dev, 0.5, 16.0, 5.0, 0.25, kept)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1], equal_nan=True)
    r1 = dv.seven_post_cpl(car, 4000.0, 3000.0, method="time", duration_s=5.0)
    r2 = dv.seven_post_cpl(car, 4000.0, 3000.0, method="time", duration_s=5.0)
    assert np.array_equal(r1.cpl_per_tyre_n, r2.cpl_per_tyre_n)
    r1.history.iloc[0, 0] = 1.0                 # a result's history is its own to change
    assert not rig._chirp("heave", 0.5, 16.0, 0.25, 0.025, 5.0, 1e-3)[2].flags.writeable
