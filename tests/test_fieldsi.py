"""Issue 26 item 2 without a browser: fields round to the unit's resolution and the SI value
behind a field changes only when it is edited (dashboard/fieldsi.py, panelunits.to_fields)."""

import numpy as np
import pytest

from dampviz.dashboard import fieldsi, ids, panelunits
from dampviz.dashboard.histchoices import hist_view
from dampviz.units import KMH_PER_MPH, MM_PER_IN, round_display


@pytest.mark.parametrize("value_mm_s", [0.3, 1.0, 4.0, 25.0, 290.0, 1234.5])
def test_the_browsers_rounding_is_the_cores(value_mm_s):
    got = fieldsi.shown_rounded(value_mm_s / MM_PER_IN, 0.01)
    assert got == pytest.approx(round_display(value_mm_s / 1e3, "velocity", "imperial"),
                                abs=1e-12)


def test_speed_rounds_to_one_mph():
    assert fieldsi.shown_rounded(150 / KMH_PER_MPH, 1.0) == 93.0
    assert fieldsi.resolutions((MM_PER_IN, KMH_PER_MPH)) == {"si": [0.1, 1.0],
                                                            "imperial": [0.01, 1.0]}


def test_a_field_stands_for_its_exact_value_until_edited():
    memo = {ids.INPUT_ROAD_SPEED: {"si": 150.0, "shown": 93.0, "units": "imperial"}}
    f = ids.INPUT_ROAD_SPEED
    assert fieldsi.field_si(f, 93.0, "imperial", memo, KMH_PER_MPH) == 150.0
    assert fieldsi.field_si(f, 94, "imperial", memo, KMH_PER_MPH) == pytest.approx(
        94 * KMH_PER_MPH, rel=1e-12)                                  # edited: exact
    assert fieldsi.field_si(f, 93.0, "si", memo, KMH_PER_MPH) == 93.0  # other units: as typed
    assert fieldsi.field_si(f, None, "imperial", memo, KMH_PER_MPH) is None
    assert fieldsi.field_si(f, 93.0, "imperial", None, KMH_PER_MPH) == pytest.approx(
        93 * KMH_PER_MPH)


def test_the_histogram_reads_the_exact_values_behind_rounded_fields():
    memo = {ids.HIST_ZONE_FRONT: {"si": 25.0, "shown": 0.98, "units": "imperial"},
            ids.INPUT_HIST_BIN_FRONT: {"si": 4.0, "shown": 0.16, "units": "imperial"},
            ids.INPUT_HIST_BIN_REAR: {"si": 4.0, "shown": 0.16, "units": "imperial"}}
    v = hist_view("lap", None, "all", "value", 0.98, 0.98, bin_front=0.16, bin_rear=0.16,
                  field_units="imperial", field_si=memo)
    exact = hist_view("lap", None, "all", "value", 25.0, 0.98 * MM_PER_IN, bin_front=4.0,
                      bin_rear=4.0, field_units="si")
    assert v["zone"] == exact["zone"] and v["bins"] == exact["bins"]
    # without the memo the rounded 0.16 in/s would be 4.064 mm/s: refused with a message
    with pytest.raises(ValueError, match="whole number of half bins"):
        hist_view("lap", None, "all", "value", 0.98, 0.98, bin_front=0.16, bin_rear=0.16,
                  field_units="imperial")


def test_the_left_columns_imperial_fields_are_rounded():
    fields = [ids.direct_input("front", "c_ls_bump"), ids.vehicle_input("k_wheel_front_n_m"),
              ids.vehicle_input("m_total_kg"), ids.vehicle_input("h_cog_m"),
              ids.direct_input("front", "v_knee_bump"), ids.vehicle_input("mr_front")]
    got = panelunits.to_fields(fields, [4000.0, 70.0, 1400.0, 450.0, 50.0, 0.95], "imperial")
    want = [round(4000 * 0.0254 / 4.4482216152605, 1), round(70e3 * 0.0254 / 4.4482216152605),
            round(1400 / 0.45359237), round(450 / 25.4, 2), round(50 / 25.4, 2), 0.95]
    assert np.allclose(got, want, rtol=0, atol=1e-12), (got, want)
    assert panelunits.to_fields(fields, [4000.0], "si") == [4000.0]
