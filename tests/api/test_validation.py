"""Input validation of the Python API: booleans are not numbers, each message names quantity and unit."""
import math

import numpy as np
import pytest

import hexa_sym as hx
from hexa_sym.robots.hexa.design import QUANTITIES, Design
from hexa_sym.errors import InvalidDesignError, InvalidOptionError, InvalidPoseError
from hexa_sym.robots.hexa.options import OPTION_NAMES, ModelOptions, as_options

P60 = dict(r_B=0.1912, r_P=0.1498, theta_P_deg=119.9891, l1=0.25, l2=0.4162)
FIELDS = ["r_B", "r_P", "theta_P_deg", "l1", "l2", "density", "link_radius", "platform_thickness"]
UNIT = {"r_B": "[m]", "r_P": "[m]", "l1": "[m]", "l2": "[m]", "link_radius": "[m]", "platform_thickness": "[m]",
        "density": "[kg/m³]", "theta_P_deg": "[degrees]"}


def _name(field):
    return "theta_P" if field == "theta_P_deg" else field


@pytest.mark.parametrize("field", FIELDS)
@pytest.mark.parametrize("bad", [True, False, np.True_, math.nan, math.inf, -math.inf, "0.2", None])
def test_every_design_number_refuses_bool_nan_inf(field, bad):
    if isinstance(bad, str):
        bad = "abc"
    with pytest.raises(InvalidDesignError) as info:
        Design(**{**P60, field: bad})
    msg = str(info.value)
    assert msg.startswith(_name(field) + " " + UNIT[field]), msg         # names the quantity and its unit
    if isinstance(bad, (bool, np.bool_)):
        assert "boolean" in msg


def test_r_B_true_is_not_one_metre():
    with pytest.raises(InvalidDesignError, match=r"r_B \[m\].*boolean True"):
        Design(**{**P60, "r_B": True})


@pytest.mark.parametrize("field", ["density", "r_B", "link_radius"])
def test_negative_value_message_names_quantity_and_unit(field):
    with pytest.raises(InvalidDesignError) as info:
        Design(**{**P60, field: -1})
    msg = str(info.value)
    what, unit = QUANTITIES[field]
    assert f"{field} [{unit}]" in msg and "-1" in msg
    if field == "density":
        assert "kg/m³" in msg and "density" in what and "metres" not in msg and "length" not in msg


def test_numpy_numbers_are_numbers():
    d = Design(**{k: np.float64(v) for k, v in P60.items()})
    assert d.r_B == 0.1912 and type(d.r_B) is float


def test_design_arrays_refuse_booleans_and_keep_nan_rows():
    with pytest.raises(InvalidDesignError, match="boolean"):
        hx.global_indices(np.ones((2, 5), bool))
    g = hx.global_indices(np.array([list(P60.values()), [0.19, 0.15, np.inf, 0.25, 0.4]]))
    assert np.isfinite(g.eta_J[0]) and np.isnan(g.eta_J[1]) and list(g.valid) == [True, False]


def test_design_keys_given_twice_and_unknown():
    with pytest.raises(InvalidDesignError, match="r_B is given twice"):
        Design.parse("r_B=0.19,r_P=0.15,theta_P=120,l1=0.25,l2=0.4,r_B=0.2")
    with pytest.raises(InvalidDesignError, match="twice"):
        Design.from_mapping({**P60, "theta_P": 100.0})          # the same parameter under two names
    with pytest.raises(InvalidDesignError, match="r_B, r_P, theta_P, l1, l2"):
        Design.from_mapping({**P60, "r_Q": 1.0})


@pytest.mark.parametrize("call", [
    lambda: as_options({"brnch": "in"}),
    lambda: as_options(None, brnch="in"),
    lambda: hx.local_indices(Design(**P60), [[0, 0, 0.3, 0, 0, 0]], options={"brnch": "in"}),
    lambda: hx.global_indices(Design(**P60), inertia_fram="RtIR"),
])
def test_misspelled_model_option_is_a_value_error_listing_the_valid_ones(call):
    with pytest.raises(ValueError) as info:
        call()
    assert isinstance(info.value, InvalidOptionError)
    msg = str(info.value)
    assert ("brnch" in msg or "inertia_fram" in msg) and all(k in msg for k in OPTION_NAMES)


def test_model_option_values_refuse_booleans():
    with pytest.raises(InvalidOptionError, match="branch"):
        ModelOptions(branch=True)


def test_poses_refuse_booleans():
    with pytest.raises(InvalidPoseError, match="booleans"):
        hx.local_indices(Design(**P60), [[True, False, True, False, False, False]])


@pytest.mark.parametrize("n", [0, -1, True, 2.5, "2"])
def test_n_threads_checked(n):
    with pytest.raises(InvalidOptionError, match="n_threads"):
        hx.global_indices(Design(**P60), n_threads=n)
    with pytest.raises(InvalidOptionError, match="n_threads"):
        hx.optimize("nsga2", budget=40, pop_size=20, n_threads=n)


@pytest.mark.parametrize("algo, opt, word", [
    ("moba", {"n": "abc"}, "integer"), ("moba", {"n": True}, "integer"), ("moba", {"stlim": 0}, ">= 1"),
    ("moba", {"ngh": [0.1, 0.1]}, "list of 5"), ("moba", {"shrink": 1.5}, "(0, 1]"),
    ("moba-paper", {"m": 200}, "must not exceed n"), ("moba", {"ngh_rel": 0.1, "ngh": 0.1}, "exclude"),
    ("moba", {"archive_size": 5, "n_nondominated": 10}, "archive_size"),
    ("nsga2", {"pop_size": 0}, ">= 2"), ("nsga2", {"pop_size": 1}, ">= 2"), ("nsga2", {"n_offsprings": 0}, ">= 1"),
    ("nsga2", {"front": "best"}, "'archive'"), ("eps-ipopt", {"n_levels": 0}, ">= 1"),
    ("eps-ipopt", {"sweep": "eta_J"}, "'eta_M'"), ("eps-ipopt", {"ipopt_options": 3}, "dict"),
])
def test_algorithm_options_checked_in_one_place(algo, opt, word):
    with pytest.raises(InvalidOptionError) as info:
        hx.optimize(algo, budget=100, **opt)
    msg = str(info.value)
    assert algo in msg and word in msg and next(iter(opt)) in msg
