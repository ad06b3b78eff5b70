"""Pickling, zero-copy arrays, name lookups, and Storm on an induced chain."""

import pickle

import numpy as np
import pytest

import kobuchi
from conftest import MODELS, ROVER, ROVER_OPTS


def test_version():
    assert kobuchi.__version__


def test_pickle_round_trip():
    p = kobuchi.Problem.load(MODELS / "robot5.toml", k=10, initial="(3,3)", product="reachable")
    q = pickle.loads(pickle.dumps(p))
    assert (q.k, q.product, q.formula) == (10, "reachable", p.formula)
    assert q.check().to_json() == p.check().to_json()
    r = kobuchi.Problem.load(ROVER, constants={}, **ROVER_OPTS)
    assert pickle.loads(pickle.dumps(r)).check().to_json() == r.check().to_json()


def test_arrays_are_read_only_and_consistent():
    p = kobuchi.Problem.load(MODELS / "robot5.toml")
    c = p.check()
    for name in ("p_max", "risk", "choice_start", "succ_start", "succ_target", "succ_prob", "winning", "policy"):
        arr = getattr(c, name)
        assert not arr.flags.writeable, name
        with pytest.raises(ValueError):
            arr[0] = arr[0]
    assert c.choice_start[-1] == len(c.choice_action) == len(c.winning_pairs)
    assert c.succ_start[-1] == len(c.succ_target) == len(c.succ_prob)
    assert c.p_max.shape == (p.num_states,)
    # Each choice's probabilities sum to 1.
    sums = np.add.reduceat(c.succ_prob, c.succ_start[:-1])
    assert np.allclose(sums, 1.0)
    d = c.to_dict()
    assert d["winning"]["states"] == int(c.winning.sum())
    assert d["winning"]["pairs"] == int(c.winning_pairs.sum())
    assert c.p_max[c.initial] == d["initial"]["sat_prob"]


def test_name_lookups():
    p = kobuchi.Problem.load(MODELS / "robot5.toml")
    c = p.check()
    for i in [0, c.initial, p.num_states - 1]:
        s, m = p.state_memory(i)
        assert p.product_state(s, m) == i
        assert p.state_names()[c.model_state[i]] == s
        assert p.memory_names()[c.memory[i]] == m
    with pytest.raises(IndexError):
        p.state_memory(p.num_states)


def test_gil_released_in_threads():
    from concurrent.futures import ThreadPoolExecutor

    ps = [kobuchi.Problem.load(MODELS / "robot5.toml") for _ in range(2)]
    with ThreadPoolExecutor(2) as ex:
        outs = list(ex.map(lambda p: p.check().to_json(), ps))
    assert outs[0] == outs[1]


def test_storm_agrees_on_an_induced_chain(tmp_path):
    stormpy = pytest.importorskip("stormpy", reason="skipped: no oracle (stormpy)")
    from stormpy import environments as envs

    p = kobuchi.Problem.load(ROVER, product="reachable", **ROVER_OPTS)
    c = p.check()
    rng = np.random.default_rng(5)
    m = np.zeros((p.num_states, p.num_actions))
    cs, ca = c.choice_start, c.choice_action
    for s in range(p.num_states):
        m[s, ca[cs[s] : cs[s + 1]]] = rng.random(cs[s + 1] - cs[s]) + 0.1
    m /= m.sum(axis=1, keepdims=True)
    r = p.evaluate(lambda ps, ms, qs: m[ps])
    path = tmp_path / "chain.drn"
    r.export_chain(path, format="drn")
    model = stormpy.build_model_from_drn(str(path))
    env = envs.sound()
    for solver in (env.solver().min_max(), env.solver().native()):
        solver.precision = stormpy.Rational("1e-12")
        solver.relative_termination_criterion = False
    prop = stormpy.parse_properties('P=? [ G !"acc" ]')[0]
    res = stormpy.model_checking(model, prop, environment=env)
    storm = float(res.get_value(list(model.initial_states)[0]))
    assert abs(storm - r.initial["sat_prob"]) <= 1e-9
    for fmt, name in (("umb", "chain.umb"), ("explicit", "chain.tra")):
        r.export_chain(tmp_path / name, format=fmt)
    assert (tmp_path / "chain.lab").exists()
