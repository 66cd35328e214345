"""Speed-up on Dask against this machine's pool: one workload of each command run four ways (the worker pool with
one and two processes, a local Dask cluster of one and two workers), each in a new process, ``REPEATS`` rounds
with the four ways interleaved (this machine's speed drifts between minutes), the median wall seconds of each, and
the files of every run compared with the first (they must be equal).

    python tools/bench_cluster.py                  # docs/cluster/speedup.json and .md (a few minutes on 2 cores)
    python tools/bench_cluster.py --part graph     # only the one-task graph part (about a quarter of an hour)

What a cluster of N machines gains is bounded by the number of tasks a command has (the catalogue: one per family,
arrangement and view count; simulate: --jobs chunks per level), not by N: the table states the tasks beside the
times. The graph part runs one large catalogue task by task and by pieces (``--granularity piece``): by task it is
one process whatever the workers; by pieces it spreads, and the sum of its nodes' seconds against the walk's
pieces' is what a node costs on top of its piece (a new walk, the predecessors' states loaded, the transfers).
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

WORKLOADS = {
    "ideals": ["ideals", "--family", "points,lines", "--views", "3", "--cameras", "generic,collinear,coplanar,affine",
               "--max-degree", "2"],
    "simulate": ["simulate", "--trials", "100", "--levels", "1,3", "--methods", "eight-point,points,mixed,bundle-adjustment"],
}
REPEATS = 3
ENGINES = [("pool", 1, None), ("pool", 2, None), ("local Dask cluster", 1, "local"), ("local Dask cluster", 2, "local")]
VARIES = {"timing.json", "timings.json"}   # wall seconds: the only outputs that differ between two runs
GRAPH_WORKLOAD = ["ideals", "--family", "lines", "--views", "5", "--cameras", "collinear:4", "--max-degree", "2",
                  "--timings"]
GRAPH_ENGINES = [("task", "pool", 1, None), ("task", "pool", 2, None), ("piece", "pool", 1, None),
                 ("piece", "pool", 2, None), ("piece", "local Dask cluster", 2, "local")]


def _files(folder: Path) -> dict:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.name not in VARIES}


def _once(argv: list[str], jobs: int, scheduler: str | None, timings: list | None = None) -> tuple[float, dict]:
    """Wall seconds and output files of one run in a new process (its timings.json appended to ``timings``)."""
    import json
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "mvrank", *argv, "--jobs", str(jobs), "--out", tmp] + \
            (["--scheduler", scheduler] if scheduler else [])
        t0 = time.perf_counter()
        res = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if res.returncode != 0:
            raise SystemExit(f"{' '.join(cmd)} failed: {res.stderr[-2000:]}")
        if timings is not None:
            timings.append(json.loads((Path(tmp) / "timings.json").read_text()))
        return wall, _files(Path(tmp))


def run(name: str, argv: list[str]) -> list[dict]:
    import statistics
    walls, same, first = {e: [] for e in ENGINES}, {e: True for e in ENGINES}, None
    for k in range(REPEATS):
        for e in ENGINES:
            wall, files = _once(argv, e[1], e[2])
            first = first or files
            walls[e].append(wall)
            same[e] &= files == first
            print(f"{name} round {k + 1}: {e[0]}, {e[1]} worker(s): {wall:.1f} s, same files: {files == first}",
                  file=sys.stderr)
    return [{"command": name, "engine": e[0], "workers": e[1], "seconds": round(statistics.median(walls[e]), 1),
             "seconds_each": [round(w, 1) for w in walls[e]], "same_files": same[e]} for e in ENGINES]


def graph_speedup() -> dict:
    """One catalogue task (GRAPH_WORKLOAD) once per way of GRAPH_ENGINES, in turn: wall seconds, the seconds of its
    pieces (one walk) or nodes (the graph) summed, the largest node's state and inputs, and whether the files are
    the first run's."""
    rows, first = [], None
    for gran, engine, jobs, sched in GRAPH_ENGINES:
        got: list = []
        wall, files = _once(GRAPH_WORKLOAD + ["--granularity", gran], jobs, sched, got)
        first = first or files
        task = got[0]["tasks"][0]
        pieces = task["pieces"]
        rows.append({"granularity": gran, "engine": engine, "workers": jobs, "seconds": round(wall, 1),
                     "piece_seconds": round(sum(q["seconds"] for q in pieces), 1), "pieces": len(pieces),
                     "step_seconds": round(sum(q.get("step_seconds") or 0 for q in pieces), 1) if gran == "piece"
                     else None,
                     "peak_mb": task["peak_mb"],
                     "largest_state_mb": round(max((q.get("state_bytes", 0) for q in pieces), default=0) / 2 ** 20, 1),
                     "largest_inputs_mb": round(max((q.get("inputs_bytes", 0) for q in pieces), default=0) / 2 ** 20,
                                                1),
                     "same_files": files == first})
        print(f"graph: {gran}, {engine}, {jobs} worker(s): {wall:.1f} s, same files: {files == first}",
              file=sys.stderr)
    return {"workload": "mvrank " + " ".join(GRAPH_WORKLOAD), "rows": rows}


TRIM_JOB = (3.0, 0, 30, 7, {"rotated": False, "line_noise_deg": 1.0, "edge_measurement": "once"}, None, 50)


def _timed_level(job) -> float:
    from mvrank.motion import _simulate_level
    from numeric.motion import simulation
    t0 = time.perf_counter()
    _simulate_level(job[:5] + (simulation.ALL_METHODS,) + job[6:])
    return time.perf_counter() - t0


def malloc_trim_effect(rounds: int = 4) -> dict:
    """One Section 7 task (30 trials at 3 px, every method) timed in this process, in a Dask worker with the
    nanny's ``MALLOC_TRIM_THRESHOLD_`` and in one without it (as ``mvrank --scheduler local`` starts them),
    interleaved ``rounds`` times: median seconds of each."""
    import logging
    import statistics

    import dask
    from distributed import Client, LocalCluster

    from mvrank import engine
    kw = dict(n_workers=1, threads_per_worker=1, dashboard_address=None, env=engine.WORKER_ENV,
              silence_logs=logging.ERROR)
    with dask.config.set(engine.WORKER_CONFIG):
        untrimmed = LocalCluster(**kw)
    trimmed = LocalCluster(**kw)
    out = {"plain process": [], "Dask worker, MALLOC_TRIM_THRESHOLD_ unset": [],
           "Dask worker, MALLOC_TRIM_THRESHOLD_=65536": []}
    with Client(untrimmed) as a, Client(trimmed) as b:
        for _ in range(rounds):
            out["plain process"].append(_timed_level(TRIM_JOB))
            for key, client in zip(list(out)[1:], (a, b)):
                out[key].append(client.submit(engine._one_blas_thread, _timed_level, TRIM_JOB, pure=False).result())
    untrimmed.close()
    trimmed.close()
    return {"task": "30 trials at 3 px, every method (mvrank simulate's task)", "rounds": rounds,
            "median_seconds": {k: round(statistics.median(v), 2) for k, v in out.items()},
            "seconds_each": {k: [round(x, 2) for x in v] for k, v in out.items()}}


def tasks_of(name: str) -> int:
    if name == "ideals":
        from numeric.ideals import catalogue as ct
        a = WORKLOADS["ideals"]
        todo, _ = ct.tasks(tuple(a[a.index("--family") + 1].split(",")), (int(a[a.index("--views") + 1]),),
                           tuple(a[a.index("--cameras") + 1].split(",")), int(a[a.index("--max-degree") + 1]),
                           ct.DEFAULT_SEED)
        return len(todo)
    levels = WORKLOADS["simulate"][WORKLOADS["simulate"].index("--levels") + 1].split(",")
    return len(levels)      # per worker count: one chunk per worker and level (mvrank/motion.py _chunks)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "cluster"))
    ap.add_argument("--part", choices=["all", "speedup", "malloc-trim", "graph"], default="all",
                    help="measure only one part and keep the other from the committed file")
    args = ap.parse_args(argv)
    import json
    old = Path(args.out) / "speedup.json"
    kept = json.loads(old.read_text()) if args.part != "all" and old.exists() else {}
    rows = [r for name, a in WORKLOADS.items() for r in run(name, a)] if args.part in ("all", "speedup") \
        else kept["rows"]
    trim = malloc_trim_effect() if args.part in ("all", "malloc-trim") else kept["malloc_trim"]
    graph = graph_speedup() if args.part in ("all", "graph") else kept.get("graph")
    doc = {"command": "python tools/bench_cluster.py", "cpus": os.cpu_count(), "repeats": REPEATS,
           "workloads": {name: "mvrank " + " ".join(a) for name, a in WORKLOADS.items()},
           "tasks": {name: tasks_of(name) for name in WORKLOADS}, "rows": rows, "malloc_trim": trim, "graph": graph}
    base = {r["command"]: r["seconds"] for r in rows if r["engine"] == "pool" and r["workers"] == 1}
    md = ["# Speed-up on Dask", "", f"`{doc['command']}` on {doc['cpus']} cores, each run a new process (imports and "
          f"cluster start included), {REPEATS} rounds interleaved. *seconds*: the median of the rounds (each in "
          "brackets). *speed-up*: against the pool with one process. *same files*: every output byte for byte as "
          "the first run's (timing.json aside).", "",
          "| command | tasks | engine | workers | seconds | speed-up | same files |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        tasks = doc["tasks"][r["command"]] * (r["workers"] if r["command"] == "simulate" else 1)
        each = ", ".join(f"{s:.1f}" for s in r["seconds_each"])
        md.append(f"| {r['command']} | {tasks} | {r['engine']} | {r['workers']} | {r['seconds']:.1f} ({each}) | "
                  f"{base[r['command']] / r['seconds']:.2f} | {'yes' if r['same_files'] else '**no**'} |")
    md += ["", "Workloads: " + "; ".join(f"{k}: `{v}`" for k, v in doc["workloads"].items()) + ".", "",
           f"Dask's malloc trimming: one task ({trim['task']}), {trim['rounds']} rounds interleaved, median seconds "
           "(each in brackets):", "", "| where | seconds |", "|---|---|"]
    md += [f"| {k} | {v:.2f} ({', '.join(f'{x:.2f}' for x in trim['seconds_each'][k])}) |"
           for k, v in trim["median_seconds"].items()]
    if graph:
        walk = next(r for r in graph["rows"] if r["granularity"] == "task" and r["workers"] == 1)
        md += ["", f"One large task by task and by pieces (`{graph['workload']}`, each way once, in turn). *speed-up*: "
               "against by task with one process. *node seconds*: the pieces' seconds summed (by task: one walk's; "
               "by pieces: every node's, a new walk and its predecessors' states loaded included). *largest state / "
               "inputs*: the arrays a node passes on and receives (by pieces).", "",
               "| granularity | engine | workers | seconds | speed-up | node seconds | pieces | peak MB | "
               "largest state / inputs, MB | same files |", "|---|---|---|---|---|---|---|---|---|---|"]
        for r in graph["rows"]:
            sizes = f"{r['largest_state_mb']} / {r['largest_inputs_mb']}" if r["granularity"] == "piece" else "-"
            md.append(f"| {r['granularity']} | {r['engine']} | {r['workers']} | {r['seconds']:.1f} | "
                      f"{walk['seconds'] / r['seconds']:.2f} | {r['piece_seconds']} | {r['pieces']} | {r['peak_mb']} | "
                      f"{sizes} | {'yes' if r['same_files'] else '**no**'} |")
    from mvrank.output import write_table
    write_table(Path(args.out), "speedup", doc, "\n".join(md) + "\n")
    print(f"wrote {args.out}/speedup.json and speedup.md", file=sys.stderr)
    return 0 if all(r["same_files"] for r in rows + (graph["rows"] if graph else [])) else 1


if __name__ == "__main__":
    sys.exit(main())
