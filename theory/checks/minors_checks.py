"""Checks on the minors of instances of (50): their factors, multidegrees and classical names."""
from __future__ import annotations

import itertools
import random
from functools import lru_cache

import sympy as sp

from .. import claims  # noqa: F401
from ..classify import Classified, Classifier
from ..matrices import M_p, N_p, symbolic_instance
from ..minors import minors, polynomial_ring, span_rank
from ..patterns import Pattern
from ..registry import Evidence, check, verdict_of
from ..scenes import random_cameras
from ..symbols import point_image, symbol_info


@lru_cache(maxsize=None)
def classified(pattern: str) -> tuple[Classified, ...]:
    """All classified (rank_bound + 1)-minors of the symbolic instance of ``pattern``."""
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


def _monomial_views(c: Classified) -> list[tuple[int, int]]:
    """``(view, degree)`` of the image variables in the monomial factor."""
    out = []
    for g, e in zip(c.monomial.ring.gens, c.monomial.monoms()[0]):
        if e:
            info = symbol_info(str(g))
            out.append((info.view, e))
    return out


def _names(cs) -> dict:
    out: dict = {}
    for c in cs:
        out[f"{c.name} [{c.relation}]"] = out.get(f"{c.name} [{c.relation}]", 0) + 1
    return out


@check("C06", "within-block-minors")
def c06():
    bad, counted = [], 0
    for pat in ("pp", "ppp", "pppp"):
        for c in classified(pat):
            blocks = {block_of(pat, r) for r in c.minor.rows}
            if len(blocks) != 1:
                continue
            counted += 1
            (i,) = blocks
            ok = (c.name == "bilinear (18)" and c.relation == "equal" and _monomial_views(c) == [(i, 1)]
                  and c.reference == f"bilinear:pp:1,{i}")
            if not ok:
                bad.append((pat, c.minor.rows, c.name, c.relation))
    return Evidence(verdict_of(not bad and counted > 0), "classify each 2x2 minor inside one block of M_p against "
                    "x_i^T F x_1 with F from H&Z (17.3), symbolic cameras", "QQ[images, R, T]",
                    {"minors": counted, "not a coordinate times (18)": bad})


def _span_dims(seed: int) -> dict:
    cams = random_cameras(3, random.Random(seed), calibrated=False)
    xs = {i: point_image(i) for i in (1, 2, 3)}
    N = N_p(xs, cams)
    Rg = polynomial_ring(N.free_symbols, sp.QQ)
    nm = [x.poly for x in minors(N, 7, 3, Rg)]
    cross = [x.poly for x in minors(M_p(xs, cams), 2, 3, Rg) if x.multidegree == (1, 1, 1)]
    rk = span_rank
    return {"seed": seed, "entries_of_19": len(cross), "dim_span_19": rk(cross), "Np_maximal_minors": len(nm),
            "dim_span_Np": rk(nm), "dim_union": rk(nm + cross)}


@check("C07", "trilinear-names-and-span")
def c07():
    cross = [c for c in classified("ppp") if len({block_of("ppp", r) for r in c.minor.rows}) == 2]
    named = all(c.name == "trilinear (19)" and c.relation == "equal" and c.monomial == 1 for c in cross)
    dims = [_span_dims(s) for s in (11, 12)]
    if not named or any(d["dim_union"] != d["dim_span_Np"] for d in dims):
        verdict = "fails"
    elif all(d["dim_span_19"] == d["dim_span_Np"] for d in dims):
        verdict = "holds"
    else:
        verdict = "refined"
    return Evidence(verdict, "cross-block minors vs H&Z point-point-point relations (symbolic); span dimensions of the "
                    "degree-(1,1,1) polynomials at exact rational cameras", "QQ", {
                        "cross_block_minors": len(cross), "all equal to H&Z trilinears": named, "spans": dims},
                    seed=(11, 12))


@check("C14", "no-translation-in-25")
def c14():
    found, with_T = 0, []
    for pat in ("lll", "llll"):
        for c in classified(pat):
            if c.name == "line trilinear (25)":
                found += 1
                if any(symbol_info(str(g)).kind == "T" for g, e in zip(c.minor.poly.ring.gens, c.minor.poly.degrees()) if e):
                    with_T.append((pat, c.minor.rows, c.minor.cols))
    return Evidence(verdict_of(found > 0 and not with_T), "symbols of the (25) minors of M_l", "QQ[images, R, T]",
                    {"minors named (25)": found, "containing a T symbol": with_T})


@check("C18", "degree-and-factors")
def c18():
    cs = classified("lpp")
    degs = sorted({c.minor.multidegree for c in cs})
    total5 = all(sum(c.minor.multidegree) == 5 for c in cs)
    quad_l1 = all(c.minor.multidegree[0] == 2 for c in cs)
    not_multilinear = all(not c.minor.multilinear for c in cs)
    reduced = sorted({(c.reduced_multidegree, c.name, c.relation) for c in cs})
    monomial_degrees = sorted({tuple(_monomial_views(c)) for c in cs})
    trilinear_factor = all(c.reduced_multilinear and c.relation == "equal" and "trilinear" in c.name for c in cs)
    if not (total5 and quad_l1 and not_multilinear):
        verdict = "fails"
    else:
        verdict = "refined" if trilinear_factor else "holds"
    return Evidence(verdict, "3x3 minors of (36) with symbolic cameras, monomial factor split off, remaining factor "
                    "compared with the H&Z trifocal relations", "QQ[images, R, T]", {
                        "minors": len(cs), "multidegrees": [list(d) for d in degs], "all of degree 5": total5,
                        "monomial factors (view, degree)": [list(map(list, m)) for m in monomial_degrees],
                        "reduced factors": [[list(d), n, r] for d, n, r in reduced]})


@check("C19", "quadrilinear-minors")
def c19():
    cs = [c for c in classified("lppp") if sorted(block_of("lppp", r) for r in c.minor.rows) == [2, 3, 4]]
    ok = [c for c in cs if c.name == "quadrilinear (planes through a point)" and c.relation == "equal"
          and [v for v, _ in _monomial_views(c)] == [1]]
    return Evidence(verdict_of(bool(cs) and len(ok) == len(cs)), "3x3 minors of M_lp (m = 4) with one row from each of "
                    "views 2, 3, 4 against det of four back-projected planes", "QQ[images, R, T]",
                    {"minors": len(cs), "equal to l_1c * quadrilinear": len(ok), "names": _names(cs)})


@check("C20", "minors-are-41")
def c20_minors():
    cs = [c for p in ("pll", "plll", "pllll") for c in classified(p)]
    ok = all(c.name == "point-line-line (41)" and c.relation == "equal" and c.monomial == 1 for c in cs)
    return Evidence(verdict_of(bool(cs) and ok), "2x2 minors of M_pl (m = 3..5) against the H&Z point-line-line relation",
                    "QQ[images, R, T]", {"minors": len(cs), "names": _names(cs)})


@check("C22", "homography-minors")
def c22():
    out, bad = {}, []
    for pat, want in (("pp+plane", "homography (46)"), ("ppp+plane", "homography (46)"),
                      ("ll+plane", "homography (47)"), ("lll+plane", "homography (47)")):
        cs = [c for c in classified(pat) if sorted({block_of(pat, r) for r in c.minor.rows})[0] == 0
              and len({block_of(pat, r) for r in c.minor.rows}) == 2]
        names = _names(cs)
        out[pat] = names
        if not any(c.name == want and c.relation == "equal" for c in cs):
            bad.append(pat)
    return Evidence(verdict_of(not bad), "minors using the plane row and one block, compared with transfer through the "
                    "plane (back-project onto pi, re-project)", "QQ[images, R, T, pi]", {"names": out, "missing": bad})


def line_image_samples(cams, rng, n: int) -> list[list]:
    """``n`` exact coimage tuples ``(l_1 .. l_m)`` of random lines (the generators' order of the line ring)."""
    from ..scenes import Scene
    m = len(cams) + 1
    pts = []
    while len(pts) < n:
        X = sp.Matrix([rng.randint(-20, 20) for _ in range(3)] + [1])
        V = sp.Matrix([rng.randint(-20, 20) for _ in range(3)] + [1])
        sc = Scene(cams, X, V)
        if all(any(sc.coimage(i)) for i in range(1, m + 1)):
            pts.append([v for i in range(1, m + 1) for v in sc.coimage(i)])
    return pts


def line_ideal_pieces(seed: int, samples: int = 130, degrees=None) -> dict:
    """C13 for four views of a line at exact cameras ``random_cameras(4, seed)``: per multidegree, the dimension of
    the true ideal piece, of the piece generated by the 2x2 minors of M_l, and of the piece generated by the
    three-view constraints of every triple of views ((25) as det[n_a, n_b, n_c] and the H&Z line trilinears)."""
    from ..classical import trilinear
    from ..ideals import generated_piece_dim, monomials, true_piece_dim
    from ..minors import image_groups
    from ..matrices import M_l
    from ..symbols import line_coimage, reference_camera
    rng = random.Random(seed)
    cams = random_cameras(4, rng)
    ls = {i: line_coimage(i) for i in range(1, 5)}
    gens = [s for i in range(1, 5) for s in ls[i]]
    Rg = polynomial_ring(gens, sp.QQ)
    R = Rg[0]
    minors_Ml = [mn.poly for mn in minors(M_l(ls, cams), 2, 4, Rg)]
    P = {1: reference_camera().Pi, **{i: c.Pi for i, c in cams.items()}}
    three = []
    for a, b, c in itertools.combinations(range(1, 5), 3):
        three += [R(e) for e in trilinear("lll", ls[a], ls[b], ls[c], P[a], P[b], P[c]) if e != 0]
        # (25) for the triple: the three planes' normals in frame 1 are coplanar
        three.append(R(sp.expand(sp.Matrix.hstack(*[P[v][:, :3].T * ls[v] for v in (a, b, c)]).det())))
    pts = line_image_samples(cams, rng, samples)
    groups = image_groups(R, 4)
    out = {}
    for d in degrees or [(1, 1, 0, 0), (2, 2, 0, 0), (1, 1, 1, 0), (0, 1, 1, 1), (2, 1, 1, 0), (1, 1, 1, 1)]:
        monos = monomials(groups, d, R.ngens)
        if len(monos) >= samples:
            raise ValueError(f"need more than {len(monos)} samples for degree {d}")
        out[str(d)] = {"monomials": len(monos), "true": true_piece_dim(pts, monos),
                       "M_l minors": generated_piece_dim(minors_Ml, d, R),
                       "three-view constraints": generated_piece_dim(three, d, R)}
    return out


@check("C13", "ideal-pieces-four-views")
def c13():
    pieces = {seed: line_ideal_pieces(seed) for seed in (131, 132)}
    agree = pieces[131] == pieces[132]
    pieces = pieces[131]
    no_two_view = all(pieces[d]["true"] == 0 for d in ("(1, 1, 0, 0)", "(2, 2, 0, 0)"))
    three_enough = all(p["three-view constraints"] == p["true"] for p in pieces.values())
    minors_enough = all(p["M_l minors"] == p["true"] for p in pieces.values())
    if not (no_two_view and three_enough and agree):
        verdict = "fails"
    else:
        verdict = "holds" if minors_enough else "refined"
    return Evidence(verdict, "dimensions of multigraded pieces: true ideal by exact interpolation at 130 exact line images, "
                    "generated ideals by exact linear algebra (m = 4; two camera seeds agree)", "QQ",
                    {"pieces": pieces, "seeds agree": agree}, seed=(131, 132))
