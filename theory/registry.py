"""The claims registry: every claim of ``shared/claims.md`` with its recorded verdict and its checks.

A check is a function returning :class:`Evidence`: the method, the field or precision, the seed, the
numbers it measured, the time it took, and the verdict *it computed* from them. The test suite runs every
check and asserts its computed verdict equals the verdict recorded for the claim, so a change in the
mathematics (or a bug) that changes what a check finds makes a test fail.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

VERDICTS = ("holds", "holds-generic", "refined", "fails", "open")


@dataclass
class Evidence:
    verdict: str
    method: str
    field: str
    numbers: dict
    seed: int | tuple | None = None
    detail: str = ""
    seconds: float = 0.0

    def __post_init__(self):
        if self.verdict not in VERDICTS:
            raise ValueError(f"unknown verdict {self.verdict!r}")


@dataclass
class Check:
    claim: str
    name: str
    kind: str  # exact | numeric
    func: Callable[[], Evidence]
    exhaustive: bool = False

    @property
    def id(self) -> str:
        return f"{self.claim}:{self.name}"

    def run(self) -> Evidence:
        t = time.perf_counter()
        ev = self.func()
        ev.seconds = round(time.perf_counter() - t, 3)
        return ev


@dataclass
class Claim:
    id: str
    slug: str
    ref: str
    statement: str
    verdict: str
    finding: str = ""
    checks: list[Check] = field(default_factory=list)


CLAIMS: dict[str, Claim] = {}


def claim(cid: str, slug: str, ref: str, statement: str, verdict: str, finding: str = "") -> Claim:
    if verdict not in VERDICTS:
        raise ValueError(f"{cid}: unknown verdict {verdict!r}")
    c = CLAIMS.setdefault(cid, Claim(cid, slug, ref, statement, verdict, finding))
    c.slug, c.ref, c.statement, c.verdict, c.finding = slug, ref, statement, verdict, finding
    return c


def check(cid: str, name: str, kind: str = "exact", exhaustive: bool = False):
    """Register the decorated function as a check of claim ``cid``."""
    if kind not in ("exact", "numeric"):
        raise ValueError(kind)

    def deco(func):
        c = CLAIMS[cid]
        if any(ch.name == name for ch in c.checks):
            raise ValueError(f"duplicate check {cid}:{name}")
        c.checks.append(Check(cid, name, kind, func, exhaustive))
        return func
    return deco


def load_all() -> dict[str, Claim]:
    """Import every module that registers claims and checks (theory's, and numeric's if importable)."""
    from . import claims  # noqa: F401
    from .checks import identities, minors_checks, ranks_checks  # noqa: F401
    try:
        import numeric.checks  # noqa: F401
    except ImportError:
        pass
    return CLAIMS


def verdict_of(holds: bool, generic: bool = False) -> str:
    """``holds`` / ``holds-generic`` when the checked property is true, else ``fails``."""
    return ("holds-generic" if generic else "holds") if holds else "fails"
