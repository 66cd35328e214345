"""The scene of Section 7: four cubes seen by four calibrated cameras (Fig. 13).

Cube edges 30, 40, 60 and 80 (units of focal length), corners at depths between 75 and 350 in the first view;
the motions relative to view 1 are an XX-motion (translation along X, rotation about X) of -10 degrees and 20
units, a YY-motion of 10 degrees and 20 units and a YY-motion of -10 degrees and 20 units. The cube positions
are not given in the paper; the ones here (`CUBES`) satisfy the stated depth range and keep every corner in a
90 degree field of view in all four views.
"""
from __future__ import annotations

import itertools

import numpy as np

CUBES = (  # (corner with the smallest coordinates, edge length): depths 75..350, every corner inside the 90 degree field of view
    (np.array([-50.0, -40.0, 75.0]), 30.0),
    (np.array([10.0, -50.0, 120.0]), 40.0),
    (np.array([-90.0, -20.0, 200.0]), 60.0),
    (np.array([5.0, 5.0, 270.0]), 80.0),
)
MOTIONS = (("X", -10.0, "X", 20.0), ("Y", 10.0, "Y", 20.0), ("Y", -10.0, "Y", 20.0))


def rotation(axis: str, degrees: float) -> np.ndarray:
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    return {"X": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]), "Y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "Z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def cameras() -> list[tuple[np.ndarray, np.ndarray]]:
    """(R_i, T_i) of views 2..4 relative to view 1: rotation about the first axis, translation along the second."""
    out = []
    for rot_axis, deg, tr_axis, dist in MOTIONS:
        T = np.zeros(3)
        T["XYZ".index(tr_axis)] = dist
        out.append((rotation(rot_axis, deg), T))
    return out


def corners_and_edges():
    """The 32 corners and, for each, the second points of its three edges (along the cube's axes)."""
    out = []
    for base, a in CUBES:
        for bits in itertools.product((0, 1), repeat=3):
            p = base + a * np.array(bits, float)
            ends = [p + a * (1 - 2 * b) * np.eye(3)[k] for k, b in enumerate(bits)]
            out.append((p, ends))
    return out


def images(noise_px: float = 0.0, noise_deg: float = 0.0, rng=None, image_size: float = 500.0, fov_deg: float = 90.0):
    """Point images ``x = (R X + T) / z`` and edge coimages for the four views, with Gaussian noise of ``noise_px``
    pixels on points and a random rotation of ``noise_deg`` degrees of each line (footnote 17)."""
    rng = rng or np.random.default_rng(0)
    px = np.tan(np.radians(fov_deg / 2)) * 2 / image_size  # one pixel in units of focal length
    cams = [(np.eye(3), np.zeros(3))] + cameras()
    pts, lns = [], []
    for R, T in cams:
        vp, vl = [], []
        for p, ends in corners_and_edges():
            X = R @ p + T
            x = X / X[2]
            x_noisy = x + np.r_[rng.normal(0, noise_px * px, 2), 0]
            vp.append(x_noisy)
            ls = []
            for e in ends:
                l = np.cross(X, R @ e + T)
                if np.linalg.norm(l) < 1e-9 * np.linalg.norm(X) ** 2:
                    raise ValueError("an edge passes through a camera centre: its image is a point, not a line")
                l /= np.linalg.norm(l)
                if noise_deg:
                    axis = rng.normal(size=3)
                    axis -= axis.dot(l) * l
                    axis /= np.linalg.norm(axis)
                    ang = np.radians(rng.normal(0, noise_deg))
                    l = np.cos(ang) * l + np.sin(ang) * axis
                ls.append(l)
            vl.append(ls)
        pts.append(vp)
        lns.append(vl)
    return pts, lns


def true_depths() -> np.ndarray:
    return np.array([p[2] for p, _ in corners_and_edges()])


def field_of_view_ok(fov_deg: float = 90.0) -> bool:
    t = np.tan(np.radians(fov_deg / 2))
    for R, T in [(np.eye(3), np.zeros(3))] + cameras():
        for p, _ in corners_and_edges():
            X = R @ p + T
            if X[2] <= 0 or abs(X[0] / X[2]) > t or abs(X[1] / X[2]) > t:
                return False
    return True
