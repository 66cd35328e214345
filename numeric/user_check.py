"""``mvrank check``: is a user's set of mixed features consistent, and if the rank dropped, why?

Input (JSON; views are numbered from 1 as in the paper, view 1 is the reference):

    {"cameras":  [{"R": [[..],[..],[..]], "T": [..]}, ...],      one per view, Pi_i = [R_i, T_i]
     "features": [{"view": 1, "point": [x, y, z]},
                  {"view": 2, "line": [a, b, c]}, ...],          at most one point per view, any lines
     "plane":    [a, b, c, d]}                                   optional: the features lie on pi X = 0

Numbers are JSON numbers or strings holding exact rationals ("1/3"); decimals are read exactly as written.
Cameras need not have Pi_1 = [I, 0]: the scene is moved into view 1's frame (Pi_i G^{-1}, G = [R_1 T_1; 0 1]).
The features are taken to be images of one point p and coimages of lines through it (case 2 of Theorem 1
needs no more), so M is (50) with D_1 = x_1 (or hat(l_1) if view 1 has only a line), every other view
contributing hat(x_i) and one row l_i^T per line, and the plane row (53) if a plane is given.

Images and coimages are defined up to scale, so each point and line is scaled exactly to max |component| = 1 and
each row block of M (one view's rows, and the plane row) to max |entry| = 1 before the rank is decided: the verdict
does not depend on how a homogeneous vector was written. Limits (``numeric.limits``): cameras, features per view,
characters and decimal exponent of one number, nesting depth; unknown keys are refused by name.
"""
from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from fractions import Fraction

import sympy as sp

from theory.matrices import multiple_view_matrix
from theory.ranks import exact_rank
from theory.symbols import Camera, hat

from .ranks import SAFETY_DIGITS, numerical_rank

_EXPONENT = re.compile(r"[eE]([+-]?\d+)$")
KEYS = {"scene": {"cameras", "features", "plane", "comment"}, "camera": {"R", "T", "comment"},
        "feature": {"view", "point", "line", "comment"}}
NORMALISATION = ("each point and line scaled to max |component| = 1 and each row block of M to max |entry| = 1 "
                 "(images and coimages are defined up to scale)")


def _limits():
    from . import limits
    return limits


class _Num(str):
    """A JSON number kept as the text it was written as (read exactly, never through a float)."""


class SceneError(ValueError):
    """Bad input: the message says what is wrong and where."""


def _number(v, where: str) -> sp.Rational:
    lim = _limits()
    if isinstance(v, bool) or not isinstance(v, (int, float, str)):
        raise SceneError(f"{where}: expected a number, got {json.dumps(v)[:40]}")
    if isinstance(v, float) and not math.isfinite(v):
        raise SceneError(f"{where}: {v} is not a finite number")
    text = v.strip() if isinstance(v, str) else str(v)
    if len(text) > lim.CHECK_MAX_NUMBER_CHARS:
        raise SceneError(f"{where}: a number of {len(text)} characters (at most {lim.CHECK_MAX_NUMBER_CHARS})")
    e = _EXPONENT.search(text)
    if e and abs(int(e.group(1))) > lim.CHECK_MAX_EXPONENT:
        raise SceneError(f"{where}: exponent {e.group(1)} is out of range (at most 10^±{lim.CHECK_MAX_EXPONENT})")
    try:
        f = Fraction(text)
    except (ValueError, ZeroDivisionError):
        raise SceneError(f"{where}: {json.dumps(str(v))[:40]} is not a number (use e.g. 0.25 or \"1/4\")") from None
    return sp.Rational(f.numerator, f.denominator)


def _unknown_keys(obj: dict, kind: str, where: str) -> None:
    extra = sorted(set(obj) - KEYS[kind])
    if extra:
        raise SceneError(f"{where}: unknown key {extra[0]!r} (a {kind} has {', '.join(sorted(KEYS[kind]))})")


def _unit(v: sp.Matrix) -> sp.Matrix:
    """``v`` scaled exactly to max |component| = 1 (a homogeneous vector is defined up to scale)."""
    return v / max(abs(e) for e in v)


def _vector(v, n: int, where: str, nonzero: bool = True) -> sp.Matrix:
    if not isinstance(v, list):
        raise SceneError(f"{where}: expected a list of {n} numbers, got {json.dumps(v)[:40]}")
    if len(v) != n:
        raise SceneError(f"{where}: expected {n} numbers, got {len(v)}")
    out = sp.Matrix([_number(x, f"{where}[{k}]") for k, x in enumerate(v)])
    if nonzero and not any(out):
        raise SceneError(f"{where}: the zero vector is not an image, coimage or plane")
    return out


def _field(obj, key: str, where: str):
    if not isinstance(obj, dict):
        raise SceneError(f"{where}: expected an object, got {json.dumps(obj)[:40]}")
    if key not in obj:
        raise SceneError(f"{where}: missing field '{key}'")
    return obj[key]


@dataclass
class UserScene:
    cams: dict[int, Camera]           # views 2..m in view 1's frame
    points: dict[int, sp.Matrix]
    lines: dict[int, list[sp.Matrix]]
    plane: tuple | None
    m: int
    notes: list[str] = field(default_factory=list)


def parse_scene(text: str, name: str = "scene") -> UserScene:
    def reject_constant(c):
        raise SceneError(f"{name}: {c} is not a finite number")
    lim = _limits()
    try:
        data = json.loads(text, parse_constant=reject_constant, parse_float=_Num, parse_int=_Num)
    except json.JSONDecodeError as e:
        raise SceneError(f"{name}: not valid JSON: {e.msg} (line {e.lineno}, column {e.colno})") from None
    except RecursionError:
        raise SceneError(f"{name}: JSON nested too deeply (at most {lim.CHECK_MAX_NESTING} levels)") from None
    if _depth(data) > lim.CHECK_MAX_NESTING:
        raise SceneError(f"{name}: JSON nested too deeply (at most {lim.CHECK_MAX_NESTING} levels)")
    if not isinstance(data, dict):
        raise SceneError(f"{name}: expected a JSON object with 'cameras' and 'features'")
    _unknown_keys(data, "scene", name)
    cams_in = _field(data, "cameras", name)
    if not isinstance(cams_in, list):
        raise SceneError(f"{name}: 'cameras' must be a list (one camera per view)")
    if len(cams_in) < 2:
        raise SceneError(f"{name}: a rank condition needs at least 2 views (got {len(cams_in)} camera(s))")
    if len(cams_in) > lim.CHECK_MAX_VIEWS:
        raise SceneError(f"{name}: {len(cams_in)} cameras; mvrank check takes at most {lim.CHECK_MAX_VIEWS} views")
    raw = []
    for k, c in enumerate(cams_in):
        where = f"cameras[{k}]"
        if isinstance(c, dict):
            _unknown_keys(c, "camera", where)
        Rv = _field(c, "R", where)
        if not isinstance(Rv, list) or len(Rv) != 3:
            raise SceneError(f"{where}.R: expected 3 rows of 3 numbers")
        R = sp.Matrix([list(_vector(r, 3, f"{where}.R[{j}]", nonzero=False)) for j, r in enumerate(Rv)])
        if R.det() == 0:
            raise SceneError(f"{where}.R is singular (det R = 0): R_i must be invertible")
        raw.append(Camera(R, _vector(_field(c, "T", where), 3, f"{where}.T", nonzero=False)))
    m = len(raw)
    G = raw[0].R.row_join(raw[0].T).col_join(sp.Matrix([[0, 0, 0, 1]]))
    Ginv = G.inv()
    cams = {}
    for i in range(2, m + 1):
        P = raw[i - 1].Pi * Ginv
        cams[i] = Camera(P[:, :3], P[:, 3])
    feats = _field(data, "features", name)
    if not isinstance(feats, list) or not feats:
        raise SceneError(f"{name}: 'features' must be a non-empty list")
    points, lines, per_view = {}, {}, {}
    for k, f in enumerate(feats):
        where = f"features[{k}]"
        if isinstance(f, dict):
            _unknown_keys(f, "feature", where)
        view = _field(f, "view", where)
        if isinstance(view, _Num) and view.isdigit():
            view = int(view)
        if isinstance(view, bool) or not isinstance(view, int):
            raise SceneError(f"{where}.view: expected a view number 1..{m}, got {json.dumps(view)[:40]}")
        if not 1 <= view <= m:
            raise SceneError(f"{where}.view = {view}, but there are {m} cameras (views 1..{m})")
        kinds = [key for key in ("point", "line") if key in f]
        if len(kinds) != 1:
            raise SceneError(f"{where}: give exactly one of 'point' or 'line'")
        v = _unit(_vector(f[kinds[0]], 3, f"{where}.{kinds[0]}"))
        per_view[view] = per_view.get(view, 0) + 1
        if per_view[view] > lim.CHECK_MAX_FEATURES_PER_VIEW:
            raise SceneError(f"{where}: more than {lim.CHECK_MAX_FEATURES_PER_VIEW} features in view {view}")
        if kinds[0] == "point":
            if view in points:
                raise SceneError(f"{where}: view {view} already has a point (one point per scene, seen once per view)")
            points[view] = v
        else:
            lines.setdefault(view, []).append(v)
    if 1 not in points and 1 not in lines:
        raise SceneError(f"{name}: view 1 (the reference) has no feature; D_1 needs its point or a line")
    others = [i for i in range(2, m + 1) if i in points or i in lines]
    if not others:
        raise SceneError(f"{name}: only view 1 has features; a rank condition needs a second view")
    plane = None
    if "plane" in data and data["plane"] is not None:
        p = _vector(data["plane"], 4, "plane").T * Ginv
        plane = (p[:, :3], p[0, 3])
    sc = UserScene(cams, points, lines, plane, m)
    if 1 in points and lines.get(1):
        sc.notes.append("view 1 has a point and lines: D_1 = x_1, view 1's lines are not used")
    for i, ls in lines.items():
        if i in points:
            for l in ls:
                if (l.T * points[i])[0] != 0:
                    sc.notes.append(f"view {i}: a line does not pass through the point (l^T x = "
                                    f"{float((l.T * points[i])[0]):.3g})")
    return sc


def _depth(obj, d: int = 1) -> int:
    if isinstance(obj, dict):
        return max([_depth(v, d + 1) for v in obj.values()] + [d])
    if isinstance(obj, list):
        return max([_depth(v, d + 1) for v in obj] + [d])
    return d


def _blocks(sc: UserScene, skip: int | None = None):
    D1 = sc.points[1] if 1 in sc.points else hat(sc.lines[1][0])
    Dp, layout = {}, []
    for i in range(2, sc.m + 1):
        rows = []
        if i != skip:
            if i in sc.points:
                rows.append(hat(sc.points[i]))
            rows += [l.T for l in sc.lines.get(i, [])]
        Dp[i] = sp.Matrix.vstack(*rows) if rows else sp.zeros(0, 3)
        layout.append((i, ("hat(x)" if i in sc.points and i != skip else "") +
                       (f" {len(sc.lines.get(i, []))} line(s)" if sc.lines.get(i) and i != skip else "")))
    return D1, Dp, layout


def user_matrix(sc: UserScene, skip: int | None = None) -> sp.Matrix:
    """M of the scene with each row block (a view's rows; the plane row) scaled exactly to max |entry| = 1."""
    D1, Dp, _ = _blocks(sc, skip)
    M = multiple_view_matrix(D1, Dp, sc.cams, sc.plane)
    blocks, r = [], 0
    for i in range(2, sc.m + 1):
        blocks.append((r, r + Dp[i].rows))
        r += Dp[i].rows
    if sc.plane is not None:
        blocks.append((r, r + 1))
    for a, b in blocks:
        big = max((abs(e) for e in M[a:b, :]), default=0)
        if big:
            M[a:b, :] = M[a:b, :] / big
    return M


def _bound(sc: UserScene) -> int:
    case1 = 1 not in sc.points and any(i in sc.points for i in range(2, sc.m + 1))
    return 2 if case1 else 1


def generic_rank(sc: UserScene, seed: int = 1) -> int:
    """The exact rank of the same feature layout at a random exact scene (a point on a line, lines through it)."""
    from theory.scenes import random_scene
    rs = random_scene(sc.m, seed, plane=sc.plane is not None, extra_lines_per_view=max([len(v) for v in sc.lines.values()] + [1]))
    g = UserScene(rs.cams, {i: rs.image(i) for i in sc.points}, {}, rs.plane, sc.m)
    for i, ls in sc.lines.items():
        g.lines[i] = [rs.coimage(i)] + rs.lines_through_point(i)[:len(ls) - 1]
    return exact_rank(user_matrix(g))


def _centres(sc: UserScene, views) -> list[sp.Matrix]:
    return [-c.R.inv() * c.T for i, c in sc.cams.items() if i in views]


def diagnose(sc: UserScene, rank: int, bound: int, generic: int) -> list[str]:
    """Which configuration of the paper explains a rank below the generic one, or a rank above the bound."""
    out = []
    point_views = [i for i in range(2, sc.m + 1) if i in sc.points]
    line_views = [i for i in range(2, sc.m + 1) if sc.lines.get(i)]
    if rank > bound:
        out.append(f"rank {rank} exceeds Theorem 1's bound {bound}: the features are not images of one point "
                   "(and lines through it) - a mismatch or a wrong correspondence (Remark 2)")
        for i in point_views + [v for v in line_views if v not in point_views]:
            if numerical_rank(user_matrix(sc, skip=i)).rank <= bound:
                out.append(f"without view {i} the rank is within the bound: view {i} is the likely mismatch")
        return out
    if rank >= generic:
        return out
    if bound == 1 and rank == 0:
        if 1 in sc.points:
            cen = _centres(sc, point_views)
            collinear = exact_rank(sp.Matrix.hstack(*cen)) <= 1 if cen else True
            out.append("rank 0 with D_1 = x_1: the point lies on a line through o_1 and the centres of the point views "
                       f"(Cor. 2, Fig. 2; those centres are {'collinear with o_1' if collinear else 'NOT collinear: numerical noise?'})"
                       + ("; the line views' centres lie on a plane with that line (Sec. 5.1 (b), Fig. 8)" if line_views else ""))
        else:
            cen = _centres(sc, line_views)
            coplanar = exact_rank(sp.Matrix.hstack(*cen)) <= 2 if cen else True
            out.append("rank 0 with D_1 = hat(l_1): the line and all camera centres lie on one plane (Cor. 4, Fig. 3; "
                       f"centres {'coplanar with o_1' if coplanar else 'NOT coplanar: numerical noise?'})")
    elif bound == 2 and rank == 1:
        l1 = sc.lines[1][0]
        par = [sc.cams[i].R.inv() * sc.points[i] for i in point_views]
        checks = {
            "R_i^-1 x_i orthogonal to l_1": all((l1.T * v)[0] == 0 for v in par),
            "R_i^-1 x_i parallel": exact_rank(sp.Matrix.hstack(*par)) <= 1,
            "R_i^-1 T_i orthogonal to l_1": all((l1.T * sc.cams[i].R.inv() * sc.cams[i].T)[0] == 0 for i in point_views),
        }
        out.append("rank 1 in case 1: Sec. 5.2 (b), Figs. 9-10 - the point views' centres on the plane of o_1 and l_1 and "
                   "the images parallel (a point at infinity), with the centres on a line along that direction (C32); "
                   + ", ".join(f"{k}: {'yes' if v else 'no'}" for k, v in checks.items()))
    else:
        out.append(f"rank {rank} below the generic rank {generic} of this layout: a degenerate configuration")
    return out


def analyse(sc: UserScene, dps: int = 50, tol: float | None = None) -> dict:
    M = user_matrix(sc)
    d = numerical_rank(M, dps)
    rank = d.rank
    if tol is not None:
        rank = sum(1 for s in d.singular_values if d.singular_values[0] and s > tol * d.singular_values[0])
    bound = _bound(sc)
    gen = generic_rank(sc)
    _, _, layout = _blocks(sc)
    res = {
        "views": sc.m, "D_1": "x_1" if 1 in sc.points else "hat(l_1)", "plane_row": sc.plane is not None,
        "shape": list(M.shape), "rows_by_view": {str(i): s.strip() or "occluded" for i, s in layout},
        "precision": d.precision, "singular_values": [float(s) for s in d.singular_values],
        "rank": rank, "rule": (f"relative tolerance {tol} (given)" if tol is not None else
                               f"sigma > sigma_1 * {max(M.shape)} * 10^-({dps} - {SAFETY_DIGITS})"),
        "gap": d.gap if tol is None else None, "exact_rank_of_input": exact_rank(M),
        "bound": bound, "case": 1 if bound == 2 else 2, "generic_rank": gen,
        "consistent": rank <= bound, "normalisation": NORMALISATION, "notes": sc.notes,
    }
    res["diagnosis"] = diagnose(sc, rank, bound, gen)
    return res


def render(res: dict, name: str) -> str:
    sv = ", ".join(f"{s:.6g}" for s in res["singular_values"])
    lines = [f"{name}: {res['views']} views, D_1 = {res['D_1']}" + (", plane row (53)" if res["plane_row"] else ""),
             "rows: " + "; ".join(f"view {k}: {v}" for k, v in res["rows_by_view"].items()) +
             f"  ->  M is {res['shape'][0]} x {res['shape'][1]}",
             f"singular values ({res['precision']}): {sv}",
             f"rank {res['rank']} ({res['rule']}" + (f", gap {res['gap']:.3g}" if res["gap"] is not None else "") + ")"
             + f"; exact rank of the input: {res['exact_rank_of_input']}",
             f"Theorem 1 (case {res['case']}): rank <= {res['bound']}; generic rank of this layout: {res['generic_rank']}",
             f"normalised: {res['normalisation']}",
             "verdict: " + ("consistent" if res["consistent"] else "INCONSISTENT")]
    lines += [f"note: {n}" for n in res["notes"]] + [f"diagnosis: {d}" for d in res["diagnosis"]]
    return "\n".join(lines) + "\n"
