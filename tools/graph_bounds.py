"""How far the catalogue's pieces spread over workers: for each task of the six-view catalogue at degree 2, its task
graph (``mvrank ideals --granularity piece``, :mod:`numeric.ideals.piece_graph`) with the nodes' seconds, the
graph's width per total degree, its work, its critical path (no number of workers is faster) and its wall time on
W workers by greedy list scheduling (within ``2 - 1/W`` of the best schedule, Graham 1969).

    python tools/graph_bounds.py        # docs/cluster/piece-graph.json and .md

A node's seconds are its piece's as one walk spends them (``--timings``: a walk's piece, or a graph node's step
alone; the first committed run that has the task: ``docs/ideals/six-views-points-degree-2/`` for points on generic
centres, every piece; ``docs/ideals/six-views-degree-2/`` up to 1296 monomials for the others), and, for a piece no run measured, the power law of ``tools/six_views_estimate.py`` fitted to
that task's measured pieces (estimate.json). Transfer and start-up costs are left out: what a node costs on top of
its piece is measured on this machine by ``python tools/bench_cluster.py --part graph`` (docs/cluster/speedup.md).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

SOURCES = [ROOT / "docs" / "ideals" / "six-views-points-degree-2" / "timings.json",
           ROOT / "docs" / "ideals" / "six-views-degree-2" / "timings.json"]
ESTIMATE = ROOT / "docs" / "ideals" / "six-views-degree-2" / "estimate.json"
WORKERS = (1, 2, 4, 8, 16, 32, 64, 128, 256)
NEAR = 1.1     # the fewest workers whose wall time is within 10 % of the critical path


def _measured(family: str, cameras: str) -> tuple[dict, str]:
    """The per-piece seconds of the first source that has the task, and that source."""
    for src in SOURCES:
        if not src.exists():
            continue
        for t in json.loads(src.read_text())["tasks"]:
            if t["family"] == family and t["cameras"] == cameras and t.get("pieces"):
                return {tuple(q["multidegree"]): q["step_seconds"] if q.get("step_seconds") is not None else q["seconds"]
                        for q in t["pieces"]}, src.relative_to(ROOT).as_posix()
    raise SystemExit(f"no measured pieces of {family} {cameras}: run the catalogue with --timings (module docstring)")


def bounds(family: str, cameras: str, fit: dict, m: int = 6, degree: int = 2) -> dict:
    from numeric.ideals import catalogue as ct
    from numeric.ideals import piece_graph as pg
    task = ct.Task(family, None, cameras, m, degree, ct.DEFAULT_SEED, max_monomials=ct.MONOMIAL_LIMIT)
    deps = pg.graph([task])
    measured, source = _measured(family, cameras)
    seconds, predicted = {}, 0
    for key in deps:
        d = key[1]
        if d in measured:
            seconds[key] = measured[d]
        elif sum(d) == 1:
            seconds[key] = 0.0          # total degree 1: no row, not timed (milliseconds)
        else:
            seconds[key] = fit["a"] * ct.monomial_count(task, d) ** fit["p"]
            predicted += 1
    work, cp = sum(seconds.values()), pg.critical_path(deps, seconds)
    spans = {w: pg.list_schedule(deps, seconds, w) for w in WORKERS}
    near = next((w for w in WORKERS if spans[w] <= NEAR * cp), None)
    return {"family": family, "cameras": cameras, "views": m, "degree": degree, "nodes": len(deps),
            "measured_nodes": len(deps) - predicted, "predicted_nodes": predicted, "source": source,
            "widths": {str(s): n for s, n in pg.widths(task).items()},
            "work_seconds": round(work, 1), "critical_path_seconds": round(cp, 1),
            "largest_node_seconds": round(max(seconds.values()), 1), "max_speedup": round(work / cp, 2),
            "wall_seconds": {str(w): round(s, 1) for w, s in spans.items()}, "workers_near_critical_path": near}


def to_markdown(doc: dict) -> str:
    rows = doc["tasks"]
    ws = [str(w) for w in WORKERS]
    out = ["# The catalogue's pieces as a task graph: how far six views at degree 2 spread", "",
           f"`{doc['command']}`. One node per piece (multidegree) of a task, after the pieces one degree below it. "
           "A node's seconds: its piece's as one walk measured them, or predicted by the task's power law where no "
           "run measured the piece (column *predicted*). *work*: the sum over the nodes; *critical path*: the "
           "longest chain (no number of workers is faster); *most speed-up*: work over critical path. Transfer and "
           "start-up costs are not included.", "",
           "| task | nodes | predicted | work, s | critical path, s | largest node, s | most speed-up | "
           f"workers within {round((NEAR - 1) * 100)} % of the critical path |",
           "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r['family']} {r['cameras']} | {r['nodes']} | {r['predicted_nodes']} | {r['work_seconds']} | "
                   f"{r['critical_path_seconds']} | {r['largest_node_seconds']} | {r['max_speedup']} | "
                   f"{r['workers_near_critical_path']} |")
    out += ["", "Wall seconds on W workers (greedy list scheduling in the graph's order):", "",
            "| task | " + " | ".join(f"W = {w}" for w in ws) + " |", "|---|" + "---|" * len(ws)]
    for r in rows:
        out.append(f"| {r['family']} {r['cameras']} | " + " | ".join(str(r["wall_seconds"][w]) for w in ws) + " |")
    widths = rows[0]["widths"]
    out += ["", "The graph's width per total degree s (the same for every task here: the multidegrees in "
            f"{{0..{rows[0]['degree']}}}^{rows[0]['views']} of sum s):", "",
            "| s | " + " | ".join(widths) + " |", "|---|" + "---|" * len(widths),
            "| nodes | " + " | ".join(str(n) for n in widths.values()) + " |", "",
            "Measured seconds from " + "; ".join(f"`{src}` ({', '.join(tasks)})" for src, tasks in _by_source(rows).items())
            + f"; predictions from `{doc['estimate']}`."]
    return "\n".join(out) + "\n"


def _by_source(rows) -> dict:
    out = {}
    for r in rows:
        out.setdefault(r["source"], []).append(f"{r['family']} {r['cameras']}")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "cluster"))
    args = ap.parse_args(argv)
    est = json.loads(ESTIMATE.read_text())
    doc = {"command": "python tools/graph_bounds.py", "estimate": ESTIMATE.relative_to(ROOT).as_posix(),
           "workers": list(WORKERS), "near_factor": NEAR,
           "tasks": [bounds(e["family"], e["cameras"], e["fit"], e["views"], est["degree"]) for e in est["tasks"]]}
    from mvrank.output import write_table
    write_table(Path(args.out), "piece-graph", doc, to_markdown(doc))
    print(to_markdown(doc))
    return 0


if __name__ == "__main__":
    sys.exit(main())
