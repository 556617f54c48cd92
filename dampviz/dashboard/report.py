"""The setup report: an A4, self-contained HTML page with the setup, its baselines, the strip's
metrics and every view's plot as a static image, built on the server.

:func:`build_report` takes a :class:`ReportContent` (plain text, the tidy setup table and the
views' figures, gathered by the dashboard) and returns one HTML document that needs nothing else:
the plots are SVG images rendered by Plotly's exporter (kaleido, which drives a headless
Chrome/Chromium; Debian's ``chromium`` package is enough) and embedded as ``data:`` URLs, the
styles are inline, and a Content-Security-Policy forbids every script and every outside
request, so the file opens the same anywhere, offline, years later, and prints on A4 portrait
(``@page``) with each figure kept whole on its page. Every piece of text is HTML-escaped.

The cost is bounded: at most :data:`MAX_FIGURES` figures, one browser per report (about 2 s to
start) and :data:`FIGURE_TIMEOUT_S` per figure. Without a Chrome/Chromium :func:`render_figures`
raises :class:`ReportError` naming what is missing; the browser's own print view does not need
one.
"""

from __future__ import annotations

import asyncio
import base64
import html
import os
import re
import shutil
from dataclasses import dataclass, field
from datetime import datetime, timezone

import pandas as pd

import dampviz as dv
from dampviz.errors import DampvizError

__all__ = ["ReportError", "ReportFigure", "ReportContent", "MAX_FIGURES", "FIGURE_TIMEOUT_S",
           "IMAGE_WIDTH_PX", "chrome_path", "render_figures", "setup_table_html", "report_html",
           "build_report"]

#: most figures one report may hold
MAX_FIGURES = 16
#: the exporter's time limit for one figure [s]
FIGURE_TIMEOUT_S = 30.0
#: the width the figures are laid out at [px]; the A4 page's text width (186 mm at 96 dpi is
#: 703 px) shows them at about their own size, so the fonts print as the screen shows them
IMAGE_WIDTH_PX = 720
#: the height of a figure that gives none [px]
IMAGE_HEIGHT_PX = 420
_CHROME_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable",
                 "chrome")


class ReportError(DampvizError):
    """The report cannot be built (no browser for the images, an exporter failure, bad
    content); the message says what and what to do."""


@dataclass(frozen=True)
class ReportFigure:
    """One view's plot in the report.

    Attributes
    ----------
    key : str
        The view's short name (``"frf"``, ``"histograms"``, ...).
    title : str
        The heading above the image, the view's title with its units, e.g. "FRF: |H| [-] against
        f [Hz]".
    figure : plotly Figure or dict
        The view's figure as the dashboard draws it (its axis titles carry the units).
    caption : str
        Text under the image (the equivalent linear source, the verdicts, ...).
    height_px : int
        The figure's height [px]; its width is :data:`IMAGE_WIDTH_PX`.
    heading : str, optional
        The heading above the image where it differs from ``title`` (the image carries its own
        title: a view's section name, or "" for no heading under the first figure of a view);
        None shows ``title``. ``title`` stays the image's alternative text.
    """

    key: str
    title: str
    figure: object
    caption: str = ""
    height_px: int = IMAGE_HEIGHT_PX
    heading: object = None


@dataclass(frozen=True)
class ReportContent:
    """Everything the report shows, as the dashboard gathered it.

    Attributes
    ----------
    vehicle : str
        The vehicle's name (and, if edited, what was changed).
    dampers : tuple of (str, str)
        (axle, damper model's name) per axle, or ("mode", "direct coefficients").
    road : str
        The road (PSD and speed) the frequency-domain views use.
    setup : pandas.DataFrame
        The tidy setup table (:func:`dampviz.tidy_setup_table`) of the current setup and its
        pinned baselines.
    metrics : tuple of (str, str)
        (label, value with unit) of the summary strip, in its order.
    figures : tuple of ReportFigure
        The views' plots, in the tabs' order.
    units : {"si", "imperial"}
    created_utc : datetime
        When the report was made (UTC); default now.
    notes : str
        The setup sheet's notes.
    left_out : tuple of str
        Views not in the report, each with the reason ("Lap time: not computed for this setup").
    title : str
        The report's heading.
    """

    vehicle: str
    dampers: tuple
    road: str
    setup: pd.DataFrame
    metrics: tuple = ()
    figures: tuple = ()
    units: str = "si"
    created_utc: datetime = field(default_factory=lambda: datetime.now(timezone.utc))
    notes: str = ""
    left_out: tuple = ()
    title: str = "dampviz setup report"


def chrome_path():
    """The Chrome/Chromium the exporter will use: ``$BROWSER_PATH`` if set, else the first of
    chromium, google-chrome, ... on the PATH; None if there is none."""
    env = os.environ.get("BROWSER_PATH")
    if env:
        return env if os.path.isfile(env) and os.access(env, os.X_OK) else None
    for name in _CHROME_NAMES:
        path = shutil.which(name)
        if path:
            return path
    return None


def _check_figures(figures):
    figures = tuple(figures)
    if len(figures) > MAX_FIGURES:
        raise ReportError(f"a report holds at most {MAX_FIGURES} figures, got {len(figures)}")
    for f in figures:
        if not isinstance(f, ReportFigure):
            raise ReportError(f"report figures must be ReportFigure, got {type(f).__name__}")
        if not (isinstance(f.height_px, int) and 150 <= f.height_px <= 2000):
            raise ReportError(f"figure {f.key!r}: height_px must be an integer 150-2000 px, got "
                              f"{f.height_px!r}")
    return figures


#: the average width of a character of the dashboard's sans-serif font [em]: a little above
#: Inter's and Arial's (about 0.55 em over mixed text), so a line estimated to fit does fit
CHAR_EM = 0.6
#: the image's right margin [px] without the mode bar the screen keeps room for
STATIC_MARGIN_R_PX = 16
_LINE_EM = 1.3                                      # line height of a wrapped title [em]
_TAGS = re.compile(r"<[^>]+>")


def _plain_len(text):
    """The number of characters ``text`` shows (its tags, like ``<b>``, take no room; an
    entity like ``&amp;`` one character)."""
    return len(html.unescape(_TAGS.sub("", str(text or ""))))


def _lines(text):
    return str(text or "").split("<br>") if text else []


def _fits(text, width_px, size_px):
    return all(_plain_len(line) * size_px * CHAR_EM <= width_px for line in _lines(text))


def _chars(width_px, size_px):
    return max(12, int(width_px / (size_px * CHAR_EM)))


def _wrap_at(text, chars, sep=" · "):
    """``text`` in lines of at most ``chars`` characters: broken at ``sep`` where it can be
    (a list of readings stays one reading per piece), else at spaces (:func:`style.wrap`)."""
    from .style import wrap
    text = str(text or "").replace("<br>", " ")
    if _plain_len(text) <= chars:
        return text
    lines, line = [], ""
    for piece in text.split(sep):
        if line and _plain_len(line) + len(sep) + _plain_len(piece) > chars:
            lines.append(line)
            line = piece
        else:
            line = f"{line}{sep}{piece}" if line else piece
    lines.append(line)
    lines = [wrap(x, chars) if _plain_len(x) > chars else x for x in lines]
    # the separator stays, at the end of the line it broke
    return "<br>".join(x + sep.rstrip() if i < len(lines) - 1 else x
                       for i, x in enumerate(lines))


def _fit_title(layout, width_px):
    """The layout's title (and subtitle) fitted to an image ``width_px`` wide: the title keeps
    one line (plotly sets a title of several lines above its anchor), what does not fit goes
    first into the subtitle, and the subtitle wraps. Returns the title's height [px]."""
    from .style import split_title
    title = layout.get("title")
    if not isinstance(title, dict) or not title.get("text"):
        return 0
    title = dict(title)
    size = float((title.get("font") or {}).get("size") or 13)
    sub = dict(title.get("subtitle") or {})
    sub_size = float((sub.get("font") or {}).get("size") or 11)
    pad = title.get("pad") or {}
    room = width_px - float(pad.get("l", 0) or 0) - STATIC_MARGIN_R_PX
    head = str(title["text"])
    rest = ""
    n_sub = len(_lines(sub.get("text")))
    if _fits(head, room, size) and _fits(sub.get("text"), room, sub_size):
        return (float(pad.get("t", 0) or 0) + float(pad.get("b", 0) or 0)   # fits already
                + _LINE_EM * (size + n_sub * sub_size) + (6 if n_sub else 0))
    if not _fits(head, room, size):
        head, rest = split_title(head.replace("<br>", " "), _chars(room, size))
    text = " · ".join(p for p in (rest, str(sub.get("text") or "").replace("<br>", " ")) if p)
    if text:
        from .style import GREY
        sub["text"] = _wrap_at(text, _chars(room, sub_size))
        sub.setdefault("font", {"size": sub_size, "color": GREY})
        title["subtitle"] = sub
    title["text"] = head
    layout["title"] = title
    n_sub = len(_lines(sub.get("text"))) if text else 0
    return (float(pad.get("t", 0) or 0) + float(pad.get("b", 0) or 0)
            + _LINE_EM * (size + n_sub * sub_size) + (6 if n_sub else 0))


def _axis_span(layout, ref):
    """(start, end) of the paper fraction an annotation's x reference spans."""
    if ref in (None, "paper"):
        return 0.0, 1.0
    name = "xaxis" + ref[1:].replace(" domain", "") if ref.startswith("x") else None
    dom = (layout.get(name) or {}).get("domain") if name else None
    return (float(dom[0]), float(dom[1])) if dom else (0.0, 1.0)


def _fit_annotations(layout, width_px, plot_px):
    """Text annotations that run wider than their room (a panel title over a column of a
    grid) wrapped at " · " / spaces; returns the extra height [px] the top row needs."""
    extra = 0.0
    out = []
    for a in layout.get("annotations") or ():
        a = dict(a)
        text = a.get("text")
        if not text or a.get("showarrow") or a.get("textangle") not in (None, 0):
            out.append(a)
            continue
        size = float((a.get("font") or {}).get("size") or 12)
        lo, hi = _axis_span(layout, a.get("xref"))
        if a.get("xref") in (None, "paper") and str(a.get("yref", "")).startswith("paper"):
            # a panel title: the room of the column its x falls in
            cols = [_axis_span(layout, f"x{k[5:]}") for k in layout if k.startswith("xaxis")]
            x = float(a.get("x", 0.5))
            lo, hi = next(((c0, c1) for c0, c1 in cols if c0 <= x <= c1), (0.0, 1.0))
        x = float(a.get("x", 0.5)) if a.get("xref") in (None, "paper") else None
        anchor = a.get("xanchor", "center")
        if x is None:
            room = (hi - lo) * plot_px
        elif anchor == "left":
            room = (hi - x) * plot_px
        elif anchor == "right":
            room = (x - lo) * plot_px
        else:
            room = 2 * min(x - lo, hi - x) * plot_px
        if room > 40 and not _fits(text, room, size):
            a["text"] = _wrap_at(text, _chars(room, size))
            grew = (len(_lines(a["text"])) - len(_lines(text))) * _LINE_EM * size
            if a.get("yanchor") == "bottom" and float(a.get("y", 0)) >= 0.99:
                extra = max(extra, grew)
        out.append(a)
    if out:
        layout["annotations"] = out
    return extra


def _static_layout(fig, width_px=None):
    """The figure as a dict, made for paper: no mode bar (nor its margin), no slider or button
    menus, no animation frames, white background (a printout has no dark theme), and every
    title and panel title fitted to the image's width (``width_px``, default
    :data:`IMAGE_WIDTH_PX`): the screen's titles are laid out for a window twice as wide, and a
    static image cuts what runs past its edge. Applying it twice changes nothing more."""
    import plotly.graph_objects as go
    width_px = width_px or IMAGE_WIDTH_PX
    d = fig.to_plotly_json() if isinstance(fig, go.Figure) else dict(fig)
    layout = dict(d.get("layout") or {})
    for key in ("updatemenus", "sliders"):
        layout.pop(key, None)
    layout["paper_bgcolor"] = "white"
    margin = dict(layout.get("margin") or {})
    margin["r"] = min(int(margin.get("r", STATIC_MARGIN_R_PX)), STATIC_MARGIN_R_PX)
    plot_px = width_px - float(margin.get("l", 80)) - margin["r"]
    title_px = _fit_title(layout, width_px)
    extra = _fit_annotations(layout, width_px, plot_px)
    if extra:                  # the panel titles of the top row grow upwards under the title
        top = float(margin.get("t", 24))
        margin["t"] = int(max(top, round(title_px + extra + _LINE_EM * 11 + 4)))
    layout["margin"] = margin
    return {"data": d.get("data") or [], "layout": layout}


async def _render_all(figs, fmt, progress):
    import kaleido
    out = []
    async with kaleido.Kaleido(n=1, timeout=FIGURE_TIMEOUT_S, mathjax=False) as k:
        for i, f in enumerate(figs):
            opts = {"format": fmt, "width": IMAGE_WIDTH_PX, "height": f.height_px}
            out.append(await k.calc_fig(_static_layout(f.figure), opts=opts))
            if progress is not None:
                progress(i + 1, len(figs), f.title)
    return out


def render_figures(figures, fmt="svg", progress=None):
    """The figures as static images, rendered by Plotly's exporter in one headless browser.

    Parameters
    ----------
    figures : sequence of ReportFigure
        At most :data:`MAX_FIGURES`.
    fmt : {"svg", "png"}
        Image format.
    progress : callable, optional
        ``progress(done, total, title)`` after each figure.

    Returns
    -------
    list of bytes
        One image per figure, in order.

    Raises
    ------
    ReportError
        No Chrome/Chromium on the server, or the exporter failed (its message quoted).
    """
    figures = _check_figures(figures)
    if fmt not in ("svg", "png"):
        raise ReportError(f"image format must be 'svg' or 'png', got {fmt!r}")
    if not figures:
        return []
    path = chrome_path()
    if path is None:
        raise ReportError("the report's plots need Chrome or Chromium on the server (Debian: "
                          "apt-get install chromium; or set BROWSER_PATH); the browser's own "
                          "Print works without it")
    old = os.environ.get("BROWSER_PATH")
    os.environ["BROWSER_PATH"] = path
    try:
        return asyncio.run(_render_all(figures, fmt, progress))
    except ReportError:
        raise
    except Exception as exc:   # noqa: BLE001 - the exporter's own errors, named for the user
        raise ReportError(f"the plots could not be rendered as images "
                          f"({type(exc).__name__}: {str(exc)[:200]})") from None
    finally:
        if old is None:
            os.environ.pop("BROWSER_PATH", None)
        else:
            os.environ["BROWSER_PATH"] = old


# ------------------------------------------------------------------------------------------
# the HTML
# ------------------------------------------------------------------------------------------
_E = html.escape
_ZONE_SHORT = {"ls_bump": "LSB", "hs_bump": "HSB", "ls_rebound": "LSR", "hs_rebound": "HSR"}

_CSS = """
@page { size: A4 portrait; margin: 12mm; }
* { box-sizing: border-box; }
body { font-family: "Helvetica Neue", Arial, sans-serif; font-size: 10pt; color: #111;
       background: #fff; margin: 0 auto; max-width: 186mm; }
h1 { font-size: 16pt; margin: 0 0 2mm; }
h2 { font-size: 12pt; margin: 5mm 0 2mm; border-bottom: 1px solid #999; }
table { border-collapse: collapse; width: 100%; font-size: 8.5pt; }
th, td { border: 1px solid #aaa; padding: 1px 4px; text-align: right; }
th { background: #eee; }
td.l, th.l { text-align: left; }
tr.slot-first td { border-top: 2px solid #444; }
.meta td { border: none; text-align: left; padding: 0 6px 0 0; }
.meta td:first-child { color: #555; width: 28mm; }
figure { margin: 0 0 5mm; page-break-inside: avoid; break-inside: avoid; }
figure img { width: 100%; height: auto; display: block; }
figcaption { font-size: 8.5pt; color: #333; margin-top: 1mm; }
figure h3 { font-size: 10.5pt; margin: 0 0 1mm; }
.metrics { display: flex; flex-wrap: wrap; gap: 1mm 6mm; }
.metrics div { white-space: nowrap; }
.metrics span { color: #555; }
.notes { white-space: pre-wrap; }
.left-out { color: #555; font-size: 9pt; }
.front { color: #1f5fa8; } .rear { color: #c45a00; }
"""


def _fmt(x, decimals):
    return "" if pd.isna(x) else f"{float(x):.{decimals}f}"


def setup_table_html(setup, units="si"):
    """The tidy setup table (:func:`dampviz.tidy_setup_table`) as one compact HTML table: a row
    per slot and corner; clicks, coefficient at the damper and ζ per zone."""
    if not isinstance(setup, pd.DataFrame) or tuple(setup.columns) != dv.TIDY_COLUMNS:
        raise ReportError(f"the report's setup must be a tidy setup table with the columns "
                          f"{list(dv.TIDY_COLUMNS)}")
    unit = str(setup["unit"].iloc[0]) if len(setup) else dv.units.label("damping", units)
    cd = 0 if units == "si" else 1
    zones = list(dv.ADJUSTERS)
    head = ['<th class="l">setup</th><th class="l">corner</th>']
    head += [f"<th>{_ZONE_SHORT[a]}<br>clicks</th>" for a in zones]
    head += [f"<th>{_ZONE_SHORT[a]}<br>at damper [{_E(unit)}]</th>" for a in zones]
    head += [f"<th>{_ZONE_SHORT[a]}<br>ζ</th>" for a in zones]
    rows = []
    for slot in pd.unique(setup["slot"]):
        sub = setup[setup["slot"] == slot]
        for i, corner in enumerate(pd.unique(sub["corner"])):
            c = sub[sub["corner"] == corner].set_index("adjuster")
            axle = str(c["axle"].iloc[0])
            name = "current" if slot == "current" else f"baseline {slot}"
            cells = [f'<td class="l">{_E(name) if i == 0 else ""}</td>',
                     f'<td class="l {_E(axle)}">{_E(str(corner))}</td>']
            cells += [f"<td>{'' if pd.isna(c.loc[a, 'clicks']) else int(c.loc[a, 'clicks'])}"
                      f"</td>" for a in zones]
            cells += [f"<td>{_fmt(c.loc[a, 'c_at_damper'], cd)}</td>" for a in zones]
            cells += [f"<td>{_fmt(c.loc[a, 'zeta'], 2)}</td>" for a in zones]
            cls = ' class="slot-first"' if i == 0 else ""
            rows.append(f"<tr{cls}>{''.join(cells)}</tr>")
    return (f'<table class="setup"><thead><tr>{"".join(head)}</tr></thead>'
            f'<tbody>{"".join(rows)}</tbody></table>')


def _img(data, fmt, alt):
    mime = "image/svg+xml" if fmt == "svg" else "image/png"
    b64 = base64.b64encode(data).decode("ascii")
    return f'<img src="data:{mime};base64,{b64}" alt="{_E(alt)}">'


def report_html(content, images, fmt="svg"):
    """The report page from its content and the figures' images (one per figure, in order).

    Parameters
    ----------
    content : ReportContent
    images : sequence of bytes
        :func:`render_figures`' output for ``content.figures``.
    fmt : {"svg", "png"}
        The images' format.

    Returns
    -------
    str
        A complete HTML document, UTF-8, with no script and no outside reference.
    """
    if not isinstance(content, ReportContent):
        raise ReportError(f"content must be a ReportContent, got {type(content).__name__}")
    figures = _check_figures(content.figures)
    images = list(images)
    if len(images) != len(figures):
        raise ReportError(f"{len(figures)} figures but {len(images)} images")
    when = content.created_utc.astimezone(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    meta = [("date", when), ("vehicle", content.vehicle)]
    meta += [(f"dampers {axle}" if axle in ("front", "rear") else axle, text)
             for axle, text in content.dampers]
    meta += [("road", content.road),
             ("units", "SI (N, mm/s, N·s/m)" if content.units == "si"
              else "imperial (lbf, in/s, lbf·s/in)")]
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
             '<meta http-equiv="Content-Security-Policy" content="default-src \'none\'; '
             'img-src data:; style-src \'unsafe-inline\'">',
             f"<title>{_E(content.title)} · {_E(when)}</title>",
             f"<style>{_CSS}</style></head><body>",
             f"<h1>{_E(content.title)}</h1>",
             '<table class="meta">' + "".join(
                 f"<tr><td>{_E(k)}</td><td>{_E(str(v))}</td></tr>" for k, v in meta) + "</table>"]
    if content.notes.strip():
        parts.append(f'<h2>Notes</h2><div class="notes">{_E(content.notes)}</div>')
    parts.append("<h2>Setup and baselines</h2>")
    parts.append(setup_table_html(content.setup, content.units))
    if content.metrics:
        parts.append("<h2>Summary</h2><div class=\"metrics\">" + "".join(
            f"<div><span>{_E(k)}</span> {_E(str(v))}</div>" for k, v in content.metrics)
            + "</div>")
    if figures:
        parts.append("<h2>Views</h2>")
    for f, data in zip(figures, images):
        cap = f"<figcaption>{_E(f.caption)}</figcaption>" if f.caption else ""
        head = f.title if f.heading is None else f.heading
        head = f"<h3>{_E(head)}</h3>" if head else ""
        parts.append(f'<figure data-view="{_E(f.key)}">{head}'
                     f"{_img(data, fmt, f.title)}{cap}</figure>")
    if content.left_out:
        parts.append('<h2>Not in this report</h2><ul class="left-out">' + "".join(
            f"<li>{_E(x)}</li>" for x in content.left_out) + "</ul>")
    parts.append(f'<p class="left-out">Made with dampviz {_E(dv.__version__)}.</p>')
    parts.append("</body></html>")
    return "\n".join(parts)


def build_report(content, progress=None, fmt="svg"):
    """The self-contained HTML report of ``content``: its figures rendered
    (:func:`render_figures`) and the page assembled (:func:`report_html`).

    Parameters
    ----------
    content : ReportContent
    progress : callable, optional
        ``progress(done, total, title)`` after each figure.
    fmt : {"svg", "png"}

    Returns
    -------
    str
        The HTML document.
    """
    if not isinstance(content, ReportContent):
        raise ReportError(f"content must be a ReportContent, got {type(content).__name__}")
    images = render_figures(content.figures, fmt=fmt, progress=progress)
    return report_html(content, images, fmt=fmt)
