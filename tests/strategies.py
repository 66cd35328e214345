"""Hypothesis strategies that build exact scenes from small integers, so failures shrink to small exact examples."""
import sympy as sp
from hypothesis import strategies as st

from theory.scenes import Scene, quaternion_rotation
from theory.symbols import Camera

small = st.integers(-6, 6)
vec3 = st.tuples(small, small, small).map(lambda t: sp.Matrix(t))
nonzero3 = vec3.filter(any)
quaternion = st.tuples(small, small, small, small).filter(any)


@st.composite
def cameras(draw, m):
    """Cameras 2..m with rotations from integer quaternions and integer translations."""
    return {i: Camera(quaternion_rotation(*draw(quaternion)), draw(vec3)) for i in range(2, m + 1)}


@st.composite
def collinear_centre_scene(draw, m, point_on_line=True):
    """Centres ``t_i d`` on one line through ``o_1``; the point ``s d`` on it (or anywhere off it)."""
    d = draw(nonzero3)
    cams = {}
    for i in range(2, m + 1):
        R = quaternion_rotation(*draw(quaternion))
        t = draw(st.integers(-5, 5).filter(bool))
        cams[i] = Camera(R, -R * (t * d))
    if point_on_line:
        s = draw(st.integers(-7, 7).filter(lambda s: s != 0))
        X = sp.Matrix(list(s * d) + [1])
    else:
        X = sp.Matrix(list(draw(vec3)) + [1])
    return Scene(cams, X, sp.Matrix(list(draw(vec3)) + [1]))
