"""The committed table docs/reconstruct/colmap.{md,json}: ``mvrank reconstruct`` on COLMAP models of 40 to 177
per-image distorted cameras, every method of ``--method all``, timed, against the model's poses.

A COLMAP model's poses are bundle-adjusted on its own observations; a synthetic model's are the truth. So each row
gives bundle adjustment's error against both: the truth (the model as drawn), and the optimum bundle adjustment
reaches from the true poses on the same observations (what a COLMAP model would hold): the gap to the latter is
how far the start (incremental, numeric/motion/incremental.py) leaves it from the minimum.

    python tools/reconstruct_colmap.py          # rewrites docs/reconstruct/colmap.{md,json} (about 4 minutes)
"""
from __future__ import annotations

import copy
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mvrank.output import write_table  # noqa: E402
from numeric.measured import synthetic_colmap as sc  # noqa: E402
from numeric.measured.colmap_model import write_colmap  # noqa: E402
from numeric.measured.readers import read_dataset  # noqa: E402
from numeric.motion import reconstruct as rc  # noqa: E402
from numeric.motion.errors import rotation_error_deg  # noqa: E402
from numeric.motion.tracks_bundle import bundle_adjust  # noqa: E402

OUT = ROOT / "docs" / "reconstruct"
COMMAND = "python tools/reconstruct_colmap.py"
GOAL = {"median_rotation_deg": 0.1, "seconds": 300}
MODELS = [
    ("opencv-per-image-40", "OPENCV", dict(m=40, n=1500, seed=31, per_image=True, arc_deg=90, window=10)),
    ("radial-per-image-92", "RADIAL", dict(m=92, n=3000, seed=32, per_image=True, arc_deg=120, window=12)),
    ("full-opencv-per-image-177", "FULL_OPENCV", dict(m=177, n=4200, seed=33, per_image=True, arc_deg=120,
                                                      window=12)),
]
SIGMA_PX, MISMATCH_SHARE = 0.5, 0.02


def optimum_from_truth(ds, sigma):
    """mvrank's bundle adjustment from the true poses and points (:func:`numeric.motion.reconstruct.model_optimum`):
    what a COLMAP model's own bundle adjustment holds on these observations."""
    return rc.model_optimum(ds, sigma, solver="mvrank")


def compute() -> dict:
    rows, t_all = [], time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        for label, model, kw in MODELS:
            ds0, _ = sc.scene(model, sigma_px=SIGMA_PX, mismatches=int(MISMATCH_SHARE * kw["n"]), **kw)
            d = Path(tmp) / label
            write_colmap(ds0, d, binary=True)
            t0 = time.perf_counter()
            ds = read_dataset(d)
            doc = rc.reconstruct(ds)
            seconds = time.perf_counter() - t0
            und = ds.undistorted()
            ba = next(m for m in doc["methods"] if m["method"] == "bundle-adjustment")
            opt = optimum_from_truth(und, ba["sigma_px"])
            Rb = np.array([v["R"] for v in ba["views"]])
            posed = [v["view"] for v in ba["views"]]
            gap = rotation_error_deg(Rb[1:], opt["R"][posed[1:]])
            rows.append({"label": label, "made_by": f"synthetic_colmap.scene({model!r}, sigma_px={SIGMA_PX}, "
                         f"mismatches={int(MISMATCH_SHARE * kw['n'])}, " + ", ".join(f"{k}={v!r}" for k, v in kw.items()) + ")",
                         "views": ds.m, "tracks": len(ds.point_tracks), "seconds": seconds,
                         "methods": [{"method": m["method"], **({"skipped": m["skipped"]} if "skipped" in m else {}),
                                      **({"failed": m["failed"]} if "failed" in m else {}),
                                      **({"posed": len(m["views"]), "median_rotation_deg": m["errors"]["median_rotation_deg"],
                                          "max_rotation_deg": m["errors"]["max_rotation_deg"],
                                          "median_translation_deg": m["errors"]["median_translation_deg"],
                                          "seconds": m["seconds"]} if "errors" in m else {})}
                                     for m in doc["methods"]],
                         "bundle_start": ba.get("start"),
                         "optimum_median_rotation_deg": float(np.median(rotation_error_deg(opt["R"][1:], rc.true_motion(und, 0)[0][1:]))),
                         "gap_to_optimum_median_deg": float(np.median(gap)), "gap_to_optimum_max_deg": float(gap.max())})
            print(f"{label}: {seconds:.0f} s, BA gap to optimum {np.median(gap):.4f} deg", file=sys.stderr)
    return {"command": COMMAND, "goal": GOAL, "rows": rows, "seconds": time.perf_counter() - t_all}


def to_markdown(doc: dict) -> str:
    g = doc["goal"]
    out = ["# mvrank reconstruct on COLMAP models of many views", "",
           f"`{doc['command']}`: `mvrank reconstruct MODEL` (every method of `--method all`) on COLMAP binary models "
           "written by pycolmap: per-image distorted cameras, 0.5 px of noise in the image, 2 % of the tracks with a "
           "planted mismatch, points seen by neighbouring views. Errors in degrees against the model's poses (the "
           "truth); *optimum*: bundle adjustment from the true poses on the same observations (what a COLMAP model's "
           "own bundle adjustment holds), and the gap between it and mvrank's bundle adjustment.", "",
           f"Goals: bundle adjustment within {g['median_rotation_deg']} deg (median over views) of the model's "
           f"optimum, the whole run within {g['seconds']} s on 2 cores.", "",
           "| model | images | tracks | method | posed | rotation median | rotation max | translation median | seconds |",
           "|---|---|---|---|---|---|---|---|---|"]
    for r in doc["rows"]:
        for m in r["methods"]:
            if "posed" in m:
                out.append(f"| {r['label']} | {r['views']} | {r['tracks']} | {m['method']} | {m['posed']} | "
                           f"{m['median_rotation_deg']:.3f} | {m['max_rotation_deg']:.3f} | "
                           f"{m['median_translation_deg']:.3f} | {m['seconds']:.1f} |")
            else:
                out.append(f"| {r['label']} | {r['views']} | {r['tracks']} | {m['method']} | - | - | - | - | "
                           f"{'skipped' if 'skipped' in m else 'failed'} |")
    out += ["", "| model | whole run s | bundle adjustment's start | optimum's rotation median (vs truth) | gap to the "
            "optimum: median / max | goals met |", "|---|---|---|---|---|---|"]
    for r in doc["rows"]:
        met = r["gap_to_optimum_median_deg"] <= g["median_rotation_deg"] and r["seconds"] <= g["seconds"]
        out.append(f"| {r['label']} | {r['seconds']:.0f} | {r['bundle_start']} | {r['optimum_median_rotation_deg']:.3f} | "
                   f"{r['gap_to_optimum_median_deg']:.4f} / {r['gap_to_optimum_max_deg']:.4f} | {'yes' if met else 'no'} |")
    out += ["", "How each model was made (numeric/measured/synthetic_colmap.py):", ""]
    out += [f"- {r['label']}: `{r['made_by']}`" for r in doc["rows"]]
    return "\n".join(out) + "\n"


def main() -> int:
    doc = compute()
    write_table(OUT, "colmap", doc, to_markdown(doc))
    print(f"wrote {OUT / 'colmap.md'} in {doc['seconds']:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
