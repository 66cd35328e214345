"""Planted bad observations in a real COLMAP model: one observation of a track moved to another keypoint.

The protocol of the verification benchmark (``tools/bench_verification.py``): observations of the model's point
tracks (seen in at least 2 images) are drawn uniformly without replacement, at most one per track, until
``share`` of all observations are drawn; each drawn observation's 2-D point is moved to another keypoint of the
same image (every keypoint the model holds, triangulated or not) at least ``MIN_SHIFT_PX`` away:

* ``nearest`` -- the nearest such keypoint (a plausible wrong match: a nearby corner);
* ``random``  -- one drawn uniformly among them.

The track keeps its structure (the same POINT3D_ID, images and POINT2D_IDX); only that 2-D point's pixel changes,
in a copy of the ``pycolmap.Reconstruction``. Seeded: ``numpy.random.default_rng(SeedSequence([seed, model
index, protocol index]))``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MIN_SHIFT_PX = 3.0
PROTOCOLS = ("nearest", "random")


@dataclass(frozen=True)
class Planted:
    """The planted observations: ``point_ids`` (POINT3D_ID), ``image_ids``, ``point2D_idx`` and the shift (px)."""
    point_ids: np.ndarray
    image_ids: np.ndarray
    point2D_idx: np.ndarray
    shift_px: np.ndarray


def observations(r) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(POINT3D_ID, IMAGE_ID, POINT2D_IDX) of every observation of a point seen in at least 2 images, in the
    order of increasing POINT3D_ID and the track's own order."""
    pid, iid, idx = [], [], []
    for p in sorted(r.point3D_ids()):
        els = r.points3D[p].track.elements
        if len(els) < 2:
            continue
        for e in els:
            pid.append(p)
            iid.append(e.image_id)
            idx.append(e.point2D_idx)
    return np.array(pid, np.int64), np.array(iid, np.int64), np.array(idx, np.int64)


def plant(r, how: str, share: float, rng: np.random.Generator):
    """A copy of the reconstruction ``r`` with bad observations planted (module docstring) and the
    :class:`Planted` record. An observation with no keypoint ``MIN_SHIFT_PX`` away is passed over."""
    import pycolmap
    if how not in PROTOCOLS:
        raise ValueError(f"planting protocol {how!r}: one of {', '.join(PROTOCOLS)}")
    out = pycolmap.Reconstruction(r)
    pid, iid, idx = observations(r)
    goal = int(round(share * len(pid)))
    xy = {i: np.array([q.xy for q in r.images[i].points2D], float).reshape(-1, 2) for i in np.unique(iid).tolist()}
    used, rec = set(), []
    for o in rng.permutation(len(pid)):
        if len(rec) >= goal:
            break
        p, i, j = int(pid[o]), int(iid[o]), int(idx[o])
        if p in used:
            continue
        pts = xy[i]
        dist = np.linalg.norm(pts - pts[j], axis=1)
        ok = np.flatnonzero(dist >= MIN_SHIFT_PX)
        if not len(ok):
            continue
        new = int(ok[np.argmin(dist[ok])]) if how == "nearest" else int(rng.choice(ok))
        out.images[i].points2D[j].xy = pts[new].copy()
        used.add(p)
        rec.append((p, i, j, dist[new]))
    a = np.array(rec, float).reshape(-1, 4)
    return out, Planted(a[:, 0].astype(np.int64), a[:, 1].astype(np.int64), a[:, 2].astype(np.int64), a[:, 3])
