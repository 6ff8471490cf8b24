"""The robot contract fits the Hexa: the generic evaluator on the Hexa stated through the contract
(hexa_sym.robots.hexa.contract) gives the Hexa evaluator's global indices and constraint quantities."""
import numpy as np

from hexa_sym.robots.hexa.design import design_params_array
from hexa_sym.compiled.evaluator import get_evaluator
from hexa_sym.compiled.generic import RobotEvaluator
from hexa_sym.robots.hexa.contract import hexa_model
from hexa_sym.workspace import make_grid

from conftest import random_designs


def test_hexa_through_the_contract_matches_the_hexa_evaluator(rng):
    designs = random_designs(rng, 8)
    P, _ = design_params_array(designs)
    P = np.vstack([P, P[0] * [1, 4, 1, 1, 1, 1, 1, 1]])      # r_P sin(θ_P/2) > r_B: does not exist
    hx = hexa_model()
    assert hx.params_valid(P).tolist() == [True] * 8 + [False]
    g = make_grid("paper")
    ref = get_evaluator(None, "compiled").global_quantities(P, g.poses, g.weights)
    got = RobotEvaluator(hx, "casadi").global_quantities(P, g.poses, g.weights)
    assert np.isfinite(ref["eta_J"]).sum() >= 2
    for k in ("eta_J", "eta_M", "min_inv_kJ", "min_inv_kM", "frac_reachable", "reach_min"):
        np.testing.assert_allclose(got[k], ref[k], rtol=1e-10, atol=1e-14, equal_nan=True)
    np.testing.assert_allclose(np.degrees(np.arccos(got["alpha1_cos"])), ref["alpha1_max_deg"], rtol=1e-10,
                               equal_nan=True)
    np.testing.assert_allclose(np.degrees(np.arccos(-got["alpha2_negcos"])), ref["alpha2_min_deg"], rtol=1e-10,
                               equal_nan=True)
    np.testing.assert_allclose(got["rod_distance_paper"], ref["dist_paper_min"], rtol=1e-10, equal_nan=True)
    np.testing.assert_allclose(got["rod_distance_all"], ref["dist_all_min"], rtol=1e-10, equal_nan=True)
