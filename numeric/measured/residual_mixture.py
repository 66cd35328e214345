"""A noise model fitted to real residuals: a Gaussian scale mixture of the observations' w-test statistics.

Under Gaussian pixel noise of level ``sigma`` an observation's w-test statistic (:mod:`numeric.measured.snooping`)
is ``sigma^2 chi^2_d``. Real residuals are heavier-tailed (on the real COLMAP models the 99th percentile of
``w / sigma^2`` is 2 to 5 times chi^2_2's): detectors localise some corners worse than others. The model here gives
each observation a noise level drawn from ``K`` scales,

    w / sigma^2  ~  sum_j pi_j s_j chi^2_d,      P(w / sigma^2 > z) = sum_j pi_j Q(d / 2, z / (2 s_j)),

``Q`` the regularised upper incomplete gamma function (for ``d = 2``, ``exp(-z / (2 s_j))``). ``(pi_j, s_j)`` are
fitted by maximum likelihood to the statistics with ``d = 2`` at or below a cut ``c`` (the ``1 - TAIL_CUT`` quantile:
the model is fitted on the body and its tail extrapolated, so that the bad observations it is meant to find do not
fit it) and each scale at most ``MAX_SCALE``, by the EM algorithm for grouped and truncated data (Dempster, Laird and Rubin 1977; McLachlan and Jones, "Fitting
mixture models to grouped and truncated data via the EM algorithm", 1988): each component's expected share of the
unobserved tail is ``pi_j Q_j(c)``, and its mean above the cut is ``c + 2 s_j`` (the exponential's memorylessness).
``K = 1`` is the Gaussian model.

Neither bound is a property of the noise: a mixture fitted without them explains a model's bad observations as a
wide component of noise, and then does not flag them (``w-test-unbounded`` in ``docs/realdata/verification.md``).
``MAX_SCALE`` is the prior that noise of more than 3 times an image's typical level is an error. Both bounds are
chosen by measurement, ``python tools/bench_verification.py --sweep`` (``docs/realdata/verification-sweep.md``: the
most planted bad observations flagged with at most 3 % of the untouched tracks flagged on every real model). A
dataset with more than ``TAIL_CUT`` of its observations bad has some of them in the fitted body.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import gammaincc

COMPONENTS = 3
TAIL_CUT = 0.05
MAX_SCALE = 9.0        # the largest component's variance, in units of sigma^2 (a standard deviation of 3 sigma)
EM_ITERATIONS = 20000
EM_TOL = 1e-9          # stop when no weight and no relative scale moves by more
GROUPS = 400           # the statistics grouped in this many geometric bins (each its count and mean)


@dataclass(frozen=True)
class ScaleMixture:
    """``P(w / sigma^2 > z) = sum_j weights_j Q(d / 2, z / (2 scales_j))`` (module docstring)."""
    weights: tuple
    scales: tuple
    cut: float | None = None

    def logsf(self, z: np.ndarray, d: np.ndarray) -> np.ndarray:
        """``log P(w / sigma^2 > z)`` with ``d`` degrees of freedom (``d = 0``: 0, nothing is tested)."""
        z, d = np.broadcast_arrays(np.asarray(z, float), np.asarray(d))
        out = np.zeros(z.shape)
        terms = []
        for p, s in zip(self.weights, self.scales):
            with np.errstate(divide="ignore"):
                if np.all(d == 2):
                    t = np.log(p) - z / (2 * s)
                else:
                    t = np.log(p) + np.log(gammaincc(np.maximum(d, 1) / 2, z / (2 * s)))
            terms.append(t)
        m = np.max(terms, axis=0)
        with np.errstate(invalid="ignore"):
            tot = m + np.log(np.sum([np.exp(t - m) for t in terms], axis=0))
        return np.where(d > 0, np.where(np.isfinite(m), tot, -np.inf), out)

    def to_json(self) -> dict:
        return {"model": "gaussian scale mixture of the w-test statistics", "weights": list(self.weights),
                "scales": list(self.scales), "fit_below": self.cut}

    @classmethod
    def from_json(cls, doc: dict) -> "ScaleMixture":
        return cls(tuple(float(x) for x in doc["weights"]), tuple(float(x) for x in doc["scales"]), doc.get("fit_below"))


GAUSSIAN = ScaleMixture((1.0,), (1.0,))


def _grouped(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The statistics in ``GROUPS`` geometric bins: each non-empty bin's mean and count (EM on grouped data)."""
    lo = max(float(z[z > 0].min()) if (z > 0).any() else 1e-12, 1e-12)
    edges = np.geomspace(lo, max(float(z.max()), lo) * (1 + 1e-12), GROUPS + 1)
    at = np.clip(np.searchsorted(edges, z, side="right") - 1, 0, GROUPS - 1)
    cnt = np.bincount(at, minlength=GROUPS).astype(float)
    tot = np.bincount(at, weights=z, minlength=GROUPS)
    keep = cnt > 0
    return tot[keep] / cnt[keep], cnt[keep]


def fit(z: np.ndarray, components: int = COMPONENTS, tail_cut: float = TAIL_CUT,
        max_scale: float = MAX_SCALE) -> ScaleMixture:
    """The mixture of ``components`` scales fitted to statistics ``z = w / sigma^2`` with ``d = 2`` (module
    docstring). Starts: the scales at the 50, 90 and 99 % quantiles of ``z`` over ``2 ln 2``."""
    z = np.asarray(z, float)
    z = z[np.isfinite(z)]
    if len(z) < 10 * components:
        return GAUSSIAN
    c = float(np.quantile(z, 1 - tail_cut)) if tail_cut > 0 else np.inf
    body, cnt = _grouped(z[z <= c])
    n = cnt.sum()
    q = np.quantile(z[z <= c], np.linspace(0.5, 0.99, components)) / (2 * np.log(2))
    mu = 2 * np.maximum(q, 1e-12)                         # component means of w / sigma^2 (d = 2: 2 s)
    p = np.full(components, 1.0 / components)
    for _ in range(EM_ITERATIONS):
        ll = np.log(p) - np.log(mu) - body[:, None] / mu
        m = ll.max(axis=1, keepdims=True)
        r = np.exp(ll - m)
        r *= (cnt / r.sum(axis=1))[:, None]
        tail = p * np.exp(-c / mu) if np.isfinite(c) else np.zeros(components)
        F = 1.0 - tail.sum()
        miss = n * (1.0 - F) / F * tail / max(tail.sum(), 1e-300)      # expected unobserved points per component
        nj = r.sum(axis=0) + miss
        zj = (r * body[:, None]).sum(axis=0) + (miss * (c + mu) if np.isfinite(c) else 0.0)
        p_new = np.maximum(nj / nj.sum(), 1e-12)
        mu_new = np.clip(zj / np.maximum(nj, 1e-300), 1e-12, 2 * max_scale)
        done = max(np.max(np.abs(p_new - p)), np.max(np.abs(mu_new / mu - 1))) < EM_TOL
        p, mu = p_new, mu_new
        if done:
            break
    order = np.argsort(mu)
    return ScaleMixture(tuple(float(x) for x in p[order]), tuple(float(x) for x in mu[order] / 2),
                        None if not np.isfinite(c) else c)
