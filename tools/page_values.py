"""The numbers the README and the site's pages state in running text, each computed from the committed result file
or the code constant that holds it.

A page writes ``<!-- value:NAME -->...<!-- /value -->`` or, with arguments, ``<!-- value:NAME ARG ARG -->``;
``python tools/notebooks.py`` rewrites what is between the markers (:func:`with_values`), and a test holds every
page to it. Two generic forms read the code: ``const MODULE NAME [INDEX]`` (a constant, or one entry of it) and
``count MODULE NAME`` (how many entries it has). ``tools/typed_numbers.py`` finds a measurement typed outside them.
"""
from __future__ import annotations

import gzip
import importlib
import json
import re
from functools import lru_cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _json(*parts):
    """A result file under docs/, parsed once per version of it (its size and modification time)."""
    path = ROOT.joinpath("docs", *parts)
    st = path.stat()
    return _parsed(path, st.st_mtime_ns, st.st_size)


@lru_cache(maxsize=32)
def _parsed(path: Path, mtime_ns: int, size: int):
    return json.loads(path.read_text())


def _number(x) -> str:
    if isinstance(x, float):
        return f"{x:g}"
    return str(x)


def _const(module: str, name: str, index: str | None = None) -> str:
    value = getattr(importlib.import_module(module), name)
    if index is not None:
        value = value[index] if isinstance(value, dict) else value[int(index)]
    return _number(value)


def _count(module: str, name: str) -> str:
    return str(len(getattr(importlib.import_module(module), name)))


def _span(values, fmt: str = ".2g") -> str:
    """``a to b`` (the least and the largest of ``values``), or one number when they print alike."""
    lo, hi = f"{min(values):{fmt}}", f"{max(values):{fmt}}"
    return lo if lo == hi else f"{lo} to {hi}"


# --- the Section 7 experiment (docs/experiment/) ---

@lru_cache(maxsize=1)
def _trials() -> tuple:
    with gzip.open(ROOT / "docs" / "experiment" / "trials.jsonl.gz", "rt") as fh:
        return tuple(json.loads(line) for line in fh)


def own_bound_ratios(method: str, px: float) -> tuple[list[float], list[float]]:
    """Motion 1-2 of the committed run at ``px``: the method's median error over the median of an efficient estimator
    under its own information, and the RMS over its converged trials over the RMS bound (rotation, translation; NaN
    when no trial converged), as the experiment summary's table prints them."""
    import numpy as np
    b = _json("experiment", "results.json")["information_bounds"][str(float(px))][method]
    sel = [t for t in _trials() if t["method"] == method and t["point_noise_px"] == float(px)]
    conv = [t for t in sel if t.get("converged", True)]
    keys = ("rotation 1-2", "translation 1-2")
    med = [float(np.median([t[k] for t in sel])) / b["median"][k] for k in keys]
    rms = [float(np.sqrt(np.mean([t[k] ** 2 for t in conv]))) / b["rms"][k] if conv else float("nan") for k in keys]
    return med, rms


def _levels() -> list[float]:
    return [px for px in _json("experiment", "results.json")["config"]["levels_px"] if px > 0]


def _own_median(method: str, px: str) -> str:
    return _span(own_bound_ratios(method, float(px))[0])


def _own_all(method: str, stat: str) -> str:
    k = 0 if stat == "median" else 1
    return _span([r for px in _levels() for r in own_bound_ratios(method, px)[k]], ".3g")


def _reached(stat: str) -> str:
    """From the committed trials of bundle adjustment: the least share of trials per level that reach the oracle's
    minimum (``min-reached``), or the range over the noisy levels of the trials converged without reaching it
    (``converged-not-reached``) and reached without converging (``reached-not-converged``)."""
    ba = [t for t in _trials() if t["method"] == "bundle-adjustment"]
    per = {}
    for t in ba:
        per.setdefault(t["point_noise_px"], []).append(t)
    if stat == "min-reached":
        return f"{min(sum(t['reached'] for t in v) / len(v) for v in per.values()):.1%}".replace("%", " %")
    want = (True, False) if stat == "converged-not-reached" else (False, True)
    counts = [sum(1 for t in v if (bool(t["converged"]), bool(t["reached"])) == want) for px, v in per.items() if px > 0]
    return _span(counts, "d")


def _paired(stat: str) -> str:
    cells = _json("experiment", "results.json")["paired_points_minus_mixed"].values()
    if stat == "cells":
        return str(len(cells))
    return str(sum(c["verdict"] == "mixed better" for c in cells))


def _experiment(field: str) -> str:
    cfg = _json("experiment", "results.json")["config"]
    return _number({"trials": cfg["trials"], "line-noise": cfg["scene"]["line_noise_deg_at_5px"],
                    "seed": cfg["seed"]}[field])


# --- real measurements (docs/realdata/) ---

def _pct_span(values) -> str:
    return _span([100 * v for v in values], ".0f") + " %"


def _benchmark(stat: str) -> str:
    """From the committed mismatch benchmark (``docs/realdata/benchmark.json``)."""
    b = _json("realdata", "benchmark.json")
    rows, cfg = b["mismatch"], b["config"]
    suspect = lambda r: r["suspect"]["planted_view_named"] if r.get("suspect") else None  # noqa: E731
    out = {
        "gap": lambda: f"{b['goal']['largest_gap']:.2g}",
        "replicates": lambda: str(cfg["replicates"]),
        "share": lambda: f"{100 * cfg['share']:g} %",
        "min-shift": lambda: f"{cfg['min_shift_px']:g} px",
        "false-alarms": lambda: _pct_span([r["rank_nominal"]["false_alarm"] for r in rows]),
        "suspect": lambda: _pct_span([suspect(r) for r in rows if r["mismatch"] != "epipolar" and suspect(r) is not None]),
        "suspect-epipolar": lambda: _pct_span([suspect(r) for r in rows if r["mismatch"] == "epipolar"]),
        "w-false-alarms-points": lambda: _pct_span([r["w_test_nominal"]["false_alarm"] for r in rows
                                                    if r["kind"] == "point"]),
        "w-false-alarms-lines": lambda: _pct_span([r["w_test_nominal"]["false_alarm"] for r in rows
                                                   if r["kind"] == "line"]),
        "w-suspect": lambda: _pct_span([r["w_test_suspect"]["planted_view_named"] for r in rows
                                        if r["mismatch"] != "epipolar" and r["w_test_suspect"]["tracks"]]),
        "w-beats-rank-nearest": lambda: f"{sum(_better_w(r) for r in rows if r['mismatch'] == 'nearest')} of "
                                        f"{sum(r['mismatch'] == 'nearest' for r in rows)}",
        "naive-lines-nearest": lambda: _span([r["methods"]["naive"]["auc"] for r in rows
                                              if (r["kind"], r["mismatch"]) == ("line", "nearest")]),
        "house-epipolar-rank": lambda: f"{_row(rows, 'model-house', 'point', 'epipolar')['methods']['rank']['auc']:.3f}",
        "house-epipolar-sampson": lambda: f"{_row(rows, 'model-house', 'point', 'epipolar')['methods']['sampson']['auc']:.3f}",
        "transfer-points": lambda: _pct_span([t["rank"]["median_px"] / t["gold"]["median_px"] - 1
                                               for t in b["transfer"] if t["kind"] == "point"]),
    }
    return out[stat]()


def _better_w(r) -> bool:
    """The test of one observation detects more at 1 % false alarm than the whole-track statistic on this row."""
    return r["methods"]["w-test"]["detection_at_1pct"] > r["methods"]["rank"]["detection_at_1pct"]


def _row(rows, dataset, kind, mismatch):
    return next(r for r in rows if (r["dataset"], r["kind"], r["mismatch"]) == (dataset, kind, mismatch))


def _vgg_flagged(which: str) -> str:
    """The share of each VGG sequence's tracks the check flags at its estimated sigma (``noise-models.json``, the
    uniform noise model, the default): over every sequence and kind but Merton's points, or Merton's points."""
    rows = [r for r in _json("realdata", "noise-models.json")["rows"] if r["noise"] == "uniform"]
    merton = lambda r: (r["dataset"], r["kind"]) == ("merton-college-1", "point")  # noqa: E731
    return _pct_span([r["flagged"] for r in rows if merton(r) == (which == "merton-points")])


def _colmap_agreement(stat: str) -> str:
    rows = _json("realdata", "colmap-agreement.json")["rows"]
    out = {"kappa": lambda: _span([r["kappa"] for r in rows], ".3f"),
           "auc": lambda: _span([r["auc"] for r in rows], ".4f"),
           "undistorted-kappa": lambda: _span([r["undistorted_kappa"] for r in rows], ".3f"),
           "models": lambda: str(len(rows)),
           "cameras": lambda: str(max(r["cameras"] for r in rows))}
    return out[stat]()


# --- motion from real features (docs/reconstruct/) ---

SEQUENCES = {"model-house": "Model House", "corridor": "Corridor", "merton-college-1": "Merton College I"}


def _reconstruct_table() -> str:
    """The median rotation error over the views of each method on each VGG sequence (``reconstruct.json``), with
    the views a method could not estimate."""
    doc = _json("reconstruct", "reconstruct.json")
    methods = ("eight-point", "incremental", "points", "mixed", "bundle-adjustment", "pycolmap-bundle-adjustment")
    out = ["", "| sequence | pairwise eight-point | incremental | Algorithm 1, points | Algorithm 1, mixed | "
           "bundle adjustment | pycolmap's bundle adjustment |", "|---|---|---|---|---|---|---|"]
    for ds in doc["datasets"]:
        by = {m["method"]: m for m in ds["methods"]}
        cells = []
        for name in methods:
            m = by.get(name)
            if m is None or "errors" not in m:
                cells.append("-" if m is None else f"failed: {m.get('error', m.get('note', ''))}")
                continue
            cell = f"{m['errors']['median_rotation_deg']:.3f}"
            missing = m["errors"].get("views_without_estimate", 0)
            cells.append(cell + (f" ({missing} view(s) without an estimate)" if missing else ""))
        out.append(f"| {SEQUENCES.get(ds['dataset'], ds['dataset'])} ({ds['views']} views) | " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def _real_reconstruct_table() -> str:
    """Bundle adjustment (mvrank's) on each real COLMAP model (``real.json``): views posed, median and largest
    rotation error against the model's poses, the noise under its poses against under the model's, the gap to
    pycolmap's bundle adjustment from the same start, the whole process's wall seconds."""
    doc = _json("reconstruct", "real.json")
    out = ["", "| model | views | posed | rotation median | rotation max | sigma (result / model, px) | gap to pycolmap "
           "(deg) | wall s |", "|---|---|---|---|---|---|---|---|"]
    for r in doc["rows"]:
        m = next(x for x in r["methods"] if x["method"] == "bundle-adjustment")
        if "posed" not in m:
            out.append(f"| {r['model']} | {r['views']} | failed: {m.get('failed')} | | | | | |")
            continue
        s = m["residual_sigma_px"]
        sig = "-" if s["result"] is None else f"{s['result']:.3f} / {s['dataset']:.3f}"
        gap = f"{m['against_pycolmap']['max_rotation_deg']:.1e}" if "against_pycolmap" in m else "-"
        out.append(f"| {r['model']} | {r['views']} | {m['posed']} | {m['median_rotation_deg']:.3f} | "
                   f"{m['max_rotation_deg']:.3f} | {sig} | {gap} | {r['process']['wall_seconds']:.0f} |")
    return "\n".join(out) + "\n"


def _real_reconstruct(stat: str) -> str:
    """Figures of ``real.json``: ``a1`` Algorithm 1 (points) against the incremental result it started from, per
    model where it ran (median rotation error, degrees, or its failure); ``met`` the goals met of all;
    ``degenerate`` the models whose views see points at the camera; ``off-optimum`` the models whose own optimum is
    farther from their poses than the goal."""
    doc = _json("reconstruct", "real.json")
    if stat == "met":
        return f"{sum(g['met'] for g in doc['goals'])} of {len(doc['goals'])}"
    if stat == "degenerate":
        parts = []
        for r in doc["rows"]:
            g = r["geometry"]
            if not g["views_seeing_points_at_the_camera"]:
                continue
            m = next(x for x in r["methods"] if x["method"] == "bundle-adjustment")
            s = m["residual_sigma_px"]
            parts.append(f"{r['model']}: {g['views_sharing_a_centre']} of {r['views']} views share a centre and "
                         f"{g['views_seeing_points_at_the_camera']} see points that sit at the camera; bundle "
                         f"adjustment ends {m['median_rotation_deg']:.1f} degrees (median) from the model's poses, "
                         f"its observations' noise {s['result']:.3f} px against the model's {s['dataset']:.3f} px")
        return "; ".join(parts) or "none"
    if stat == "off-optimum":
        parts = []
        for r in doc["rows"]:
            o = r["model_optimum"]["moves"]
            m = next(x for x in r["methods"] if x["method"] == "bundle-adjustment")
            if o["median_rotation_deg"] > doc["goal"]["median_rotation_deg"]:
                parts.append(f"{r['model']}: pycolmap's bundle adjustment started at its poses moves them "
                             f"{o['median_rotation_deg']:.3f} degrees (median), and mvrank's ends "
                             f"{m['against_model_optimum']['median_rotation_deg']:.3f} from that optimum")
        return "; ".join(parts) or "none"
    parts = []
    for r in doc["rows"]:
        by = {m["method"]: m for m in r["methods"]}
        if "points" not in by:
            continue
        a, b = by["incremental"], by["points"]
        end = f"{b['median_rotation_deg']:.3f}" if "posed" in b else "failed"
        parts.append(f"{r['model']} {a['median_rotation_deg']:.3f} to {end}")
    return "; ".join(parts)


def _reconstruct(stat: str) -> str:
    doc = _json("reconstruct", "reconstruct.json")
    if stat == "seconds":
        return f"{doc['seconds']:.0f} s"

    def median(ds, method):
        m = next(m for m in ds["methods"] if m["method"] == method)
        return m["errors"]["median_rotation_deg"]
    kind, _, rest = stat.partition("-")
    if kind == "beats":       # beats-points: on how many sequences the method's median is below the eight-point's
        return str(sum(median(ds, rest) < median(ds, "eight-point") for ds in doc["datasets"]))
    if kind == "sequences":
        return str(len(doc["datasets"]))
    if kind in SEQUENCES or stat.startswith(tuple(SEQUENCES)):   # corridor:mixed
        name, method = stat.split(":")
        return f"{median(next(ds for ds in doc['datasets'] if ds['dataset'] == name), method):.3f}"
    raise SystemExit(f"unknown reconstruct value {stat!r}")


def _colmap_reconstruct(stat: str) -> str:
    """The largest COLMAP model of ``docs/reconstruct/colmap.json``: its cameras, the views bundle adjustment poses,
    its gap to the optimum from the true poses (median over the views, degrees) and the time of every method."""
    row = max(_json("reconstruct", "colmap.json")["rows"], key=lambda r: r["views"])
    ba = next(m for m in row["methods"] if m["method"] == "bundle-adjustment")
    return {"views": lambda: str(row["views"]), "posed": lambda: str(ba["posed"]),
            "gap": lambda: f"{row['gap_to_optimum_median_deg']:.2g}", "seconds": lambda: f"{row['seconds']:.0f} s"}[stat]()


# --- the precision study (docs/precision.json) ---

def _precision_reach(precision: str) -> str:
    """``1e-a to 1e-b``: over the study's families, the smallest ``eps = 10^-k`` down to which every rank decision at
    ``precision`` (``float64``, or ``30`` for ``dps 30``) was right (the entry of ``docs/precision.md``)."""
    from numeric.crosscheck.precision import right_down_to
    key = "float64" if precision == "float64" else f"dps {precision}"
    reach = [right_down_to(fam, key) for fam in _json("precision.json")["families"]]
    lo, hi = min(reach), max(reach)
    return f"1e-{lo}" if lo == hi else f"1e-{lo} to 1e-{hi}"


def _precisions() -> str:
    from numeric.crosscheck.precision import PRECISIONS
    return ", ".join(str(p) for p in PRECISIONS if p is not None)


# --- Dask (docs/cluster/) ---

def _speedup(command: str, engine: str, workers: str) -> str:
    """Wall seconds of one run of ``tools/bench_cluster.py`` and its speed-up on the pool with one process:
    ``speedup ideals dask 2`` -> ``6.8 s (speed-up 1.13)``."""
    rows = _json("cluster", "speedup.json")["rows"]
    name = {"pool": "pool", "dask": "local Dask cluster"}[engine]
    row = next(r for r in rows if (r["command"], r["engine"], r["workers"]) == (command, name, int(workers)))
    base = next(r for r in rows if (r["command"], r["engine"], r["workers"]) == (command, "pool", 1))
    return f"{row['seconds']:.1f} s (speed-up {base['seconds'] / row['seconds']:.2f})"


def _malloc_trim(which: str) -> str:
    """A Section 7 task in a Dask worker with the nanny's malloc trimming, against a plain process (``slowdown``)
    or against a worker without it (``untrimmed``), from ``tools/bench_cluster.py``'s medians."""
    s = _json("cluster", "speedup.json")["malloc_trim"]["median_seconds"]
    trimmed = s["Dask worker, MALLOC_TRIM_THRESHOLD_=65536"]
    other = s["plain process"] if which == "slowdown" else s["Dask worker, MALLOC_TRIM_THRESHOLD_ unset"]
    return f"{trimmed / other:.2f}"


def _graph(family: str, cameras: str, field: str, workers: str | None = None) -> str:
    """From ``tools/graph_bounds.py`` (docs/cluster/piece-graph.json), one six-view degree-2 task's graph:
    ``critical`` (its critical path), ``work``, ``wall W`` (greedy schedule on W workers) in hours or minutes;
    ``speedup`` (work over critical path), ``near`` (workers within 10 % of the critical path), ``largest``."""
    doc = _json("cluster", "piece-graph.json")
    t = next(x for x in doc["tasks"] if (x["family"], x["cameras"]) == (family, cameras))
    if field == "speedup":
        return f"{t['max_speedup']:.1f}"
    if field == "near":
        return f"{t['workers_near_critical_path']} workers come within {round((doc['near_factor'] - 1) * 100)} % of it"
    s = {"critical": t["critical_path_seconds"], "work": t["work_seconds"], "largest": t["largest_node_seconds"],
         "wall": (t["wall_seconds"][workers] if workers else None)}[field]
    return _duration(s)


def _duration(s: float) -> str:
    return f"about {s / 3600:.1f} h" if s >= 3600 else (f"about {s / 60:.0f} min" if s >= 120 else f"{s:.0f} s")


def _graph_speedup(granularity: str, engine: str, workers: str) -> str:
    """One run of ``tools/bench_cluster.py``'s graph part: ``graph-speedup piece dask 2`` -> ``123.4 s (speed-up
    1.80)``, against the task on the pool with one process."""
    rows = _json("cluster", "speedup.json")["graph"]["rows"]
    name = {"pool": "pool", "dask": "local Dask cluster"}[engine]
    row = next(r for r in rows if (r["granularity"], r["engine"], r["workers"]) == (granularity, name, int(workers)))
    base = next(r for r in rows if (r["granularity"], r["engine"], r["workers"]) == ("task", "pool", 1))
    return f"{row['seconds']:.1f} s (speed-up {base['seconds'] / row['seconds']:.2f})"


def _graph_overhead(workers: str = "1") -> str:
    """What a node costs on top of its piece: the nodes' seconds (by pieces on the pool of ``workers``) over the
    walk's pieces' (by task, one process)."""
    rows = _json("cluster", "speedup.json")["graph"]["rows"]
    walk = next(r for r in rows if (r["granularity"], r["workers"]) == ("task", 1))
    nodes = next(r for r in rows if (r["granularity"], r["engine"], r["workers"]) == ("piece", "pool", int(workers)))
    return f"{nodes['piece_seconds'] / walk['piece_seconds']:.2f}"


def _estimate_check(family: str, cameras: str, what: str) -> str:
    """The six-view estimate against the run that measured its pieces: ``ratio`` (predicted over measured
    seconds of the pieces above the cap), ``measured`` (those seconds), ``top`` (the top piece's measured)."""
    e = next(x for x in _json("ideals", "six-views-degree-2", "estimate.json")["tasks"]
             if (x["family"], x["cameras"]) == (family, cameras))
    c = e["check"]
    return {"ratio": f"{c['predicted_over_measured']:.2f}", "measured": f"{c['measured_seconds_left']} s",
            "top": f"{c['measured_top_piece_seconds']} s", "predicted": f"{e['predicted_seconds_left']} s"}[what]


# --- the ideal catalogue (docs/ideals/) ---

CATALOGUES = {"catalogue": ("ideals", "ideals.json"), "five-views": ("ideals", "five-views", "ideals.json"),
              "six-views": ("ideals", "six-views", "ideals.json"),
              "six-views-degree-2": ("ideals", "six-views-degree-2", "ideals.json"),
              "six-views-points-degree-2": ("ideals", "six-views-points-degree-2", "ideals.json")}


@lru_cache(maxsize=4)
def _catalogue(which: str) -> tuple:
    return tuple(_json(*CATALOGUES[which])["rows"])


def _task(which: str, family: str, cameras: str, views: str) -> list[dict]:
    rows = [r for r in _catalogue(which) if (r["family"], r["cameras"], r["views"]) == (family, cameras, int(views))]
    if not rows:
        raise SystemExit(f"no rows of {family} on {cameras} cameras at {views} views in the {which}")
    return rows


def _piece(which: str, family: str, cameras: str, views: str, degree: str, field: str) -> str:
    """One field of one row: ``degree`` is the multidegree as the Markdown writes it (``11110``); the field
    ``hilbert`` is the Hilbert function, monomials less ``dim_ideal``."""
    row = next((r for r in _task(which, family, cameras, views) if "".join(map(str, r["multidegree"])) == degree), None)
    if row is None:
        raise SystemExit(f"no piece {degree} of {family} on {cameras} cameras at {views} views in the {which}")
    return _number(row["monomials"] - row["dim_ideal"] if field == "hilbert" else row[field])


def _short(which: str, family: str, cameras: str, views: str, field: str) -> str:
    """How many pieces of a task the generators of ``field`` (``dim_minors``, ``dim_multilinear``, ``dim_planes``)
    leave short of the true ideal."""
    return str(sum(1 for r in _task(which, family, cameras, views)
                   if r[field] is not None and r[field] < r["dim_ideal"]))


def _pieces(which: str, family: str, cameras: str, views: str) -> str:
    return str(len(_task(which, family, cameras, views)))


def _task_degree(which: str, family: str, cameras: str, views: str) -> str:
    return _number(_task(which, family, cameras, views)[0]["degree"])

def _node(which: str, file: str, degree: str, field: str) -> str:
    """One piece of a committed ``--timings`` file (``docs/ideals/WHICH/FILE``): ``seconds`` (its node or walk
    piece), ``peak`` (resident memory, GB) or ``state`` (MB of its state, by pieces)."""
    q = next(q for t in _json("ideals", which, file)["tasks"] for q in t["pieces"]
             if "".join(map(str, q["multidegree"])) == degree)
    if field == "seconds":
        return f"{q['seconds']:.0f} s"
    if field == "peak":
        return f"{q['peak_mb'] / 1000:.2f} GB"
    return f"{q['state_bytes'] / 2 ** 20:.0f} MB"


def _node_work(which: str, file: str) -> str:
    """The seconds of every piece of a committed ``--timings`` file, summed (by pieces: the node time)."""
    return f"{sum(q['seconds'] for t in _json('ideals', which, file)['tasks'] for q in t['pieces']):.0f} s"


def _five_view_tasks(which: str = "five-views") -> str:
    """Per task of a committed run's ``timings.json``: its seconds and peak resident memory."""
    t = _json("ideals", which, "timings.json")["tasks"]
    return ", ".join(f"{r['family']} {r['cameras']} {r['seconds']:.0f} s (peak resident memory "
                     f"{r['peak_mb'] / 1000:.2f} GB)" for r in t)


def _six_view_estimate(family: str, cameras: str, what: str) -> str:
    """From ``tools/six_views_estimate.py``: the predicted time of the pieces above the cap (``left``) or of the top
    piece alone (``top``), one core, in hours or minutes."""
    e = next(x for x in _json("ideals", "six-views-degree-2", "estimate.json")["tasks"]
             if (x["family"], x["cameras"]) == (family, cameras))
    return _duration(e["predicted_seconds_left"] if what == "left" else e["predicted_top_piece_seconds"])


def _five_view_slowest() -> str:
    """The five-view run's slowest task against the run's wall time (``timings.json``)."""
    doc = _json("ideals", "five-views", "timings.json")
    slowest = max(doc["tasks"], key=lambda r: r["seconds"])
    return f"{slowest['seconds']:.0f} s of the run's {doc['wall_seconds']:.0f} s"


# --- the tests ---

def _conftest():
    """The root conftest.py (it holds the quick run's CPU budget), loaded without pytest."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("mvrank_root_conftest", ROOT / "conftest.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _hypothesis_profile(name: str):
    """A hypothesis profile as ``tests/conftest.py`` registers it."""
    importlib.import_module("tests.conftest")
    from hypothesis import settings
    return settings.get_profile(name)


def _mutation_score() -> str:
    """The score lines of the two mutation reports (docs/mutation.md, docs/mutation-definitions.md), as computed
    from their rows by ``tools/mutation.py --merge``."""
    out = []
    for name in ("mutation.md", "mutation-definitions.md"):
        m = re.search(r"(\d+) of (\d+) mutants killed, (\d+) argued equivalent, (\d+) survived",
                      (ROOT / "docs" / name).read_text())
        out.append(f"`docs/{name}`: {m.group(1)} of {m.group(2)} killed, {m.group(3)} argued equivalent, "
                   f"{m.group(4)} surviving")
    return "; ".join(out)


VALUES = {
    "const": _const,
    "count": _count,
    "ideals-rows": lambda: f"{len(_json('ideals', 'ideals.json')['rows'])}",
    "five-views-rows": lambda: f"{len(_json('ideals', 'five-views', 'ideals.json')['rows'])}",
    "rows": lambda which: str(len(_catalogue(which))),
    "wall": lambda which: f"{_json('ideals', which, 'timings.json')['wall_seconds']:.0f} s",
    "five-views-wall": lambda: f"{_json('ideals', 'five-views', 'timings.json')['wall_seconds'] / 60:.1f} min",
    "five-views-tasks": _five_view_tasks,
    "five-views-slowest": _five_view_slowest,
    "six-views-estimate": _six_view_estimate,
    "piece": _piece,
    "short": _short,
    "pieces": _pieces,
    "variety-degree": _task_degree,
    "experiment": _experiment,
    "own-bound-median": _own_median,
    "own-bound-all": _own_all,
    "reached": _reached,
    "paired": _paired,
    "benchmark": _benchmark,
    "vgg-flagged": _vgg_flagged,
    "colmap-agreement": _colmap_agreement,
    "reconstruct-table": _reconstruct_table,
    "real-reconstruct-table": _real_reconstruct_table,
    "real-reconstruct": _real_reconstruct,
    "reconstruct": _reconstruct,
    "colmap-reconstruct": _colmap_reconstruct,
    "precision-reach": _precision_reach,
    "hypothesis": lambda profile: str(_hypothesis_profile(profile).max_examples),
    "precisions": _precisions,
    "speedup": _speedup,
    "malloc-trim": _malloc_trim,
    "graph": _graph,
    "node": _node,
    "node-work": _node_work,
    "graph-speedup": _graph_speedup,
    "graph-width": lambda s: str(_json("cluster", "piece-graph.json")["tasks"][0]["widths"][s]),
    "graph-overhead": _graph_overhead,
    "estimate-check": _estimate_check,
    "limit": lambda name: _const("numeric.base.limits", name),
    "mutation-score": _mutation_score,
    "quick-budget": lambda: f"{_conftest().QUICK_CPU_BUDGET:g}",
}

VALUE_BLOCK = re.compile(r"(<!-- value:([^>]+?) -->)(.*?)(<!-- /value -->)", re.S)


def value(spec: str) -> str:
    """The text of ``<!-- value:SPEC -->``: ``NAME`` or ``NAME ARG ...``."""
    name, *args = spec.split()
    if name not in VALUES:
        raise SystemExit(f"unknown value block {name!r}; known: {', '.join(VALUES)}")
    return VALUES[name](*args)


def with_values(text: str) -> str:
    """``text`` with every value block recomputed."""
    made = {}
    return VALUE_BLOCK.sub(lambda m: m.group(1) + made.setdefault(m.group(2), value(m.group(2))) + m.group(4), text)
