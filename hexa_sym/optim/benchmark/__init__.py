"""Judging optimisers: metrics, :func:`~hexa_sym.optim.benchmark.compare.compare`, reference fronts.

- :mod:`.metrics`: hypervolume (:data:`REF_POINT`), IGD+, spread and the front history records.
- :mod:`.compare`: many seeds of many algorithms at equal budgets, with :mod:`.compare_report` (tables,
  rank tests) and :mod:`.compare_plots` (fronts, anytime curves).
- :mod:`.reference`: the reference front of a problem (:func:`reference_front`).
"""
