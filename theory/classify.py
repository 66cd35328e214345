"""Naming minors by computation (issue 2, item 4).

A minor ``g`` is first split as ``g = mono * h`` with ``mono`` the largest monomial dividing ``g``
(:func:`theory.minors.split_monomial`): e.g. every 3x3 minor of (36) is ``l1_c * x2_t * h`` with ``h`` trilinear.
The factor ``h`` is then compared with the classical constraints of :mod:`theory.classical` for the
views it involves, built from their own formulas:

* ``equal``: ``h`` equals a classical polynomial up to a rational constant, with symbolic cameras
  (an exact identity in ``QQ[images, R, T, pi]``);
* ``proportional`` / ``span``: at two independent exact rational cameras (seeds recorded), ``h`` is a
  multiple of one classical polynomial / lies in the rational span of the family. This is exact
  linear algebra at those cameras; for generic cameras it holds except on a proper subvariety.

A minor that matches nothing is ``non-multilinear`` when ``h`` has degree > 1 in some feature, else
``multilinear in each feature (unnamed)``.
"""
from __future__ import annotations

import random
from dataclasses import dataclass
from functools import lru_cache
from typing import Mapping

import sympy as sp
from sympy.polys.rings import PolyElement

from . import classical
from .minors import Minor, image_groups, multidegree, normalize, span_rank, split_monomial
from .patterns import Pattern
from .scenes import random_cameras
from .symbols import Camera, line_coimage, plane as plane_symbols, point_image, reference_camera, symbol_info, symbolic_cameras

SPECIALIZATION_SEEDS = (101, 202)

NAMES = {
    "ppp": "trilinear (19)", "lll": "line trilinear (26)", "pll": "point-line-line (41)",
    "ppl": "point-point-line trilinear", "plp": "point-line-point trilinear",
    "bilinear": "bilinear (18)", "rot": "line trilinear (25)", "quad": "quadrilinear (planes through a point)",
    "rotplane": "line trilinear (25) with the plane as third view",
    "hpp": "homography (46)", "hll": "homography (47)", "hpl": "homography (point-line)",
    "quadplane": "planar incidence (feature planes and pi concurrent)",
}


@dataclass(frozen=True)
class Classified:
    minor: Minor
    monomial: PolyElement
    reduced: PolyElement
    reduced_multidegree: tuple[int, ...]
    name: str
    relation: str | None  # equal | proportional | span | None
    reference: str | None  # which classical polynomial family, with its views
    feature_degrees: tuple[int, ...] = ()  # degree of the minor in each feature slot
    matched: PolyElement | None = None  # the classical polynomial equal to ``reduced`` (relation 'equal')

    @property
    def reduced_multilinear(self) -> bool:
        return all(d <= 1 for d in self.reduced_multidegree)


Slot = tuple[str, int, int]  # (letter 'p'/'l', view, feature index)


def _feature(kind: str, view: int, feature: int = 1):
    return point_image(view, feature) if kind == "p" else line_coimage(view, feature)


def pattern_slots(pattern: Pattern) -> list[Slot]:
    return [(ch, v, 1) for v, ch in enumerate(pattern.letters, start=1)]


def family(key: tuple, cams: Mapping[int, Camera], plane) -> list[sp.Expr]:
    """The classical polynomials named by ``key = (family, kinds, slots)`` for the given cameras."""
    fam, kinds, slots = key
    P = [(reference_camera() if v == 1 else cams[v]).Pi for _, v, _ in slots]
    f = [_feature(k, v, j) for k, v, j in slots]
    if fam == "bilinear":
        return classical.bilinear(f[0], f[1], P[0], P[1])
    if fam == "tri":
        return classical.trilinear(kinds, *f, *P)
    if fam == "rot":
        return classical.line_rotation_constraint(f[0], f[1], f[2], P[1][:, :3], P[2][:, :3])
    if fam == "rotplane":
        return classical.line_rotation_constraint(f[0], f[1], sp.Matrix(plane[0]).T, P[1][:, :3], sp.eye(3))
    if fam == "quad":
        return classical.concurrent_planes(kinds, f, P)
    if fam == "quadplane":
        return classical.concurrent_with_plane(kinds, f, P, plane)
    if fam == "hom":
        return classical.homography(kinds, f[0], f[1], P[1], plane)
    raise KeyError(fam)


def candidate_keys(support: tuple[Slot, ...], has_plane: bool) -> list[tuple]:
    """Classical families that could describe a factor involving the feature slots ``support``."""
    kinds = "".join(k for k, _, _ in support)
    if has_plane:
        first_is_view1 = support[0][1] == 1
        if len(support) == 2 and first_is_view1 and kinds != "lp":
            keys = [("hom", kinds, support)] + ([("rotplane", kinds, support)] if kinds == "ll" else [])
        else:
            keys = []
        return keys + ([("quadplane", kinds, support)] if len(support) <= 3 else [])
    if len(support) == 2:
        return [("bilinear", kinds, support)] if kinds == "pp" else []
    if len(support) == 3:
        if kinds == "lll":
            return [("rot", kinds, support), ("tri", kinds, support)]
        keys = []
        for first in (s for s in support if s[0] == "p"):
            order = (first,) + tuple(s for s in support if s != first)
            keys.append(("tri", "".join(k for k, _, _ in order), order))
        return keys
    if len(support) == 4:
        return [("quad", kinds, support)]
    return []


def family_name(key: tuple) -> str:
    fam, kinds, _ = key
    if fam == "tri":
        return NAMES.get(kinds, f"{kinds} trilinear")
    return NAMES["h" + kinds] if fam == "hom" else NAMES[fam]


def reference_of(key: tuple) -> str:
    """``family:kinds:view[.feature],...``, e.g. ``tri:plp:2,1,3`` or ``tri:pll:1,2,2.f2``."""
    fam, kinds, slots = key
    return f"{fam}:{kinds}:" + ",".join(f"{v}" + (f".f{j}" if j > 1 else "") for _, v, j in slots)


class Classifier:
    """Classifies the minors of one instance; caches the classical families it builds."""

    def __init__(self, pattern: Pattern | None, ring, gens, seeds=SPECIALIZATION_SEEDS,
                 slots: list[Slot] | None = None, m: int | None = None):
        self.R, self.gens, self.seeds = ring, gens, seeds
        self.slots = slots if slots is not None else pattern_slots(pattern)
        self.m = m if m is not None else pattern.views
        self.groups = image_groups(ring, self.m)
        self.slot_groups = []
        for k, v, j in self.slots:
            names = {s.name for s in _feature(k, v, j)}
            self.slot_groups.append([n for n, g in enumerate(gens) if g.name in names])
        self.plane_idx = [k for k, g in enumerate(gens) if g.name.startswith("pi_")]
        self.QQring = ring.clone(domain=sp.QQ)
        self.cam_idx = {k: g.name for k, g in enumerate(gens) if symbol_info(g.name).kind in ("R", "T")}
        self.specs = []
        for s in seeds:
            cams = random_cameras(self.m, random.Random(s), calibrated=False)
            vals = {}
            for i, c in cams.items():
                for r in range(3):
                    vals[f"T{i}_{r + 1}"] = sp.QQ.from_sympy(c.T[r])
                    for cc in range(3):
                        vals[f"R{i}_{r + 1}{cc + 1}"] = sp.QQ.from_sympy(c.R[r, cc])
            self.specs.append((cams, vals))
        self._sym_cache: dict = {}
        self._spec_cache: dict = {}

    def _to_ring(self, expr, R) -> PolyElement:
        return R(expr) if expr != 0 else R.zero

    def _symbolic_family(self, key):
        if key not in self._sym_cache:
            cams = symbolic_cameras(self.m)
            polys = [self._to_ring(e, self.R) for e in family(key, cams, plane_symbols())]
            self._sym_cache[key] = {normalize(split_monomial(p)[1]): p for p in polys if p}
        return self._sym_cache[key]

    def _specialize(self, p: PolyElement, vals) -> PolyElement:
        out: dict = {}
        for mon, c in p.terms():
            c = sp.QQ(int(c))
            mon = list(mon)
            for k, name in self.cam_idx.items():
                if mon[k]:
                    c *= vals[name] ** mon[k]
                    mon[k] = 0
            t = tuple(mon)
            out[t] = out.get(t, sp.QQ(0)) + c
        return self.QQring.from_dict({k: v for k, v in out.items() if v})

    def _spec_family(self, key, n):
        if (key, n) not in self._spec_cache:
            cams, _ = self.specs[n]
            polys = (self._to_ring(e, self.QQring) for e in family(key, cams, plane_symbols()))
            self._spec_cache[(key, n)] = [split_monomial(q)[1] for q in polys if q]
        return self._spec_cache[(key, n)]

    def _relation(self, h: PolyElement, key) -> tuple[str | None, PolyElement | None]:
        """How ``h`` relates to the family ``key``, and the member it equals when the relation is ``equal``."""
        members = self._symbolic_family(key)
        if normalize(h) in members:
            return "equal", members[normalize(h)]
        prop = span = True
        for n, (_, vals) in enumerate(self.specs):
            hs = self._specialize(h, vals)
            fam = self._spec_family(key, n)
            if not hs or not fam:
                return None, None
            prop &= any(span_rank([hs, f]) == 1 for f in fam)
            span &= span_rank(fam + [hs]) == span_rank(fam)
        return ("proportional" if prop else ("span" if span else None)), None

    def classify(self, mn: Minor) -> Classified:
        mono_exp, h = split_monomial(mn.poly)
        mono = self.R.from_dict({mono_exp: 1})
        h = normalize(h)
        deg = multidegree(h, self.groups)
        slot_deg = multidegree(h, self.slot_groups)
        support = tuple(s for s, d in zip(self.slots, slot_deg) if d)
        has_plane = any(mon[k] for mon in h.monoms() for k in self.plane_idx)
        if all(d <= 1 for d in slot_deg):
            for key in candidate_keys(support, has_plane):
                rel, matched = self._relation(h, key)
                if rel:
                    return Classified(mn, mono, h, deg, family_name(key), rel, reference_of(key),
                                      multidegree(mn.poly, self.slot_groups), matched)
        name = "multilinear in each feature (unnamed)" if all(d <= 1 for d in slot_deg) else "non-multilinear"
        return Classified(mn, mono, h, deg, name, None, None, multidegree(mn.poly, self.slot_groups))


@lru_cache(maxsize=None)
def classified(pattern: str) -> tuple[Classified, ...]:
    """All classified (rank_bound + 1)-minors of the symbolic instance of ``pattern`` (cached)."""
    from .matrices import symbolic_instance
    from .minors import minors, polynomial_ring
    P = Pattern.parse(pattern)
    M = symbolic_instance(P)
    Rg = polynomial_ring(M.free_symbols)
    C = Classifier(P, *Rg)
    return tuple(C.classify(mn) for mn in minors(M, P.rank_bound + 1, P.views, Rg))


def block_of(pattern: str, row: int) -> int:
    """The view (2..m, or 0 for the plane row) that row ``row`` of the instance belongs to."""
    P = Pattern.parse(pattern)
    r = 0
    for i, ch in enumerate(P.letters[1:], start=2):
        n = 3 if ch == "p" else 1
        if row < r + n:
            return i
        r += n
    return 0


def monomial_views(c: Classified) -> list[tuple[int, int]]:
    """``(view, degree)`` of the image variables in the monomial factor of a classified minor."""
    out = []
    for g, e in zip(c.monomial.ring.gens, c.monomial.monoms()[0]):
        if e:
            out.append((symbol_info(str(g)).view, e))
    return out


def name_counts(cs) -> dict:
    """``{"name [relation]": count}`` over classified minors."""
    out: dict = {}
    for c in cs:
        key = f"{c.name} [{c.relation}]"
        out[key] = out.get(key, 0) + 1
    return out
