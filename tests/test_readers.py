"""Dataset readers: the VGG layout, every malformed file one line naming file and line (COLMAP models:
tests/test_colmap_models.py)."""
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mvrank.cli import main
from numeric.measured.dataset import DatasetError, decompose_projection
from numeric.measured.readers import read_dataset

ROOT = Path(__file__).resolve().parents[1]
VGG = ROOT / "data" / "vgg"


def test_the_three_sequences_read_with_their_counts():
    """Counts from data/vgg/README.md (its table of views, point tracks and line tracks)."""
    want = {"model-house": (10, 672, 30), "corridor": (11, 737, 69), "merton-college-1": (3, 717, 295)}
    for name, (m, pts, lns) in want.items():
        ds = read_dataset(VGG / name)
        assert (ds.m, len(ds.point_tracks), len(ds.line_tracks)) == (m, pts, lns)
        assert all(abs(np.linalg.det(c.R) - 1) < 1e-12 and np.allclose(c.R @ c.R.T, np.eye(3), atol=1e-12)
                   for c in ds.cameras)
        assert all(c.K[2, 2] == 1 and (np.diag(c.K) > 0).all() and c.K[1, 0] == c.K[2, 0] == c.K[2, 1] == 0
                   for c in ds.cameras)


@pytest.mark.parametrize("name,median", [("model-house", 0.26), ("merton-college-1", 0.13)])
def test_decomposed_cameras_reproject_the_sequences_points_as_the_readme_says(name, median):
    """data/vgg/README.md: reprojecting p3d gives a median error of 0.26 px (house) and 0.13 px (Merton); every
    3-D point is in front of every camera that sees it after orientation (the house needs a reflected world)."""
    ds = read_dataset(VGG / name)
    err, depth = [], []
    for r, row in enumerate(ds.point_tracks):
        for v in np.flatnonzero(row >= 0):
            c = ds.cameras[v]
            y = c.R @ ds.points3d[r] + c.t
            depth.append(y[2])
            p = c.K @ y
            err.append(np.linalg.norm(p[:2] / p[2] - ds.corners[v][row[v]]))
    assert abs(np.median(err) - median) < 0.006 and min(depth) > 0
    assert ("world frame reflected" in " ".join(ds.notes)) == (name == "model-house")


def test_decompose_projection_recovers_a_camera_and_refuses_a_singular_one():
    rng = np.random.default_rng(3)
    from scipy.spatial.transform import Rotation
    R = Rotation.from_rotvec(rng.normal(size=3)).as_matrix()
    K = np.array([[700.0, 2.0, 300.0], [0, 690.0, 250.0], [0, 0, 1]])
    t = rng.normal(size=3)
    cam, refl = decompose_projection(-3.5 * K @ np.column_stack([R, t]), "P", flip=True)
    assert not refl and np.allclose(cam.K, K) and np.allclose(cam.R, R) and np.allclose(cam.t, t)
    with pytest.raises(DatasetError, match="singular"):
        decompose_projection(np.column_stack([np.ones((3, 3)), np.ones(3)]), "x.P")


def _copy(tmp_path, name="merton-college-1"):
    d = tmp_path / name
    shutil.copytree(VGG / name, d)
    for f in d.iterdir():
        f.chmod(0o644)
    return d


def _replace_line(f: Path, k: int, text: str):
    lines = f.read_text().splitlines()
    lines[k - 1] = text
    f.write_text("\n".join(lines) + "\n")


VGG_BAD = {
    "singular P": (lambda d: (d / "002.P").write_text("1 0 0 0\n1 0 0 0\n0 0 1 0\n"), "002.P: the camera matrix is singular"),
    "P with two rows": (lambda d: (d / "002.P").write_text("1 0 0 0\n0 1 0 0\n"), "002.P:1: a camera matrix has 3 rows"),
    "index past the end": (lambda d: _replace_line(d / "nview-corners", 3, "99999 0 *"),
                           "nview-corners:3: index 99999 in view 0 is past the end of its corners file"),
    "wrong width": (lambda d: _replace_line(d / "nview-lines", 2, "1 2"), "nview-lines:2: 2 entries, but the dataset has 3"),
    "not an index": (lambda d: _replace_line(d / "nview-corners", 1, "a 1 2"), "nview-corners:1: 'a' in view 0"),
    "non-finite corner": (lambda d: _replace_line(d / "001.corners", 4, "nan 3"), "001.corners:4: nan is not a finite"),
    "text in a segment": (lambda d: _replace_line(d / "003.lines", 2, "1 2 x 4"), "003.lines:2: 'x' is not a number"),
    "short segment row": (lambda d: _replace_line(d / "003.lines", 7, "1 2 3"), "003.lines:7: expected a segment"),
    "zero-length segment": (lambda d: _replace_line(d / "001.lines", 1, "5 5 5 5"), "001.lines:1: a segment of length 0"),
    "p3d count": (lambda d: (d / "p3d").write_text("1 2 3\n"), "p3d: 1 points, but nview-corners has 717 tracks"),
    "no matches": (lambda d: [(d / n).unlink() for n in ("nview-corners", "nview-lines")], "no match file"),
    "mixed prefixes": (lambda d: shutil.copy(d / "001.P", d / "x001.P"), "one common prefix"),
}


@pytest.mark.parametrize("case", sorted(VGG_BAD))
def test_malformed_vgg_one_line_status_2(case, tmp_path, capsys):
    make, needle = VGG_BAD[case]
    d = _copy(tmp_path)
    make(d)
    assert main(["check", str(d)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("mvrank: error:") and needle in err[0], err


def test_not_a_dataset_and_no_traceback(tmp_path):
    (tmp_path / "empty").mkdir()
    p = subprocess.run([sys.executable, "-m", "mvrank", "check", str(tmp_path / "empty")], capture_output=True,
                       text=True)
    assert p.returncode == 2 and "Traceback" not in p.stderr and "neither a VGG-layout dataset" in p.stderr
