"""Marker styles shared by every figure of the package, so that a symbol means the same everywhere.

The paper's Table 2 points appear in the paper study (fig06, fig15) and in the optimiser comparison:
printed values as open red squares, our model's re-evaluation of the same designs as red crosses.
"""
from __future__ import annotations

__all__ = ["TABLE2_PRINTED", "TABLE2_REEVALUATED", "ETA_J_LABEL", "ETA_M_LABEL"]

#: matplotlib ``plot`` keyword arguments of the paper's printed Table 2 values.
TABLE2_PRINTED = {"marker": "s", "ls": "none", "mfc": "none", "mec": "#d62728", "ms": 3.6, "mew": 0.7}

#: matplotlib ``plot`` keyword arguments of the Table 2 designs re-evaluated by our model.
TABLE2_REEVALUATED = {"marker": "x", "ls": "none", "color": "#d62728", "ms": 3.6, "mew": 0.7}

#: Axis labels of the two objectives (both indices are dimensionless).
ETA_J_LABEL = r"kinematic index $\eta_J$ (dimensionless)"
ETA_M_LABEL = r"dynamic index $\eta_M$ (dimensionless)"
