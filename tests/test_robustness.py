"""Every command survives a careless user: Ctrl-C, bad output paths, partial runs, numbers, limits, strict JSON, help."""
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from numeric.base import limits as L
from mvrank.cli import main

from .cpu import children_cpu, own_cpu
from .tools import as_read

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
MVRANK = [sys.executable, "-m", "mvrank"]


def _one_error_line(capsys, needle=""):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("mvrank: error:") and needle in err[0], err
    return err[0]


# ---------------------------------------------------------------- Ctrl-C
SIGINT_COMMANDS = {"tables": ["tables", "--views", "4", "--jobs", "2"], "verify": ["verify"], "precision": ["precision"],
                   "simulate": ["simulate", "--trials", "1000", "--methods", "points,mixed"],
                   "ideals": ["ideals", "--jobs", "2"]}


# tables at 4 views: its first line in about 2 s and about a minute of work after it (at 5 views the first line
# took 8-13 s of two busy cores)
@pytest.mark.parametrize("argv, group", [
    pytest.param(argv, group, id=f"{'process-group' if group else 'main-process'}-{name}")
    for group in (False, True) for name, argv in SIGINT_COMMANDS.items()])
def test_one_sigint_stops_the_command_quickly_without_traceback_or_output(argv, group, tmp_path):
    out = tmp_path / "out"
    p = subprocess.Popen(MVRANK + argv + ["--out", str(out)], stderr=subprocess.PIPE, stdout=subprocess.DEVNULL,
                         text=True, cwd=tmp_path, start_new_session=True)
    first = p.stderr.readline()  # the first progress line: the command is at work
    assert first and p.poll() is None, first
    time.sleep(0.5)
    t = time.perf_counter()
    (os.killpg if group else os.kill)(p.pid, signal.SIGINT)
    try:
        rest = p.communicate(timeout=20)[1]
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    took = time.perf_counter() - t
    assert p.returncode == 130, (p.returncode, rest[-2000:])
    assert "Traceback" not in rest and rest.strip().endswith("mvrank: interrupted"), rest[-2000:]
    assert took < 3.0, f"{took:.1f} s from SIGINT to exit"  # the goal is 2 s on a quiet machine
    assert not out.exists() or not any(out.iterdir()), sorted(out.iterdir())


def test_an_interrupt_no_library_can_swallow_ends_the_run_and_removes_staged_files(tmp_path):
    """The handler ends the run itself: a SIGINT that arrives inside code catching everything (as an interrupt inside a
    C extension's initialisation becomes an ImportError that a library's fallback catches) still gives one line,
    status 130 and no temporary file left."""
    script = (
        "import os, signal, sys, time\n"
        "from mvrank import entry\n"
        "from numeric.base import staging\n"
        "signal.signal(signal.SIGINT, entry._on_sigint)\n"
        f"fd, path = staging.mkstemp(prefix='.staged.', dir={str(tmp_path)!r})\n"
        "try:\n"
        "    os.kill(os.getpid(), signal.SIGINT)\n"
        "    time.sleep(5)\n"
        "except BaseException:\n"
        "    pass\n"
        "print('survived', flush=True)\n")
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert p.returncode == 130 and "survived" not in p.stdout, (p.returncode, p.stdout, p.stderr)
    assert p.stderr.strip() == "mvrank: interrupted", p.stderr
    assert not list(tmp_path.iterdir())


# ---------------------------------------------------------------- output targets
@pytest.fixture
def a_file(tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    return f


@pytest.mark.parametrize("cmd", [["tables"], ["verify"], ["precision"], ["simulate"], ["ideals"]], ids=lambda c: c[0])
@pytest.mark.parametrize("target", ["/proc/x", "FILE", "FILE/sub", "/dev/full"])
def test_bad_out_is_refused_before_any_work(cmd, target, a_file, capsys):
    target = target.replace("FILE", str(a_file))
    t = own_cpu()
    assert main(cmd + ["--out", target]) == 2
    assert own_cpu() - t < 2.0       # CPU seconds: refused before any work
    _one_error_line(capsys, "--out")
    assert a_file.read_text() == "x"


def test_tables_to_standard_output_needs_one_format_and_says_so_at_once(capsys):
    t = own_cpu()
    assert main(["tables", "--out", "-"]) == 2
    assert own_cpu() - t < 2.0
    _one_error_line(capsys, "single --format")


def test_a_partial_run_does_not_replace_a_complete_one(tmp_path, capsys):
    out = tmp_path / "ledger"
    out.mkdir()
    (out / "mvrank-run.json").write_text(json.dumps({"command": "mvrank verify", "complete": True}))
    (out / "ledger.md").write_text("complete")
    assert main(["verify", "C01", "--out", str(out)]) == 2
    _one_error_line(capsys, "--force")
    assert (out / "ledger.md").read_text() == "complete"
    assert main(["tables", "--patterns", "pp", "--out", str(out)]) == 2
    assert main(["ideals", "--family", "points", "--views", "2", "--out", str(out)]) == 2
    assert main(["verify", "C01", "--out", str(out), "--force"]) == 0
    assert json.loads((out / "mvrank-run.json").read_text()) == {"command": "mvrank verify C01", "complete": False}


# ---------------------------------------------------------------- numbers a user writes
def _scene(name):
    return json.loads((EXAMPLES / name).read_text())


def _check(doc, tmp_path, *opts):
    f = tmp_path / "scene.json"
    f.write_text(json.dumps(doc))
    p = subprocess.run(MVRANK + ["check", str(f), "--json", *opts], capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


@pytest.mark.parametrize("name", ["consistent.json", "mismatch.json", "case1_degenerate.json"])
def test_scaling_a_feature_by_ten_to_the_sixty_changes_nothing(name, tmp_path, capsys):
    doc = _scene(name)
    base = main(["check", str(EXAMPLES / name), "--json"])
    ref = json.loads(capsys.readouterr().out)
    for k in range(len(doc["features"])):
        for exp in (60, -60):
            d = json.loads(json.dumps(doc))
            feat = d["features"][k]
            kind = "point" if "point" in feat else "line"
            feat[kind] = [_scaled(v, exp) for v in feat[kind]]
            f = tmp_path / "s.json"
            f.write_text(json.dumps(d))
            assert main(["check", str(f), "--json"]) == base
            res = json.loads(capsys.readouterr().out)
            assert (res["rank"], res["consistent"], res["exact_rank_of_input"]) == \
                (ref["rank"], ref["consistent"], ref["exact_rank_of_input"]), (k, exp)


def _scaled(v, exp: int) -> str:
    from fractions import Fraction
    return str(Fraction(str(v)) * Fraction(10) ** exp)


def _strict(text):
    def no(c):
        raise ValueError(f"non-strict JSON constant {c}")
    return json.loads(text, parse_constant=no)


def test_json_output_is_strict_and_huge_numbers_stay_finite(tmp_path):
    rc, out, _ = _check(_scene("mismatch.json"), tmp_path)
    assert rc == 1 and "Infinity" not in out and _strict(out)["gap"] is None or isinstance(_strict(out)["gap"], float)
    doc = _scene("consistent.json")
    doc["features"][0]["point"] = ["1e400", 0, 1]
    rc, out, _ = _check(doc, tmp_path)
    res = _strict(out)
    assert rc in (0, 1) and all(isinstance(s, float) and s < 1e10 for s in res["singular_values"]), res


def _with_first_number(text: str) -> str:
    """consistent.json with the first coordinate of its first point written as ``text`` (raw JSON)."""
    doc = _scene("consistent.json")
    doc["features"][0]["point"][0] = "@"
    return json.dumps(doc).replace('"@"', text, 1)


@pytest.mark.parametrize("make,needle", [
    (lambda: "[" * 100000 + "]" * 100000, "nested too deeply"),
    (lambda: json.dumps({**_scene("consistent.json"), "cameras": [[[[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]]]]}),
     "nested too deeply"),
    (lambda: _with_first_number("9" * 5000), "characters"),
    (lambda: _with_first_number('"1e100000000"'), "exponent"),
    (lambda: _with_first_number("1e100000000"), "exponent"),
    (lambda: json.dumps({**_scene("consistent.json"),
                         "features": _scene("consistent.json")["features"] + [{"view": 2, "line": [1, 2, 3]}] * 60}),
     "features in view 2"),
    (lambda: json.dumps({**_scene("consistent.json"),
                         "features": _scene("consistent.json")["features"] + [{"view": 2, "line": [1, 2, 3]}] * 100000}),
     "bytes"),
    (lambda: json.dumps({**_scene("consistent.json"), "Plane": [0, 0, 1, -5]}), "unknown key 'Plane'"),
    (lambda: json.dumps({**_scene("consistent.json"), "cameras": _scene("consistent.json")["cameras"] * 6}), "at most"),
])
def test_bad_or_oversized_input_gets_one_line_fast(make, needle, tmp_path):
    f = tmp_path / "s.json"
    f.write_text(make())
    t = children_cpu()
    p = subprocess.run(MVRANK + ["check", str(f)], capture_output=True, text=True, timeout=600)
    assert children_cpu() - t < 15     # CPU seconds of the command: it refuses before any work
    assert p.returncode == 2 and "Traceback" not in p.stderr and p.stderr.count("\n") == 1 and needle in p.stderr, \
        p.stderr[-500:]


@pytest.mark.parametrize("argv,needle", [
    (["simulate", "--seed", "-1"], "--seed"), (["simulate", "--levels", "nan"], "--levels"),
    (["simulate", "--levels", "inf"], "--levels"), (["simulate", "--levels", ","], "--levels"),
    (["tables", "--views", ""], "--views"), (["tables", "--patterns", ""], "empty pattern"),
    (["tables", "--patterns", ","], "empty pattern"), (["tables", "--jobs", "0"], "--jobs"),
    (["tables", "--jobs", "-5"], "--jobs"), (["tables", "--jobs", "65"], "--jobs"),
    (["tables", "--patterns", "ppppppppp"], "9 views"), (["precision", "--max-k", "0"], "--max-k"),
])
def test_options_out_of_range_are_refused(argv, needle, capsys):
    assert main(argv) == 2
    _one_error_line(capsys, needle)


def test_special_instances_can_be_chosen_by_name(capsys):
    assert main(["tables", "--patterns", "m2-coplanar", "--format", "json", "--out", "-"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [r["id"] for r in doc["instances"]] == ["m2-coplanar"]


# ---------------------------------------------------------------- help and limits
def test_bare_mvrank_prints_a_short_usage_and_the_commands():
    p = subprocess.run(MVRANK, capture_output=True, text=True)
    assert p.returncode == 2 and p.stderr.startswith("usage:") and p.stderr.count("\n") < 12
    assert all(c in p.stderr for c in ("tables", "verify", "check", "precision", "simulate"))


def test_help_documents_every_option_with_its_default():
    top = subprocess.run(MVRANK + ["--help"], capture_output=True, text=True).stdout
    assert "``" not in top and top.splitlines()[2].startswith("Constraint tables, the claims ledger")
    tables = " ".join(subprocess.run(MVRANK + ["tables", "--help"], capture_output=True, text=True).stdout.split())
    assert "which files to write (default: all four)" in tables and f"{L.TABLE_VIEWS[0]} <= N <= {L.TABLE_VIEWS[1]}" in tables
    sim = " ".join(subprocess.run(MVRANK + ["simulate", "--help"], capture_output=True, text=True).stdout.split())
    assert "seed of the noise" in sim and "(default: 7)" in sim and "(default: 50; the paper: 1000)" in sim
    assert "output directory (default: mvrank-out/simulation)" in sim


def test_the_documentation_states_the_limits_of_the_code():
    pages = [ROOT / "README.md", *sorted((ROOT / "docs" / "guide").glob("*.md"))]
    text = as_read(*pages)
    lo, hi = L.TABLE_VIEWS
    assert f"[--views {lo}..{hi}]" in text and "--views 2..5" not in text
    for phrase in (f"at most {L.CHECK_MAX_VIEWS} views", f"at most {L.CHECK_MAX_FEATURES_PER_VIEW} features per view",
                   f"{L.CHECK_MAX_NUMBER_CHARS} characters", f"exponents of at most {L.CHECK_MAX_EXPONENT}",
                   f"--jobs {L.JOBS[0]}..{L.JOBS[1]}", f"`--ba-max-iter` {L.SIM_BA_MAX_ITER[0]}..{L.SIM_BA_MAX_ITER[1]}",
                   f"default {L.BA_MAX_ITER}), `--jobs`"):
        assert phrase in text, phrase


def test_blas_threads_are_pinned_unless_the_user_chose(monkeypatch):
    from mvrank.cli import _pin_blas_threads
    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    monkeypatch.setenv("OMP_NUM_THREADS", "3")
    _pin_blas_threads()
    assert os.environ["OPENBLAS_NUM_THREADS"] == "1" and os.environ["OMP_NUM_THREADS"] == "3"


# ---------------------------------------------------------------- outputs a reader opens
@pytest.mark.skipif(not any((Path(d) / "pdflatex").exists() for d in os.environ.get("PATH", "").split(":")),
                    reason="pdflatex is not installed")
def test_tables_tex_is_a_standalone_document_that_compiles_and_fits(tmp_path):
    assert main(["tables", "--views", "2", "--format", "tex", "--out", str(tmp_path)]) == 0
    p = subprocess.run(["pdflatex", "-interaction=nonstopmode", "-halt-on-error", "tables.tex"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120)
    log = (tmp_path / "tables.log").read_text(errors="replace")
    assert p.returncode == 0 and (tmp_path / "tables.pdf").exists(), p.stdout[-1000:]
    assert "Overfull \\hbox" not in log


def test_the_ledger_gives_each_claim_a_heading_statement_and_finding():
    md = (ROOT / "docs" / "ledger" / "ledger.md").read_text()
    rows = json.loads((ROOT / "docs" / "ledger" / "ledger.json").read_text())["claims"]
    for r in rows:
        section = md.split(f"\n## {r['id']} {r['slug']}\n", 1)[1].split("\n## ", 1)[0]
        assert f"*Statement.* {r['statement']}." in section and f"*Finding.* {r['finding']}." in section
        assert max(len(line) for line in section.splitlines()) < 3000


def test_every_refuted_or_refined_configuration_is_a_scene_that_mvrank_check_reads():
    rows = json.loads((ROOT / "docs" / "ledger" / "ledger.json").read_text())["claims"]
    scenes = [r for r in rows if "scene" in r]
    assert {r["id"] for r in scenes} >= {"C05", "C09", "C30", "C32", "C33"}
    for r in scenes:
        assert r["verdict"] in ("fails", "refined")
        p = subprocess.run(MVRANK + ["check", str(ROOT / "docs" / "ledger" / r["scene"]["file"]), "--json"],
                           capture_output=True, text=True)
        assert p.returncode in (0, 1) and json.loads(p.stdout)["rank"] == r["scene"]["rank"], (r["id"], p.stderr)


def test_the_documented_check_example_says_what_mvrank_check_says(tmp_path):
    text = (ROOT / "docs" / "guide" / "check.md").read_text()
    block = re.search(r"```json\n(.*?)```", text, re.S).group(1)
    f = tmp_path / "readme.json"
    f.write_text(block)
    rc = main(["check", str(f)])
    said = re.search(r"This example is (consistent|INCONSISTENT)", text).group(1)
    assert rc == (0 if said == "consistent" else 1)
