"""Features, cameras and the symbol-name contract.

Names are read by other tools (the JSON tables), so they are fixed:

* point image in view ``i``: ``x{i}_1, x{i}_2, x{i}_3``; line coimage ``l{i}_1 .. l{i}_3``;
* camera ``i``: ``R{i}_{r}{c}`` and ``T{i}_{r}`` (``Pi_1 = [I, 0]``, eq. (15));
* plane ``pi = [pi^1, pi^2]``: ``pi_1 .. pi_4`` (eq. (42));
* the ``j``-th feature (``j >= 2``) of one kind in one view: ``_f{j}`` appended.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

import sympy as sp

_NAME = re.compile(
    r"^(?:(?P<img>[xl])(?P<iv>\d+)_(?P<ic>[123])|R(?P<rv>\d+)_(?P<rr>[123])(?P<rc>[123])"
    r"|T(?P<tv>\d+)_(?P<tc>[123])|pi_(?P<pc>[1234]))(?:_f(?P<f>\d+))?$"
)


def hat(u) -> sp.Matrix:
    """The cross-product matrix: ``hat(u) @ w == u x w`` (Section 2, before eq. (6))."""
    u = sp.Matrix(u)
    return sp.Matrix([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])


def _suffix(feature: int) -> str:
    if feature < 1:
        raise ValueError(f"feature index must be >= 1, got {feature}")
    return "" if feature == 1 else f"_f{feature}"


def point_image(view: int, feature: int = 1) -> sp.Matrix:
    """Symbolic image ``x_i`` of a point in view ``i`` (eq. (8)), a 3-vector."""
    return sp.Matrix([sp.Symbol(f"x{view}_{c}{_suffix(feature)}") for c in (1, 2, 3)])


def line_coimage(view: int, feature: int = 1) -> sp.Matrix:
    """Symbolic coimage ``l_i`` of a line in view ``i`` (eq. (9)), a 3-vector."""
    return sp.Matrix([sp.Symbol(f"l{view}_{c}{_suffix(feature)}") for c in (1, 2, 3)])


def rotation(view: int) -> sp.Matrix:
    """Symbolic ``R_i``: the first three columns of ``Pi_i`` (eq. (15)); invertible, not necessarily orthogonal."""
    return sp.Matrix(3, 3, lambda r, c: sp.Symbol(f"R{view}_{r + 1}{c + 1}"))


def translation(view: int) -> sp.Matrix:
    """Symbolic ``T_i``: the fourth column of ``Pi_i`` (eq. (15))."""
    return sp.Matrix([sp.Symbol(f"T{view}_{r}") for r in (1, 2, 3)])


def plane() -> tuple[sp.Matrix, sp.Expr]:
    """Symbolic plane ``pi = [pi^1, pi^2]``, ``pi X = 0`` (eq. (42)); returns ``(pi^1`` as a row, ``pi^2)``."""
    p = [sp.Symbol(f"pi_{c}") for c in (1, 2, 3, 4)]
    return sp.Matrix([p[:3]]), p[3]


@dataclass(frozen=True)
class SymbolInfo:
    name: str
    kind: str  # point | line | R | T | plane
    view: int | None
    feature: int
    component: str


def symbol_info(name: str) -> SymbolInfo:
    """Parse a contract name back into (kind, view, feature, component); ``ValueError`` otherwise."""
    m = _NAME.match(name)
    if not m:
        raise ValueError(f"not an mvrank symbol name: {name!r}")
    feature = int(m["f"]) if m["f"] else 1
    if m["img"]:
        kind = "point" if m["img"] == "x" else "line"
        return SymbolInfo(name, kind, int(m["iv"]), feature, m["ic"])
    if m["rv"]:
        return SymbolInfo(name, "R", int(m["rv"]), feature, m["rr"] + m["rc"])
    if m["tv"]:
        return SymbolInfo(name, "T", int(m["tv"]), feature, m["tc"])
    return SymbolInfo(name, "plane", None, feature, m["pc"])


@dataclass(frozen=True)
class Camera:
    """``Pi_i = [R_i, T_i]`` (eq. (15)); entries symbolic or exact rationals."""
    R: sp.Matrix
    T: sp.Matrix

    @property
    def Pi(self) -> sp.Matrix:
        return self.R.row_join(self.T)


def symbolic_cameras(m: int) -> dict[int, Camera]:
    """Cameras ``2..m`` with fully symbolic ``R_i, T_i``; camera 1 is ``[I, 0]`` by eq. (15)."""
    return {i: Camera(rotation(i), translation(i)) for i in range(2, m + 1)}


def reference_camera() -> Camera:
    """``Pi_1 = [I, 0]`` (eq. (15))."""
    return Camera(sp.eye(3), sp.zeros(3, 1))
