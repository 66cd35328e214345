"""Exact ranks over the rationals (DomainMatrix, flint ground types when installed)."""
from __future__ import annotations

import sympy as sp
from sympy.polys.matrices import DomainMatrix


def exact_rank(M: sp.Matrix) -> int:
    """Rank of a matrix of rationals, computed exactly over QQ."""
    if M.rows == 0 or M.cols == 0:
        return 0
    return DomainMatrix.from_Matrix(M).convert_to(sp.QQ).rank()

