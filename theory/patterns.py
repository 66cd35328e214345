"""Configuration patterns: which feature each view contributes to the universal matrix (50).

A pattern is one letter a view, ``p`` (point) or ``l`` (line); the first letter chooses
``D_1 in {x_1, hat(l_1)}``, the others ``D_i^perp in {hat(x_i), l_i^T}``. A suffix ``+plane``
appends the plane row ``[pi^1 D_1, pi^2]`` of Corollary 7 (53).
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

MIN_VIEWS = 2
MAX_VIEWS = 9


class PatternError(ValueError):
    """A pattern string that does not describe an instance of (50)."""


@dataclass(frozen=True, order=True)
class Pattern:
    letters: str
    plane: bool = False

    def __post_init__(self):
        if not self.letters or set(self.letters) - {"p", "l"}:
            bad = sorted(set(self.letters) - {"p", "l"})
            raise PatternError(f"pattern {self.letters!r}: letters must be 'p' or 'l' (got {', '.join(map(repr, bad)) or 'nothing'})")
        if not MIN_VIEWS <= len(self.letters) <= MAX_VIEWS:
            raise PatternError(
                f"pattern {self.letters!r} has {len(self.letters)} view(s); a multiple-view matrix needs {MIN_VIEWS}..{MAX_VIEWS}")

    @classmethod
    def parse(cls, text: str) -> "Pattern":
        text = text.strip()
        base, plus, rest = text.partition("+")
        if plus and rest != "plane":
            raise PatternError(f"pattern {text!r}: the only suffix is '+plane'")
        return cls(base, bool(plus))

    @property
    def views(self) -> int:
        return len(self.letters)

    @property
    def is_case1(self) -> bool:
        """Theorem 1 case 1: ``D_1 = hat(l_1)`` and some ``D_i^perp = hat(x_i)``, ``i >= 2`` (51)."""
        return self.letters[0] == "l" and "p" in self.letters[1:]

    @property
    def rank_bound(self) -> int:
        """Theorem 1's upper bound: 2 in case 1 (51), otherwise 1 (52); unchanged by the plane row (Cor. 7)."""
        return 2 if self.is_case1 else 1

    @property
    def rank_lower_bound(self) -> int:
        """Theorem 1's lower bound: 1 in case 1 (51), otherwise 0 (52)."""
        return 1 if self.is_case1 else 0

    def __str__(self) -> str:
        return self.letters + ("+plane" if self.plane else "")


def all_patterns(m: int, plane: bool | None = False) -> list[Pattern]:
    """Every pattern of ``m`` views; ``plane=None`` gives both without and with the plane row."""
    planes = (False, True) if plane is None else (plane,)
    return [Pattern("".join(t), pl) for pl in planes for t in itertools.product("pl", repeat=m)]
