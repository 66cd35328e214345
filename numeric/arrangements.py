"""Camera arrangements for the ideal catalogue, exact, reproducible from a seed.

* ``generic``: random rotations (integer quaternions) and translations;
* ``collinear``: every centre on one line through ``o_1`` (Cor. 2's degenerate motion);
* ``three-collinear``: ``o_1, o_2, o_3`` on one line, the other centres generic (needs m >= 3);
* ``coplanar``: every centre on one plane through ``o_1`` (Cor. 4);
* ``affine``: generic centres, ``R_i`` a random invertible integer matrix, not a rotation (footnote 6: ``K R``).

Each arrangement also draws a plane ``pi X = 0`` with ``pi^2 != 0`` (not through ``o_1``) for the plane families.
"""
from __future__ import annotations

import sympy as sp

from theory.symbols import Camera, hat

from .configurations import camera_at
from .draws import ExactDraw

ARRANGEMENTS = ("generic", "collinear", "three-collinear", "coplanar", "affine")
MIN_VIEWS = {"three-collinear": 3}


class ArrangementError(ValueError):
    pass


def cameras(name: str, m: int, seed: int) -> tuple[dict[int, Camera], tuple[sp.Matrix, sp.Expr]]:
    """Cameras ``2..m`` and a plane ``(pi^1, pi^2)`` for the arrangement ``name``."""
    if name not in ARRANGEMENTS:
        raise ArrangementError(f"unknown camera arrangement {name!r}; choose from {', '.join(ARRANGEMENTS)}")
    if m < MIN_VIEWS.get(name, 2):
        raise ArrangementError(f"{name} needs at least {MIN_VIEWS[name]} views")
    draw = ExactDraw(seed)
    views = range(2, m + 1)
    if name == "generic":
        cams = {i: Camera(draw.rotation(), draw.vec()) for i in views}
    elif name == "affine":
        cams = {i: Camera(draw.matrix(), draw.vec()) for i in views}
    elif name in ("collinear", "three-collinear"):
        d = draw.nonzero()
        on_line = views if name == "collinear" else (2, 3)
        used: set = set()
        cams = {}
        for i in views:
            if i in on_line:
                t = draw.nonzero_number()
                while t in used:
                    t = draw.nonzero_number()
                used.add(t)
                cams[i] = camera_at(t * d, draw)
            else:
                cams[i] = camera_at(draw.nonzero(), draw)
    else:
        a = draw.nonzero()
        b = draw.nonzero()
        while hat(a) * b == sp.zeros(3, 1):
            b = draw.nonzero()
        cams = {}
        for i in views:
            c = sp.zeros(3, 1)
            while c == sp.zeros(3, 1) or any(c == cams_c for cams_c in _centres(cams)):
                c = draw.number(-4, 4) * a + draw.number(-4, 4) * b
            cams[i] = camera_at(c, draw)
    plane = (draw.nonzero().T, draw.nonzero_number())
    return cams, plane


def _centres(cams):
    return [-c.R.inv() * c.T for c in cams.values()]
