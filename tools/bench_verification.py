"""docs/realdata/verification.{json,md}: which verification finds one bad observation in a real COLMAP model.

For every model named (default: the five real models of ``../shared/data/colmap-real`` and the shipped
``data/colmap/model-house-opencv``) and each planting protocol of :mod:`numeric.measured.planting` (2 % of the
observations, at most one per track, moved to the nearest other keypoint >= 3 px away, or to a random one), every
method scores every point track (larger = more suspicious) and decides it at its own defaults:

* ``w-test``   -- mvrank's test of one observation, the largest w-test over the track against the Bonferroni bound,
  under the fitted scale mixture (its default: bounded scales beside a class of bad observations) (:mod:`numeric.measured.observation_check`); default: p < 1 %;
* ``w-test-gaussian`` -- the same under one Gaussian level (per image);
* ``w-test-unbounded`` -- the same under a mixture fitted with neither the bound on its scales nor the class of bad
  observations (:func:`numeric.measured.residual_mixture.fit`), to show what they do;
* ``chi2``     -- mvrank's whole-track rank statistic (2k - 3 degrees of freedom) under the same Gaussian levels;
* ``refit-4px`` -- the re-fitted reprojection filter (:func:`numeric.measured.anchors.refit_residuals`): the
  largest reprojection error (px) after re-triangulating with the model's cameras; default: > 4 px;
* ``ba-4px``   -- pycolmap's bundle adjustment, then the largest reprojection error; default: > 4 px;
* ``gold-chi2`` -- the chi-square gold standard: the re-triangulation's sum of squared errors against chi^2 with
  2k - 3 degrees of freedom at the median-estimated sigma; default: p < 1 %.

Measured per (model, protocol, method): AUC, detection at 1 % false alarm (the threshold at the 99th percentile of
the untouched tracks' scores) overall and per track length (2-5, 6-10, 11-20, > 20 views), the share of untouched
tracks each method's default flags (overall and per length), how often the suspect image (largest w-test; largest
error) is the planted one (planted tracks of at least 3 views: in 2 views neither observation can be told from the
other), and the seconds each took; then the filtering of ``mvrank check --test observation --write-filtered``
(:func:`filtering`). Seeded (``--seed``); wall times apart, in ``verification-timing.json``.

    python tools/bench_verification.py                  # about 3 minutes
    python tools/bench_verification.py --sweep          # the mixture's bounds swept (about 5 minutes)
    python tools/bench_verification.py MODEL_DIR ... --out DIR
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mvrank.output import strict_json, write_atomically  # noqa: E402
from numeric.measured import anchors, planting, residual_mixture  # noqa: E402
from numeric.measured.colmap_model import from_reconstruction  # noqa: E402
from numeric.measured.mismatch import auc  # noqa: E402
from numeric.measured.observation_check import suspects, test_points  # noqa: E402
from numeric.measured.track_check import chi2_dist  # noqa: E402

REAL = ROOT.parent / "shared" / "data" / "colmap-real"
SHIPPED = ROOT / "data" / "colmap" / "model-house-opencv"
SHARE = 0.02
FALSE_ALARM = 0.01
BINS = ((2, 5), (6, 10), (11, 20), (21, 10 ** 9))
METHODS = ("w-test", "w-test-gaussian", "w-test-unbounded", "chi2", "refit-4px", "ba-4px", "gold-chi2")
ANCHORS = ("refit-4px", "ba-4px")


def default_models() -> list[Path]:
    real = sorted(p for p in REAL.iterdir() if p.is_dir()) if REAL.is_dir() else []
    return real + ([SHIPPED] if SHIPPED.is_dir() else [])


def _logsf_chi2(x, dof):
    from scipy.special import gammaincc
    with np.errstate(divide="ignore"):
        return np.log(gammaincc(np.asarray(dof) / 2, np.asarray(x) / 2))


def mvrank_scores(ds, noise: str, model=None) -> dict:
    tests, levels = test_points(ds, noise, model)
    out = {"ids": [], "score": [], "suspect_view": [], "k": [], "chi2_score": []}
    for t in tests:
        g = t.group
        out["ids"].append(ds.point_ids[g.rows])
        out["score"].append(-t.logp)
        if g.k > 2:                  # the suspect the check names (observation_check.suspects), for every track
            j, _ = suspects(t, np.arange(len(g.rows)), levels, FALSE_ALARM)
            out["suspect_view"].append(g.views[np.arange(len(j)), j])
        else:
            out["suspect_view"].append(np.full(len(g.rows), -1))
        out["k"].append(np.full(len(g.rows), g.k))
        out["chi2_score"].append(-_logsf_chi2(t.chi2, t.dof))
    return {k: np.concatenate(v) for k, v in out.items()}, levels


def _by_id(ids, values, want):
    pos = {int(i): n for n, i in enumerate(ids)}
    idx = np.array([pos.get(int(i), -1) for i in want])
    vals = np.where(idx >= 0, np.asarray(values, float)[np.maximum(idx, 0)], np.nan)
    return vals


def run_one(r, name: str, how: str, seed: int, model_index: int) -> tuple[dict, dict]:
    rng = np.random.default_rng(np.random.SeedSequence([seed, model_index, planting.PROTOCOLS.index(how)]))
    rp, planted = planting.plant(r, how, SHARE, rng)
    ds = from_reconstruction(rp, name)
    secs = {}
    t = time.perf_counter()
    mix, lev_mix = mvrank_scores(ds, "mixture")
    secs["w-test"] = time.perf_counter() - t
    t = time.perf_counter()
    gau, _ = mvrank_scores(ds, "gaussian")
    secs["w-test-gaussian"] = time.perf_counter() - t
    secs["chi2"] = secs["w-test-gaussian"]
    t = time.perf_counter()
    zs = np.concatenate([(t_.z)[t_.d == 2] for t_ in test_points(ds, "gaussian")[0]])
    unb, _ = mvrank_scores(ds, "mixture", residual_mixture.fit(zs, max_scale=np.inf, outliers=False))
    secs["w-test-unbounded"] = time.perf_counter() - t
    t = time.perf_counter()
    refit = anchors.refit_residuals(ds)
    secs["refit-4px"] = secs["gold-chi2"] = time.perf_counter() - t
    t = time.perf_counter()
    ba = anchors.bundle_adjusted_residuals(rp)
    secs["ba-4px"] = time.perf_counter() - t
    ids = mix["ids"]
    k = mix["k"]
    fin = refit["chi2"][np.isfinite(refit["chi2"])]
    dof = refit["dof"][np.isfinite(refit["chi2"])]
    s2 = float(np.median(fin / chi2_dist.ppf(0.5, dof)))
    scores = {"w-test": mix["score"], "w-test-gaussian": gau["score"], "w-test-unbounded": unb["score"],
              "chi2": gau["chi2_score"],
              "refit-4px": _by_id(refit["ids"], refit["score"], ids),
              "ba-4px": _by_id(ba["ids"], ba["score"], ids),
              "gold-chi2": -_logsf_chi2(_by_id(refit["ids"], refit["chi2"], ids) / s2,
                                        _by_id(refit["ids"], refit["dof"], ids))}
    flags = {m: scores[m] > -np.log(FALSE_ALARM) for m in METHODS if m not in ANCHORS}
    flags.update({m: scores[m] > anchors.FILTER_PX for m in ANCHORS})
    pos = np.isin(ids, planted.point_ids)
    planted_view = {int(p): int(i) for p, i in zip(planted.point_ids, planted.image_ids)}
    image_ids = np.asarray(ds.origin["image_ids"])
    refit_suspect = np.where(k > 2, _by_id(refit["ids"], refit["suspect_view"], ids), -1)   # as the w-test: k >= 3
    suspect = {"w-test": mix["suspect_view"], "refit-4px": refit_suspect}
    row = {"model": name, "protocol": how, "tracks": int(len(ids)), "planted": int(pos.sum()),
           "median_shift_px": float(np.median(planted.shift_px)) if len(planted.shift_px) else None,
           "sigma_px": lev_mix.sigma_px, "noise_model": lev_mix.model.to_json(), "methods": {}}
    for m in METHODS:
        sc = np.where(np.isfinite(scores[m]), scores[m], np.inf)
        sc = np.where(np.isnan(scores[m]), -np.inf, sc)          # a track the method did not score: never flagged
        neg, p_ = sc[~pos], sc[pos]
        thr = np.quantile(neg, 1 - FALSE_ALARM, method="higher")
        det_bins = {}
        for lo, hi in BINS:
            b = (k[pos] >= lo) & (k[pos] <= hi)
            det_bins[f"{lo}-{hi}" if hi < 10 ** 9 else f">{lo - 1}"] = (
                {"planted": int(b.sum()), "detection": float(np.mean(p_[b] > thr))} if b.any() else None)
        fa_bins = {}
        for lo, hi in BINS:
            b = (k[~pos] >= lo) & (k[~pos] <= hi)
            fa_bins[f"{lo}-{hi}" if hi < 10 ** 9 else f">{lo - 1}"] = (
                float(np.mean(flags[m][~pos][b])) if b.any() else None)
        rec = {"auc": auc(neg, p_), "detection_at_1pct": float(np.mean(p_ > thr)), "by_length": det_bins,
               "untouched_flagged_at_default": float(np.mean(flags[m][~pos])),
               "untouched_flagged_at_default_by_length": fa_bins,
               "planted_flagged_at_default": float(np.mean(flags[m][pos]))}
        if m in suspect:
            sv = np.asarray(suspect[m])[pos]
            hit = [int(image_ids[int(v)]) == planted_view[int(i)] for v, i in zip(sv, ids[pos]) if v >= 0]
            rec["suspect_right"] = float(np.mean(hit)) if hit else None
        row["methods"][m] = rec
    t = time.perf_counter()
    row["filtering"] = filtering(rp, planted, name)
    secs["filtering"] = time.perf_counter() - t
    return row, {"model": name, "protocol": how, "seconds": secs, "tracks": int(len(ids))}


def filtering(rp, planted, name: str) -> dict:
    """``mvrank check --test observation --write-filtered`` on the planted model, as a user runs it: the planted
    and the untouched observations it removes, and what a re-check of the filtered model flags at the first
    run's noise model (``--noise-from``) and with a noise model fitted anew."""
    import tempfile

    import pycolmap

    from numeric.measured.filtered import write_filtered
    from numeric.measured.observation_check import check
    from numeric.measured.readers import read_dataset
    with tempfile.TemporaryDirectory() as tmp:
        src, dst = Path(tmp) / name, Path(tmp) / "filtered"
        src.mkdir()
        rp.write_binary(str(src))
        ds = read_dataset(src)
        res = check(ds, FALSE_ALARM)
        counts = write_filtered(ds, res, dst)
        after = pycolmap.Reconstruction(str(dst))
        kept = {(int(e.image_id), int(e.point2D_idx)) for p in after.point3D_ids()
                for e in after.points3D[p].track.elements}
        before = {(int(e.image_id), int(e.point2D_idx)) for p in rp.point3D_ids() for e in rp.points3D[p].track.elements}
        bad = {(int(i), int(j)) for i, j in zip(planted.image_ids, planted.point2D_idx)}
        removed = before - kept
        again = read_dataset(dst)
        reuse = check(again, FALSE_ALARM, noise_from=res["summary"]["points"]["noise_model"])
        fresh = check(again, FALSE_ALARM)
    return {"observations": len(before), "removed": len(removed), "reported_removed": counts["observations"],
            "planted_removed": len(removed & bad) / max(len(bad), 1),
            "untouched_removed": len(removed - bad) / max(len(before - bad), 1),
            "recheck_flagged_same_noise_model": reuse["summary"]["points"]["flagged"],
            "recheck_flagged_refitted": fresh["summary"]["points"]["flagged"],
            "recheck_tracks": reuse["summary"]["points"]["tested"]}


def compute(models: list[Path], seed: int, progress=print) -> tuple[dict, dict]:
    import pycolmap
    pycolmap.logging.minloglevel = 2            # the bundle adjuster's progress and solver warnings
    rows, timing = [], []
    for n, path in enumerate(models):
        r = pycolmap.Reconstruction(str(path))
        for how in planting.PROTOCOLS:
            row, tm = run_one(r, path.name, how, seed, n)
            rows.append(row)
            timing.append(tm)
            m = row["methods"]
            progress(f"{path.name} {how}: detection at 1 % " + ", ".join(f"{k} {m[k]['detection_at_1pct']:.3f}"
                                                                        for k in METHODS))
    goal = {"detection_at_least_anchors_every_bin": _goal_detection(rows),
            "untouched_flagged_at_most": 0.03,
            "untouched_flagged_worst": max(r["methods"]["w-test"]["untouched_flagged_at_default"] for r in rows),
            "suspect_right_at_least": 0.95,
            "suspect_right_worst": min(r["methods"]["w-test"]["suspect_right"] for r in rows),
            "filtering": {"planted_removed_at_least": 0.95, "untouched_removed_at_most": 0.02,
                          "planted_removed_worst": min(r["filtering"]["planted_removed"] for r in rows),
                          "untouched_removed_worst": max(r["filtering"]["untouched_removed"] for r in rows),
                          "recheck_flagged_worst": max(r["filtering"]["recheck_flagged_same_noise_model"]
                                                       for r in rows)}}
    doc = {"config": {"seed": seed, "share": SHARE, "min_shift_px": planting.MIN_SHIFT_PX,
                      "false_alarm": FALSE_ALARM, "filter_px": anchors.FILTER_PX,
                      "models": [p.name for p in models]},
           "rows": rows, "goal": goal}
    return doc, {"note": "wall seconds of each method per (model, protocol); the only output that differs "
                         "between runs", "runs": timing}


def _goal_detection(rows) -> dict:
    """Per (model, protocol, bin): the w-test's detection at 1 % minus the best anchor's (>= 0 meets the goal)."""
    worst, where = np.inf, None
    for r in rows:
        for b, rec in r["methods"]["w-test"]["by_length"].items():
            if rec is None:
                continue
            best = max(r["methods"][a]["by_length"][b]["detection"] for a in ANCHORS)
            if rec["detection"] - best < worst:
                worst, where = rec["detection"] - best, f"{r['model']} {r['protocol']} {b}"
    return {"worst_margin": float(worst), "where": where, "met": bool(worst >= 0)}


def _f(x, nd=3):
    return "-" if x is None else f"{x:.{nd}f}"


def to_markdown(doc: dict) -> str:
    c = doc["config"]
    out = ["# Finding one bad observation in real COLMAP models", "",
           f"Generated by `python tools/bench_verification.py` (seed {c['seed']}): {100 * c['share']:g} % of the "
           f"observations planted (at most one per track, moved to another keypoint >= {c['min_shift_px']:g} px "
           f"away), detection at {100 * c['false_alarm']:g} % false alarm on the untouched tracks; the anchors "
           f"flag a track with an error above {c['filter_px']:g} px.", ""]
    out += ["| model | protocol | tracks | planted | shift px | method | AUC | detection at 1 % | 2-5 | 6-10 | 11-20 "
            "| >20 | untouched flagged at default | planted flagged at default | suspect right |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in doc["rows"]:
        for m, rec in r["methods"].items():
            bins = [("-" if v is None else f"{v['detection']:.3f}") for v in rec["by_length"].values()]
            out.append(f"| {r['model']} | {r['protocol']} | {r['tracks']} | {r['planted']} | "
                       f"{_f(r['median_shift_px'], 1)} | {m} | {_f(rec['auc'])} | {_f(rec['detection_at_1pct'])} | "
                       + " | ".join(bins) + f" | {_f(rec['untouched_flagged_at_default'])} | "
                       f"{_f(rec['planted_flagged_at_default'])} | {_f(rec.get('suspect_right'))} |")
    out += ["", "Untouched tracks flagged at the default, per track length (the promise is the nominal rate at "
                "every length):", "",
            "| model | protocol | method | 2-5 | 6-10 | 11-20 | >20 |", "|---|---|---|---|---|---|---|"]
    for r in doc["rows"]:
        for m in ("w-test", "chi2", "refit-4px"):
            v = r["methods"][m]["untouched_flagged_at_default_by_length"].values()
            out.append(f"| {r['model']} | {r['protocol']} | {m} | " + " | ".join(_f(x) for x in v) + " |")
    out += ["", "Filtering (`mvrank check --test observation --write-filtered`, then the filtered model checked "
                "again at the first run's noise model and with one fitted anew):", "",
            "| model | protocol | observations | removed (reported) | planted removed | untouched removed | "
            "re-check flags, same noise model | re-check flags, refitted |", "|---|---|---|---|---|---|---|---|"]
    for r in doc["rows"]:
        f = r["filtering"]
        out.append(f"| {r['model']} | {r['protocol']} | {f['observations']} | {f['removed']} "
                   f"({f['reported_removed']}) | {_f(f['planted_removed'])} | {_f(f['untouched_removed'])} | "
                   f"{f['recheck_flagged_same_noise_model']} of {f['recheck_tracks']} | "
                   f"{f['recheck_flagged_refitted']} |")
    g = doc["goal"]
    out += ["", f"Goal: the w-test's detection at 1 % at least the anchors' in every bin: worst margin "
                f"{g['detection_at_least_anchors_every_bin']['worst_margin']:+.3f} "
                f"({g['detection_at_least_anchors_every_bin']['where']}); untouched flagged at the default at most "
                f"{g['untouched_flagged_at_most']:g}: worst {g['untouched_flagged_worst']:.3f}; suspect right at "
                f"least {g['suspect_right_at_least']:g}: worst {g['suspect_right_worst']:.3f}; filtering removes at "
                f"least {g['filtering']['planted_removed_at_least']:g} of the planted: worst "
                f"{g['filtering']['planted_removed_worst']:.3f}, at most {g['filtering']['untouched_removed_at_most']:g} "
                f"of the untouched: worst {g['filtering']['untouched_removed_worst']:.3f}; the re-check at the same "
                f"noise model flags at most {g['filtering']['recheck_flagged_worst']} track(s).", ""]
    return "\n".join(out)


SWEEP = tuple([{"mode": "bad class", "max_scale": x, "tail_cut": 0.0} for x in (4.0, 6.0, 9.0, 16.0)]
              + [{"mode": "truncated", "max_scale": 9.0, "tail_cut": x} for x in (0.01, 0.05)]
              + [{"mode": "unbounded", "max_scale": float("inf"), "tail_cut": 0.0}])
SIMULATED = ((3, 20000), (12, 8000), (40, 3000), (100, 1200))      # (views, tracks) of the simulated check
SIMULATED_MIXTURE = ((0.45, 0.4), (0.4, 1.5), (0.15, 6.0))           # (weight, scale): the noise drawn there


def _fit(zs, b: dict):
    return residual_mixture.fit(zs, max_scale=b["max_scale"], outliers=b["mode"] == "bad class",
                                tail_cut=b["tail_cut"])


def simulated_false_alarm(b: dict, seed: int) -> dict:
    """The share of tracks the fitted bound flags at 1 % on simulated point tracks without a bad observation whose
    noise is drawn from ``SIMULATED_MIXTURE`` (each observation its own scale), per number of views: the promise of
    the false-alarm rate, where the model is the truth."""
    from numeric.measured import synthetic_tracks as st
    from numeric.measured.snooping import bonferroni, point_tests
    w_, s_ = (np.array(x) for x in zip(*SIMULATED_MIXTURE))
    out = {}
    for k, n in SIMULATED:
        rng = np.random.default_rng(np.random.SeedSequence([seed, k]))
        u, V, _ = st.tracks(int(rng.integers(1 << 30)), n, k, "point", 0.0)
        u = u + rng.normal(size=u.shape) * np.sqrt(s_[rng.choice(3, (n, k), p=w_)])[..., None]
        w, d, _, _ = point_tests(u, V)
        m = _fit(w[d == 2].ravel(), b)
        out[str(k)] = float(np.mean(bonferroni(m.logsf(w, d), d, 2 * k - 3) < np.log(FALSE_ALARM)))
    return out


def sweep(models: list[Path], seed: int, progress=print) -> dict:
    """The w-test under the scale mixture fitted with each bound of ``SWEEP`` on the same planted models as
    :func:`run_one`: detection at 1 % false alarm, the shares of untouched and planted tracks flagged at p < 1 %,
    per (model, protocol, bound); per bound the worst and mean over the rows, and the false-alarm rate on simulated
    tracks (:func:`simulated_false_alarm`). The choice of ``numeric.measured.residual_mixture``'s bound is
    :func:`chosen`."""
    import pycolmap
    rows = []
    for n, path in enumerate(models):
        r = pycolmap.Reconstruction(str(path))
        for how in planting.PROTOCOLS:
            rng = np.random.default_rng(np.random.SeedSequence([seed, n, planting.PROTOCOLS.index(how)]))
            rp, planted = planting.plant(r, how, SHARE, rng)
            ds = from_reconstruction(rp, path.name)
            base, _ = test_points(ds, "gaussian")
            zs = np.concatenate([t.z[t.d == 2] for t in base])
            for i, b in enumerate(SWEEP):
                sc, _ = mvrank_scores(ds, "mixture", _fit(zs, b))
                pos = np.isin(sc["ids"], planted.point_ids)
                s_, flag = sc["score"], sc["score"] > -np.log(FALSE_ALARM)
                thr = np.quantile(s_[~pos], 1 - FALSE_ALARM, method="higher")
                rows.append({"model": path.name, "protocol": how, "bound": i,
                             "detection_at_1pct": float(np.mean(s_[pos] > thr)),
                             "untouched_flagged": float(np.mean(flag[~pos])),
                             "planted_flagged": float(np.mean(flag[pos]))})
            progress(f"sweep: {path.name} {how}")
    summary = []
    for i, b in enumerate(SWEEP):
        at = [x for x in rows if x["bound"] == i]
        sim = simulated_false_alarm(b, seed)
        summary.append({**b, "untouched_flagged_worst": max(x["untouched_flagged"] for x in at),
                        "planted_flagged_worst_nearest": min(x["planted_flagged"] for x in at
                                                             if x["protocol"] == "nearest"),
                        "planted_flagged_mean": float(np.mean([x["planted_flagged"] for x in at])),
                        "detection_at_1pct_mean": float(np.mean([x["detection_at_1pct"] for x in at])),
                        "simulated_false_alarm": sim, "simulated_false_alarm_worst": max(sim.values())})
        progress(f"sweep: {b} simulated {sim}")
    return {"config": {"seed": seed, "share": SHARE, "models": [p.name for p in models], "grid": list(SWEEP),
                       "simulated": {"tracks": SIMULATED, "mixture": SIMULATED_MIXTURE},
                       "rule": f"the most planted tracks flagged on average, with at most {UNTOUCHED_BOUND:g} of the "
                               "untouched flagged on every row and at most "
                               f"{SIMULATED_BOUND:g} flagged on the simulated tracks of every length"},
            "rows": rows, "summary": summary, "chosen": chosen(summary)}


UNTOUCHED_BOUND = 0.02     # the goal is 3 %: a margin below it
SIMULATED_BOUND = 0.0135   # 1 % plus three standard errors of the smallest simulated sample (1,200 tracks)


def chosen(summary: list[dict]) -> dict:
    """The bound the rule picks: the largest mean share of planted tracks flagged among the bounds that flag at
    most ``UNTOUCHED_BOUND`` of the untouched tracks on every row and at most ``SIMULATED_BOUND`` of the simulated
    tracks at every length (ties: the first in the grid's order)."""
    ok = [x for x in summary if x["untouched_flagged_worst"] <= UNTOUCHED_BOUND
          and x["simulated_false_alarm_worst"] <= SIMULATED_BOUND]
    best = max(ok, key=lambda x: x["planted_flagged_mean"])
    return {k: best[k] for k in ("mode", "max_scale", "tail_cut")}


def sweep_markdown(doc: dict) -> str:
    out = ["# The noise model's bounds, swept", "",
           "Generated by `python tools/bench_verification.py --sweep`: the w-test under the mixture fitted with each "
           "bound (the largest noise scale in units of sigma^2; beside a class of bad observations, or truncated at "
           "a quantile, or neither) on the planted models of [verification.md](verification.md): per bound the worst "
           "share of untouched tracks flagged at p < 1 %, the worst share of planted tracks flagged on the "
           "nearest-keypoint rows, the means over all rows, and the share flagged on simulated tracks without a bad "
           "observation whose noise is a known mixture (views: share).", "",
           "| mode | largest scale | tail cut | untouched flagged, worst | planted flagged, worst (nearest) | "
           "planted flagged, mean | detection at 1 %, mean | simulated, flagged at 1 % |",
           "|---|---|---|---|---|---|---|---|"]
    for x in doc["summary"]:
        sim = ", ".join(f"{k}: {v:.4f}" for k, v in x["simulated_false_alarm"].items())
        out.append(f"| {x['mode']} | {x['max_scale']:g} | {x['tail_cut']:g} | {x['untouched_flagged_worst']:.3f} | "
                   f"{x['planted_flagged_worst_nearest']:.3f} | {x['planted_flagged_mean']:.3f} | "
                   f"{x['detection_at_1pct_mean']:.3f} | {sim} |")
    c = doc["chosen"]
    out += ["", f"The rule ({doc['config']['rule']}) picks {c['mode']}, the largest scale {c['max_scale']:g}: "
                "`numeric.measured.residual_mixture`'s default (`MAX_SCALE`, the bad class; a test holds them equal). "
                "In the JSON a bound of null is none (infinite)."]
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("models", nargs="*")
    ap.add_argument("--seed", type=int, default=2004)
    ap.add_argument("--out", default=str(ROOT / "docs" / "realdata"))
    ap.add_argument("--sweep", action="store_true", help="the mixture's bounds swept instead "
                    "(verification-sweep.{json,md})")
    a = ap.parse_args(argv)
    models = [Path(m) for m in a.models] or default_models()
    if a.sweep:
        doc = sweep(models, a.seed, lambda s: print(s, file=sys.stderr, flush=True))
        out = Path(a.out)
        write_atomically({out / "verification-sweep.json": strict_json(doc, indent=1) + "\n",
                          out / "verification-sweep.md": sweep_markdown(doc)})
        return 0
    doc, timing = compute(models, a.seed, lambda s: print(s, file=sys.stderr, flush=True))
    out = Path(a.out)
    write_atomically({out / "verification.json": strict_json(doc, indent=1) + "\n",
                      out / "verification.md": to_markdown(doc),
                      out / "verification-timing.json": json.dumps(timing, indent=1) + "\n"})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
