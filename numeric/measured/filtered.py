"""A dataset without what its check rejects, written back in the input's own format (``mvrank check --write-filtered``).

Rejected, for each flagged track: the suspect observation where leaving it out makes the track consistent, the
whole track otherwise (also a flagged track with no suspect: a point in 2 views, a line in 3). A COLMAP model is
rewritten through pycolmap in its format (binary or text; :func:`numeric.measured.colmap_model.write_filtered`); a
VGG-layout folder is copied with its match files rewritten (a rejected observation becomes ``*``, a rejected track's
row is removed with its ``p3d`` / ``l3d`` row, a track left in fewer than 2 views too). The output is a new
directory, filled beside it and renamed into place (no half-written model).
"""
from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from numeric.measured.colmap_model import _atomic_dir, write_filtered as write_filtered_colmap
from numeric.measured.dataset import Dataset, DatasetError


def rejections(res: dict, kind: str) -> tuple[list[tuple[int, int]], list[int]]:
    """``(row, view)`` observations and ``row`` tracks of ``kind`` that the check ``res`` rejects."""
    obs, whole = [], []
    for t in res["tracks"]:
        if t["kind"] != kind or t["consistent"]:
            continue
        if t["suspect_view"] is not None and t["consistent_without_suspect"]:
            obs.append((t["row"], t["suspect_view"]))
        else:
            whole.append(t["row"])
    return obs, whole


def _vgg_match_file(folder: Path, suffix: str) -> Path | None:
    hits = sorted(folder.glob(f"*{suffix}"))
    return hits[0] if hits else None


def _write_vgg(ds: Dataset, res: dict, out: Path) -> None:
    src = Path(ds.source)

    def fill(d: Path):
        for f in src.iterdir():
            if f.is_file():
                shutil.copy2(f, d / f.name)
        for kind, suffix, third in (("point", "nview-corners", "p3d"), ("line", "nview-lines", "l3d")):
            match = _vgg_match_file(src, suffix)
            if match is None:
                continue
            tracks = (ds.point_tracks if kind == "point" else ds.line_tracks).copy()
            obs, whole = rejections(res, kind)
            for r, v in obs:
                tracks[r, v] = -1
            keep = np.ones(len(tracks), bool)
            keep[whole] = False
            keep &= (tracks >= 0).sum(axis=1) >= 2
            rows = [" ".join("*" if i < 0 else str(int(i)) for i in row) for row in tracks[keep]]
            (d / match.name).write_text("\n".join(rows) + ("\n" if rows else ""))
            p3 = match.with_name(match.name[: -len(suffix)] + third)
            ids = ds.point_ids if kind == "point" else ds.line_ids
            if p3.exists() and ids is not None:
                lines = [ln for ln in p3.read_text().splitlines() if ln.split()]
                (d / p3.name).write_text("".join(lines[int(i)] + "\n" for i in ids[keep]))
    _atomic_dir(out, fill)


def write_filtered(ds: Dataset, res: dict, out) -> dict:
    """Write ``ds`` without the check's rejections to the new directory ``out``; returns what was removed: every
    observation (``observations``), of them ``single`` alone and ``in_tracks`` inside the ``tracks`` dropped whole
    (a track left in fewer than 2 views included)."""
    out = Path(out)
    if ds.layout == "colmap":
        obs, whole = rejections(res, "point")
        c = write_filtered_colmap(ds, obs, whole, out)
    elif ds.layout == "vgg":
        c = {"single": 0, "in_tracks": 0, "tracks": 0}
        for kind in ("point", "line"):
            tracks = ds.point_tracks if kind == "point" else ds.line_tracks
            obs, whole = rejections(res, kind)
            left = tracks.copy()
            for r, v in obs:
                left[r, v] = -1
            gone = np.zeros(len(tracks), bool)
            gone[whole] = True
            gone |= (left >= 0).sum(axis=1) < 2
            c["single"] += sum(1 for r, _ in obs if not gone[r])
            c["in_tracks"] += int((tracks[gone] >= 0).sum())
            c["tracks"] += int(gone.sum())
        _write_vgg(ds, res, out)
    else:
        raise DatasetError(f"{ds.source}: a {ds.layout} dataset cannot be written back")
    return {"observations": c["single"] + c["in_tracks"], **c}
