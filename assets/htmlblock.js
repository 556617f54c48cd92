/* dampviz's HtmlBlock component (dampviz/dashboard/htmltext.py): a div whose content is the
 * HTML text in its `children`, set as the div's inner HTML. The server builds that text from
 * html.* components with every text and attribute escaped (htmltext.to_html); the outputs that
 * change on every slider move (the summary strip, the verdicts, the corner and setup tables,
 * the band line, the rig's table) use it, so one prop changes and no component is mounted or
 * parsed per node. */
(function () {
    "use strict";
    var R = window.React;
    function HtmlBlock(props) {
        var html = typeof props.children === "string" ? props.children : "";
        return R.createElement("div", {id: props.id, className: props.className,
                                       style: props.style,
                                       dangerouslySetInnerHTML: {__html: html}});
    }
    /* A static part of the layout (htmltext.collapse): the element itself, its attributes
     * from `attrs` and its content from `html`; one Dash component where there were several */
    function Static(props) {
        var attrs = Object.assign({}, props.attrs || {}, {
            id: props.id, className: props.className, style: props.style,
            dangerouslySetInnerHTML: {__html: props.html || ""}});
        return R.createElement(props.tag || "div", attrs);
    }
    window.dampviz = window.dampviz || {};
    window.dampviz.HtmlBlock = HtmlBlock;
    window.dampviz.Static = Static;
})();
