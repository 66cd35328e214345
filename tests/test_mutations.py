"""The checks can fail: break the mathematics on purpose and watch the recorded verdicts stop matching."""
import sympy as sp

import theory.classical as classical
import theory.matrices as matrices
from theory.checks import minors_checks, ranks_checks
from theory.registry import CLAIMS, load_all

load_all()


def _run(cid, name):
    return next(ch for ch in CLAIMS[cid].checks if ch.name == name).run()


def test_non_skew_hat_breaks_theorem1(monkeypatch):
    good_hat = matrices.hat

    def bad_hat(u):
        H = good_hat(u)
        H[0, 1] = -H[0, 1]
        return H
    monkeypatch.setattr(matrices, "hat", bad_hat)
    assert _run("C25", "generic-rank-exact").verdict == "fails"


def test_transposed_rotation_in_M_breaks_theorem1(monkeypatch):
    orig = matrices.multiple_view_matrix

    def transposed(D1, Dperps, cams, plane=None):
        return orig(D1, Dperps, {i: matrices.Camera(c.R.T, c.T) for i, c in cams.items()}, plane)
    monkeypatch.setattr(matrices, "multiple_view_matrix", transposed)
    assert _run("C25", "generic-rank-exact").verdict == "fails"


def test_transposed_fundamental_matrix_loses_the_bilinear_names(monkeypatch):
    orig = classical.fundamental_matrix
    monkeypatch.setattr(classical, "fundamental_matrix", lambda a, b: orig(a, b).T)
    minors_checks.classified.cache_clear()
    try:
        assert _run("C06", "within-block-minors").verdict == "fails"
    finally:
        minors_checks.classified.cache_clear()


def test_wrong_rank_bound_is_caught(monkeypatch):
    from theory.patterns import Pattern
    monkeypatch.setattr(Pattern, "rank_bound", property(lambda self: 1))
    assert _run("C25", "generic-rank-exact").verdict == "fails"
