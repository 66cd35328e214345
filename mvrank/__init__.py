"""The ``mvrank`` console command (see ``mvrank --help``), and ``mvrank.check``, the check of a COLMAP model in
memory or of a dataset folder from Python: :func:`numeric.measured.check_result.check` itself, imported on first
use so that the command's start-up does not load it."""


def __getattr__(name: str):
    if name == "check":
        from numeric.measured.check_result import check
        return check
    raise AttributeError(f"module 'mvrank' has no attribute {name!r}")
