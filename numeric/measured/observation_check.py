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
from numeric.measured.snooping import bonferroni, observation_tests
from numeric.measured.track_check import Group, chi2_dist, groups
from numeric.measured.track_scores import rank_points

NOISE = ("mixture", "gaussian")


@dataclass(frozen=True)
class GroupTests:
    """The tests of one group of tracks seen in ``k`` views: the w-test statistics ``w`` (units of ``sigma^2``)
    and degrees of freedom ``d`` ``(N, k)``, each observation's ``log p_o``, the track's ``log p`` of the largest
    and its whole statistic ``chi2`` (units of ``sigma^2``) with ``dof``."""
    group: Group
    z: np.ndarray
    d: np.ndarray
    logp_obs: np.ndarray
    logp: np.ndarray
    chi2: np.ndarray
    dof: int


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
    if image_scales is None:
        first = [observation_tests("point", g.meas, g.V) for g in gs]
        lev = np.ones(ds.m)
        if first:
            w = np.concatenate([a[0].ravel() for a in first])
            d = np.concatenate([a[1].ravel() for a in first])
            v = np.concatenate([g.views.ravel() for g in gs])
            z = np.where(d > 0, w / chi2_dist.ppf(0.5, np.maximum(d, 1)), np.nan)
            for view in range(ds.m):
                at = (v == view) & np.isfinite(z)
                if at.sum() >= 5:
                    lev[view] = np.sqrt(np.median(z[at]))
            lev = lev / np.exp(np.mean(np.log(lev)))
        image_scales = lev
    image_scales = np.asarray(image_scales, float)
    tests = []
    for g in gs:
        meas, V = weighted(g.meas, g.V, image_scales[g.views])
        w, d = observation_tests("point", meas, V)
        c, dof = rank_points(meas, V)
        tests.append((g, w, d, c, dof))
    s2 = sigma_px ** 2 if sigma_px is not None else _median_level([t[1] for t in tests], [t[2] for t in tests])
    if model is None:
        zs = np.concatenate([(t[1] / s2)[t[2] == 2] for t in tests]) if tests else np.zeros(0)
        model = fit(zs) if noise == "mixture" else GAUSSIAN
    out = []
    for g, w, d, c, dof in tests:
        z = w / s2
        lo = model.logsf(z, d)
        out.append(GroupTests(g, z, d, lo, bonferroni(lo, d, dof), c / s2, dof))
    return out, NoiseLevels(float(np.sqrt(s2)), tuple(float(x) for x in image_scales), model)
