"""COLMAP models as COLMAP writes them (binary and text, distorted and per-image cameras), read through pycolmap.

Every model here is written by pycolmap from a scene whose answer is known (:mod:`numeric.measured.synthetic_colmap`):
noise-free tracks are consistent, a planted mismatch is flagged with its image, the flags of a distorted model are
those of the same scene through pinhole cameras, the statistic agrees with maximum-likelihood triangulation in the
distorted image (:mod:`numeric.measured.image_gold`), and a filtered model round-trips through pycolmap.
"""
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from mvrank.cli import main
from numeric.measured import synthetic_colmap as sc
from numeric.measured.colmap_model import write_colmap
from numeric.measured.readers import read_dataset
from numeric.measured.track_check import check_dataset

ROOT = Path(__file__).resolve().parents[1]
VGG = ROOT / "data" / "vgg"
FAMILIES = ["SIMPLE_RADIAL", "OPENCV", "OPENCV_FISHEYE", "FULL_OPENCV"]


def _model(tmp_path, model, binary, **kw):
    ds, planted = sc.scene(model, **kw)
    d = tmp_path / f"{model}-{'bin' if binary else 'txt'}"
    write_colmap(ds, d, binary=binary)
    return d, planted


def _flags(res):
    return {t["row"]: t for t in res["tracks"] if t["kind"] == "point" and not t["consistent"]}


@pytest.mark.parametrize("binary", [True, False], ids=["bin", "txt"])
@pytest.mark.parametrize("model", FAMILIES)
def test_noise_free_tracks_are_consistent_and_a_planted_mismatch_is_flagged_with_its_image(tmp_path, model, binary):
    d, planted = _model(tmp_path, model, binary, m=6, n=150, sigma_px=0.0, mismatches=8, seed=4)
    ds = read_dataset(d)
    assert ds.layout == "colmap" and ds.rays is not None and any(model in n for n in ds.notes)
    res = check_dataset(ds, sigma_px=0.5)
    flagged = _flags(res)
    assert set(flagged) == set(planted), (sorted(flagged), sorted(planted))
    for row, view in planted.items():
        t = flagged[row]
        assert t["suspect_view"] == view and t["suspect_image"] == f"img{view:04d}.jpg"
        assert t["consistent_without_suspect"] and t["id"] == int(ds.point_ids[row])
    clean = [t["score"] for t in res["tracks"] if t["row"] not in planted]
    assert max(clean) < 1e-5, max(clean)         # px: noise-free through the distortion (ray round trip 1e-6 px)


@pytest.mark.parametrize("model", FAMILIES)
def test_distorted_and_pinhole_versions_of_one_scene_flag_the_same_tracks(tmp_path, model):
    """The same points, motions, 0.3 px of noise and mismatches through a distorted camera and a pinhole one: the
    noise is in the image either way, so the flags coincide (up to the tracks the distortion moves out of view)."""
    kw = dict(m=6, n=200, sigma_px=0.3, mismatches=10, seed=5)
    dd, pd = _model(tmp_path, model, True, **kw)
    dp, pp = _model(tmp_path, "SIMPLE_PINHOLE", True, **kw)
    a, b = read_dataset(dd), read_dataset(dp)
    fa = {tuple(np.round(a.points3d[r], 9)) for r in _flags(check_dataset(a, sigma_px=0.3))}
    fb = {tuple(np.round(b.points3d[r], 9)) for r in _flags(check_dataset(b, sigma_px=0.3))}
    both = {tuple(np.round(x, 9)) for x in a.points3d} & {tuple(np.round(x, 9)) for x in b.points3d}
    assert len(both) > 150 and fa & both == fb & both and len(fa & both) >= 8


def test_flags_agree_with_maximum_likelihood_in_the_distorted_image_with_per_image_cameras(tmp_path):
    """Strong distortion (FULL_OPENCV), every image its own camera, 1 px of noise in the image: Cohen's kappa of
    the check's flags against the image-frame gold standard at the same false-alarm rate is at least 0.9 (the
    issue's goal; the committed table docs/realdata/colmap-agreement.md measures larger models)."""
    from numeric.measured.agreement import agreement
    d, _ = _model(tmp_path, "FULL_OPENCV", True, m=20, n=500, sigma_px=1.0, mismatches=25, seed=6, per_image=True)
    row = agreement(read_dataset(d))
    assert row["kappa"] >= 0.9 and row["auc"] >= 0.97, row
    assert abs(row["sigma_px"] - 1.0) < 0.1 and abs(row["gold_sigma_px"] - 1.0) < 0.1, row


@pytest.mark.parametrize("binary", [True, False], ids=["bin", "txt"])
def test_write_filtered_round_trips_through_pycolmap(tmp_path, binary, capsys):
    import pycolmap
    d, planted = _model(tmp_path, "OPENCV", binary, m=6, n=150, sigma_px=0.0, mismatches=8, seed=7)
    out = tmp_path / "filtered"
    assert main(["check", str(d), "--sigma-px", "0.5", "--write-filtered", str(out)]) == 0
    assert "wrote " in capsys.readouterr().out
    ext = "bin" if binary else "txt"
    assert all((out / f"{p}.{ext}").is_file() for p in ("cameras", "images", "points3D"))
    before, after = pycolmap.Reconstruction(str(d)), pycolmap.Reconstruction(str(out))
    assert after.num_images() == before.num_images()
    assert after.compute_num_observations() == before.compute_num_observations() - len(planted)
    res = check_dataset(read_dataset(out), sigma_px=0.5)
    assert not _flags(res) and res["summary"]["points"]["tested"] == len(read_dataset(d).point_tracks)
    assert main(["check", str(d), "--write-filtered", str(out)]) == 2          # never over an existing model
    assert "not an empty directory" in capsys.readouterr().err


def test_check_json_carries_point3d_ids_and_image_names(tmp_path, capsys):
    d, planted = _model(tmp_path, "SIMPLE_RADIAL", True, m=5, n=80, sigma_px=0.5, mismatches=4, seed=8)
    assert main(["check", str(d), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    ds = read_dataset(d)
    ids = {t["id"] for t in doc["tracks"]}
    assert ids == {int(i) for i in ds.point_ids}
    for t in doc["tracks"]:
        assert t["images"] == [f"img{v:04d}.jpg" for v in t["views"]]
    assert [i["image"] for i in doc["images"]] == [f"img{v:04d}.jpg" for v in range(5)]
    assert all(i["sigma_px"] is not None for i in doc["images"])


def test_vgg_sequence_through_colmap_text_and_binary_reads_back_the_same(tmp_path):
    ds = read_dataset(VGG / "merton-college-1")
    for binary in (False, True):
        out = tmp_path / ("b" if binary else "t")
        write_colmap(ds, out, binary=binary)
        back = read_dataset(out)
        assert back.layout == "colmap" and back.m == ds.m and ((back.point_tracks >= 0) == (ds.point_tracks >= 0)).all()
        assert back.rays is None                        # PINHOLE cameras: the pinhole path, K exactly
        for v in range(ds.m):
            a = back.calibrated_corners(v)[back.point_tracks[:, v][back.point_tracks[:, v] >= 0]]
            b = ds.calibrated_corners(v)[ds.point_tracks[:, v][ds.point_tracks[:, v] >= 0]]
            assert np.abs(a - b).max() < 1e-12
            assert np.abs(back.cameras[v].R - ds.cameras[v].R).max() < 1e-12
            assert np.abs(back.cameras[v].t - ds.cameras[v].t).max() < 1e-12
        assert np.array_equal(back.points3d, ds.points3d)
        assert list(back.point_ids) == list(range(1, len(ds.point_tracks) + 1))


def test_writer_refuses_skew(tmp_path):
    from numeric.measured.dataset import DatasetError
    with pytest.raises(DatasetError, match="skew"):
        write_colmap(read_dataset(VGG / "model-house"), tmp_path / "never")
    assert not (tmp_path / "never").exists()


def _text_model(tmp_path):
    d = tmp_path / "txt"
    write_colmap(read_dataset(VGG / "merton-college-1"), d)
    return d


def _edit(f: Path, match, new):
    lines = f.read_text().splitlines()
    k = next(i for i, ln in enumerate(lines) if match(ln))
    lines[k] = new(lines[k])
    f.write_text("\n".join(lines) + "\n")


def _is_point(ln):
    return ln.strip() and not ln.startswith("#")


def test_a_point_seen_once_is_skipped_and_counted_not_fatal(tmp_path):
    ds = read_dataset(VGG / "merton-college-1")
    ds.point_tracks[0, np.flatnonzero(ds.point_tracks[0] >= 0)[1:]] = -1        # point 1 seen in one image only
    write_colmap(ds, tmp_path / "m", binary=True)
    back = read_dataset(tmp_path / "m")
    assert len(back.point_tracks) == 716 and "1 point(s) seen in fewer than 2 images skipped" in back.notes
    assert 1 not in set(back.point_ids.tolist())


def test_a_point_observed_twice_in_one_image_keeps_the_observation_nearest_its_reprojection(tmp_path):
    """COLMAP lets a track hold two features of one image (seen in a real model: 72 of 2707 points)."""
    d = _text_model(tmp_path)
    ds = read_dataset(d)
    # image 1's 2-D points: append a far keypoint and give it to point 1's track as a second observation in image 1
    lines = (d / "images.txt").read_text().splitlines()
    body = [k for k, ln in enumerate(lines) if _is_point(ln)]
    pts = lines[body[1]].split()
    n2d = len(pts) // 3
    lines[body[1]] = lines[body[1]] + " 5.5 5.5 1"
    (d / "images.txt").write_text("\n".join(lines) + "\n")
    _edit(d / "points3D.txt", _is_point, lambda ln: ln + f" 1 {n2d}")
    back = read_dataset(d)
    assert any("1 observation(s) of a point in an image that already had one" in n for n in back.notes), back.notes
    a = back.calibrated_corners(0)[back.point_tracks[0, 0]]
    b = ds.calibrated_corners(0)[ds.point_tracks[0, 0]]
    assert np.abs(a - b).max() < 1e-12
    (dup,) = back.origin["duplicates"]                   # the choice, in the result: which was kept and why
    assert (dup["point3D_id"], dup["image_id"], dup["dropped_point2D_idx"]) == (1, 1, n2d)
    assert dup["kept_px"] < dup["dropped_px"]
    from numeric.measured.check_result import check
    res = check(d)
    assert res.to_json()["duplicates"] == [dup] and res.duplicates == (dup,)


def _truncate(f: Path, n: int):
    f.write_bytes(f.read_bytes()[:n])


def _bin_model(tmp_path):
    d = tmp_path / "bin"
    write_colmap(read_dataset(VGG / "merton-college-1"), d, binary=True)
    return d


def _nan_point_model(tmp_path):
    ds = read_dataset(VGG / "merton-college-1")
    ds.points3d = ds.points3d.copy()
    ds.points3d[2, 1] = np.nan
    write_colmap(ds, tmp_path / "nan", binary=True)     # pycolmap writes a NaN into points3D.bin as it is
    return tmp_path / "nan"


def _nan_pixel_model(tmp_path):
    ds = read_dataset(VGG / "merton-college-1")
    ds.corners[1] = ds.corners[1].copy()
    row = int(np.flatnonzero(ds.point_tracks[:, 1] >= 0)[5])
    ds.corners[1][ds.point_tracks[row, 1]] = [np.inf, 3.0]
    write_colmap(ds, tmp_path / "inf", binary=True)
    return tmp_path / "inf"


BAD = {
    "truncated images.bin": (_bin_model, lambda d: _truncate(d / "images.bin", 100), "images.bin"),
    "count past the size": (_bin_model, lambda d: (d / "points3D.bin").write_bytes(
        (10 ** 9).to_bytes(8, "little") + (d / "points3D.bin").read_bytes()[8:200]), "cannot fit"),
    "empty cameras.bin": (_bin_model, lambda d: (d / "cameras.bin").write_bytes(b""), "truncated"),
    "unknown camera model": (_text_model, lambda d: _edit(d / "cameras.txt", _is_point,
                                                          lambda ln: ln.replace("PINHOLE", "PINHOLEX")),
                             "cannot read the COLMAP text model"),
    "garbage in points3D.txt": (_text_model, lambda d: (d / "points3D.txt").write_text(
        (d / "points3D.txt").read_text() + "garbage line\n"), "cannot read the COLMAP text model"),
    "missing images": (_text_model, lambda d: (d / "images.txt").unlink(), "needs cameras, images and points3D"),
    "parameter count": (_text_model, lambda d: _edit(d / "cameras.txt", _is_point, lambda ln: ln + " 7"),
                        "cannot read the COLMAP text model"),
    "unknown camera id": (_text_model, lambda d: _edit(d / "images.txt", _is_point,
                                                       lambda ln: " ".join(ln.split()[:8] + ["9", "x"])), "cannot read"),
    "non-finite translation": (_text_model, lambda d: _edit(d / "images.txt", _is_point, lambda ln: " ".join(
        ln.split()[:5] + ["inf"] + ln.split()[6:])), "cannot read the COLMAP text model"),
    "non-finite point": (_text_model, lambda d: _edit(d / "points3D.txt", _is_point, lambda ln: " ".join(
        ln.split()[:1] + ["nan"] + ln.split()[2:])), "cannot read the COLMAP text model"),
    "non-finite point in a binary model": (_nan_point_model, lambda d: None, "point 3 is not finite"),
    "non-finite pixel in a binary model": (_nan_pixel_model, lambda d: None, "a 2-D point that is not finite"),
    "2-D index past the end": (_text_model, lambda d: _edit(d / "points3D.txt", _is_point, lambda ln: " ".join(
        ln.split()[:9] + ["99999"] + ln.split()[10:])), "cannot read the COLMAP text model"),
    "binary and text mixed": (_bin_model, lambda d: (d / "points3D.bin").rename(d / "points3D.txt"),
                              "all .bin or all .txt"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_a_malformed_model_is_one_line_exit_2(case, tmp_path, capsys):
    make, spoil, needle = BAD[case]
    d = make(tmp_path)
    spoil(d)
    assert main(["check", str(d)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("mvrank: error:") and needle in err[0], err


def test_the_model_size_limit_is_stated_and_configurable(tmp_path, capsys):
    d = _bin_model(tmp_path)
    assert main(["check", str(d), "--max-model-bytes", "1000"]) == 2
    err = capsys.readouterr().err
    assert "more than the limit of 1000" in err and "--max-model-bytes" in err
    assert main(["check", str(d), "--max-model-bytes", "100000000"]) == 0


def test_benchmark_runs_on_a_colmap_model(tmp_path, capsys):
    d, _ = _model(tmp_path, "OPENCV", True, m=5, n=120, sigma_px=0.5, mismatches=0, seed=9)
    out = tmp_path / "bench"
    assert main(["benchmark", str(d), "--replicates", "1", "--out", str(out)]) == 0
    doc = json.loads((out / "benchmark.json").read_text())
    assert [r["dataset"] for r in doc["mismatch"]][:1] == [d.name]


def test_a_vgg_track_in_one_view_is_skipped_and_counted(tmp_path):
    d = tmp_path / "merton"
    shutil.copytree(VGG / "merton-college-1", d)
    f = d / "nview-corners"
    lines = f.read_text().splitlines()
    lines[4] = "* 3 *"
    f.write_text("\n".join(lines) + "\n")
    ds = read_dataset(d)
    assert len(ds.point_tracks) == 716 and any("1 point track(s)" in n for n in ds.notes)
    assert 4 not in set(ds.point_ids.tolist()) and ds.point_ids[4] == 5


@pytest.mark.parametrize("model", sorted(sc.MODELS))
def test_the_synthetic_cameras_are_invertible_over_the_whole_image(model):
    """The premise of the tests above: at the nominal parameters every pixel of the image has a ray (a planted
    mismatch anywhere in the image is tested, not dropped), and a ray projects back to its pixel."""
    from numeric.measured.camera_models import project, pycolmap_camera, rays
    cam = pycolmap_camera(model, *sc.SIZE, sc._camera_params(model, 500.0))
    g = np.stack(np.meshgrid(np.linspace(0, sc.SIZE[0] - 1, 50), np.linspace(0, sc.SIZE[1] - 1, 40)), -1).reshape(-1, 2)
    x, J, ok = rays(cam, g)
    assert ok.all() and np.abs(project(cam, x) - g).max() < 1e-6
    h = 1e-2            # J is d x / d u: against a central difference of the inverse map (COLMAP's iteration)
    for j in range(2):
        e = np.eye(2)[j] * h
        d = (rays(cam, g + e)[0] - rays(cam, g - e)[0]) / (2 * h)
        rel = np.linalg.norm(d - J[:, :, j], axis=1) / np.linalg.norm(J[:, :, j], axis=1)
        assert rel.max() < 1e-5, rel.max()          # measured <= 7.4e-7 (FULL_OPENCV, h = 0.01 px)


# ---------------------------------------------------------------- the committed agreement table
AGREEMENT = ROOT / "docs" / "realdata" / "colmap-agreement.json"
QUICK_ROWS = {"simple-radial-shared", "opencv-shared", "fisheye-shared", "model-house-opencv",
              "merton-college-1-simple-radial"}


def _tool():
    from .tools import tool
    return tool("colmap_agreement")


def test_the_committed_agreement_table_is_what_the_code_computes():
    """The quick rows recomputed. Tolerance: a track near its threshold may flip on another machine (the statistic
    is float64 through COLMAP's iterative undistortion), so flag counts within 2 tracks and kappa within 0.02 (two
    flipped tracks among ~40 flagged of 600 move kappa by < 0.02); sigma to 1e-6 relative (a median of closed forms)."""
    tool = _tool()
    committed = {r["label"]: r for r in json.loads(AGREEMENT.read_text())["rows"]}
    got = tool.compute(QUICK_ROWS)
    assert {r["label"] for r in got["rows"]} == QUICK_ROWS
    for r in got["rows"]:
        c = committed[r["label"]]
        assert (r["views"], r["tracks"], r["cameras"]) == (c["views"], c["tracks"], c["cameras"])
        assert abs(r["flagged"] - c["flagged"]) * r["tracks"] <= 2 and abs(r["gold_flagged"] - c["gold_flagged"]) * r["tracks"] <= 2
        assert abs(r["kappa"] - c["kappa"]) <= 0.02 and abs(r["auc"] - c["auc"]) <= 0.02
        assert r["sigma_px"] == pytest.approx(c["sigma_px"], rel=1e-6)


def test_the_agreement_markdown_is_rendered_from_its_json_and_meets_the_goal_it_states():
    tool = _tool()
    doc = json.loads(AGREEMENT.read_text())
    assert (ROOT / "docs" / "realdata" / "colmap-agreement.md").read_text() == tool.to_markdown(doc)
    met = all(r["kappa"] >= doc["goal"]["kappa"] and r["auc"] >= doc["goal"]["auc"] for r in doc["rows"])
    assert doc["goal"]["met"] == met
    assert {r["label"] for r in doc["rows"]} == {label for label, _, _ in tool.SYNTHETIC} | \
        {f"{n}-{m.lower().replace('_', '-')}" for n, m in tool.SEQUENCES}


def test_the_colmap_page_shows_what_the_commands_print_on_the_committed_model():
    """docs/colmap.md's examples are the outputs of its commands on data/colmap/model-house-opencv (regenerated by
    tools/colmap_page.py; timing lines as N, the JSON excerpt to 6 digits)."""
    from .tools import tool as load
    tool = load("colmap_page")
    assert (ROOT / "docs" / "colmap.md").read_text() == tool.to_markdown(tool.outputs())


def test_the_readme_quotes_the_agreement_table():
    """The site's COLMAP paragraph (docs/guide/check.md), as a reader sees it: its kappa and undistorted-kappa ranges
    and model count are the table's (computed here again, apart from the page's value blocks)."""
    import re

    from .tools import as_read
    doc = json.loads(AGREEMENT.read_text())
    text = " ".join(as_read(ROOT / "docs" / "guide" / "check.md").split())
    k = [r["kappa"] for r in doc["rows"]]
    u = [r["undistorted_kappa"] for r in doc["rows"]]
    m = re.search(r"Cohen's kappa ([0-9.]+) to ([0-9.]+) and AUC ([0-9.]+) on (\d+) models up to (\d+) per-image "
                  r"cameras, where one isotropic sigma after undistortion gets ([0-9.]+) to ([0-9.]+)", text)
    assert m, "the COLMAP paragraph of docs/guide/check.md moved"
    assert m.group(1) == f"{min(k):.3f}" and m.group(2) == f"{max(k):.3f}"
    assert m.group(3) == f"{min(r['auc'] for r in doc['rows']):.4f}" and int(m.group(4)) == len(doc["rows"])
    assert int(m.group(5)) == max(r["views"] for r in doc["rows"])
    assert m.group(6) == f"{min(u):.3f}" and m.group(7) == f"{max(u):.3f}"


def test_write_filtered_of_a_vgg_sequence_keeps_its_layout_and_drops_what_was_rejected(tmp_path, capsys):
    """Merton College I at the check's own sigma: the filtered copy is a VGG-layout folder (same files) whose match
    files lack exactly the rejected observations and tracks; its p3d rows follow its tracks."""
    out = tmp_path / "merton-filtered"
    src = VGG / "merton-college-1"
    assert main(["check", str(src), "--json", "--write-filtered", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert sorted(p.name for p in out.iterdir()) == sorted(p.name for p in src.iterdir())
    ds, back = read_dataset(src), read_dataset(out)
    gone = {(t["kind"], t["id"]) for t in doc["tracks"] if not t["consistent"] and not t["consistent_without_suspect"]}
    dropped = {(t["kind"], t["id"], t["suspect_view"]) for t in doc["tracks"]
               if not t["consistent"] and t["consistent_without_suspect"]}
    f = doc["filtered"]                                  # every removed observation counted, whole tracks' included
    before = int((ds.point_tracks >= 0).sum() + (ds.line_tracks >= 0).sum())
    after = int((back.point_tracks >= 0).sum() + (back.line_tracks >= 0).sum())
    assert f["observations"] == before - after == f["single"] + f["in_tracks"]
    assert f["tracks"] >= len(gone) and f["single"] <= len(dropped)
    for kind, tracks, kept in (("point", ds.point_tracks, back.point_tracks), ("line", ds.line_tracks, back.line_tracks)):
        want = tracks.copy()
        for k, i, v in dropped:
            if k == kind:
                want[i, v] = -1                          # VGG ids are the match file's rows (none skipped here)
        keep = [i for i in range(len(want)) if (kind, i) not in gone and (want[i] >= 0).sum() >= 2]
        assert np.array_equal(kept >= 0, want[keep] >= 0), kind
    assert len(back.points3d) == len(back.point_tracks)
    assert np.array_equal(back.points3d, ds.points3d[[i for i in range(len(ds.point_tracks)) if ("point", i) not in gone
                                                      and ((ds.point_tracks[i] >= 0).sum()
                                                           - sum(1 for k, j, _ in dropped if k == "point" and j == i)) >= 2]])


def test_long_tracks_find_the_planted_view_among_their_candidates(tmp_path):
    """Tracks in 20 views (above SUSPECT_ALL_VIEWS, so only the reference and the views that fit worst are left
    out): every planted mismatch is flagged and its suspect is the planted view, consistent without it."""
    from numeric.measured import track_check
    d, planted = _model(tmp_path, "OPENCV", True, m=20, n=120, sigma_px=0.3, mismatches=15, seed=10, arc_deg=30)
    ds = read_dataset(d)
    assert (ds.point_tracks >= 0).sum(axis=1).min() > track_check.SUSPECT_ALL_VIEWS
    flagged = _flags(check_dataset(ds, sigma_px=0.3))
    for row, view in planted.items():
        assert flagged[row]["suspect_view"] == view and flagged[row]["consistent_without_suspect"]


def test_a_model_without_rigs_and_frames_reads_as_before_colmap_3_12(tmp_path):
    """COLMAP before 3.12 wrote no rigs/frames files: the same model without them reads to the same dataset."""
    d, _ = _model(tmp_path, "SIMPLE_RADIAL", False, m=4, n=60, sigma_px=0.5, mismatches=0, seed=12)
    a = read_dataset(d)
    for f in ("rigs.txt", "frames.txt"):
        (d / f).unlink()
    b = read_dataset(d)
    assert np.array_equal(a.point_tracks, b.point_tracks) and np.array_equal(a.point_ids, b.point_ids)
    assert all(np.array_equal(x.R, y.R) and np.array_equal(x.t, y.t) for x, y in zip(a.cameras, b.cameras))


def test_a_colmap_project_folder_checks_each_of_its_models_named(tmp_path, capsys):
    """COLMAP writes sparse/0, sparse/1, ...: the project folder or its sparse/ checks each model in that order
    (10 after 9), each under its own path; a project of one model is that model's report."""
    ds = read_dataset(VGG / "merton-college-1")
    write_colmap(ds, tmp_path / "sparse" / "0", binary=True)
    assert main(["check", str(tmp_path / "sparse"), "--json"]) == 0
    alone = json.loads(capsys.readouterr().out)
    assert main(["check", str(tmp_path / "sparse" / "0"), "--json"]) == 0
    assert alone["summary"]["points"] == {**json.loads(capsys.readouterr().out)["summary"]["points"]}
    for name in ("1", "10", "9"):
        write_colmap(ds, tmp_path / "sparse" / name, binary=True)
    for given in (tmp_path, tmp_path / "sparse"):
        assert main(["check", str(given), "--json"]) == 0
        doc = json.loads(capsys.readouterr().out)
        assert [d["path"] for d in doc["datasets"]] == [str(tmp_path / "sparse" / n) for n in ("0", "1", "9", "10")]


def test_the_checks_chi_square_quantile_is_scipys():
    """track_check's chi-square quantile (without importing scipy.stats) equals scipy.stats.chi2.ppf bit for bit."""
    from scipy.stats import chi2
    from numeric.measured.track_check import chi2_dist
    d = np.arange(1, 500)
    for p in (0.5, 0.9, 0.99, 0.999, 1 - 1e-6):
        assert np.array_equal(chi2_dist.ppf(p, d), chi2.ppf(p, d))
