"""A CasADi SX function as JavaScript source: the browser twin of CasADi's virtual machine.

The explorer draws a robot at any workspace pose without a server: the robot's joint positions
(:meth:`hexa_sym.robots.base.RobotModel.points_function`, the contract's ``leg_points``) are written out as
a JavaScript function that runs the same straight list of scalar instructions CasADi runs (the approach
of :mod:`hexa_sym.robots.sx_numpy`, with JavaScript's ``Math`` in place of numpy). ``+ - * /`` are
IEEE-exact in both; ``Math.sin``/``cos``/``asin``/``sqrt`` may differ from C's libm in the last bit.
"""
from __future__ import annotations

import casadi as ca

from hexa_sym.errors import InvalidOptionError

_UNARY = {ca.OP_ASSIGN: "{0}", ca.OP_NEG: "-{0}", ca.OP_SIN: "Math.sin({0})", ca.OP_COS: "Math.cos({0})",
          ca.OP_TAN: "Math.tan({0})", ca.OP_ASIN: "Math.asin({0})", ca.OP_ACOS: "Math.acos({0})",
          ca.OP_ATAN: "Math.atan({0})", ca.OP_SQRT: "Math.sqrt({0})", ca.OP_SQ: "{0}*{0}",
          ca.OP_TWICE: "{0}+{0}", ca.OP_EXP: "Math.exp({0})", ca.OP_LOG: "Math.log({0})",
          ca.OP_FABS: "Math.abs({0})", ca.OP_SIGN: "Math.sign({0})", ca.OP_FLOOR: "Math.floor({0})",
          ca.OP_CEIL: "Math.ceil({0})", ca.OP_TANH: "Math.tanh({0})", ca.OP_SINH: "Math.sinh({0})",
          ca.OP_COSH: "Math.cosh({0})", ca.OP_INV: "1/{0}", ca.OP_NOT: "(!{0}?1:0)"}
_BINARY = {ca.OP_ADD: "{0}+{1}", ca.OP_SUB: "{0}-{1}", ca.OP_MUL: "{0}*{1}", ca.OP_DIV: "{0}/{1}",
           ca.OP_POW: "Math.pow({0},{1})", ca.OP_CONSTPOW: "Math.pow({0},{1})",
           ca.OP_ATAN2: "Math.atan2({0},{1})", ca.OP_FMIN: "fmin({0},{1})", ca.OP_FMAX: "fmax({0},{1})",
           ca.OP_LT: "({0}<{1}?1:0)", ca.OP_LE: "({0}<={1}?1:0)", ca.OP_EQ: "({0}==={1}?1:0)",
           ca.OP_NE: "({0}!=={1}?1:0)", ca.OP_AND: "({0}&&{1}?1:0)", ca.OP_OR: "({0}||{1}?1:0)",
           ca.OP_IF_ELSE_ZERO: "({0}?{1}:0)", ca.OP_HYPOT: "Math.hypot({0},{1})",
           ca.OP_COPYSIGN: "(Math.sign({1})<0||Object.is({1},-0)?-Math.abs({0}):Math.abs({0}))",
           ca.OP_FMOD: "{0}%{1}"}

#: fmin/fmax as C's: a NaN argument loses to a number.
_PRELUDE = ("const fmin=(a,b)=>(a<b||b!==b)?a:b, fmax=(a,b)=>(a>b||b!==b)?a:b;")


def js_function(f: ca.Function, name: str) -> str:
    """JavaScript source of ``function name(in0, in1, ...)`` evaluating the SX function ``f``.

    Parameters
    ----------
    f : casadi.Function
        An SX function with dense inputs and outputs; every input is an array of numbers (its
        column-major entries), every output is returned as a ``Float64Array`` of its column-major entries
        (structural zeros 0).
    name : str
        The JavaScript function's name.

    Returns
    -------
    str
        One function declaration (returns one array for one output, else an array of arrays).

    Raises
    ------
    InvalidOptionError
        when ``f`` uses an operation this translation does not know.
    """
    if not f.is_a("SXFunction"):
        raise InvalidOptionError(f"js_function takes an SX function; {f.name()} is not one")
    lines, n_work = [], 0
    for k in range(f.n_instructions()):
        op, i, o = f.instruction_id(k), f.instruction_input(k), f.instruction_output(k)
        if op == ca.OP_CONST:
            v = f.instruction_constant(k)
            lines.append(f"w[{o[0]}]={repr(float(v)) if v == v and abs(v) != float('inf') else _special(v)};")
        elif op == ca.OP_INPUT:
            lines.append(f"w[{o[0]}]=a{i[0]}[{i[1]}];")
        elif op == ca.OP_OUTPUT:
            lines.append(f"r{o[0]}[{o[1]}]=w[{i[0]}];")
        elif op in _BINARY:
            lines.append(f"w[{o[0]}]=" + _BINARY[op].format(f"w[{i[0]}]", f"w[{i[1]}]") + ";")
        elif op in _UNARY:
            lines.append(f"w[{o[0]}]=" + _UNARY[op].format(f"w[{i[0]}]") + ";")
        else:
            raise InvalidOptionError(f"{f.name()} uses CasADi operation {op}, which js_function does not "
                                     f"translate; extend hexa_sym.explore.sx_js")
        slots = o if op == ca.OP_INPUT else i if op == ca.OP_OUTPUT else list(i) + list(o)
        n_work = max([n_work, *(j + 1 for j in slots)])
    args = ",".join(f"a{j}" for j in range(f.n_in()))
    outs = "".join(f"const r{j}=new Float64Array({f.numel_out(j)});" for j in range(f.n_out()))
    ret = "r0" if f.n_out() == 1 else "[" + ",".join(f"r{j}" for j in range(f.n_out())) + "]"
    return (f"function {name}({args}){{{_PRELUDE}const w=new Float64Array({n_work});{outs}"
            + "".join(lines) + f"return {ret};}}")


def _special(v: float) -> str:
    return "NaN" if v != v else ("Infinity" if v > 0 else "-Infinity")
