"""``hexa reference``: the reference Pareto front of a named problem, from the cache or computed.

Registered by :func:`hexa_sym.cli.build_parser` through :func:`register`.
"""
from __future__ import annotations

import sys

from hexa_sym.cli import CliError


def cmd_reference(args) -> int:
    from hexa_sym.cli import dask_options
    from hexa_sym.optim.benchmark.reference import NO_REFERENCE, PROBLEMS, reference_front, write_reference
    if args.problem in NO_REFERENCE:
        raise CliError(f"no reference front for --problem {args.problem}: {NO_REFERENCE[args.problem]}")
    if args.problem not in PROBLEMS:
        raise CliError(f"unknown --problem {args.problem!r}; choose one of {', '.join(PROBLEMS)}")
    settings = {}
    if args.levels is not None:
        if args.levels < 1:
            raise CliError("--levels needs a positive number of levels per sweep")
        settings["n_levels"] = args.levels
    from hexa_sym.serialize import ensure_output_dir
    ensure_output_dir(args.out)           # an unusable --out fails now, not after the computation
    bar = None
    if not args.quiet and sys.stderr.isatty():
        from tqdm.auto import tqdm
        bar = tqdm(unit="solve", file=sys.stderr, desc=f"reference {args.problem}", dynamic_ncols=True)
    try:
        with dask_options.client(args) as client:
            res = reference_front(args.problem, backend=args.backend, cache=not args.no_cache,
                                  refresh=args.refresh, progress=None if bar is None else (lambda rec: bar.update(1)),
                                  executor=client, **settings)
    finally:
        if bar is not None:
            bar.close()
    files = write_reference(res, args.out)
    F = res.F
    how = (f"loaded from the cache in {res.info['load_time']:.2f} s (computed in {res.wall_time:.1f} s)"
           if res.info.get("cached") else f"computed in {res.wall_time:.1f} s")
    print(f"reference front {args.problem}: {len(F)} points, eta_J {F[:, 0].min():.6f}..{F[:, 0].max():.6f}, "
          f"eta_M {F[:, 1].min():.6f}..{F[:, 1].max():.6f}; {res.n_evals} evaluations, {how}")
    print(f"files in {args.out}: " + ", ".join(p.name for p in files))
    return 0


def register(subparsers) -> None:
    """Add the ``reference`` sub-command to the ``hexa`` parser."""
    from hexa_sym.cli import dask_options
    p = subparsers.add_parser(
        "reference", help="reference Pareto front of a named problem (dense eps-constraint IPOPT, cached)",
        description="Write the reference Pareto front of a named problem to DIR/front.csv (eta_J, eta_M and "
                    "the design columns) and DIR/reference.json (settings, counts, timing). The front is "
                    "computed once per problem, settings and package version and then loaded from the "
                    "hexa_sym cache directory.")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--problem", default="hexa-paper",
                   help="a problem of hexa_sym.problems with a reference front: hexa-paper (default), "
                        "hexa-realistic, gough-stewart, hexa-6d")
    p.add_argument("--levels", type=int, default=None, metavar="N",
                   help="eps levels per sweep direction (default 120, gough-stewart 40; part of the cache key)")
    p.add_argument("--backend", default="compiled", choices=["compiled", "casadi"])
    p.add_argument("--refresh", action="store_true", help="recompute and replace the cached front")
    p.add_argument("--no-cache", action="store_true", help="neither read nor write the cache")
    p.add_argument("--quiet", action="store_true", help="no progress bar (shown only when stderr is a terminal)")
    dask_options.add_options(p, "the two sweep directions")
    p.set_defaults(func=cmd_reference)
