"""COLMAP models through pycolmap (COLMAP's own reader): binary or text, every camera model, rigs and frames.

A model is a folder with ``cameras``, ``images`` and ``points3D`` (``.bin``, COLMAP's default, or ``.txt``; with
``rigs`` and ``frames`` in COLMAP >= 3.12, read by pycolmap). Each registered image is a view (in increasing
IMAGE_ID) with its camera ``x_cam = R X + t`` (``cam_from_world``, a rig's frame composed in), its name and only
the 2-D points that observe a 3-D point; each 3-D point with at least 2 images is a point track (in increasing
POINT3D_ID, kept as :attr:`~numeric.measured.dataset.Dataset.point_ids`). What the model holds and a rank test cannot use is skipped and
counted in the dataset's notes, never fatal: a point seen in fewer than 2 images, an image without a pose, an
observation outside its camera model's invertible domain; a point observed twice in one image keeps the
observation nearest the model's reprojection of the point (each such choice recorded in ``origin["duplicates"]``:
the point, the image, the POINT2D_IDX kept and dropped and their distances to the reprojection, px). Distorted cameras carry every corner's ray and the
Jacobian of its undistortion (:mod:`numeric.measured.camera_models`). COLMAP models hold no lines.

Limits: the model's files together at most ``max_bytes`` (``MODEL_MAX_BYTES``, the option
``--max-model-bytes``); the track table is dense (4 bytes per track and view). A binary file whose leading
record count cannot fit in its size is refused before pycolmap reads it (a truncated file cannot ask for memory).
"""
from __future__ import annotations

import os
import struct
from pathlib import Path

import numpy as np

from numeric.base import limits as L
from numeric.base import staging
from numeric.measured.camera_models import (HALF, PINHOLE_MODELS, calibration_matrix, project, pycolmap_camera,
                                            rays)
from numeric.measured.dataset import Dataset, DatasetError, ViewCamera

PARTS = ("cameras", "images", "points3D")
# the smallest record of each binary file after its uint64 count (COLMAP's reconstruction_io_binary.cc):
# camera: id u32, model i32, width u64, height u64; image: id u32, q 4 f64, t 3 f64, camera u32, name "\0",
# points u64; point: id u64, xyz 3 f64, rgb 3 u8, error f64, track length u64
MIN_RECORD = {"cameras": 24, "images": 77, "points3D": 51}


def model_format(folder: Path) -> str | None:
    """``"bin"`` or ``"txt"`` when ``folder`` holds all three parts in that format (binary preferred), else None."""
    for ext in ("bin", "txt"):
        if all((folder / f"{p}.{ext}").is_file() for p in PARTS):
            return ext
    return None


def looks_like_colmap(folder: Path) -> bool:
    return any((folder / f"{p}.{e}").exists() for p in PARTS for e in ("bin", "txt"))


def _check_files(folder: Path, ext: str, max_bytes: int) -> None:
    sizes = {p: (folder / f"{p}.{ext}").stat().st_size for p in PARTS}
    total = sum(sizes.values())
    if total > max_bytes:
        raise DatasetError(f"{folder}: the model's files take {total} bytes, more than the limit of {max_bytes} "
                           "(raise it with --max-model-bytes)")
    if ext != "bin":
        return
    for p in PARTS:
        path = folder / f"{p}.bin"
        with open(path, "rb") as f:
            head = f.read(8)
        if len(head) < 8:
            raise DatasetError(f"{path}: truncated (shorter than its 8-byte record count)")
        (count,) = struct.unpack("<Q", head)
        if count * MIN_RECORD[p] > sizes[p] - 8:
            raise DatasetError(f"{path}: says it holds {count} records, which cannot fit in its {sizes[p]} bytes "
                               "(a truncated or corrupt file)")


def _reconstruction(folder: Path, ext: str):
    import pycolmap
    r = pycolmap.Reconstruction()
    try:
        (r.read_binary if ext == "bin" else r.read_text)(str(folder))
    except Exception as e:                  # pycolmap raises ValueError, IndexError, RuntimeError with COLMAP's text
        msg = " ".join(str(e).split())[:300] or e.__class__.__name__
        raise DatasetError(f"{folder}: cannot read the COLMAP {'binary' if ext == 'bin' else 'text'} model "
                           f"(pycolmap: {msg})") from None
    return r


def read_colmap(folder, max_bytes: int | None = None) -> Dataset:
    """The COLMAP model in ``folder`` as a :class:`~numeric.measured.dataset.Dataset` (module docstring)."""
    folder = Path(folder)
    ext = model_format(folder)
    if ext is None:
        have = sorted(p.name for p in folder.iterdir() if p.stem in PARTS)
        raise DatasetError(f"{folder}: a COLMAP model needs cameras, images and points3D, all .bin or all .txt "
                           f"(found {', '.join(have) or 'none'})")
    _check_files(folder, ext, L.MODEL_MAX_BYTES if max_bytes is None else max_bytes)
    return from_reconstruction(_reconstruction(folder, ext), folder.name, str(folder), ext)


def from_reconstruction(r, name: str = "reconstruction", source: str = "", ext: str = "bin") -> Dataset:
    """A ``pycolmap.Reconstruction`` (read or built in memory) as a :class:`~numeric.measured.dataset.Dataset`
    (module docstring; ``ext``: the format a filtered copy is written in)."""
    folder = source or name
    notes = []
    iids = sorted(int(i) for i in r.images)
    posed = [i for i in iids if r.images[i].has_pose]
    if len(iids) - len(posed):
        notes.append(f"{len(iids) - len(posed)} image(s) without a pose (not registered) skipped")
    if len(posed) < 2:
        raise DatasetError(f"{folder}: {len(posed)} registered image(s); a rank condition needs at least 2 views")
    if len(posed) > L.MODEL_MAX_VIEWS:
        raise DatasetError(f"{folder}: {len(posed)} registered images (at most {L.MODEL_MAX_VIEWS})")
    cams, corners, idx2d, pids, pviews, pcorner = [], [], [], [], [], []
    col_cams = []
    for v, iid in enumerate(posed):
        im = r.images[iid]
        pose = im.cam_from_world()
        cam = r.cameras[im.camera_id]
        model = cam.model.name
        cams.append(ViewCamera(calibration_matrix(cam), np.array(pose.rotation.matrix(), dtype=float),
                               np.array(pose.translation, dtype=float), im.name, model,
                               tuple(float(p) for p in cam.params), (int(cam.width), int(cam.height))))
        col_cams.append(cam)
        if not (np.isfinite(cams[-1].R).all() and np.isfinite(cams[-1].t).all() and np.isfinite(cam.params).all()):
            raise DatasetError(f"{folder}: image {iid} ({im.name}) has a pose or camera that is not finite")
        obs = np.asarray(im.get_observation_point2D_idxs(), dtype=np.int64)
        seen = im.get_observation_points2D()                   # the same points, in the same order
        xy = np.array([q.xy for q in seen], dtype=float).reshape(-1, 2) - HALF
        if not np.isfinite(xy).all():
            raise DatasetError(f"{folder}: image {iid} ({im.name}) has a 2-D point that is not finite")
        corners.append(xy)
        idx2d.append(obs)
        pids.append(np.array([q.point3D_id for q in seen], dtype=np.int64))
        pviews.append(np.full(len(obs), v))
        pcorner.append(np.arange(len(obs)))
    distorted = sorted({c.model for c in cams} - set(PINHOLE_MODELS))
    ray_x = ray_J = None
    if distorted:
        ray_x, ray_J = [], []
        bad = 0
        for v, cam in enumerate(col_cams):
            x, J, ok = rays(cam, corners[v])
            ray_x.append(x)
            ray_J.append(J)
            bad += int((~ok).sum())
            keep = ok
            pids[v] = np.where(keep, pids[v], -1)
        notes.append(f"{sum(c.model in distorted for c in cams)} view(s) with distorted cameras "
                     f"({', '.join(distorted)}): each corner's noise is carried through its undistortion Jacobian")
        if bad:
            notes.append(f"{bad} observation(s) outside their camera model's invertible domain (no ray) skipped")
    pid, view, corner = (np.concatenate(a) for a in (pids, pviews, pcorner))
    use = pid >= 0
    pid, view, corner = pid[use], view[use], corner[use]
    ids, row = np.unique(pid, return_inverse=True)
    m = len(cams)
    # duplicates (a point twice in one image): rank each by its distance to the reprojection, keep the nearest
    key = row * m + view
    dup = np.bincount(key, minlength=len(ids) * m)[key] > 1
    dist = np.zeros(len(pid))
    if dup.any():
        for k in np.flatnonzero(dup):
            X = np.asarray(r.points3D[int(pid[k])].xyz, dtype=float)
            c = cams[view[k]]
            xc = c.R @ X + c.t
            dist[k] = np.linalg.norm(project(col_cams[view[k]], (xc[:2] / xc[2])[None])[0] - corners[view[k]][corner[k]])
        notes.append(f"{int(dup.sum() - len(np.unique(key[dup])))} observation(s) of a point in an image that "
                     "already had one: kept the one nearest the model's reprojection of the point")
    order = np.lexsort((dist, key))
    first = np.ones(len(order), bool)
    first[1:] = key[order][1:] != key[order][:-1]
    sel = order[first]
    kept_at = order[np.maximum.accumulate(np.where(first, np.arange(len(order)), 0))]   # each key's kept one
    duplicates = [{"point3D_id": int(pid[k]), "image_id": int(posed[view[k]]),
                   "kept_point2D_idx": int(idx2d[view[k]][corner[j]]), "kept_px": float(dist[j]),
                   "dropped_point2D_idx": int(idx2d[view[k]][corner[k]]), "dropped_px": float(dist[k])}
                  for k, j in zip(order[~first], kept_at[~first])]
    tracks = np.full((len(ids), m), -1, dtype=np.int32)
    tracks[row[sel], view[sel]] = corner[sel]
    seen = (tracks >= 0).sum(axis=1)
    short = seen < 2
    if short.any():
        notes.append(f"{int(short.sum())} point(s) seen in fewer than 2 images skipped")
    tracks, ids = tracks[~short], ids[~short]
    X = np.array([r.points3D[int(i)].xyz for i in ids], dtype=float).reshape(-1, 3)
    bad = np.flatnonzero(~np.isfinite(X).all(axis=1))
    if len(bad):
        raise DatasetError(f"{folder}: point {int(ids[bad[0]])} is not finite")
    return Dataset(name, source, "colmap", cams, corners, [np.zeros((0, 4)) for _ in cams], tracks,
                   np.zeros((0, m), dtype=np.int32), X, None, notes, point_ids=ids, rays=ray_x, ray_jacobians=ray_J,
                   origin={"format": ext, "image_ids": posed, "point2D_idx": idx2d, "duplicates": duplicates})


def _atomic_dir(out: Path, fill) -> None:
    """Fill a fresh sibling directory and rename it to ``out`` (no half-written model; ``out`` must not exist or be
    an empty directory)."""
    out = Path(out)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise DatasetError(f"{out}: exists and is not an empty directory (a filtered model is written to a new one)")
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(staging.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        fill(tmp)
        if out.exists():
            out.rmdir()
        os.replace(tmp, out)
    finally:
        staging.done(tmp)


def write_filtered(ds: Dataset, drop_observations, drop_tracks, out) -> dict:
    """The model ``ds`` was read from without the observations ``(row, view)`` and the tracks ``row`` given, in
    its own format (binary or text), to the new directory ``out``. COLMAP deletes a point whose track falls
    below 2 observations, so such a point is dropped whole. Returns the counts of the model's observations
    removed: ``single`` (alone), ``in_tracks`` (every observation of the ``tracks`` points dropped whole, those the
    dataset skipped included)."""
    if ds.layout != "colmap" or ds.origin is None:
        raise DatasetError(f"{ds.source}: not read from a COLMAP model")
    ext = ds.origin["format"]
    r = _reconstruction(Path(ds.source), ext)
    iids, idx2d = ds.origin["image_ids"], ds.origin["point2D_idx"]
    gone = {int(ds.point_ids[t]) for t in drop_tracks}
    single = 0
    for t, v in drop_observations:
        pid = int(ds.point_ids[t])
        if pid in gone or not r.exists_point3D(pid):
            continue
        if r.points3D[pid].track.length() <= 2:
            gone.add(pid)
            continue
        r.delete_observation(int(iids[v]), int(idx2d[v][ds.point_tracks[t, v]]))
        single += 1
    in_tracks = 0
    for pid in gone:
        if r.exists_point3D(pid):
            in_tracks += r.points3D[pid].track.length()
            r.delete_point3D(pid)
    _atomic_dir(out, lambda d: (r.write_binary if ext == "bin" else r.write_text)(str(d)))
    return {"single": single, "in_tracks": in_tracks, "tracks": len(gone)}


def write_colmap(ds: Dataset, folder, binary: bool = False) -> None:
    """A dataset's cameras, corners and point tracks as a COLMAP model (an image per view, one camera per distinct
    model and parameters, ``PINHOLE`` from ``K`` where none); 3-D points from ``points3d`` (zeros
    where there are none), POINT3D_ID the dataset's own for a COLMAP dataset, the row + 1 otherwise. Refuses a ``K`` with skew (no COLMAP model has one). Lines are not written."""
    import pycolmap
    r = pycolmap.Reconstruction()
    ids: dict[tuple, int] = {}
    for v, c in enumerate(ds.cameras):
        K = c.K
        if abs(K[0, 1]) > 1e-9 * abs(K[0, 0]):
            raise DatasetError(f"{c.name or f'view {v}'}: skew {K[0, 1]:.3g} px cannot be written as a COLMAP camera")
        if c.params:
            spec = (c.model, tuple(c.size), tuple(c.params))
        else:
            size = (int(np.ceil(2 * K[0, 2] + 1)), int(np.ceil(2 * K[1, 2] + 1)))
            spec = ("PINHOLE", size, (K[0, 0], K[1, 1], K[0, 2] + HALF, K[1, 2] + HALF))
        if spec not in ids:                  # views with the same camera share it, as COLMAP writes them
            ids[spec] = len(ids) + 1
            cam = pycolmap_camera(spec[0], *spec[1], spec[2])
            cam.camera_id = ids[spec]
            r.add_camera_with_trivial_rig(cam)
        im = pycolmap.Image(name=c.name or f"view{v:03d}", camera_id=ids[spec], image_id=v + 1)
        im.points2D = pycolmap.Point2DList([pycolmap.Point2D(np.asarray(u, float) + HALF) for u in ds.corners[v]])
        pose = pycolmap.Rigid3d(pycolmap.Rotation3d(np.asarray(c.R, float)), np.asarray(c.t, float))
        r.add_image_with_trivial_frame(im, pose)
    X = ds.points3d if ds.points3d is not None else np.zeros((len(ds.point_tracks), 3))
    for t, tr in enumerate(ds.point_tracks):
        track = pycolmap.Track()
        for v in np.flatnonzero(tr >= 0):
            track.add_element(int(v) + 1, int(tr[v]))
        point = pycolmap.Point3D()
        point.xyz, point.track = np.asarray(X[t], float), track
        r.add_point3D_with_id(int(ds.point_ids[t]) if ds.layout == "colmap" else t + 1, point)
    _atomic_dir(folder, lambda d: (r.write_binary if binary else r.write_text)(str(d)))
