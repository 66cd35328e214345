"""Exact and high-precision ranks side by side, and the evidence they make."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import sympy as sp

from theory.ranks import exact_rank
from theory.registry import Evidence

from .ranks import numerical_rank

DPS = 50


@dataclass
class RankTable:
    """Cases of ``(label, matrix, expected rank)``; each gets an exact rank over QQ and an mpmath rank."""
    dps: int = DPS
    rows: list = field(default_factory=list)
    exact: bool = True

    def add(self, label: str, M: sp.Matrix, expected: int | None = None, exact: bool | None = None):
        """Record a case; returns ``(rank, decision)`` with the exact rank in exact mode, else the mpmath rank."""
        exact = self.exact if exact is None else exact
        e = exact_rank(M) if exact else None
        d = numerical_rank(M, self.dps)
        self.rows.append({"case": label, "expected": expected, "exact": e, "numeric": d.rank, "gap": d.gap,
                          "sigma": [float(s) for s in d.singular_values[:4]]})
        return (e if exact else d.rank), d

    @property
    def disagreements(self) -> list:
        return [r for r in self.rows if (r["exact"] is not None and r["exact"] != r["numeric"])
                or (r["expected"] is not None and r["numeric"] != r["expected"])
                or (r["expected"] is not None and r["exact"] is not None and r["exact"] != r["expected"])]

    def numbers(self) -> dict:
        gaps = [r["gap"] for r in self.rows if r["gap"] != math.inf]
        return {"cases": len(self.rows), "dps": self.dps, "disagreements": self.disagreements[:5],
                "min_gap": min(gaps) if gaps else "inf",
                "by_case": sorted({(r["case"], r["exact"], r["numeric"]) for r in self.rows})}

    def evidence(self, ok_verdict: str, method: str, seed=None, extra: dict | None = None, ok: bool = True) -> Evidence:
        verdict = ok_verdict if (ok and not self.disagreements) else "fails"
        nums = self.numbers()
        nums.update(extra or {})
        fld = f"QQ and mpmath dps={self.dps}" if self.exact else f"mpmath dps={self.dps} only"
        return Evidence(verdict, method, fld, nums, seed=seed)


_MODE = {"exact": True}


def table() -> RankTable:
    """A rank table in the current mode: exact ranks too (exact checks), or mpmath only (cross-checks)."""
    return RankTable(exact=_MODE["exact"])


def register_both(cid: str, name: str, func, exact_seeds, numeric_seeds):
    """Register ``func(seeds)`` twice: an exact check on ``exact_seeds`` and an mpmath-only cross-check on other
    seeds ``numeric_seeds`` (configurations the exact check did not use)."""
    from theory.registry import check

    def run(exact, seeds):
        def f():
            old = _MODE["exact"]
            _MODE["exact"] = exact
            try:
                return func(seeds)
            finally:
                _MODE["exact"] = old
        f.__doc__ = func.__doc__
        return f
    check(cid, name, "exact")(run(True, exact_seeds))
    check(cid, name + "-mpmath-other-seeds", "numeric")(run(False, numeric_seeds))
    return func
