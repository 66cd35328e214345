"""Build, execute and refresh the notebooks: ``notebooks/src/NN_name.py`` (percent format: ``# %%`` code cells,
``# %% [markdown]`` cells) becomes ``notebooks/NN_name.ipynb``, executed from a clean kernel with its outputs kept.

    python tools/notebooks.py            # rebuild and execute every notebook, refresh the README's tour excerpts
    python tools/notebooks.py --check    # execute and compare with what is committed (exit 1 if anything differs)

The sources are plain Python so that a diff is reviewable; the ``.ipynb`` files carry the outputs a reader sees
on a fresh checkout. Text outputs are compared without execution counts, timings or image data, and decimals up to one unit in
the last printed place (:func:`same_text`).
"""
from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import nbformat
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "notebooks" / "src"
OUT = ROOT / "notebooks"
CELL_TIMEOUT = 240


def cells_of(source: str) -> list:
    """Percent-format cells: ``# %% [markdown]`` starts a markdown cell (its lines without ``# ``), ``# %%`` code."""
    cells, kind, lines = [], None, []

    def flush():
        text = "\n".join(lines).strip("\n")
        if kind == "markdown":
            cells.append(nbformat.v4.new_markdown_cell(re.sub(r"^# ?", "", text, flags=re.M)))
        elif kind == "code" and text:
            cells.append(nbformat.v4.new_code_cell(text))
    for line in source.splitlines():
        if line.startswith("# %%"):
            flush()
            kind, lines = ("markdown" if "[markdown]" in line else "code"), []
        elif kind is not None:
            lines.append(line)
    flush()
    return cells


def build(src: Path):
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nb.cells = cells_of(src.read_text())
    return nb


def execute(nb):
    NotebookClient(nb, timeout=CELL_TIMEOUT, kernel_name="python3", resources={"metadata": {"path": str(ROOT)}}).execute()
    for c in nb.cells:
        c.metadata.pop("execution", None)
    return nb


def text_outputs(nb) -> list:
    """Per code cell, its text outputs (stream text, text/plain results, errors), for comparison. Consecutive
    pieces of one stream are joined: where the kernel cuts a stream depends on timing, not on the code."""
    out = []
    for c in nb.cells:
        if c.cell_type != "code":
            continue
        texts, last = [], None
        for o in c.get("outputs", []):
            if o.output_type == "stream":
                if last == o.name:
                    texts[-1] += o.text
                else:
                    texts.append(o.text)
                last = o.name
                continue
            last = None
            if o.output_type in ("execute_result", "display_data"):
                texts.append(o.get("data", {}).get("text/plain", "") if "image/png" not in o.get("data", {}) else "<image>")
            elif o.output_type == "error":
                texts.append(f"{o.ename}: {o.evalue}")
        out.append(texts)
    return out


_NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


def _last_place(token: str) -> float:
    """One unit in the last printed place of a decimal token (``0.25`` -> 0.01, ``1.5e-3`` -> 1e-4)."""
    mant, _, exp = token.lower().lstrip("+-").partition("e")
    decimals = len(mant.partition(".")[2])
    return 10.0 ** (int(exp or 0) - decimals)


def same_text(a: str, b: str) -> bool:
    """Equal, except that a number printed with a decimal point or an exponent may differ by one unit in its last
    printed place: a float printed to a few digits may round the other way under another numpy or BLAS. Integers
    (ranks, dimensions, counts) and every other character must agree exactly."""
    if a == b:
        return True
    ta, tb = _NUMBER.split(a), _NUMBER.split(b)
    na, nb = _NUMBER.findall(a), _NUMBER.findall(b)
    if ta != tb or len(na) != len(nb):
        return False
    for x, y in zip(na, nb):
        if x == y:
            continue
        if not any(ch in x + y for ch in ".eE"):
            return False
        if abs(float(x) - float(y)) > 1.0001 * max(_last_place(x), _last_place(y)):
            return False
    return True


def same_outputs(committed: list, fresh: list) -> bool:
    """:func:`text_outputs` of two runs agree cell by cell, output by output, up to :func:`same_text`."""
    return len(committed) == len(fresh) and all(
        len(c) == len(f) and all(same_text(x, y) for x, y in zip(c, f)) for c, f in zip(committed, fresh))


# The README's tour: each excerpt is the head of a real command's output, between <!-- tour:NAME --> markers.
TOUR = {
    "tables": (["tables", "--patterns", "ppp", "lpp", "--format", "md", "--out", "-"], 14),
    "check": (["check", "examples/mismatch.json"], 12),
    "ideals": (["ideals", "--family", "lines", "--views", "4", "--cameras", "collinear", "--format", "md", "--out", "-"], 22),
    "simulate": (["simulate", "--trials", "5", "--levels", "2", "--methods", "eight-point,points,mixed", "--out",
                  "{tmp}"], None),
    "precision": (["precision", "--max-k", "16", "--out", "{tmp}"], None),
}
TOUR_FILES = {"simulate": ("simulation.md", 12), "precision": ("precision.md", 10)}


def tour_excerpt(name: str) -> str:
    """Run the tour command ``name`` and return the head of its output (stdout, or the file it writes)."""
    import subprocess
    import tempfile
    argv, lines = TOUR[name]
    with tempfile.TemporaryDirectory() as tmp:
        argv = [a.replace("{tmp}", tmp) for a in argv]
        res = subprocess.run([sys.executable, "-m", "mvrank.cli", *argv], cwd=ROOT, capture_output=True, text=True,
                             timeout=600)
        if name in TOUR_FILES:
            fname, lines = TOUR_FILES[name]
            text = (Path(tmp) / fname).read_text()
        else:
            text = res.stdout
    head = text.splitlines()[:lines]
    return "    $ mvrank " + " ".join(a if a != tmp else "DIR" for a in argv).replace(tmp, "DIR") + "\n" + \
        "\n".join(("    " + ln).rstrip() for ln in head) + "\n    ...\n"


def readme_with_tour(text: str) -> str:
    for name in TOUR:
        pattern = re.compile(rf"(<!-- tour:{name} -->\n).*?(<!-- /tour -->)", re.S)
        if not pattern.search(text):
            raise SystemExit(f"README.md has no <!-- tour:{name} --> block")
        excerpt = tour_excerpt(name)
        text = pattern.sub(lambda m: m.group(1) + "\n" + excerpt + "\n" + m.group(2), text)
    return text


def notebooks() -> list[Path]:
    return sorted(SRC.glob("[0-9][0-9]_*.py"))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="compare with the committed outputs instead of writing")
    ap.add_argument("names", nargs="*", help="notebook names (default: all)")
    args = ap.parse_args(argv)
    bad = 0
    for src in notebooks():
        if args.names and src.stem not in args.names:
            continue
        target = OUT / f"{src.stem}.ipynb"
        nb = execute(build(src))
        if args.check:
            same = target.exists() and same_outputs(text_outputs(nbformat.read(target, as_version=4)), text_outputs(nb))
            print(f"{src.stem}: {'current' if same else 'DIFFERS'}")
            bad += not same
        else:
            nbformat.write(nb, target)
            print(f"wrote {target.relative_to(ROOT)}")
    if not args.names:
        readme = ROOT / "README.md"
        fresh = readme_with_tour(readme.read_text())
        if args.check:
            same = same_text(readme.read_text(), fresh)
            print(f"README tour: {'current' if same else 'DIFFERS'}")
            bad += not same
        else:
            readme.write_text(fresh)
            print("refreshed the README's tour")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
