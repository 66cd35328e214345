"""The cyclic garbage collector paused while many small acyclic containers are built.

A track check builds a dictionary per track with lists per observation (about 10^6 containers at 10^5 tracks);
none refers back to another, so reference counting frees every one of them, and the collector's passes over the
growing set of live containers are pure cost. :func:`paused` switches it off for a block and restores the state
it found.

>>> import gc
>>> with paused():
...     gc.isenabled()
False
>>> gc.isenabled()
True
"""
from __future__ import annotations

import contextlib
import gc


@contextlib.contextmanager
def paused():
    """Disable the cyclic collector inside the block; re-enable it on leaving if it was enabled."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()
