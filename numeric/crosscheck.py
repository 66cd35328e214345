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

    def add(self, label: str, M: sp.Matrix, expected: int | None = None, exact: bool = True):
        e = exact_rank(M) if exact else None
        d = numerical_rank(M, self.dps)
        self.rows.append({"case": label, "expected": expected, "exact": e, "numeric": d.rank, "gap": d.gap,
                          "sigma": [float(s) for s in d.singular_values[:4]]})
        return e, d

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
        return Evidence(verdict, method, f"QQ and mpmath dps={self.dps}", nums, seed=seed)
