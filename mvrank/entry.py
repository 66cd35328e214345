"""The console script ``mvrank``: Ctrl-C is one line and exit status 130 at any instant.

This module imports nothing heavy, so the handler is in place before numpy, sympy and the project's packages load
(:mod:`mvrank.cli` is imported inside the guarded block). The first SIGINT ends the run from the handler itself:
it ignores further SIGINTs, writes ``mvrank: interrupted``, terminates the worker processes the run started, removes
the temporary files and directories still staged (:mod:`numeric.base.staging`) and leaves by ``os._exit(130)``.

It does not raise ``KeyboardInterrupt`` and trust it to reach the top: an interrupt that lands while a C extension
initialises is turned by the import machinery into another error (``ImportError: initialization failed``), which a
library's ``except ImportError`` fallback may even swallow (measured: during ``import scipy.optimize``, 6 of 240
timed interrupts were lost, and one such error reached the top with its traceback in the interrupt test). Output
files are renamed into place with SIGINT held back (:func:`mvrank.output.write_atomically`), so a run leaves its old
files or its new ones, never a mixture.
"""
from __future__ import annotations

import os
import signal
import sys

INTERRUPTED = 130


def _on_sigint(signum, frame):
    signal.signal(signal.SIGINT, signal.SIG_IGN)      # one Ctrl-C is enough; a second must not interrupt clean-up
    _leave(reported=False)


def _leave(reported: bool) -> None:
    """The end of an interrupted run: one line, no worker left, no staged file left, status 130, nothing else."""
    if not reported:       # stdout's buffer is dropped: the half of a document is no output (and a full pipe
        os.write(2, b"mvrank: interrupted\n")        # would block a flush)
    _stop_children()
    staging = sys.modules.get("numeric.base.staging")
    if staging is not None:
        staging.remove_all()
    os._exit(INTERRUPTED)


def _stop_children() -> None:
    mp = sys.modules.get("multiprocessing")
    if mp is None:
        return
    for child in mp.active_children():
        child.terminate()


def entry() -> None:
    """Run ``mvrank`` with ``sys.argv``; exit with its status (130 after Ctrl-C)."""
    signal.signal(signal.SIGINT, _on_sigint)
    try:
        from .cli import main
        code = main()
    except KeyboardInterrupt:          # a SIGINT the handler did not see (sent before it was installed, say)
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        _leave(reported=False)
    if code == INTERRUPTED:            # main caught a KeyboardInterrupt raised by other code and said so
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        _leave(reported=True)
    sys.stdout.flush()
    # the run is over: a SIGINT now must not end it with the default action, which Python restores for a Python
    # handler during finalisation (the process would die of the signal after a complete run); ignored, it is not
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    sys.exit(code)
