"""docs/colmap.md, "Check a COLMAP model": the page's example model and every output on it, generated.

The example, data/colmap/model-house-opencv/, is the VGG Model House sequence (data/vgg/model-house) moved into
per-image OPENCV cameras with its real residuals kept (numeric/measured/synthetic_colmap.py:distorted_sequence),
written by pycolmap in COLMAP's binary format.

    python tools/colmap_page.py            # rewrites data/colmap/model-house-opencv/ and docs/colmap.md
    python tools/colmap_page.py --page     # only the page, from the committed model
"""
from __future__ import annotations

import contextlib
import io
import shutil
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mvrank.cli import main as mvrank  # noqa: E402

MODEL = "data/colmap/model-house-opencv"
COMMANDS = [
    ["check", MODEL],
    ["check", MODEL, "--json"],
    ["check", MODEL, "--write-filtered", "FILTERED"],
    ["check", "FILTERED", "--noise-from", "FIRST"],
    ["check", "FILTERED"],
]
TIMING = "checked in "
SHOWN_DIGITS = 6        # the JSON excerpt's floats: a median of closed forms, equal to ~1e-12 on any machine


def write_model() -> None:
    from numeric.measured import synthetic_colmap as sc
    from numeric.measured.colmap_model import write_colmap
    from numeric.measured.readers import read_dataset
    ds = sc.distorted_sequence(read_dataset(ROOT / "data" / "vgg" / "model-house"), "OPENCV")
    out = ROOT / MODEL
    shutil.rmtree(out, ignore_errors=True)
    write_colmap(ds, out, binary=True)


def run(args: list[str]) -> tuple[int, str]:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = mvrank(args)
    return rc, buf.getvalue()


def outputs() -> list[tuple[str, int, str]]:
    """(command line, exit status, output) of every example, the timing line's number replaced by 'N'."""
    import os
    here = os.getcwd()
    os.chdir(ROOT)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            filtered = str(Path(tmp) / "house-filtered")
            first = Path(tmp) / "house.json"
            first.write_text(run(["check", MODEL, "--json"])[1])
            got = []
            for cmd in COMMANDS:
                args = [filtered if a == "FILTERED" else str(first) if a == "FIRST" else a for a in cmd]
                rc, text = run(args)
                text = text.replace(filtered, "house-filtered")
                if "--json" in cmd:
                    import json
                    doc = json.loads(text)
                    doc["tracks"] = doc["tracks"][:2]
                    doc["images"] = doc["images"][:2]
                    doc["summary"]["seconds"] = doc["summary"]["read_seconds"] = "N"
                    from mvrank.motion import _significant
                    text = json.dumps(_significant(doc, SHOWN_DIGITS), indent=1) + "\n"
                text = "\n".join(ln if not ln.startswith(TIMING) else TIMING + "N s" for ln in text.splitlines()) + "\n"
                shown = " ".join("house-filtered" if a == "FILTERED" else "house.json" if a == "FIRST" else a
                                 for a in cmd)
                got.append((f"mvrank {shown}", rc, text))
            return got
    finally:
        os.chdir(here)


INTRO = """# Check a COLMAP model

`mvrank check MODEL` reads a COLMAP sparse model as COLMAP writes it (`sparse/0/` with `cameras`, `images`,
`points3D` in `.bin` or `.txt`, and `rigs`/`frames` from COLMAP 3.12 on) through pycolmap, COLMAP's own
bindings: every camera model COLMAP has, one camera per image or shared. It tests every 3-D point's track against
the rank condition of its multiple-view matrix and says which tracks the noise cannot explain, which image is to
blame, and how to take the result back into COLMAP.

**The noise lives in the image as taken.** Each observation is mapped to its calibrated ray by the camera model,
and its pixel noise is carried through the Jacobian of that map, so the statistic is the first-order version of
maximum-likelihood triangulation in the distorted image. Against that gold standard (triangulation through the
full camera model, chi-square at the same false-alarm rate) the whole-track statistic (`--test track`) agrees at
Cohen's kappa >= {kappa_min:.3f} on every model measured, up to {views_max} per-image distorted cameras
(docs/realdata/colmap-agreement.md); one isotropic sigma in the undistorted image, the usual shortcut, falls to
{und_min:.3f}.

**One bad observation.** By default point tracks are decided by the test of one observation: each observation's
w-test, its share of the track's rank statistic (the drop when it is left out), read under a noise level per
image and a scale mixture fitted to the residuals beside a class of bad observations; the track is flagged when
its largest w-test is beyond the Bonferroni bound over its observations, so the false-alarm rate holds at every
track length. Measured on five real COLMAP models with planted bad observations, against COLMAP's re-fitted 4 px
reprojection filter and pycolmap's bundle adjustment: docs/realdata/verification.md. `--test track` is the
whole-track chi-square test under one Gaussian sigma.

**Output.** The summary per kind, the noise level sigma (estimated robustly from the tracks, or `--sigma-px`), a
robust sigma per image, the fitted noise model, and the flagged tracks with the largest score (`-log10 p` of the
track's test), each with its suspect image: the image whose observation, left out, makes the track consistent
("drop that observation"), or the one that fits worst when no single image explains it ("drop the whole track").
Ids are COLMAP's POINT3D_IDs; `--json` gives every track with `id`, `images` (names, parallel to `views`), its
`p` and `score`, `chi2` (the whole track's, normalised by sigma^2, with `dof` degrees of freedom), the suspect,
and per observation, parallel to `views`, COLMAP's `image_ids` and `point2D_idx`, the `residual_px` (its
reprojection error at the fit), `w`, `w_dof` and `p_obs`; then a per-image summary and, in the summary, the noise
model.

**Exit status.** 0 once the check has run (flagged tracks are results, not errors); `--fail-on-flag` makes it 1
when any track is flagged, for scripts; 2 for bad input (every malformed file is one line naming it); 130 when
interrupted.

**Taking it back.** `--write-filtered DIR` writes the model without what the check rejects (the suspect
observation where leaving it out makes the track consistent, the whole track otherwise) in the input's format,
to a new directory, through pycolmap: COLMAP and every tool that reads its models read it. It counts every
observation it removes, those of the tracks dropped whole included. From Python, `mvrank.check(reconstruction)`
runs the same check on a `pycolmap.Reconstruction` in memory and returns typed records (docs/guide/check.md).

**Limits.** The model's files together at most `--max-model-bytes` (default 4 GB); the track table is dense, 4
bytes per track and image. Measured time and memory against images and tracks: docs/realdata/colmap-speed.md.
Points seen in fewer than 2 images, images without a pose and observations outside the camera model's
invertible domain are skipped and counted in the notes.

The example below is `data/colmap/model-house-opencv/`: the VGG Model House sequence moved into per-image
OPENCV cameras with its real residuals kept, written by pycolmap (`python tools/colmap_page.py`, which also
regenerates this page; the timing lines are shown as `N`, the JSON excerpt's numbers to 6 digits and its
first two tracks and images).
"""


OUTRO = """The filtered model checked at the noise model that filtered it (`--noise-from` the first run's `--json`)
flags what the filter left; checked from scratch, its noise model is fitted anew on the cleaner tracks (narrower),
so tracks that were within the first threshold can be over the second.
"""


def agreement_numbers() -> dict:
    """The numbers the page quotes, from docs/realdata/colmap-agreement.json."""
    import json
    rows = json.loads((ROOT / "docs" / "realdata" / "colmap-agreement.json").read_text())["rows"]
    return {"kappa_min": min(r["kappa"] for r in rows), "views_max": max(r["views"] for r in rows),
            "und_min": min(r["undistorted_kappa"] for r in rows)}


def to_markdown(got) -> str:
    out = [INTRO.format(**agreement_numbers())]
    for cmd, rc, text in got:
        out += [f"```\n$ {cmd}        # exit status {rc}\n{text}```", ""]
    return "\n".join(out) + OUTRO


def main() -> int:
    if "--page" not in sys.argv:
        write_model()
    page = to_markdown(outputs())
    (ROOT / "docs" / "colmap.md").write_text(page)
    print("wrote docs/colmap.md", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
