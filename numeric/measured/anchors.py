"""What a COLMAP user runs instead of ``mvrank check``: reprojection filters on the model's own cameras.

* :func:`refit_residuals` -- the re-fitted reprojection filter: each track re-triangulated by maximum likelihood
  through the full camera model with the model's cameras held (:func:`numeric.measured.image_gold.gold_image_points`),
  then each observation's reprojection error (px); COLMAP's filter flags an observation above ``FILTER_PX``
  (the mapper's default ``filter_max_reproj_error``, 4 px) and a track with any such observation.
* :func:`bundle_adjusted_residuals` -- pycolmap's bundle adjustment of the whole model (poses, points; COLMAP's
  default options, intrinsics held) followed by the same errors at its optimum.

Both return, per track of a :class:`~numeric.measured.dataset.Dataset` (keyed by its POINT3D_ID), the largest
error (the track's score, px) and the view where it is (the suspect).
"""
from __future__ import annotations

import numpy as np

from numeric.measured.camera_models import project
from numeric.measured.dataset import Dataset
from numeric.measured.track_check import groups

FILTER_PX = 4.0


def reprojection_errors(ds: Dataset, views: np.ndarray, meas: np.ndarray, X: np.ndarray, cams: list) -> np.ndarray:
    """``(N, k)`` px: ``|pi_v(R_v X + t_v) - u|`` of every observation (``inf`` behind the camera)."""
    R = np.array([c.R for c in ds.cameras])
    t = np.array([c.t for c in ds.cameras])
    xc = (R[views] @ X[:, None, :, None])[..., 0] + t[views]
    xn = xc[..., :2] / xc[..., 2:]
    p = np.empty_like(meas)
    for v in np.unique(views):
        at = views == v
        p[at] = project(cams[v], xn[at])
    e = np.linalg.norm(p - meas, axis=-1)
    return np.where(xc[..., 2] > 0, e, np.inf)


def _per_track(ds: Dataset, points: dict | None) -> dict:
    from numeric.measured.image_gold import cameras_of, gold_image_points
    cams = cameras_of(ds)
    ids, score, suspect, chi2, dof = [], [], [], [], []
    for g in groups(ds, "point"):
        if points is None:
            c, X = gold_image_points(ds, g, cams)
        else:
            X = np.array([points[int(i)] for i in ds.point_ids[g.rows]], float).reshape(-1, 3)
            c = np.full(len(X), np.nan)
        e = reprojection_errors(ds, g.views, g.meas, X, cams)
        e = np.where(np.isfinite(e), e, np.inf)
        j = np.argmax(e, axis=1)
        ids.append(ds.point_ids[g.rows])
        score.append(e[np.arange(len(e)), j])
        suspect.append(g.views[np.arange(len(e)), j])
        chi2.append(c)
        dof.append(np.full(len(c), 2 * g.k - 3))
    cat = (lambda a, dt: np.concatenate(a).astype(dt) if a else np.zeros(0, dt))
    return {"ids": cat(ids, np.int64), "score": cat(score, float), "suspect_view": cat(suspect, int),
            "chi2": cat(chi2, float), "dof": cat(dof, int)}


def refit_residuals(ds: Dataset) -> dict:
    """The re-fitted reprojection filter's per-track record (module docstring; ``chi2`` the ML triangulation's
    sum of squared errors, px^2, with ``dof = 2k - 3``: the chi-square gold standard)."""
    return _per_track(ds, None)


def bundle_adjusted_residuals(r) -> dict:
    """pycolmap's bundle adjustment of a copy of the reconstruction ``r``, then the largest reprojection error of
    each track at its optimum (the per-track record)."""
    import pycolmap

    from numeric.measured.colmap_model import from_reconstruction
    ba = pycolmap.Reconstruction(r)
    opts = pycolmap.BundleAdjustmentOptions()
    opts.refine_focal_length = False
    opts.refine_principal_point = False
    opts.refine_extra_params = False
    opts.print_summary = False
    pycolmap.bundle_adjustment(ba, opts)
    ds = from_reconstruction(ba, "bundle-adjusted")
    points = {int(p): np.asarray(ba.points3D[p].xyz, float) for p in ba.point3D_ids()}
    return _per_track(ds, points)
