"""The claims are tests: every check computes the recorded verdict, and every finding is the recorded one.

Each check runs once per session (``_OUTCOMES``). The recorded findings and verdicts are those of the committed
ledger ``docs/ledger/ledger.json`` (regenerate with ``mvrank verify --out docs/ledger`` after a deliberate change):
a change of the mathematics that changes a number in a finding fails ``test_finding_is_the_recorded_one``.
"""
import json
import re
from pathlib import Path

import pytest

from claims import VERDICTS, load_all
from claims.core import KINDS, MARGIN_FLOOR, Tolerance, decide

from .compare import differences

ROOT = Path(__file__).resolve().parents[1]
CLAIMS = load_all()
CHECKS = [ch for c in CLAIMS.values() for ch in c.checks]
RECORDED = {r["id"]: r for r in json.loads((ROOT / "docs" / "ledger" / "ledger.json").read_text())["claims"]}
_OUTCOMES: dict = {}


def outcome(ch):
    if ch.id not in _OUTCOMES:
        _OUTCOMES[ch.id] = ch.run()
    return _OUTCOMES[ch.id]


# The checks that take most of the full run (seconds on 2 quiet cores, measured with --durations): the quick run
# (-m "not slow") leaves them, and the findings of their claims, to the full run (what CI runs).
SLOW_CHECKS = {"C39:seed-38-run": 153, "C24:catalogue-generic": 87, "C26:catalogue": 45,
               "C08:pieces-float": 29, "C26:pieces-float": 13,
               # five views (issue 19), measured one by one with two other jobs on the cores
               "C26:catalogue-five-views": 134, "C08:catalogue-five-views": 70, "C13:catalogue-five-views": 23,
               # their claims' findings were in the full run already
               "C08:catalogue": 23, "C13:catalogue": 9,
               # the quick run's longest checks (--durations, -n 2), for its budget's margin
               "C19:quadrilinear-minors": 12, "C27:generic-rank-plane-float-scenes": 11,
               "C25:generic-rank-float-scenes": 11, "C18:catalogue": 9, "C37:fixed-point-exact": 8,
               "C13:pieces-float": 7}


def _marks(ch):
    marks = [pytest.mark.xdist_group(ch.claim)]   # a claim's checks and finding share one worker's outcome cache
    if ch.exhaustive:
        marks.append(pytest.mark.exhaustive)
    if ch.id in SLOW_CHECKS:
        marks.append(pytest.mark.slow)
    return marks


def _param(ch):
    return pytest.param(ch, id=ch.id, marks=_marks(ch))


def _claim_param(cid):
    slow = any(ch.id in SLOW_CHECKS for ch in CLAIMS[cid].checks if not ch.exhaustive)
    return pytest.param(cid, id=cid, marks=[pytest.mark.xdist_group(cid)] + ([pytest.mark.slow] if slow else []))


@pytest.mark.parametrize("chk", [_param(ch) for ch in CHECKS])
def test_check_computes_recorded_verdict(chk):
    o = outcome(chk)
    assert o.verdict == CLAIMS[chk.claim].verdict, (chk.id, o.paper, o.sharper, o.evidence.numbers)


@pytest.mark.parametrize("cid", [_claim_param(cid) for cid in sorted(CLAIMS)])
def test_finding_is_the_recorded_one(cid):
    c = CLAIMS[cid]
    outs = [outcome(ch) for ch in c.checks if not ch.exhaustive]
    assert cid in RECORDED, f"{cid} is not in docs/ledger/ledger.json: run mvrank verify --out docs/ledger"
    assert RECORDED[cid]["verdict"] == c.verdict
    assert c.render_finding(outs) == RECORDED[cid]["finding"]


def evidence_differences(o, want: dict) -> list[str]:
    """A check's outcome against its committed ledger entry: the numbers each within the tolerance its check declares
    (``Evidence.tolerances``, where the way the number is computed says how far another machine may move it),
    everything else as :func:`compare.differences`; the margins are not compared (they are held to the floor instead)."""
    from claims.ledger import to_json
    got = json.loads(to_json([{"checks": [o.as_dict()]}]))["claims"][0]["checks"][0]
    diffs = differences({k: v for k, v in got.items() if k not in ("numbers", "margins")},
                         {k: v for k, v in want.items() if k not in ("numbers", "margins")})
    if got["numbers"].keys() != want["numbers"].keys():
        return diffs + [f"/numbers: keys {sorted(set(got['numbers']) ^ set(want['numbers']))}"]
    for k, v in want["numbers"].items():
        diffs += differences(got["numbers"][k], v, f"/numbers/{k}", o.evidence.tolerances.get(k))
    return diffs


@pytest.mark.parametrize("chk", [_param(ch) for ch in CHECKS if not ch.exhaustive])
def test_evidence_is_the_recorded_one(chk):
    """The whole evidence of a check (seeds, case and row counts, every number, digits below the printed precision),
    as the ledger writes it, against the committed ledger, each number within its stated tolerance."""
    o = outcome(chk)
    want = next((c for c in RECORDED[chk.claim]["checks"] if c["name"] == chk.name), None)
    assert want is not None, f"{chk.id} is not in docs/ledger/ledger.json: run mvrank verify --out docs/ledger"
    diffs = evidence_differences(o, want)
    assert not diffs, diffs[:10]


@pytest.mark.parametrize("chk", [_param(ch) for ch in CHECKS if not ch.exhaustive])
def test_every_float_decision_has_its_margin(chk):
    """A float decision whose deciding number lies within ``MARGIN_FLOOR`` of its own error from the threshold is one
    another machine can reverse: every margin a check states is at least the floor, and every float64 check states
    its margins."""
    o = outcome(chk)
    if o.evidence.field == "float64":
        assert o.evidence.margins, f"{chk.id} decides in float64 without stating a margin"
    low = {k: v for k, v in o.evidence.margins.items()
           if not (v[0] >= v[1] if isinstance(v, (list, tuple)) else v >= MARGIN_FLOOR)}
    assert not low, (chk.id, low, MARGIN_FLOOR)


def test_the_scenes_of_a_check_are_drawn_from_distinct_seeds():
    """Every check that records several seeds draws each scene from its own (a cross-check of two arrangements
    from one seed would not be two draws). The evidence test above ties these recorded seeds to the code's."""
    for cid, rec in RECORDED.items():
        for chk in rec["checks"]:
            seeds = chk.get("seed")
            if isinstance(seeds, list):
                assert len(set(map(str, seeds))) == len(seeds), (cid, chk["name"], seeds)


def test_differences_see_what_a_finding_hides():
    assert differences({"a": [1, 2.0, "x"]}, {"a": [1, 2.0, "x"]}) == []
    assert differences({"a": 1.0000001}, {"a": 1.0}) and not differences({"a": 1.0 + 1e-12}, {"a": 1.0})
    assert differences({"a": [1, 2]}, {"a": [1, 2, 3]}) and differences({"b": 1}, {"a": 1})
    assert differences({"a": True}, {"a": 1}) and differences({"seed": [61, 62]}, {"seed": [61, 63]})
    loose = Tolerance("test", factor=10.0, counts=1)
    assert not differences(3e-12, 1e-12, tol=loose) and differences(3e-10, 1e-12, tol=loose)
    assert not differences(5, 4, tol=loose) and differences(6, 4, tol=loose) and differences(5, 4)
    assert differences(True, False, tol=loose) and differences(-1e-12, 1e-12, tol=loose)


def _ids(text: str) -> set:
    return set(re.findall(r"^- `(C\d\d) ", text, flags=re.M))


def test_registry_covers_the_project_claims_list():
    """docs/claims.md is the project's copy of the claims list; the registry must cover exactly its ids."""
    ids = _ids((ROOT / "docs" / "claims.md").read_text())
    assert len(ids) == 39 and ids == set(CLAIMS), sorted(ids ^ set(CLAIMS))


def _claim_lines(text: str) -> list[str]:
    """Everything of a claims list but its opening paragraph: from the verdict table on."""
    return text[text.index("Verdicts, one per claim:"):].splitlines()


def test_project_claims_list_is_the_shared_one():
    """The steering's list (beside a developer's checkout, not in a clone) and the project's copy agree in every
    line from the verdict table on; the copy's opening paragraph cites the paper instead of a file of the steering."""
    shared = ROOT.parent / "shared" / "claims.md"
    if not shared.exists():
        pytest.skip("a developer's checkout only: the original claims list lies beside it, not in a clone (the "
                    "project's copy, docs/claims.md, is checked against the registry above)")
    assert _claim_lines(shared.read_text()) == _claim_lines((ROOT / "docs" / "claims.md").read_text()), \
        "shared/claims.md changed: update docs/claims.md"


# Claims about floating-point behaviour, whose exact anchor is another claim's exact check.
FLOATING_POINT_CLAIMS = {"C38": "a statistical statement about estimates from noisy data, decided by a paired test over "
                                "1000 trials per level; no exact check can speak to it",
                         "C39": "a statistical statement about Algorithm 1's end points against its start under noise, "
                                "decided by paired tests over two independent 1000-trial runs; no exact check can speak "
                                "to it"}


def test_decided_claims_have_an_exact_and_an_independent_numeric_check():
    for c in CLAIMS.values():
        assert c.verdict in VERDICTS and c.statement and c.section
        assert all(ch.kind in KINDS for ch in c.checks)
        if c.verdict == "open":
            assert c.finding.startswith("not decided"), c.id
            continue
        if c.id not in FLOATING_POINT_CLAIMS:
            assert any(ch.kind == "exact" for ch in c.checks), f"{c.id} has a verdict but no exact check"
        assert any(ch.kind == "numeric" for ch in c.checks), f"{c.id} has no independent numeric check"
        if c.verdict == "refined":
            assert c.sharper and all(ch.sharper for ch in c.checks), f"{c.id} is refined without a sharper statement"


@pytest.mark.parametrize("paper,sharper,generic,want", [
    (True, None, False, "holds"), (True, False, True, "holds-generic"), (False, True, False, "refined"),
    (False, False, False, "fails"), (False, None, False, "fails"), (None, True, False, "open")])
def test_verdict_follows_from_the_predicates(paper, sharper, generic, want):
    assert decide(paper, sharper, generic) == want


def test_rank_predicates_can_give_every_verdict():
    """The rank checks' predicates read the misses they computed: no miss, only paper misses, both."""
    from claims.cases import paper_true, sharper_true
    for pm, sm, want in (([], [], "holds"), (["a"], [], "refined"), (["a"], ["a"], "fails")):
        n = {"paper_misses": pm, "sharper_misses": sm}
        assert decide(paper_true(n), sharper_true(n)) == want


def test_the_slow_checks_are_checks_of_the_registry():
    assert set(SLOW_CHECKS) <= {ch.id for ch in CHECKS}, set(SLOW_CHECKS) - {ch.id for ch in CHECKS}
