"""The catalogue's pieces as a task graph (:mod:`numeric.ideals.piece_graph`, :func:`mvrank.engine.run_graph`): the
same rows, skipped pieces and certificates as one walk per task; the graph's shape; its scheduling bounds; a node's
inputs are only its predecessors' states; errors and bad graphs."""
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mvrank.engine import run_graph
from numeric.ideals import catalogue as ct
from numeric.ideals import piece_graph as pg


def _by_graph(todo, jobs):
    outs = {t: {} for t in todo}
    for (task, d), out in run_graph(pg.compute, pg.graph(todo), jobs):
        outs[task][d] = out
    return {t: pg.result(t, outs[t]) for t in todo}, outs


@pytest.fixture(scope="module")
def three_views():
    """Points and lines at m = 3, D = 2, generic and collinear centres, with certificates and a cap of 100 monomials
    (which skips (2,2,1), its permutations and (2,2,2)): by one walk per task, and by the graph on a pool of two
    processes (the states pickled between them)."""
    todo, _ = ct.tasks(("points", "lines"), (3,), ("generic", "collinear"), max_degree=2, keep_certificates=True,
                       max_monomials=100)
    walks = {t: ct.rows_of_task(t) for t in todo}
    graph, outs = _by_graph(todo, 2)
    return todo, walks, graph, outs


@pytest.mark.parametrize("key", ["rows", "skipped", "certificates", "generators"])
def test_the_graph_gives_what_one_walk_gives(three_views, key):
    todo, walks, graph, _ = three_views
    for t in todo:
        assert json.dumps(graph[t][key], default=str) == json.dumps(walks[t][key], default=str), (t, key)
        assert walks[t][key]
    if key == "skipped":
        for t in todo:
            assert len(pg.graph([t])) + len(walks[t]["skipped"]) == 3 ** 3 - 1
            assert all(s["monomials"] > 100 for s in walks[t]["skipped"])


def test_a_node_receives_only_its_predecessors_states(three_views):
    """A node's inputs are the states of the pieces one degree below it, nothing else: the bytes of its inputs are
    the sum of theirs, and a node of total degree 1 has none."""
    todo, _, _, outs = three_views
    for t in todo:
        deps = pg.graph([t])
        for (_, d), lows in deps.items():
            node = outs[t][d]["node"]
            assert node["inputs_bytes"] == sum(outs[t][low]["node"]["state_bytes"] for _, low in lows), (t, d)
            assert (node["inputs_bytes"] == 0) == (sum(d) == 1)
            assert node["state_bytes"] > 0


@pytest.mark.parametrize("m,D", [(2, 2), (3, 2), (4, 1), (4, 2), (6, 2)])
def test_widths_are_the_coefficients_of_the_box_generating_function(m, D):
    """The nodes of total degree s number the coefficient of x^s in (1 + x + ... + x^D)^m (no cap reached: the
    points family at a cap of 6^m monomials)."""
    task = ct.Task("points", None, "generic", m, D, ct.DEFAULT_SEED, max_monomials=6 ** 6)
    coeffs = np.array([1])
    for _ in range(m):
        coeffs = np.convolve(coeffs, np.ones(D + 1, dtype=int))
    assert pg.widths(task) == {s: int(c) for s, c in enumerate(coeffs) if s >= 1}


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(0.0, 10.0), st.lists(st.integers(0, 30), max_size=4)), min_size=1, max_size=30),
       st.integers(1, 6))
def test_list_scheduling_lies_between_the_lower_bounds_and_grahams_bound(nodes, workers):
    """For any graph and worker count: max(critical path, work / W) <= greedy schedule <= work / W + critical path
    (Graham 1969); one worker takes the whole work; enough workers take exactly the critical path."""
    deps = {k: sorted({j for j in edges if j < k}) for k, (_, edges) in enumerate(nodes)}
    seconds = {k: s for k, (s, _) in enumerate(nodes)}
    work, cp = sum(seconds.values()), pg.critical_path(deps, seconds)
    span = pg.list_schedule(deps, seconds, workers)
    assert max(cp, work / workers) <= span + 1e-9
    assert span <= work / workers + cp + 1e-9
    assert pg.list_schedule(deps, seconds, 1) == pytest.approx(work)
    assert pg.list_schedule(deps, seconds, len(nodes)) == pytest.approx(cp)


def _sums(key, lower):
    """A node's output and state: its key plus its predecessors' states; node 3 fails."""
    if key == 3:
        raise ZeroDivisionError("node 3")
    state = key + sum(lower.values())
    return state, state


@pytest.mark.parametrize("jobs", [1, 2])
def test_run_graph_passes_states_and_raises_a_nodes_error(jobs):
    deps = {0: [], 1: [0], 2: [0, 1], 4: [1]}
    assert dict(run_graph(_sums, deps, jobs)) == {0: 0, 1: 1, 2: 3, 4: 5}
    with pytest.raises(ZeroDivisionError):
        list(run_graph(_sums, {**deps, 3: [2]}, jobs))
    with pytest.raises(ValueError, match="not in the graph"):
        list(run_graph(_sums, {0: [9]}, jobs))


def _families_at_two_views():
    from theory.families import FAMILIES, PER_FEATURE
    return [pytest.param(f, marks=pytest.mark.slow) if f in PER_FEATURE else f for f in FAMILIES]


@pytest.mark.parametrize("family", _families_at_two_views())
def test_group_sizes_are_the_instances_groups(family):
    """The graph counts monomials from :func:`theory.families.group_sizes`, without building an instance: the sizes
    are those of the built instance's groups (every pattern at m = 2; the per-feature family is slow to build)."""
    from theory.families import group_sizes
    for task in ct.tasks((family,), (2,), ("generic",))[0]:
        assert group_sizes(family, 2, task.pattern) == [len(g) for g in ct.instance_of(task)[0].groups]
