"""The calibrated measurements Algorithm 1 and bundle adjustment run on, per track, the point-on-line
incidences found in them, and the view graph (which views share which tracks)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from numeric.measured.dataset import Dataset

INCIDENCE_PX = 1.5       # a corner this close (pixels) to a segment, in every view that sees both, is on its line


@dataclass
class Observations:
    """The calibrated measurements of a dataset, per track: ``points[j]`` maps view -> ``x`` (z = 1) and
    ``pixels[j]`` view -> ``u``; ``lines[k]`` view -> unit coimage ``l`` and ``segments[k]`` view -> end points."""
    m: int
    K: list
    points: list
    pixels: list
    lines: list
    segments: list
    incidences: dict = field(default_factory=dict)   # (point j, line k) -> views where the corner is on the segment

    @classmethod
    def of(cls, ds: Dataset) -> "Observations":
        xs = [ds.calibrated_corners(v) for v in range(ds.m)]
        ls = [ds.coimages(v) if len(ds.segments[v]) else np.zeros((0, 3)) for v in range(ds.m)]
        pts = [{v: xs[v][i] for v, i in enumerate(row) if i >= 0} for row in ds.point_tracks]
        pix = [{v: ds.corners[v][i] for v, i in enumerate(row) if i >= 0} for row in ds.point_tracks]
        lns = [{v: ls[v][i] for v, i in enumerate(row) if i >= 0} for row in ds.line_tracks]
        seg = [{v: ds.segments[v][i] for v, i in enumerate(row) if i >= 0} for row in ds.line_tracks]
        return cls(ds.m, [c.K for c in ds.cameras], pts, pix, lns, seg)

    def without(self, excluded, views=()) -> "Observations":
        """These observations without the point observations ``excluded`` ((track, view) pairs) and without every
        observation of ``views``."""
        gone, views = set(map(tuple, excluded)), set(int(v) for v in views)
        keep = [{v: d[v] for v in d if v not in views and (j, v) not in gone} for j, d in enumerate(self.points)]
        pix = [{v: self.pixels[j][v] for v in k} for j, k in enumerate(keep)]
        lns = [{v: x for v, x in d.items() if v not in views} for d in self.lines]
        seg = [{v: x for v, x in d.items() if v not in views} for d in self.segments]
        return Observations(self.m, self.K, keep, pix, lns, seg, self.incidences)

    @classmethod
    def of_trial(cls, points: np.ndarray, lines: np.ndarray | None = None) -> "Observations":
        """Tracks seen in every view, as :func:`numeric.motion.algorithm1.run` takes one trial: ``points`` (m, n, 3)
        calibrated images (K = I, pixels = their first two coordinates after z = 1), ``lines`` (m, n, k, 3) the
        coimages of k lines through each corner: line track ``j k + q`` is incident to corner ``j`` in every view
        (its segment is a placeholder: only the incidence rows use it)."""
        m, n = points.shape[:2]
        x = points / points[..., 2:3]
        pts = [{v: x[v, j] for v in range(m)} for j in range(n)]
        pix = [{v: x[v, j, :2] for v in range(m)} for j in range(n)]
        k = 0 if lines is None else lines.shape[2]
        lns = [{v: lines[v, j, q] for v in range(m)} for j in range(n) for q in range(k)]
        seg = [{v: np.zeros(4) for v in range(m)} for _ in lns]
        inc = {(j, j * k + q): list(range(m)) for j in range(n) for q in range(k)}
        return cls(m, [np.eye(3)] * m, pts, pix, lns, seg, inc)


def segment_distance(u: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Pixel distance of corners ``u`` (n, 2) to the segments ``s`` (k, 4): (n, k)."""
    a, b = s[None, :, :2], s[None, :, 2:4]
    d = b - a
    t = np.clip(np.sum((u[:, None] - a) * d, -1) / np.maximum(np.sum(d * d, -1), 1e-300), 0, 1)
    return np.linalg.norm(u[:, None] - (a + t[..., None] * d), axis=-1)


def find_incidences(obs: Observations, px: float = INCIDENCE_PX) -> dict:
    """Point-on-line incidences found in the data: a point track and a line track that share at least two views,
    with the corner within ``px`` pixels of the segment in every view that sees both."""
    found = {}
    if not obs.lines:
        return found
    for j, pv in enumerate(obs.pixels):
        for k, sv in enumerate(obs.segments):
            common = sorted(set(pv) & set(sv))
            if len(common) < 2:
                continue
            d = [segment_distance(pv[v][None], sv[v][None])[0, 0] for v in common]
            if max(d) <= px:
                found[(j, k)] = common
    return found


def find_incidences_fast(obs: Observations, px: float = INCIDENCE_PX) -> dict:
    """:func:`find_incidences`, vectorised per view (the same pairs)."""
    nP, nL = len(obs.pixels), len(obs.segments)
    if not nL or not nP:
        return {}
    near = np.ones((nP, nL), bool)
    common = np.zeros((nP, nL), int)
    for v in range(obs.m):
        pj = [j for j in range(nP) if v in obs.pixels[j]]
        lk = [k for k in range(nL) if v in obs.segments[k]]
        if not pj or not lk:
            continue
        d = segment_distance(np.array([obs.pixels[j][v] for j in pj]), np.array([obs.segments[k][v] for k in lk]))
        ix = np.ix_(pj, lk)
        near[ix] &= d <= px
        common[ix] += 1
    return {(int(j), int(k)): sorted(set(obs.pixels[j]) & set(obs.segments[k]))
            for j, k in zip(*np.nonzero(near & (common >= 2)))}


def visibility(obs: Observations) -> np.ndarray:
    """``S`` (tracks x views, bool)."""
    S = np.zeros((len(obs.points), obs.m), bool)
    for j, pv in enumerate(obs.points):
        S[j, list(pv)] = True
    return S


def start_pair(S: np.ndarray) -> tuple[int, int, int]:
    """The pair of views sharing most point tracks (ties: lowest ``a``, then lowest ``b``) and that number."""
    W = S.T.astype(np.int64) @ S.astype(np.int64)
    np.fill_diagonal(W, -1)
    W = np.triu(W, 1) - np.tril(np.ones_like(W))
    a, b = np.unravel_index(int(np.argmax(W)), W.shape)
    return int(a), int(b), int(W[a, b])
