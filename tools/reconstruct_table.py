"""The committed table docs/reconstruct/: every method of ``mvrank reconstruct`` on the three VGG sequences,
reference view 0, with the errors against the sequences' cameras and the run's seconds.

    python tools/reconstruct_table.py            # rewrites docs/reconstruct/reconstruct.{md,json}
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mvrank.output import strict_json, write_atomically  # noqa: E402
from numeric.motion import reconstruct as rc  # noqa: E402
from numeric.measured.readers import read_dataset  # noqa: E402

SEQUENCES = ("model-house", "corridor", "merton-college-1")
COMMAND = "python tools/reconstruct_table.py"


HUBER = ("bundle-adjustment", "pycolmap-bundle-adjustment")     # run again with --loss huber, as extra rows


def compute() -> dict:
    t0 = time.perf_counter()
    docs = [rc.reconstruct(read_dataset(ROOT / "data" / "vgg" / s)) for s in SEQUENCES]
    seconds = time.perf_counter() - t0
    for s, d in zip(SEQUENCES, docs):
        for m in rc.reconstruct(read_dataset(ROOT / "data" / "vgg" / s), HUBER, loss="huber")["methods"]:
            d["methods"].append({**m, "method": m["method"] + " --loss huber"})
    return {"command": COMMAND, "reference_view": 0, "datasets": docs, "seconds": seconds}


def to_markdown(doc: dict) -> str:
    out = ["# Motion from real features: the VGG sequences", "",
           f"`{doc['command']}` (reference view 0; {doc['seconds']:.0f} s for `--method all` on the three sequences "
           "on this machine; the rows `--loss huber` are both bundle adjustments again with the Huber loss). "
           "Errors against the cameras decomposed from each sequence's `P`: rotation (degrees, median and largest "
           "over the views other than the reference), translation direction (degrees, median), structure (median "
           "distance after a similarity alignment to the sequence's 3-D points, percent of their RMS radius).", "",
           "| sequence | method | rotation median | rotation max | translation median | structure % | iterations | "
           "converged | rejected tracks | seconds |", "|---|---|---|---|---|---|---|---|---|---|"]
    for d in doc["datasets"]:
        for m in d["methods"]:
            e = m["errors"]
            st = "-" if e["structure_pct"] is None else f"{e['structure_pct']:.2f}"
            miss = f" ({e['views_without_estimate']} view without estimate)" if e["views_without_estimate"] else ""
            out.append(f"| {d['dataset']} | {m['method']}{miss} | {e['median_rotation_deg']:.3f} | "
                       f"{e['max_rotation_deg']:.3f} | {e['median_translation_deg']:.2f} | {st} | {m['iterations']} | "
                       f"{'-' if m['converged'] is None else 'yes' if m['converged'] else 'no'} | {m['rejected_tracks']} | "
                       f"{m['seconds']:.1f} |")
    return "\n".join(out + ["", "## The issue's goals, from this table", ""] + goals(doc)) + "\n"


BA_GOAL_DEG, TABLE_GOAL_S = 0.05, 60.0


def goals(doc: dict) -> list[str]:
    """Each goal of the issue met or missed, with the margin, computed from the table (median rotation errors)."""
    med = {(d["dataset"], m["method"]): m["errors"]["median_rotation_deg"] for d in doc["datasets"] for m in d["methods"]}
    out = []
    for d in doc["datasets"]:
        s = d["dataset"]
        v = med[s, "bundle-adjustment"]
        out.append(f"- {s}: bundle adjustment {v:.3f} deg, goal <= {BA_GOAL_DEG:g}: "
                   + ("met" if v <= BA_GOAL_DEG else f"**missed by {v - BA_GOAL_DEG:.3f}**")
                   + f" (with --loss huber {med[s, 'bundle-adjustment --loss huber']:.3f})")
        for method in ("points", "mixed"):
            v, e8 = med[s, method], med[s, "eight-point"]
            out.append(f"- {s}: Algorithm 1 ({method}) {v:.3f} deg against the pairwise eight-point's {e8:.3f}: "
                       + ("better (met)" if v < e8 else f"**not better: missed by {v - e8:.3f}**"))
    t = doc["seconds"]
    out.append(f"- the whole table {t:.0f} s, goal <= {TABLE_GOAL_S:g} s: "
               + ("met" if t <= TABLE_GOAL_S else f"**missed by {t - TABLE_GOAL_S:.0f} s**"))
    out += ["", "Why a goal is missed, measured: the README's section *Motion from real features*."]
    return out


def main() -> int:
    doc = compute()
    out = ROOT / "docs" / "reconstruct"
    out.mkdir(parents=True, exist_ok=True)
    write_atomically({out / "reconstruct.json": strict_json(doc, indent=1) + "\n",
                      out / "reconstruct.md": to_markdown(doc)})
    print(f"wrote {out / 'reconstruct.md'} in {doc['seconds']:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
