"""Where a command's tasks run: worker processes on this machine (the default), or a Dask cluster (``--scheduler``).

:func:`run_tasks` maps a function over independent tasks and yields ``(task, result)`` as each finishes, whichever
engine runs them; the commands assemble their outputs from the results in a fixed order, so the files do not depend
on which worker finished first, nor on the engine (tests/test_cluster.py compares them byte for byte).

- ``scheduler=None``: a ``fork`` pool of ``jobs`` processes (one task per process at a time, SIGINT ignored in the
  workers; Ctrl-C terminates them).
- ``scheduler="local"``: a Dask ``LocalCluster`` of ``jobs`` worker processes with one thread each, started for the
  run and closed after it. SIGINT is blocked while its processes start, so a Ctrl-C sent to the terminal's process
  group reaches only ``mvrank``, whose handler terminates them (:mod:`mvrank.entry`).
- ``scheduler="tcp://HOST:PORT"``: the Dask scheduler at that address, its workers started by the usual
  ``dask scheduler`` / ``dask worker`` commands on any machines that have mvrank installed (``--jobs`` is then the
  number of chunks a command cuts its work into, as for the pool). A worker that is lost costs only the tasks it
  held: the scheduler runs them again elsewhere (Dask's own resilience; tested by killing a worker). Each task pins
  BLAS to one thread in its worker, as ``mvrank`` does in its own processes.

:func:`run_graph` runs a task graph the same way: each node after the nodes it depends on, their results passed
to it; a node's result is kept only until every node that needs it has run (on Dask, the scheduler recomputes a
result lost with its worker from the nodes it came from).

Results come back through Dask's serialisation (pickle), which preserves every float bit, so a cluster's result is
the pool's result when the workers run the same code on the same kind of CPU and BLAS.
"""
from __future__ import annotations

import contextlib
import itertools
import re
import signal

from .common import UsageError

SCHEDULER_TIMEOUT = 20     # seconds to reach a scheduler or to start a local cluster before giving up
# A local cluster's workers: one BLAS thread, and glibc's default malloc trimming. Dask's nanny sets
# MALLOC_TRIM_THRESHOLD_=65536 in its workers, which returns freed memory to the system eagerly (and fixes the mmap
# threshold); a Section 7 task, numpy arrays allocated and freed in a loop, is slower with it than in a plain
# process and as fast without it (docs/cluster/speedup.md, python tools/bench_cluster.py), so it is unset.
WORKER_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
WORKER_CONFIG = {"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}


class EngineError(UsageError):
    """A cluster that cannot be used: one line for the user, exit status 2."""


def scheduler_spec(text: str) -> str:
    """``--scheduler``: ``local``, or a scheduler's address (``tcp://HOST:PORT``, ``tls://...``, ``HOST:PORT``)."""
    import argparse
    if text == "local" or re.fullmatch(r"(?:(?:tcp|tls|ucx|inproc|ws|wss)://)?[\w.\-\[\]:]+:\d{1,5}", text):
        return text
    raise argparse.ArgumentTypeError(f"expected 'local' or a Dask scheduler's address such as tcp://HOST:8786 "
                                     f"(got {text!r})")


def add_scheduler_option(parser, what: str) -> None:
    parser.add_argument("--scheduler", type=scheduler_spec, metavar="local|ADDRESS",
                        help=f"run the {what} on Dask: 'local' starts a local cluster of --jobs worker processes, an "
                             "address (tcp://HOST:8786) uses that scheduler's workers; the files are the same as "
                             "without it (needs the [cluster] extra; default: this machine's worker processes)")


def describe(jobs: int, scheduler: str | None) -> str:
    """Where the tasks will run, for the command's first progress line."""
    if scheduler is None:
        return f"{jobs} worker process(es)"
    if scheduler == "local":
        return f"a local Dask cluster of {jobs} worker process(es)"
    return f"the Dask scheduler at {scheduler}"


def run_tasks(func, items, jobs: int, scheduler: str | None = None):
    """``(item, func(item))`` for every item, as each finishes, on the engine ``scheduler`` names."""
    if scheduler is None:
        yield from _pool(func, items, jobs)
    else:
        yield from _dask(func, list(items), jobs, scheduler)


def run_graph(func, deps: dict, jobs: int, scheduler: str | None = None):
    """``(key, output)`` for every node of the graph ``deps`` (``{key: [keys it depends on]}``, every node listed
    after those), as each finishes; ``func(key, {dep: state})`` returns ``(output, state)``, the state going to the
    nodes that depend on it. Ready nodes start in the order of ``deps``."""
    unknown = [d for ds in deps.values() for d in ds if d not in deps]
    if unknown:
        raise ValueError(f"run_graph: a node depends on {unknown[0]!r}, which is not in the graph")
    if scheduler is None:
        yield from _pool_graph(func, deps, jobs)
    else:
        yield from _dask_graph(func, deps, jobs, scheduler)


def _pool_graph(func, deps: dict, jobs: int):
    """The graph on a fork pool of ``jobs`` processes (in this process for one), at most ``jobs`` nodes at a time,
    the states held here until their last user has started."""
    dependents = {k: [] for k in deps}
    for k, ds in deps.items():
        for d in dict.fromkeys(ds):
            dependents[d].append(k)
    users = {k: len(us) for k, us in dependents.items()}   # nodes still to start that need k's state
    waiting = {k: len(set(ds)) for k, ds in deps.items()}
    order = {k: i for i, k in enumerate(deps)}
    ready = sorted((k for k, n in waiting.items() if n == 0), key=order.get)
    states: dict = {}

    def inputs(k):
        lower = {d: states[d] for d in deps[k]}
        for d in set(deps[k]):
            users[d] -= 1
            if users[d] == 0:
                del states[d]
        return lower

    def finished(k, state):
        if users[k]:
            states[k] = state
        for u in dependents[k]:
            waiting[u] -= 1
            if waiting[u] == 0:
                ready.append(u)
        ready.sort(key=order.get)

    if jobs == 1:
        while ready:
            k = ready.pop(0)
            out, state = func(k, inputs(k))
            finished(k, state)
            yield k, out
        return
    import queue
    done: queue.Queue = queue.Queue()
    with _fork_pool(jobs) as pool:
        running = 0
        for _ in range(len(deps)):
            while ready and running < jobs:
                k = ready.pop(0)
                pool.apply_async(_GraphNode(func), (k, inputs(k)), callback=done.put,
                                 error_callback=lambda e: done.put(_Failed(e)))
                running += 1
            got = done.get()
            if isinstance(got, _Failed):
                raise got.error
            k, out, state = got
            running -= 1
            finished(k, state)
            yield k, out


class _GraphNode:
    def __init__(self, func):
        self.func = func

    def __call__(self, key, lower):
        return (key, *self.func(key, lower))


class _Failed:
    def __init__(self, error):
        self.error = error


def _ignore_sigint() -> None:
    """A worker's start: SIGINT ignored (the main process decides), then unblocked (it was blocked across fork)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def _pool(func, items, jobs: int):
    """``func`` over ``items`` in ``jobs`` worker processes, results as they finish; Ctrl-C terminates the workers
    (never a bare join: a worker that will get no more tasks must not be waited for)."""
    if jobs == 1:
        for it in items:
            yield it, func(it)
        return
    with _fork_pool(jobs) as pool:
        yield from pool.imap_unordered(_Indexed(func), items)


@contextlib.contextmanager
def _fork_pool(jobs: int):
    """A ``fork`` pool of ``jobs`` processes that ignore SIGINT; terminated if the block is left by an exception
    (Ctrl-C, or a consumer that stops early), else closed and joined."""
    import multiprocessing as mp
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})   # a Ctrl-C to the group waits until the
    try:                                                                # workers ignore it
        pool = mp.get_context("fork").Pool(jobs, initializer=_ignore_sigint)
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)
    try:
        yield pool
    except BaseException:
        pool.terminate()
        raise
    pool.close()
    pool.join()


class _Indexed:
    def __init__(self, func):
        self.func = func

    def __call__(self, item):
        return item, self.func(item)


def _one_blas_thread(func, item):
    """``func(item)`` in a Dask worker with BLAS pinned to one thread, as in mvrank's own processes."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:              # numpy's BLAS then runs as the worker's environment says
        return func(item)
    with threadpool_limits(1):
        return func(item)


def _client(scheduler: str, jobs: int):
    """A Dask client of the scheduler at ``scheduler``, or of a local cluster of ``jobs`` processes; ``(client,
    cluster or None)``."""
    try:
        import logging

        from distributed import Client, LocalCluster
    except ImportError:
        raise EngineError("--scheduler needs dask.distributed: pip install -e '.[cluster]'") from None
    if scheduler == "local":
        old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})   # the workers inherit the blocked mask
        try:
            _quiet_resource_tracker()
            import dask
            try:
                with dask.config.set(WORKER_CONFIG):
                    cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                                           dashboard_address=None, silence_logs=logging.ERROR,
                                           timeout=SCHEDULER_TIMEOUT, env=WORKER_ENV)
            except (OSError, RuntimeError, TimeoutError) as e:     # e.g. "Nanny failed to start"
                raise EngineError(f"--scheduler local: the local Dask cluster did not start ({type(e).__name__}: "
                                  f"{str(e).splitlines()[0] if str(e) else 'no reason given'})") from None
            return Client(cluster, timeout=SCHEDULER_TIMEOUT), cluster
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)
    try:
        return Client(scheduler, timeout=SCHEDULER_TIMEOUT), None
    except (OSError, TimeoutError, ValueError) as e:
        raise EngineError(f"--scheduler {scheduler}: cannot reach a Dask scheduler there "
                          f"({type(e).__name__}: {str(e).splitlines()[0] if str(e) else 'no reply'})") from None


def _quiet_resource_tracker() -> None:
    """Start multiprocessing's resource tracker (the process that frees a spawned worker's semaphores) with its
    standard error on /dev/null: after Ctrl-C ends mvrank at once, it still frees them, but its warning about
    having had to would follow the one line ``mvrank: interrupted``."""
    import os
    from multiprocessing import resource_tracker
    saved = os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        resource_tracker.ensure_running()
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)


_RUNS = itertools.count()


def _graph_node(func, key, dep_keys, *results):
    """A graph node in a Dask worker: its predecessors' ``(output, state)`` (resolved by Dask from their futures)
    passed on as their states by key."""
    return _one_blas_thread(lambda item: func(*item), (key, {k: r[1] for k, r in zip(dep_keys, results)}))


def _dask_graph(func, deps: dict, jobs: int, scheduler: str):
    """The graph on Dask: a future per node's ``(output, state)`` and one per output; the client keeps only the
    outputs', so a state is released once the nodes that need it have run."""
    import operator

    from distributed import as_completed
    client, cluster = _client(scheduler, jobs)
    run = f"mvrank-graph-{next(_RUNS)}-{id(deps):x}"
    try:
        nodes, outputs = {}, {}
        for i, (k, ds) in enumerate(deps.items()):
            ds = list(dict.fromkeys(ds))
            nodes[k] = client.submit(_graph_node, func, k, ds, *[nodes[d] for d in ds], key=f"{run}-node-{i}",
                                     pure=False, priority=-i)
            outputs[client.submit(operator.itemgetter(0), nodes[k], key=f"{run}-out-{i}", pure=False,
                                  priority=-i)] = k
        nodes.clear()
        for fut in as_completed(outputs):
            yield outputs[fut], fut.result()
            fut.release()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _dask(func, items: list, jobs: int, scheduler: str):
    from distributed import as_completed
    client, cluster = _client(scheduler, jobs)
    run = f"mvrank-{next(_RUNS)}-{id(items):x}"
    try:
        futures = {client.submit(_one_blas_thread, func, it, key=f"{run}-{k}", pure=False): it
                   for k, it in enumerate(items)}
        for fut in as_completed(futures):
            yield futures[fut], fut.result()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
