"""Explorer benchmark: file size, build time and opening time of ``hexa explore`` pages by front size.

Run:  python benchmarks/bench_explorer.py [--sizes 10,500,2000] [--rounds 2] [--no-mjcf] [--json FILE]

Measured in this one run:

* fronts of n Hexa designs near the registry's example design (paper bounds, seed 1), scored on the
  paper grid and written as front CSVs;
* per front: the time :func:`hexa_sym.explore.write_explorer` takes (with or without every design's MJCF)
  and the file size;
* the time to open each page in headless Chromium (``tests/browser.py``) until the page's script has run
  (``performance.now()`` at the end of its start-up, ``hexaExplorer.readyAt``), against the baseline of a
  page holding plotly's bundle and one one-point plot, opened in the same browser in interleaved rounds
  (the first round warms the browser up and is reported apart);
* the time from selecting a design to the drawn panel (``hexaExplorer.state.timing``).

The machine, its load average and the package versions are printed with the numbers.
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))


def _front(path: Path, n: int) -> Path:
    import hexa_sym as hx
    from hexa_sym.robots import get_robot
    e = get_robot("hexa")
    model = e.model()
    lo, hi = model.bounds
    x0 = e.design.parse(e.example).as_array()
    X = np.clip(x0 * (1 + 0.03 * np.random.default_rng(1).uniform(-1, 1, (n, len(x0)))), lo, hi)
    gi = hx.global_indices(X, "paper")
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([v.name for v in model.variables] + ["eta_J", "eta_M"])
        for x, a, b in zip(X, gi.eta_J, gi.eta_M):
            w.writerow([repr(float(v)) for v in (*x, a, b)])
    return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="10,500,2000")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--no-mjcf", action="store_true")
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    from plotly.offline import get_plotlyjs

    import hexa_sym
    from browser import chromium
    from hexa_sym.explore import write_explorer
    d = Path(tempfile.mkdtemp(prefix="bench_explorer_"))
    bare = d / "bare.html"
    bare.write_text('<!DOCTYPE html><html><head><script>' + get_plotlyjs() + '</script></head><body>'
                    '<div id="a"></div><script>Plotly.newPlot("a", [{x: [1], y: [1]}]);'
                    'window.readyAt = performance.now();</script></body></html>', encoding="utf-8")
    pages, rows = {"plotly only": bare}, []
    for n in (int(s) for s in args.sizes.split(",")):
        f = _front(d / f"front{n}.csv", n)
        t = time.perf_counter()
        out = write_explorer(f, d / f"explorer{n}.html", problem="hexa-paper", mjcf=not args.no_mjcf)
        rows.append({"n": n, "build_s": time.perf_counter() - t, "size_MB": out.stat().st_size / 1e6})
        pages[f"{n} designs"] = out
    opened = {k: [] for k in pages}
    panel = {}
    with chromium() as b:
        for rnd in range(args.rounds + 1):
            for name, path in pages.items():
                b.open(path)
                ready = b.driver.execute_script("return window.readyAt || window.hexaExplorer.readyAt")
                if rnd:
                    opened[name].append(ready / 1e3)
                if rnd == args.rounds and name != "plotly only":
                    b.driver.execute_script("window.hexaExplorer.select(0); window.hexaExplorer.select(1);")
                    panel[name] = b.driver.execute_script("return window.hexaExplorer.state.timing;")
    base = min(opened["plotly only"])
    print(f"machine {platform.machine()} {platform.processor()}, {os.cpu_count()} CPUs, load "
          f"{os.getloadavg()[0]:.2f}; hexa_sym {hexa_sym.__version__}, python {platform.python_version()}")
    print(f"plotly-only page opens in {base:.2f} s (best of {args.rounds})")
    for r in rows:
        name = f"{r['n']} designs"
        r["open_s"] = min(opened[name])
        r["open_ratio"] = r["open_s"] / base
        r["panel_ms"] = {k: round(v) for k, v in (panel.get(name) or {}).items()}
        print(f"{r['n']:6d} designs: {r['size_MB']:6.2f} MB, built in {r['build_s']:6.1f} s, opens in "
              f"{r['open_s']:.2f} s ({r['open_ratio']:.2f} x plotly only), panel {r['panel_ms']}")
    if args.json:
        Path(args.json).write_text(json.dumps({"baseline_open_s": base, "rows": rows}, indent=2))


if __name__ == "__main__":
    main()
