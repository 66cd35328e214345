"""The test of one observation: how much of a track's rank statistic one observation carries (data snooping).

The rank statistic of a track (:mod:`numeric.measured.track_scores`) is the squared norm of the smallest
correction ``delta`` of the measurements (px, whitened by the noise model) that puts them on the linearised rank
condition ``rank M <= r``: with the residual ``f`` of ``M`` (eq. (16) / (50) for points, (23) for lines) and its
Jacobian ``J`` with respect to the measurements, after the nuisance direction of ``M``'s kernel is eliminated::

    delta = -J^T W f,    chi^2 = f^T W f = |delta|^2,    Pi = J^T W J,

``Pi`` the orthogonal projector (rank ``D``, the degrees of freedom) onto the directions of measurement space the
condition constrains, and under Gaussian noise of unit variance ``delta ~ N(0, Pi)``. For one observation ``o``
(its two pixel coordinates, or a segment's four end-point coordinates) with the rows ``delta_o`` and the block
``Pi_oo``::

    w_o = delta_o^T Pi_oo^+ delta_o

is the drop of ``chi^2`` when ``o`` is left out (given free coordinates): the multidimensional w-test of one
observation (Baarda, "A testing procedure for use in geodetic networks", 1968; Teunissen, "Testing theory", 2000).
Under the noise model ``w_o`` is chi-square with ``d_o = rank Pi_oo`` degrees of freedom (2 for a point in
``k >= 3`` views, generically), whatever the rest of the track does; ``chi^2 - w_o`` is the track's statistic
without ``o`` (``D - d_o`` degrees of freedom). A point in 2 views has ``D = 1`` and ``w_o = chi^2`` for both.

The track's test of one bad observation is ``max_o w_o`` against the Bonferroni bound: its p-value is at most
``min(1, n_o min_o p_o)`` over the ``n_o`` observations with ``d_o > 0`` (``p_o`` the p-value of ``w_o``), so the
false-alarm rate is at most the nominal one at every track length (measured on simulated tracks of 2 to 120 views
in ``tests/test_snooping.py``). The observation of largest ``w_o`` carries most of the
statistic; to first order the track's statistic without it is ``chi^2 - w_o`` (the check names its suspect by
refitting the track without each candidate: :func:`numeric.measured.observation_check.suspects`).

:func:`point_snooping` is the closed form for points (the notation of
:func:`numeric.measured.track_scores.rank_points`, ``O(k)`` per track); :func:`dense_snooping` the same from any
``f`` and ``J`` (``O(k^3)``; lines, and a cross-check).
"""
from __future__ import annotations

import numpy as np

from numeric.measured.track_scores import TrackViews, _point_system, linearised

RANK_TOL = 1e-6     # an eigenvalue of Pi_oo (in [0, 1]) below this is a direction the condition does not test


def _block_test(delta: np.ndarray, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``delta_o^T P^+ delta_o`` and ``rank P`` of symmetric positive semi-definite blocks ``P`` ``(..., d, d)``
    with eigenvalues in ``[0, 1]`` (``RANK_TOL`` decides the rank; ``2 x 2`` blocks in closed form,
    :func:`sym2_eig`)."""
    lam, Q = sym2_eig(P) if P.shape[-1] == 2 else np.linalg.eigh(P)
    keep = lam > RANK_TOL
    proj = np.einsum("...ij,...i->...j", Q, delta)
    w = np.sum(np.where(keep, proj ** 2 / np.where(keep, lam, 1.0), 0.0), axis=-1)
    return w, keep.sum(axis=-1)


def sym2_eig(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (ascending, ``(..., 2)``) and eigenvectors (columns, ``(..., 2, 2)``) of symmetric ``2 x 2``
    matrices ``[[a, b], [b, c]]`` in closed form: the rotation by ``theta = atan2(2b, a - c) / 2`` diagonalises
    them, ``lambda = (a + c) / 2 -+ hypot((a - c) / 2, b)``."""
    a, b, c = A[..., 0, 0], 0.5 * (A[..., 0, 1] + A[..., 1, 0]), A[..., 1, 1]
    th = 0.5 * np.arctan2(2 * b, a - c)
    co, si = np.cos(th), np.sin(th)
    m, h = 0.5 * (a + c), np.hypot(0.5 * (a - c), b)
    lam = np.stack([m - h, m + h], -1)
    Q = np.stack([np.stack([-si, co], -1), np.stack([co, si], -1)], -1)     # columns: small, large
    return lam, Q


POINT_PASSES = 2


def point_snooping(u: np.ndarray, V: TrackViews, passes: int = POINT_PASSES) -> tuple[np.ndarray, np.ndarray]:
    """``(w, d)``, each ``(N, k)``: the w-test statistic (px^2) and its degrees of freedom of every observation of
    point tracks ``u`` ``(N, k, 2)`` (module docstring), from the rank condition of ``M_p`` (:func:`point_tests`)."""
    w, d, _, _ = point_tests(u, V, passes)
    return w, d


def point_tests(u: np.ndarray, V: TrackViews, passes: int = POINT_PASSES, start: np.ndarray | None = None):
    """``(w, d, chi2, delta)``: the w-tests and their degrees of freedom ``(N, k)``, the track's statistic
    ``chi^2 = |delta|^2`` ``(N,)`` and the correction ``delta`` ``(N, k, 2)`` of the pixels onto the rank condition
    of ``M_p`` (px), linearised ``passes`` times.

    Pass 1 linearises at the data; each further pass at the data corrected by the previous one, evaluated at the
    data (``f = r + J (u - n)`` at the corrected pixels ``n``): the iterated Sampson correction (Kanatani,
    "Statistical optimization for geometric computation", 1996), whose fixed point is the maximum-likelihood
    correction, so ``|delta_o|`` is then the reprojection error of the triangulated point. ``passes = 1`` is the
    first-order statistic of :func:`numeric.measured.track_scores.rank_points`. ``start``: the pixels of the
    first linearisation (default the data; e.g. an earlier correction, which saves a pass).

    One pass, in the notation of :func:`numeric.measured.track_scores.rank_points` (``r = M v``,
    ``a = sigma_1 u_1``, ``C = diag(D^2) + G G^T``): ``W = C^-1 - C^-1 a a^T C^-1 / (a^T C^-1 a)``, ``y = W f``.
    View ``i >= 1`` enters only its own two rows, with the diagonal ``D_i``: ``delta_i = -D_i y_i`` and
    ``Pi_ii = diag(D_i) W_ii diag(D_i)``; the reference enters every row through ``G``: ``delta_0 = -G^T y``,
    ``Pi_00 = G^T W G``. Every block needs only ``C^-1``'s ``2 x 2`` diagonal blocks (Woodbury), so the cost is
    linear in ``k``."""
    cur = u if start is None else start
    for p in range(passes):
        w, d, chi2, delta = _point_pass(cur, None if p == 0 and start is None else u - cur, V)
        cur = u + delta
    return w, d, chi2, delta


def _point_pass(u: np.ndarray, offset, V: TrackViews):
    """One pass of :func:`point_tests` linearised at pixels ``u``, evaluated at ``u + offset``."""
    n, k = u.shape[:2]
    M, d_own, d_ref = _point_system(u, V)
    Mf = M.reshape(n, -1, 2)
    _, Wv = sym2_eig(np.swapaxes(Mf, 1, 2) @ Mf)
    v, vp = Wv[:, :, 0:1], Wv[:, :, 1:2]
    r, a = (Mf @ v)[..., 0], (Mf @ vp)[..., 0]
    D = (d_own.reshape(n, -1, 2) @ v)[..., 0]                            # (n, 2(k-1))
    G = np.einsum("nicbq,nb->nicq", d_ref, v[..., 0]).reshape(n, -1, 2)  # (n, 2(k-1), 2)
    if offset is not None:                                               # f = r + J offset
        r = r + D * offset[:, 1:].reshape(n, -1) + (G @ offset[:, 0, :, None])[..., 0]
    W0 = 1.0 / D ** 2
    WG = W0[..., None] * G
    S = np.eye(2) + np.swapaxes(G, 1, 2) @ WG
    Sinv = np.linalg.inv(S)

    def cinv(x):                                                         # C^-1 x, x (n, 2(k-1), c)
        return W0[..., None] * x - WG @ (Sinv @ (np.swapaxes(WG, 1, 2) @ x))
    Ca = cinv(a[..., None])[..., 0]
    aCa = np.einsum("np,np->n", a, Ca)
    y = cinv(r[..., None])[..., 0]
    y = y - Ca * (np.einsum("np,np->n", Ca, r) / aCa)[:, None]           # W f
    chi2 = np.einsum("np,np->n", r, y)
    # view i >= 1: W's 2 x 2 diagonal blocks
    WGi = WG.reshape(n, k - 1, 2, 2)
    Cii = W0.reshape(n, k - 1, 2)[..., :, None] * np.eye(2) - WGi @ Sinv[:, None] @ np.swapaxes(WGi, -1, -2)
    Cai = Ca.reshape(n, k - 1, 2)
    Wii = Cii - Cai[..., :, None] * Cai[..., None, :] / aCa[:, None, None, None]
    Di = D.reshape(n, k - 1, 2)
    P_own = Di[..., :, None] * Wii * Di[..., None, :]
    delta_own = -Di * y.reshape(n, k - 1, 2)
    # the reference: Pi_00 = G^T W G = B (I + B)^-1 - (G^T C^-1 a)(...)^T / (a^T C^-1 a), B = G^T diag(W0) G
    B = np.swapaxes(G, 1, 2) @ WG
    GCa = np.swapaxes(G, 1, 2) @ Ca[..., None]                           # (n, 2, 1)
    P_ref = B @ np.linalg.inv(np.eye(2) + B) - GCa @ np.swapaxes(GCa, 1, 2) / aCa[:, None, None]
    delta_ref = -(np.swapaxes(G, 1, 2) @ y[..., None])[..., 0]
    w_own, d_o = _block_test(delta_own, P_own)
    w_ref, d_r = _block_test(delta_ref, P_ref)
    return (np.concatenate([w_ref[:, None], w_own], 1), np.concatenate([d_r[:, None], d_o], 1), chi2,
            np.concatenate([delta_ref[:, None], delta_own], 1))


def dense_snooping(f: np.ndarray, J: np.ndarray, width: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(w, d, chi2)`` from the residual ``f`` ``(N, p)`` of a linearised condition and its Jacobian ``J``
    ``(N, p, width k)`` with respect to the ``k`` observations' ``width`` coordinates each (unit noise, observation
    ``o``'s coordinates the columns ``width o .. width o + width - 1``), ``W = (J J^T)^+``: ``w``, ``d`` ``(N, k)``
    and the whole ``chi^2 = f^T W f`` ``(N,)`` (module docstring)."""
    w, d, chi2, _ = _dense(f, J, width)
    return w, d, chi2


def _dense(f: np.ndarray, J: np.ndarray, width: int):
    """:func:`dense_snooping` with the correction ``delta`` ``(N, k, width)`` as a fourth result."""
    n, p, q = J.shape
    k = q // width
    Wm = np.linalg.pinv(J @ np.swapaxes(J, 1, 2), rcond=1e-12, hermitian=True)
    Wf = (Wm @ f[..., None])[..., 0]
    delta = -(np.swapaxes(J, 1, 2) @ Wf[..., None])[..., 0].reshape(n, k, width)
    Pi = np.swapaxes(J, 1, 2) @ Wm @ J
    blocks = np.stack([Pi[:, width * o:width * (o + 1), width * o:width * (o + 1)] for o in range(k)], 1)
    w, d = _block_test(delta, blocks)
    return w, d, np.einsum("np,np->n", f, Wf), delta


def line_tests(s: np.ndarray, V: TrackViews):
    """``(w, d, chi2, delta)`` of line tracks ``s`` ``(N, k, 4)`` (``k >= 3``) from the rank condition of ``M_l``
    (23), by :func:`dense_snooping` on its linearisation at reference 0 (each segment's four end-point coordinates
    one observation; generically ``d_o = 2``, the end points' distances to the line): the w-tests and degrees of
    freedom ``(N, k)``, the track's ``chi^2`` ``(N,)`` (``2k - 4`` degrees) and the correction ``delta`` of the end
    points ``(N, k, 4)`` (px)."""
    from numeric.measured.track_scores import _line_derivative, _line_system
    M, own, ref, kernel = _line_system(s, V)
    f, J = linearised(M, _line_derivative(own, ref), 1, kernel)
    return _dense(f, J, 4)


def line_snooping(s: np.ndarray, V: TrackViews) -> tuple[np.ndarray, np.ndarray]:
    """``(w, d)`` ``(N, k)`` of line tracks: :func:`line_tests`."""
    w, d, _, _ = line_tests(s, V)
    return w, d


def observation_tests(kind: str, meas: np.ndarray, V: TrackViews) -> tuple[np.ndarray, np.ndarray]:
    """:func:`point_snooping` or :func:`line_snooping`."""
    return (point_snooping if kind == "point" else line_snooping)(meas, V)


def bonferroni(logp: np.ndarray, d: np.ndarray, dof: int) -> np.ndarray:
    """``log`` of the track's p-value ``min(1, n_o min_o p_o)`` from the observations' ``log p_o`` ``(N, k)``, their
    degrees of freedom ``d`` and the track's ``dof``. Observations with ``d_o = 0`` test nothing and are not counted;
    where every block spans the whole residual (``d_o = dof``: a point in 2 views) all ``w_o`` are the one
    ``chi^2`` and ``n_o = 1``."""
    tested = d > 0
    n_o = np.where(np.all(~tested | (d == dof), axis=1), 1, tested.sum(axis=1))
    low = np.min(np.where(tested, logp, 0.0), axis=1)
    return np.minimum(0.0, low + np.log(np.maximum(n_o, 1)))
