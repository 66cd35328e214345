"""Constraint tables: for each instance of the multiple-view matrix, its minors and their classes.

An *instance* is a pattern of (50) (with or without the plane row (53)) or one of the special matrices
(60) (a point and three lines through it per view) and (49) (four points per view, through (48)).
Each record is plain data (JSON-ready) and is the same byte for byte on every run: no clocks, no
unordered iteration, every random choice from a recorded seed.
"""
from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass


from .classify import SPECIALIZATION_SEEDS, Classifier, pattern_slots
from .matrices import M_corner, M_tilde_pl, pattern_matrix, symbolic_instance
from .minors import minors, polynomial_ring
from .patterns import Pattern, all_patterns
from .ranks import exact_rank
from .scenes import coplanar_points, random_scene
from .symbols import line_coimage, point_image, symbol_info, symbolic_cameras

CORNER_LINES = 3
GENERIC_SEED_BASE = 7000


@dataclass(frozen=True, order=True)
class InstanceSpec:
    """What to build: ``kind`` is ``pattern``, ``corner`` (60) or ``coplanar`` (49)."""
    views: int
    kind: str
    pattern: str = ""

    @property
    def id(self) -> str:
        return f"m{self.views}-" + (self.pattern if self.kind == "pattern" else self.kind)


def paper_name(P: Pattern) -> str:
    """The paper's name for the instance of (50) that ``P`` describes."""
    a, rest = P.letters[0], P.letters[1:]
    if set(P.letters) == {"p"}:
        name = "M_p (16)"
    elif set(P.letters) == {"l"}:
        name = "M_l (23)"
    elif a == "l" and set(rest) == {"p"}:
        name = "M_lp (33)"
    elif a == "p" and set(rest) == {"l"}:
        name = "M_pl (39)"
    else:
        name = "M (50)"
    return name + (" with plane row (53)" if P.plane else "")


def default_specs(views=(2, 3, 4), patterns: list[str] | None = None, special: bool = True) -> list[InstanceSpec]:
    specs = []
    for m in views:
        pats = [Pattern.parse(p) for p in patterns if Pattern.parse(p).views == m] if patterns else all_patterns(m, None)
        specs += [InstanceSpec(m, "pattern", str(P)) for P in pats]
    if special and not patterns:
        if 3 in views:
            specs.append(InstanceSpec(3, "corner"))
        specs += [InstanceSpec(m, "coplanar") for m in (2, 3) if m in views]
    return specs


def _symbolic(spec: InstanceSpec):
    """``(matrix, slots, rank_bound, paper name, generic rank, generic seed)`` for ``spec``."""
    m, seed = spec.views, GENERIC_SEED_BASE + spec.views
    if spec.kind == "pattern":
        P = Pattern.parse(spec.pattern)
        sc = random_scene(m, seed, plane=P.plane)
        r = exact_rank(pattern_matrix(P, sc.features(P), sc.cams, sc.plane))
        return symbolic_instance(P), pattern_slots(P), P.rank_bound, paper_name(P), r, seed
    cams = symbolic_cameras(m)
    if spec.kind == "corner":
        xs = {i: point_image(i) for i in range(1, m + 1)}
        ls = {i: [line_coimage(i, k) for k in range(1, CORNER_LINES + 1)] for i in range(2, m + 1)}
        slots = [("p", 1, 1)] + [s for i in range(2, m + 1)
                                 for s in [("p", i, 1)] + [("l", i, k) for k in range(1, CORNER_LINES + 1)]]
        sc = random_scene(m, seed, extra_lines_per_view=CORNER_LINES)
        r = exact_rank(M_corner({i: sc.image(i) for i in range(1, m + 1)},
                                {i: sc.lines_through_point(i) for i in range(2, m + 1)}, sc.cams))
        return M_corner(xs, ls, cams), slots, 1, "M^j (60)", r, seed
    if spec.kind == "coplanar":
        pts = {i: [point_image(i, j) for j in range(1, 5)] for i in range(1, m + 1)}
        slots = [("p", i, j) for i in range(1, m + 1) for j in range(1, 5)]
        ecams, imgs = coplanar_points(m, seed)
        r = exact_rank(M_tilde_pl(imgs, ecams))
        return M_tilde_pl(pts, cams), slots, 1, "M~_pl (49)", r, seed
    raise ValueError(spec.kind)


def slot_label(slot) -> str:
    """``x2`` / ``l3_f2``: the feature a slot stands for."""
    k, v, j = slot
    return f"{'x' if k == 'p' else 'l'}{v}" + (f"_f{j}" if j > 1 else "")


def _monomial_str(p) -> str:
    return "1" if p == 1 else str(p)


def build_instance(spec: InstanceSpec) -> dict:
    """The table record of one instance (see the README for the fields); ``timing`` is CPU seconds per stage."""
    t0 = time.process_time()
    M, slots, bound, name, grank, gseed = _symbolic(spec)
    t1 = time.process_time()
    Rg = polynomial_ring(M.free_symbols)
    ms = minors(M, bound + 1, spec.views, Rg)
    t2 = time.process_time()
    C = Classifier(None, *Rg, slots=slots, m=spec.views)
    cls = [C.classify(mn) for mn in ms]
    t3 = time.process_time()
    R, gens = Rg
    symbols = []
    for g in gens:
        info = symbol_info(g.name)
        symbols.append({"name": g.name, "kind": info.kind, "view": info.view, "feature": info.feature,
                        "component": info.component})
    out_minors = [{
        "rows": list(c.minor.rows), "cols": list(c.minor.cols), "poly": str(c.minor.poly),
        "multidegree": list(c.minor.multidegree), "multilinear": c.minor.multilinear, "name": c.name,
        "relation": c.relation, "reference": c.reference, "monomial_factor": _monomial_str(c.monomial),
        "reduced_multidegree": list(c.reduced_multidegree), "reduced_multilinear": c.reduced_multilinear,
        "feature_degrees": {slot_label(s): d for s, d in zip(slots, c.feature_degrees)},
    } for c in cls]
    by_name = Counter(c.name for c in cls)
    rec = {
        "id": spec.id, "views": spec.views, "pattern": spec.pattern if spec.kind == "pattern" else spec.kind,
        "plane": spec.pattern.endswith("+plane"), "matrix": name, "shape": list(M.shape), "rank_bound": bound,
        "generic_rank": grank, "generic_rank_seed": gseed, "minor_order": bound + 1,
        "symbols": symbols, "minors": out_minors,
        "counts": {"minors": len(cls), "multilinear": sum(c.minor.multilinear for c in cls),
                   "multilinear_after_monomial": sum(c.reduced_multilinear for c in cls),
                   "by_name": dict(sorted(by_name.items()))},
    }
    timing = {"matrix_and_generic_rank": t1 - t0, "minors": t2 - t1, "classification": t3 - t2}
    return {"record": rec, "timing": timing}


def classification_note() -> dict:
    return {"specialization_seeds": list(SPECIALIZATION_SEEDS),
            "relations": {"equal": "equal up to a rational constant with symbolic cameras (exact identity)",
                          "proportional": "a multiple of one classical polynomial at both exact camera specializations",
                          "span": "in the rational span of the classical family at both exact camera specializations"}}
