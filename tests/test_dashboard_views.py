"""Unit tests of each view module's figure and table builders, on their own (no app, no browser)."""

import json
from pathlib import Path

import numpy as np
import plotly.graph_objects as go
import pytest

import dampviz as dv
from dampviz.dashboard import logdata, services, style
from dampviz.dashboard import session as sess
from dampviz.dashboard.views import criterion, curves, frf, histcompare, histograms, rig, sheet

ROOT = Path(__file__).resolve().parents[1]
COMPACT = 6e-4          # figures carry 4 significant digits (compact payloads)


def _validated(builder):
    """The builder's plain-dict figure loaded into go.Figure, which validates every property."""
    def build(*args, **kwargs):
        fig = builder(*args, **kwargs)
        assert isinstance(fig, dict) and set(fig) == {"data", "layout"}
        return go.Figure(fig)
    return build


frf_figure = _validated(frf.frf_figure)
criterion_figure = _validated(criterion.criterion_figure)
rmap_figure = _validated(criterion.rmap_figure)
rig_figure = _validated(rig.rig_figure)
rig_sweep_figure = _validated(rig.rig_sweep_figure)
damper_curves_figure = _validated(curves.damper_curves_figure)
histogram_figure = _validated(histograms.histogram_figure)


def _texts(node):
    if isinstance(node, str):
        yield node
    elif isinstance(node, (list, tuple)):
        for n in node:
            yield from _texts(n)
    elif hasattr(node, "children"):
        yield from _texts(node.children)


@pytest.fixture(scope="module")
def setup():
    return services.setup_of(sess.default_session())


def _series(car, c_f, c_r, f):
    half = dv.half_car_frf(car, c_f, c_r, f)
    return half, {"front_unsprung": half.front_unsprung, "rear_unsprung": half.rear_unsprung,
                  "heave": half.heave, "pitch": half.pitch}


# ---- FRF ----------------------------------------------------------------------------------------
def test_frf_figure_traces_are_the_frf():
    car = dv.Vehicle.v8_supercar()
    f = np.geomspace(0.3, 30, 200)
    half, cur = _series(car, 4250.0, 3000.0, f)
    base = _series(car, 2000.0, 2000.0, f)[1]
    modes = dv.half_car_modes(car, 4250.0, 3000.0)
    fig = frf_figure(f, cur, base, ["front_unsprung", "pitch"], "log", modes)
    by_name = {}
    for t in fig.data:
        by_name.setdefault((t.name, t.yaxis), t)
    mag = by_name[("front unsprung (half car)", "y")]
    np.testing.assert_allclose(mag.y, np.abs(half.front_unsprung), rtol=COMPACT)
    np.testing.assert_allclose(mag.x, f, rtol=COMPACT)
    ph = by_name[("pitch (half car)", "y2")]
    np.testing.assert_allclose(ph.y, np.degrees(np.unwrap(np.angle(half.pitch))), rtol=COMPACT)
    assert by_name[("front unsprung (half car) · baseline A", "y")].line.dash == "dash"
    assert mag.line.color == style.FRONT
    marks = [t for t in fig.data if t.name.startswith("damped modal")][0]
    want = sorted(fd for fd, od in zip(modes.damped_hz, modes.overdamped) if not od)
    np.testing.assert_allclose([x for x in marks.x[::3]], want, rtol=1e-12)
    np.testing.assert_allclose([10 ** a.x for a in fig.layout.annotations], want, rtol=1e-12)
    assert fig.layout.xaxis2.title.text == "frequency [Hz]"
    # the "x unified" hover box names the frequency with its unit (it showed a bare 2.392902)
    assert fig.layout.xaxis.unifiedhovertitle.text == "f = %{x:.3g} Hz"
    assert fig.layout.xaxis2.unifiedhovertitle.text == "f = %{x:.3g} Hz"
    assert "[m/m]" in fig.layout.yaxis.title.text
    assert len(fig.to_json()) < 60_000                 # 2 dofs, current and baseline


def test_close_modal_frequency_labels_do_not_overlap():
    """Pitch at 7.84 Hz and rear wheel hop at 8.58 Hz (front wheel rate 70 N/mm) printed their
    labels over each other: the second goes one line lower."""
    car = dv.Vehicle.v8_supercar().replace(k_wheel_front_n_m=70000.0)
    f = np.geomspace(0.3, 30, 100)
    modes = dv.half_car_modes(car, 8175.0, 3133.0)
    fig = frf_figure(f, _series(car, 8175.0, 3133.0, f)[1], None, ["heave"], "log", modes)
    notes = sorted(fig.layout.annotations, key=lambda a: a.x)
    shown = sorted(fd for fd, od in zip(modes.damped_hz, modes.overdamped) if not od)
    assert len(notes) == len(shown) >= 3
    for a, b in zip(notes, notes[1:]):
        if b.x - a.x < 0.15:                          # closer than ~40 % in frequency
            assert (b.yshift or 0) < (a.yshift or 0)
    assert (notes[0].yshift or 0) == 0
    assert any((a.yshift or 0) < 0 for a in notes)    # this car has such a close pair


def test_compact_keeps_four_significant_digits():
    got = style.compact([123456.0, 0.000123456, -2.5e-7, 0.0, np.nan])
    assert got[:4] == [123500.0, 0.0001235, -2.5e-7, 0.0] and np.isnan(got[4])
    assert json.dumps(style.compact(np.geomspace(0.3, 30.0, 5))) == \
        "[0.3, 0.9487, 3.0, 9.487, 30.0]"


# ---- criterion -----------------------------------------------------------------------------------
def test_criterion_figure_marks_optimum_and_current():
    car = dv.Vehicle.v8_supercar()
    grid = np.arange(1000.0, 8001.0, 50.0)
    fs = dv.criterion_sweep(car, grid, swept="front", held_c_wheel=3000.0)
    rs = dv.criterion_sweep(car, grid, swept="rear", held_c_wheel=4000.0)
    fig = criterion_figure(fs, rs, {"front": 4000.0, "rear": 3000.0}, None, "thesis")
    opt = [t for t in fig.data if t.name == "front optimum"][0]
    assert opt.x[0] == fs.c_opt_front and opt.y[0] == pytest.approx(fs.r_min_front, rel=1e-12)
    cur = [t for t in fig.data if t.name == "rear current"][0]
    direct = dv.evaluation_criterion(car, 4000.0, 3000.0).rear
    assert cur.y[0] == pytest.approx(float(direct), rel=2e-3)   # linear interpolation, 50 step
    assert "[N·s/m]" in fig.layout.xaxis.title.text
    assert fig.layout.title.text == "R per tyre" and fig.layout.title.subtitle.text == "thesis"


def test_r_map_has_equal_scales_and_its_current_point_is_trace_4():
    c = np.linspace(1000.0, 8000.0, 5)
    cmap = dv.CriterionMap(c_front_grid=c, c_rear_grid=c, front=np.ones((5, 5)),
                           rear=np.ones((5, 5)), method="thesis", method_label="thesis")
    fig = rmap_figure(cmap, {"front": 4000.0, "rear": 3000.0})
    assert fig.layout.yaxis.scaleanchor == "x" and fig.layout.yaxis.scaleratio == 1
    cur = fig.data[criterion.RMAP_CURRENT_TRACE]          # the trace the patch moves
    assert cur.name == "current setup" and (cur.x[0], cur.y[0]) == (4000.0, 3000.0)


def test_r_map_grid_covers_the_current_point():
    np.testing.assert_allclose(criterion.rmap_grid(3000.0), np.linspace(1000.0, 8000.0, 71))
    g = criterion.rmap_grid(8175.0)                   # the default clicks' front c_eq
    assert g.size == 71 and g[0] == 1000.0 and g[-1] == 9000.0


def test_iteration_reproduces_table_4_2_with_the_script_g():
    """The 'Run section 4.3 iteration' table with g = 9.18 is the core's Table 4-2 iteration."""
    car = dv.Vehicle.v8_supercar()
    opts = sess.options_of(sess.thesis_preset(sess.DEFAULT_OPTIONS))     # one click (issue 12)
    table = dv.optimise_linear_damping(car, road=opts.road_psd(), method=opts.r_method,
                                       g=opts.g)
    text = " ".join(_texts(criterion.iteration_table(table, opts.method_title())))
    assert "g = 9.18" in text
    assert f"{table['r_front_min'].iloc[0]:.4f}" in text
    assert abs(table["c_front_opt_ns_m"].iloc[0] - 4000.0) <= 150          # Table 4-2 row 1
    assert abs(table["r_front_min"].iloc[0] - 2.25) <= 0.02 * 2.25


# ---- rig ---------------------------------------------------------------------------------------------
def test_rig_figures_are_the_cores_numbers():
    car = dv.Vehicle.v8_supercar()
    res = dv.seven_post_cpl(car, c_front_wheel=4250.0, c_rear_wheel=3000.0, mode="heave",
                            method="linear")
    fig = rig_figure(res, res, "heave")
    front = [t for t in fig.data if t.name == "front tyres"][0]
    amp = np.asarray(res.amplitude_front_n)
    np.testing.assert_allclose(front.y, amp[0] if amp.ndim == 2 else amp, rtol=COMPACT)
    assert [t.line.dash for t in fig.data if "· baseline" in t.name] == ["dash", "dash"]
    grid = np.arange(500.0, 8001.0, 100.0)
    y = 1000.0 + (grid - 3000.0) ** 2 / 1e4
    sweep = rig_sweep_figure(grid, y, y + 5.0, {"front": 3050.0, "rear": 2000.0})
    mins = {t.name: (t.x[0], t.y[0]) for t in sweep.data if t.name.endswith("minimum")}
    assert mins["front minimum"] == (3000.0, 1000.0) and mins["rear minimum"] == (3000.0, 1005.0)
    cur = [t for t in sweep.data if t.name == "front current"][0]
    assert cur.y[0] == pytest.approx(float(np.interp(3050.0, grid, y)), rel=1e-12)


def test_rig_table_has_one_precision_per_column(setup):
    res = dv.seven_post_cpl(setup.vehicle, setup=setup, mode="heave", method="time")
    table = rig.rig_time_table(res, "heave", 1.0)
    rows = table.children[1].children[1].children
    jack = [r.children[-1].children for r in rows]
    assert all(len(j.split(".")[1]) == 2 for j in jack), jack
    want = 1000.0 * res.per_tyre["jacking_m"].to_numpy()
    np.testing.assert_allclose([float(j) for j in jack], want, atol=0.005 + 1e-12)
    # imperial: the jacking in inches (1 in = 0.0254 m), the loads in lbf (1 lbf = 4.448... N)
    imp = rig.rig_time_table(res, "heave", 1.0, "imperial")
    head = [h.children for h in imp.children[1].children[0].children.children]
    assert head[-1] == "jacking, mean damper shift [in]", head
    rows = imp.children[1].children[1].children
    np.testing.assert_allclose([float(r.children[-1].children) for r in rows],
                               res.per_tyre["jacking_m"].to_numpy() / 0.0254, atol=0.0005 + 1e-12)
    col = list(res.per_tyre.columns).index("static_load_n") + 1
    np.testing.assert_allclose([float(r.children[col].children) for r in rows],
                               res.per_tyre["static_load_n"].to_numpy() / 4.4482216152605,
                               atol=0.5 + 1e-9)


@pytest.fixture(scope="module")
def click_steps(setup):
    return rig.compute_click_steps(setup, "heave")


def test_cpl_per_click_steps_every_adjuster_one_click_each_way(setup, click_steps):
    rows = {(r["target"], r["adjuster"]): r for r in click_steps["rows"]}
    assert set(rows) == {(a, j) for a in dv.AXLES for j in dv.ADJUSTERS}
    # an independent computation: the whole car re-simulated one click either side
    r = rows[("front", "ls_bump")]
    c = setup.corner("FL").clicks["ls_bump"]
    assert r["current"] == c
    now = dv.seven_post_cpl(setup.vehicle, setup=setup, mode="heave", method="time")
    for direction, step in (("harder", -1), ("softer", +1)):
        s = setup.with_clicks("front", "ls_bump", c + step)
        other = dv.seven_post_cpl(s.vehicle, setup=s, mode="heave", method="time")
        np.testing.assert_allclose(r[direction], [other.cpl_front_n - now.cpl_front_n,
                                                  other.cpl_rear_n - now.cpl_rear_n],
                                   rtol=1e-9, atol=1e-9)


def test_cpl_per_click_at_the_end_of_a_range_has_one_direction(setup):
    s0 = setup.with_clicks("rear", "ls_bump", 0)             # fully closed: no harder click
    res = dv.cpl_click_steps(s0, "rear", "ls_bump", clicks=[0, 1])
    data = rig.compute_click_steps(s0, "heave")
    row = next(r for r in data["rows"] if (r["target"], r["adjuster"]) == ("rear", "ls_bump"))
    assert row["harder"] is None
    np.testing.assert_allclose(row["softer"], res.effect("softer"), rtol=1e-9)
    assert "end of range" in str(rig.click_steps_table(data))


def test_better_direction_is_the_one_lowering_the_own_axle():
    row = {"target": "rear", "adjuster": "ls_bump", "current": 3,
           "harder": [-9.0, 2.0], "softer": [5.0, -1.5]}
    assert rig.better_direction(row) == "softer"              # rear adjuster: rear CPL decides
    assert rig.better_direction(dict(row, target="front")) == "harder"
    assert rig.better_direction(dict(row, softer=[5.0, 0.5])) is None   # neither helps
    assert rig.better_direction(dict(row, target="FL", harder=None)) is None


def test_cpl_per_click_table_marks_the_better_direction(click_steps):
    table = rig.click_steps_table(click_steps)
    assert "ΔCPL front [N] harder" in str(table)
    first = click_steps["rows"][0]
    best = rig.better_direction(first)
    cells = table.children[-1].children[1].children[0].children
    col = {"harder": 2, "softer": 4}[best]                  # own axle (front) column
    assert "best" in cells[col].className
    assert cells[-1].children == f"1 click {best}"


def test_cpl_per_click_in_direct_mode_is_refused(setup):
    direct = services.setup_of(sess.set_mode(sess.default_session(), "direct"))
    with pytest.raises(ValueError, match="CPL per click needs click mode"):
        rig.compute_click_steps(direct, "heave")
    with pytest.raises(ValueError, match="rig mode must be heave, pitch, roll or warp"):
        rig.check_mode("bounce")


def test_per_corner_clicks_are_stepped_per_corner(setup):
    split = setup.with_clicks("FR", "ls_rebound", setup.corner("FL").clicks["ls_rebound"] + 2)
    targets = rig.click_step_targets(split)
    assert ("FL", "ls_rebound") in targets and ("FR", "ls_rebound") in targets
    assert ("front", "ls_rebound") not in targets and ("front", "ls_bump") in targets
    assert len(targets) == 9


def test_rig_iteration_table_is_the_cores_next_to_table_5_1():
    it = dv.cpl_iteration(dv.Vehicle.v8_supercar(), mode="heave")
    text = str(rig.iteration_table(it, "heave", 12.0))
    assert dv.TABLE_5_1_NOTE in text or it.note in text
    for v in dv.thesis_table_5_1()["c_front_opt_wheel_ns_m"]:
        assert f"'{v:.0f}'" in text
    assert f"'{it.table['cpl_rear_n'].iloc[-1]:.1f}'" in text


# ---- damper curves -----------------------------------------------------------------------------------
def test_damper_curves_units_toggle():
    v = np.linspace(-0.3, 0.3, 7)
    f = 2000.0 * v
    c = {"front": {"v": v, "f": f, "knees": [(0.1, 200.0)], "colour": style.FRONT}}
    si = damper_curves_figure(c, units="si")
    imp = damper_curves_figure(c, units="imperial")
    np.testing.assert_allclose(si.data[0].x, v * 1000.0, rtol=COMPACT)
    np.testing.assert_allclose(imp.data[0].x, v / 0.0254, rtol=COMPACT)
    np.testing.assert_allclose(imp.data[0].y, f / 4.4482216152605, rtol=COMPACT)
    assert "lbf" in imp.layout.yaxis.title.text and "in/s" in imp.layout.xaxis.title.text
    assert "mm/s" in si.layout.xaxis.title.text


def test_curves_and_empty_figures_are_valid_plotly(setup):
    fig = go.Figure(curves.curves_figure(setup, setup, "wheel", "imperial"))
    assert "at the wheel" in fig.layout.title.text
    assert [t.name for t in fig.data if "· baseline" in t.name] == [
        "front (L = R) · baseline A", "rear (L = R) · baseline A"]
    # one legend entry for the baseline, its curves in its legend group
    assert [t.name for t in fig.data if t.showlegend is not False and "baseline" in t.name] == \
        ["baseline A"]
    assert {t.legendgroup for t in fig.data if "baseline" in t.name} == {"baseline A"}
    empty = go.Figure(style.empty_figure("no data"))
    assert empty.layout.annotations[0].text == "no data"
    assert empty.layout.template.layout.paper_bgcolor == "white"     # plotly_white travels


def test_curve_series_follow_the_setup_at_the_damper_and_the_wheel(setup):
    one, _ = curves.curve_series(setup, "damper")
    assert list(one) == ["front (L = R)", "rear (L = R)"]
    d = setup.corner("FL").damper_at_damper
    c = one["front (L = R)"]
    np.testing.assert_allclose(c["f"], d.force(c["v"]), rtol=1e-12)
    wheel, _ = curves.curve_series(setup, "wheel")
    w = setup.corner("FL").damper_at_wheel
    cw = wheel["front (L = R)"]
    np.testing.assert_allclose(cw["f"], w.force(cw["v"]), rtol=1e-12)
    split = setup.with_clicks("RR", "hs_bump", 9)
    assert list(curves.curve_series(split, "damper")[0]) == ["FL", "FR", "RL", "RR"]


# ---- histograms -----------------------------------------------------------------------------------
def test_histogram_figure_bars_and_zone_shading():
    centres = np.arange(-0.290, 0.2901, 0.004)
    pct = np.exp(-0.5 * (centres / 0.03) ** 2)
    pct = 100.0 * pct / pct.sum()
    pct[0] = pct[-1] = 0.3                  # the end bins hold what lies beyond
    h = {"centres_m_s": centres.tolist(), "percent": pct.tolist(), "fit_percent": pct.tolist(),
         "fit": {"mean_m_s": 0.0, "std_m_s": 0.03},
         "shares": {"ls_bump": 20.0, "ls_rebound": 20.0, "hs_bump": 30.0, "hs_rebound": 30.0}}
    hist = {k: h for k in dv.CORNERS}
    zones = {k: (0.0152, 0.0152) if k[0] == "F" else (0.0241, 0.0241) for k in dv.CORNERS}
    fig = histogram_figure(hist, hist, zones, "t")
    steps = [t for t in fig.data if t.name in dv.CORNERS]
    assert [b.name for b in steps] == list(dv.CORNERS)
    # each corner's inner bins one filled step outline (one path, not a bar per bin): the bin
    # centres, and the outer edges half a bin beyond the first and last drawn
    fl = steps[0]
    assert fl.type == "scatter" and fl.fill == "tozeroy" and fl.line.shape == "hvh"
    assert fl.fillcolor == fl.line.color == style.FRONT
    np.testing.assert_allclose(fl.x[1:-1], 1000.0 * centres[1:-1], rtol=1e-12)
    np.testing.assert_allclose([fl.x[0], fl.x[-1]], 1000.0 * np.array(
        [centres[1] - 0.002, centres[-2] + 0.002]), rtol=1e-9)
    np.testing.assert_allclose(fl.y, [pct[1], *pct[1:-1], pct[-2]], rtol=1e-12)
    assert fl.customdata[1] == f"{fl.x[1]:.0f}" and fl.customdata[0] == fl.customdata[1]
    assert "%{customdata}" in fl.hovertemplate and "mm/s" in fl.hovertemplate
    # the two end bins (everything beyond) drawn apart: outlined, not filled (issue 10), and
    # hovered as overflow bins; one legend entry for the four corners' end bins, grey (each
    # corner's are in its axle's colour), with no points, in their legend group
    over = [t for t in fig.data if t.name == histograms.OVERFLOW_NAME]
    entry, over = [t for t in over if t.showlegend], [t for t in over if not t.showlegend]
    assert len(entry) == 1 and entry[0].line.color == style.GREY
    assert list(entry[0].x) == [None] and entry[0].hoverinfo == "skip"
    assert len(over) == 4 and {t.legendgroup for t in over} == {entry[0].legendgroup}
    assert entry[0].legendgroup == "overflow"
    assert [t.line.color for t in over] == [style.FRONT] * 2 + [style.REAR] * 2
    o = over[0]
    assert o.fill in (None, "none") and o.line.color == style.FRONT and o.line.width > 0
    # a rectangle per end bin: up its left edge, along its top at its height, down again; the
    # second one after it, joined along y = 0
    np.testing.assert_allclose(o.y, [0.0, pct[0], pct[0], pct[0], 0.0] * 2, rtol=1e-12)
    np.testing.assert_allclose(o.x, 1000.0 * (np.repeat([centres[0], centres[-1]], 5) + np.tile(
        [-0.002, -0.002, 0.0, 0.002, 0.002], 2)), rtol=1e-9)
    # each labelled on the x axis at its centre (no "labels": the centres), between them round
    # velocities (a step of 100 mm/s here) with room for the end labels; no text points, which
    # plotly.js measures on every repaint
    assert o.text is None
    ax = fig.layout.xaxis
    assert ax.tickmode == "array"
    assert list(ax.ticktext) == ["\u2212290", "\u2212200", "\u2212100", "0", "100", "200", "290"]
    np.testing.assert_allclose(ax.tickvals, [-290, -200, -100, 0, 100, 200, 290], atol=1e-9)
    np.testing.assert_allclose([ax.tickvals[0], ax.tickvals[-1]], [o.x[2], o.x[7]], rtol=1e-12)
    assert None not in o.x
    assert o.customdata[0].startswith("overflow bin ") and "%{customdata}" in o.hovertemplate
    assert fig.layout.hovermode == "x"
    # two shapes per corner: the whole low-speed zone shaded and framed dotted at its limits,
    # the bump side shaded again; nothing else (every shape costs each repaint)
    assert len(fig.layout.shapes) == 8 and all(s.type == "rect" for s in fig.layout.shapes)
    rr = sorted((r for r in fig.layout.shapes if r.xref == "x4"), key=lambda r: r.x0)
    assert [x for r in rr for x in (r.x0, r.x1)] == pytest.approx([-24.1, 24.1, 0.0, 24.1])
    assert [r.line.dash for r in rr] == ["dot", None]
    # the four corners' titles are the only annotations (the end bins label themselves)
    assert len(fig.layout.annotations) == 4
    assert any("LS bump 20.0 %" in a.text for a in fig.layout.annotations)
    base = [t for t in fig.data if t.name.endswith("baseline A")]
    assert [t.name for t in base] == ["front baseline A"] * 2 + ["rear baseline A"] * 2
    assert all(t.line.dash == "dash" for t in base)
    # front and rear keep their hue (a darker shade over the bars); one legend entry per axle
    assert [t.line.color for t in base] == [style.BASE_DARK["F"]] * 2 + \
        [style.BASE_DARK["R"]] * 2
    assert [t.showlegend for t in base] == [True, False, True, False]
    assert not any(b.showlegend for b in steps)       # the subplot titles name the corners


def test_histogram_figure_draws_three_baselines_and_a_compared_source():
    """Each pinned slot a step line in its dash style per corner; a compared source (another
    log, or the lap beside a log) a solid magenta step line, named once in the legend."""
    centres = np.arange(-0.1, 0.1001, 0.01)

    def corners(scale):
        p = np.exp(-0.5 * (centres / scale) ** 2)
        return {k: {"centres_m_s": centres.tolist(), "percent": (100 * p / p.sum()).tolist(),
                    "shares": {"ls_bump": 20.0, "ls_rebound": 20.0, "hs_bump": 30.0,
                               "hs_rebound": 30.0}} for k in dv.CORNERS}
    base = {"A": corners(0.02), "B": corners(0.03), "C": corners(0.04)}
    other = corners(0.05)
    fig = histogram_figure(corners(0.025), base, None, "t", compare=("uploaded log b.csv", other))
    for slot in "ABC":
        tr = [t for t in fig.data if t.name.endswith(f"baseline {slot}")]
        assert len(tr) == 4 and {t.line.dash for t in tr} == {style.SLOT_DASH[slot]}
        np.testing.assert_allclose(tr[0].y, base[slot]["FL"]["percent"])
        assert [t.showlegend for t in tr] == [True, False, True, False]
    cmp_ = [t for t in fig.data if t.name == "compare: uploaded log b.csv"]
    assert len(cmp_) == 4 and [t.showlegend for t in cmp_] == [True, False, False, False]
    np.testing.assert_allclose(cmp_[3].y, other["RR"]["percent"])
    assert cmp_[0].line.color == histcompare.COMPARE_COLOUR and cmp_[0].line.dash == "solid"


def test_compare_view_takes_the_other_source_whole():
    view = histograms.hist_view("log", "upload:aa", "lap 2", "value", 20.0, 25.0,
                                trim={"t_range": [1.0, 9.0], "exclude": None})
    lap = histcompare.compare_view(view, "lap", None)
    assert lap["source"] == "lap" and lap["pick"] == "all" and lap["trim"] is None
    assert lap["zone"] == view["zone"] and lap["bins"] == view["bins"]
    kept = histcompare.compare_view(view, "kept", {"key": "upload:bb", "name": "run2.csv"})
    assert kept["source"] == "log" and kept["log_key"] == "upload:bb" and kept["name"] == "run2.csv"
    assert histcompare.compare_view(view, "kept", {"key": "upload:aa", "name": "x"}) is None
    assert histcompare.compare_view(view, "none", None) is None
    lap_view = histograms.hist_view("lap", None, "all", "roll", 20.0, 25.0)
    assert histcompare.compare_view(lap_view, "lap", None) is None
    with pytest.raises(dv.DampvizError, match="no log kept"):
        histcompare.compare_view(lap_view, "kept", None)
    with pytest.raises(dv.DampvizError, match="none, lap or kept"):
        histcompare.compare_view(lap_view, "both", None)


def test_the_lap_compared_beside_the_lap_is_the_core_lap(setup):
    """The compared simulated lap is the same summary the lap source shows (one path)."""
    s, o = sess.default_session(), dict(sess.DEFAULT_OPTIONS)
    view = histograms.hist_view("lap", None, "all", "roll", 20.0, 25.0)
    other, note = histcompare.compared(s, o, dict(view, source="log", log_key="upload:zz"),
                                       "lap", None)
    direct = logdata.histograms(s, o, view)
    assert note.startswith("compared with ") and other["corners"]["FL"]["percent"] == \
        direct["corners"]["FL"]["percent"]
    assert histcompare.compared(s, o, view, "kept", None)[0] is None


def test_zone_options_disable_a_lat_without_the_channel():
    assert histograms.zone_options(False)[1]["disabled"] is True
    assert histograms.zone_options(True)[1].get("disabled") is not True


def test_number_texts_have_no_negative_zero():
    assert histograms._f1(-0.04) == "0.0" and histograms._f1(-0.06) == "-0.1"
    assert histograms._signed(-0.001, 2) == "+0.00" and histograms._signed(-0.007, 2) == "-0.01"
    assert histograms._signed(0.0624, 3) == "+0.062"


def test_zone_text_and_info_line():
    zones = {"FL": [0.050, 0.100], "FR": [0.050, 0.100], "RL": [0.0241, 0.0241],
             "RR": [0.0241, 0.0241]}
    assert histograms.zone_text(zones) == "front bump 100.0 / rebound 50.0, rear 24.1 mm/s"
    info = histograms.hist_info_text({"source": "lap", "selection": "segment T1",
                                      "lap_time_s": 61.234, "zones": zones,
                                      "zone_source": "damper knee", "warnings": ["w"]})
    assert info == ("lap · segment T1 · lap time 61.23 s · v_zone at the damper front bump "
                    "100.0 / rebound 50.0, rear 24.1 mm/s (damper knee) · ⚠ w")


# ---- setup sheet -----------------------------------------------------------------------------------
def test_setup_table_shows_the_cores_corner_numbers(setup):
    text = " ".join(_texts(sheet.setup_table(setup)))
    fl = setup.corner("FL")
    assert f"{fl.damper_at_wheel.c_ls_bump:.0f}" in text and f"{fl.mr:.3f}" in text
    assert " / ".join(str(fl.clicks[a]) for a in dv.ADJUSTERS) in text
    assert setup.vehicle.name in text and setup.model("front").name in text


# ---- baselines A, B, C on every view --------------------------------------------------------------
def test_three_baselines_on_the_frf_each_in_its_slot_style():
    """Three pinned baselines: each slot's traces are its own FRF, in the slot's dash style and
    named by slot; the current setup stays solid."""
    car = dv.Vehicle.v8_supercar()
    f = np.geomspace(0.3, 30, 120)
    cur = _series(car, 4250.0, 3000.0, f)[1]
    pins = {k: _series(car, cf, cr, f) for k, (cf, cr) in
            {"A": (2000.0, 2000.0), "B": (3000.0, 2500.0), "C": (6000.0, 5000.0)}.items()}
    fig = frf_figure(f, cur, {k: v[1] for k, v in pins.items()}, ["heave"], "log", None)
    mags = {t.name: t for t in fig.data if t.yaxis == "y"}
    assert mags["heave (half car)"].line.dash == "solid"
    for slot, (half, _series_) in pins.items():
        tr = mags[f"heave (half car) · baseline {slot}"]
        assert tr.line.dash == style.SLOT_DASH[slot]
        np.testing.assert_allclose(tr.y, np.abs(half.heave), rtol=COMPACT)
    assert len({style.SLOT_DASH[k] for k in "ABC"} | {"solid"}) == 4      # four distinct styles
    legend = [t for t in fig.data if t.showlegend is not False and "baseline" in t.name]
    assert [(t.name, t.line.dash) for t in legend] == [
        (f"baseline {k}", style.SLOT_DASH[k]) for k in "ABC"]


def test_three_baselines_on_r_rig_and_curves(setup):
    car = dv.Vehicle.v8_supercar()
    grid = np.arange(1000.0, 8001.0, 100.0)

    def sweeps(cf, cr):
        return (dv.criterion_sweep(car, grid, swept="front", held_c_wheel=cr),
                dv.criterion_sweep(car, grid, swept="rear", held_c_wheel=cf),
                {"front": cf, "rear": cr})
    base = {"A": sweeps(2000.0, 2000.0), "B": sweeps(3000.0, 2500.0), "C": sweeps(6000.0, 5000.0)}
    fig = criterion_figure(*sweeps(4000.0, 3000.0)[:2], {"front": 4000.0, "rear": 3000.0}, base)
    for slot, (fs, _rs, _c) in base.items():
        tr = [t for t in fig.data if t.name.startswith("front tyre R") and
              t.name.endswith(f"baseline {slot}")]
        assert len(tr) == 1 and tr[0].line.dash == style.SLOT_DASH[slot]
        np.testing.assert_allclose(tr[0].y, fs.front, rtol=COMPACT)
        # the baseline's current point on its own (held) sweep
        pt = [t for t in fig.data if t.name == f"front current · baseline {slot}"][0]
        assert pt.x[0] == base[slot][2]["front"]
    res = {k: dv.seven_post_cpl(car, c_front_wheel=cf, c_rear_wheel=cr, mode="heave",
                                method="linear")
           for k, (cf, cr) in {"A": (2000.0, 2000.0), "C": (6000.0, 5000.0)}.items()}
    rfig = rig_figure(res["A"], res, "heave")
    got = {t.name: t for t in rfig.data}
    assert got["front tyres · baseline C"].line.dash == style.SLOT_DASH["C"]
    amp = np.asarray(res["C"].amplitude_front_n)
    np.testing.assert_allclose(got["front tyres · baseline C"].y, amp[0] if amp.ndim == 2 else amp,
                               rtol=COMPACT)
    assert "front tyres · baseline B" not in got                 # B not pinned: not drawn
    y = 1000.0 + (grid - 3000.0) ** 2 / 1e4
    sweep = rig_sweep_figure(grid, y, y, {"front": 3050.0, "rear": 2000.0},
                             {"A": {"front": 2500.0, "rear": 2500.0},
                              "B": {"front": 4000.0, "rear": 4000.0}})
    pts = {t.name: t for t in sweep.data}
    assert pts["front baseline B"].marker.symbol == style.SLOT_MARKER["B"]
    assert pts["front baseline B"].y[0] == pytest.approx(float(np.interp(4000.0, grid, y)))
    cfig = go.Figure(curves.curves_figure(setup, {"B": setup, "C": setup}, "damper", "si"))
    names = [t.name for t in cfig.data if "· baseline" in t.name]
    assert names == ["front (L = R) · baseline B", "rear (L = R) · baseline B",
                     "front (L = R) · baseline C", "rear (L = R) · baseline C"]
    assert {t.line.dash for t in cfig.data if t.name.endswith("baseline C")} == {"dashdot"}


def test_the_gate_gives_its_pins_in_slot_order_and_refuses_bad_ones():
    from dampviz.dashboard.views import gate_baselines
    s = sess.default_session()
    g = {"setup": s, "baseline": s, "options": {}, "units": "si",
         "baselines": [{"slot": "C", "session": s, "label": "c"},
                       {"slot": "A", "session": s, "label": "a"}]}
    assert [p[0] for p in gate_baselines(g)] == ["A", "C"]
    assert gate_baselines({"setup": s, "baseline": s, "options": {}}) == [("A", s, "")]
    for bad in ([{"slot": "D", "session": s}], [{"slot": "A", "session": 1}],
                [{"slot": "A", "session": s}] * 2, [{"slot": k, "session": s} for k in "ABCA"]):
        with pytest.raises(dv.DampvizError, match="baseline"):
            gate_baselines(dict(g, baselines=bad))


def test_nowlan_bands_are_drawn_by_their_corners_only():
    """The band polygons keep only the points where they turn (straight between the knees):
    every dropped point lies on the kept outline, so the shaded shape is the same."""
    setup = services.setup_of(sess.default_session())
    for label, (band, _colour) in curves.nowlan_band_series(setup, "damper").items():
        for side in ("bump", "rebound"):
            v, lo, hi = band[side]
            for y in (lo, hi):
                kx, ky = curves.corners_of(v, y)
                assert len(kx) <= 4 < len(v)
                order = np.argsort(kx)
                np.testing.assert_allclose(np.interp(v, kx[order], ky[order]), y,
                                           rtol=1e-9, atol=1e-6)
    fig = curves.curves_figure(setup, None, "damper", "si")
    bands = [t for t in fig["data"] if t["name"].startswith("Nowlan")]
    assert len(bands) == 4 and all(len(t["x"]) <= 8 for t in bands)
    # a curve that turns everywhere keeps every point
    x = np.linspace(0, 1, 50)
    assert len(curves.corners_of(x, x ** 2)[0]) == 50


def test_end_ticks_are_round_velocities_between_the_end_bins_labels():
    from dampviz.dashboard.views.histfigures import end_ticks
    x = np.arange(-288.0, 289.0, 4.0)                       # 4 mm/s bins, ends at ±288
    labels = ["< -286"] + [""] * (len(x) - 2) + [">= 286"]
    vals, text = end_ticks(x, 4.0, {"labels": labels})
    assert vals == [-288.0, -200.0, -100.0, 0.0, 100.0, 200.0, 288.0]
    assert text == ["&lt; \u2212286", "\u2212200", "\u2212100", "0", "100", "200", ">= 286"]
    # in/s (0.157 in/s bins to ±11.3): a step of 5, none within 0.75 step of an end label
    xi = np.linspace(-11.3, 11.3, 145)
    vals, text = end_ticks(xi, xi[1] - xi[0], {}, "imperial")
    assert vals[1:-1] == [-5.0, 0.0, 5.0] and text[1:-1] == ["\u22125", "0", "5"]
    assert text[0] == "\u221211.3" and vals[0] == pytest.approx(-11.3)
