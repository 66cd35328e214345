"""Bundle adjustment on measured tracks: the geometric gold standard a careful practitioner runs after Algorithm 1.

Minimises, over the motion of every view but the reference (``R_v = exp(hat(w_v)) R_v^0``, ``T_v``), the points
``X_j`` and the lines (a point ``L0`` and a unit direction ``Ld``, moved in the plane normal to the starting
direction: two coordinates for the point, two for the direction, the line's four degrees of freedom), a robust sum
of the pixel residuals:

* a corner ``u`` of view ``v``: ``pi(K_v (R_v X_j + T_v)) - u`` (two residuals);
* a segment of view ``v``: the signed distances of its two end points to the projected line (two residuals, the
  line through the projections of ``L0`` and of the point at infinity ``[Ld; 0]``);

with the Huber loss at ``HUBER_K`` x ``sigma_px`` (``sigma_px`` the dataset check's noise estimate,
:func:`numeric.measured.track_check.check_dataset`). The gauge is the reference view (``R = I``, ``T = 0``, not parameters)
and the scale: ``|T_s|`` of the view ``s`` farthest from the reference keeps its starting value.

Solvers: ``"schur"`` (default), the one bundle adjustment of mvrank, :mod:`numeric.motion.lm` (Levenberg-Marquardt
with the Schur complement on the cameras, as the Section 7 experiment runs it; converged when an iteration lowers
the cost by less than 1e-10 relative, or no damped step lowers it), at most ``max_nfev`` iterations; ``"scipy"``, ``scipy.optimize.least_squares`` (trust region
reflective, finite differences over the Jacobian's sparsity pattern, the scale tied by one extra residual;
converged when its tolerances ``TOL`` are met within ``max_nfev`` evaluations), kept as the measured comparison.
"""
from __future__ import annotations

import time

import numpy as np
from scipy.optimize import least_squares
from scipy.sparse import lil_matrix

from numeric.measured.dataset import Dataset
from numeric.motion.observations import Observations
from numeric.motion.tracks import Factorization
from numeric.motion.lm import line_residuals, normal_basis as _normal_basis, point_residuals, rodrigues as _rodrigues

MAX_NFEV = 200
HUBER_K = 1.345          # the Huber threshold in sigmas (95 % efficiency at Gaussian noise)
TOL = 1e-10


class _Problem:
    def __init__(self, ds: Dataset, f: Factorization, obs: Observations):
        self.m, self.ref = ds.m, f.reference
        self.views = [v for v in range(ds.m) if v != f.reference]
        self.R0, self.T0 = f.R.copy(), f.T.copy()
        bad_p, bad_l = set(f.rejected_points), set(f.rejected_lines)
        self.pts = [j for j in range(len(f.X)) if np.isfinite(f.X[j, 0]) and j not in bad_p]
        self.lns = [k for k in range(len(f.line_points)) if np.isfinite(f.line_points[k, 0]) and k not in bad_l
                    and len(obs.lines[k]) >= 3]
        self.X0 = f.X[self.pts]
        self.L0, self.Ld = f.line_points[self.lns], f.line_directions[self.lns]
        self.B = _normal_basis(self.Ld) if len(self.lns) else np.zeros((0, 2, 3))
        # observations as flat arrays: view, feature (row in self.pts / self.lns), measurement
        pv, pj, pu = [], [], []
        for i, j in enumerate(self.pts):
            for v, u in obs.pixels[j].items():
                pv.append(v), pj.append(i), pu.append(u)
        lv, lk, ls = [], [], []
        for i, k in enumerate(self.lns):
            for v, s in obs.segments[k].items():
                lv.append(v), lk.append(i), ls.append(s)
        self.pv, self.pj, self.pu = np.array(pv, int), np.array(pj, int), np.array(pu).reshape(-1, 2)
        self.lv, self.lk, self.ls = np.array(lv, int), np.array(lk, int), np.array(ls).reshape(-1, 4)
        self.K = np.array(obs.K)
        self.scale_view = max(self.views, key=lambda v: np.linalg.norm(self.T0[v]))
        self.scale = np.linalg.norm(self.T0[self.scale_view])
        self.nc, self.np_, self.nl = 6 * len(self.views), 3 * len(self.pts), 4 * len(self.lns)

    def unpack(self, x):
        R, T = self.R0.copy(), self.T0.copy()
        c = x[:self.nc].reshape(-1, 6)
        R[self.views] = _rodrigues(c[:, :3]) @ self.R0[self.views]
        T[self.views] = self.T0[self.views] + c[:, 3:]
        X = self.X0 + x[self.nc:self.nc + self.np_].reshape(-1, 3)
        q = x[self.nc + self.np_:].reshape(-1, 4)
        L0 = self.L0 + np.einsum("ka,kai->ki", q[:, :2], self.B)
        Ld = self.Ld + np.einsum("ka,kai->ki", q[:, 2:], self.B)
        Ld = Ld / np.linalg.norm(Ld, axis=1, keepdims=True)
        return R, T, X, L0, Ld

    def residuals(self, x):
        R, T, X, L0, Ld = self.unpack(x)
        out = [point_residuals(R[self.pv], T[self.pv], self.K[self.pv], X[self.pj], self.pu).ravel()]
        if len(self.lv):
            out.append(line_residuals(R[self.lv], T[self.lv], self.K[self.lv], L0[self.lk], Ld[self.lk],
                                      self.ls).ravel())
        out.append([1e3 * (np.linalg.norm(T[self.scale_view]) / self.scale - 1)])
        return np.concatenate(out)

    def sparsity(self):
        rows = 2 * len(self.pv) + 2 * len(self.lv) + 1
        S = lil_matrix((rows, self.nc + self.np_ + self.nl), dtype=int)
        col = {v: 6 * i for i, v in enumerate(self.views)}
        r = 0
        for v, j in zip(self.pv, self.pj):
            if v in col:
                S[r:r + 2, col[v]:col[v] + 6] = 1
            S[r:r + 2, self.nc + 3 * j:self.nc + 3 * j + 3] = 1
            r += 2
        for v, k in zip(self.lv, self.lk):
            if v in col:
                S[r:r + 2, col[v]:col[v] + 6] = 1
            c0 = self.nc + self.np_ + 4 * k
            S[r:r + 2, c0:c0 + 4] = 1
            r += 2
        c = col[self.scale_view]
        S[r, c + 3:c + 6] = 1
        return S


def bundle_adjust(ds: Dataset, start: Factorization, sigma_px: float, obs: Observations | None = None,
                  use_lines: bool = True, max_nfev: int = MAX_NFEV, solver: str = "schur", loss: str = "huber") -> dict:
    """Bundle adjustment from ``start`` (its kept tracks); the result in the reference view's frame. ``solver``:
    ``"schur"`` (:mod:`numeric.motion.lm`, ``max_nfev`` its iterations) or ``"scipy"`` (``least_squares``);
    ``loss``: ``"huber"`` (at ``HUBER_K sigma_px``) or ``"squared"`` (on observations already filtered; schur only)."""
    t0 = time.perf_counter()
    obs = obs or Observations.of(ds)
    if not use_lines:
        obs = Observations(obs.m, obs.K, obs.points, obs.pixels, [], [])
    pb = _Problem(ds, start, obs)
    if solver == "schur":
        return _schur(pb, start, sigma_px, max_nfev, t0, loss)
    x0 = np.zeros(pb.nc + pb.np_ + pb.nl)
    res = least_squares(pb.residuals, x0, jac_sparsity=pb.sparsity(), loss="huber", f_scale=HUBER_K * sigma_px,
                        x_scale="jac", method="trf", max_nfev=max_nfev, ftol=TOL, xtol=TOL, gtol=TOL)
    R, T, X, L0, Ld = pb.unpack(res.x)
    Xall = np.full_like(start.X, np.nan)
    Xall[pb.pts] = X
    r0, r1 = pb.residuals(x0)[:-1], res.fun[:-1]
    return {"R": R, "T": T, "X": Xall, "converged": bool(res.status > 0), "iterations": int(res.nfev),
            "rejected_points": start.rejected_points, "rejected_lines": start.rejected_lines,
            "seconds": time.perf_counter() - t0, "sigma_px": sigma_px,
            "median_residual_px": [float(np.median(np.abs(r0))), float(np.median(np.abs(r1)))],
            "note": f"Huber at {HUBER_K} x {sigma_px:.3g} px; "
                    f"{len(pb.pts)} points, {len(pb.lns)} lines; status {res.status}"}


def _schur(pb: _Problem, start: Factorization, sigma_px: float, max_iter: int, t0: float, loss: str = "huber") -> dict:
    from numeric.motion import lm
    st = lm.Structure(pb.m, pb.ref, pb.scale_view, len(pb.pts), len(pb.lns), pv=pb.pv, pj=pb.pj, lv=pb.lv, lk=pb.lk)
    ms = lm.Measurements(pb.K, pb.pu[None], pb.ls[None])
    prob = lm.Problem(st, ms, HUBER_K * sigma_px if loss == "huber" else None)
    s0 = lm.State(pb.R0[None], pb.T0[None], pb.X0[None], pb.L0[None], pb.Ld[None])
    r0 = np.abs(point_residuals(pb.R0[pb.pv], pb.T0[pb.pv], pb.K[pb.pv], pb.X0[pb.pj], pb.pu))
    run = lm.solve(prob, s0, max_iter)
    s = run.state.take(0)
    r1 = np.abs(point_residuals(s.R[pb.pv], s.T[pb.pv], pb.K[pb.pv], s.X[pb.pj], pb.pu))
    Xall = np.full_like(start.X, np.nan)
    Xall[pb.pts] = s.X
    # converged: a convergence test of numeric.motion.lm passed after at least one accepted step
    converged = bool(run.stopped[0]) and int(run.iterations[0]) > 0 and bool(np.isfinite(run.cost[0]))
    return {"R": s.R, "T": s.T, "X": Xall, "converged": converged, "iterations": int(run.iterations[0]),
            "rejected_points": start.rejected_points, "rejected_lines": start.rejected_lines,
            "seconds": time.perf_counter() - t0, "sigma_px": sigma_px,
            "median_residual_px": [float(np.median(r0)), float(np.median(r1))],
            "cost": [float(run.start_cost[0]), float(run.cost[0])],
            "note": (f"Huber at {HUBER_K} x {sigma_px:.3g} px" if loss == "huber" else "squared loss") +
                    f"; {len(pb.pts)} points, "
                    f"{len(pb.lns)} lines; Levenberg-Marquardt with the Schur complement"}
