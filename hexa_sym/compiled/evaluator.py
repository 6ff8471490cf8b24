"""Batch evaluation of the model: CasADi virtual machine or generated C.

``Evaluator(options, backend)`` turns (designs × poses) into local indices, per-pose constraint
quantities and per-design global indices in one call, without a Python loop over designs or poses.

Backends
--------
``"compiled"`` (default)
    CasADi-generated C for the model plus hand-written C for the inverse condition numbers and the
    reductions (``codegen/``), compiled once and cached (:mod:`hexa_sym.compiled.codegen`). Falls back to
    ``"casadi"`` with a warning when no C compiler works.
``"casadi"``
    CasADi's virtual machine for the model, numpy's SVD and :mod:`hexa_sym.compiled.reduce` for the rest.
"""
from __future__ import annotations

import functools
import logging
import warnings
from typing import Literal

import numpy as np

from hexa_sym.robots.hexa import model
from hexa_sym.robots.hexa.design import N_PARAMS
from hexa_sym.errors import CompilerUnavailableError, InvalidOptionError
from hexa_sym.robots.hexa.options import ModelOptions, as_options
from hexa_sym.robots.poses import nonsingular
from hexa_sym.compiled.reduce import GLOBAL_FIELDS, POSE_FIELDS, global_reduce, inv_cond, pose_reduce
from hexa_sym.robots.hexa.contract import hexa_model
from hexa_sym.workspace import mirror_fold_cached

log = logging.getLogger(__name__)

Backend = Literal["compiled", "casadi"]
BACKENDS = ("compiled", "casadi")


def _blocks(a: np.ndarray, K: int, rows: int, cols: int) -> np.ndarray:
    """CasADi's horizontally stacked (rows × cols·K) result as (K, rows, cols)."""
    return np.asarray(a).reshape(rows, K, cols).transpose(1, 0, 2)


class Evaluator:
    """Evaluate the Hexa model on batches of designs and poses.

    Parameters
    ----------
    options : ModelOptions or dict, optional
        Model options (branch, arm planes, inertia frame).
    backend : {"compiled", "casadi"}
    """

    def __init__(self, options: ModelOptions | dict | None = None, backend: Backend = "compiled"):
        if backend not in BACKENDS:
            raise InvalidOptionError(f"backend must be one of {BACKENDS}, got {backend!r}")
        self.options = as_options(options)
        self._funcs = model.functions(self.options)
        self._lib = None
        if backend == "compiled":
            from hexa_sym.compiled import codegen
            try:
                self._lib = codegen.compiled_library(self.options)
            except CompilerUnavailableError as exc:
                warnings.warn(f"hexa_sym: {str(exc).rstrip('.')}; falling back to CasADi's virtual machine, "
                              "which is about 10x slower", RuntimeWarning, stacklevel=2)
                backend = "casadi"
        self.backend: Backend = backend

    # ------------------------------------------------------------------ per pose
    def pose_quantities(self, params: np.ndarray, poses: np.ndarray) -> dict[str, np.ndarray]:
        """Per-pose indices and constraint quantities.

        Parameters
        ----------
        params : (n, 8) design parameter rows (:data:`hexa_sym.robots.hexa.design.PARAM_NAMES`), NaN rows allowed
        poses : (N, 6)

        Returns
        -------
        dict of (n, N) arrays named :data:`hexa_sym.compiled.reduce.POSE_FIELDS`.
        """
        params = np.ascontiguousarray(params, float).reshape(-1, N_PARAMS)
        poses = np.ascontiguousarray(poses, float).reshape(-1, 6)
        n, N = len(params), len(poses)
        if self._lib is not None:
            raw = self._lib.eval_poses(params, poses)  # (n, N, 8)
            out = {k: raw[..., i] for i, k in enumerate(POSE_FIELDS)}
            out["reachable"] = out["reachable"] == 1.0
            return out
        ok = hexa_model().params_valid(params)
        safe = np.where(ok[:, None], params, _SAFE_PARAMS)
        K = n * N
        D = self._funcs["design"](safe.T).full()          # (63, n)
        X = self._funcs["pose"](poses.T).full()           # (12, N)
        J_d, MJ, reach, c1, c2, U, P = self._funcs["core"](np.tile(X, (1, n)), np.repeat(D, N, axis=1))
        B = np.repeat(D[:18].T.reshape(n, 6, 3), N, axis=0)    # base joints, the first 18 entries of D
        res = pose_reduce(_blocks(J_d, K, 6, 6), _blocks(MJ, K, 6, 6), np.asarray(reach).T,
                          np.asarray(c1).T, np.asarray(c2).T, _blocks(U, K, 3, 6).transpose(0, 2, 1),
                          _blocks(P, K, 3, 6).transpose(0, 2, 1), np.repeat(ok, N), B)
        return {k: v.reshape(n, N) for k, v in res.items()}

    def local_index_values(self, params: np.ndarray, poses: np.ndarray) -> dict[str, np.ndarray]:
        """Only the local indices ``inv_kJ``, ``inv_kM`` (n, N) (NaN where unreachable or singular).

        The compiled backend then skips the constraint quantities (rod distances, joint angles).
        """
        if self._lib is not None:
            raw = self._lib.eval_indices(params, poses)
            return {"inv_kJ": raw[..., 0], "inv_kM": raw[..., 1]}
        pq = self.pose_quantities(params, poses)
        return {"inv_kJ": pq["inv_kJ"], "inv_kM": pq["inv_kM"]}

    # ------------------------------------------------------------------ per design
    def global_quantities(self, params: np.ndarray, poses: np.ndarray, weights: np.ndarray,
                          n_threads: int = 1, fold: bool = True) -> dict[str, np.ndarray]:
        """Per-design global indices and constraint quantities over a grid (poses, weights).

        With ``fold`` (default) the grid is first folded by the robot's mirror symmetry
        (:func:`hexa_sym.workspace.mirror_fold`): a pose whose mirror image is also on the grid is
        evaluated once, with both weights (the results agree with the unfolded grid to round-off).

        Returns a dict of (n,) arrays named :data:`hexa_sym.compiled.reduce.GLOBAL_FIELDS`.
        """
        params = np.ascontiguousarray(params, float).reshape(-1, N_PARAMS)
        poses = np.ascontiguousarray(poses, float).reshape(-1, 6)
        weights = np.ascontiguousarray(weights, float).ravel()
        counts = None
        if fold:
            poses, weights, counts = _folded(poses, weights)
        if self._lib is not None:
            raw = self._lib.eval_global(params, poses, weights, n_threads=n_threads, counts=counts)
            return {k: raw[:, i] for i, k in enumerate(GLOBAL_FIELDS)}
        # the VM path works in chunks to bound memory
        chunk = max(1, 20000 // max(1, len(poses)))
        parts = [global_reduce(self.pose_quantities(params[s:s + chunk], poses), weights, counts)
                 for s in range(0, len(params), chunk)]
        return {k: np.concatenate([p[k] for p in parts]) for k in GLOBAL_FIELDS}

    def problem_values(self, X: np.ndarray, poses: np.ndarray, weights: np.ndarray, consts: np.ndarray,
                       n_constr: int, n_threads: int = 1):
        """Parameters, global outputs, objectives and constraints of design rows X in one compiled call.

        The constraint assembly of :func:`hexa_sym.indices.constraints.evaluate_constraints` runs in C
        (``hexa_eval_problem``), with a fixed Python cost per call; the grid is folded as in
        :meth:`global_quantities`.

        Parameters
        ----------
        X : (n, 5) design rows [r_B, r_P, theta_P_deg, l1, l2]
        poses, weights : (N, 6), (N,) the grid
        consts : (32,) :func:`hexa_sym.indices.constraints.assembly_constants`
        n_constr : constraint columns (8, or 10 in the realistic mode, whose joint-spacing column 8 is
            the caller's)
        n_threads : designs are split over this many threads

        Returns
        -------
        tuple or None
            (params (n, 8), glob (n, 11) of :data:`GLOBAL_FIELDS`, F (n, 2), G (n, n_constr)), or None
            without a compiled library.
        """
        if self._lib is None:
            return None
        X = np.ascontiguousarray(X, float)
        poses, weights, counts = _folded(np.ascontiguousarray(poses, float), np.ascontiguousarray(weights, float))
        n_threads = max(1, min(int(n_threads), len(X)))
        if n_threads == 1:
            return self._lib.eval_problem(X, poses, weights, counts, consts, n_constr)
        from concurrent.futures import ThreadPoolExecutor
        bounds = np.linspace(0, len(X), n_threads + 1).astype(int)
        with ThreadPoolExecutor(n_threads) as ex:
            parts = list(ex.map(lambda ab: self._lib.eval_problem(np.ascontiguousarray(X[ab[0]:ab[1]]), poses, weights,
                                                                  counts, consts, n_constr),
                                zip(bounds[:-1], bounds[1:])))
        return tuple(np.concatenate([p[i] for p in parts]) for i in range(4))

    # ------------------------------------------------------------------ full matrices
    def local(self, params: np.ndarray, poses: np.ndarray) -> dict[str, np.ndarray]:
        """Every local output of one design at N poses (what :func:`hexa_sym.local_indices` returns).

        Parameters
        ----------
        params : (8,) design parameter row (:data:`hexa_sym.robots.hexa.design.PARAM_NAMES`)
        poses : (N, 6)

        Returns
        -------
        dict
            theta, J_q, alpha1_deg, alpha2_deg (N, 6) [rad, m²/rad, deg, deg]; J_X, J, J_d, M, MJ
            (N, 6, 6); inv_kJ, inv_kM (N,); reachable, singular (N,) bool. ``reachable`` is False where a
            leg does not reach or the pose is singular (``singular`` True: every leg reaches but 1/k_J or
            1/k_M < :data:`hexa_sym.robots.poses.SINGULAR_INV_K`); every float output is NaN there.

        The compiled backend runs ``hexa_eval_local`` (C, straight into numpy arrays); the VM backend
        evaluates the same generated expressions (``hexa_local``) in CasADi's virtual machine, with
        numpy's SVD for the indices.
        """
        p = np.asarray(params, float).reshape(N_PARAMS)
        poses = np.ascontiguousarray(poses, float).reshape(-1, 6)
        if self._lib is not None:
            return self._lib.eval_local(p, poses)
        N = len(poses)
        valid = bool(hexa_model().params_valid(p))
        D = self._funcs["design"](p if valid else _SAFE_PARAMS).full()
        X = self._funcs["pose"](poses.T).full()
        r = dict(zip(model.LOCAL_OUTPUTS, self._funcs["local"](X, np.tile(D, (1, N)))))
        out = {k: np.asarray(r[k]).T for k in ("theta", "J_q")}
        for k in ("J_X", "J", "J_d", "MJ"):            # outputs are transposed: blocks of Aᵀ
            out[k] = _blocks(r[k + "_T"], N, 6, 6).transpose(0, 2, 1)
        out["M"] = _blocks(r["M"], N, 6, 6)
        kj, km = inv_cond(out["J_d"]), inv_cond(out["MJ"])
        reached = valid & (np.asarray(r["reach"]).min(axis=0) >= 0)
        ok = reached & nonsingular(kj, km)
        with np.errstate(invalid="ignore"):
            for k, c in (("alpha1_deg", "cos_alpha1"), ("alpha2_deg", "cos_alpha2")):
                out[k] = np.degrees(np.arccos(np.clip(np.asarray(r[c]).T, -1, 1)))
        out["inv_kJ"], out["inv_kM"] = kj, km
        for k, v in out.items():
            v[~ok] = np.nan
        out["reachable"], out["singular"] = ok, reached & ~ok
        return out

    def full(self, params: np.ndarray, poses: np.ndarray) -> dict[str, np.ndarray]:
        """Every matrix of the model for one design at N poses.

        Returns theta (N, 6), reach (N, 6), J_X, J, J_d, M, MJ (N, 6, 6), J_q (N, 6),
        cos_alpha1, cos_alpha2 (N, 6), U, P (N, 6, 3).
        """
        p = np.asarray(params, float).reshape(N_PARAMS)
        poses = np.asarray(poses, float).reshape(-1, 6)
        N = len(poses)
        f = self._lib.full_function() if self._lib is not None else self._funcs["full_fast"]
        r = f(q=poses.T, p=np.tile(p, (N, 1)).T)
        out = {}
        for k in ("J_X", "J", "J_d", "M", "MJ"):
            out[k] = _blocks(r[k].full(), N, 6, 6)
        for k in ("theta", "reach", "J_q", "cos_alpha1", "cos_alpha2"):
            out[k] = r[k].full().T
        for k in ("U", "P"):
            out[k] = _blocks(r[k].full(), N, 3, 6).transpose(0, 2, 1)
        return out


def _folded(poses: np.ndarray, weights: np.ndarray):
    """The grid folded by the mirror symmetry, cached (:func:`hexa_sym.workspace.mirror_fold_cached`)."""
    return mirror_fold_cached(poses, weights)


# Table 2 point 60: substituted for invalid design rows so the VM never sees NaN parameters.
_SAFE_PARAMS = np.array([0.1912, 0.1498, np.radians(119.9891), 0.25, 0.4162, 2700.0, 0.01, 0.01])


@functools.lru_cache(maxsize=None)
def _cached(options: ModelOptions, backend: str) -> Evaluator:
    return Evaluator(options, backend)


def get_evaluator(options=None, backend: Backend = "compiled") -> Evaluator:
    """A shared :class:`Evaluator` per (options, backend): the compiled library is loaded once."""
    if backend not in BACKENDS:
        raise InvalidOptionError(f"backend must be one of {BACKENDS}, got {backend!r}")
    return _cached(as_options(options), backend)
