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


_SBINARY = {ca.OP_ADD: "{0} + {1}", ca.OP_SUB: "{0} - {1}", ca.OP_MUL: "{0} * {1}", ca.OP_DIV: "{0} / {1}",
            ca.OP_FMAX: "fmax({0}, {1})", ca.OP_FMIN: "fmin({0}, {1})", ca.OP_COPYSIGN: "copysign({0}, {1})",
            ca.OP_LT: "({0} < {1} ? 1.0 : 0.0)", ca.OP_LE: "({0} <= {1} ? 1.0 : 0.0)",
            ca.OP_EQ: "({0} == {1} ? 1.0 : 0.0)", ca.OP_NE: "({0} != {1} ? 1.0 : 0.0)",
            ca.OP_AND: "({0} && {1} ? 1.0 : 0.0)", ca.OP_OR: "({0} || {1} ? 1.0 : 0.0)",
            ca.OP_IF_ELSE_ZERO: "({0} ? {1} : 0.0)"}
_SUNARY = {ca.OP_NEG: "-{0}", ca.OP_SQ: "{0} * {0}", ca.OP_TWICE: "2.0 * {0}", ca.OP_INV: "1.0 / {0}",
           ca.OP_SQRT: "sqrt({0})", ca.OP_FABS: "fabs({0})", ca.OP_NOT: "({0} == 0.0 ? 1.0 : 0.0)",
           ca.OP_ASSIGN: "{0}"}


def _scalar_const(v: float) -> str:
    if v != v:
        return "NAN"
    if v in (float("inf"), float("-inf")):
        return "INFINITY" if v > 0 else "-INFINITY"
    return repr(float(v))


def lanes_c(f: ca.Function, name: str, uniform: tuple[int, ...] = ()) -> str:
    """C text of ``static void name(const double *const *arg, double *const *res)``: ``f`` on SIMD_W lanes.

    Parameters
    ----------
    f : casadi.Function
        An SX function (``SXFunction``) with dense or sparse inputs and outputs.
    name : str
        Name of the C function.
    uniform : tuple of int, optional
        Inputs that are the same for every lane (the design parameters of a block of poses): they are
        passed as plain arrays (nonzero ``j`` at ``arg[i][j]``), and every operation that depends on them
        alone is done once, in scalar code, instead of once per lane.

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
    body, kind, used_s, used_w = [], {}, set(), set()   # kind[slot]: "s" scalar (uniform) or "w" vector

    def opnd(slot: int, vector: bool) -> str:
        if kind[slot] == "s":
            return f"VB(s{slot})" if vector else f"s{slot}"
        return f"w{slot}"

    def assign(slot: int, k: str, expr: str) -> None:
        (used_s if k == "s" else used_w).add(slot)
        kind[slot] = k
        body.append(f"{k}{slot} = {expr};")

    for k in range(f.n_instructions()):
        op = f.instruction_id(k)
        ins, outs = f.instruction_input(k), f.instruction_output(k)
        if op == ca.OP_INPUT:
            if ins[0] in uniform:
                assign(outs[0], "s", f"arg[{ins[0]}][{ins[1]}]")
            else:
                assign(outs[0], "w", f"vld(arg[{ins[0]}] + {ins[1]} * SIMD_W)")
        elif op == ca.OP_OUTPUT:
            body.append(f"if (res[{outs[0]}]) vst(res[{outs[0]}] + {outs[1]} * SIMD_W, {opnd(ins[0], True)});")
        elif op == ca.OP_CONST:
            assign(outs[0], "s", _scalar_const(f.instruction_constant(k)))
        else:
            vec = any(kind[i] == "w" for i in ins)
            a = [opnd(i, vec) for i in ins]
            if op in _BINARY:
                expr = (_BINARY if vec else _SBINARY)[op].format(*a)
            elif op in _UNARY:
                expr = (_UNARY if vec else _SUNARY)[op].format(*a)
            elif op in _LIBM1:
                expr = f"{_LIBM1[op]}({a[0]})"
                if vec:
                    used_w.add(outs[0])
                    kind[outs[0]] = "w"
                    body.append(f"LANEWISE1(w{outs[0]}, {_LIBM1[op]}, {a[0]});")
                    continue
            elif op in _LIBM2:
                expr = f"{_LIBM2[op]}({a[0]}, {a[1]})"
                if vec:
                    used_w.add(outs[0])
                    kind[outs[0]] = "w"
                    body.append(f"LANEWISE2(w{outs[0]}, {_LIBM2[op]}, {a[0]}, {a[1]});")
                    continue
            else:
                raise UnsupportedOperation(f"{f.name()}: SX operation {op} has no lane form")
            assign(outs[0], "w" if vec else "s", expr)
    decl = []
    for typ, pre, used in (("vd", "w", used_w), ("double", "s", used_s)):
        names = [f"{pre}{i}" for i in sorted(used)]
        decl += [f"{typ} {', '.join(names[j:j + 16])};" for j in range(0, len(names), 16)]
    head = [f"/* {f.name()} on SIMD_W lanes (written by hexa_sym.compiled.lanes from {f}; uniform inputs: "
            f"{list(uniform)}) */",
            f"static void {name}(const double *const *arg, double *const *res) {{"]
    return "\n".join(head + ["    " + s for s in decl + body] + ["}", ""])
