"""The bindings' reports equal the CLI's JSON (the same library and serialiser)."""

import numpy as np
import pytest

import kobuchi
from conftest import REPO, ROVER, ROVER_ARGS, ROVER_OPTS, TOML_MODELS, write_memoryless_csv

MODEL_IDS = [m.name for m in TOML_MODELS]


@pytest.mark.parametrize("model", TOML_MODELS, ids=MODEL_IDS)
def test_check_equals_cli(cli, model):
    p = kobuchi.Problem.load(model)
    assert p.check().to_dict() == cli("check", model, "--format", "json")


def test_check_rover_equals_cli(cli):
    p = kobuchi.Problem.load(ROVER, **ROVER_OPTS)
    assert p.check().to_dict() == cli("check", ROVER, *ROVER_ARGS, "--format", "json")


@pytest.mark.parametrize("model", TOML_MODELS, ids=MODEL_IDS)
def test_evaluate_optimal_policy_file_equals_cli(cli, model, tmp_path):
    pol = tmp_path / "p.json"
    out = cli("check", model, "--save-policy", pol, "-o", tmp_path / "c.json", parse=False)
    assert out.returncode == 0, out.stderr
    if kobuchi.Problem.load(model).check().p_max.max() == 0:
        # Every value 0 (robot20, robot100 at their K): no π* file, a note instead.
        assert not pol.exists() and "not written" in out.stderr
        return
    want = cli("evaluate", model, "--policy", pol, "--format", "json")
    p = kobuchi.Problem.load(model, product="reachable")
    assert p.evaluate(pol).to_dict() == want
    assert p.evaluate(str(pol)).initial == want["initial"]


def memoryless(problem, seed):
    """A memoryless random deterministic policy: one enabled action per model state."""
    c = problem.check()
    rng = np.random.default_rng(seed)
    act = np.full(problem.num_model_states, -1, dtype=np.int64)
    cs, ca, ms = c.choice_start, c.choice_action, c.model_state
    for s in range(c.num_states):
        m = ms[s]
        if act[m] < 0:
            choices = ca[cs[s] : cs[s + 1]]
            act[m] = choices[rng.integers(len(choices))]
    return act


def without_coverage(d):
    # `coverage` counts what was given (CSV rows, array entries, states asked): the
    # same policy given three ways is covered three ways.
    return {k: v for k, v in d.items() if k != "coverage"}


@pytest.mark.parametrize(
    "model,opts,args",
    [(m, {}, []) for m in TOML_MODELS if m.name != "robot100.toml"] + [(ROVER, ROVER_OPTS, ROVER_ARGS)],
    ids=[m.name for m in TOML_MODELS if m.name != "robot100.toml"] + ["rover.nm"],
)
def test_callable_array_and_csv_agree(cli, model, opts, args, tmp_path):
    p = kobuchi.Problem.load(model, product="reachable", **opts)
    act = memoryless(p, seed=7)
    names, actions = p.state_names(), p.action_names()
    path = tmp_path / "agent.csv"
    write_memoryless_csv(path, p, act)
    want = cli("evaluate", model, *args, "--policy", path, "--format", "json")
    ms = p.check().model_state
    calls = []

    def agent(ps, m, q):
        calls.append(ps.copy())
        return act[m]

    by_callable = p.evaluate(agent).to_dict()
    by_array = p.evaluate(act[ms]).to_dict()
    by_file = p.evaluate(path).to_dict()
    matrix = np.zeros((p.num_states, p.num_actions))
    matrix[np.arange(p.num_states), act[ms]] = 1.0
    by_matrix = p.evaluate(matrix).to_dict()
    by_dict = p.evaluate({names[s]: actions[a] for s, a in enumerate(act)}).to_dict()
    assert by_file == want
    for d in (by_array, by_matrix, by_dict):
        assert without_coverage(d) == without_coverage(want)
    # The callable defines only the states reachable under it; the iteration counts and
    # error bounds in `precision` are taken over every product state with a policy, and
    # the Gauss–Seidel risk sweeps over fewer states stop at another point within the
    # risk's bound (1e-10).
    strip = lambda d: {k: v for k, v in without_coverage(d).items() if k != "precision"}
    assert close(strip(by_callable), strip(want))


def close(a, b, tol=1e-9):
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(close(a[k], b[k], tol) for k in a)
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(close(x, y, tol) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, (int, float)):
        return abs(a - b) <= tol * max(1.0, abs(b))
    return a == b
    asked = np.concatenate(calls)
    assert len(np.unique(asked)) == len(asked), "each state is asked once"
    if len(asked) > 100:
        assert len(calls) * 10 < len(asked), "the callable is called per frontier, not per state"


@pytest.mark.parametrize("model", ["robot5.toml", "queue.toml"])
def test_learn_equals_cli(cli, model):
    p = kobuchi.Problem.load(REPO / "models" / model)
    want = cli("learn", REPO / "models" / model, "--seed", 3, "--format", "json")
    assert p.learn(seed=3).to_dict() == want


def test_learn_paper_reachable_equals_cli(cli):
    m = REPO / "models" / "robot5.toml"
    p = kobuchi.Problem.load(m, product="reachable")
    want = cli("learn", m, "--learner", "paper", "--product", "reachable", "--episodes", 300, "--format", "json")
    assert p.learn(learner="paper", episodes=300).to_dict() == want


def test_validate_equals_cli(cli):
    m = REPO / "models" / "robot5.toml"
    p = kobuchi.Problem.load(m)
    want = cli("validate", m, "--runs", 3, "--seed", 1, "--format", "json")
    got = p.validate(runs=3, seed=1).to_dict()
    # Wall times differ by nature.
    for d in (want, got):
        d.get("validation", {}).pop("timing", None)
    assert got == want


def test_validate_rover_confidence_equals_cli(cli):
    p = kobuchi.Problem.load(ROVER, **ROVER_OPTS)
    want = cli("validate", ROVER, *ROVER_ARGS, "--runs", 2, "--confidence", 0.9, "--format", "json")
    assert p.validate(runs=2, confidence=0.9).to_dict() == want


def test_bound_keyword_equals_cli(cli):
    """`bound=` is the CLI's `--bound`, in learn, validate and kobuchi.run."""
    m = REPO / "models" / "robot5.toml"
    p = kobuchi.Problem.load(m)
    want = cli("learn", m, "--seed", 2, "--confidence", 0.9, "--bound", "mixture", "--format", "json")
    assert p.learn(seed=2, confidence=0.9, bound="mixture").to_dict() == want
    want = cli("validate", m, "--runs", 2, "--seed", 1, "--bound", "mixture", "--format", "json")
    assert p.validate(runs=2, seed=1, bound="mixture").to_dict() == want
    got = kobuchi.run({"model": str(m), "seed": 1, "run": 0, "bound": "mixture"})
    assert got["bound"] == "mixture"
    part = cli("validate", m, "--runs", 1, "--seed", 1, "--bound", "mixture", "--shard", "0/1", "--format", "json")
    assert got["metrics"] == part["results"][0]["metrics"]
    for call in (lambda: p.learn(bound="cp"), lambda: p.validate(runs=1, bound="cp")):
        with pytest.raises(kobuchi.InputError, match="bound"):
            call()
