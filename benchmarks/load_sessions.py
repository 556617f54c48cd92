"""Load check (issue 11): concurrent browser sessions moving a slider against gunicorn.

Usage::

    python benchmarks/load_sessions.py [--sessions 8] [--moves 100] [--workers 4]
                                       [--time-limit 600]

Starts ``gunicorn app:server -w N`` on 127.0.0.1 (a free port, a private upload cache), then runs
``--sessions`` sessions in threads, each with its own HTTP connection and its own page state
read from ``/_dash-layout``, as ``benchmarks/bench_callbacks.py``'s client does. A slider move
is what the browser sends with the FRF tab open: the FRF view's callback with its gate holding
the new session, answered with the summary strip and the slider readouts.

Every session has its own signature (a rear LS rebound click no other session uses) and moves
the front LS bump through values of its own; every answer's slider readouts are checked against
the readouts of that session's own setup (computed here, by the core), so an answer computed for
another session's setup is counted as an isolation failure. Reported: errors (HTTP status other
than 200/204, an error message, a timeout), isolation failures, p50/p95 per request and per move,
and the workers' resident memory (RSS) before and after. Bounded in count (sessions x moves) and
in time (``--time-limit``: sessions stop moving when it is reached).
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import psutil
import requests

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_callbacks import Client  # noqa: E402

from dampviz.dashboard import session as sess  # noqa: E402
from dampviz.dashboard import summary  # noqa: E402


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _rss_mb(master):
    procs = [master] + master.children(recursive=True)
    out = []
    for p in procs:
        try:
            out.append(p.memory_info().rss / 2 ** 20)
        except psutil.Error:
            pass
    return out


def _pct(values, q):
    v = sorted(values)
    return v[min(len(v) - 1, int(round(q * (len(v) - 1))))] if v else float("nan")


class Session(threading.Thread):
    """One browser session: its own connection, page state and setup signature."""

    def __init__(self, url, index, moves, deadline, lock, stats):
        super().__init__(daemon=True)
        self.url, self.index, self.moves, self.deadline = url, index, moves, deadline
        self.lock, self.stats = lock, stats

    def _check_readouts(self, answer, s):
        setup = sess.setup_of(s)
        bad = n = 0
        for sid, props in (answer.get("response") or {}).items():
            if not sid.startswith("{") or "children" not in props:
                continue
            cid = json.loads(sid)
            if "adjuster" not in cid:
                continue
            want = summary.readouts(setup, [cid])[0]
            bad += props["children"] != want
            n += 1
        return bad, n

    def run(self):
        c = Client(self.url)
        c.http.headers["Connection"] = "keep-alive"
        s = c.props["store-setup"]["data"]
        sig = 2 + self.index % 17                  # this session's rear LS rebound click (0..20)
        for corner in ("RL", "RR"):
            s["clicks"]["corners"][corner]["clicks"]["ls_rebound"] = sig
        req, mov, errors, iso, done, checked = [], [], 0, 0, 0, 0
        for i in range(self.moves):
            if time.monotonic() > self.deadline:
                break
            value = (self.index * 7 + i) % 29             # front LS bump 0..28
            # what the slider writes in the browser: the session, copied into every gate with
            # what the strip reads (Client.move); then the FRF view's one request
            c.move(value)
            s = c.props["store-setup"]["data"]
            t_move = 0.0
            cb = c.callback("graph-frf.figure")
            out = cb["output"]
            parts = out[2:-2].split("...") if out.startswith("..") else [out]
            outputs = [c._expand({"id": p.rsplit(".", 1)[0], "property": p.rsplit(".", 1)[1]},
                                 False) for p in parts]
            body = {"output": out, "outputs": outputs if out.startswith("..") else outputs[0],
                    "inputs": [c._expand(x) for x in cb["inputs"]],
                    "state": [c._expand(x) for x in cb["state"]],
                    "changedPropIds": ["gate-frf.data"]}
            t0 = time.perf_counter()
            try:
                r = c.http.post(self.url + "/_dash-update-component", json=body, timeout=30)
            except requests.RequestException:
                errors += 1
                continue
            dt = time.perf_counter() - t0
            req.append(dt)
            t_move += dt
            if r.status_code not in (200, 204):
                errors += 1
                continue
            if r.status_code == 200:
                ans = r.json()
                if (ans.get("sideUpdate") or {}).get("alert-error", {}).get("children"):
                    errors += 1
                b, n = self._check_readouts(ans, s)
                iso, checked = iso + b + (n == 0), checked + n   # none: a failure too
            mov.append(t_move)
            done += 1
        with self.lock:
            self.stats["req"] += req
            self.stats["move"] += mov
            self.stats["errors"] += errors
            self.stats["isolation"] += iso
            self.stats["moves"] += done
            self.stats["checked"] = self.stats.get("checked", 0) + checked


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sessions", type=int, default=8)
    ap.add_argument("--moves", type=int, default=100)
    ap.add_argument("--workers", type=int, default=4)
    ap.add_argument("--time-limit", type=float, default=600.0, help="[s] stop moving after this")
    args = ap.parse_args(argv)
    if not (1 <= args.sessions <= 64 and 1 <= args.moves <= 1000 and 1 <= args.workers <= 16):
        ap.error("sessions 1..64, moves 1..1000, workers 1..16")
    port = _free_port()
    env = dict(os.environ, DAMPVIZ_CACHE_DIR=tempfile.mkdtemp(prefix="dampviz-load-cache-"))
    gunicorn = Path(sys.executable).with_name("gunicorn")
    proc = subprocess.Popen([str(gunicorn), "app:server", "-w", str(args.workers), "-b",
                             f"127.0.0.1:{port}", "--timeout", "30", "--log-level", "warning"],
                            cwd=ROOT, env=env, stdout=subprocess.DEVNULL,
                            stderr=open(Path(env["DAMPVIZ_CACHE_DIR"]) / "gunicorn.log", "w"))
    url = f"http://127.0.0.1:{port}"
    try:
        t_start = time.monotonic()
        while True:
            try:
                requests.get(url + "/", timeout=2).raise_for_status()
                break
            except requests.RequestException:
                if proc.poll() is not None or time.monotonic() - t_start > 300:
                    raise SystemExit("gunicorn did not start") from None
                time.sleep(0.5)
        master = psutil.Process(proc.pid)
        # each worker warms on its first requests: one pass of a few moves first
        Session(url, 99, 4, time.monotonic() + 120, threading.Lock(),
                {"req": [], "move": [], "errors": 0, "isolation": 0, "moves": 0}).run()
        rss_before = _rss_mb(master)
        pids_before = sorted(p.pid for p in master.children())
        stats = {"req": [], "move": [], "errors": 0, "isolation": 0, "moves": 0}
        lock = threading.Lock()
        deadline = time.monotonic() + args.time_limit
        t0 = time.monotonic()
        threads = [Session(url, i, args.moves, deadline, lock, stats)
                   for i in range(args.sessions)]
        for t in threads:
            t.start()
        samples = []                                # (s since start, total worker RSS [MB])
        while any(t.is_alive() for t in threads) and time.monotonic() - t0 < args.time_limit + 60:
            samples.append((time.monotonic() - t0, sum(_rss_mb(master)[1:])))
            for t in threads:
                t.join(timeout=max(1.0, args.time_limit / 12) / len(threads))
        wall = time.monotonic() - t0
        rss_after = _rss_mb(master)
        pids_after = sorted(p.pid for p in master.children())
        ms = 1000.0
        print(f"load: {args.sessions} sessions x {args.moves} slider moves, gunicorn -w "
              f"{args.workers} on 127.0.0.1 ({os.cpu_count()} cores), {wall:.1f} s wall")
        print(f"moves done {stats['moves']} of {args.sessions * args.moves}; requests "
              f"{len(stats['req'])}; errors {stats['errors']}; isolation failures "
              f"{stats['isolation']} ({stats.get('checked', 0)} slider readouts checked against "
              f"each session's own setup); workers restarted (killed) "
              f"{len(set(pids_before) - set(pids_after))}")
        print(f"per request: p50 {statistics.median(stats['req']) * ms:.0f} ms, p95 "
              f"{_pct(stats['req'], 0.95) * ms:.0f} ms")
        print(f"per move (1 request): p50 {statistics.median(stats['move']) * ms:.0f}"
              f" ms, p95 {_pct(stats['move'], 0.95) * ms:.0f} ms")
        print("RSS [MB] master + workers, before: " + ", ".join(f"{x:.0f}" for x in rss_before))
        print("RSS [MB] master + workers, after:  " + ", ".join(f"{x:.0f}" for x in rss_after))
        print("workers' total RSS [MB] during the run: " + ", ".join(
            f"{t:.0f} s {m:.0f}" for t, m in samples[::max(1, len(samples) // 12)]))
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()


if __name__ == "__main__":
    main()
