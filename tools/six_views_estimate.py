"""What six views at degree 2 would cost, from measured pieces: the catalogue run with ``--timings`` up to a cap on
the monomials records every piece's seconds and the process's peak memory (``numeric.ideals.catalogue.run_task``);
a power law ``seconds = a n^p`` fitted (least squares on logs) to the largest measured pieces of each task
predicts the pieces above the cap, up to (2,2,2,2,2,2) with its 6^6 monomials.

    mvrank ideals --family points,lines --views 6 --cameras generic,collinear:4 --max-degree 2 \\
                  --max-monomials 1296 --timings --jobs 2 --out docs/ideals/six-views-degree-2
    python tools/six_views_estimate.py    # docs/ideals/six-views-degree-2/estimate.json and .md

The estimate is an extrapolation over a decade and more of piece sizes, from the cost of the measured ones: it
says which pieces are out of reach and roughly why, not when a run would end. Where a later run measured the
predicted pieces (``--full``, default ``docs/ideals/six-views-points-degree-2/timings.json``: the points tasks
with every piece), each such task's prediction is set against those pieces' measured seconds (``"check"``; for a
run by pieces, each node's step alone, what one walk spends on the piece).
"""
from __future__ import annotations

import argparse
import itertools
import json
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FIT_FROM = 100          # pieces with at least this many monomials enter the fit (small ones are overhead)


def monomials(d: tuple[int, ...]) -> int:
    return math.prod(math.comb(k + 2, 2) for k in d)


def fit(pieces: list[dict]) -> tuple[float, float]:
    """``(a, p)`` of ``seconds = a n^p`` over the pieces with at least FIT_FROM monomials."""
    pts = [(math.log(q["monomials"]), math.log(q["seconds"])) for q in pieces
           if q["monomials"] >= FIT_FROM and q["seconds"] > 0]
    if len(pts) < 3:
        raise SystemExit("too few measured pieces to fit (run with a larger --max-monomials)")
    mx, my = sum(x for x, _ in pts) / len(pts), sum(y for _, y in pts) / len(pts)
    p = sum((x - mx) * (y - my) for x, y in pts) / sum((x - mx) ** 2 for x, _ in pts)
    return math.exp(my - p * mx), p


def _step(q: dict) -> float:
    """A piece's seconds as one walk spends them: a graph node's step alone (``--granularity piece``)."""
    return q["step_seconds"] if q.get("step_seconds") is not None else q["seconds"]


def check(e: dict, task: dict, full: dict | None, degree: int) -> dict | None:
    """The estimate's pieces as the full run measured them: their seconds summed, the top piece's, the ratios."""
    if full is None:
        return None
    ran = next((t for t in full["tasks"] if t["family"] == task["family"] and t["cameras"] == task["cameras"]), None)
    if ran is None:
        return None
    measured = {tuple(q["multidegree"]) for q in task["pieces"]}
    left = [q for q in ran["pieces"] if tuple(q["multidegree"]) not in measured and sum(q["multidegree"]) >= 2]
    if len(left) != e["pieces_left"]:
        return None
    seconds = sum(_step(q) for q in left)
    top = next(_step(q) for q in ran["pieces"] if q["multidegree"] == [degree] * e["views"])
    return {"timings": full["path"], "command": full["command"], "pieces": len(left), "measured_seconds_left": round(seconds),
            "predicted_over_measured": round(e["predicted_seconds_left"] / seconds, 2),
            "measured_top_piece_seconds": round(top), "top_predicted_over_measured":
                round(e["predicted_top_piece_seconds"] / top, 2), "peak_mb": ran["peak_mb"]}


def estimate(task: dict, m: int, degree: int) -> dict:
    a, p = fit(task["pieces"])
    measured = {tuple(q["multidegree"]): q for q in task["pieces"]}
    todo = [d for d in itertools.product(range(degree + 1), repeat=m) if sum(d) >= 2 and d not in measured]
    predicted = {d: a * monomials(d) ** p for d in todo}
    top = tuple([degree] * m)
    return {"family": task["family"], "cameras": task["cameras"], "views": m, "measured_pieces": len(measured),
            "measured_seconds": round(sum(q["seconds"] for q in measured.values()), 1),
            "measured_largest": max(q["monomials"] for q in measured.values()),
            "measured_peak_mb": task["peak_mb"], "fit": {"a": a, "p": round(p, 3), "from_monomials": FIT_FROM},
            "pieces_left": len(todo), "predicted_seconds_left": round(sum(predicted.values())),
            "predicted_top_piece_seconds": round(predicted.get(top, 0.0)), "top_piece_monomials": monomials(top)}


def to_markdown(doc: dict) -> str:
    out = ["# Six views at degree 2: measured pieces and what the rest would cost", "",
           f"From `{doc['timings']}` (`{doc['command']}`): each task's measured pieces, the power law "
           f"`seconds = a n^p` fitted to those of at least {FIT_FROM} monomials, and its prediction for the pieces "
           "above the cap, on one core.", "",
           "| task | measured pieces | their seconds | largest measured (monomials) | peak MB | p | pieces left | "
           "predicted seconds left | the top piece (monomials) alone, s |", "|---|---|---|---|---|---|---|---|---|"]
    for e in doc["tasks"]:
        out.append(f"| {e['family']} {e['cameras']} | {e['measured_pieces']} | {e['measured_seconds']} | "
                   f"{e['measured_largest']} | {e['measured_peak_mb']} | {e['fit']['p']} | {e['pieces_left']} | "
                   f"{e['predicted_seconds_left']} | {e['predicted_top_piece_seconds']} ({e['top_piece_monomials']}) |")
    checked = [e for e in doc["tasks"] if e.get("check")]
    if checked:
        out += ["", f"The prediction against a run that measured those pieces (`{checked[0]['check']['timings']}`, "
                f"every piece; `{checked[0]['check']['command']}`, each piece's step alone):", "",
                "| task | pieces | predicted s | measured s | predicted / measured | top piece predicted / measured s "
                "| peak MB |", "|---|---|---|---|---|---|---|"]
        for e in checked:
            c = e["check"]
            out.append(f"| {e['family']} {e['cameras']} | {c['pieces']} | {e['predicted_seconds_left']} | "
                       f"{c['measured_seconds_left']} | {c['predicted_over_measured']} | "
                       f"{e['predicted_top_piece_seconds']} / {c['measured_top_piece_seconds']} | {c['peak_mb']} |")
    return "\n".join(out) + "\n"


def _rel(path: Path) -> str:
    return path.resolve().relative_to(ROOT).as_posix() if path.resolve().is_relative_to(ROOT) else str(path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--timings", default=str(ROOT / "docs" / "ideals" / "six-views-degree-2" / "timings.json"))
    ap.add_argument("--degree", type=int, default=2)
    ap.add_argument("--full", default=str(ROOT / "docs" / "ideals" / "six-views-points-degree-2" / "timings.json"),
                    help="a run that measured the predicted pieces (ignored if absent)")
    args = ap.parse_args(argv)
    t = json.loads(Path(args.timings).read_text())
    full = None
    if Path(args.full).exists():
        full = {**json.loads(Path(args.full).read_text()), "path": _rel(Path(args.full))}
    tasks = []
    for task in t["tasks"]:
        e = estimate(task, task["views"], args.degree)
        e["check"] = check(e, task, full, args.degree)
        tasks.append(e)
    doc = {"timings": _rel(Path(args.timings)), "command": t["command"], "degree": args.degree, "tasks": tasks}
    sys.path.insert(0, str(ROOT))
    from mvrank.output import write_table
    folder = Path(args.timings).parent
    write_table(folder, "estimate", doc, to_markdown(doc))
    print(to_markdown(doc))
    return 0


if __name__ == "__main__":
    sys.exit(main())
