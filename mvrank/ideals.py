"""``mvrank ideals``: the ideal catalogue (:mod:`numeric.ideals.catalogue`) as Markdown, JSON and CSV, with certificates."""
from __future__ import annotations

import csv
import io
import json
import sys
import time
from pathlib import Path

COLUMNS = ("family", "pattern", "views", "cameras", "multidegree", "monomials", "dim_ideal", "dim_minors",
           "dim_multilinear", "dim_kfocal", "dim_planes", "new_generators", "degree", "field", "certified", "seed")
RECHECK = '''"""Recheck one row of the mvrank ideal catalogue with sympy alone: python recheck.py CERTIFICATE.json

dim I(V)_d = k is proved by two bounds. Lower: every listed generator vanishes on the variety (the images,
parametrised by the 3-D feature, substituted and expanded to zero), and the products of the generators with
monomials span k dimensions in degree d. Upper: every element of I(V)_d vanishes at the listed sample points, so
dim I(V)_d <= N - rank of the monomials evaluated there.
"""
import itertools, json, sys
import sympy as sp
from sympy.polys.matrices import DomainMatrix

cert = json.load(open(sys.argv[1]))
row, d = cert["row"], cert["row"]["multidegree"]
subs = {sp.Symbol(k): sp.sympify(v) for k, v in cert["images"].items()}
groups = [[sp.Symbol(n) for n in g] for g in cert["groups"]]
def monomials(deg):
    per = [[sp.Mul(*c) for c in itertools.combinations_with_replacement(g, k)] for g, k in zip(groups, deg)]
    return [sp.Mul(*p) for p in itertools.product(*per)]
monos = monomials(d)
col = {m: j for j, m in enumerate(monos)}
gens = [(sp.sympify(g["poly"]), g["multidegree"]) for g in cert["generators"]]
assert all(sp.expand(f.xreplace(subs)) == 0 for f, _ in gens), "a generator does not vanish on the variety"
vecs = []
for f, fd in gens:
    for mu in monomials([a - b for a, b in zip(d, fd)]):
        v = [sp.QQ.zero] * len(monos)
        for term, c in sp.expand(mu * f).as_coefficients_dict().items():
            v[col[term]] = sp.QQ.from_sympy(c)
        vecs.append(v)
lower = DomainMatrix(vecs, (len(vecs), len(monos)), sp.QQ).rank() if vecs else 0
params = [sp.Symbol(p) for p in cert["parameters"]]
E = []
for t in cert["sample_parameters"]:
    at = {s: sp.sympify(e).subs(dict(zip(params, t))) for s, e in subs.items()}
    E.append([sp.QQ.from_sympy(m.xreplace(at)) for m in monos])
upper = len(monos) - DomainMatrix(E, (len(E), len(monos)), sp.QQ).rank()
assert lower == upper == row["dim_ideal"], (lower, upper, row["dim_ideal"])
print("certified:", row["family"], row["pattern"], row["cameras"], d, "dim", lower)
'''


def to_json(config: dict, rows: list[dict]) -> str:
    return json.dumps({"config": config, "rows": rows}, indent=1, sort_keys=False) + "\n"


def timings_json(command: str, todo, results, wall: float, jobs: int, granularity: str = "task") -> str:
    """Per task: wall seconds and peak resident memory of its process while it ran, and the same per piece
    (``--timings``; not reproducible, so kept out of the catalogue's own files). With ``granularity`` ``piece`` a
    task's seconds are the sum of its pieces' (each a node of the task graph, which also records the bytes of
    its inputs and of its state) and its peak the largest of theirs."""
    import os
    import platform
    tasks = [{"family": t.label, "cameras": t.cameras, "views": t.views, "max_degree": t.max_degree,
              "max_monomials": t.max_monomials, "max_dense": t.max_dense, "rows": len(results[t]["rows"]),
              "largest piece": max((r["monomials"] for r in results[t]["rows"]), default=0),
              **results[t]["timing"], "pieces": results[t].get("piece_timings", [])} for t in todo]
    return json.dumps({"command": command, "granularity": granularity, "jobs": jobs, "wall_seconds": round(wall, 1),
                       "cpus": os.cpu_count(),
                       "python": platform.python_version(), "tasks": tasks}, indent=1) + "\n"


def to_csv(rows: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS)
    for r in rows:
        w.writerow(["".join(map(str, r[c])) if c == "multidegree" else ("" if r[c] is None else r[c]) for c in COLUMNS])
    return buf.getvalue()


def _det(r) -> str:
    """``k-focals / planes``: '-' where the family has no such feature."""
    return " / ".join("-" if r.get(key) is None and not _not_computed(r, key) else _frac(r, key)
                      for key in ("dim_kfocal", "dim_planes"))


def _not_computed(r, key) -> bool:
    return key in r.get("not_computed", ())


def _frac(r, key):
    if r[key] is None:
        return "n/c"
    return str(r[key]) if r[key] == r["dim_ideal"] else f"**{r[key]}**"


def _nc(v) -> str:
    return "n/c" if v is None else str(v)


def _class_line(r) -> str:
    """The variety's class as a sum of monomials ``H^a`` (exponents written as digits) and its degree."""
    cls = r.get("class")
    if cls is None:
        return "Class: not computed for this family (no slicing method)."
    terms = [("" if c == 1 else f"{c} ") + "H^" + k.replace(" ", "") for k, c in cls.items() if c]
    return f"Class in the Chow ring: {' + '.join(terms) or '0'}; degree {r['degree']}."


def to_markdown(config: dict, rows: list[dict]) -> str:
    out = ["# The ideal catalogue", "",
           f"Command: `{config['command']}`; field {config['field']}; seed {config['seed']}. Per row: `dim I(V)_d` "
           "(interpolated, certified over QQ when marked), the degree-d pieces generated by the minors of the family's "
           "multiple-view matrix, by every classical constraint (bilinear, trilinear, quadrilinear, homography), by the "
           "literature's determinantal generators (the k-focals, k = 2, 3, 4, of a point seen in two or more views; the "
           "3 x 3 minors of the back-projected planes of a line seen in three or more, or the 4 x 4 minors of the "
           "planes of four or more lines through one point), and "
           "the number of minimal generators of I(V) in degree d. A generated dimension in **bold** falls short of the "
           "true ideal; n/c: not computed (it falls short below and this piece is larger than --max-dense); '-': "
           "the family has no such feature. Each section states the variety's class in the Chow ring of the product of the m planes "
           "(H^a stands for H_1^a_1 ... H_m^a_m, the coefficient counting the points of V on a generic linear space "
           "of the complementary dimensions, by exact slicing) and its degree in the Segre embedding.", ""]
    key = lambda r: (r["family"], r["pattern"] or "", r["views"], r["cameras"])  # noqa: E731
    current = None
    for r in rows:
        if key(r) != current:
            current = key(r)
            inc = "; ".join(f"{k} " + ", ".join("".join(map(str, S)) for S in v)
                            for k, v in r.get("incidence", {}).items() if v) or "no three centres collinear, no four coplanar"
            out += ["", f"## {r['family']}{':' + r['pattern'] if r['pattern'] else ''}, m = {r['views']}, "
                    f"{r['cameras']} cameras ({inc})", "", _class_line(r), "",
                    "| d | monomials | dim I(V)_d | minors | classical | by views <=2 / <=3 | k-focals / planes | "
                    "new generators | certified |",
                    "|---|---|---|---|---|---|---|---|---|"]
        bv = r["dim_multilinear_by_views"]
        out.append(f"| {''.join(map(str, r['multidegree']))} | {r['monomials']} | {r['dim_ideal']} | "
                   f"{_frac(r, 'dim_minors')} | {_frac(r, 'dim_multilinear')} | {_nc(bv['2'])} / {_nc(bv['3'])} | "
                   f"{_det(r)} | "
                   f"{_nc(r['new_generators']) if r['new_generators'] is None else r['new_generators'] or ''} | "
                   f"{'yes' if r['certified'] else ('no' if r['certified'] is False else '-')} |")
    if config.get("skipped"):
        out += ["", "## Not computed", ""]
        for s in config["skipped"]:
            d = f" multidegree {''.join(map(str, s['multidegree']))} ({s['monomials']} monomials)" if "multidegree" in s else ""
            out.append(f"- {s['family']}, m = {s['views']}, {s['cameras']}:{d} {s['reason']}")
    return "\n".join(out) + "\n"


def run(args, parse_views, run_pool, bar, progress, UsageError) -> int:
    from numeric.ideals import catalogue as ct
    from numeric.ideals.arrangements import views_needed
    from theory.families import FAMILIES
    from theory.pieces import field_name

    from .engine import describe
    from .output import check_out_dir, guard_complete_run, manifest, write_atomically
    families = _choices(args.family, FAMILIES, "--family", UsageError)
    arrangements = _arrangements(args.cameras, UsageError)
    views = sorted({v for text in (args.views or []) for v in parse_views(text)}) or \
        sorted(set(ct.DEFAULT_VIEWS) | {n for a in arrangements if (n := views_needed(a)[1])})
    formats = ["md", "json", "csv"] if args.format == "all" else [args.format]
    complete = not (args.family or args.cameras or args.views or args.max_degree is not None
                    or args.max_monomials != ct.MAX_MONOMIALS or args.seed != ct.DEFAULT_SEED
                    or args.max_dense is not None)
    if args.out == "-":
        if len(formats) != 1:
            raise UsageError("--out - (standard output) needs a single --format")
        if args.timings:
            raise UsageError("--timings writes a file: give --out DIR")
        out = None
    else:
        out = Path(args.out)
        check_out_dir(out)
        guard_complete_run(out, complete, args.force)
    cert_dir = None
    if args.certificates:
        cert_dir = Path(args.certificates)
        check_out_dir(cert_dir)
    todo, skipped = ct.tasks(families, views, arrangements, args.max_degree, args.seed,
                             keep_certificates=cert_dir is not None, max_monomials=args.max_monomials,
                             max_dense=args.max_dense)
    if not todo:
        raise UsageError("nothing to compute: " + "; ".join(s["reason"] for s in skipped))
    t0 = time.perf_counter()
    if getattr(args, "granularity", "task") == "piece":
        results = _by_pieces(todo, args, bar, progress, t0)
    else:
        results = {}
        bar(0, len(todo), "families x cameras", t0)
        for done, (task, res) in enumerate(run_pool(ct.run_task, todo, args.jobs), start=1):
            results[task] = res
            bar(done, len(todo), "families x cameras", t0)
            if not sys.stderr.isatty():
                progress(f"[{done}/{len(todo)}] {_task_line(task, res)}")
    rows = [r for t in todo for r in results[t]["rows"]]
    skipped += [{"family": t.label, "cameras": t.cameras, "views": t.views, **s} for t in todo for s in results[t]["skipped"]]
    command = "mvrank ideals" + "".join(f" --family {f}" for f in (args.family or [])) + \
        "".join(f" --views {v}" for v in (args.views or [])) + "".join(f" --cameras {c}" for c in (args.cameras or [])) + \
        (f" --max-degree {args.max_degree}" if args.max_degree is not None else "") + \
        (f" --seed {args.seed}" if args.seed != ct.DEFAULT_SEED else "") + \
        (f" --max-monomials {args.max_monomials}" if args.max_monomials != ct.MAX_MONOMIALS else "") + \
        (f" --max-dense {args.max_dense}" if args.max_dense is not None else "")
    config = {"command": command, "families": list(families), "views": views, "cameras": list(arrangements),
              "max_degree": args.max_degree if args.max_degree is not None else "2 for m <= 4, 1 for m >= 5",
              "field": field_name(), "seed": args.seed, "max_monomials": args.max_monomials,
              "max_dense": args.max_dense,
              "generators": {f"{t.label} m={t.views} {t.cameras}": results[t]["generators"] for t in todo},
              "skipped": skipped}
    texts = {"md": to_markdown(config, rows), "json": to_json(config, rows), "csv": to_csv(rows)}
    wall = time.perf_counter() - t0
    if args.timings:
        texts["timings"] = timings_json(command, todo, results, wall, args.jobs,
                                        getattr(args, "granularity", "task"))
    uncertified = sum(1 for r in rows if r["certified"] is False)
    if out is None:
        sys.stdout.write(texts[formats[0]])
    else:
        files = {out / f"ideals.{f}": texts[f] for f in formats}
        if args.timings:
            files[out / "timings.json"] = texts["timings"]
        write_atomically({**files, out / "mvrank-run.json": manifest(command, complete)})
        progress(f"wrote {', '.join(str(p) for p in files)}")
    if cert_dir is not None:
        certs = {}
        for t in todo:
            for c in results[t]["certificates"]:
                r = c["row"]
                arr = r["cameras"].replace("/", "_").replace(":", "-")
                name = f"{r['family']}{'-' + r['pattern'] if r['pattern'] else ''}_m{r['views']}_{arr}_" \
                       f"{''.join(map(str, r['multidegree']))}.json"
                certs[cert_dir / name] = json.dumps(c, indent=1) + "\n"
        write_atomically({**certs, cert_dir / "recheck.py": RECHECK})
        progress(f"wrote {len(certs)} certificates and recheck.py to {cert_dir}")
    progress(f"{len(rows)} rows ({len(rows) - uncertified} certified over QQ) from {len(todo)} tasks in "
             f"{time.perf_counter() - t0:.1f} s on {describe(args.jobs, getattr(args, 'scheduler', None))}")
    return 0


def _task_line(task, res) -> str:
    return f"{task.label}, m = {task.views}, {task.cameras}: {len(res['rows'])} rows"


PIECE_STEPS = 20  # --granularity piece without a terminal: a progress line at every twentieth of the pieces


def _by_pieces(todo, args, bar, progress, t0) -> dict:
    """``--granularity piece``: every task's pieces as one task graph (:mod:`numeric.ideals.piece_graph`) on the
    engine ``--scheduler`` names; a task's result is assembled when its last piece is in."""
    from numeric.ideals import piece_graph as pg

    from .engine import run_graph
    deps = pg.graph(todo)
    left = {t: 0 for t in todo}
    for task, _ in deps:
        left[task] += 1
    outputs = {t: {} for t in todo}
    results = {t: pg.result(t, {}) for t, n in left.items() if n == 0}
    finished = len(results)
    bar(0, len(deps), "pieces", t0)
    for done, ((task, d), out) in enumerate(run_graph(pg.compute, deps, args.jobs, args.scheduler), start=1):
        outputs[task][d] = out
        left[task] -= 1
        bar(done, len(deps), "pieces", t0)
        if not sys.stderr.isatty() and done * PIECE_STEPS // len(deps) > (done - 1) * PIECE_STEPS // len(deps):
            progress(f"[pieces {done}/{len(deps)}] {time.perf_counter() - t0:.0f} s")
        if left[task] == 0:
            results[task] = pg.result(task, outputs.pop(task))
            finished += 1
            if not sys.stderr.isatty():
                progress(f"[{finished}/{len(todo)}] {_task_line(task, results[task])} ({done}/{len(deps)} pieces)")
    return results


def _arrangements(given, UsageError) -> tuple:
    """The ``--cameras`` values (comma-separated or repeated; a file name is one value), each checked now: an
    unknown name or a bad file is one line (exit 2), before any work."""
    from numeric.ideals.arrangements import ARRANGEMENTS, ArrangementError, parse, read_cameras
    if not given:
        return tuple(ARRANGEMENTS)
    names = [n for chunk in given for n in (chunk.split(",") if not chunk.endswith(".json") else [chunk])]
    for n in names:
        try:
            if parse(n)[0] == "file":
                read_cameras(n)
        except ArrangementError as e:
            raise UsageError(f"--cameras: {e}") from None
    return tuple(dict.fromkeys(names))


def _choices(given, allowed, flag, UsageError):
    if not given:
        return tuple(allowed)
    names = [n for chunk in given for n in chunk.split(",")]
    bad = [n for n in names if n not in allowed]
    if bad:
        raise UsageError(f"{flag}: unknown {bad[0]!r}; choose from {', '.join(allowed)}")
    return tuple(dict.fromkeys(names))


def add_parser(sub, jobs, help_text, func, int_in):
    """The ``ideals`` subcommand; ``int_in`` is the command's validator of integer options (no import of the CLI)."""
    from numeric.ideals.arrangements import SPEC_HELP
    from numeric.ideals.catalogue import DEFAULT_SEED, MAX_MONOMIALS, MONOMIAL_LIMIT
    from theory.families import FAMILIES
    _degree, _cap = int_in("--max-degree", 1, 4), int_in("--max-monomials", 10, MONOMIAL_LIMIT)
    i = sub.add_parser("ideals", help=help_text, description=help_text)
    i.add_argument("--family", action="append", help="a family (repeatable or comma-separated): "
                   f"{', '.join(FAMILIES)} (default: all)")
    i.add_argument("--views", action="append", help="views m: N, A..B or A,B (repeatable; default: 2, 3, 4)")
    i.add_argument("--cameras", action="append", help=f"camera arrangements: {SPEC_HELP} (repeatable or "
                   "comma-separated; default: the presets)")
    i.add_argument("--max-degree", type=_degree, help="largest degree per view D (default: 2 for m <= 4, 1 for m >= 5)")
    i.add_argument("--max-monomials", type=_cap, default=MAX_MONOMIALS, help="skip (and list) pieces with more "
                   f"monomials than this, 10..{MONOMIAL_LIMIT} (default: {MAX_MONOMIALS})")
    i.add_argument("--max-dense", type=int_in("--max-dense", 10, 20000), help="a generated span that falls short of "
                   "I(V)_d is eliminated in full only on up to this many monomials; above, and in every degree above "
                   "it, its column is left empty (default: no limit). Applies to the pieces that are eliminated "
                   "(below 256 monomials); larger ones are computed by annihilators, short or not")
    i.add_argument("--format", choices=["md", "json", "csv", "all"], default="all", help="which files (default: all)")
    i.add_argument("--out", default="mvrank-out/ideals", help="output directory, or - for standard output with one "
                   "--format (default: mvrank-out/ideals)")
    i.add_argument("--jobs", type=jobs, default=2, help="worker processes (default: 2)")
    from .engine import add_scheduler_option
    add_scheduler_option(i, "catalogue's tasks")
    i.add_argument("--granularity", choices=["task", "piece"], default="task",
                   help="what one worker computes at a time: a task (family, cameras, m: its pieces in order, in one "
                        "process) or a piece (one multidegree, after the pieces one degree below it, so that one "
                        "large task spreads over the workers); the files are the same (default: task)")
    i.add_argument("--seed", type=int_in("--seed", 0, 2 ** 31 - 1), default=DEFAULT_SEED,
                   help=f"seed of cameras and samples (default: {DEFAULT_SEED})")
    i.add_argument("--certificates", metavar="DIR", help="also write each certified row's exact basis, images and "
                   "generators as JSON to DIR, with recheck.py (sympy only)")
    i.add_argument("--force", action="store_true", help="let a partial run replace a complete one")
    i.add_argument("--timings", action="store_true", help="also write timings.json: wall time and peak memory per "
                   "task (not reproducible; needs --out DIR)")
    i.set_defaults(func=func)

