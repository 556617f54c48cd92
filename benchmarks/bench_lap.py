"""Benchmark of the simulated lap: a ~70 s lap on the full car at 500 Hz (and 1 kHz).

Usage::

    python benchmarks/bench_lap.py [--repeat 15]

Prints medians [ms] after warm-up. Target (issue 5): a 70 s lap at >= 500 Hz on the full car in
<= 150 ms, so the dashboard can re-simulate on every slider move. The point-mass lap, the ISO 8608
road and the loads are cached per vehicle/track/seed/rate (solved once), so a damper change
re-runs only the full-car integration and the log assembly; the first (cold) call is timed too.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import dampviz as dv  # noqa: E402
from dampviz import lap as lapmod  # noqa: E402
from dampviz.fullcar import simulate_full_car  # noqa: E402


def _median_ms(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times), min(times)


def main(argv=None):
    ap = argparse.ArgumentParser(description="simulated-lap benchmark")
    ap.add_argument("--repeat", type=int, default=15)
    args = ap.parse_args(argv)

    car = dv.Vehicle.v8_supercar()
    front = dv.DamperModel.from_csv(ROOT / "data" / "dampers" / "example_front.csv")
    rear = dv.DamperModel.from_csv(ROOT / "data" / "dampers" / "example_rear.csv")
    setup = dv.Setup.from_clicks(car, front, rear)
    harder = setup.with_clicks("front", "ls_bump", setup.corner("FL").clicks["ls_bump"] - 1)
    track = dv.default_track()

    t0 = time.perf_counter()
    log = dv.simulate_lap(setup, track)          # compiles / loads numba cache, fills caches
    cold_ms = (time.perf_counter() - t0) * 1e3
    print(f"track {track.name}: lap {log.lap_time_s:.2f} s, {log.n_samples} samples at 500 Hz")
    print(f"cold first call (numba cache load + point-mass lap + road + loads + full car): "
          f"{cold_ms:.0f} ms")

    # the uncached parts, timed on their own (cache cleared each time)
    def point_mass():
        lapmod._point_mass_lap_cached.cache_clear()
        dv.point_mass_lap(car, track)

    def road():
        lapmod._road_cached.cache_clear()
        dv.track_road_profile(track, seed=0)

    def inputs():
        lapmod._lap_inputs_cached.cache_clear()
        dv.lap_inputs(car, track)

    for name, fn in (("point-mass QSS lap (once per vehicle/track)", point_mass),
                     ("ISO 8608 road synthesis, FFT (once per track/seed)", road),
                     ("posts + load transfer on the time grid (once per rate)", inputs)):
        med, best = _median_ms(fn, args.repeat)
        print(f"{name}: median {med:.1f} ms (min {best:.1f})")
    dv.simulate_lap(setup, track)   # refill caches

    inp = dv.lap_inputs(car, track)
    med, best = _median_ms(lambda: simulate_full_car(car, setup, inp.posts_m, inp.dt_s,
                                                     loads=inp.loads), args.repeat)
    print(f"simulate_full_car alone, 500 Hz: median {med:.1f} ms (min {best:.1f})")

    toggle = [setup, harder]
    state = {"i": 0}

    def slider_move():
        state["i"] ^= 1
        dv.simulate_lap(toggle[state["i"]], track)

    med500, best500 = _median_ms(slider_move, args.repeat)
    print(f"simulate_lap after warm-up (a click change), 500 Hz: median {med500:.1f} ms "
          f"(min {best500:.1f}) - target <= 150 ms: {'PASS' if med500 <= 150 else 'FAIL'}")

    dv.simulate_lap(setup, track, sample_rate_hz=1000.0)
    med1k, best1k = _median_ms(lambda: dv.simulate_lap(setup, track, sample_rate_hz=1000.0),
                               args.repeat)
    print(f"simulate_lap after warm-up, 1 kHz: median {med1k:.1f} ms (min {best1k:.1f})")

    med_h, best_h = _median_ms(lambda: dv.damper_histogram(log), args.repeat)
    print(f"damper_histogram of the lap (all 4 corners): median {med_h:.1f} ms "
          f"(min {best_h:.1f})")


if __name__ == "__main__":
    main()
