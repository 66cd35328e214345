"""Classical multiple-view constraints, each built from its own textbook formula, not from ``M``.

These are the references against which minors of ``M`` earn their names (issue 2, item 4):

* bilinear: the fundamental matrix by the determinant formula ``F_{ji} = (-1)^{i+j} det[~a^i; ~b^j]``
  (Hartley & Zisserman 2000, eq. (17.3)); compare (18);
* trilinear: the trifocal tensor ``T_i^{qr} = (-1)^{i+1} det[~a^i; b^q; c^r]`` (H&Z eq. (17.12)) and its
  incidence relations (H&Z Table 15.1): point-point-point (19), point-line-line (41), point-point-line,
  point-line-point, line-line-line (26);
* the rotation-only line constraint (25) as the 3x3 minor of the normal directions of ``N_l`` (13);
* four back-projected planes through one point: ``det[pi_a; pi_b; pi_c; pi_d] = 0`` (Sec. 3.3.1, Fig. 4);
* homography (46), (47) by back-projecting onto the plane and re-projecting.

A *plane set* of a view is the list of planes ``pi = r^T Pi_i`` that its feature defines: for a line,
``l_i^T Pi_i``; for a point, the three rows of ``hat(x_i) Pi_i`` (lines through ``x_i``).
"""
from __future__ import annotations

import itertools
from typing import Mapping

import sympy as sp

from sympy.polys.matrices import DomainMatrix

from .symbols import Camera, hat, reference_camera


def _det(M: sp.Matrix) -> sp.Expr:
    """Determinant in the polynomial domain of the entries (fast for symbolic cameras)."""
    return DomainMatrix.from_Matrix(M).det().as_expr() if M.free_symbols else M.det()


def _P(i: int, cams: Mapping[int, Camera]) -> sp.Matrix:
    return (reference_camera() if i == 1 else cams[i]).Pi


def _drop_row(P: sp.Matrix, k: int) -> sp.Matrix:
    return sp.Matrix.vstack(*[P.row(r) for r in range(3) if r != k])


def fundamental_matrix(a: sp.Matrix, b: sp.Matrix) -> sp.Matrix:
    """``F`` with ``x_b^T F x_a = 0`` for cameras ``a, b`` (H&Z eq. (17.3))."""
    F = sp.zeros(3, 3)
    for i in range(3):
        for j in range(3):
            F[j, i] = (-1) ** (i + j) * _det(sp.Matrix.vstack(_drop_row(a, i), _drop_row(b, j)))
    return F


def trifocal_tensor(a: sp.Matrix, b: sp.Matrix, c: sp.Matrix) -> list[sp.Matrix]:
    """``[T_1, T_2, T_3]`` with ``T_i[q, r] = (-1)^{i+1} det[~a^i; b^q; c^r]`` (H&Z eq. (17.12))."""
    return [sp.Matrix(3, 3, lambda q, r: (-1) ** i * sp.Matrix.vstack(_drop_row(a, i), b.row(q), c.row(r)).det(
        method="bareiss")) for i in range(3)]


def bilinear(xa, xb, a: sp.Matrix, b: sp.Matrix) -> list[sp.Expr]:
    """The epipolar constraint ``x_b^T F x_a`` (compare (18))."""
    return [sp.expand((sp.Matrix(xb).T * fundamental_matrix(a, b) * sp.Matrix(xa))[0])]


def trilinear(kinds: str, f1, f2, f3, a, b, c, T=None) -> list[sp.Expr]:
    """Trifocal incidence relations (H&Z Table 15.1) with the first view a point, or all three lines.

    ``kinds`` is e.g. ``'ppp'``, ``'pll'``, ``'ppl'``, ``'plp'`` or ``'lll'`` for views ``(a, b, c)``; ``T`` is
    ``trifocal_tensor(a, b, c)`` when the caller has it already.
    """
    T = trifocal_tensor(a, b, c) if T is None else T
    if kinds == "lll":
        t = sp.Matrix([(sp.Matrix(f2).T * T[k] * sp.Matrix(f3))[0] for k in range(3)])
        return [sp.expand(e) for e in hat(f1) * t]
    if kinds[0] != "p":
        raise ValueError("the first view of a trifocal relation must be a point unless all are lines")
    S = sum((f1[k] * T[k] for k in range(3)), sp.zeros(3, 3))
    left = hat(f2) if kinds[1] == "p" else sp.Matrix(f2).T
    right = hat(f3) if kinds[2] == "p" else sp.Matrix(f3)
    return [sp.expand(e) for e in left * S * right]


def line_rotation_constraint(l1, li, lj, Ri: sp.Matrix, Rj: sp.Matrix) -> list[sp.Expr]:
    """(25) as ``det[l_1, R_i^T l_i, R_j^T l_j]``: the direction part (first three columns) of ``N_l`` (13)."""
    return [sp.expand(sp.Matrix.hstack(sp.Matrix(l1), Ri.T * sp.Matrix(li), Rj.T * sp.Matrix(lj)).det())]


def plane_set(kind: str, f, P: sp.Matrix) -> list[sp.Matrix]:
    """Back-projected planes of a feature: ``l^T P`` for a line, rows of ``hat(x) P`` for a point."""
    if kind == "l":
        return [sp.Matrix(f).T * P]
    H = hat(f)
    return [H.row(r) * P for r in range(3)]


def concurrent_planes(kinds: str, feats: list, Ps: list[sp.Matrix]) -> list[sp.Expr]:
    """``det[pi_a; pi_b; pi_c; pi_d]`` over the plane sets of four views: the planes meet in a point."""
    sets = [plane_set(k, f, P) for k, f, P in zip(kinds, feats, Ps)]
    return [sp.expand(_det(sp.Matrix.vstack(*rows))) for rows in itertools.product(*sets)]


def concurrent_with_plane(kinds: str, feats: list, Ps: list[sp.Matrix], plane) -> list[sp.Expr]:
    """``det[pi_a; ...; pi]``: three planes taken from the features' plane sets (at least one from each
    view) and the scene plane ``pi`` meet in a point (the incidences of Sec. 3.3.3 without eliminating ``pi``)."""
    sets = [plane_set(k, f, P) for k, f, P in zip(kinds, feats, Ps)]
    pi = sp.Matrix(plane[0]).reshape(1, 3).row_join(sp.Matrix([[plane[1]]]))
    out = []
    for sizes in itertools.product(*[range(1, len(s) + 1) for s in sets]):
        if sum(sizes) != 3:
            continue
        for choice in itertools.product(*[itertools.combinations(s, n) for s, n in zip(sets, sizes)]):
            rows = [r for group in choice for r in group] + [pi]
            out.append(sp.expand(_det(sp.Matrix.vstack(*rows))))
    return out


def homography(kinds: str, f1, fi, Pi: sp.Matrix, plane) -> list[sp.Expr]:
    """Transfer through the plane ``pi``: ``X(w) = [pi^2 w; -pi^1 w]`` lies on ``pi`` and on the ray of ``w``
    (``w = x_1``, or ``w`` a column of ``hat(l_1)``); each constraint row ``r`` of view ``i`` gives
    ``r^T Pi_i X(w) = 0`` ((46) for two points, (47) for two lines, and a point of view 1 on the
    line of view ``i``). A line of view 1 with a point of view ``i`` is :func:`concurrent_with_plane`."""
    if kinds == "lp":
        raise ValueError("a line in view 1 and a point in view i is not a transfer; use concurrent_with_plane")
    pi1, pi2 = sp.Matrix(plane[0]).reshape(1, 3), plane[1]
    ws = [sp.Matrix(f1)] if kinds[0] == "p" else [hat(f1).col(k) for k in range(3)]
    rows = [hat(fi).row(r) for r in range(3)] if kinds[1] == "p" else [sp.Matrix(fi).T]
    out = []
    for w in ws:
        X = (pi2 * w).col_join(-(pi1 * w))
        out += [sp.expand((r * Pi * X)[0]) for r in rows]
    return out
