"""Checks whose evidence is a symbolic identity: the proof steps of Lemmas 1-4 and the kernels (11), (13)."""
from __future__ import annotations

from .. import claims  # noqa: F401  (registers the claims)
from .. import proofs
from ..registry import Evidence, check, verdict_of

VIEWS = (2, 3, 4, 5)


def _steps_evidence(func, views=VIEWS, method="") -> Evidence:
    results = {m: func(m) for m in views}
    failed = {m: [k for k, ok in r.items() if not ok] for m, r in results.items()}
    failed = {m: f for m, f in failed.items() if f}
    numbers = {"views": list(views), "steps": sorted(next(iter(results.values()))), "failed": failed}
    return Evidence(verdict_of(not failed), method or f"sympy identities ({func.__name__})",
                    "QQ(all symbols)", numbers)


@check("C01", "kernel-identity")
def c01_kernel():
    return _steps_evidence(proofs.np_kernel, method="N_p u expanded to 0 with symbolic R_i, T_i, X, lambda_i")


@check("C02", "kernel-identity")
def c02_kernel():
    return _steps_evidence(proofs.nl_kernel, method="N_l X_o and N_l v expanded to 0 with symbolic R_i, T_i, X_o, v")


@check("C03", "proof-steps")
def c03_steps():
    return _steps_evidence(proofs.lemma1_steps, views=(2, 3, 4))


@check("C11", "proof-steps")
def c11_steps():
    return _steps_evidence(proofs.lemma2_steps)


@check("C17", "proof-steps")
def c17_steps():
    return _steps_evidence(proofs.lemma3_steps, views=(2, 3, 4))


@check("C20", "proof-steps")
def c20_steps():
    return _steps_evidence(proofs.lemma4_steps, views=(2, 3, 4))
