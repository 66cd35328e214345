"""``mvrank check DATASET``: every point and line track of a measured dataset against the rank conditions.

Each track seen in at least 2 views (points) or 3 views (lines) gets its multiple-view matrix in calibrated
coordinates (``M_p`` (16) in the form of :mod:`numeric.measured.track_scores`, ``M_l`` (23)) and the first-order rank
statistic ``chi^2`` (px^2) with ``D`` degrees of freedom (``2k - 3`` for a point in ``k`` views, ``2k - 4`` for a
line). Under the noise model (Gaussian, ``sigma`` px per image coordinate of a corner or a segment end point)
``chi^2 / sigma^2`` is chi-square with ``D`` degrees of freedom, so

* the **score** of a track is ``sqrt(chi^2 / D)``: the RMS pixel residual the rank condition leaves;
* a track is **consistent** at false-alarm rate ``alpha`` when ``chi^2 / sigma^2 <= F_D^{-1}(1 - alpha)``;
* ``sigma`` is given, or estimated per kind as ``median_t(chi^2_t / F_{D_t}^{-1}(1/2))``: each normalised
  statistic has median ``sigma^2`` under the model, and the median ignores a minority of mismatches;
* a flagged track's **suspect view** is the view whose removal leaves the smallest statistic (leave-one-out, any
  view, the reference included), with whether that removal makes it consistent; a point in 2 views or a line in 3
  has no suspect (one view fewer leaves no constraint).

``noise="image"`` (``--noise image``) replaces the one ``sigma`` per kind by ``sigma w`` per observation, ``w`` a
fitted relative level per image and, for segments, ``sqrt(L_ref / L)`` of its length (:mod:`numeric.measured.noise_model`);
scores are then in pixels at the level ``sigma``.

For lines the one-step linearisation depends on which view's plane carries ``L`` and overestimates in the upper
tail; where the decision depends on it (a value at reference 0 above the threshold) the statistic is the smallest
over the choice of reference view, which is the closest to the maximum-likelihood value (measured on synthetic tracks in
``tests/test_track_scores.py`` and on the real sequences in ``docs/realdata``). ``sigma`` is estimated from the
values at reference 0 (the median does not see the upper tail).
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from scipy.special import gammaincinv

from numeric.measured.dataset import Dataset
from numeric.measured.track_scores import TrackViews, point_view_residuals, rank_lines, rank_points


class _Chi2:
    """``scipy.stats.chi2.ppf`` without importing ``scipy.stats`` (0.7 s of a new process): the function scipy's
    ``chi2._ppf`` evaluates, ``2 gammaincinv(D / 2, p)`` (tests/test_colmap_models.py holds the two equal)."""

    @staticmethod
    def ppf(p, df):
        df = np.asarray(df)
        if np.ndim(p) == 0 and df.size > 64:          # many observations, few distinct degrees of freedom
            values, at = np.unique(df, return_inverse=True)
            return (2 * gammaincinv(values / 2, p))[at].reshape(df.shape)
        return 2 * gammaincinv(df / 2, p)


chi2_dist = _Chi2()

MIN_VIEWS = {"point": 2, "line": 3}
DEFAULT_FALSE_ALARM = 0.01


@dataclass
class Group:
    """Tracks of one kind seen in the same number ``k`` of views: their rows, views, measurements and cameras."""
    kind: str
    rows: np.ndarray       # (N,) rows of the match file
    views: np.ndarray      # (N, k) 0-based views, increasing
    meas: np.ndarray       # (N, k, 2) pixels or (N, k, 4) segments
    V: TrackViews

    @property
    def k(self) -> int:
        return self.views.shape[1]


def groups(ds: Dataset, kind: str, rows=None) -> list[Group]:
    """The dataset's tracks of ``kind`` with at least ``MIN_VIEWS`` views, grouped by their number of views.
    A distorted camera's observations carry their own ``K_obs`` (:meth:`~numeric.measured.dataset.Dataset.observation_cameras`)."""
    tracks = ds.point_tracks if kind == "point" else ds.line_tracks
    feats = ds.corners if kind == "point" else ds.segments
    rows = np.arange(len(tracks)) if rows is None else np.asarray(rows)
    sub = tracks[rows] >= 0
    seen = sub.sum(axis=1)
    K = np.array([c.K for c in ds.cameras])
    R = np.array([c.R for c in ds.cameras])
    t = np.array([c.t for c in ds.cameras])
    width = 2 if kind == "point" else 4
    flat = np.concatenate([f.reshape(-1, width) for f in feats]) if feats else np.zeros((0, width))
    off = np.concatenate([[0], np.cumsum([len(f) for f in feats])])
    out = []
    for k in sorted(set(seen.tolist())):
        if k < MIN_VIEWS[kind]:
            continue
        pick = np.flatnonzero(seen == k)
        sel = rows[pick]
        views = np.nonzero(sub[pick])[1].reshape(len(sel), k)           # row-major: each row's views increasing
        idx = tracks[sel[:, None], views]
        meas = flat[off[views] + idx]
        Ks, Kinv = ds.observation_cameras(views, idx) if kind == "point" else (K[views], None)
        out.append(Group(kind, sel, views, meas, TrackViews.from_world(Ks, R[views], t[views], Kinv)))
    return out


def statistic(kind: str, meas: np.ndarray, V: TrackViews, refine_above=None) -> tuple[np.ndarray, int]:
    """The default rank statistic (chi^2 in px^2, degrees of freedom) of tracks with the same number of views.

    For lines the one-step linearisation depends on which view carries ``L`` and mostly overestimates in the upper
    tail; the statistic is the smallest over the choice of reference view for the tracks whose value at reference
    0 exceeds ``refine_above`` (px^2; ``None``: every track), all those references in one batch."""
    if kind == "point":
        return rank_points(meas, V)
    n, k = meas.shape[:2]
    c, dof = rank_lines(meas, V)
    sel = np.arange(n) if refine_above is None else np.flatnonzero(~(c <= refine_above))
    if len(sel):
        orders = [[ref] + [v for v in range(k) if v != ref] for ref in range(1, k)]
        sub, Vs = meas[sel], V.rows(sel)
        cc, _ = rank_lines(np.concatenate([sub[:, o] for o in orders]), TrackViews.concat([Vs.reordered(o) for o in orders]))
        c[sel] = np.fmin(c[sel], np.fmin.reduce(cc.reshape(k - 1, len(sel)), axis=0))
    return c, dof


def decided(kind: str, meas: np.ndarray, V: TrackViews, sigma: float, alpha: float) -> tuple[np.ndarray, int]:
    """:func:`statistic` refined where the decision at ``sigma`` depends on it: the smallest over the references can
    only lower a value, so only the tracks that reference 0 puts above the threshold can change their verdict."""
    dof = 2 * meas.shape[1] - (3 if kind == "point" else 4)
    return statistic(kind, meas, V, float(threshold(dof, alpha)) * sigma ** 2)


def estimate_sigma(chi2: np.ndarray, dof: np.ndarray) -> float | None:
    """``sqrt(median(chi^2 / F_D^{-1}(1/2)))``: robust to a minority of mismatched tracks."""
    ok = np.isfinite(chi2)
    if not ok.any():
        return None
    return float(np.sqrt(np.median(chi2[ok] / chi2_dist.ppf(0.5, dof[ok]))))


def threshold(dof, alpha: float) -> np.ndarray:
    return chi2_dist.ppf(1 - alpha, dof)


SUSPECT_ALL_VIEWS = 12   # a point track in more views tries only its reference and the 11 views that fit worst


def suspects(g: Group, idx: np.ndarray, sigma: float, alpha: float) -> tuple[np.ndarray, np.ndarray]:
    """For the tracks ``idx`` of ``g`` (``k`` above the minimum): the 0-based view whose removal leaves the smallest
    statistic, and whether the track is consistent without it (every left-out view in one batch). A point track in
    more than ``SUSPECT_ALL_VIEWS`` views leaves out only its reference and the views with the largest
    :func:`numeric.measured.track_scores.point_view_residuals` (the cost is linear in ``k``, not quadratic)."""
    if not len(idx) or g.k <= MIN_VIEWS[g.kind]:
        return np.full(len(idx), -1), np.zeros(len(idx), bool)
    V, meas = g.V.rows(idx), g.meas[idx]
    if g.kind == "point" and g.k > SUSPECT_ALL_VIEWS:
        cand = np.argsort(-point_view_residuals(meas, V), axis=1, kind="stable")[:, :SUSPECT_ALL_VIEWS]
    else:
        cand = np.tile(np.arange(g.k), (len(idx), 1))
    rest = np.array([[v for v in range(g.k) if v != j] for j in range(g.k)])     # (k, k-1): the views without j
    keep = rest[cand]                                                             # (n, c, k-1)
    c_n = cand.shape[1]
    order = np.swapaxes(keep, 0, 1).reshape(-1, g.k - 1)                         # candidate-major, as before
    rows = np.tile(np.arange(len(idx)), c_n)
    c, dof = decided(g.kind, meas[rows[:, None], order], V.gathered(rows[:, None], order), sigma, alpha)
    loo = np.where(np.isfinite(c), c, np.inf).reshape(c_n, len(idx))
    best = np.argmin(loo, axis=0)
    ok = loo[best, np.arange(len(idx))] / sigma ** 2 <= threshold(dof, alpha)
    return g.views[idx, cand[np.arange(len(idx)), best]], ok


def reweighted(ds: Dataset, kind: str, gs: list[Group], noise: str) -> tuple[list[Group], np.ndarray]:
    """The groups under a noise model of :mod:`numeric.measured.noise_model` (``"uniform"``: as they are; ``"image"``:
    a relative sigma per image, and for segments per length) and the fitted per-image scales."""
    from numeric.measured.noise_model import fit_image_scales, length_weights, weighted
    if noise == "uniform" or not gs:
        return gs, np.ones(ds.m)
    base = length_weights(gs)[0] if kind == "line" else [np.ones(g.views.shape) for g in gs]
    s = fit_image_scales(ds.m, gs, base)
    out = []
    for g, b in zip(gs, base):
        meas, V = weighted(g.meas, g.V, b * s[g.views])
        out.append(Group(kind, g.rows, g.views, meas, V))
    return out, s


def check_dataset(ds: Dataset, sigma_px: float | None = None, alpha: float = DEFAULT_FALSE_ALARM,
                  noise: str = "uniform", points: tuple | None = None, lines: tuple | None = None) -> dict:
    """Every track's score, verdict and suspect view; the summary per kind and per image (module docstring).

    Each track record names the dataset's own identities: ``id`` (COLMAP: POINT3D_ID; VGG: the match file's row,
    as ``row``) and ``images`` (image names, parallel to ``views``). ``chi2`` is normalised by ``sigma^2`` (a
    chi-square value with ``dof`` degrees of freedom under the noise model), ``score`` is in pixels.

    ``points``, ``lines``: the tracks of that kind already decided by another test, as ``(records, summary,
    per-track (views, flagged, suspect view))`` (:func:`numeric.measured.observation_check.records`, the test of
    one observation: ``score`` is ``-log10 p``, each record carries its observations, the summary the noise
    model); a kind not given is decided here by the whole-track test."""
    t0 = time.perf_counter()
    tracks, summary = [], {}
    per_image = {"observations": np.zeros(ds.m, int), "flagged": np.zeros(ds.m, int), "suspect": np.zeros(ds.m, int)}
    norm_at = [[] for _ in range(ds.m)]
    names = [ds.image_name(v) for v in range(ds.m)]
    image_sigma = None
    test = "track" if points is None else points[1]["test"]
    if points is not None:
        recs, summary["points"], per_track = points
        tracks += recs
        for vs, bad, s_ in per_track:
            per_image["observations"][vs] += 1
            if bad:
                per_image["flagged"][vs] += 1
            if s_ is not None:
                per_image["suspect"][s_] += 1
        nm = summary["points"]["noise_model"]
        image_sigma = [nm["sigma_px"] * x for x in nm["image_scales"]]
    if lines is not None:
        tracks += lines[0]
        summary["lines"] = lines[1]
    for kind in ("point", "line"):
        if (points if kind == "point" else lines) is not None:
            continue
        total = len(ds.point_tracks if kind == "point" else ds.line_tracks)
        gs, scales = reweighted(ds, kind, groups(ds, kind), noise)
        stats = [statistic(kind, g.meas, g.V, refine_above=np.inf) for g in gs]     # reference 0 only
        chi = np.concatenate([c for c, _ in stats]) if stats else np.zeros(0)
        dof = np.concatenate([np.full(len(c), d) for c, d in stats]) if stats else np.zeros(0)
        sigma = sigma_px if sigma_px is not None else estimate_sigma(chi, dof)
        if kind == "point":
            for g, (c, d) in zip(gs, stats):
                z = c / chi2_dist.ppf(0.5, d)
                np.add.at(per_image["observations"], g.views.ravel(), 1)
                norm_at_views(norm_at, g.views.ravel(), np.repeat(z, g.k))
        if sigma:
            stats = [decided(kind, g.meas, g.V, sigma, alpha) for g in gs]
        flagged_n = 0
        ids = ds.point_ids if kind == "point" else ds.line_ids
        for g, (c, d) in zip(gs, stats):
            if sigma is None or sigma == 0:
                bad = ~np.isfinite(c) | (c > 0)
            else:
                bad = ~(c / sigma ** 2 <= threshold(d, alpha))
            sus, fixed = suspects(g, np.flatnonzero(bad), sigma or 1.0, alpha)
            sv, fx = np.full(len(c), -1), np.zeros(len(c), bool)
            sv[bad], fx[bad] = sus, fixed
            flagged_n += int(bad.sum())
            if kind == "point":
                np.add.at(per_image["flagged"], g.views[bad].ravel(), 1)
                np.add.at(per_image["suspect"], sv[sv >= 0], 1)
            scale = sigma ** 2 if sigma else 1.0
            fin = np.isfinite(c)
            score = np.sqrt(np.where(fin, c, 0.0) / d)
            chi2n = np.where(fin, c, 0.0) / scale
            idl = (ids[g.rows] if ids is not None else g.rows).tolist()
            for n, (row, vs, sc, ch, f, b, s_, x) in enumerate(zip(g.rows.tolist(), g.views.tolist(), score.tolist(),
                                                                   chi2n.tolist(), fin.tolist(), bad.tolist(),
                                                                   sv.tolist(), fx.tolist())):
                tracks.append({"kind": kind, "row": row, "id": idl[n], "views": vs, "images": [names[v] for v in vs],
                               "score": sc if f else None, "chi2": ch if f else None, "dof": int(d),
                               "consistent": not b, "suspect_view": s_ if s_ >= 0 else None,
                               "suspect_image": names[s_] if s_ >= 0 else None,
                               "consistent_without_suspect": x if s_ >= 0 else None})
        summary[kind + "s"] = {"tracks": total, "tested": int(len(chi)), "flagged": flagged_n,
                               "untested": int(total - len(chi)), "sigma_px": sigma,
                               "sigma_source": "given" if sigma_px is not None else "estimated from the tracks"}
        if noise != "uniform":
            summary[kind + "s"]["image_scales"] = [float(x) for x in scales]
    tracks.sort(key=lambda r: (r["kind"] != "point", r["row"]))
    images = [{"view": v, "image": names[v], "observations": int(per_image["observations"][v]),
               "flagged": int(per_image["flagged"][v]), "suspect": int(per_image["suspect"][v]),
               "sigma_px": (image_sigma[v] if image_sigma is not None else
                            float(np.sqrt(np.median(norm_at[v]))) if norm_at[v] else None)} for v in range(ds.m)]
    duplicates = (ds.origin or {}).get("duplicates") or []
    return {"dataset": ds.name, "source": ds.source, "views": ds.m, "false_alarm": alpha, "noise": noise,
            "test": test, **({"duplicates": duplicates} if duplicates else {}),
            "summary": {"sigma_px": sigma_px, **summary, "seconds": time.perf_counter() - t0},
            "notes": list(ds.notes), "images": images, "tracks": tracks}


def norm_at_views(acc: list[list], views: np.ndarray, z: np.ndarray) -> None:
    """Append each track's normalised statistic ``chi^2 / F_D^{-1}(1/2)`` (median ``sigma^2`` under the model) to
    the list of the view it was seen in: their median is that image's robust ``sigma^2`` (points only)."""
    ok = np.isfinite(z)
    order = np.argsort(views[ok], kind="stable")
    vs, zs = views[ok][order], z[ok][order]
    cuts = np.flatnonzero(np.diff(vs)) + 1
    for part_v, part_z in zip(np.split(vs, cuts), np.split(zs, cuts)):
        if len(part_v):
            acc[int(part_v[0])].extend(part_z.tolist())


HIGH_SHARE = 5          # a flagged share this many times the false-alarm rate is called out


def worst(res: dict, n: int = 10) -> list[dict]:
    """The flagged tracks with the largest score (the RMS pixel residual under the whole-track test, ``-log10 p``
    under the test of one observation, points and lines alike), infinite first."""
    flagged = [t for t in res["tracks"] if not t["consistent"]]
    return sorted(flagged, key=lambda t: (-np.inf if t["score"] is None else -t["score"], t["kind"], t["row"]))[:n]


def _suspect_text(t: dict) -> str:
    if t["suspect_view"] is None:
        return "no single view to blame (too few views to leave one out)"
    where = f"image {t['suspect_image']!r} (view {t['suspect_view']})"
    if t["consistent_without_suspect"]:
        return f"{where}: without it the track is consistent (drop that observation)"
    return (f"{where} fits worst, but without it the track is still flagged: more than one observation is off, "
            "likely a wrong track (drop the whole track)")


def render(res: dict, top: int = 10) -> str:
    s = res["summary"]
    alpha = res["false_alarm"]
    observation = res.get("test") == "observation"
    out = [f"{res['dataset']}: {res['views']} views; false-alarm rate {alpha:g} per track "
           + ("(the test of one observation: the largest w-test of the rank condition over the track against "
              "the Bonferroni bound, under a noise level per image and a scale mixture fitted to the residuals, "
              "points and lines each their own)" if observation else
              "(chi-square test of the rank condition under Gaussian pixel noise)")]
    out += [f"note: {n}" for n in res["notes"]]
    high = []
    for kind in ("points", "lines"):
        k = s[kind]
        if not k["tracks"]:
            continue
        sig = "-" if k["sigma_px"] is None else f"{k['sigma_px']:.3g} px ({k['sigma_source']})"
        share = k["flagged"] / max(k["tested"], 1)
        out.append(f"{kind}: {k['tracks']} tracks, {k['tested']} tested, {k['flagged']} flagged "
                   f"({100 * share:.1f} %), sigma {sig}"
                   + (f"; {k['untested']} in too few views to test" if k["untested"] else ""))
        if k["tested"] >= 100 and share > HIGH_SHARE * alpha:
            high.append((kind, share))
    sig_img = [i["sigma_px"] for i in res.get("images", []) if i["sigma_px"] is not None]
    if len(sig_img) > 1:
        out.append(f"sigma per image (points; robust, from the tracks each image is in): median "
                   f"{np.median(sig_img):.3g} px, from {min(sig_img):.3g} to {max(sig_img):.3g} px over "
                   f"{len(sig_img)} images")
    if observation:
        for kind in ("points", "lines"):
            if "noise_model" not in s[kind]:
                continue
            mix = s[kind]["noise_model"]["mixture"]
            out.append(f"noise model ({kind}): w / sigma^2 ~ " + " + ".join(
                f"{p:.3g} x {sc:.3g} chi^2" for p, sc in zip(mix["weights"], mix["scales"]))
                + (f" (fitted below {mix['fit_below']:.3g})" if mix["fit_below"] is not None else "")
                + (f"; bad observations {bad['weight']:.3g} x {bad['scale']:.3g} chi^2, not part of the null"
                   if (bad := mix.get("bad_observations")) else "")
                + f", sigma {s[kind]['noise_model']['sigma_px']:.3g} px times each image's level")
        high = [(kind, share) for kind, share in high if "noise_model" not in s[kind]]
    for kind, share in high:
        out.append(f"warning: {100 * share:.1f} % of the {kind} are flagged at a nominal {100 * alpha:g} %: the "
                   "residuals have a heavier tail than one Gaussian sigma (the median estimate) allows: noise that "
                   "differs from track to track, or many real mismatches (on the VGG sequences a noise level per "
                   "image and segment length, --noise image, does not remove it: docs/realdata/noise-models.md). "
                   "Give the noise level you trust (--sigma-px) or a smaller --false-alarm to flag fewer; the "
                   "worst tracks below are ranked by how far off they are either way")
    if not s["points"]["tracks"] and not s["lines"]["tracks"]:
        out.append("the dataset has no point or line tracks: nothing to test")
    out.append(f"checked in {s['seconds']:.2f} s")
    w = worst(res, top)
    if w:
        out.append(f"the {len(w)} flagged tracks with the largest score (score = "
                   + ("-log10 p of the track's test" if observation else
                      "RMS pixel residual left by the rank condition")
                   + "; id = the dataset's point id or match-file row):")
        for t in w:
            unit = "" if observation else " px"
            score = "inf" if t["score"] is None else f"{t['score']:.3g}{unit}"
            out.append(f"  {t['kind']} {t['id']}: {len(t['views'])} images, score {score}; suspect "
                       + _suspect_text(t))
    return "\n".join(out) + "\n"
