"""Algorithm 1 (Sec. 6) on measured tracks: m views, any reference view, point tracks that miss views, free lines,
point-on-line incidences found in the data, and gross mismatches trimmed.

The steps of :mod:`numeric.motion.algorithm1`, written for a track seen in any subset of views; :class:`Options`
says which departures from the paper a run takes (``PAPER``: none, the same result as
:func:`numeric.motion.algorithm1.run` on tracks seen in every view; ``MEASURED``: all, for ``mvrank
reconstruct``). The structure lives in the frame of the *start view* ``a`` (the first of the pair that shares the
most point tracks) and is re-expressed in the reference view's frame at the end.

* A point track ``j`` has a 3-D point ``X_j``. Seen in ``a`` it is ``X_j = lambda^j x_a^j`` with the depth from
  (61), the least-squares kernel of ``M^j`` over the posed views; otherwise ``X_j`` is the least-squares solution of
  ``D (R_i X + T_i) = 0`` over its views (the same rows, the depth freed). ``D`` is ``hat(x_i^j)`` and, for every
  line incident to the point in view ``i``, the row ``l_i^T`` (the blocks of (60)).
* Its rows in view ``i`` are ``[D (x) X_j^T, D] [vec(R_i); T_i] = 0``: (62) with ``lambda^j x_1^j`` written ``X_j``.
* A free line ``k`` (through no tracked point; ``line_rows="image-distance"``) is a point ``L0`` and a unit direction
  ``Ld``: ``Ld`` the unit vector of least ``sum_i (l_i^T R_i d)^2`` (the planes ``[R_i^T l_i; l_i^T T_i]`` through
  the line all contain it, (13)), ``L0`` the least-squares solution of ``l_i^T (R_i L0 + T_i) = 0``. Its extent is
  two 3-D end points ``E`` on it (nearest the rays through the measured segments' end points, median over the
  views). Its rows in view ``i`` are ``[l_i^T (x) E^T, l_i^T] / |(l_1, l_2)|`` for both end points: like a point's
  rows (depth x image error) they are depth x the image distance of an end point from the measured line, so a line
  weighs like two points. A line enters the motion rows of a view when at least three views, that one included, see
  it, its planes meet at ``LINE_MIN_ANGLE_DEG`` or more and its end points are in front of the views that see it.
* Steps 2-3: ``[vec(R~_i); T~_i]`` the right singular vector of the smallest singular value of the stacked rows,
  ``R_i`` by (63); ``T_i`` by (64) (``translation="cube-root"``) or as the least-squares solution of the same rows
  with ``R_i`` fixed (``"least-squares"``: with line rows, (64)'s cube-root scale lets the alternation drift). The
  scale: the median depth of the points seen in ``a`` is 1, or the first one's (``scale="first-depth"``, the
  paper's lambda_1^1 = 1).
* Start: the normalised eight-point algorithm on the pair ``(a, b)`` (``start="robust"``: made robust by least
  median of squares, then trimmed by Sampson distance); every other view enters by the rank condition, most-shared
  first, each followed by a triangulation (``incremental``), or all from the start pair's depths (the paper's step 2).
* Robustness (``trim``): after the alternation converges, every track whose largest reprojection error exceeds
  ``REJECT_SIGMAS`` times a robust pixel noise level (1.4826 x the median of the tracks' largest errors) is set
  aside, and the alternation runs again, until no track is set aside (at most ``TRIM_ROUNDS`` passes). The result
  is the pass whose robust noise level is least, and the passes stop at the first one worse than an earlier one;
  the kept pass's own flagged tracks count as rejected. With ``safeguard``, the residual safeguard of
  :mod:`numeric.motion.algorithm1`. What was measured before these choices were made is in docs/architecture.md.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from numeric.motion import algorithm1
from numeric.motion.algorithm1 import DIVERGENCE
from numeric.measured.dataset import Dataset
from numeric.motion.observations import INCIDENCE_PX, Observations, find_incidences_fast, start_pair, visibility

REJECT_SIGMAS = 5.0
TRIM_ROUNDS = 5
START_TRIM_ROUNDS = 5
MIN_START = 8            # the eight-point algorithm
START_SAMPLES = 300      # least-median-of-squares subsets of the start
START_SEED = 1984
MIN_RESECTION = 6        # 12 unknowns, two independent rows per point or line
LINE_MIN_ANGLE_DEG = 2.0  # a line's planes must meet at least this steeply to enter the motion rows


@dataclass(frozen=True)
class Options:
    """Which steps a run of :func:`factorize` takes (the module docstring says what each does)."""
    translation: str = "least-squares"     # or "cube-root": (64)
    line_rows: str = "image-distance"      # or "paper": only the rows of lines through a point, as in (62)
    scale: str = "median-depth"            # or "first-depth": lambda_1^1 = 1
    start: str = "robust"                  # or "eight-point": on every shared track, depths from its points (1b)
    incremental: bool = True               # each added view followed by a triangulation
    trim: bool = True                      # set aside tracks beyond REJECT_SIGMAS and run again
    stop: str = "structure"                # RMS change of X; or "depths": |alpha_s - alpha_{s+1}| (step 5)
    null_vector: str = "normal-equations"  # the eigenvector of P^T P; or "svd" of P
    safeguard: bool = False                # the residual safeguard of numeric.motion.algorithm1


MEASURED = Options()
PAPER = Options("cube-root", "paper", "first-depth", "eight-point", False, False, "depths", "svd", True)


class ReconstructionError(ValueError):
    """Input the factorization cannot start from or complete (the message is one line)."""


@dataclass
class Factorization:
    """Motion ``x_i ~ R_i X + T_i`` of every view relative to ``reference`` (``X`` in its frame, ``T`` up to one
    common scale), the structure, and the record of the run."""
    reference: int
    start_pair: tuple
    R: np.ndarray                 # (m, 3, 3)
    T: np.ndarray                 # (m, 3)
    X: np.ndarray                 # (n_points, 3), nan where not reconstructed
    line_points: np.ndarray       # (n_lines, 3) a point of each line, about the one nearest the start view (nan: none)
    line_directions: np.ndarray   # (n_lines, 3) unit directions
    iterations: int
    final_change: float
    converged: bool
    rejected_points: list
    rejected_lines: list
    incidences: int
    sigma_px: float
    seconds: float = 0.0
    rounds: list = field(default_factory=list)
    excluded: tuple = ()          # (track, view) observations left out of the kept tracks
    unposed: dict = field(default_factory=dict)   # view -> why it has no pose
    registered: object = None     # the incremental run's record (numeric.motion.incremental.Registered)
    start: tuple | None = None    # (R, T) of the start Algorithm 1 iterated from


def _add(acc: np.ndarray, idx: np.ndarray, val) -> None:
    """``acc[idx] += val`` for indices that may repeat (an incidence block lists a point once per line)."""
    if len(idx) == len(np.unique(idx)):
        acc[idx] += val
    else:
        np.add.at(acc, idx, val)


class _Alternation:
    """The state of one run, vectorised per view: poses in the start view's frame, structure, features in use.

    Per view ``v``: the point tracks it sees (``idx``), their calibrated images, the incidence rows (a coimage of a
    line found on the point) and the line tracks it sees. Points: ``X`` (n, 3); lines: a point ``L0`` (about the one
    nearest the start view's centre) and a unit direction ``Ld``, i.e. the homogeneous points ``[L0; 1]`` and
    ``[Ld; 0]`` (finite, so the line rows weigh like the point rows).
    """

    def __init__(self, obs: Observations, use_lines: bool, incidences: dict, options: Options = MEASURED):
        self.obs, self.use_lines, self.m, self.opt = obs, use_lines, obs.m, options
        self.free_lines = use_lines and options.line_rows != "paper"
        self.residual = float("nan")
        nP, nL = len(obs.points), len(obs.lines) if use_lines else 0
        self.R, self.T = np.zeros((self.m, 3, 3)), np.zeros((self.m, 3))
        self.posed = np.zeros(self.m, bool)
        self.X = np.full((nP, 3), np.nan)
        self.L0, self.Ld = np.full((nL, 3), np.nan), np.full((nL, 3), np.nan)
        self.E = np.full((nL, 2, 3), np.nan)       # the 3-D end points of each line's measured extent
        self.bad_p, self.bad_l = np.zeros(nP, bool), np.zeros(nL, bool)
        self.pidx, self.px, self.pu, self.lidx, self.ll, self.ls, self.iidx, self.il = ([] for _ in range(8))
        for v in range(self.m):
            idx = np.array([j for j, pv in enumerate(obs.points) if v in pv], int)
            self.pidx.append(idx)
            self.px.append(np.array([obs.points[j][v] for j in idx]).reshape(-1, 3))
            self.pu.append(np.array([obs.pixels[j][v] for j in idx]).reshape(-1, 2))
            lk = np.array([k for k, lv in enumerate(obs.lines) if v in lv], int) if use_lines else np.zeros(0, int)
            self.lidx.append(lk)
            self.ll.append(np.array([obs.lines[k][v] for k in lk]).reshape(-1, 3))
            self.ls.append(np.array([obs.segments[k][v] for k in lk]).reshape(-1, 4))
            inc = [(j, k) for (j, k), views in incidences.items() if v in views] if use_lines else []
            self.iidx.append(np.array([j for j, _ in inc], int))
            self.il.append(np.array([obs.lines[k][v] for _, k in inc]).reshape(-1, 3))
        self.seen_p = np.zeros((nP, self.m), bool)
        self.seen_l = np.zeros((nL, self.m), bool)
        for v in range(self.m):
            self.seen_p[self.pidx[v], v] = True
            self.seen_l[self.lidx[v], v] = True

    STATE = ("R", "T", "X", "L0", "Ld", "E")

    def snapshot(self) -> dict:
        return {k: getattr(self, k).copy() for k in self.STATE}

    def restore(self, snap: dict) -> None:
        for k, v in snap.items():
            setattr(self, k, v.copy())

    def pose(self, v: int, R, T):
        self.R[v], self.T[v], self.posed[v] = R, T, True

    # structure ------------------------------------------------------------------------------------------------
    def triangulate(self, a: int, points_only: bool = False):
        """(61) for the points seen in ``a``; least squares over the posed views for the others; lines from the
        kernel of their planes. ``points_only``: the rows ``hat(x)`` alone (the paper's step 1(b))."""
        nP = len(self.X)
        uu, uw, ww = np.zeros(nP), np.zeros(nP), np.zeros(nP)
        A, b = np.zeros((nP, 3, 3)), np.zeros((nP, 3))
        xa = np.zeros((nP, 3))
        xa[self.pidx[a]] = self.px[a]
        for v in np.flatnonzero(self.posed):
            idx, H = self.pidx[v], algorithm1.hat(self.px[v])
            blocks = [(idx, H)] + ([(self.iidx[v], self.il[v][:, None, :])] if len(self.iidx[v]) and not points_only
                                   else [])
            for ix, D in blocks:
                DR, DT = D @ self.R[v], D @ self.T[v]                     # (n, r, 3), (n, r)
                _add(A, ix, np.einsum("nri,nrj->nij", DR, DR))
                _add(b, ix, -np.einsum("nri,nr->ni", DR, DT))
                if v != a:
                    u = np.einsum("nri,ni->nr", DR, xa[ix])
                    _add(uu, ix, np.sum(u * u, 1))
                    _add(uw, ix, np.sum(u * DT, 1))
                    _add(ww, ix, np.sum(DT * DT, 1))
        cnt = self.seen_p[:, self.posed].sum(1)
        self.X[:] = np.nan
        in_a = self.seen_p[:, a] & (cnt >= 2) & (uu > 0)
        lam = -uw[in_a] / uu[in_a]
        self.X[in_a] = lam[:, None] * xa[in_a]
        # the relative residual of (61), as numeric.motion.algorithm1 keeps it: |lam u + w|^2 = ww - uw^2 / uu
        den = float(np.sum(lam * lam * uu[in_a]))
        self.residual = float(np.sum(ww[in_a] - uw[in_a] ** 2 / uu[in_a])) / den if den > 0 else float("nan")
        rest = ~self.seen_p[:, a] & (cnt >= 2)
        if rest.any():
            ok = rest.copy()
            ok[rest] = np.linalg.cond(A[rest]) < 1e12
            self.X[ok] = np.linalg.solve(A[ok], b[ok][..., None])[..., 0]
        if not self.free_lines or not len(self.L0):
            return
        # the same rows as the motion step, minimised over the line: the direction is the unit d of least
        # sum (l^T R d)^2, the point the least-squares solution of l^T (R L0 + T) = 0 over the posed views
        nL = len(self.L0)
        G, A, b = np.zeros((nL, 3, 3)), np.zeros((nL, 3, 3)), np.zeros((nL, 3))
        for v in np.flatnonzero(self.posed):
            k, n = self.lidx[v], self.ll[v] @ self.R[v]                  # plane normals R^T l, (n, 3)
            _add(G, k, np.einsum("ni,nj->nij", n, n))
            _add(b, k, -n * (self.ll[v] @ self.T[v])[:, None])
        A[:] = G
        ok = self.seen_l[:, self.posed].sum(1) >= 2
        self.L0[:], self.Ld[:] = np.nan, np.nan
        if not ok.any():
            return
        w, V = np.linalg.eigh(G[ok])
        self.Ld[ok] = V[:, :, 0]
        # planes meeting at less than LINE_MIN_ANGLE_DEG: the direction is set by the noise; no motion rows
        # (with two planes at angle theta, the eigenvalues are 0 and 1 -+ cos theta)
        weak = w[:, 1] < np.tan(np.radians(LINE_MIN_ANGLE_DEG) / 2) ** 2 * w[:, 2]
        # the point: least squares with the direction's freedom removed (minimum-norm solution along d)
        Aok = A[ok] + np.einsum("ni,nj->nij", self.Ld[ok], self.Ld[ok]) * np.trace(A[ok], axis1=1, axis2=2)[:, None, None]
        self.L0[ok] = np.linalg.solve(Aok, b[ok][..., None])[..., 0]
        self._end_points(np.flatnonzero(ok)[weak])

    def _end_points(self, weak: np.ndarray):
        """Each line's two 3-D end points (the lines ``weak`` and any with an end point behind a view that sees it
        get none, and so no motion rows): along ``L0 + t Ld``, the medians over the posed views of the smaller and
        the larger ``t`` of the points nearest the rays through the view's segment end points."""
        nL = len(self.L0)
        ts = [[] for _ in range(nL)]
        for v in np.flatnonzero(self.posed):
            k = self.lidx[v]
            if not len(k):
                continue
            Kinv, R, T = np.linalg.inv(self.obs.K[v]), self.R[v], self.T[v]
            C = -R.T @ T
            seg = self.ls[v].reshape(-1, 2, 2)
            w = np.concatenate([seg, np.ones((len(k), 2, 1))], 2) @ Kinv.T @ R       # ray directions, start frame
            w /= np.linalg.norm(w, axis=2, keepdims=True)
            L0, d = self.L0[k][:, None, :], self.Ld[k][:, None, :]
            c = np.sum(d * w, 2)
            e = C - L0
            with np.errstate(invalid="ignore", divide="ignore"):
                t = (np.sum(e * d, 2) - np.sum(e * w, 2) * c) / (1 - c ** 2)
            for kk, tt in zip(k, np.sort(t, 1)):
                if np.all(np.isfinite(tt)):
                    ts[kk].append(tt)
        self.E[:] = np.nan
        for kk, tt in enumerate(ts):
            if tt and np.isfinite(self.L0[kk, 0]):
                lo, hi = np.median(np.array(tt), 0)
                self.E[kk] = self.L0[kk] + np.outer([lo, hi], self.Ld[kk])
        self.E[weak] = np.nan
        for v in np.flatnonzero(self.posed):
            k = self.lidx[v]
            behind = np.any((self.E[k] @ self.R[v].T + self.T[v])[:, :, 2] <= 0, axis=1)
            self.E[k[behind]] = np.nan

    def normalise(self, a: int):
        """One common scale: the median depth of the points seen in ``a`` is 1, or the first one's (``first-depth``:
        the paper's lambda_1^1 = 1)."""
        z = self.X[self.seen_p[:, a] & ~self.bad_p, 2]
        z = z[np.isfinite(z)]
        s = (float(z[0]) if self.opt.scale == "first-depth" else float(np.median(z))) if len(z) else float("nan")
        if not np.isfinite(s) or s == 0 or (s < 0 and self.opt.scale != "first-depth"):   # the paper divides by any
            raise ReconstructionError("the depths of the start view's points are undefined or negative (a rotation "
                                      "only, a start in front of no camera, or an alternation that left the "
                                      "points behind it)")
        self.X /= s
        self.T /= s
        self.L0 /= s
        self.E /= s

    # motion ---------------------------------------------------------------------------------------------------
    def motion_rows(self, v: int) -> tuple[np.ndarray, int]:
        """(62) for view ``v``: ``[D (x) X^T, D]`` for every usable point (and its incidence rows), and for every
        line seen in at least three posed views ``[l^T (x) E^T, l^T]`` for its two end points ``E``. A line's rows
        (and an incidence row) are divided by ``|(l_1, l_2)|``: a point's two rows are depth x image error, and
        these are then depth x the image distance of the end point from the measured line."""
        idx = self.pidx[v]
        use = np.isfinite(self.X[idx, 0]) & ~self.bad_p[idx]
        H, X = algorithm1.hat(self.px[v][use]), self.X[idx[use]]
        rows = [np.concatenate([np.einsum("nrk,nl->nrkl", H, X).reshape(-1, 3, 9), H], 2).reshape(-1, 12)]
        if self.use_lines:
            ii = self.iidx[v]
            if len(ii):
                ok = np.isfinite(self.X[ii, 0]) & ~self.bad_p[ii]
                l, X = self.il[v][ok], self.X[ii[ok]]
                if self.free_lines:
                    l = l / np.linalg.norm(l[:, :2], axis=1, keepdims=True)     # rows in units of image distance
                rows.append(np.hstack([np.einsum("nk,nl->nkl", l, X).reshape(-1, 9), l]))
            k = self.lidx[v] if self.free_lines else np.zeros(0, int)
            if len(k):
                ok = np.isfinite(self.E[k, 0, 0]) & ~self.bad_l[k] & (self.seen_l[k][:, self.posed].sum(1) >= 3)
                l = self.ll[v][ok]
                l = l / np.linalg.norm(l[:, :2], axis=1, keepdims=True)     # rows in units of image distance
                for e in (0, 1):
                    rows.append(np.hstack([np.einsum("nk,nl->nkl", l, self.E[k[ok], e]).reshape(-1, 9), l]))
        return np.vstack(rows), int(use.sum()) + (int(ok.sum()) if self.use_lines and len(k) else 0)

    def resect(self, v: int) -> bool:
        P, count = self.motion_rows(v)
        if count < MIN_RESECTION:           # points and lines, two independent rows each
            return False
        # the right singular vector of P for its smallest singular value; as the eigenvector of P^T P (12 x 12;
        # P has thousands of rows) it is accurate to eps * (sigma_1 / sigma_12)^2 relative, measured in the tests
        null = (np.linalg.svd(P, full_matrices=False)[2][-1] if self.opt.null_vector == "svd"
                else np.linalg.eigh(P.T @ P)[1][:, 0])
        R, T = algorithm1.project_motion(null[None])
        R, T = R[0], T[0]
        if self.opt.translation == "least-squares":
            T = np.linalg.lstsq(P[:, 9:], -P[:, :9] @ R.reshape(9), rcond=None)[0]    # T for the projected R
        self.pose(v, R, T)
        return True

    # residuals ------------------------------------------------------------------------------------------------
    def reprojection(self) -> tuple[np.ndarray, np.ndarray]:
        """Largest reprojection error (pixels) of every point and line track over its posed views (nan where the
        track is not reconstructed; inf for a point behind a camera)."""
        ep = np.full(len(self.X), -1.0)
        el = np.full(len(self.L0), -1.0)
        for v in np.flatnonzero(self.posed):
            K, R, T = self.obs.K[v], self.R[v], self.T[v]
            idx = self.pidx[v]
            q = (self.X[idx] @ R.T + T) @ K.T
            with np.errstate(invalid="ignore", divide="ignore"):
                e = np.where(q[:, 2] > 0, np.linalg.norm(q[:, :2] / q[:, 2:] - self.pu[v], axis=1), np.inf)
            np.maximum.at(ep, idx, np.where(np.isnan(e), -1.0, e))
            k = self.lidx[v]
            if len(k):
                a = (self.L0[k] @ R.T + T) @ K.T
                c = (self.Ld[k] @ R.T) @ K.T
                lp = np.cross(a, c)
                n = np.linalg.norm(lp[:, :2], axis=1)
                s = self.ls[v]
                e0 = np.abs(np.sum(np.column_stack([s[:, :2], np.ones(len(s))]) * lp, 1)) / n
                e1 = np.abs(np.sum(np.column_stack([s[:, 2:4], np.ones(len(s))]) * lp, 1)) / n
                np.maximum.at(el, k, np.nan_to_num(np.maximum(e0, e1), nan=-1.0))
        ep[~np.isfinite(self.X[:, 0])] = np.nan
        el[~np.isfinite(self.L0[:, 0])] = np.nan
        return ep, el


def _start_pair(obs: Observations, views: list) -> tuple[int, int, int]:
    """The pair of ``views`` sharing most point tracks (ties: lowest first view, then lowest second) and that number,
    from the view graph ``S^T S`` (``S`` the tracks-by-views visibility)."""
    S = visibility(obs)[:, views]
    a, b, n = start_pair(S)
    return views[a], views[b], n


def robust_sigma(residuals) -> float:
    """1.4826 x the median absolute value: the standard deviation of Gaussian residuals, unmoved by a few outliers."""
    r = np.abs(np.asarray(list(residuals), float))
    r = r[np.isfinite(r)]
    return float(1.4826 * np.median(r)) if len(r) else float("nan")


def _sampson_many(E: np.ndarray, Ka, Kb, ua, ub) -> np.ndarray:
    """Sampson distances (pixels) of the pairs ``ua, ub`` for a stack of essential matrices ``E`` (h, 3, 3)."""
    F = np.linalg.inv(Kb).T @ E @ np.linalg.inv(Ka)
    pa, pb = np.column_stack([ua, np.ones(len(ua))]), np.column_stack([ub, np.ones(len(ub))])
    Fa, Ftb = np.einsum("hij,nj->hni", F, pa), np.einsum("hji,nj->hni", F, pb)
    num = np.einsum("ni,hni->hn", pb, Fa)
    return np.abs(num) / np.sqrt(Fa[..., 0] ** 2 + Fa[..., 1] ** 2 + Ftb[..., 0] ** 2 + Ftb[..., 1] ** 2)


def start(obs: Observations, a: int, b: int, samples: int = START_SAMPLES,
          robust: bool = True) -> tuple[np.ndarray, np.ndarray, list]:
    """The normalised eight-point algorithm on the tracks shared by ``a`` and ``b``, made robust in two steps:
    least median of squares over ``samples`` eight-track subsets (drawn from ``default_rng([START_SEED, a, b])``;
    the essential matrix whose median Sampson distance is least, Rousseeuw 1984) keeps the tracks within 2.5 robust
    sigmas; then the eight-point fit on the kept tracks is refit, dropping tracks beyond ``REJECT_SIGMAS`` sigmas,
    until nothing changes (``robust=False``: the eight-point fit on every shared track). Returns ``(R, T,
    rejected)``; ``|T| = 1``."""
    shared = [j for j, pv in enumerate(obs.points) if a in pv and b in pv]
    if len(shared) < MIN_START:
        raise ReconstructionError(f"views {a} and {b} share {len(shared)} point tracks; the eight-point start needs "
                                  f"{MIN_START}")
    xa_all = np.array([obs.points[j][a] for j in shared])
    xb_all = np.array([obs.points[j][b] for j in shared])
    if algorithm1.rotation_only_residual(xa_all[None], xb_all[None])[0] < 1e-9:
        raise ReconstructionError(f"views {a} and {b} differ by a rotation only (no translation): the essential "
                                  f"matrix and the depths are undefined")
    if not robust:
        R, T = algorithm1.eight_point(xa_all[None], xb_all[None], normalise=True)
        return R[0], T[0], []
    ua = np.array([obs.pixels[j][a] for j in shared])
    ub = np.array([obs.pixels[j][b] for j in shared])
    keep = np.arange(len(shared))
    if len(shared) > MIN_START:
        rng = np.random.default_rng([START_SEED, a, b])
        pick = np.array([rng.choice(len(shared), MIN_START, replace=False) for _ in range(samples)])
        R, T = algorithm1.eight_point(xa_all[pick], xb_all[pick], normalise=True)
        d = _sampson_many(algorithm1.hat(T) @ R, obs.K[a], obs.K[b], ua, ub)
        med = np.median(d ** 2, axis=1)
        h = int(np.argmin(med))
        sigma = 1.4826 * (1 + 5 / (len(shared) - MIN_START)) * np.sqrt(med[h])
        keep = np.flatnonzero(d[h] <= 2.5 * sigma)
    for _ in range(START_TRIM_ROUNDS + 1):
        if len(keep) < MIN_START:
            raise ReconstructionError(f"views {a} and {b} share {len(keep)} consistent point tracks; the eight-point "
                                      f"start needs {MIN_START}")
        R, T = algorithm1.eight_point(xa_all[keep][None], xb_all[keep][None], normalise=True)
        d = _sampson_many(algorithm1.hat(T) @ R, obs.K[a], obs.K[b], ua, ub)[0]
        new = np.flatnonzero(d <= REJECT_SIGMAS * max(robust_sigma(d[keep]), 1e-12))
        if np.array_equal(new, keep):
            break
        keep = new
    return R[0], T[0], sorted(set(shared) - {shared[k] for k in keep})


def _alternate(st: _Alternation, a: int, eps: float, max_iter: int) -> tuple[int, float, bool]:
    """Steps 2-5 from the current structure: every view but ``a`` by the rank condition, then the structure, until
    the change (``Options.stop``) is at most ``eps``; with ``Options.safeguard``, stopped when the residual of (61)
    exceeds ``DIVERGENCE`` times its least value, the least-residual iterate kept when not converged. Returns the
    iterations, the last change and whether it converged."""
    best, change = None, np.inf
    for it in range(1, max_iter + 1):
        old = st.X.copy()
        for v in range(st.m):
            if v != a:
                st.resect(v)
        st.triangulate(a)
        st.normalise(a)
        ok = np.isfinite(old[:, 0]) & np.isfinite(st.X[:, 0]) & ~st.bad_p
        if st.opt.stop == "depths":
            sel = ok & st.seen_p[:, a]
            change = float(np.linalg.norm(st.X[sel, 2] - old[sel, 2]))
        else:
            change = float(np.sqrt(np.mean(np.sum((st.X[ok] - old[ok]) ** 2, 1)))) if ok.any() else 0.0
        if st.opt.safeguard and (best is None or st.residual < best[0]):
            best = (st.residual, st.snapshot())
        if change <= eps:
            return it, change, True
        if st.opt.safeguard and st.residual > DIVERGENCE * best[0]:
            st.restore(best[1])
            return it, change, False
    if st.opt.safeguard:
        st.restore(best[1])
    return max_iter, change, False


def factorize(ds: Dataset | None, reference: int = 0, use_lines: bool = True, eps: float = 1e-8, max_iter: int = 1000,
              incidence_px: float | None = INCIDENCE_PX, obs: Observations | None = None,
              options: Options = MEASURED, initial: tuple | None = None) -> Factorization:
    """Algorithm 1 on every track of ``ds`` (or of ``obs``; see the module docstring); ``use_lines=False`` is "points
    only". The incidences are ``obs.incidences`` when given, else found in the data within ``incidence_px``.
    ``initial``: ``(R, T)`` of every view relative to ``reference``, the start of the alternation in place of the
    eight-point pair and the resections (every view must be posed)."""
    t0 = time.perf_counter()
    obs = obs or Observations.of(ds)
    if not 0 <= reference < obs.m:
        raise ReconstructionError(f"reference view {reference} is not one of the views 0..{obs.m - 1}")
    inc = {} if not use_lines else obs.incidences or (find_incidences_fast(obs, incidence_px) if incidence_px else {})
    st = _Alternation(obs, use_lines, inc, options)
    if initial is not None:
        if not np.isfinite(initial[0]).all():
            raise ReconstructionError("the start leaves view(s) " + ", ".join(
                str(v) for v in np.flatnonzero(~np.isfinite(initial[0][:, 0, 0]))) + " unposed")
        a, b = reference, -1
        for v in range(obs.m):
            st.pose(v, initial[0][v], initial[1][v])
        st.triangulate(a)
        st.normalise(a)
    else:
        a, b, n = _start_pair(obs, list(range(obs.m)))
        R, T, start_rejected = start(obs, a, b, robust=options.start == "robust")
        st.bad_p[start_rejected] = True
        st.pose(a, np.eye(3), np.zeros(3))
        st.pose(b, R, T)
        st.triangulate(a, points_only=options.start == "eight-point")
        st.normalise(a)
    while not st.posed.all():
        usable = np.isfinite(st.X[:, 0]) & ~st.bad_p
        counts = {v: int(np.sum(usable[st.pidx[v]])) for v in np.flatnonzero(~st.posed)}
        v = max(counts, key=lambda u: (counts[u], -u))
        if not st.resect(v):
            raise ReconstructionError(f"view {v} sees {counts[v]} triangulated point tracks" +
                                      (" (and too few lines)" if use_lines else "") + f"; adding it by the rank "
                                      f"condition needs {MIN_RESECTION} features")
        if options.incremental:
            st.triangulate(a)
    start_R, start_T = st.R.copy(), st.T.copy()          # the start: every view posed, before the alternation
    iterations, rounds, best = 0, [], None
    for rnd in range(TRIM_ROUNDS + 1):
        its, change, converged = _alternate(st, a, eps, max_iter)
        iterations += its
        ep, el = st.reprojection()
        kept = np.concatenate([ep[~st.bad_p], el[~st.bad_l]])
        sigma = robust_sigma(kept[np.isfinite(kept) & (kept >= 0)])
        with np.errstate(invalid="ignore"):
            new_p = (ep > REJECT_SIGMAS * sigma) & ~st.bad_p
            new_l = (el > REJECT_SIGMAS * sigma) & ~st.bad_l
        if not options.trim:
            new_p[:], new_l[:] = False, False
        rounds.append({"iterations": iterations, "change": change, "sigma_px": sigma,
                       "rejected": int(new_p.sum() + new_l.sum()), "converged": converged})
        if best is None or sigma < best[0]:
            best = (sigma, rnd, st.snapshot(), st.bad_p | new_p, st.bad_l | new_l, converged, change)
        elif sigma > best[0]:
            break                                 # a pass worse than an earlier one: the alternation is sliding
        if rnd == TRIM_ROUNDS or (not new_p.any() and not new_l.any()):
            break                                 # a track is set aside only if the alternation runs again
        st.bad_p |= new_p
        st.bad_l |= new_l
    # the round whose motion explains its kept tracks best (least robust reprojection error) is the result
    sigma, kept_round, snap, bad_p, bad_l, converged, change = best
    st.restore(snap)
    st.bad_p, st.bad_l = bad_p, bad_l
    # re-express in the reference view's frame: X_r = R_r X + T_r, x_i ~ R_i R_r^T X_r + (T_i - R_i R_r^T T_r)
    Rr, Tr = st.R[reference], st.T[reference]
    Rs = np.einsum("vij,kj->vik", st.R, Rr)
    Ts = st.T - np.einsum("vij,j->vi", Rs, Tr)
    R0r, T0r = start_R[reference], start_T[reference]
    R0s = np.einsum("vij,kj->vik", start_R, R0r)
    f = Factorization(reference, (a, b), Rs, Ts, st.X @ Rr.T + Tr, st.L0 @ Rr.T + Tr, st.Ld @ Rr.T, iterations,
                      change, converged, np.flatnonzero(st.bad_p).tolist(), np.flatnonzero(st.bad_l).tolist(),
                      len(inc), sigma, time.perf_counter() - t0, rounds)
    f.start = (R0s, start_T - np.einsum("vij,j->vi", R0s, T0r))
    return f


def lines_for_motion(obs: Observations, R: np.ndarray, T: np.ndarray, reference: int) -> tuple:
    """Every line track triangulated for a given motion (``R``, ``T`` relative to ``reference``): ``(L0, Ld,
    rejected)``, with the lines whose largest end-point distance exceeds ``REJECT_SIGMAS`` robust sigmas rejected
    (as in :func:`factorize`). For starting bundle adjustment with lines from the points-only motion."""
    st = _Alternation(obs, True, {})
    for v in range(obs.m):
        st.pose(v, R[v], T[v])
    st.triangulate(reference)
    _, el = st.reprojection()
    ok = np.isfinite(el) & (el >= 0)
    sigma = robust_sigma(el[ok])
    with np.errstate(invalid="ignore"):
        rejected = np.flatnonzero(~ok | (el > REJECT_SIGMAS * sigma)).tolist()
    return st.L0, st.Ld, rejected
