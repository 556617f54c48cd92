"""Browser tests of issue 26 item 1: baselines are the engineer's. "Set nearest clicks" (and
every other Apply of a proposed setup) opens one confirmation step with the proposed setup's
histogram verdict and the choice of the slot that keeps the old setup; a pinned A stays unless
the engineer asks; pin, unpin and clear are undone like slider moves. Headless Chromium."""

from pathlib import Path

import pytest
from dash.testing.wait import until

from test_baseline_helpers import confirm_proposal, pins_text
from test_browser_baselines import _click_slot, _pin
from test_browser_optimise import _idle, _readouts, _sliders, _text
from test_dashboard_browser import (SLOW, no_console_errors, start, text_of,  # noqa: F401
                                    warm_numba_kernels)
from test_browser_session import _move

pytestmark = pytest.mark.browser
ROOT_SHOTS = Path("/tmp/day2_shots")
ROOT_SHOTS.mkdir(exist_ok=True)


def _nearest(duo, tab="#tab-criterion", button="#button-r-nearest-clicks"):
    duo.find_element(tab).click()
    until(lambda: _idle(duo.driver), timeout=SLOW)
    duo.find_element(button).click()
    until(lambda: duo.find_element("#proposal-panel").is_displayed(), timeout=SLOW)
    duo.wait_for_contains_text("#proposal-verdict", "FL:", timeout=SLOW)


def test_apply_keeps_a_pinned_baseline_unless_asked(dash_duo):
    start(dash_duo)
    _pin(dash_duo, "A", 1)
    a_label = pins_text(dash_duo)
    before = _sliders(dash_duo)
    _nearest(dash_duo)
    # the dialog: what is proposed, the verdict of the proposed setup, the slots as they are
    text = _text(dash_duo, "proposal-text")
    assert "Apply nearest clicks to the R optimum?" in text and "A: baseline pinned" in text
    verdict = _text(dash_duo, "proposal-verdict")
    assert "FL:" in verdict and "FR:" in verdict and "RL: NO RULE" in verdict, verdict
    assert _sliders(dash_duo) == before                  # nothing applied yet
    confirm_proposal(dash_duo)                            # slot "none" (the default)
    until(lambda: _sliders(dash_duo) != before, timeout=SLOW)
    after = _sliders(dash_duo)
    until(lambda: _readouts(dash_duo) == after, timeout=SLOW)
    assert pins_text(dash_duo) == a_label                  # A kept, nothing else pinned
    assert "B (" not in pins_text(dash_duo)
    # asked: the old setup goes to B, A still stays
    _move(dash_duo, "front", "ls_bump")
    moved = _sliders(dash_duo)
    _nearest(dash_duo, "#tab-rig", "#button-rig-nearest-clicks")
    confirm_proposal(dash_duo, "B")
    until(lambda: "B (dotted): kept" in pins_text(dash_duo), timeout=SLOW)
    label = pins_text(dash_duo)
    assert label.splitlines()[0] == a_label.splitlines()[0], label
    assert f"({'front ' + moved['front']}, rear {moved['rear']})" in label, label
    # Cancel applies nothing
    _nearest(dash_duo)
    now = _sliders(dash_duo)
    dash_duo.find_element("#button-proposal-cancel").click()
    until(lambda: not dash_duo.find_element("#proposal-panel").is_displayed(), timeout=10)
    until(lambda: _idle(dash_duo.driver), timeout=SLOW)
    assert _sliders(dash_duo) == now
    assert not _text(dash_duo, "alert-error")
    no_console_errors(dash_duo)


def test_pin_unpin_clear_are_undone(dash_duo):
    start(dash_duo)
    before = _sliders(dash_duo)
    _pin(dash_duo, "A", 1)
    a_label = pins_text(dash_duo)
    _move(dash_duo, "front", "ls_bump")
    _pin(dash_duo, "B", 2)
    _click_slot(dash_duo, "button-unpin-slot", "A")              # unpin A
    until(lambda: "A (" not in pins_text(dash_duo), timeout=10)
    dash_duo.find_element("#button-undo").click()                # A is back
    until(lambda: pins_text(dash_duo).count("baseline pinned") == 2, timeout=10)
    assert pins_text(dash_duo).splitlines()[0] == a_label.splitlines()[0]
    dash_duo.find_element("#button-clear-baseline").click()      # clear all
    until(lambda: text_of(dash_duo, "#baseline-label") == "no baseline pinned", timeout=10)
    dash_duo.find_element("#button-undo").click()
    until(lambda: pins_text(dash_duo).count("baseline pinned") == 2, timeout=10)
    dash_duo.find_element("#button-redo").click()                # redo the clear
    until(lambda: text_of(dash_duo, "#baseline-label") == "no baseline pinned", timeout=10)
    # on back through the history: the clear, B's pin, the slider move, A's pin
    dash_duo.find_element("#button-undo").click()
    until(lambda: pins_text(dash_duo).count("baseline pinned") == 2, timeout=10)
    dash_duo.find_element("#button-undo").click()
    until(lambda: pins_text(dash_duo).count("baseline pinned") == 1, timeout=10)
    dash_duo.find_element("#button-undo").click()
    until(lambda: _sliders(dash_duo) == before, timeout=SLOW)
    assert pins_text(dash_duo) == a_label
    dash_duo.find_element("#button-undo").click()
    until(lambda: text_of(dash_duo, "#baseline-label") == "no baseline pinned", timeout=10)
    assert not _text(dash_duo, "alert-error")
    no_console_errors(dash_duo)


def test_a_session_file_goes_through_the_confirmation_step(dash_duo):
    """Pinned A, open a session file: nothing changes until "Apply"; Cancel changes nothing;
    Apply with "none" keeps A and sets the file's setup; Apply with B keeps the old setup in B."""
    from test_browser_session import _download
    from test_dashboard_browser import upload
    start(dash_duo)
    saved_move = _move(dash_duo, "rear", "ls_bump")
    dash_duo.find_element("#button-save-session").click()    # the file: this setup, no pins
    path = _download(dash_duo, "dampviz_session_*.json")
    _move(dash_duo, "rear", "ls_bump")
    _pin(dash_duo, "A", 1)
    a_label = pins_text(dash_duo)
    before = _sliders(dash_duo)
    upload(dash_duo, "upload-session", path)
    until(lambda: dash_duo.find_element("#proposal-panel").is_displayed(), timeout=SLOW)
    dash_duo.wait_for_contains_text("#proposal-verdict", "FL:", timeout=SLOW)
    text = _text(dash_duo, "proposal-text")
    assert f"Apply session file {path.name}?" in text, text
    assert "A: baseline pinned" in text and "The file has no baselines" in text, text
    dash_duo.driver.save_screenshot(str(ROOT_SHOTS / "session_confirm.png"))
    assert _sliders(dash_duo) == before                      # nothing applied yet
    # Cancel: nothing changes
    dash_duo.find_element("#button-proposal-cancel").click()
    until(lambda: not dash_duo.find_element("#proposal-panel").is_displayed(), timeout=10)
    until(lambda: _idle(dash_duo.driver), timeout=SLOW)
    assert _sliders(dash_duo) == before and pins_text(dash_duo) == a_label
    # Apply with "none": the file's setup, A unchanged
    upload(dash_duo, "upload-session", path)
    confirm_proposal(dash_duo)
    until(lambda: _sliders(dash_duo) != before, timeout=SLOW)
    assert _sliders(dash_duo)["rear"] != before["rear"]
    dash_duo.wait_for_contains_text("#session-note", "Restored session file", timeout=SLOW)
    assert pins_text(dash_duo) == a_label
    until(lambda: _readouts(dash_duo) == _sliders(dash_duo), timeout=SLOW)
    # Apply with B: the setup on screen goes to B, A still stays
    _move(dash_duo, "front", "ls_bump")
    moved = _sliders(dash_duo)
    upload(dash_duo, "upload-session", path)
    confirm_proposal(dash_duo, "B")
    until(lambda: "B (dotted): kept" in pins_text(dash_duo), timeout=SLOW)
    label = pins_text(dash_duo)
    assert label.splitlines()[0] == a_label.splitlines()[0], label
    assert f"before session file {path.name}" in label, label
    assert f"({'front ' + moved['front']}, rear {moved['rear']})" in label, label
    until(lambda: _sliders(dash_duo) != moved, timeout=SLOW)
    assert saved_move is not None
    assert not _text(dash_duo, "alert-error")
    no_console_errors(dash_duo)
