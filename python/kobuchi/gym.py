"""Gymnasium environments over kobuchi's product SMDP × det(B,K).

``ProductEnv`` is one run of the product (the paper's learner works on exactly this
product), ``ProductVectorEnv`` steps N runs in one call of the Rust batched simulator
(``product::sim::BatchSim``), ``ShieldWrapper`` masks or replaces the actions a shield
forbids, and ``SMDPDiscount`` discounts by the sojourn time. Importing this module
registers ``kobuchi/Product-v0`` with Gymnasium. See docs/python.md, "Gymnasium".
"""

from __future__ import annotations

import os
from typing import Any, Callable, Optional, Union

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ._native import BatchSim, Problem, Shield

__all__ = [
    "ENV_ID",
    "ProductEnv",
    "ProductVectorEnv",
    "SMDPDiscount",
    "ShieldWrapper",
    "env_creator",
]

ENV_ID = "kobuchi/Product-v0"
REWARDS = ("paper", "safety")
OBSERVATIONS = ("index", "valuations", "one_hot")
SHIELDS = (None, "winning")

ProblemLike = Union[Problem, str, "os.PathLike[str]"]
RewardFn = Callable[[Any, Any, Any, Any], Any]


def _problem(problem: ProblemLike, load: Optional[dict[str, Any]]) -> Problem:
    if isinstance(problem, Problem):
        if load:
            raise ValueError("load options are for a problem given by its path")
        return problem
    if isinstance(problem, (str, os.PathLike)):
        return Problem.load(problem, **(load or {}))
    raise TypeError(f"problem: a kobuchi.Problem or a model path, not {type(problem).__name__}")


class _Tables:
    """What both environments read per product state: the exact model as arrays, the
    masks, the observation tables (one computation, in Rust, per problem)."""

    def __init__(
        self,
        problem: Problem,
        reward: Union[str, RewardFn],
        obs: str,
        shield: Optional[str],
        shield_threshold: Optional[float],
        r_n: float,
    ) -> None:
        if not callable(reward) and reward not in REWARDS:
            raise ValueError(f"reward={reward!r}: expected 'paper', 'safety' or a callable")
        if obs not in OBSERVATIONS:
            raise ValueError(f"obs={obs!r}: expected one of {', '.join(OBSERVATIONS)}")
        if shield not in SHIELDS:
            raise ValueError(f"shield={shield!r}: expected None or 'winning'")
        if shield_threshold is not None and shield is None:
            raise ValueError("shield_threshold needs shield='winning'")
        if not r_n < 0:
            raise ValueError(f"r_n={r_n}: the paper's r_n is negative")
        self.problem = problem
        self.reward, self.obs, self.r_n = reward, obs, float(r_n)
        c = problem.check()
        t = problem._env_tables()
        self.check = c
        self.n = problem.num_states
        self.num_actions = problem.num_actions
        self.initial = problem.initial
        self.rejecting = np.asarray(c.rejecting)
        self.winning = np.asarray(c.winning)
        self.model_state = np.asarray(c.model_state, dtype=np.int64)
        self.memory = np.asarray(c.memory, dtype=np.int64)
        self.enabled = t["enabled"]
        self.shield: Optional[Shield] = None
        if shield == "winning":
            self.shield = problem.shield(shield_threshold)
            self.mask = self.shield.mask(fallback=True)
        else:
            self.mask = self.enabled
        self.variables: list[str] = t["variables"]
        self.valuations: np.ndarray = t["valuations"]
        self.counters: list[Optional[dict[str, int]]] = t["counters"]
        self.succ_dwell_mean: np.ndarray = t["succ_dwell_mean"]
        self.state_names = problem.state_names()
        self.memory_names = problem.memory_names()
        self.ns = problem.num_model_states
        self.nq = problem.num_memory_states
        if obs == "index":
            self.space: spaces.Space[Any] = spaces.Discrete(self.n)
        elif obs == "valuations":
            v = self.valuations
            self.space = spaces.Box(v.min(axis=0), v.max(axis=0), shape=(v.shape[1],), dtype=np.int64)
        else:
            self.space = spaces.Box(0.0, 1.0, shape=(self.ns + self.nq,), dtype=np.float32)

    def observe(self, s: int) -> Any:
        """The observation of product state ``s``: the one row of ``observe_batch``."""
        return self.observe_batch(np.array([s], dtype=np.int64))[0]

    def observe_batch(self, s: np.ndarray) -> np.ndarray:
        """The observations of the product states ``s``, one row each."""
        if self.obs == "index":
            return s.astype(np.int64)
        if self.obs == "valuations":
            return self.valuations[s]
        o = np.zeros((len(s), self.ns + self.nq), dtype=np.float32)
        rows = np.arange(len(s))
        o[rows, self.model_state[s]] = 1.0
        o[rows, self.ns + self.memory[s]] = 1.0
        return o

    def rewards(self, s: Any, a: Any, s2: Any, tau: Any, terminated: Any) -> Any:
        """The reward of the step s -a-> s2 with sojourn tau (scalars or arrays)."""
        if callable(self.reward):
            return self.reward(s, a, s2, tau)
        value = self.r_n if self.reward == "paper" else -1.0
        return np.where(terminated, value, 0.0) if isinstance(terminated, np.ndarray) else (value if terminated else 0.0)

    def info(self, s: int, tau: float) -> dict[str, Any]:
        q = int(self.memory[s])
        ms = int(self.model_state[s])
        return {
            "action_mask": self.mask[s].copy(),
            "product_state": int(s),
            "state": self.state_names[ms],
            "variables": {v: int(x) for v, x in zip(self.variables[:-1], self.valuations[s][:-1])},
            "memory": self.memory_names[q],
            "memory_index": q,
            "counters": dict(self.counters[q] or {}),
            "in_w": bool(self.winning[s]),
            "dwell_time": float(tau),
        }

    def transitions(self) -> dict[int, dict[int, list[tuple[float, int, float, bool]]]]:
        """toy_text's ``P``: P[s][a] = [(probability, next state, reward, terminated)],
        the reward of a callable taken at the mean sojourn."""
        c = self.check
        cs, ca, ss = c.choice_start, c.choice_action, c.succ_start
        st, sp = c.succ_target, c.succ_prob
        P: dict[int, dict[int, list[tuple[float, int, float, bool]]]] = {}
        for s in range(self.n):
            row: dict[int, list[tuple[float, int, float, bool]]] = {}
            for ch in range(cs[s], cs[s + 1]):
                a = int(ca[ch])
                out = []
                for e in range(ss[ch], ss[ch + 1]):
                    t = int(st[e])
                    term = bool(self.rejecting[t])
                    r = float(self.rewards(s, a, t, float(self.succ_dwell_mean[e]), term))
                    out.append((float(sp[e]), t, r, term))
                row[a] = out
            P[s] = row
        return P

    def arrays(self) -> dict[str, np.ndarray]:
        """The exact product as CSR arrays (``model``)."""
        c = self.check
        return {
            "choice_start": np.asarray(c.choice_start),
            "choice_action": np.asarray(c.choice_action),
            "succ_start": np.asarray(c.succ_start),
            "succ_target": np.asarray(c.succ_target),
            "succ_prob": np.asarray(c.succ_prob),
            "succ_dwell_mean": self.succ_dwell_mean,
            "rejecting": self.rejecting,
            "winning": self.winning,
            "action_mask": self.mask,
            "enabled": self.enabled,
        }


def _arguments(local: dict[str, Any]) -> dict[str, Any]:
    """An environment's constructor arguments (what it pickles by)."""
    return {k: v for k, v in local.items() if k not in ("self", "__class__")}


def _setup(args: dict[str, Any]) -> tuple[Problem, _Tables]:
    """The problem and tables of an environment's options (checked)."""
    steps = args["max_episode_steps"]
    if steps is not None and steps < 1:
        raise ValueError("max_episode_steps must be at least 1")
    problem = _problem(args["problem"], args["load"])
    t = _Tables(problem, args["reward"], args["obs"], args["shield"], args["shield_threshold"], args["r_n"])
    return problem, t


def _seed_from(rng: np.random.Generator) -> int:
    return int(rng.integers(0, 2**63 - 1))


class ProductEnv(gym.Env[Any, np.int64]):
    """One run of the product SMDP × det(B,K) as a Gymnasium environment.

    ``reward``: ``"paper"`` (the paper's R: entering Acc⊗ ends the episode with r_n, the
    value R + Γ·V of its absorbing sink; 0 otherwise), ``"safety"`` (-1 on entering
    Acc⊗, 0 otherwise) or a callable ``f(state, action, next_state, dwell)``.
    ``obs``: ``"index"`` (the product state), ``"valuations"`` (the model variables and
    ``q``), ``"one_hot"`` (model state ⊕ memory). ``shield="winning"``: the mask is
    A_φ on W (enabled actions elsewhere). ``terminated`` on entering Acc⊗,
    ``truncated`` after ``max_episode_steps``.
    """

    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(
        self,
        problem: ProblemLike,
        reward: Union[str, RewardFn] = "paper",
        obs: str = "index",
        shield: Optional[str] = None,
        max_episode_steps: Optional[int] = None,
        *,
        shield_threshold: Optional[float] = None,
        r_n: float = -1.0,
        load: Optional[dict[str, Any]] = None,
        render_mode: Optional[str] = None,
    ) -> None:
        self._args = _arguments(locals())
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r}: expected None or 'ansi'")
        self.problem, self._t = _setup(self._args)
        self.observation_space = self._t.space
        self.action_space = spaces.Discrete(self._t.num_actions)
        self.max_episode_steps = max_episode_steps
        self.render_mode = render_mode
        self._sim = BatchSim(self.problem, 1, 0)
        self._sim_seeded = False
        self._state = self._t.initial
        self._P: Optional[dict[int, dict[int, list[tuple[float, int, float, bool]]]]] = None

    def __reduce__(self) -> tuple[Any, ...]:
        # A fresh environment with the same options (unseeded), as gym.make would build.
        return (_rebuild, (type(self), self._args))

    @property
    def P(self) -> dict[int, dict[int, list[tuple[float, int, float, bool]]]]:
        """The exact model as toy_text's ``P`` (built on first use)."""
        if self._P is None:
            self._P = self._t.transitions()
        return self._P

    @property
    def model(self) -> dict[str, np.ndarray]:
        """The exact product as CSR arrays (see docs/python.md)."""
        return self._t.arrays()

    @property
    def state(self) -> int:
        """The current product state."""
        return self._state

    def action_masks(self) -> np.ndarray:
        """The int8 action mask of the current state (sb3-contrib's ``MaskablePPO``)."""
        return self._t.mask[self._state].copy()

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[dict[str, Any]] = None
    ) -> tuple[Any, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None or not self._sim_seeded:
            self._sim.seed(_seed_from(self.np_random))
            self._sim_seeded = True
        self._sim.reset()
        self._state = self._t.initial
        return self._t.observe(self._state), self._t.info(self._state, 0.0)

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        a = int(action)
        if not 0 <= a < self._t.num_actions:
            raise ValueError(f"action {action!r} is outside Discrete({self._t.num_actions})")
        s = self._state
        s2, tau, terminated, truncated = self._sim.step_one(a, self.max_episode_steps)
        self._state = s2
        reward = float(self._t.rewards(s, a, s2, tau, terminated))
        return self._t.observe(s2), reward, terminated, truncated, self._t.info(s2, tau)

    def render(self) -> Optional[str]:
        if self.render_mode != "ansi":
            return None
        i = self._t.info(self._state, 0.0)
        return f"{i['state']} memory {i['memory']} (product state {i['product_state']}{', in W' if i['in_w'] else ''})\n"


def _rebuild(cls: type, args: dict[str, Any]) -> Any:
    return cls(**args)


class ProductVectorEnv(VectorEnv[Any, np.ndarray, np.ndarray]):
    """``num_envs`` runs of the product stepped in one call of the Rust batched
    simulator (environment i draws from stream i of the seed). Next-step autoreset:
    the step after an episode ends resets that environment (reward 0, its action
    ignored). The options are ``ProductEnv``'s; a callable reward is called once per
    step with arrays."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        problem: ProblemLike,
        num_envs: int = 1,
        reward: Union[str, RewardFn] = "paper",
        obs: str = "index",
        shield: Optional[str] = None,
        max_episode_steps: Optional[int] = None,
        *,
        shield_threshold: Optional[float] = None,
        r_n: float = -1.0,
        load: Optional[dict[str, Any]] = None,
    ) -> None:
        self._args = _arguments(locals())
        if num_envs < 1:
            raise ValueError("num_envs must be at least 1")
        self.problem, self._t = _setup(self._args)
        self.num_envs = int(num_envs)
        self._sim = BatchSim(self.problem, self.num_envs, 0)
        self._sim_seeded = False
        self.max_episode_steps = max_episode_steps
        self.single_observation_space = self._t.space
        self.single_action_space = spaces.Discrete(self._t.num_actions)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._states = np.full(self.num_envs, self._t.initial, dtype=np.int64)
        self._all = np.ones(self.num_envs, dtype=bool)

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild, (type(self), self._args))

    @property
    def model(self) -> dict[str, np.ndarray]:
        """The exact product as CSR arrays (see docs/python.md)."""
        return self._t.arrays()

    def action_masks(self) -> np.ndarray:
        """int8 (num_envs × actions): the mask of every environment's state."""
        return self._t.mask[self._states]

    def _info(self, s: np.ndarray, tau: np.ndarray) -> dict[str, Any]:
        info: dict[str, Any] = {
            "action_mask": self._t.mask[s],
            "product_state": s,
            "memory_index": self._t.memory[s],
            "in_w": self._t.winning[s],
            "dwell_time": tau,
        }
        for k in list(info):
            info["_" + k] = self._all
        return info

    def reset(
        self,
        *,
        seed: Optional[Union[int, list[Optional[int]]]] = None,
        options: Optional[dict[str, Any]] = None,
    ) -> tuple[np.ndarray, dict[str, Any]]:
        if isinstance(seed, (list, tuple)):
            if len(seed) != self.num_envs:
                raise ValueError(f"seed: expected {self.num_envs} seeds, got {len(seed)}")
            super().reset(seed=None)
            if not self._sim_seeded:
                self._sim.seed(_seed_from(self.np_random))
            for i, s in enumerate(seed):
                if s is not None:
                    self._sim.seed_env(i, int(s))
        else:
            super().reset(seed=seed)
            if seed is not None:
                self._sim.seed(int(seed))
            elif not self._sim_seeded:
                self._sim.seed(_seed_from(self.np_random))
        self._sim_seeded = True
        self._sim.reset()
        self._states = np.full(self.num_envs, self._t.initial, dtype=np.int64)
        tau = np.zeros(self.num_envs)
        return self._t.observe_batch(self._states), self._info(self._states, tau)

    def step(
        self, actions: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        a = np.ascontiguousarray(actions, dtype=np.int64).reshape(self.num_envs)
        s = self._states
        s2, tau, terminated, truncated, was_reset = self._sim.step(a, self.max_episode_steps, True)
        rewards = np.asarray(self._t.rewards(s, a, s2, tau, terminated), dtype=np.float64)
        if was_reset.any():
            rewards = np.where(was_reset, 0.0, rewards)
        self._states = s2
        return self._t.observe_batch(s2), rewards, terminated, truncated, self._info(s2, tau)


class ShieldWrapper(gym.Wrapper[Any, Any, Any, Any]):
    """Shields a ``ProductEnv``: ``mode="mask"`` (pre-shielding) shows the shield's
    mask in ``info["action_mask"]`` and ``action_masks()``; ``mode="replace"``
    (post-shielding) leaves the agent's view alone. In both modes an action the shield
    forbids is replaced by the allowed action of highest value Q(s, a) (lowest index on
    ties) and ``info`` reports ``shield_interference``, ``original_action`` and
    ``shielded_action``. ``threshold`` as ``problem.shield(threshold)``; states without
    allowed actions (outside W) let every enabled action pass."""

    def __init__(
        self, env: gym.Env[Any, Any], mode: str = "mask", threshold: Optional[float] = None
    ) -> None:
        super().__init__(env)
        if mode not in ("mask", "replace"):
            raise ValueError(f"mode={mode!r}: expected 'mask' or 'replace'")
        base = env.unwrapped
        if not isinstance(base, ProductEnv):
            raise TypeError("ShieldWrapper wraps a kobuchi ProductEnv")
        self.mode = mode
        self._base = base
        self.shield = base.problem.shield(threshold)
        self._mask = self.shield.mask(fallback=True)
        value = np.where(self._mask == 1, np.nan_to_num(self.shield.value, nan=-1.0), -np.inf)
        self._best = np.argmax(value, axis=1)

    def action_masks(self) -> np.ndarray:
        s = self._base.state
        return self._mask[s].copy() if self.mode == "mask" else self._base.action_masks()

    def _show(self, info: dict[str, Any]) -> dict[str, Any]:
        if self.mode == "mask":
            info["action_mask"] = self._mask[info["product_state"]].copy()
        return info

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        return obs, self._show(info)

    def step(self, action: Any) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        s = self._base.state
        a = int(action)
        allowed = 0 <= a < self._mask.shape[1] and self._mask[s, a] == 1
        b = a if allowed else int(self._best[s])
        obs, reward, terminated, truncated, info = self.env.step(b)
        info = self._show(info)
        info["shield_interference"] = not allowed
        info["original_action"] = a
        info["shielded_action"] = b
        return obs, reward, terminated, truncated, info


class SMDPDiscount(gym.Wrapper[Any, Any, Any, Any]):
    """Discounting by sojourn time: ``info["discount"] = gamma ** dwell_time`` (the
    factor of an SMDP Bellman backup), ``info["elapsed_time"]`` the time since reset,
    and with ``scale_reward`` the reward of a step taken at time t becomes
    ``gamma ** t * reward``, so that the undiscounted return is the SMDP-discounted
    one."""

    def __init__(self, env: gym.Env[Any, Any], gamma: float, scale_reward: bool = True) -> None:
        super().__init__(env)
        if not 0.0 < gamma <= 1.0:
            raise ValueError(f"gamma={gamma}: expected 0 < gamma <= 1")
        self.gamma = float(gamma)
        self.scale_reward = scale_reward
        self._time = 0.0

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._time = 0.0
        info["discount"] = 1.0
        info["elapsed_time"] = 0.0
        return obs, info

    def step(self, action: Any) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        tau = float(info["dwell_time"])
        if self.scale_reward:
            reward = float(self.gamma**self._time * reward)
        self._time += tau
        info["discount"] = self.gamma**tau
        info["elapsed_time"] = self._time
        return obs, reward, terminated, truncated, info


def env_creator(env_config: dict[str, Any]) -> ProductEnv:
    """A ``ProductEnv`` from one config dict (Ray: ``register_env("kobuchi", env_creator)``)."""
    return ProductEnv(**env_config)


if ENV_ID not in gym.registry:
    gym.register(
        id=ENV_ID,
        entry_point="kobuchi.gym:ProductEnv",
        vector_entry_point="kobuchi.gym:ProductVectorEnv",
    )
