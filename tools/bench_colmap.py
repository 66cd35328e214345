"""docs/realdata/colmap-speed.{md,json}: ``mvrank check MODEL`` as a new process on COLMAP binary models of 10 to 500
per-image OPENCV cameras and 10^3 to 10^6 tracks (numeric/measured/synthetic_colmap.py, tracks seen by neighbouring
views, about 7 views each): wall time, tracks per second of the check itself, and the process's peak memory.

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
CHILD = """
import json, resource, sys, time
t0 = time.perf_counter()
from mvrank.cli import main
import io, contextlib
buf = io.StringIO()
with contextlib.redirect_stdout(buf):
    rc = main(["check", sys.argv[1], "--json"])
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
            p = subprocess.run([sys.executable, "-c", CHILD, str(d)], capture_output=True, text=True, cwd=ROOT)
            if p.returncode:
                raise SystemExit(p.stderr)
            r = json.loads(p.stdout.strip().splitlines()[-1])
            row = {"views": m, "tracks": r["tested"], "observations": int((ds.point_tracks >= 0).sum()),
                   "model_bytes": size, "write_seconds": written, "process_seconds": r["wall"],
                   "read_and_check_seconds": r["check_seconds"], "read_seconds": r["read_seconds"],
                   "max_rss_mb": r["max_rss_mb"]}
            rows.append(row)
            print(f"{m} views, {row['tracks']} tracks: {r['wall']:.1f} s, {r['max_rss_mb']:.0f} MB", file=sys.stderr)
            del ds
    return {"command": COMMAND, "goal": GOAL, "rows": rows, "seconds": time.perf_counter() - t_all}


def to_markdown(doc: dict) -> str:
    out = ["# mvrank check on COLMAP models: time and memory", "",
           f"`{doc['command']}`: `mvrank check MODEL --json` in a new process on COLMAP binary models written by "
           "pycolmap (per-image OPENCV cameras, each point seen by about 7 neighbouring views, 2 % planted "
           "mismatches). *process*: the whole process, imports and the JSON output included; *read*: the model "
           "through pycolmap with the undistortion Jacobians; *check*: every track decided, suspects included "
           "(the command's `seconds` less `read_seconds`), and tracks/s from it; peak memory the process's maximum "
           "resident set. The track table is dense (4 bytes per track and view), the rest proportional to the "
           "observations.", "",
           f"Goals: the check at >= {doc['goal']['tracks_per_second']} tracks/s; 10^5 tracks in "
           f"<= {doc['goal']['new_process_seconds_at_1e5']:g} s as a new process.", "",
           "| images | tracks | observations | model MB | process s | read s | check s | check tracks/s | peak memory MB |",
           "|---|---|---|---|---|---|---|---|---|"]
    for r in doc["rows"]:
        check = r["read_and_check_seconds"] - r["read_seconds"]
        out.append(f"| {r['views']} | {r['tracks']} | {r['observations']} | {r['model_bytes'] / 1e6:.1f} | "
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
