"""Benchmark of the full-car model and the seven-post rig. Prints median wall times; asserts nothing.

Run: python benchmarks/bench_rig.py
Targets (issue: seven-post rig): linear CPL for 100 damping values <= 20 ms; one time-domain heave
sweep, 30 s at 1 kHz with four non-linear dampers, <= 100 ms after warm-up; first call (compile)
reported separately, < 5 s with numba's on-disk cache. Also (lap issue): a 70 s lap at 500 Hz on
the full car <= 150 ms.
"""
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from timing import median_ms  # noqa: E402

FIRST_CALL = r"""
import time, sys
t0 = time.perf_counter()
import numpy as np
import dampviz as dv
t1 = time.perf_counter()
car = dv.Vehicle.v8_supercar()
dv.seven_post_cpl(car, 3000.0, 2300.0)
t2 = time.perf_counter()
d = dv.Damper(9674.0, 4000.0, 12000.0, 5000.0, 0.1, 0.05)
dv.seven_post_cpl(car, setup=dv.Setup.direct(car, front=d, rear=d), method="time", duration_s=1.0)
t3 = time.perf_counter()
print(f"{t1 - t0:.3f} {t2 - t1:.3f} {t3 - t2:.3f}")
"""


def first_call(cache_dir):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir), PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, "-c", FIRST_CALL], env=env, capture_output=True,
                         text=True, check=True, cwd=str(ROOT))
    return [float(x) for x in out.stdout.split()]


def main():
    with tempfile.TemporaryDirectory() as tmp:
        cold = first_call(tmp)       # empty cache: everything compiles
        warm = first_call(tmp)       # same cache directory: loaded from disk
    print(f"first call, cold cache (compile): import {cold[0]:.2f} s, linear CPL {cold[1]:.2f} s, "
          f"time-domain CPL {cold[2]:.2f} s, total {sum(cold):.2f} s")
    print(f"first call, on-disk cache:        import {warm[0]:.2f} s, linear CPL {warm[1]:.2f} s, "
          f"time-domain CPL {warm[2]:.2f} s, total {sum(warm):.2f} s")

    import dampviz as dv
    car = dv.Vehicle.v8_supercar()
    c100 = np.linspace(1000.0, 8000.0, 100)
    front = dv.Damper(9674.0, 4000.0, 12000.0, 5000.0, 0.100, 0.050)
    rear = dv.Damper(2600.0, 1500.0, 3200.0, 1800.0, 0.050, 0.100)
    setup = dv.Setup.direct(car, front=front, rear=rear)
    dampers = setup.dampers_at_damper

    # a 70 s lap at 500 Hz: road under each wheel plus load-transfer inputs
    dt = 1.0 / 500.0
    n = int(70.0 / dt) + 1
    t = np.arange(n) * dt
    rng = np.random.default_rng(0)
    road = np.cumsum(rng.normal(0.0, 2e-4, n))
    road -= np.convolve(road, np.ones(501) / 501, mode="same")
    posts = np.column_stack([road, 0.7 * road + 0.3 * np.roll(road, 11), np.roll(road, 70),
                             np.roll(0.7 * road + 0.3 * np.roll(road, 11), 70)])
    a_lat = 1.4 * np.sin(2 * np.pi * t / 14.0)
    loads = {"roll_nm": 1260 * 9.81 * a_lat * 0.3, "pitch_nm": np.zeros(n),
             "heave_n": np.zeros(n),
             "tyre_n": np.column_stack([-a_lat, a_lat, -a_lat, a_lat]) * 600.0}
    from dampviz.fullcar import _run
    dp = dv.damper_params_at_wheel(car, dampers)

    rows = [
        ("linear CPL, heave, 100 damping values (401 f)",
         lambda: dv.seven_post_cpl(car, c100, 2300.0)),
        ("linear CPL, roll, 100 damping values",
         lambda: dv.seven_post_cpl(car, c100, 2300.0, mode="roll")),
        ("linear CPL, one setting",
         lambda: dv.seven_post_cpl(car, 3000.0, 2300.0)),
        ("time-domain heave sweep 30 s @ 1 kHz, 4 non-linear",
         lambda: dv.seven_post_cpl(car, setup=setup, method="time", keep_history=False)),
        ("  same, keeping the history DataFrame",
         lambda: dv.seven_post_cpl(car, setup=setup, method="time")),
        ("simulate_full_car 70 s @ 500 Hz + loads (DataFrame)",
         lambda: dv.simulate_full_car(car, dampers, posts, dt, loads=loads)),
        ("  kernel only (no DataFrame)",
         lambda: _run(car, dp, posts, dt, loads)),
        ("section 5.2 iteration, 376-value grid x 4 sweeps",
         lambda: dv.cpl_iteration(car)),
    ]
    for name, fn in rows:
        print(f"{name:55s} median {median_ms(fn):8.2f} ms")


if __name__ == "__main__":
    main()
