"""The ideal catalogue: per family, camera arrangement, view count and multidegree, what generates what.

A *task* is ``(family, pattern, arrangement, m, D)``; its rows are every multidegree ``d`` with entries at most ``D``
and sum at least 2 (pieces of total degree 1 are computed too, as lower pieces, and are zero for every family
here). Per row (:mod:`theory.pieces`):

* ``dim_ideal``: ``dim I(V)_d`` by interpolation over GF(p), certified over QQ when ``certified`` is true;
* ``dim_minors``: the piece of the ideal of the minors of order ``rank_bound + 1`` of the family's matrix;
* ``dim_multilinear``: of all classical constraints (:mod:`theory.families`), and ``dim_multilinear_by_views``
  of those involving at most ``k`` views (``k = 1 .. 4``);
* ``dim_kfocal`` and ``dim_planes``: of the literature's determinantal generators wherever the family has their
  feature (``_determinantal``: the k-focals of the point, the minors of the back-projected
  planes of a line); None where it has not;
* ``new_generators``: minimal generators of ``I(V)`` in degree ``d``;
* ``class`` and ``degree``: the variety's class in the Chow ring and its Segre degree (:mod:`theory.classes`), the
  same in every row of a task; None for families without a slicing method.

Every span is built degree by degree (:mod:`theory.ladder`), the large ones through their annihilators
(:mod:`theory.annihilators`; ``Task.method`` forces one way, the numbers are the same); ``Task.max_dense`` leaves an
eliminated span that falls short uncomputed on pieces above that many monomials (None, named in the row's
``not_computed``).

Generated dimensions are ranks over GF(p): lower bounds of the ranks over QQ, equal to them when they reach the
certified ``dim_ideal``. Seeds: the cameras from ``seed_of(arrangement, m, seed)``, the samples from
``seed_of(label, arrangement, m, seed, d)`` (CRC-32 of the names and the multidegree's digits, so a row does not
depend on the other tasks, nor on the largest degree asked for).
"""
from __future__ import annotations

import functools
import itertools
import os
import random
import sys
import time
import zlib
from dataclasses import dataclass

import numpy as np

from theory import pieces as pc
from theory.classes import VarietyClass, variety_class
from theory.families import FAMILIES, PER_FEATURE, build, group_sizes, integer_cameras, patterns, plane_basis
from theory.ladder import IDEAL, Ladder, Tower, lower_degrees
from theory.symbols import reference_camera

from numeric.ideals.arrangements import ARRANGEMENTS, cameras, incidence, views_needed

DEFAULT_SEED = 2004
MAX_MONOMIALS = 1296  # default cap per piece: (2,2,2,2) of three variables a view; --max-monomials
MONOMIAL_LIMIT = 6 ** 6  # the largest cap --max-monomials accepts: the top piece (2,...,2) of six views
DEFAULT_VIEWS = (2, 3, 4)
PROGRESS_MONOMIALS = 2000  # a line on standard error before each piece this large (minutes each at m = 5)


def default_degree(m: int) -> int:
    """``D = 2`` for ``m <= 4`` (every multidegree with entries at most 2 within the monomial cap), ``D = 1``
    for ``m = 5`` and more."""
    return 2 if m <= 4 else 1


def table_degree(m: int) -> int:
    """The degree of the tables' "minors vs I(V)" column (``mvrank tables``): 2 for ``m <= 3``, 1 for ``m = 4``
    (the main job stays about a minute)."""
    return 2 if m <= 3 else 1


def seed_of(*parts) -> int:
    return zlib.crc32("|".join(map(str, parts)).encode())


@dataclass(frozen=True)
class Task:
    family: str
    pattern: str | None
    cameras: str
    views: int
    max_degree: int
    seed: int
    certify: bool = True
    keep_certificates: bool = False
    max_monomials: int = MAX_MONOMIALS
    max_dense: int | None = None
    method: str = "auto"  # theory.ladder.Tower: by annihilators or by elimination (the same numbers)

    @property
    def label(self) -> str:
        return self.family if self.pattern is None else f"{self.family}:{self.pattern}"


def tasks(families=FAMILIES, views=DEFAULT_VIEWS, arrangements=ARRANGEMENTS, max_degree=None,
          seed: int = DEFAULT_SEED, certify: bool = True, keep_certificates: bool = False,
          max_monomials: int = MAX_MONOMIALS, max_dense: int | None = None) -> tuple[list[Task], list]:
    """Every applicable task in a fixed order, and the ``(family, cameras, views, reason)`` combinations skipped."""
    out, skipped = [], []
    for fam in families:
        for m in views:
            for arr in arrangements:
                least, exact = views_needed(arr)
                if exact is not None and m != exact:
                    skipped.append({"family": fam, "cameras": arr, "views": m, "reason": f"{arr} has {exact} cameras"})
                    continue
                if m < least:
                    skipped.append({"family": fam, "cameras": arr, "views": m, "reason": f"{arr} needs m >= {least}"})
                    continue
                pats = patterns(fam, m)
                if not pats:
                    skipped.append({"family": fam, "cameras": arr, "views": m, "reason": f"{fam} is not computed at m = {m}"})
                for pat in pats:
                    D = max_degree if max_degree is not None else default_degree(m)
                    if fam in PER_FEATURE:
                        D = 1  # degree at most 1 in each feature image: its matrix's minors are multilinear there
                    out.append(Task(fam, pat, arr, m, D, seed, certify, keep_certificates, max_monomials, max_dense))
    return out, skipped


def multidegrees(m: int, D: int, lowest: int = 1) -> list[tuple[int, ...]]:
    """All ``d`` with entries in ``0..D`` and sum at least ``lowest``, by total degree then lexicographically."""
    ds = [d for d in itertools.product(range(D + 1), repeat=m) if sum(d) >= lowest]
    return sorted(ds, key=lambda d: (sum(d), d))


@functools.lru_cache(maxsize=64)
def cameras_of(arrangement: str, m: int, seed: int):
    """The arrangement's cameras and plane for ``m`` views (drawn, or a file read, once per process)."""
    return cameras(arrangement, m, seed_of(arrangement, m, seed))


@functools.lru_cache(maxsize=64)
def instance_of(task: Task):
    """The family's instance for the task (built once per process: the minors, classical constraints and k-focals
    are exact and read-only)."""
    cams, plane = cameras_of(task.cameras, task.views, task.seed)
    return build(task.family, task.views, cams, plane, task.pattern, task.max_monomials), cams, plane


@functools.lru_cache(maxsize=64)
def class_of(task: Task) -> VarietyClass:
    """The class of the task's variety in the Chow ring (:mod:`theory.classes`, exact slicing; slices seeded by
    ``seed_of("class", label, arrangement, m, seed)``)."""
    cams, plane = cameras_of(task.cameras, task.views, task.seed)
    cams = integer_cameras(cams)
    P = {1: reference_camera().Pi, **{i: cams[i].Pi for i in range(2, task.views + 1)}}
    return variety_class(task.family, P, plane_basis(plane),
                         seed_of("class", task.label, task.cameras, task.views, task.seed))


class PeakMemory:
    """The largest resident set size of this process while the ``with`` block runs (``/proc/self/statm`` read
    every 0.1 s by a thread; Linux), in MB, with the wall time."""

    def __enter__(self):
        import threading
        self.peak, self._stop = _rss_mb(), threading.Event()
        self._thread = threading.Thread(target=self._watch, daemon=True)
        self.t0 = self._t = time.perf_counter()
        self._thread.start()
        return self

    def reset(self) -> None:
        """Start a new span: the peak from now on (and the time from now, as ``elapsed``)."""
        self.peak, self._t = _rss_mb(), time.perf_counter()

    def elapsed(self) -> float:
        return time.perf_counter() - self._t

    def _watch(self):
        while not self._stop.wait(0.1):
            self.peak = max(self.peak, _rss_mb())

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        self.peak = max(self.peak, _rss_mb())
        self.seconds = time.perf_counter() - self.t0
        return False


def _rss_mb() -> float:
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2 ** 20
    except OSError:
        return float("nan")


def run_task(task: Task) -> dict:
    """:func:`rows_of_task` with its wall time and peak resident memory (``"timing"``), and the same per piece
    (``"piece_timings"``: multidegree, monomials, seconds, peak resident MB of the process while it was computed)."""
    with PeakMemory() as pm:
        out = rows_of_task(task, meter=pm)
    out["timing"] = {"seconds": round(pm.seconds, 1), "peak_mb": round(pm.peak)}
    return out


def rows_of_task(task: Task, meter: PeakMemory | None = None) -> dict:
    """The rows of one task (and, with ``keep_certificates``, the exact bases and generators): one
    :class:`PieceWalk` up every multidegree in order; with a running ``meter``, each row's piece is timed
    (``"piece_timings"``). :mod:`numeric.ideals.piece_graph` computes the same pieces as separate tasks."""
    walk = PieceWalk(task)
    return assemble(task, [walk.step(d, meter) for d in degrees_of(task)])


@functools.lru_cache(maxsize=64)
def known_generators(task: Task) -> tuple[tuple, tuple]:
    """The exact generators that certify rows, with their multidegrees: every minor of the family's matrix (each
    checked to vanish on the variety exactly) and every classical constraint (checked on building); empty without
    ``certify``."""
    if not task.certify:
        return (), ()
    inst = instance_of(task)[0]
    degree_of = functools.partial(pc.poly_multidegree, groups=inst.groups)
    gens, degs = [], []
    for f in inst.minors:
        if not inst.variety.vanishes(f):
            raise AssertionError(f"{inst.label}: a minor of the matrix does not vanish on the family's variety")
        gens.append(f)
        degs.append(degree_of(f))
    for fs in inst.classical.values():
        gens += fs
        degs += [degree_of(f) for f in fs]
    return tuple(gens), tuple(degs)


class PieceWalk:
    """One task's spans mod p, carried from piece to piece: the tower of interpolated ``I(V)_d`` and one
    :class:`theory.ladder.Ladder` per generated ideal (the certifying generators, the minors, the classical
    constraints by number of views, the determinantal generators).

    Every generated span is built degree by degree: ``J_d = sum_v x_v J_{d - e_v} + <G_d>``, with the same dimension
    over GF(p) as the span of every product ``mu * g``. :meth:`step` computes the piece of degree ``d`` from those of
    degree ``d - e_v``, which this walk computed before (:func:`rows_of_task`) or received from another process
    (:meth:`load`, with what :meth:`export` gave there: :mod:`numeric.ideals.piece_graph`)."""

    def __init__(self, task: Task):
        self.task = task
        self.inst, self.cams, self.plane = instance_of(task)
        groups, nvars = self.inst.groups, self.inst.variety.nvars
        degree_of = functools.partial(pc.poly_multidegree, groups=groups)
        minor_deg = [degree_of(f) for f in self.inst.minors]
        classical = {k: [(f, degree_of(f)) for f in fs] for k, fs in self.inst.classical.items()}
        known, known_deg = known_generators(task)
        self.tower = Tower(groups, nvars, lambda d: pc.monomials(groups, d, nvars), pc.PRIME, task.max_dense,
                           task.method)
        self.ladders = {"known": Ladder(list(known), list(known_deg)), "minors": Ladder(self.inst.minors, minor_deg)}
        acc = []
        for k in (1, 2, 3, 4):
            new_k = classical.get(k, [])
            acc += new_k
            # the same generators as the level below: the same ladder (computed once)
            self.ladders[f"views {k}"] = Ladder([f for f, _ in acc], [g for _, g in acc]) if new_k or k == 1 else \
                self.ladders[f"views {k - 1}"]
        for name, fs in self.inst.determinantal.items():
            self.ladders[name] = Ladder(fs, [degree_of(f) for f in fs])
        self.vc = class_of(task)
        self.t0 = time.perf_counter()   # None: a single piece (a graph node), no time since the task began

    def export(self, d) -> dict:
        """What the pieces above ``d`` need of it: ``Ann(I(V)_d)`` and each ladder's ``J_d``."""
        return {"ann": self.tower.ann[d],
                "ladders": {name: lad.bases[d] for name, lad in _unique(self.ladders).items() if d in lad.bases}}

    def load(self, d, state: dict) -> None:
        """Take the piece of degree ``d`` as :meth:`export` gave it (in another process)."""
        self.tower.open(d)
        self.tower.ann[d] = state["ann"]
        for name, lad in _unique(self.ladders).items():
            if name in state["ladders"]:
                value = state["ladders"][name]
                lad.bases[d] = IDEAL if isinstance(value, str) else value   # the marker, compared by identity
                if name == "known" and not (isinstance(value, np.ndarray) and value.shape[0] == 0):
                    lad.empty = False   # generators were added below (lift_missing), as in one walk

    def step(self, d, meter: PeakMemory | None = None) -> dict:
        """The piece of degree ``d``: ``{"multidegree", "row"}`` (the row None at total degree 1), ``"skipped"``
        (above the monomial cap: nothing else), ``"missing"`` (exact generators of ``I(V)_d`` added to certify
        it), ``"parameters"`` (its samples, for a certificate) and, with ``meter``, ``"timing"``."""
        task, inst, tower, ladders = self.task, self.inst, self.tower, self.ladders
        if meter is not None:
            meter.reset()
        out = empty_step(task, d)
        n = pc.monomial_count(inst.groups, d)
        if out["skipped"] is not None:
            return out
        if any(not tower.has(low) for _, low in lower_degrees(d)):
            raise AssertionError(f"{task}: a lower piece of {d} is missing")
        for obj in (tower, *_unique(ladders).values()):
            obj.forget_below(sum(d))
        tower.open(d)
        if n >= PROGRESS_MONOMIALS:
            since = "" if self.t0 is None else f", {time.perf_counter() - self.t0:.0f} s"
            print(f"[{task.label}, m = {task.views}, {task.cameras}] degree {''.join(map(str, d))}: {n} monomials"
                  f"{since}", file=sys.stderr, flush=True)
        sample_seed = seed_of(task.label, task.cameras, task.views, task.seed, "".join(map(str, d)))
        piece = pc.interpolate(inst.variety, d, random.Random(sample_seed))
        tower.set_ideal(d, piece._rows)
        certified = None
        if task.certify:
            known_dim = ladders["known"].piece(d, tower)
            certified = None if known_dim is None else known_dim == piece.dim_ideal
            if certified is False:
                missing = pc.lift_missing(inst.variety, piece, ladders["known"].primal(d, tower))
                if missing is not None:
                    certified = True
                    out["missing"] = missing
                    ladders["known"].add(d, missing, tower)
        if sum(d) < 2:
            if piece.dim_ideal:
                raise AssertionError(f"{task}: a non-zero piece in degree {d}")
            for name, lad in _unique(ladders).items():
                if name != "known":
                    lad.piece(d, tower)
            return out
        lower_dim = tower.lower_dim(d)
        once = {id(lad): lad.piece(d, tower, task.max_dense) for name, lad in _unique(ladders).items() if name != "known"}
        dims = {name: once[id(lad)] for name, lad in ladders.items() if name != "known"}
        by_views = {str(k): dims[f"views {k}"] for k in (1, 2, 3, 4)}
        row = {"family": task.family, "pattern": task.pattern, "views": task.views, "cameras": task.cameras,
               "multidegree": list(d), "monomials": n, "dim_ideal": piece.dim_ideal, "dim_minors": dims["minors"],
               "dim_multilinear": by_views["4"], "dim_multilinear_by_views": by_views,
               "dim_kfocal": dims.get("k-focal"), "dim_planes": dims.get("planes"),
               "new_generators": None if lower_dim is None else piece.dim_ideal - lower_dim, "field": pc.field_name(),
               "certified": certified,
               "class": self.vc.coefficients, "degree": self.vc.degree,
               "incidence": incidence(self.cams), "samples": piece.samples, "seed": task.seed,
               "camera_seed": seed_of(task.cameras, task.views, task.seed),
               "sample_seed": sample_seed}
        row["not_computed"] = [key for key, name in (("dim_minors", "minors"), ("dim_multilinear", "views 4"),
                                                     ("dim_kfocal", "k-focal"), ("dim_planes", "planes"))
                               if name in dims and dims[name] is None] + (["new_generators"] if lower_dim is None else []) \
            + (["certified"] if task.certify and certified is None else [])
        for key in ("dim_minors", "dim_multilinear", "new_generators", "dim_kfocal", "dim_planes"):
            if row[key] is not None and not 0 <= row[key] <= row["dim_ideal"]:
                raise AssertionError(f"{task} {d}: {key} = {row[key]} outside 0..dim_ideal = {row['dim_ideal']}")
        out["row"] = row
        if meter is not None:
            out["timing"] = {"multidegree": list(d), "monomials": n, "seconds": round(meter.elapsed(), 3),
                             "peak_mb": round(meter.peak)}
        if task.keep_certificates and certified:
            out["parameters"] = piece.parameters
        return out


def degrees_of(task: Task) -> list[tuple[int, ...]]:
    """The task's multidegrees in the order they are computed (:func:`multidegrees`, one entry per group)."""
    return multidegrees(len(group_sizes(task.family, task.views, task.pattern)), task.max_degree)


def monomial_count(task: Task, d) -> int:
    """The monomials of degree ``d`` in the task's variables (without building its instance)."""
    return pc.monomial_count([range(k) for k in group_sizes(task.family, task.views, task.pattern)], d)


def empty_step(task: Task, d) -> dict:
    """A step's output before its piece is computed; for a piece above the task's monomial cap, all there is."""
    n = monomial_count(task, d)
    skipped = {"multidegree": list(d), "monomials": n,
               "reason": f"more than {task.max_monomials} monomials (--max-monomials)"} if n > task.max_monomials else None
    return {"multidegree": list(d), "row": None, "skipped": skipped, "missing": [], "parameters": None, "timing": None}


def assemble(task: Task, steps: list[dict]) -> dict:
    """A task's result from its pieces' :meth:`PieceWalk.step` outputs, in the order of :func:`multidegrees`: the
    rows, the skipped pieces, the timings, and the certificates (each with the generators of degree at most its
    own: the task's known ones and those added below it, in that order)."""
    inst, cams, plane = instance_of(task)
    known, known_deg = map(list, known_generators(task))
    certificates = []
    for s in steps:
        known += s["missing"]
        known_deg += [tuple(s["multidegree"])] * len(s["missing"])
        if s["parameters"] is not None:
            certificates.append(_certificate(inst, cams, plane, s["parameters"], s["row"], known, known_deg))
    return {"task": task, "rows": [s["row"] for s in steps if s["row"] is not None],
            "skipped": [s["skipped"] for s in steps if s["skipped"] is not None], "certificates": certificates,
            "piece_timings": [s["timing"] for s in steps if s["timing"] is not None],
            "generators": {"minors": len(inst.minors), "rank_bound": inst.rank_bound,
                           "classical": {str(k): len(v) for k, v in inst.classical.items()}}}


def _unique(ladders: dict) -> dict:
    """Each ladder once (under its first name)."""
    seen, out = set(), {}
    for name, lad in ladders.items():
        if id(lad) not in seen:
            seen.add(id(lad))
            out[name] = lad
    return out


def _poly_text(f, symbols) -> str:
    import sympy as sp
    return str(sp.Add(*[c * sp.Mul(*[s ** k for s, k in zip(symbols, e) if k]) for e, c in sorted(f.items())]))


def _certificate(inst, cams, plane, parameters, row, known, known_deg) -> dict:
    """Everything needed to recheck a row with sympy: the parametrised images, the exact generators whose products
    span the piece (lower bound), and the integer parameter points of the interpolation (upper bound)."""
    d = tuple(row["multidegree"])
    gens = [(f, g) for f, g in zip(known, known_deg) if all(a <= b for a, b in zip(g, d))]
    return {"row": row, "parameters": [str(p) for p in inst.params],
            "images": {str(s): str(inst.images[s]) for s in inst.symbols},
            "groups": [[str(inst.symbols[k]) for k in g] for g in inst.groups],
            "cameras": {str(i): [[str(v) for v in c.Pi.row(r)] for r in range(3)] for i, c in sorted(cams.items())},
            "plane": [[str(v) for v in plane[0]], str(plane[1])],
            "generators": [{"multidegree": list(g), "poly": _poly_text(f, inst.symbols)} for f, g in gens],
            "sample_parameters": parameters}


def family_of_instance(views: int, pattern: str, kind: str = "pattern") -> tuple[str | None, str | None, str]:
    """The catalogue family (and pattern) of a table instance, or ``(None, None, why not)``."""
    if kind == "corner":
        return "corner", None, ""
    if kind != "pattern":
        return None, None, "four points per view with the plane unknown (49) is not a catalogue family"
    letters, plane = pattern.replace("+plane", ""), pattern.endswith("+plane")
    if plane:
        if set(letters) == {"p"}:
            return "coplanar-points", None, ""
        if set(letters) == {"l"}:
            return "coplanar-lines", None, ""
        return None, None, "a mixed pattern with a known plane is not a catalogue family"
    if set(letters) == {"p"}:
        return "points", None, ""
    if set(letters) == {"l"}:
        return "lines", None, ""
    return ("point-on-line" if letters.count("l") == 1 else "mixed"), letters, ""


def minors_against_ideal(views: int, pattern: str, kind: str = "pattern", seed: int = DEFAULT_SEED) -> dict:
    """For a table instance: its minors' ideal against the true ideal, per multidegree, at generic cameras."""
    fam, pat, why = family_of_instance(views, pattern, kind)
    if fam is None:
        return {"computed": False, "reason": why}
    task = Task(fam, pat, "generic", views, table_degree(views), seed)
    res = run_task(task)
    short = [{"multidegree": r["multidegree"], "minors": r["dim_minors"], "ideal": r["dim_ideal"]}
             for r in res["rows"] if r["dim_minors"] < r["dim_ideal"]]
    top = max((r["multidegree"] for r in res["rows"]), default=None)
    at_top = all(r["dim_minors"] == r["dim_ideal"] for r in res["rows"] if r["multidegree"] == top)
    return {"computed": True, "family": task.label, "cameras": "generic", "max_degree": task.max_degree,
            "degrees": len(res["rows"]), "short": short,
            "status": "ideal" if not short else ("saturation" if at_top else "neither"),
            "certified": all(r["certified"] for r in res["rows"]), "seed": seed}

