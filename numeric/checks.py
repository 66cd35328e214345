"""Numeric cross-checks (and the exact checks that need degenerate configurations) of the rank claims.

Every case evaluates theory's matrices at an exact configuration from :mod:`numeric.configurations`,
takes its exact rank over QQ and its mpmath rank at ``DPS`` digits, and compares both with the claim.
"""
from __future__ import annotations

import random

import mpmath
import numpy as np
import sympy as sp

from theory import classical
from theory.checks.minors_checks import classified
from theory.claims import claim  # noqa: F401
from theory.matrices import (M_corner, M_l, M_lp, M_p, M_pl, M_tilde_pl, N_l, N_p, P_i, pattern_matrix,
                             virtual_features)
from theory.minors import minors, polynomial_ring
from theory.patterns import Pattern, all_patterns
from theory.ranks import exact_rank
from theory.registry import Evidence, check, verdict_of
from theory.scenes import coplanar_points, random_cameras, random_scene
from theory.symbols import hat, point_image

from . import configurations as cf
from .crosscheck import DPS, RankTable, register_both, table
from .ranks import null_vector, numerical_rank, to_mp

SEEDS = (3, 4, 5)
OTHER_SEEDS = (61, 62, 63)  # the mpmath-only cross-checks run on these


def _points(sc, m):
    return cf.images_of(sc, m)


def _lines(sc, m):
    return {i: sc.coimage(i) for i in range(1, m + 1)}


# ---------------------------------------------------------------- Section 3.1: points
@check("C01", "residual-and-rank-mpmath", "numeric")
def c01_numeric():
    worst, t = 0, RankTable()
    with mpmath.workdps(DPS):
        for m in (2, 3, 4, 5):
            for s in SEEDS:
                sc = random_scene(m, 10 * m + s)
                N = N_p(_points(sc, m), sc.cams)
                u = sp.Matrix(list(sc.X) + [-1] * m)  # x_i = Pi_i X: every depth is 1
                worst = max(worst, float(mpmath.mnorm(to_mp(N) * to_mp(u), 1)))
                t.add(f"m={m}", N, m + 3)
    return t.evidence("holds", "||N_p u|| at dps 50 and the rank of N_p (= m+3 generically)", SEEDS,
                      {"max residual": worst}, ok=worst < 1e-40)


@check("C02", "residual-and-rank-mpmath", "numeric")
def c02_numeric():
    worst, t = 0, RankTable()
    for m in (2, 3, 4, 5):
        for s in SEEDS:
            sc = random_scene(m, 20 * m + s)
            N = N_l(_lines(sc, m), sc.cams)
            with mpmath.workdps(DPS):
                worst = max(worst, float(mpmath.mnorm(to_mp(N) * to_mp(sc.X), 1)),
                            float(mpmath.mnorm(to_mp(N) * to_mp(sc.V), 1)))
            t.add(f"m={m}", N, 2)
    return t.evidence("holds", "||N_l X_o||, ||N_l V|| at dps 50 and rank N_l", SEEDS, {"max residual": worst},
                      ok=worst < 1e-40)


@check("C03", "Dp-singular-values", "numeric")
def c03_numeric():
    worst = 0
    rng = random.Random(7)
    with mpmath.workdps(DPS):
        for _ in range(20):
            x = sp.Matrix([rng.randint(-9, 9) for _ in range(3)])
            if not any(x):
                continue
            D = to_mp(sp.Matrix.vstack(x.T, hat(x)))
            s = mpmath.svd_r(D, compute_uv=False)
            nx = mpmath.sqrt(sum(mpmath.mpf(int(v)) ** 2 for v in x))
            worst = max(worst, max(abs(v - nx) for v in s))
    return Evidence(verdict_of(worst < 1e-45), "all singular values of [x^T; hat(x)] equal |x| (mpmath dps 50)",
                    "mpmath dps=50", {"max |sigma - |x||": float(worst), "samples": 20}, seed=7)


def _c04_cases():
    cases = []
    for m in (2, 3, 4):
        for s in SEEDS:
            cases.append((f"random m={m}", random_scene(m, 30 * m + s), m))
            cases.append((f"baseline o1o2 m={m}", cf.point_on_baseline(m, 30 * m + s), m))
            cases.append((f"collinear centres, point on line m={m}", cf.collinear_centres(m, 30 * m + s), m))
            cases.append((f"collinear centres, point off m={m}", cf.collinear_centres(m, 30 * m + s, False), m))
            inf = random_scene(m, 30 * m + s)
            inf.X = sp.Matrix(list(inf.X[:3]) + [0])
            cases.append((f"point at infinity m={m}", inf, m))
    return cases


def c04(seeds):
    t, bad = table(), []
    for label, sc, m in _c04_cases():
        xs = _points(sc, m)
        rm, _ = t.add(label + " M_p", M_p(xs, sc.cams))
        rn, _ = t.add(label + " N_p", N_p(xs, sc.cams))
        if not (rm == rn - (m + 2) and 0 <= rm <= 1):
            bad.append((label, rm, rn))
    return t.evidence("holds", "exact and mpmath ranks of M_p and N_p on random, baseline, collinear-centre and "
                      "infinite points", seeds, {"violations": bad}, ok=not bad)


register_both("C04", "rank-relation", c04, SEEDS, OTHER_SEEDS)


@check("C05", "kernel-finite-and-infinite", "exact")
def c05():
    finite_ok, numeric_ok, infinite = True, True, []
    for m in (2, 3, 4):
        for s in SEEDS:
            sc = random_scene(m, 40 * m + s)
            X = sc.X
            xs = _points(sc, m)
            xs[1] = X[:3, :] / X[2]  # normalised: lambda_1 = Z
            M = M_p(xs, sc.cams)
            finite_ok &= M * sp.Matrix([X[2], 1]) == sp.zeros(M.rows, 1) and exact_rank(M) == 1
            v = null_vector(M)
            numeric_ok &= abs(v[0] / v[1] - mpmath.mpf(int(X[2].p)) / int(X[2].q)) < mpmath.mpf(10) ** -40
            sc.X = sp.Matrix(list(X[:3]) + [0])
            xi = _points(sc, m)
            xi[1] = sc.X[:3, :] / sc.X[2]
            Mi = M_p(xi, sc.cams)
            infinite.append({"m": m, "seed": 40 * m + s, "kernel": [str(k) for k in Mi.nullspace()[0]],
                             "rank": exact_rank(Mi)})
    at_inf_is_10 = all(r["kernel"][1] == "0" and r["rank"] == 1 for r in infinite)
    verdict = "refined" if finite_ok and numeric_ok and at_inf_is_10 else ("holds" if finite_ok and numeric_ok else "fails")
    return Evidence(verdict, "M_p [lambda_1, 1] = 0 exactly for finite points (x_1 normalised, lambda_1 = Z) and the "
                    "mpmath null vector ratio; exact kernel for points at infinity", "QQ and mpmath dps=50",
                    {"finite: kernel [lambda_1, 1]": finite_ok, "mpmath ratio = lambda_1": numeric_ok,
                     "points at infinity (X = [X; 0])": infinite[:3]}, seed=SEEDS)


def _eval_ratio(p, q, gens, rng, n=3):
    """``p / q`` at ``n`` random points (mpmath dps 50): equal values mean ``p = c q`` as polynomials (w.h.p.)."""
    fp = sp.lambdify(gens, p.as_expr(), "mpmath")
    fq = sp.lambdify(gens, q.as_expr(), "mpmath")
    vals = []
    with mpmath.workdps(DPS):
        for _ in range(n):
            pt = [mpmath.mpf(rng.randint(-10**6, 10**6)) / 10**5 for _ in gens]
            vals.append(fp(*pt) / fq(*pt))
        return max(abs(v - vals[0]) / abs(vals[0]) for v in vals)


@check("C06", "evaluate-minor-over-bilinear", "numeric")
def c06_numeric():
    rng, worst, n = random.Random(606), 0, 0
    for m in (2, 3):
        cams = random_cameras(m, random.Random(600 + m), calibrated=False)
        xs = {i: point_image(i) for i in range(1, m + 1)}
        Rg = polynomial_ring(set().union(*[set(v) for v in xs.values()]), sp.QQ)
        R, gens = Rg
        for mn in minors(M_p(xs, cams), 2, m, Rg):
            i = 2 + mn.rows[0] // 3
            if mn.rows[1] // 3 != mn.rows[0] // 3:
                continue
            k = 3 - mn.rows[0] % 3 - mn.rows[1] % 3  # the coordinate of x_i left out by the two rows
            b = R(classical.bilinear(xs[1], xs[i], sp.eye(3).row_join(sp.zeros(3, 1)), cams[i].Pi)[0])
            worst = max(worst, _eval_ratio(mn.poly, R(xs[i][k]) * b, gens, rng))
            n += 1
    return Evidence(verdict_of(n > 0 and worst < 1e-40), "ratio of each within-block minor to x_{i,k} times the H&Z "
                    "bilinear at 3 random points, mpmath dps 50, exact random cameras", "mpmath dps=50",
                    {"minors": n, "max relative spread of the ratio": float(worst)}, seed=(606, 602, 603))


@check("C07", "span-by-evaluation", "numeric")
def c07_numeric():
    rng = random.Random(707)
    cams = random_cameras(3, random.Random(701), calibrated=False)
    xs = {i: point_image(i) for i in (1, 2, 3)}
    gens = [s for i in (1, 2, 3) for s in xs[i]]
    Rg = polynomial_ring(gens, sp.QQ)
    cross = [mn.poly for mn in minors(M_p(xs, cams), 2, 3, Rg) if mn.multidegree == (1, 1, 1)]
    nmin = [mn.poly for mn in minors(N_p(xs, cams), 7, 3, Rg)]
    pts = [[sp.Rational(rng.randint(-99, 99), rng.randint(1, 9)) for _ in gens] for _ in range(40)]

    def dim(polys):
        fs = [sp.lambdify(Rg[1], p.as_expr(), "mpmath") for p in polys]
        with mpmath.workdps(DPS):
            E = sp.Matrix([[sp.Float(f(*[mpmath.mpf(int(v.p)) / int(v.q) for v in pt]), DPS) for f in fs] for pt in pts])
        return numerical_rank(E, DPS)
    d19, dnp, dun = dim(cross), dim(nmin), dim(cross + nmin)
    verdict = "refined" if d19.rank < dnp.rank == dun.rank else ("holds" if d19.rank == dnp.rank == dun.rank else "fails")
    return Evidence(verdict, "numerical rank of the evaluation matrix of the polynomials at 40 random rational points "
                    "(an independent route to the span dimensions)", "mpmath dps=50",
                    {"dim span (19)": d19.rank, "dim span N_p minors": dnp.rank, "dim union": dun.rank,
                     "gaps": [d19.gap, dnp.gap, dun.gap]}, seed=(701, 707))


def c10(seeds):
    t = table()
    for s in seeds:
        for m in (2, 3, 4):
            t.add(f"collinear centres, point on line m={m}", M_p(_points(cf.collinear_centres(m, s), m),
                                                                  cf.collinear_centres(m, s).cams), 0)
            sc = cf.collinear_centres(m, s, False)
            t.add(f"collinear centres, point off m={m}", M_p(_points(sc, m), sc.cams), 1)
            sc = random_scene(m, 100 + s)
            t.add(f"generic m={m}", M_p(_points(sc, m), sc.cams), 1)
            t.add(f"generic m={m}: N_p has a 1-dim kernel", N_p(_points(sc, m), sc.cams), m + 3)
        sc = cf.point_on_baseline(2, s)
        t.add("m=2, point on the (only) baseline", M_p(_points(sc, 2), sc.cams), 0)
        for m in (3, 4):
            sc = cf.point_on_baseline(m, s)
            t.add(f"point on baseline o1o2 only, m={m}", M_p(_points(sc, m), sc.cams), 1)
    return t.evidence("holds", "exact and mpmath ranks of M_p: point on the centre line, off it, on one baseline only",
                      SEEDS)


register_both("C10", "rank-zero-iff-centre-line", c10, SEEDS, OTHER_SEEDS)


# ---------------------------------------------------------------- Section 3.2: lines
@check("C11", "ranks-mpmath-degenerate", "numeric")
def c11_numeric():
    t, bad = RankTable(), []
    for m in (2, 3, 4, 5):
        for s in SEEDS:
            for label, sc in (("random", random_scene(m, 110 + s)), ("coplanar centres+L", cf.coplanar_centres_line(m, s)),
                              ("coplanar centres, L off", cf.coplanar_centres_line(m, s, False))):
                ls = _lines(sc, m)
                _, a = t.add(f"{label} M_l m={m}", M_l(ls, sc.cams))
                _, b = t.add(f"{label} N_l m={m}", N_l(ls, sc.cams))
                if a.rank != b.rank - 1:
                    bad.append((label, m, s, a.rank, b.rank))
    return t.evidence("holds", "mpmath and exact ranks of M_l, N_l on random and coplanar-centre scenes", SEEDS,
                      {"violations": bad}, ok=not bad)


@check("C12", "direction-and-distance", "exact")
def c12():
    out, ok = [], True
    for calibrated in (True, False):
        for m in (2, 3, 4):
            rng = random.Random(120 + m)
            cams = random_cameras(m, rng, calibrated)
            X, d = sp.Matrix([rng.randint(-9, 9) for _ in range(3)]), sp.Matrix([rng.randint(-9, 9) for _ in range(3)])
            sc = cf.Scene(cams, cf.homog(X), cf.homog(X + d))
            ls = _lines(sc, m)
            l1 = ls[1] / sp.sqrt((ls[1].T * ls[1])[0])
            ls[1] = l1
            Ml = M_l(ls, cams)
            for r in range(Ml.rows):
                if Ml[r, 3] == 0:
                    continue
                v = sp.simplify(Ml[r, :3].T / Ml[r, 3])
                dist2 = ((hat(d) * X).T * (hat(d) * X))[0] / (d.T * d)[0]
                par = sp.simplify(hat(v) * d) == sp.zeros(3, 1)
                dis = sp.simplify(1 / (v.T * v)[0] - dist2) == 0
                ok &= par and dis
                out.append((calibrated, m, r, par, dis))
    return Evidence(verdict_of(ok and bool(out)), "exact: row [v, 1] of M_l with |l_1| = 1; v x d = 0 and 1/|v|^2 equals "
                    "the squared distance of L to o_1, for rotations and for arbitrary invertible R_i", "QQ(sqrt)",
                    {"rows checked": len(out), "all parallel and at the right distance": ok,
                     "uncalibrated R_i included": True}, seed=(122, 123, 124))


@check("C14", "translation-invariance", "numeric")
def c14_numeric():
    worst, n = 0, 0
    rng = random.Random(140)
    for pat in ("lll", "llll"):
        for c in classified(pat):
            if c.name != "line trilinear (25)":
                continue
            gens = list(c.minor.poly.ring.symbols)
            f = sp.lambdify(gens, c.minor.poly.as_expr(), "mpmath")
            with mpmath.workdps(DPS):
                base = [mpmath.mpf(rng.randint(-999, 999)) / 100 for _ in gens]
                moved = [mpmath.mpf(rng.randint(-999, 999)) / 100 if str(g).startswith("T") else b
                         for g, b in zip(gens, base)]
                a, b = f(*base), f(*moved)
                worst = max(worst, abs(a - b) / max(abs(a), 1))
            n += 1
    return Evidence(verdict_of(n > 0 and worst < 1e-45), "value of each (25) minor with all T_i redrawn, mpmath dps 50",
                    "mpmath dps=50", {"minors": n, "max relative change": float(worst)}, seed=140)


def c15(seeds):
    t, vanish = table(), True
    for m in (3, 4):
        for s in seeds:
            cams, ls = cf.lines_orthogonal_to_translation(m, 150 + s)
            M = M_l(ls, cams)
            for i in range(M.rows):
                for j in range(i + 1, M.rows):
                    tri26 = M[j, 3] * M[i, :3] - M[i, 3] * M[j, :3]
                    vanish &= tri26 == sp.zeros(1, 3)
            t.add(f"l_i^T T_i = 0, m={m}", M, 2)
    return t.evidence("holds", "lines with l_i^T T_i = 0: every (26) vanishes yet rank M_l = 2 (exact and mpmath)",
                      tuple(150 + s for s in seeds), {"(26) all zero": vanish}, ok=vanish)


register_both("C15", "lines-through-epipoles", c15, SEEDS, OTHER_SEEDS)


def centres_and_line_coplanar(sc) -> bool:
    """Geometry, not ranks: the homogeneous points ``o_1 .. o_m, X, V`` span at most a plane."""
    pts = [cf.homog(sp.zeros(3, 1))] + [cf.homog(cf.centre(c)) for c in sc.cams.values()] + [sc.X, sc.V]
    return exact_rank(sp.Matrix.hstack(*pts)) <= 3


def c16(seeds):
    t = table()
    kinds = {True: 0, False: 0}
    for m in (2, 3, 4, 5):
        for s in seeds:
            for label, sc in (("centres and L coplanar", cf.coplanar_centres_line(m, s)),
                              ("centres coplanar, L lifted", cf.coplanar_centres_line(m, s, False)),
                              ("generic", random_scene(m, 160 + s))):
                cop = centres_and_line_coplanar(sc)
                kinds[cop] += 1
                t.add(f"{label} m={m} (coplanar: {cop})", M_l(_lines(sc, m), sc.cams), 0 if cop else 1)
    return t.evidence("holds", "exact and mpmath ranks of M_l against coplanarity of o_1..o_m and L decided "
                      "geometrically (rank of the homogeneous points)", seeds,
                      {"coplanar cases": kinds[True], "non-coplanar cases": kinds[False]},
                      ok=kinds[True] > 0 and kinds[False] > 0)


register_both("C16", "rank-zero-iff-coplanar", c16, SEEDS, OTHER_SEEDS)


# ---------------------------------------------------------------- Section 3.3: incidence
@check("C17", "rank-chain-degenerate", "numeric")
def c17_numeric():
    t, bad = RankTable(), []
    for m in (2, 3, 4):
        for s in SEEDS:
            cases = [("random", random_scene(m, 170 + s)), ("collinear centres, point on line", cf.collinear_centres(m, s))]
            for label, sc in cases:
                xs, l1 = _points(sc, m), sc.coimage(1)
                _, a = t.add(f"{label} M_lp m={m}", M_lp(l1, xs, sc.cams))
                _, b = t.add(f"{label} N_p m={m}", N_p(xs, sc.cams))
                if not 1 <= a.rank <= b.rank - (m + 1) <= 2:
                    bad.append((label, m, a.rank, b.rank))
    return t.evidence("holds", "mpmath and exact ranks: 1 <= rank M_lp <= rank N_p - (m+1) <= 2", SEEDS,
                      {"violations": bad}, ok=not bad)


def c20_ranks(seeds):
    t = table()
    for m in (3, 4, 5):
        for s in seeds:
            sc = random_scene(m, 200 + s, extra_lines_per_view=1)
            ls = {i: sc.lines_through_point(i)[0] for i in range(2, m + 1)}
            t.add(f"one line per view, all different, m={m}", M_pl(sc.image(1), ls, sc.cams), 1)
            t.add(f"lines not through the point m={m}", M_pl(sc.image(1), {i: sc.coimage(i, sp.Matrix([1, 2, 3, 1])) + sp.Matrix([0, 0, 1])
                                                                        for i in range(2, m + 1)}, sc.cams), 2)
    return t.evidence("holds", "rank M_pl with a different 3-D line through p in every view (exact, mpmath)", seeds)


register_both("C20", "distinct-lines-through-point", c20_ranks, SEEDS, OTHER_SEEDS)


def c21(seeds):
    t, notes = table(), []
    for m in (2, 3, 4):
        for s in seeds:
            sc = random_scene(m, 210 + s, plane=True)
            xs, ls = _points(sc, m), _lines(sc, m)
            t.add(f"M_p+plane m={m}", M_p(xs, sc.cams, sc.plane), 1)
            t.add(f"M_l+plane m={m}", M_l(ls, sc.cams, sc.plane), 1)
            t.add(f"M_lp+plane m={m}", M_lp(ls[1], xs, sc.cams, sc.plane), 2)
            t.add(f"M_pl+plane m={m}", M_pl(xs[1], ls, sc.cams, sc.plane), 1)
            cc = cf.collinear_centres(m, s)
            cc.plane = cf.plane_through(cc.X, cc.V, rng=random.Random(s))
            r0 = exact_rank(M_p(_points(cc, m), cc.cams))
            e, _ = t.add(f"collinear centres+point on line, with plane m={m}", M_p(_points(cc, m), cc.cams, cc.plane))
            notes.append((m, r0, e))
    resolved = all(r0 == 0 and e == 1 for _, r0, e in notes)
    return t.evidence("holds", "exact and mpmath ranks with the plane rows of Cor. 5 on coplanar scenes", seeds,
                      {"(m, rank M_p, rank with plane row) on the centre line": notes,
                       "plane row lifts the rank-0 degeneracy": resolved})


register_both("C21", "plane-rows-keep-bounds", c21, SEEDS, OTHER_SEEDS)


@check("C22", "homography-vanishes", "exact")
def c22_values():
    worst, exact_ok = 0, True
    for m in (2, 3, 4):
        for s in SEEDS:
            sc = random_scene(m, 220 + s, plane=True)
            pi1, pi2 = sc.plane
            for i in range(2, m + 1):
                H = sc.cams[i].R - sc.cams[i].T * pi1 / pi2
                v = hat(sc.image(i)) * H * sc.image(1)
                exact_ok &= v == sp.zeros(3, 1)
                lv = sc.coimage(i).T * H * hat(sc.coimage(1))
                exact_ok &= lv == sp.zeros(1, 3)
                with mpmath.workdps(DPS):
                    worst = max(worst, float(mpmath.mnorm(to_mp(hat(sc.image(i))) * to_mp(H) * to_mp(sc.image(1)), 1)))
    return Evidence(verdict_of(exact_ok and worst < 1e-40), "(46) and (47) with pi^2 != 0 on exact coplanar scenes, "
                    "exactly and at dps 50", "QQ and mpmath dps=50", {"exact zero": exact_ok, "max residual": worst},
                    seed=SEEDS)


def c23(seeds):
    t = table()
    for m in (3, 4):
        for s in seeds:
            cams, imgs = coplanar_points(m, 230 + s)
            l = {i: hat(imgs[i][0]) * imgs[i][1] for i in imgs}
            t.add(f"line through two coplanar points m={m}", M_l(l, cams), 1)
            cams, imgs = coplanar_points(m, 230 + s, coplanar=False)
            l = {i: hat(imgs[i][0]) * imgs[i][1] for i in imgs}
            t.add(f"line through two points, no plane assumed m={m}", M_l(l, cams), 1)
            cams, imgs = coplanar_points(m, 230 + s)
            x5 = {i: virtual_features(imgs[i])[2] for i in imgs}
            t.add(f"intersection of two coplanar lines m={m}", M_p(x5, cams), 1)
            cams, imgs = coplanar_points(m, 230 + s, coplanar=False)
            x5 = {i: virtual_features(imgs[i])[2] for i in imgs}
            t.add(f"'intersection' of two skew lines m={m}", M_p(x5, cams), 2)
    return t.evidence("holds", "exact and mpmath ranks of the dual virtual features (48)", seeds, {
        "finding": "points -> line needs no plane; lines -> point needs coplanarity (skew lines give rank 2)"})


register_both("C23", "duality", c23, SEEDS, OTHER_SEEDS)


def c24(seeds):
    t = table()
    for m in (2, 3, 4):
        for s in seeds:
            cams, imgs = coplanar_points(m, 240 + s)
            t.add(f"coplanar m={m}", M_tilde_pl(imgs, cams), 1)
            cams, imgs = coplanar_points(m, 240 + s, coplanar=False)
            t.add(f"not coplanar m={m}", M_tilde_pl(imgs, cams), 2)
    from theory.tables import InstanceSpec, build_instance
    degrees = set()
    for m in (2, 3):
        rec = build_instance(InstanceSpec(m, "coplanar"))["record"]
        for mn in rec["minors"]:
            degrees |= set(mn["feature_degrees"].values())
    iff = not t.disagreements
    quadratic = degrees == {2} or 2 in degrees
    verdict = "fails" if not iff else ("holds" if quadratic else "refined")
    return Evidence(verdict, "exact and mpmath ranks of (49) for coplanar and non-coplanar points; degrees of its minors "
                    "in each point image (symbolic cameras, m = 2, 3)", "QQ and mpmath dps=50",
                    {**t.numbers(), "degrees in a single image x_i^j": sorted(degrees)}, seed=seeds)


register_both("C24", "coplanarity-and-degree", c24, SEEDS, OTHER_SEEDS)


# ---------------------------------------------------------------- Section 4: Theorem 1
def _theorem1_numeric(plane: bool) -> Evidence:
    t = RankTable()
    for m in range(2, 7):
        for P in all_patterns(m, plane):
            sc = random_scene(m, 2500 + m, plane=plane)
            t.add(f"m={m} {P}", pattern_matrix(P, sc.features(P), sc.cams, sc.plane), P.rank_bound)
    for m in (3, 4):
        for P in all_patterns(m, plane):
            for label, sc in (("collinear centres", cf.collinear_centres(m, 2500 + m)),
                              ("point at infinity", cf.collinear_centres(m, 2500 + m, False))):
                if label == "point at infinity":
                    sc.X = sp.Matrix(list(sc.X[:3]) + [0])
                if plane:
                    sc.plane = cf.plane_through(sc.X, sc.V, rng=random.Random(m))
                e, d = t.add(f"{label} {P}", pattern_matrix(P, sc.features(P), sc.cams, sc.plane))
                if not P.rank_lower_bound <= e <= P.rank_bound:
                    t.rows[-1]["expected"] = -1
    return t.evidence("holds-generic", "mpmath rank (dps 50) equals the exact rank and the bound at random scenes; within "
                      "the bounds on degenerate scenes", tuple(2500 + m for m in range(2, 7)))


@check("C25", "mpmath-all-patterns", "numeric")
def c25_numeric():
    return _theorem1_numeric(False)


@check("C27", "mpmath-all-patterns-plane", "numeric")
def c27_numeric():
    return _theorem1_numeric(True)


def c28(seeds):
    t = table()
    for m in (3, 4):
        for P in all_patterns(m):
            sc = random_scene(m, 280 + m)
            sc.X = sp.Matrix(list(sc.X[:3]) + [0])
            t.add(f"point at infinity {P}", pattern_matrix(P, sc.features(P), sc.cams), P.rank_bound)
            sc.V = sp.Matrix(list(sc.V[:3]) + [0])
            t.add(f"point and line at infinity {P}", pattern_matrix(P, sc.features(P), sc.cams), P.rank_bound)
    fold = {}
    for name, q in (("flat", (1, 0)), ("folded", (2, 1))):
        cams, verts = cf.folded_sheet(281, q)
        sc = cf.Scene(cams, verts[0], verts[1])
        imgs = {i: [sc.image(i, v) for v in verts] for i in range(1, 5)}
        corner_ranks = []
        for a in range(4):
            nb = [verts[(a + 1) % 4], verts[(a - 1) % 4]]
            xs = {i: sc.image(i, verts[a]) for i in range(1, 5)}
            lines = {i: [hat(sc.image(i, verts[a])) * sc.image(i, b) for b in nb] for i in range(2, 5)}
            corner_ranks.append(t.add(f"{name}: vertex {a} with its edges", M_corner(xs, lines, cams), 1)[0])
        e, _ = t.add(f"{name}: (49) on the four vertices", M_tilde_pl(imgs, cams), 1 if name == "flat" else 2)
        fold[name] = {"vertex ranks": corner_ranks, "(49) rank": e}
    ok = not t.disagreements
    return Evidence("refined" if ok else "fails", "exact and mpmath ranks at infinity, and for a square folded along "
                    "its diagonal", "QQ and mpmath dps=50", {**t.numbers(), "sheet": fold,
                    "finding": "vertex-and-edge conditions survive the fold; the coplanarity condition (49) of the "
                               "sheet does not (rank 1 -> 2): only incidences that the map keeps are kept"}, seed=(281, 283, 284))


register_both("C28", "infinity-and-folding", c28, SEEDS, OTHER_SEEDS)


def c29(seeds):
    t = table()
    for m in (3, 4, 5):
        for s in seeds:
            sc = random_scene(m, 290 + s, extra_lines_per_view=2)
            xs = _points(sc, m)
            M = M_p(xs, sc.cams)
            t.add(f"view {m} occluded m={m}", M[:-3, :], 1)
            lines = {i: sc.lines_through_point(i) for i in range(2, m + 1)}
            Dp = {i: (hat(xs[i]) if i != 2 else sp.Matrix.vstack(*[l.T for l in lines[2]])) for i in range(2, m + 1)}
            from theory.matrices import multiple_view_matrix
            t.add(f"point of view 2 replaced by two lines through it m={m}", multiple_view_matrix(xs[1], Dp, sc.cams), 1)
            other = random_scene(m, 990 + s)
            bad = dict(xs)
            bad[m] = other.image(m)
            t.add(f"view {m} mismatched m={m}", M_p(bad, sc.cams), 2)
    return t.evidence("holds-generic", "exact and mpmath ranks with rows omitted, a point replaced by lines, and a "
                      "mismatched view", seeds)


register_both("C29", "occlusion-and-mismatch", c29, SEEDS, OTHER_SEEDS)


# ---------------------------------------------------------------- Section 5
@check("C30", "lines-through-point-counterexample", "exact")
def c30():
    sc = random_scene(4, 300, extra_lines_per_view=1)
    ls = {i: sc.lines_through_point(i)[0] for i in range(2, 5)}
    P = Pattern.parse("plll")
    M = pattern_matrix(P, {1: sc.image(1), **ls}, sc.cams)
    t = RankTable()
    r, _ = t.add("plll, a different line through p in each view", M, 1)
    Nl = sp.Matrix.vstack(*[ls[i].T * sc.cams[i].Pi for i in range(2, 5)])
    rn, _ = t.add("N_l of l_2, l_3, l_4 (2 if one 3-D line)", Nl, 3)
    ok = not t.disagreements
    cex = {"R": {i: [[str(e) for e in sc.cams[i].R.row(k)] for k in range(3)] for i in sc.cams},
           "T": {i: [str(e) for e in sc.cams[i].T] for i in sc.cams}, "x1": [str(e) for e in sc.image(1)],
           "l": {i: [str(e) for e in ls[i]] for i in ls}}
    return Evidence("fails" if ok else "open", "exact counterexample: rank M = 1 (case 2) with three lines that are not "
                    "one 3-D line (they only pass through p, Lemma 4)", "QQ and mpmath dps=50",
                    {**t.numbers(), "counterexample": cex}, seed=300)


def c31(seeds):
    t = table()
    P = Pattern.parse("plllpp")
    for s in seeds:
        sc = cf.fig8_scene(310 + s)
        t.add("Fig. 8 configuration", pattern_matrix(P, sc.features(P), sc.cams), 0)
        for eps in (sp.Rational(1, 10), sp.Rational(1, 10**6)):
            sc = cf.fig8_scene(310 + s, eps)
            t.add(f"p lifted off the plane by {eps}", pattern_matrix(P, sc.features(P), sc.cams), 1)
        sc = random_scene(6, 310 + s)
        t.add("generic", pattern_matrix(P, sc.features(P), sc.cams), 1)
    return t.evidence("holds", "exact and mpmath ranks of (55) in the configuration of Fig. 8 and near it", seeds)


register_both("C31", "fig8-rank-zero", c31, SEEDS, OTHER_SEEDS)


def c32(seeds):
    t = table()
    for m in (2, 3, 4, 5):
        for s in seeds:
            sc = random_scene(m, 320 + s)
            t.add(f"generic m={m}", M_lp(sc.coimage(1), _points(sc, m), sc.cams), 2)
            sc, l1 = cf.lp_rank_one(m, 320 + s)
            t.add(f"paper's conditions + centres on a line parallel to d m={m}", M_lp(l1, _points(sc, m), sc.cams), 1)
            sc, l1 = cf.lp_rank_one(m, 320 + s, centres_on_a_line=False)
            t.add(f"paper's conditions only m={m}", M_lp(l1, _points(sc, m), sc.cams), 1 if m == 2 else 2)
            sc, l1 = cf.lp_rank_one(m, 320 + s, eps=sp.Rational(1, 100))
            t.add(f"last centre off the plane m={m}", M_lp(l1, _points(sc, m), sc.cams), 2)
    sc, l1 = cf.lp_rank_one(3, 323, centres_on_a_line=False)
    cex = {"l1": [str(v) for v in l1], "d": [str(v) for v in sc.X[:3]],
           "centres": {i: [str(v) for v in cf.centre(c)] for i, c in sc.cams.items()},
           "R": {i: [[str(e) for e in c.R.row(k)] for k in range(3)] for i, c in sc.cams.items()},
           "rank M_lp": exact_rank(M_lp(l1, _points(sc, 3), sc.cams))}
    return t.evidence("refined", "exact and mpmath ranks of M_lp: the paper's conditions with and without the centres on a "
                      "line parallel to d", seeds, {"counterexample to 'if' (m = 3)": cex})


register_both("C32", "lp-rank-one-conditions", c32, SEEDS, OTHER_SEEDS)


def c33(seeds):
    t = table()
    P = Pattern.parse("lpppl")
    for s in seeds:
        sc, l1 = cf.fig10_scene(330 + s)
        feats = {1: l1, 5: sc.coimage(5), **{i: sc.image(i) for i in (2, 3, 4)}}
        t.add("Fig. 10 (centres o_2..o_4 on a line through the point at infinity)", pattern_matrix(P, feats, sc.cams), 1)
        sc, l1 = cf.lp_rank_one(4, 330 + s, centres_on_a_line=False)
        sc.cams[5] = cf.camera_at(sp.Matrix([20, 1, 2]), random.Random(s))
        feats = {1: l1, 5: sc.coimage(5), **{i: sc.image(i) for i in (2, 3, 4)}}
        t.add("paper's conditions only", pattern_matrix(P, feats, sc.cams))
    return t.evidence("holds", "exact and mpmath rank of (59) in a Fig. 10 configuration", seeds)


register_both("C33", "fig10-rank-one", c33, SEEDS, OTHER_SEEDS)


# ---------------------------------------------------------------- Section 6
def corner_points(seed: int, n: int, lines_per_corner: int):
    """``n`` random finite points with depth ``Z != 0`` in view 1, each with ``lines_per_corner`` random 3-D lines
    through it (given by a second point): the corners and edges of (60)-(62)."""
    rng = random.Random(seed)
    out = []
    while len(out) < n:
        X = sp.Matrix([rng.randint(-9, 9), rng.randint(-9, 9), rng.randint(1, 12), 1])
        out.append((X, [sp.Matrix([rng.randint(-9, 9) for _ in range(3)] + [1]) for _ in range(lines_per_corner)]))
    return out


def corner_rows(cam, corners):
    """``(lambda_1^j, x_1^j, x_i^j, [l_i^{kj}])`` for :func:`theory.matrices.P_i`, with ``x_1`` normalised
    (``lambda_1 = Z``) and ``x_i = Pi_i X``, ``l_i = x_i x (Pi_i V)``."""
    rows = []
    for X, Vs in corners:
        xi = cam.Pi * X
        rows.append((X[2], X[:3, :] / X[2], xi, [hat(xi) * (cam.Pi * V) for V in Vs]))
    return rows


def c34(seeds):
    ok, num = True, True
    t = table()
    for m in (2, 3, 4):
        for s in seeds:
            cams = random_cameras(m, random.Random(340 + s))
            ((X, Vs),) = corner_points(340 + s, 1, 3)
            sc = cf.Scene(cams, X, Vs[0])
            xs = {1: X[:3, :] / X[2], **{i: sc.image(i) for i in range(2, m + 1)}}
            lines = {i: [hat(sc.image(i)) * sc.image(i, V) for V in Vs] for i in range(2, m + 1)}
            M = M_corner(xs, lines, cams)
            ok &= M * sp.Matrix([X[2], 1]) == sp.zeros(M.rows, 1)
            t.add(f"M^j m={m}", M, 1)
            v = null_vector(M)
            num &= abs(v[0] / v[1] - mpmath.mpf(int(X[2]))) < mpmath.mpf(10) ** -40
    return t.evidence("holds", "M^j [lambda_1, 1] = 0 exactly (x_1 normalised so lambda_1 = Z), rank 1, mpmath null "
                      "vector ratio", seeds, {"exact kernel": ok, "mpmath ratio": num}, ok=ok and num)


register_both("C34", "corner-kernel", c34, SEEDS, OTHER_SEEDS)


def _least_corners(lines_per_corner: int, point_rows: bool, seed: int = 350, most: int = 14):
    cam = random_cameras(2, random.Random(seed))[2]
    corners = corner_points(seed, most, lines_per_corner)
    for n in range(1, most + 1):
        if exact_rank(P_i(corner_rows(cam, corners[:n]), point_rows)) == 11:
            return n
    return None


@check("C35", "least-features-for-rank-11", "exact")
def c35():
    found = {"points only": _least_corners(0, True), "one line per corner": _least_corners(1, False),
             "two lines per corner": _least_corners(2, False), "three lines per corner": _least_corners(3, False),
             "point and three lines per corner": _least_corners(3, True)}
    cam = random_cameras(2, random.Random(351))[2]
    P8 = P_i(corner_rows(cam, corner_points(351, 8, 3)))
    r8, d = exact_rank(P8), numerical_rank(P8, DPS)
    matches_paper = found["points only"] == 7 and found["one line per corner"] == 12
    return Evidence("holds" if matches_paper and r8 == 11 else ("refined" if r8 == 11 else "fails"),
                    "exact rank of P_i (62) for growing numbers of generic corners (exact random scenes, seed 350); "
                    "exact and mpmath rank of the paper's 8-corner P_i (seed 351)", "QQ and mpmath dps=50",
                    {"least corners for rank 11": found, "8 corners with 3 edges: exact / mpmath rank": [r8, d.rank],
                     "gap": d.gap}, seed=(350, 351))


@check("C36", "projection-recovers-motion", "numeric")
def c36():
    worst_R, worst_T, exact_ok = 0, 0, True
    for s in SEEDS:
        cam = random_cameras(2, random.Random(360 + s))[2]
        P = P_i(corner_rows(cam, corner_points(3600 + s, 8, 3)))
        ns = P.nullspace()
        exact_ok &= len(ns) == 1
        if len(ns) != 1:
            continue
        v = ns[0]
        Rt, Tt = sp.Matrix(3, 3, list(v[:9])), v[9:, :]
        with mpmath.workdps(DPS):
            U, S, V = mpmath.svd_r(to_mp(Rt))
            UV = U * V
            sgn = mpmath.sign(mpmath.det(UV))
            R = sgn * UV
            T = sgn / mpmath.cbrt(S[0] * S[1] * S[2]) * to_mp(Tt)
            worst_R = max(worst_R, float(mpmath.mnorm(R - to_mp(cam.R), 1)))
            worst_T = max(worst_T, float(mpmath.mnorm(T - to_mp(cam.T), 1)))
    return Evidence(verdict_of(exact_ok and worst_R < 1e-40 and worst_T < 1e-40), "exact null space of P_i (8 corners, "
                    "3 edges each), then (63)-(64) at dps 50", "QQ and mpmath dps=50",
                    {"null space dimension 1": exact_ok, "max |R - R_true|": worst_R, "max |T - T_true|": worst_T},
                    seed=SEEDS)


@check("C36", "projection-exact", "exact")
def c36_exact():
    """For noise-free data the null vector is ``c [vec R; T]``; then ``R~ R~^T = c^2 I``, ``det R~ = c^3`` and
    (63)-(64) reduce to ``R = R~ / c``, ``T = T~ / c`` with ``c = cbrt(det R~)`` (sign included): checked over QQ."""
    ok, cs = True, []
    for s in SEEDS:
        cam = random_cameras(2, random.Random(360 + s))[2]
        (v,) = P_i(corner_rows(cam, corner_points(3600 + s, 8, 3))).nullspace()
        Rt, Tt = sp.Matrix(3, 3, list(v[:9])), v[9:, :]
        c = sp.nsimplify(sp.real_root(Rt.det(), 3))
        cs.append(str(c))
        ok &= c.is_rational and Rt * Rt.T == c ** 2 * sp.eye(3) and Rt / c == cam.R and Tt / c == cam.T
    return Evidence(verdict_of(ok), "exact null space of P_i and the exact form of (63)-(64)", "QQ",
                    {"scales c": cs, "recovered exactly": ok}, seed=SEEDS)


# ---------------------------------------------------------------- exhaustive versions (python -m pytest --exhaustive)
@check("C25", "mpmath-and-exact-m7-many-seeds", "numeric", exhaustive=True)
def c25_exhaustive():
    t = RankTable()
    for m in range(2, 8):
        for P in all_patterns(m, None):
            for s in range(5):
                sc = random_scene(m, 9000 + 10 * m + s, plane=P.plane)
                t.add(f"m={m} {P}", pattern_matrix(P, sc.features(P), sc.cams, sc.plane), P.rank_bound)
    return t.evidence("holds-generic", "every pattern with and without plane, m = 2..7, 5 seeds each", "9000+")


@check("C04", "rank-relation-many-seeds", "exact", exhaustive=True)
def c04_exhaustive():
    t, bad = RankTable(), []
    for m in (2, 3, 4, 5, 6):
        for s in range(20):
            for label, sc in (("random", random_scene(m, 5000 + s)), ("baseline", cf.point_on_baseline(m, 5000 + s)),
                              ("collinear on", cf.collinear_centres(m, 5000 + s)),
                              ("collinear off", cf.collinear_centres(m, 5000 + s, False))):
                xs = _points(sc, m)
                rm, _ = t.add(label, M_p(xs, sc.cams))
                rn, _ = t.add(label + " N_p", N_p(xs, sc.cams))
                if rm != rn - (m + 2):
                    bad.append((label, m, s))
    return t.evidence("holds", "Lemma 1 on 400 exact scenes, m = 2..6", "5000+", {"violations": bad}, ok=not bad)


# ---------------------------------------------------------------- numeric evaluation of the names of minors
def _evaluate_names(patterns, want, select=lambda pat, c: True, seed=0) -> Evidence:
    """At random points of all variables (images, R, T, pi), the minor divided by ``monomial * matched``
    must be one constant: an mpmath (dps 50) cross-check of the exact identities of the classification."""
    rng = random.Random(seed)
    worst, n, names = 0, 0, {}
    for pat in patterns:
        for c in classified(pat):
            if not select(pat, c):
                continue
            names[c.name] = names.get(c.name, 0) + 1
            if c.matched is None or not want(c.name):
                return Evidence("fails", "evaluate minors against their classical names", "mpmath dps=50",
                                {"unmatched": [pat, c.minor.rows, c.minor.cols, c.name]}, seed=seed)
            worst = max(worst, _eval_ratio(c.minor.poly, c.monomial * c.matched, list(c.minor.poly.ring.symbols), rng, 2))
            n += 1
    return Evidence(verdict_of(n > 0 and worst < 1e-40), "minor / (monomial * matched classical polynomial) at 2 random "
                    "points of all variables, mpmath dps 50", "mpmath dps=50",
                    {"minors": n, "names": names, "max relative spread": float(worst)}, seed=seed)


@check("C18", "evaluate-factorisation", "numeric")
def c18_numeric():
    ev = _evaluate_names(["lpp"], lambda n: "trilinear" in n, seed=181)
    if ev.verdict == "holds":
        ev.verdict = "refined"  # each degree-5 minor is a monomial times a trilinear: the sharper statement
    return ev


@check("C19", "evaluate-quadrilinears", "numeric")
def c19_numeric():
    from theory.checks.minors_checks import block_of
    return _evaluate_names(["lppp"], lambda n: n.startswith("quadrilinear"),
                           lambda pat, c: sorted(block_of(pat, r) for r in c.minor.rows) == [2, 3, 4], seed=191)


@check("C20", "evaluate-41", "numeric")
def c20_numeric():
    return _evaluate_names(["pll", "plll"], lambda n: n == "point-line-line (41)", seed=201)


@check("C22", "evaluate-homographies", "numeric")
def c22_numeric():
    from theory.checks.minors_checks import block_of
    return _evaluate_names(["ppp+plane", "lll+plane"], lambda n: n.startswith("homography") or "trilinear" in n,
                           lambda pat, c: 0 in {block_of(pat, r) for r in c.minor.rows}
                           and c.name.startswith("homography"), seed=221)


@check("C05", "null-vector-other-scenes", "numeric")
def c05_numeric():
    worst, inf_last = 0, 0
    for m in (2, 3, 4):
        for s in OTHER_SEEDS:
            sc = random_scene(m, 50 * m + s)
            xs = _points(sc, m)
            xs[1] = sc.X[:3, :] / sc.X[2]
            v = null_vector(M_p(xs, sc.cams))
            worst = max(worst, float(abs(v[0] / v[1] - mpmath.mpf(int(sc.X[2].p)) / int(sc.X[2].q))))
            sc.X = sp.Matrix(list(sc.X[:3]) + [0])
            xi = _points(sc, m)
            xi[1] = sc.X[:3, :] / sc.X[2]
            w = null_vector(M_p(xi, sc.cams))
            inf_last = max(inf_last, float(abs(w[1] / w[0])))
    ok = worst < 1e-40 and inf_last < 1e-40
    return Evidence("refined" if ok else "fails", "mpmath null vector of M_p on other scenes: ratio = lambda_1 for finite "
                    "points; second entry 0 for points at infinity", "mpmath dps=50",
                    {"max |v0/v1 - lambda_1|": worst, "max |w1/w0| at infinity": inf_last}, seed=OTHER_SEEDS)


@check("C12", "direction-and-distance-mpmath", "numeric")
def c12_numeric():
    worst = 0
    with mpmath.workdps(DPS):
        for m in (3, 4):
            for s in OTHER_SEEDS:
                sc = random_scene(m, 1200 + s, calibrated=False)
                d = sc.V[:3, :] - sc.X[:3, :]
                ls = _lines(sc, m)
                M = to_mp(M_l(ls, sc.cams))
                n1 = mpmath.sqrt(sum(mpmath.mpf(int(v)) ** 2 for v in ls[1]))  # |l_1| = 1 rescales hat(l_1) only
                X, D = to_mp(sc.X[:3, :]), to_mp(d)
                dist = mpmath.norm(mpmath.matrix([X[1] * D[2] - X[2] * D[1], X[2] * D[0] - X[0] * D[2],
                                                  X[0] * D[1] - X[1] * D[0]])) / mpmath.norm(D)
                for r in range(M.rows):
                    v = mpmath.matrix([M[r, k] / n1 / M[r, 3] for k in range(3)])
                    cross = [v[1] * D[2] - v[2] * D[1], v[2] * D[0] - v[0] * D[2], v[0] * D[1] - v[1] * D[0]]
                    worst = max(worst, float(max(abs(x) for x in cross) / mpmath.norm(v)), float(abs(1 / mpmath.norm(v) - dist)))
    return Evidence(verdict_of(worst < 1e-40), "rows of M_l at dps 50 on other scenes (uncalibrated R_i): v parallel to "
                    "the direction and 1/|v| = distance", "mpmath dps=50", {"max error": worst}, seed=OTHER_SEEDS)


@check("C30", "counterexamples-other-seeds", "numeric")
def c30_numeric():
    t = RankTable(exact=False)
    for s in OTHER_SEEDS:
        sc = random_scene(4, 3000 + s, extra_lines_per_view=1)
        ls = {i: sc.lines_through_point(i)[0] for i in range(2, 5)}
        t.add("plll with different lines through p", pattern_matrix(Pattern.parse("plll"), {1: sc.image(1), **ls}, sc.cams), 1)
        t.add("their N_l", sp.Matrix.vstack(*[ls[i].T * sc.cams[i].Pi for i in range(2, 5)]), 3)
    ok = not t.disagreements
    return Evidence("fails" if ok else "open", "mpmath ranks of more counterexamples (other seeds)", "mpmath dps=50",
                    t.numbers(), seed=tuple(3000 + s for s in OTHER_SEEDS))


@check("C35", "rank-11-mpmath-other-scenes", "numeric")
def c35_numeric():
    out = {}
    for label, lpc, pr, n in (("6 points", 0, True, 6), ("5 points", 0, True, 5), ("11 single lines", 1, False, 11),
                              ("10 single lines", 1, False, 10), ("6 corners with 2 lines", 2, False, 6)):
        cam = random_cameras(2, random.Random(3500))[2]
        P = P_i(corner_rows(cam, corner_points(3501, n, lpc)), pr)
        out[label] = numerical_rank(P, DPS).rank
    ok = out == {"6 points": 11, "5 points": 10, "11 single lines": 11, "10 single lines": 10, "6 corners with 2 lines": 11}
    return Evidence("refined" if ok else "fails", "mpmath rank of P_i on other scenes at the minimal counts and one below",
                    "mpmath dps=50", {"ranks": out}, seed=(3500, 3501))


# ---------------------------------------------------------------- C09: which view carries the exception
def _c09_case(seed: int):
    """p on the baseline o_1 o_3 (block 3 of M_p vanishes); x_2 a random point, not p's image."""
    sc = cf.point_on_baseline(3, seed, view=3)
    xs = _points(sc, 3)
    rng = random.Random(seed)
    xs[2] = sp.Matrix([rng.randint(-9, 9) for _ in range(3)])
    M = M_p(xs, sc.cams)
    tri = [M[r, 0] * M[s, 1] - M[r, 1] * M[s, 0] for r in range(3) for s in range(3, 6)]
    bil = classical.bilinear(xs[1], xs[2], sp.eye(3).row_join(sp.zeros(3, 1)), sc.cams[2].Pi)[0]
    own = cf.point_on_baseline(3, seed, view=2)
    M_own = M_p(_points(own, 3), own.cams)
    own_bil = [M_own[r, 0] * M_own[s, 1] - M_own[r, 1] * M_own[s, 0] for r in range(3) for s in range(r + 1, 3)]
    return sc, xs, tri, bil, own_bil


@check("C09", "exception-is-the-other-view", "exact")
def c09():
    rows = []
    for s in SEEDS:
        sc, xs, tri, bil, own_bil = _c09_case(900 + s)
        rows.append({"seed": 900 + s, "trilinears (19), views 2,3": "all zero" if all(t == 0 for t in tri) else "not zero",
                     "bilinear (18), views 1,2": str(bil), "block 2 zero => bilinear (1,2) trivially zero":
                     all(b == 0 for b in own_bil)})
    counter = all(r["trilinears (19), views 2,3"] == "all zero" and r["bilinear (18), views 1,2"] != "0" for r in rows)
    vacuous = all(r["block 2 zero => bilinear (1,2) trivially zero"] for r in rows)
    sc, xs, *_ = _c09_case(903)
    return Evidence("refined" if counter and vacuous else "fails",
                    "exact: p on the baseline o_1 o_3 with an unrelated x_2: all 9 trilinears of views (1,2,3) vanish while the "
                    "bilinear (1,2) does not; and p on o_1 o_2 makes the bilinear (1,2) vanish trivially", "QQ",
                    {"cases": rows, "counterexample (seed 903)": {"x": {i: [str(v) for v in xs[i]] for i in xs},
                     "R": {i: [[str(e) for e in c.R.row(k)] for k in range(3)] for i, c in sc.cams.items()},
                     "T": {i: [str(e) for e in c.T] for i, c in sc.cams.items()}}}, seed=tuple(900 + s for s in SEEDS))


@check("C09", "exception-mpmath-other-seeds", "numeric")
def c09_numeric():
    worst_tri, least_bil = 0.0, float("inf")
    for s in OTHER_SEEDS:
        sc, xs, tri, bil, _ = _c09_case(960 + s)
        with mpmath.workdps(DPS):
            scale = float(mpmath.mnorm(to_mp(M_p(xs, sc.cams)), 1)) ** 2
            worst_tri = max(worst_tri, max(float(abs(to_mp(sp.Matrix([t]))[0])) for t in tri) / scale)
            least_bil = min(least_bil, float(abs(to_mp(sp.Matrix([bil]))[0])) / scale)
    ok = worst_tri < 1e-40 and least_bil > 1e-6
    return Evidence("refined" if ok else "fails", "the same configuration on other seeds, values at dps 50 relative to "
                    "|M_p|^2", "mpmath dps=50", {"max |trilinear|": worst_tri, "min |bilinear|": least_bil},
                    seed=tuple(960 + s for s in OTHER_SEEDS))


@check("C13", "ideal-piece-mpmath-other-cameras", "numeric")
def c13_numeric():
    """dim of the true (1,1,1,1) piece for four views of a line from the mpmath rank (dps 50) of the evaluation
    matrix of its 81 monomials at 130 line images, at cameras and samples the exact check did not use."""
    from theory.checks.minors_checks import line_image_samples
    from theory.ideals import evaluation_matrix, monomials
    from theory.minors import image_groups
    from theory.symbols import line_coimage
    rng = random.Random(1313)
    cams = random_cameras(4, rng)
    R, _ = polynomial_ring([s for i in range(1, 5) for s in line_coimage(i)], sp.QQ)
    monos = monomials(image_groups(R, 4), (1, 1, 1, 1), R.ngens)
    pts = line_image_samples(cams, rng, 130)
    E = evaluation_matrix(pts, monos)
    d = numerical_rank(E, DPS)
    dim = len(monos) - d.rank
    return Evidence("refined" if dim == 30 else "fails", "81 - mpmath rank of the 130 x 81 evaluation matrix; 30 is what "
                    "the three-view constraints span and 24 what the minors of M_l span (exact check)", "mpmath dps=50",
                    {"dim (1,1,1,1) piece": dim, "gap": d.gap}, seed=1313)


# ---------------------------------------------------------------- Section 6: Algorithm 1
def _alg1_errors(pts, lns, motions_true, depths_true):
    from .factorization import algorithm1
    r = algorithm1(pts, lns)
    lam1 = depths_true[0]
    eR = max(float(np.linalg.norm(R - Rt)) for (R, _), (Rt, _) in zip(r.motions, motions_true))
    eT = max(float(np.linalg.norm(T - Tt / lam1)) for (_, T), (_, Tt) in zip(r.motions, motions_true))
    a = depths_true / lam1
    return {"|R - R_true|": eR, "|T - T_true / lambda_1^1|": eT,
            "structure |alpha - alpha~| / |alpha|": float(np.linalg.norm(r.depths - a) / np.linalg.norm(a)),
            "iterations": r.iterations}


@check("C37", "noise-free-cubes", "numeric")
def c37():
    """Noise-free images of the Sec. 7 scene in float64 (the data are exact up to one rounding)."""
    from . import cubes
    pts, lns = cubes.images()
    out = {label: _alg1_errors(pts, L, cubes.cameras(), cubes.true_depths())
           for label, L in (("points only", None), ("mixed", lns))}
    ok = all(v["|R - R_true|"] < 1e-12 and v["|T - T_true / lambda_1^1|"] < 1e-12
             and v["structure |alpha - alpha~| / |alpha|"] < 1e-12 for v in out.values())
    return Evidence(verdict_of(ok), "Algorithm 1 (numeric/factorization.py) on the four-cube scene without noise",
                    "float64", out, seed=0)


@check("C37", "noise-free-random-scenes", "numeric")
def c37_random():
    """Random calibrated scenes (rotations from integer quaternions, 12 points with 2 lines each, 3 and 5 views)."""
    rng = np.random.default_rng(37)
    out = {}
    for m in (3, 5):
        cams = random_cameras(m, random.Random(370 + m))
        mot = [(np.array(c.R.tolist(), float), np.array(c.T.tolist(), float).ravel()) for _, c in sorted(cams.items())]
        Xs = [np.r_[rng.uniform(-5, 5, 2), rng.uniform(15, 30)] for _ in range(12)]
        ends = [[X + rng.normal(size=3) for _ in range(2)] for X in Xs]
        pts, lns = [], []
        for R, T in [(np.eye(3), np.zeros(3))] + mot:
            pts.append([(R @ X + T) / (R @ X + T)[2] for X in Xs])
            lns.append([[np.cross(R @ X + T, R @ e + T) for e in E] for X, E in zip(Xs, ends)])
        out[f"m={m} mixed"] = _alg1_errors(pts, lns, mot, np.array([X[2] for X in Xs]))
        out[f"m={m} points only"] = _alg1_errors(pts, None, mot, np.array([X[2] for X in Xs]))
    ok = all(v["|R - R_true|"] < 1e-9 and v["structure |alpha - alpha~| / |alpha|"] < 1e-9 for v in out.values())
    return Evidence(verdict_of(ok), "Algorithm 1 on random noise-free scenes", "float64", out, seed=(37, 373, 375))


# ---------------------------------------------------------------- C08: the ideal of a point's images
def point_ideal_pieces(cams, rng, degrees, samples: int = 140) -> dict:
    """Per multidegree: dim of the true ideal piece of m images of a point (exact interpolation at ``samples``
    exact images ``x_i = R_i X + T_i``), and of the pieces generated by all bilinears, by all bilinears and
    trilinears (H&Z formulas, every pair and triple), and by the 2x2 minors of M_p."""
    from theory.ideals import generated_piece_dim, monomials, true_piece_dim
    from theory.minors import image_groups
    from theory.symbols import reference_camera
    m = len(cams) + 1
    xs = {i: point_image(i) for i in range(1, m + 1)}
    R, _ = polynomial_ring([s for i in range(1, m + 1) for s in xs[i]], sp.QQ)
    P = {1: reference_camera().Pi, **{i: c.Pi for i, c in cams.items()}}
    import itertools
    bil = [R(classical.bilinear(xs[a], xs[b], P[a], P[b])[0]) for a, b in itertools.combinations(range(1, m + 1), 2)]
    tri = [R(e) for a, b, c in itertools.combinations(range(1, m + 1), 3)
           for e in classical.trilinear("ppp", xs[a], xs[b], xs[c], P[a], P[b], P[c]) if e != 0]
    mp = [mn.poly for mn in minors(M_p(xs, cams), 2, m, (R, None))]
    pts = []
    while len(pts) < samples:
        X = sp.Matrix([rng.randint(-30, 30) for _ in range(3)] + [1])
        pts.append([v for i in range(1, m + 1) for v in P[i] * X])
    groups = image_groups(R, m)
    out = {}
    for d in degrees:
        monos = monomials(groups, d, R.ngens)
        assert len(monos) < samples
        out[str(d)] = {"true": true_piece_dim(pts, monos), "bilinears": generated_piece_dim(bil, d, R),
                       "bi+trilinears": generated_piece_dim(bil + tri, d, R), "M_p minors": generated_piece_dim(mp, d, R)}
    return out


C08_DEGREES_3 = [(1, 1, 0), (0, 1, 1), (1, 1, 1), (2, 1, 1), (1, 2, 1), (1, 1, 2)]


@check("C08", "ideal-pieces-generic-and-collinear", "exact")
def c08():
    generic = point_ideal_pieces(random_cameras(3, random.Random(81)), random.Random(82), C08_DEGREES_3)
    g4 = point_ideal_pieces(random_cameras(4, random.Random(83)), random.Random(84), [(1, 1, 1, 1)])
    coll = point_ideal_pieces(cf.collinear_centres(3, 85).cams, random.Random(86), C08_DEGREES_3)
    bt_generic = all(v["bi+trilinears"] == v["true"] for v in list(generic.values()) + list(g4.values()))
    bt_coll = all(v["bi+trilinears"] == v["true"] for v in coll.values())
    bi_generic = all(v["bilinears"] == v["true"] for v in generic.values())
    bi_coll = all(v["bilinears"] == v["true"] for v in coll.values())
    mp_generic = all(v["M_p minors"] == v["true"] for v in generic.values())
    verdict = "refined" if bt_generic and bt_coll else "fails"
    return Evidence(verdict, "multigraded pieces of the vanishing ideal of a point's images (exact interpolation, 140 "
                    "samples) against the ideals generated by all bilinears, all bilinears + trilinears, and the minors "
                    "of M_p", "QQ", {"generic m=3": generic, "generic m=4": g4, "collinear centres m=3": coll,
                                     "bi+tri generate (generic)": bt_generic, "bi+tri generate (collinear)": bt_coll,
                                     "bilinears alone suffice (generic)": bi_generic,
                                     "bilinears alone suffice (collinear)": bi_coll,
                                     "M_p minors generate (generic)": mp_generic}, seed=(81, 82, 83, 84, 85, 86))


@check("C08", "true-piece-mpmath-other-cameras", "numeric")
def c08_numeric():
    """dim of the true (1,1,1) piece for three views of a point: 27 - mpmath rank (dps 50) of the evaluation matrix
    at other generic and collinear cameras; exact spans give 10 for bi+trilinears and 9 / 7 for bilinears."""
    from theory.ideals import evaluation_matrix, monomials
    from theory.minors import image_groups
    from theory.symbols import reference_camera
    out = {}
    for label, cams in (("generic", random_cameras(3, random.Random(87))), ("collinear", cf.collinear_centres(3, 88).cams)):
        rng = random.Random(89)
        R, _ = polynomial_ring([s for i in (1, 2, 3) for s in point_image(i)], sp.QQ)
        monos = monomials(image_groups(R, 3), (1, 1, 1), R.ngens)
        P = {1: reference_camera().Pi, **{i: c.Pi for i, c in cams.items()}}
        pts = []
        for _ in range(60):
            X = sp.Matrix([rng.randint(-30, 30) for _ in range(3)] + [1])
            pts.append([v for i in (1, 2, 3) for v in P[i] * X])
        E = evaluation_matrix(pts, monos)
        d = numerical_rank(E, DPS)
        out[label] = {"dim (1,1,1) piece": len(monos) - d.rank, "gap": d.gap}
    ok = all(v["dim (1,1,1) piece"] == 10 for v in out.values())
    return Evidence("refined" if ok else "fails", "mpmath rank of the 60 x 27 evaluation matrix", "mpmath dps=50", out,
                    seed=(87, 88, 89))
