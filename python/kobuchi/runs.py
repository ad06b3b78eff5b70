"""Many runs: one learning-and-validation run as a pure function of a config dict
(``kobuchi.run``), for Ray, multiprocessing or a batch scheduler. See docs/python.md,
"Many runs"."""

from __future__ import annotations

import json
import os
from typing import Any, Union

from ._native import Problem

__all__ = ["LOAD_KEYS", "RUN_KEYS", "run"]

#: Keys of a config passed to ``Problem.load``.
LOAD_KEYS = (
    "spec",
    "k",
    "initial",
    "automaton",
    "constants",
    "dwell_reward",
    "dwell_dist",
    "input_format",
    "product",
)
#: Keys of a config that choose the run.
RUN_KEYS = ("learner", "seed", "run", "episodes", "bound")

_problems: dict[str, Problem] = {}


def _problem(config: dict[str, Any]) -> Problem:
    model: Union[Problem, str, os.PathLike[str], None] = config.get("model")
    load = {k: config[k] for k in LOAD_KEYS if k in config}
    if isinstance(model, Problem):
        if load:
            raise ValueError(f"run: {', '.join(load)} are load options; the model is already a Problem")
        return model
    if not isinstance(model, (str, os.PathLike)):
        raise ValueError("run: config['model'] must be a model path or a kobuchi.Problem")
    # Loading is deterministic: a cache changes nothing but the time.
    key = json.dumps([os.fspath(model), sorted(load.items())], default=str)
    if key not in _problems:
        _problems[key] = Problem.load(model, **load)
    return _problems[key]


def run(config: dict[str, Any]) -> dict[str, Any]:
    """Run ``config["run"]`` (default 0) of a validation with ``config["seed"]``
    (default 0) — the seeds ``kobuchi validate --seed`` derives for that run — on
    ``config["model"]`` (a path, with ``Problem.load``'s keywords as keys, or a
    ``Problem``), with ``learner``, ``episodes`` and ``bound``; returns the run's figures (the
    record of a ``validate --shard`` part file) with the config's choices beside them.
    A pure function of ``config``."""
    unknown = sorted(set(config) - set(LOAD_KEYS) - set(RUN_KEYS) - {"model"})
    if unknown:
        raise ValueError(
            f"run: unknown config keys {unknown}; expected model, {', '.join(LOAD_KEYS + RUN_KEYS)}"
        )
    problem = _problem(config)
    seed = int(config.get("seed", 0))
    index = int(config.get("run", 0))
    learner = str(config.get("learner", "shared"))
    episodes = config.get("episodes")
    bound = str(config.get("bound", "union"))
    record = json.loads(
        problem._run(
            seed=seed,
            run=index,
            learner=learner,
            episodes=None if episodes is None else int(episodes),
            bound=bound,
        )
    )
    return {
        "model": problem.model,
        "formula": problem.formula,
        "k": problem.k,
        "product": problem.product,
        "learner": learner,
        "bound": bound,
        "seed": seed,
        "run": record["run"],
        "metrics": record["metrics"],
    }
