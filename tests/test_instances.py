"""Instances of (50) at exact scenes: the rank bounds of Theorem 1 and the minors' vanishing."""

import pytest
import sympy as sp
from hypothesis import given, strategies as st

from theory.classify import classified
from theory.matrices import pattern_matrix
from theory.patterns import Pattern, all_patterns
from theory.ranks import exact_rank
from theory.scenes import quaternion_rotation, random_scene

seeds = st.integers(0, 10**6)


@given(st.tuples(*[st.integers(-7, 7)] * 4).filter(any))
def test_quaternion_rotations_are_exactly_orthogonal(q):
    R = quaternion_rotation(*q)
    assert R.T * R == sp.eye(3) and R.det() == 1


@given(seeds, st.integers(2, 4), st.booleans())
def test_rank_within_theorem1_bounds_at_random_scenes(seed, m, plane):
    sc = random_scene(m, seed, plane=plane)
    for P in all_patterns(m, plane):
        r = exact_rank(pattern_matrix(P, sc.features(P), sc.cams, sc.plane))
        assert P.rank_lower_bound <= r <= P.rank_bound, (str(P), seed, r)


@pytest.mark.parametrize("pattern", ["ppp", "lpp", "lll", "pll", "plp", "ppl", "llp", "ppp+plane", "lll+plane"])
def test_minors_vanish_on_images_of_a_scene_and_not_on_unrelated_images(pattern):
    P = Pattern.parse(pattern)
    cs = classified(pattern)
    sc = random_scene(3, 31, plane=P.plane)
    other = random_scene(3, 32, plane=P.plane)
    vals = sc.symbol_values(P)
    unrelated = dict(vals)
    for k, v in other.symbol_values(P).items():
        if k[0] in "xl":
            unrelated[k] = v
    ring = cs[0].minor.poly.ring
    gens = [str(g) for g in ring.gens]

    def ev(p, d):
        return sum(sp.Rational(int(c)) * sp.prod([sp.Rational(d[g]) ** e for g, e in zip(gens, mon)])
                   for mon, c in p.terms())
    assert all(ev(c.minor.poly, vals) == 0 for c in cs)
    assert any(ev(c.minor.poly, unrelated) != 0 for c in cs)


def test_coplanar_instance_is_linear_in_each_of_its_eight_images():
    """(49) for m = 2 is 2x2, so it has one 2x2 minor; with symbolic cameras it is of degree 1 in each of the four
    point images of each view (C24's sharper statement, computed symbolically here; distinct features must get
    distinct symbols, or the virtual lines vanish)."""
    from theory.tables import InstanceSpec, build_instance
    rec = build_instance(InstanceSpec(2, "coplanar"))["record"]
    assert rec["shape"] == [2, 2] and rec["counts"]["minors"] == 1
    assert rec["minors"][0]["feature_degrees"] == {f"x{i}{s}": 1 for i in (1, 2) for s in ("", "_f2", "_f3", "_f4")}
