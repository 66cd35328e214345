"""Every observation of a dataset's point and line tracks tested alone (each kind on its own): the w-test of :mod:`numeric.measured.snooping` under a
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
from numeric.measured.snooping import POINT_PASSES, bonferroni, line_tests, point_tests
from numeric.measured.track_check import MIN_VIEWS, Group, chi2_dist, groups, norm_at_views

NOISE = ("mixture", "gaussian")


@dataclass(frozen=True)
class GroupTests:
    """The tests of one group of tracks seen in ``k`` views: the w-test statistics ``w`` (units of ``sigma^2``)
    and degrees of freedom ``d`` ``(N, k)``, each observation's ``log p_o``, the track's ``log p`` of the largest,
    its whole statistic ``chi2`` (units of ``sigma^2``) with ``dof``, and each observation's residual ``(N, k)``
    in px: the length of its correction onto the rank condition (a point's reprojection error at the triangulated
    point, :func:`numeric.measured.snooping.point_tests`; a segment's end points' correction,
    :func:`numeric.measured.snooping.line_tests`)."""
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
    """The global ``sigma^2``: the median of ``w_o / F_{d_o}^{-1}(1/2)`` over every tested observation (1 where
    there is none)."""
    z = np.concatenate([(w / chi2_dist.ppf(0.5, np.maximum(d, 1)))[d > 0] for w, d in zip(ws, ds_)])
    return float(np.median(z)) if len(z) else 1.0


def _image_levels(first, gs, m: int) -> np.ndarray:
    """Each image's relative level (geometric mean 1): the square root of the median over its observations of
    ``w_o / F_{d_o}^{-1}(1/2)`` at unit weights (``first``: each group's ``(w, d)``; gathered per image by
    :func:`numeric.measured.track_check.norm_at_views`), 1 for an image with fewer than 5 tested observations."""
    lev = np.ones(m)
    if first:
        at = [[] for _ in range(m)]
        for (w, d, *_), g in zip(first, gs):
            norm_at_views(at, g.views.ravel(), np.where(d > 0, w / chi2_dist.ppf(0.5, np.maximum(d, 1)), np.nan).ravel())
        for view, z in enumerate(at):
            if len(z) >= 5:
                lev[view] = np.sqrt(np.median(z))
        lev = lev / np.exp(np.mean(np.log(lev)))
    return lev


MIN_FIT = 200          # fewer tested statistics than this (line tracks of a short sequence): the Gaussian model


def _decided(tests: list, noise: str, model: ScaleMixture | None, sigma_px: float | None,
             image_scales: np.ndarray) -> tuple[list[GroupTests], NoiseLevels]:
    """Steps 2-3 of the module docstring on the whitened groups' ``(group, w, d, chi2, dof, residual_px)``."""
    s2 = sigma_px ** 2 if sigma_px is not None else _median_level([t[1] for t in tests], [t[2] for t in tests])
    if model is None:
        zs = np.concatenate([(t[1] / s2)[t[2] == 2] for t in tests]) if tests else np.zeros(0)
        model = fit(zs) if noise == "mixture" and len(zs) >= MIN_FIT else GAUSSIAN
    out = []
    for g, w, d, c, dof, res in tests:
        z = w / s2
        lo = model.logsf(z, d)
        out.append(GroupTests(g, z, d, lo, bonferroni(lo, d, dof), c / s2, dof, res))
    return out, NoiseLevels(float(np.sqrt(s2)), tuple(float(x) for x in image_scales), model)


def _kind_tests(kind: str, meas: np.ndarray, V, start: np.ndarray | None = None):
    """``(w, d, chi2, delta, dof)`` of tracks of ``kind``: :func:`numeric.measured.snooping.point_tests` (the last
    ``POINT_PASSES - 1`` passes from ``start``, or all from the data) with ``2k - 3`` degrees of freedom, or
    :func:`numeric.measured.snooping.line_tests` with ``2k - 4``."""
    k = meas.shape[1]
    if kind == "point":
        passes = POINT_PASSES if start is None else POINT_PASSES - 1
        return (*point_tests(meas, V, passes=passes, start=start), 2 * k - 3)
    return (*line_tests(meas, V), 2 * k - 4)


def tests_of(kind: str, gs: list[Group], m: int, noise: str = "mixture", model: ScaleMixture | None = None,
             sigma_px: float | None = None, image_scales=None) -> tuple[list[GroupTests], NoiseLevels]:
    """The observation tests of the groups ``gs`` of tracks of ``kind`` in a dataset of ``m`` views (module
    docstring); ``sigma_px``, ``image_scales`` and ``model`` given are used as they are (a re-check at an earlier
    run's noise model). Points: two passes of :func:`numeric.measured.snooping.point_tests` (the first, unweighted,
    gives the levels and the start of the second); lines: :func:`numeric.measured.snooping.line_tests` (one
    linearisation; each segment's residual the length of its end points' correction, px; ``2k - 4`` degrees of
    freedom)."""
    if kind == "point":
        first = [point_tests(g.meas, g.V, passes=1) for g in gs]        # one pass: the levels, and the start
    else:
        first = [line_tests(g.meas, g.V) for g in gs] if image_scales is None else [None] * len(gs)
    image_scales = np.asarray(_image_levels(first, gs, m) if image_scales is None else image_scales, float)
    tests = []
    for g, f in zip(gs, first):
        sv = image_scales[g.views]
        meas, V = weighted(g.meas, g.V, sv)
        start = (g.meas + f[3]) / sv[..., None] if kind == "point" else None
        w, d, c, delta, dof = _kind_tests(kind, meas, V, start)
        tests.append((g, w, d, c, dof, np.linalg.norm(delta, axis=-1) * sv))
    return _decided(tests, noise, model, sigma_px, image_scales)


def test_points(ds: Dataset, noise: str = "mixture", model: ScaleMixture | None = None,
                sigma_px: float | None = None, image_scales=None) -> tuple[list[GroupTests], NoiseLevels]:
    """:func:`tests_of` every point track of ``ds``."""
    return tests_of("point", groups(ds, "point"), ds.m, noise, model, sigma_px, image_scales)


def test_lines(ds: Dataset, noise: str = "mixture", model: ScaleMixture | None = None,
               sigma_px: float | None = None, image_scales=None) -> tuple[list[GroupTests], NoiseLevels]:
    """:func:`tests_of` every line track of ``ds`` (``k >= 3``), with the lines' own levels, sigma and mixture."""
    return tests_of("line", groups(ds, "line"), ds.m, noise, model, sigma_px, image_scales)


def without(t: GroupTests, idx: np.ndarray, drop: np.ndarray, levels: NoiseLevels) -> tuple[np.ndarray, np.ndarray]:
    """``(log p, chi2)`` of the tracks ``idx`` of ``t`` tested again without the observation at position ``drop``
    (the same noise levels and model): the remainder's test of one observation and its whole statistic (units of
    ``sigma^2``). Point tracks in 3 views leave a point in 2, tested by its one statistic; line tracks need 4 views
    to leave 3."""
    g = t.group
    if not len(idx):
        return np.zeros(0), np.zeros(0)
    order = np.array([[v for v in range(g.k) if v != j] for j in drop])
    rows = idx[:, None]
    V = g.V.gathered(rows, order)
    meas = g.meas[rows, order]
    sv = np.asarray(levels.image_scales)[g.views[rows, order]]
    meas, V = weighted(meas, V, sv)
    w, d, c, _, dof = _kind_tests(g.kind, meas, V)
    s2 = levels.sigma_px ** 2
    return bonferroni(levels.model.logsf(w / s2, d), d, dof), c / s2


SUSPECT_CANDIDATES = 8     # a longer track leaves out only its observations of the smallest p-values (cost linear in k)


def suspects(t: GroupTests, idx: np.ndarray, levels: NoiseLevels, alpha: float) -> tuple[np.ndarray, np.ndarray]:
    """For the tracks ``idx`` of ``t``: the position of the observation whose removal leaves the smallest whole
    statistic of the rest (each candidate left out and the rest refitted, as the whole-track test names its
    suspect), and whether the rest then passes the test of one observation at ``alpha``. Candidates: every
    observation, or in a track of more than ``SUSPECT_CANDIDATES`` views those of the smallest ``p_o``."""
    g = t.group
    if not len(idx):
        return np.zeros(0, int), np.zeros(0, bool)
    if g.k > SUSPECT_CANDIDATES:
        cand = np.argsort(np.where(t.d[idx] > 0, t.logp_obs[idx], np.inf), axis=1, kind="stable")
        cand = cand[:, :SUSPECT_CANDIDATES]
    else:
        cand = np.tile(np.arange(g.k), (len(idx), 1))
    c_n = cand.shape[1]
    logp, chi2 = without(t, np.tile(idx, c_n), cand.T.ravel(), levels)           # candidate-major
    chi2 = np.where(np.isfinite(chi2), chi2, np.inf).reshape(c_n, len(idx))
    best = np.argmin(chi2, axis=0)
    at = np.arange(len(idx))
    return cand[at, best], logp.reshape(c_n, len(idx))[best, at] >= np.log(alpha)


def observation_ids(ds: Dataset, g: Group) -> tuple[np.ndarray, np.ndarray]:
    """``(image_id, point2D_idx)`` ``(N, k)`` of a group's observations: COLMAP's IMAGE_ID and POINT2D_IDX, or for a
    dataset read from another layout (and for line tracks) ``-1`` and the corner's or segment's index in its view."""
    corner = (ds.point_tracks if g.kind == "point" else ds.line_tracks)[g.rows[:, None], g.views]
    origin = ds.origin or {}
    if "image_ids" not in origin or g.kind != "point":
        return np.full(g.views.shape, -1), corner
    iid = np.asarray(origin["image_ids"])[g.views]
    p2d = np.empty(g.views.shape, np.int64)
    for v in np.unique(g.views):
        at = g.views == v
        p2d[at] = np.asarray(origin["point2D_idx"][v])[corner[at]]
    return iid, p2d


LOG10 = np.log(10.0)
# per observation, parallel to a record's "views" and "images": COLMAP's IMAGE_ID and POINT2D_IDX (-1 and the
# corner's or segment's index for another layout), the residual (px), the w-test statistic (units of sigma^2), its degrees of
# freedom and p-value
OBSERVATION_FIELDS = ("image_ids", "point2D_idx", "residual_px", "w", "w_dof", "p_obs")


def records(ds: Dataset, kind: str, alpha: float, noise: str = "mixture", noise_from: dict | None = None,
            sigma_px: float | None = None) -> tuple[list[dict], dict, list[tuple]]:
    """Every track of ``kind`` (point, line) decided by the test of one observation: the track records of
    ``mvrank check --test observation`` (``score`` = ``-log10 p``, and per observation the
    ``OBSERVATION_FIELDS``), the summary of the kind (the noise model included, as a later re-check takes it back
    through ``noise_from``), and per record's track ``(views, flagged, suspect view)`` for the per-image counts.
    ``noise_from`` is an earlier summary's ``noise_model`` of the same kind (sigma, image scales and mixture)."""
    run = test_points if kind == "point" else test_lines
    if noise_from is not None:
        tests, levels = run(ds, noise, ScaleMixture.from_json(noise_from["mixture"]), float(noise_from["sigma_px"]),
                            noise_from["image_scales"])
    else:
        tests, levels = run(ds, noise, sigma_px=sigma_px)
    names = [ds.image_name(v) for v in range(ds.m)]
    ids = ds.point_ids if kind == "point" else ds.line_ids
    fewest = MIN_VIEWS[kind] + 1                               # views to leave one out and still test the rest
    out, per_track, flagged_n = [], [], 0
    for t in tests:
        g = t.group
        bad = t.logp < np.log(alpha)
        has = bad & (g.k >= fewest)
        j, fixed = np.zeros(len(bad), int), np.zeros(len(bad), bool)
        j[has], fixed[has] = suspects(t, np.flatnonzero(has), levels, alpha)
        flagged_n += int(bad.sum())
        iid, p2d = observation_ids(ds, g)
        idl = (ids[g.rows] if ids is not None else g.rows).tolist()
        cols = (iid.tolist(), p2d.tolist(), t.residual_px.tolist(), t.z.tolist(), t.d.tolist(),
                np.exp(t.logp_obs).tolist())
        score, p_t = (-t.logp / LOG10 + 0.0).tolist(), np.exp(t.logp).tolist()
        for n, (vs, row, chi) in enumerate(zip(g.views.tolist(), g.rows.tolist(), t.chi2.tolist())):
            s_ = vs[j[n]] if has[n] else None
            out.append({
                "kind": kind, "row": row, "id": idl[n], "views": vs, "images": [names[v] for v in vs],
                "score": score[n], "p": p_t[n], "chi2": chi, "dof": int(t.dof), "consistent": not bad[n],
                "suspect_view": s_, "suspect_image": names[s_] if s_ is not None else None,
                "consistent_without_suspect": bool(fixed[n]) if s_ is not None else None,
                **{key: c[n] for key, c in zip(OBSERVATION_FIELDS, cols)}})
            per_track.append((vs, bool(bad[n]), s_))
    total = len(ds.point_tracks if kind == "point" else ds.line_tracks)
    summary = {"tracks": total, "tested": len(out), "flagged": flagged_n, "untested": total - len(out),
               "sigma_px": levels.sigma_px,
               "sigma_source": "given" if sigma_px is not None or noise_from is not None else "estimated from the tracks",
               "test": "observation",
               "noise_model": {"sigma_px": levels.sigma_px, "image_scales": list(levels.image_scales),
                               "mixture": levels.model.to_json()}}
    return out, summary, per_track


def check(ds: Dataset, alpha: float = 0.01, noise_from: dict | None = None, sigma_px: float | None = None,
          noise: str = "uniform", line_noise_from: dict | None = None) -> dict:
    """:func:`numeric.measured.track_check.check_dataset` with the point tracks and the line tracks decided by the
    test of one observation (:func:`records`, each kind its own noise model; ``noise_from`` and
    ``line_noise_from`` an earlier run's); ``noise`` is the whole-track test's noise model, used only where a
    dataset has no line track to test."""
    from numeric.measured.track_check import check_dataset
    lines = records(ds, "line", alpha, noise_from=line_noise_from, sigma_px=sigma_px) if groups(ds, "line") else None
    return check_dataset(ds, sigma_px, alpha, noise, points=records(ds, "point", alpha, noise_from=noise_from,
                                                                    sigma_px=sigma_px), lines=lines)
