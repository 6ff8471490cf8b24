"""A compiled evaluator for any robot of the contract (:class:`~hexa_sym.robots.base.RobotModel`).

The robot's CasADi functions ``robot_exists``, ``robot_pose`` and ``robot_core`` are generated into
``robot_gen.c`` and compiled, with the hand-written loops of ``codegen/robot_batch.c`` and the
project's inverse-condition-number kernels (``codegen/cond_gram.c``, ``hexa_kernels.c`` for 6 DOF,
``codegen/cond_small.h`` for 3 DOF), into one
shared library per robot, cached by :func:`hexa_sym.compiled.compile.build_shared_library`. The CasADi virtual
machine with numpy's SVD is the fallback (and the second path the tests compare against).
"""
from __future__ import annotations

import ctypes
import functools
import logging
import warnings
from pathlib import Path

import numpy as np

from hexa_sym.compiled.codegen import KERNELS, csrc_dir, existence_defines, generate_c
from hexa_sym.compiled.compile import build_shared_library, load_library
from hexa_sym.compiled.lanes import UnsupportedOperation, lanes_c
from hexa_sym.compiled.simd import SimdSwitch, simd_file_cflags
from hexa_sym.errors import CompilerUnavailableError, InvalidOptionError
from hexa_sym.compiled.reduce import inv_cond
from hexa_sym.workspace import mirror_fold_cached
from hexa_sym.robots.base import RobotModel

log = logging.getLogger(__name__)

#: The pose kernels across poses (SIMD lanes; codegen/robot_simd.h, dispatch shared with the Hexa's).
ROBOT_SIMD = ("simd_lanes.h", "cond_gram_lanes.h", "simd_finish.h", "hexa_simd.h", "hexa_simd.c",
              "robot_simd.h", "robot_simd_block.h", "robot_simd_avx2.c", "robot_simd_avx512.c")
HAND_WRITTEN = ("robot_batch.c", "robot_batch.h", "cond_small.h") + KERNELS + ROBOT_SIMD
BACKENDS = ("compiled", "casadi")


def pose_fields(model: RobotModel) -> tuple[str, ...]:
    """Names of the per-pose outputs: inv_kJ, inv_kM, reachable, reach_min, then the robot's quantities."""
    return ("inv_kJ", "inv_kM", "reachable", "reach_min") + tuple(q.name for q in model.quantities)


def global_fields(model: RobotModel) -> tuple[str, ...]:
    """Names of the per-design outputs (see ``codegen/robot_batch.h``)."""
    return (("eta_J", "eta_M", "min_inv_kJ", "min_inv_kM", "frac_reachable", "reach_min")
            + tuple(q.name for q in model.quantities))


def generated_sources(model: RobotModel) -> dict[str, str]:
    """Every C source of the robot's library: generated functions, sizes header, hand-written loops."""
    f = model.functions()
    gen = [f["exists"], f["pose"], f["core"]]
    src = generate_c("robot_gen", gen)
    mx = lambda attr: max(getattr(fn, attr)() for fn in gen)  # noqa: E731
    src["robot_sizes.h"] = "\n".join([
        "/* sizes of the generated robot functions (written by hexa_sym.compiled.generic) */",
        "#ifndef ROBOT_SIZES_H", "#define ROBOT_SIZES_H", f"/* robot: {model.name} */",
        f"#define ROBOT_NPARAM {model.n_params}", f"#define ROBOT_NVAR {len(model.variables)}",
        f"#define ROBOT_NLEG {model.n_legs}",
        f"#define ROBOT_NDOF {model.n_dof}",
        f"#define ROBOT_NQUANT {len(model.quantities)}", *existence_defines("ROBOT", model),
        f"#define ROBOT_SZ_ARG {mx('sz_arg')}", f"#define ROBOT_SZ_RES {mx('sz_res')}",
        f"#define ROBOT_SZ_IW {mx('sz_iw')}", f"#define ROBOT_SZ_W {mx('sz_w')}", "#endif", ""])
    try:
        src["robot_core_lanes.h"] = lanes_c(f["core"], "robot_core_lanes", uniform=(1,))
    except UnsupportedOperation as exc:       # the scalar path then serves every level
        log.info("no SIMD lanes for %s: %s", model.name, exc)
        src["robot_core_lanes.h"] = "#define ROBOT_CORE_NO_LANES 1\n"
    for name in HAND_WRITTEN:
        src[name] = (csrc_dir() / name).read_text()
    return src


def _address(a: np.ndarray) -> int:
    """Address of the data of a C-contiguous array (``a.ctypes.data`` costs three times as much)."""
    try:
        return ctypes.addressof(ctypes.c_char.from_buffer(a))
    except (TypeError, ValueError):     # read-only or empty
        return a.ctypes.data


class RobotLibrary:
    """ctypes wrapper of a robot's compiled batch functions (see ``codegen/robot_batch.h``)."""

    def __init__(self, path: Path, model: RobotModel):
        self.path, self.model = Path(path), model
        self._lib = load_library(self.path)
        dp, lg = ctypes.POINTER(ctypes.c_double), ctypes.c_long
        for name, args in (("robot_design_ok", [lg, dp, dp]), ("robot_eval_poses", [lg, dp, lg, dp, dp]),
                           ("robot_eval_global", [lg, dp, lg, dp, dp, dp, dp])):
            fn = getattr(self._lib, name)
            fn.argtypes, fn.restype = args, ctypes.c_int
        self.simd = SimdSwitch(self._lib, "hexa")
        if self._lib.robot_nparam() != model.n_params:
            raise RuntimeError(f"{self.path} was built for another parameter vector")
        vp = ctypes.c_void_p     # numpy's integer addresses (a.ctypes.data), the cheapest way into C
        self._problem = self._lib.robot_eval_problem
        self._problem.argtypes, self._problem.restype = [lg, vp, vp, vp, lg] + [vp] * 8, ctypes.c_int
        self.n_consts = self._lib.robot_problem_nconst()

    @staticmethod
    def _ptr(a):
        return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))

    def _c(self, a, width):
        return np.ascontiguousarray(a, dtype=np.float64).reshape(-1, width)

    def design_ok(self, params) -> np.ndarray:
        """(n,) bool: the generated C existence check on parameter rows (n, n_params)."""
        P = self._c(params, self.model.n_params)
        out = np.empty(len(P))
        if self._lib.robot_design_ok(len(P), self._ptr(P), self._ptr(out)):
            raise RuntimeError("robot_design_ok failed")
        return out == 1.0

    def eval_poses(self, params, poses) -> np.ndarray:
        """(n, N, 4 + k) per-pose outputs (:func:`pose_fields`)."""
        P, Q = self._c(params, self.model.n_params), self._c(poses, 6)
        out = np.empty((len(P), len(Q), 4 + len(self.model.quantities)))
        if self._lib.robot_eval_poses(len(P), self._ptr(P), len(Q), self._ptr(Q), self._ptr(out)):
            raise RuntimeError("robot_eval_poses failed")
        return out

    def eval_global(self, params, poses, weights, counts=None) -> np.ndarray:
        """(n, 6 + k) per-design outputs (:func:`global_fields`)."""
        P, Q = self._c(params, self.model.n_params), self._c(poses, 6)
        w = np.ascontiguousarray(weights, dtype=np.float64).ravel()
        c = np.ones(len(Q)) if counts is None else np.ascontiguousarray(counts, dtype=np.float64).ravel()
        if len(w) != len(Q) or len(c) != len(Q):
            raise ValueError(f"{len(w)} weights and {len(c)} counts for {len(Q)} poses")
        out = np.empty((len(P), 6 + len(self.model.quantities)))
        if self._lib.robot_eval_global(len(P), self._ptr(P), len(Q), self._ptr(Q), self._ptr(w),
                                       self._ptr(c), self._ptr(out)):
            raise RuntimeError("robot_eval_global failed")
        return out

    def problem_call(self, poses, weights, counts, consts):
        """The optimisers' problem (``robot_eval_problem`` in ``robot_batch.h``) on one grid, as a function of
        the designs alone: the grid's and the constants' checks and addresses are taken once, so a call
        costs a few microseconds of Python whatever the number of designs.

        Parameters
        ----------
        poses, weights, counts : (N, 6), (N,), (N,) the (folded) model poses, weights and counts
        consts : (:attr:`n_consts`,) constants, laid out as ``robot_batch.h`` says

        Returns
        -------
        callable
            ``call(X, params, floors) -> (glob, ok, F, G)``: X (n, n_vars) design rows in user units, params
            (n, n_params) their model parameter rows (``model.params(X)``), floors (n, k) the floors of the k
            per-pose quantities; glob (n, 6 + k) (:func:`global_fields`), ok (n,) float (1.0 where the design
            exists), F (n, 2), G (n, 5 + k).
        """
        m, nq = self.model, len(self.model.quantities)
        Q = np.ascontiguousarray(poses, np.float64).reshape(-1, 6)
        w, c, k = (np.ascontiguousarray(a, np.float64).ravel() for a in (weights, counts, consts))
        if len(w) != len(Q) or len(c) != len(Q) or len(Q) == 0:
            raise ValueError(f"{len(w)} weights and {len(c)} counts for {len(Q)} poses")
        if k.shape != (self.n_consts,):
            raise ValueError(f"{k.shape[0]} constants given, robot_eval_problem takes {self.n_consts}")
        nv, npar, ng = len(m.variables), m.n_params, 5 + nq
        fn, grid = self._problem, (len(Q), Q.ctypes.data, w.ctypes.data, c.ctypes.data, k.ctypes.data)

        def call(X, params, floors):
            X, params, floors = (np.ascontiguousarray(X, np.float64), np.ascontiguousarray(params, np.float64),
                                 np.ascontiguousarray(floors, np.float64))
            n = len(X)
            if X.shape != (n, nv) or params.shape != (n, npar) or floors.shape != (n, nq):
                raise ValueError(f"X {X.shape}, params {params.shape}, floors {floors.shape} for {n} {m.name} "
                                 f"designs")
            glob, ok, F, G = np.empty((n, 6 + nq)), np.empty((n, 1)), np.empty((n, 2)), np.empty((n, ng))
            rc = fn(n, _address(X), _address(params), _address(floors), *grid, _address(glob), _address(ok),
                    _address(F), _address(G))
            if rc != 0:
                raise RuntimeError(f"robot_eval_problem returned {rc}")
            return glob, ok, F, G

        call.arrays = (Q, w, c, k)       # the addresses in ``grid`` stay valid while the call lives
        return call


@functools.lru_cache(maxsize=None)
def compiled_robot_library(model: RobotModel) -> RobotLibrary:
    """Build (or load from the cache) the compiled library of ``model``.

    Raises
    ------
    CompilerUnavailableError
        when no working C compiler exists.
    """
    path = build_shared_library(generated_sources(model), name="robot_" + model.name.replace("-", "_"),
                                file_cflags=simd_file_cflags("robot"))
    return RobotLibrary(path, model)


def write_robot_bundle(model: RobotModel, out_dir, design) -> list[Path]:
    """Write the standalone C bundle of ``model`` (sources, headers, Makefile, example.c) into ``out_dir``.

    ``make`` in that folder builds ``librobot.so``, ``librobot.a`` and the ``example`` program, which
    prints the local indices of ``design`` (a row of the robot's variables in user units, (n_vars,)) at
    the centre of the robot's task cube (``model.task_grid``) and its global indices on the cube's 3×3×3
    nodes.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = generated_sources(model)
    row = model.params(np.asarray(design, float)[None, :])[0]
    from hexa_sym.workspace import make_grid
    task = make_grid(model.task_grid)
    lo, centre = task.poses[:, :3].min(axis=0), task.poses[13, :3]     # the 3x3x3 nodes of the task cube
    subs = {"@ROBOT@": model.name, "@PARAMS@": ", ".join(f"{v!r}" for v in row.tolist()),
            "@PARAM_NAMES@": ", ".join(p.name for p in model.parameters),
            **{f"@C{a}@": repr(float(v)) for a, v in zip("XYZ", centre)},
            **{f"@{a}0@": repr(float(v)) for a, v in zip("XYZ", lo)}}
    for target, template in (("Makefile", "robot_Makefile.in"), ("example.c", "robot_example.c.in")):
        text = (csrc_dir() / template).read_text()
        for key, val in subs.items():
            text = text.replace(key, val)
        files[target] = text
    written = []
    for name, text in sorted(files.items()):
        p = out / name
        p.write_text(text)
        written.append(p)
    log.info("wrote %d files of the %s C bundle to %s", len(written), model.name, out)
    return written


def _safe_row(model: RobotModel) -> np.ndarray:
    """A valid parameter row substituted for invalid rows, so the VM never sees a missing design."""
    return model.params([v.default for v in model.variables])[0]


class RobotEvaluator:
    """Batch evaluation of a robot's indices on designs × poses.

    Parameters
    ----------
    model : RobotModel
    backend : {"compiled", "casadi"}
        ``"compiled"`` falls back to ``"casadi"`` with a warning when no C compiler works.
    """

    def __init__(self, model: RobotModel, backend: str = "compiled"):
        if backend not in BACKENDS:
            raise InvalidOptionError(f"backend must be one of {BACKENDS}, got {backend!r}")
        self.model = model
        self._lib = None
        self._calls = {}
        if backend == "compiled":
            try:
                self._lib = compiled_robot_library(model)
            except CompilerUnavailableError as exc:
                warnings.warn(f"hexa_sym: no working C compiler ({exc}); falling back to CasADi's virtual "
                              f"machine", RuntimeWarning, stacklevel=2)
                backend = "casadi"
        self.backend = backend

    def pose_quantities(self, params, poses) -> dict[str, np.ndarray]:
        """Per-pose outputs (n, N) named :func:`pose_fields` for parameter rows (n, n_params), poses (N, 6)."""
        P = np.ascontiguousarray(params, float).reshape(-1, self.model.n_params)
        Q = np.ascontiguousarray(poses, float).reshape(-1, 6)
        names = pose_fields(self.model)
        if self._lib is not None:
            raw = self._lib.eval_poses(P, Q)
            out = {k: raw[..., i] for i, k in enumerate(names)}
        else:
            out = self._vm_poses(P, Q)
        out["reachable"] = out["reachable"] == 1.0
        return out

    def _vm_poses(self, P, Q) -> dict[str, np.ndarray]:
        m, f = self.model, self.model.functions()
        n, N, K = len(P), len(Q), len(P) * len(Q)
        ok = m.params_valid(P)
        safe = np.where(ok[:, None], P, _safe_row(m))
        X = np.asarray(f["pose"](Q.T))                          # (12, N)
        reach, J_d, MJ, quant = f["core"](np.tile(X, (1, n)), np.repeat(safe.T, N, axis=1))
        d = m.n_dof
        blocks = lambda a: np.asarray(a).reshape(d, K, d).transpose(1, 0, 2)  # noqa: E731
        rmin = np.asarray(reach).min(axis=0)
        kj, km = inv_cond(blocks(J_d)), inv_cond(blocks(MJ))
        valid = np.repeat(ok, N)
        with np.errstate(invalid="ignore"):
            good = valid & (rmin >= 0) & np.isfinite(kj) & np.isfinite(km) & (kj > 0) & (km > 0)
        cols = [np.where(good, kj, np.nan), np.where(good, km, np.nan), good.astype(float),
                np.where(valid, rmin, np.nan)]
        cols += [np.where(valid, row, np.nan) for row in np.asarray(quant)]
        return {k: c.reshape(n, N) for k, c in zip(pose_fields(m), cols)}

    def _grid(self, poses, weights, fold: bool):
        """(poses, weights, counts or None) the loops take: the grid, folded when ``fold`` and the robot allow."""
        Q = np.ascontiguousarray(poses, float).reshape(-1, 6)
        w = np.ascontiguousarray(weights, float).ravel()
        if fold and self.model.mirror_foldable:
            return mirror_fold_cached(Q, w)      # cached per grid: optimisers pass the same grid every call
        return Q, w, None

    def problem_call(self, poses, weights, consts, fold: bool = True):
        """The compiled problem call on one grid (:meth:`RobotLibrary.problem_call`, the grid folded as in
        :meth:`global_quantities`), or None without a compiled library (the caller then assembles in numpy).
        Kept per grid and constants: the same arguments give the same call.

        Parameters
        ----------
        poses, weights : (N, 6) model poses, (N,) quadrature weights
        consts : :func:`hexa_sym.indices.constraints.robot_assembly_constants`

        Returns
        -------
        callable ``call(X, params, floors) -> (glob, ok, F, G)``, or None
        """
        if self._lib is None:
            return None
        Q, w, c = (np.ascontiguousarray(a, float) for a in (poses, weights, consts))
        key = (Q.shape, Q.tobytes(), w.tobytes(), c.tobytes(), bool(fold))
        call = self._calls.get(key)       # prepared once per grid and constants (an optimiser passes the same)
        if call is None:
            if len(self._calls) > 16:
                self._calls.clear()
            Q, w, counts = self._grid(Q, w, fold)
            call = self._calls[key] = self._lib.problem_call(Q, w, np.ones(len(Q)) if counts is None else counts, c)
        return call

    def problem_values(self, X, params, floors, poses, weights, consts, fold: bool = True):
        """Global outputs, existence, objectives and constraints of design rows in one compiled call.

        The assembly of :func:`hexa_sym.indices.constraints.robot_constraint_matrix` runs in C
        (``robot_eval_problem``); the global outputs are those of :meth:`global_quantities`, bit for bit.
        The prepared call is kept per grid and constants (:meth:`problem_call`), so repeated calls on one
        grid cost a fixed few microseconds of Python.

        Parameters
        ----------
        X : (n, n_vars) design rows in user units
        params : (n, n_params) their model parameter rows (``model.params(X)``)
        floors : (n, k) floors of the per-pose quantities
            (:func:`hexa_sym.indices.constraints.quantity_floor_rows`)
        poses, weights : (N, 6) model poses, (N,) quadrature weights
        consts : :func:`hexa_sym.indices.constraints.robot_assembly_constants`

        Returns
        -------
        tuple or None
            (glob (n, 6 + k) of :func:`global_fields`, valid (n,) bool, F (n, 2), G (n, 5 + k)), or None without a
            compiled library.
        """
        call = self.problem_call(poses, weights, consts, fold)
        if call is None:
            return None
        glob, ok, F, G = call(X, params, floors)
        return glob, ok[:, 0] == 1.0, F, G

    def global_quantities(self, params, poses, weights, fold: bool = True, n_threads: int = 1) -> dict[str, np.ndarray]:
        """Per-design outputs (n,) named :func:`global_fields` over a grid (poses (N, 6), weights (N,)).

        ``n_threads`` is the interface's (a fast evaluator's); the generic evaluator runs on one thread.

        With ``fold`` and a robot with the mirror symmetry y -> -y whose indices are invariant, the
        grid is folded first (:func:`hexa_sym.workspace.mirror_fold`); results agree to round-off.
        """
        P = np.ascontiguousarray(params, float).reshape(-1, self.model.n_params)
        Q, w, counts = self._grid(poses, weights, fold)
        names = global_fields(self.model)
        if self._lib is not None:
            raw = self._lib.eval_global(P, Q, w, counts)
            return {k: raw[:, i] for i, k in enumerate(names)}
        if len(P) == 0:
            return {k: np.empty(0) for k in names}
        chunk = max(1, 20000 // len(Q))              # the VM path works in chunks to bound memory
        parts = [_reduce_global(self.pose_quantities(P[s:s + chunk], Q), w, counts, self.model)
                 for s in range(0, len(P), chunk)]
        return {k: np.concatenate([p[k] for p in parts]) for k in names}


    def reduce(self, pose: dict, weights, counts=None) -> dict[str, np.ndarray]:
        """Per-design outputs (:func:`global_fields`) of per-pose outputs (n, N) of :meth:`pose_quantities`
        over weights (N,) (numpy, the reduction of ``robot_eval_global``)."""
        return _reduce_global(pose, np.asarray(weights, float), counts, self.model)

    def local(self, params, poses) -> dict[str, np.ndarray]:
        """Every local output of one design (params (n_params,)) at N poses (N, 6), what
        :func:`hexa_sym.local_indices` returns: theta (N, n_legs), J, J_d, M, MJ (N, n, n), inv_kJ,
        inv_kM, reach_min (N,), reachable, singular (N,) bool, and the model's per-pose quantities (N,);
        NaN where not reachable. The matrices come from the model's CasADi ``full`` function."""
        model = self.model
        P = np.asarray(params, float).reshape(1, model.n_params)
        q = np.ascontiguousarray(poses, float).reshape(-1, 6)
        N, d = len(q), model.n_dof
        pq = self.pose_quantities(P, q)
        full = model.functions()["full"].map(N)
        theta, _, J, J_d, M, MJ, quant = (np.asarray(a) for a in full(q.T, np.repeat(P.T, N, axis=1)))
        ok = pq["reachable"][0]

        def blocks(a):
            a = a.reshape(d, N, d).transpose(1, 0, 2).copy()
            a[~ok] = np.nan
            return a

        th = theta.T.copy()
        th[~ok] = np.nan
        out = dict(theta=th, J=blocks(J), J_d=blocks(J_d), M=blocks(M), MJ=blocks(MJ), inv_kJ=pq["inv_kJ"][0],
                   inv_kM=pq["inv_kM"][0], reachable=ok, reach_min=pq["reach_min"][0],
                   singular=(pq["reach_min"][0] >= 0) & ~ok)
        for i, qd in enumerate(model.quantities):
            v = quant.reshape(len(model.quantities), N)[i].copy()
            v[~ok] = np.nan
            out[qd.name] = v
        return out


def _reduce_global(pq: dict, w: np.ndarray, counts, model: RobotModel) -> dict[str, np.ndarray]:
    """numpy version of robot_eval_global's reduction."""
    ok = pq["reachable"]
    c = np.ones(ok.shape[1]) if counts is None else np.asarray(counts, float)
    n_ok = (ok * c).sum(axis=1)
    full, anyok = n_ok == c.sum(), n_ok > 0
    out = {}
    with np.errstate(invalid="ignore"):
        for k, name in (("inv_kJ", "eta_J"), ("inv_kM", "eta_M")):
            out[name] = np.where(full, (np.where(ok, pq[k], 0.0) * w).sum(axis=1), np.nan)
        for k in ("inv_kJ", "inv_kM"):
            out["min_" + k] = np.where(full, np.where(ok, pq[k], np.inf).min(axis=1), np.nan)
        out["frac_reachable"] = n_ok / c.sum()
        out["reach_min"] = np.min(pq["reach_min"], axis=1)
        for q in model.quantities:
            out[q.name] = np.where(anyok, np.where(ok, pq[q.name], np.inf).min(axis=1), np.nan)
    return {k: out[k] for k in global_fields(model)}
