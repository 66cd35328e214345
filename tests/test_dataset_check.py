"""``mvrank check DATASET`` and ``mvrank benchmark`` on the real sequences of data/vgg."""
import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

from claims.core import Tolerance
from mvrank.cli import main

ROOT = Path(__file__).resolve().parents[1]
VGG = ROOT / "data" / "vgg"
REALDATA = ROOT / "docs" / "realdata"


def _strict(text):
    def no(c):
        raise ValueError(f"non-strict JSON constant {c}")
    return json.loads(text, parse_constant=no)


def test_check_of_a_sequence_json_has_every_track_with_its_fields(capsys):
    """Every track with the dataset's identities (id: the match file's row; images: names parallel to views), and
    the exit status: 0 for a finished check even with flagged tracks, 1 with --fail-on-flag."""
    assert main(["check", str(VGG / "model-house"), "--json", "--fail-on-flag"]) == 1
    capsys.readouterr()
    assert main(["check", str(VGG / "model-house"), "--json"]) == 0
    doc = _strict(capsys.readouterr().out)
    s = doc["summary"]
    assert set(s) == {"sigma_px", "points", "lines", "seconds", "read_seconds"} and s["sigma_px"] is None
    assert s["points"]["tracks"] == 672 and s["lines"]["tracks"] == 30
    assert 0.1 < s["points"]["sigma_px"] < 1 and s["points"]["sigma_source"] == "estimated from the tracks"
    assert len(doc["tracks"]) == 702
    from numeric.measured.observation_check import OBSERVATION_FIELDS
    base = {"kind", "id", "row", "views", "images", "score", "chi2", "dof", "consistent", "suspect_view",
            "suspect_image", "consistent_without_suspect"}
    assert doc["test"] == "observation"                 # the default: points by the test of one observation
    for t in doc["tracks"]:
        assert set(t) == base | {"p"} | set(OBSERVATION_FIELDS)          # lines too
        assert t["kind"] in ("point", "line") and t["views"] == sorted(t["views"]) and t["score"] >= 0
        assert t["id"] == t["row"] and t["images"] == [f"house.{v:03d}.P" for v in t["views"]]
        assert t["suspect_view"] is None or (not t["consistent"] and t["suspect_view"] in t["views"])
        assert t["suspect_image"] == (None if t["suspect_view"] is None else f"house.{t['suspect_view']:03d}.P")
    per_image = doc["images"]
    assert [i["image"] for i in per_image] == [f"house.{v:03d}.P" for v in range(10)]
    assert sum(i["observations"] for i in per_image) == sum(len(t["views"]) for t in doc["tracks"] if t["kind"] == "point")
    assert sum(i["suspect"] for i in per_image) == sum(t["suspect_view"] is not None for t in doc["tracks"]
                                                       if t["kind"] == "point")
    rows = sorted((t["kind"], t["row"]) for t in doc["tracks"])
    assert rows == sorted([("point", r) for r in range(672)] + [("line", r) for r in range(30)])
    assert sum(not t["consistent"] for t in doc["tracks"] if t["kind"] == "point") == s["points"]["flagged"]
    assert main(["check", str(VGG / "model-house"), "--json", "--test", "track"]) == 0
    doc = _strict(capsys.readouterr().out)
    assert "test" not in doc and all(set(t) == base for t in doc["tracks"]) and len(doc["tracks"]) == 702


def test_a_given_sigma_is_used_and_a_larger_one_flags_fewer(capsys):
    assert main(["check", str(VGG / "merton-college-1"), "--json", "--sigma-px", "0.5"]) in (0, 1)
    a = _strict(capsys.readouterr().out)["summary"]
    assert main(["check", str(VGG / "merton-college-1"), "--json", "--sigma-px", "2"]) in (0, 1)
    b = _strict(capsys.readouterr().out)["summary"]
    assert a["points"]["sigma_px"] == 0.5 and a["points"]["sigma_source"] == "given"
    assert b["points"]["flagged"] <= a["points"]["flagged"] and b["lines"]["flagged"] < a["lines"]["flagged"]


def test_the_summary_is_printed_with_the_worst_tracks_fast():
    from .cpu import children_cpu
    t = children_cpu()
    p = subprocess.run([sys.executable, "-m", "mvrank", "check", str(VGG / "model-house")], capture_output=True,
                       text=True)
    cpu = children_cpu() - t
    assert p.returncode == 0 and "points: 672 tracks, 672 tested" in p.stdout
    assert "the 10 flagged tracks with the largest score" in p.stdout
    listed = [float(ln.split("score ")[1].split(";")[0].removesuffix(" px")) for ln in p.stdout.splitlines()
              if ln.startswith("  ")]
    assert len(listed) == 10 and listed == sorted(listed, reverse=True), listed     # sorted by what is printed
    assert cpu < 20, cpu  # CPU seconds (a loaded machine stretches the wall clock, not the work): 2-3 s measured


def test_tol_is_refused_for_a_dataset(capsys):
    assert main(["check", str(VGG / "model-house"), "--tol", "0.1"]) == 2
    assert "--tol is for a single scene" in capsys.readouterr().err


def _bench(out, *extra):
    return main(["benchmark", str(VGG / "merton-college-1"), "--replicates", "1", "--out", str(out), *extra])


def test_benchmark_is_reproducible_byte_for_byte(tmp_path):
    assert _bench(tmp_path / "a") == 0 and _bench(tmp_path / "b") == 0
    for name in ("benchmark.json", "benchmark.md"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    assert _bench(tmp_path / "c", "--seed", "1") == 0
    assert (tmp_path / "c" / "benchmark.json").read_bytes() != (tmp_path / "a" / "benchmark.json").read_bytes()


def test_benchmark_bad_options(tmp_path, capsys):
    assert main(["benchmark", "--share", "1.5", "--out", str(tmp_path)]) == 2
    assert main(["benchmark", str(tmp_path / "nope"), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(e.startswith("mvrank: error:") for e in err)
    assert not (tmp_path / "o" / "benchmark.json").exists()


BENCHMARK_TOLERANCE = Tolerance(
    "the gold standard (maximum-likelihood triangulation) stops its Levenberg-Marquardt at a relative cost decrease "
    "of GOLD_FTOL = 1e-10, so its points and lines, and the transfer errors and scores made from them, are within "
    "sqrt(1e-10) = 1e-5 relative of the minimum's (measured between two OpenBLAS kernels: 6e-9); an AUC moves when "
    "two scores that close swap order, 1 / (negatives x positives) <= 5e-7 a swap: 1e-5 relative and absolute; the "
    "counts exactly", rel=1e-5, abs=1e-5)


def test_the_committed_benchmark_is_current(tmp_path):
    """docs/realdata is the output of the command it records: rerunning it gives the same numbers, each within
    ``BENCHMARK_TOLERANCE`` (the JSON carries 17 digits, the last of which the BLAS's summation order moves), and
    the same rendered table byte for byte (it prints 3 and 4 decimals, which no machine moves)."""
    from .compare import differences
    committed = json.loads((REALDATA / "benchmark.json").read_text())
    assert committed["command"] == "mvrank benchmark --share 0.2 --replicates 5 --seed 2004"
    assert main(["benchmark", "--out", str(tmp_path)]) == 0
    diffs = differences(json.loads((tmp_path / "benchmark.json").read_text()), committed, tol=BENCHMARK_TOLERANCE)
    assert not diffs, diffs[:10]
    assert (tmp_path / "benchmark.md").read_text() == (REALDATA / "benchmark.md").read_text()


def test_the_goal_line_is_the_largest_gap_of_the_committed_rows():
    doc = json.loads((REALDATA / "benchmark.json").read_text())
    gap = max(abs(r["methods"]["rank"]["auc"] - r["methods"]["gold"]["auc"]) for r in doc["mismatch"])
    assert doc["goal"]["largest_gap"] == gap and doc["goal"]["met"] == (gap <= doc["goal"]["auc_within"])
    assert f"**{gap:.4f}**" in (REALDATA / "benchmark.md").read_text()


def test_the_check_of_a_sequence_is_invariant_to_scaling_a_camera(tmp_path, capsys):
    """A projection matrix is homogeneous: house.003.P written as -1e6 P (the same camera; the sign flips which side
    is the front, and the reader orients it by the scene) gives every track the same score and verdict."""
    import shutil
    import numpy as np
    src = VGG / "model-house"
    assert main(["check", str(src), "--json"]) == 0
    ref = _strict(capsys.readouterr().out)
    dst = tmp_path / "model-house"
    shutil.copytree(src, dst)
    P = np.loadtxt(dst / "house.003.P")
    np.savetxt(dst / "house.003.P", -1e6 * P, fmt="%.17g")
    assert main(["check", str(dst), "--json"]) == 0
    got = _strict(capsys.readouterr().out)
    assert [(t["kind"], t["row"], t["consistent"], t["suspect_view"]) for t in got["tracks"]] == \
        [(t["kind"], t["row"], t["consistent"], t["suspect_view"]) for t in ref["tracks"]]
    a, b = np.array([t["score"] for t in got["tracks"]]), np.array([t["score"] for t in ref["tracks"]])
    # rtol 1e-6: the fitted noise model's EM stops where an iteration gains less than a tolerance, which rounding
    # moves by an iteration (seen: 1.7e-8 on the line tracks, whose few hundred statistics fit their own mixture)
    assert np.allclose(a, b, rtol=1e-6, atol=1e-12), np.max(np.abs(a - b) / np.maximum(b, 1e-300))


SEVERAL = [VGG / "corridor", ROOT / "data" / "colmap" / "model-house-opencv", VGG / "model-house"]


def _timeless(doc: dict) -> dict:
    """A dataset's JSON without its wall times (the only part two runs may differ in)."""
    return {**doc, "summary": {k: v for k, v in doc["summary"].items() if k not in ("seconds", "read_seconds")}}


def test_several_datasets_are_each_one_checked_alone_in_the_order_given(capsys):
    """``mvrank check A B C --json`` on two worker processes: one document per dataset, in the order given (not the
    order they finished), each what ``mvrank check A --json`` writes; progress on standard error."""
    assert main(["check", *map(str, SEVERAL), "--json", "--jobs", "2"]) == 0
    out = capsys.readouterr()
    doc = json.loads(out.out)
    assert [d["path"] for d in doc["datasets"]] == [str(p) for p in SEVERAL]
    assert out.err.count("flagged") == len(SEVERAL)
    for d, path in zip(doc["datasets"], SEVERAL):
        assert main(["check", str(path), "--json"]) == 0
        alone = json.loads(capsys.readouterr().out)
        assert _timeless({k: v for k, v in d.items() if k != "path"}) == _timeless(alone), path
    assert main(["check", *map(str, SEVERAL[:2]), "--top", "1"]) == 0
    text = capsys.readouterr().out
    assert text.index(f"== {SEVERAL[0]} ==") < text.index(f"== {SEVERAL[1]} ==")
    assert main(["check", *map(str, SEVERAL[:2]), "--fail-on-flag"]) == 1     # both have flagged tracks


@pytest.mark.parametrize("bad,needle", [
    (str(VGG / "nowhere"), "no such directory"),
    (str(ROOT / "docs"), "neither a VGG-layout dataset"),
    (str(VGG / "README.md"), "each must be a dataset directory"),
])
def test_several_datasets_one_unreadable_is_an_error_entry_and_the_others_are_reported(bad, needle, capsys):
    """The readable datasets are checked and reported as alone; the unreadable one is an entry with its error and
    a line on standard error; the status is 2 (some failed)."""
    good = str(VGG / "corridor")
    assert main(["check", good, bad, "--json"]) == 2
    out = capsys.readouterr()
    doc = json.loads(out.out)
    assert [d["path"] for d in doc["datasets"]] == [good, bad]
    assert needle in doc["datasets"][1]["error"] and set(doc["datasets"][1]) == {"path", "error"}
    assert out.err.count("mvrank: error:") == 1 and needle in out.err
    assert main(["check", good, "--json"]) == 0
    assert _timeless({k: v for k, v in doc["datasets"][0].items() if k != "path"}) == \
        _timeless(json.loads(capsys.readouterr().out))
    assert main(["check", bad, good]) == 2
    text = capsys.readouterr().out
    assert text.index(f"== {bad} ==\nerror: ") < text.index(f"== {good} ==")


@pytest.mark.parametrize("argv,needle", [
    ([str(VGG / "corridor"), str(VGG / "corridor") + "/"], "named twice"),
    ([str(VGG / "corridor"), str(VGG / "model-house"), "--write-filtered", "x"], "give one dataset"),
    ([str(VGG / "corridor"), str(VGG / "model-house"), "--tol", "0.1"], "--tol is for a single scene"),
])
def test_several_datasets_bad_input_is_one_line_before_any_work(argv, needle, capsys):
    assert main(["check", *argv]) == 2
    out = capsys.readouterr()
    assert out.out == "" and out.err.count("\n") == 1 and needle in out.err, out.err
