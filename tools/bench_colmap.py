"""docs/realdata/colmap-speed.{md,json}: ``mvrank check MODEL`` (``--test observation``, the default, and
``--test track``) as a new process on COLMAP binary models of 10 to 500 per-image OPENCV cameras and 10^3 to 10^6
tracks (numeric/measured/synthetic_colmap.py, tracks seen by neighbouring views, about 7 views each): wall time, tracks per second of the check itself, and the process's peak memory.

    python tools/bench_colmap.py            # rewrites docs/realdata/colmap-speed.{md,json} (about 10 minutes)
"""
from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mvrank.output import write_table  # noqa: E402
from numeric.measured import synthetic_colmap as sc  # noqa: E402
from numeric.measured.colmap_model import write_colmap  # noqa: E402

OUT = ROOT / "docs" / "realdata"
COMMAND = "python tools/bench_colmap.py"
GRID = [(10, 1_000), (10, 10_000), (50, 10_000), (177, 4_200), (177, 10_000), (177, 100_000), (500, 100_000),
        (20, 1_000_000)]
GOAL = {"tracks_per_second": 20_000, "new_process_seconds_at_1e5": 10.0}
TESTS = ("track", "observation")
OBSERVATION_MAX_TRACKS = 100_000     # the test of one observation's JSON carries every observation: not at 10^6
REPEATS = 3                          # runs per row up to 10^5 tracks, the fastest reported (the machine's noise)
CHILD = """
import json, resource, sys, time
t0 = time.perf_counter()
from mvrank.cli import main
import io, contextlib
buf = io.StringIO()
with contextlib.redirect_stdout(buf):
    rc = main(["check", sys.argv[1], "--json", "--test", sys.argv[2]])
doc = json.loads(buf.getvalue())
print(json.dumps({"rc": rc, "wall": time.perf_counter() - t0, "check_seconds": doc["summary"]["seconds"],
                  "read_seconds": doc["summary"]["read_seconds"],
                  "tested": doc["summary"]["points"]["tested"],
                  "max_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def compute() -> dict:
    rows, t_all = [], time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        for m, n in GRID:
            ds, _ = sc.scene("OPENCV", m=m, n=n, sigma_px=0.5, mismatches=n // 50, seed=51, per_image=True,
                             arc_deg=120, window=7)
            d = Path(tmp) / f"m{m}-n{n}"
            t = time.perf_counter()
            write_colmap(ds, d, binary=True)
            written = time.perf_counter() - t
            size = sum(f.stat().st_size for f in d.iterdir())
            for test in TESTS:
                if test == "observation" and n > OBSERVATION_MAX_TRACKS:
                    continue
                runs = []
                for _ in range(REPEATS if n <= OBSERVATION_MAX_TRACKS else 1):
                    p = subprocess.run([sys.executable, "-c", CHILD, str(d), test], capture_output=True, text=True,
                                       cwd=ROOT)
                    if p.returncode:
                        raise SystemExit(p.stderr)
                    runs.append(json.loads(p.stdout.strip().splitlines()[-1]))
                r = min(runs, key=lambda x: x["check_seconds"] - x["read_seconds"])     # the fastest run
                row = {"views": m, "tracks": r["tested"], "observations": int((ds.point_tracks >= 0).sum()),
                       "test": test, "model_bytes": size, "write_seconds": written, "process_seconds": r["wall"],
                       "read_and_check_seconds": r["check_seconds"], "read_seconds": r["read_seconds"],
                       "max_rss_mb": r["max_rss_mb"], "runs": len(runs),
                       "check_seconds_of_each_run": [x["check_seconds"] - x["read_seconds"] for x in runs]}
                rows.append(row)
                print(f"{m} views, {row['tracks']} tracks, {test}: {r['wall']:.1f} s, {r['max_rss_mb']:.0f} MB",
                      file=sys.stderr)
            del ds
    return {"command": COMMAND, "goal": GOAL, "rows": rows, "seconds": time.perf_counter() - t_all}


def _spread(doc: dict) -> float:
    """The largest ratio, over the rows, of a row's slowest check to its fastest, less one."""
    runs = [r["check_seconds_of_each_run"] for r in doc["rows"] if len(r.get("check_seconds_of_each_run", [])) > 1]
    return max((max(x) / min(x) - 1 for x in runs), default=0.0)


def to_markdown(doc: dict) -> str:
    out = ["# mvrank check on COLMAP models: time and memory", "",
           f"`{doc['command']}`: `mvrank check MODEL --json` in a new process on COLMAP binary models written by "
           "pycolmap (per-image OPENCV cameras, each point seen by about 7 neighbouring views, 2 % planted "
           "mismatches), with `--test observation` (the default; up to 10^5 tracks) and `--test track`. "
           "*process*: the whole process, imports and the JSON output included; *read*: the model "
           "through pycolmap with the undistortion Jacobians; *check*: every track decided, suspects included "
           "(the command's `seconds` less `read_seconds`), and tracks/s from it; peak memory the process's maximum "
           "resident set. Up to 10^5 tracks the fastest of "
           f"{max(r.get('runs', 1) for r in doc['rows'])} runs (the check's seconds of each in the JSON; the "
           f"slowest run of a row took up to {_spread(doc):.0%} longer than its fastest). The track table is dense (4 bytes per "
           "track and view), the rest proportional to the observations.", "",
           f"Goals: the check at >= {doc['goal']['tracks_per_second']} tracks/s; 10^5 tracks in "
           f"<= {doc['goal']['new_process_seconds_at_1e5']:g} s as a new process.", "",
           "| images | tracks | observations | test | model MB | process s | read s | check s | check tracks/s | "
           "peak memory MB |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for r in doc["rows"]:
        check = r["read_and_check_seconds"] - r["read_seconds"]
        out.append(f"| {r['views']} | {r['tracks']} | {r['observations']} | {r.get('test', 'track')} | "
                   f"{r['model_bytes'] / 1e6:.1f} | "
                   f"{r['process_seconds']:.1f} | {r['read_seconds']:.2f} | {check:.2f} | "
                   f"{r['tracks'] / check:.0f} | {r['max_rss_mb']:.0f} |")
    return "\n".join(out) + "\n"


def main() -> int:
    doc = compute()
    write_table(OUT, "colmap-speed", doc, to_markdown(doc))
    print(f"wrote {OUT / 'colmap-speed.md'} in {doc['seconds']:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
