"""Configurations of the ledger's counterexamples as scene files that ``mvrank check`` reads.

A check that finds a configuration refuting or refining a claim records it with :func:`check_scene`; ``mvrank
verify`` writes it as ``scenes/<claim>.json`` beside the ledger, and a test runs ``mvrank check`` on every one.
"""
from __future__ import annotations

import sympy as sp


def _q(v) -> list[str]:
    return [str(sp.nsimplify(e)) for e in v]


def check_scene(cams: dict, features: list[tuple[int, str, sp.Matrix]], comment: str, plane=None) -> dict:
    """The ``mvrank check`` document of exact cameras (views 2..m; view 1 is [I, 0]) and ``(view, kind, vector)``
    features, ``kind`` being ``point`` or ``line``."""
    cams_out = [{"R": [_q(r) for r in sp.eye(3).tolist()], "T": _q([0, 0, 0])}]
    for i in sorted(cams):
        cams_out.append({"R": [_q(cams[i].R.row(r)) for r in range(3)], "T": _q(cams[i].T)})
    doc = {"comment": comment, "cameras": cams_out,
           "features": [{"view": v, kind: _q(vec)} for v, kind, vec in features]}
    if plane is not None:
        doc["plane"] = _q(list(plane[0]) + [plane[1]])
    return doc
