"""``hexa figures``: the paper study (Figs. 6–15, Table 2, summary.json) from the command line.

Registered by :func:`hexa_sym.cli.build_parser` through :func:`register`; the work is done by
:func:`hexa_sym.study.run_paper_study`. Prints where the files went and the checks of the paper's claims.
"""
from __future__ import annotations

import sys
from pathlib import Path

from hexa_sym.cli import dask_options
from hexa_sym.cli import nonnegative_int, positive_int


def cmd_figures(args) -> int:
    from hexa_sym.study import run_paper_study
    from hexa_sym.serialize import ensure_output_dir
    seed, threads = args.seed, args.threads
    out = ensure_output_dir(args.out)
    progress = not args.quiet and sys.stderr.isatty()
    with dask_options.client(args) as executor:
        s = run_paper_study(out, quick=args.quick, seed=seed, n_threads=threads, progress=progress,
                            backend=args.backend, executor=executor)
    figs = sorted({Path(f).stem for f in s["files"] if f.startswith("fig")})
    others = [f for f in s["files"] if not f.startswith("fig")]
    print(f"paper study ({s['mode']} mode, seed {seed}, {threads} threads) written to {out}/ "
          f"in {s['timings_s']['total']:.0f} s:")
    print(f"  figures (PNG + PDF): {', '.join(figs)}")
    print(f"  tables and numbers:  {', '.join(others)}")
    fr, t2 = s["front"], s["table2"]
    print(f"MOBA front: {fr['n_points']} points, {fr['n_evals']} evaluations; point 1 eta_J "
          f"{fr['first']['eta_J']:.4f} eta_M {fr['first']['eta_M']:.4f} (paper 0.4303, 0.0802); last point "
          f"eta_J {fr['last']['eta_J']:.4f} eta_M {fr['last']['eta_M']:.4f} (paper 0.4573, 0.0695)")
    dj = [abs(v) for v in t2["dev_J_pct"]]
    dm = [abs(v) for v in t2["dev_M_pct"]]
    print(f"Table 2 re-evaluated: eta_J max |dev| {max(dj):.3f} %, eta_M max |dev| {max(dm):.3f} %")
    claims = s["claims"]
    n_hold = sum(c["holds"] for c in claims)
    print(f"claims checked: {n_hold} of {len(claims)} hold")
    for c in claims:
        print(f"  [{'holds' if c['holds'] else 'FAILS'}] {c['id']}: {c['stated']} — measured {c['measured']}")
    return 0


def register(subparsers) -> None:
    """Add ``hexa figures`` to the CLI's sub-parsers."""
    p = subparsers.add_parser(
        "figures", help="reproduce the paper's Figs. 6-13 and Table 2 (plus Figs. 14-15) into a folder",
        description="Run the paper study: MOBA front (Table 1 sizes), eps-IPOPT reference front, Table 2, "
                    "parameter trends, workspace maps, grid refinement and the realistic-constraint front. "
                    "Writes figNN_*.png/.pdf, table2.csv, table2.md, the plotted fronts as CSV (front_moba.csv, "
                    "front_eps_ipopt.csv, their _realistic twins, table2_reevaluated.csv) and summary.json.")
    p.add_argument("--out", required=True, help="output folder (created; files in it are overwritten)")
    p.add_argument("--quick", action="store_true",
                   help="smaller budgets and coarser maps (about 20 s on two cores; the full study about 30 s)")
    p.add_argument("--seed", type=nonnegative_int, default=0, help="seed of the MOBA runs (default 0)")
    p.add_argument("--threads", type=positive_int, default=2, help="threads of the compiled evaluator (default 2)")
    p.add_argument("--backend", default="compiled", choices=["compiled", "casadi"],
                   help="evaluator backend (default compiled)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    dask_options.add_options(p, "the four optimiser runs (one task each)")
    p.set_defaults(func=cmd_figures)
