"""Shared test configuration.

* hypothesis profiles: ``dev`` (default, 25 examples) and ``ci`` (60 examples, derandomized so a CI run is
  reproducible); pick with ``HYPOTHESIS_PROFILE`` (``.ci/run`` sets ``ci``). Symbolic tests use ``deadline=None``.
* mpmath's working precision is reset around every test.
* ``--exhaustive`` runs the checks and tests marked ``exhaustive`` (skipped otherwise).
* the header reports sympy's ground types (``flint`` when python-flint is installed) and the seeds policy.
"""
import os

import mpmath
import pytest
from hypothesis import HealthCheck, settings

settings.register_profile("dev", max_examples=25, deadline=None)
settings.register_profile("ci", max_examples=60, deadline=None, derandomize=True, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "dev"))


def pytest_addoption(parser):
    parser.addoption("--exhaustive", action="store_true", default=False,
                     help="also run the exhaustive checks (marker 'exhaustive')")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--exhaustive"):
        return
    skip = pytest.mark.skip(reason="exhaustive: run with --exhaustive")
    for item in items:
        if "exhaustive" in item.keywords:
            item.add_marker(skip)


def pytest_report_header(config):
    from sympy.external.gmpy import GROUND_TYPES
    import sympy
    return [f"mvrank: sympy {sympy.__version__}, ground types {GROUND_TYPES}, mpmath {mpmath.__version__}; "
            f"hypothesis profile {settings._current_profile}; every random scene is built from a recorded integer seed"]


@pytest.fixture(autouse=True)
def reset_mpmath_precision():
    """mpmath keeps its precision in a global context: restore it after every test."""
    saved_prec = mpmath.mp.prec
    mpmath.mp.dps = 15
    yield
    mpmath.mp.prec = saved_prec
