"""Benchmark of the dampers' hot paths. Prints median wall times; asserts nothing.

Run: python benchmarks/bench_dampers.py
Measures Damper.force on 1e6 velocities, the numba scalar kernel over the same velocities,
equivalent_linear (Gaussian, 1e5 samples, self-consistent on an ISO road), loading a click map
and a dyno sheet, Setup.from_clicks, Setup.to_csv / from_csv and to_dict / from_dict.
"""
import json
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import dampviz as dv  # noqa: E402
from timing import median_ms  # noqa: E402
from dampviz.clicks import DAMPER_DIR  # noqa: E402
from dampviz.damper import force_from_params  # noqa: E402


@numba.njit(cache=True)
def _kernel_loop(v, p0, p1, p2, p3, p4, p5):
    out = np.empty_like(v)
    for i in range(v.size):
        out[i] = force_from_params(v[i], p0, p1, p2, p3, p4, p5)
    return out


def main():
    car = dv.Vehicle.v8_supercar()
    front = dv.DamperModel.from_csv(DAMPER_DIR / "example_front.csv")
    rear = dv.DamperModel.from_csv(DAMPER_DIR / "example_rear.csv")
    d = front.damper()
    v = np.random.default_rng(0).normal(0.0, 0.08, 1_000_000)
    samples = v[:100_000]
    road = dv.road_psd("iso8608", road_class="B", speed_m_s=40.0)
    setup = dv.Setup.from_clicks(car, front, rear, front={"ls_bump": 8}, rear={})
    tmp = Path(tempfile.mkdtemp(prefix="bench-dampers-"))
    sheet = tmp / "sheet.csv"
    setup.to_csv(sheet)
    as_dict = setup.to_dict()
    rows = [
        ("Damper.force, 1e6 velocities (numpy)", lambda: d.force(v)),
        ("force_from_params in a numba loop, 1e6", lambda: _kernel_loop(v, *d.params())),
        ("equivalent_linear gaussian (scalar)", lambda: d.equivalent_linear(v_rms_m_s=0.05)),
        ("equivalent_linear samples (1e5)", lambda: d.equivalent_linear(samples_m_s=samples)),
        ("equivalent_linear self-consistent (ISO B, 40 m/s)",
         lambda: d.equivalent_linear(car=car, road=road, axle="front")),
        ("DamperModel.from_csv (coefficient form)",
         lambda: dv.DamperModel.from_csv(DAMPER_DIR / "example_front.csv")),
        ("DamperModel.from_csv (dyno form, fit)",
         lambda: dv.DamperModel.from_csv(DAMPER_DIR / "example_dyno_front.csv")),
        ("Setup.from_clicks", lambda: dv.Setup.from_clicks(car, front, rear, front={"ls_bump": 8})),
        ("Setup.with_clicks", lambda: setup.with_clicks("front", "hs_bump", 10)),
        ("Setup.to_csv (file)", lambda: setup.to_csv(sheet)),
        ("Setup.from_csv (file, models from data/dampers)", lambda: dv.Setup.from_csv(sheet)),
        ("Setup.to_dict + json.dumps", lambda: json.dumps(setup.to_dict())),
        ("Setup.from_dict (embedded models)", lambda: dv.Setup.from_dict(as_dict)),
    ]
    print(f"{'benchmark':52s} {'median':>10s}")
    for name, fn in rows:
        print(f"{name:52s} {median_ms(fn):8.3f} ms")


if __name__ == "__main__":
    main()
