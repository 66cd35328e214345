"""Strict JSON: no ``NaN`` or ``Infinity`` anywhere the project writes JSON (``allow_nan=False``); a non-finite float,
e.g. the gap of a rank decision with ``sigma_{r+1} = 0``, is written as ``null``. Here, below ``claims/`` and
``mvrank/``, so that both write through one function."""
from __future__ import annotations

import json
import math


def finite(obj):
    """``obj`` with every non-finite float replaced by ``None`` (through dicts, lists and tuples)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite(v) for v in obj]
    return obj


def strict_json(obj, **kw) -> str:
    """``json.dumps`` with non-finite floats as ``null`` and ``allow_nan=False`` (so nothing else slips through).
    Most documents have none: they are written as they are, and only one that ``allow_nan=False`` refuses is copied
    through :func:`finite` (the same bytes either way; the copy cost 1 s of a 10^5-track check's output)."""
    try:
        return json.dumps(obj, allow_nan=False, **kw)
    except ValueError:
        return json.dumps(finite(obj), allow_nan=False, **kw)
