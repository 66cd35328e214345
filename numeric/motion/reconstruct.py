"""Motion and structure of a measured sequence by each method, compared with the sequence's own cameras
(``mvrank reconstruct``).

Methods: ``eight-point`` (the normalised eight-point algorithm between the reference view and each other view
separately, trimmed like Algorithm 1's start; each view's ``T`` has its own scale), ``incremental`` (the view-graph
start of :mod:`numeric.motion.incremental`: every view the graph connects, pycolmap's robust estimators and bundle
adjustment as views are added), ``points`` and ``mixed`` (Algorithm 1 of :mod:`numeric.motion.tracks` without and
with the line rows: free lines and the point-on-line incidences found in the data, from the incremental result),
``bundle-adjustment`` (:mod:`numeric.motion.tracks_bundle`, points and lines, from the incremental result on the
observations it kept) and ``pycolmap-bundle-adjustment`` (pycolmap's, from the same start on the same point
observations: the anchor). A dataset read with distorted
cameras is first moved to its pinhole images (:meth:`~numeric.measured.dataset.Dataset.undistorted`): these methods assume a pinhole camera.
A method that fails (too few shared tracks, a singular system) is reported as failed with its reason; the methods
that finished are kept.

Errors against the dataset's cameras ``P = K [R | t]`` (world frame), per view other than the reference: the
rotation error, the angle of ``R R_true^T`` computed as ``atan2`` of its sine and cosine (the paper's ``arccos`` form
has a floor near 1e-6 degrees), and the angle between ``T`` and ``T_true`` (both relative to the reference view).
Structure (points, mixed): the reconstructed points of the tracks kept, aligned to the dataset's 3-D points by the
least-squares similarity (Umeyama 1991), as the median distance over the RMS radius of the true points (percent).
"""
from __future__ import annotations

import time

import numpy as np

from numeric.motion import tracks as rf
from numeric.measured.dataset import Dataset
from numeric.motion.errors import direction_error_deg, rotation_error_deg  # noqa: F401 (rc.rotation_error_deg)

METHODS = ("eight-point", "incremental", "points", "mixed", "bundle-adjustment", "pycolmap-bundle-adjustment")
PROGRESS_LINES = 10            # the incremental start reports about this many times
A1_DEFAULT_MAX_VIEWS = 60       # Algorithm 1 (points, mixed) in "all" up to this many views (see run_method)


def similarity(A: np.ndarray, B: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """``(s, Q, c)`` of the least-squares similarity ``b ~ s Q a + c`` taking the points ``A`` onto ``B`` (Umeyama
    1991, with the reflection excluded)."""
    ma, mb = A.mean(0), B.mean(0)
    a, b = A - ma, B - mb
    U, S, Vt = np.linalg.svd(b.T @ a / len(A))
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    Q = U @ D @ Vt
    s = np.trace(np.diag(S) @ D) / np.mean(np.sum(a * a, 1))
    return float(s), Q, mb - s * Q @ ma


TRIM = 5.0      # the alignment is refit once on the points within TRIM x the median distance of the first fit


def similarity_residuals(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Distances ``|s Q a + c - b|`` after :func:`similarity`, refit once on the points within ``TRIM`` median
    distances (a least-squares alignment is moved by one point sent far away, e.g. a mismatched track that bundle
    adjustment's Huber loss lets drift: measured once at 1e6 times the scene's radius)."""
    s, Q, c = similarity(A, B)
    d = np.linalg.norm(s * A @ Q.T + c - B, axis=1)
    keep = d <= TRIM * np.median(d)
    if 4 <= keep.sum() < len(d):
        s, Q, c = similarity(A[keep], B[keep])
        d = np.linalg.norm(s * A @ Q.T + c - B, axis=1)
    return d


def true_motion(ds: Dataset, reference: int) -> tuple[np.ndarray, np.ndarray]:
    Rs, Ts = zip(*(ds.relative_motion(v, reference) for v in range(ds.m)))
    return np.array(Rs), np.array(Ts)


def eight_point_pairs(ds: Dataset, reference: int, obs: rf.Observations) -> dict:
    t0 = time.perf_counter()
    R, T, rejected, missing = np.full((ds.m, 3, 3), np.nan), np.full((ds.m, 3), np.nan), set(), []
    R[reference], T[reference] = np.eye(3), np.zeros(3)
    for v in range(ds.m):
        if v != reference:
            try:
                R[v], T[v], rej = rf.start(obs, reference, v)
            except rf.ReconstructionError as e:
                missing.append({"view": v, "reason": str(e)})
                continue
            rejected |= set(rej)
    note = "one eight-point problem per view; each T has its own scale"
    if missing:
        note += f"; no estimate for view(s) {', '.join(str(m['view']) for m in missing)} (fewer than 8 shared tracks)"
    return {"R": R, "T": T, "X": None, "converged": not missing, "iterations": 0, "rejected_points": sorted(rejected),
            "rejected_lines": [], "seconds": time.perf_counter() - t0, "note": note, "without_estimate": missing}


class Runs:
    """The computations one ``reconstruct`` call shares between its methods: the noise estimate, the incremental
    start, Algorithm 1's runs (points, mixed) and whether the methods were named by the user."""

    def __init__(self, explicit: bool = False, progress=None, loss: str | None = None):
        self.explicit, self.progress, self.loss = explicit, progress, loss or BUNDLE_LOSS
        self.sigma: float | None = None
        self.incremental: rf.Factorization | None = None
        self.algorithm1: dict = {}


def run_method(ds: Dataset, method: str, reference: int, obs: rf.Observations | None = None,
               runs: Runs | None = None) -> dict:
    """One method; ``runs`` keeps what the methods share (the incremental start is computed once: Algorithm 1 and
    both bundle adjustments start from it, its seconds counted in its own row)."""
    obs = obs or rf.Observations.of(ds)
    runs = Runs() if runs is None else runs
    if method == "eight-point":
        return eight_point_pairs(ds, reference, obs)
    if method == "incremental":
        return _incremental_record(_incremental(ds, obs, reference, runs))
    if method == "bundle-adjustment":
        return _bundle(ds, obs, reference, runs)
    if method == "pycolmap-bundle-adjustment":
        from numeric.motion.incremental import pycolmap_bundle
        f = _incremental(ds, obs, reference, runs)
        out = pycolmap_bundle(obs, f, _sigma(ds, runs), loss=runs.loss)
        out["start"] = "incremental"
        return out
    lines = method == "mixed"
    if not runs.explicit and ds.m > A1_DEFAULT_MAX_VIEWS:
        raise MethodSkipped(f"Algorithm 1 on {ds.m} views is left out of --method all above "
                            f"{A1_DEFAULT_MAX_VIEWS} views (its iterations grow with the views); "
                            f"--method {method} runs it")
    if lines and not len(ds.line_tracks):
        raise MethodSkipped("the dataset has no line tracks (mixed would repeat points)")
    if lines not in runs.algorithm1:
        runs.algorithm1[lines] = _algorithm1(ds, obs, reference, runs, lines)
    f, said = runs.algorithm1[lines]
    out = _factorization_record(f)
    out["note"] = said
    sigma = _sigma(ds, runs)
    c_start, c_end = start_cost(obs, *f.start, sigma), start_cost(obs, f.R, f.T, sigma)
    out["start_costs"] = {"start": c_start, "result": c_end}
    if c_end > c_start:
        # reported, not replaced (ledger C37: Algorithm 1's fixed point can repel; C39: it minimises the algebraic
        # residual of (61), not the image error)
        out["note"] += (f"; ended above its start's cost ({c_end:.3g} > {c_start:.3g}): Algorithm 1 minimises the "
                        f"algebraic residual of (61), not the image error (C39), and its fixed point can repel (C37)")
    return out


def _algorithm1(ds: Dataset, obs: rf.Observations, reference: int, runs: Runs, lines: bool):
    """Algorithm 1 from the incremental result where it poses every view, else from its own start."""
    try:
        f0 = _incremental(ds, obs, reference, runs)
        if np.isfinite(f0.R[:, 0, 0]).all():
            f = rf.factorize(ds, reference, use_lines=lines, obs=obs, initial=(f0.R, f0.T))
            return f, "from the incremental result"
        why = "the incremental start leaves views unposed"
    except rf.ReconstructionError as e:
        why = f"no incremental start ({e})"
    return rf.factorize(ds, reference, use_lines=lines, obs=obs), f"from its own eight-point start ({why})"


class MethodSkipped(Exception):
    """A method that does not apply to the dataset (the record says why; not a failure)."""


def _factorization_record(f: rf.Factorization) -> dict:
    return {"R": f.R, "T": f.T, "X": f.X, "converged": f.converged, "iterations": f.iterations,
            "final_change": f.final_change, "rejected_points": f.rejected_points, "rejected_lines": f.rejected_lines,
            "incidences": f.incidences, "sigma_px": f.sigma_px, "start_pair": list(f.start_pair),
            "seconds": f.seconds}


def _incremental_record(f: rf.Factorization) -> dict:
    g = f.registered
    out = _factorization_record(f)
    out["converged"] = None                     # a sequence of estimates, no iteration to converge
    out["start_pair"] = [g.pair.a, g.pair.b]
    out["excluded_observations"] = len(f.excluded)
    out["bundle_rounds"] = len(g.ba_rounds)
    out["note"] = (f"initial pair {g.pair.a}, {g.pair.b} ({g.pair.inliers} essential inliers, ray angle "
                   f"{g.pair.angle_deg:.1f} deg, homography {100 * g.pair.h_ratio:.0f} %; {g.pair_bounds}); "
                   f"{len(g.order)} views posed, {len(g.ba_rounds)} global bundle adjustments (pycolmap)")
    if f.unposed:
        out["without_estimate"] = [{"view": v, "reason": r} for v, r in f.unposed.items()]
        out["note"] += "; not posed: " + ", ".join(f"view {v} ({r})" for v, r in f.unposed.items())
    return out


def _sigma(ds: Dataset, runs: Runs) -> float:
    if runs.sigma is None:
        runs.sigma = pose_sigma(ds)
    return runs.sigma


def pose_sigma(ds: Dataset) -> float:
    """The robust noise level (px) of the point observations under the dataset's cameras: the check's estimate
    (:func:`numeric.measured.track_check.check_dataset`, each track re-triangulated in the image frame)."""
    from numeric.measured.track_check import check_dataset
    return float(check_dataset(ds)["summary"]["points"]["sigma_px"])


def sigma_under(ds: Dataset, R: np.ndarray, T: np.ndarray) -> float | None:
    """:func:`pose_sigma` with the dataset's cameras replaced by ``K_v [R_v | T_v]`` (a result's motion; None where
    a view is unposed)."""
    import dataclasses
    if not np.isfinite(R).all() or not np.isfinite(T).all():
        return None
    cams = [dataclasses.replace(c, R=np.asarray(R[v]), t=np.asarray(T[v])) for v, c in enumerate(ds.cameras)]
    return pose_sigma(dataclasses.replace(ds, cameras=cams, points3d=None))


def _incremental(ds: Dataset, obs: rf.Observations, reference: int, runs: Runs) -> rf.Factorization:
    from numeric.motion.incremental import incremental
    if runs.incremental is None:
        prog = None
        if runs.progress:
            step = max(1, ds.m // PROGRESS_LINES)

            def prog(n, m, rounds):
                if n % step == 0 or n == m:
                    runs.progress(f"{ds.name}: incremental: {n} of {m} views posed, {rounds} global bundle "
                                  f"adjustment(s)")
        runs.incremental = incremental(obs, reference, _sigma(ds, runs), prog)
    return runs.incremental


def model_optimum(ds: Dataset, sigma_px: float, solver: str = "pycolmap", loss: str | None = None) -> dict:
    """Bundle adjustment started at the dataset's own poses and 3-D points (``ds`` pinhole: undistorted first), on
    the point observations within the incremental start's final threshold under them: the optimum a model sits at
    when its poses are one of its observations (a COLMAP model: its filter, then least squares). ``solver``
    ``"pycolmap"`` or ``"mvrank"``; the result in view 0's frame as :func:`run_method`'s records."""
    from numeric.motion import incremental as inc
    from numeric.motion.tracks_bundle import bundle_adjust
    obs = rf.Observations.of(ds)
    R, T = true_motion(ds, 0)
    c = ds.cameras[0]
    X = ds.points3d @ c.R.T + c.t
    thr = inc.threshold(sigma_px)
    out = []
    for j, pix in enumerate(obs.pixels):
        for v, u in pix.items():
            q = obs.K[v] @ (R[v] @ X[j] + T[v])
            if not (q[2] > 0 and np.linalg.norm(q[:2] / q[2] - u) <= thr):
                out.append((j, v))
    f = rf.Factorization(0, (0, 1), R, T, X, np.zeros((0, 3)), np.zeros((0, 3)), 0, 0.0, True, [], [], 0, sigma_px,
                         excluded=tuple(out))
    if solver == "pycolmap":
        return inc.pycolmap_bundle(obs, f, sigma_px, loss=loss or BUNDLE_LOSS)
    return bundle_adjust(ds, f, sigma_px, obs.without(out), use_lines=False, loss=loss or BUNDLE_LOSS)


def start_cost(obs: rf.Observations, R: np.ndarray, T: np.ndarray, sigma_px: float) -> float:
    """The Huber cost (threshold ``HUBER_K sigma``) of every point observation of the views a start poses, each
    track triangulated linearly from that start's motion: one measure for starts that keep different tracks."""
    from numeric.motion.incremental import _project, triangulate
    from numeric.motion.tracks_bundle import HUBER_K
    c = HUBER_K * sigma_px
    posed = np.isfinite(R[:, 0, 0])
    total, n = 0.0, 0
    for j, pv in enumerate(obs.points):
        vs = [v for v in pv if posed[v]]
        if len(vs) < 2:
            continue
        X = triangulate([pv[v] for v in vs], [np.column_stack([R[v], T[v]]) for v in vs])
        for v in vs:
            p, z = _project(R[v], T[v], obs.K[v], X[None]) if np.isfinite(X).all() else (None, [-1.0])
            e = np.linalg.norm(p[0] - obs.pixels[j][v]) if z[0] > 0 else np.inf
            total += e * e / 2 if e <= c else c * (e - c / 2) if np.isfinite(e) else c * c * 1e3
            n += 1
    return total / max(n, 1)


def _bundle(ds: Dataset, obs: rf.Observations, reference: int, runs: Runs) -> dict:
    """mvrank's bundle adjustment (:func:`numeric.motion.tracks_bundle.bundle_adjust`, Levenberg-Marquardt with
    the Schur complement, the run's loss: ``BUNDLE_LOSS`` unless named) from the incremental result, on the observations it uses
    (the views it could not pose left out); the lines, where every view is posed, triangulated for its motion."""
    from numeric.motion.tracks_bundle import bundle_adjust
    import copy
    sigma = _sigma(ds, runs)
    f = copy.copy(_incremental(ds, obs, reference, runs))
    unposed = np.flatnonzero(~np.isfinite(f.R[:, 0, 0]))
    use = obs.without(f.excluded, unposed)
    f.R, f.T = f.R.copy(), f.T.copy()
    f.R[unposed], f.T[unposed] = np.eye(3), np.zeros(3)          # placeholders: they have no observations
    if len(unposed) == 0 and len(obs.lines):
        L0, Ld, rejected = rf.lines_for_motion(obs, f.R, f.T, f.reference)
        f.line_points, f.line_directions, f.rejected_lines = L0, Ld, rejected
    out = bundle_adjust(ds, f, sigma, use, loss=runs.loss)
    out["R"], out["T"] = out["R"].copy(), out["T"].copy()
    out["R"][unposed], out["T"][unposed] = np.nan, np.nan
    out["start"] = "incremental"
    if out["cost"][1] > out["cost"][0]:
        out.update(R=f.R, T=f.T, X=f.X, converged=False)
        out["note"] += "; ended above its start's cost: the start is kept"
    return out


def errors(ds: Dataset, res: dict, reference: int) -> dict:
    """Rotation and translation-direction errors per view (degrees) and the structure error (percent)."""
    Rt, Tt = true_motion(ds, reference)
    others = [v for v in range(ds.m) if v != reference and np.isfinite(res["R"][v]).all()]
    rot = rotation_error_deg(res["R"][others], Rt[others])
    tra = direction_error_deg(res["T"][others], Tt[others])
    out = {"views": others, "rotation_deg": rot.tolist(), "translation_deg": tra.tolist(),
           "median_rotation_deg": float(np.median(rot)), "median_translation_deg": float(np.median(tra)),
           "max_rotation_deg": float(rot.max()), "views_without_estimate": ds.m - 1 - len(others),
           "structure_pct": None, "structure_points": 0}
    if res.get("X") is not None and ds.points3d is not None:
        c = ds.cameras[reference]
        truth = ds.points3d @ c.R.T + c.t
        keep = np.isfinite(res["X"][:, 0])
        keep[res["rejected_points"]] = False
        if keep.sum() >= 4:
            d = similarity_residuals(res["X"][keep], truth[keep])
            radius = np.sqrt(np.mean(np.sum((truth[keep] - truth[keep].mean(0)) ** 2, 1)))
            out["structure_pct"] = float(100 * np.median(d) / radius)
            out["structure_points"] = int(keep.sum())
    return out


FAILURES = (rf.ReconstructionError, np.linalg.LinAlgError, ValueError, FloatingPointError, ZeroDivisionError,
            IndexError)


def reconstruct(ds: Dataset, methods=METHODS, reference: int = 0, progress=None, loss: str | None = None) -> dict:
    """Every method on ``ds``: the JSON document of ``mvrank reconstruct --json`` (see the README). A method that
    fails or does not apply gets a record with ``"failed"`` or ``"skipped"`` and its reason; the others are kept.
    ``loss``: both bundle adjustments' (``"squared"`` or ``"huber"``; default ``BUNDLE_LOSS``)."""
    if not 0 <= reference < ds.m:
        raise rf.ReconstructionError(f"--reference {reference}: the dataset has views 0..{ds.m - 1}")
    notes = []
    if ds.rays is not None:
        ds = ds.undistorted()
        notes.append("distorted cameras: the methods run on the corners moved to their pinhole images")
    obs = rf.Observations.of(ds)
    out, runs, results = [], Runs(tuple(methods) != METHODS, progress, loss), {}
    for m in methods:
        if progress:
            progress(f"{ds.name}: {m} ...")
        t0 = time.perf_counter()
        try:
            res = run_method(ds, m, reference, obs, runs)
        except MethodSkipped as e:
            out.append({"method": m, "reference_view": reference, "skipped": str(e)})
            continue
        except FAILURES as e:
            out.append({"method": m, "reference_view": reference, "failed": f"{e.__class__.__name__}: {e}",
                        "seconds": time.perf_counter() - t0})
            continue
        err = errors(ds, res, reference)
        rec = {"method": m, "reference_view": reference,
               "views": [{"view": v, "image": ds.image_name(v), "R": res["R"][v].tolist(), "T": res["T"][v].tolist()}
                         for v in range(ds.m) if np.isfinite(res["R"][v]).all()],
               "converged": None if res["converged"] is None else bool(res["converged"]),
               "iterations": int(res["iterations"]),
               "rejected_tracks": len(res["rejected_points"]) + len(res["rejected_lines"]),
               "rejected_point_tracks": res["rejected_points"], "rejected_line_tracks": res["rejected_lines"],
               "seconds": res["seconds"], "errors": err}
        for k in ("final_change", "incidences", "sigma_px", "start_pair", "note", "without_estimate",
                  "median_residual_px", "start_iterations", "cost", "start", "start_costs", "excluded_observations",
                  "bundle_rounds"):
            if k in res:
                rec[k] = res[k]
        if m in BUNDLE_METHODS:
            rec["residual_sigma_px"] = {"result": sigma_under(ds, res["R"], res["T"]),
                                        "dataset": runs.sigma}
            results[m] = res
        out.append(rec)
    if all(m in results for m in BUNDLE_METHODS):
        a, b = (results[m] for m in BUNDLE_METHODS)
        ok = np.isfinite(a["R"][:, 0, 0]) & np.isfinite(b["R"][:, 0, 0])
        gap = rotation_error_deg(a["R"][ok], b["R"][ok])
        for rec in out:
            if rec["method"] == BUNDLE_METHODS[0] and "errors" in rec:
                rec["against_pycolmap"] = {"median_rotation_deg": float(np.median(gap)),
                                           "max_rotation_deg": float(gap.max()),
                                           "translation_deg": float(np.median(direction_error_deg(
                                               a["T"][ok & (np.arange(ds.m) != reference)],
                                               b["T"][ok & (np.arange(ds.m) != reference)])))}
                rec["against_pycolmap"]["within_goal"] = rec["against_pycolmap"]["max_rotation_deg"] <= SAME_OPTIMUM_DEG
                # pycolmap's adjusts the points alone: the same observations only where the data have no lines
                rec["against_pycolmap"]["same_observations"] = not len(ds.line_tracks)
    return {"dataset": ds.name, "views": ds.m, "point_tracks": len(ds.point_tracks), "line_tracks": len(ds.line_tracks),
            "loss": runs.loss, "notes": notes, "methods": out}


BUNDLE_METHODS = ("bundle-adjustment", "pycolmap-bundle-adjustment")
# the squared loss on the observations the incremental filter kept (within its threshold): COLMAP's own practice
# (filter, then least squares), so its model's poses are this problem's optimum
BUNDLE_LOSS = "squared"
SAME_OPTIMUM_DEG = 0.01         # the two bundle adjustments agree when no view's rotations differ by more


def render(doc: dict) -> str:
    """The terminal table: one row per method."""
    lines = [f"{doc['dataset']}: {doc['views']} views, {doc['point_tracks']} point tracks, {doc['line_tracks']} line "
             f"tracks; errors against the dataset's cameras (degrees; structure: median distance / RMS radius)",
             f"{'method':<26} {'rot med':>8} {'rot max':>8} {'T dir med':>9} {'struct %':>8} {'iter':>5} "
             f"{'conv':>5} {'rejected':>8} {'s':>6}  note"]
    for note in doc.get("notes", []):
        lines.insert(1, f"note: {note}")
    for r in doc["methods"]:
        if "errors" not in r:
            lines.append(f"{r['method']:<26} " + (f"skipped: {r['skipped']}" if "skipped" in r else f"failed: {r['failed']}"))
            continue
        e = r["errors"]
        st = "-" if e["structure_pct"] is None else f"{e['structure_pct']:.2f}"
        lines.append(f"{r['method']:<26} {e['median_rotation_deg']:>8.3f} {e['max_rotation_deg']:>8.3f} "
                     f"{e['median_translation_deg']:>9.2f} {st:>8} {r['iterations']:>5} "
                     f"{'-' if r['converged'] is None else 'yes' if r['converged'] else 'no':>5} "
                     f"{r['rejected_tracks']:>8} {r['seconds']:>6.1f}  "
                     + (f"{e['views_without_estimate']} view(s) without estimate" if e["views_without_estimate"] else ""))
    for r in doc["methods"]:
        if "against_pycolmap" in r:
            g, s = r["against_pycolmap"], r["residual_sigma_px"]
            lines.append(f"{r['method']} against pycolmap's from the same start: rotations within "
                         f"{g['max_rotation_deg']:.2g} deg" + (f" (goal {SAME_OPTIMUM_DEG:g})" if g["same_observations"]
                                                               else " (mvrank's with the line tracks, pycolmap's "
                                                               "without)") +
                         (f"; noise {s['result']:.3f} px under its poses, {s['dataset']:.3f} under the dataset's"
                          if s.get("result") is not None else ""))
    return "\n".join(lines) + "\n"
