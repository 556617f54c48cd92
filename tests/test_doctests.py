"""The docstring examples (``>>>``) of the core's main public functions run as tests: each shows
what the function gives for a real input, so a changed result fails here."""

from __future__ import annotations

import doctest
import importlib

import pytest

#: the core modules whose public functions carry examples (the dashboard has none)
MODULES = ("dampviz.conversions", "dampviz.units", "dampviz.frf", "dampviz.damper",
           "dampviz.criterion", "dampviz.rig", "dampviz.presets", "dampviz.spectrum",
           "dampviz.travel", "dampviz.cornermap")


@pytest.mark.parametrize("name", MODULES)
def test_the_examples_give_what_they_show(name):
    res = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert res.attempted > 0, f"{name} has no examples"
    assert res.failed == 0


def test_at_least_ten_public_functions_show_an_example():
    finder = doctest.DocTestFinder()
    named = {t.name for name in MODULES for t in finder.find(importlib.import_module(name))
             if t.examples and not t.name.rsplit(".", 1)[-1].startswith("_")}
    assert len(named) >= 10, sorted(named)
