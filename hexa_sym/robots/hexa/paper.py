"""Data printed in the paper (Mirshekari et al. 2016): Tables 1 and 2, the workspace and the bounds."""
from __future__ import annotations

import numpy as np

from hexa_sym.robots.hexa.design import Design

#: Table 1, multi-objective Bees Algorithm parameters.
TABLE1 = {"n": 150, "m": 70, "nsp": 30, "ngh_length": 0.02, "ngh_angle_deg": 2.0}

#: Table 2 columns: point, eta_J, eta_M, r_B, r_P, theta_P_deg, l1, l2.
TABLE2_COLUMNS = ("point", "eta_J", "eta_M", "r_B", "r_P", "theta_P_deg", "l1", "l2")
TABLE2 = np.array([
    [1, 0.4303, 0.0802, 0.2152, 0.1500, 119.4262, 0.2486, 0.4492],
    [2, 0.4319, 0.0800, 0.2122, 0.1494, 119.6254, 0.2497, 0.4488],
    [3, 0.4330, 0.0799, 0.2120, 0.1499, 119.6315, 0.2498, 0.4464],
    [59, 0.4490, 0.0760, 0.1912, 0.1500, 119.9856, 0.2497, 0.4164],
    [60, 0.4493, 0.0759, 0.1912, 0.1498, 119.9891, 0.2500, 0.4162],
    [61, 0.4495, 0.0758, 0.1919, 0.1497, 119.9809, 0.2497, 0.4147],
    [118, 0.4571, 0.0699, 0.1701, 0.1481, 119.9918, 0.2499, 0.3773],
    [119, 0.4572, 0.0699, 0.1703, 0.1482, 119.9858, 0.2498, 0.3761],
    [120, 0.4573, 0.0695, 0.1698, 0.1496, 119.9961, 0.2496, 0.3727],
])


def table2_designs() -> list[Design]:
    """The nine Table 2 designs as :class:`Design` objects (paper mass model)."""
    return [Design.from_array(row[3:]) for row in TABLE2]


def table2_point(point: int) -> Design:
    rows = np.flatnonzero(TABLE2[:, 0] == point)
    if rows.size == 0:
        raise KeyError(f"Table 2 has no point {point}; it lists {TABLE2[:, 0].astype(int).tolist()}")
    return Design.from_array(TABLE2[rows[0], 3:])


#: Workspace cube (docs/robots/hexa.md#quadrature): x, y in [-0.05, 0.05], z in [0.25, 0.35], R = I.
WORKSPACE_CENTRE = np.array([0.0, 0.0, 0.30])
WORKSPACE_HALF_SIDE = 0.05
