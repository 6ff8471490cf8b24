"""ε-constraint reference Pareto front of the Hexa design problem with IPOPT through CasADi.

The method is described in docs/optimisers/eps-constraint.md.

The front of (η_J, η_M) is traced by a sequence of single-objective NLPs

    maximise η_J(x)   subject to   η_M(x) ≥ ε_k,   the constraints g(x) ≤ 0,   x within the bounds,

for K levels ε_k spanning [η_M at the η_J-optimum, η_M at the η_M-optimum], swept from the η_M-max end to
the η_J-max end. The two single-objective extremes are solved first to find that range (each from a few
screened start designs; the η_J end is then refined lexicographically, see below). ``sweep="both"`` adds
the mirror sweep (maximise η_M subject to η_J ≥ ε), which places points evenly in η_J where the front is
steep in η_M (its η_J-max end).

Derivatives
-----------
η_J and η_M are weighted means of inverse 2-norm condition numbers σ_min/σ_max of J_d and of M·J over the
grid poses. The SVD is not a CasADi operation, so the spectra enter the NLP through a
:class:`casadi.Callback` (:class:`IndexEngine` behind it) that evaluates A(x) = [J_d, M J] at every grid
pose with a CasADi SX function (design as input, poses ``map``-ped), takes the SVDs with numpy, and returns
σ_max and σ_min per pose and matrix. It has an exact Jacobian (``has_jacobian`` / ``get_jacobian``
returning a second Callback): for a simple singular value dσ = uᵀ dA v, with dA/dx the SX Jacobian of A
(5 columns). The ratios, η (weighted sums) and the per-pose singularity rows 1/k ≥ limit are formed from
these in the CasADi graph, so d(σ_min/σ_max) = dσ_min/σ_max − σ_min dσ_max/σ_max² comes out of CasADi's
chain rule. IPOPT runs with ``hessian_approximation = limited-memory``.

Kinks, and the smoothing that handles them
------------------------------------------
The ε-constrained optima are often not smooth points. Along the front the two largest singular values of
J_d at the centre pose (x = y = 0, z = 0.25) cross, and so do pairs at poses on the plane y = 0 (met in
the realistic mode). The robot is symmetric under 120° rotations and under the mirror y → −y, so at such
poses singular vectors of different symmetry classes can cross exactly instead of avoiding each other.
σ_max is then a max of two smooth branches, and the optimum sits on the kink; with a quasi-Newton Hessian
IPOPT cycles around it and stops with Maximum_Iterations_Exceeded or Error_In_Step_Computation.

The extremes are therefore replaced by smooth bounds built from symmetric functions of the top and bottom
pairs, which are smooth across a crossing inside the pair (σ descending, a = (σ₁+σ₂)/2, b = (σ₁−σ₂)/2,
c = (σ₅+σ₆)/2, e = (σ₅−σ₆)/2):

    σ̃_max = a + δ L(b/δ) ≥ σ₁,   σ̃_min = c − δ' L(e/δ') ≤ σ₆,   L(t) = log(2 cosh t) = |t| + log(1 + e^{−2|t|}),
    δ = κ a,  δ' = κ σ₅σ₆/c.

L is even and analytic, so these are smooth in b², and they differ from σ₁, σ₆ by at most δ log 2 at a
crossing and by ≈ δ e^{−2|b|/δ} away from one (pairs that symmetry keeps exactly double, at the centre
poses, have no kink and are not smoothed). σ̃_min/σ̃_max is a smooth lower bound of 1/k, so the ε row and
the singularity rows are conservative. κ = ``smoothing`` (1e-3) on the first attempt; a failed solve is
restarted from where it stopped with κ·√10, then κ·10 (``retries``), which resolves every kink met on the
paper and realistic fronts. Measured on the paper grid: κ = 1e-3 lowers η_J by ≈ 5e-7 and η_M by ≈ 1e-4
(relative, at Table 2 point 60; M J has avoided crossings with gaps ≈ 1e-3). The optima move less than
that: over 11 levels of the paper front, at equal η_M the κ = 1e-3 optimum is within ≈ 2e-6 (absolute) in
η_J of the exact-ratio optimum where IPOPT converges on the exact ratio, κ = 3.2e-3 within ≈ 1e-5 and
κ = 1e-2 within ≈ 7e-5. Whatever κ, the reported front is the exact re-evaluation of the solutions.
``smoothing=0`` gives the exact, kinked ratio (for comparison; IPOPT failed at 5 of those 11 levels).

(An exact alternative was tried and dropped: an epigraph with variables s⁺ ≥ σ_max written as
s⁺ − a ≥ 0, (s⁺ − a)² − b² ≥ 0. It is degenerate exactly where it is needed: at a crossing the gradient of
(s⁺ − σ₁)(s⁺ − σ₂) vanishes, LICQ fails, and IPOPT wandered off.)

Constraints
-----------
Smooth SX expressions of the design, differentiated by CasADi, at every grid pose and leg:

* reachability ``reach = 1 − c²/(a²+b²) ≥ reach_margin`` (the IK of docs/robots/hexa.md#inverse-kinematics);
* α1 ≤ α1_max and α2 ≥ α2_min as ``cos α1 ≥ cos α1_max`` and ``cos α2 ≤ cos α2_min``;
* 1/k_J ≥ limit and 1/k_M ≥ limit at every pose (from the callback, as above);
* design existence r_P sin(θ_P/2) ≤ r_B;
* ``mode="realistic"``: the minimum joint spacing of :func:`hexa_sym.constraints.joint_spacing`, written as
  the four smooth chords 2 r_P sin(θ_P/2), 2 r_P sin((120° − θ_P)/2), 2 r_B sin(θ_B/2),
  2 r_B sin((120° − θ_B)/2) ≥ limit (the absolute value in ``joint_spacing`` is inactive within the
  paper's bounds, where θ_P, θ_B ≤ 120°).

Rod–rod clearance (a minimum over segment-to-segment distances) is non-smooth and is **not** imposed in the
NLP: every solution is re-evaluated with the exact evaluator (:meth:`HexaProblem.evaluate_designs`), and a
point that violates clearance (or any other constraint) is flagged infeasible in ``info["points"]`` and left
out of the front. Every normalised row is imposed with a small positive margin (``constraint_margin``) so
that IPOPT's tolerances do not leave an active constraint violated by round-off for the exact check.

Scaling, starts and warm starts
-------------------------------
IPOPT works on u ∈ [0, 1]⁵, x = x_l + u (x_u − x_l) (θ_P in degrees in x); the objectives are divided by
their best value among the screened start designs, the singularity rows by their limits, so every row is
O(1). The extremes start from the best of ``n_starts`` deterministic designs (box centre plus a Halton set,
screened by the exact evaluator). The η_J optimum is a ridge in (r_B, r_P) along which η_M still varies, so
the η_J end of the range is refined lexicographically (max η_M s.t. η_J ≥ (1 − 1e-4) η_J*); at the η_M end
the first level of the sweep (ε backed off by 1e-3 of the range) does the same. Each ε level is warm-started
from the previous level's solution, primal and multipliers (``warm_start_init_point``).

Evaluation count
----------------
``n_evals`` counts design evaluations, each on the full grid: distinct designs at which the callback
computed spectra (``info["n_fun_evals"]``, values only), plus distinct designs at which it computed spectra
*and* their Jacobian (``info["n_jac_evals"]``; a Jacobian evaluation counts as one design evaluation), plus
the exact re-evaluations by :class:`~hexa_sym.problem.HexaProblem` (start screening and one per solve,
``info["n_exact_evals"]``). Repeated requests for the same design (IPOPT asks for f and g separately) are
served from a cache and not counted. The smooth SX constraints are evaluated at the designs the callback
sees and are part of those evaluations.

The procedure is deterministic: fixed start designs, serial evaluation, fixed options.
"""
from __future__ import annotations

import logging
import math
import time
from typing import Any, Callable, Literal, Sequence

import casadi as ca
import numpy as np

from ..constraints import ConstraintLimits, Mode
from ..design import (
    ALUMINIUM_DENSITY,
    BOUNDS_LOWER,
    BOUNDS_UPPER,
    PAPER_LINK_RADIUS,
    PAPER_PLATFORM_THICKNESS,
)
from ..errors import InvalidOptionError
from ..model import kinematics, mass_matrix_fast
from ..options import as_options
from ..problem import HexaProblem
from ..workspace import make_grid
from .result import OptimizeResult

__all__ = ["eps_constraint_front", "IndexEngine", "SUCCESS_STATUSES"]

log = logging.getLogger(__name__)

#: IPOPT return statuses accepted as a solved point.
SUCCESS_STATUSES = ("Solve_Succeeded", "Solved_To_Acceptable_Level")

Sweep = Literal["eta_M", "both"]

_SPAN = BOUNDS_UPPER - BOUNDS_LOWER

_DEFAULT_IPOPT = {
    "hessian_approximation": "limited-memory",
    "limited_memory_max_history": 10,
    "tol": 1e-8,
    "acceptable_tol": 1e-6,
    "acceptable_iter": 10,
    "constr_viol_tol": 1e-8,
    "max_iter": 150,
    "mu_strategy": "adaptive",
    "print_level": 0,
    "sb": "yes",
}

#: Added for the warm-started ε levels (multipliers of the previous level passed in).
_WARM_IPOPT = {
    "warm_start_init_point": "yes",
    "mu_init": 1e-4,
    "warm_start_bound_push": 1e-6,
    "warm_start_mult_bound_push": 1e-6,
    "warm_start_slack_bound_push": 1e-6,
}

#: Relative back-off from the η_J optimum in its lexicographic refinement.
_LEX_TOL = 1e-4

#: Relative back-off (fraction of the ε range) of the tight end of a sweep.
_TIGHT_BACKOFF = 1e-3

#: (σ₁ − σ₂)/2 relative to (σ₁ + σ₂)/2 below which a pair counts as exactly double (round-off).
_DOUBLE_TOL = 1e-12

#: Relative tolerance under which two objective values tie when the front is filtered.
_TIE_TOL = 1e-9

#: Factor of the smoothing κ from one attempt of a point to the next.
_SMOOTHING_GROWTH = math.sqrt(10.0)


# ------------------------------------------------------------------------------------------ model layer
def _params_from_scaled(u):
    """Symbolic parameter vector (:data:`hexa_sym.design.PARAM_NAMES`) and x from scaled u ∈ [0,1]⁵."""
    x = [BOUNDS_LOWER[k] + u[k] * _SPAN[k] for k in range(5)]
    return ca.vertcat(x[0], x[1], x[2] * (math.pi / 180.0), x[3], x[4],
                      ALUMINIUM_DENSITY, PAPER_LINK_RADIUS, PAPER_PLATFORM_THICKNESS), x


def _to_scaled(X: np.ndarray) -> np.ndarray:
    return (np.asarray(X, float) - BOUNDS_LOWER) / _SPAN


def _from_scaled(U: np.ndarray) -> np.ndarray:
    return BOUNDS_LOWER + np.asarray(U, float) * _SPAN


class IndexEngine:
    """Extreme singular values of J_d and M·J over a grid, with exact derivatives (numpy SVD).

    Parameters
    ----------
    poses : ndarray (N, 6)
        Grid poses.
    options : ModelOptions or dict, optional
        Model options.
    smoothing : float
        κ of the smooth bounds σ̃_max ≥ σ_max and σ̃_min ≤ σ_min (module docstring); 0 gives the exact
        extreme singular values.

    Notes
    -----
    Output (``n_out = 4 N``): [σ̃_max of J_d (N), σ̃_min of J_d (N), σ̃_max of M J (N), σ̃_min of M J (N)].
    Derivatives are with respect to the *scaled* design u ∈ [0, 1]⁵ (x = x_l + u (x_u − x_l), θ_P in
    degrees in x). ``n_fun`` and ``n_jac`` count distinct designs evaluated without and with the Jacobian;
    the last design of each kind is cached. Designs are those of the paper's mass model.
    """

    def __init__(self, poses: np.ndarray, options=None, smoothing: float = 0.0):
        self.smoothing = float(smoothing)
        self.poses = np.ascontiguousarray(poses, float).reshape(-1, 6)
        self.N = len(self.poses)
        self.n_out = 4 * self.N
        q = ca.SX.sym("q", 6)
        u = ca.SX.sym("u", 5)
        p, _ = _params_from_scaled(u)
        e = kinematics(q, p, as_options(options))
        _, MJ = mass_matrix_fast(e)
        A = ca.vertcat(ca.vec(e.J_d), ca.vec(MJ))        # (72,) column-major J_d then MJ
        dA = ca.jacobian(A, u)                             # (72, 5)
        f_val = ca.Function("hexa_A", [q, u], [A], {"cse": True})
        f_jac = ca.Function("hexa_A_dA", [q, u], [A, dA], {"cse": True})
        # poses mapped, design broadcast
        self._f_val = f_val.map("hexa_A_map", "serial", self.N, [1], [])
        self._f_jac = f_jac.map("hexa_A_dA_map", "serial", self.N, [1], [])
        self._Q = ca.DM(self.poses.T)
        self._cache_val: tuple[bytes, np.ndarray] | None = None
        self._cache_jac: tuple[bytes, np.ndarray, np.ndarray] | None = None
        self.n_fun = 0
        self.n_jac = 0

    def _matrices(self, u: np.ndarray, with_jac: bool):
        """([J_d, MJ] each (N, 6, 6), [dJ_d, dMJ] each (N, 5, 6, 6) or None)."""
        N = self.N
        if with_jac:
            A, dA = self._f_jac(self._Q, ca.DM(u))
            dA = np.asarray(dA).reshape(72, 5, N, order="F")            # [entry, j, pose]
        else:
            A = self._f_val(self._Q, ca.DM(u))
            dA = None
        A = np.asarray(A).reshape(72, N, order="F")
        mats = [A[:36].reshape(6, 6, N, order="F").transpose(2, 0, 1),
                A[36:].reshape(6, 6, N, order="F").transpose(2, 0, 1)]
        dmats = None
        if dA is not None:
            dmats = [dA[:36].reshape(6, 6, 5, N, order="F").transpose(3, 2, 0, 1),
                     dA[36:].reshape(6, 6, 5, N, order="F").transpose(3, 2, 0, 1)]
        return mats, dmats

    def _extremes(self, A: np.ndarray, dA: np.ndarray | None):
        """(values (N, 2) = [σ̃_max, σ̃_min], gradients (N, 2, 5) or None); NaN where not finite."""
        N = len(A)
        val = np.full((N, 2), np.nan)
        grad = np.full((N, 2, 5), np.nan) if dA is not None else None
        ok = np.isfinite(A).all(axis=(1, 2))
        if dA is not None:
            ok &= np.isfinite(dA).all(axis=(1, 2, 3))
        if not ok.any():
            return val, grad
        if dA is None:
            s, ds = np.linalg.svd(A[ok], compute_uv=False), None
        else:
            Uu, s, Vh = np.linalg.svd(A[ok])
            idx = [0, 1, 4, 5]
            # dσ_i = u_iᵀ dA v_i for σ₁, σ₂, σ₅, σ₆: (n, 5, 4)
            ds = np.einsum("nia,njik,nak->nja", Uu[:, :, idx], dA[ok], Vh[:, idx, :])
        s0, s1, s4, s5 = s[:, 0], s[:, 1], s[:, 4], s[:, 5]
        kappa = self.smoothing
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            if kappa > 0:
                a, b, c, e = (s0 + s1) / 2, (s0 - s1) / 2, (s4 + s5) / 2, (s4 - s5) / 2
                # soft |·|: δ L(b/δ) with L(t) = log(2 cosh t) = |t| + log(1 + exp(−2|t|)), even in b (so
                # smooth in b²); a pair that symmetry keeps exactly double has no kink and is not smoothed
                on_t, on_b = b > _DOUBLE_TOL * a, e > _DOUBLE_TOL * c
                dt = np.where(on_t, kappa * a, 1.0)
                db_ = np.where(on_b, kappa * s4 * s5 / c, 1.0)
                xt, xb = np.where(on_t, b / dt, 0.0), np.where(on_b, e / db_, 0.0)
                lt = np.where(on_t, xt + np.log1p(np.exp(-2 * xt)), 0.0)
                lb = np.where(on_b, xb + np.log1p(np.exp(-2 * xb)), 0.0)
                smax, smin = a + dt * lt, c - db_ * lb
            else:
                smax, smin = s0, s5
            val[ok] = np.column_stack([smax, smin])
            if ds is None:
                return val, grad
            d0, d1, d4, d5 = (ds[:, :, k] for k in range(4))
            if kappa > 0:
                # at an exact double value only the (basis-invariant) sum d0 + d1 enters
                da, dbb = (d0 + d1) / 2, (d0 - d1) / 2
                dc, de = (d4 + d5) / 2, (d4 - d5) / 2
                ddt = kappa * da * on_t[:, None]
                ddb = kappa * ((d4 * s5[:, None] + s4[:, None] * d5) / c[:, None]
                               - (s4 * s5 / c ** 2)[:, None] * dc) * on_b[:, None]
                # d[δ L(b/δ)] = L'(x) db + (L − x L'(x)) dδ with L' = tanh
                tt, tb = np.tanh(xt), np.tanh(xb)
                dsmax = da + tt[:, None] * dbb + (lt - xt * tt)[:, None] * ddt
                dsmin = dc - tb[:, None] * de - (lb - xb * tb)[:, None] * ddb
            else:
                dsmax, dsmin = d0, d5
            grad[ok] = np.stack([dsmax, dsmin], axis=1)
        return val, grad

    def _compute(self, u: np.ndarray, with_jac: bool):
        mats, dmats = self._matrices(u, with_jac)
        vals, jacs = [], []
        for k in range(2):
            val, grad = self._extremes(mats[k], None if dmats is None else dmats[k])
            vals.append(val.T.ravel())                    # [σ̃_max (N), σ̃_min (N)]
            if grad is not None:
                jacs.append(grad.transpose(1, 0, 2).reshape(-1, 5))
        return np.concatenate(vals), (np.vstack(jacs) if with_jac else None)

    def values(self, u: np.ndarray) -> np.ndarray:
        """The output (class notes) at scaled design u, (4 N,)."""
        u = np.ascontiguousarray(u, float).ravel()
        key = u.tobytes()
        if self._cache_jac is not None and self._cache_jac[0] == key:
            return self._cache_jac[1]
        if self._cache_val is not None and self._cache_val[0] == key:
            return self._cache_val[1]
        self.n_fun += 1
        v, _ = self._compute(u, False)
        self._cache_val = (key, v)
        return v

    def values_and_jacobian(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(output (4 N,), its Jacobian w.r.t. the scaled design (4 N, 5))."""
        u = np.ascontiguousarray(u, float).ravel()
        key = u.tobytes()
        if self._cache_jac is not None and self._cache_jac[0] == key:
            return self._cache_jac[1], self._cache_jac[2]
        self.n_jac += 1
        v, J = self._compute(u, True)
        self._cache_jac = (key, v, J)
        return v, J

    def inv_cond(self, u: np.ndarray) -> np.ndarray:
        """σ̃_min/σ̃_max of J_d (row 0) and M J (row 1), (2, N), at u (the exact 1/k with smoothing 0)."""
        v = self.values(u).reshape(2, 2, self.N)
        return v[:, 1] / v[:, 0]


class _EngineJacobian(ca.Callback):
    """Jacobian of :class:`_EngineCallback`: inputs (u, nominal output), output (n_out × 5)."""

    def __init__(self, name: str, engine: IndexEngine, opts: dict):
        ca.Callback.__init__(self)
        self.engine = engine
        self.construct(name, opts)

    def get_n_in(self):
        return 2

    def get_n_out(self):
        return 1

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(5, 1) if i == 0 else ca.Sparsity(self.engine.n_out, 1)

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(self.engine.n_out, 5)

    def eval(self, arg):
        _, J = self.engine.values_and_jacobian(np.asarray(arg[0]).ravel())
        return [ca.DM(J)]


class _EngineCallback(ca.Callback):
    """u (5) → the engine's output (n_out), with an exact Jacobian (:class:`_EngineJacobian`)."""

    def __init__(self, name: str, engine: IndexEngine, opts: dict | None = None):
        ca.Callback.__init__(self)
        self.engine = engine
        self._jac = None          # keep the Jacobian callback alive as long as this one
        self.construct(name, opts or {})

    def get_n_in(self):
        return 1

    def get_n_out(self):
        return 1

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(5, 1)

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(self.engine.n_out, 1)

    def eval(self, arg):
        return [ca.DM(self.engine.values(np.asarray(arg[0]).ravel()))]

    def has_jacobian(self):
        return True

    def get_jacobian(self, name, inames, onames, opts):
        self._jac = _EngineJacobian(name, self.engine, opts)
        return self._jac


def _smooth_constraint_function(poses: np.ndarray, options, mode: str, lim: ConstraintLimits,
                                reach_margin: float) -> ca.Function:
    """u ↦ smooth constraint rows (≥ 0 feasible): reach, α1, α2 per leg and pose, existence, joint spacing."""
    q = ca.SX.sym("q", 6)
    us = ca.SX.sym("u", 5)
    p, x = _params_from_scaled(us)
    e = kinematics(q, p, as_options(options))
    rows = ca.vertcat(e.reach - reach_margin,
                      e.cos_alpha1 - math.cos(math.radians(lim.alpha1_max_deg)),
                      math.cos(math.radians(lim.alpha2_min_deg)) - e.cos_alpha2)
    f = ca.Function("hexa_smooth", [q, us], [rows], {"cse": True})
    fm = f.map("hexa_smooth_map", "serial", len(poses), [1], [])
    per_pose = ca.vec(fm(ca.DM(np.asarray(poses, float).T), us))
    r_B, r_P, th_P = x[0], x[1], x[2] * (math.pi / 180.0)
    ratio = r_P * ca.sin(th_P / 2) / r_B
    design_rows = [1 - ratio]                                   # r_P sin(θ_P/2) ≤ r_B
    if mode == "realistic":
        s = lim.min_joint_spacing
        third = 2 * math.pi / 3
        th_B = 2 * ca.asin(ca.fmin(ratio, 1))
        design_rows += [2 * r_P * ca.sin(th_P / 2) / s - 1,
                        2 * r_P * ca.sin((third - th_P) / 2) / s - 1,
                        2 * r_B * ca.sin(th_B / 2) / s - 1,
                        2 * r_B * ca.sin((third - th_B) / 2) / s - 1]
    return ca.Function("hexa_smooth_rows", [us], [ca.vertcat(per_pose, ca.vertcat(*design_rows))])


# ------------------------------------------------------------------------------------------ the NLPs
class _EpsNLP:
    """The two parametric NLPs of one run at one smoothing κ (ε is the NLP parameter).

    ``"J"``: max η_J s.t. η_M ≥ ε; ``"M"``: max η_M s.t. η_J ≥ ε. Each has a cold-start solver and a
    warm-start solver (``warm_start_init_point``, multipliers passed in). Variables: u ∈ [0, 1]⁵.
    """

    def __init__(self, grid, smooth_rows: ca.Function, limits: ConstraintLimits, options, ipopt_options,
                 ref: tuple[float, float], smoothing: float, margin: float):
        N = len(grid.weights)
        self.engine = IndexEngine(grid.poses, options, smoothing)
        self.cb = _EngineCallback(f"hexa_spectra_{len(grid.weights)}", self.engine)
        self.ipopt_options = dict(ipopt_options)
        u = ca.MX.sym("u", 5)
        eps = ca.MX.sym("eps")
        out = self.cb(u)
        w = ca.DM(grid.weights)
        ik_J = out[N:2 * N] / out[0:N]
        ik_M = out[3 * N:4 * N] / out[2 * N:3 * N]
        eta_J, eta_M = ca.dot(w, ik_J), ca.dot(w, ik_M)
        g_common = ca.vertcat(ik_J / limits.min_inv_kJ - 1, ik_M / limits.min_inv_kM - 1, smooth_rows(u))
        self.n_g = 1 + int(g_common.numel())
        # every row but the ε row (whose bound is set per solve) carries the margin
        self._lbg_rest = np.full(self.n_g - 1, float(margin))
        ref_J, ref_M = ref
        self._nlp = {
            "J": {"x": u, "p": eps, "f": -eta_J / ref_J, "g": ca.vertcat((eta_M - eps) / ref_M, g_common)},
            "M": {"x": u, "p": eps, "f": -eta_M / ref_M, "g": ca.vertcat((eta_J - eps) / ref_J, g_common)},
        }
        self._solvers: dict[tuple[str, bool], ca.Function] = {}

    def _solver(self, which: str, warm: bool) -> ca.Function:
        key = (which, warm)
        if key not in self._solvers:
            ip = dict(self.ipopt_options)
            if warm:
                ip = {**_WARM_IPOPT, **ip}
            opts = {"ipopt": ip, "print_time": False, "error_on_fail": False}
            self._solvers[key] = ca.nlpsol(f"eps_{which}{'_warm' if warm else ''}", "ipopt",
                                           self._nlp[which], opts)
        return self._solvers[key]

    def solve(self, which: str, eps: float | None, u0: np.ndarray, lam_g0=None, lam_x0=None) -> dict:
        """One NLP from design u0 (ε None: the ε row is dropped). Multipliers given → warm-start solver."""
        warm = lam_g0 is not None and lam_x0 is not None
        solver = self._solver(which, warm)
        eng = self.engine
        u0 = np.clip(np.asarray(u0, float), 0, 1)
        n0 = (eng.n_fun, eng.n_jac)
        t0 = time.perf_counter()
        lbg = np.concatenate([[-np.inf if eps is None else 0.0], self._lbg_rest])
        args = dict(x0=u0, p=0.0 if eps is None else eps, lbx=0.0, ubx=1.0, lbg=lbg, ubg=np.inf)
        if warm:
            args["lam_g0"], args["lam_x0"] = lam_g0, lam_x0
        sol = solver(**args)
        dt = time.perf_counter() - t0
        st = solver.stats()
        u = np.asarray(sol["x"], float).ravel()
        status = str(st.get("return_status", "unknown"))
        return dict(u=np.clip(u, 0, 1) if np.isfinite(u).all() else u0, status=status,
                    success=status in SUCCESS_STATUSES, iterations=int(st.get("iter_count", -1)), time=dt,
                    n_fun_evals=eng.n_fun - n0[0], n_jac_evals=eng.n_jac - n0[1],
                    lam_g=np.asarray(sol["lam_g"], float).ravel(), lam_x=np.asarray(sol["lam_x"], float).ravel(),
                    warm=warm, smoothing=eng.smoothing)


def _halton(n: int, dim: int = 5) -> np.ndarray:
    """First n points (skipping the origin) of the Halton sequence in [0,1)^dim (deterministic)."""
    primes = [2, 3, 5, 7, 11, 13][:dim]
    out = np.empty((n, dim))
    for j, b in enumerate(primes):
        for i in range(n):
            k, f, r = i + 1, 1.0, 0.0
            while k > 0:
                f /= b
                r += f * (k % b)
                k //= b
            out[i, j] = r
    return out


def _nondominated(F: np.ndarray, tol: float = _TIE_TOL) -> np.ndarray:
    """Mask of the non-dominated rows of F (both maximised), values within ``tol`` (relative) counting as ties.

    Row i is dropped if another row is no worse than F_i − tol |F_i| in both objectives and better than
    F_i + tol |F_i| in one, or if it ties an earlier row in both. (The η_J optimum is a ridge on which η_J is
    constant to 1e-12 while η_M varies; without the tolerance round-off would keep all of it.) The kept
    rows are also mutually non-dominated in the strict sense.
    """
    n = len(F)
    band = tol * np.abs(F)
    keep = np.ones(n, bool)
    for i in range(n):
        no_worse = np.all(F >= F[i] - band[i], axis=1)
        dom = no_worse & np.any(F > F[i] + band[i], axis=1)
        tie = no_worse & np.all(F <= F[i] + band[i], axis=1) & (np.arange(n) < i)
        keep[i] = not (dom.any() or tie.any())
    # the tolerance can leave a strictly dominated row only if its dominator was dropped as a tie: repeat
    # strictly among the kept rows
    idx = np.flatnonzero(keep)
    for i in idx:
        Fk = F[idx]
        if np.any(np.all(Fk >= F[i], axis=1) & np.any(Fk > F[i], axis=1)):
            keep[i] = False
    return keep


# ------------------------------------------------------------------------------------------ public API
def eps_constraint_front(n_levels: int = 20, grid="paper", mode: Mode = "paper",
                         limits: ConstraintLimits | None = None, options=None, sweep: Sweep = "eta_M",
                         ipopt_options: dict | None = None, x0: Sequence[float] | np.ndarray | None = None,
                         progress: Callable[[dict], Any] | None = None, *, n_starts: int = 64,
                         n_extreme_starts: int = 3, smoothing: float = 1e-3, retries: int = 2,
                         reach_margin: float = 1e-4, constraint_margin: float = 1e-6,
                         backend: str = "compiled") -> OptimizeResult:
    """Reference Pareto front by the ε-constraint method with IPOPT (see module docstring).

    Parameters
    ----------
    n_levels : int
        Number K ≥ 2 of ε levels per sweep, spanning the front from the η_M-max end to the η_J-max end
        (the single-objective extremes are solved in addition, first).
    grid : workspace grid specification (:func:`hexa_sym.make_grid`), "paper" (3³ nodes) by default.
    mode : {"paper", "realistic"}
        Constraint mode (:mod:`hexa_sym.constraints`); "realistic" adds the joint-spacing rows to the NLP
        and checks clearance of all 15 rod pairs afterwards.
    limits : ConstraintLimits, optional
    options : model options (dict or ModelOptions)
    sweep : {"eta_M", "both"}
        ``"eta_M"``: maximise η_J subject to η_M ≥ ε. ``"both"``: also the mirror sweep, maximise η_M
        subject to η_J ≥ ε, over ``n_levels`` levels of η_J.
    ipopt_options : dict, optional
        Overrides of the IPOPT options (defaults: limited-memory Hessian, tol 1e-8, max_iter 150, ...).
    x0 : array_like (5,) or (k, 5), optional
        Start design(s) [r_B, r_P, theta_P_deg, l1, l2] for the extreme solves, screened like the default
        starts. By default ``n_starts`` deterministic designs (box centre plus a Halton set).
    progress : callable, optional
        Called with each point's record (a dict of ``info["points"]``) as soon as it is solved.
    n_starts : int
        Number of default start designs screened by the exact evaluator when ``x0`` is not given.
    n_extreme_starts : int
        Each extreme is solved from the best ``n_extreme_starts`` screened starts (feasible ones by that
        objective first); the best successful, exactly feasible solution is kept.
    smoothing : float
        κ of the smooth bounds of σ_max and σ_min on the first attempt of each point (module docstring);
        0 is the exact, kinked ratio.
    retries : int
        How many more attempts a failed solve gets, each cold from where the previous one stopped, with the
        smoothing multiplied by √10 each time (1e-3 → 3.2e-3 → 1e-2 by default; from 0 the first retry
        uses 1e-3).
    reach_margin : float
        Lower limit on ``reach = 1 − c²/(a²+b²)`` of every leg at every pose (0 would allow touching the
        boundary of a leg's reach, where the IK has a square-root singularity).
    constraint_margin : float
        Every normalised constraint row is imposed as ≥ this margin, so that IPOPT's tolerances cannot leave
        an active constraint violated by round-off for the exact evaluator.
    backend : {"compiled", "casadi"}
        Backend of the exact evaluator used for screening and re-evaluation (the generated C by default,
        like every other user of the evaluator; it falls back to CasADi's virtual machine with a warning
        when no C compiler works). The derivatives always come from CasADi's SX graph.

    Returns
    -------
    OptimizeResult
        ``algo="eps-ipopt"``, ``seed=None``. ``X``, ``F`` (positive (η_J, η_M), re-evaluated by
        :meth:`HexaProblem.evaluate_designs`) and ``G`` hold the successful, exactly feasible, mutually
        non-dominated points, sorted by decreasing η_M (``G`` is None if there are none).
        ``info["points"]`` lists every solve, failed ones included, as a dict with keys ``sweep``
        ("extreme_J", "extreme_M", "extreme_J_lex", "eta_M", "eta_J"), ``level`` (None for the extremes),
        ``eps`` (None: unconstrained), ``status`` (IPOPT's, of the last attempt), ``success``,
        ``iterations``, ``time``, ``n_fun_evals``, ``n_jac_evals`` (summed over ``attempts``, the per-attempt
        records), ``smoothing`` (κ of the last attempt), ``x``, ``x_start``, ``eta_J``, ``eta_M``, ``G``
        (exact), ``feasible`` (exact), ``violated`` (names of violated exact constraints) and ``on_front``.
        ``info`` also holds ``n_fun_evals``, ``n_jac_evals``, ``n_exact_evals``, ``eps_range``,
        ``statuses``, ``n_failed`` and the IPOPT options; ``history`` has one record per solve (cumulative
        ``n_evals``).

    Raises
    ------
    InvalidOptionError
        For an unknown ``sweep`` or ``mode``, ``n_levels < 2``, a negative ``smoothing`` or a malformed
        ``x0``.

    Examples
    --------
    >>> from hexa_sym.optim.eps_ipopt import eps_constraint_front
    >>> res = eps_constraint_front(n_levels=20, sweep="both")          # doctest: +SKIP
    >>> res.F[:, 0].max(), res.info["n_failed"]                        # doctest: +SKIP
    """
    t_start = time.perf_counter()
    if sweep not in ("eta_M", "both"):
        raise InvalidOptionError(f"sweep must be 'eta_M' or 'both', got {sweep!r}")
    if mode not in ("paper", "realistic"):
        raise InvalidOptionError(f"constraint mode must be 'paper' or 'realistic', got {mode!r}")
    if int(n_levels) < 2:
        raise InvalidOptionError(f"n_levels must be at least 2, got {n_levels}")
    if not (np.isfinite(smoothing) and smoothing >= 0):
        raise InvalidOptionError(f"smoothing must be a finite number >= 0, got {smoothing!r}")
    n_levels = int(n_levels)
    lim = limits or ConstraintLimits()
    g = make_grid(grid)
    problem = HexaProblem(grid=g, mode=mode, limits=lim, options=options, backend=backend)
    ipopt = dict(_DEFAULT_IPOPT, **(ipopt_options or {}))
    n_exact = 0

    def exact(X):
        nonlocal n_exact
        X = np.atleast_2d(X)
        n_exact += len(X)
        F, G, _ = problem.evaluate_designs(X)
        return -F, G

    # ---------------------------------------------------------------- start designs
    if x0 is not None:
        starts = np.atleast_2d(np.asarray(x0, float))
        if starts.ndim != 2 or starts.shape[1] != 5 or not np.isfinite(starts).all():
            raise InvalidOptionError(f"x0 must be (5,) or (k, 5) finite designs, got shape {starts.shape}")
    else:
        starts = _from_scaled(np.vstack([np.full(5, 0.5), _halton(max(1, int(n_starts)) - 1)]))
    Fs, Gs = exact(starts)
    cv = np.maximum(Gs, 0).sum(axis=1)
    feas = cv <= 0

    def ranked_starts(k):
        # feasible starts by decreasing objective k, then the rest by increasing violation (stable sorts)
        idx = np.flatnonzero(feas)
        order = list(idx[np.argsort(-Fs[idx, k], kind="stable")])
        rest = np.flatnonzero(~feas)
        order += list(rest[np.argsort(cv[rest], kind="stable")])
        return starts[order[:max(1, int(n_extreme_starts))]]

    ref_F = Fs[feas].max(axis=0) if feas.any() else np.array([0.4, 0.07])
    ref = (float(max(ref_F[0], 1e-3)), float(max(ref_F[1], 1e-3)))
    log.info("eps-ipopt: %d start designs screened, %d feasible; objective scales %.4g, %.4g",
             len(starts), int(feas.sum()), *ref)

    # ---------------------------------------------------------------- NLPs, one per smoothing level
    smooth_rows = _smooth_constraint_function(g.poses, options, mode, lim, reach_margin)
    nlps: dict[float, _EpsNLP] = {}

    def kappa_of(r: int) -> float:
        if smoothing > 0:
            return smoothing * _SMOOTHING_GROWTH ** r
        return 0.0 if r == 0 else 1e-3 * _SMOOTHING_GROWTH ** (r - 1)

    def nlp(kappa: float) -> _EpsNLP:
        if kappa not in nlps:
            nlps[kappa] = _EpsNLP(g, smooth_rows, lim, options, ipopt, ref, kappa, constraint_margin)
        return nlps[kappa]

    def counts():
        return (sum(n.engine.n_fun for n in nlps.values()), sum(n.engine.n_jac for n in nlps.values()))

    points: list[dict] = []
    history: list[dict] = []

    def solve_point(which, kind, level, eps, u0, warm=None):
        """Solve (with retries), re-evaluate exactly, record. Returns the record and the last attempt."""
        attempts = []
        lam_g, lam_x = warm if warm is not None else (None, None)
        res = nlp(kappa_of(0)).solve(which, eps, u0, lam_g, lam_x)
        attempts.append(res)
        for r in range(1, max(0, int(retries)) + 1):
            if res["success"]:
                break
            log.info("eps-ipopt %s level %s: %s after %d iterations; restarting cold from there with "
                     "smoothing %.3g", kind, level, res["status"], res["iterations"], kappa_of(r))
            res = nlp(kappa_of(r)).solve(which, eps, res["u"])
            attempts.append(res)
        x = _from_scaled(res["u"])
        F, G = exact(x)
        violated = [problem.constraint_names[i] for i in np.flatnonzero(G[0] > 0)]
        rec = dict(sweep=kind, level=level, eps=None if eps is None else float(eps), status=res["status"],
                   success=res["success"], iterations=sum(a["iterations"] for a in attempts),
                   time=sum(a["time"] for a in attempts),
                   n_fun_evals=sum(a["n_fun_evals"] for a in attempts),
                   n_jac_evals=sum(a["n_jac_evals"] for a in attempts), smoothing=res["smoothing"],
                   attempts=[{k: a[k] for k in ("status", "iterations", "time", "n_fun_evals", "n_jac_evals",
                                                "smoothing", "warm")} for a in attempts],
                   x=x, x_start=_from_scaled(np.clip(u0, 0, 1)), eta_J=float(F[0, 0]), eta_M=float(F[0, 1]),
                   G=G[0], feasible=not violated, violated=violated, on_front=False)
        points.append(rec)
        history.append(dict(n_evals=sum(counts()) + n_exact, point=len(points) - 1, sweep=kind, level=level,
                            eta_J=rec["eta_J"], eta_M=rec["eta_M"], success=rec["success"] and rec["feasible"]))
        if not rec["success"] or violated:
            log.warning("eps-ipopt %s level %s (eps=%s): status %s, exactly feasible %s%s", kind, level,
                        rec["eps"], rec["status"], not violated,
                        f" (violates {', '.join(violated)})" if violated else "")
        else:
            log.info("eps-ipopt %s level %s: eta_J=%.5f eta_M=%.5f, %d iterations, %.2f s", kind, level,
                     rec["eta_J"], rec["eta_M"], rec["iterations"], rec["time"])
        if progress is not None:
            progress(rec)
        return rec, res

    def good(rec):
        return rec["success"] and rec["feasible"]

    # ---------------------------------------------------------------- extremes
    extremes = {}
    for which, kind, k in (("J", "extreme_J", 0), ("M", "extreme_M", 1)):
        best = None
        for s in ranked_starts(k):
            rec, res = solve_point(which, kind, None, None, _to_scaled(s))
            key = (good(rec), rec[("eta_J", "eta_M")[k]])
            if best is None or key > best[0]:
                best = (key, rec, res)
        extremes[which] = best[1:]
    (rec_J, res_J), (rec_M, res_M) = extremes["J"], extremes["M"]
    if good(rec_J):
        # lexicographic refinement of the η_J end: the η_J optimum is a ridge (in r_B, r_P) along which
        # η_M still varies, and the ε range must end at its best η_M
        eta = rec_J["eta_J"]
        rec2, res2 = solve_point("M", "extreme_J_lex", None, eta - _LEX_TOL * abs(eta), res_J["u"])
        if good(rec2) and rec2["eta_M"] > rec_J["eta_M"]:
            rec_J, res_J = rec2, res2
    if not (good(rec_J) and good(rec_M)):
        log.warning("eps-ipopt: an extreme solve failed (J: %s, M: %s); the ε range uses its values anyway",
                    rec_J["status"], rec_M["status"])
    eps_range = {"eta_M": (rec_J["eta_M"], rec_M["eta_M"]), "eta_J": (rec_M["eta_J"], rec_J["eta_J"])}

    def run_sweep(which, kind, e_from, e_to, u_init):
        # from the tight end (e_from, the other extreme's optimum, backed off so that a feasible interior
        # remains) to the loose end, each level warm-started from the last successful one
        span = e_from - e_to
        if not np.isfinite(span) or span <= 0:
            log.warning("eps-ipopt: empty %s range [%.5g, %.5g]; sweep skipped", kind, e_to, e_from)
            return
        u_prev, warm = u_init, None
        for k, eps in enumerate(e_from - span * np.linspace(_TIGHT_BACKOFF, 1.0, n_levels)):
            rec, res = solve_point(which, kind, k, float(eps), u_prev, warm)
            if res["success"]:
                u_prev, warm = res["u"], (res["lam_g"], res["lam_x"])

    run_sweep("J", "eta_M", eps_range["eta_M"][1], eps_range["eta_M"][0], res_M["u"])
    if sweep == "both":
        run_sweep("M", "eta_J", eps_range["eta_J"][1], eps_range["eta_J"][0], res_J["u"])

    # ---------------------------------------------------------------- the front
    cand = [i for i, r in enumerate(points) if good(r)]
    front = []
    if cand:
        Fc = np.array([[points[i]["eta_J"], points[i]["eta_M"]] for i in cand])
        front = [cand[i] for i in np.flatnonzero(_nondominated(Fc))]
    for i in front:
        points[i]["on_front"] = True
    X = np.array([points[i]["x"] for i in front]).reshape(-1, 5)
    F = np.array([[points[i]["eta_J"], points[i]["eta_M"]] for i in front]).reshape(-1, 2)
    G = np.array([points[i]["G"] for i in front]).reshape(len(front), len(problem.constraint_names))
    n_fun, n_jac = counts()
    info = {
        "points": points,
        "n_fun_evals": n_fun,
        "n_jac_evals": n_jac,
        "n_exact_evals": n_exact,
        "n_evals_rule": "distinct designs whose spectra the callback computed (values only) + distinct "
                        "designs whose spectra and Jacobian it computed + exact HexaProblem evaluations; "
                        "each is one design evaluated on the full grid",
        "eps_range": eps_range,
        "n_levels": n_levels,
        "sweep": sweep,
        "mode": mode,
        "grid": g.name,
        "constraint_names": problem.constraint_names,
        "objective_scale": ref,
        "smoothing": smoothing,
        "reach_margin": reach_margin,
        "constraint_margin": constraint_margin,
        "ipopt_options": ipopt,
        "statuses": [r["status"] for r in points],
        "n_failed": sum(not good(r) for r in points),
        "rod_clearance": "checked afterwards by the exact evaluator, not imposed in the NLP",
    }
    # OptimizeResult cannot reshape an empty (0, k) G; an empty front carries G=None
    res = OptimizeResult(X, F, G if front else None, n_fun + n_jac + n_exact, time.perf_counter() - t_start,
                         "eps-ipopt", None, history, info).sorted()
    log.info("eps-ipopt: %d front points from %d solves (%d failed or infeasible), %d evaluations, %.1f s",
             len(res.X), len(points), info["n_failed"], res.n_evals, res.wall_time)
    return res
