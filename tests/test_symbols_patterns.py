import pytest
import sympy as sp
from hypothesis import given, strategies as st

from theory.patterns import Pattern, PatternError, all_patterns
from theory.symbols import hat, line_coimage, point_image, rotation, symbol_info, translation

ints = st.integers(-50, 50)


@given(st.lists(ints, min_size=3, max_size=3), st.lists(ints, min_size=3, max_size=3))
def test_hat_is_the_cross_product(u, w):
    U, W = sp.Matrix(u), sp.Matrix(w)
    assert hat(U) * W == U.cross(W)
    assert hat(U).T == -hat(U)
    assert hat(U) * U == sp.zeros(3, 1)


def test_symbol_names_follow_the_contract():
    assert [s.name for s in point_image(2)] == ["x2_1", "x2_2", "x2_3"]
    assert [s.name for s in line_coimage(3, feature=2)] == ["l3_1_f2", "l3_2_f2", "l3_3_f2"]
    assert rotation(2)[0, 2].name == "R2_13" and translation(4)[1].name == "T4_2"
    info = symbol_info("x2_1_f3")
    assert (info.kind, info.view, info.feature, info.component) == ("point", 2, 3, "1")
    assert symbol_info("pi_4").kind == "plane" and symbol_info("R3_21").component == "21"
    with pytest.raises(ValueError):
        symbol_info("y2_1")


@pytest.mark.parametrize("text,bound,case1", [("ppp", 1, False), ("lpp", 2, True), ("lll", 1, False),
                                              ("pll", 1, False), ("llp+plane", 2, True), ("lp", 2, True)])
def test_pattern_bounds(text, bound, case1):
    P = Pattern.parse(text)
    assert P.rank_bound == bound and P.is_case1 == case1 and str(P) == text


@pytest.mark.parametrize("bad", ["p", "pxp", "", "ppp+plan", "pp+plane+plane", "p" * 10])
def test_bad_patterns_are_rejected(bad):
    with pytest.raises(PatternError):
        Pattern.parse(bad)


def test_all_patterns_counts():
    assert len(all_patterns(3)) == 8 and len(all_patterns(4, None)) == 32


@given(st.integers(1, 9), st.integers(1, 4), st.sampled_from([point_image, line_coimage]))
def test_symbol_names_round_trip(view, feature, make):
    """Every symbol of feature ``j`` in view ``i`` parses back to view ``i`` and feature ``j`` (1 when unsuffixed)."""
    for c, s in enumerate(make(view, feature), start=1):
        info = symbol_info(str(s))
        assert (info.view, info.feature, info.component) == (view, feature, str(c))
