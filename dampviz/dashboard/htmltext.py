"""Static HTML text of ``dash.html`` components, for outputs that change on every slider move.

A callback that returns components as ``children`` makes the Dash renderer mount every one of
them anew, and each new component costs the page a store update (several ms apiece on a page of
this size): the summary strip alone is ~30 components, the histogram view ~100. The views that
repaint on every move therefore build their components as usual (pure builders, testable on
their own) and send them as one string of HTML into a :func:`block` (an :class:`HtmlBlock`, drawn
by ``assets/htmlblock.js``): one prop, no component mounted per move, and nothing parsed but the
HTML itself (a ``dcc.Markdown`` with raw HTML allowed, used before, parsed the string as Markdown
and built a React element per node: ~9 ms per move on the histogram tab).

Only static markup converts: ``html.*`` components with text, numbers, class, style, title,
role, ``aria-*``/``data-*`` and table spans. Every text and attribute is escaped.
"""

from __future__ import annotations

import html as _html
import re

from dash.development.base_component import Component

_VOID = frozenset(("br", "hr", "img", "wbr"))
_ATTR = {"className": "class", "htmlFor": "for", "colSpan": "colspan", "rowSpan": "rowspan",
         "title": "title", "role": "role", "id": "id", "lang": "lang", "scope": "scope"}
_IGNORED = frozenset(("n_clicks", "n_clicks_timestamp", "disable_n_clicks", "key"))
_CAMEL = re.compile(r"(?<!^)(?=[A-Z])")


def _style(style) -> str:
    return "; ".join(f"{_CAMEL.sub('-', k).lower()}: {v}" for k, v in style.items())


def _attrs(props) -> str:
    out = []
    for k, v in props.items():
        if k == "children" or v is None or v is False:
            continue
        if k == "style":
            name, v = "style", _style(v)
        elif k in _ATTR:
            name = _ATTR[k]
        elif k.startswith(("aria-", "data-")):
            name = k
        else:
            raise TypeError(f"htmltext: attribute {k!r} has no static HTML form")
        out.append(f' {name}="{_html.escape(str(v), quote=True)}"')
    return "".join(out)


def to_html(node) -> str:
    """HTML text of a component tree (html.* components, strings, numbers, lists, None).

    Newlines in text become spaces (as HTML lays them out anyway)."""
    if node is None:
        return ""
    if isinstance(node, (list, tuple)):
        return "".join(to_html(n) for n in node)
    if isinstance(node, str):
        return _html.escape(" ".join(node.split("\n")), quote=False)
    if isinstance(node, (int, float)):
        return _html.escape(str(node))
    ns = getattr(node, "_namespace", None)
    if ns != "dash_html_components":
        raise TypeError(f"htmltext: {type(node).__name__} is not a static html component")
    tag = node._type.lower()
    props = {k: v for k, v in node.to_plotly_json()["props"].items()
             if v is not None and k not in _IGNORED}
    if tag in _VOID:
        return f"<{tag}{_attrs(props)}>"
    return f"<{tag}{_attrs(props)}>{to_html(props.get('children'))}</{tag}>"


def page(node) -> str:
    """The ``children`` string of a :func:`block` showing ``node``. The wrapper has
    ``display: contents`` (assets/style.css): its children lay out as the block's own."""
    text = to_html(node)
    return f'<div class="html-block">{text}</div>' if text else ""


class HtmlBlock(Component):
    """A ``div`` whose content is the HTML text in ``children`` (a string from :func:`page`).

    Drawn by ``assets/htmlblock.js`` (``window.dampviz.HtmlBlock``), which sets the text as
    the div's inner HTML: the page parses it once, as the browser parses any HTML, with no
    component per node. Only the server writes ``children``, and only with :func:`page`,
    which escapes every text and attribute (:func:`to_html`)."""

    _children_props: list = []
    _base_nodes = ["children"]
    _namespace = "dampviz"
    _type = "HtmlBlock"

    def __init__(self, children=None, id=None, className=None, style=None, **kwargs):
        self._prop_names = ["children", "id", "className", "style"]
        self._valid_wildcard_attributes = []
        self.available_properties = list(self._prop_names)
        self.available_wildcard_properties = []
        args = {k: v for k, v in (("id", id), ("className", className), ("style", style))
                if v is not None}
        super().__init__(children=children, **args, **kwargs)


class Static(Component):
    """A static part of the layout as one component (:func:`collapse`): the element ``tag``
    with ``className``, ``style`` and the other attributes in ``attrs`` (React names:
    ``htmlFor``, ``aria-*``, ...), its content the HTML text ``html`` (:func:`to_html`,
    escaped). Drawn by ``assets/htmlblock.js`` (``window.dampviz.Static``)."""

    _children_props: list = []
    _base_nodes: list = []
    _namespace = "dampviz"
    _type = "Static"

    def __init__(self, tag="div", html="", className=None, style=None, attrs=None, **kwargs):
        self._prop_names = ["tag", "html", "className", "style", "attrs", "id"]
        self._valid_wildcard_attributes = []
        self.available_properties = list(self._prop_names)
        self.available_wildcard_properties = []
        args = {k: v for k, v in (("className", className), ("style", style), ("attrs", attrs))
                if v is not None}
        super().__init__(tag=tag, html=html, **args, **kwargs)


def _own(node):
    """(tag, attributes) of a static ``html.*`` component, or None: an id (a callback may name
    it), another library's component or an attribute with no static HTML form."""
    if getattr(node, "_namespace", None) != "dash_html_components" or \
            getattr(node, "id", None) is not None:
        return None
    props = {k: v for k, v in node.to_plotly_json()["props"].items()
             if v is not None and k not in _IGNORED and k != "children"}
    try:
        _attrs(props)
    except TypeError:
        return None
    return node._type.lower(), props


def _fold(node, top=False):
    """One pass, from the leaves up: the static parts below ``node`` become :class:`Static`
    (in place). Returns (its content as HTML, its tag and attributes) when ``node`` is static
    markup as a whole and not the ``top`` (its parent folds it), else None."""
    own = _own(node)
    kids = getattr(node, "children", None)
    many = isinstance(kids, (list, tuple))
    items = list(kids) if many else ([] if kids is None else [kids])
    folded, inner = [], []
    for c in items:
        f = _fold(c) if isinstance(c, Component) else None
        folded.append(f)
        if not isinstance(c, Component):
            inner.append(to_html(c))
        elif f is not None:
            tag, props = f[1]
            inner.append(f"<{tag}{_attrs(props)}>" if tag in _VOID else
                         f"<{tag}{_attrs(props)}>{f[0]}</{tag}>")
        else:
            own = None
    if own is not None and not top:
        return "".join(inner), own
    out = []
    for c, f in zip(items, folded):
        if f is not None and any(isinstance(k, Component) for k in _kids(c)):
            tag, props = f[1]
            props = dict(props)
            cls, style = props.pop("className", None), props.pop("style", None)
            c = Static(tag=tag, html=f[0], className=cls, style=style, attrs=props or None)
        out.append(c)
    if isinstance(node, Component) and kids is not None:
        node.children = out if many else out[0]
    return None


def _kids(node):
    kids = getattr(node, "children", None)
    return kids if isinstance(kids, (list, tuple)) else [kids]


def collapse(node):
    """``node`` with each static subtree of two or more ``html.*`` components (no id inside,
    static markup only: the labels, units and help text around the controls) replaced by one
    :class:`Static` drawing the same elements. The Dash renderer runs every mounted component's
    selectors on each of its store updates, a dozen of them per slider move: fewer components,
    a faster repaint. One pass over the tree (it runs on every page load). Changes ``node`` in
    place and returns it."""
    _fold(node, top=True)
    return node


class Relay(Component):
    """Hands ``pending`` on after the page has painted (``assets/relay.js``).

    The answer callback writes into ``pending``, which no callback reads, a slider move's
    session (``session``, ``move``: handed on to ``data``, which the browser's reactions read)
    and the text outputs of an answer that redraws a graph (``later``: written with
    ``dash_clientside.set_props``, :func:`~dampviz.dashboard.framework.after_paint`), so
    both follow the view's draw instead of delaying it."""

    _children_props: list = []
    _base_nodes: list = []
    _namespace = "dampviz"
    _type = "Relay"

    def __init__(self, id=None, pending=None, data=None, **kwargs):
        self._prop_names = ["id", "pending", "data"]
        self._valid_wildcard_attributes = []
        self.available_properties = list(self._prop_names)
        self.available_wildcard_properties = []
        super().__init__(id=id, pending=pending, data=data, **kwargs)


def block(cid, node=None, className=None, **kw):
    """The component an every-move HTML output goes into (its ``children`` is :func:`page`)."""
    return HtmlBlock(page(node) if node is not None else "", id=cid, className=className, **kw)
