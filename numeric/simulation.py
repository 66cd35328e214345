"""The experiment of Section 7 (Figs. 14, 15): Algorithm 1 with points only and with mixed features under noise.

Noise: independent Gaussian noise of ``sigma`` pixels on each image point (500 x 500 image, 90 degree field of
view) and a random rotation of each line of ``sigma / 5`` degrees (0..5 px with 0..1 degree, as in the paper).
Errors, as in the paper: rotation ``arccos((tr(R R~^T) - 1) / 2)`` in degrees, translation the angle between T and
T~ in degrees, structure ``100 |alpha - alpha~| / |alpha|`` percent. Both algorithms start from the same
eight-point initialisation. Reproducible from ``seed`` (numpy's default_rng).
"""
from __future__ import annotations

import numpy as np

from . import cubes
from .factorization import algorithm1

LEVELS_PX = (0.0, 1.0, 2.0, 3.0, 4.0, 5.0)


def _angle(a, b):
    c = np.dot(a, b) / np.linalg.norm(a) / np.linalg.norm(b)
    return float(np.degrees(np.arccos(np.clip(c, -1, 1))))


def errors(result, motions_true, alpha_true) -> dict:
    out = {}
    for k, ((R, T), (Rt, Tt)) in enumerate(zip(result.motions, motions_true), start=2):
        out[f"rotation 1-{k}"] = float(np.degrees(np.arccos(np.clip((np.trace(R @ Rt.T) - 1) / 2, -1, 1))))
        out[f"translation 1-{k}"] = _angle(T, Tt)
    out["structure %"] = float(100 * np.linalg.norm(result.depths - alpha_true) / np.linalg.norm(alpha_true))
    return out


def run(levels=LEVELS_PX, trials: int = 50, seed: int = 7, eps: float = 1e-8, max_iter: int = 100, progress=None) -> dict:
    rng = np.random.default_rng(seed)
    z = cubes.true_depths()
    alpha = z / z[0]
    truth = cubes.cameras()
    table = {}
    for px in levels:
        acc = {"points only": [], "mixed": []}
        for _ in range(trials):
            pts, lns = cubes.images(px, px / 5, rng)
            for label, L in (("points only", None), ("mixed", lns)):
                acc[label].append(errors(algorithm1(pts, L, eps, max_iter), truth, alpha))
        table[str(px)] = {label: {k: float(np.mean([e[k] for e in v])) for k in v[0]} for label, v in acc.items()}
        if progress:
            progress(f"{px} px: " + ", ".join(f"{lab} rot 1-2 {table[str(px)][lab]['rotation 1-2']:.3f} deg"
                                              for lab in acc))
    return {"seed": seed, "trials": trials, "levels_px": list(levels), "mean_errors": table}


def mixed_better(doc: dict) -> dict:
    """For each error measure and noise level > 0: is the mixed-feature mean error lower?"""
    out = {}
    for px, row in doc["mean_errors"].items():
        if float(px) == 0:
            continue
        out[px] = {k: row["mixed"][k] < row["points only"][k] for k in row["mixed"]}
    return out
