"""Benchmark of the travel spectrum, the travel histogram with bump-stop contact and the lap table:
prints medians, asserts nothing.

Run: python benchmarks/bench_carcheck.py [--repeat N]
Two logs: the shipped simulated lap (68 s at 500 Hz) and a 20 min, 1 kHz, 4-channel log of
random-road-like damper motion with 17 laps of 66 s (beacon-style, with out and in laps).
``--dashboard`` also times what the server does for the spectrum tab and for the histogram
tab's travel and lap parts (their memos emptied before each run: a first answer; then warm),
on the simulated lap and on a 12 min, 1 kHz log uploaded as B.5 (the longest of this kind
under the 50 MB upload cap).
"""
import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import dampviz as dv  # noqa: E402
from timing import median_ms  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def long_log(minutes=20.0, rate_hz=1000.0):
    n = int(minutes * 60 * rate_hz)
    t = np.arange(n) / rate_hz
    rng = np.random.default_rng(0)
    pos = {}
    for c in dv.CORNERS:
        v = np.convolve(rng.standard_normal(n), np.ones(25) / 25, mode="same") * 0.08
        pos[c] = np.cumsum(v) / rate_hz
        pos[c] -= np.convolve(pos[c], np.ones(2001) / 2001, mode="same")   # no drift
    n_laps = int((t[-1] - 60.0) // 66.0)                 # 17 on 20 min
    edges = np.concatenate([[0.0], 30.0 + 66.0 * np.arange(n_laps + 1), [t[-1]]])
    laps = pd.DataFrame({"name": ["Out lap"] + [f"Lap {k}" for k in range(1, n_laps + 1)]
                         + ["In lap"], "t_start_s": edges[:-1], "t_end_s": edges[1:],
                         "complete": [False] + [True] * n_laps + [False]})
    return dv.DamperLog(t, pos, laps=laps, source=f"{minutes:g} min at {rate_hz:g} Hz")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--dashboard", action="store_true")
    args = ap.parse_args()
    shipped = dv.read_log(ROOT / "data" / "logs" / "simulated_lap_motec.csv")
    big = long_log()
    car = dv.Vehicle().replace(bump_stop_gap_damper_front_m=0.02, bump_stop_gap_damper_rear_m=0.03)
    f = np.linspace(0.0, 30.0, 601)
    road = dv.road_psd("iso8608", road_class="A", speed_m_s=150 / 3.6)
    print("median wall time [ms] (shared machine: for direction only)")
    for label, log, rep in (("shipped 68 s, 500 Hz", shipped, args.repeat),
                            ("20 min, 1 kHz", big, max(1, args.repeat // 2))):
        print(f"{label} ({log.n_samples} samples):")
        print(f"  travel_spectrum (4 s windows)      {median_ms(lambda: dv.travel_spectrum(log), rep):8.1f}")
        print(f"  travel_histogram + contact         "
              f"{median_ms(lambda: dv.travel_histogram(log, car=car), rep):8.1f}")
        if log.laps is not None and len(log.laps) > 1 or label.startswith("shipped"):
            print(f"  lap_table ({len(log.laps)} laps)                "
                  f"{median_ms(lambda: dv.lap_table(log), rep):8.1f}")
    print(f"predicted_travel_spectrum, half car, 601 f   "
          f"{median_ms(lambda: dv.predicted_travel_spectrum(car, 3840.0, 2400.0, road, f), 20):8.2f}")
    if args.dashboard:
        dashboard(long_log(minutes=12.0), args.repeat)


def dashboard(big, repeat):
    """Server time of the spectrum view and the histogram tab's travel and lap parts."""
    import tempfile

    from dampviz.dashboard import cache, carcheck, create_app, ids
    from dampviz.dashboard import session as sess
    from dampviz.dashboard.framework import Gate
    from dampviz.dashboard import histchoices
    from dampviz.dashboard.views import histlaps, histtravel, spectrum

    create_app(warm=False)
    s, o = sess.default_session(), dict(sess.DEFAULT_OPTIONS)
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "big.txt"
        dv.write_log_b5(big, path, precision=4)
        key = cache.put_bytes("upload", path.read_bytes(), "big.txt")
        print(f"(the {big.duration_s / 60:.0f} min log as B.5: "
              f"{path.stat().st_size / 2 ** 20:.1f} MB)")
    memos = (carcheck._SPECTRUM, carcheck._PREDICTION, carcheck._TRAVEL, carcheck._LAPS)

    def cold(fn):
        def run():
            for m in memos:
                m.clear()
            fn()
        return run

    def hist_gate(source):
        vals = {i.component_id: None for i in histchoices.view_inputs()}
        vals.update({ids.HIST_SOURCE: source, ids.STORE_LOG_KEY: key, ids.HIST_PICK: "all",
                     ids.HIST_ZONE: "roll", ids.RADIO_VELOCITY_METHOD: "forward",
                     ids.STORE_LOG_NAME: "big.txt"})
        g = Gate.of(s, o, view=[vals[i.component_id] for i in histchoices.view_inputs()])
        return g, histchoices.hist_view(*g.view(len(histchoices.view_inputs())))

    spectrum.update_spectrum(Gate.of(s, o, view=[None, None, None]), "lap", "travel",
                             ["half", "quarter"], 4.0)               # the lap simulated once
    print("dashboard, server time [ms] (cold = its memos emptied; warm = memoised):")
    for source in ("lap", "log"):
        sg = Gate.of(s, o, view=[key, "big.txt", None])
        hg, view = hist_gate(source)
        rep = repeat if source == "lap" else max(1, repeat // 2)
        parts = (("spectrum view", lambda: spectrum.update_spectrum(
                     sg, source, "travel", ["half", "quarter"], 4.0)),
                 ("travel part", lambda: histtravel.update(hg, view, "logged", 1.0)),
                 ("laps part", lambda: histlaps.update(hg, view, None)))
        for name, fn in parts:
            print(f"  {source:4s} {name:14s} cold {median_ms(cold(fn), rep):8.1f}   "
                  f"warm {median_ms(fn, rep):8.1f}")


if __name__ == "__main__":
    main()
