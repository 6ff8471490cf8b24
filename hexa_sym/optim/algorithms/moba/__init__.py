"""Multi-objective Bees Algorithms for pymoo: the paper's (``"moba-paper"``) and hexa_sym's own (``"moba"``).

- :mod:`.core`: :class:`MOBA`, the Bees Algorithm as the paper states it (Table 1 sizes by default).
- :mod:`.adaptive`: :class:`AdaptiveMOBA`, hexa_sym's own Bees Algorithm (``"moba"``).
- :mod:`.sorting`: constrained Pareto domination and sorting (feasibility first).
- :mod:`.termination`: the paper's archive-size stopping rule.
- :mod:`.variants`: :data:`MOBA_VARIANTS` and :func:`make_moba`, the named configurations the runner uses.
"""
from hexa_sym.optim.algorithms.moba.adaptive import RECRUITMENTS, SITE_SELECTIONS, AdaptiveMOBA, hv_quality, sizes_for_budget
from hexa_sym.optim.algorithms.moba.core import CENTRE_RULES, DEFAULT_NGH_REL, MOBA
from hexa_sym.optim.algorithms.moba.sorting import constrained_dominates, constrained_nondominated, constrained_sort, crowding_distance
from hexa_sym.optim.algorithms.moba.termination import NonDominatedTermination, moba_termination
from hexa_sym.optim.algorithms.moba.variants import MOBA_VARIANTS, TABLE1_NGH, make_moba

__all__ = ["MOBA", "AdaptiveMOBA", "sizes_for_budget", "hv_quality", "SITE_SELECTIONS", "RECRUITMENTS", "MOBA_VARIANTS", "make_moba", "TABLE1_NGH", "NonDominatedTermination", "moba_termination",
           "constrained_sort", "constrained_nondominated", "constrained_dominates", "crowding_distance",
           "DEFAULT_NGH_REL", "CENTRE_RULES"]
