"""Feature families for the ideal catalogue: the parametrised variety, the multiple-view matrix, the classical constraints.

Each family fixes what the 3-D feature is and what each view observes. Its variety is parametrised over QQ by
a point ``X = [a; 1]`` (or a point of a known plane, ``X = B u``) and line directions, and observed through integer
cameras ``Pi_i = [R_i, T_i]`` (a camera scaled by a constant is the same camera; view 1 is ``[I, 0]``, (15)):

* ``points``: ``x_i = Pi_i X``; matrix ``M_p`` (16), rank <= 1;
* ``lines``: one line ``L = X + t [b; 0]``, ``l_i = (Pi_i X) x (R_i b)``; ``M_l`` (23), rank <= 1;
* ``point-on-line`` and ``mixed``: Theorem 1's feature, a point ``p`` on a line ``L``; a pattern (one letter a view)
  says which view sees the point and which the line; ``M`` (50) with Theorem 1's bound (51)/(52). ``point-on-line``
  has exactly one line view (``M_lp`` (33) when it is view 1); ``mixed`` has at least two of each;
* ``lines-through-point``: every view sees its own line through one point (Fig. 4); ``M_l`` with rank <= 2
  (planes through a point: ``rank N_l <= 3``);
* ``point-and-lines``: the point in view 1 and a line through it in each other view; ``M_pl`` (39), rank <= 1;
* ``coplanar-points`` / ``coplanar-lines``: a point / a line on a known plane ``pi``; ``M_p`` / ``M_l`` with the
  plane row (44), rank <= 1; classical constraints include the homographies (46), (47);
* ``coplanar-4-points``: four points on a common, unknown plane, all seen in every view; ``M~_pl`` (49) from the
  virtual features (48), rank <= 1. Its minors are multilinear in the eight images of two views (one degree per
  *feature* image), so this family is graded per feature image, and it is computed for m = 2 only;
* ``corner``: a point and three lines (edges) through it, all seen in every view (60); ``M^j``, rank <= 1.
* ``point-with-line``: a point and one line through it, both seen in every view (the joint image of a point-line
  incidence); ``M^j`` (60) with one line, rank <= 1.
* ``lines-through-seen-point``: every view sees its own line through one point (as ``lines-through-point``) and
  the views whose letter is ``b`` see the point too (``l``: the line only); the reference view 1 sees it. ``M^j``
  (60) with the point rows ``hat(x_i) [R_i x_1, T_i]`` only in the ``b`` views (in the others the rows of (39)),
  rank <= 1.
  With several features in one view each image gets its own scale parameter, so that a polynomial homogeneous in
  each view's variables vanishes on the variety only if it does for every rescaling of every feature.

Classical constraints are built by their own formulas (:mod:`theory.classical`) for every subset of at most four
views and every choice of one feature per view: the epipolar constraint (18), trifocal incidences (19), (26), (41)
and (25), four concurrent back-projected planes (quadrilinear), homographies for plane families and, for several
features in one view, the incidence ``l^T x = 0``. A candidate is kept only if it vanishes on the variety exactly,
so the list is "every constraint of these shapes that the family satisfies".
"""
from __future__ import annotations

import dataclasses

import itertools
from dataclasses import dataclass
from math import lcm

import flint
import sympy as sp
from sympy.polys.matrices import DomainMatrix
from sympy.polys.rings import PolyElement, ring

from . import classical
from .matrices import M_corner, M_l, M_p, M_pl, M_seen_point, M_tilde_pl, pattern_matrix
from .minors import minors
from .patterns import Pattern
from .pieces import Poly, Variety, poly_multidegree
from .symbols import Camera, hat, line_coimage, point_image, reference_camera

FAMILIES = ("points", "lines", "point-on-line", "mixed", "lines-through-point", "point-and-lines",
            "coplanar-points", "coplanar-lines", "coplanar-4-points", "corner", "point-with-line",
            "lines-through-seen-point")
PER_FEATURE = ("coplanar-4-points",)  # graded by feature image, not by view
PLANE_FAMILIES = ("coplanar-points", "coplanar-lines")


class FamilyError(ValueError):
    """A family that does not exist or does not apply to this many views."""


def patterns(family: str, m: int) -> list[str | None]:
    """The patterns (one letter a view) a family takes at ``m`` views; ``[None]`` for unpatterned families."""
    if family == "point-on-line":
        return ["p" * k + "l" + "p" * (m - k - 1) for k in range(m)]
    if family == "mixed":
        return ["".join(t) for t in itertools.product("pl", repeat=m) if 2 <= t.count("l") <= m - 1]
    if family == "coplanar-4-points" and m != 2:
        return []
    if family == "lines-through-seen-point":
        return ["b" + "".join(t) for t in itertools.product("bl", repeat=m - 1)]
    if family not in FAMILIES:
        raise FamilyError(f"unknown family {family!r}; choose from {', '.join(FAMILIES)}")
    return [None]


def _features(family: str, pattern: str | None, m: int) -> dict[int, list[tuple[str, object]]]:
    """Per view: ``(kind, line id)``; the line id names the 3-D line (``'L'`` shared, ``('c', i)`` own, ``('e', k)``)."""
    if family == "points" or family == "coplanar-points":
        return {i: [("p", None)] for i in range(1, m + 1)}
    if family in ("lines", "coplanar-lines"):
        return {i: [("l", "L")] for i in range(1, m + 1)}
    if family in ("point-on-line", "mixed"):
        return {i: [(ch, "L" if ch == "l" else None)] for i, ch in enumerate(pattern, start=1)}
    if family == "lines-through-point":
        return {i: [("l", ("c", i))] for i in range(1, m + 1)}
    if family == "point-and-lines":
        return {1: [("p", None)], **{i: [("l", ("c", i))] for i in range(2, m + 1)}}
    if family == "corner":
        return {i: [("p", None)] + [("l", ("e", k)) for k in (1, 2, 3)] for i in range(1, m + 1)}
    if family == "point-with-line":
        return {i: [("p", None), ("l", ("e", 1))] for i in range(1, m + 1)}
    if family == "lines-through-seen-point":
        return {i: ([("p", None)] if ch == "b" else []) + [("l", ("c", i))] for i, ch in enumerate(pattern, start=1)}
    if family == "coplanar-4-points":
        return {i: [("p", k) for k in range(4)] for i in range(1, m + 1)}
    raise FamilyError(f"unknown family {family!r}")


def group_sizes(family: str, m: int, pattern: str | None = None) -> list[int]:
    """The sizes of the variable groups of :func:`build`'s instance without building it: three coordinates per
    feature image, grouped by view (by feature image for ``PER_FEATURE`` families)."""
    feats = _features(family, pattern, m)
    if family in PER_FEATURE:
        return [3 for i in range(1, m + 1) for _ in feats[i]]
    return [3 * len(feats[i]) for i in range(1, m + 1)]


def integer_cameras(cams: dict[int, Camera]) -> dict[int, Camera]:
    """Each ``Pi_i`` times the lcm of its denominators: the same projective camera, integer entries."""
    out = {}
    for i, c in cams.items():
        P = sp.Matrix(c.Pi)
        s = lcm(*(sp.Rational(v).q for v in P))
        P = P * s
        out[i] = Camera(P[:, :3], P[:, 3])
    return out


def plane_basis(plane) -> sp.Matrix:
    """An integer 4x3 ``B`` with ``pi B = 0``, columns spanning the plane."""
    pi = sp.Matrix(plane[0]).reshape(1, 3).row_join(sp.Matrix([[plane[1]]]))
    cols = pi.nullspace()
    return sp.Matrix.hstack(*[c * lcm(*(sp.Rational(v).q for v in c)) for c in cols])


@dataclass
class Instance:
    """One family at one camera arrangement and view count: everything the catalogue needs."""
    family: str
    pattern: str | None
    m: int
    symbols: list[sp.Symbol]
    groups: list[list[int]]
    variety: Variety
    images: dict  # symbol -> sympy expression in the parameters (for certificates)
    params: list[sp.Symbol]
    matrix: sp.Matrix
    rank_bound: int
    minors: list[Poly]
    classical: dict[int, list[Poly]]  # number of views involved -> constraints
    determinantal: dict = dataclasses.field(default_factory=dict)  # the literature's generator sets, by name

    @property
    def label(self) -> str:
        return self.family if self.pattern is None else f"{self.family}:{self.pattern}"


def build(family: str, m: int, cams: dict[int, Camera], plane=None, pattern: str | None = None,
          max_monomials: int | None = None) -> Instance:
    """The instance of ``family`` (with ``pattern`` for patterned families) at ``m`` views and cameras ``cams``;
    classical constraints on view subsets whose multilinear piece exceeds ``max_monomials`` are not built."""
    if m < 2:
        raise FamilyError("a family needs at least two views")
    if pattern is not None and (len(pattern) != m or pattern not in patterns(family, m)):
        raise FamilyError(f"pattern {pattern!r} is not a {family} pattern for {m} views")
    if family in PLANE_FAMILIES and plane is None:
        raise FamilyError(f"{family} needs a plane")
    cams = integer_cameras(cams)
    feats = _features(family, pattern, m)
    P = {1: reference_camera().Pi, **{i: cams[i].Pi for i in range(2, m + 1)}}
    params, X, directions, second = _parameters(family, feats, plane)
    points4 = _four_coplanar(params) if family == "coplanar-4-points" else None

    symbols, groups, images, vecs = [], [], {}, {}
    for i in range(1, m + 1):
        group, npts, nlines = [], 0, 0
        for kind, lid in feats[i]:
            if kind == "p":
                npts += 1
                sym = point_image(i, npts)
                value = P[i] * (X if lid is None else points4[lid])
            else:
                nlines += 1
                sym = line_coimage(i, nlines)
                value = (P[i] * X).cross(P[i] * second) if second is not None else \
                    (P[i] * X).cross(P[i][:, :3] * directions[lid])
            vecs[(i, kind, npts if kind == "p" else nlines)] = sym
            if family in PER_FEATURE:
                groups.append([])
            if len(feats[i]) > 1 and family not in PER_FEATURE:  # each image its own scale (a product of P^2s)
                scale = sp.Symbol(f"s{i}_{kind}{npts if kind == 'p' else nlines}")
                params.append(scale)
                value = scale * value
            for s, v in zip(sym, value):
                (groups[-1] if family in PER_FEATURE else group).append(len(symbols))
                symbols.append(s)
                images[s] = sp.expand(v)
        if family not in PER_FEATURE:
            groups.append(group)

    ctx = flint.fmpz_mpoly_ctx.get(tuple(str(p) for p in params), "lex")
    variety = Variety([ctx.from_dict(_ints(sp.Poly(images[s], *params).as_dict())) for s in symbols], groups)
    R, *_ = ring([s.name for s in symbols], sp.ZZ)
    matrix, rank_bound = _matrix(family, pattern, feats, vecs, cams, plane, m)
    minor_polys = [dict(mn.poly.items()) for mn in minors(matrix, rank_bound + 1, m, (R, None))]
    inst = Instance(family, pattern, m, symbols, groups, variety, images, params, matrix, rank_bound,
                    [_ints(f) for f in minor_polys], {})
    inst.classical = _classical(inst, feats, vecs, P, plane, R, max_monomials)
    inst.determinantal = _determinantal(inst, vecs, P, R, feats)
    return inst


def _determinantal(inst: Instance, vecs, P, R, feats) -> dict[str, list[Poly]]:
    """The literature's determinantal generators, wherever the family has their feature:

    * ``k-focal``: the point ``X`` seen in the views ``S`` (at least two): for every ``k = 2, 3, 4`` of them, the
      maximal minors ((4 + k) x (4 + k)) of the ``3k x (4 + k)`` matrix ``[P_i | x_i e_i^T]`` (the rows of N_p
      (14) for those views): the bifocal, trifocal and quadrifocal constraints of Aholt, Sturmfels and Thomas,
      "A Hilbert scheme in computer vision" (2013);
    * ``planes``: for one 3-D line seen in at least three views, the 3 x 3 minors of the 4 x k matrix
      ``[P_i^T l_i]`` of its back-projected planes, rank <= 2 when they meet in a line (the line multiview
      variety, Breiding, Duff, Gustafsson, Rydell and Shehu 2023); for a line of its own in each of at least four
      views, all through the point ``X``, the 4 x 4 minors of those planes (rank <= 3, the planes meet in ``X``).

    Each kept minor vanishes on the family's variety (checked); a family without the feature gets no key."""
    m = inst.m
    out: dict[str, list[Poly]] = {}
    seen = [i for i in range(1, m + 1) if ("p", None) in feats[i]]
    if len(seen) >= 2 and inst.family not in PER_FEATURE:
        fs = []
        for k in (2, 3, 4):
            for S in itertools.combinations(seen, k):
                blocks = []
                for j, i in enumerate(S):
                    cols = sp.zeros(3, k)
                    cols[:, j] = sp.Matrix(vecs[(i, "p", 1)])
                    blocks.append(P[i].row_join(cols))
                fs += [dict(mn.poly.items()) for mn in minors(sp.Matrix.vstack(*blocks), 4 + k, m, (R, None))]
        out["k-focal"] = fs
    by_line: dict = {}
    for i in range(1, m + 1):
        n = 0
        for kind, lid in feats[i]:
            if kind == "l":
                n += 1
                by_line.setdefault(lid, []).append(P[i].T * sp.Matrix(vecs[(i, "l", n)]))
    fs = []
    for lid, planes in by_line.items():
        if not (isinstance(lid, tuple) and lid[0] == "c") and len(planes) >= 3:
            fs += [dict(mn.poly.items()) for mn in minors(sp.Matrix.hstack(*planes), 3, m, (R, None))]
    own = [pl[0] for lid, pl in by_line.items() if isinstance(lid, tuple) and lid[0] == "c"]
    if len(own) >= 4 and inst.family not in PLANE_FAMILIES:
        fs += [dict(mn.poly.items()) for mn in minors(sp.Matrix.hstack(*own), 4, m, (R, None))]
    if fs:
        out["planes"] = fs
    return {name: [f for f in (_ints(g) for g in fs) if f and inst.variety.vanishes(f)] for name, fs in out.items()}


def _four_coplanar(params) -> list[sp.Matrix]:
    """``X^1, X^2, X^3`` free (parameters ``a``, ``g``, ``h``) and ``X^4 = X^1 + s (X^2 - X^1) + t (X^3 - X^1)``."""
    X1 = sp.Matrix(params[0:3] + [1])
    X2, X3 = sp.Matrix(params[3:6] + [1]), sp.Matrix(params[6:9] + [1])
    s, t = params[9], params[10]
    return [X1, X2, X3, X1 + s * (X2 - X1) + t * (X3 - X1)]


def _ints(f) -> Poly:
    return {tuple(e): int(c) for e, c in f.items() if c}


def _parameters(family, feats, plane):
    """Parameters, the point ``X``, the line directions by line id, and the second point of a plane line."""
    if family == "coplanar-4-points":
        return list(sp.symbols("a1:4")) + list(sp.symbols("g1:4")) + list(sp.symbols("h1:4")) + \
            list(sp.symbols("s t")), None, {}, None
    if family in PLANE_FAMILIES:
        B = plane_basis(plane)
        u = sp.symbols("u1:4")
        X = B * sp.Matrix(u)
        if family == "coplanar-lines":
            w = sp.symbols("w1:4")
            return list(u) + list(w), X, {}, B * sp.Matrix(w)
        return list(u), X, {}, None
    a = sp.symbols("a1:4")
    params = list(a)
    directions = {}
    for i in sorted(feats):
        for kind, lid in feats[i]:
            if kind == "l" and lid not in directions:
                tag = "b" if lid == "L" else (f"c{lid[1]}_" if lid[0] == "c" else f"e{lid[1]}_")
                syms = sp.symbols(f"{tag}1:4")
                directions[lid] = sp.Matrix(syms)
                params += list(syms)
    return params, sp.Matrix(list(a) + [1]), directions, None


def _matrix(family, pattern, feats, vecs, cams, plane, m):
    xs = {i: vecs[(i, "p", 1)] for i in feats if (i, "p", 1) in vecs}
    ls = {i: vecs[(i, "l", 1)] for i in feats if (i, "l", 1) in vecs}
    if family == "points":
        return M_p(xs, cams), 1
    if family == "coplanar-points":
        return M_p(xs, cams, plane), 1
    if family == "lines":
        return M_l(ls, cams), 1
    if family == "coplanar-lines":
        return M_l(ls, cams, plane), 1
    if family == "lines-through-point":
        return M_l(ls, cams), 2
    if family == "point-and-lines":
        return M_pl(xs[1], ls, cams), 1
    if family in ("corner", "point-with-line"):
        lines = {i: [vecs[(i, "l", k)] for k in ((1, 2, 3) if family == "corner" else (1,))] for i in feats}
        return M_corner(xs, lines, cams), 1
    if family == "lines-through-seen-point":
        return M_seen_point(xs, ls, cams), 1
    if family == "coplanar-4-points":
        return M_tilde_pl({i: [vecs[(i, "p", k)] for k in (1, 2, 3, 4)] for i in feats}, cams), 1
    pat = Pattern(pattern)
    features = {i: xs.get(i, ls.get(i)) for i in feats}
    return pattern_matrix(pat, features, cams), pat.rank_bound


def _homography(Pa, Pb, B) -> sp.Matrix:
    """``H`` with ``x_b ~ H x_a`` for points of the plane spanned by ``B`` ((46) for any pair of views)."""
    return (Pb * B) * (Pa * B).adjugate()


def _classical(inst: Instance, feats, vecs, P, plane, R, max_monomials) -> dict[int, list[Poly]]:
    """Every classical constraint of the family's shapes that vanishes on its variety, keyed by views involved."""
    choices = {i: [(kind, vecs[(i, kind, n)]) for kind, n in _numbered(feats[i])] for i in feats}
    out: dict[int, list[Poly]] = {1: [], 2: [], 3: [], 4: []}
    seen = set()

    def keep(k, exprs):
        for e in exprs:
            if isinstance(e, PolyElement):
                f = _ints(dict(e.items()))
            else:
                e = sp.expand(e)
                if e == 0:
                    continue
                f = _ints(dict(R(e).items()))
            if not f:
                continue
            key = tuple(sorted(f.items()))
            if key in seen or not inst.variety.vanishes(f):
                continue
            try:
                poly_multidegree(f, inst.groups)
            except ValueError:
                continue
            seen.add(key)
            out[k].append(f)

    for i, ch in choices.items():  # several features in one view: a point on a line through it
        for (ka, va), (kb, vb) in itertools.combinations(ch, 2):
            if {ka, kb} == {"p", "l"}:
                keep(1, [(sp.Matrix(va).T * sp.Matrix(vb))[0]])
    if inst.family == "coplanar-4-points":
        keep(2, _triangulated_coplanarity(choices, P, R))
    views = sorted(choices)
    B = None if plane is None else plane_basis(plane)
    tensors: dict = {}
    for size in (2, 3, 4):
        for sub in itertools.combinations(views, size):
            if max_monomials is not None and _count(inst.groups, sub) > max_monomials:
                continue  # no computed piece could hold these constraints
            for pick in itertools.product(*[choices[v] for v in sub]):
                kinds = "".join(k for k, _ in pick)
                fs = [f for _, f in pick]
                keep(size, _shapes(kinds, fs, list(sub), P, B, tensors))
    return out


def _triangulated_coplanarity(choices, P, R) -> list:
    """Four points triangulated from views 1 and ``b`` are coplanar: ``det[X^1 .. X^4] = 0`` with
    ``X^j = [-(hat(x_b^j) T_b)_r x_1^j; (hat(x_b^j) R_b x_1^j)_r]`` (depth from row ``r`` of (16)), for every choice of
    rows: the four-point coplanarity with the plane eliminated, in multidegree one per image. Determinants are
    taken in the polynomial ring ``R`` (expanding them as expressions is two orders of magnitude slower)."""
    out = []
    dom = R.to_domain()
    for b in sorted(choices):
        if b == 1:
            continue
        Rb, Tb = P[b][:, :3], P[b][:, 3]
        x1 = [f for _, f in choices[1]]
        xb = [f for _, f in choices[b]]
        entries = []
        for j in range(4):
            H = hat(xb[j])
            per_row = []
            for r in range(3):
                col = (-(H * Tb)[r] * sp.Matrix(x1[j])).col_join(sp.Matrix([(H * Rb * sp.Matrix(x1[j]))[r]]))
                per_row.append([R(sp.expand(v)) for v in col])
            entries.append(per_row)
        for rows in itertools.product(range(3), repeat=4):
            cols = [entries[j][r] for j, r in enumerate(rows)]
            M = DomainMatrix([[cols[c][i] for c in range(4)] for i in range(4)], (4, 4), dom)
            out.append(M.det())
    return out


def _count(groups, sub) -> int:
    n = 1
    for v in sub:
        n *= len(groups[v - 1])
    return n


def _numbered(feats_of_view):
    npts = nl = 0
    for kind, _ in feats_of_view:
        if kind == "p":
            npts += 1
            yield kind, npts
        else:
            nl += 1
            yield kind, nl


def _trifocal(views, P, tensors):
    if views not in tensors:
        tensors[views] = classical.trifocal_tensor(*[P[v] for v in views])
    return tensors[views]


def _shapes(kinds: str, fs, views, P, B, tensors) -> list[sp.Expr]:
    """Candidate constraints of one choice of features in 2, 3 or 4 views."""
    out = []
    Ps = [P[v] for v in views]
    if len(kinds) == 2:
        if kinds == "pp":
            out += classical.bilinear(fs[0], fs[1], Ps[0], Ps[1])
        if B is not None:
            H = _homography(Ps[0], Ps[1], B)
            if kinds == "pp":
                out += list(hat(fs[1]) * H * sp.Matrix(fs[0]))
            elif kinds == "ll":
                out += list(hat(fs[0]) * H.T * sp.Matrix(fs[1]))
            elif kinds == "pl":
                out += [(sp.Matrix(fs[1]).T * H * sp.Matrix(fs[0]))[0]]
            else:
                out += [(sp.Matrix(fs[0]).T * _homography(Ps[1], Ps[0], B) * sp.Matrix(fs[1]))[0]]
        return out
    if len(kinds) == 3:
        if kinds == "lll":
            out += classical.trilinear("lll", *fs, *Ps, T=_trifocal(tuple(views), P, tensors))
            out.append(sp.Matrix.hstack(*[Q[:, :3].T * sp.Matrix(f) for Q, f in zip(Ps, fs)]).det())
        else:
            base = kinds.index("p")
            order = [base] + [k for k in range(3) if k != base]
            out += classical.trilinear("".join(kinds[k] for k in order), *[fs[k] for k in order],
                                       *[Ps[k] for k in order], T=_trifocal(tuple(views[k] for k in order), P, tensors))
        return out
    return classical.concurrent_planes(kinds, fs, Ps)
