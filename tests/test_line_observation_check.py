"""The test of one observation on line tracks (``mvrank check``'s default for lines as for points): the false-alarm
rate on simulated sequences at every number of views, a moved segment named with its view, each record against
its definition, and a re-check at an earlier run's line noise model."""
import json

import numpy as np
import pytest

from mvrank.cli import main
from numeric.measured import synthetic_dataset as sd
from numeric.measured.observation_check import records

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("k", [3, 4, 6, 12])
def test_line_tracks_hold_the_false_alarm_rate_at_every_length(k):
    """Segments with Gaussian end-point noise of 0.5 px: the fitted model flags at most 1 % plus three standard
    errors of the line tracks, and its sigma is the noise's."""
    ds = sd.sequence(seed=40 + k, m=k, n_points=10, n_lines=2000, sigma_px=0.5)
    recs, summary, _ = records(ds, "line", 0.01)
    rate = np.mean([not r["consistent"] for r in recs])
    assert len(recs) == 2000 and rate <= 0.01 + 3 * np.sqrt(0.01 * 0.99 / len(recs)), rate
    assert abs(summary["sigma_px"] / 0.5 - 1) < 0.05, summary["sigma_px"]


def test_a_moved_segment_is_flagged_and_its_view_named():
    """Twenty segments of view 2 moved 6 px across their line (sigma 0.3 px, 6 views): each track flagged, view 2
    its suspect, and consistent without it; the records hold their definitions (the track's p is the Bonferroni
    bound of its observations', the score its -log10, the residual the length of the end points' correction)."""
    ds = sd.sequence(seed=5, m=6, n_points=10, n_lines=300, sigma_px=0.3)
    moved = np.arange(20)
    for j in moved:
        s = ds.segments[2][ds.line_tracks[j, 2]]
        d = s[2:] - s[:2]
        normal = np.array([-d[1], d[0]]) / np.hypot(*d)
        s[:2] += 6 * normal
        s[2:] += 6 * normal
    recs, summary, _ = records(ds, "line", 0.01)
    by_row = {r["row"]: r for r in recs}
    for j in moved:
        r = by_row[int(j)]
        assert not r["consistent"] and r["suspect_view"] == 2 and r["consistent_without_suspect"], r["p"]
        assert r["residual_px"][r["views"].index(2)] > 3
    others = [r for r in recs if r["row"] >= len(moved)]
    assert np.mean([not r["consistent"] for r in others]) <= 0.03
    for r in recs:
        n_o = sum(x > 0 for x in r["w_dof"])
        assert np.isclose(r["p"], min(1.0, n_o * min(r["p_obs"])), rtol=1e-9, atol=1e-300)
        if r["p"] > 1e-300:
            assert np.isclose(r["score"], -np.log10(r["p"]), rtol=1e-9, atol=1e-12)
        assert r["image_ids"] == [-1] * len(r["views"]) and r["dof"] == 2 * len(r["views"]) - 4
        assert r["point2D_idx"] == [int(ds.line_tracks[r["row"], v]) for v in r["views"]]


def test_a_re_check_takes_the_line_noise_model_of_the_earlier_run(tmp_path, capsys):
    """--noise-from carries the line tracks' noise model as the points': the same document at the model it
    recorded; at twice its sigma fewer line tracks flagged, the points untouched."""
    seq = str(ROOT / "data" / "vgg" / "merton-college-1")
    assert main(["check", seq, "--json"]) == 0
    first = json.loads(capsys.readouterr().out)
    assert first["summary"]["lines"]["test"] == "observation" and first["summary"]["lines"]["flagged"] > 0
    (tmp_path / "first.json").write_text(json.dumps(first))
    assert main(["check", seq, "--json", "--noise-from", str(tmp_path / "first.json")]) == 0
    again = json.loads(capsys.readouterr().out)
    assert [t["consistent"] for t in again["tracks"]] == [t["consistent"] for t in first["tracks"]]
    assert again["summary"]["lines"]["sigma_source"] == "given"
    first["summary"]["lines"]["noise_model"]["sigma_px"] *= 2
    (tmp_path / "wider.json").write_text(json.dumps(first))
    assert main(["check", seq, "--json", "--noise-from", str(tmp_path / "wider.json")]) == 0
    wider = json.loads(capsys.readouterr().out)
    assert wider["summary"]["lines"]["flagged"] < again["summary"]["lines"]["flagged"]
    assert wider["summary"]["points"]["flagged"] == again["summary"]["points"]["flagged"]
