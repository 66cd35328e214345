"""docs/realdata/verification.json (tools/bench_verification.py): its summary is what its rows say, and the rows of
the smallest real model are what the code computes now (within two tracks: a score at the 99th-percentile threshold
may fall on either side of it on another machine)."""
import json
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "realdata" / "verification.json"
REAL = ROOT.parent / "shared" / "data" / "colmap-real"


def _doc():
    return json.loads(DOC.read_text())


def _bench():
    sys.path.insert(0, str(ROOT / "tools"))
    import bench_verification
    return bench_verification


def test_the_goal_lines_are_computed_from_the_rows():
    doc, bench = _doc(), _bench()
    assert doc["goal"]["detection_at_least_anchors_every_bin"] == bench._goal_detection(doc["rows"])
    w = [r["methods"]["w-test"] for r in doc["rows"]]
    assert doc["goal"]["untouched_flagged_worst"] == max(x["untouched_flagged_at_default"] for x in w)
    assert doc["goal"]["suspect_right_worst"] == min(x["suspect_right"] for x in w)
    for r in doc["rows"]:
        assert set(r["methods"]) == set(bench.METHODS)
        for rec in r["methods"].values():
            planted = sum(b["planted"] for b in rec["by_length"].values() if b)
            assert planted == r["planted"]                         # the bins partition the planted tracks
            assert np.isclose(rec["detection_at_1pct"],
                              sum(b["planted"] * b["detection"] for b in rec["by_length"].values() if b) / planted)


@pytest.mark.skipif(not (REAL / "ding").is_dir(), reason="the real COLMAP models of shared/data are not beside the "
                    "checkout")
def test_the_smallest_real_models_rows_are_recomputed():
    import pycolmap
    doc, bench = _doc(), _bench()
    pycolmap.logging.minloglevel = 2
    index = doc["config"]["models"].index("ding")
    r = pycolmap.Reconstruction(str(REAL / "ding"))
    for how in ("nearest", "random"):
        want = next(x for x in doc["rows"] if x["model"] == "ding" and x["protocol"] == how)
        got, _ = bench.run_one(r, "ding", how, doc["config"]["seed"], index)
        assert (got["tracks"], got["planted"]) == (want["tracks"], want["planted"])
        tol = 2 / want["planted"] + 1e-12
        for m in bench.METHODS:
            a, b = got["methods"][m], want["methods"][m]
            assert abs(a["detection_at_1pct"] - b["detection_at_1pct"]) <= tol, (how, m)
            assert abs(a["planted_flagged_at_default"] - b["planted_flagged_at_default"]) <= tol, (how, m)
            untouched = want["tracks"] - want["planted"]
            assert abs(a["untouched_flagged_at_default"] - b["untouched_flagged_at_default"]) <= 2 / untouched + 1e-12


def test_the_mixtures_bounds_are_the_ones_the_sweep_chooses():
    """docs/realdata/verification-sweep.json: its summary is its rows' worst and mean per bound, its choice is the
    rule applied to that summary, and residual_mixture's defaults are that choice."""
    import inspect

    from numeric.measured import residual_mixture
    bench = _bench()
    doc = json.loads((ROOT / "docs" / "realdata" / "verification-sweep.json").read_text())
    inf = (lambda x: np.inf if x is None else x)                   # strict JSON writes no bound as null
    assert len(doc["summary"]) == len(bench.SWEEP)
    for i, x in enumerate(doc["summary"]):
        at = [r for r in doc["rows"] if r["bound"] == i]
        assert len(at) == len(doc["config"]["models"]) * 2
        assert x["untouched_flagged_worst"] == max(r["untouched_flagged"] for r in at)
        assert np.isclose(x["planted_flagged_mean"], np.mean([r["planted_flagged"] for r in at]))
        assert x["simulated_false_alarm_worst"] == max(x["simulated_false_alarm"].values())
    summary = [{**x, "max_scale": inf(x["max_scale"])} for x in doc["summary"]]
    c = bench.chosen(summary)
    assert {**doc["chosen"], "max_scale": inf(doc["chosen"]["max_scale"])} == c
    defaults = inspect.signature(residual_mixture.fit).parameters
    assert c == {"mode": "bad class" if defaults["outliers"].default else "truncated",
                 "max_scale": defaults["max_scale"].default, "tail_cut": defaults["tail_cut"].default}
