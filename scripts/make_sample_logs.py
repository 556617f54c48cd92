"""Regenerate the SIMULATED sample logs in data/logs/ from dampviz's own simulated lap.

Usage::

    python scripts/make_sample_logs.py [--out data/logs] [--rate 500] [--seed 0]

The car is the thesis' default V8 Supercar (data/vehicles/v8_supercar.json), the dampers are the
example click maps in data/dampers/ on their default clicks (front = Table 6-9, the final setup
of the thesis' damper histogram analysis; rear = Table 6-5), the track is the synthetic circuit
data/tracks/synthetic_raceway.json. Writes:

* ``simulated_lap_b5.txt`` - the Appendix B.5 simulator layout (dampviz.logs.write_log_b5);
* ``simulated_lap_motec.csv`` - a MoTeC i2 CSV export (dampviz.logs.write_log_motec_csv).

Both are labelled as simulated in their headers. The script prints what it wrote and the
plausibility figures of the lap (lap time, peak a_lat, damper RMS velocities, front LS shares).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import dampviz as dv  # noqa: E402
from dampviz.logs import write_log_b5, write_log_motec_csv  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "data" / "logs"), help="output folder")
    ap.add_argument("--rate", type=float, default=500.0, help="sample rate [Hz]")
    ap.add_argument("--seed", type=int, default=0, help="road seed")
    args = ap.parse_args(argv)

    car = dv.Vehicle.from_json(ROOT / "data" / "vehicles" / "v8_supercar.json")
    front = dv.DamperModel.from_csv(ROOT / "data" / "dampers" / "example_front.csv")
    rear = dv.DamperModel.from_csv(ROOT / "data" / "dampers" / "example_rear.csv")
    setup = dv.Setup.from_clicks(car, front, rear)
    track = dv.Track.from_file(ROOT / "data" / "tracks" / "synthetic_raceway.json")
    log = dv.simulate_lap(setup, track, sample_rate_hz=args.rate, seed=args.seed)

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    b5 = out / "simulated_lap_b5.txt"
    motec = out / "simulated_lap_motec.csv"
    write_log_b5(log, b5, precision=4)
    write_log_motec_csv(log, motec, venue=f"{track.name} (SYNTHETIC)",
                        vehicle=car.name, driver="dampviz simulated lap",
                        comment="SIMULATED lap (dampviz.simulate_lap), not measured data; "
                                f"seed {args.seed}", precision=4)

    h = dv.damper_histogram(log)
    print(f"wrote {b5} ({b5.stat().st_size / 1e6:.1f} MB) and {motec} "
          f"({motec.stat().st_size / 1e6:.1f} MB)")
    print(f"lap time {log.lap_time_s:.2f} s, peak a_lat {log.meta['peak_a_lat_g']:.2f} g, "
          f"{log.n_samples} samples at {args.rate:g} Hz")
    for c in ("FL", "FR", "RL", "RR"):
        v = np.diff(log.position_m[c].to_numpy()) / np.diff(log.time_s)
        print(f"{c}: damper RMS velocity {1e3 * np.sqrt(np.mean(v ** 2)):.1f} mm/s, "
              f"LS bump {h[c].ls_bump_pct:.1f} %, LS rebound {h[c].ls_rebound_pct:.1f} %, "
              f"skewness {h[c].skewness:+.2f}")
    for w in log.warnings:
        print("warning:", w)


if __name__ == "__main__":
    main()
