"""Exact checks of the claims, registered into :mod:`theory.registry` on import."""
