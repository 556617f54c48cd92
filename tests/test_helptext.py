"""The help content (dampviz.dashboard.helptext): every view has its explanation, the glossary has
the words the issue names, and every thesis reference points at a section, equation, table or
figure the thesis has."""

import re
import sys

import pytest

from dampviz.dashboard import helptext as H

# the thesis' sections (table of contents), and the numbering of its equations, tables and
# figures: chapter -> highest number
SECTIONS = {"1.1", "1.2", "1.3", "1.3.1", "1.3.2", "1.3.3", "1.3.4", "1.4", "2.1", "2.2", "2.3",
            "3.1", "3.2", "4.1", "4.2", "4.3", "5.1", "5.2", "6.1", "6.2", "6.2.1", "6.2.2",
            "6.2.3", "6.3", "7.1", "7.2", "8.1", "8.2"}
TABLES = {3: 1, 4: 2, 5: 1, 6: 9, 7: 2}
FIGURES = {1: 6, 2: 6, 3: 6, 4: 5, 5: 6, 6: 16, 7: 2}
EQUATIONS = {1: 7, 2: 55, 4: 7, 6: 7}     # the equation numbers the help cites, at most these


def refs(text):
    """(kind, label) of every thesis reference in ``text``."""
    out = []
    for m in re.finditer(r"sections? (\d+(?:\.\d+)+)", text):
        out.append(("section", m.group(1)))
    for m in re.finditer(r"(Tables?|Figures?) (\d+)-(\d+)(?: (?:to|and) (\d+)-(\d+))?", text):
        kind = m.group(1).rstrip("s").lower()
        out.append((kind, (int(m.group(2)), int(m.group(3)))))
        if m.group(4):
            out.append((kind, (int(m.group(4)), int(m.group(5)))))
    for m in re.finditer(r"eqs?\. (\d+)\.(\d+)(?:-(\d+)\.(\d+))?", text):
        out.append(("eq", (int(m.group(1)), int(m.group(2)))))
        if m.group(3):
            out.append(("eq", (int(m.group(3)), int(m.group(4)))))
    for m in re.finditer(r"chapters? (\d)(?:-(\d))?", text):
        out.append(("chapter", int(m.group(1))))
    return out


def all_texts():
    for v in H.VIEW_HELP.values():
        yield f"view {v.key}", " ".join((v.thesis, v.summary) + v.reading)
    for g in H.GLOSSARY:
        yield f"glossary {g.key}", g.thesis + " " + g.text


def test_every_thesis_reference_exists():
    n = 0
    for where, text in all_texts():
        for kind, label in refs(text):
            n += 1
            if kind == "section":
                assert label in SECTIONS, (where, label)
            elif kind == "table":
                assert 1 <= label[1] <= TABLES.get(label[0], 0), (where, label)
            elif kind == "figure":
                assert 1 <= label[1] <= FIGURES.get(label[0], 0), (where, label)
            elif kind == "eq":
                assert 1 <= label[1] <= EQUATIONS.get(label[0], 0), (where, label)
            else:
                assert 1 <= label <= 8, (where, label)
    assert n > 40          # the help does cite the thesis


def test_glossary_has_the_words_the_views_use():
    keys = {g.key for g in H.GLOSSARY}
    assert {"r", "cpl", "v_zone", "rule_20", "eq_linear", "clicks", "psd"} <= keys
    assert len(keys) == len(H.GLOSSARY)
    terms = " | ".join(g.term for g in H.GLOSSARY)
    for word in ("R (evaluation criterion)", "CPL", "v_zone", "20 % rule",
                 "equivalent linear source", "clicks from closed"):
        assert word in terms
    for g in H.GLOSSARY:
        assert len(g.text) > 150, g.key      # a definition, not a label
    assert H.glossary_entry("cpl").term.startswith("CPL")
    with pytest.raises(KeyError, match="no glossary entry 'x'"):
        H.glossary_entry("x")


def test_every_view_has_help():
    for key in ("frf", "criterion", "rig", "curves", "histograms", "spectrum", "laptime",
                "optimise", "sheet", "zeta"):
        v = H.view_help(key)
        assert v.key == key and v.title and v.thesis and len(v.summary) > 60
        assert 2 <= len(v.reading) <= 4 and all(len(r) > 30 for r in v.reading)
        assert v.terms and set(v.terms) <= {g.key for g in H.GLOSSARY}
    with pytest.raises(KeyError, match="known:"):
        H.view_help("nope")


def test_facts_that_must_stay_right():
    z = H.glossary_entry("zeta").text
    for band in ("0.5-1.2 (LS bump)", "0.3-0.4 (HS bump)", "0.3-0.7 (LS rebound)",
                 "0.3-0.4 (HS"):
        assert band in z
    assert "click 0 is the hardest" in H.glossary_entry("clicks").text
    assert "15 mm/s" in H.glossary_entry("v_zone").text and "not the damper's" \
        in H.glossary_entry("v_zone").text
    assert "no rule has been published for the rear" in H.glossary_entry("rule_20").text.lower()


def test_help_has_no_dash_import_and_no_issue_numbers():
    import importlib
    sys.modules.pop("dampviz.dashboard.helptext", None)
    mod = importlib.import_module("dampviz.dashboard.helptext")
    src = open(mod.__file__, encoding="utf-8").read()
    assert "import dash" not in src and "from dash" not in src
    assert not re.search(r"issue \d", src, re.I)
