"""``mvrank reconstruct`` (every method on a measured sequence) and ``mvrank simulate`` (the Section 7 experiment)."""
from __future__ import annotations

import math
import sys
import time
from pathlib import Path

from numeric.base import limits as L

from .common import UsageError, bar, out_dir, progress
from .engine import describe, run_tasks

RECONSTRUCT_METHODS = ("eight-point", "incremental", "points", "mixed", "bundle-adjustment",
                       "pycolmap-bundle-adjustment")  # numeric.motion.reconstruct.METHODS
FAILED = 1          # the exit status when a method that ran failed (its record says why; the others are kept)


def cmd_reconstruct(args) -> int:
    """``mvrank reconstruct DATASET``: every method, side by side, with its errors against the dataset's cameras."""
    from numeric.measured.dataset import DatasetError
    from numeric.measured.readers import read_dataset
    from numeric.motion import reconstruct as rc
    from numeric.motion.tracks import ReconstructionError
    from .output import strict_json
    methods = rc.METHODS if args.method == "all" else (args.method,)
    try:
        ds = read_dataset(Path(args.dataset))
    except DatasetError as e:
        raise UsageError(str(e)) from None
    try:
        doc = rc.reconstruct(ds, methods, args.reference, progress, args.loss)
    except ReconstructionError as e:
        raise UsageError(f"{args.dataset}: {e}") from None
    text = _numbers_on_one_line(strict_json(_significant(doc, RECONSTRUCT_DIGITS), indent=1))
    sys.stdout.write(text + "\n" if args.json else rc.render(doc))
    failed = [r["method"] for r in doc["methods"] if "failed" in r]
    if failed:
        progress(f"{args.dataset}: failed: {', '.join(failed)} (exit status {FAILED})")
    return FAILED if failed else 0


# what the computations carry: bundle adjustment stops at a relative cost decrease of 1e-10 (its parameters within
# 1e-5 relative of the minimum), Algorithm 1 at a change of 1e-8; the digits below move with the BLAS kernel
# (measured: from the 11th on between two OpenBLAS kernels)
RECONSTRUCT_DIGITS = 6
FEWER_DIGITS = {"final_change": 3}   # the last step of the alternation, ~1e-8: a difference of iterates carries 1e-5


def _significant(obj, digits: int):
    """Every float rounded to ``digits`` significant digits (``FEWER_DIGITS`` for the keys named there)."""
    if isinstance(obj, float):
        return float(f"{obj:.{digits}g}")
    if isinstance(obj, dict):
        return {k: _significant(v, min(digits, FEWER_DIGITS.get(k, digits))) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_significant(v, digits) for v in obj]
    return obj


def _numbers_on_one_line(text: str) -> str:
    """Indented JSON with every list of numbers (a row of R, a T) written on one line (still the same JSON)."""
    import re
    return re.sub(r"\[\s*(-?[0-9][-+0-9.eE]*(?:,\s*-?[0-9][-+0-9.eE]*)*)\s*\]",
                  lambda m: "[" + ", ".join(x.strip() for x in m.group(1).split(",")) + "]", text)


def _simulate_level(job):
    from numeric.motion import cubes
    from numeric.motion import simulation
    px, first, trials, seed, cfg, methods, ba_max_iter = job
    config = cubes.SceneConfig(**cfg)
    bound = (simulation.cramer_rao_level(px, config), simulation.information_bounds(px, config)) if first == 0 else None
    return simulation.run_level(px, trials, seed, config, methods, ba_max_iter, first), bound


def _chunks(trials: int, jobs: int) -> list[tuple[int, int]]:
    """A level's trials in ``jobs`` consecutive ranges (first, count) when there are enough of them to share: the
    levels differ in cost by a factor of 10, so whole levels would leave a worker idle."""
    k = jobs if trials >= 100 else 1
    edges = [trials * i // k for i in range(k + 1)]
    return [(a, b - a) for a, b in zip(edges, edges[1:])]


def cmd_simulate(args) -> int:
    from numeric.motion import cubes
    from numeric.motion import simulation
    from .output import manifest, strict_json, write_atomically
    lo, hi = L.SIM_LEVELS_PX
    try:
        levels = tuple(float(v) for v in args.levels.split(",") if v.strip())
    except ValueError:
        raise UsageError(f"--levels: expected comma-separated pixel values (got {args.levels!r})") from None
    if not levels or any(not math.isfinite(v) or not lo <= v <= hi for v in levels):
        raise UsageError(f"--levels: pixel noise levels must be finite numbers from {lo:g} to {hi:g} (got {args.levels!r})")
    if not (math.isfinite(args.line_noise) and 0 <= args.line_noise <= 10):
        raise UsageError(f"--line-noise: degrees at 5 px, from 0 to 10 (got {args.line_noise})")
    cfg = {"rotated": args.rotated_cubes, "line_noise_deg": args.line_noise, "edge_measurement": args.edges}
    methods = tuple(m.strip() for m in args.methods.split(",") if m.strip())
    bad = [m for m in methods if m not in simulation.ALL_METHODS]
    if bad or not methods:
        raise UsageError(f"--methods: choose from {','.join(simulation.ALL_METHODS)} (got {args.methods!r})")
    if "points" not in methods or "mixed" not in methods:
        methods = tuple(dict.fromkeys(methods + ("points", "mixed")))  # the paired comparison needs both
    out = out_dir(args, True)
    t0 = time.perf_counter()
    per_level, bounds, parts = {}, {}, {}
    jobs = [(px, a, n, args.seed, cfg, methods, args.ba_max_iter) for px in levels for a, n in _chunks(args.trials, args.jobs)]
    jobs.sort(key=lambda j: -j[0])          # the costly levels first, so the last tasks are the short ones
    need = {px: sum(1 for j in jobs if j[0] == px) for px in levels}
    progress(f"mvrank simulate: {args.trials} trials x {len(levels)} noise levels, {', '.join(methods)}; "
             f"{len(jobs)} tasks on {describe(min(args.jobs, len(jobs)), args.scheduler)}")
    bar(0, len(levels), "noise levels", t0)
    for (px, first, n, *_), (res, bound) in run_tasks(_simulate_level, jobs, min(args.jobs, len(jobs)),
                                                               args.scheduler):
        parts.setdefault(px, {})[first] = res
        if bound is not None:
            bounds[str(px)] = bound
        if len(parts[px]) < need[px]:
            progress(f"{px} px: trials {first}..{first + n - 1} done ({len(parts[px])} of {need[px]} parts), "
                     f"{time.perf_counter() - t0:.0f} s")
            continue
        per_level[str(px)] = simulation.merge_parts([parts[px][a] for a in sorted(parts[px])])
        bar(len(per_level), len(levels), "noise levels", t0)
        s = simulation.summarise(per_level[str(px)])
        progress(f"{px} px: median rotation 1-2 " + ", ".join(f"{m} {s[m]['rotation 1-2']['median']:.3f}"
                                                           for m in methods)
                 + f" deg; converged points {s['points']['converged share']:.0%}, mixed {s['mixed']['converged share']:.0%}")
    per_level = {str(px): per_level[str(px)] for px in levels}
    config = cubes.SceneConfig(**cfg)
    doc = {"config": simulation.run_config(levels, args.trials, args.seed, config),
           "summary": {px: simulation.summarise(v) for px, v in per_level.items()}, "trials": per_level}
    rows = simulation.result_rows(doc["summary"], args.line_noise)
    lines = [strict_json(rec) for rec in simulation.trial_records(per_level)]
    paired = simulation.paired(doc)
    command = f"mvrank simulate --trials {args.trials} --levels {args.levels} --seed {args.seed}"
    if args.ba_max_iter != L.BA_MAX_ITER:
        command += f" --ba-max-iter {args.ba_max_iter}"
    doc["config"]["methods"] = list(methods)
    doc["config"]["bundle_adjustment"] = {"max_iter": args.ba_max_iter, "starts": list(simulation.BA_STARTS),
                                          "kept": "the least cost over the starts",
                                          "oracle": "the same Levenberg-Marquardt started at the true scene; reached: "
                                                    f"cost <= oracle cost + {simulation.REACHED_RTOL:g} max(oracle cost, 1)",
                                          "converged": simulation.CONVERGED["bundle-adjustment"]}
    results = {"config": doc["config"], "rows": rows, "paired_points_minus_mixed": paired,
               "cramer_rao_rms": {px: bounds[px][0] for px in doc["summary"]},
               "information_bounds": {px: bounds[px][1] for px in doc["summary"]}}
    md = simulation.to_markdown(results, per_level, command)
    timing = {px: per_level[px].get("_timing", {}) for px in per_level}
    trials_text = "\n".join(lines) + "\n"
    trials_file = out / ("trials.jsonl.gz" if args.gzip_trials else "trials.jsonl")
    if args.gzip_trials:
        import gzip
        trials_text = gzip.compress(trials_text.encode(), compresslevel=9, mtime=0)
    from numeric.pictures.experiment import plot_files
    plots = plot_files(results)
    write_atomically({out / "timing.json": strict_json({"note": "wall seconds per level and method (batched methods: "
                                                        "the whole batch of trials; bundle adjustment also per "
                                                        "trial); the only output that differs between runs",
                                                        "levels": timing}, indent=1) + "\n",
                      out / "results.json": strict_json(results, indent=1) + "\n",
                      trials_file: trials_text, out / "simulation.md": md,
                      **{out / name: data for name, data in plots.items()},
                      out / "mvrank-run.json": manifest(command, True)})
    progress(f"wrote {out / 'results.json'}, {trials_file}, {out / 'simulation.md'}, "
              f"{', '.join(plots)} in {time.perf_counter() - t0:.1f} s")
    return 0
