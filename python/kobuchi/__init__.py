"""kobuchi from Python: load a model, check it exactly, and evaluate any policy.

The classes live in the native module ``kobuchi._native`` (Rust, PyO3); this package
re-exports them. See docs/python.md in the repository for the API.
"""

from ._native import (
    CheckResult,
    EvaluationResult,
    InputError,
    KobuchiError,
    Policy,
    Problem,
    Report,
    __version__,
)

__all__ = [
    "CheckResult",
    "EvaluationResult",
    "InputError",
    "KobuchiError",
    "Policy",
    "Problem",
    "Report",
    "__version__",
    "load",
]


def load(path, **options):
    """``Problem.load(path, **options)``."""
    return Problem.load(path, **options)
