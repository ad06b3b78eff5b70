"""kobuchi from Python: load a model, check it exactly, and evaluate any policy.

The classes live in the native module ``kobuchi._native`` (Rust, PyO3); this package
re-exports them. ``kobuchi.gym`` (Gymnasium environments, imported on first use of
``ProductEnv``, ``ProductVectorEnv``, ``ShieldWrapper`` or ``SMDPDiscount``) needs
``gymnasium``. See docs/python.md in the repository for the API.
"""

from typing import Any

from ._native import (
    BatchSim,
    CheckResult,
    EvaluationResult,
    InputError,
    KobuchiError,
    Policy,
    Problem,
    Report,
    Shield,
    __version__,
)
from .runs import run

__all__ = [
    "BatchSim",
    "CheckResult",
    "EvaluationResult",
    "InputError",
    "KobuchiError",
    "Policy",
    "Problem",
    "ProductEnv",
    "ProductVectorEnv",
    "Report",
    "SMDPDiscount",
    "Shield",
    "ShieldWrapper",
    "__version__",
    "load",
    "run",
]

_GYM = ("ProductEnv", "ProductVectorEnv", "SMDPDiscount", "ShieldWrapper")


def load(path, **options):
    """``Problem.load(path, **options)``."""
    return Problem.load(path, **options)


def __getattr__(name: str) -> Any:
    # Gymnasium is imported only when an environment is asked for.
    if name in _GYM:
        from . import gym

        return getattr(gym, name)
    raise AttributeError(f"module 'kobuchi' has no attribute {name!r}")
