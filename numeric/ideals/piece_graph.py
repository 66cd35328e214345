"""The catalogue's pieces as a task graph: one node per piece, run after the pieces one degree below it.

A catalogue task ``(family, cameras, m, D)`` walks its multidegrees in order (:func:`~numeric.ideals.catalogue.rows_of_task`), but
the piece of degree ``d`` needs only the pieces of degree ``d - e_v``: every generated span is
``J_d = sum_v x_v J_{d - e_v} + <G_d>`` and the lower span ``W_d = sum_v x_v I(V)_{d - e_v}``
(:mod:`theory.ladder`), and the interpolation of ``I(V)_d`` needs none. So a task's pieces form a graph
(:func:`graph`): a node per multidegree within the task's monomial cap, an edge from ``d - e_v`` to ``d`` for every
view with ``d_v > 0`` (``d - e_v`` of total degree at least 1). Pieces of one total degree ``s`` are independent:
the graph's width at ``s`` is the number of ``d`` in ``{0..D}^m`` with sum ``s`` (:func:`widths`), its depth ``m D``
levels, and the sum over the levels of the slowest piece of each bounds the wall time on any number of workers
(:func:`critical_path`).

A node (:func:`compute`) is one :meth:`~numeric.ideals.catalogue.PieceWalk.step` in a fresh walk that has loaded
its predecessors' states; its state (what its successors receive) is ``Ann(I(V)_d)`` mod p and each generated
ideal's ``J_d`` (:meth:`~numeric.ideals.catalogue.PieceWalk.export`): int64 arrays of ``n_d`` columns. A node's
memory is therefore bounded by its own piece and at most ``m`` pieces one degree lower, never by the rest of the
task; each node reports its state's and its inputs' sizes and the peak resident memory of its process while it ran.
Every number a row holds is the same as the walk's (the spans are the same spaces mod p; tests compare whole files),
and :func:`result` assembles a task's result exactly as :func:`~numeric.ideals.catalogue.rows_of_task` does.
"""
from __future__ import annotations

from collections import Counter

import numpy as np

from theory.ladder import lower_degrees

from . import catalogue as ct

Key = tuple  # (task, multidegree)


def graph(tasks) -> dict[Key, list[Key]]:
    """Every computed piece of every task, each with the pieces it is built from, in an order that lists a node
    after its predecessors (the tasks in turn, each in the order of :func:`~numeric.ideals.catalogue.degrees_of`)."""
    out = {}
    for task in tasks:
        for d in ct.degrees_of(task):
            if ct.empty_step(task, d)["skipped"] is None:
                out[(task, d)] = [(task, low) for _, low in lower_degrees(d)]
    return out


def widths(task) -> dict[int, int]:
    """The number of nodes of ``task``'s graph of each total degree."""
    return dict(sorted(Counter(sum(d) for _, d in graph([task])).items()))


def compute(key: Key, lower: dict) -> tuple[dict, dict]:
    """One node: the step's output (:meth:`~numeric.ideals.catalogue.PieceWalk.step`, with ``"node"``: its seconds, those of the step alone
    as one walk would time it (None at total degree 1), the peak resident MB of this process while the step ran,
    and the bytes of its inputs' and of its state's arrays) and the state its successors receive."""
    task, d = key
    with ct.PeakMemory() as pm:
        walk = ct.PieceWalk(task)
        walk.t0 = None
        for (_, low), state in sorted(lower.items(), key=lambda kv: kv[0][1]):
            walk.load(low, state)
        out = walk.step(d, meter=pm)
        state = walk.export(d)
    out["node"] = {"multidegree": list(d), "monomials": ct.monomial_count(task, d),
                   "seconds": round(pm.seconds, 3),
                   "step_seconds": None if out["timing"] is None else out["timing"]["seconds"],
                   "peak_mb": round(pm.peak),
                   "inputs_bytes": sum(state_bytes(s) for s in lower.values()), "state_bytes": state_bytes(state)}
    return out, state


def state_bytes(state: dict) -> int:
    """The bytes of a node's arrays (a Flat's rows and columns, a basis, nothing for the ``IDEAL`` marker)."""
    def size(v) -> int:
        if isinstance(v, np.ndarray):
            return v.nbytes
        if hasattr(v, "rows"):
            return v.rows.nbytes + v.cols.nbytes
        return 0
    return size(state["ann"]) + sum(size(v) for v in state["ladders"].values())


def result(task, outputs: dict) -> dict:
    """A task's result from its nodes' outputs (``{multidegree: output}``), as :func:`~numeric.ideals.catalogue.run_task` gives
    it; ``"timing"`` sums the nodes' seconds and takes the largest peak, ``"piece_timings"`` is every node's."""
    steps = [outputs.get(d) or ct.empty_step(task, d) for d in ct.degrees_of(task)]
    out = ct.assemble(task, steps)
    nodes = [s["node"] for s in steps if "node" in s]
    out["piece_timings"] = nodes
    out["timing"] = {"seconds": round(sum(n["seconds"] for n in nodes), 1),
                     "peak_mb": max((n["peak_mb"] for n in nodes), default=0), "granularity": "piece"}
    return out


def critical_path(deps: dict[Key, list[Key]], seconds: dict[Key, float]) -> float:
    """The longest chain of node seconds through the graph: no number of workers runs it faster."""
    finish = {}
    for k, ds in deps.items():
        finish[k] = seconds[k] + max((finish[d] for d in ds), default=0.0)
    return max(finish.values(), default=0.0)


def list_schedule(deps: dict[Key, list[Key]], seconds: dict[Key, float], workers: int) -> float:
    """The wall time of the graph on ``workers`` workers that each take the first ready node in the graph's
    order when they become free (greedy list scheduling, no transfer costs): within a factor ``2 - 1/workers``
    of the best schedule (Graham, "Bounds on multiprocessing timing anomalies", 1969)."""
    import heapq
    order = {k: i for i, k in enumerate(deps)}
    users = {k: [] for k in deps}
    for k, ds in deps.items():
        for d in ds:
            users[d].append(k)
    left = {k: len(ds) for k, ds in deps.items()}
    ready = [order[k] for k, n in left.items() if n == 0]
    heapq.heapify(ready)
    keys = list(deps)
    running, now, free = [], 0.0, workers
    while ready or running:
        while ready and free:
            k = keys[heapq.heappop(ready)]
            heapq.heappush(running, (now + seconds[k], order[k]))
            free -= 1
        now, i = heapq.heappop(running)
        free += 1
        for u in users[keys[i]]:
            left[u] -= 1
            if left[u] == 0:
                heapq.heappush(ready, order[u])
    return now
