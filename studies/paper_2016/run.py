"""Reproduce Mirshekari et al. (2016), Figs. 6-13 and Table 2, plus Figs. 14-15, with hexa_sym.

    python studies/paper_2016/run.py [--quick] [--out DIR] [--seed S] [--threads T]

The same as ``hexa figures --out DIR [--quick]``; the default output folder is ``results/paper_2016``
(full mode) or ``results/paper_2016_quick``. The committed ``figures/`` folder next to this script was
made with ``--out studies/paper_2016/figures`` (PNG files only are committed).
"""
from __future__ import annotations

import argparse
import json
import logging
import sys

from hexa_sym.study import run_paper_study


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller budgets, coarser maps (~2 min)")
    ap.add_argument("--out", default=None, help="output folder")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--backend", default="compiled", choices=["compiled", "casadi"])
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    logging.getLogger("fontTools").setLevel(logging.WARNING)
    out = args.out or ("results/paper_2016_quick" if args.quick else "results/paper_2016")
    s = run_paper_study(out, quick=args.quick, seed=args.seed, n_threads=args.threads,
                        progress=sys.stderr.isatty(), backend=args.backend)
    print(json.dumps({"out": out, "timings_s": s["timings_s"], "front": {k: s["front"][k] for k in
                      ("n_points", "n_evals", "first", "last")},
                      "claims": [{k: c[k] for k in ("id", "holds", "measured")} for c in s["claims"]]},
                     indent=1, ensure_ascii=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())
