"""``mvrank check``: a user's scene file or every track of a measured dataset against the rank conditions; and
``mvrank benchmark``, the mismatch and transfer benchmark on real measurements."""
from __future__ import annotations

import math
import sys
import time
from pathlib import Path

from numeric.base import limits as L

from .common import UsageError, counting, out_dir, progress


def _check_noise_options(args) -> None:
    if args.sigma_px is not None and not (math.isfinite(args.sigma_px) and args.sigma_px > 0):
        raise UsageError(f"--sigma-px is a noise level in pixels, a positive number (got {args.sigma_px})")
    if not (math.isfinite(args.false_alarm) and 0 < args.false_alarm < 1):
        raise UsageError(f"--false-alarm is a probability in (0, 1) (got {args.false_alarm})")


def cmd_check(args) -> int:
    from .output import strict_json
    from numeric.measured.readers import project_models
    scenes = args.scene if isinstance(args.scene, list) else [args.scene]
    _check_noise_options(args)
    expanded = [m for s in scenes for m in (project_models(s) or [Path(s)])]   # a project: each of its models
    if len(expanded) > 1:
        return _check_datasets(args, expanded)
    scenes = [str(expanded[0])]
    args.scene = scenes[0]
    path = Path(args.scene)
    if path.is_dir():
        return _check_dataset(args, path)
    from numeric.measured.scene_file import SceneError, parse_scene
    from numeric.measured.scene_rank import analyse
    from numeric.measured.scene_report import render
    lo, hi = L.DPS
    if not lo <= args.dps <= hi:
        raise UsageError(f"--dps must be between {lo} and {hi} (got {args.dps})")
    if args.tol is not None and not 0 < args.tol < 1:
        raise UsageError(f"--tol is a relative tolerance in (0, 1) (got {args.tol})")
    if args.tol is not None and args.sigma_px is not None:
        raise UsageError("--tol and --sigma-px are two rules for the same decision: give one")
    try:
        if path.stat().st_size > L.CHECK_MAX_FILE_BYTES:
            raise UsageError(f"{args.scene}: larger than {L.CHECK_MAX_FILE_BYTES} bytes")
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise UsageError(f"{args.scene}: no such file or directory") from None
    except (OSError, UnicodeDecodeError) as e:
        raise UsageError(f"{args.scene}: cannot read ({e.__class__.__name__})") from None
    try:
        res = analyse(parse_scene(text, path.name), args.dps, args.tol, args.sigma_px, args.false_alarm)
    except SceneError as e:
        raise UsageError(str(e)) from None
    sys.stdout.write(strict_json(res, indent=1) + "\n" if args.json else render(res, path.name))
    return 0 if res["consistent"] else 1


def _check_dataset(args, path: Path) -> int:
    """``mvrank check DIR``: every track of a measured dataset. Exit 0 once the check is done (flagged tracks are
    results, not errors), 1 with ``--fail-on-flag`` when any track is flagged, 2 for bad input."""
    from numeric.measured.dataset import DatasetError
    from numeric.measured.readers import read_dataset
    from numeric.measured.track_check import render
    from .output import strict_json
    if args.tol is not None:
        raise UsageError("--tol is for a single scene; a dataset is decided by the noise model (--sigma-px, "
                         "--false-alarm)")
    if args.write_filtered is not None:
        out = Path(args.write_filtered)
        if out.exists() and (not out.is_dir() or any(out.iterdir())):
            raise UsageError(f"--write-filtered {out}: exists and is not an empty directory")
    noise_from = _noise_from(args)
    t0 = time.perf_counter()
    try:
        ds = read_dataset(path, args.max_model_bytes)
    except DatasetError as e:
        raise UsageError(str(e)) from None
    for nm in noise_from or ():
        if nm is not None and len(nm["image_scales"]) != ds.m:
            raise UsageError(f"--noise-from {args.noise_from}: its noise model has {len(nm['image_scales'])} "
                             f"image levels, the dataset {ds.m} views")
    t_read = time.perf_counter() - t0
    res = _run_check(ds, args.sigma_px, args.false_alarm, args.noise, args.test, noise_from)
    res["summary"]["seconds"] = time.perf_counter() - t0
    res["summary"]["read_seconds"] = t_read
    if args.write_filtered is not None:
        from numeric.measured.filtered import write_filtered
        try:
            res["filtered"] = {"path": str(args.write_filtered), **write_filtered(ds, res, args.write_filtered)}
        except DatasetError as e:
            raise UsageError(str(e)) from None
    if args.json:
        sys.stdout.write(strict_json(_dataset_doc(res)) + "\n")
    else:
        text = render(res, args.top)
        if "filtered" in res:
            f = res["filtered"]
            text += (f"wrote {f['path']}: the dataset without {f['observations']} observation(s) the check "
                     f"rejects: {f['single']} alone and {f['in_tracks']} in the {f['tracks']} track(s) it drops "
                     "whole\n")
        sys.stdout.write(text)
    return 1 if args.fail_on_flag and _flagged(res) else 0


def _run_check(ds, sigma_px, false_alarm, noise, test, noise_from) -> dict:
    """One dataset by the test ``--test`` names: :func:`mvrank.check`'s result, as its dictionary
    (``noise_from``: the points' and the lines' noise models of :func:`_noise_from`, or None)."""
    from numeric.measured.check_result import check
    points, lines = noise_from or (None, None)
    return check(ds, test, false_alarm, sigma_px, points, noise, lines).document


def _noise_model(nm: dict, where: str) -> dict:
    """One kind's recorded noise model, read strictly (``UsageError`` naming ``where`` when it is not positive and
    finite)."""
    nm = {"sigma_px": float(nm["sigma_px"]), "image_scales": [float(x) for x in nm["image_scales"]],
          "mixture": {"weights": [float(x) for x in nm["mixture"]["weights"]],
                      "scales": [float(x) for x in nm["mixture"]["scales"]],
                      "fit_below": nm["mixture"].get("fit_below"),
                      "bad_observations": None if nm["mixture"].get("bad_observations") is None else
                      {"weight": float(nm["mixture"]["bad_observations"]["weight"]),
                       "scale": float(nm["mixture"]["bad_observations"]["scale"])}}}
    ok = (nm["sigma_px"] > 0 and all(x > 0 for x in nm["image_scales"]) and nm["mixture"]["weights"]
          and len(nm["mixture"]["weights"]) == len(nm["mixture"]["scales"])
          and all(x > 0 for x in nm["mixture"]["weights"] + nm["mixture"]["scales"]))
    if not ok or not all(math.isfinite(x) for x in [nm["sigma_px"]] + nm["image_scales"]):
        raise UsageError(f"--noise-from {where}: its noise model is not positive and finite")
    return nm


def _noise_from(args) -> tuple[dict, dict | None] | None:
    """The noise models an earlier ``mvrank check --json`` recorded (``summary.points.noise_model``, and
    ``summary.lines.noise_model`` where it tested line tracks by their observations), or None."""
    import json
    if getattr(args, "noise_from", None) is None:
        return None
    if args.test != "observation":
        raise UsageError("--noise-from reuses the noise model of the test of one observation, not --test track")
    try:
        doc = json.loads(Path(args.noise_from).read_text(encoding="utf-8"))
        points = _noise_model(doc["summary"]["points"]["noise_model"], args.noise_from)
        lines = doc["summary"].get("lines", {}).get("noise_model")
        lines = None if lines is None else _noise_model(lines, args.noise_from)
    except FileNotFoundError:
        raise UsageError(f"--noise-from {args.noise_from}: no such file") from None
    except (OSError, UnicodeDecodeError, ValueError) as e:
        raise UsageError(f"--noise-from {args.noise_from}: cannot read it as JSON ({e.__class__.__name__})") from None
    except (KeyError, TypeError, AttributeError):
        raise UsageError(f"--noise-from {args.noise_from}: not the --json output of 'mvrank check --test "
                         "observation' (no summary.points.noise_model)") from None
    return points, lines


def _flagged(res: dict) -> int:
    return res["summary"]["points"]["flagged"] + res["summary"]["lines"]["flagged"]


def _dataset_doc(res: dict) -> dict:
    """A dataset's result as ``--json`` writes it."""
    from numeric.measured.check_result import json_document
    return json_document(res)


def _checked(item: tuple) -> tuple[str, object]:
    """One dataset of ``mvrank check DIR DIR ...`` in a worker: ``("ok", result)`` or ``("error", one line)``."""
    from numeric.measured.dataset import DatasetError
    from numeric.measured.readers import read_dataset
    path, sigma_px, false_alarm, noise, max_bytes, test = item
    t0 = time.perf_counter()
    try:
        ds = read_dataset(Path(path), max_bytes)
    except DatasetError as e:
        return "error", str(e)
    t_read = time.perf_counter() - t0
    res = _run_check(ds, sigma_px, false_alarm, noise, test, None)
    res["summary"]["seconds"] = time.perf_counter() - t0
    res["summary"]["read_seconds"] = t_read
    return "ok", res


def _check_datasets(args, paths: list[Path]) -> int:
    """``mvrank check DIR DIR ...``: each dataset a task on the engine ``--jobs`` / ``--scheduler`` name; the
    reports in the order given, written once every dataset is checked. A dataset that cannot be read (missing,
    not a dataset, an unreadable model) is an entry with its error (and a line on standard error), the others are
    reported, and the status is 2; a usage error (a dataset named twice, an option for one dataset) is one line
    before any work. Otherwise the exit status is as for one dataset, over all of them."""
    from numeric.measured.track_check import render

    from .engine import describe, run_tasks
    from .output import strict_json
    from numeric.measured.dataset import DatasetError
    from numeric.measured.readers import dataset_layout
    failed = {}
    for p in paths:                     # each one's layout before any work: a wrong folder is its error entry
        try:
            if p.exists() and not p.is_dir():
                raise DatasetError(f"{p}: with more than one SCENE each must be a dataset directory")
            dataset_layout(p)
        except DatasetError as e:
            failed[str(p)] = str(e) if p.exists() else f"{p}: no such directory"
    if len(set(p.resolve() for p in paths)) < len(paths):
        raise UsageError("a dataset is named twice")
    if args.tol is not None:
        raise UsageError("--tol is for a single scene; a dataset is decided by the noise model (--sigma-px, "
                         "--false-alarm)")
    if args.write_filtered is not None:
        raise UsageError("--write-filtered writes one dataset: give one dataset directory")
    if getattr(args, "noise_from", None) is not None:
        raise UsageError("--noise-from is the noise model of one dataset: give one dataset directory")
    items = [(str(p), args.sigma_px, args.false_alarm, args.noise, args.max_model_bytes, args.test) for p in paths
             if str(p) not in failed]
    progress(f"checking {len(items)} datasets on {describe(args.jobs, args.scheduler)}"
             + (f" ({len(failed)} not readable)" if failed else ""))
    results = {}
    if items:
        for done, (item, (status, res)) in enumerate(run_tasks(_checked, items, min(args.jobs, len(items)),
                                                               args.scheduler), start=1):
            if status == "error":
                failed[item[0]] = res
                progress(f"[{done}/{len(items)}] {item[0]}: cannot be read")
                continue
            results[item[0]] = res
            progress(f"[{done}/{len(items)}] {item[0]}: {res['summary']['points']['tracks']} point and "
                     f"{res['summary']['lines']['tracks']} line tracks, {_flagged(res)} flagged")
    ordered = [(str(p), results.get(str(p)), failed.get(str(p))) for p in paths]
    if args.json:
        sys.stdout.write(strict_json({"datasets": [{"path": p, "error": e} if e else {"path": p, **_dataset_doc(r)}
                                                   for p, r, e in ordered]}) + "\n")
    else:
        sys.stdout.write("\n".join(f"== {p} ==\n" + (f"error: {e}\n" if e else render(r, args.top))
                                    for p, r, e in ordered))
    for p, _, e in ordered:
        if e:
            sys.stderr.write(f"mvrank: error: {e}\n")
    if failed:
        return 2
    return 1 if args.fail_on_flag and any(_flagged(r) for _, r, _ in ordered) else 0


def _default_datasets() -> list[Path]:
    root = Path(__file__).resolve().parents[1] / "data" / "vgg"
    return sorted(p for p in root.iterdir() if p.is_dir()) if root.is_dir() else []


def cmd_benchmark(args) -> int:
    from numeric.measured.dataset import DatasetError
    from numeric.measured.readers import read_dataset
    from numeric.measured import benchmark as realdata
    from .output import manifest, strict_json, write_atomically
    paths = [Path(p) for p in args.datasets] or _default_datasets()
    if not paths:
        raise UsageError("no dataset given and no data/vgg beside the package: name dataset directories")
    if not 0 < args.share < 1:
        raise UsageError(f"--share is the share of eligible tracks planted per replicate, in (0, 1) (got {args.share})")
    out = out_dir(args, not args.datasets)
    try:
        datasets = [read_dataset(p).undistorted() for p in paths]
    except DatasetError as e:
        raise UsageError(str(e)) from None
    t0 = time.perf_counter()
    doc, timing = realdata.run(datasets, args.seed, args.share, args.replicates,
                               counting(realdata.tasks(datasets), "tables", t0))
    command = "mvrank benchmark" + ("" if not args.datasets else " " + " ".join(args.datasets)) + \
        f" --share {args.share:g} --replicates {args.replicates} --seed {args.seed}"
    doc["command"] = command
    write_atomically({out / "benchmark.json": strict_json(doc, indent=1) + "\n",
                      out / "benchmark.md": realdata.to_markdown(doc),
                      out / "timing.json": strict_json(timing, indent=1) + "\n",
                      out / "mvrank-run.json": manifest(command, not args.datasets)})
    progress(f"wrote {out / 'benchmark.md'}, {out / 'benchmark.json'}, {out / 'timing.json'} in "
              f"{time.perf_counter() - t0:.1f} s")
    return 0
