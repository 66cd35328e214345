"""Exact ranks over QQ at random rational scenes: generic ranks of every instance (Theorem 1, Cor. 7)."""
from __future__ import annotations

from .. import claims  # noqa: F401
from ..matrices import M_l, M_lp, N_l, N_p, pattern_matrix
from ..patterns import all_patterns
from ..ranks import exact_rank
from ..registry import Evidence, check, verdict_of
from ..scenes import random_scene
from ..symbols import hat

SEEDS = (1, 2)


def generic_rank(pattern, seed: int) -> int:
    sc = random_scene(pattern.views, seed, plane=pattern.plane)
    return exact_rank(pattern_matrix(pattern, sc.features(pattern), sc.cams, sc.plane))


def _theorem1(plane: bool, views=range(2, 7)) -> Evidence:
    mism, n = [], 0
    for m in views:
        for pat in all_patterns(m, plane):
            for s in SEEDS:
                r = generic_rank(pat, 1000 * m + s)
                n += 1
                if r != pat.rank_bound:
                    mism.append((str(pat), 1000 * m + s, r, pat.rank_bound))
    return Evidence(verdict_of(not mism, generic=True), "exact rank over QQ at random rational scenes (integer "
                    "quaternion rotations)", "QQ", {"instances": n, "views": list(views), "rank != bound": mism},
                    seed=tuple(1000 * m + s for m in views for s in SEEDS))


@check("C25", "generic-rank-exact")
def c25():
    return _theorem1(False)


@check("C27", "generic-rank-plane-exact")
def c27():
    return _theorem1(True)


@check("C11", "rank-relation-exact")
def c11_ranks():
    bad = []
    for m in range(2, 6):
        for s in SEEDS:
            sc = random_scene(m, 50 * m + s)
            ls = {i: sc.coimage(i) for i in range(1, m + 1)}
            rl, rn = exact_rank(M_l(ls, sc.cams)), exact_rank(N_l(ls, sc.cams))
            if not (rl == rn - 1 and 0 <= rl <= 1):
                bad.append((m, s, rl, rn))
    return Evidence(verdict_of(not bad), "exact ranks of M_l and N_l at random scenes", "QQ", {"violations": bad},
                    seed=SEEDS)


@check("C17", "rank-chain-exact")
def c17_ranks():
    bad, seen = [], []
    for m in range(2, 6):
        for s in SEEDS:
            sc = random_scene(m, 70 * m + s)
            l1 = sc.coimage(1)
            xs = {i: sc.image(i) for i in range(1, m + 1)}
            r_lp, r_np = exact_rank(M_lp(l1, xs, sc.cams)), exact_rank(N_p(xs, sc.cams))
            blocks = [exact_rank(hat(xs[i]) * sc.cams[i].R * hat(l1)) for i in range(2, m + 1)]
            seen.append((m, r_lp, r_np, min(blocks)))
            if not (1 <= r_lp <= r_np - (m + 1) <= 2 and min(blocks) >= 1):
                bad.append((m, s, r_lp, r_np, blocks))
    return Evidence(verdict_of(not bad), "exact ranks of M_lp, N_p and hat(x_i) R_i hat(l_1) at random scenes", "QQ",
                    {"(m, rank M_lp, rank N_p, min block rank)": seen, "violations": bad}, seed=SEEDS)
