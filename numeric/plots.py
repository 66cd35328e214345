"""Plots of the Section 7 experiment in the style of Figs. 14 and 15 (matplotlib, PNG and SVG, no clock in the files).

Medians with the interquartile band, against the point noise (levels above 0), one line per method: Fig. 14 the rotation and
translation errors of motions 1-2 and 1-4, Fig. 15 the structure error; the Cramer-Rao bound (RMS) dashed.
"""
from __future__ import annotations

from pathlib import Path


def plot_experiment(results: dict, out: Path) -> list[Path]:
    """Write :func:`experiment_figures` of ``results`` (a ``results.json`` of ``mvrank simulate``) to ``out`` as
    ``fig14`` and ``fig15``, PNG and SVG; returns the paths."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    written = []
    for name, fig in experiment_figures(results).items():
        for ext in ("png", "svg"):
            p = Path(out) / f"{name}.{ext}"
            with matplotlib.rc_context({"svg.hashsalt": "mvrank"}):  # SVG ids from a fixed salt, not a random one
                fig.savefig(p, dpi=110, metadata={"Date": None} if ext == "svg" else {"Software": None})
            written.append(p)
        plt.close(fig)
    return written


def experiment_figures(results: dict) -> dict:
    """``{"fig14": Figure, "fig15": Figure}`` drawn from the rows and bounds of ``results``, on whatever backend
    matplotlib has (a notebook shows them inline)."""
    import matplotlib.pyplot as plt
    rows = results["rows"]
    methods = list(dict.fromkeys(r["method"] for r in rows))
    crb = results.get("cramer_rao_rms", {})
    figures = {}
    colours = {m: f"C{k}" for k, m in enumerate(methods)}

    def series(method, motion, key):
        sel = sorted((r for r in rows if r["method"] == method and r["motion"] == motion and r["point_noise_px"] > 0),
                     key=lambda r: r["point_noise_px"])
        return ([r["point_noise_px"] for r in sel], [r[key]["median"] for r in sel], [r[key]["p25"] for r in sel],
                [r[key]["p75"] for r in sel])

    def bound(motion, measure):
        pts = sorted((float(px), b.get(f"{measure} {motion}" if measure != "structure %" else measure))
                     for px, b in crb.items() if b)
        return [p for p, _ in pts], [v for _, v in pts]
    panels = {"fig14": [("rotation_deg", "1-2", "rotation 1-2 (deg)"), ("translation_deg", "1-2", "translation 1-2 (deg)"),
                        ("rotation_deg", "1-4", "rotation 1-4 (deg)"), ("translation_deg", "1-4", "translation 1-4 (deg)")],
              "fig15": [("structure_pct", "1-2", "structure error (%)")]}
    for name, spec in panels.items():
        fig, axes = plt.subplots(1, len(spec), figsize=(4.2 * len(spec), 3.6), squeeze=False)
        for ax, (key, motion, label) in zip(axes[0], spec):
            for method in methods:
                x, med, lo, hi = series(method, motion, key)
                if not x:
                    continue
                ax.plot(x, med, marker="o", ms=3, label=method, color=colours[method])
                ax.fill_between(x, lo, hi, alpha=0.15, color=colours[method])
            measure = {"rotation_deg": "rotation", "translation_deg": "translation", "structure_pct": "structure %"}[key]
            bx, by = bound(motion, measure)
            if bx:
                ax.plot(bx, by, "k--", lw=1, label="Cramer-Rao (RMS)")
            ax.set_xlabel("point noise (pixels)")
            ax.set_ylabel(label)
            ax.set_yscale("log")
            ax.grid(alpha=0.3)
        axes[0][0].legend(fontsize=7)
        fig.tight_layout()
        figures[name] = fig
    return figures
