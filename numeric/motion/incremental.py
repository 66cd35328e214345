"""An incremental start for bundle adjustment on models of many views: every view posed, from the view graph.

What a practitioner's structure-from-motion does before bundle adjustment (Snavely, Seitz, Szeliski, "Photo
Tourism", 2006; Schoenberger, Frahm, "Structure-from-Motion Revisited", 2016), in its plainest form:

1. the **view graph**: ``W = S^T S`` with ``S`` the tracks-by-views visibility matrix, ``W_ab`` the point tracks
   views ``a`` and ``b`` share; the start pair is the pair sharing most (ties: the lowest views), posed by the robust
   normalised eight-point algorithm of :func:`numeric.motion.tracks.start`;
2. **triangulation** of every track seen in at least two posed views: the linear triangulation of its calibrated
   rays (the kernel of ``N_p`` of eq. (16) with the depths eliminated), kept when it is in front of every posed
   view that sees it and reprojects within ``REPROJECTION_SIGMAS`` robust sigmas;
3. **resection** of the unposed view that sees most triangulated points: the calibrated direct linear transform
   ``x ~ [R | t] X`` (12 unknowns, 2 rows per point) inside least median of squares over ``RESECTION_SAMPLES``
   six-point samples (seeded ``default_rng([RESECTION_SEED, view])``), ``R`` the nearest rotation of the fit
   (its scale divided out), then Gauss-Newton on the pixel reprojection error of the inliers; back to 2;
4. once no view can be added, every track triangulated again from every posed view that sees it, kept within
   ``FINAL_LOOSENESS`` times the threshold: the start of bundle adjustment, whose Huber loss bounds what a
   mismatched track can do, gets nearly every track (adding views one by one accumulates drift, measured 6.9 deg
   median rotation error on 177 views, which the strict threshold would turn into rejected tracks).

Views that never see ``MIN_RESECTION`` triangulated points stay unposed (reported). The result is a
:class:`numeric.motion.tracks.Factorization` in the reference view's frame, as Algorithm 1 returns one.
"""
from __future__ import annotations

import time

import numpy as np

from numeric.motion import tracks as rf
from numeric.motion.lm import rodrigues
from numeric.motion.observations import Observations, start_pair, visibility

MIN_RESECTION = 6
RESECTION_SAMPLES = 200
RESECTION_SEED = 2016
REPROJECTION_SIGMAS = 4.0
MIN_SIGMA_PX = 0.5              # the inlier threshold's floor in pixels (a model's noise estimate can be tiny)
GAUSS_NEWTON_STEPS = 10
FINAL_LOOSENESS = 10.0          # the last triangulation, for bundle adjustment, keeps points within 10x the threshold


def _project(R, t, K, X):
    q = (X @ R.T + t) @ K.T
    with np.errstate(all="ignore"):
        return q[:, :2] / q[:, 2:], q[:, 2]


def triangulate(rays: list[np.ndarray], Ps: list[np.ndarray]) -> np.ndarray:
    """The linear triangulation of one track from its calibrated rays ``x`` (z = 1) and poses ``[R | t]``."""
    A = np.concatenate([np.stack([x[0] * P[2] - P[0], x[1] * P[2] - P[1]]) for x, P in zip(rays, Ps)])
    Xh = np.linalg.svd(A)[2][-1]
    return Xh[:3] / Xh[3] if abs(Xh[3]) > 1e-12 * np.linalg.norm(Xh) else np.full(3, np.nan)


def _dlt_pose(x: np.ndarray, X: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """``[R | t]`` from calibrated rays ``x`` (n, 2) of world points ``X`` (n, 3), n >= 6."""
    n = len(x)
    Xh = np.column_stack([X, np.ones(n)])
    A = np.zeros((2 * n, 12))
    A[0::2, 0:4], A[0::2, 8:12] = Xh, -x[:, :1] * Xh
    A[1::2, 4:8], A[1::2, 8:12] = Xh, -x[:, 1:2] * Xh
    P = np.linalg.svd(A)[2][-1].reshape(3, 4)
    U, s, Vt = np.linalg.svd(P[:, :3])
    if not s[0] > 0:
        return None
    R = U @ Vt
    scale = np.mean(s)
    if np.linalg.det(R) < 0:
        R, scale = -R, -scale
    t = P[:, 3] / scale
    if np.median((X @ R.T + t)[:, 2]) < 0:
        return None
    return R, t


def _refine_pose(R, t, K, X, u, steps: int = GAUSS_NEWTON_STEPS):
    """Gauss-Newton on ``sum |pi(K (R X + t)) - u|^2`` over the pose (a rotation increment on the left)."""
    for _ in range(steps):
        Xc = X @ R.T + t
        q = Xc @ K.T
        p = q[:, :2] / q[:, 2:]
        r = (p - u).ravel()
        dq = (K[None, :2, :] - p[:, :, None] * K[None, 2:3, :]) / q[:, 2:, None]         # d p / d Xc (n, 2, 3)
        skew = np.zeros((len(X), 3, 3))
        skew[:, 0, 1], skew[:, 0, 2], skew[:, 1, 2] = -Xc[:, 2], Xc[:, 1], -Xc[:, 0]
        skew = skew - np.swapaxes(skew, 1, 2)                                           # hat(Xc)
        J = np.concatenate([dq @ -skew, dq], axis=2).reshape(-1, 6)
        try:
            d = np.linalg.lstsq(J, -r, rcond=None)[0]
        except np.linalg.LinAlgError:
            break
        R, t = rodrigues(d[:3]) @ R, rodrigues(d[:3]) @ t + d[3:]
        if np.linalg.norm(d) < 1e-12:
            break
    return R, t


def resect(obs: Observations, v: int, js: np.ndarray, X: np.ndarray, thr_px: float):
    """Pose of view ``v`` from the triangulated points ``X`` of its tracks ``js``; the inlier mask (or None)."""
    x = np.array([obs.points[j][v][:2] for j in js])
    u = np.array([obs.pixels[j][v] for j in js])
    K = obs.K[v]
    rng = np.random.default_rng([RESECTION_SEED, v])
    best = None
    for _ in range(RESECTION_SAMPLES if len(js) > MIN_RESECTION else 1):
        pick = rng.choice(len(js), MIN_RESECTION, replace=False) if len(js) > MIN_RESECTION else np.arange(len(js))
        pose = _dlt_pose(x[pick], X[pick])
        if pose is None:
            continue
        p, z = _project(*pose, K, X)
        e = np.where(z > 0, np.linalg.norm(p - u, axis=1), np.inf)
        med = float(np.median(e))
        if best is None or med < best[0]:
            best = (med, pose)
    if best is None:
        return None
    R, t = best[1]
    for _ in range(3):
        p, z = _project(R, t, K, X)
        e = np.where(z > 0, np.linalg.norm(p - u, axis=1), np.inf)
        inl = e <= max(REPROJECTION_SIGMAS * 1.4826 * np.median(e), thr_px)
        if inl.sum() < MIN_RESECTION:
            return None
        R, t = _refine_pose(R, t, K, X[inl], u[inl])
    return R, t, inl


def incremental(obs: Observations, reference: int, sigma_px: float) -> rf.Factorization:
    """Every view posed from the view graph (module docstring), in the reference view's frame."""
    t0 = time.perf_counter()
    S = visibility(obs)
    a, b, n = start_pair(S)
    R0, T0, rejected = rf.start(obs, a, b)
    m = obs.m
    R, T = np.full((m, 3, 3), np.nan), np.full((m, 3), np.nan)
    R[a], T[a], R[b], T[b] = np.eye(3), np.zeros(3), R0, T0
    posed = np.zeros(m, bool)
    posed[[a, b]] = True
    X = np.full((len(obs.points), 3), np.nan)
    bad = np.zeros(len(obs.points), bool)
    bad[rejected] = True
    thr = max(REPROJECTION_SIGMAS * sigma_px, MIN_SIGMA_PX * REPROJECTION_SIGMAS)

    def triangulate_new():
        todo = np.flatnonzero(np.isnan(X[:, 0]) & ~bad & (S[:, posed].sum(axis=1) >= 2))
        for j in todo:
            vs = [v for v in obs.points[j] if posed[v]]
            Xj = triangulate([obs.points[j][v] for v in vs], [np.column_stack([R[v], T[v]]) for v in vs])
            if not np.isfinite(Xj).all():
                continue
            ok = True
            for v in vs:
                p, z = _project(R[v], T[v], obs.K[v], Xj[None])
                if not (z[0] > 0 and np.linalg.norm(p[0] - obs.pixels[j][v]) <= thr):
                    ok = False
                    break
            if ok:
                X[j] = Xj
    triangulate_new()
    unposed_reason = {}
    while not posed.all():
        has = np.isfinite(X[:, 0])
        counts = (S[has][:, ~posed]).sum(axis=0)
        cand = np.flatnonzero(~posed)
        order = cand[np.argsort(-counts, kind="stable")]
        added = False
        for v in order:
            js = np.flatnonzero(has & S[:, v])
            if len(js) < MIN_RESECTION:
                unposed_reason[int(v)] = f"sees {len(js)} triangulated point tracks (needs {MIN_RESECTION})"
                continue
            out = resect(obs, int(v), js, X[js], thr)
            if out is None:
                unposed_reason[int(v)] = "no consistent pose from its triangulated tracks"
                continue
            R[v], T[v], _ = out
            posed[v] = True
            unposed_reason.pop(int(v), None)
            added = True
            break
        if not added:
            break
        triangulate_new()
    X[:] = np.nan                  # the start of bundle adjustment: every track, a loose threshold (its loss is robust)
    thr *= FINAL_LOOSENESS
    triangulate_new()
    if not posed[reference]:
        raise rf.ReconstructionError(f"the reference view {reference} could not be posed "
                                     f"({unposed_reason.get(reference, 'not connected')})")
    Rr, Tr = R[reference], T[reference]
    Rs = np.einsum("vij,kj->vik", R, Rr)
    Ts = T - np.einsum("vij,j->vi", Rs, Tr)
    scale = np.nanmax(np.linalg.norm(Ts, axis=1))
    Ts, Xr = Ts / scale, (X @ Rr.T + Tr) / scale
    f = rf.Factorization(reference, (a, b), Rs, Ts, Xr, np.zeros((0, 3)), np.zeros((0, 3)), 0, 0.0, True,
                         np.flatnonzero(bad | np.isnan(X[:, 0])).tolist(), [], 0, sigma_px,
                         time.perf_counter() - t0)
    f.unposed = unposed_reason
    return f
