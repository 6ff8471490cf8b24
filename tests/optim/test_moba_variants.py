"""The named Bees Algorithm variants: "moba-paper" is the paper's algorithm, unchanged; make_moba validates."""
from __future__ import annotations

import hashlib

import numpy as np
import pytest
from pymoo.optimize import minimize
from pymoo.problems import get_problem

from hexa_sym.errors import InvalidOptionError
from hexa_sym.optim.algorithms.moba import MOBA, MOBA_VARIANTS, make_moba
from hexa_sym.robots.hexa.paper import TABLE1


def fingerprint(X, F) -> str:
    """Digest of a front rounded to 1e-9 (an algorithmic change moves it completely; last-bit noise does not)."""
    h = hashlib.sha256()
    for a in (X, F):
        h.update(np.round(np.asarray(a, float), 9).tobytes())
    return h.hexdigest()[:16]


# Fronts of the Bees Algorithm as it was before hexa_sym had its own variant (commit b0b8c06,
# hexa_sym/optim/algorithms/moba.py), computed by that code on the same problems, seeds and sizes.
GOLDEN_ZDT1 = ("5b29762d6dc2d88f", 17, 1660)
GOLDEN_HEXA = ("f6b509fe242232a2", 6, 4510)


def test_moba_paper_is_table1():
    d = MOBA_VARIANTS["moba-paper"]
    assert (d["n"], d["m"], d["nsp"]) == (TABLE1["n"], TABLE1["m"], TABLE1["nsp"]) == (150, 70, 30)
    assert d["ngh"] == [0.02, 0.02, 2.0, 0.02, 0.02]
    assert d["shrink"] is None and d["abandon"] is False


def test_moba_paper_reproduces_the_old_code_on_zdt1():
    alg = make_moba("moba-paper", {"n": 50, "m": 20, "nsp": 10, "ngh": None, "ngh_rel": 0.1, "shrink": 0.8,
                                   "abandon": True, "stlim": 2})
    res = minimize(get_problem("zdt1", n_var=5), alg, ("n_gen", 8), seed=7)
    assert (fingerprint(res.X, res.F), len(res.F), res.algorithm.evaluator.n_eval) == GOLDEN_ZDT1


def test_moba_paper_reproduces_the_old_code_on_hexa():
    from hexa_sym.problems.hexa_problem import HexaProblem
    res = minimize(HexaProblem(), make_moba("moba-paper", {}, budget=20000), ("n_gen", 3), seed=3)
    assert (fingerprint(res.X, res.F), len(res.F), res.algorithm.evaluator.n_eval) == GOLDEN_HEXA


def test_make_moba_validates_options():
    with pytest.raises(InvalidOptionError, match=r"unknown option for 'moba-paper': bogus \(valid: .*nsp"):
        make_moba("moba-paper", {"bogus": 1})
    with pytest.raises(InvalidOptionError, match="unknown Bees Algorithm variant 'bees'.*moba-paper"):
        make_moba("bees", {})
    alg = make_moba("moba-paper", {"ngh_rel": 0.2})
    assert alg.ngh is None and alg.ngh_rel == 0.2
    assert isinstance(make_moba("moba", {}, budget=5000), MOBA)


def test_runner_moba_sizes_itself_from_the_budget():
    from hexa_sym.optim import optimize
    from hexa_sym.optim.runs import loop, runner
    from hexa_sym.optim.algorithms.moba import AdaptiveMOBA, sizes_for_budget
    alg, _ = loop.make_run_algorithm("moba", runner.resolve_options("moba", {}), 0, 5000)
    assert isinstance(alg, AdaptiveMOBA) and alg.n == sizes_for_budget(5000)["n"] == 100
    assert set(runner.default_options("moba")) == set(MOBA_VARIANTS["moba"]) | {"n_nondominated"}
    r = optimize("moba", budget=900, seed=0)
    per = make_moba("moba", {}, budget=900).n_evals_per_iteration
    assert 900 - per < r.n_evals <= 900 and len(r.F) > 5
