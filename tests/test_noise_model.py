"""The noise model per image and segment length (numeric/measured/noise_model.py, ``mvrank check --noise image``)."""
import json
from pathlib import Path

import numpy as np
import pytest

from numeric.measured.noise_model import weighted
from numeric.measured.synthetic_dataset import sequence
from numeric.measured.track_check import check_dataset, groups, statistic

ROOT = Path(__file__).resolve().parents[1]
REALDATA = ROOT / "docs" / "realdata"


def test_weighting_keeps_every_ray_and_scales_the_statistic():
    """u / w with K scaled by diag(1/w, 1/w, 1): the same calibrated rays; a constant w = c divides chi^2 by c^2."""
    ds = sequence(seed=3, m=5, n_points=40, n_lines=6, sigma_px=0.5)
    for kind in ("point", "line"):
        g = groups(ds, kind)[0]
        w = np.full(g.views.shape, 2.5)
        meas, V = weighted(g.meas, g.V, w)
        if kind == "point":
            x0 = (g.V.Kinv @ np.concatenate([g.meas, np.ones(g.meas.shape[:-1] + (1,))], -1)[..., None])[..., 0]
            x1 = (V.Kinv @ np.concatenate([meas, np.ones(meas.shape[:-1] + (1,))], -1)[..., None])[..., 0]
            assert np.abs(x0 - x1).max() < 1e-14
        c0, _ = statistic(kind, g.meas, g.V)
        c1, _ = statistic(kind, meas, V)
        # points: exact up to rounding; lines: the rows of M_l are rescaled, to which the first-order statistic is
        # invariant only to first order (measured: 2e-6 relative at 0.5 px)
        assert np.allclose(c1, c0 / 2.5 ** 2, rtol=1e-9 if kind == "point" else 1e-4)


def test_the_image_model_recovers_per_image_noise_and_the_nominal_rate():
    """Point tracks with noise 0.5, 0.7, 1, 1.4 and 2 px in five views: one sigma flags more than twice the nominal
    1 % (the noisy views dominate); the fitted image scales recover the ratios (to 15 %) and the flagged share
    returns to within 1 point of the nominal rate. (With a 16-fold spread the two quietest views carry most of
    each fit and their residuals say little: 0.25 and 0.5 come out 0.38 and 0.42, measured.)"""
    ds = sequence(seed=5, m=5, n_points=2000, n_lines=0, sigma_px=0.0)
    rng = np.random.default_rng(5)
    levels = np.array([0.5, 0.7, 1.0, 1.4, 2.0])
    for v in range(5):
        ds.corners[v] = ds.corners[v] + levels[v] * rng.normal(size=ds.corners[v].shape)
    flat = check_dataset(ds, noise="uniform")["summary"]["points"]
    fit = check_dataset(ds, noise="image")["summary"]["points"]
    assert flat["flagged"] / flat["tested"] > 0.025                  # measured 3.45 % (image model: 1.55 %)
    s = np.array(fit["image_scales"])
    ratio = s / s[2]
    assert np.allclose(ratio, levels / levels[2], rtol=0.15), ratio
    assert abs(fit["flagged"] / fit["tested"] - 0.01) < 0.01, fit


def _tool():
    from .tools import tool
    return tool("noise_models")


def test_the_uniform_rows_reproduce_the_committed_benchmark():
    """With every weight 1 the table's benchmark columns are the benchmark's own numbers (docs/realdata/benchmark.json,
    the same seeds): the reweighting plumbing adds nothing."""
    doc = json.loads((REALDATA / "noise-models.json").read_text())
    bench = {(r["dataset"], r["kind"], r["mismatch"]): r for r in json.loads((REALDATA / "benchmark.json").read_text())["mismatch"]}
    n = 0
    for r in doc["rows"]:
        if r["noise"] != "uniform":
            continue
        for how, b in r["benchmark"].items():
            ref = bench[(r["dataset"], r["kind"], how)]
            assert b["false_alarm"] == pytest.approx(ref["rank_nominal"]["false_alarm"], abs=1e-12)
            assert b["auc_rank"] == pytest.approx(ref["methods"]["rank"]["auc"], abs=1e-9)
            assert b["auc_gold"] == pytest.approx(ref["methods"]["gold"]["auc"], abs=1e-9)
            n += 1
    assert n == 12


def test_the_noise_model_table_is_current():
    """Recomputed (6 s). Rendered from its JSON; counts exact; shares and AUCs to 1e-9 (float64 statistics of
    exact pixel data: a flip needs a track within ~1e-9 relative of its threshold)."""
    tool = _tool()
    got, doc = tool.compute(), json.loads((REALDATA / "noise-models.json").read_text())
    assert (REALDATA / "noise-models.md").read_text() == tool.to_markdown(doc)
    for a, b in zip(got["rows"], doc["rows"]):
        assert (a["dataset"], a["kind"], a["noise"], a["tracks"]) == (b["dataset"], b["kind"], b["noise"], b["tracks"])
        assert a["flagged"] == pytest.approx(b["flagged"], abs=1e-9)
        for how in a["benchmark"]:
            for key in ("false_alarm", "auc_rank", "auc_gold"):
                assert a["benchmark"][how][key] == pytest.approx(b["benchmark"][how][key], abs=1e-9)
