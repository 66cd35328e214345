"""The matrix manipulations of the proofs of Lemmas 1-4 as symbolic identities.

Each function builds both sides from the definitions in :mod:`theory.matrices` with fully symbolic
cameras and features and returns ``{step: bool}``; a step is ``True`` when ``lhs - rhs`` simplifies
to the zero matrix (a polynomial or rational-function identity in all the symbols).
"""
from __future__ import annotations

import sympy as sp

from .matrices import M_l, M_lp, M_p, M_pl, N_l, N_p
from .symbols import hat, line_coimage, point_image, symbolic_cameras


def is_zero(A: sp.Matrix) -> bool:
    return all(sp.cancel(sp.together(e)) == 0 for e in A)


def homogeneous_point(name: str = "X") -> sp.Matrix:
    """A symbolic homogeneous point ``[X1, X2, X3, X4]`` (``X4 = 0`` is a point at infinity)."""
    return sp.Matrix(sp.symbols(f"{name}1:5"))


def images_of(X: sp.Matrix, cams, m: int, lam=None) -> dict[int, sp.Matrix]:
    """``x_i = Pi_i X / lambda_i`` (8) with symbolic depths ``lambda_i``."""
    lam = lam or sp.symbols(f"lambda1:{m + 1}")
    out = {1: X[:3, :] / lam[0]}
    for i in range(2, m + 1):
        out[i] = cams[i].Pi * X / lam[i - 1]
    return out


def coimages_of(Xo: sp.Matrix, v: sp.Matrix, cams, m: int) -> dict[int, sp.Matrix]:
    """``l_i = (Pi_i X_o) x (Pi_i v)``: the coimage of the line through ``X_o`` with direction ``v`` (9)."""
    def Pi(i):
        return sp.eye(3).row_join(sp.zeros(3, 1)) if i == 1 else cams[i].Pi
    return {i: hat(Pi(i) * Xo) * (Pi(i) * v) for i in range(1, m + 1)}


def np_kernel(m: int) -> dict[str, bool]:
    """C01: ``N_p u = 0`` for ``u = [X; -lambda_1 .. -lambda_m]`` (11), (12)."""
    cams = symbolic_cameras(m)
    X = homogeneous_point()
    lam = sp.symbols(f"lambda1:{m + 1}")
    u = X.col_join(sp.Matrix([-l for l in lam]))
    return {"N_p u = 0": is_zero(N_p(images_of(X, cams, m, lam), cams) * u)}


def nl_kernel(m: int) -> dict[str, bool]:
    """C02: ``N_l X_o = N_l v = 0`` (13), (14), for ``X_o`` finite or not and ``v = [v; 0]``."""
    cams = symbolic_cameras(m)
    Xo = homogeneous_point("Xo")
    v = sp.Matrix(list(sp.symbols("v1:4")) + [0])
    N = N_l(coimages_of(Xo, v, cams, m), cams)
    return {"N_l X_o = 0": is_zero(N * Xo), "N_l v = 0": is_zero(N * v)}


def lemma1_steps(m: int) -> dict[str, bool]:
    """C03: the steps of Lemma 1's proof for symbolic ``x_i`` (no incidence assumed).

    1. ``N_p E = [[I, 0], [R_i, N'_p]]`` for the column operation ``E`` that replaces the ``x_1`` column by
       ``[I; R_i] x_1 - [x_1; 0]`` (the matrix displayed after (15)); ``det E = -1``.
    2. ``D_p N'_p`` equals the displayed matrix with rows ``x_i^T T_i, x_i^T R_i x_1, x_i^T x_i`` and
       ``hat(x_i) T_i, hat(x_i) R_i x_1, 0``.
    3. ``D_i^T D_i = (x_i^T x_i) I_3`` for each block ``D_i = [x_i^T; hat(x_i)]`` of ``D_p``: full rank 3(m-1)
       exactly when every ``x_i^T x_i != 0`` (for real images: ``x_i != 0``).
    4. Column operations ``F`` (invertible when ``x_i^T x_i != 0``) bring ``D_p N'_p`` to the block form
       ``[[0, diag(x_i^T x_i)], [M'_p, 0]]`` with ``M'_p`` a row permutation of ``M_p`` (16) with columns swapped:
       hence ``rank N_p = 3 + (m - 1) + rank M_p`` (17).
    """
    cams = symbolic_cameras(m)
    xs = {i: point_image(i) for i in range(1, m + 1)}
    N = N_p(xs, cams)
    n = m + 4
    E = sp.eye(n)
    E[0:3, 4] = xs[1]
    E[4, 4] = -1
    lower = sp.Matrix.vstack(*[cams[i].T.row_join(cams[i].R * xs[1]) for i in range(2, m + 1)])
    xcols = sp.zeros(3 * (m - 1), m - 1)
    for i in range(2, m + 1):
        xcols[3 * (i - 2):3 * (i - 1), i - 2] = xs[i]
    Np_prime = lower.row_join(xcols)
    R_stack = sp.Matrix.vstack(*[cams[i].R for i in range(2, m + 1)])
    displayed = sp.Matrix.vstack(sp.eye(3).row_join(sp.zeros(3, m + 1)), R_stack.row_join(Np_prime))
    steps = {"column manipulation N_p E": is_zero(N * E - displayed), "det E = -1": E.det() == -1}
    Dp = sp.diag(*[sp.Matrix.vstack(xs[i].T, hat(xs[i])) for i in range(2, m + 1)])
    rows = []
    for k, i in enumerate(range(2, m + 1)):
        xi, R, T = xs[i], cams[i].R, cams[i].T
        top = sp.zeros(1, m + 1)
        top[0, 0], top[0, 1], top[0, 2 + k] = (xi.T * T)[0], (xi.T * R * xs[1])[0], (xi.T * xi)[0]
        rows += [top, (hat(xi) * T).row_join(hat(xi) * R * xs[1]).row_join(sp.zeros(3, m - 1))]
    steps["D_p N'_p displayed"] = is_zero(Dp * Np_prime - sp.Matrix.vstack(*rows))
    steps["D_i^T D_i = (x_i^T x_i) I"] = all(
        is_zero(sp.Matrix.vstack(xs[i].T, hat(xs[i])).T * sp.Matrix.vstack(xs[i].T, hat(xs[i]))
                - (xs[i].T * xs[i])[0] * sp.eye(3)) for i in range(2, m + 1))
    F = sp.eye(m + 1)
    for k, i in enumerate(range(2, m + 1)):
        nrm = (xs[i].T * xs[i])[0]
        F[2 + k, 0] = -(xs[i].T * cams[i].T)[0] / nrm
        F[2 + k, 1] = -(xs[i].T * cams[i].R * xs[1])[0] / nrm
    reduced = (Dp * Np_prime) * F
    perm_top = sp.Matrix.vstack(*[reduced.row(4 * k) for k in range(m - 1)])
    perm_rest = sp.Matrix.vstack(*[reduced.row(4 * k + r) for k in range(m - 1) for r in (1, 2, 3)])
    Mp = M_p(xs, cams)
    steps["block form after F"] = (is_zero(perm_top[:, :2]) and is_zero(perm_rest[:, 2:])
                                   and is_zero(perm_rest[:, :2] - Mp[:, [1, 0]])
                                   and is_zero(perm_top[:, 2:] - sp.diag(*[(xs[i].T * xs[i])[0] for i in range(2, m + 1)])))
    return steps


def lemma2_steps(m: int) -> dict[str, bool]:
    """C11: ``N_l D_l = N'_l`` (21)-(22); ``D_l D_l^T = diag((l_1^T l_1) I_3, 1)`` so rank ``D_l`` = 4 iff
    ``l_1 != 0``; and a row operation clears ``l_i^T R_i l_1`` against ``l_1^T l_1``, leaving ``M_l`` (23):
    ``rank N_l = 1 + rank M_l`` (24)."""
    cams = symbolic_cameras(m)
    ls = {i: line_coimage(i) for i in range(1, m + 1)}
    l1 = ls[1]
    Dl = hat(l1).row_join(l1).row_join(sp.zeros(3, 1)).col_join(sp.Matrix([[0, 0, 0, 0, 1]]))
    Nl = N_l(ls, cams)
    rows = [sp.zeros(1, 3).row_join(sp.Matrix([[(l1.T * l1)[0], 0]]))]
    for i in range(2, m + 1):
        li, R, T = ls[i], cams[i].R, cams[i].T
        rows.append((li.T * R * hat(l1)).row_join(li.T * R * l1).row_join(li.T * T))
    Nl_prime = sp.Matrix.vstack(*rows)
    nrm = (l1.T * l1)[0]
    steps = {
        "N_l D_l = N'_l (22)": is_zero(Nl * Dl - Nl_prime),
        "D_l D_l^T = diag(|l_1|^2 I, 1)": is_zero(Dl * Dl.T - sp.diag(nrm * sp.eye(3), 1)),
    }
    reduced = Nl_prime.copy()
    for r in range(1, m):
        reduced[r, :] = reduced[r, :] - reduced[r, 3] / nrm * reduced[0, :]
    Ml = M_l(ls, cams)
    steps["row operation leaves [0, |l_1|^2, 0; M_l]"] = bool(
        is_zero(reduced[1:, 3]) and is_zero(reduced[1:, [0, 1, 2, 4]] - Ml))
    return steps


def lemma3_steps(m: int) -> dict[str, bool]:
    """C17: (27)-(33). ``D'_l N_p`` is (28); ``D'_l^T D'_l = diag((l_1^T l_1) I_3, I)`` (rank 3m iff ``l_1 != 0``);
    ``N''_p`` (30) times (31) is (32); ``M_lp`` (33) is its lower-right sub-matrix; and ``D'_p`` has
    ``D'_p^T D'_p = diag(I_4, (x_i^T x_i) I_3)`` so it does not change ranks. Incidence ``l_1^T x_1 = 0`` is used
    in (28) (``l_1^T x_1`` appears as its entry), so ``x_1 = hat(l_1) w`` is substituted."""
    cams = symbolic_cameras(m)
    l1 = line_coimage(1)
    w = sp.Matrix(sp.symbols("w1:4"))
    xs = {1: hat(l1) * w, **{i: point_image(i) for i in range(2, m + 1)}}
    Dl = sp.diag(l1.T.col_join(hat(l1)), sp.eye(3 * (m - 1)))
    N = N_p(xs, cams)
    top = l1.T.row_join(sp.zeros(1, m + 1))
    second = hat(l1).row_join(sp.zeros(3, 1)).row_join(hat(l1) * xs[1]).row_join(sp.zeros(3, m - 1))
    steps = {"l_1^T x_1 = 0 after substitution": is_zero(l1.T * xs[1]),
             "D'_l N_p = (28)": is_zero((Dl * N)[:4, :] - top.col_join(second)) and is_zero((Dl * N)[4:, :] - N[3:, :]),
             "D'_l^T D'_l = diag(|l_1|^2 I, I)": is_zero(Dl.T * Dl - sp.diag((l1.T * l1)[0] * sp.eye(3), sp.eye(3 * (m - 1))))}
    Dp_blocks = [sp.eye(4)] + [hat(xs[i]).col_join(xs[i].T) for i in range(2, m + 1)]
    Dpp = sp.diag(*Dp_blocks)
    steps["D'_p^T D'_p = diag(I_4, |x_i|^2 I)"] = is_zero(
        Dpp.T * Dpp - sp.diag(sp.eye(4), *[(xs[i].T * xs[i])[0] * sp.eye(3) for i in range(2, m + 1)]))
    Npp = sp.Matrix.vstack(l1.T.row_join(sp.zeros(1, 1)),
                           *[(hat(xs[i]) * cams[i].R).row_join(hat(xs[i]) * cams[i].T) for i in range(2, m + 1)])
    right = l1.row_join(hat(l1)).row_join(sp.zeros(3, 1)).col_join(sp.Matrix([[0, 0, 0, 0, 1]]))
    rows32 = [sp.Matrix([[(l1.T * l1)[0], 0, 0, 0, 0]])]
    for i in range(2, m + 1):
        xh, R, T = hat(xs[i]), cams[i].R, cams[i].T
        rows32.append((xh * R * l1).row_join(xh * R * hat(l1)).row_join(xh * T))
    P32 = sp.Matrix.vstack(*rows32)
    steps["N''_p (31) = (32)"] = is_zero(Npp * right - P32)
    steps["M_lp (33) is the sub-matrix of (32)"] = is_zero(P32[1:, 1:] - M_lp(l1, xs, cams))
    return steps


def lemma4_steps(m: int) -> dict[str, bool]:
    """C20: (37)-(39). For lines through ``x_i`` (``l_i = hat(x_i) a_i``) the vector
    ``u_i = hat(x_i) l_i / (x_i^T x_i)`` solves ``hat(x_i)^T u_i = l_i``; then ``u_i^T`` times block ``i`` of
    ``M_p`` is row ``i`` of ``M_pl`` (38), (39), so ``rank M_pl <= rank M_p``.

    (38) as printed has ``l_m^T hat(x_m) T_m`` in its last entry; the identity holds with ``l_m^T T_m``,
    as in (39); this function checks the corrected form and that the printed one is not an identity.
    """
    cams = symbolic_cameras(m)
    xs = {i: point_image(i) for i in range(1, m + 1)}
    a = {i: sp.Matrix(sp.symbols(f"a{i}_1:4")) for i in range(2, m + 1)}
    ls = {i: hat(xs[i]) * a[i] for i in range(2, m + 1)}
    Mp = M_p(xs, cams)
    Mpl = M_pl(xs[1], ls, cams)
    steps = {"l_i^T x_i = 0": all(is_zero(ls[i].T * xs[i]) for i in ls)}
    ok_u = ok_rows = True
    printed_differs = False
    for k, i in enumerate(range(2, m + 1)):
        u = hat(xs[i]) * ls[i] / (xs[i].T * xs[i])[0]
        ok_u &= is_zero(hat(xs[i]).T * u - ls[i])
        ok_rows &= is_zero(u.T * Mp[3 * k:3 * k + 3, :] - Mpl[k, :])
        printed = (ls[i].T * hat(xs[i]) * cams[i].T)[0]
        printed_differs |= not is_zero(sp.Matrix([Mpl[k, 1] - printed]))
    steps["hat(x_i)^T u_i = l_i"] = ok_u
    steps["u_i^T (block i of M_p) = row i of M_pl (38)"] = ok_rows
    steps["(38) as printed (l_m^T hat(x_m) T_m) differs from (39)"] = printed_differs
    return steps
