"""A measured multi-view dataset: cameras, point tracks and line tracks, in pixels and in calibrated coordinates.

One representation for every reader (:mod:`numeric.measured.readers`): ``m`` views, each with a camera ``P = K [R | t]``
(pixels; ``K`` upper triangular with ``K[2, 2] = 1`` and a positive diagonal, ``R`` a rotation, ``x_cam = R X + t``
for a world point ``X``), its corners ``(n_i, 2)`` and its line segments ``(s_i, 4)`` (end points ``x0 y0 x1 y1``)
in pixels, and the tracks: one row per 3-D feature, one column per view, the index of its corner (segment) in that
view or ``-1`` where it is not seen.

Calibrated coordinates are the paper's (eq. (1) with ``K`` removed, ``lambda x = [R, t] X``): a corner ``u`` is
``x = K^{-1} [u, 1]``, a segment with end points ``e0, e1`` is the coimage ``l = K^T (e0~ x e1~)`` of the line
through them (``e~ = [e, 1]``), so that ``l^T x = 0`` for every calibrated point of the line (eq. (5)).
A dataset read from a COLMAP model with distorted cameras also holds, for every corner, its normalised ray
``x = pi^{-1}(u)`` and ``J = d x / d u`` (:mod:`numeric.measured.camera_models`): then ``calibrated_corners`` are
those rays, ``observation_cameras`` the per-observation ``K_obs`` that carry pixel noise through the distortion,
and :meth:`Dataset.undistorted` the same dataset with every corner moved to the pinhole image ``K x`` (for the
methods that assume a pinhole camera: they then see the noise as the undistortion leaves it).
The relative motion of view ``i`` from view ``r`` is ``R_ir = R_i R_r^T``, ``T_ir = t_i - R_ir t_r``
(``Pi_r = [I, 0]``, eq. (15), in view ``r``'s frame).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


class DatasetError(ValueError):
    """A malformed dataset: the message names the file and the line, and what is wrong."""


@dataclass(frozen=True)
class ViewCamera:
    """``P = K [R | t]`` of one view (pixels)."""
    K: np.ndarray
    R: np.ndarray
    t: np.ndarray
    name: str = ""
    model: str = "PINHOLE"          # COLMAP's camera model name, its parameters and image size (where read from one)
    params: tuple = ()
    size: tuple = ()

    @property
    def P(self) -> np.ndarray:
        return self.K @ np.column_stack([self.R, self.t])

    @property
    def centre(self) -> np.ndarray:
        return -self.R.T @ self.t


def decompose_projection(P: np.ndarray, where: str, flip: bool = False) -> tuple[ViewCamera, bool]:
    """``P`` (3x4, pixels, up to scale) as ``s K [R | t]`` with ``K[2, 2] = 1``, a positive diagonal, ``det R = +1``.

    ``P`` is a homogeneous matrix, so ``P`` and ``-P`` are the same camera up to which side of it is the front.
    ``flip`` negates ``P`` first (chosen by the reader so that the scene is in front). A left block of negative
    determinant is a camera of a reflected world frame: the function then reflects the world (``X -> diag(1, 1,
    -1) X``) and returns ``True`` as its second value; the reader applies the reflection to every view and to the
    3-D points, or refuses a dataset whose views disagree. Raises :class:`DatasetError` for a singular left block.
    """
    from scipy.linalg import rq
    P = np.asarray(P, dtype=float)
    if flip:
        P = -P
    A = P[:, :3]
    scale = np.linalg.norm(A)
    if not np.isfinite(P).all() or scale == 0 or abs(np.linalg.det(A / scale)) < 1e-12:
        raise DatasetError(f"{where}: the camera matrix is singular (its left 3x3 block has rank < 3)")
    reflected = np.linalg.det(A) < 0
    if reflected:
        P = P @ np.diag([1.0, 1.0, -1.0, 1.0])
        A = P[:, :3]
    K, R = rq(A)
    D = np.diag(np.sign(np.diag(K)))
    K, R = K @ D, D @ R
    t = np.linalg.solve(K, P[:, 3])
    K = K / K[2, 2]
    return ViewCamera(K, R, t), reflected


@dataclass
class Dataset:
    """Cameras, features and tracks of a measured sequence (see the module docstring for the conventions)."""
    name: str
    source: str
    layout: str
    cameras: list[ViewCamera]
    corners: list[np.ndarray]
    segments: list[np.ndarray]
    point_tracks: np.ndarray
    line_tracks: np.ndarray
    points3d: np.ndarray | None = None
    lines3d: np.ndarray | None = None
    notes: list[str] = field(default_factory=list)
    point_ids: np.ndarray | None = None       # the dataset's own id of each point track (COLMAP: POINT3D_ID,
    line_ids: np.ndarray | None = None        # VGG: the match file's row); None: the row
    rays: list[np.ndarray] | None = None      # per view (n_i, 2): normalised rays of distorted cameras' corners
    ray_jacobians: list[np.ndarray] | None = None   # per view (n_i, 2, 2): d x / d u
    origin: dict | None = None                # where it was read from, to write a filtered copy back

    def image_name(self, view: int) -> str:
        return self.cameras[view].name or f"view {view}"

    @property
    def m(self) -> int:
        return len(self.cameras)

    def calibrated_corners(self, view: int) -> np.ndarray:
        """``K^{-1} [u, 1]`` of every corner of ``view`` (``(n, 3)``, third coordinate 1)."""
        u = self.corners[view]
        if self.rays is not None:
            return np.column_stack([self.rays[view], np.ones(len(u))])
        return np.linalg.solve(self.cameras[view].K, np.column_stack([u, np.ones(len(u))]).T).T

    def observation_cameras(self, views: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``K`` and ``K^{-1}`` of each observation (corner ``idx`` of view ``views``, arrays of one shape ``S``) as
        ``S + (3, 3)``: the view's, or for a distorted camera the observation's ``K_obs``."""
        views, idx = np.asarray(views), np.asarray(idx)
        if self.rays is None:
            K = np.array([c.K for c in self.cameras])
            return K[views], np.linalg.inv(K)[views]
        from numeric.measured.camera_models import observation_cameras
        off = np.concatenate([[0], np.cumsum([len(c) for c in self.corners])])
        flat = (off[views] + idx).ravel()
        X, J, U = (np.concatenate(a)[flat] for a in (self.rays, self.ray_jacobians, self.corners))
        K, Kinv = observation_cameras(X, J, U)
        return K.reshape(views.shape + (3, 3)), Kinv.reshape(views.shape + (3, 3))

    def undistorted(self) -> "Dataset":
        """The same dataset with every corner at its pinhole image ``K x`` and no rays (itself without rays)."""
        if self.rays is None:
            return self
        from dataclasses import replace
        corners = [(c.K @ np.column_stack([x, np.ones(len(x))]).T).T[:, :2] for c, x in zip(self.cameras, self.rays)]
        return replace(self, corners=corners, rays=None, ray_jacobians=None,
                       notes=self.notes + ["corners moved to their undistorted pinhole images"])

    def coimages(self, view: int) -> np.ndarray:
        """Calibrated coimages ``K^T (e0~ x e1~)`` of every segment of ``view``, each of unit norm (``(s, 3)``)."""
        s = self.segments[view]
        ones = np.ones(len(s))
        c = np.cross(np.column_stack([s[:, :2], ones]), np.column_stack([s[:, 2:4], ones]))
        lc = c @ self.cameras[view].K
        return lc / np.linalg.norm(lc, axis=1, keepdims=True)

    def relative_motion(self, view: int, ref: int) -> tuple[np.ndarray, np.ndarray]:
        """``(R_ir, T_ir)`` of ``view`` in the frame of ``ref`` (``Pi_ref = [I, 0]``)."""
        a, b = self.cameras[view], self.cameras[ref]
        R = a.R @ b.R.T
        return R, a.t - R @ b.t

    def track_views(self, kind: str, row: int) -> list[int]:
        tracks = self.point_tracks if kind == "point" else self.line_tracks
        return [int(v) for v in np.flatnonzero(tracks[row] >= 0)]

    def summary(self) -> str:
        seen = lambda t: np.bincount((t >= 0).sum(axis=1), minlength=self.m + 1)  # noqa: E731
        return (f"{self.name}: {self.m} views, {len(self.point_tracks)} point tracks"
                + (f" (views per track: {_counts(seen(self.point_tracks))})" if len(self.point_tracks) else "")
                + f", {len(self.line_tracks)} line tracks"
                + (f" ({_counts(seen(self.line_tracks))})" if len(self.line_tracks) else ""))


def _counts(hist: np.ndarray) -> str:
    return ", ".join(f"{k}: {int(n)}" for k, n in enumerate(hist) if n)
