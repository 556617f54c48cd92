"""Benchmark of the click optimiser (issue 13). Prints medians; asserts nothing.

Run: python benchmarks/bench_optimise.py [--repeat 3]

Target: dv.optimise_clicks from the default setup (the example models' defaults: Table 6-9 front,
Table 6-5 rear), all 8 adjusters per axle free, the default ClickObjective (the dashboard's ISO
8608 road, the 20 % rule on the mean of three road seeds): <= 10 s on an idle machine, with
progress. Prints the candidates, the laps, the wall and CPU time and the objective before and
after, and per step of the search (start, restore feasibility, compass, pick best, lap summary)
its candidates, lap sets, laps, rig runs and time; also the same from Table 6-5's front
(infeasible start).
The numba kernels and the lap's cached inputs are warmed first (their cold cost is printed). A
third run holds the 20 % rule without the skewness check, from which the default setup starts
feasible.
"""
import argparse
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import dampviz as dv  # noqa: E402


def run(setup, label, repeat, objective=None):
    times, cpus, res = [], [], None
    for _ in range(repeat):
        calls = []
        dv.laptime.clear_lap_memo()                  # cold laps, as a new setup would be
        t0 = time.perf_counter()
        c0 = time.process_time()
        res = dv.optimise_clicks(setup, objective, progress=lambda n, best, info: calls.append(
            time.perf_counter() - t0))
        times.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    b = res.setup.corner
    print(f"{label}: median {statistics.median(times):.2f} s wall, {statistics.median(cpus):.2f} "
          f"s CPU of this process (both threads; on an idle 2-core machine the wall time is "
          f"about CPU / 1.6) over {repeat} run(s); {res.candidates} candidates, "
          f"{res.evaluations} simulated on {len(res.objective_used.seeds)} road seeds "
          f"({res.lap_runs} laps), {len(calls)} progress calls (first after {calls[0]:.2f} s)")
    print(f"  objective {res.start_objective:.4f} -> {res.objective:.4f} "
          f"(parts {', '.join(f'{k} {v:.4f}' for k, v in res.objective_parts.items())}); "
          f"feasible start {bool(res.start.feasible)}, best {res.feasible}")
    print(f"  front {b('FL').clicks}, rear {b('RL').clicks}; at a stop: {res.at_stop or 'none'}")
    print(f"  {res.message}")
    for name, ph in res.phases.items():
        extra = f", {ph['grip_laps']} converged grip laps" if "grip_laps" in ph else ""
        print(f"  step {name!r}: {ph['candidates']} candidates, {ph['lap_sets']} lap sets, "
              f"{ph['laps']} laps, {ph['rig_runs']} rig runs{extra}; {ph['wall_s']:.2f} s wall, "
              f"{ph['cpu_s']:.2f} s CPU")


def main(argv=None):
    ap = argparse.ArgumentParser(description="click optimiser benchmark")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    car = dv.Vehicle.v8_supercar()
    front = dv.DamperModel.from_csv(ROOT / "data" / "dampers" / "example_front.csv")
    rear = dv.DamperModel.from_csv(ROOT / "data" / "dampers" / "example_rear.csv")
    setup = dv.Setup.from_clicks(car, front, rear)
    t0 = time.perf_counter()
    dv.simulate_lap(setup)
    dv.seven_post_cpl(car, setup=setup, method="time", keep_history=False)
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores (the wall times "
          f"below hold only on an idle machine; the CPU seconds, laps and rig runs less so)")
    print(f"warm-up (numba cache, point-mass lap, road, loads): "
          f"{time.perf_counter() - t0:.2f} s")
    one = {}
    def live_lap():
        dv.laptime.clear_lap_memo()
        dv.simulate_lap(setup, mode="live")

    for name, fn in (("live lap (the verdicts' lap, cold)", live_lap),
                     ("rig (time domain, 30 s at 1 ms)",
                      lambda: dv.seven_post_cpl(car, setup=setup, method="time",
                                                keep_history=False))):
        ts = []
        for _ in range(5):
            t1 = time.perf_counter()
            fn()
            ts.append(time.perf_counter() - t1)
        one[name] = statistics.median(ts)
        print(f"one {name}: median {1e3 * one[name]:.0f} ms")
    run(setup, "default setup, 8 adjusters per axle", args.repeat)
    # the 20 % rule proper (LS shares and their difference), without the bell-shape check
    rule_20 = dv.ClickObjective(front_targets=dv.HistogramTargets(max_abs_skewness=100.0))
    run(setup, "default setup, 8 adjusters per axle, 20 % rule without the skewness check",
        args.repeat, rule_20)
    start_6_5 = setup.with_corner_clicks("front", {"ls_bump": 1, "hs_bump": 22,
                                                   "ls_rebound": 11, "hs_rebound": 25})
    run(start_6_5, "Table 6-5 front (fails the 20 % rule)", 1)


if __name__ == "__main__":
    main()
