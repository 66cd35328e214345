"""Mutation run over the definitions: each mutant alone, in a copy of the tree, against the tests that should kill it.

    python tools/mutation.py [--jobs 2] [--only ID ...] [--full-for-survivors] [--out docs/mutation.md]

A mutant is a textual change of one line of ``theory/matrices.py``, ``theory/symbols.py``, ``theory/classify.py``,
``theory/families.py``, ``theory/pieces.py``, ``numeric/ranks.py``, ``numeric/factorization.py``,
``numeric/forming.py``, ``numeric/configurations.py`` or ``numeric/arrangements.py`` (it must match exactly once). It is *killed* when ``pytest -x`` on its selection fails. The selection names the tests that
ought to notice (a subset of the default run, for speed); ``--full-for-survivors`` reruns each survivor against the
whole default test run before calling it a survivor. The score and the time are printed and written to ``--out``.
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


def k(*claims: str) -> tuple:
    """The checks and findings of these claims."""
    return (CLAIMS_TESTS, "-k", " or ".join(claims))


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
    # numeric/ranks.py
    Mutant("R01", "numeric/ranks.py", "SAFETY_DIGITS = 3\n", "SAFETY_DIGITS = 9\n", k("C31", "C32") + ("tests/test_precision.py",),
           "rank tolerance loosened by 10^6"),
    Mutant("R02", "numeric/ranks.py", "ref = svals[0] if scale is None else scale", "ref = svals[0]", k("C10", "C16"),
           "the scale before cancellation ignored: rank 0 can never be decided"),
    Mutant("R03", "numeric/ranks.py", "FLOAT64_DIGITS = 53 * math.log10(2)", "FLOAT64_DIGITS = 30",
           ("tests/test_precision.py",), "float64 credited with 30 digits"),
    Mutant("R04", "numeric/ranks.py", "return _decide(list(s), F.shape, F.dps, f\"mpmath dps={F.dps}, formed in floating point\", F.scale)",
           "return _decide(list(s), F.shape, F.dps - 6, f\"mpmath dps={F.dps}, formed in floating point\", F.scale)",
           k("C31", "C32"), "formed ranks decided with a tolerance 10^6 too loose"),
    # numeric/forming.py
    Mutant("F01", "numeric/forming.py", "a += abs(t)", "a += t", k("C10", "C16", "C04"),
           "the magnitude before cancellation taken with signs"),
    # numeric/configurations.py
    Mutant("G01", "numeric/configurations.py", "cams = {i: camera_at(draw.nonzero_number() * d, draw) for i in range(2, m + 1)}",
           "cams = {i: camera_at(draw.nonzero_number() * d + draw.vec(3, 0, 1), draw) for i in range(2, m + 1)}",
           k("C10", "C04"), "collinear centres that are not collinear"),
    # numeric/factorization.py
    Mutant("A01", "numeric/factorization.py", "return sgn * U @ Vt, sgn / np.cbrt(np.prod(S)) * Tt", "return sgn * U @ Vt, sgn * Tt",
           k("C37") + ("tests/test_factorization.py",), "the normalisation of (64) dropped"),
    Mutant("A02", "numeric/factorization.py", "sgn = np.sign(np.linalg.det(U @ Vt))", "sgn = 1.0",
           k("C37") + ("tests/test_factorization.py",), "the sign of (63) ignored"),
    Mutant("A03", "numeric/factorization.py", "A = np.array([np.kron(b, a) for a, b in zip(x1, x2)])",
           "A = np.array([np.kron(a, b) for a, b in zip(x1, x2)])", k("C37") + ("tests/test_factorization.py",),
           "the eight-point algorithm estimates E^T"),
    Mutant("A04", "numeric/factorization.py", "lam.append(-np.dot(u, v) / np.dot(u, u))", "lam.append(np.dot(u, v) / np.dot(u, u))",
           k("C37"), "the sign of the depths of (61)"),
    Mutant("A05", "numeric/factorization.py", "rows.append(np.hstack([lam_j * np.kron(D, a[None, :]), D]))",
           "rows.append(np.hstack([np.kron(D, a[None, :]), D]))", k("C37"), "the depths dropped from P_i"),
    # (not a mutant: dropping "T2 = T2 / lam[0]" is equivalent, since the loop replaces the first motion before use)
    Mutant("A06", "numeric/factorization.py", "        out.append(-np.dot(u, v) / np.dot(u, u))",
           "        out.append(np.dot(u, v) / np.dot(u, u))", k("C37") + ("tests/test_factorization.py",),
           "the sign of the two-view depths (and so the eight-point cheirality test)"),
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
    Mutant("N01", "numeric/arrangements.py", "cams[i] = camera_at(t * d, draw)", "cams[i] = camera_at(t * draw.nonzero(), draw)",
           k("C26", "C13"), "collinear centres that are not collinear"),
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


def _pytest(cwd: Path, args, timeout: int) -> tuple[bool, str]:
    env = {**os.environ, "PYTHONPATH": str(cwd), "HYPOTHESIS_PROFILE": "dev", "OPENBLAS_NUM_THREADS": "1"}
    try:
        p = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *args], cwd=cwd, env=env,
                           capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return True, "timeout (counted as killed)"
    tail = (p.stdout.strip().splitlines() or [""])[-1]
    return p.returncode != 0, tail


def run_mutant(mu: Mutant, full: bool, timeout: int) -> dict:
    t = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix=f"mut-{mu.id}-") as d:
        dst = Path(d)
        _copy_tree(dst)
        src = (dst / mu.path).read_text()
        if src.count(mu.old) != 1:
            return {"id": mu.id, "status": "invalid", "detail": f"pattern found {src.count(mu.old)} times", "seconds": 0}
        (dst / mu.path).write_text(src.replace(mu.old, mu.new))
        killed, tail = _pytest(dst, mu.tests, timeout)
        how = "selection"
        if not killed and full:
            killed, tail = _pytest(dst, [], 3 * timeout)
            how = "full run"
    return {"id": mu.id, "status": "killed" if killed else "survived", "by": how, "detail": tail,
            "seconds": round(time.perf_counter() - t, 1)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only", nargs="*")
    ap.add_argument("--full-for-survivors", action="store_true")
    ap.add_argument("--timeout", type=int, default=600)
    ap.add_argument("--out", default=None, help="write the report (markdown) here")
    a = ap.parse_args(argv)
    todo = [mu for mu in CATALOGUE if not a.only or mu.id in a.only]
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="mut-base-") as base:
        snapshot(Path(base))
        SNAPSHOT[:] = [Path(base)]
        with ThreadPoolExecutor(max_workers=max(1, a.jobs)) as ex:
            results = list(ex.map(lambda mu: run_mutant(mu, a.full_for_survivors, a.timeout), todo))
    wall = time.perf_counter() - t0
    killed = sum(r["status"] == "killed" for r in results)
    lines = ["# Mutation run", "", f"`python tools/mutation.py --jobs {a.jobs}`: {killed} of {len(results)} mutants "
             f"killed in {wall:.0f} s wall.", "", "| mutant | file | change | status | by | seconds | last line |",
             "|---|---|---|---|---|---|---|"]
    by_id = {mu.id: mu for mu in CATALOGUE}
    for r in results:
        mu = by_id[r["id"]]
        lines.append(f"| {mu.id} | `{mu.path}` | {mu.what} | **{r['status']}** | {r.get('by', '')} | {r['seconds']} | "
                     f"{r['detail'].replace('|', '/')} |")
    report = "\n".join(lines) + "\n"
    print(report)
    if a.out:
        Path(a.out).write_text(report)
    return 0 if killed == len(results) else 1


if __name__ == "__main__":
    sys.exit(main())
