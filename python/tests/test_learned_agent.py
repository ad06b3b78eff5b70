"""The exact check of what was learned: a plain-numpy tabular Q-learning agent trained
in ProductEnv on robot5 is evaluated by ``problem.evaluate(callable)`` and by
``kobuchi evaluate`` of the same policy written to a file (kobuchi policy JSON for the
agent with memory, CSV for a memoryless one)."""

import json

import numpy as np
import pytest

pytest.importorskip("gymnasium")
import kobuchi  # noqa: E402
import kobuchi.gym as kg  # noqa: E402
from conftest import MODELS, write_memoryless_csv  # noqa: E402
from test_reports import close, without_coverage  # noqa: E402

ROBOT5 = MODELS / "robot5.toml"


def q_learning(env, index, size, episodes=250, gamma=0.99, alpha=0.3, eps=0.2, seed=0):
    """ε-greedy tabular Q-learning over the enabled actions; ``index(obs, info)`` is
    the table row the agent uses (product state, or model state only)."""
    rng = np.random.default_rng(seed)
    n_a = env.action_space.n
    q = np.zeros((size, n_a))
    obs, info = env.reset(seed=seed)
    for _ in range(episodes):
        done = False
        while not done:
            row, mask = index(obs, info), info["action_mask"].astype(bool)
            if rng.random() < eps:
                a = int(rng.choice(np.flatnonzero(mask)))
            else:
                a = int(np.argmax(np.where(mask, q[row], -np.inf)))
            obs, r, te, tr, info = env.step(a)
            target = r if te else r + gamma * np.max(np.where(info["action_mask"].astype(bool), q[index(obs, info)], -np.inf))
            q[row, a] += alpha * (target - q[row, a])
            done = te or tr
        obs, info = env.reset()
    return q


def greedy(q, enabled):
    return np.argmax(np.where(enabled.astype(bool), q, -np.inf), axis=1)


def test_product_agent_equals_cli_on_its_policy_file(cli, tmp_path):
    p = kobuchi.Problem.load(ROBOT5, product="reachable")
    env = kg.ProductEnv(p, reward="paper", max_episode_steps=100)
    enabled = env.unwrapped.model["enabled"]
    q = q_learning(env, lambda obs, info: int(obs), p.num_states)
    act = greedy(q, enabled)
    asked = []

    def agent(ps, m, mem):
        asked.extend(ps.tolist())
        return act[ps]

    by_callable = p.evaluate(agent).to_dict()
    names = p.action_names()
    rules = []
    for s in sorted(asked):
        state, memory = p.state_memory(s)
        rules.append({"state": state, "memory": memory, "action": names[act[s]]})
    path = tmp_path / "agent.json"
    path.write_text(json.dumps({"format": "kobuchi-policy", "version": 1, "policy": rules}))
    want = cli("evaluate", ROBOT5, "--policy", path, "--format", "json")
    # The file defines exactly the states the callable was asked: one policy, one report.
    assert without_coverage(by_callable) == without_coverage(want)
    # Learning did something: the agent satisfies φ_B with positive probability.
    assert want["initial"]["sat_prob"] > 0.5


def test_memoryless_agent_equals_cli_on_its_csv(cli, tmp_path):
    p = kobuchi.Problem.load(ROBOT5, product="reachable")
    env = kg.ProductEnv(p, reward="safety", max_episode_steps=100)
    ms = np.asarray(p.check().model_state)
    q = q_learning(env, lambda obs, info: int(ms[int(obs)]), p.num_model_states, seed=1)
    act = np.argmax(q, axis=1)  # every action is enabled in every cell of robot5
    path = tmp_path / "agent.csv"
    write_memoryless_csv(path, p, act)
    want = cli("evaluate", ROBOT5, "--policy", path, "--format", "json")
    by_callable = p.evaluate(lambda ps, m, mem: act[m]).to_dict()
    # The CSV defines every product state, the callable the reachable ones: the
    # iteration counts in `precision` differ (see test_reports), nothing else.
    strip = lambda d: {k: v for k, v in without_coverage(d).items() if k != "precision"}
    assert close(strip(by_callable), strip(want))
    assert by_callable["initial"] == want["initial"]
