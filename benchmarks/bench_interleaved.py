"""Key press → repaint, the bare Dash app and one or two dashboards, moved in turn.

``bench_browser.py`` measures one app after the other; on a shared machine their speed drifts
between the runs (the same commit measured 1.1-1.6 × the bare app from one repeat to the next).
This script keeps the bare app and every dashboard open at once, each in its own headless
Chromium, and moves their sliders in turn (bare, A, B, bare, A, B, ...): every app sees the same
moments of the machine, and the ratios compare like with like.

For each round it prints, per app, the median key → repaint [ms] (the first animation frame
after the last DOM change inside the view's graph, bench_browser's measure) and its ratio to the
bare app's median of the same round, then the medians over the rounds.

Usage::

    python benchmarks/bench_interleaved.py [--tab tab-hist] [--moves 10] [--rounds 4]
                                           [--root REPO] [--against OTHER_REPO]
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_browser as bb  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
GRAPHS = {tab: graph for tab, _label, graph in bb.TABS}


class _Page:
    """One app served and open in its own browser, its tab chosen, its graph watched."""

    def __init__(self, label, kind, root, tab):
        import bare_app

        self.label = label
        self.port = bb._free_port()
        self.proc = bb._start_server(kind, root, self.port)
        self.driver = bb._driver()
        url = f"http://127.0.0.1:{self.port}/"
        if kind == "bare":
            bb._page_load(self.driver, url, graph=bare_app.GRAPH_ID, ready="")
            graph, slider, tab = bare_app.GRAPH_ID, bare_app.SLIDER_ID, None
        else:
            bb._page_load(self.driver, url)
            graph, slider = GRAPHS.get(tab), bb.SLIDER_ID
        if tab is not None:
            self.driver.find_element("id", tab).click()
            bb._settle(self.driver)
        if graph is None:
            self.driver.execute_script("window.__watch(null);")
        elif not self.driver.execute_script("return window.__watch(arguments[0]);", graph):
            raise RuntimeError(f"{graph} is not on the page")
        bb._settle(self.driver)
        self.thumb = self.driver.execute_script(
            "var e = document.getElementById(arguments[0]);"
            "return e ? e.querySelector('[role=\"slider\"]') : null;", slider)
        self.k = 0
        for _ in range(2):                  # both setups of the alternating moves: seen once
            self.move()

    def move(self):
        """One arrow key (right, left, ...): key press → repaint [ms]."""
        from selenium.webdriver.common.keys import Keys

        before = self.driver.execute_script(bb.STATE_JS)["n"]
        self.thumb.send_keys(Keys.ARROW_RIGHT if self.k % 2 == 0 else Keys.ARROW_LEFT)
        self.k += 1
        s = bb._settle(self.driver, since_n=before + 1)
        return s["paint"] - s["kd"]

    def close(self):
        self.driver.quit()
        bb._stop(self.proc)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tab", default="tab-hist")
    ap.add_argument("--moves", type=int, default=10, help="moves per app and round")
    ap.add_argument("--rounds", type=int, default=4)
    ap.add_argument("--root", default=str(ROOT))
    ap.add_argument("--against", default="", help="a second repository, moved in turn too")
    args = ap.parse_args(argv)
    pages = []
    try:
        pages.append(_Page("bare Dash app", "bare", ROOT, None))
        pages.append(_Page(f"A {args.root}", "app", args.root, args.tab))
        if args.against:
            pages.append(_Page(f"B {args.against}", "app", args.against, args.tab))
        ratios = {p.label: [] for p in pages}
        for r in range(args.rounds):
            paints = {p.label: [] for p in pages}
            for _ in range(args.moves):
                for p in pages:
                    paints[p.label].append(p.move())
            bare = statistics.median(paints[pages[0].label])
            print(f"round {r + 1} ({args.tab}, {args.moves} moves each, in turn):")
            for p in pages:
                med = statistics.median(paints[p.label])
                ratios[p.label].append(med / bare)
                print(f"  {p.label:60s} median {med:6.0f} ms  p95 {bb._p95(paints[p.label]):6.0f}"
                      f" ms  × bare {med / bare:5.2f}", flush=True)
        print("over the rounds: × bare median per round")
        for p in pages:
            print(f"  {p.label:60s} " + " ".join(f"{x:.2f}" for x in ratios[p.label])
                  + f"   median {statistics.median(ratios[p.label]):.2f}")
    finally:
        for p in pages:
            p.close()


if __name__ == "__main__":
    main()
