"""``mvrank``: constraint tables, the claims ledger, and consistency checks of a user's features.

Every error a user can cause is reported as one line ``mvrank: error: ...`` with exit status 2.
"""
from __future__ import annotations

import argparse
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

TABLE_VIEWS = (2, 6)


class UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(message)


def _version() -> str:
    try:
        return version("mvrank")
    except PackageNotFoundError:
        return "0+unknown"


def parse_views(text: str) -> tuple[int, ...]:
    """``3``, ``2..5`` or ``2,4``."""
    try:
        if ".." in text:
            a, b = text.split("..")
            views = tuple(range(int(a), int(b) + 1))
        else:
            views = tuple(int(v) for v in text.split(","))
    except ValueError:
        raise UsageError(f"--views: expected N, A..B or A,B,... (got {text!r})") from None
    if not views:
        raise UsageError(f"--views: empty range {text!r}")
    lo, hi = TABLE_VIEWS
    bad = [v for v in views if not lo <= v <= hi]
    if bad:
        raise UsageError(f"--views: a multiple-view matrix needs at least {lo} views and tables go up to {hi} (got {bad[0]})")
    return views


def _progress(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def cmd_tables(args) -> int:
    import sympy

    from theory.patterns import Pattern, PatternError
    from theory.table_writers import EXTENSIONS, WRITERS
    from theory.tables import build_instance, classification_note, default_specs

    views = parse_views(args.views) if args.views else None
    patterns = None
    if args.patterns:
        patterns = [p for chunk in args.patterns for p in chunk.split(",") if p]
        try:
            parsed = [Pattern.parse(p) for p in patterns]
        except PatternError as e:
            raise UsageError(str(e)) from None
        for p in parsed:
            if views and p.views not in views:
                raise UsageError(f"pattern {p!s} has {p.views} views but --views is {args.views}")
        views = views or tuple(sorted({p.views for p in parsed}))
    views = views or (2, 3, 4)
    formats = list(WRITERS) if args.format == "all" else [args.format]
    specs = default_specs(views, patterns)
    t0 = time.perf_counter()
    results = {}
    with ProcessPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        futures = {pool.submit(build_instance, s): s for s in specs}
        done = 0
        for fut in as_completed(futures):
            s = futures[fut]
            results[s] = fut.result()
            done += 1
            t = results[s]["timing"]
            _progress(f"[{done}/{len(specs)}] {s.id}: {results[s]['record']['counts']['minors']} minor(s) "
                      f"({sum(t.values()):.1f} s: minors {t['minors']:.1f}, classification {t['classification']:.1f})")
    records = [results[s]["record"] for s in specs]
    command = "mvrank tables" + (f" --views {args.views}" if args.views else "") + \
        (f" --patterns {' '.join(patterns)}" if patterns else "") + (f" --format {args.format}" if args.format != "all" else "")
    doc = {"mvrank_version": _version(), "sympy_version": sympy.__version__, "command": command,
           "classification": classification_note(), "instances": records}
    out = Path(args.out)
    if args.out == "-":
        if len(formats) != 1:
            raise UsageError("--out - (standard output) needs a single --format")
        sys.stdout.write(WRITERS[formats[0]](doc))
    else:
        from .output import write_atomically
        write_atomically({out / f"tables.{EXTENSIONS[f]}": WRITERS[f](doc) for f in formats})
        _progress(f"wrote {', '.join(str(out / f'tables.{EXTENSIONS[f]}') for f in formats)}")
    total = {k: sum(results[s]["timing"][k] for s in specs) for k in ("matrix_and_generic_rank", "minors", "classification")}
    _progress(f"{len(specs)} instances in {time.perf_counter() - t0:.1f} s wall with {args.jobs} job(s); CPU time by stage: "
              + ", ".join(f"{k} {v:.1f} s" for k, v in total.items()))
    return 0


def cmd_check(args) -> int:
    import json as _json

    from numeric.user_check import SceneError, analyse, parse_scene, render
    path = Path(args.scene)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise UsageError(f"{args.scene}: no such file") from None
    except (OSError, UnicodeDecodeError) as e:
        raise UsageError(f"{args.scene}: cannot read ({e.__class__.__name__})") from None
    if args.dps < 15 or args.dps > 1000:
        raise UsageError(f"--dps must be between 15 and 1000 (got {args.dps})")
    if args.tol is not None and not 0 < args.tol < 1:
        raise UsageError(f"--tol is a relative tolerance in (0, 1) (got {args.tol})")
    try:
        res = analyse(parse_scene(text, path.name), args.dps, args.tol)
    except SceneError as e:
        raise UsageError(str(e)) from None
    sys.stdout.write(_json.dumps(res, indent=1) + "\n" if args.json else render(res, path.name))
    return 0 if res["consistent"] else 1


def cmd_precision(args) -> int:
    import json as _json

    from numeric import precision as prec
    from .output import write_atomically
    if not 1 <= args.max_k <= 300:
        raise UsageError(f"--max-k must be between 1 and 300 (got {args.max_k})")
    doc = prec.study(args.max_k, _progress)
    out = Path(args.out)
    write_atomically({out / "precision.md": prec.to_markdown(doc), out / "precision.json": _json.dumps(doc, indent=1) + "\n"})
    try:
        prec.plot(doc, out / "precision.png")
        _progress(f"wrote {out / 'precision.md'}, {out / 'precision.json'}, {out / 'precision.png'}")
    except ImportError:
        _progress(f"wrote {out / 'precision.md'}, {out / 'precision.json'} (no plot: pip install matplotlib)")
    return 0


def cmd_verify(args) -> int:
    from claims import load_all
    from claims.ledger import disagreements, run_claims, to_json, to_markdown
    from .output import write_atomically
    claims = load_all()
    wanted = set(args.claims or [])
    unknown = wanted - set(claims)
    if unknown:
        raise UsageError(f"unknown claim id(s): {', '.join(sorted(unknown))} (ids are {min(claims)}..{max(claims)})")
    t0 = time.perf_counter()
    rows = run_claims(wanted, args.exhaustive, _progress)
    out = Path(args.out)
    write_atomically({out / "ledger.md": to_markdown(rows), out / "ledger.json": to_json(rows)})
    _progress(f"wrote {out / 'ledger.md'}, {out / 'ledger.json'}: {len(rows)} claims in {time.perf_counter() - t0:.1f} s")
    bad = disagreements(rows)
    if bad:
        _progress(f"checks disagreeing with the recorded verdict: {', '.join(bad)}")
        return 1
    return 0


def cmd_simulate(args) -> int:
    import json as _json

    from numeric import simulation
    from .output import write_atomically
    try:
        levels = tuple(float(v) for v in args.levels.split(","))
    except ValueError:
        raise UsageError(f"--levels: expected comma-separated pixel values (got {args.levels!r})") from None
    if any(v < 0 or v > 50 for v in levels) or not levels:
        raise UsageError("--levels: pixel noise levels must be between 0 and 50")
    if not 1 <= args.trials <= 100000:
        raise UsageError(f"--trials must be between 1 and 100000 (got {args.trials})")
    doc = simulation.run(levels, args.trials, args.seed, progress=_progress)
    doc["mixed_lower_error"] = simulation.mixed_better(doc)
    rows = ["| noise (px) | features | " + " | ".join(next(iter(doc["mean_errors"].values()))["mixed"]) + " |",
            "|---|---|" + "---|" * len(next(iter(doc["mean_errors"].values()))["mixed"])]
    for px, row in doc["mean_errors"].items():
        for lab, errs in row.items():
            rows.append(f"| {px} | {lab} | " + " | ".join(f"{v:.4g}" for v in errs.values()) + " |")
    md = (f"# Section 7 experiment\n\nmvrank simulate --trials {args.trials} --levels {args.levels} --seed {args.seed}: "
          "mean errors (degrees; structure in percent) of Algorithm 1 on the four-cube scene.\n\n" + "\n".join(rows) + "\n")
    out = Path(args.out)
    write_atomically({out / "simulation.md": md, out / "simulation.json": _json.dumps(doc, indent=1) + "\n"})
    _progress(f"wrote {out / 'simulation.md'}, {out / 'simulation.json'}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="mvrank", description=__doc__.splitlines()[0])
    p.add_argument("--version", action="version", version=f"mvrank {_version()}")
    sub = p.add_subparsers(dest="command", parser_class=_Parser)
    t = sub.add_parser("tables", help="constraint tables of every instance of the multiple-view matrix")
    t.add_argument("--views", help="views: N, A..B or A,B (default 2..4)")
    t.add_argument("--patterns", nargs="+", help="patterns such as ppp lpp pll+plane (first letter is D_1)")
    t.add_argument("--format", choices=["md", "tex", "csv", "json", "all"], default="all")
    t.add_argument("--out", default="mvrank-out/tables", help="output directory, or - for standard output")
    t.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    t.set_defaults(func=cmd_tables)
    c = sub.add_parser("check", help="is a set of mixed features consistent? which degeneracy explains a rank drop?")
    c.add_argument("scene", help="scene JSON (format in the README; examples in examples/)")
    c.add_argument("--dps", type=int, default=50, help="mpmath digits for the SVD (default 50)")
    c.add_argument("--tol", type=float, help="relative singular-value tolerance for measured (noisy) data")
    c.add_argument("--json", action="store_true", help="machine-readable output")
    c.set_defaults(func=cmd_check)
    pr = sub.add_parser("precision", help="the precision study: float64 vs mpmath 30/50/100 digits near degeneracies")
    pr.add_argument("--out", default="mvrank-out/precision", help="output directory (default mvrank-out/precision)")
    pr.add_argument("--max-k", type=int, default=110, help="eps runs over 10^-1 .. 10^-max_k (default 110)")
    pr.set_defaults(func=cmd_precision)
    v = sub.add_parser("verify", help="run every claim's checks and write the ledger")
    v.add_argument("claims", nargs="*", help="claim ids (default: all)")
    v.add_argument("--out", default="mvrank-out/ledger", help="output directory (default mvrank-out/ledger)")
    v.add_argument("--exhaustive", action="store_true", help="also run the exhaustive checks")
    v.set_defaults(func=cmd_verify)
    sm = sub.add_parser("simulate", help="the Section 7 experiment: Algorithm 1, points only vs mixed, under noise")
    sm.add_argument("--trials", type=int, default=50, help="trials per noise level (the paper: 1000)")
    sm.add_argument("--levels", default="0,1,2,3,4,5", help="point noise in pixels; lines get level/5 degrees")
    sm.add_argument("--seed", type=int, default=7)
    sm.add_argument("--out", default="mvrank-out/simulation")
    sm.set_defaults(func=cmd_simulate)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):
            parser.print_help()
            return 2
        return args.func(args)
    except UsageError as e:
        print(f"mvrank: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("mvrank: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
