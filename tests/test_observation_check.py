"""``mvrank check --test observation`` on COLMAP models written by pycolmap from known scenes: each record against
the definitions (the track's p-value is the Bonferroni bound of its observations', the observations name COLMAP's
own IMAGE_ID and POINT2D_IDX, the residual is the maximum-likelihood reprojection error), the planted observation
named, filtering that counts what it removes and re-checks clean at the first run's noise model, bad input."""
import json

import numpy as np
import pytest

from mvrank.cli import main
from numeric.measured import synthetic_colmap as sc
from numeric.measured.colmap_model import write_colmap


def _model(tmp_path, seed=7, **kw):
    ds, planted = sc.scene("OPENCV", m=6, n=200, sigma_px=0.5, mismatches=10, seed=seed, **kw)
    d = tmp_path / "model"
    write_colmap(ds, d, binary=True)
    return d, ds, planted


def _check_json(args, capsys) -> dict:
    assert main(["check", *args, "--test", "observation", "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_records_are_their_definitions(tmp_path, capsys):
    import pycolmap

    from numeric.measured.image_gold import cameras_of, gold_image_points
    from numeric.measured.readers import read_dataset
    from numeric.measured.track_check import groups
    d, _, _ = _model(tmp_path)
    doc = _check_json([str(d)], capsys)
    assert doc["test"] == "observation" and doc["summary"]["points"]["test"] == "observation"
    r = pycolmap.Reconstruction(str(d))
    for t in doc["tracks"]:
        k = len(t["views"])
        assert all(len(t[f]) == k for f in ("image_ids", "point2D_idx", "residual_px", "w", "w_dof", "p_obs"))
        n_o = 1 if k == 2 else sum(x > 0 for x in t["w_dof"])
        assert np.isclose(t["p"], min(1.0, n_o * min(t["p_obs"])), rtol=1e-9, atol=1e-300)
        if t["p"] > 1e-300:                 # beyond, p underflows and the score (log-domain) still ranks
            assert np.isclose(t["score"], -np.log10(t["p"]), rtol=1e-9, atol=1e-12)
        else:
            assert t["score"] > 299
        for iid, j, name in zip(t["image_ids"], t["point2D_idx"], t["images"]):
            assert r.images[iid].name == name and r.images[iid].points2D[j].point3D_id == t["id"]
    # the residual is the reprojection error of the ML triangulation (at equal image levels: the gold standard
    # weighs every image alike)
    nm = doc["summary"]["points"]["noise_model"]
    nm["image_scales"] = [1.0] * len(nm["image_scales"])
    (tmp_path / "equal.json").write_text(json.dumps(doc))
    by_id = {t["id"]: t for t in _check_json([str(d), "--noise-from", str(tmp_path / "equal.json")], capsys)["tracks"]}
    ds = read_dataset(d)
    cams = cameras_of(ds)
    for g in groups(ds, "point"):
        _, X = gold_image_points(ds, g, cams)
        from numeric.measured.anchors import reprojection_errors
        e = reprojection_errors(ds, g.views, g.meas, X, cams)
        got = np.array([by_id[int(i)]["residual_px"] for i in ds.point_ids[g.rows]])
        ok = np.isfinite(e).all(axis=1) & (e.max(axis=1) < 5)         # the mismatched tracks: ML's own local minima
        assert np.quantile(np.abs(got - e)[ok], 0.99) < 1e-3, g.k


def test_the_planted_observation_is_the_suspect_and_filtering_re_checks_clean(tmp_path, capsys):
    import pycolmap
    d, ds, planted = _model(tmp_path, seed=9)
    doc = _check_json([str(d)], capsys)
    by_row = {t["row"]: t for t in doc["tracks"]}
    hits = [by_row[row]["suspect_view"] == view for row, view in planted.items()]
    assert np.mean(hits) >= 0.9 and not all(by_row[row]["consistent"] for row in planted)
    out = tmp_path / "filtered"
    first = tmp_path / "first.json"
    first.write_text(json.dumps(doc))
    assert main(["check", str(d), "--test", "observation", "--write-filtered", str(out)]) == 0
    text = capsys.readouterr().out
    before, after = pycolmap.Reconstruction(str(d)), pycolmap.Reconstruction(str(out))
    removed = before.compute_num_observations() - after.compute_num_observations()
    assert f"without {removed} observation(s)" in text                 # every removed observation counted
    again = _check_json([str(out), "--noise-from", str(first)], capsys)
    assert again["summary"]["points"]["flagged"] == 0
    assert again["summary"]["points"]["sigma_source"] == "given"
    assert again["summary"]["points"]["noise_model"] == doc["summary"]["points"]["noise_model"]


@pytest.mark.parametrize("case", ["missing", "not-json", "no-model", "without-test", "views"])   # without: --test track
def test_a_bad_noise_model_is_one_line_exit_2(case, tmp_path, capsys):
    d, _, _ = _model(tmp_path)
    f = tmp_path / "nm.json"
    if case == "not-json":
        f.write_text("{")
    elif case == "no-model":
        f.write_text(json.dumps({"summary": {"points": {}}}))
    elif case in ("without-test", "views"):
        doc = _check_json([str(d)], capsys)
        if case == "views":
            doc["summary"]["points"]["noise_model"]["image_scales"].append(1.0)
        f.write_text(json.dumps(doc))
    args = ["check", str(d), "--noise-from", str(f)] + (["--test", "track"] if case == "without-test" else [])
    assert main(args) == 2
    cap = capsys.readouterr()
    assert cap.out == "" and len(cap.err.strip().splitlines()) == 1 and "--noise-from" in cap.err
