"""The committed table docs/realdata/noise-models.{md,json}: does a noise model per image and segment length keep
the real sequences within the check's nominal false-alarm rate?

For each VGG sequence, kind and noise model of numeric/measured/noise_model.py (``uniform``: one sigma per kind;
``image``: a fitted relative sigma per image, and for segments ``sqrt(L_ref / L)``): the share of the tracks the
check flags at a nominal 1 % (no mismatch planted: the sequence as measured), and on the benchmark's protocol
(numeric/measured/mismatch.py: 5 replicates, 20 % of the tracks in >= 3 views planted, ``random`` and ``nearest``
mismatches, seed 2004) the false alarms on the tracks left alone, and the AUC of the rank statistic and of the
gold standard under the same model (the planted observation weighted by its image and its new segment's length).

    python tools/noise_models.py            # rewrites docs/realdata/noise-models.{md,json} (about a minute)
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mvrank.output import write_table  # noqa: E402
from numeric.measured import mismatch as mm  # noqa: E402
from numeric.measured.noise_model import LENGTH_CLIP, segment_lengths, weighted  # noqa: E402
from numeric.measured.readers import read_dataset  # noqa: E402
from numeric.measured.track_check import (check_dataset, decided, estimate_sigma, groups, reweighted,  # noqa: E402
                                          threshold)
from numeric.measured.track_scores import TrackViews  # noqa: E402

OUT = ROOT / "docs" / "realdata"
COMMAND = "python tools/noise_models.py"
SEQUENCES = ("corridor", "merton-college-1", "model-house")     # the order (and seeds) of mvrank benchmark
MODELS = ("uniform", "image")
SEED, SHARE, REPLICATES, ALPHA = 2004, 0.2, 5, 0.01
GOAL_FALSE_ALARM = 0.10


def _weights(kind, meas, views, scales, ref):
    w = scales[views].astype(float)
    if kind == "line":
        w = w * np.clip(np.sqrt(ref / np.maximum(segment_lengths(meas), 1e-9)), *LENGTH_CLIP)
    return w


def benchmark_row(ds, ds_index, kind, how, noise):
    gs = [g for g in groups(ds, kind) if g.k >= 3]
    _, scales = reweighted(ds, kind, groups(ds, kind), noise)
    all_lines = [g for g in groups(ds, kind)]
    ref = float(np.median(np.concatenate([segment_lengths(g.meas).ravel() for g in all_lines]))) \
        if kind == "line" and noise == "image" else 1.0
    if noise == "uniform":
        scales = np.ones(ds.m)
    neg, pos, fa = {"rank": [], "gold": []}, {"rank": [], "gold": []}, []
    kind_id, how_id = ("point", "line").index(kind), mm.MISMATCHES["point"].index(how)
    for rep in range(REPLICATES):
        rng = np.random.default_rng(np.random.SeedSequence([SEED, ds_index, kind_id, how_id, rep]))
        parts = []
        for g in gs:
            draw = np.flatnonzero(rng.random(len(g.rows)) < SHARE)
            clean = np.setdiff1d(np.arange(len(g.rows)), draw)
            meas_p, _, _ = mm.plant(ds, g, draw, how, rng)
            meas = np.concatenate([g.meas[clean], meas_p])
            V = TrackViews.concat([g.V.rows(clean), g.V.rows(draw)])
            views = np.concatenate([g.views[clean], g.views[draw]])
            w = _weights(kind, meas, views, scales, ref) if noise == "image" else np.ones(views.shape)
            meas, V = weighted(meas, V, w)
            sc, _ = mm.scores(kind, meas, V)
            parts.append((len(clean), sc, meas, V))
        dof = np.concatenate([np.full(len(p[2]), p[1]["rank"][1]) for p in parts])
        sigma = {m: estimate_sigma(np.concatenate([p[1][m][0] for p in parts]), dof) for m in ("rank", "gold")}
        for nc, sc, meas, V in parts:
            c, d = decided(kind, meas, V, sigma["rank"], ALPHA) if kind == "line" else sc["rank"]
            fa.append(~(c[:nc] / sigma["rank"] ** 2 <= threshold(d, ALPHA)))
            for m in ("rank", "gold"):
                src = c if m == "rank" else sc["gold"][0]
                val = mm._pvalue_score(src, d, sigma[m])
                neg[m].append(val[:nc])
                pos[m].append(val[nc:])
    cat = np.concatenate
    return {"false_alarm": float(np.mean(cat(fa))),
            "auc_rank": mm.auc(cat(neg["rank"]), cat(pos["rank"])), "auc_gold": mm.auc(cat(neg["gold"]), cat(pos["gold"]))}


def compute() -> dict:
    t0 = time.perf_counter()
    rows = []
    for i, name in enumerate(SEQUENCES):
        ds = read_dataset(ROOT / "data" / "vgg" / name)
        for noise in MODELS:
            res = check_dataset(ds, noise=noise)
            for kind in ("point", "line"):
                k = res["summary"][kind + "s"]
                row = {"dataset": name, "kind": kind, "noise": noise, "tracks": k["tested"],
                       "flagged": k["flagged"] / max(k["tested"], 1), "sigma_px": k["sigma_px"],
                       "image_scales": k.get("image_scales"), "benchmark": {}}
                for how in mm.MISMATCHES[kind][:2]:
                    row["benchmark"][how] = benchmark_row(ds, i, kind, how, noise)
                rows.append(row)
                print(f"{name} {kind} {noise}: flagged {100 * row['flagged']:.1f} %", file=sys.stderr)
    worst = {m: max(b["false_alarm"] for r in rows if r["noise"] == m for b in r["benchmark"].values()) for m in MODELS}
    gap = {m: max(abs(b["auc_rank"] - b["auc_gold"]) for r in rows if r["noise"] == m for b in r["benchmark"].values())
           for m in MODELS}
    return {"command": COMMAND, "seed": SEED, "share": SHARE, "replicates": REPLICATES, "false_alarm": ALPHA,
            "goal_false_alarm": GOAL_FALSE_ALARM, "worst_false_alarm": worst, "largest_auc_gap": gap, "rows": rows,
            "seconds": time.perf_counter() - t0}


def to_markdown(doc: dict) -> str:
    out = ["# Noise models on the real sequences", "",
           f"`{doc['command']}`. The check at a nominal {doc['false_alarm']:g} under each noise model "
           "(numeric/measured/noise_model.py): **flagged** is the share of the sequence's tracks (as measured, "
           f"nothing planted) that it flags; on the benchmark's protocol (seed {doc['seed']}, {doc['replicates']} "
           f"replicates, {100 * doc['share']:.0f} % of the tracks in >= 3 views planted) **false alarms** is the "
           "share of the tracks left alone that it flags, and the AUCs of the rank statistic and the gold standard "
           "under the same model.", "",
           "| noise model | worst false-alarm share | largest AUC gap rank - gold |", "|---|---|---|"]
    for m in MODELS:
        out.append(f"| {m} | {doc['worst_false_alarm'][m]:.3f} (goal <= {doc['goal_false_alarm']:g}: "
                   f"{'met' if doc['worst_false_alarm'][m] <= doc['goal_false_alarm'] else 'not met'}) | "
                   f"{doc['largest_auc_gap'][m]:.4f} |")
    out += ["", "| sequence | kind | noise model | tracks | flagged | sigma px | image scales | random: false alarms / "
            "AUC rank / AUC gold | nearest: false alarms / AUC rank / AUC gold |", "|---|---|---|---|---|---|---|---|---|"]
    for r in doc["rows"]:
        sc = "-" if not r["image_scales"] else f"{min(r['image_scales']):.2f}-{max(r['image_scales']):.2f}"
        cells = [f"{b['false_alarm']:.3f} / {b['auc_rank']:.4f} / {b['auc_gold']:.4f}" for b in r["benchmark"].values()]
        out.append(f"| {r['dataset']} | {r['kind']} | {r['noise']} | {r['tracks']} | {100 * r['flagged']:.1f} % | "
                   f"{r['sigma_px']:.3f} | {sc} | " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def main() -> int:
    doc = compute()
    write_table(OUT, "noise-models", doc, to_markdown(doc))
    print(f"wrote {OUT / 'noise-models.md'} in {doc['seconds']:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
