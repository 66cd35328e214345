"""Constraint tables, the claims ledger, consistency checks of a user's features, the precision study and the
Section 7 experiment, for 'Rank Conditions on the Multiple-View Matrix' (Ma, Huang, Vidal, Kosecka, Sastry 2004).

Every error a user can cause is reported as one line ``mvrank: error: ...`` with exit status 2, before any work
starts; Ctrl-C stops every command (worker processes included) with exit status 130 and leaves output files as
they were.

This module is the parser and the dispatch; each command lives in its own module: :mod:`mvrank.tables`,
:mod:`mvrank.verify` (verify, precision), :mod:`mvrank.checks` (check, benchmark), :mod:`mvrank.motion` (reconstruct,
simulate), :mod:`mvrank.ideals`; :mod:`mvrank.common` holds what they share, :mod:`mvrank.output` the files.
"""
from __future__ import annotations

import argparse
import os
import sys

from numeric.base import limits as L

from .checks import cmd_benchmark, cmd_check
from .common import UsageError, _Parser, bar, int_in, package_version, parse_views, progress
from .engine import add_scheduler_option, run_tasks
from .motion import RECONSTRUCT_METHODS, cmd_reconstruct, cmd_simulate
from .tables import cmd_tables
from .verify import cmd_precision, cmd_verify

COMMANDS = {
    "tables": "constraint tables of every instance of the multiple-view matrix",
    "verify": "run every claim's checks and write the ledger",
    "check": "is a set of mixed features, or every track of a measured dataset, consistent with the rank conditions?",
    "benchmark": "the mismatch and transfer benchmark on real measurements",
    "precision": "the precision study: float64 against mpmath 30/50/100 digits near degeneracies",
    "simulate": "the Section 7 experiment: Algorithm 1, points only against mixed features, under noise",
    "ideals": "the ideal catalogue: true ideals against minors and classical constraints, per family and cameras",
    "reconstruct": "motion and structure of a measured sequence by the eight-point algorithm and Algorithm 1, against "
                   "the sequence's cameras",
}


def cmd_ideals(args) -> int:
    from .ideals import run
    return run(args, parse_views, lambda f, items, jobs: run_tasks(f, items, jobs, args.scheduler), bar, progress,
               UsageError)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="mvrank", description=__doc__.split("\n\n")[0].replace("\n", " "),
                epilog="Run 'mvrank COMMAND --help' for a command's options.")
    p.add_argument("--version", action="version", version=f"mvrank {package_version()}")
    sub = p.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")
    jobs = int_in("--jobs", *L.JOBS)
    lo, hi = L.TABLE_VIEWS

    t = sub.add_parser("tables", help=COMMANDS["tables"], description=COMMANDS["tables"])
    t.add_argument("--views", help=f"views: N, A..B or A,B with {lo} <= N <= {hi} (default: 2..4)")
    t.add_argument("--patterns", nargs="+", help="patterns such as ppp lpp pll+plane (one letter a view, p or l; the "
                   f"first is D_1), or the special instances {', '.join(L.SPECIAL_INSTANCES)} (default: every pattern of "
                   "the views, with and without the plane row, and the special instances)")
    t.add_argument("--format", choices=["md", "tex", "csv", "json", "all"], default="all",
                   help="which files to write (default: all four)")
    t.add_argument("--out", default="mvrank-out/tables", help="output directory, or - for standard output with one "
                   "--format (default: mvrank-out/tables)")
    t.add_argument("--jobs", type=jobs, default=2, help=f"worker processes, {L.JOBS[0]}..{L.JOBS[1]} (default: 2)")
    t.add_argument("--force", action="store_true", help="let a partial run (--views/--patterns) replace a complete one")
    t.set_defaults(func=cmd_tables)

    v = sub.add_parser("verify", help=COMMANDS["verify"], description=COMMANDS["verify"])
    v.add_argument("claims", nargs="*", help="claim ids such as C08 (default: all)")
    v.add_argument("--out", default="mvrank-out/ledger", help="output directory (default: mvrank-out/ledger)")
    v.add_argument("--exhaustive", action="store_true", help="also run the exhaustive checks")
    v.add_argument("--force", action="store_true", help="let a run of some claims replace a ledger of all of them")
    v.add_argument("--update", action="store_true", help="rerun only the claims named and replace their rows in the "
                   "complete ledger in --out (the other rows as they are)")
    v.set_defaults(func=cmd_verify)

    c = sub.add_parser("check", help=COMMANDS["check"], description=COMMANDS["check"] + ". SCENE is a JSON scene "
                       "(one point and lines through it; format in the README) or a dataset directory (the VGG layout "
                       "or a COLMAP model, binary or text, any camera model): every point track in >= 2 views and line "
                       "track in >= 3 views is tested. Noise model: each corner's pixel coordinates (in the image as "
                       "taken, before any undistortion) and each segment end point's carry independent Gaussian noise "
                       "of --sigma-px in each coordinate (for lines only the end points' distances to the line "
                       "matter). Exit status: a scene 0 consistent, 1 not; a dataset 0 once checked (flagged tracks "
                       "are results), 1 with --fail-on-flag when any track is flagged; 2 bad input; 130 "
                       "interrupted.")
    c.add_argument("scene", nargs="+", metavar="SCENE", help="scene JSON, or one or more dataset directories "
                   "(several: each a task on --jobs worker processes or --scheduler, the reports in the order given)")
    c.add_argument("--sigma-px", type=float, help="noise level in pixels per image coordinate (image units for a "
                   "camera without K); datasets: estimated per kind from the tracks when not given; scenes: the rank "
                   "is then decided by a chi-square test instead of the singular-value rule")
    c.add_argument("--false-alarm", type=float, default=0.01, help="false-alarm rate of the noise test per track or "
                   "scene (default: 0.01)")
    c.add_argument("--dps", type=int, default=50, help=f"scenes: mpmath digits for the SVD, {L.DPS[0]}..{L.DPS[1]} "
                   "(default: 50)")
    c.add_argument("--tol", type=float, help="scenes: a relative singular-value tolerance instead of the rule (the "
                   "exact rule for rationals, float64's for decimals, or the noise test with --sigma-px)")
    c.add_argument("--top", type=int_in("--top", 0, 100000), default=10,
                   help="datasets: how many of the worst flagged tracks to list (default: 10)")
    c.add_argument("--json", action="store_true", help="machine-readable output (strict JSON)")
    c.add_argument("--noise", choices=("uniform", "image"), default="uniform", help="datasets: the whole-track "
                   "test's noise model (--test track): one "
                   "sigma per kind (uniform, default), or a relative sigma fitted per image and kind, segments' end "
                   "points also scaled by sqrt(median length / length) (image; docs/realdata/noise-models.md)")
    c.add_argument("--test", choices=("observation", "track"), default="observation", help="datasets: how "
                   "tracks are decided: the test of one observation, each observation's w-test of the rank condition "
                   "against the Bonferroni bound over the track, under a noise level per image and a scale mixture "
                   "fitted to the residuals beside a class of bad observations, with each observation's IMAGE_ID, "
                   "POINT2D_IDX, residual, statistic and p-value in --json (observation, default); or the whole "
                   "track's chi-square test of the rank condition under one Gaussian sigma (track). Point and line "
                   "tracks each get their own noise model (docs/realdata/verification.md measures both tests on "
                   "real COLMAP models, docs/realdata/benchmark.md on the VGG sequences)")
    c.add_argument("--noise-from", metavar="JSON", help="datasets (the test of one observation): reuse the noise models "
                   "(sigma, image levels, mixture; the points' and the lines') that an earlier 'mvrank check --json' recorded, instead of "
                   "fitting one (to re-check a filtered model at the noise model of the first run)")
    c.add_argument("--write-filtered", metavar="DIR", help="datasets: write the dataset without what the check "
                   "rejects (a flagged track's suspect observation where leaving it out makes the track consistent, "
                   "the whole track otherwise) to the new directory DIR, in the input's format")
    c.add_argument("--fail-on-flag", action="store_true", help="datasets: exit 1 when any track is flagged (for "
                   "scripts)")
    c.add_argument("--max-model-bytes", type=int_in("--max-model-bytes", 1, 10 ** 15), default=L.MODEL_MAX_BYTES,
                   help=f"COLMAP models: refuse one whose files take more bytes (default: {L.MODEL_MAX_BYTES})")
    c.add_argument("--jobs", type=jobs, default=2, help="several datasets: worker processes (default: 2)")
    add_scheduler_option(c, "datasets (several)")
    c.set_defaults(func=cmd_check)

    b = sub.add_parser("benchmark", help=COMMANDS["benchmark"], description=COMMANDS["benchmark"] + ": mismatches "
                       "planted into real tracks (random, nearest at >= 3 px, and for points epipolar-consistent), found "
                       "by the rank test, the naive singular value, maximum-likelihood triangulation and pairwise "
                       "epipolar tests; and feature transfer to a held-out view.")
    b.add_argument("datasets", nargs="*", help="dataset directories (default: the three sequences in data/vgg)")
    b.add_argument("--share", type=float, default=0.2, help="share of the tracks in >= 3 views planted per replicate "
                   "(default: 0.2)")
    b.add_argument("--replicates", type=int_in("--replicates", 1, 1000), default=5,
                   help="replicates, pooled (default: 5)")
    b.add_argument("--seed", type=int_in("--seed", *L.SIM_SEED), default=2004, help="seed (default: 2004)")
    b.add_argument("--out", default="mvrank-out/benchmark", help="output directory (default: mvrank-out/benchmark)")
    b.add_argument("--force", action="store_true", help="let a run on other datasets replace a complete one")
    b.set_defaults(func=cmd_benchmark)

    rc = sub.add_parser("reconstruct", help=COMMANDS["reconstruct"], description=COMMANDS["reconstruct"] + ". R, T "
                        "are the motion of each view relative to the reference view in calibrated coordinates "
                        "(lambda x_i = R_i X + T_i, X in the reference view's frame; T up to scale). Errors: rotation "
                        "and translation direction (degrees) against the cameras decomposed from the dataset's P, "
                        "structure against its 3-D points after a similarity alignment.")
    rc.add_argument("dataset", help="dataset directory (the VGG layout or a COLMAP model, binary or text)")
    rc.add_argument("--method", choices=("all",) + RECONSTRUCT_METHODS, default="all",
                    help="eight-point (pairwise, reference to each view), incremental (the view graph's initial pair, "
                    "every view it connects posed by pycolmap's robust estimators, bundle adjustment as views are "
                    "added), points (Algorithm 1, points only, from the incremental result), mixed (Algorithm 1 "
                    "with free lines and the point-on-line incidences found in the data; skipped without lines), "
                    "bundle-adjustment (mvrank's Levenberg-Marquardt, from the incremental result), "
                    "pycolmap-bundle-adjustment (pycolmap's, from the same start on the same observations); "
                    "default: all. A method that fails is reported with its reason, the others are kept, and the "
                    "exit status is 1; progress goes to stderr")
    rc.add_argument("--reference", type=int_in("--reference", 0, 100000), default=0,
                    help="the reference view, 0-based (default: 0)")
    rc.add_argument("--loss", choices=("squared", "huber"), default="squared",
                    help="both bundle adjustments' loss on the observations the incremental filter kept: squared "
                    "(default; what COLMAP's own bundle adjustment minimises, so a COLMAP model's poses are its "
                    "optimum) or huber (at 1.345 sigma)")
    rc.add_argument("--json", action="store_true", help="machine-readable output (strict JSON)")
    rc.set_defaults(func=cmd_reconstruct)

    pr = sub.add_parser("precision", help=COMMANDS["precision"], description=COMMANDS["precision"])
    pr.add_argument("--out", default="mvrank-out/precision", help="output directory (default: mvrank-out/precision)")
    pr.add_argument("--max-k", type=int_in("--max-k", *L.PRECISION_MAX_K), default=110,
                    help=f"eps runs over 10^-1 .. 10^-max_k, {L.PRECISION_MAX_K[0]}..{L.PRECISION_MAX_K[1]} (default: 110)")
    pr.add_argument("--force", action="store_true", help="let a shorter run replace a complete one")
    pr.set_defaults(func=cmd_precision)

    sm = sub.add_parser("simulate", help=COMMANDS["simulate"], description=COMMANDS["simulate"])
    sm.add_argument("--trials", type=int_in("--trials", *L.SIM_TRIALS), default=50,
                    help=f"trials per noise level, {L.SIM_TRIALS[0]}..{L.SIM_TRIALS[1]} (default: 50; the paper: 1000)")
    sm.add_argument("--levels", default="0,1,2,3,4,5", help="point noise in pixels, comma-separated, "
                    f"{L.SIM_LEVELS_PX[0]:g}..{L.SIM_LEVELS_PX[1]:g}; lines get level/5 degrees (default: 0,1,2,3,4,5)")
    sm.add_argument("--seed", type=int_in("--seed", *L.SIM_SEED), default=7,
                    help=f"seed of the noise, {L.SIM_SEED[0]}..{L.SIM_SEED[1]} (default: 7)")
    sm.add_argument("--line-noise", type=float, default=1.0, help="line noise in degrees at 5 px, scaled with the point "
                    "noise (default: 1.0, the text; the caption of Fig. 13 says 0.5)")
    sm.add_argument("--rotated-cubes", action="store_true", help="turn each cube about its centre (default: axis-aligned)")
    sm.add_argument("--edges", choices=["once", "per-corner"], default="once", help="each edge one image line shared by its "
                    "corners, or measured separately at each corner (default: once)")
    sm.add_argument("--methods", default=",".join(("eight-point", "points", "mixed", "bundle-adjustment")),
                    help="comma-separated, of eight-point, points, mixed, bundle-adjustment (points and mixed are always "
                    "run: the paired comparison needs them) (default: all four)")
    sm.add_argument("--jobs", type=jobs, default=2, help=f"worker processes over the levels, {L.JOBS[0]}..{L.JOBS[1]} "
                    "(default: 2)")
    add_scheduler_option(sm, "levels' trials")
    sm.add_argument("--ba-max-iter", type=int_in("--ba-max-iter", *L.SIM_BA_MAX_ITER), default=L.BA_MAX_ITER,
                    help=f"at most this many Levenberg-Marquardt iterations of bundle adjustment per trial (default "
                         f"{L.BA_MAX_ITER}); a trial that reaches it counts as not converged")
    sm.add_argument("--gzip-trials", action="store_true", help="write the per-trial records as trials.jsonl.gz "
                    "(gzip without a timestamp, so the file is reproducible byte for byte) instead of trials.jsonl")
    sm.add_argument("--out", default="mvrank-out/simulation", help="output directory (default: mvrank-out/simulation)")
    sm.set_defaults(func=cmd_simulate)

    from .ideals import add_parser as add_ideals
    add_ideals(sub, jobs, COMMANDS["ideals"], cmd_ideals, int_in)
    return p


def short_usage() -> str:
    width = max(map(len, COMMANDS))
    return ("usage: mvrank COMMAND [options]   (mvrank COMMAND --help for the options)\ncommands:\n"
            + "\n".join(f"  {k:<{width}}  {v}" for k, v in COMMANDS.items()) + "\n")


def _pin_blas_threads() -> None:
    """One BLAS thread per process (set before numpy loads; inherited by worker processes): parallelism is --jobs."""
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")


def main(argv: list[str] | None = None) -> int:
    from .output import OutputError
    _pin_blas_threads()
    argv = sys.argv[1:] if argv is None else argv
    if not argv:
        sys.stderr.write(short_usage())
        return 2
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):
            sys.stderr.write(short_usage())
            return 2
        return args.func(args)
    except (UsageError, OutputError) as e:
        print(f"mvrank: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("mvrank: interrupted", file=sys.stderr)
        return 130
