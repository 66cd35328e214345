"""The checks can fail: break the mathematics on purpose (in process) and watch the verdicts stop matching.

The full mutation run over the definitions is ``python tools/mutation.py`` (textual mutants, each in a copy of the
tree); these are the quick in-process ones.
"""
import theory.classical as classical
import theory.classify as classify
import theory.matrices as matrices
from claims import load_all

CLAIMS = load_all()


def _run(cid, name):
    return next(ch for ch in CLAIMS[cid].checks if ch.name == name).run()


def test_non_skew_hat_breaks_theorem1(monkeypatch):
    good_hat = matrices.hat

    def bad_hat(u):
        H = good_hat(u)
        H[0, 1] = -H[0, 1]
        return H
    monkeypatch.setattr(matrices, "hat", bad_hat)
    assert _run("C25", "generic-rank").verdict == "fails"


def test_transposed_rotation_in_M_breaks_theorem1(monkeypatch):
    orig = matrices.multiple_view_matrix

    def transposed(D1, Dperps, cams, plane=None):
        return orig(D1, Dperps, {i: matrices.Camera(c.R.T, c.T) for i, c in cams.items()}, plane)
    monkeypatch.setattr(matrices, "multiple_view_matrix", transposed)
    assert _run("C25", "generic-rank").verdict == "fails"


def test_transposed_fundamental_matrix_loses_the_bilinear_names(monkeypatch):
    orig = classical.fundamental_matrix
    monkeypatch.setattr(classical, "fundamental_matrix", lambda a, b: orig(a, b).T)
    classify.classified.cache_clear()
    try:
        assert _run("C06", "within-block-minors").verdict == "fails"
    finally:
        classify.classified.cache_clear()


def test_wrong_rank_bound_is_caught(monkeypatch):
    from theory.patterns import Pattern
    monkeypatch.setattr(Pattern, "rank_bound", property(lambda self: 1))
    assert _run("C25", "generic-rank").verdict == "fails"


def test_global_sign_of_hat_is_an_invariance_not_a_bug(monkeypatch):
    """hat -> -hat multiplies the rows of every D_i^perp = hat(x_i) by -1 (and hat(l_1) = D_1 by -1): no rank changes
    and every minor changes at most by a sign. So only a non-skew 'hat' (above) can be caught by the ranks."""
    good_hat = matrices.hat
    monkeypatch.setattr(matrices, "hat", lambda u: -good_hat(u))
    assert _run("C25", "generic-rank").verdict == "holds-generic"
    from theory.matrices import symbolic_instance
    from theory.minors import minors, normalize, polynomial_ring
    from theory.patterns import Pattern
    P = Pattern.parse("lpp")
    flipped = symbolic_instance(P)
    monkeypatch.setattr(matrices, "hat", good_hat)
    M = symbolic_instance(P)
    Rg = polynomial_ring(M.free_symbols)
    assert flipped != M
    assert [normalize(x.poly) for x in minors(flipped, 3, 3, Rg)] == [normalize(x.poly) for x in minors(M, 3, 3, Rg)]


def test_every_mutant_of_the_mutation_run_still_applies():
    """Each textual mutant of ``tools/mutation.py`` names a change that occurs exactly once in its file and changes
    it, so a refactor that moves the code is seen here, not as an 'invalid' row of the next mutation report."""
    import importlib.util
    import sys
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    spec = importlib.util.spec_from_file_location("mutation", root / "tools" / "mutation.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules["mutation"] = mod   # its dataclasses look their module up
    spec.loader.exec_module(mod)
    mutants = mod.CATALOGUE + mod.DECIDERS
    assert len({mu.id for mu in mutants}) == len(mutants)
    for mu in mutants:
        assert (root / mu.path).read_text().count(mu.old) == 1 and mu.old != mu.new, mu.id
