"""The mismatch benchmark (Remark 2 on real data): plant wrong correspondences into real tracks and ask every test
to find them.

For each dataset and kind (points, lines) the tracks seen in at least 3 views are eligible. A replicate draws a
share of them (``share``, seeded) and replaces the feature of one random view of each drawn track by

* ``random``   — another corner (segment) of the same image, drawn uniformly;
* ``nearest``  — the nearest other one at least ``MIN_SHIFT_PX`` away (corners: Euclidean distance; segments:
  the Hausdorff distance between the two segments);
* ``epipolar`` — (points only) the corner at least ``MIN_SHIFT_PX`` from the true one that lies closest to the
  epipolar line of the track's corner in another view of the track (drawn at random): a mismatch that one
  pairwise epipolar test cannot see.

Negatives are the tracks of the replicate left as they are, positives the planted ones; replicates are pooled.
Each method scores every track of a replicate, and the noise level of the chi-square methods is estimated from
that replicate's tracks (clean and planted, as :func:`numeric.measured.track_check.check_dataset` would):

* ``rank``      — the default rank statistic of ``mvrank check``, computed as the check computes it (reference 0,
  the noise level from those values, lines refined near and above the threshold: :func:`numeric.measured.track_check.decided`),
  ranked by its chi-square p-value (``D`` differs between tracks);
* ``w-test``    — the test of one observation of ``mvrank check`` (:func:`numeric.measured.observation_check.tests_of`:
  the largest w-test over the track against the Bonferroni bound, under levels per image and the scale mixture
  fitted to the replicate's statistics), ranked by ``-log p``; its decision at the nominal rate and its suspect
  view (:func:`numeric.measured.observation_check.suspects`) are reported beside ``rank``'s;
* ``naive``     — ``sigma_2 / sigma_1`` of the paper's ``M_p`` / ``M_l`` with unit images;
* ``gold``      — maximum-likelihood triangulation (:func:`numeric.measured.track_scores.gold_points`, ``gold_lines``), ranked
  by its chi-square p-value;
* ``sampson``   — (points) the largest Sampson distance of the epipolar constraint over the track's pairs of views.

Reported per (dataset, kind, mismatch, method): the ROC AUC (Mann-Whitney, ties counted half), the detection rate
at 1 % false alarm (threshold: the 99th percentile of the negatives' scores), and for ``rank`` also what the
check's own threshold gives (false alarms on the negatives and detections at the nominal rate) and how often the
suspect view of a planted track is the planted view. Seeds: ``SeedSequence([seed, dataset index, kind, mismatch,
replicate])``, so every number reproduces from the seed.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from scipy.stats import chi2 as chi2_dist, rankdata

from numeric.measured.dataset import Dataset
from numeric.measured.observation_check import suspects as w_suspects, tests_of
from numeric.measured.track_check import (MIN_VIEWS, Group, decided, estimate_sigma, groups, statistic, suspects,
                                          threshold)
from numeric.measured.track_scores import TrackViews, gold_lines, gold_points, naive_lines, naive_points, sampson_pairs

MIN_SHIFT_PX = 3.0
MISMATCHES = {"point": ("random", "nearest", "epipolar"), "line": ("random", "nearest")}
METHODS = {"point": ("rank", "w-test", "naive", "gold", "sampson"), "line": ("rank", "w-test", "naive", "gold")}
FALSE_ALARM = 0.01


def auc(neg: np.ndarray, pos: np.ndarray) -> float:
    """P(score of a positive > score of a negative), ties counted half (Mann-Whitney U / (n_pos n_neg))."""
    r = rankdata(np.concatenate([neg, pos]))
    return float((r[len(neg):].sum() - len(pos) * (len(pos) + 1) / 2) / (len(pos) * len(neg)))


SCORE_REL = 1e-5   # how far a score may move on another machine: gold's fit stops at a relative cost decrease of
#                    1e-10, so its scores are within sqrt(1e-10) of the minimum's; the rank scores are closed forms


def near_tied_pairs(neg: np.ndarray, pos: np.ndarray, rel: float = SCORE_REL) -> int:
    """The (negative, positive) pairs with ``|pos - neg| <= rel |neg|`` (equal infinite scores included): the only
    pairs another machine can put in the other order, each moving the AUC by 1 / (n_neg n_pos)."""
    p = np.sort(pos)
    width = np.where(np.isfinite(neg), rel * np.abs(neg), 0.0)
    return int(np.sum(np.searchsorted(p, neg + width, side="right") - np.searchsorted(p, neg - width, side="left")))


def detection_at(neg: np.ndarray, pos: np.ndarray, false_alarm: float = FALSE_ALARM) -> float:
    """The share of positives above the ``1 - false_alarm`` quantile of the negatives (the detection rate at that
    false-alarm rate, from the ROC)."""
    thr = np.quantile(neg, 1 - false_alarm, method="higher")
    return float(np.mean(pos > thr))


def _hausdorff(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hausdorff distance between the segment ``a`` (4,) and each segment of ``b`` (n, 4)."""
    def point_seg(p, s):
        d = s[..., 2:] - s[..., :2]
        t = np.clip(np.einsum("...i,...i->...", p - s[..., :2], d) / np.einsum("...i,...i->...", d, d), 0, 1)
        return np.linalg.norm(s[..., :2] + t[..., None] * d - p, axis=-1)
    ab = np.maximum(point_seg(a[:2], b), point_seg(a[2:], b))
    ba = np.maximum(point_seg(b[:, :2], a[None]), point_seg(b[:, 2:], a[None]))
    return np.maximum(ab, ba)


def _epipolar_line(ds: Dataset, src: int, dst: int, u: np.ndarray) -> np.ndarray:
    """The epipolar line in view ``dst`` of pixel ``u`` of view ``src``, scaled to pixel distances."""
    from numeric.base.linalg import hat
    R, T = ds.relative_motion(dst, src)
    F = np.linalg.inv(ds.cameras[dst].K).T @ hat(T) @ R @ np.linalg.inv(ds.cameras[src].K)
    l = F @ np.append(u, 1.0)
    return l / np.linalg.norm(l[:2])


def plant(ds: Dataset, g: Group, sel: np.ndarray, how: str, rng: np.random.Generator):
    """Copies of the tracks ``sel`` of ``g`` with one view's feature replaced (``how``); the planted view of each
    (0-based dataset view) and a measure of the replacement (distance from the true feature, px; for ``epipolar``
    the distance of the replacement to the epipolar line)."""
    feats = ds.corners if g.kind == "point" else ds.segments
    tracks = ds.point_tracks if g.kind == "point" else ds.line_tracks
    meas = g.meas[sel].copy()
    pos = rng.integers(0, g.k, len(sel))
    planted, info = np.zeros(len(sel), int), np.zeros(len(sel))
    for n, (s, p) in enumerate(zip(sel, pos)):
        v = int(g.views[s, p])
        true = int(tracks[g.rows[s], v])
        F = feats[v]
        if g.kind == "point":
            dist = np.linalg.norm(F - F[true], axis=1)
        else:
            dist = _hausdorff(F[true], F)
        ok = np.flatnonzero((np.arange(len(F)) != true) & (dist >= (MIN_SHIFT_PX if how != "random" else 1e-9)))
        if how == "random":
            j = int(rng.choice(ok))
            info[n] = dist[j]
        elif how == "nearest":
            j = int(ok[np.argmin(dist[ok])])
            info[n] = dist[j]
        else:
            others = [q for q in range(g.k) if q != p]
            src = int(g.views[s, others[rng.integers(0, len(others))]])
            l = _epipolar_line(ds, src, v, ds.corners[src][tracks[g.rows[s], src]])
            e = np.abs(np.column_stack([F, np.ones(len(F))]) @ l)
            j = int(ok[np.argmin(e[ok])])
            info[n] = e[j]
        meas[n, p] = F[j]
        planted[n] = v
    return meas, planted, info


def scores(kind: str, meas: np.ndarray, V: TrackViews) -> dict:
    """Every method's raw output on tracks with the same number of views, with its wall time."""
    out, secs = {}, {}
    t = time.perf_counter()
    out["rank"] = statistic(kind, meas, V, refine_above=np.inf)
    secs["rank"] = time.perf_counter() - t
    t = time.perf_counter()
    out["naive"] = (naive_points if kind == "point" else naive_lines)(meas, V)
    secs["naive"] = time.perf_counter() - t
    t = time.perf_counter()
    c, _ = (gold_points if kind == "point" else gold_lines)(meas, V)
    out["gold"] = (c, out["rank"][1])
    secs["gold"] = time.perf_counter() - t
    if kind == "point":
        t = time.perf_counter()
        out["sampson"] = sampson_pairs(meas, V)
        secs["sampson"] = time.perf_counter() - t
    return out, secs


def _pvalue_score(chi2: np.ndarray, dof: np.ndarray, sigma: float) -> np.ndarray:
    """``-log`` of the chi-square p-value: comparable across degrees of freedom."""
    return -chi2_dist.logsf(chi2 / sigma ** 2, dof)


DECIDERS = ("rank", "w-test")   # the methods whose decision at the nominal rate and suspect view are reported


@dataclass
class Pool:
    """Pooled replicates: each method's scores of the negatives and positives, each decider's flags on them and
    whether its suspect view is the planted one, the planted shifts, seconds per method and tracks scored."""
    neg: dict
    pos: dict
    nominal_fa: dict
    nominal_det: dict
    suspect_hit: dict
    shift: list
    seconds: dict
    tracks: int = 0

    def nominal(self, m: str) -> dict:
        return {"false_alarm": float(np.mean(np.concatenate(self.nominal_fa[m]))),
                "detection": float(np.mean(np.concatenate(self.nominal_det[m])))}

    def suspect(self, m: str) -> dict:
        hits = np.concatenate(self.suspect_hit[m]) if self.suspect_hit[m] else np.zeros(0, bool)
        return {"tracks": int(len(hits)), "planted_view_named": float(hits.mean()) if len(hits) else None}


def run_kind(ds: Dataset, ds_index: int, kind: str, how: str, seed: int, share: float, replicates: int,
             keep_scores: bool = False) -> dict:
    """Pooled replicates of one (dataset, kind, mismatch): the table row of every method (with ``keep_scores``, also
    every method's pooled scores of the negatives and positives under ``_scores``, for ROC curves)."""
    gs = [g for g in groups(ds, kind) if g.k >= 3]
    methods = METHODS[kind]
    per = lambda: {m: [] for m in DECIDERS}  # noqa: E731
    pool = Pool({m: [] for m in methods}, {m: [] for m in methods}, per(), per(), per(), [], {m: 0.0 for m in methods})
    kind_id, how_id = ("point", "line").index(kind), MISMATCHES["point"].index(how)
    for rep in range(replicates):
        rng = np.random.default_rng(np.random.SeedSequence([seed, ds_index, kind_id, how_id, rep]))
        per_group = []
        for g in gs:
            n = len(g.rows)
            draw = np.flatnonzero(rng.random(n) < share)
            clean = np.setdiff1d(np.arange(n), draw)
            meas_p, planted, info = plant(ds, g, draw, how, rng)
            meas = np.concatenate([g.meas[clean], meas_p])
            V = TrackViews.concat([g.V.rows(clean), g.V.rows(draw)])
            sc, secs = scores(kind, meas, V)
            for m in secs:
                pool.seconds[m] += secs[m]
            pool.tracks += len(meas)
            per_group.append((g, clean, draw, planted, info, sc, meas, V))
        chi = {m: np.concatenate([pg[5][m][0] for pg in per_group]) for m in ("rank", "gold")}
        dof = np.concatenate([np.full(len(pg[1]) + len(pg[2]), pg[5]["rank"][1]) for pg in per_group])
        sigma = {m: estimate_sigma(chi[m], dof) for m in ("rank", "gold")}
        if kind == "line":
            for pg in per_group:
                t = time.perf_counter()
                pg[5]["rank"] = decided(kind, pg[6], pg[7], sigma["rank"], FALSE_ALARM)
                pool.seconds["rank"] += time.perf_counter() - t
        t = time.perf_counter()
        wt, levels = tests_of(kind, [Group(kind, np.concatenate([g.rows[c], g.rows[dr]]),
                                      np.concatenate([g.views[c], g.views[dr]]), meas, V)
                                for g, c, dr, _, _, _, meas, V in per_group], ds.m)
        pool.seconds["w-test"] += time.perf_counter() - t
        for (g, clean, draw, planted, info, sc, meas, V), w in zip(per_group, wt):
            nc = len(clean)
            d = sc["rank"][1]
            sc["w-test"] = -w.logp
            for m in methods:
                val = _pvalue_score(sc[m][0], d, sigma[m]) if m in ("rank", "gold") else sc[m]
                pool.neg[m].append(val[:nc])
                pool.pos[m].append(val[nc:])
            flags = {"rank": ~(sc["rank"][0] / sigma["rank"] ** 2 <= threshold(d, FALSE_ALARM)),
                     "w-test": w.logp < np.log(FALSE_ALARM)}
            for m in DECIDERS:
                pool.nominal_fa[m].append(flags[m][:nc])
                pool.nominal_det[m].append(flags[m][nc:])
            pool.shift.append(info)
            if len(draw) and g.k > MIN_VIEWS[kind]:                  # one view fewer must still constrain
                grp = Group(kind, np.zeros(len(draw), int), g.views[draw], meas[nc:], V.rows(slice(nc, None)))
                sv, _ = suspects(grp, np.arange(len(draw)), sigma["rank"], FALSE_ALARM)
                pool.suspect_hit["rank"].append(sv == planted)
                j, _ = w_suspects(w, np.arange(nc, nc + len(draw)), levels, FALSE_ALARM)
                pool.suspect_hit["w-test"].append(w.group.views[nc:][np.arange(len(j)), j] == planted)
    row = {"methods": {}}
    for m in methods:
        neg, pos = np.concatenate(pool.neg[m]), np.concatenate(pool.pos[m])
        row["methods"][m] = {"auc": auc(neg, pos), "detection_at_1pct": detection_at(neg, pos)}
    row["_us_per_track"] = {m: 1e6 * pool.seconds[m] / max(pool.tracks, 1) for m in methods}
    row["negatives"] = int(sum(len(a) for a in pool.neg["rank"]))
    row["positives"] = int(sum(len(a) for a in pool.pos["rank"]))
    row["rank_nominal"], row["suspect"] = pool.nominal("rank"), pool.suspect("rank")
    row["w_test_nominal"], row["w_test_suspect"] = pool.nominal("w-test"), pool.suspect("w-test")
    row["median_shift_px"] = float(np.median(np.concatenate(pool.shift))) if pool.shift else None
    if keep_scores:
        row["_scores"] = {m: (np.concatenate(pool.neg[m]), np.concatenate(pool.pos[m])) for m in methods}
    return row


def roc(neg: np.ndarray, pos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(false-alarm rate, detection rate) at every threshold, from the highest score down."""
    order = np.argsort(-np.concatenate([neg, pos]), kind="stable")
    is_pos = np.concatenate([np.zeros(len(neg)), np.ones(len(pos))])[order]
    tp, fp = np.cumsum(is_pos), np.cumsum(1 - is_pos)
    return np.concatenate([[0], fp / len(neg)]), np.concatenate([[0], tp / len(pos)])


def eligible_kinds(ds: Dataset) -> list[str]:
    return [kind for kind in ("point", "line") if any(g.k >= 3 for g in groups(ds, kind))]
