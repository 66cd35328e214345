"""The ``mvrank`` console command (see ``mvrank --help``), and :func:`check`, the check of a COLMAP model in memory or
of a dataset folder from Python."""


def check(source, test: str = "observation", false_alarm: float = 0.01, sigma_px: float | None = None,
          noise_from: dict | None = None, noise: str = "uniform"):
    """Check every track of ``source`` (a ``pycolmap.Reconstruction``, a dataset folder or a Dataset) against the
    rank conditions; returns a typed, frozen result with ``to_json()``
    (:func:`numeric.measured.check_result.check`, whose module docstring has an example)."""
    from numeric.measured.check_result import check as _check
    return _check(source, test, false_alarm, sigma_px, noise_from, noise)
