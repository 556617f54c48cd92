"""The server-side report (dampviz.dashboard.report): an A4 self-contained HTML page with the setup
table, the baselines, the metrics and the views' plots as static SVG images (Plotly's exporter in
Debian's headless Chromium)."""

import base64
import re
from datetime import datetime, timezone

import numpy as np
import pytest

import dampviz as dv
from dampviz.clicks import DAMPER_DIR, DamperModel
from dampviz.dashboard import report as R
from dampviz.dashboard.views.criterion import criterion_figure
from dampviz.dashboard.views.curves import curves_figure

CAR = dv.Vehicle.v8_supercar()


@pytest.fixture(scope="module")
def setups():
    models = (DamperModel.from_csv(DAMPER_DIR / "example_front.csv"),
              DamperModel.from_csv(DAMPER_DIR / "example_rear.csv"))
    cur = dv.Setup.from_clicks(CAR, *models, front={"ls_bump": 6}, rear={})
    a = dv.Setup.from_clicks(CAR, *models, front={"ls_bump": 4}, rear={})
    return cur, a


@pytest.fixture(scope="module")
def figures(setups):
    cur, a = setups
    curves = curves_figure(cur, {"A": a}, "damper", "si")
    grid = np.arange(1000.0, 8001.0, 200.0)
    fs = dv.criterion_sweep(CAR, grid, swept="front", held_c_wheel=3000.0)
    rs = dv.criterion_sweep(CAR, grid, swept="rear", held_c_wheel=4000.0)
    crit = criterion_figure(fs, rs, {"front": 4000.0, "rear": 3000.0},
                            method_label=fs.method_label if hasattr(fs, "method_label") else "")
    return (R.ReportFigure("curves", "Damper curves: force [N] against velocity at the damper "
                           "[mm/s]", curves, caption="Nowlan's bands shaded"),
            R.ReportFigure("criterion", "Evaluation criterion R [-] against damping at the wheel "
                           "[N·s/m]", crit, height_px=380))


def content(setups, figures, **over):
    cur, a = setups
    kw = dict(vehicle="V8 Supercar <thesis>", dampers=(("front", "example front"),
                                                      ("rear", "example rear")),
              road="ISO 8608 class A at 150 km/h", setup=dv.tidy_setup_table(cur, {"A": a}),
              metrics=(("R front", "0.094"), ("CPL rear", "132 N")), figures=figures,
              created_utc=datetime(2026, 11, 2, 9, 30, tzinfo=timezone.utc),
              notes="Willowbank, <b>dry</b>\nsecond run",
              left_out=("Lap time: not computed for this setup",))
    kw.update(over)
    return R.ReportContent(**kw)


def test_report_holds_every_part_and_no_script(setups, figures):
    done = []
    page = R.build_report(content(setups, figures), progress=lambda i, n, t: done.append((i, n)))
    assert done == [(1, 2), (2, 2)]
    assert page.startswith("<!DOCTYPE html>") and "@page { size: A4 portrait" in page
    assert "2026-11-02 09:30 UTC" in page
    assert "V8 Supercar &lt;thesis&gt;" in page and "<thesis>" not in page
    assert "&lt;b&gt;dry&lt;/b&gt;" in page
    assert "ISO 8608 class A at 150 km/h" in page and "example front" in page
    assert "baseline A" in page and ">current<" in page
    assert "R front" in page and "132 N" in page
    assert "Lap time: not computed" in page
    # no script, no outside reference: only data: images
    assert "<script" not in page.lower()
    assert not re.search(r"(src|href)=\"(?!data:)", page)
    assert "default-src 'none'" in page
    # every figure is there with its title, as a real SVG plot with its axis titles
    imgs = re.findall(r'<figure data-view="(\w+)"><h3>([^<]*)</h3><img src="data:image/svg\+xml;'
                      r'base64,([^"]+)"', page)
    assert [k for k, _t, _b in imgs] == ["curves", "criterion"]
    for key, title, b64 in imgs:
        svg = base64.b64decode(b64).decode("utf-8")
        assert svg.startswith("<svg") and 'width="720"' in svg
        assert svg.count("<path") > 10, key          # traces drawn, not an empty frame
    curves_svg = base64.b64decode(imgs[0][2]).decode()
    assert "mm/s" in curves_svg and "[N]" in curves_svg


def test_setup_table_rows(setups, figures):
    cur, a = setups
    table = R.setup_table_html(dv.tidy_setup_table(cur, {"A": a}))
    assert table.count("<tr") == 1 + 8
    fl = dv.tidy_setup_table(cur).query("corner == 'FL' and adjuster == 'ls_bump'").iloc[0]
    assert f"<td>{fl.c_at_damper:.0f}</td>" in table and "<td>6</td>" in table
    with pytest.raises(R.ReportError, match="tidy setup table"):
        R.setup_table_html(dv.tidy_setup_table(cur).drop(columns="zeta"))


def test_bad_content_is_refused(setups, figures):
    with pytest.raises(R.ReportError, match="at most 16 figures"):
        R.render_figures(figures * 9)
    with pytest.raises(R.ReportError, match="height_px must be"):
        R.render_figures([R.ReportFigure("x", "x", {}, height_px=10)])
    with pytest.raises(R.ReportError, match="2 figures but 1 images"):
        R.report_html(content(setups, figures), [b"<svg/>"])
    with pytest.raises(R.ReportError, match="format must be"):
        R.render_figures(figures, fmt="gif")


def test_no_browser_is_a_clear_message(setups, figures, monkeypatch):
    monkeypatch.setenv("BROWSER_PATH", "/nonexistent/chrome")
    with pytest.raises(R.ReportError, match="need Chrome or Chromium on the server"):
        R.render_figures(figures)


# --- every title fits the image (the screen lays titles out for a window twice as wide) ----------
def _png_pixels(data):
    """(width, height, rows of RGB(A) bytes) of an 8-bit RGB/RGBA PNG: a small independent
    decoder (zlib and the five PNG filters), so the test reads what the exporter drew."""
    import struct
    import zlib
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, w = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        chunk = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, colour = struct.unpack(">IIBB", chunk[:10])
            assert depth == 8 and colour in (2, 6), (depth, colour)
            bpp = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += chunk
        pos += 12 + n
    raw, stride, rows, prev = zlib.decompress(idat), w * bpp, [], bytearray(w * bpp)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, bpp, rows


def _ink_at_right_edge(png, band_px=6, top_px=None):
    """How many pixels of the image's rightmost ``band_px`` columns (in its top ``top_px``
    rows: the title band) are not near-white."""
    w, h, bpp, rows = _png_pixels(png)
    n = 0
    for row in rows[:top_px or h]:
        for x in range(w - band_px, w):
            if min(row[x * bpp:x * bpp + 3]) < 200:
                n += 1
    return n


def _long_titled_figures():
    from plotly.subplots import make_subplots
    from dampviz.dashboard.style import base_layout
    words = ("Damper velocity histograms of the simulated lap on the Synthetic Raceway with the "
             "default setup and every baseline pinned — c_eq front 7790 · rear 2604 N·s/m at "
             "the wheel — c_eq from the car's own motion (section 6.3)")
    one = base_layout(__import__("plotly.graph_objects", fromlist=["Figure"]).Figure(
        data=[{"type": "scatter", "x": [0, 1], "y": [0, 1]}]), words,
        subtitle="whole log (70.6 s of 70.6 s) · " * 6)
    grid = make_subplots(rows=2, cols=2, subplot_titles=[
        f"{c}: LS bump 19.0 % · LS reb 18.9 % · HS bump 31.2 % · HS reb 30.9 % · verdict PASS"
        for c in ("FL", "FR", "RL", "RR")])
    for r in (1, 2):
        for c in (1, 2):
            grid.add_scatter(x=[0, 1], y=[1, 0], row=r, col=c)
    base_layout(grid, words, margin=dict(t=54))
    return one, grid


def test_every_title_fits_the_image():
    """A title, a subtitle and panel titles far wider than the 720 px image: drawn as they come
    from the screen's layout they run off the right edge (ink in the edge's columns); fitted by
    the report (:func:`report._static_layout`) the edge stays white, nothing is lost (every word
    is still in the title, subtitle or panel titles) and fitting twice changes nothing."""
    one, grid = _long_titled_figures()
    for fig in (one, grid):
        fitted = R._static_layout(fig)
        assert R._static_layout(fitted) == fitted
        lay = fitted["layout"]
        shown = " ".join([lay["title"]["text"], lay["title"].get("subtitle", {}).get("text", "")]
                         + [a["text"] for a in lay.get("annotations", ())]).replace("<br>", " ")
        for word in fig.layout.title.text.split():
            assert word.strip("—") in shown, word
    raw = [R.ReportFigure(f"raw{i}", "raw", {"data": f.to_plotly_json()["data"],
                                               "layout": dict(f.to_plotly_json()["layout"],
                                                              margin=dict(l=64, r=16, t=54))})
           for i, f in enumerate((one, grid))]
    # the raw layouts: render_figures fits them, so draw them through the exporter directly
    import asyncio
    import kaleido
    import os

    async def draw(figs):
        async with kaleido.Kaleido(n=1, timeout=R.FIGURE_TIMEOUT_S, mathjax=False) as k:
            return [await k.calc_fig(f.figure, opts={"format": "png", "width": R.IMAGE_WIDTH_PX,
                                                      "height": 420}) for f in figs]
    os.environ.setdefault("BROWSER_PATH", R.chrome_path() or "")
    cut = asyncio.run(draw(raw))
    fitted = R.render_figures([R.ReportFigure(f"fit{i}", "fit", f)
                               for i, f in enumerate((one, grid))], fmt="png")
    for before, after in zip(cut, fitted):
        assert _ink_at_right_edge(before, top_px=120) > 20       # the screen layout is cut
        assert _ink_at_right_edge(after) == 0                    # the report's fits
