"""The committed table docs/realdata/colmap-agreement.{md,json}: the per-track check against maximum-likelihood
triangulation in the distorted image (numeric/measured/agreement.py), on COLMAP models written by pycolmap.

Models: synthetic scenes of numeric/measured/synthetic_colmap.py (1 px of noise in the image, 5 % of the tracks with
a planted mismatch; shared or per-image cameras, up to 177 images) and the three VGG sequences moved into distorted
cameras with their real residuals kept. Each is written in COLMAP's binary format and read back as a user's model.

    python tools/colmap_agreement.py            # rewrites docs/realdata/colmap-agreement.{md,json} (about a minute)
"""
from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mvrank.output import write_table  # noqa: E402
from numeric.measured import synthetic_colmap as sc  # noqa: E402
from numeric.measured.agreement import agreement  # noqa: E402
from numeric.measured.colmap_model import write_colmap  # noqa: E402
from numeric.measured.readers import read_dataset  # noqa: E402

COMMAND = "python tools/colmap_agreement.py"
OUT = ROOT / "docs" / "realdata"
GOAL = {"kappa": 0.9, "auc": 0.97}
# (label, model, keyword arguments of synthetic_colmap.scene); the seeds are the row's
SYNTHETIC = [
    ("simple-radial-shared", "SIMPLE_RADIAL", dict(m=10, n=600, seed=11)),
    ("opencv-shared", "OPENCV", dict(m=10, n=600, seed=12)),
    ("fisheye-shared", "OPENCV_FISHEYE", dict(m=10, n=600, seed=13)),
    ("full-opencv-per-image-40", "FULL_OPENCV", dict(m=40, n=2000, seed=14, per_image=True, seen_share=0.3)),
    ("radial-per-image-92", "RADIAL", dict(m=92, n=3000, seed=15, per_image=True, seen_share=0.1, arc_deg=120)),
    ("full-opencv-per-image-177", "FULL_OPENCV", dict(m=177, n=4200, seed=16, per_image=True, seen_share=0.05,
                                                      arc_deg=120)),
    ("full-opencv-per-image-177-long-tracks", "FULL_OPENCV", dict(m=177, n=1500, seed=17, per_image=True, arc_deg=120)),
    ("radial-per-image-60-double-distortion", "RADIAL", dict(m=60, n=2000, seed=18, per_image=True, seen_share=0.3,
                                                             distortion=2.0)),
]
SEQUENCES = [("model-house", "OPENCV"), ("corridor", "OPENCV_FISHEYE"), ("merton-college-1", "SIMPLE_RADIAL")]


def models():
    """(label, dataset to write) of every row, in table order."""
    for label, model, kw in SYNTHETIC:
        ds, _ = sc.scene(model, sigma_px=1.0, mismatches=kw["n"] // 20, **kw)
        yield label, ds, f"synthetic_colmap.scene({model!r}, sigma_px=1.0, mismatches={kw['n'] // 20}, " + \
            ", ".join(f"{k}={v!r}" for k, v in kw.items()) + ")"
    for name, model in SEQUENCES:
        ds = sc.distorted_sequence(read_dataset(ROOT / "data" / "vgg" / name), model)
        yield f"{name}-{model.lower().replace('_', '-')}", ds, f"distorted_sequence({name}, {model!r})"


def compute(only: set[str] | None = None) -> dict:
    rows, t0 = [], time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        for label, ds, how in models():
            if only and label not in only:
                continue
            d = Path(tmp) / label
            write_colmap(ds, d, binary=True)
            t = time.perf_counter()
            row = agreement(read_dataset(d))
            row.update(label=label, made_by=how, seconds=time.perf_counter() - t)
            rows.append(row)
            print(f"{label}: kappa {row['kappa']:.3f} AUC {row['auc']:.4f} ({row['seconds']:.1f} s)", file=sys.stderr)
    met = all(r["kappa"] >= GOAL["kappa"] and r["auc"] >= GOAL["auc"] for r in rows)
    return {"command": COMMAND, "false_alarm": 0.01, "goal": {**GOAL, "met": met}, "rows": rows,
            "seconds": time.perf_counter() - t0}


def to_markdown(doc: dict) -> str:
    g = doc["goal"]
    out = ["# The check on COLMAP models against the gold standard in the image", "",
           f"`{doc['command']}`. Each model is written by pycolmap in COLMAP's binary format and read back as a user's "
           "model. Gold standard: maximum-likelihood triangulation through the model's full camera model (pixel "
           "noise in the image as taken), chi-square at the same false-alarm rate "
           f"({doc['false_alarm']:g}); each side estimates its own sigma by the median rule. kappa: Cohen's kappa of "
           "the two sets of flags; AUC: the check's p-value as a score for the gold standard's flags. "
           "\"undistorted\": the same check on the corners moved to their pinhole images with one isotropic sigma "
           "there (what the image-frame noise model replaces).", "",
           f"Goal kappa >= {g['kappa']} and AUC >= {g['auc']} on every model: "
           f"**{'met' if g['met'] else 'not met'}**.", "",
           "| model | camera models | images | cameras | tracks | sigma px (check / gold) | flagged % (check / gold) "
           "| kappa | AUC | undistorted kappa | undistorted AUC |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in doc["rows"]:
        out.append(f"| {r['label']} | {', '.join(r['models'])} | {r['views']} | {r['cameras']} | {r['tracks']} | "
                   f"{r['sigma_px']:.3f} / {r['gold_sigma_px']:.3f} | {100 * r['flagged']:.1f} / "
                   f"{100 * r['gold_flagged']:.1f} | {r['kappa']:.3f} | {r['auc']:.4f} | "
                   f"{r['undistorted_kappa']:.3f} | {r['undistorted_auc']:.4f} |")
    out += ["", "How each model was made (numeric/measured/synthetic_colmap.py):", ""]
    out += [f"- {r['label']}: `{r['made_by']}`" for r in doc["rows"]]
    return "\n".join(out) + "\n"


def main() -> int:
    doc = compute()
    write_table(OUT, "colmap-agreement", doc, to_markdown(doc))
    print(f"wrote {OUT / 'colmap-agreement.md'} in {doc['seconds']:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
