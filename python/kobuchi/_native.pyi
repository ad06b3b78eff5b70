"""Type stubs of kobuchi's native module."""

import os
from typing import Any, Callable, Literal, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

class KobuchiError(RuntimeError): ...

class InputError(ValueError):
    file: Optional[str]
    line: Optional[int]
    column: Optional[int]
    message: str

PolicyLike = Union[
    "Policy",
    npt.ArrayLike,
    Mapping[Any, Union[str, Mapping[str, float]]],
    str,
    os.PathLike,
    Callable[[np.ndarray, np.ndarray, np.ndarray], npt.ArrayLike],
]

class Problem:
    @staticmethod
    def load(
        path: Union[str, os.PathLike],
        *,
        spec: Optional[str] = None,
        k: Optional[int] = None,
        initial: Optional[str] = None,
        automaton: Optional[Union[str, os.PathLike]] = None,
        phi_automaton: Optional[Union[str, os.PathLike]] = None,
        constants: Optional[Union[str, Mapping[str, Any]]] = None,
        dwell_reward: Optional[str] = None,
        dwell_dist: str = "deterministic",
        input_format: Optional[str] = None,
        product: str = "full",
    ) -> "Problem": ...
    @property
    def source(self) -> str: ...
    @property
    def model(self) -> str: ...
    @property
    def formula(self) -> Optional[str]: ...
    @property
    def k(self) -> int: ...
    @property
    def product(self) -> str: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def num_model_states(self) -> int: ...
    @property
    def num_actions(self) -> int: ...
    @property
    def num_memory_states(self) -> int: ...
    @property
    def num_states(self) -> int: ...
    @property
    def initial(self) -> int: ...
    @property
    def initial_states(self) -> list[int]: ...
    def state_names(self) -> list[str]: ...
    def memory_names(self) -> list[str]: ...
    def action_names(self) -> list[str]: ...
    def labels(self) -> list[list[str]]: ...
    def product_state(self, state: Union[str, int], memory: Union[str, int]) -> Optional[int]: ...
    def state_memory(self, index: int) -> Tuple[str, str]: ...
    def check(self) -> "CheckResult": ...
    def evaluate(
        self,
        policy: PolicyLike,
        *,
        undefined: str = "error",
        top: int = 10,
        policy_format: Optional[str] = None,
        states: bool = True,
    ) -> "EvaluationResult": ...
    def learn(
        self,
        *,
        seed: int = 0,
        learner: str = "shared",
        episodes: Optional[int] = None,
        confidence: Optional[float] = None,
        pmin: Optional[float] = None,
        epsilon: Optional[float] = None,
        bound: Literal["union", "mixture"] = "union",
    ) -> "Report": ...
    def shield(self, threshold: Optional[float] = None) -> "Shield": ...
    def _env_tables(self) -> dict[str, Any]: ...
    def _run(
        self,
        *,
        seed: int = 0,
        run: int = 0,
        learner: str = "shared",
        episodes: Optional[int] = None,
        bound: Literal["union", "mixture"] = "union",
    ) -> str: ...
    def validate(
        self,
        *,
        runs: int = 10,
        seed: int = 0,
        learner: str = "shared",
        episodes: Optional[int] = None,
        confidence: Optional[float] = None,
        pmin: Optional[float] = None,
        epsilon: Optional[float] = None,
        bound: Literal["union", "mixture"] = "union",
    ) -> "Report": ...

class CheckResult:
    winning: np.ndarray
    winning_pairs: np.ndarray
    rejecting: np.ndarray
    p_max: np.ndarray
    p_max_lower: np.ndarray
    p_max_upper: np.ndarray
    risk: np.ndarray
    policy: np.ndarray
    optimal_policy: "Policy"
    model_state: np.ndarray
    memory: np.ndarray
    choice_start: np.ndarray
    choice_action: np.ndarray
    succ_start: np.ndarray
    succ_target: np.ndarray
    succ_prob: np.ndarray
    initial: int
    initial_states: list[int]
    num_states: int
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...
    def policy_json(self) -> str: ...
    def __getattr__(self, name: str) -> Any: ...

class Policy:
    num_states: int
    defined: int
    def to_array(self) -> np.ndarray: ...
    def to_matrix(self) -> np.ndarray: ...

class EvaluationResult:
    policy: Policy
    sat: np.ndarray
    sat_lower: np.ndarray
    sat_upper: np.ndarray
    risk: np.ndarray
    visits: np.ndarray
    loss: np.ndarray
    stays_in_w: np.ndarray
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...
    def export_chain(self, path: Union[str, os.PathLike], format: str = "drn") -> None: ...
    def __getattr__(self, name: str) -> Any: ...

class Report:
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...
    def __getattr__(self, name: str) -> Any: ...

class Shield:
    threshold: Optional[float]
    value: np.ndarray
    def mask(self, fallback: bool = False) -> np.ndarray: ...
    def allowed(self, index: int) -> list[int]: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...

class BatchSim:
    num_envs: int
    steps: int
    def __init__(self, problem: Problem, num_envs: int, seed: int) -> None: ...
    def seed(self, seed: int) -> None: ...
    def seed_env(self, i: int, seed: int) -> None: ...
    def reset(self) -> None: ...
    def reset_env(self, i: int) -> None: ...
    def states(self) -> np.ndarray: ...
    def step_one(self, action: int, max_steps: Optional[int] = None) -> Tuple[int, float, bool, bool]: ...
    def step(
        self, actions: np.ndarray, max_steps: Optional[int] = None, autoreset: bool = True
    ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]: ...
