"""mvrank on Dask (``--scheduler``, :mod:`mvrank.engine`): the same files as this machine's worker pool, a lost
worker costing only its tasks, Ctrl-C ending the run and its cluster, and one line for a scheduler that cannot be
reached. Small sizes: each test starts a local cluster of two worker processes (a few seconds)."""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from .tools import tool

distributed = pytest.importorskip("distributed")

ROOT = Path(__file__).resolve().parents[1]
_files = tool("bench_cluster")._files     # a run's output files, timing.json (wall seconds) aside

IDEALS = ["ideals", "--family", "points,lines", "--views", "2,3", "--cameras", "generic,collinear", "--max-degree", "1"]
SIMULATE = ["simulate", "--trials", "6", "--levels", "0,2", "--methods", "eight-point,points,mixed"]

def _mvrank(*argv, **kw):
    return subprocess.run([sys.executable, "-m", "mvrank", *argv], cwd=ROOT, capture_output=True, text=True,
                          timeout=300, **kw)


@pytest.mark.slow                    # a cluster started per command: the quick run keeps test_a_lost_worker_costs_only_its_tasks
@pytest.mark.parametrize("argv", [IDEALS, SIMULATE], ids=["ideals", "simulate"])
def test_a_local_cluster_writes_the_same_files_as_the_worker_pool(argv, tmp_path):
    pool, dask = tmp_path / "pool", tmp_path / "dask"
    a = _mvrank(*argv, "--jobs", "2", "--out", str(pool))
    b = _mvrank(*argv, "--jobs", "2", "--out", str(dask), "--scheduler", "local")
    assert a.returncode == 0 and b.returncode == 0, (a.stderr[-2000:], b.stderr[-2000:])
    assert _files(pool) == _files(dask) and len(_files(pool)) >= 4
    if argv is SIMULATE:
        assert "on a local Dask cluster of 2 worker process(es)" in b.stderr
    else:                                   # the catalogue's pieces as a task graph on the cluster: the same files
        pieces = tmp_path / "pieces"
        c = _mvrank(*argv, "--jobs", "2", "--out", str(pieces), "--scheduler", "local", "--granularity", "piece")
        assert c.returncode == 0, c.stderr[-2000:]
        assert _files(pieces) == _files(pool)
        assert c.stderr.count("[pieces ") >= 10, c.stderr[-2000:]      # progress: every twentieth of the pieces


@pytest.mark.slow
def test_several_datasets_checked_on_a_local_cluster_as_on_the_pool():
    """``mvrank check A B C --json --scheduler local``: the pool's documents, wall times aside."""
    import json
    data = [str(ROOT / "data" / "vgg" / "corridor"), str(ROOT / "data" / "colmap" / "model-house-opencv"),
            str(ROOT / "data" / "vgg" / "merton-college-1")]
    a = _mvrank("check", *data, "--json", "--jobs", "2")
    b = _mvrank("check", *data, "--json", "--jobs", "2", "--scheduler", "local")
    assert a.returncode == 0 and b.returncode == 0, (a.stderr[-2000:], b.stderr[-2000:])
    assert "on a local Dask cluster of 2 worker process(es)" in b.stderr

    def timeless(out):
        docs = json.loads(out)["datasets"]
        for d in docs:
            del d["summary"]["seconds"], d["summary"]["read_seconds"]
        return docs
    assert timeless(a.stdout) == timeless(b.stdout) and len(timeless(a.stdout)) == 3


def test_an_unreachable_scheduler_is_one_line_and_status_2(tmp_path, monkeypatch):
    from mvrank import engine
    monkeypatch.setattr(engine, "SCHEDULER_TIMEOUT", 2)
    from mvrank.cli import main
    import io
    from contextlib import redirect_stderr
    err = io.StringIO()
    with redirect_stderr(err):
        code = main([*IDEALS, "--views", "2", "--out", str(tmp_path / "x"), "--scheduler", "tcp://127.0.0.1:9"])
    assert code == 2 and err.getvalue().count("\n") == 1, err.getvalue()
    assert "cannot reach a Dask scheduler" in err.getvalue() and not (tmp_path / "x" / "ideals.json").exists()


def test_a_bad_scheduler_option_is_refused_before_any_work(capsys):
    from mvrank.cli import main
    assert main([*IDEALS, "--scheduler", "not an address"]) == 2
    assert "expected 'local' or a Dask scheduler's address" in capsys.readouterr().err


LOST_WORKER = """
import json, os, signal, sys
from distributed import Client, LocalCluster
from mvrank.engine import run_tasks
from numeric.ideals import catalogue as ct
if __name__ == "__main__":
    todo, _ = ct.tasks(("points", "lines"), (3,), ("generic", "collinear"), 2, ct.DEFAULT_SEED)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \\
            Client(cluster) as client:
        pids = client.run(os.getpid)
        got, killed = {}, []
        for task, res in run_tasks(ct.rows_of_task, todo, 2, cluster.scheduler_address):
            got[repr(task)] = res["rows"]
            if not killed:                      # both workers hold tasks while there are more tasks than workers
                victim = max(pids)
                os.kill(pids[victim], signal.SIGKILL)
                killed.append(victim)
    print(json.dumps({"killed": killed, "rows": got}))
"""


def test_a_lost_worker_costs_only_its_tasks(tmp_path):
    """The catalogue's tasks on a cluster of two workers, one killed (SIGKILL) once the first result is back: the
    scheduler runs its tasks again on the other (or on its restarted self), and the rows are the pool's. In a new
    process, so that its Dask clients' event loops are its own."""
    import json

    from mvrank.engine import run_tasks
    from numeric.ideals import catalogue as ct
    script = tmp_path / "lost_worker.py"
    script.write_text(LOST_WORKER)
    res = subprocess.run([sys.executable, str(script)], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]
    doc = json.loads(res.stdout.strip().splitlines()[-1])
    todo, _ = ct.tasks(("points", "lines"), (3,), ("generic", "collinear"), 2, ct.DEFAULT_SEED)
    expected = {repr(t): json.loads(json.dumps(r["rows"])) for t, r in run_tasks(ct.rows_of_task, todo, 1)}
    assert doc["killed"] and doc["rows"] == expected


LOST_PIECES = """
import json, os, signal, sys
from distributed import LocalCluster
from mvrank.engine import run_graph
from numeric.ideals import catalogue as ct, piece_graph as pg

def counted(key, lower):
    with open(sys.argv[1], "a") as f:       # one short line per run of a node (appends are atomic)
        f.write(repr(key[1]) + "\\n")
    return pg.compute(key, lower)

if __name__ == "__main__":
    todo, _ = ct.tasks(("points", "lines"), (3,), ("generic", "collinear"), 2, ct.DEFAULT_SEED)
    deps = pg.graph(todo)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        pids = [w.process.pid for w in cluster.workers.values()]    # no second client in this process
        got, killed = {repr(t): {} for t in todo}, []
        for n, ((task, d), out) in enumerate(run_graph(counted, deps, 2, cluster.scheduler_address)):
            got[repr(task)][d] = out
            if n == len(deps) // 2:             # mid-run: both workers hold states the rest still needs
                os.kill(max(pids), signal.SIGKILL)
                killed.append(max(pids))
    rows = {repr(t): pg.result(t, got[repr(t)])["rows"] for t in todo}
    print(json.dumps({"killed": killed, "nodes": len(deps), "rows": rows}))
"""


@pytest.mark.slow
def test_a_lost_worker_costs_only_its_pieces(tmp_path):
    """The catalogue's pieces as a task graph on two workers, one killed (SIGKILL) when half the nodes are done:
    the run completes with the rows of one walk per task; the nodes run again are those the lost worker held (and
    what they came from), not the whole graph."""
    import json

    from numeric.ideals import catalogue as ct
    script, runs = tmp_path / "lost_pieces.py", tmp_path / "runs.txt"
    script.write_text(LOST_PIECES)
    res = subprocess.run([sys.executable, str(script), str(runs)], cwd=ROOT, capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]
    doc = json.loads(res.stdout.strip().splitlines()[-1])
    todo, _ = ct.tasks(("points", "lines"), (3,), ("generic", "collinear"), 2, ct.DEFAULT_SEED)
    expected = {repr(t): json.loads(json.dumps(ct.rows_of_task(t)["rows"])) for t in todo}
    assert doc["killed"] and doc["rows"] == expected
    ran = len(runs.read_text().splitlines())
    assert doc["nodes"] <= ran < 2 * doc["nodes"], (ran, doc["nodes"])


@pytest.mark.slow
def test_ctrl_c_ends_a_run_on_a_local_cluster_and_its_workers(tmp_path):
    """SIGINT to the process group during a catalogue run on a local cluster: status 130 within 3 s, one line, and
    no process of the cluster left behind (the workers are mvrank's children)."""
    p = subprocess.Popen([sys.executable, "-m", "mvrank", *IDEALS[:-2], "--max-degree", "2", "--views", "3,4",
                          "--out", str(tmp_path / "o"), "--scheduler", "local", "--jobs", "2"], cwd=ROOT,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        time.sleep(8)                                   # the cluster is up and working
        children = _children(p.pid)
        assert children, "no worker processes"
        sent = time.monotonic()
        os.killpg(p.pid, signal.SIGINT)
        code = p.wait(timeout=10)
        took = time.monotonic() - sent
        err = p.stderr.read()
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    assert code == 130 and took < 3, (code, took, err[-1000:])
    assert err.rstrip().splitlines()[-1] == "mvrank: interrupted" and "Traceback" not in err, err[-2000:]
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline and any(_alive(c) for c in children):
        time.sleep(0.1)
    assert not any(_alive(c) for c in children), children


def _children(pid: int) -> list[int]:
    out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(pid)], capture_output=True, text=True).stdout
    return [int(x) for x in out.split()]


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split()[2] != "Z"
    except FileNotFoundError:
        return False
