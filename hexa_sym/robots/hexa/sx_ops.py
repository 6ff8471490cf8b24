"""Small CasADi SX building blocks of the Hexa's symbolic model: skew matrices, a multiplication-friendly
reciprocal, a branch-free QR solve and symmetric assembly from an upper triangle."""
from __future__ import annotations

import casadi as ca


def skew(v):
    """[v ×] (3×3 SX) of a 3-vector."""
    return ca.vertcat(ca.horzcat(0, -v[2], v[1]), ca.horzcat(v[2], 0, -v[0]), ca.horzcat(-v[1], v[0], 0))


def recip(y):
    """1/y as a node that products keep as a product (CasADi rewrites x·(1/y) into the slower x/y)."""
    return 0.5 * (2 / y)


def qr_solve(A: ca.SX, B: ca.SX) -> ca.SX:
    """A⁻¹ B for a square dense A by Householder QR without pivoting (backward stable, no branches).

    Reflector k maps column k of the active block to R_kk e_k with R_kk = −sign(a_kk)‖·‖ (``copysign``
    picks the sign that avoids cancellation). It is applied as x ← x + τ' (v̂ᵀx) v̂ with v̂ = −v,
    v = [1, tail/v_0] (v_0 = a_kk − R_kk), τ' = −τ = v_0/R_kk. Then back-substitution with R; each
    1/R_kk is formed once and multiplied.
    """
    n, nb = A.shape[0], B.shape[1]
    a = [[A[r, c] for c in range(n)] for r in range(n)]
    b = [[B[r, c] for c in range(nb)] for r in range(n)]
    iR = []
    for k in range(n - 1):
        x0 = a[k][k]
        tail = [a[r][k] for r in range(k + 1, n)]
        sig = tail[0] * tail[0]
        for t in tail[1:]:
            sig = sig + t * t
        cs = ca.copysign(ca.sqrt(x0 * x0 + sig), x0)     # R_kk = −cs
        v0 = x0 + cs                                      # |v0| = |x0| + ‖x‖: no cancellation
        iR.append(-1 / cs)                                # 1/R_kk
        niv0 = -1 / v0
        vh = [t * niv0 for t in tail]                     # v̂ = −v, v̂_0 = −1
        taup = v0 * iR[k]                                 # τ' = −(‖x‖ + |x0|)/‖x‖
        for mat, cols in ((a, range(k + 1, n)), (b, range(nb))):
            for c in cols:
                s = vh[0] * mat[k + 1][c]
                for r in range(k + 2, n):
                    s = s + vh[r - k - 1] * mat[r][c]
                s = (s - mat[k][c]) * taup
                mat[k][c] = mat[k][c] - s
                for r in range(k + 1, n):
                    mat[r][c] = mat[r][c] + s * vh[r - k - 1]
    iR.append(recip(a[n - 1][n - 1]))
    X = [[None] * nb for _ in range(n)]
    for c in range(nb):
        for k in reversed(range(n)):
            s = b[k][c]
            for j in range(k + 1, n):
                s = s - a[k][j] * X[j][c]
            X[k][c] = s * iR[k]
    return ca.vertcat(*[ca.horzcat(*row) for row in X])


def sym_from_upper(up: dict, n: int) -> ca.SX:
    """Dense symmetric n×n SX from its upper-triangle entries ``up[(r, c)]`` (r ≤ c; missing = 0)."""
    rows = [[up.get((min(r, c), max(r, c)), 0) for c in range(n)] for r in range(n)]
    return ca.vertcat(*[ca.horzcat(*row) for row in rows])
