"""Running an optimiser: :func:`~hexa_sym.optim.runs.runner.optimize`, its ask/tell loop, run directories.

- :mod:`.runner`: :func:`optimize` and :func:`load_run`, the one entry point of every algorithm.
- :mod:`.config`: the run's settings as a typed record (:class:`RunConfig`).
- :mod:`.options`: the options a caller gives, resolved against the algorithm's typed options.
- :mod:`.loop`: the ask/tell loop within the budget, the archive, checkpoints after every generation.
- :mod:`.rundir`: run directories: manifest, signed checkpoints, lock, atomic writes.
- :mod:`.run_files`: the files a finished run writes and reads back.
- :mod:`.compat`: the table of module moves between versions, so old checkpoints still load.
- :mod:`.result`: :class:`OptimizeResult`.
"""
