"""Minors of a multiple-view matrix over ``ZZ[vars]`` with sympy's ``DomainMatrix``.

Expanding ``Matrix.det`` on expressions is two orders of magnitude slower than the polynomial
domain (issue 2 measured 217-431 s against 2-4 s for the maximal minors of ``N_p`` at m = 4), so
every determinant here is taken in the sparse polynomial ring.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Iterable

import sympy as sp
from sympy.polys.matrices import DomainMatrix
from sympy.polys.rings import PolyElement, ring

from .symbols import symbol_info

_KIND_ORDER = {"point": 0, "line": 0, "plane": 1, "R": 2, "T": 2}


def symbol_sort_key(s: sp.Symbol):
    """Images view by view, then the plane, then the cameras: a fixed order so output is reproducible."""
    try:
        info = symbol_info(s.name)
    except ValueError:
        return (9, 0, 0, s.name)
    return (_KIND_ORDER[info.kind], info.view or 0, info.feature, info.kind, info.component)


def polynomial_ring(symbols: Iterable[sp.Symbol], domain=sp.ZZ):
    gens = sorted(set(symbols), key=symbol_sort_key)
    R, *_ = ring([g.name for g in gens], domain)
    return R, gens


def to_domain_matrix(M: sp.Matrix, R) -> DomainMatrix:
    """``M`` with entries in the polynomial ring ``R`` (``ValueError`` if an entry is not polynomial)."""
    rows = [[R(sp.expand(e)) if e != 0 else R.zero for e in M.row(i)] for i in range(M.rows)]
    return DomainMatrix(rows, M.shape, R.to_domain())


def normalize(p: PolyElement) -> PolyElement:
    """The representative of ``p`` up to a constant factor: integer content 1, positive leading term."""
    if not p:
        return p
    _, q = p.primitive()
    return -q if q.LC < 0 else q


def image_groups(R, m: int) -> list[list[int]]:
    """Generator indices of each view's image variables (points and lines, all features)."""
    groups = [[] for _ in range(m)]
    for k, g in enumerate(R.gens):
        try:
            info = symbol_info(str(g))
        except ValueError:
            continue
        if info.kind in ("point", "line") and 1 <= info.view <= m:
            groups[info.view - 1].append(k)
    return groups


def multidegree(p: PolyElement, groups: list[list[int]]) -> tuple[int, ...]:
    """The degree of ``p`` in each view's image variables (max over its terms)."""
    return tuple(max((sum(mon[k] for k in g) for mon in p.monoms()), default=0) for g in groups)


@dataclass(frozen=True)
class Minor:
    rows: tuple[int, ...]
    cols: tuple[int, ...]
    poly: PolyElement
    multidegree: tuple[int, ...]

    @property
    def multilinear(self) -> bool:
        return all(d <= 1 for d in self.multidegree)


def minors(M: sp.Matrix, order: int, m: int, ring_and_gens=None) -> list[Minor]:
    """All non-zero ``order x order`` minors of ``M``, expanded, duplicates up to a constant removed.

    Kept in the lexicographic order of ``(rows, cols)``; each carries its first occurrence.
    """
    if ring_and_gens is None:
        ring_and_gens = polynomial_ring(M.free_symbols)
    R, _ = ring_and_gens
    D = to_domain_matrix(M, R)
    groups = image_groups(R, m)
    seen: dict = {}
    out: list[Minor] = []
    if order > min(M.shape):
        return out
    for rows in itertools.combinations(range(M.rows), order):
        sub = D.extract(list(rows), list(range(M.cols)))
        for cols in itertools.combinations(range(M.cols), order):
            det = sub.extract(list(range(order)), list(cols)).det()
            if not det:
                continue
            q = normalize(det)
            if q in seen:
                continue
            seen[q] = True
            out.append(Minor(rows, cols, q, multidegree(q, groups)))
    return out


def span_rank(polys: list[PolyElement]) -> int:
    """Dimension of the rational span of ``polys`` (elements of one polynomial ring over ZZ or QQ)."""
    polys = [p for p in polys if p]
    if not polys:
        return 0
    dom = polys[0].ring.domain
    monos = sorted({mon for p in polys for mon in p.keys()})
    col = {mon: j for j, mon in enumerate(monos)}
    rows = [[sp.QQ.zero] * len(monos) for _ in polys]
    for i, p in enumerate(polys):
        for mon, c in p.items():
            rows[i][col[mon]] = sp.QQ.convert_from(c, dom)
    return DomainMatrix(rows, (len(polys), len(monos)), sp.QQ).rank()


def split_monomial(p: PolyElement) -> tuple[tuple[int, ...], PolyElement]:
    """``p = x^e * q`` with ``x^e`` the largest monomial dividing ``p``; returns ``(e, q)``."""
    monos = p.monoms()
    if not monos:
        return (0,) * p.ring.ngens, p
    e = tuple(min(col) for col in zip(*monos))
    q = p.ring.from_dict({tuple(a - b for a, b in zip(mon, e)): c for mon, c in p.items()})
    return e, q
