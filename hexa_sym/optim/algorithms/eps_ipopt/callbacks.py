"""CasADi callbacks exposing slices of an :class:`~.engine.IndexEngine`'s output, with exact Jacobians."""
from __future__ import annotations

import casadi as ca
import numpy as np

from hexa_sym import interrupt
from hexa_sym.optim.algorithms.eps_ipopt.engine import IndexEngine

__all__ = ["EngineCallback"]


class _JacobianCallback(ca.Callback):
    """Jacobian of :class:`EngineCallback`: inputs (u, nominal output), output (size × n_var)."""

    def __init__(self, name: str, parent: "EngineCallback", opts: dict):
        ca.Callback.__init__(self)
        self.parent = parent
        self.construct(name, opts)

    def get_n_in(self):
        return 2

    def get_n_out(self):
        return 1

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(self.parent.engine.n_var, 1) if i == 0 else ca.Sparsity(self.parent.size, 1)

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(self.parent.size, self.parent.engine.n_var)

    def eval(self, arg):
        if interrupt.requested():        # Ctrl-C: no more work, the iteration callback stops IPOPT
            return [ca.DM.zeros(self.parent.size, self.parent.engine.n_var)]
        _, J = self.parent.engine.values_and_jacobian(np.asarray(arg[0]).ravel())
        return [ca.DM(J[self.parent.part])]


class EngineCallback(ca.Callback):
    """u (n_var) → one slice of the engine's output (:meth:`IndexEngine.slices`), with an exact Jacobian.

    The NLP uses one callback per slice, so that CasADi converts (and IPOPT sees) only what a solve
    needs: the η slice alone when no per-pose row is imposed.
    """

    def __init__(self, name: str, engine: IndexEngine, part: str = "eta", opts: dict | None = None):
        ca.Callback.__init__(self)
        self.engine = engine
        self.part = engine.slices()[part]
        self.size = self.part.stop - self.part.start
        self._jac = None          # keep the Jacobian callback alive as long as this one
        self.construct(name, opts or {})

    def get_n_in(self):
        return 1

    def get_n_out(self):
        return 1

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(self.engine.n_var, 1)

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(self.size, 1)

    def eval(self, arg):
        if interrupt.requested():
            return [ca.DM.zeros(self.size, 1)]
        return [ca.DM(self.engine.values(np.asarray(arg[0]).ravel())[self.part])]

    def has_jacobian(self):
        return True

    def get_jacobian(self, name, inames, onames, opts):
        self._jac = _JacobianCallback(name, self, opts)
        return self._jac
