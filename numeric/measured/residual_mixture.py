"""A noise model fitted to real residuals: a Gaussian scale mixture of the observations' w-test statistics, beside
a class of bad observations.

Under Gaussian pixel noise of level ``sigma`` an observation's w-test statistic (:mod:`numeric.measured.snooping`)
is ``sigma^2 chi^2_d``. Real residuals are heavier-tailed (on the real COLMAP models the 99th percentile of
``w / sigma^2`` is 2 to 5 times chi^2_2's): detectors localise some corners worse than others. The model here gives
each observation a noise level drawn from ``K`` scales,

    w / sigma^2  ~  sum_j pi_j s_j chi^2_d,      P(w / sigma^2 > z) = sum_j pi_j Q(d / 2, z / (2 s_j)),

``Q`` the regularised upper incomplete gamma function (for ``d = 2``, ``exp(-z / (2 s_j))``): the null
distribution the p-values are read from. ``(pi_j, s_j)`` are fitted by maximum likelihood (the EM algorithm,
Dempster, Laird and Rubin 1977, on the statistics with ``d = 2`` grouped in geometric bins) beside one more
component, the bad observations: each noise scale at most ``MAX_SCALE``, the bad class's at least ``BAD_GAP``
times that (at the bound itself, on a model already filtered, it took the noise's tail and the noise model collapsed:
the filtered model then flagged again), its weight free. On data without bad observations its weight goes to 0, and the false-alarm rate holds at every track length
(tested on simulated tracks with mixture noise, ``tests/test_snooping.py``); on a model with bad observations they
are explained by that class instead of widening the noise.

``MAX_SCALE`` is a prior, not a property of the noise: a mixture fitted without it and without the bad class
explains a model's bad observations as a wide component of noise and then does not flag them (``w-test-unbounded``
in ``docs/realdata/verification.md``). It is chosen by measurement: ``python tools/bench_verification.py --sweep``
(``docs/realdata/verification-sweep.md``: the most planted bad observations flagged with at most 2 % of the
untouched tracks flagged on every real model, a margin on the goal of 3 %), where the alternative, a fit truncated
at a quantile (:func:`fit` with ``outliers=False, tail_cut``; McLachlan and Jones 1988), is measured beside it.
``K = 1`` with no bad class is the Gaussian model.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import gammaincc

COMPONENTS = 3
MAX_SCALE = 6.0        # the largest noise component's variance, in units of sigma^2
BAD_GAP = 4.0          # the class of bad observations has a scale at least this many times MAX_SCALE
EM_ITERATIONS = 20000
EM_TOL = 1e-9          # stop when no weight and no relative scale moves by more,
EM_LL_TOL = 1e-8       # or when an iteration raises the log-likelihood by less than this per statistic (a flat
#                        likelihood: redundant components drift for thousands of iterations and gain nothing)
GROUPS = 400           # the statistics grouped in this many geometric bins (each its count and mean)


@dataclass(frozen=True)
class ScaleMixture:
    """``P(w / sigma^2 > z) = sum_j weights_j Q(d / 2, z / (2 scales_j))`` (module docstring); ``outliers``, the
    fitted class of bad observations ``(weight, scale)`` (a record, not part of the null), ``cut`` the truncation of
    a truncated fit."""
    weights: tuple
    scales: tuple
    cut: float | None = None
    outliers: tuple | None = None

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
                "scales": list(self.scales), "fit_below": self.cut,
                "bad_observations": None if self.outliers is None else {"weight": self.outliers[0],
                                                                         "scale": self.outliers[1]}}

    @classmethod
    def from_json(cls, doc: dict) -> "ScaleMixture":
        bad = doc.get("bad_observations")
        return cls(tuple(float(x) for x in doc["weights"]), tuple(float(x) for x in doc["scales"]), doc.get("fit_below"),
                   None if bad is None else (float(bad["weight"]), float(bad["scale"])))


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


def fit(z: np.ndarray, components: int = COMPONENTS, max_scale: float = MAX_SCALE, outliers: bool = True,
        tail_cut: float = 0.0) -> ScaleMixture:
    """The mixture of ``components`` noise scales (each at most ``max_scale``) fitted to statistics
    ``z = w / sigma^2`` with ``d = 2``, with the class of bad observations (scale at least ``max_scale``) where
    ``outliers`` (module docstring; its scale at least ``BAD_GAP max_scale``, so that it cannot stand in for a
    noise component). ``tail_cut > 0``: instead, the fit truncated at the ``1 - tail_cut`` quantile,
    EM for truncated data (each component's expected share of the unobserved tail ``pi_j Q_j(c)``, its mean above
    the cut ``c + 2 s_j`` by the exponential's memorylessness). Starts: the noise scales at the 50 to 99 %
    quantiles over ``2 ln 2``, the bad class at its least scale with weight 1 %."""
    z = np.asarray(z, float)
    z = z[np.isfinite(z)]
    if len(z) < 10 * components:
        return GAUSSIAN
    c = float(np.quantile(z, 1 - tail_cut)) if tail_cut > 0 else np.inf
    body, cnt = _grouped(z[z <= c])
    n = cnt.sum()
    q = np.quantile(z[z <= c], np.linspace(0.5, 0.99, components)) / (2 * np.log(2))
    mu = 2 * np.clip(q, 1e-12, max_scale)                # component means of w / sigma^2 (d = 2: 2 s)
    p = np.full(components, 1.0 / components)
    lo, hi = np.full(components, 1e-12), np.full(components, 2 * max_scale)
    extra = outliers and np.isfinite(max_scale) and not np.isfinite(c)
    if extra:
        mu, p = np.append(mu, 2 * BAD_GAP * max_scale), np.append(0.99 * p, 0.01)
        lo, hi = np.append(lo, 2 * BAD_GAP * max_scale), np.append(hi, np.inf)
    last = -np.inf
    for _ in range(EM_ITERATIONS):
        ll = np.log(p) - np.log(mu) - body[:, None] / mu
        m = ll.max(axis=1, keepdims=True)
        r = np.exp(ll - m)
        tot = r.sum(axis=1)
        loglik = float(np.sum(cnt * (m[:, 0] + np.log(tot))))
        if loglik - last < EM_LL_TOL * n:
            break
        last = loglik
        r *= (cnt / tot)[:, None]
        nj, zj = r.sum(axis=0), (r * body[:, None]).sum(axis=0)
        if np.isfinite(c):
            tail = p * np.exp(-c / mu)
            F = 1.0 - tail.sum()
            miss = n * (1.0 - F) / F * tail / max(tail.sum(), 1e-300)  # expected unobserved points per component
            nj, zj = nj + miss, zj + miss * (c + mu)
        p_new = np.maximum(nj / nj.sum(), 1e-12)
        mu_new = np.clip(zj / np.maximum(nj, 1e-300), lo, hi)
        done = max(np.max(np.abs(p_new - p)), np.max(np.abs(mu_new / mu - 1))) < EM_TOL
        p, mu = p_new, mu_new
        if done:
            break
    bad = (float(p[-1]), float(mu[-1] / 2)) if extra else None
    p, mu = (p[:-1], mu[:-1]) if extra else (p, mu)
    p = p / p.sum()
    order = np.argsort(mu)
    return ScaleMixture(tuple(float(x) for x in p[order]), tuple(float(x) for x in mu[order] / 2),
                        None if not np.isfinite(c) else c, bad)
