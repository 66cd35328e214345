"""Mutation run: each mutant alone, in a copy of the tree, against the tests that should kill it.

    python tools/mutation.py [--jobs 2] [--only ID ...] [--full-for-survivors] [--out docs/mutation.md]

A mutant is a textual change of one place of the code (it must match exactly once), written the way a tired
developer errs: a sign, an index, a factor, ``all``/``any``, ``<``/``<=``, a tolerance widened, a loop over fewer
cases, a reused seed, a dropped normalisation, degrees for radians, a flag that ignores one of its conditions.
``CATALOGUE`` mutates the definitions (matrices, symbols, classification, ranks, forming, configurations,
factorization, the catalogue's families and pieces); ``DECIDERS`` the code that decides what the ledger, the
catalogue and the experiment report (proofs, classical constraints, the claims' checks, predicates, rank cases and
templates, bundle adjustment and its bound, the noise model, the simulation's statistics, the batched algorithms,
the catalogue's rows, ``mvrank check`` and the real-data modules).

A mutant is *killed* when ``pytest -x`` on its selection fails (the selection names the tests that ought to notice,
a subset of the default run, for speed); ``--full-for-survivors`` reruns each survivor against the whole default
test run before calling it a survivor. A mutant with an ``equivalent`` argument cannot change a result: it is
expected to survive and stays in the report with the argument. The report (``--out``) gives each mutant's
file:line, change, status, the test that killed it and the time, and the score and the wall time.
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CLAIMS_TESTS = "tests/test_claims.py"


@dataclass(frozen=True)
class Mutant:
    id: str
    path: str
    old: str
    new: str
    tests: tuple  # pytest arguments: files and -k expressions
    what: str
    equivalent: str = ""  # why the mutant cannot change a result (it must then survive, and stays in the report)


def k(*claims: str, files: tuple = ()) -> tuple:
    """The checks and findings of these claims, and every test of ``files`` (their module names join the -k)."""
    mods = [Path(f).stem for f in files]
    return (CLAIMS_TESTS, *files, "-k", " or ".join(claims + tuple(mods)))


CATALOGUE = (
    # theory/matrices.py
    Mutant("M01", "theory/matrices.py", "row = _cam(i, cams).Pi", "row = _cam(1, cams).Pi", k("C01", "C04", "C10"),
           "N_p uses Pi_1 in every block"),
    Mutant("M02", "theory/matrices.py", "sp.Matrix(ls[i]).T * _cam(i, cams).Pi for i in range(1, m + 1)",
           "sp.Matrix(ls[i]).T * _cam(1, cams).Pi for i in range(1, m + 1)", k("C02", "C11"), "N_l uses Pi_1 everywhere"),
    Mutant("M03", "theory/matrices.py", "blocks.append((Dp * c.R * D1).row_join(Dp * c.T))",
           "blocks.append((Dp * c.R * D1).row_join(2 * Dp * c.T))", k("C05", "C34"),
           "the T column of (50) doubled (ranks unchanged, kernel [lambda_1, 1] not)"),
    Mutant("M04", "theory/matrices.py", "blocks.append((Dp * c.R * D1).row_join(Dp * c.T))",
           "blocks.append((Dp * c.R.T * D1).row_join(Dp * c.T))", k("C04", "C25"), "R_i^T instead of R_i in (50)"),
    Mutant("M05", "theory/matrices.py", "M = M.col_join((sp.Matrix(pi1).reshape(1, 3) * D1).row_join(sp.Matrix([[pi2]])))",
           "M = M.col_join((sp.Matrix(pi1).reshape(1, 3) * D1).row_join(sp.Matrix([[-pi2]])))", k("C21", "C22", "C27"),
           "sign of pi^2 in the plane row (53)"),
    Mutant("M06", "theory/matrices.py", "return multiple_view_matrix(hat(l1), {i: hat(xs[i]) for i in _views(cams)}, cams, plane)",
           "return multiple_view_matrix(hat(l1), {i: hat(xs[2]) for i in _views(cams)}, cams, plane)", k("C17", "C32"),
           "M_lp uses view 2's image in every block"),
    Mutant("M07", "theory/matrices.py", "return multiple_view_matrix(sp.Matrix(x1), {i: sp.Matrix(ls[i]).T for i in _views(cams)}, cams, plane)",
           "return multiple_view_matrix(sp.Matrix(x1), {i: sp.Matrix(ls[2]).T for i in _views(cams)}, cams, plane)",
           k("C20", "C21"), "M_pl uses view 2's line in every block"),
    Mutant("M08", "theory/matrices.py", "l2 = hat(x[2]) * sp.Matrix(x[3])", "l2 = hat(x[1]) * sp.Matrix(x[3])",
           k("C23", "C24"), "the second virtual line of (48) through the wrong points"),
    Mutant("M09", "theory/matrices.py", "*[sp.Matrix(l).T for l in lines[i]]) for i in _views(cams)}",
           "*[sp.Matrix(l).T for l in lines[2]]) for i in _views(cams)}", k("C28", "C34"),
           "M^j (60) takes view 2's lines in every view"),
    Mutant("M10", "theory/matrices.py", "rows.append((lam * sp.kronecker_product(D, x1t)).row_join(D))",
           "rows.append((sp.kronecker_product(D, x1t)).row_join(D))", k("C35", "C36"), "lambda_1^j dropped from (62)"),
    Mutant("M11", "theory/matrices.py", "rows.append((lam * sp.kronecker_product(D, x1t)).row_join(D))",
           "rows.append((lam * sp.kronecker_product(x1t, D)).row_join(D))", k("C36"), "Kronecker factors swapped in (62)"),
    # theory/symbols.py
    Mutant("S01", "theory/symbols.py", "return sp.Matrix([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])",
           "return sp.Matrix([[0, u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])", k("C03", "C04", "C25"),
           "hat(u) not skew"),
    Mutant("S02", "theory/symbols.py", "return sp.Matrix([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])",
           "return sp.Matrix([[0, -u[2], u[1]], [u[2], 0, -u[1]], [-u[1], u[0], 0]])", k("C04", "C10"),
           "a wrong component in hat(u)"),
    Mutant("S03", "theory/symbols.py", "return self.R.row_join(self.T)", "return self.R.row_join(-self.T)",
           k("C04", "C10", "C25"), "Pi_i = [R_i, -T_i] for images while M uses T_i"),
    Mutant("S04", "theory/symbols.py", "return Camera(sp.eye(3), sp.zeros(3, 1))", "return Camera(2 * sp.eye(3), sp.zeros(3, 1))",
           k("C01", "C03"), "Pi_1 = [2I, 0]"),
    Mutant("S05", "theory/symbols.py", 'return sp.Matrix([sp.Symbol(f"x{view}_{c}{_suffix(feature)}") for c in (1, 2, 3)])',
           'return sp.Matrix([sp.Symbol(f"x{view}_{c}") for c in (1, 2, 3)])', ("tests/test_instances.py",
                                                                                "tests/test_symbols_patterns.py"),
           "the feature suffix dropped from point symbols (features of one view collide)"),
    Mutant("S06", "theory/symbols.py", 'feature = int(m["f"]) if m["f"] else 1', 'feature = int(m["f"]) if m["f"] else 0',
           ("tests/test_symbols_patterns.py",), "the parser's default feature index"),
    # theory/classify.py
    Mutant("K01", "theory/classify.py", '"ppp": "trilinear (19)"', '"ppp": "trilinear (18)"', k("C07"),
           "the name of the point trilinears"),
    Mutant("K02", "theory/classify.py", "if normalize(h) in members:", "if False and normalize(h) in members:",
           k("C06", "C19", "C20"), "the exact 'equal' relation never found"),
    Mutant("K03", "theory/classify.py", "support = tuple(s for s, d in zip(self.slots, slot_deg) if d)",
           "support = tuple(s for s, d in zip(self.slots, slot_deg) if not d)", k("C06", "C18"),
           "candidate families from the views a factor does not involve"),
    # numeric/crosscheck/ranks.py
    Mutant("R01", "numeric/crosscheck/ranks.py", "SAFETY_DIGITS = 3\n", "SAFETY_DIGITS = 9\n", k("C31", "C32", files=("tests/test_precision.py",)),
           "rank tolerance loosened by 10^6"),
    Mutant("R02", "numeric/crosscheck/ranks.py", "ref = svals[0] if scale is None else scale", "ref = svals[0]", k("C10", "C16"),
           "the scale before cancellation ignored: rank 0 can never be decided"),
    Mutant("R03", "numeric/crosscheck/ranks.py", "FLOAT64_DIGITS = 53 * math.log10(2)", "FLOAT64_DIGITS = 30",
           ("tests/test_precision.py",), "float64 credited with 30 digits"),
    Mutant("R04", "numeric/crosscheck/ranks.py", "return _decide(list(s), F.shape, F.dps, f\"mpmath dps={F.dps}, formed in floating point\", F.scale)",
           "return _decide(list(s), F.shape, F.dps - 6, f\"mpmath dps={F.dps}, formed in floating point\", F.scale)",
           k("C31", "C32"), "formed ranks decided with a tolerance 10^6 too loose"),
    # numeric/crosscheck/forming.py
    Mutant("F01", "numeric/crosscheck/forming.py", "a += abs(t)", "a += t", k("C10", "C16", "C04"),
           "the magnitude before cancellation taken with signs"),
    # numeric/crosscheck/configurations.py
    Mutant("G01", "numeric/crosscheck/configurations.py", "cams = {i: camera_at(draw.nonzero_number() * d, draw) for i in range(2, m + 1)}",
           "cams = {i: camera_at(draw.nonzero_number() * d + draw.vec(3, 0, 1), draw) for i in range(2, m + 1)}",
           k("C10", "C04"), "collinear centres that are not collinear"),
    # numeric/motion/algorithm1.py (the one Algorithm 1; the per-trial reference these once mutated was removed)
    Mutant("A01", "numeric/motion/algorithm1.py", "(sgn / np.cbrt(np.prod(S, axis=1)))[:, None] * Tt", "sgn[:, None] * Tt",
           k("C37", files=("tests/test_factorization.py",)), "the normalisation of (64) dropped"),
    Mutant("A02", "numeric/motion/algorithm1.py", "    sgn = np.sign(np.linalg.det(U @ Vt))\n    return sgn[:, None, None]",
           "    sgn = np.ones(len(v))\n    return sgn[:, None, None]",
           k("C37", files=("tests/test_factorization.py",)), "the sign of (63) ignored"),
    Mutant("A03", "numeric/motion/algorithm1.py", 'A = np.einsum("bni,bnj->bnij", y2, y1)',
           'A = np.einsum("bni,bnj->bnij", y1, y2)', k("C37", files=("tests/test_factorization.py",)),
           "the eight-point algorithm estimates E^T"),
    Mutant("A04", "numeric/motion/algorithm1.py", "lam = -sum(np.sum(u * w, -1) for u, w in cols) / uu",
           "lam = sum(np.sum(u * w, -1) for u, w in cols) / uu", k("C37"), "the sign of the depths of (61)"),
    Mutant("A05", "numeric/motion/algorithm1.py", "P = np.concatenate([a[:, :, None, None] * Ki, Di], axis=3)",
           "P = np.concatenate([Ki, Di], axis=3)", k("C37"), "the depths dropped from P_i"),
    # numeric/motion/tracks.py: the same steps over tracks
    Mutant("A06", "numeric/motion/tracks.py", "    st.triangulate(a, points_only=options.start == \"eight-point\")",
           "    st.triangulate(a)", ("tests/test_factorization.py",), "the paper's start (two-view depths from the points) taken with the line rows"),
    # the ideal catalogue: wrong varieties, wrong generator sets, a wrong kernel
    Mutant("Y01", "theory/families.py", "value = P[i] * (X if lid is None else points4[lid])",
           "value = P[1] * (X if lid is None else points4[lid])", ("tests/test_catalogue.py",),
           "every view images the point through camera 1"),
    Mutant("Y02", "theory/families.py", "(P[i] * X).cross(P[i][:, :3] * directions[lid])",
           "(P[i] * X).cross(directions[lid])", ("tests/test_catalogue.py",), "line directions not rotated into the view"),
    Mutant("Y03", "theory/families.py", "return (Pb * B) * (Pa * B).adjugate()", "return (Pb * B) * (Pa * B).T",
           ("tests/test_catalogue.py",), "a wrong homography: the plane families lose their classical constraints"),
    Mutant("Y04", "theory/families.py", "return M_l(ls, cams), 2", "return M_l(ls, cams), 1", k("C19", "C26"),
           "lines through a point given the one-line rank bound"),
    Mutant("Y05", "theory/families.py", "for rows in itertools.product(range(3), repeat=4):",
           "for rows in [(0, 0, 0, 0)]:", k("C24"), "one triangulated coplanarity constraint instead of 81"),
    Mutant("P01", "theory/pieces.py", "SAMPLE_MARGIN = 12", "SAMPLE_MARGIN = 0", ("tests/test_catalogue.py",),
           "interpolation stops without spare samples"),
    Mutant("P02", "theory/pieces.py", "basis[:, pivots] = (-top[:, free].T) % p", "basis[:, pivots] = (top[:, free].T) % p",
           k("C26", "C13"), "kernel vectors with the wrong sign (not in the kernel)"),
    Mutant("P03", "theory/pieces.py", "if not f:\n            return True", "if True:\n            return True",
           ("tests/test_catalogue.py",), "every polynomial declared to vanish on the variety"),
    Mutant("N01", "numeric/ideals/arrangements.py", "cams[i] = camera_at(t * d, draw)", "cams[i] = camera_at(t * draw.nonzero(), draw)",
           k("C26", "C13"), "collinear centres that are not collinear"),
)

PRED = "tests/test_predicates.py"
BOUND = "tests/test_bound_and_noise.py"
EXPERIMENT = "tests/test_experiment.py"
FACT = "tests/test_factorization.py"
CHECK = "tests/test_check_cli.py"
TRACKS = ("tests/test_track_scores.py", "tests/test_dataset_check.py")
DEFS = ("tests/test_definitions.py",)

# The code that decides what the ledger, the catalogue and the experiment report (issue 17): proofs, classical
# constraints, the claims' checks, predicates, rank cases and templates, bundle adjustment and its bound, the noise
# model, the simulation's statistics, the batched algorithms, the catalogue, mvrank check and the real-data modules.
DECIDERS = (
    # theory/proofs.py
    Mutant("Q01", "theory/proofs.py", "return all(sp.cancel(sp.together(e)) == 0 for e in A)",
           "return any(sp.cancel(sp.together(e)) == 0 for e in A)", ("tests/test_proof_identities.py",),
           "all -> any: a matrix is zero as soon as one entry is"),
    Mutant("Q02", "theory/proofs.py", "out[i] = cams[i].Pi * X / lam[i - 1]", "out[i] = cams[i].Pi * X / lam[0]",
           k("C01"), "every image divided by the first depth (an index)"),
    Mutant("Q03", "theory/proofs.py", "E[4, 4] = -1", "E[4, 4] = 1", k("C03"), "the column operation of Lemma 1 with a sign"),
    Mutant("Q04", "theory/proofs.py", "printed_differs |= not is_zero(sp.Matrix([Mpl[k, 1] - printed]))",
           "printed_differs |= is_zero(sp.Matrix([Mpl[k, 1] - printed]))", k("C20"),
           "the misprint of (38) reported the other way round"),
    Mutant("Q05", "theory/proofs.py", "reduced[r, :] = reduced[r, :] - reduced[r, 3] / nrm * reduced[0, :]",
           "reduced[r, :] = reduced[r, :] + reduced[r, 3] / nrm * reduced[0, :]", k("C11"),
           "the row operation of Lemma 2 with a sign"),
    Mutant("Q06", "theory/proofs.py", "return {i: hat(Pi(i) * Xo) * (Pi(i) * v) for i in range(1, m + 1)}",
           "return {i: hat(Pi(i) * Xo) * (Pi(1) * v) for i in range(1, m + 1)}", k("C02"),
           "the coimages of (9) with view 1's direction in every view"),
    # theory/classical.py
    Mutant("L01", "theory/classical.py", "F[j, i] = (-1) ** (i + j) * _det(", "F[j, i] = (-1) ** i * _det(", k("C06"),
           "a wrong sign pattern in the fundamental matrix (17.3)"),
    Mutant("L02", "theory/classical.py", "_drop_row(a, i), b.row(q), c.row(r)).det(", "_drop_row(a, i), b.row(r), c.row(q)).det(",
           k("C07", "C18"), "the trifocal tensor's slices transposed"),
    Mutant("L03", "theory/classical.py", "return [sp.expand(e) for e in hat(f1) * t]", "return [sp.expand(e) for e in t]",
           k("C13"), "the line-line-line relation without its cross product with l_1"),
    Mutant("L04", "theory/classical.py", "X = (pi2 * w).col_join(-(pi1 * w))", "X = (pi2 * w).col_join(pi1 * w)", k("C22"),
           "the point of the plane on the ray with a sign (a wrong homography)"),
    Mutant("L05", "theory/classical.py", "return [H.row(r) * P for r in range(3)]", "return [H.row(r) * P for r in range(2)]",
           k("C08", "C19", files=("tests/test_catalogue.py",)), "a point's plane set with two of its three planes"),
    Mutant("L06", "theory/classical.py", "_drop_row(a, i), b.row(q), c.row(r)).det(", "_drop_row(a, i), c.row(r), b.row(q)).det(",
           k("C07", "C18", "C13"), "the rows of b and c swapped in the trifocal determinant",
           equivalent="swapping two rows of a determinant negates it: every entry of the tensor, so every trilinear "
                      "relation, changes sign, and names (equal up to a constant), spans and ideals do not change"),
    # claims/*.py
    Mutant("K04", "claims/cases.py", "return rank in want if isinstance(want, (set, frozenset, range, tuple, list)) else rank == want",
           "return rank in want if isinstance(want, (set, frozenset, range, tuple, list)) else rank <= want", (PRED,),
           "a rank case accepts a rank lower than it predicts"),
    Mutant("K05", "claims/cases.py", "        if paper is not None and not _ok(r, paper) and label not in self.paper_misses:\n"
           "            self.paper_misses.append(label)\n", "", k("C25", files=(PRED,)), "a rank case never records the paper's misses"),
    Mutant("K06", "claims/core.py", 'return "holds-generic" if generic else "holds"', 'return "holds"', k("C25", "C27"),
           "generic statements decided as unconditional"),
    Mutant("K07", "claims/points.py", "and all(v < 1e-45 for v in n[\"residual by vector\"].values())",
           "and all(v < 1e-5 for v in n[\"residual by vector\"].values())", (PRED,),
           "the kernel residual tolerance widened 10^40"),
    Mutant("K08", "claims/lines.py", 'lambda sc, m: {"X_o": _mp_vec(sc.X), "V": _mp_vec(sc.V)}', 'lambda sc, m: {"X_o": _mp_vec(sc.X)}',
           k("C02"), "the kernel cross-check of (13) on one of its two vectors"),
    Mutant("K09", "claims/factorization.py", "for r in range(rows)]", "for r in range(rows // 4)]", k("C34"),
           "the kernel check of (60) over a quarter of the rows"),
    Mutant("K10", "claims/line_ideals.py", 'C26_SEEDS = {"generic": 2601, "collinear": 2602}',
           'C26_SEEDS = {"generic": 2601, "collinear": 2601}',
           k("C26"), "the collinear cross-check draws from the generic one's seed"),
    Mutant("K11", "claims/line_ideals.py", "cams[seed] = random_cameras(4, rng)", "cams[seed] = random_cameras(4, random.Random(131))",
           k("C13"), "the second camera set drawn from the first one's seed"),
    Mutant("K12", "claims/ideals.py", 'own = cf.point_on_baseline(3, FloatDraw(964), view=2)',
           'own = cf.point_on_baseline(3, FloatDraw(964), view=3)', k("C09"),
           "the printed exception's float scene on the other baseline"),
    Mutant("K13", "claims/points.py", "for a, b in zip(col, o)]).rank == 1 for o in others)",
           "for a, b in zip(col, o)]).rank <= 2 for o in others)", (PRED,),
           "proportionality that every pair of columns passes (<= 2 for == 1)"),
    Mutant("K14", "claims/catalogue.py", 'if not rs:\n        return "no rows"', 'if not rs:\n        return "ideal"', (PRED,),
           "no rows read as equality with the ideal"),
    Mutant("K15", "claims/incidence.py", "if len(rows) != 2 or len(others) != 1 or len(cols) != 2 or max(cols) >= 3:",
           "if len(cols) != 2 or max(cols) >= 3:", (PRED,), "a minor with two non-plane rows taken as a (47) minor"),
    Mutant("K16", "claims/degenerate.py", 'f"10^{math.floor(math.log10(run.margin()))}"',
           'f"10^{math.ceil(math.log10(run.margin()))}"', k("C31", "C32"), "the margins of C31 and C32 rounded up"),
    Mutant("K17", "claims/experiment.py", '"interval": simulation.pct(simulation.CI_LEVEL)', '"interval": "95 %"', (PRED,),
           "C38's interval level written into the finding"),
    Mutant("K18", "claims/universal.py", 'n["largest gap value"] <= n["auc goal"]', 'n["largest gap value"] <= 10 * n["auc goal"]',
           (PRED,), "C29's real-data goal widened tenfold"),
    Mutant("K19", "claims/factorization.py", "ALG1_TOL = 1e-9", "ALG1_TOL = 1e-3", (PRED,),
           "'to rounding error' widened to 1e-3"),
    Mutant("K20", "claims/line_ideals.py", 'return lambda n: pred(n) if n["seeds agree"] and n["camera draws differ"] else None',
           "return pred", (PRED,), "C13 decided whether or not its two camera draws agree"),
    Mutant("K21", "claims/lines.py", 'least = min(least, abs(det_values(F, rows, [k, 3])) / F.scale ** 2)',
           'least = min(least, abs(det_values(F, rows, [k, (k + 1) % 3])) / F.scale ** 2)', k("C14"),
           "C14's control of (26) computed on (25)'s columns"),
    # numeric/motion/bundle.py
    Mutant("B01", "numeric/motion/bundle.py",
           'ok = bool(r["stopped"][0]) and cost_explained(prob, cost) and bool(np.all(r["rho"][0] > 0))',
           'ok = bool(r["stopped"][0])', (BOUND,), "bundle adjustment converged without its plausibility test"),
    Mutant("B02", "numeric/motion/bundle.py", '(list(range(3 * i, 3 * i + 3)), np.degrees(1.0) * np.eye(3))',
           '(list(range(3 * i, 3 * i + 3)), np.degrees(np.sqrt(2.0)) * np.eye(3))', (BOUND,),
           "the Cramer-Rao bound on rotation multiplied by sqrt 2"),
    Mutant("B03", "numeric/motion/bundle.py", "out.append(((l - c * lh) / (self.p.sigma_line / np.sqrt(2))).ravel())",
           "out.append(((l - c * lh) / self.p.sigma_line).ravel())", (BOUND,),
           "the bound's line residuals whitened by sigma_l instead of sigma_l / sqrt 2"),
    Mutant("B04", "numeric/motion/bundle.py", "                         np.sqrt(2) / sigma_line)", "                         1 / sigma_line)",
           (BOUND, EXPERIMENT), "bundle adjustment's line residuals whitened by sigma_l"),
    Mutant("B05", "numeric/motion/bundle.py",
           'ok = bool(r["stopped"][0]) and cost_explained(prob, cost) and bool(np.all(r["rho"][0] > 0))',
           'ok = bool(r["stopped"][0]) and cost_explained(prob, cost)', (BOUND,), "converged ignores corners behind view 1"),
    Mutant("B06", "numeric/motion/bundle.py", "return bool(2 * cost <= scale * chi2.ppf(CONVERGED_QUANTILE, nu))",
           "return bool(2 * cost <= 100 * scale * chi2.ppf(CONVERGED_QUANTILE, nu))", (BOUND,),
           "the plausibility test widened 100x"),
    Mutant("B07", "numeric/motion/bundle.py", "lines = 2 * m * len(prob.edges) if prob.use_lines else 0",
           "lines = 3 * m * len(prob.edges) if prob.use_lines else 0", (BOUND,),
           "three degrees of freedom per line image (the audit's 719)"),
    Mutant("B08", "numeric/motion/bundle.py", "return 2.0 * 2 * m * n + 8.0 * lines - 2.0 * params",
           "return 2.0 * 2 * m * n + 4.0 * lines - 2.0 * params", (BOUND,),
           "the line residuals' variance taken as chi^2_2's"),
    Mutant("B09", "numeric/motion/bundle.py", "best = min(runs, key=lambda k: runs[k].cost)",
           "best = max(runs, key=lambda k: runs[k].cost)", (EXPERIMENT,), "multistart keeps the largest cost"),
    Mutant("B10", "numeric/motion/lm.py", "Dc[..., c, 3 + c] = 1.0 if rho is None else rho",
           "Dc[..., c, 3 + c] = 1.0", ("tests/test_factorization.py",),
           "the inverse-depth Jacobian of a point image in T without its rho"),
    # numeric/motion/tracks.py
    Mutant("V01", "numeric/motion/tracks.py", "        if best is None or sigma < best[0]:",
           "        if True:", ("tests/test_reconstruct.py",), "the last trimming pass kept, not the best"),
    Mutant("V02", "numeric/motion/tracks.py", "        self.L0 /= s\n        self.E /= s",
           "        self.L0 /= s", ("tests/test_reconstruct.py",), "the lines' end points left at the old scale"),
    Mutant("V03", "numeric/motion/tracks.py",
           "                l = self.ll[v][ok]\n                l = l / np.linalg.norm(l[:, :2], axis=1, keepdims=True)",
           "                l = self.ll[v][ok]", ("tests/test_reconstruct.py",),
           "a line's rows not in units of image distance"),
    # numeric/motion/cubes.py
    Mutant("U01", "numeric/motion/cubes.py", "per_corner.append(perturb_lines(l[inc], deg, rng))", "per_corner.append(unique[-1][inc])",
           (BOUND,), "per-corner line noise reusing the shared edge lines"),
    Mutant("U02", "numeric/motion/cubes.py", "ang = np.radians(rng.normal(0, deg, size=l.shape[:-1]))[..., None]",
           "ang = rng.normal(0, deg, size=l.shape[:-1])[..., None]", (BOUND,), "line noise in radians where degrees are meant"),
    Mutant("U03", "numeric/motion/cubes.py", "x[:, :2] += rng.normal(0, noise_px * config.pixel, size=(len(X), 2))",
           "x[:, :2] += rng.normal(0, noise_px * config.pixel, size=(1, 2))", (BOUND,),
           "one point-noise draw shared by every corner of a view"),
    Mutant("U04", "numeric/motion/cubes.py", "deg = config.line_noise_deg * noise_px / 5.0", "deg = config.line_noise_deg * noise_px / 10.0",
           (BOUND,), "line noise at half the recorded level"),
    Mutant("U05", "numeric/motion/cubes.py", "axis -= np.sum(axis * l, axis=-1, keepdims=True) * l\n", "", (BOUND,),
           "the rotation axis of the line noise not orthogonal to the line"),
    # numeric/motion/simulation.py
    Mutant("S07", "numeric/motion/simulation.py", "return lev * config.pixel, float(np.radians(config.line_noise_deg * lev / 5))",
           "return lev * config.pixel, float(config.line_noise_deg * lev / 5)", (EXPERIMENT,),
           "bundle adjustment's line weight in degrees for radians"),
    Mutant("S08", "numeric/motion/errors.py", "    return np.degrees(np.arctan2(sin, cos))", "    return np.arctan2(sin, cos)",
           (EXPERIMENT,), "rotation errors in radians"),
    Mutant("S09", "numeric/motion/simulation.py", 'd = np.asarray(level["points"][key]) - np.asarray(level["mixed"][key])',
           'd = np.asarray(level["mixed"][key]) - np.asarray(level["points"][key])', (EXPERIMENT,),
           "the paired difference the other way round"),
    Mutant("S10", "numeric/motion/simulation.py", "tail = round(100 * (1 - CI_LEVEL) / 2, 9)", "tail = round(100 * (1 - CI_LEVEL), 9)", (EXPERIMENT,),
           "a two-sided interval cut on one side's level"),
    Mutant("S11", "numeric/motion/simulation.py", "return min(1.0, 2 * tail)", "return min(1.0, tail)", (EXPERIMENT,),
           "a one-sided sign test reported as two-sided"),
    Mutant("S12", "numeric/motion/simulation.py", "np.random.SeedSequence([seed, int(round(1000 * px)), trial])",
           "np.random.SeedSequence([seed, trial])", (EXPERIMENT,), "every level reuses the same noise draws"),
    # numeric/motion/algorithm1.py
    Mutant("H01", "numeric/motion/algorithm1.py", "conv = np.linalg.norm(new - a, axis=1) <= eps", "conv = np.linalg.norm(new - a, axis=1) <= 1e6 * eps",
           (EXPERIMENT,), "Algorithm 1's stopping tolerance widened 10^6"),
    Mutant("H02", "numeric/motion/algorithm1.py", "    return -np.sum(u * v, -1) / np.sum(u * u, -1)", "    return np.sum(u * v, -1) / np.sum(u * u, -1)",
           (FACT,), "the two-view depths with the wrong sign"),
    Mutant("H03", "numeric/motion/algorithm1.py", "(sgn / np.cbrt(np.prod(S, axis=1)))[:, None] * Tt", "(sgn / np.prod(S, axis=1))[:, None] * Tt",
           (FACT, EXPERIMENT), "the translation scale of (64) without the cube root"),
    Mutant("H04", "numeric/motion/algorithm1.py", "        T[active] /= scale[:, :, None]\n", "", (FACT, EXPERIMENT),
           "translations not rescaled with lambda_1^1 = 1"),
    Mutant("H05", "numeric/motion/algorithm1.py", "    s = np.sqrt(2) / d\n", "    s = 2 / d\n", (EXPERIMENT, FACT),
           "Hartley's normalisation to mean distance 2 instead of sqrt 2 (with noise the algebraic least squares of "
           "the eight-point algorithm depends on it)"),
    # numeric/ideals/catalogue.py
    Mutant("G02", "theory/ladder.py", "    for v, dv in enumerate(d):\n        if dv:",
           "    for v, dv in enumerate(d[:-1]):\n        if dv:", k("C19", files=("tests/test_catalogue.py",)),
           "the lower-degree pieces lifted from all views but the last"),
    Mutant("G05", "theory/ladder.py",
           "        self.bases[d] = IDEAL if a == h else (np.zeros((0, n), dtype=np.int64) if a == n else value)\n",
           "        self.bases[d] = IDEAL\n", k("C13", files=("tests/test_catalogue.py", "tests/test_arrangements.py")),
           "a generated piece that falls short taken for the ideal's in the degrees above"),
    Mutant("G06", "theory/classes.py", "    forced = sum(structural)\n", "    forced = 0\n", ("tests/test_classes.py",),
           "the class of lines: the roots through a centre that every slice has not subtracted from the bound"),
    Mutant("G07", "theory/classes.py", "    if all(any(A[i] * z) for i in views):\n        return 1",
           "    if True:\n        return 1", ("tests/test_classes.py",),
           "the class of a linear family: a solution at a centre counted as a point of V"),
    Mutant("G08", "theory/annihilators.py", "        free &= lows[:, k] == 0", "        pass",
           ("tests/test_annihilators.py",),
           "the inverse system's parametrisation: a monomial given by every variable dividing it, not the first"),
    Mutant("G09", "theory/annihilators.py", "    for v, low, A in sorted(parts, key=lambda t: t[0] == v0):",
           "    for v, low, A in [t for t in parts if t[0] != v0]:", ("tests/test_annihilators.py",),
           "the annihilator without the conditions of the parametrising view (its contractions left unchecked)"),
    Mutant("G03", "numeric/ideals/catalogue.py", "certified = None if known_dim is None else known_dim == piece.dim_ideal",
           "certified = None if known_dim is None else known_dim <= piece.dim_ideal",
           k("C08", files=("tests/test_catalogue.py",)), "a piece certified when the known generators span less than it"),
    Mutant("G04", "numeric/ideals/catalogue.py", 'top = max((r["multidegree"] for r in res["rows"]), default=None)',
           'top = min((r["multidegree"] for r in res["rows"]), default=None)',
           ("tests/test_catalogue.py", "tests/test_cli.py"),
           "a table's status: saturation read at the lowest piece, not the top one"),
    # numeric/measured/scene_file.py, scene_rank.py
    Mutant("W01", "numeric/measured/scene_rank.py", "    return _scaled(M, blocks, _block_scales(M, blocks))", "    return M", (CHECK,),
           "mvrank check without the per-row-block normalisation"),
    Mutant("W02", "numeric/measured/scene_file.py", "    s = max(abs(e) for e in raw.cams[ref - 1].R)", "    s = 1", (CHECK,),
           "mvrank check without the reference camera's normalisation"),
    Mutant("W03", "numeric/measured/scene_rank.py", "    return 2 if case1 else 1", "    return 1", (CHECK,),
           "Theorem 1's bound without its case 1"),
    Mutant("W04", "numeric/measured/scene_rank.py", "ok = dof == 0 or c / self.sigma ** 2 <= thr", "ok = dof == 0 or c / self.sigma <= thr",
           (CHECK,), "the chi-square statistic divided by sigma, not sigma^2"),
    # real-data modules
    Mutant("D01", "numeric/measured/track_scores.py", "    return chi2, 2 * k - 3\n\n\ndef point_view_residuals",
           "    return chi2, 2 * k - 2\n\n\ndef point_view_residuals", TRACKS, "the degrees of freedom of a point track"),
    Mutant("D02", "numeric/measured/track_scores.py", "    Q[:, 3, 2] = 1.0\n", "    Q[:, 3, 2] = 0.0\n", TRACKS,
           "the line statistic loses M_l's T column"),
    Mutant("D10", "numeric/measured/track_scores.py", "    B = orthonormal_complement(w)                                        # (n, 3, 2)",
           "    B = -orthonormal_complement(w)                                       # (n, 3, 2)", TRACKS,
           "the basis of w-perp in the line statistic negated",
           equivalent="B -> -B negates the residual r, its derivatives O_i and G and so A^T C^-1 r, while C = diag(C_i) "
                      "+ G G^T and A are unchanged: both terms of chi^2 are quadratic in the negated quantities"),
    Mutant("D03", "numeric/measured/track_check.py", "c[sel] = np.fmin(c[sel], np.fmin.reduce(cc.reshape(k - 1, len(sel)), axis=0))",
           "c[sel] = np.fmin.reduce(cc.reshape(k - 1, len(sel)), axis=0)", TRACKS,
           "the smallest line statistic over the references forgets reference 0"),
    Mutant("D04", "numeric/measured/track_check.py", "return float(np.sqrt(np.median(chi2[ok] / chi2_dist.ppf(0.5, dof[ok]))))",
           "return float(np.sqrt(np.median(chi2[ok] / dof[ok])))", TRACKS,
           "the robust noise estimate scaled by the mean, not the median, of chi^2"),
    Mutant("D05", "numeric/measured/mismatch.py", "r[len(neg):].sum() - len(pos) * (len(pos) + 1) / 2",
           "r[len(neg):].sum() - len(pos) * (len(pos) - 1) / 2", TRACKS, "the Mann-Whitney AUC off by its rank offset"),
    Mutant("D06", "numeric/measured/colmap_model.py", "for q in seen], dtype=float).reshape(-1, 2) - HALF",
           "for q in seen], dtype=float).reshape(-1, 2)", ("tests/test_colmap_models.py",),
           "COLMAP's pixel-centre convention dropped"),
    Mutant("D07", "numeric/measured/readers.py", "flip = bool(len(w)) and np.count_nonzero(w < 0) > np.count_nonzero(w > 0)",
           "flip = bool(len(w)) and np.count_nonzero(w < 0) < np.count_nonzero(w > 0)", ("tests/test_readers.py",) + TRACKS,
           "cameras oriented with the scene behind them"),
    Mutant("D08", "numeric/measured/transfer.py", "        return (v[:, 0] / v[:, 1])[:, None] * x1",
           "        return (v[:, 1] / v[:, 0])[:, None] * x1", TRACKS, "the transferred point's depth inverted"),
    Mutant("D09", "numeric/measured/dataset.py", "    K = K / K[2, 2]\n", "", ("tests/test_readers.py",) + TRACKS,
           "intrinsics not normalised to K[2, 2] = 1"),
    # the kinds of bug a committed file alone would let through (each killed by tests/test_definitions.py alone,
    # which reads no committed file): the benchmark's statistics, transfer's camera and units, the numbers a user
    # reads, readers on non-canonical and boundary input, the solvers' rare branches and tolerances
    Mutant("E01", "numeric/measured/mismatch.py", "r[len(neg):].sum() - len(pos) * (len(pos) + 1) / 2",
           "r[len(neg):].sum() - len(pos) * (len(pos) + 1) / 2 + 1", DEFS, "the AUC's rank sum off by one"),
    Mutant("E02", "numeric/measured/mismatch.py", "thr = np.quantile(neg, 1 - false_alarm, method=\"higher\")",
           "thr = np.quantile(neg, 1 - 2 * false_alarm, method=\"higher\")", DEFS,
           "the detection threshold at the wrong quantile of the negatives"),
    Mutant("E03", "numeric/measured/mismatch.py", "np.random.SeedSequence([seed, ds_index, kind_id, how_id, rep])",
           "np.random.SeedSequence([seed, ds_index, kind_id, how_id, 0])", DEFS, "every replicate reuses one seed"),
    Mutant("E04", "numeric/measured/transfer.py", "Ph = g.V.rows(idx).reordered([keep[0], held]).P[:, 1]",
           "Ph = g.V.rows(idx).reordered([keep[0], keep[-1]]).P[:, 1]", DEFS,
           "transfer into a kept view's camera instead of the held-out one"),
    Mutant("E05", "numeric/measured/transfer.py", "/ np.linalg.norm(ln[:, :2], axis=-1)[:, None, None]",
           "/ np.linalg.norm(ln, axis=-1)[:, None, None]", DEFS, "a line's transfer error not in pixels"),
    Mutant("E06", "numeric/measured/track_check.py", "score = np.sqrt(np.where(fin, c, 0.0) / d)",
           "score = np.sqrt(np.where(fin, c, 0.0) / (d + 1))", DEFS,
           "a track's score normalised by D + 1"),
    Mutant("E07", "numeric/measured/track_check.py", "ok = loo[best, np.arange(len(idx))] / sigma ** 2 <= threshold(dof, alpha)",
           "ok = loo[best, np.arange(len(idx))] / sigma <= threshold(dof, alpha)", DEFS,
           "\"consistent without its suspect view\" decided with sigma for sigma^2"),
    Mutant("E08", "numeric/motion/reconstruct.py",
           "radius = np.sqrt(np.mean(np.sum((truth[keep] - truth[keep].mean(0)) ** 2, 1)))",
           "radius = np.sqrt(np.mean(np.sum(truth[keep] ** 2, 1)))", DEFS,
           "the structure error's radius about the camera, not the points' centroid"),
    Mutant("E09", "numeric/measured/camera_models.py", "    K[0, 2] -= HALF\n", "    K[0, 2] -= 0.0\n",
           ("tests/test_colmap_models.py",), "a COLMAP principal point read without its half-pixel shift"),
    Mutant("E10", "numeric/measured/readers.py", "            if idx >= sizes[v]:", "            if idx > sizes[v]:", DEFS,
           "a match index equal to the count accepted"),
    Mutant("E11", "numeric/motion/lm.py", "        better = c < cost[active]", "        better = np.isfinite(c)",
           DEFS, "Levenberg-Marquardt accepts a step that raises the cost"),
    Mutant("E12", "numeric/motion/lm.py", "        s.put(acc, new.take(np.flatnonzero(better)))",
           "        s.put(active, new)", DEFS,
           "with no step left that lowers the cost, the last refused trial returned"),
    Mutant("E13", "numeric/motion/simulation.py", "REACHED_RTOL = 1e-6", "REACHED_RTOL = 1e-2", DEFS,
           "the oracle's \"reached\" tolerance widened 10^4-fold"),
    # the margins of float decisions (issue 26): a rank decision's distance from its tolerance, the pairs an AUC
    # margin's floor counts
    Mutant("E14", "numeric/crosscheck/ranks.py", "        return float(min(kept, dropped))",
           "        return float(kept)", ("tests/test_precision.py",), "a rank margin that ignores the dropped side"),
    Mutant("E15", "numeric/measured/mismatch.py", "np.searchsorted(p, neg - width, side=\"left\")",
           "np.searchsorted(p, neg - width, side=\"right\")", DEFS, "near ties that leave out equal scores"),
)


def snapshot(dst: Path) -> None:
    """The tracked files as they are now in the working tree (taken once, so edits during a run do not leak in)."""
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    for f in files:
        if f.startswith("tools/") or not (ROOT / f).exists():
            continue
        (dst / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / f, dst / f)


SNAPSHOT: list[Path] = []


def _copy_tree(dst: Path) -> None:
    shutil.copytree(SNAPSHOT[0], dst, dirs_exist_ok=True)


def _pytest(cwd: Path, args, timeout: int) -> tuple[bool, str, str]:
    """(killed, the test that failed first, pytest's last line)."""
    env = {**os.environ, "PYTHONPATH": str(cwd), "HYPOTHESIS_PROFILE": "dev", "OPENBLAS_NUM_THREADS": "1"}
    try:
        p = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-rfE", "-p", "no:cacheprovider", *args], cwd=cwd,
                           env=env, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return True, "(timeout)", "timeout (counted as killed)"
    out = p.stdout.strip().splitlines()
    failed = next((ln.split(" ", 1)[1].split(" - ")[0] for ln in out if ln.startswith(("FAILED ", "ERROR "))), "")
    return p.returncode != 0, failed, (out or [""])[-1]


def line_of(mu: Mutant) -> int:
    """The line (1-based, in the tree as it is now) where the mutated text starts."""
    src = (ROOT / mu.path).read_text()
    return src[:src.index(mu.old)].count("\n") + 1 if mu.old in src else 0


def run_mutant(mu: Mutant, full: bool, timeout: int) -> dict:
    t = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix=f"mut-{mu.id}-") as d:
        dst = Path(d)
        _copy_tree(dst)
        src = (dst / mu.path).read_text()
        if src.count(mu.old) != 1:
            return {"id": mu.id, "status": "invalid", "by": "", "test": "", "detail": f"pattern found {src.count(mu.old)} "
                    "times", "seconds": 0}
        (dst / mu.path).write_text(src.replace(mu.old, mu.new))
        killed, test, tail = _pytest(dst, mu.tests, timeout)
        how = "selection"
        if not killed and full and not mu.equivalent:
            killed, test, tail = _pytest(dst, [], 3 * timeout)
            how = "full run"
    status = "killed" if killed else ("equivalent" if mu.equivalent else "survived")
    return {"id": mu.id, "status": status, "by": how, "test": test, "detail": tail,
            "seconds": round(time.perf_counter() - t, 1)}


def report(results: list[dict], command: str, wall: float) -> str:
    by_id = {mu.id: mu for mu in CATALOGUE + DECIDERS}
    killed = sum(r["status"] == "killed" for r in results)
    equivalent = [r for r in results if r["status"] == "equivalent"]
    survived = [r for r in results if r["status"] in ("survived", "invalid")]
    new = sum(1 for r in results if by_id[r["id"]] in DECIDERS)
    lines = ["# Mutation run", "", f"`{command}`: {killed} of {len(results)} mutants killed, {len(equivalent)} argued "
             f"equivalent, {len(survived)} survived; {wall:.0f} s wall on {os.cpu_count()} cores "
             f"({new} of the mutants are in the deciding code: proofs, classical constraints, claims, bundle "
             "adjustment, noise model, simulation, batch, catalogue, mvrank check, real data).", "",
             "A mutant is one textual change, applied alone in a copy of the tree; it is killed when the test named "
             "fails (the first failure of `pytest -x` on the mutant's selection, or with `--full-for-survivors` on the "
             "whole default run). An equivalent mutant cannot change a result; the argument is given beside it.", "",
             "| mutant | file:line | change | status | killed by | seconds |", "|---|---|---|---|---|---|"]
    for r in results:
        mu = by_id[r["id"]]
        what = mu.what + (f" — *equivalent:* {mu.equivalent}" if mu.equivalent else "")
        test = f"`{r['test']}`" if r["test"] else (r["detail"] if r["status"] != "equivalent" else "-")
        lines.append(f"| {mu.id} | `{mu.path}:{line_of(mu)}` | {what.replace('|', '/')} | **{r['status']}** | "
                     f"{test.replace('|', '/')} ({r['by']}) | {r['seconds']} |")
    return "\n".join(lines) + "\n"


def merged(previous: str, run: str, command: str, wall: float) -> str:
    """The report ``previous`` with the rows of this run's mutants replaced by ``run``'s, a new mutant's row added
    after the last row of its letter (in a report that has that letter), every row's ``file:line`` read again from
    the catalogue (code moves), the counts recomputed from the rows, and this run named."""
    import re
    by_id = {mu.id: mu for mu in CATALOGUE + DECIDERS}
    row = re.compile(r"^\| ([A-Z]\d\d) \| `[^`]*` \|")
    fresh = {m.group(1): line for line in run.splitlines() if (m := row.match(line))}
    out, rows = [], []
    for line in previous.splitlines():
        m = row.match(line)
        if m:
            line = fresh.pop(m.group(1), line)
            mu = by_id[m.group(1)]
            line = row.sub(f"| {mu.id} | `{mu.path}:{line_of(mu)}` |", line)
            rows.append(line)
        out.append(line)
    letters = {r[2] for r in rows}
    for mid in [i for i in fresh if i[0] in letters]:
        last = max(k for k, line in enumerate(out) if (m := row.match(line)) and m.group(1)[0] == mid[0])
        out.insert(last + 1, fresh[mid])
        rows.append(fresh.pop(mid))
    status = [re.search(r"\*\*(\w+)\*\*", r).group(1) for r in rows]
    head = (f"{status.count('killed')} of {len(rows)} mutants killed, {status.count('equivalent')} argued equivalent, "
            f"{len(rows) - status.count('killed') - status.count('equivalent')} survived")
    if not rows or len(fresh) == len({m.group(1) for line in run.splitlines() if (m := row.match(line))}):
        return previous                          # none of this run's mutants is in this report
    out[2] = re.sub(r"\d+ of \d+ mutants killed, \d+ argued equivalent, \d+ survived", head, out[2], count=1) \
        + f" Rerun after a change and merged here: `{command}` ({wall:.0f} s)."
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only", nargs="*")
    ap.add_argument("--full-for-survivors", action="store_true")
    ap.add_argument("--timeout", type=int, default=600)
    ap.add_argument("--out", default=None, help="write the report (markdown) here")
    ap.add_argument("--merge", nargs="*", default=[], help="merge this run's rows into the reports here, each row "
                    "into the report that has it (docs/mutation.md, docs/mutation-definitions.md)")
    a = ap.parse_args(argv)
    todo = [mu for mu in CATALOGUE + DECIDERS if not a.only or mu.id in a.only]
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="mut-base-") as base:
        snapshot(Path(base))
        SNAPSHOT[:] = [Path(base)]
        with ThreadPoolExecutor(max_workers=max(1, a.jobs)) as ex:
            results = list(ex.map(lambda mu: run_mutant(mu, a.full_for_survivors, a.timeout), todo))
    wall = time.perf_counter() - t0
    command = "python tools/mutation.py " + " ".join(argv if argv is not None else sys.argv[1:])
    text = report(results, command.strip(), wall)
    print(text)
    if a.out:
        Path(a.out).write_text(text)
    for path in a.merge:
        Path(path).write_text(merged(Path(path).read_text(), text, command.strip(), wall))
    return 0 if all(r["status"] in ("killed", "equivalent") for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
