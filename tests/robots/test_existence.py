"""The Hexa's existence rule, stated once in its robot contract, decided alike by every path: the generated
C check (hexa_exists in the compiled library), the numpy twin of the same expressions, CasADi's VM on the
symbolic rule, IPOPT's closed constraints, the Design class and design arrays, and the written-out rule of
docs/robots/hexa.md, on random designs around the boundary and on designs exactly at it."""
import math

import casadi as ca
import numpy as np
import pytest

import hexa_sym as hx
from hexa_sym.compiled.codegen import compiled_library
from hexa_sym.indices.constraints import MISSING_PENALTY, existence_margin
from hexa_sym.robots.hexa.design import QUANTITIES, Design, design_params_array
from hexa_sym.errors import InvalidDesignError
from hexa_sym.compiled.evaluator import get_evaluator
from hexa_sym.robots.base import STRICT_MARGIN
from hexa_sym.robots.hexa.contract import hexa_model
from hexa_sym.workspace import make_grid

HEXA = hexa_model()
P60 = Design(0.1912, 0.1498, 119.9891, 0.25, 0.4162)


def boundary_rows(rng):
    """Parameter rows (radians) around and exactly on each boundary of the rule, NaN and inf included."""
    base = P60.params()
    X = np.tile(base, (600, 1))
    X[:, [0, 1]] *= rng.uniform(0.3, 1.5, (600, 2))             # r_P sin(θ_P/2) around r_B
    X[:, 2] = rng.uniform(-0.3, np.pi + 0.3, 600)                 # θ_P across 0 and π
    X[::9, 3] *= -1
    X[::13, 5:] *= rng.choice([-1.0, 0.0, 1.0], (len(X[::13]), 3))  # mass properties of each sign
    rows = list(X)
    eq = base[1] * math.sin(base[2] / 2)                          # r_B exactly r_P sin(θ_P/2)
    tiny = np.nextafter(0.0, 1.0)
    for k, v in ((0, eq), (0, np.nextafter(eq, 0)), (0, np.nextafter(eq, 1)), (2, np.pi),
                 (2, np.nextafter(np.pi, 0)), (2, 0.0), (2, tiny), (2, -0.0), (0, 0.0), (0, -0.0), (0, tiny),
                 (1, 1e-13), (3, 0.5 * STRICT_MARGIN), (4, -1.0), (5, 0.0), (6, tiny), (7, -0.01),
                 (2, np.nan), (0, np.inf), (1, -np.inf), (5, np.nan)):
        r = base.copy()
        r[k] = v
        rows.append(r)
    return np.array(rows)


def written_rule(P):
    """The rule as docs/robots/hexa.md states it, written out independently of the contract."""
    with np.errstate(invalid="ignore"):
        return (np.isfinite(P).all(axis=1) & (P[:, [0, 1, 3, 4, 5, 6, 7]] > 0).all(axis=1)
                & (P[:, 2] > 0) & (P[:, 2] < np.pi) & (P[:, 1] * np.sin(P[:, 2] / 2) <= P[:, 0]))


@pytest.fixture(scope="module")
def lib():
    return compiled_library()


def test_c_numpy_vm_ipopt_design_and_written_rule_agree(rng, lib):
    P = boundary_rows(rng)
    expected = written_rule(P)
    assert 100 < expected.sum() < len(P) - 100                    # both sides of the boundary are tested
    np.testing.assert_array_equal(HEXA.params_valid(P), expected)
    np.testing.assert_array_equal(lib.design_ok(P), expected)
    # CasADi's VM on the symbolic rule, with the rule's own strictness
    g = np.asarray(HEXA.functions()["exists"](P.T)).T
    strict = np.array(HEXA.existence_strict)
    vm = np.isfinite(P).all(axis=1) & np.where(strict, g < 0, g <= 0).all(axis=1)
    np.testing.assert_array_equal(vm, expected)
    np.testing.assert_array_equal(HEXA.existence_values(P), g)    # the numpy twin: bitwise the VM's g
    # IPOPT's constraint function: strict rules closed by STRICT_MARGIN, so it agrees except within the margin
    p = ca.MX.sym("p", HEXA.n_params)
    gc, lbg, ubg = HEXA.existence_constraints(p)
    nlp_g = ca.nlpsol("exists", "ipopt", {"x": p, "f": ca.sumsqr(p), "g": gc},
                      {"print_time": False, "ipopt": {"print_level": 0}}).get_function("nlp_g")
    G = np.asarray(nlp_g(P.T, np.zeros((0, len(P)))).full())
    ipopt_ok = np.all((G <= ubg[:, None]) & (G >= lbg[:, None]), axis=0)
    np.testing.assert_array_equal(G.T, HEXA.existence_values(P, closed=True))
    in_band = (np.abs(np.where(strict, g, np.inf)) < STRICT_MARGIN).any(axis=1)
    finite = np.isfinite(P).all(axis=1)
    assert in_band.sum() >= 4                                      # rows within the margin were tested
    np.testing.assert_array_equal(ipopt_ok[finite & ~in_band], expected[finite & ~in_band])
    assert not ipopt_ok[in_band].any()                             # IPOPT is the stricter: never admits more
    # the compiled and VM evaluators skip exactly the rows that do not exist
    grid = make_grid("paper")
    for backend in ("compiled", "casadi"):
        res = get_evaluator(None, backend).global_quantities(P, grid.poses, grid.weights)
        np.testing.assert_array_equal(np.isfinite(res["reach_min"]), expected)


def test_design_and_design_arrays_apply_the_same_rule(rng):
    P = boundary_rows(rng)
    P = P[np.isfinite(P).all(axis=1) & (P[:, 5:] == P60.params()[5:]).all(axis=1)]   # default mass model
    X = np.column_stack([P[:, 0], P[:, 1], np.degrees(P[:, 2]), P[:, 3], P[:, 4]])
    expected = written_rule(HEXA.params(X))
    _, valid = design_params_array(X)
    np.testing.assert_array_equal(valid, expected)
    made = []
    for x in X:
        try:
            Design.from_array(x)
            made.append(True)
        except InvalidDesignError:
            made.append(False)
    np.testing.assert_array_equal(made, expected)


def test_subnormal_theta_is_refused_alike():
    """θ_P = 5e-324 degrees is 0 radians: no path accepts it (the C check always refused it)."""
    x = [0.1912, 0.1498, np.nextafter(0.0, 1.0), 0.25, 0.4162]
    with pytest.raises(InvalidDesignError, match="theta_P"):
        Design.from_array(x)
    assert not design_params_array(np.array([x]))[1][0]


@pytest.mark.parametrize("change, words", [
    (dict(r_B=-0.2), ["r_B [m]", "positive length", "-0.2"]),
    (dict(l2=0.0), ["l2 [m]", "0.0"]),
    (dict(density=0.0), ["density [kg/m³]", "positive density"]),
    (dict(platform_thickness=-1.0), ["platform_thickness [m]", "-1.0"]),
    (dict(theta_P_deg=180.0), ["theta_P", "strictly between 0 and 180", "180"]),
    (dict(theta_P_deg=-5.0), ["theta_P", "-5"]),
    (dict(r_B=0.05), ["theta_B does not exist", "r_B = 0.05 m", "increase r_B"]),
])
def test_messages_name_the_broken_rule(change, words):
    with pytest.raises(InvalidDesignError) as info:
        P60.replace(**change)
    msg = str(info.value)
    for w in words:
        assert w in msg, (w, msg)


def test_every_rule_has_a_message_naming_its_quantity():
    for rule in HEXA.existence_rules():
        name = "theta_P" if rule.name.startswith("theta_P") else rule.name
        assert name in rule.message
        if rule.name in QUANTITIES:
            assert f"[{QUANTITIES[rule.name][1]}]" in rule.message


def test_local_indices_of_a_design_that_does_not_exist_is_nan_everywhere(lib):
    p = P60.params()
    p[0] = 0.01
    out = lib.eval_local(p, [[0, 0, 0.3, 0, 0, 0]])
    assert np.isnan(out["J"]).all() and not out["reachable"].any()
    with pytest.raises(InvalidDesignError, match="theta_B"):
        hx.local_indices(p[:5] * [1, 1, 180 / np.pi, 1, 1], [[0, 0, 0.3, 0, 0, 0]])


def test_exists_constraint_is_the_theta_B_rule_normalised(rng):
    P = boundary_rows(rng)
    X = np.column_stack([P[:, 0], P[:, 1], np.degrees(P[:, 2]), P[:, 3], P[:, 4]])
    with np.errstate(all="ignore"):
        value = (X[:, 1] * np.sin(np.radians(X[:, 2]) / 2) - X[:, 0]) / np.abs(X[:, 0])
        others = (X[:, [0, 1, 3, 4]] > 0).all(axis=1) & (X[:, 2] > 0) & (X[:, 2] < 180)
    expected = np.where(others & np.isfinite(value), value, MISSING_PENALTY)
    np.testing.assert_array_equal(existence_margin(X), expected)
    assert (expected <= 0).sum() > 100 and (expected == MISSING_PENALTY).sum() > 50
