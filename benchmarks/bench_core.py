"""Benchmark of the foundation's hot paths. Prints median wall times; asserts nothing.

Run: python benchmarks/bench_core.py
Targets (issue: foundation): one R sweep, both tyres, 351 damping values x 2401 frequencies
<= 40 ms; the whole Table 4-2 iteration <= 0.3 s.
"""
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import dampviz as dv  # noqa: E402
from timing import median_ms  # noqa: E402


def main():
    car = dv.Vehicle.v8_supercar()
    road = dv.road_psd("thesis-script")
    c = np.arange(1000.0, 8001.0, 20.0)          # 351 values
    f = np.arange(0, 2401) * 0.01                 # 2401 frequencies
    t0 = time.perf_counter()
    dv.evaluation_criterion(car, 4000.0, 3000.0)
    print(f"first call (load/compile kernel): {1e3 * (time.perf_counter() - t0):8.1f} ms")
    rows = [
        ("R sweep thesis, 351 x 2401, both tyres", lambda: dv.evaluation_criterion(car, c, c, road=road, g=9.18)),
        ("R sweep spectral, 351 x 2401, both tyres", lambda: dv.evaluation_criterion(car, c, c, road=road, method="spectral")),
        ("Table 4-2 iteration (thesis)", lambda: dv.optimise_linear_damping(car, road=road, g=9.18)),
        ("R map 71 x 71 x 2401 (thesis)", lambda: dv.criterion_map(car, road=road, g=9.18)),
        ("half_car_frf numpy, 351 x 2401, 4 DOF", lambda: dv.half_car_frf(car, c, c, f)),
        ("half_car_frf numpy, 2 setups x 2401", lambda: dv.half_car_frf(car, [4250.0, 3000.0], [3000.0, 2300.0], f)),
        ("quarter_car_frf, 351 x 2401", lambda: dv.quarter_car_frf(car, c, f)),
        ("half_car_modes", lambda: dv.half_car_modes(car, 4250.0, 3000.0)),
    ]
    for name, fn in rows:
        print(f"{name:45s} median {median_ms(fn):8.2f} ms")


if __name__ == "__main__":
    main()
