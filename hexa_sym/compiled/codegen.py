"""Generated C for the Hexa model: sources, cached compilation, ctypes wrapper and the standalone bundle.

The model's CasADi functions ``hexa_core`` (what the global and constraint loops need per pose),
``hexa_local`` (every matrix, for :func:`hexa_sym.local_indices` through ``hexa_eval_local``),
``hexa_full_fast`` (the same matrices for CasADi users) and ``hexa_exists`` (the existence rule of the
Hexa's robot contract, :meth:`hexa_sym.robots.hexa.contract.HexaModel.existence_rules`) are generated with
common-subexpression elimination into ``hexa_gen.c``; the hand-written kernels (:data:`KERNELS`:
``codegen/cond_gram.c`` and ``hexa_kernels.c`` / ``hexa_refine.c``, inverse condition numbers) and
``codegen/hexa_batch.c`` (loops over designs and poses, reductions) are compiled with them into one
shared library, cached by :mod:`hexa_sym.compiled.compile` under a hash of everything that determines it.
"""
from __future__ import annotations

import ctypes
import functools
import logging
import os
import tempfile
from concurrent.futures import ThreadPoolExecutor
from importlib import resources
from pathlib import Path

import casadi as ca
import numpy as np

from hexa_sym.robots.hexa import model
from hexa_sym.compiled.compile import build_shared_library, load_library
from hexa_sym.compiled.lanes import lanes_c
from hexa_sym.compiled.simd import SimdSwitch, simd_file_cflags
from hexa_sym.robots.hexa.design import N_PARAMS
from hexa_sym.robots.hexa.options import ModelOptions, as_options
from hexa_sym.robots.poses import SINGULAR_INV_K
from hexa_sym.robots.hexa.contract import hexa_model

log = logging.getLogger(__name__)

POSE_NOUT = 9
GLOBAL_NOUT = 11
#: Hand-written C compiled with every robot's generated code (hexa_sym.compiled.generic adds its own loops).
KERNELS = ("hexa_kernels.c", "hexa_kernels.h", "hexa_jacobi.h", "hexa_refine.c", "cond_gram.c", "cond_gram.h",
           "batch_common.h")
#: The Hexa's kernels across poses (SIMD lanes, run-time dispatch; see codegen/hexa_simd.h).
SIMD_KERNELS = ("simd_lanes.h", "cond_gram_lanes.h", "simd_finish.h", "hexa_simd.h", "hexa_simd.c",
                "hexa_simd_block.h", "hexa_simd_avx2.c", "hexa_simd_avx512.c", "hexa_links.h")
HAND_WRITTEN = KERNELS + SIMD_KERNELS + ("hexa_batch.c", "hexa_batch.h")


def csrc_dir() -> Path:
    """Folder of the hand-written C sources.

    Installed, the repository's ``codegen/`` folder is the package ``hexa_sym._csrc`` (pyproject's
    package-dir mapping); imported straight from a source checkout (e.g. ``python -m pytest`` in the
    repository, which puts the checkout first on ``sys.path``) it is ``codegen/`` beside ``hexa_sym/``.
    """
    try:
        return Path(str(resources.files("hexa_sym._csrc")))
    except ModuleNotFoundError:
        here = Path(__file__).resolve().parents[2] / "codegen"
        if (here / "hexa_batch.c").is_file():
            return here
        raise FileNotFoundError(
            "hexa_sym's C sources are missing: neither the package hexa_sym._csrc nor a codegen/ folder "
            "beside hexa_sym/ exists; reinstall hexa_sym (pip install .)") from None


def _csrc(name: str) -> str:
    return (csrc_dir() / name).read_text()


def generate_c(name: str, functions, header: bool = True) -> dict[str, str]:
    """C source of CasADi ``functions`` generated together as ``name.c``, and their header ``name.h``
    unless ``header`` is False (file name -> text)."""
    from hexa_sym import interrupt
    with tempfile.TemporaryDirectory() as tmp, interrupt.deferred():   # CasADi would swallow Ctrl-C
        cg = ca.CodeGenerator(name, {"with_header": bool(header)})
        for f in functions:
            cg.add(f)
        cg.generate(tmp + os.sep)
        return {n: Path(tmp, n).read_text() for n in (name + ".c",) + ((name + ".h",) if header else ())}


def existence_defines(prefix: str, robot) -> list[str]:
    """``#define`` lines of a robot's existence rule for its batch loop: the number of rules and which are
    strict (the initializer of the ``strict`` argument of ``design_exists`` in ``batch_common.h``)."""
    strict = ", ".join(str(int(s)) for s in robot.existence_strict)
    return [f"#define {prefix}_NEXIST {len(robot.existence_strict)}",
            f"#define {prefix}_EXIST_STRICT {{{strict}}}  /* 1: g < 0, 0: g <= 0 */"]


@functools.lru_cache(maxsize=None)
def generated_sources(options: ModelOptions | None = None) -> dict[str, str]:
    """All C sources of the library for ``options``: generated model plus hand-written kernels."""
    options = as_options(options)
    funcs = model.functions(options)
    contract = hexa_model(options)
    generated = [funcs[k] for k in ("design", "pose", "core", "local", "full_fast")]
    generated.append(contract.existence_function("hexa_exists"))
    src = generate_c("hexa_gen", generated)
    lines = ["/* work-array sizes of the generated functions (written by hexa_sym.compiled.codegen) */",
             "#ifndef HEXA_SIZES_H", "#define HEXA_SIZES_H", f"/* model options: {options.key()} */",
             f"#define HEXA_NDESIGN {model.N_DESIGN_VECTOR}"]
    lines += [f"#define HEXA_D_L1 {model.D_INDEX_L1}  /* index of l1 [m] in D (B_i are D[0..17]) */",
              f"#define HEXA_SINGULAR_INV_K {SINGULAR_INV_K!r}  /* see hexa_batch.h */"]
    lines += existence_defines("HEXA", contract)
    batch = generated[:4] + generated[5:]      # what hexa_batch.c calls (full_fast is for CasADi users)
    for f in batch:
        tag = f.name().upper()
        lines += [f"#define {tag}_SZ_ARG {f.sz_arg()}", f"#define {tag}_SZ_RES {f.sz_res()}",
                  f"#define {tag}_SZ_IW {f.sz_iw()}", f"#define {tag}_SZ_W {f.sz_w()}"]
    lines += ["#define HEXA_MAX(a, b) ((a) > (b) ? (a) : (b))"]
    for what in ("ARG", "RES", "IW", "W"):
        terms = [f"{f.name().upper()}_SZ_{what}" for f in batch]
        expr = terms[0]
        for t in terms[1:]:
            expr = f"HEXA_MAX({expr}, {t})"
        lines.append(f"#define HEXA_SZ_{what} {expr}")
    lines += ["#endif", ""]
    src["hexa_sizes.h"] = "\n".join(lines)
    src["hexa_core_lanes.h"] = lanes_c(funcs["core"], "hexa_core_lanes", uniform=(1,))
    for name in HAND_WRITTEN:
        src[name] = _csrc(name)
    return src


#: Fields of ``hexa_local_out`` (``codegen/hexa_batch.h``) and their per-pose shapes (None: one bool).
_LOCAL_SHAPES = {"theta": (6,), "J_X": (6, 6), "J": (6, 6), "J_q": (6,), "J_d": (6, 6), "M": (6, 6),
                 "MJ": (6, 6), "alpha1_deg": (6,), "alpha2_deg": (6,), "inv_kJ": (), "inv_kM": (),
                 "reachable": None, "singular": None}
LOCAL_FIELDS = tuple(_LOCAL_SHAPES)
_LOCAL_LAYOUT = [(k, v, None if v is None else int(np.prod(v))) for k, v in _LOCAL_SHAPES.items()]
_LOCAL_DOUBLES = sum(n for _, _, n in _LOCAL_LAYOUT if n is not None)   # doubles per pose


class _LocalOut(ctypes.Structure):
    # pointers as c_void_p: filled from numpy's integer addresses (a.ctypes.data), the cheapest way
    _fields_ = [(k, ctypes.c_void_p) for k in _LOCAL_SHAPES]


class CompiledLibrary:
    """ctypes wrapper of the compiled batch functions (see ``codegen/hexa_batch.h``)."""

    def __init__(self, path: Path, options: ModelOptions):
        self.path = Path(path)
        self.options = options
        self._lib = load_library(self.path)
        dp = ctypes.POINTER(ctypes.c_double)
        for fname, argtypes in (("hexa_design_ok", [ctypes.c_long, dp, dp]),
                                ("hexa_eval_poses", [ctypes.c_long, dp, ctypes.c_long, dp, dp]),
                                ("hexa_eval_indices", [ctypes.c_long, dp, ctypes.c_long, dp, dp]),
                                ("hexa_eval_global", [ctypes.c_long, dp, ctypes.c_long, dp, dp, dp, dp]),
                                ("hexa_eval_local", [ctypes.c_void_p, ctypes.c_long, ctypes.c_void_p,
                                                     ctypes.POINTER(_LocalOut)])):
            fn = getattr(self._lib, fname)
            fn.argtypes, fn.restype = argtypes, ctypes.c_int
        self.simd = SimdSwitch(self._lib, "hexa")
        vp = ctypes.c_void_p     # numpy's integer addresses (a.ctypes.data), the cheapest way into C
        self._problem = self._lib.hexa_eval_problem
        self._problem.argtypes, self._problem.restype = [ctypes.c_long, vp, ctypes.c_long] + [vp] * 8, ctypes.c_int

    @staticmethod
    def _ptr(a: np.ndarray):
        return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))

    def _eval_pose_batch(self, fn, nout: int, params: np.ndarray, poses: np.ndarray) -> np.ndarray:
        params = np.ascontiguousarray(params, dtype=np.float64).reshape(-1, N_PARAMS)
        poses = np.ascontiguousarray(poses, dtype=np.float64).reshape(-1, 6)
        out = np.empty((len(params), len(poses), nout))
        rc = fn(len(params), self._ptr(params), len(poses), self._ptr(poses), self._ptr(out))
        if rc != 0:
            raise RuntimeError(f"{fn.__name__} returned {rc}")
        return out

    def design_ok(self, params: np.ndarray) -> np.ndarray:
        """(n,) bool: the compiled existence check (``hexa_exists``) on parameter rows (n, 8)."""
        params = np.ascontiguousarray(params, dtype=np.float64).reshape(-1, N_PARAMS)
        out = np.empty(len(params))
        if self._lib.hexa_design_ok(len(params), self._ptr(params), self._ptr(out)):
            raise RuntimeError("hexa_design_ok failed")
        return out == 1.0

    def eval_poses(self, params: np.ndarray, poses: np.ndarray) -> np.ndarray:
        """(n, N, 8) per-pose outputs; see hexa_batch.h for the fields."""
        return self._eval_pose_batch(self._lib.hexa_eval_poses, POSE_NOUT, params, poses)

    def eval_indices(self, params: np.ndarray, poses: np.ndarray) -> np.ndarray:
        """(n, N, 2) local indices [1/k_J, 1/k_M] only (no constraint quantities)."""
        return self._eval_pose_batch(self._lib.hexa_eval_indices, 2, params, poses)

    def eval_global(self, params: np.ndarray, poses: np.ndarray, weights: np.ndarray,
                    n_threads: int = 1, counts: np.ndarray | None = None) -> np.ndarray:
        """(n, 10) per-design outputs; designs are split over ``n_threads`` threads (ctypes drops the GIL).

        ``counts`` (N,): how many poses of the full grid each pose stands for (default 1 each).
        """
        params = np.ascontiguousarray(params, dtype=np.float64).reshape(-1, N_PARAMS)
        poses = np.ascontiguousarray(poses, dtype=np.float64).reshape(-1, 6)
        weights = np.ascontiguousarray(weights, dtype=np.float64).ravel()
        counts = np.ones(len(poses)) if counts is None else np.ascontiguousarray(counts, dtype=np.float64).ravel()
        if len(weights) != len(poses) or len(counts) != len(poses):
            raise ValueError(f"{len(weights)} weights and {len(counts)} counts for {len(poses)} poses")
        n = len(params)
        out = np.empty((n, GLOBAL_NOUT))

        def run(sl: slice) -> int:
            p = params[sl]
            o = out[sl]
            return self._lib.hexa_eval_global(len(p), self._ptr(p), len(poses), self._ptr(poses),
                                              self._ptr(weights), self._ptr(counts), self._ptr(o))

        n_threads = max(1, min(int(n_threads), n))
        if n_threads == 1:
            rcs = [run(slice(0, n))]
        else:
            bounds = np.linspace(0, n, n_threads + 1).astype(int)
            with ThreadPoolExecutor(n_threads) as ex:
                rcs = list(ex.map(run, [slice(a, b) for a, b in zip(bounds[:-1], bounds[1:])]))
        if any(rcs):
            raise RuntimeError(f"hexa_eval_global returned {rcs}")
        return out

    def eval_local(self, params: np.ndarray, poses: np.ndarray) -> dict[str, np.ndarray]:
        """Every local output of one design (8,) at N poses, written by C straight into numpy arrays.

        Returns :data:`LOCAL_FIELDS`: theta, J_q, alpha1_deg, alpha2_deg (N, 6); J_X, J, J_d, M, MJ
        (N, 6, 6); inv_kJ, inv_kM (N,); reachable, singular (N,) bool (see ``hexa_batch.h``).
        """
        params = np.ascontiguousarray(params, dtype=np.float64).reshape(N_PARAMS)
        poses = np.ascontiguousarray(poses, dtype=np.float64).reshape(-1, 6)
        N = len(poses)
        # one buffer of doubles and one of flags, field-major; each field is a contiguous view
        buf = np.empty(N * _LOCAL_DOUBLES)
        flags = np.empty(2 * N, dtype=bool)
        b0, f0 = buf.ctypes.data, flags.ctypes.data
        out, addr, off, nflag = {}, [], 0, 0
        for k, shape, per_pose in _LOCAL_LAYOUT:
            if shape is None:
                out[k] = flags[nflag * N:(nflag + 1) * N]
                addr.append(f0 + nflag * N)
                nflag += 1
            else:
                size = N * per_pose
                out[k] = buf[off:off + size].reshape((N,) + shape)
                addr.append(b0 + 8 * off)
                off += size
        rc = self._lib.hexa_eval_local(params.ctypes.data, N, poses.ctypes.data, ctypes.byref(_LocalOut(*addr)))
        if rc != 0:
            raise RuntimeError(f"hexa_eval_local returned {rc}")
        return out

    def eval_problem(self, X: np.ndarray, poses: np.ndarray, weights: np.ndarray, counts: np.ndarray,
                     consts: np.ndarray, n_constr: int):
        """The optimisers' problem of n designs in one call (``hexa_eval_problem`` in ``hexa_batch.h``).

        Parameters
        ----------
        X : (n, 5) C-contiguous float64 design rows [r_B, r_P, theta_P_deg, l1, l2]
        poses, weights, counts : (N, 6), (N,), (N,) C-contiguous float64, the (folded) grid
        consts : (32,) float64 constants, laid out as ``hexa_batch.h`` says
        n_constr : 8 or 10 constraint columns

        Returns
        -------
        params (n, 8), glob (n, 11), F (n, 2), G (n, n_constr)
        """
        n = len(X)
        params, glob = np.empty((n, N_PARAMS)), np.empty((n, GLOBAL_NOUT))
        F, G = np.empty((n, 2)), np.empty((n, n_constr))
        rc = self._problem(n, X.ctypes.data, len(poses), poses.ctypes.data, weights.ctypes.data, counts.ctypes.data,
                           consts.ctypes.data, params.ctypes.data, glob.ctypes.data, F.ctypes.data, G.ctypes.data)
        if rc != 0:
            raise RuntimeError(f"hexa_eval_problem returned {rc}")
        return params, glob, F, G

    @functools.cached_property
    def _full(self) -> ca.Function:
        return ca.external("hexa_full_fast", str(self.path))

    def full_function(self) -> ca.Function:
        """The generated ``hexa_full_fast`` loaded from the library as a CasADi external."""
        return self._full


@functools.lru_cache(maxsize=None)
def compiled_library(options: ModelOptions | None = None) -> CompiledLibrary:
    """Build (or load from the cache) the compiled library for ``options``.

    Raises
    ------
    CompilerUnavailableError
        when no working C compiler exists.
    """
    options = as_options(options)
    src = generated_sources(options)
    path = build_shared_library(src, name=f"hexa_{options.key()}", file_cflags=simd_file_cflags("hexa"))
    return CompiledLibrary(path, options)


BUNDLE_EXTRA = ("Makefile", "example.c")


def write_bundle(out_dir, options: ModelOptions | None = None) -> list[Path]:
    """Write the standalone C bundle (sources, headers, Makefile, example.c) into ``out_dir``.

    ``make`` in that folder builds ``libhexa.so``, ``libhexa.a`` and the ``example`` program.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = dict(generated_sources(as_options(options)))
    for name in BUNDLE_EXTRA:
        files[name] = _csrc(name)
    written = []
    for name, text in sorted(files.items()):
        p = out / name
        p.write_text(text)
        written.append(p)
    log.info("wrote %d files of the C bundle to %s", len(written), out)
    return written
