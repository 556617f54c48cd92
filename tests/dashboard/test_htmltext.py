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
