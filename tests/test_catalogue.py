"""The ideal catalogue (``mvrank ideals``): known pieces, agreement with the ledger, certificates that a tampered
row fails, generator sets that are wrong, Gröbner cross-checks (sympy; Singular when installed), the command."""
import json
import random
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import sympy as sp

from mvrank.cli import main
from numeric.ideals import catalogue as ct
from theory import pieces as pc
from theory.families import build
from theory.scenes import random_cameras

ROOT = Path(__file__).resolve().parents[1]
LEDGER = {c["id"]: c for c in json.loads((ROOT / "docs" / "ledger" / "ledger.json").read_text())["claims"]}


def _rows(family, m, arrangement="generic", D=None):
    t = ct.tasks((family,), (m,), (arrangement,), D)[0][0]
    return {tuple(r["multidegree"]): r for r in ct.run_task(t)["rows"]}


def test_two_views_of_a_point_are_the_epipolar_hypersurface():
    """The two-view variety is the hypersurface x_2^T F x_1 = 0 (H&Z Sec. 9.2), so I_(a,b) = F * S_(a-1,b-1):
    dim C(a+1,2) C(b+1,2) for a, b >= 1 and 0 otherwise; one minimal generator, in (1,1)."""
    rows = _rows("points", 2, D=3)
    for (a, b), r in rows.items():
        expect = sp.binomial(a + 1, 2) * sp.binomial(b + 1, 2) if a and b else 0
        assert r["dim_ideal"] == expect, (a, b, r)
        assert r["new_generators"] == (1 if (a, b) == (1, 1) else 0)
        assert r["certified"]


@pytest.mark.slow     # in the full run: the quick run's CPU budget
def test_generic_rows_agree_with_the_ledgers_interpolation():
    """The ledger's C08 and C13 pieces (theory.ideals at other seeds, exact interpolation over QQ) against the
    catalogue at its own generic cameras: the dimensions of a generic configuration do not depend on the seed."""
    c08 = next(ch for ch in LEDGER["C08"]["checks"] if ch["name"] == "pieces")["numbers"]["generic m=3"]
    rows = _rows("points", 3)
    for d, rec in c08.items():
        r = rows[tuple(int(v) for v in d.strip("()").split(","))]
        assert (r["dim_ideal"], r["dim_minors"], r["dim_multilinear_by_views"]["2"],
                r["dim_multilinear_by_views"]["3"]) == (rec["true"], rec["M_p minors"], rec["bilinears"],
                                                         rec["bi+trilinears"]), d
    c13 = next(ch for ch in LEDGER["C13"]["checks"] if ch["name"] == "pieces")["numbers"]["pieces"]
    rows4 = _rows("lines", 4)
    for d, rec in c13.items():
        key = tuple(int(v) for v in d.strip("()").split(","))
        if key in rows4:
            r = rows4[key]
            assert (r["dim_ideal"], r["dim_minors"], r["dim_multilinear_by_views"]["3"]) == \
                (rec["true"], rec["M_l minors"], rec["three-view constraints"]), d


def test_constraints_of_other_cameras_are_refused():
    """A wrong generator set: the classical constraints of other cameras do not vanish on the variety, so none is
    kept, and the catalogue says the classical piece is short."""
    cams = random_cameras(3, random.Random(5))
    other = random_cameras(3, random.Random(6))
    inst = build("points", 3, cams)
    wrong = build("points", 3, other)
    assert inst.classical[2] and not [f for f in wrong.classical[2] + wrong.classical[3] if inst.variety.vanishes(f)]


def test_a_short_generator_set_is_not_certified_without_lifting():
    """Without the trilinears, the bilinears' span in (1,1,1) is 9 < 10 = dim I: only the lifted missing element
    completes it, and the lifted element vanishes on V while a perturbed copy does not."""
    inst = build("points", 3, random_cameras(3, random.Random(7)))
    d = (1, 1, 1)
    piece = pc.interpolate(inst.variety, d, random.Random(8))
    index = {e: j for j, e in enumerate(piece.monomials)}
    bil = inst.classical[2]
    rows = pc.generated_vectors(bil, [pc.poly_multidegree(f, inst.groups) for f in bil], d, inst.groups, index, 9)
    assert pc.span_rank(rows) == piece.dim_ideal - 1
    lifted = pc.lift_missing(inst.variety, piece, rows)
    assert lifted is not None and len(lifted) == 1 and inst.variety.vanishes(lifted[0])
    bad = dict(lifted[0])
    e = next(iter(bad))
    bad[e] += 1
    assert not inst.variety.vanishes(bad)


def test_sympy_groebner_the_new_trilinear_generator_is_not_in_the_bilinears_ideal():
    """Second method (sympy's Gröbner basis over QQ): the (1,1,1) generator the catalogue finds for three views of
    a point does not reduce to zero modulo the three bilinears, and x_(1,1) times a bilinear does."""
    inst = build("points", 3, random_cameras(3, random.Random(7)))
    piece = pc.interpolate(inst.variety, (1, 1, 1), random.Random(8))
    index = {e: j for j, e in enumerate(piece.monomials)}
    bil = inst.classical[2]
    rows = pc.generated_vectors(bil, [pc.poly_multidegree(f, inst.groups) for f in bil], (1, 1, 1),
                                inst.groups, index, 9)
    new = pc.lift_missing(inst.variety, piece, rows)[0]
    syms = inst.symbols

    def expr(f):
        return sp.Add(*[c * sp.Mul(*[s ** k for s, k in zip(syms, e)]) for e, c in f.items()])
    G = sp.groebner([expr(f) for f in bil], *syms, order="grevlex")
    assert G.reduce(expr(new))[1] != 0
    assert G.reduce(sp.expand(syms[0] * expr(bil[0])))[1] == 0


@pytest.mark.skipif(shutil.which("Singular") is None, reason="Singular not installed (Debian package singular)")
def test_singular_agrees_on_the_four_view_membership_questions():
    sys.path.insert(0, str(ROOT / "tools"))
    import bench_ideals
    for label, inst, gens, cands in bench_ideals.questions():
        ours = sum(bench_ideals._mvrank_members(inst, gens, [f], pc.poly_multidegree(f, inst.groups))[0] for f in cands)
        assert bench_ideals._singular(inst, gens, cands)["inside"] == ours, label


@pytest.mark.slow   # 56 s (the catalogue of lines at m = 4, twice); the full run has it, and C26's checks
def test_collinear_centres_give_lines_a_four_view_generator():
    """C26's finding at its smallest: four views of a line, (1,1,1,1): 30 = the three-view constraints' span for
    generic centres; one more, not generated by lower pieces, with all centres on one line."""
    g, c = _rows("lines", 4)[(1, 1, 1, 1)], _rows("lines", 4, "collinear")[(1, 1, 1, 1)]
    assert (g["dim_ideal"], g["dim_multilinear_by_views"]["3"], g["new_generators"]) == (30, 30, 0)
    assert (c["dim_ideal"], c["dim_multilinear_by_views"]["3"], c["new_generators"]) == (31, 30, 1)
    assert g["certified"] and c["certified"]


@pytest.mark.slow
def test_a_piece_the_known_generators_do_not_span_is_certified_by_its_lifted_generator(tmp_path):
    """Four views of a line, all centres on one line, (1,1,1,1): the three-view constraints span 30 of the 31
    dimensions, so the row is certified only after the missing generator is lifted, and its certificate (whose
    generators span 31 only with that one) rechecks with sympy at dim 31. Takes about 35 s (sympy's exact recheck)."""
    certs = tmp_path / "certs"
    argv = ["ideals", "--family", "lines", "--views", "4", "--cameras", "collinear", "--max-degree", "1",
            "--out", str(tmp_path / "o"), "--jobs", "1", "--certificates", str(certs)]
    assert main(argv) == 0
    row = next(r for r in json.loads((tmp_path / "o" / "ideals.json").read_text())["rows"]
               if r["multidegree"] == [1, 1, 1, 1])
    assert (row["dim_ideal"], row["dim_multilinear"], row["certified"]) == (31, 30, True)
    cert = certs / "lines_m4_collinear_1111.json"
    res = subprocess.run([sys.executable, str(certs / "recheck.py"), str(cert)], capture_output=True, text=True)
    assert res.returncode == 0 and "dim 31" in res.stdout, res.stdout + res.stderr


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("ideals")
    certs = out / "certs"
    argv = ["ideals", "--family", "points,lines", "--views", "2,3", "--cameras", "generic,collinear", "--out",
            str(out / "a"), "--jobs", "2", "--certificates", str(certs)]
    assert main(argv) == 0
    assert main(argv[:-2] + ["--out", str(out / "b"), "--jobs", "1"]) == 0
    return out


def test_ideals_is_reproducible_byte_for_byte(small_run):
    for ext in ("md", "json", "csv"):
        assert (small_run / "a" / f"ideals.{ext}").read_bytes() == (small_run / "b" / f"ideals.{ext}").read_bytes()
    doc = json.loads((small_run / "a" / "ideals.json").read_text())
    assert set(doc) == {"config", "rows"} and doc["rows"]
    r = doc["rows"][0]
    assert set(ct_keys := ("family", "views", "cameras", "multidegree", "dim_ideal", "dim_minors", "dim_multilinear",
                           "new_generators", "field", "certified", "seed")) <= set(r), ct_keys
    assert all(r["certified"] for r in doc["rows"])


def test_certificates_recheck_with_sympy_and_a_tampered_one_fails(small_run, tmp_path):
    certs = small_run / "certs"
    good = certs / "points_m2_generic_21.json"
    run = [sys.executable, str(certs / "recheck.py")]
    res = subprocess.run(run + [str(good)], capture_output=True, text=True)
    assert res.returncode == 0 and "dim 3" in res.stdout, res.stderr
    cert = json.loads(good.read_text())
    assert cert["generators"]
    cert["generators"][0]["poly"] = cert["generators"][0]["poly"] + " + " + cert["groups"][0][0] + "*" + \
        cert["groups"][1][0]
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(cert))
    assert subprocess.run(run + [str(bad)], capture_output=True).returncode != 0


@pytest.mark.parametrize("argv,msg", [
    (["ideals", "--family", "planes"], "unknown 'planes'"),
    (["ideals", "--cameras", "orbit"], "unknown camera arrangement 'orbit'"),
    (["ideals", "--views", "1"], "at least 2 views"),
    (["ideals", "--max-degree", "0"], "--max-degree"),
    (["ideals", "--family", "points", "--views", "2", "--cameras", "three-collinear"], "nothing to compute"),
])
def test_bad_options_are_one_line_errors(argv, msg, capsys, tmp_path):
    assert main(argv + ["--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("mvrank: error:") and msg in err[0], err
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_committed_catalogue_is_current():
    """docs/ideals/ (the default run, regenerated by ``mvrank ideals --out docs/ideals``) against a fresh
    computation of four of its families on every arrangement (at m = 4 the pieces of degree at most 1 per view:
    a row depends on its own multidegree's seed and on the pieces below it only, not on the largest degree)."""
    doc = json.loads((ROOT / "docs" / "ideals" / "ideals.json").read_text())
    for fam, m, D in (("points", 3, None), ("lines", 4, 1), ("lines-through-point", 4, 1), ("coplanar-points", 3, None)):
        committed = [r for r in doc["rows"] if r["family"] == fam and r["views"] == m
                     and (D is None or max(r["multidegree"]) <= D)]
        todo = ct.tasks((fam,), (m,), max_degree=D)[0]
        fresh = [r for t in todo for r in ct.run_task(t)["rows"]]
        assert committed and committed == json.loads(json.dumps(fresh)), (fam, m)


def test_a_tables_status_reads_the_top_piece(monkeypatch):
    """``minors_against_ideal``'s status: 'ideal' when no piece is short; 'saturation' when only pieces below the
    top multidegree (d, ..., d) are short (the minors' ideal agrees with the true one in high degree); 'neither'
    when the top piece itself is short. Rows are made up here to reach the third case, which no instance of the
    tables reaches at max degree 2 (pp, ppp, lll, lpl, ppl are 'saturation'; pl, pll 'ideal')."""
    def rows(*pieces):
        return {"rows": [{"multidegree": list(d), "dim_minors": a, "dim_ideal": b, "certified": True}
                         for d, a, b in pieces]}
    cases = {"ideal": rows(((0, 2), 0, 0), ((1, 1), 1, 1), ((2, 2), 9, 9)),
             "saturation": rows(((0, 2), 0, 0), ((1, 1), 0, 1), ((2, 2), 9, 9)),
             "neither": rows(((0, 2), 0, 0), ((1, 1), 1, 1), ((2, 2), 8, 9))}
    for want, res in cases.items():
        monkeypatch.setattr(ct, "run_task", lambda task, res=res: res)
        got = ct.minors_against_ideal(2, "pp")
        assert got["status"] == want, (want, got)


@pytest.mark.slow
def test_the_ladder_gives_the_span_of_every_generator_times_every_monomial():
    """theory/ladder.py builds J_d from the pieces below; here each generated dimension of points m = 3 and lines
    m = 3 (generic, D = 2) against the direct rank of every ``monomial * generator`` (pieces.generated_dim)."""
    for fam in ("points", "lines"):
        task = ct.tasks((fam,), (3,), ("generic",))[0][0]
        inst = ct.instance_of(task)[0]
        rows = ct.run_task(task)["rows"]
        g, n = inst.groups, inst.variety.nvars
        for r in rows:
            d = tuple(r["multidegree"])
            assert r["dim_minors"] == pc.generated_dim(inst.minors, d, g, n), (fam, d)
            two = inst.classical[1] + inst.classical[2]
            assert r["dim_multilinear_by_views"]["2"] == pc.generated_dim(two, d, g, n), (fam, d)


def test_max_dense_leaves_short_spans_uncomputed_and_says_so():
    """--max-dense 30 at points m = 3: the minors fall short in (1,1,0) (27 monomials, computed); above 30 monomials
    a piece whose lower pieces all fall short is not tried (None, named in not_computed; in the full run some of
    them reach the ideal: the minors' saturation), every other value is the full run's, the true pieces all there."""
    import dataclasses
    task = dataclasses.replace(ct.tasks(("points",), (3,), ("generic",))[0][0], max_dense=30)
    full = {tuple(r["multidegree"]): r for r in ct.run_task(ct.tasks(("points",), (3,), ("generic",))[0][0])["rows"]}
    for r in ct.run_task(task)["rows"]:
        d, f = tuple(r["multidegree"]), full[tuple(r["multidegree"])]
        assert r["dim_ideal"] == f["dim_ideal"] and r["certified"] == f["certified"]
        if r["dim_minors"] is None:
            assert r["monomials"] > 30 and "dim_minors" in r["not_computed"]
        else:
            assert r["dim_minors"] == f["dim_minors"]
    assert any(r["dim_minors"] is None for r in ct.run_task(task)["rows"])


@pytest.mark.slow
def test_the_seen_point_adds_its_incidence_in_exactly_the_views_that_see_it():
    """lines-through-seen-point, m = 3: a minimal generator of degree 2 in one view's variables exists exactly in
    the views marked b (the incidence l_i^T x_i = 0), every row certified (pieces up to 200 monomials)."""
    for task in ct.tasks(("lines-through-seen-point",), (3,), ("generic",), max_degree=2, max_monomials=200)[0]:
        rows = {tuple(r["multidegree"]): r for r in ct.run_task(task)["rows"]}
        for v, ch in enumerate(task.pattern):
            d = tuple(2 if j == v else 0 for j in range(3))
            assert rows[d]["new_generators"] == (1 if ch == "b" else 0), (task.pattern, d)
        assert all(r["certified"] for r in rows.values())


FIVE = ROOT / "docs" / "ideals" / "five-views"


def _blow_up_hilbert(d) -> int:
    """HF of the point variety of distinct generic centres in degree d: the sections of O(|d|) on P^3 vanishing to
    order d_v at the v-th centre, C(|d| + 3, 3) - sum_v C(d_v + 2, 3) (the variety is P^3 blown up at the centres,
    Aholt, Sturmfels and Thomas, "A Hilbert scheme in computer vision", 2013; the fat points impose independent
    conditions here, as every multiplicity is at most 2)."""
    return sp.binomial(sum(d) + 3, 3) - sum(sp.binomial(dv + 2, 3) for dv in d)


def test_the_five_view_catalogue_is_complete_certified_and_has_the_blow_up_hilbert_function():
    """docs/ideals/five-views/ (points and lines, m = 5, D = 2, every piece up to 7776 monomials, generic and
    collinear:4): 237 rows per task, every one certified; for points on generic centres every dim I(V)_d is
    n - HF(d) of the blow-up (a formula, not the interpolation); no minimal generator in a degree with an entry 2;
    lines gain a minimal generator in (1,1,1,1,0) exactly on collinear:4 (its four collinear views)."""
    doc = json.loads((FIVE / "ideals.json").read_text())
    tasks = {(r["family"], r["cameras"]) for r in doc["rows"]}
    assert tasks == {(f, a) for f in ("points", "lines") for a in ("generic", "collinear:4")}
    for fam, arr in tasks:
        rows = {tuple(r["multidegree"]): r for r in doc["rows"] if (r["family"], r["cameras"]) == (fam, arr)}
        assert len(rows) == 3 ** 5 - 1 - 5 and all(r["certified"] for r in rows.values()), (fam, arr)
        assert max(r["monomials"] for r in rows.values()) == 7776
        assert not any(r["new_generators"] for d, r in rows.items() if max(d) == 2), (fam, arr)
        if (fam, arr) == ("points", "generic"):
            for d, r in rows.items():
                assert r["dim_ideal"] == r["monomials"] - _blow_up_hilbert(d), d
        if fam == "lines":
            assert rows[(1, 1, 1, 1, 0)]["new_generators"] == (1 if arr == "collinear:4" else 0)
    timings = json.loads((FIVE / "timings.json").read_text())
    assert {(t["family"], t["cameras"]) for t in timings["tasks"]} == tasks


def test_the_minors_vanish_in_every_degree_without_the_reference_view():
    """M is written in the frame of view 1: M_p = [x_i^ R_i x_1, x_i^ T_i] (16), M_l = [l_i^T R_i l_1^, l_i^T T_i]
    (23); only the last column is free of view 1's image, so every minor of order 2 (rank bound 1) has positive
    degree in view 1 and the minors' ideal is zero in every multidegree with d_1 = 0: the reason the ladder keeps
    such pieces as an empty basis (theory/ladder.py). Checked on every committed row of points and lines, up to six
    views."""
    docs = Path(__file__).resolve().parents[1] / "docs" / "ideals"
    seen = 0
    for f in sorted(docs.glob("**/ideals.json")):
        for r in json.loads(f.read_text())["rows"]:
            if r["family"] in ("points", "lines") and r["multidegree"][0] == 0:
                assert r["dim_minors"] == 0, (f, r["family"], r["cameras"], r["multidegree"])
                seen += 1
    assert seen > 500
