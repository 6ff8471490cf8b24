"""The paper study: Figs. 6–13 and Table 2 of Mirshekari et al. (2016) reproduced, plus two figures it lacks.

:func:`run_paper_study` writes, into one folder,

``fig06_pareto_front``        the MOBA front with the ε-IPOPT reference front and the Table 2 points
``fig07_r_B`` … ``fig11_l2``  each design parameter against η_J and η_M along the front
``fig12_inv_kJ_planes``       1/k_J over the planes z = 0.25, 0.30, 0.35 m for Table 2 point 60
``fig13_inv_kM_planes``       1/k_M over the same planes
``fig14_grid_refinement``     η on refined grids against the converged integral (the paper used 3³ nodes)
``fig15_realistic_front``     the front with a minimum joint spacing (realistic mode) beside the paper's
``table2.csv``, ``table2.md`` our front's first, middle and last points in the paper's format, and the
                              paper's nine designs re-evaluated beside the printed values
``front_moba.csv``            the fronts the figures plot, as CSV (r_B, r_P, theta_P_deg, l1, l2, eta_J,
``front_eps_ipopt.csv``       eta_M; exact doubles): the MOBA and ε-IPOPT fronts in paper mode and (``_realistic``)
``front_*_realistic.csv``     in realistic mode
``table2_reevaluated.csv``    the paper's nine designs with our η_J, η_M beside the printed values
``summary.json``              key numbers, timings, and every checked claim (stated, measured, holds)

each figure as PNG (200 dpi) and PDF, column width (3.5 in), one style (:data:`STYLE`). Everything goes
through the public API: :func:`hexa_sym.optim.optimize` ("moba-paper" and "eps-ipopt"),
:func:`hexa_sym.global_indices`, :func:`hexa_sym.local_indices`.

Two configurations, :data:`FULL` (the paper's MOBA: Table 1 sizes until 120 non-dominated designs, capped) and
:data:`QUICK` (a couple of minutes on two cores); any field of :class:`StudyConfig` can be overridden by keyword.
The library logs (logger ``hexa_sym.study``) and never prints. Modules: :mod:`~hexa_sym.study.config`
(sizes, style), :mod:`~hexa_sym.study.compute`, :mod:`~hexa_sym.study.plots`, :mod:`~hexa_sym.study.tables`,
:mod:`~hexa_sym.study.claims`, :mod:`~hexa_sym.study.run`.
"""
from hexa_sym.study.config import COLUMN_WIDTH, FIGURES, FULL, QUICK, STYLE, StudyConfig
from hexa_sym.study.run import run_paper_study

__all__ = ["StudyConfig", "FULL", "QUICK", "STYLE", "run_paper_study", "FIGURES", "COLUMN_WIDTH"]
