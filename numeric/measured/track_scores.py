"""Per-track tests of measured features against the rank conditions, batched over tracks seen in ``k`` views.

Inputs are arrays over ``N`` tracks that share ``k``: pixels ``u`` ``(N, k, 2)`` (points) or segments ``s``
``(N, k, 4)`` (lines, end points ``x0 y0 x1 y1``), and their views (:class:`TrackViews`: ``K`` and the motion of
each view in the frame of the track's view 0, the reference, ``Pi_1 = [I, 0]``, eq. (15)).

Noise model (the one every score below is measured against): each corner is its true image plus independent
Gaussian noise of ``sigma`` pixels in each image coordinate; each segment's two end points likewise, so only
their distances to the true image line matter. The geometric gold standard then is maximum likelihood:

* :func:`gold_points` — nonlinear least-squares triangulation, ``chi^2`` the sum of squared reprojection errors
  (px^2), ``2k - 3`` degrees of freedom;
* :func:`gold_lines` — the 3-D line minimising the squared distances of the measured end points to the
  reprojected lines (px^2), ``2k - 4`` degrees of freedom (a line has 4).

The rank test (:func:`rank_points`, :func:`rank_lines`) is the first-order version of the same statistic read off
``M`` itself: with ``M = U S V^T``, ``rank M <= r`` and ``U_o, V_o`` the singular vectors beyond ``r``, the residual
``E = U_o^T M V_o`` (the trailing singular values) is to first order linear in the pixel noise,
``dE = U_o^T dM V_o``, and

    chi^2 = vec(E)^T (J_E J_E^T)^+ vec(E),    J_E = d vec(E) / d(pixels),

a noise-normalised smallest singular value (the Sampson approximation of the geometric error of ``rank M <= r``).
``M`` is theory's matrix (50) (:mod:`numeric.measured.mv_rows`): for points ``D_1 = x_1`` and each other view's point
represented by two coimages of lines through it, the image's row and column through the pixel (Remark 2), so that
``M`` is ``2(k - 1) x 2`` and ``E`` has ``2k - 3`` entries; for lines ``D_1 = hat(l_1)``, ``M = M_l`` (23),
``(k - 1) x 4``, with the exact kernel vector ``[l_1; 0]`` removed first, and ``E`` has ``2(k - 2)`` entries. The
degrees of freedom equal the gold standard's. :func:`naive_points` / :func:`naive_lines` are the unnormalised
``sigma_2 / sigma_1`` of the paper's ``M_p`` (16) and ``M_l`` (23) with unit images, and :func:`sampson_pairs` the
largest Sampson distance of the epipolar constraint (18) over the pairs of views of a track.
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np

from numeric.base.linalg import hat
from numeric.measured.mv_rows import block, block_derivative


def homogeneous(u: np.ndarray) -> np.ndarray:
    return np.concatenate([u, np.ones(u.shape[:-1] + (1,))], axis=-1)


@dataclass(frozen=True)
class TrackViews:
    """The views of ``N`` tracks seen in ``k`` views each, in the frame of each track's reference view 0:
    ``K`` and ``K^{-1}`` ``(N, k, 3, 3)``, the motion ``R`` ``(N, k, 3, 3)``, ``T`` ``(N, k, 3)`` with
    ``Pi_1 = [I, 0]`` (eq. (15))."""
    K: np.ndarray
    Kinv: np.ndarray
    R: np.ndarray
    T: np.ndarray

    @classmethod
    def from_world(cls, K, R, t, Kinv=None) -> "TrackViews":
        """From world-to-camera motions ``x_cam = R X + t`` of every view of every track (``Kinv``: ``K^{-1}``
        where the caller has it)."""
        Rr = R @ np.swapaxes(R[:, 0], -1, -2)[:, None]
        return cls(K, np.linalg.inv(K) if Kinv is None else Kinv, Rr, t - (Rr @ t[:, 0, None, :, None])[..., 0])

    @property
    def k(self) -> int:
        return self.K.shape[1]

    @property
    def P(self) -> np.ndarray:
        """``K [R | T]`` in the reference frame ``(N, k, 3, 4)``."""
        return self.K @ np.concatenate([self.R, self.T[..., None]], -1)

    def without(self, j: int) -> "TrackViews":
        """The same tracks without view ``j``; dropping the reference re-refers them to the next view."""
        return self.reordered([v for v in range(self.k) if v != j])

    def rows(self, idx) -> "TrackViews":
        return TrackViews(self.K[idx], self.Kinv[idx], self.R[idx], self.T[idx])

    def reordered(self, order) -> "TrackViews":
        """The views in ``order`` (a list of view positions), re-referred to the new first view."""
        return self.gathered(np.arange(len(self.K))[:, None], np.asarray(order)[None, :])

    def gathered(self, rows: np.ndarray, order: np.ndarray) -> "TrackViews":
        """Track ``rows[n]`` with its views ``order[n]`` (``(n, k')`` view positions, broadcast), re-referred to
        the first of them."""
        R, T = self.R[rows, order], self.T[rows, order]
        R0t = np.swapaxes(R[:, 0], -1, -2)[:, None]
        return TrackViews(self.K[rows, order], self.Kinv[rows, order], R @ R0t,
                          T - (R @ R0t @ T[:, 0, None, :, None])[..., 0])

    @staticmethod
    def concat(parts: list["TrackViews"]) -> "TrackViews":
        return TrackViews(*(np.concatenate([getattr(p, f) for p in parts]) for f in ("K", "Kinv", "R", "T")))


def orthonormal_complement(a: np.ndarray) -> np.ndarray:
    """``(..., 3, 2)``: an orthonormal basis of the plane orthogonal to each 3-vector ``a`` (branch-free, Duff,
    Burgess, Christensen, Hery, Kensler, Liani, Villemin, "Building an Orthonormal Basis, Revisited", 2017)."""
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    x, y, z = a[..., 0], a[..., 1], a[..., 2]
    sg = np.where(z >= 0, 1.0, -1.0)
    b = -1.0 / (sg + z)
    c = x * y * b
    e1 = np.stack([1 + sg * x * x * b, sg * c, -sg * x], -1)
    e2 = np.stack([c, sg + y * y * b, -y], -1)
    return np.stack([e1, e2], -1)


def linearised(M: np.ndarray, dM: np.ndarray, rank: int, kernel: np.ndarray | None = None):
    """``(f, J_E)``: ``f = vec(E)``, ``E = U_o^T M V_o`` (module docstring), and ``J_E = d f / d(noise)``, batched.

    ``M`` ``(N, a, b)``, ``dM`` ``(N, a, b, q)`` its derivative with respect to the ``q`` noise coordinates (unit
    variance each), ``kernel`` ``(N, b)`` an exact kernel vector of ``M`` for every value of the noise (removed
    before the decomposition, so it adds no spurious entries)."""
    if kernel is not None:
        k = kernel / np.linalg.norm(kernel, axis=-1, keepdims=True)
        Q = np.linalg.svd(k[:, :, None])[0][:, :, 1:]
        M, dM = M @ Q, np.einsum("nabq,nbc->nacq", dM, Q)
    U, _, Vt = np.linalg.svd(M)
    Uo, Vo = U[:, :, rank:], np.swapaxes(Vt[:, rank:, :], 1, 2)
    n = M.shape[0]
    E = (np.swapaxes(Uo, 1, 2) @ M @ Vo).reshape(n, -1)
    J = np.einsum("nai,nabq,nbj->nijq", Uo, dM, Vo, optimize=True).reshape(n, E.shape[1], -1)
    return E, J


def first_order_chi2(M: np.ndarray, dM: np.ndarray, rank: int, kernel: np.ndarray | None = None,
                     offset: np.ndarray | None = None, correction: bool = False):
    """``f^T (J_E J_E^T)^+ f`` with ``(f, J_E)`` of :func:`linearised`, batched.

    With ``offset = n_0 - n`` (``M`` evaluated at corrected measurements ``n``, the data being ``n_0``) the residual
    is the linearisation at ``n`` evaluated at the data, ``f = vec(E) + J_E offset``. With ``correction`` the
    function also returns ``n_next - n_0 = -J_E^T (J_E J_E^T)^+ f``, the correction of the data onto the linearised
    constraint (the next ``n``).
    """
    E, J = linearised(M, dM, rank, kernel)
    if offset is not None:
        E = E + (J @ offset[..., None])[..., 0]
    Cp = np.linalg.pinv(J @ np.swapaxes(J, 1, 2), rcond=1e-12, hermitian=True)
    CE = (Cp @ E[..., None])[..., 0]
    chi2 = np.einsum("ni,ni->n", E, CE)
    if not correction:
        return chi2
    return chi2, -(np.swapaxes(J, 1, 2) @ CE[..., None])[..., 0]


def _point_system(u, V: TrackViews):
    """``M`` of point tracks and its derivatives. Each other view ``i`` contributes the rows of the image's column
    and row through its pixel, ``e_1 = [1, 0, -u]`` and ``e_2 = [0, 1, -v]`` in pixels, i.e. the coimages
    ``K_i^T e_c`` (Remark 2): ``M_i = E_i K_i A_i`` with ``A_i = [R_i x_1, T_i]`` (:func:`numeric.measured.mv_rows.block`).
    Returns ``M`` ``(N, k-1, 2, 2)``, ``d M_ic / d (pixel c of view i)`` ``(N, k-1, 2, 2)`` and
    ``d M_i / d u_1`` ``(N, k-1, 2, 2, 2)``."""
    x1 = (V.Kinv[:, 0] @ homogeneous(u[:, 0])[..., None])[..., 0]
    A = block("point", x1[:, None], V.R[:, 1:], V.T[:, 1:])              # (n, k-1, 3, 2)
    Z = V.K[:, 1:] @ A                                                    # the block in pixels
    M = Z[..., :2, :] - u[:, 1:, :, None] * Z[..., 2:3, :]
    d_own = -np.broadcast_to(Z[..., 2:3, :], M.shape)                    # d(e_c^T Z)/d(pixel c) = -Z_3
    dA = block_derivative("point", x1[:, None], V.R[:, 1:], V.T[:, 1:])  # (n, k-1, 3, 2, 3)
    dZ = np.einsum("nkab,nkbcj->nkacj", V.K[:, 1:], dA, optimize=True) @ V.Kinv[:, 0, None, None, :, :2]
    d_ref = dZ[..., :2, :, :] - u[:, 1:, :, None, None] * dZ[..., 2:3, :, :]
    return M, d_own, d_ref


def rank_points(u, V: TrackViews) -> tuple[np.ndarray, int]:
    """(chi^2 in px^2, degrees of freedom ``2k - 3``) of the rank test of ``M_p`` for point tracks.

    The formula of :func:`first_order_chi2` in closed form: ``v`` is the kernel of the ``2(k-1) x 2`` matrix ``M``,
    ``r = M v``; view ``i``'s rows depend on its own pixel only through a diagonal block ``D_i`` and every row on
    the reference pixel through ``G`` (``2(k-1) x 2``), so ``C = J J^T = diag(D_i D_i^T) + G G^T`` is inverted
    by Woodbury's identity with ``2 x 2`` solves, and the refit of ``v`` along the first left singular vector
    ``u_1`` is the Schur complement ``r^T C^-1 r - (u_1^T C^-1 r)^2 / (u_1^T C^-1 u_1)``.
    """
    n, k = u.shape[:2]
    M, d_own, d_ref = _point_system(u, V)
    Mf = M.reshape(n, -1, 2)
    _, W = np.linalg.eigh(np.swapaxes(Mf, 1, 2) @ Mf)
    v, vp = W[:, :, 0:1], W[:, :, 1:2]
    r, a = (Mf @ v)[..., 0], (Mf @ vp)[..., 0]                           # M v and sigma_1 u_1
    D = (d_own.reshape(n, -1, 2) @ v)[..., 0]                            # the diagonal of J's own-pixel part
    G = np.einsum("nicbq,nb->nicq", d_ref, v[..., 0]).reshape(n, -1, 2)
    W0 = 1.0 / D ** 2
    WG = W0[..., None] * G
    S = np.eye(2) + np.swapaxes(G, 1, 2) @ WG

    def cinv(x):                                                         # C^{-1} x by Woodbury
        return W0 * x - (WG @ np.linalg.solve(S, (np.swapaxes(WG, 1, 2) @ x[..., None])))[..., 0]
    Cr, Ca = cinv(r), cinv(a)
    chi2 = np.einsum("na,na->n", r, Cr) - np.einsum("na,na->n", a, Cr) ** 2 / np.einsum("na,na->n", a, Ca)
    return chi2, 2 * k - 3


def point_view_residuals(u, V: TrackViews) -> np.ndarray:
    """``(N, k)``: how far (px) each non-reference view's pixel is from the fitted ``rank M_p <= 1`` with the
    reference held, ``|r_i / D_i|`` over view ``i``'s two rows (the notation of :func:`rank_points`); the reference
    (column 0) is ``inf``, as it enters every row. A ranking of candidates to leave out, not a statistic."""
    n, k = u.shape[:2]
    M, d_own, _ = _point_system(u, V)
    Mf = M.reshape(n, -1, 2)
    v = np.linalg.eigh(np.swapaxes(Mf, 1, 2) @ Mf)[1][:, :, 0:1]
    r = (Mf @ v)[..., 0]
    D = (d_own.reshape(n, -1, 2) @ v)[..., 0]
    with np.errstate(all="ignore"):
        e = np.hypot(*np.moveaxis((r / D).reshape(n, k - 1, 2), -1, 0))
    return np.concatenate([np.full((n, 1), np.inf), np.where(np.isfinite(e), e, np.inf)], axis=1)


def point_linearisation(u, V: TrackViews) -> tuple[np.ndarray, np.ndarray]:
    """``M`` of point tracks as ``(N, 2(k-1), 2)`` and its full derivative ``(N, 2(k-1), 2, 2k)`` with respect to
    every pixel coordinate (view ``i``'s two coordinates the columns ``2i, 2i + 1``): the input of
    :func:`first_order_chi2` and :func:`linearised`."""
    n, k = u.shape[:2]
    M, d_own, d_ref = _point_system(u, V)
    dM = np.zeros((n, k - 1, 2, 2, 2 * k))
    for i in range(1, k):
        for c in range(2):
            dM[:, i - 1, c, :, 2 * i + c] = d_own[:, i - 1, c]
    dM[..., :2] = d_ref
    return M.reshape(n, -1, 2), dM.reshape(n, 2 * (k - 1), 2, 2 * k)


def rank_points_generic(u, V: TrackViews) -> tuple[np.ndarray, int]:
    """The same statistic as :func:`rank_points` through the general :func:`first_order_chi2` (a cross-check)."""
    k = u.shape[1]
    return first_order_chi2(*point_linearisation(u, V), 1), 2 * k - 3


def unit_line(s: np.ndarray):
    """The pixel line through a segment's end points, scaled so that ``m^T p~`` is a signed distance in pixels,
    and its derivative with respect to ``x0 y0 x1 y1`` (``(..., 3)``, ``(..., 3, 4)``)."""
    e0, e1 = homogeneous(s[..., :2]), homogeneous(s[..., 2:])
    c = np.cross(e0, e1)
    rho = np.linalg.norm(c[..., :2], axis=-1)
    m = c / rho[..., None]
    dc = np.concatenate([-hat(e1)[..., :2], hat(e0)[..., :2]], axis=-1)   # d(e0 x e1)/d(x0, y0, x1, y1)
    p = np.concatenate([m[..., :2], np.zeros(m.shape[:-1] + (1,))], -1)
    dm = (np.eye(3) - m[..., :, None] * p[..., None, :]) / rho[..., None, None]
    return m, dm @ dc


def _line_system(s, V: TrackViews):
    """``M_l`` (23) of line tracks from their segments ``(N, k-1, 4)``, the derivatives of each row with respect to
    its own view's end points and to the reference's (each ``(N, k-1, 4, 4)``), and the exact kernel ``[l_1; 0]``."""
    n, k = s.shape[:2]
    m, dm = unit_line(s)
    Kt = np.swapaxes(V.K, -1, -2)
    l, dl = (Kt @ m[..., None])[..., 0], Kt @ dm                         # calibrated coimages K^T m
    A = block("line", l[:, None, 0], V.R[:, 1:], V.T[:, 1:])             # (n, k-1, 3, 4)
    M = (l[:, 1:, None, :] @ A)[..., 0, :]                               # rows l_i^T A_i
    dA = block_derivative("line", l[:, None, 0], V.R[:, 1:], V.T[:, 1:])  # (n, k-1, 3, 4, 3)
    own = np.swapaxes(A, -1, -2) @ dl[:, 1:]                             # d m_i / d (view i's ends)
    ref = np.einsum("nia,niacb->nicb", l[:, 1:], dA) @ dl[:, 0, None]    # d m_i / d (reference's ends)
    kernel = np.concatenate([l[:, 0], np.zeros((n, 1))], -1)             # hat(l_1) l_1 = 0
    return M, own, ref, kernel


def _line_derivative(own, ref):
    """The full ``(N, k-1, 4, 4k)`` derivative of ``M_l`` with respect to every end point."""
    n, km1 = own.shape[:2]
    dM = np.zeros((n, km1, 4, 4 * (km1 + 1)))
    for i in range(1, km1 + 1):
        dM[:, i - 1, :, 4 * i:4 * i + 4] = own[:, i - 1]
    dM[..., :4] = ref
    return dM


def rank_lines(s, V: TrackViews) -> tuple[np.ndarray, int]:
    """(chi^2 in px^2, degrees of freedom ``2k - 4``) of the rank test of ``M_l`` (23) for line tracks (``k >= 3``).

    The formula of :func:`first_order_chi2` in closed form. With the exact kernel ``[l_1; 0]`` removed
    (``M Q``, ``Q`` an orthonormal basis of its complement), ``rank M_l <= 1`` says that every row ``m_i`` is
    parallel to one ``w`` (the first right singular vector): the residual of view ``i`` is ``r_i = B^T m_i``
    with ``B`` a basis of ``w^perp`` (two numbers). View ``i``'s own end points enter ``r_i`` only (a ``2 x 2``
    covariance block), the reference's end points every ``r_i`` (``G``, rank 4), so ``C = diag(C_i) + G G^T`` is
    inverted by Woodbury's identity; turning ``w`` by ``delta`` in ``w^perp`` changes ``r_i`` by ``-(w . m_i)
    delta``, and that refit is the Schur complement over its two columns ``A``:
    ``chi^2 = r^T C^-1 r - (A^T C^-1 r)^T (A^T C^-1 A)^-1 (A^T C^-1 r)``.
    """
    n, k = s.shape[:2]
    M, own, ref, kernel = _line_system(s, V)
    Q = np.zeros((n, 4, 3))                                              # complement of [l_1; 0]
    Q[:, :3, :2] = orthonormal_complement(kernel[:, :3])
    Q[:, 3, 2] = 1.0
    Mq = M @ Q                                                           # (n, k-1, 3)
    w = np.linalg.eigh(np.swapaxes(Mq, 1, 2) @ Mq)[1][..., -1]           # first right singular vector
    B = orthonormal_complement(w)                                        # (n, 3, 2)
    QB = (Q @ B)[:, None]                                                # (n, 1, 4, 2)
    r = (Mq @ B).reshape(n, -1)                                          # (n, 2(k-1))
    Oi = np.swapaxes(QB, -1, -2) @ own                                   # (n, k-1, 2, 4): d r_i / d own ends
    Ci = Oi @ np.swapaxes(Oi, -1, -2)                                    # (n, k-1, 2, 2)
    G = (np.swapaxes(QB, -1, -2) @ ref).reshape(n, -1, 4)                # (n, 2(k-1), 4)
    wm = (Mq @ w[..., None])[..., 0]                                     # (n, k-1): w . m_i
    A = -(wm[..., None, None] * np.eye(2)).reshape(n, -1, 2)             # (n, 2(k-1), 2)
    Wi = np.linalg.inv(Ci)

    def w0(x):                                                           # diag(C_i)^-1 x, x (n, 2(k-1), c)
        return (Wi @ x.reshape(n, k - 1, 2, -1)).reshape(n, 2 * (k - 1), -1)
    WG = w0(G)
    S = np.eye(4) + np.swapaxes(G, 1, 2) @ WG

    def cinv(x):
        return w0(x) - WG @ np.linalg.solve(S, np.swapaxes(WG, 1, 2) @ x)
    Cr, CA = cinv(r[..., None]), cinv(A)
    b = np.swapaxes(A, 1, 2) @ Cr
    chi2 = (r[:, None, :] @ Cr)[:, 0, 0] - (np.swapaxes(b, 1, 2) @ np.linalg.solve(np.swapaxes(A, 1, 2) @ CA, b))[:, 0, 0]
    return chi2, 2 * k - 4


LINE_PASSES = 3


def rank_lines_iterated(s, V: TrackViews, passes: int = LINE_PASSES) -> tuple[np.ndarray, int]:
    """The rank statistic of ``M_l`` through the general :func:`first_order_chi2`, iterated.

    ``passes = 1`` equals :func:`rank_lines` (a cross-check). Each further pass linearises ``M_l`` again at the end
    points corrected onto the previous linearisation (the iterated Sampson correction, Kanatani 1996, whose fixed
    point is the maximum-likelihood estimate) and evaluates that linearisation at the data.
    """
    n, k = s.shape[:2]
    s0 = s.reshape(n, -1)
    cur = s0
    for p in range(passes):
        M, own, ref, kernel = _line_system(cur.reshape(s.shape), V)
        chi2, corr = first_order_chi2(M, _line_derivative(own, ref), 1, kernel, offset=None if p == 0 else s0 - cur,
                                      correction=True)
        cur = s0 + corr
    return chi2, 2 * k - 4


def naive_points(u, V: TrackViews) -> np.ndarray:
    """``sigma_2 / sigma_1`` of the paper's ``M_p`` (16) with unit images (no noise model)."""
    x = (V.Kinv @ homogeneous(u)[..., None])[..., 0]
    x /= np.linalg.norm(x, axis=-1, keepdims=True)
    A = block("point", x[:, None, 0], V.R[:, 1:], V.T[:, 1:])
    M = (hat(x[:, 1:]) @ A).reshape(len(u), -1, 2)
    S = np.linalg.svd(M, compute_uv=False)
    return S[:, 1] / S[:, 0]


def naive_lines(s, V: TrackViews) -> np.ndarray:
    """``sigma_2 / sigma_1`` of the paper's ``M_l`` (23) with unit coimages (no noise model)."""
    m, _ = unit_line(s)
    l = (np.swapaxes(V.K, -1, -2) @ m[..., None])[..., 0]
    l /= np.linalg.norm(l, axis=-1, keepdims=True)
    M = (l[:, 1:, None, :] @ block("line", l[:, None, 0], V.R[:, 1:], V.T[:, 1:]))[..., 0, :]
    S = np.linalg.svd(M, compute_uv=False)
    return S[:, 1] / S[:, 0]


def sampson_pairs(u, V: TrackViews) -> np.ndarray:
    """The largest Sampson distance (px) of the epipolar constraint ``u_j~^T F_ji u_i~ = 0`` over the pairs of
    views of each track, ``F_ji = K_j^{-T} hat(T_ji) R_ji K_i^{-1}`` from the cameras (eq. (18) in pixels)."""
    k = u.shape[1]
    uh = homogeneous(u)
    best = np.zeros(len(u))
    for i, j in combinations(range(k), 2):
        Rji = V.R[:, j] @ np.swapaxes(V.R[:, i], 1, 2)
        Tji = V.T[:, j] - (Rji @ V.T[:, i, :, None])[..., 0]
        F = np.swapaxes(V.Kinv[:, j], 1, 2) @ hat(Tji) @ Rji @ V.Kinv[:, i]
        Fu, Ftu = (F @ uh[:, i, :, None])[..., 0], (np.swapaxes(F, 1, 2) @ uh[:, j, :, None])[..., 0]
        num = np.einsum("na,na->n", uh[:, j], Fu)
        den = Fu[:, 0] ** 2 + Fu[:, 1] ** 2 + Ftu[:, 0] ** 2 + Ftu[:, 1] ** 2
        best = np.maximum(best, np.abs(num) / np.sqrt(den))
    return best


def _solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``A^-1 b`` over a batch; a batch with a singular ``A`` is solved by the pseudo-inverse instead."""
    try:
        return np.linalg.solve(A, b[..., None])[..., 0]
    except np.linalg.LinAlgError:
        return (np.linalg.pinv(A) @ b[..., None])[..., 0]


GOLD_ITERATIONS = 50
GOLD_FTOL = 1e-10


def _lm(residual_jac, x0, retract, iters: int = GOLD_ITERATIONS, tol: float = GOLD_FTOL):
    """Levenberg-Marquardt over a batch, each track with its own damping, evaluating only the tracks still running.

    ``residual_jac(x, idx) -> (r (n, p), J (n, p, d))`` for the tracks ``idx`` at states ``x`` (``J`` in local
    coordinates of dimension ``d``); ``retract(x, delta, idx)`` moves states by a local step. A track stops when a
    step lowers its cost by less than ``tol`` relative (or its damping runs away). Returns the states, the costs
    and the iterations per track.
    """
    n = len(x0)
    x = x0.copy()
    all_idx = np.arange(n)
    r, J = residual_jac(x, all_idx)
    cost = np.einsum("np,np->n", r, r)
    mu = np.full(n, 1e-3)
    steps = np.zeros(n, dtype=int)
    active = np.flatnonzero(np.isfinite(cost))
    r, J = r[active], J[active]
    for _ in range(iters):
        if not len(active):
            break
        H = np.swapaxes(J, 1, 2) @ J
        g = np.einsum("npd,np->nd", J, r)
        D = np.einsum("nii->ni", H)
        A = H + (mu[active, None] * np.maximum(D, 1e-12))[..., None] * np.eye(H.shape[-1])
        with np.errstate(all="ignore"):
            xn = retract(x[active], -_solve(A, g), active)
            rn, Jn = residual_jac(xn, active)
            cn = np.einsum("np,np->n", rn, rn)
        c0 = cost[active]
        better = np.isfinite(cn) & (cn < c0)
        done = better & (c0 - cn <= tol * np.maximum(c0, 1e-300))
        x[active[better]] = xn[better]
        cost[active[better]] = cn[better]
        r[better], J[better] = rn[better], Jn[better]
        mu[active] = np.where(better, mu[active] / 10, mu[active] * 10)
        steps[active] += 1
        keep = ~done & (mu[active] < 1e12)
        active, r, J = active[keep], r[keep], J[keep]
    return x, cost, steps


def _add(x, delta, idx):
    return x + delta


def linear_triangulation(u, P) -> np.ndarray:
    """The point ``X`` minimising ``|A [X; 1]|`` with the rows ``u P_3 - P_1``, ``v P_3 - P_2`` of each view (``P``
    scaled to unit norm): the kernel of ``N_p`` with its depths eliminated (the DLT)."""
    Pn = P / np.linalg.norm(P, axis=(-2, -1), keepdims=True)
    A = np.concatenate([u[..., 0:1] * Pn[..., 2, :] - Pn[..., 0, :], u[..., 1:2] * Pn[..., 2, :] - Pn[..., 1, :]], -2)
    X = np.linalg.svd(A)[2][..., -1, :]
    return X[..., :3] / np.where(np.abs(X[..., 3:]) > 1e-12, X[..., 3:], 1e-12)


def gold_points(u, V: TrackViews, iters: int = GOLD_ITERATIONS, info: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(chi^2 in px^2, the points ``(N, 3)`` in the reference frame): maximum-likelihood triangulation, Levenberg-
    Marquardt from :func:`linear_triangulation` until a step lowers the cost by less than ``GOLD_FTOL`` relative
    (``info["steps"]``, if given: the steps each track took)."""
    P = V.P

    def rj(X, idx):
        Pi, ui = P[idx], u[idx]
        q = (Pi[..., :3] @ X[:, None, :, None])[..., 0] + Pi[..., 3]
        p = q[..., :2] / q[..., 2:]
        J = (Pi[..., :2, :3] - p[..., None] * Pi[..., 2:3, :3]) / q[..., 2:, None]
        return (p - ui).reshape(len(idx), -1), J.reshape(len(idx), -1, 3)
    X, cost, steps = _lm(rj, linear_triangulation(u, P), _add, iters)
    if info is not None:
        info["steps"] = steps
    return cost, X


def _orthogonal_basis(d: np.ndarray) -> np.ndarray:
    """``(n, 3, 2)``: an orthonormal basis of the plane orthogonal to each direction ``d``."""
    d = d / np.linalg.norm(d, axis=-1, keepdims=True)
    return np.swapaxes(np.linalg.svd(d[:, None, :])[2][:, 1:], 1, 2)


def linear_line(s, P) -> np.ndarray:
    """Two points ``(N, 6)`` of the line in the kernel of the back-projected planes ``P_i^T m_i`` (``N_l``, (13)):
    those that project nearest to the end points of view 0's segment."""
    m, _ = unit_line(s)
    planes = np.einsum("nkij,nki->nkj", P, m)
    planes /= np.linalg.norm(planes, axis=-1, keepdims=True)
    W = np.linalg.svd(planes)[2][:, -2:]                                 # (n, 2, 4): homogeneous points of L
    e = homogeneous(s[:, 0].reshape(-1, 2, 2))
    ends = []
    for a in range(2):
        B = hat(e[:, a]) @ P[:, 0] @ np.swapaxes(W, 1, 2)                # hat(e) P_0 [A, B]
        Xh = np.einsum("nl,nlk->nk", np.linalg.svd(B)[2][:, -1], W)
        ends.append(Xh[:, :3] / np.where(np.abs(Xh[:, 3:]) > 1e-12, Xh[:, 3:], 1e-12))
    return np.concatenate(ends, -1)


def gold_lines(s, V: TrackViews, iters: int = GOLD_ITERATIONS, info: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(chi^2 in px^2, two points of each line ``(N, 2, 3)``): the maximum-likelihood 3-D line, Levenberg-Marquardt
    from :func:`linear_line` over its four degrees of freedom (each point moved orthogonally to the line;
    ``info["steps"]`` as for :func:`gold_points`)."""
    P = V.P
    eh = homogeneous(s.reshape(len(s), -1, 2, 2))                        # (n, k, 2, 3)

    def rj(x, idx):
        Pi, ei = P[idx], eh[idx]
        B = _orthogonal_basis(x[:, 3:] - x[:, :3])
        qa = (Pi[..., :3] @ x[:, None, :3, None])[..., 0] + Pi[..., 3]
        qb = (Pi[..., :3] @ x[:, None, 3:, None])[..., 0] + Pi[..., 3]
        ln = np.cross(qa, qb)
        rho = np.linalg.norm(ln[..., :2], axis=-1)[..., None]
        d = np.einsum("nki,nkei->nke", ln, ei) / rho
        pp = np.concatenate([ln[..., :2], np.zeros(ln.shape[:-1] + (1,))], -1) / rho
        dd = (ei - d[..., None] * pp[:, :, None, :]) / rho[..., None]    # d distance / d line
        PB = Pi[..., :3] @ B[:, None]
        Ja = dd @ -hat(qb) @ PB
        Jb = dd @ hat(qa) @ PB
        return d.reshape(len(idx), -1), np.concatenate([Ja, Jb], -1).reshape(len(idx), -1, 4)

    def retract(x, delta, idx):
        B = _orthogonal_basis(x[:, 3:] - x[:, :3])
        return np.concatenate([x[:, :3] + (B @ delta[:, :2, None])[..., 0], x[:, 3:] + (B @ delta[:, 2:, None])[..., 0]], -1)
    x, cost, steps = _lm(rj, linear_line(s, P), retract, iters)
    if info is not None:
        info["steps"] = steps
    return cost, x.reshape(-1, 2, 3)
