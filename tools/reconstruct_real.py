"""The committed table docs/reconstruct/real.{md,json}: ``mvrank reconstruct`` on real COLMAP models (the shared
folder's, read in place and never copied, and the shipped one) against each model's own poses.

Each model is one process: ``mvrank reconstruct MODEL --method incremental,...`` as a user runs it (the methods
below, with Algorithm 1 on models of at most ``A1_DEFAULT_MAX_VIEWS`` views), its CPU seconds, wall seconds and
peak resident memory measured by the parent. A model's poses are COLMAP's bundle adjustment of its own observations,
so a reconstruction from the observations should come back to them: the rows give the views posed, the rotation and
translation-direction errors against them, the robust noise of the observations under the result's poses against
under the model's (the check's estimate), and the gap between mvrank's and pycolmap's bundle adjustment from the
same start.

    python tools/reconstruct_real.py          # rewrites docs/reconstruct/real.{md,json} (about 4 minutes)
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mvrank.output import write_table  # noqa: E402
from numeric.motion.reconstruct import A1_DEFAULT_MAX_VIEWS, SAME_OPTIMUM_DEG  # noqa: E402

OUT = ROOT / "docs" / "reconstruct"
COMMAND = "python tools/reconstruct_real.py"
SHARED = ROOT.parent / "shared" / "data" / "colmap-real"
SHIPPED = ROOT / "data" / "colmap" / "model-house-opencv"
GOAL = {"median_rotation_deg": 0.05, "sigma_ratio": 0.02, "seconds_137": 300.0}
BUNDLE = ("bundle-adjustment", "pycolmap-bundle-adjustment")

CHILD = """
import json, resource, sys, time
import numpy as np
from numeric.measured.readers import read_dataset
from numeric.motion import reconstruct as rc
t0 = time.perf_counter()
ds = read_dataset(sys.argv[1])
methods = ("incremental",) + (("points",) if ds.m <= rc.A1_DEFAULT_MAX_VIEWS else ()) + tuple(sys.argv[2:])
doc = rc.reconstruct(ds, methods, 0, lambda msg: print(msg, file=sys.stderr, flush=True))
u = resource.getrusage(resource.RUSAGE_SELF)
doc["process"] = {"wall_seconds": time.perf_counter() - t0, "cpu_seconds": u.ru_utime + u.ru_stime,
                  "max_rss_mb": u.ru_maxrss / 1024}
und = ds.undistorted() if ds.rays is not None else ds
opt = rc.model_optimum(und, rc.pose_sigma(und))
e = rc.rotation_error_deg(opt["R"][1:], rc.true_motion(und, 0)[0][1:])
doc["model_optimum"] = {"R": opt["R"].tolist(), "converged": bool(opt["converged"]), "iterations": opt["iterations"],
                        "moves": {"median_rotation_deg": float(np.median(e)), "max_rotation_deg": float(e.max())}}
print(json.dumps(doc, default=float))
"""


def models() -> list[tuple[str, Path]]:
    found = sorted(p for p in SHARED.iterdir() if (p / "images.bin").exists()) if SHARED.is_dir() else []
    return [(p.name, p) for p in found] + [("model-house-opencv (shipped)", SHIPPED)]


def run_one(path: Path) -> dict:
    """One model in its own process; its record with the process's wall and CPU seconds and peak memory (from
    the start of the process: reading the model, every method)."""
    p = subprocess.run([sys.executable, "-c", CHILD, str(path), *BUNDLE], cwd=ROOT, capture_output=True, text=True,
                       env={**os.environ, "PYTHONHASHSEED": "0"})
    if p.returncode:
        raise SystemExit(f"{path}: exit {p.returncode}\n{p.stderr[-2000:]}")
    return json.loads(p.stdout.splitlines()[-1])


NEAR = 1e-3        # a distance below NEAR x the spread of the camera centres is "at" a centre


def model_geometry(path: Path) -> dict:
    """What the model's own geometry is: the RMS spread of its camera centres, how many views have a centre within
    ``NEAR`` spread of another view's (one centre, a rotation about it), and how many views see points whose median
    distance from the view's centre is below ``NEAR`` spread (points placed at the camera: no depth to recover)."""
    import numpy as np
    from numeric.measured.readers import read_dataset
    ds = read_dataset(path)
    C = np.array([c.centre for c in ds.cameras])
    spread = float(np.sqrt(np.mean(np.sum((C - C.mean(0)) ** 2, 1))))
    D = np.linalg.norm(C[:, None] - C[None], axis=2)
    np.fill_diagonal(D, np.inf)
    shared = int(np.sum(D.min(1) < NEAR * spread))
    near = 0
    for v in range(ds.m):
        js = np.flatnonzero(ds.point_tracks[:, v] >= 0)
        if len(js) and np.median(np.linalg.norm(ds.points3d[js] - C[v], axis=1)) < NEAR * spread:
            near += 1
    return {"centre_spread": spread, "views_sharing_a_centre": shared, "views_seeing_points_at_the_camera": near}


def _gap(R_a, R_b) -> dict:
    import numpy as np
    from numeric.motion.errors import rotation_error_deg
    a, b = np.asarray(R_a, float), np.asarray(R_b, float)
    e = rotation_error_deg(a[1:], b[1:])
    return {"median_rotation_deg": float(np.median(e)), "max_rotation_deg": float(e.max())}


def row(label: str, doc: dict, geometry: dict) -> dict:
    """A model's record: per method its errors against the model's poses and, for the bundle adjustments, its gap to
    the model's own optimum (pycolmap's bundle adjustment started at the model's poses, ``model_optimum``)."""
    import numpy as np
    opt = doc["model_optimum"]
    out = {"model": label, "views": doc["views"], "point_tracks": doc["point_tracks"], "process": doc["process"],
           "geometry": geometry, "methods": [],
           "model_optimum": {k: opt[k] for k in ("converged", "iterations", "moves")}}
    Rm = np.array(opt["R"])
    for m in doc["methods"]:
        r = {"method": m["method"]}
        if "errors" not in m:
            r["failed" if "failed" in m else "skipped"] = m.get("failed", m.get("skipped"))
        else:
            e = m["errors"]
            r.update(posed=len(m["views"]), median_rotation_deg=e["median_rotation_deg"],
                     max_rotation_deg=e["max_rotation_deg"], median_translation_deg=e["median_translation_deg"],
                     converged=m["converged"], iterations=m["iterations"], seconds=m["seconds"])
            for k in ("residual_sigma_px", "against_pycolmap", "note", "without_estimate"):
                if k in m:
                    r[k] = m[k]
            if len(m["views"]) == doc["views"]:
                r["against_model_optimum"] = _gap(np.array([v["R"] for v in m["views"]]), Rm)
        out["methods"].append(r)
    return out


def goals(rows: list[dict]) -> list[dict]:
    out = []
    for r in rows:
        ba = next(m for m in r["methods"] if m["method"] == "bundle-adjustment")
        if "posed" not in ba:
            out.append({"model": r["model"], "goal": "bundle adjustment ran", "met": False, "value": ba.get("failed")})
            continue
        s = ba["residual_sigma_px"]
        ratio = s["result"] / s["dataset"] - 1 if s["result"] is not None else None
        out += [{"model": r["model"], "goal": "every view posed", "met": ba["posed"] == r["views"],
                 "value": f"{ba['posed']} of {r['views']}"},
                {"model": r["model"], "goal": f"median rotation <= {GOAL['median_rotation_deg']} deg",
                 "met": ba["median_rotation_deg"] <= GOAL["median_rotation_deg"],
                 "value": f"{ba['median_rotation_deg']:.3f}"},
                {"model": r["model"], "goal": f"residual sigma within {100 * GOAL['sigma_ratio']:.0f} % of the model's",
                 "met": ratio is not None and abs(ratio) <= GOAL["sigma_ratio"],
                 "value": "-" if ratio is None else f"{100 * ratio:+.2f} %"},
                {"model": r["model"], "goal": f"the same optimum as pycolmap's (<= {SAME_OPTIMUM_DEG} deg)",
                 "met": bool(ba.get("against_pycolmap", {}).get("within_goal")),
                 "value": f"{ba['against_pycolmap']['max_rotation_deg']:.2g}" if "against_pycolmap" in ba else "-"}]
        if r["views"] >= 137:
            out.append({"model": r["model"], "goal": f"<= {GOAL['seconds_137']:.0f} s (137 images)",
                        "met": r["process"]["wall_seconds"] <= GOAL["seconds_137"],
                        "value": f"{r['process']['wall_seconds']:.0f} s"})
    return out


def markdown(doc: dict) -> str:
    lines = ["# Motion from real COLMAP models", "",
             f"`{COMMAND}`: `mvrank reconstruct MODEL` on each real model of the shared folder (read in place; "
             "provenance in its README) and the shipped one, one process per model, against the model's own poses "
             "(COLMAP's bundle adjustment of its observations). Errors in degrees; *sigma*: the robust noise of the "
             "observations (px) under the result's poses / under the model's; *gap*: the largest rotation difference "
             "between mvrank's and pycolmap's bundle adjustment from the same start. Algorithm 1 (points) runs on "
             f"models of at most {A1_DEFAULT_MAX_VIEWS} views.", "",
             "| model (views) | method | posed | rot median | rot max | T dir median | sigma | converged | iterations "
             "| gap | s |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    failures = []
    for r in doc["rows"]:
        for m in r["methods"]:
            label = f"{r['model']} ({r['views']})"
            if "posed" not in m:
                why = m.get("failed") or m.get("skipped")
                failures.append(f"- {r['model']}, {m['method']}: {why}")
                lines.append(f"| {label} | {m['method']} | {'failed' if 'failed' in m else 'skipped'} (below) "
                             "| | | | | | | | |")
                continue
            s = m.get("residual_sigma_px")
            sig = f"{s['result']:.3f} / {s['dataset']:.3f}" if s and s["result"] is not None else "-"
            gap = f"{m['against_pycolmap']['max_rotation_deg']:.1e}" if "against_pycolmap" in m else "-"
            conv = "-" if m["converged"] is None else "yes" if m["converged"] else "no"
            lines.append(f"| {label} | {m['method']} | {m['posed']} | "
                         f"{m['median_rotation_deg']:.3f} | {m['max_rotation_deg']:.3f} | "
                         f"{m['median_translation_deg']:.3f} | {sig} | {conv} | {m['iterations']} | {gap} | "
                         f"{m['seconds']:.1f} |")
    if failures:
        lines += ["", "The methods that failed, with their reasons:", ""] + failures
    lines += ["", "Whole processes (`--method incremental,[points,]bundle-adjustment,pycolmap-bundle-adjustment`):", "",
              "| model | wall s | CPU s | peak memory MB |", "|---|---|---|---|"]
    for r in doc["rows"]:
        p = r["process"]
        lines.append(f"| {r['model']} | {p['wall_seconds']:.1f} | {p['cpu_seconds']:.1f} | {p['max_rss_mb']:.0f} |")
    lines += ["", "The models' own optimum: pycolmap's bundle adjustment started at each model's poses and points "
              "(`model_optimum`, the same loss and filter), how far it moves them, and how far mvrank's bundle "
              "adjustment ends from it:", "",
              "| model | optimum converged | moves: median / max (deg) | bundle adjustment to it: median / max (deg) |",
              "|---|---|---|---|"]
    for r in doc["rows"]:
        o = r["model_optimum"]
        ba = next(m for m in r["methods"] if m["method"] == "bundle-adjustment")
        g = ba.get("against_model_optimum")
        lines.append(f"| {r['model']} | {'yes' if o['converged'] else 'no'} | {o['moves']['median_rotation_deg']:.4f} / "
                     f"{o['moves']['max_rotation_deg']:.4f} | "
                     + (f"{g['median_rotation_deg']:.4f} / {g['max_rotation_deg']:.4f} |" if g else "- |"))
    lines += ["", f"The models' own geometry (a distance below {NEAR:g} x the spread of the camera centres counts as "
              "zero):", "", "| model | views sharing a centre | views whose points sit at the camera |", "|---|---|---|"]
    for r in doc["rows"]:
        g = r["geometry"]
        lines.append(f"| {r['model']} | {g['views_sharing_a_centre']} of {r['views']} | "
                     f"{g['views_seeing_points_at_the_camera']} of {r['views']} |")
    lines += ["", "## The issue's goals, from this table", ""]
    for g in doc["goals"]:
        lines.append(f"- {g['model']}: {g['goal']}: {g['value']}" + (": met" if g["met"] else ": **not met**"))
    return "\n".join(lines) + "\n"


def main() -> None:
    rows = []
    for label, path in models():
        print(f"{label} ...", file=sys.stderr, flush=True)
        rows.append(row(label, run_one(path), model_geometry(path)))
    doc = {"command": COMMAND, "goal": GOAL, "rows": rows}
    doc["goals"] = goals(rows)
    write_table(OUT, "real", doc, markdown(doc))
    print(markdown(doc))


if __name__ == "__main__":
    main()
