"""C for a CasADi SX function evaluated on several inputs at once (SIMD lanes across poses).

:func:`lanes_c` writes a CasADi ``SXFunction`` as a C function whose every scalar is a GCC/Clang vector of
``SIMD_W`` doubles (``vd`` of ``codegen/simd_lanes.h``): lane ``q`` of every vector is one evaluation of
the function, so one call evaluates ``SIMD_W`` poses, and the compiler turns every operation into one
instruction (or a few) on 256-bit (AVX2) or 512-bit (AVX-512) registers, according to the flags of the
translation unit that includes the text.

The layout is structure-of-arrays: nonzero ``j`` of input ``i`` for lane ``q`` is ``arg[i][j * SIMD_W + q]``,
and likewise for the outputs (``res[i]`` may be NULL: that output is not written).

Each lane performs exactly the IEEE operations of CasADi's own C for the same function (same
instruction list, same order, one rounding per operation, no contraction with ``-ffp-contract=off``),
so the results are bitwise those of the scalar generated code; operations without a vector form (sin,
pow, ...) are done lane by lane with the same libm call.
"""
from __future__ import annotations

import casadi as ca

__all__ = ["UnsupportedOperation", "lanes_c"]


class UnsupportedOperation(ValueError):
    """The SX function uses an operation :func:`lanes_c` cannot write."""


_BINARY = {ca.OP_ADD: "{0} + {1}", ca.OP_SUB: "{0} - {1}", ca.OP_MUL: "{0} * {1}", ca.OP_DIV: "{0} / {1}",
           ca.OP_FMAX: "vfmax({0}, {1})", ca.OP_FMIN: "vfmin({0}, {1})",
           ca.OP_COPYSIGN: "vcopysign({0}, {1})",
           ca.OP_LT: "vbool({0} < {1})", ca.OP_LE: "vbool({0} <= {1})", ca.OP_EQ: "vbool({0} == {1})",
           ca.OP_NE: "vbool({0} != {1})",
           ca.OP_AND: "vbool(({0} != 0.0) & ({1} != 0.0))", ca.OP_OR: "vbool(({0} != 0.0) | ({1} != 0.0))",
           ca.OP_IF_ELSE_ZERO: "vsel({0} != 0.0, {1}, VB(0.0))"}
_UNARY = {ca.OP_NEG: "-{0}", ca.OP_SQ: "{0} * {0}", ca.OP_TWICE: "2.0 * {0}", ca.OP_INV: "1.0 / {0}",
          ca.OP_SQRT: "vsqrt({0})", ca.OP_FABS: "vfabs({0})", ca.OP_NOT: "vbool({0} == 0.0)",
          ca.OP_ASSIGN: "{0}"}
# lane by lane with libm (no vector form without -ffast-math)
_LIBM1 = {ca.OP_SIN: "sin", ca.OP_COS: "cos", ca.OP_TAN: "tan", ca.OP_ASIN: "asin", ca.OP_ACOS: "acos",
          ca.OP_ATAN: "atan", ca.OP_EXP: "exp", ca.OP_LOG: "log", ca.OP_SINH: "sinh", ca.OP_COSH: "cosh",
          ca.OP_TANH: "tanh", ca.OP_FLOOR: "floor", ca.OP_CEIL: "ceil", ca.OP_ERF: "erf"}
_LIBM2 = {ca.OP_POW: "pow", ca.OP_CONSTPOW: "pow", ca.OP_ATAN2: "atan2", ca.OP_HYPOT: "hypot",
          ca.OP_FMOD: "fmod"}


def _const(v: float) -> str:
    if v != v:
        return "VB(NAN)"
    if v in (float("inf"), float("-inf")):
        return "VB(INFINITY)" if v > 0 else "VB(-INFINITY)"
    return f"VB({float(v)!r})"


def lanes_c(f: ca.Function, name: str) -> str:
    """C text of ``static void name(const double *const *arg, double *const *res)``: ``f`` on SIMD_W lanes.

    Parameters
    ----------
    f : casadi.Function
        An SX function (``SXFunction``) with dense or sparse inputs and outputs.
    name : str
        Name of the C function.

    Returns
    -------
    str
        C source; it needs ``codegen/simd_lanes.h`` (with ``SIMD_W`` defined) included before it.

    Raises
    ------
    UnsupportedOperation
        for an operation without a lane form (e.g. a call to another function).
    """
    if not f.is_a("SXFunction"):
        raise UnsupportedOperation(f"{f.name()} is not an SX function")
    n_w = f.sz_w()
    body = []
    for k in range(f.n_instructions()):
        op = f.instruction_id(k)
        ins, outs = f.instruction_input(k), f.instruction_output(k)
        if op == ca.OP_INPUT:
            body.append(f"w{outs[0]} = vld(arg[{ins[0]}] + {ins[1]} * SIMD_W);")
        elif op == ca.OP_OUTPUT:
            body.append(f"if (res[{outs[0]}]) vst(res[{outs[0]}] + {outs[1]} * SIMD_W, w{ins[0]});")
        elif op == ca.OP_CONST:
            body.append(f"w{outs[0]} = {_const(f.instruction_constant(k))};")
        elif op in _BINARY:
            body.append(f"w{outs[0]} = " + _BINARY[op].format(f"w{ins[0]}", f"w{ins[1]}") + ";")
        elif op in _UNARY:
            body.append(f"w{outs[0]} = " + _UNARY[op].format(f"w{ins[0]}") + ";")
        elif op in _LIBM1:
            body.append(f"LANEWISE1(w{outs[0]}, {_LIBM1[op]}, w{ins[0]});")
        elif op in _LIBM2:
            body.append(f"LANEWISE2(w{outs[0]}, {_LIBM2[op]}, w{ins[0]}, w{ins[1]});")
        else:
            raise UnsupportedOperation(f"{f.name()}: SX operation {op} has no lane form")
    decl = [f"vd {', '.join(f'w{i}' for i in range(j, min(j + 16, n_w)))};" for j in range(0, n_w, 16)]
    head = [f"/* {f.name()} on SIMD_W lanes (written by hexa_sym.compiled.lanes from {f}) */",
            f"static void {name}(const double *const *arg, double *const *res) {{"]
    return "\n".join(head + ["    " + s for s in decl + body] + ["}", ""])
