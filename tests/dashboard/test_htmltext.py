"""The HTML-text outputs (dampviz/dashboard/htmltext.py): static components sent as one escaped
string of HTML into an HtmlBlock (assets/htmlblock.js), saying exactly what the components say."""

from __future__ import annotations

import html.parser
import json

import dash
import pytest
from dash import html as H

from dampviz.dashboard import htmltext

from clientside import ASSETS, need_node, run
from conftest import hist_summary


class _Text(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.text, self.tags = [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))

    def handle_data(self, data):
        self.text.append(data)


def _parsed(s):
    p = _Text()
    p.feed(s)
    return "".join(p.text), p.tags


def test_html_text_keeps_text_classes_and_styles_escaped():
    tree = [H.Div(className="sum-item front", children=[
        H.Span("R front", className="lab", title='say "hi"'),
        H.Span("<b>0.1109</b> & more", style={"fontSize": "10px", "borderTopColor": "#fff"})]),
        H.Br(), H.Table(H.Tbody(H.Tr([H.Td("FL", colSpan=2), H.Td(3.5)]))), None, "a\nb"]
    s = htmltext.page(tree)
    text, tags = _parsed(s)
    assert text == "R front<b>0.1109</b> & moreFL3.5a b"
    assert tags[0] == ("div", {"class": "html-block"})
    assert ("div", {"class": "sum-item front"}) in tags
    assert ("span", {"class": "lab", "title": 'say "hi"'}) in tags
    assert ("span", {"style": "font-size: 10px; border-top-color: #fff"}) in tags
    assert ("td", {"colspan": "2"}) in tags
    assert "<b>" not in s and "\n" not in s          # escaped, newlines as spaces


def test_html_text_refuses_interactive_components():
    with pytest.raises(TypeError, match="not a static html component"):
        htmltext.to_html(H.Div([dash.dcc.Input(id="x")]))
    with pytest.raises(TypeError, match="no static HTML form"):
        htmltext.to_html(H.Div(hidden=True))
    assert htmltext.page([]) == ""


def test_summary_strip_text_equals_its_components():
    """The strip sent as HTML says exactly what its components say."""
    from dampviz.dashboard import services, session as sess, summary
    s = sess.default_session()
    o = dict(sess.DEFAULT_OPTIONS)
    m = services.metrics(s, o)
    lap = hist_summary(s, o)
    kids = summary.summary_children(m, None, lap, None)

    def texts(x):
        if isinstance(x, (list, tuple)):
            return "".join(texts(y) for y in x)
        if isinstance(x, str):
            return x
        return texts(getattr(x, "children", None) or [])
    text, tags = _parsed(htmltext.page(kids))
    assert text == texts(kids)
    assert "R front" in text and "FL LS bump" in text and " %" in text
    assert sum(1 for t, a in tags if a.get("class", "").startswith("sum-item")) == len(kids)


def test_a_block_is_one_html_block_component_whose_children_is_the_page():
    node = H.Div([H.B("FL: "), "18.2 % < 20 %"], className="verdict")
    b = htmltext.block("x-id", node, className="verdict-row")
    j = b.to_plotly_json()
    assert (j["namespace"], j["type"]) == ("dampviz", "HtmlBlock")   # window.dampviz.HtmlBlock
    assert j["props"] == {"children": htmltext.page(node), "id": "x-id",
                          "className": "verdict-row"}
    assert j["props"]["children"] == ('<div class="html-block"><div class="verdict">'
                                      "<b>FL: </b>18.2 % &lt; 20 %</div></div>")
    assert htmltext.block("empty").children == ""


@need_node
def test_the_html_block_draws_its_children_text_as_the_divs_inner_html():
    page = htmltext.page(H.Span("a < b", className="val"))
    out = run(f"""
    window.React = {{createElement: function (tag, props) {{ return {{tag: tag, props: props}}; }}}};
    vm.runInThisContext(fs.readFileSync({json.dumps(str(ASSETS / "htmlblock.js"))}, 'utf8'));
    var H = window.dampviz.HtmlBlock;
    out([H({{id: "t", className: "c", style: {{color: "red"}}, children: {json.dumps(page)}}}),
         H({{id: "u", children: {{props: {{}}}}}}), H({{id: "v"}})]);
    """, files=())
    shown, odd, none = out
    assert shown == {"tag": "div", "props": {"id": "t", "className": "c",
                                             "style": {"color": "red"},
                                             "dangerouslySetInnerHTML": {"__html": page}}}
    # anything but a string (a component, nothing) shows as nothing, never as markup
    assert odd["props"]["dangerouslySetInnerHTML"] == {"__html": ""}
    assert none["props"]["dangerouslySetInnerHTML"] == {"__html": ""}


# ---- collapse: the layout's static parts as one component each -------------------------------


def _count(node):
    return 1 + sum(1 for _ in node._traverse_with_paths())


def test_collapse_makes_each_static_part_one_static_of_the_same_markup():
    from dash import dcc

    label = H.Div([H.Span("LS bump [clicks]"), H.Span("0 = hardest", className="hint")],
                  className="slider-label", title="clicks < 30")
    row = H.Div([label, dcc.Slider(id="s", min=0, max=3, value=1),
                 H.Div(id="readout", children=[H.B("1"), " click"])], className="row")
    page = H.Div([row, H.Label("v_zone", htmlFor="z", **{"aria-describedby": "h"}),
                  H.A("thesis", href="#t")])
    before = _count(page)
    htmltext.collapse(page)
    st = row.children[0]
    assert isinstance(st, htmltext.Static)
    j = st.to_plotly_json()
    assert (j["namespace"], j["type"]) == ("dampviz", "Static")      # window.dampviz.Static
    assert j["props"] == {"tag": "div", "className": "slider-label",
                          "html": '<span>LS bump [clicks]</span>'
                                  '<span class="hint">0 = hardest</span>',
                          "attrs": {"title": "clicks < 30"}}
    # the same markup as the components drew: the element, its attributes, its content
    assert htmltext.to_html(label) == \
        '<div class="slider-label" title="clicks &lt; 30">' + j["props"]["html"] + "</div>"
    # what a callback may name stays: the slider, the readout (an id) and what it holds
    assert row.children[1].id == "s" and row.children[2].id == "readout"
    assert row.children[2].children[0]._type == "B"
    # one component alone is left as it is (nothing to save); so is markup with no static
    # HTML form here (a link's href)
    assert page.children[1]._type == "Label" and page.children[2]._type == "A"
    assert _count(page) == before - 2


def test_the_served_page_has_fewer_components_and_keeps_every_id(monkeypatch):
    from dampviz import dashboard

    def ids_of(node):
        return sorted(json.dumps(c.id, sort_keys=True) for _p, c in node._traverse_with_paths()
                      if getattr(c, "id", None) is not None)
    page = dashboard.build_layout()
    monkeypatch.setattr(htmltext, "collapse", lambda node: node)
    raw = dashboard.build_layout()
    statics = [c for _p, c in page._traverse_with_paths() if isinstance(c, htmltext.Static)]
    assert len(statics) >= 20                      # the slider labels, the help boxes, ...
    assert all(c.html for c in statics)
    assert ids_of(raw) == ids_of(page)
    assert _count(page) < 0.8 * _count(raw)


@need_node
def test_a_static_draws_its_element_with_the_html_inside():
    out = run(f"""
    window.React = {{createElement: function (tag, props) {{ return {{tag: tag, props: props}}; }}}};
    vm.runInThisContext(fs.readFileSync({json.dumps(str(ASSETS / "htmlblock.js"))}, 'utf8'));
    var S = window.dampviz.Static;
    out([S({{tag: "label", className: "c", style: {{color: "red"}}, html: "<b>x</b>",
             attrs: {{htmlFor: "z", title: "t"}}}}), S({{}})]);
    """, files=())
    shown, bare = out
    assert shown == {"tag": "label", "props": {"htmlFor": "z", "title": "t", "className": "c",
                                               "style": {"color": "red"},
                                               "dangerouslySetInnerHTML": {"__html": "<b>x</b>"}}}
    assert bare["tag"] == "div" and bare["props"]["dangerouslySetInnerHTML"] == {"__html": ""}
