"""Algorithm 1 on measured tracks (numeric/motion/tracks.py) and ``mvrank reconstruct``: exact recovery from
noise-free tracks that miss views, with free lines and incidences; planted mismatches rejected; refusals in one
line; the JSON document the README shows."""
import json

import numpy as np
import pytest

from mvrank.cli import main
from numeric.motion import tracks as rf
from numeric.motion import reconstruct as rc
from numeric.measured import synthetic_dataset as sd
from numeric.base.paths import ROOT


def _errors(ds, f):
    Rt, Tt = rc.true_motion(ds, f.reference)
    others = [v for v in range(ds.m) if v != f.reference]
    return rc.rotation_error_deg(f.R[others], Rt[others]).max(), rc.direction_error_deg(f.T[others], Tt[others]).max()


@pytest.mark.parametrize("reference", [0, 3])
@pytest.mark.parametrize("lines", [False, True], ids=["points", "mixed"])
def test_noise_free_tracks_with_missing_views_and_free_lines_recover_the_motion(reference, lines):
    """6 views, 80 points each missing a view with probability 0.3, 10 free lines and 8 lines through points:
    rotation and translation direction to 1e-9 degrees, from any reference view; the 8 incidences are found."""
    ds = sd.sequence(seed=11, m=6, n_points=80, n_lines=10, n_on=8, missing=0.3)
    assert (ds.point_tracks < 0).any()
    f = rf.factorize(ds, reference=reference, use_lines=lines)
    rot, tra = _errors(ds, f)
    assert rot < 1e-9 and tra < 1e-9, (rot, tra)
    assert f.converged and not f.rejected_points and not f.rejected_lines
    assert f.incidences == (8 if lines else 0)


def test_free_lines_carry_a_view_that_sees_too_few_points():
    """View 5 sees only 4 of the points: points only cannot add it (6 features needed: one clear line), while the
    free lines seen in it and two other views add it, and noise-free the motion is exact (incidence search off:
    at 1.5 px a free line of this scene passes near a corner in every view, and a near-incidence is not exact)."""
    ds = sd.sequence(seed=12, m=6, n_points=60, n_lines=15)
    pt = ds.point_tracks.copy()
    pt[np.flatnonzero(pt[:, 5] >= 0)[4:], 5] = -1
    ds.point_tracks = pt
    with pytest.raises(rf.ReconstructionError, match="view 5 sees 4 triangulated point tracks; adding it"):
        rf.factorize(ds, use_lines=False)
    f = rf.factorize(ds, use_lines=True, incidence_px=None)
    assert max(_errors(ds, f)) < 1e-9


def test_incidences_found_in_the_data_agree_with_the_direct_search():
    from numeric.motion import observations as ob
    obs = ob.Observations.of(sd.sequence(seed=13, m=4, n_points=40, n_lines=6, n_on=5, sigma_px=0.2))
    fast, slow = ob.find_incidences_fast(obs), ob.find_incidences(obs)
    assert fast == slow and {j for j, _ in fast} >= set(range(5))


@pytest.mark.parametrize("seed", [1, 3, 4])
def test_planted_mismatches_are_rejected_and_do_not_move_the_motion(seed):
    """0.5 px noise, 5 tracks with one observation moved by 30-60 px: every planted track is rejected, and the
    motion differs from the one computed without the mismatches (same noise) by less than 0.2 degrees, a quarter
    of the noise-driven error itself (0.45-0.68 degrees; measured 0.08-0.15 difference)."""
    clean = sd.sequence(seed=seed, m=6, n_points=80, sigma_px=0.5, missing=0.3)
    dirty = sd.sequence(seed=seed, m=6, n_points=80, sigma_px=0.5, missing=0.3, outliers=5)
    planted = json.loads(dirty.notes[-1].split(": ")[1])
    a, b = rf.factorize(clean, use_lines=False), rf.factorize(dirty, use_lines=False)
    assert set(planted) <= set(b.rejected_points), (planted, b.rejected_points)
    assert rc.rotation_error_deg(a.R, b.R).max() < 0.2
    assert max(_errors(clean, a)) > 0.2          # the comparison is not between two exact answers


def test_refusals_are_one_clear_line(tmp_path):
    few = sd.sequence(seed=14, m=3, n_points=7, n_lines=0)
    with pytest.raises(rf.ReconstructionError, match="share 7 point tracks; the eight-point start needs 8"):
        rf.factorize(few)
    lonely = sd.sequence(seed=15, m=4, n_points=40, n_lines=0)
    pt = lonely.point_tracks.copy()
    pt[:, 3] = -1
    lonely.point_tracks = pt
    with pytest.raises(rf.ReconstructionError, match="view 3 sees 0 triangulated point tracks; adding it"):
        rf.factorize(lonely, use_lines=False)
    still = sd.sequence(seed=16, m=3, n_points=40, n_lines=0)
    c0 = still.cameras[0]
    R = np.array([[np.cos(0.1), 0, np.sin(0.1)], [0, 1, 0], [-np.sin(0.1), 0, np.cos(0.1)]]) @ c0.R
    from numeric.measured.dataset import ViewCamera
    still.cameras[1] = ViewCamera(c0.K, R, R @ c0.R.T @ c0.t)        # the same centre: a rotation only
    still.corners[1] = sd._project(still.cameras[1], still.points3d)[np.argsort(still.point_tracks[:, 1])]
    with pytest.raises(rf.ReconstructionError, match="rotation only"):
        rf.factorize(still, use_lines=False)
    assert main(["reconstruct", str(tmp_path / "none")]) == 2


def test_rotation_error_is_stable_far_below_the_arccos_floor():
    """A rotation by 1e-8 degrees is measured as 1e-8 degrees (relative 1e-6), where the arccos form gives 0 or
    about 1e-6; the similarity alignment undoes a similarity exactly."""
    t = np.radians(1e-8)
    R = np.array([[np.cos(t), -np.sin(t), 0], [np.sin(t), np.cos(t), 0], [0, 0, 1]])
    assert rc.rotation_error_deg(R[None], np.eye(3)[None])[0] == pytest.approx(1e-8, rel=1e-6)
    rng = np.random.default_rng(3)
    A = rng.normal(size=(20, 3))
    Q = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    Q *= np.sign(np.linalg.det(Q))
    assert rc.similarity_residuals(A, 2.5 * A @ Q.T + [1, 2, 3]).max() < 1e-12


def test_reconstruct_json_has_the_documented_fields(capsys):
    """Merton College I, every method: the fields of the issue's JSON, R a rotation, the reference view the
    identity, and Algorithm 1 (points) within 0.05 degrees of the dataset's rotations (measured 0.013 median)."""
    from mvrank.motion import RECONSTRUCT_DIGITS
    assert main(["reconstruct", str(ROOT / "data" / "vgg" / "merton-college-1"), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["dataset"] == "merton-college-1" and [m["method"] for m in doc["methods"]] == list(rc.METHODS)
    for m in doc["methods"]:
        assert {"method", "reference_view", "views", "converged", "iterations", "rejected_tracks", "seconds"} <= set(m)
        assert m["reference_view"] == 0 and [v["view"] for v in m["views"]] == [0, 1, 2]
        for v in m["views"]:
            R = np.array(v["R"])
            # a rotation to the printed precision (RECONSTRUCT_DIGITS significant digits: entries within 5e-7)
            assert np.abs(R @ R.T - np.eye(3)).max() < 10.0 ** (1 - RECONSTRUCT_DIGITS) and len(v["T"]) == 3
        assert np.allclose(m["views"][0]["R"], np.eye(3)) and np.allclose(m["views"][0]["T"], 0)
    points = next(m for m in doc["methods"] if m["method"] == "points")
    assert points["converged"] and points["errors"]["max_rotation_deg"] < 0.05


def test_committed_table_is_what_the_code_computes():
    """docs/reconstruct/reconstruct.json (``python tools/reconstruct_table.py``) against a fresh run on Merton
    College I: rejections and convergence exactly (decisions far from their thresholds on this sequence), the
    iterations of an iterative method within 2 (the step that crosses a stopping tolerance can move by one), and the
    errors within the tolerance each method's computation gives (seconds are not compared):

    * eight-point: closed forms (SVDs) of the measured pixels: 1e-9 relative;
    * Algorithm 1 (points, mixed): stopped at an RMS change of the points of 1e-8 (relative to a median depth of 1)
      in an alternation that contracts: its angles sit within 1e-6 relative of the fixed point's;
    * bundle adjustment: stopped at a relative cost decrease of 1e-10, so within sqrt(1e-10) = 1e-5 of the minimum
      in units of the parameters' own spread: 1e-5 relative."""
    doc = json.loads((ROOT / "docs" / "reconstruct" / "reconstruct.json").read_text())
    committed = next(d for d in doc["datasets"] if d["dataset"] == "merton-college-1")
    from numeric.measured.readers import read_dataset
    fresh = rc.reconstruct(read_dataset(ROOT / "data" / "vgg" / "merton-college-1"))
    # incremental: seeded RANSAC (pycolmap) and Ceres bundle adjustment rounds stopped at their tolerances: 1e-6
    rel = {"eight-point": 1e-9, "points": 1e-6, "mixed": 1e-6, "incremental": 1e-6, "bundle-adjustment": 1e-5,
           "pycolmap-bundle-adjustment": 1e-5}
    for a, b in zip(committed["methods"], fresh["methods"]):
        assert (a["method"], a["rejected_tracks"], a["converged"]) == (b["method"], b["rejected_tracks"], b["converged"])
        if a["iterations"] is None or b["iterations"] is None:
            assert a["iterations"] == b["iterations"]
        else:
            assert abs(a["iterations"] - b["iterations"]) <= 2, a["method"]
        for key in ("median_rotation_deg", "max_rotation_deg", "median_translation_deg"):
            assert b["errors"][key] == pytest.approx(a["errors"][key], rel=rel[a["method"]]), (a["method"], key)


def test_committed_markdown_is_the_json_rendered_with_its_goals():
    """reconstruct.md is tools/reconstruct_table.py's rendering of reconstruct.json, goals section included: each goal
    read from the table's own numbers (here: the corridor's mixed median against its eight-point median)."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("reconstruct_table", ROOT / "tools" / "reconstruct_table.py")
    rt = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(rt)
    doc = json.loads((ROOT / "docs" / "reconstruct" / "reconstruct.json").read_text())
    md = (ROOT / "docs" / "reconstruct" / "reconstruct.md").read_text()
    assert md == rt.to_markdown(doc)
    med = {(d["dataset"], m["method"]): m["errors"]["median_rotation_deg"] for d in doc["datasets"] for m in d["methods"]}
    line = next(ln for ln in md.splitlines() if ln.startswith("- corridor: Algorithm 1 (mixed)"))
    assert ("missed by" in line) == (med["corridor", "mixed"] >= med["corridor", "eight-point"])


def _ba_start(seed=21):
    ds = sd.sequence(seed=seed, m=5, n_points=60, n_lines=8, sigma_px=0.5, missing=0.2)
    obs = rf.Observations.of(ds)
    f = rf.factorize(ds, use_lines=False, obs=obs)
    f.line_points, f.line_directions, f.rejected_lines = rf.lines_for_motion(obs, f.R, f.T, 0)
    return ds, obs, f


def test_bundle_adjustment_lowers_the_cost_and_the_motion_error_of_its_start():
    """A synthetic sequence at 0.5 px (5 views, 60 points, 8 free lines): bundle adjustment (Schur-complement LM)
    from Algorithm 1 (points) converges, lowers the robust cost and the largest rotation error against the truth
    (measured 0.69 -> 0.24 deg); scipy's least_squares on the same problem has not converged in 200 evaluations
    (0.44 deg); one iteration is not 'converged'."""
    from numeric.motion.tracks_bundle import bundle_adjust
    ds, obs, f = _ba_start()
    ba = bundle_adjust(ds, f, 0.5, obs)
    Rt = rc.true_motion(ds, 0)[0]
    assert ba["converged"] and ba["cost"][1] < ba["cost"][0]
    assert rc.rotation_error_deg(ba["R"][1:], Rt[1:]).max() < rc.rotation_error_deg(f.R[1:], Rt[1:]).max()
    assert not bundle_adjust(ds, f, 0.5, obs, max_nfev=1)["converged"]


def test_bundle_adjustment_from_the_truth_reaches_the_same_minimum():
    """The start does not decide the answer: from the true cameras, points and lines (scaled to the start's gauge)
    the adjustment ends at the cost and motion it reaches from Algorithm 1 (1e-6 relative, 1e-4 degrees)."""
    from numeric.motion.tracks_bundle import bundle_adjust
    ds, obs, f = _ba_start()
    a = bundle_adjust(ds, f, 0.5, obs)
    Rt, Tt = rc.true_motion(ds, 0)
    s = np.linalg.norm(f.T[1]) / np.linalg.norm(Tt[1])
    truth = rf.Factorization(0, (0, 1), Rt, Tt * s, ds.points3d @ ds.cameras[0].R.T * s + ds.cameras[0].t * s,
                             np.zeros((0, 3)), np.zeros((0, 3)), 0, 0.0, True, f.rejected_points, f.rejected_lines, 0,
                             0.5)
    truth.line_points, truth.line_directions, _ = rf.lines_for_motion(obs, Rt, Tt * s, 0)
    b = bundle_adjust(ds, truth, 0.5, obs)
    assert b["converged"] and b["cost"][1] == pytest.approx(a["cost"][1], rel=1e-6)
    assert rc.rotation_error_deg(a["R"], b["R"]).max() < 1e-4


# ---------------------------------------------------------------- COLMAP models: every view, no traceback
def _colmap_model(tmp_path, m=20, n=800, seed=41, **kw):
    from numeric.measured import synthetic_colmap as sc
    from numeric.measured.colmap_model import write_colmap
    ds, _ = sc.scene("OPENCV", m=m, n=n, sigma_px=0.5, mismatches=n // 50, seed=seed, per_image=True, arc_deg=90,
                     window=8, **kw)
    d = tmp_path / "model"
    write_colmap(ds, d, binary=True)
    return d


@pytest.mark.slow     # in the full run: the quick run's CPU budget
def test_incremental_poses_every_view_and_bundle_adjustment_reaches_the_models_optimum(tmp_path, capsys):
    """A 20-image binary model with per-image OPENCV cameras, tracks seen by neighbouring views only (the reference
    shares tracks with 4 views): incremental poses all 20; bundle adjustment starts from it and
    ends within 0.02 deg (median) of the optimum it reaches from the true poses on its filtered observations; view records carry
    image names; mixed is skipped (no lines); the output notes the undistortion."""
    from .tools import tool as load
    d = _colmap_model(tmp_path)
    assert main(["reconstruct", str(d), "--json", "--method", "bundle-adjustment"]) == 0
    ba = json.loads(capsys.readouterr().out)["methods"][0]
    assert len(ba["views"]) == 20 and [v["image"] for v in ba["views"]] == [f"img{v:04d}.jpg" for v in range(20)]
    assert ba["start"] == "incremental"
    tool = load("reconstruct_colmap")
    from numeric.measured.readers import read_dataset
    und = read_dataset(d).undistorted()
    opt = tool.optimum_from_truth(und, ba["sigma_px"])
    R = np.array([v["R"] for v in ba["views"]])
    assert np.median(rc.rotation_error_deg(R[1:], opt["R"][1:])) < 0.02
    doc = rc.reconstruct(read_dataset(d), ("mixed", "incremental"))
    assert doc["methods"][0]["skipped"].startswith("the dataset has no line tracks")
    assert len(doc["methods"][1]["views"]) == 20
    assert doc["notes"] == ["distorted cameras: the methods run on the corners moved to their pinhole images"]


def test_a_method_that_fails_is_reported_and_the_others_are_kept(tmp_path, monkeypatch, capsys):
    """A singular system in one method (numpy's LinAlgError, as bundle adjustment once raised on a real model)
    is a reported failure of that method; the methods that finished stay in the output; exit 1, no traceback."""
    from numeric.motion import tracks_bundle

    def singular(*a, **k):
        raise np.linalg.LinAlgError("Singular matrix")
    monkeypatch.setattr(tracks_bundle, "bundle_adjust", singular)
    assert main(["reconstruct", str(ROOT / "data" / "vgg" / "merton-college-1")]) == 1
    out = capsys.readouterr().out
    assert "bundle-adjustment          failed: LinAlgError: Singular matrix" in out and "Traceback" not in out
    assert all(f"\n{m} " in out for m in ("eight-point", "points", "mixed", "incremental"))


def test_bundle_adjustment_that_ends_above_its_start_keeps_the_start(monkeypatch):
    """The rule "never worse than its own start": a result whose cost is above the start's is replaced by the
    start and the note says so."""
    from numeric.measured.readers import read_dataset
    from numeric.motion import tracks_bundle
    real = tracks_bundle.bundle_adjust

    def worse(ds, f, *a, **k):
        out = real(ds, f, *a, **k)
        out["cost"] = [out["cost"][0], 2 * out["cost"][0]]
        return out
    monkeypatch.setattr(tracks_bundle, "bundle_adjust", worse)
    ds = read_dataset(ROOT / "data" / "vgg" / "merton-college-1")
    ba = rc.reconstruct(ds, ("bundle-adjustment",))["methods"][0]
    assert "ended above its start's cost: the start is kept" in ba["note"]
    start = rc.reconstruct(ds, (ba["start"],))["methods"][0]
    assert ba["errors"]["median_rotation_deg"] == pytest.approx(start["errors"]["median_rotation_deg"], rel=1e-9)


@pytest.mark.slow
def test_algorithm1_is_left_out_of_all_on_many_views_but_runs_when_asked(tmp_path):
    from numeric.measured.readers import read_dataset
    d = _colmap_model(tmp_path, m=rc.A1_DEFAULT_MAX_VIEWS + 1, n=900, seed=42)
    ds = read_dataset(d)
    doc = rc.reconstruct(ds, rc.METHODS)
    by = {m["method"]: m for m in doc["methods"]}
    assert "left out of --method all" in by["points"]["skipped"] and "--method points runs it" in by["points"]["skipped"]
    assert by["bundle-adjustment"]["start"] == "incremental" and len(by["incremental"]["views"]) == ds.m


def test_the_readme_table_of_median_rotation_errors_is_the_committed_tables():
    """The site's table (docs/guide/reconstruct.md: sequence by method, in the order of METHODS) quotes
    docs/reconstruct/reconstruct.json to 3 decimals."""
    import re
    doc = json.loads((ROOT / "docs" / "reconstruct" / "reconstruct.json").read_text())
    med = {(d["dataset"], m["method"]): m["errors"]["median_rotation_deg"] for d in doc["datasets"] for m in d["methods"]}
    text = (ROOT / "docs" / "guide" / "reconstruct.md").read_text()
    names = {"Model House": "model-house", "Corridor": "corridor", "Merton College I": "merton-college-1"}
    rows = 0
    for line in text.splitlines():
        m = re.match(r"\| (Model House|Corridor|Merton College I) \(\d+ views\) \|(.*)\|$", line)
        if not m:
            continue
        cells = [re.match(r"\s*([0-9.]+)", c).group(1) for c in m.group(2).split("|")]
        assert cells == [f"{med[names[m.group(1)], k]:.3f}" for k in rc.METHODS], (m.group(1), cells)
        rows += 1
    assert rows == 3


@pytest.mark.slow      # Algorithm 1 on the corridor, ~15 CPU s: the quick run's budget is 500 CPU s
def test_algorithm1_reports_its_cost_against_its_own_start():
    """Algorithm 1's record carries the Huber cost of its start (the incremental result) and of its result, and
    its note says "ended above its start's cost" exactly when the result's is the larger (reported, not replaced:
    C37, C39), on two sequences."""
    from numeric.measured.readers import read_dataset
    for name in ("merton-college-1", "corridor"):
        m = rc.reconstruct(read_dataset(ROOT / "data" / "vgg" / name), ("points",))["methods"][0]
        c = m["start_costs"]
        assert m["note"].startswith("from the incremental result")
        assert (c["result"] > c["start"]) == ("ended above its start's cost" in m["note"])


# ---------------------------------------------------------------- the view-graph start on real-like models
def _small_model(tmp_path, seed=43):
    from numeric.measured.readers import read_dataset
    return read_dataset(_colmap_model(tmp_path, m=8, n=300, seed=seed))


def _without_view(ds, v):
    """The dataset with every observation of view ``v`` removed from its tracks (a view the graph cannot reach)."""
    import dataclasses
    tracks = ds.point_tracks.copy()
    tracks[:, v] = -1
    keep = (tracks >= 0).sum(1) >= 2
    return dataclasses.replace(ds, point_tracks=tracks[keep], points3d=ds.points3d[keep],
                               point_ids=np.asarray(ds.point_ids)[keep])


def test_a_view_the_graph_does_not_reach_is_named_and_the_others_are_posed(tmp_path):
    """Incremental on a model whose view 5 shares no track: the other 7 views posed, view 5 reported with its
    reason; both bundle adjustments run without it."""
    ds = _without_view(_small_model(tmp_path), 5)
    doc = rc.reconstruct(ds, ("incremental", "bundle-adjustment", "pycolmap-bundle-adjustment"))
    inc, ba, py = doc["methods"]
    assert [v["view"] for v in inc["views"]] == [0, 1, 2, 3, 4, 6, 7]
    assert inc["without_estimate"] == [{"view": 5, "reason": "shares no track with a posed view"}]
    assert [v["view"] for v in ba["views"]] == [v["view"] for v in py["views"]] == [0, 1, 2, 3, 4, 6, 7]
    assert ba["errors"]["views_without_estimate"] == 1


def test_a_reference_view_that_sees_nothing_fails_the_methods_that_need_it_with_exit_status_1(tmp_path, capsys):
    """The reference view shares no track: incremental (and bundle adjustment from it) fail with the reason, the
    pairwise eight-point is reported failed or without estimates, and the command exits 1 (a requested method
    failed), with no traceback."""
    from numeric.measured.colmap_model import write_colmap
    ds = _without_view(_small_model(tmp_path), 0)
    d = tmp_path / "blind"
    write_colmap(ds, d, binary=True)
    assert main(["reconstruct", str(d), "--method", "bundle-adjustment"]) == 1
    cap = capsys.readouterr()
    assert "bundle-adjustment" in cap.out and "the reference view 0 could not be posed (shares no track with a " \
        "posed view)" in cap.out and "Traceback" not in cap.out + cap.err
    assert "failed: bundle-adjustment (exit status 1)" in cap.err
    assert main(["reconstruct", str(d), "--method", "incremental", "--reference", "1"]) == 0


def test_mvranks_and_pycolmaps_bundle_adjustment_reach_the_same_optimum(tmp_path):
    """From the same incremental start on the same observations (squared loss, intrinsics fixed), mvrank's
    Levenberg-Marquardt and pycolmap's Ceres end at the same poses: every view within SAME_OPTIMUM_DEG of each
    other, both converged after at least one step, and the observations' noise under the result within 2 % of
    under the model's poses (the model is this problem's optimum up to its noise)."""
    ds = _small_model(tmp_path)
    doc = rc.reconstruct(ds, ("incremental", "bundle-adjustment", "pycolmap-bundle-adjustment"))
    inc, ba, py = doc["methods"]
    assert inc["converged"] is None and ba["converged"] and py["converged"] and ba["iterations"] > 0
    gap = ba["against_pycolmap"]
    assert gap["within_goal"] and gap["max_rotation_deg"] <= rc.SAME_OPTIMUM_DEG
    s = ba["residual_sigma_px"]
    assert abs(s["result"] / s["dataset"] - 1) < 0.02
    assert ba["cost"][1] < ba["cost"][0] and py["cost"][1] < py["cost"][0]


def test_bundle_adjustment_with_no_iteration_is_not_converged(tmp_path):
    """The convergence rule: zero iterations (a cap of 0) is never "converged", whatever the start."""
    from numeric.motion.tracks_bundle import bundle_adjust
    ds, obs, f = _ba_start()
    assert not bundle_adjust(ds, f, 0.5, obs, max_nfev=0)["converged"]


def test_initial_pair_prefers_baseline_to_shared_tracks():
    """Of two candidate pairs, the one sharing fewer tracks but with a wide ray angle is the initial pair when the
    other is nearly a pure rotation (its homography explains its inliers); with neither qualifying on the angle,
    the bounds are relaxed in the documented order and the record says which."""
    from numeric.motion.incremental import Pair, initial_pair, INIT_MIN_INLIERS, INIT_MIN_ANGLE_DEG
    I, z = np.eye(3), np.zeros(3)
    narrow = Pair(0, 1, 500, 480, 0.95, 0.5, I, z)
    wide = Pair(0, 2, 200, 150, 0.4, 12.0, I, z)
    assert initial_pair([narrow, wide])[0] is wide and initial_pair([narrow, wide])[1] == "all bounds"
    low = Pair(1, 2, 300, 290, 0.5, INIT_MIN_ANGLE_DEG / 2, I, z)
    p, said = initial_pair([narrow, low])
    assert p is low and said == "ray angle below the bound"
    with pytest.raises(rf.ReconstructionError):
        initial_pair([Pair(0, 1, 10, INIT_MIN_INLIERS - 1, 0.1, 20.0, I, z)])


def test_observations_without_removes_exactly_the_named_observations_and_views():
    """``Observations.without``: the (track, view) pairs named and every observation of the views named are gone,
    every other observation is the same object as before."""
    obs = rf.Observations(3, [np.eye(3)] * 3, [{0: "a0", 1: "a1", 2: "a2"}, {0: "b0", 2: "b2"}],
                          [{0: 10, 1: 11, 2: 12}, {0: 20, 2: 22}], [{0: "l0", 1: "l1"}], [{0: "s0", 1: "s1"}])
    w = obs.without([(0, 1)], views=[2])
    assert w.points == [{0: "a0"}, {0: "b0"}] and w.pixels == [{0: 10}, {0: 20}]
    assert w.lines == [{0: "l0", 1: "l1"}] and w.segments == [{0: "s0", 1: "s1"}]
    assert obs.without([]).points == obs.points


def test_the_real_models_table_is_its_json_rendered_and_each_goal_its_predicate():
    """docs/reconstruct/real.md is tools/reconstruct_real.py's rendering of real.json, and every goal's verdict is
    recomputed here from the row's own numbers (views posed, median rotation, the noise ratio, the gap to pycolmap,
    the 137-image wall time)."""
    from .tools import tool as load
    rr = load("reconstruct_real")
    doc = json.loads((ROOT / "docs" / "reconstruct" / "real.json").read_text())
    assert (ROOT / "docs" / "reconstruct" / "real.md").read_text() == rr.markdown(doc)
    assert doc["goals"] == rr.goals(doc["rows"])
    for g in doc["goals"]:
        r = next(x for x in doc["rows"] if x["model"] == g["model"])
        ba = next(m for m in r["methods"] if m["method"] == "bundle-adjustment")
        if g["goal"] == "every view posed":
            assert g["met"] == (ba["posed"] == r["views"])
        elif g["goal"].startswith("median rotation"):
            assert g["met"] == (ba["median_rotation_deg"] <= rr.GOAL["median_rotation_deg"])
        elif g["goal"].startswith("residual sigma"):
            s = ba["residual_sigma_px"]
            assert g["met"] == (abs(s["result"] / s["dataset"] - 1) <= rr.GOAL["sigma_ratio"])
        elif g["goal"].startswith("the same optimum"):
            assert g["met"] == (ba["against_pycolmap"]["max_rotation_deg"] <= rc.SAME_OPTIMUM_DEG)
        else:
            assert g["met"] == (r["process"]["wall_seconds"] <= rr.GOAL["seconds_137"])


def test_the_terminal_report_states_the_gap_to_pycolmap_and_whether_the_observations_were_the_same():
    """``render``: a line for the bundle adjustment compared with pycolmap's, naming the goal only when both ran on
    the same observations (no line tracks), and saying so otherwise."""
    err = {"median_rotation_deg": 0.01, "max_rotation_deg": 0.02, "median_translation_deg": 0.03,
           "structure_pct": None, "views_without_estimate": 0}
    rec = {"method": "bundle-adjustment", "errors": err, "iterations": 3, "converged": True, "rejected_tracks": 0,
           "seconds": 0.1, "residual_sigma_px": {"result": 0.5, "dataset": 0.51},
           "against_pycolmap": {"max_rotation_deg": 2e-8, "same_observations": True}}
    doc = {"dataset": "d", "views": 3, "point_tracks": 10, "line_tracks": 0, "methods": [rec]}
    last = rc.render(doc).splitlines()[-1]
    assert last.startswith("bundle-adjustment against pycolmap's") and f"(goal {rc.SAME_OPTIMUM_DEG:g})" in last
    assert "0.500 px under its poses, 0.510 under the dataset's" in last
    rec["against_pycolmap"]["same_observations"] = False
    assert "with the line tracks, pycolmap's without" in rc.render(doc).splitlines()[-1]
    del rec["against_pycolmap"]
    assert "against pycolmap" not in rc.render(doc)
