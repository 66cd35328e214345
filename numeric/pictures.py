"""3-D pictures of configurations (Section 5, Figs. 3-10) on matplotlib axes made with ``projection="3d"``.

Everything is in the frame of camera 1 (``o_1`` at the origin). A camera centre is ``o_i = -R_i^T T_i``; a
homogeneous point ``[X; w]`` is drawn at ``X / w`` when ``w != 0`` and as an arrow along ``X`` when it is a point at
infinity (a direction). A line is given by two homogeneous points, as in :class:`theory.scenes.Scene` (``X`` and
``V``); a plane by a point on it and two spanning directions. The pictures only draw: the ranks they illustrate are
computed by the caller from the same scene.
"""
from __future__ import annotations

from typing import Sequence

from theory.symbols import reference_camera

from . import configurations as cf


def _floats(v) -> list[float]:
    return [float(c) for c in v]


def centres(sc) -> list[list[float]]:
    """``[o_1, o_2, ..., o_m]`` as floats, ``o_1 = 0``."""
    return [[0.0, 0.0, 0.0]] + [_floats(cf.centre(sc.cams[i])) for i in sorted(sc.cams)]


def finite(P) -> list[float] | None:
    """The affine point of a homogeneous 4-vector, or ``None`` for a point at infinity."""
    return None if P[3] == 0 else [float(P[k] / P[3]) for k in range(3)]


def plot_centres(ax, sc, baselines: Sequence[tuple[int, int]] = (), cover=()) -> None:
    """The centres, labelled ``o_i``, and the lines through the baselines ``o_i o_j`` asked for (dotted), long
    enough to pass every centre and the points ``cover``."""
    cs = centres(sc)
    _mark_centres(ax, cs)
    for i, j in baselines:
        d = [b - a for a, b in zip(cs[i - 1], cs[j - 1])]
        ax.plot(*zip(*_segment(cs[i - 1], d, cs + list(cover))), color="grey", ls=":", lw=1)


def _mark_centres(ax, cs) -> None:
    ax.scatter(*zip(*cs), color="black", s=14)
    for k, c in enumerate(cs, start=1):
        ax.text(*c, f" o{k}", fontsize=8)


def plot_point(ax, P, label: str = "p", colour: str = "red", anchor=(0.0, 0.0, 0.0), length: float = 4.0) -> None:
    """A finite point as a dot; a point at infinity as an arrow of the given length from ``anchor``."""
    x = finite(P)
    if x is not None:
        ax.scatter(*x, color=colour, s=40)
        ax.text(*x, f" {label}", color=colour, fontsize=9)
        return
    d = _floats(P[:3])
    n = sum(c * c for c in d) ** 0.5
    d = [length * c / n for c in d]
    ax.quiver(*anchor, *d, color=colour, arrow_length_ratio=0.15)
    ax.text(*(a + c for a, c in zip(anchor, d)), f" {label} (at infinity)", color=colour, fontsize=8)


def _range(base, d, cover, margin=0.15) -> tuple[float, float]:
    """The interval of ``t`` for which ``base + t d`` covers the projections of ``cover`` onto the line."""
    n2 = sum(c * c for c in d)
    ts = [0.0] + [sum((x - b) * c for x, b, c in zip(pt, base, d)) / n2 for pt in cover]
    lo, hi = min(ts), max(ts)
    pad = margin * (hi - lo or 1.0)
    return lo - pad, hi + pad


def _segment(base, d, cover) -> list[list[float]]:
    """The ends of the piece of ``base + t d`` over :func:`_range`."""
    return [[a + t * c for a, c in zip(base, d)] for t in _range(base, d, cover)]


def line_segment(P, Q, cover=()) -> list[list[float]]:
    """The two ends of the segment :func:`plot_line` draws for the line through ``P`` and ``Q``."""
    p, q = finite(P), finite(Q)
    if p is None:
        p, q, P, Q = q, p, Q, P
    d = _floats(Q[:3]) if q is None else [b - a for a, b in zip(p, q)]
    return _segment(p, d, list(cover) + ([q] if q else []))


def plot_line(ax, P, Q, cover=(), label: str = "L", colour: str = "blue") -> None:
    """The line through the homogeneous points ``P`` and ``Q`` (at most one at infinity: then the line runs along
    that direction), drawn long enough to pass the feet of the points ``cover`` on it."""
    ends = line_segment(P, Q, cover)
    ax.plot(*zip(*ends), color=colour, lw=1.5)
    ax.text(*ends[1], f" {label}", color=colour, fontsize=8)


def plane_patch(point, u, v, cover=()):
    """The corners ``(X, Y, Z)`` (2x2 arrays) of the patch of the plane through ``point`` spanned by ``u``, ``v``,
    large enough to hold the feet of the points ``cover`` on it."""
    import numpy as np
    o = np.array(_floats(point))
    u = np.array(_floats(u))
    u = u / np.linalg.norm(u)
    v = np.array(_floats(v))
    v = v - (v @ u) * u
    v = v / np.linalg.norm(v)
    (s0, s1), (t0, t1) = _range(o, u, cover), _range(o, v, cover)
    s, t = np.meshgrid([s0, s1], [t0, t1])
    return tuple(o[k] + s * u[k] + t * v[k] for k in range(3))


def plot_plane(ax, point, u, v, cover=(), colour: str = "tab:green", label: str = "") -> None:
    """Draw :func:`plane_patch`, translucent, with its label at a corner."""
    X, Y, Z = plane_patch(point, u, v, cover)
    ax.plot_surface(X, Y, Z, color=colour, alpha=0.12, edgecolor="none")
    if label:
        ax.text(X[1, 0], Y[1, 0], Z[1, 0], label, color=colour, fontsize=8)


def equal_axes(ax) -> None:
    """One unit is one unit on every axis, so that angles and collinearity look as they are."""
    lims = [ax.get_xlim3d(), ax.get_ylim3d(), ax.get_zlim3d()]
    half = max(hi - lo for lo, hi in lims) / 2
    for setter, (lo, hi) in zip((ax.set_xlim3d, ax.set_ylim3d, ax.set_zlim3d), lims):
        mid = (lo + hi) / 2
        setter(mid - half, mid + half)
    ax.set_box_aspect((1, 1, 1))


def look_at_plane(ax, u, v, tilt_deg: float = 50.0) -> None:
    """Turn the view so that the line of sight makes ``tilt_deg`` with the normal of the plane spanned by ``u``,
    ``v``: a plane seen edge-on hides what lies on it."""
    import numpy as np
    look_along_normal(ax, np.cross(_floats(u), _floats(v)), tilt_deg)


def look_along_normal(ax, normal, tilt_deg: float = 50.0) -> None:
    """As :func:`look_at_plane`, for the plane with the given normal."""
    import numpy as np
    n = np.array(_floats(normal))
    n = n / np.linalg.norm(n)
    w = np.cross(n, [0.0, 0.0, 1.0]) if abs(n[2]) < 0.9 else np.cross(n, [1.0, 0.0, 0.0])
    w = w / np.linalg.norm(w)
    t = np.radians(tilt_deg)
    eye = np.cos(t) * n + np.sin(t) * w
    if eye[2] < 0:
        eye = -eye
    ax.view_init(elev=float(np.degrees(np.arcsin(eye[2]))), azim=float(np.degrees(np.arctan2(eye[1], eye[0]))))


def backprojection_centre(cam) -> list[float]:
    """``o = -R^{-1} T``: the centre of ``Pi = [R, T]`` for any invertible ``R`` (a user's scene need not have a
    rotation)."""
    return _floats(-cam.R.solve(cam.T))


def _views(cams) -> dict:
    return {1: reference_camera(), **cams}


def _plane_normal(cam, l):
    """``R^T l``: the normal, in view 1's frame, of the plane through ``o`` that ``l`` back-projects to (5)."""
    import numpy as np
    return np.array(_floats(cam.R.T * l))


def backprojected_plane(cam, l):
    """The plane ``l^T (R X + T) = 0`` of the coimage ``l`` (5): a point on it (the centre) and two directions
    spanning it (orthogonal to the normal ``R^T l``)."""
    import numpy as np
    n = _plane_normal(cam, l)
    a = np.cross(n, [1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 * np.linalg.norm(n) else np.cross(n, [0.0, 1.0, 0.0])
    return backprojection_centre(cam), a, np.cross(n, a)


def ray_meets_planes(cams, points, lines) -> list[list[float]]:
    """Where the ray of ``x_1`` (from ``o_1 = 0``) meets the plane of each coimage: ``t d`` with ``d = x_1``,
    ``t = n^T o_i / n^T d``, ``n = R_i^T l_i``; a plane parallel to the ray gives no point. Empty without ``x_1``."""
    import numpy as np
    if 1 not in points:
        return []
    every = _views(cams)
    d = np.array(_floats(points[1]))
    out = []
    for i, ls in sorted(lines.items()):
        for l in ls:
            n = _plane_normal(every[i], l)
            if abs(n @ d) > 1e-12 * np.linalg.norm(n) * np.linalg.norm(d):
                out.append(list((n @ np.array(backprojection_centre(every[i]))) / (n @ d) * d))
    return out


def plot_measurements(ax, cams, points, lines, reach: float, colours=("red", "blue")) -> list[list[float]]:
    """What the images say in 3-D: for a point ``x_i`` the ray ``o_i + t R_i^{-1} x_i`` (``0 <= t``, drawn to length
    ``reach``), for a coimage ``l_i`` the plane through ``o_i`` with normal ``R_i^T l_i`` (5). ``cams`` are views
    ``2..m`` in view 1's frame (view 1 is ``[I, 0]``); ``points`` maps a view to ``x_i``, ``lines`` a view to a list
    of ``l_i``. With a point in view 1, where its ray meets each plane is marked (:func:`ray_meets_planes`): a single
    mark is one point on the ray that every plane contains. Returns the centres ``o_1 .. o_m``."""
    import numpy as np
    every = _views(cams)
    cs = [backprojection_centre(every[i]) for i in sorted(every)]
    ends = []
    for i, x in sorted(points.items()):
        d = np.array(_floats(every[i].R.solve(x)))
        d = reach * d / np.linalg.norm(d)
        o = np.array(cs[i - 1])
        ends.append(list(o + d))
        ax.plot(*zip(o, o + d), color=colours[0], lw=1.2)
        ax.text(*(o + d), f" x{i}", color=colours[0], fontsize=8)
    for i, ls in sorted(lines.items()):
        for l in ls:
            plot_plane(ax, *backprojected_plane(every[i], l), cover=cs + ends, colour=colours[1], label=f"l{i}")
    for mark in ray_meets_planes(cams, points, lines):
        ax.scatter(*mark, color=colours[1], marker="x", s=40)
    _mark_centres(ax, cs)
    return cs
