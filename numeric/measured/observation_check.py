"""Every observation of a dataset's point tracks tested alone: the w-test of :mod:`numeric.measured.snooping` under a
noise level per image and the scale mixture of :mod:`numeric.measured.residual_mixture`.

1. Each observation's ``w_o`` at unit weights; each image's level ``sigma_v^2`` is the median over its
   observations of ``w_o / F_{d_o}^{-1}(1/2)`` (a median: a minority of bad observations does not move it).
2. The tracks whitened by those levels relative to their geometric mean (``u / s_v`` with ``K`` scaled to match,
   :func:`numeric.measured.noise_model.weighted`), ``w_o`` again, and the global ``sigma^2`` the same median over
   all observations: ``z_o = w_o / sigma^2`` has, under the Gaussian model, the law chi^2 with ``d_o`` degrees.
3. The noise model: the scale mixture fitted to the ``z_o`` (``noise="mixture"``), or given (``model``, e.g. the one
   an earlier run recorded), or Gaussian (``noise="gaussian"``); each observation's p-value ``p_o`` under it and
   the track's ``p = min(1, n_o min_o p_o)`` (:func:`numeric.measured.snooping.bonferroni`).

The track's whole chi-square statistic under the same whitening is kept beside it (the second test).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from numeric.measured.dataset import Dataset
from numeric.measured.noise_model import weighted
from numeric.measured.residual_mixture import GAUSSIAN, ScaleMixture, fit
from numeric.measured.snooping import POINT_PASSES, bonferroni, point_tests
from numeric.measured.track_check import Group, chi2_dist, groups

NOISE = ("mixture", "gaussian")


@dataclass(frozen=True)
class GroupTests:
    """The tests of one group of tracks seen in ``k`` views: the w-test statistics ``w`` (units of ``sigma^2``)
    and degrees of freedom ``d`` ``(N, k)``, each observation's ``log p_o``, the track's ``log p`` of the largest,
    its whole statistic ``chi2`` (units of ``sigma^2``) with ``dof``, and each observation's residual ``(N, k)``
    in px: the length of its correction onto the rank condition (the reprojection error of the triangulated point,
    :func:`numeric.measured.snooping.point_tests`)."""
    group: Group
    z: np.ndarray
    d: np.ndarray
    logp_obs: np.ndarray
    logp: np.ndarray
    chi2: np.ndarray
    dof: int
    residual_px: np.ndarray


@dataclass(frozen=True)
class NoiseLevels:
    """``sigma`` (px, the geometric-mean level), each image's relative level ``image_scales`` (geometric mean 1)
    and the mixture the p-values are read from."""
    sigma_px: float
    image_scales: tuple
    model: ScaleMixture


def _median_level(ws, ds_) -> float:
    z = np.concatenate([(w / chi2_dist.ppf(0.5, np.maximum(d, 1)))[d > 0] for w, d in zip(ws, ds_)])
    return float(np.median(z)) if len(z) else 1.0


def test_points(ds: Dataset, noise: str = "mixture", model: ScaleMixture | None = None,
                sigma_px: float | None = None, image_scales=None) -> tuple[list[GroupTests], NoiseLevels]:
    """The observation tests of every point track (module docstring); ``sigma_px``, ``image_scales`` and
    ``model`` given are used as they are (a re-check at an earlier run's noise model)."""
    gs = groups(ds, "point")
    first = [point_tests(g.meas, g.V, passes=1) for g in gs]            # one pass: the levels, and the start
    if image_scales is None:
        lev = np.ones(ds.m)
        if first:
            w = np.concatenate([a[0].ravel() for a in first])
            d = np.concatenate([a[1].ravel() for a in first])
            v = np.concatenate([g.views.ravel() for g in gs])
            z = np.where(d > 0, w / chi2_dist.ppf(0.5, np.maximum(d, 1)), np.nan)
            ok = np.isfinite(z)
            order = np.argsort(v[ok], kind="stable")
            vs, zs = v[ok][order], z[ok][order]
            edge = np.searchsorted(vs, np.arange(ds.m + 1))
            for view in range(ds.m):
                if edge[view + 1] - edge[view] >= 5:
                    lev[view] = np.sqrt(np.median(zs[edge[view]:edge[view + 1]]))
            lev = lev / np.exp(np.mean(np.log(lev)))
        image_scales = lev
    image_scales = np.asarray(image_scales, float)
    tests = []
    for g, (_, _, _, delta0) in zip(gs, first):
        sv = image_scales[g.views]
        meas, V = weighted(g.meas, g.V, sv)
        w, d, c, delta = point_tests(meas, V, passes=POINT_PASSES - 1, start=(g.meas + delta0) / sv[..., None])
        tests.append((g, w, d, c, 2 * g.k - 3, np.linalg.norm(delta, axis=-1) * sv))
    s2 = sigma_px ** 2 if sigma_px is not None else _median_level([t[1] for t in tests], [t[2] for t in tests])
    if model is None:
        zs = np.concatenate([(t[1] / s2)[t[2] == 2] for t in tests]) if tests else np.zeros(0)
        model = fit(zs) if noise == "mixture" else GAUSSIAN
    out = []
    for g, w, d, c, dof, res in tests:
        z = w / s2
        lo = model.logsf(z, d)
        out.append(GroupTests(g, z, d, lo, bonferroni(lo, d, dof), c / s2, dof, res))
    return out, NoiseLevels(float(np.sqrt(s2)), tuple(float(x) for x in image_scales), model)


def without_suspects(t: GroupTests, idx: np.ndarray, drop: np.ndarray, levels: NoiseLevels) -> np.ndarray:
    """``log p`` of the tracks ``idx`` of ``t`` tested again without the observation at position ``drop`` (the
    same noise levels and model; tracks in 3 views leave a point in 2, tested by its one statistic)."""
    g = t.group
    if not len(idx):
        return np.zeros(0)
    order = np.array([[v for v in range(g.k) if v != j] for j in drop])
    rows = idx[:, None]
    V = g.V.gathered(rows, order)
    meas = g.meas[rows, order]
    sv = np.asarray(levels.image_scales)[g.views[rows, order]]
    meas, V = weighted(meas, V, sv)
    w, d, _, _ = point_tests(meas, V)
    z = w / levels.sigma_px ** 2
    return bonferroni(levels.model.logsf(z, d), d, 2 * (g.k - 1) - 3)


def observation_ids(ds: Dataset, g: Group) -> tuple[np.ndarray, np.ndarray]:
    """``(image_id, point2D_idx)`` ``(N, k)`` of a group's observations: COLMAP's IMAGE_ID and POINT2D_IDX, or for a
    dataset read from another layout ``-1`` and the corner's index in its view."""
    corner = ds.point_tracks[g.rows[:, None], g.views]
    origin = ds.origin or {}
    if "image_ids" not in origin:
        return np.full(g.views.shape, -1), corner
    iid = np.asarray(origin["image_ids"])[g.views]
    p2d = np.empty(g.views.shape, np.int64)
    for v in np.unique(g.views):
        at = g.views == v
        p2d[at] = np.asarray(origin["point2D_idx"][v])[corner[at]]
    return iid, p2d


LOG10 = np.log(10.0)
# per observation, parallel to a record's "views" and "images": COLMAP's IMAGE_ID and POINT2D_IDX (-1 and the
# corner's index for another layout), the residual (px), the w-test statistic (units of sigma^2), its degrees of
# freedom and p-value
OBSERVATION_FIELDS = ("image_ids", "point2D_idx", "residual_px", "w", "w_dof", "p_obs")


def point_records(ds: Dataset, alpha: float, noise: str = "mixture", noise_from: dict | None = None,
                  sigma_px: float | None = None) -> tuple[list[dict], dict, list[tuple]]:
    """Every point track decided by the test of one observation: the track records of ``mvrank check --test
    observation`` (``score`` = ``-log10 p``, and per observation the ``OBSERVATION_FIELDS``), the summary of the kind (the noise model included, as a later
    re-check takes it back through ``noise_from``), and per record's track ``(views, flagged)`` for the per-image
    counts. ``noise_from`` is an earlier summary's ``noise_model`` (sigma, image scales and mixture)."""
    if noise_from is not None:
        tests, levels = test_points(ds, noise, ScaleMixture.from_json(noise_from["mixture"]),
                                    float(noise_from["sigma_px"]), noise_from["image_scales"])
    else:
        tests, levels = test_points(ds, noise, sigma_px=sigma_px)
    names = [ds.image_name(v) for v in range(ds.m)]
    ids = ds.point_ids
    records, per_track, flagged_n = [], [], 0
    for t in tests:
        g = t.group
        bad = t.logp < np.log(alpha)
        j = np.argmin(np.where(t.d > 0, t.logp_obs, np.inf), axis=1)
        has = bad & (g.k > 2)
        fixed = np.zeros(len(bad), bool)
        fixed[has] = without_suspects(t, np.flatnonzero(has), j[has], levels) >= np.log(alpha)
        flagged_n += int(bad.sum())
        iid, p2d = observation_ids(ds, g)
        idl = (ids[g.rows] if ids is not None else g.rows).tolist()
        cols = (iid.tolist(), p2d.tolist(), t.residual_px.tolist(), t.z.tolist(), t.d.tolist(),
                np.exp(t.logp_obs).tolist())
        score, p_t = (-t.logp / LOG10 + 0.0).tolist(), np.exp(t.logp).tolist()
        for n, (vs, row, chi) in enumerate(zip(g.views.tolist(), g.rows.tolist(), t.chi2.tolist())):
            s_ = vs[j[n]] if has[n] else None
            records.append({
                "kind": "point", "row": row, "id": idl[n], "views": vs, "images": [names[v] for v in vs],
                "score": score[n], "p": p_t[n], "chi2": chi, "dof": int(t.dof), "consistent": not bad[n],
                "suspect_view": s_, "suspect_image": names[s_] if s_ is not None else None,
                "consistent_without_suspect": bool(fixed[n]) if s_ is not None else None,
                **{key: c[n] for key, c in zip(OBSERVATION_FIELDS, cols)}})
            per_track.append((vs, bool(bad[n]), s_))
    total = len(ds.point_tracks)
    summary = {"tracks": total, "tested": len(records), "flagged": flagged_n, "untested": total - len(records),
               "sigma_px": levels.sigma_px,
               "sigma_source": "given" if sigma_px is not None or noise_from is not None else "estimated from the tracks",
               "test": "observation",
               "noise_model": {"sigma_px": levels.sigma_px, "image_scales": list(levels.image_scales),
                               "mixture": levels.model.to_json()}}
    return records, summary, per_track


def check(ds: Dataset, alpha: float = 0.01, noise_from: dict | None = None, sigma_px: float | None = None,
          noise: str = "uniform") -> dict:
    """:func:`numeric.measured.track_check.check_dataset` with the point tracks decided by the test of one
    observation (:func:`point_records`; ``noise`` is the line tracks' noise model)."""
    from numeric.measured.track_check import check_dataset
    return check_dataset(ds, sigma_px, alpha, noise, points=point_records(ds, alpha, noise_from=noise_from,
                                                                          sigma_px=sigma_px))
