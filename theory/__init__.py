"""Exact mathematics of the multiple-view matrix (Ma, Huang, Vidal, Kosecka, Sastry, IJCV 2004).

Everything here is exact: sympy expressions, rationals, and polynomial domains.
Nothing in this package imports ``numeric``.
"""
