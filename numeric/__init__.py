"""Numeric cross-checks: exact degenerate configurations, high-precision ranks (mpmath), and the user-facing check.

Builds on :mod:`theory`: matrices are always theory's, evaluated at numbers here.
"""
