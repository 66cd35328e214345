"""The test of one observation (numeric/measured/snooping.py) against its definitions: the closed form is the dense
formula, w_o is the drop of the track's statistic when o is left out, w_o is chi^2 with d_o degrees under the noise
model, the Bonferroni bound holds the false-alarm rate at every track length; the scale mixture's EM recovers a
known mixture; planting moves exactly the observations it reports; a Reconstruction in memory reads as its folder."""
import numpy as np
import pytest
from scipy.special import gammaincc

from numeric.measured import synthetic_tracks as st
from numeric.measured.residual_mixture import ScaleMixture, fit
from numeric.measured.snooping import bonferroni, dense_snooping, line_snooping, point_snooping, point_tests
from numeric.measured.track_scores import linearised, point_linearisation, rank_lines, rank_points


def _dense_points(u, V):
    return dense_snooping(*linearised(*point_linearisation(u, V), 1), 2)


@pytest.mark.parametrize("k", [3, 5, 20])
def test_closed_form_is_the_dense_formula_and_sums_to_the_track_statistic(k):
    u, V, _ = st.tracks(40 + k, 300, k, "point", 1.0)
    w, d = point_snooping(u, V, passes=1)
    w2, d2, chi = _dense_points(u, V)
    c, dof = rank_points(u, V)
    assert (d == d2).all() and (d == 2).all()
    assert np.max(np.abs(w - w2)) <= 1e-9 * np.max(w2)
    assert np.max(np.abs(chi - c) / c) < 1e-9                      # the dense chi^2 is the rank statistic
    assert (w <= c[:, None] * (1 + 1e-9)).all()                    # a drop is at most the whole


@pytest.mark.parametrize("kind,k,tol", [("point", 4, 1e-2), ("point", 9, 1e-2), ("line", 5, 5e-2)])
def test_w_is_the_drop_of_the_statistic_when_the_observation_is_left_out(kind, k, tol):
    """To first order chi^2 - chi^2(without o) = w_o; at 0.5 px the nonlinearity leaves a relative ``tol`` at most
    in 95 % of the observations (the drop is recomputed at the data, the linearisation point moves; for lines
    leaving out view 0 also moves the reference that carries L, hence the larger tolerance)."""
    meas, V, _ = st.tracks(7 + k, 400, k, kind, 0.5)
    stat = rank_points if kind == "point" else rank_lines
    w, _ = point_snooping(meas, V, passes=1) if kind == "point" else line_snooping(meas, V)
    c, _ = stat(meas, V)
    loo = np.stack([stat(meas[:, [v for v in range(k) if v != j]], V.without(j))[0] for j in range(k)], 1)
    rel = np.abs((c[:, None] - loo) - w) / np.maximum(w, 1.0)
    assert np.quantile(rel, 0.95) < tol, np.quantile(rel, 0.95)


def test_a_point_in_two_views_has_one_test_the_whole_track():
    u, V, _ = st.tracks(3, 200, 2, "point", 1.0)
    w, d, c3, _ = point_tests(u, V)
    assert (d == 1).all() and np.allclose(w, c3[:, None])
    w, d = point_snooping(u, V, passes=1)
    c, dof = rank_points(u, V)
    assert dof == 1 and (d == 1).all() and np.allclose(w, c[:, None])
    lp = np.log(gammaincc(0.5, w / 2))
    assert np.allclose(bonferroni(lp, d, dof), lp[:, 0])            # counted once, not twice


@pytest.mark.parametrize("k,n", [(3, 20000), (6, 20000), (12, 10000), (40, 4000), (120, 1500)])
def test_each_w_is_chi2_with_two_degrees_and_the_bonferroni_bound_holds_at_every_length(k, n):
    """Under the noise model (1 px Gaussian) the mean of w_o is d_o = 2 and the track's largest w against
    min(1, k min p_o) flags at most alpha, within three standard errors (and not less than alpha / 2: the bound is
    not vacuous)."""
    u, V, _ = st.tracks(900 + k, n, k, "point", 1.0)
    w, d = point_snooping(u, V)
    assert abs(w.mean() - 2) < 4 * np.sqrt(4 / w.size * (1 + 2 * k / n))
    lp = bonferroni(np.log(gammaincc(d / 2, w / 2)), d, 2 * k - 3)
    for alpha in (0.01, 0.05):
        rate = np.mean(lp < np.log(alpha))
        se = np.sqrt(alpha * (1 - alpha) / n)
        assert alpha / 2 <= rate <= alpha + 3 * se, (alpha, rate)


@pytest.mark.parametrize("k", [2, 4, 12])
def test_the_iterated_correction_is_the_maximum_likelihood_fit(k):
    """Two passes of the linearisation (Kanatani's iterated Sampson correction; POINT_PASSES) give the correction of the
    maximum-likelihood triangulation: |delta|^2 = the gold standard's chi^2 and each |delta_o| its reprojection
    error, at 2 px noise; pass 1 is rank_points."""
    from numeric.measured.track_scores import gold_points
    u, V, _ = st.tracks(60 + k, 400, k, "point", 2.0)
    gold, X = gold_points(u, V)
    P = V.P
    q = (P[..., :3] @ X[:, None, :, None])[..., 0] + P[..., 3]
    e = np.linalg.norm(q[..., :2] / q[..., 2:] - u, axis=-1)
    _, _, c3, delta = point_tests(u, V)
    assert np.quantile(np.abs(c3 / gold - 1), 0.99) < 1e-5
    assert np.quantile(np.abs(np.linalg.norm(delta, axis=-1) - e), 0.99) < 1e-4
    _, _, c1, _ = point_tests(u, V, passes=1)
    assert np.allclose(c1, rank_points(u, V)[0], rtol=1e-9)


def test_the_largest_w_names_a_planted_observation():
    u, V, _ = st.tracks(11, 500, 8, "point", 0.5)
    rng = np.random.default_rng(0)
    j = rng.integers(0, 8, len(u))
    u[np.arange(len(u)), j] += rng.normal(size=(len(u), 2)) * 0 + 8.0        # 8 px in both coordinates
    w, _ = point_snooping(u, V)
    assert np.mean(np.argmax(w, axis=1) == j) >= 0.99


def test_em_recovers_a_known_truncated_mixture():
    rng = np.random.default_rng(5)
    weights, scales = np.array([0.5, 0.35, 0.15]), np.array([0.4, 1.5, 6.0])
    comp = rng.choice(3, 200000, p=weights)
    z = scales[comp] * rng.chisquare(2, len(comp))
    m = fit(z, tail_cut=0.01, max_scale=np.inf)
    assert np.allclose(m.weights, weights, atol=0.05) and np.allclose(m.scales, scales, rtol=0.15)
    for q in (0.9, 0.99, 0.999):            # the extrapolated tail is the sample's, within 3 standard errors
        x = np.quantile(z, q)
        rel_se = np.sqrt(q / (len(z) * (1 - q)))
        assert abs(np.exp(m.logsf(np.array([x]), np.array([2]))[0]) / (1 - q) - 1) < 0.1 + 3 * rel_se
    capped = fit(z, tail_cut=0.01, max_scale=3.0)
    assert max(capped.scales) <= 3.0 + 1e-12


@pytest.mark.parametrize("k,n", [(3, 20000), (12, 8000), (40, 3000), (100, 1200)])
def test_the_fitted_mixture_holds_the_false_alarm_rate_at_every_length(k, n):
    """Tracks without a bad observation whose noise is a known scale mixture (each observation's own scale): the
    default fit (bounded noise scales beside the class of bad observations) flags at most 1 % plus three standard
    errors at every number of views, and gives the bad class little weight (the noise's own widest scale is the
    bound, so the class takes a little of its tail). A fit truncated at the 95th percentile instead breaks the rate
    at 100 views (docs/realdata/verification-sweep.md)."""
    rng = np.random.default_rng(k)
    weights, scales = np.array([0.45, 0.4, 0.15]), np.array([0.4, 1.5, 6.0])
    u, V, _ = st.tracks(300 + k, n, k, "point", 0.0)
    u = u + rng.normal(size=u.shape) * np.sqrt(scales[rng.choice(3, (n, k), p=weights)])[..., None]
    w, d, _, _ = point_tests(u, V)
    m = fit(w[d == 2].ravel())
    rate = np.mean(bonferroni(m.logsf(w, d), d, 2 * k - 3) < np.log(0.01))
    assert 0.01 / 3 <= rate <= 0.01 + 3 * np.sqrt(0.01 * 0.99 / n), rate
    assert m.outliers[0] < 0.01


def test_mixture_survival_is_its_definition_at_every_degree():
    m = ScaleMixture((0.7, 0.3), (1.0, 4.0))
    z = np.array([0.5, 3.0, 40.0])
    for d in (1, 2, 3):
        want = sum(p * gammaincc(d / 2, z / (2 * s)) for p, s in zip(m.weights, m.scales))
        assert np.allclose(np.exp(m.logsf(z, np.full(3, d))), want, rtol=1e-12)
    assert (m.logsf(z, np.zeros(3, int)) == 0).all()
    assert ScaleMixture.from_json(m.to_json()) == m


def _synthetic_reconstruction(tmp_path):
    import pycolmap

    from numeric.measured import synthetic_colmap as sc
    from numeric.measured.colmap_model import write_colmap
    ds, _ = sc.scene("SIMPLE_RADIAL", m=6, n=300, sigma_px=0.5, seed=3)
    write_colmap(ds, tmp_path, binary=True)
    return pycolmap.Reconstruction(str(tmp_path))


def test_planting_moves_one_observation_per_track_to_the_keypoint_it_names(tmp_path):
    from numeric.measured import planting
    r = _synthetic_reconstruction(tmp_path)
    pid, iid, idx = planting.observations(r)
    for how in planting.PROTOCOLS:
        out, p = planting.plant(r, how, 0.02, np.random.default_rng(1))
        assert len(p.point_ids) == round(0.02 * len(pid)) and len(set(p.point_ids.tolist())) == len(p.point_ids)
        for q, i, j, s in zip(p.point_ids, p.image_ids, p.point2D_idx, p.shift_px):
            before = np.array([x.xy for x in r.images[int(i)].points2D])
            after = np.array([x.xy for x in out.images[int(i)].points2D])
            moved = np.flatnonzero(np.any(before != after, axis=1))
            assert moved.tolist() == [int(j)] or int(j) in moved
            d = np.linalg.norm(before - before[j], axis=1)
            assert s >= planting.MIN_SHIFT_PX and np.isclose(np.linalg.norm(after[j] - before[j]), s)
            if how == "nearest":
                assert np.isclose(s, d[d >= planting.MIN_SHIFT_PX].min())
        changed = sum(int(np.any(np.array([x.xy for x in r.images[i].points2D]) !=
                                 np.array([x.xy for x in out.images[i].points2D]), axis=1).sum()) for i in r.images)
        assert changed == len(p.point_ids)                           # nothing else moved


def test_a_reconstruction_in_memory_reads_as_its_folder(tmp_path):
    from numeric.measured.colmap_model import from_reconstruction, read_colmap
    r = _synthetic_reconstruction(tmp_path)
    a, b = read_colmap(tmp_path), from_reconstruction(r, tmp_path.name, str(tmp_path))
    assert (a.point_tracks == b.point_tracks).all() and (a.point_ids == b.point_ids).all()
    assert all(np.array_equal(x, y) for x, y in zip(a.corners, b.corners)) and a.notes == b.notes


def test_refit_filter_scores_a_planted_observation_by_its_error(tmp_path):
    from numeric.measured import anchors, planting
    from numeric.measured.colmap_model import from_reconstruction
    r = _synthetic_reconstruction(tmp_path)
    out, p = planting.plant(r, "random", 0.02, np.random.default_rng(2))
    rec = anchors.refit_residuals(from_reconstruction(out, "planted"))
    pos = np.isin(rec["ids"], p.point_ids)
    assert np.quantile(rec["score"][~pos], 0.99) < anchors.FILTER_PX      # 0.5 px noise: under the filter
    assert np.mean(rec["score"][pos] > anchors.FILTER_PX) >= 0.9
