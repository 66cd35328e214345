"""Readers (and a writer) of measured multi-view datasets into :class:`numeric.measured.dataset.Dataset`.

* **VGG layout** (the Visual Geometry Group's multiview data, e.g. ``data/vgg/model-house``): per view ``###.P``
  (3x4 camera in pixels), ``###.corners`` (``x y`` per line), ``###.lines`` (``x0 y0 x1 y1`` and optional further
  columns, which are not coordinates), and for the sequence ``nview-corners`` / ``nview-lines`` (one row per 3-D
  feature, one 0-based index or ``*`` per view), ``p3d`` / ``l3d`` (optional); each name after the views' common
  prefix (``house.``, ``bt.`` or none). Image frame: the top-left pixel is ``(0, 0)``.
* **COLMAP model**, binary or text, every camera model: read by pycolmap in :mod:`numeric.measured.colmap_model`.
  COLMAP's pixel centres are at half-integers (the top-left pixel's centre is ``(0.5, 0.5)``): its coordinates are
  shifted by ``-0.5`` into the frame above, and :func:`~numeric.measured.colmap_model.write_colmap` shifts them back.

Each camera is oriented so that the scene is in front of it: the sign of a homogeneous ``P`` is chosen by the
depths of the dataset's 3-D points (``p3d``, or the tracks triangulated linearly where there is none), and a
dataset whose cameras need a reflected world frame (a left block of negative determinant once the scene is in
front, as in the VGG house and corridor models) is reflected once for all views and 3-D points, which the
dataset's notes say. Every malformed input raises :class:`~numeric.measured.dataset.DatasetError` with one line naming the file and the line.
"""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from numeric.measured.colmap_model import looks_like_colmap, read_colmap, write_colmap  # noqa: F401 (re-exported)
from numeric.measured.dataset import Dataset, DatasetError, ViewCamera, decompose_projection

MAX_FILE_BYTES = 50_000_000
MAX_VIEWS = 1000
_DIGITS = re.compile(r"\d+$")


def _read_text(path: Path) -> list[str]:
    try:
        if path.stat().st_size > MAX_FILE_BYTES:
            raise DatasetError(f"{path}: larger than {MAX_FILE_BYTES} bytes")
        return path.read_text(encoding="utf-8").splitlines()
    except FileNotFoundError:
        raise DatasetError(f"{path}: no such file") from None
    except UnicodeDecodeError:
        raise DatasetError(f"{path}: not a text file (not UTF-8)") from None
    except OSError as e:
        raise DatasetError(f"{path}: cannot read ({e.strerror or e.__class__.__name__})") from None


def _float(tok: str, where: str) -> float:
    try:
        v = float(tok)
    except ValueError:
        raise DatasetError(f"{where}: {tok[:30]!r} is not a number") from None
    if not math.isfinite(v):
        raise DatasetError(f"{where}: {tok} is not a finite number")
    return v


def _numbers(path: Path, min_cols: int, keep: int, what: str) -> np.ndarray:
    """Rows of at least ``min_cols`` numbers (the first ``keep`` kept); blank lines are skipped."""
    rows = []
    for k, line in enumerate(_read_text(path), start=1):
        toks = line.split()
        if not toks:
            continue
        if len(toks) < min_cols:
            raise DatasetError(f"{path}:{k}: expected {what} ({min_cols} numbers), got {len(toks)} field(s)")
        rows.append([_float(t, f"{path}:{k}") for t in toks[:keep]])
    return np.array(rows, dtype=float).reshape(-1, keep)


def _matches(path: Path, m: int, sizes: list[int], what: str) -> np.ndarray:
    rows = []
    for k, line in enumerate(_read_text(path), start=1):
        toks = line.split()
        if not toks:
            continue
        if len(toks) != m:
            raise DatasetError(f"{path}:{k}: {len(toks)} entries, but the dataset has {m} views (one index or * each)")
        row = []
        for v, tok in enumerate(toks):
            if tok == "*":
                row.append(-1)
                continue
            if not tok.isdigit():
                raise DatasetError(f"{path}:{k}: {tok[:30]!r} in view {v} is neither a 0-based index nor *")
            idx = int(tok)
            if idx >= sizes[v]:
                raise DatasetError(f"{path}:{k}: index {idx} in view {v} is past the end of its {what} file "
                                   f"({sizes[v]} {what})")
            row.append(idx)
        rows.append(row)
    return np.array(rows, dtype=int).reshape(-1, m)


def _triangulate_linear(Ps: list[np.ndarray], obs: list[tuple[int, np.ndarray]]) -> np.ndarray:
    A = []
    for v, u in obs:
        P = Ps[v] / np.linalg.norm(Ps[v])
        A += [u[0] * P[2] - P[0], u[1] * P[2] - P[1]]
    X = np.linalg.svd(np.array(A))[2][-1]
    return X[:3] / X[3] if abs(X[3]) > 1e-12 * np.linalg.norm(X) else None


def orient_cameras(Ps: list[np.ndarray], X: np.ndarray, names: list[str]) -> tuple[list[ViewCamera], bool]:
    """Decompose every ``P`` with the sign that puts most of the points ``X`` (``(n, 3)``) in front of it; a common
    reflection of the world frame where the cameras need one (see the module docstring)."""
    cams, refl = [], []
    Xh = np.column_stack([X, np.ones(len(X))]) if len(X) else np.zeros((0, 4))
    for P, name in zip(Ps, names):
        w = Xh @ P[2]
        flip = bool(len(w)) and np.count_nonzero(w < 0) > np.count_nonzero(w > 0)
        cam, r = decompose_projection(P, name, flip)
        cams.append(ViewCamera(cam.K, cam.R, cam.t, name))
        refl.append(r)
    if any(refl) and not all(refl):
        bad = [n for n, r in zip(names, refl) if r != refl[0]]
        raise DatasetError(f"{bad[0]}: with the scene in front, this camera has the opposite handedness of "
                           f"{names[0]} (no common Euclidean world frame)")
    return cams, bool(refl and refl[0])


def read_vgg(folder: Path) -> Dataset:
    folder = Path(folder)
    Pfiles = sorted(folder.glob("*.P"))
    if not Pfiles:
        raise DatasetError(f"{folder}: no camera files *.P (not a VGG-layout dataset)")
    if len(Pfiles) > MAX_VIEWS:
        raise DatasetError(f"{folder}: {len(Pfiles)} views (at most {MAX_VIEWS})")
    stems = [p.name[:-2] for p in Pfiles]
    prefixes = {_DIGITS.sub("", s) for s in stems}
    if len(prefixes) != 1 or any(not _DIGITS.search(s) for s in stems):
        raise DatasetError(f"{folder}: camera files must be named PREFIX###.P with one common prefix (got "
                           f"{', '.join(p.name for p in Pfiles[:3])})")
    prefix = prefixes.pop()
    Ps = []
    for p in Pfiles:
        A = _numbers(p, 4, 4, "a row of P")
        if A.shape != (3, 4):
            raise DatasetError(f"{p}:1: a camera matrix has 3 rows of 4 numbers (got {A.shape[0]} row(s))")
        Ps.append(A)
    corners, segments = [], []
    for s in stems:
        c = folder / f"{s}.corners"
        corners.append(_numbers(c, 2, 2, "a corner x y") if c.exists() else np.zeros((0, 2)))
        li = folder / f"{s}.lines"
        segments.append(_numbers(li, 4, 4, "a segment x0 y0 x1 y1") if li.exists() else np.zeros((0, 4)))
    for s, seg in zip(stems, segments):
        bad = np.flatnonzero(np.hypot(seg[:, 2] - seg[:, 0], seg[:, 3] - seg[:, 1]) == 0)
        if len(bad):
            raise DatasetError(f"{folder / (s + '.lines')}:{bad[0] + 1}: a segment of length 0 has no line")
    m = len(Ps)
    nc, nl = folder / f"{prefix}nview-corners", folder / f"{prefix}nview-lines"
    if not nc.exists() and not nl.exists():
        raise DatasetError(f"{folder}: no match file {nc.name} or {nl.name}")
    pt = _matches(nc, m, [len(c) for c in corners], "corners") if nc.exists() else np.zeros((0, m), int)
    lt = _matches(nl, m, [len(s) for s in segments], "segments") if nl.exists() else np.zeros((0, m), int)
    p3, l3 = folder / f"{prefix}p3d", folder / f"{prefix}l3d"
    X = _numbers(p3, 3, 3, "a 3-D point X Y Z") if p3.exists() else None
    L = _numbers(l3, 6, 6, "a 3-D segment X0 Y0 Z0 X1 Y1 Z1") if l3.exists() else None
    if X is not None and len(X) != len(pt):
        raise DatasetError(f"{p3}: {len(X)} points, but {nc.name} has {len(pt)} tracks (one 3-D point per row)")
    if L is not None and len(L) != len(lt):
        raise DatasetError(f"{l3}: {len(L)} segments, but {nl.name} has {len(lt)} tracks (one 3-D line per row)")
    notes = []
    for what, T, name in (("point", pt, nc.name), ("line", lt, nl.name)):
        short = int(((T >= 0).sum(axis=1) < 2).sum())
        if short:
            notes.append(f"{short} {what} track(s) of {name} seen in fewer than 2 views skipped")
    keep_p, keep_l = (pt >= 0).sum(axis=1) >= 2, (lt >= 0).sum(axis=1) >= 2
    pt, lt = pt[keep_p], lt[keep_l]
    X = X[keep_p] if X is not None else None
    L = L[keep_l] if L is not None else None
    Xorient = X
    if Xorient is None:
        tri = [_triangulate_linear(Ps, [(v, corners[v][i]) for v, i in enumerate(row) if i >= 0]) for row in pt]
        Xorient = np.array([x for x in tri if x is not None]).reshape(-1, 3)
    cams, reflected = orient_cameras(Ps, Xorient, [p.name for p in Pfiles])
    if reflected:
        S = np.array([1.0, 1.0, -1.0])
        X = X * S if X is not None else None
        L = L * np.tile(S, 2) if L is not None else None
        notes.append("world frame reflected (z -> -z): with the scene in front, the cameras' left blocks have "
                     "negative determinant")
    return Dataset(folder.name, str(folder), "vgg", cams, corners, segments, pt, lt, X, L, notes,
                   point_ids=np.flatnonzero(keep_p), line_ids=np.flatnonzero(keep_l))


def read_dataset(path, max_model_bytes: int | None = None) -> Dataset:
    """A directory in the VGG layout (``*.P``) or a COLMAP model (binary or text, :mod:`numeric.measured.colmap_model`)."""
    p = Path(path)
    return read_colmap(p, max_model_bytes) if dataset_layout(p) == "colmap" else read_vgg(p)


def _model_order(q: Path):
    return (0, int(q.name), "") if q.name.isdigit() else (1, 0, q.name)


def project_models(path) -> list[Path]:
    """The COLMAP models of a project folder, in COLMAP's order (``sparse/0``, ``sparse/1``, ...): the model
    folders directly below ``path``, else below ``path/sparse``; empty when ``path`` is itself a dataset or holds
    none."""
    p = Path(path)
    if not p.is_dir() or looks_like_colmap(p) or any(p.glob("*.P")):
        return []
    for base in (p, p / "sparse"):
        if base.is_dir():
            found = sorted((q for q in base.iterdir() if q.is_dir() and looks_like_colmap(q)), key=_model_order)
            if found:
                return found
    return []


def dataset_layout(path) -> str:
    """``"colmap"`` or ``"vgg"`` by the directory's files (nothing read), or a DatasetError saying what it is not."""
    p = Path(path)
    if not p.exists():
        raise DatasetError(f"{p}: no such file or directory")
    if not p.is_dir():
        raise DatasetError(f"{p}: not a directory (a dataset is a VGG-layout folder or a COLMAP model folder)")
    if looks_like_colmap(p):
        return "colmap"
    if any(p.glob("*.P")):
        return "vgg"
    models = sorted(q.name for q in p.iterdir() if q.is_dir() and looks_like_colmap(q))
    if models:
        raise DatasetError(f"{p}: a folder of COLMAP models ({', '.join(models[:5])}); give one of them, e.g. "
                           f"{p / models[0]}")
    raise DatasetError(f"{p}: neither a VGG-layout dataset (*.P files) nor a COLMAP model (cameras.bin or cameras.txt)")
