"""Incremental structure from motion from the view graph: every view that the graph connects posed, by pycolmap's
robust estimators, with bundle adjustment as views are added.

What a practitioner's structure-from-motion does before its last bundle adjustment (Snavely, Seitz, Szeliski,
"Photo Tourism", 2006; Schoenberger, Frahm, "Structure-from-Motion Revisited", 2016), on the tracks of a dataset:

1. **View graph**: ``W = S^T S`` with ``S`` the tracks-by-views visibility, ``W_ab`` the point tracks views ``a``
   and ``b`` share.
2. **Initial pair**: of the ``INIT_CANDIDATES`` pairs sharing most tracks, each pair's essential matrix by
   pycolmap's LO-RANSAC (:func:`pycolmap.estimate_essential_matrix`, inlier threshold the threshold below) and its
   homography; a pair qualifies with at least ``INIT_MIN_INLIERS`` essential inliers, a homography explaining at
   most ``MAX_H_RATIO`` of them (a rotation or a plane only) and a median ray angle (the parallax of the inliers'
   calibrated rays after the rotation, ``angle(x_a, R^T x_b)``) of at least ``INIT_MIN_ANGLE_DEG``; of the
   qualifying pairs, the one with most inliers times ``min(1, angle / INIT_GOOD_ANGLE_DEG)``. With no pair
   qualifying, the angle bound is dropped, then the homography bound.
3. **Triangulation** of a track seen in two posed views: :func:`pycolmap.estimate_triangulation` (RANSAC over its
   posed observations, reprojection error at the threshold, triangulation angle at least ``MIN_TRI_ANGLE_DEG``);
   its inliers are the observations in use. An observation of a triangulated track in a view posed later is used when it
   reprojects within the threshold in front of the camera.
4. **Next view**: the unposed view that sees most triangulated tracks, posed by pycolmap's LO-RANSAC absolute pose
   with its refinement (:func:`pycolmap.estimate_and_refine_absolute_pose`, inlier threshold ``thr``, at least
   ``MIN_RESECTION`` inliers); a view that cannot be posed is passed over with its reason and tried again after
   the next view.
5. **Bundle adjustment** by pycolmap (Ceres; Huber loss at ``HUBER_K`` sigma, intrinsics fixed): global after
   every view up to ``BA_EVERY_UNTIL`` posed views, then whenever the posed views grew by ``BA_GROWTH``; local
   otherwise (the new view and the ``LOCAL_VIEWS`` posed views sharing most of its tracks, with the points they see;
   the views outside that see those points fixed). After each, observations reprojecting beyond the threshold
   leave their track, observations within it rejoin, and the tracks left with fewer than two are triangulated
   again.

While views are added the threshold is ``LOOSE thr`` (a drifting chain keeps the observations that pull it back,
the Huber loss bounding their weight); at the end ``thr = max(REPROJECTION_SIGMAS sigma, MIN_THRESHOLD_PX)``
(COLMAP's mapper filters at 4 px), the filter, rejoin and re-triangulation at it. No bundle adjustment follows the
last view: that is the method ``bundle-adjustment`` (:mod:`numeric.motion.tracks_bundle`, and pycolmap's beside it,
from this start). The result is a :class:`numeric.motion.tracks.Factorization` in the reference view's frame; the
observations left out of kept tracks are its ``excluded``, the views not posed its ``unposed`` with the reason.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from numeric.motion import tracks as rf
from numeric.motion.observations import Observations, visibility

INIT_CANDIDATES = 300
INIT_MIN_INLIERS = 30
INIT_MIN_ANGLE_DEG = 2.0
INIT_GOOD_ANGLE_DEG = 16.0
MAX_H_RATIO = 0.8
MIN_TRI_ANGLE_DEG = 1.0
MIN_RESECTION = 12
REPROJECTION_SIGMAS = 4.0
MIN_THRESHOLD_PX = 4.0
BA_EVERY_UNTIL = 10
BA_GROWTH = 1.1
LOCAL_VIEWS = 10
LOOSE = 4.0
LOCAL_ITERATIONS = 25
PYCOLMAP_MAX_ITERATIONS = 2000   # the anchor's cap, far enough for Ceres' own tolerances to decide
RANSAC_SEED = 2016
RANSAC_MIN_TRIALS = 100     # then as many as the inlier ratio asks for at confidence 0.9999 (pycolmap's rule)


def _project(R, t, K, X):
    """Pixels and depths of the points ``X`` (n, 3) in the camera ``K [R | t]``."""
    q = (X @ R.T + t) @ K.T
    with np.errstate(all="ignore"):
        return q[:, :2] / q[:, 2:], q[:, 2]


def triangulate(rays: list[np.ndarray], Ps: list[np.ndarray]) -> np.ndarray:
    """The linear triangulation of one track from its calibrated rays ``x`` (z = 1) and poses ``[R | t]``: the
    kernel of the stacked rows ``x_1 P^3 - P^1``, ``x_2 P^3 - P^2`` (the depths of eq. (16) eliminated)."""
    A = np.concatenate([np.stack([x[0] * P[2] - P[0], x[1] * P[2] - P[1]]) for x, P in zip(rays, Ps)])
    Xh = np.linalg.svd(A)[2][-1]
    return Xh[:3] / Xh[3] if abs(Xh[3]) > 1e-12 * np.linalg.norm(Xh) else np.full(3, np.nan)


@dataclass(frozen=True)
class Pair:
    """A candidate initial pair: views, shared tracks, essential inliers, the homography's share of them, the median
    ray angle (degrees), and the pose ``x_b ~ R x_a + t`` (None where the estimate failed)."""
    a: int
    b: int
    shared: int
    inliers: int
    h_ratio: float
    angle_deg: float
    R: np.ndarray | None
    t: np.ndarray | None

    def qualifies(self, angle: bool = True, homography: bool = True) -> bool:
        return (self.R is not None and self.inliers >= INIT_MIN_INLIERS
                and (not angle or self.angle_deg >= INIT_MIN_ANGLE_DEG)
                and (not homography or self.h_ratio <= MAX_H_RATIO))

    @property
    def score(self) -> float:
        return self.inliers * min(1.0, self.angle_deg / INIT_GOOD_ANGLE_DEG)


class _Cameras:
    """pycolmap cameras for the views, and each view's pixels in their coordinates: ``PINHOLE`` from ``K`` where
    ``K`` has no skew (the pixels themselves), otherwise ``f_0 K^{-1} u`` with ``f_0`` the mean focal length."""

    def __init__(self, obs: Observations):
        import pycolmap
        self.K, self.cams, self.native = [], [], []
        for K in obs.K:
            K = np.asarray(K, float)
            native = abs(K[0, 1]) <= 1e-9 * abs(K[0, 0])
            Kc = K if native else np.diag([(K[0, 0] + K[1, 1]) / 2] * 2 + [1.0])
            w, h = (int(np.ceil(2 * Kc[0, 2] + 1)), int(np.ceil(2 * Kc[1, 2] + 1))) if native else \
                (int(4 * Kc[0, 0]), int(4 * Kc[0, 0]))
            self.cams.append(pycolmap.Camera(model="PINHOLE", width=max(w, 2), height=max(h, 2),
                                             params=[Kc[0, 0], Kc[1, 1], Kc[0, 2], Kc[1, 2]]))
            self.K.append(Kc)
            self.native.append(native)

    def pixels(self, v: int, u: np.ndarray, x: np.ndarray) -> np.ndarray:
        return u if self.native[v] else self.K[v][0, 0] * x[..., :2]


def _rigid(R, t):
    import pycolmap
    return pycolmap.Rigid3d(pycolmap.Rotation3d(np.asarray(R, float)), np.asarray(t, float))


def _ransac(thr_px: float):
    import pycolmap
    o = pycolmap.RANSACOptions()
    o.max_error, o.random_seed, o.num_threads = float(thr_px), RANSAC_SEED, 1
    o.min_num_trials = RANSAC_MIN_TRIALS
    return o


class IncrementalState:
    """Poses (world = the initial pair's first view), points, and the flat observations with their use."""

    def __init__(self, obs: Observations, thr: float):
        self.obs, self.m, self.thr = obs, obs.m, thr
        self.cams = _Cameras(obs)
        ov, oj, ou, ox = [], [], [], []
        for j, (pv, xv) in enumerate(zip(obs.pixels, obs.points)):
            for v, u in pv.items():
                ov.append(v), oj.append(j), ou.append(self.cams.pixels(v, np.asarray(u, float), xv[v]))
                ox.append(np.asarray(xv[v], float)[:2])
        self.ov, self.oj = np.array(ov, int), np.array(oj, int)
        self.ou, self.ox = np.array(ou, float).reshape(-1, 2), np.array(ox, float).reshape(-1, 2)
        counts = np.bincount(self.oj, minlength=len(obs.points))
        self.by_track = np.split(np.argsort(self.oj, kind="stable"), np.cumsum(counts)[:-1])
        self.by_view = [np.flatnonzero(self.ov == v) for v in range(self.m)]
        self.use = np.zeros(len(self.ov), bool)
        self.R, self.t = np.full((self.m, 3, 3), np.nan), np.full((self.m, 3), np.nan)
        self.posed = np.zeros(self.m, bool)
        self.X = np.full((len(obs.points), 3), np.nan)
        self.Kc = np.array(self.cams.K)

    def reprojection(self, idx: np.ndarray) -> np.ndarray:
        """Reprojection error (px) of the observations ``idx`` (inf behind the camera or for a missing point)."""
        v, j = self.ov[idx], self.oj[idx]
        Xc = np.einsum("nij,nj->ni", self.R[v], self.X[j]) + self.t[v]
        q = np.einsum("nij,nj->ni", self.Kc[v], Xc)
        with np.errstate(all="ignore"):
            e = np.linalg.norm(q[:, :2] / q[:, 2:] - self.ou[idx], axis=1)
        return np.where((Xc[:, 2] > 0) & np.isfinite(e), e, np.inf)

    def triangulate(self, tracks) -> int:
        """Triangulate the given untriangulated tracks from their posed observations (step 3); the number made."""
        import pycolmap
        opts = pycolmap.EstimateTriangulationOptions()
        opts.min_tri_angle = np.radians(MIN_TRI_ANGLE_DEG)
        opts.residual_type = pycolmap.TriangulationResidualType.REPROJECTION_ERROR
        opts.ransac.max_error, opts.ransac.random_seed = self.thr, RANSAC_SEED
        made = 0
        for j in tracks:
            if np.isfinite(self.X[j, 0]):
                continue
            idx = self.by_track[j][self.posed[self.ov[self.by_track[j]]]]
            if len(idx) < 2:
                continue
            vs = self.ov[idx]
            res = pycolmap.estimate_triangulation(self.ou[idx], [_rigid(self.R[v], self.t[v]) for v in vs],
                                                  [self.cams.cams[v] for v in vs], opts)
            if res is None:
                continue
            inl = np.asarray(res["inliers"], bool)
            if inl.sum() < 2:
                continue
            self.X[j] = np.asarray(res["xyz"], float).ravel()
            self.use[idx] = inl
            made += 1
        return made

    def complete(self, v: int) -> None:
        """Use the observations of the newly posed view ``v`` of triangulated tracks that reproject within thr."""
        idx = self.by_view[v]
        idx = idx[np.isfinite(self.X[self.oj[idx], 0])]
        self.use[idx] = self.reprojection(idx) <= self.thr

    def readmit(self) -> None:
        """Use every observation of a triangulated track in a posed view that reprojects within thr."""
        idx = np.flatnonzero(~self.use & self.posed[self.ov] & np.isfinite(self.X[self.oj, 0]))
        self.use[idx[self.reprojection(idx) <= self.thr]] = True

    def filter(self) -> list[int]:
        """Observations beyond thr leave their tracks; tracks left with fewer than two are untriangulated (their
        rows returned, to be triangulated again)."""
        idx = np.flatnonzero(self.use)
        self.use[idx[self.reprojection(idx) > self.thr]] = False
        n = np.bincount(self.oj[self.use], minlength=len(self.X))
        lost = np.flatnonzero(np.isfinite(self.X[:, 0]) & (n < 2))
        self.X[lost] = np.nan
        self.use[np.isin(self.oj, lost)] = False
        return lost.tolist()

    def seen_triangulated(self) -> np.ndarray:
        """Per view, the triangulated tracks it sees."""
        has = np.isfinite(self.X[self.oj, 0])
        return np.bincount(self.ov[has], minlength=self.m)


def reconstruction(st: IncrementalState):
    """The posed views, triangulated points and used observations as a ``pycolmap.Reconstruction`` (image id
    ``v + 1``, camera id ``v + 1``, point id ``j + 1``; each image's points2D its observations in flat order)."""
    import pycolmap
    r = pycolmap.Reconstruction()
    slot = np.zeros(len(st.ov), int)
    for v in np.flatnonzero(st.posed):
        cam = pycolmap.Camera(st.cams.cams[v].todict())
        cam.camera_id = int(v) + 1
        r.add_camera_with_trivial_rig(cam)
        idx = st.by_view[v]
        slot[idx] = np.arange(len(idx))
        im = pycolmap.Image(name=f"view{v:04d}", camera_id=int(v) + 1, image_id=int(v) + 1)
        im.points2D = pycolmap.Point2DList([pycolmap.Point2D(u) for u in st.ou[idx]])
        r.add_image_with_trivial_frame(im, _rigid(st.R[v], st.t[v]))
    ok = st.use & st.posed[st.ov] & np.isfinite(st.X[st.oj, 0])
    order = np.flatnonzero(ok)
    for j, group in zip(*_groups(st.oj[order], order)):
        if len(group) < 2:
            continue
        track = pycolmap.Track()
        for i in group:
            track.add_element(int(st.ov[i]) + 1, int(slot[i]))
        p = pycolmap.Point3D()
        p.xyz, p.track = st.X[j], track
        r.add_point3D_with_id(int(j) + 1, p)
    return r


def _groups(keys: np.ndarray, items: np.ndarray):
    o = np.argsort(keys, kind="stable")
    k, start = np.unique(keys[o], return_index=True)
    return k, np.split(items[o], start[1:])


def ba_options(huber_px: float | None, max_iterations: int = 100):
    """pycolmap's bundle adjustment with the Huber loss at ``huber_px`` (None: the squared loss), intrinsics fixed,
    silent."""
    import pycolmap
    pycolmap.logging.minloglevel = max(pycolmap.logging.minloglevel, 2)     # the solver's per-run report
    o = pycolmap.BundleAdjustmentOptions()
    o.refine_focal_length = o.refine_principal_point = o.refine_extra_params = False
    o.print_summary = False
    if huber_px is not None:
        o.ceres.loss_function_type = pycolmap.LossFunctionType.HUBER
        o.ceres.loss_function_scale = float(huber_px)
    o.ceres.solver_options.max_num_iterations = int(max_iterations)
    o.ceres.solver_options.num_threads = 1
    return o


def adjust(r, views, options, gauge: bool):
    """pycolmap's bundle adjuster on the images of ``views`` (their poses and the points they see variable; other
    images that see those points enter with constant poses), two cameras fixed when ``gauge``; Ceres' summary."""
    import pycolmap
    config = pycolmap.BundleAdjustmentConfig()
    for v in views:
        config.add_image(int(v) + 1)
    if gauge:
        config.fix_gauge(pycolmap.BundleAdjustmentGauge.TWO_CAMS_FROM_WORLD)
    return pycolmap.create_default_bundle_adjuster(options, config, r).solve()


def read_back(st: IncrementalState, r) -> None:
    """Poses and points of ``r`` (ids as :func:`reconstruction` writes them) into the state."""
    for iid in r.reg_image_ids():
        cw = r.images[iid].cam_from_world()
        st.R[iid - 1], st.t[iid - 1] = cw.rotation.matrix(), np.asarray(cw.translation, float)
    for pid in r.point3D_ids():
        st.X[pid - 1] = np.asarray(r.points3D[pid].xyz, float)


def bundle_round(st: IncrementalState, huber_px: float) -> None:
    """pycolmap's bundle adjustment of the state, then the filter and re-triangulation (step 5)."""
    r = reconstruction(st)
    adjust(r, np.flatnonzero(st.posed), ba_options(huber_px), gauge=True)
    read_back(st, r)
    lost = st.filter()
    st.readmit()
    st.triangulate(lost + np.flatnonzero(np.isnan(st.X[:, 0])).tolist())


def local_round(st: IncrementalState, v: int, huber_px: float) -> None:
    """Bundle adjustment of the view ``v`` just posed and the ``LOCAL_VIEWS`` posed views sharing most of its used
    tracks, with the points they see; every other view that sees those points enters with its pose constant (and
    so fixes the gauge). Then the filter and re-triangulation."""
    import pycolmap
    idx = st.by_view[v]
    js = np.unique(st.oj[idx[st.use[idx]]])
    near = st.use & np.isin(st.oj, js) & (st.ov != v)
    shared = np.bincount(st.ov[near], minlength=st.m)
    nb = [int(w) for w in np.argsort(-shared, kind="stable")[:LOCAL_VIEWS] if shared[w] > 0]
    r = reconstruction(st)
    adjust(r, [v] + nb, ba_options(huber_px, LOCAL_ITERATIONS), gauge=len(nb) + 1 == int(st.posed.sum()))
    read_back(st, r)
    st.triangulate(st.filter())


def _ray_angles(xa: np.ndarray, xb: np.ndarray, R: np.ndarray) -> np.ndarray:
    a = np.column_stack([xa, np.ones(len(xa))])
    b = np.column_stack([xb, np.ones(len(xb))]) @ R            # R^T x_b, rows
    c = np.sum(a * b, 1) / np.linalg.norm(a, axis=1) / np.linalg.norm(b, axis=1)
    return np.degrees(np.arccos(np.clip(c, -1, 1)))


def pairs(st: IncrementalState, S: np.ndarray, thr: float) -> list[Pair]:
    """The ``INIT_CANDIDATES`` pairs sharing most tracks (ties: lowest views), each with its two-view estimate at
    the inlier threshold ``thr`` (px)."""
    import pycolmap
    W = S.T.astype(np.int64) @ S.astype(np.int64)
    a_, b_ = np.triu_indices(st.m, 1)
    w = W[a_, b_]
    order = np.lexsort((b_, a_, -w))[:INIT_CANDIDATES]
    out = []
    for a, b, n in zip(a_[order], b_[order], w[order]):
        if n < INIT_MIN_INLIERS:
            continue
        js = np.flatnonzero(S[:, a] & S[:, b])
        ia = np.array([st.by_track[j][st.ov[st.by_track[j]] == a][0] for j in js])
        ib = np.array([st.by_track[j][st.ov[st.by_track[j]] == b][0] for j in js])
        E = pycolmap.estimate_essential_matrix(st.ou[ia], st.ou[ib], st.cams.cams[a], st.cams.cams[b], _ransac(thr))
        if E is None:
            out.append(Pair(int(a), int(b), int(n), 0, 1.0, 0.0, None, None))
            continue
        inl = np.asarray(E["inlier_mask"], bool)
        cw = E["cam2_from_cam1"]
        R, t = cw.rotation.matrix(), np.asarray(cw.translation, float)
        H = pycolmap.estimate_homography_matrix(st.ou[ia], st.ou[ib], _ransac(thr))
        nh = 0 if H is None else int(H["num_inliers"])
        ang = float(np.median(_ray_angles(st.ox[ia[inl]], st.ox[ib[inl]], R))) if inl.any() else 0.0
        out.append(Pair(int(a), int(b), int(n), int(inl.sum()), nh / max(int(inl.sum()), 1), ang, R, t))
    return out


def initial_pair(cands: list[Pair]) -> tuple[Pair, str]:
    """The initial pair (step 2) and which bounds it met."""
    for bounds, said in (((True, True), "all bounds"), ((False, True), "ray angle below the bound"),
                         ((False, False), "ray angle and homography bounds dropped")):
        ok = [p for p in cands if p.qualifies(*bounds)]
        if ok:
            return max(ok, key=lambda p: (p.score, -p.a, -p.b)), said
    raise rf.ReconstructionError("no pair of views has a two-view geometry with "
                                 f"{INIT_MIN_INLIERS} inliers (the view graph's {len(cands)} best pairs tried)")


@dataclass(frozen=True)
class Registered:
    """The record of the incremental run: the initial pair and its bounds, the views in the order posed, the
    bundle adjustment rounds (posed views at each). The views not posed are the factorization's ``unposed``."""
    pair: Pair
    pair_bounds: str
    order: tuple
    ba_rounds: tuple


def incremental(obs: Observations, reference: int, sigma_px: float, progress=None) -> rf.Factorization:
    """Every view the view graph connects posed (module docstring), in the reference view's frame; ``progress(n,
    m, rounds)`` after each view posed (views posed, views, global bundle adjustments so far)."""
    t0 = time.perf_counter()
    thr = threshold(sigma_px)
    huber = rf_huber(sigma_px)
    st = IncrementalState(obs, thr * LOOSE)
    S = visibility(obs)
    pair, bounds = initial_pair(pairs(st, S, thr))
    st.R[pair.a], st.t[pair.a] = np.eye(3), np.zeros(3)
    st.R[pair.b], st.t[pair.b] = pair.R, pair.t
    st.posed[[pair.a, pair.b]] = True
    st.triangulate(range(len(st.X)))
    order, rounds, unposed = [pair.a, pair.b], [], {}
    last_ba = 2
    bundle_round(st, huber)
    rounds.append(2)
    import pycolmap
    est = pycolmap.AbsolutePoseEstimationOptions()
    est.ransac = _ransac(thr)
    while not st.posed.all():
        seen = st.seen_triangulated()
        cand = [int(v) for v in np.argsort(-seen, kind="stable") if not st.posed[v]]
        added = None
        for v in cand:
            idx = st.by_view[v]
            idx = idx[np.isfinite(st.X[st.oj[idx], 0])]
            if len(idx) < MIN_RESECTION:
                unposed[v] = f"sees {len(idx)} triangulated point tracks (needs {MIN_RESECTION})"
                continue
            res = pycolmap.estimate_and_refine_absolute_pose(st.ou[idx], st.X[st.oj[idx]], st.cams.cams[v], est)
            if res is None or int(res["num_inliers"]) < MIN_RESECTION:
                n = 0 if res is None else int(res["num_inliers"])
                unposed[v] = f"absolute pose of {len(idx)} triangulated tracks has {n} inliers (needs {MIN_RESECTION})"
                continue
            cw = res["cam_from_world"]
            st.R[v], st.t[v] = cw.rotation.matrix(), np.asarray(cw.translation, float)
            st.posed[v] = True
            added = v
            break
        if added is None:
            break
        unposed.pop(added, None)
        order.append(added)
        st.complete(added)
        st.triangulate(np.flatnonzero(S[:, added]))
        n = int(st.posed.sum())
        if progress:
            progress(n, obs.m, len(rounds))
        if st.posed.all():
            break
        if n <= BA_EVERY_UNTIL or n >= BA_GROWTH * last_ba:
            bundle_round(st, huber)
            rounds.append(n)
            last_ba = n
        else:
            local_round(st, added, huber)
    for v in np.flatnonzero(~st.posed):
        if not (S[:, v] & S[:, st.posed].any(1)).any():
            unposed[int(v)] = "shares no track with a posed view"
        unposed.setdefault(int(v), "not reached")
    st.thr = thr
    st.filter()
    st.readmit()
    st.triangulate(range(len(st.X)))
    if not st.posed[reference]:
        raise rf.ReconstructionError(f"the reference view {reference} could not be posed ({unposed[reference]})")
    f = _factorization(st, reference, (pair.a, pair.b), sigma_px, time.perf_counter() - t0)
    f.unposed = dict(sorted(unposed.items()))
    f.registered = Registered(pair, bounds, tuple(order), tuple(rounds))
    return f


def threshold(sigma_px: float) -> float:
    """The final inlier threshold (px): ``max(REPROJECTION_SIGMAS sigma, MIN_THRESHOLD_PX)``."""
    return max(REPROJECTION_SIGMAS * sigma_px, MIN_THRESHOLD_PX)


def rf_huber(sigma_px: float) -> float:
    from numeric.motion.tracks_bundle import HUBER_K
    return HUBER_K * sigma_px


def _factorization(st: IncrementalState, reference: int, pair: tuple, sigma_px: float,
                   seconds: float) -> rf.Factorization:
    """The state in the reference view's frame (``x ~ R_v X + T_v``, ``X`` there), ``T`` scaled to largest 1."""
    Rr, tr = st.R[reference], st.t[reference]
    Rs = np.einsum("vij,kj->vik", st.R, Rr)
    Ts = st.t - np.einsum("vij,j->vi", Rs, tr)
    Rs[reference], Ts[reference] = np.eye(3), np.zeros(3)          # exactly, not to rounding
    scale = np.nanmax(np.linalg.norm(Ts, axis=1))
    Xr = (st.X @ Rr.T + tr) / scale
    n_use = np.bincount(st.oj[st.use], minlength=len(st.X))
    rejected = np.flatnonzero(np.isnan(st.X[:, 0]) | (n_use < 2)).tolist()
    excluded = tuple((int(j), int(v)) for j, v in zip(st.oj[~st.use], st.ov[~st.use]) if np.isfinite(st.X[j, 0]))
    return rf.Factorization(reference, pair, Rs, Ts / scale, Xr, np.zeros((0, 3)), np.zeros((0, 3)), 0, 0.0, True,
                            rejected, [], 0, sigma_px, seconds, excluded=excluded)


def state_of(obs: Observations, f: rf.Factorization, sigma_px: float) -> IncrementalState:
    """A factorization's poses and points as the state (world = its reference frame), every observation of its
    kept tracks in its posed views in use except its ``excluded``."""
    st = IncrementalState(obs, threshold(sigma_px))
    st.posed = np.isfinite(f.R[:, 0, 0])
    st.R[st.posed], st.t[st.posed] = f.R[st.posed], f.T[st.posed]
    st.X[:] = f.X
    st.X[f.rejected_points] = np.nan
    st.use = st.posed[st.ov] & np.isfinite(st.X[st.oj, 0])
    if f.excluded:
        pos = {(int(j), int(v)): i for i, (j, v) in enumerate(zip(st.oj, st.ov))}
        st.use[[pos[p] for p in f.excluded if p in pos]] = False
    return st


def pycolmap_bundle(obs: Observations, f: rf.Factorization, sigma_px: float,
                    max_iterations: int = PYCOLMAP_MAX_ITERATIONS, loss: str = "squared") -> dict:
    """pycolmap's bundle adjustment (Ceres; ``loss`` ``"squared"`` or ``"huber"`` at ``HUBER_K`` sigma; intrinsics
    fixed, the gauge two cameras) from ``f`` on the observations ``f`` uses: poses, points, Ceres' termination and
    its costs (per observation), in ``f``'s frame."""
    import pycolmap
    t0 = time.perf_counter()
    st = state_of(obs, f, sigma_px)
    r = reconstruction(st)
    huber = rf_huber(sigma_px) if loss == "huber" else None
    summary = adjust(r, np.flatnonzero(st.posed), ba_options(huber, max_iterations), gauge=True)
    read_back(st, r)
    ceres = summary.todict()["ceres_summary"]
    g = _factorization(st, f.reference, f.start_pair, sigma_px, time.perf_counter() - t0)
    n = max(int(st.use.sum()), 1)
    return {"R": g.R, "T": g.T, "X": g.X, "rejected_points": f.rejected_points, "rejected_lines": [],
            "converged": summary.termination_type == pycolmap.BundleAdjustmentTerminationType.CONVERGENCE,
            "iterations": int(ceres["num_successful_steps"]) + int(ceres["num_unsuccessful_steps"]),
            "cost": [float(ceres["initial_cost"]) / n, float(ceres["final_cost"]) / n],
            "seconds": time.perf_counter() - t0, "sigma_px": sigma_px,
            "note": f"pycolmap {pycolmap.__version__} bundle adjustment (Ceres, {loss} loss): {ceres['message']}"}
