"""Evaluation criterion R: Table 4-2, Figure 4-1, independent numpy paths, spectral physics."""
import numpy as np
import pytest

import dampviz as dv
from dampviz.criterion import _band_edges, _band_weights, default_f_grid, thesis_static_load_n

CAR = dv.Vehicle.v8_supercar()
ROAD = dv.road_psd("thesis-script")


@pytest.fixture(scope="module")
def table():
    return dv.optimise_linear_damping(CAR, road=ROAD, method="thesis",
                                      c_grid=np.arange(1000, 8001, 20), g=9.18)


def test_table_4_2_reproduces(table):
    # Table 4-2: 4000/3250 (2.25/3.9), 4250 (2.125), 3000 (3.5), 4250 (2.1)
    assert len(table) == 4
    r0, r1, r2, r3 = (table.iloc[i] for i in range(4))
    assert r0.c_front_opt_ns_m == pytest.approx(4000, abs=150)
    assert r0.c_rear_opt_ns_m == pytest.approx(3250, abs=150)
    assert r0.r_front_min == pytest.approx(2.25, rel=0.02)
    assert r0.r_rear_min == pytest.approx(3.9, rel=0.02)
    assert r1.c_front_opt_ns_m == pytest.approx(4250, abs=150) and np.isnan(r1.c_rear_opt_ns_m)
    assert r1.r_front_min == pytest.approx(2.125, rel=0.02)
    assert r2.c_rear_opt_ns_m == pytest.approx(3000, abs=150) and np.isnan(r2.c_front_opt_ns_m)
    assert r2.r_rear_min == pytest.approx(3.5, rel=0.02)
    assert r3.c_front_opt_ns_m == pytest.approx(4250, abs=150)
    assert r3.r_front_min == pytest.approx(2.1, rel=0.02)
    # the recomputation of NOTES.md, to the grid step
    assert list(table.c_front_wheel_ns_m) == [3900, 4260, 4260, 4260]
    assert list(table.c_rear_wheel_ns_m) == [3280, 3280, 3000, 3000]
    assert (table.method == "thesis").all()


def test_optimum_does_not_depend_on_g_or_a():
    s1 = dv.criterion_sweep(CAR, road=ROAD, g=9.18)
    s2 = dv.criterion_sweep(CAR, road=dv.road_psd("highway"), g=9.81)
    assert (s1.c_opt_front, s1.c_opt_rear) == (s2.c_opt_front, s2.c_opt_rear)
    # R scales with sqrt(a) and 1/g
    np.testing.assert_allclose(s2.front * np.sqrt(46.85 / 4.85) * 9.81 / 9.18, s1.front, rtol=1e-10)


def test_figure_4_1_quarter_car_optimum():
    c = np.arange(1000, 8001, 20.0)
    r = dv.quarter_car_criterion(CAR, c, road=ROAD, method="thesis", axle="front", g=9.18)
    assert r.shape == c.shape
    assert 3500 <= c[np.argmin(r)] <= 4000
    # scalar path equals array path
    assert dv.quarter_car_criterion(CAR, c[10], road=ROAD, g=9.18) == pytest.approx(r[10], rel=1e-13)


def _numpy_r(car, cf, cr, road, method, g, f):
    """R from dv.half_car_frf with plain numpy: an independent path from the compiled kernel."""
    h = dv.half_car_frf(car, cf, cr, f)
    out = []
    for axle in ("front", "rear"):
        hu = h.unsprung(axle)
        if method == "thesis":
            step = 0.01
            z1 = np.sqrt(-(road.a / road.b) * (np.exp(-road.b * (f + step / 2)) - np.exp(-road.b * (f - step / 2))))
            sigma = car.k_tyre(axle) * np.sqrt(np.sum((z1 - np.abs(hu) * z1) ** 2, axis=-1))
            out.append(sigma / thesis_static_load_n(car, axle, g))
        else:
            t = car.k_tyre(axle) + 2j * np.pi * f * car.c_tyre(axle)
            sigma = np.sqrt(np.trapezoid(np.abs(t * (1 - hu)) ** 2 * road.psd(f), f, axis=-1))
            out.append(sigma / car.static_corner_load_n(axle, g))
    return out


@pytest.mark.parametrize("method", ["thesis", "spectral"])
def test_kernel_matches_numpy_path(method):
    car = CAR.replace(c_tyre_front_ns_m=120.0, c_tyre_rear_ns_m=80.0)
    cf = np.array([1500.0, 4250.0, 7000.0])
    cr = np.array([3000.0, 2000.0, 5000.0])
    f = default_f_grid()
    res = dv.evaluation_criterion(car, cf, cr, road=ROAD, method=method, g=9.18)
    ref_f, ref_r = _numpy_r(car, cf, cr, ROAD, method, 9.18, f)
    np.testing.assert_allclose(res.front, ref_f, rtol=1e-10)
    np.testing.assert_allclose(res.rear, ref_r, rtol=1e-10)
    assert res.method == method and method in res.method_label
    single = dv.evaluation_criterion(car, 4250.0, 2000.0, road=ROAD, method=method, g=9.18)
    assert isinstance(single.front, float)
    assert single.front == pytest.approx(res.front[1], rel=1e-13)


def test_normalisations():
    res_t = dv.evaluation_criterion(CAR, 4000.0, 3000.0, road=ROAD, method="thesis", g=9.18)
    assert res_t.static_load_front_n == pytest.approx((630 * 0.518 + 50) * 9.18)
    assert res_t.static_load_rear_n == pytest.approx((630 * 0.482 + 83) * 9.18)
    res_s = dv.evaluation_criterion(CAR, 4000.0, 3000.0, road=ROAD, method="spectral")
    assert res_s.static_load_front_n == pytest.approx(1526 * 0.518 / 2 * 9.81)
    assert res_s.static_load_rear_n == pytest.approx(1526 * 0.482 / 2 * 9.81)
    assert res_s.front == pytest.approx(res_s.sigma_front_n / res_s.static_load_front_n)


def test_thesis_bands_tile_an_uneven_grid():
    """The band method's bands partition the frequency range on any grid, so the road mean
    squares sum to the exact integral (no gaps or double counting on an uneven grid)."""
    f = np.array([0.0, 0.5, 0.7, 1.5, 4.0, 4.1, 10.0])
    e = _band_edges(f)
    w = _band_weights(f, ROAD)
    assert w.sum() == pytest.approx(ROAD.band_ms(e[0], e[-1]), rel=1e-12)
    np.testing.assert_allclose(e, [-0.25, 0.25, 0.6, 1.1, 2.75, 4.05, 7.05, 12.95], rtol=1e-15)
    # on the thesis' uniform grid: bands of h = 0.01 Hz centred on each point, [-h/2, h/2] first
    fu = default_f_grid()
    np.testing.assert_allclose(_band_edges(fu), np.arange(-0.5, 2401) * 0.01, atol=1e-12)
    # the thesis method on the uneven grid: Z1 from those bands, independent numpy evaluation
    q = dv.quarter_car_frf(CAR, 4000.0, f)
    z1 = np.sqrt(ROAD.band_ms(e[:-1], e[1:]))
    ref = 305000 * np.sqrt(np.sum((z1 - np.abs(q.unsprung) * z1) ** 2))
    load = (CAR.corner_sprung_mass_kg("front") + 50.0) * 9.81
    assert dv.quarter_car_criterion(CAR, 4000.0, road=ROAD, f_hz=f) == pytest.approx(ref / load,
                                                                                     rel=1e-12)


def test_phase_aware_integrand_bounds_magnitude_only():
    # |1 - H| >= |1 - |H|| (triangle inequality): dropping the phase can only lower the fluctuation
    f = default_f_grid()
    q = dv.quarter_car_frf(CAR, np.array([2000.0, 4000.0, 8000.0]), f)
    g = ROAD.psd(f)
    exact = np.trapezoid(np.abs(1 - q.unsprung) ** 2 * g, f, axis=-1)
    mag_only = np.trapezoid((1 - np.abs(q.unsprung)) ** 2 * g, f, axis=-1)
    assert (exact > mag_only).all()
    r_exact = dv.quarter_car_criterion(CAR, np.array([2000.0, 4000.0, 8000.0]), road=ROAD, method="spectral")
    np.testing.assert_allclose(r_exact, 305000 * np.sqrt(exact) / CAR.static_corner_load_n("front"), rtol=1e-12)


def test_rear_delay_changes_rear_only_slightly_at_low_speed():
    base = dv.evaluation_criterion(CAR, 4000.0, 3000.0, method="spectral")
    fast = dv.evaluation_criterion(CAR, 4000.0, 3000.0, method="spectral", speed_m_s=1e9)
    assert fast.front == pytest.approx(base.front, rel=1e-6)
    slow = dv.evaluation_criterion(CAR, 4000.0, 3000.0, method="spectral", speed_m_s=20.0)
    assert slow.rear != pytest.approx(base.rear, rel=1e-3)


def test_sweep_and_map_agree():
    m = dv.criterion_map(CAR, road=ROAD, g=9.18)
    assert m.front.shape == (71, 71) and m.method == "thesis"
    s = dv.criterion_sweep(CAR, c_grid=m.c_front_grid, road=ROAD, g=9.18)
    np.testing.assert_allclose(np.diag(m.front), s.front, rtol=1e-13)
    np.testing.assert_allclose(np.diag(m.rear), s.rear, rtol=1e-13)
    held = dv.criterion_sweep(CAR, c_grid=m.c_front_grid, swept="front", held_c_wheel=m.c_rear_grid[10],
                              road=ROAD, g=9.18)
    np.testing.assert_allclose(m.front[10, :], held.front, rtol=1e-13)


def test_iteration_respects_max_rows():
    t = dv.optimise_linear_damping(CAR, road=ROAD, g=9.18, max_rows=2)
    assert len(t) == 2


def test_bad_arguments():
    with pytest.raises(ValueError, match="method must be 'thesis' or 'spectral'"):
        dv.evaluation_criterion(CAR, 1000.0, 1000.0, method="exact")
    with pytest.raises(ValueError, match="g must be > 0"):
        dv.evaluation_criterion(CAR, 1000.0, 1000.0, g=0.0)
    with pytest.raises(ValueError, match="c_rear_wheel must be finite and >= 0"):
        dv.evaluation_criterion(CAR, 1000.0, -5.0)
    with pytest.raises(ValueError, match="f_hz must be an increasing grid"):
        dv.evaluation_criterion(CAR, 1000.0, 1000.0, f_hz=[1.0, 0.5])
    with pytest.raises(ValueError, match="swept='front' needs held_c_wheel"):
        dv.criterion_sweep(CAR, swept="front")
    with pytest.raises(ValueError, match=r"held_c_wheel must be a number or an array of numbers"):
        dv.criterion_sweep(CAR, swept="front", held_c_wheel="abc")
    with pytest.raises(ValueError, match=r"held_c_wheel must be finite and >= 0 N\*s/m, got nan"):
        dv.criterion_sweep(CAR, swept="rear", held_c_wheel=float("nan"))
    with pytest.raises(ValueError, match=r"held_c_wheel must be one damping value"):
        dv.criterion_sweep(CAR, swept="rear", held_c_wheel=[3000.0, 4000.0])
    with pytest.raises(ValueError, match=r"c_grid must be finite and >= 0 N\*s/m, got -20.0 "
                                         r"\(1 of 3 values bad\)"):
        dv.criterion_sweep(CAR, c_grid=[1000.0, -20.0, 3000.0])
    with pytest.raises(ValueError, match=r"n \(grid points per axis\) must be an integer >= 2"):
        dv.criterion_map(CAR, n=0)
    with pytest.raises(ValueError, match="c_rear_grid must hold at least one damping value"):
        dv.criterion_map(CAR, c_front_grid=[3000.0], c_rear_grid=[])
    with pytest.raises(ValueError, match=r"must broadcast together, got shapes \(3,\) and \(4,\)"):
        dv.evaluation_criterion(CAR, np.full(3, 3000.0), np.full(4, 3000.0))
    with pytest.raises(ValueError, match="max_rows must be an integer >= 1"):
        dv.optimise_linear_damping(CAR, max_rows=0)
    with pytest.raises(ValueError, match="road must be a RoadPSD"):
        dv.evaluation_criterion(CAR, 1000.0, 1000.0, road=3.0)


def test_sweep_refine_step_finds_the_fine_optimum_of_a_coarse_grid():
    """Coarse (100) then fine (10) equals the optimum of a uniform 10 N*s/m grid, and every
    refined point is R of the same curve (an independent evaluation_criterion call)."""
    car = dv.Vehicle.v8_supercar()
    coarse = np.arange(500.0, 8001.0, 100.0)
    for swept, held in (("front", 3000.0), ("rear", 4250.0), ("both", None)):
        got = dv.criterion_sweep(car, coarse, swept=swept, held_c_wheel=held, refine_step=10.0)
        full = dv.criterion_sweep(car, np.arange(500.0, 8001.0, 10.0), swept=swept,
                                  held_c_wheel=held)
        tyres = ("front", "rear") if swept == "both" else (swept,)
        for tyre in tyres:
            assert getattr(got, f"c_opt_{tyre}") == pytest.approx(getattr(full, f"c_opt_{tyre}"),
                                                                   abs=1e-9)
            assert getattr(got, f"r_min_{tyre}") == pytest.approx(getattr(full, f"r_min_{tyre}"),
                                                                   rel=1e-12)
        assert np.all(np.diff(got.c_grid) > 0) and set(coarse) <= set(got.c_grid)
        assert got.c_grid.size < coarse.size + 45
        cf = got.c_grid if swept in ("both", "front") else np.full_like(got.c_grid, held)
        cr = got.c_grid if swept in ("both", "rear") else np.full_like(got.c_grid, held)
        ref = dv.evaluation_criterion(car, cf, cr)
        np.testing.assert_allclose(got.front, ref.front, rtol=1e-12)
        np.testing.assert_allclose(got.rear, ref.rear, rtol=1e-12)
    with pytest.raises(ValueError, match="refine_step must be > 0"):
        dv.criterion_sweep(car, coarse, refine_step=0.0)


@pytest.mark.parametrize("method", ["thesis", "spectral"])
def test_few_pairs_in_one_thread_equal_the_parallel_kernel(method):
    # fewer than PARALLEL_MIN_PAIRS pairs are summed by the one-thread twin; the same arithmetic
    from dampviz import criterion
    n = 2 * criterion.PARALLEL_MIN_PAIRS
    cf = np.linspace(1500.0, 9000.0, n)
    cr = np.linspace(6000.0, 1200.0, n)
    many = dv.evaluation_criterion(CAR, cf, cr, road=ROAD, method=method, speed_m_s=40.0)
    few = dv.evaluation_criterion(CAR, cf[:3], cr[:3], road=ROAD, method=method, speed_m_s=40.0)
    one = [dv.evaluation_criterion(CAR, a, b, road=ROAD, method=method, speed_m_s=40.0)
           for a, b in zip(cf[-2:], cr[-2:])]
    assert np.array_equal(few.front, many.front[:3]) and np.array_equal(few.rear, many.rear[:3])
    assert [r.front for r in one] == list(many.front[-2:])
    assert [r.rear for r in one] == list(many.rear[-2:])
