"""Evaluate a scalar-instruction CasADi function on numpy columns: the vectorised twin of CasADi's VM.

A CasADi ``SX`` function is a straight list of scalar instructions. :func:`numpy_function` runs that list
once with numpy arrays in place of scalars, so one call evaluates the function on n columns at numpy
speed (CasADi's own call converts its arguments to ``DM`` at about 2 us per column, 20 times the cost of
the arithmetic for a small function such as a robot's existence rule). Each instruction is the IEEE
operation C performs (``+ - * /`` and negation are correctly rounded, so they agree bitwise with the
generated C and the VM); ``sin``, ``cos``, ``asin`` and ``sqrt`` are numpy's; ``fmin``, ``fmax``, the
comparisons and ``if_else`` (CasADi's ``if_else_zero``) follow C's rules for NaN.
"""
from __future__ import annotations

from typing import Callable

import casadi as ca
import numpy as np

from hexa_sym.errors import InvalidOptionError

#: The instructions :func:`numpy_function` evaluates, by CasADi operation code.
_UNARY = {ca.OP_ASSIGN: lambda a: a, ca.OP_NEG: np.negative, ca.OP_SIN: np.sin, ca.OP_COS: np.cos,
          ca.OP_SQRT: np.sqrt, ca.OP_SQ: lambda a: a * a, ca.OP_TWICE: lambda a: a + a}
_UNARY.update({ca.OP_ASIN: np.arcsin, ca.OP_FABS: np.abs,
               ca.OP_NOT: lambda a: (a == 0).astype(float)})          # C's !a (NaN is true, so !NaN is 0)
_BINARY = {ca.OP_ADD: np.add, ca.OP_SUB: np.subtract, ca.OP_MUL: np.multiply, ca.OP_DIV: np.divide,
           ca.OP_FMIN: np.fmin, ca.OP_FMAX: np.fmax,                   # C's fmin/fmax (a NaN argument loses)
           ca.OP_LT: lambda a, b: (a < b).astype(float), ca.OP_LE: lambda a, b: (a <= b).astype(float),
           ca.OP_IF_ELSE_ZERO: lambda c, x: np.where(c != 0, x, 0.0)}  # C's c ? x : 0


def numpy_function(f: ca.Function) -> Callable[[np.ndarray], np.ndarray]:
    """A numpy evaluator of the one-input, one-output SX function ``f``.

    Parameters
    ----------
    f : casadi.Function
        An SX function of one dense column input (k,) and one dense column output (m,), built only from
        the operations of ``_UNARY`` and ``_BINARY`` (arithmetic, ``sin``, ``cos``, ``asin``, ``sqrt``,
        ``fabs``, ``fmin``, ``fmax``, ``<``, ``<=``, ``!`` and ``if_else``).

    Returns
    -------
    callable
        ``F(P)`` with P (n, k) -> (m, n): ``f`` applied to every row of P, as ``f(P.T)`` would give.

    Raises
    ------
    InvalidOptionError
        when ``f`` uses an operation outside that set (evaluate it with CasADi instead).
    """
    if f.n_in() != 1 or f.n_out() != 1:
        raise InvalidOptionError(f"numpy_function takes a function of one input and one output; "
                                 f"{f.name()} has {f.n_in()} and {f.n_out()}")
    program, n_work = [], 0
    for k in range(f.n_instructions()):
        op, i, o = f.instruction_id(k), f.instruction_input(k), f.instruction_output(k)
        if op not in (ca.OP_CONST, ca.OP_INPUT, ca.OP_OUTPUT) and op not in _UNARY and op not in _BINARY:
            raise InvalidOptionError(f"{f.name()} uses CasADi operation {op}, which numpy_function does not "
                                     f"evaluate; call the CasADi function instead")
        program.append((op, i, o, f.instruction_constant(k) if op == ca.OP_CONST else None))
        work = o if op == ca.OP_INPUT else i if op == ca.OP_OUTPUT else list(i) + list(o)   # work-vector slots
        n_work = max([n_work, *(j + 1 for j in work)])
    n_out = f.size1_out(0)

    def run(P: np.ndarray) -> np.ndarray:
        P = np.asarray(P, float)
        w = [None] * n_work
        out = np.zeros((n_out, len(P)))          # structural zeros stay 0
        with np.errstate(all="ignore"):
            for op, i, o, const in program:
                if op == ca.OP_CONST:
                    w[o[0]] = np.float64(const)      # broadcast
                elif op == ca.OP_INPUT:
                    w[o[0]] = P[:, i[1]]
                elif op == ca.OP_OUTPUT:
                    out[o[1]] = w[i[0]]
                elif op in _BINARY:
                    w[o[0]] = _BINARY[op](w[i[0]], w[i[1]])
                else:
                    w[o[0]] = _UNARY[op](w[i[0]])
        return out

    return run
