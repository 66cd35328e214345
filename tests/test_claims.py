"""The claims are tests: every registered check runs and must compute the verdict recorded for its claim."""
import pytest

from theory.registry import CLAIMS, VERDICTS, load_all

load_all()
CHECKS = [ch for c in sorted(CLAIMS.values(), key=lambda c: c.id) for ch in c.checks]


def _param(ch):
    marks = [pytest.mark.exhaustive] if ch.exhaustive else []
    return pytest.param(ch, id=ch.id, marks=marks)


@pytest.mark.parametrize("chk", [_param(ch) for ch in CHECKS])
def test_check_computes_recorded_verdict(chk):
    ev = chk.run()
    assert ev.verdict == CLAIMS[chk.claim].verdict, (chk.id, ev.numbers)


def test_every_claim_of_the_ledger_is_registered():
    import re
    from pathlib import Path
    ledger = Path(__file__).resolve().parents[2] / "shared" / "claims.md"
    if not ledger.exists():
        pytest.skip("shared/claims.md is not beside this checkout")
    ids = set(re.findall(r"^- `(C\d\d) ", ledger.read_text(), flags=re.M))
    assert ids == set(CLAIMS), sorted(ids ^ set(CLAIMS))


# Claims about floating-point behaviour, whose exact anchor is another claim's exact check.
FLOATING_POINT_CLAIMS = {"C37": "recovery 'to rounding error' is a float64 statement; its exact anchor is the exact "
                                "null space and projection of P_i (C36:projection-exact)"}


def test_decided_claims_have_an_exact_and_a_numeric_check_and_open_ones_say_why():
    for c in CLAIMS.values():
        assert c.verdict in VERDICTS
        if c.verdict == "open":
            assert c.finding, c.id
            continue
        if c.id not in FLOATING_POINT_CLAIMS:
            assert any(ch.kind == "exact" for ch in c.checks), f"{c.id} has a verdict but no exact check"
        assert any(ch.kind == "numeric" for ch in c.checks), f"{c.id} has a verdict but no numeric cross-check"
