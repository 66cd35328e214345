"""Exact rational configurations, generic and degenerate, with near-degenerate families at distance ``eps``.

Every generator takes an integer ``seed`` (recorded in the evidence) and an exact ``eps`` (a
``sympy.Rational``; ``eps = 0`` is the degenerate configuration itself). Cameras are rational rotations
(integer quaternions) placed so that their centres ``o_i = -R_i^T T_i`` are where the configuration needs
them; ``o_1`` is the origin (eq. (15)).
"""
from __future__ import annotations

import random

import sympy as sp

from theory.scenes import Scene, plane_through, random_rotation, random_scene  # noqa: F401  (re-exported)
from theory.symbols import Camera, hat


def _vec(rng, k=3, lo=-9, hi=9):
    return sp.Matrix([rng.randint(lo, hi) for _ in range(k)])


def _nonzero(rng, k=3):
    while True:
        v = _vec(rng, k)
        if any(v):
            return v


def camera_at(centre: sp.Matrix, rng) -> Camera:
    """A camera with a random rational rotation and centre ``centre``: ``T = -R o``."""
    R = random_rotation(rng)
    return Camera(R, -R * centre)


def centre(cam: Camera) -> sp.Matrix:
    """``o_i = -R_i^{-1} T_i`` in the reference frame."""
    return -cam.R.inv() * cam.T


def images_of(sc: Scene, m: int | None = None) -> dict[int, sp.Matrix]:
    """The point images ``x_1 .. x_m`` of a scene."""
    return {i: sc.image(i) for i in range(1, (m or sc.m) + 1)}


def homog(v: sp.Matrix, w=1) -> sp.Matrix:
    return sp.Matrix(list(v) + [w])


def _valid(sc: Scene) -> bool:
    return all(any(sc.image(i)) for i in range(1, sc.m + 1))


def _scene(cams, X, V, rng, plane=False) -> Scene:
    sc = Scene(cams, X, V)
    if plane:
        sc.plane = plane_through(X, V, rng=rng)
    return sc


def point_on_baseline(m: int, seed: int, view: int = 2, eps=0) -> Scene:
    """The point on the line ``o_1 o_view`` (Cor. 1 (2), C09), moved by ``eps`` off it."""
    rng = random.Random(seed)
    while True:
        cams = {i: camera_at(_vec(rng), rng) for i in range(2, m + 1)}
        t = sp.Rational(rng.randint(2, 9), rng.randint(1, 3))
        X = homog(t * centre(cams[view]) + eps * _nonzero(rng))
        sc = _scene(cams, X, homog(_vec(rng)), rng)
        if _valid(sc) and any(centre(cams[view])):
            return sc


def collinear_centres(m: int, seed: int, point_on_line: bool = True, eps=0) -> Scene:
    """All centres on one line through ``o_1`` (Cor. 2); the point on it (moved by ``eps``) or off it."""
    rng = random.Random(seed)
    d = _nonzero(rng)
    cams = {}
    for i in range(2, m + 1):
        t = 0
        while t == 0:
            t = rng.randint(-5, 5)
        cams[i] = camera_at(t * d, rng)
    while True:
        base = sp.Rational(rng.randint(6, 11), 1) * d if point_on_line else _vec(rng)
        X = homog(base + eps * _nonzero(rng))
        sc = _scene(cams, X, homog(_vec(rng)), rng)
        if _valid(sc) and (point_on_line or hat(d) * base != sp.zeros(3, 1)):
            return sc


def coplanar_centres_line(m: int, seed: int, line_in_plane: bool = True, eps=0) -> Scene:
    """All centres on one plane through ``o_1`` and the line ``L`` on it (Cor. 4, Fig. 3); ``eps`` lifts ``L``."""
    rng = random.Random(seed)
    a, b = _nonzero(rng), _nonzero(rng)
    while hat(a) * b == sp.zeros(3, 1):
        b = _nonzero(rng)
    n = hat(a) * b
    while True:
        cams = {i: camera_at(rng.randint(-4, 4) * a + rng.randint(-4, 4) * b, rng) for i in range(2, m + 1)}
        X = rng.randint(-5, 5) * a + rng.randint(-5, 5) * b
        V = rng.randint(-5, 5) * a + rng.randint(-5, 5) * b
        if not line_in_plane:
            X = X + n
        X = X + eps * n
        sc = _scene(cams, homog(X), homog(V), rng)
        if _valid(sc) and all(any(sc.coimage(i)) for i in range(1, m + 1)) and all(any(centre(c)) for c in cams.values()):
            return sc


def lines_orthogonal_to_translation(m: int, seed: int) -> tuple[dict, dict]:
    """Random cameras and coimages with ``l_i^T T_i = 0`` for ``i >= 2`` that are not images of one line (C15)."""
    rng = random.Random(seed)
    sc = random_scene(m, seed)
    ls = {1: _nonzero(rng)}
    for i in range(2, m + 1):
        ls[i] = hat(sc.cams[i].T) * _nonzero(rng)
        while not any(ls[i]):
            ls[i] = hat(sc.cams[i].T) * _nonzero(rng)
    return sc.cams, ls


def lp_rank_one(m: int, seed: int, eps=0, centres_on_a_line: bool = True) -> tuple[Scene, sp.Matrix]:
    """Sec. 5.2 case (b) (Figs. 9-10, C32, C33). ``P0`` is the plane of ``o_1`` and ``l_1``; the point is the point
    at infinity of a direction ``d`` on ``P0``, so every ``R_i^{-1} x_i`` is parallel to ``d`` and orthogonal to
    ``l_1``; the centres ``o_2 .. o_m`` are on ``P0`` (``R_i^{-1} T_i`` orthogonal to ``l_1``). These are the
    paper's conditions. With ``centres_on_a_line`` the centres are also on one line ``ell`` parallel to ``d``
    (the condition the paper omits); the scene's line ``L`` is ``ell``. ``eps`` moves the last centre off ``P0``
    along ``l_1`` (the point stays on ``L``'s plane, so the incidence of (33) is kept).
    Returns the scene (``X = [d; 0]``, ``V`` a finite point of ``ell``) and ``l_1``."""
    rng = random.Random(seed)
    l1 = _nonzero(rng)
    a, b = sp.Matrix([l1.T]).nullspace()
    d = a + 2 * b
    q = 3 * a - b

    def on_plane():
        return rng.randint(-4, 4) * a + rng.randint(-4, 4) * b
    cams = {}
    for i in range(2, m + 1):
        while True:
            c = q + rng.randint(-5, 5) * d if centres_on_a_line else on_plane()
            if any(c) and all(c != centre(k) for k in cams.values()):
                break
        cams[i] = camera_at(c + (eps * l1 if i == m else 0 * l1), rng)
    sc = Scene(cams, homog(d, 0), homog(q))
    return sc, l1


def fig10_scene(seed: int, eps=0) -> tuple[Scene, sp.Matrix]:
    """(59), Fig. 10: views ``l p p p l``; views 2-4 as in :func:`lp_rank_one` with centres on ``ell``; ``L = ell``
    seen as a line in view 5 from a generic centre."""
    sc, l1 = lp_rank_one(4, seed, eps)
    rng = random.Random(seed + 1)
    sc.cams[5] = camera_at(_vec(rng) + sp.Matrix([20, 0, 0]), rng)
    return sc, l1


def fig8_scene(seed: int, eps=0) -> Scene:
    """(55), Fig. 8: six views ``p l l l p p``; all centres on a plane ``P0`` through ``o_1``; ``o_5``, ``o_6`` on the
    line ``o_1 p``; ``p`` and ``L`` on ``P0``. ``eps`` lifts ``p`` off ``P0``. ``X`` is ``p``, ``V`` spans ``L`` with ``p``."""
    rng = random.Random(seed)
    a, b = _nonzero(rng), _nonzero(rng)
    while hat(a) * b == sp.zeros(3, 1):
        b = _nonzero(rng)
    n = hat(a) * b
    p = 3 * a + 2 * b
    cams = {}
    for i in (2, 3, 4):
        cams[i] = camera_at(rng.randint(-4, 4) * a + rng.randint(-4, 4) * b + 0 * n, rng)
    for i, t in ((5, sp.Rational(1, 2)), (6, sp.Rational(-1, 3))):
        cams[i] = camera_at(t * p, rng)
    V = homog(-a + 5 * b)
    return Scene(cams, homog(p + eps * n), V)


def folded_sheet(seed: int, fold) -> tuple[dict, list[sp.Matrix]]:
    """Remark 1: the square ``A B C D`` (on the plane z = 6) folded along the diagonal ``A C``; ``fold`` is a
    rational rotation of ``D`` about ``AC`` given by an integer quaternion ``(w, k)`` about the diagonal axis
    (``(1, 0)`` is no fold). Returns random cameras and the four vertices."""
    from theory.scenes import quaternion_rotation
    rng = random.Random(seed)
    cams = {i: camera_at(_vec(rng, 3, -2, 2), rng) for i in (2, 3, 4)}
    A, B, C, D = (sp.Matrix(v) for v in ([0, 0, 6], [4, 0, 6], [4, 4, 6], [0, 4, 6]))
    axis = C - A
    w, k = fold
    Rf = quaternion_rotation(w, *(k * axis / 4))
    Dp = A + Rf * (D - A)
    return cams, [homog(A), homog(B), homog(C), homog(Dp)]
