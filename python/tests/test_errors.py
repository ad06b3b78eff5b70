"""Bad input from files and from Python raises a named exception, never a crash."""

import math
import re

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import kobuchi
from conftest import MODELS, ROVER, ROVER_OPTS

BAD_PRISM = sorted((MODELS / "prism" / "bad").glob("*.prism"))


@pytest.mark.parametrize("path", BAD_PRISM, ids=[p.name for p in BAD_PRISM])
def test_bad_prism_files_raise_located_input_errors(cli, path):
    with pytest.raises(kobuchi.InputError) as info:
        kobuchi.Problem.load(path, spec="F \"a\"", k=2)
    e = info.value
    out = cli("check", path, "--spec", 'F "a"', "-k", 2, parse=False)
    assert out.returncode == 2
    first = out.stderr.splitlines()[0]
    m = re.match(r"(.*):(\d+):(\d+): error: (.*)", first)
    assert m, first
    assert (e.file, e.line, e.column, e.message) == (m[1], int(m[2]), int(m[3]), m[4])
    assert str(e).splitlines()[0] == first
    assert isinstance(e, ValueError)


def test_missing_file_is_oserror(tmp_path):
    with pytest.raises(OSError):
        kobuchi.Problem.load(tmp_path / "nope.toml")


def test_bad_options_raise_input_errors():
    with pytest.raises(kobuchi.InputError, match="product"):
        kobuchi.Problem.load(MODELS / "robot5.toml", product="half")
    with pytest.raises(kobuchi.InputError, match="unknown state"):
        kobuchi.Problem.load(MODELS / "robot5.toml", initial="(9,9)")
    with pytest.raises(kobuchi.InputError) as info:
        kobuchi.Problem.load(MODELS / "robot5.toml", spec="G F (a")
    assert info.value.file == "--spec"


@pytest.fixture(scope="module")
def rover():
    p = kobuchi.Problem.load(ROVER, product="reachable", **ROVER_OPTS)
    return p, p.check()


def test_policy_shape_and_dtype(rover):
    p, c = rover
    with pytest.raises(kobuchi.InputError, match="action indices for"):
        p.evaluate(np.zeros(p.num_states + 1, dtype=np.int64))
    with pytest.raises(kobuchi.InputError, match="shape"):
        p.evaluate(np.zeros((p.num_states, p.num_actions + 1)))
    with pytest.raises(kobuchi.InputError, match="dtype"):
        p.evaluate(np.zeros(p.num_states, dtype=bool))
    with pytest.raises(kobuchi.InputError, match="dtype"):
        p.evaluate(np.zeros((2, 2, 2)))


def test_undefined_reachable_state(rover):
    p, c = rover
    with pytest.raises(kobuchi.InputError, match="does not define product state"):
        p.evaluate(np.full(p.num_states, -1))
    r = p.evaluate(np.full(p.num_states, -1), undefined="absorbing")
    assert r.initial["sat_prob"] == 0.0 or not c.rejecting[c.initial]
    u = p.evaluate(np.full(p.num_states, -1), undefined="uniform")
    assert 0.0 <= u.initial["sat_prob"] <= 1.0


def test_callable_errors_propagate(rover):
    p, _ = rover

    class Boom(Exception):
        pass

    def agent(ps, ms, qs):
        raise Boom("no")

    with pytest.raises(Boom):
        p.evaluate(agent)
    with pytest.raises(kobuchi.InputError, match="callable"):
        p.evaluate(lambda ps, ms, qs: np.full(len(ps), 10**6))
    with pytest.raises(kobuchi.InputError, match="answers|action indices"):
        p.evaluate(lambda ps, ms, qs: np.zeros(len(ps) + 1, dtype=np.int64))


def test_dict_errors(rover):
    p, _ = rover
    s = p.state_names()[0]
    with pytest.raises(kobuchi.InputError, match="unknown state"):
        p.evaluate({"nowhere": "north"})
    with pytest.raises(kobuchi.InputError, match="unknown action"):
        p.evaluate({s: "fly"})
    with pytest.raises(kobuchi.InputError, match="unknown memory"):
        p.evaluate({(s, "nomem"): p.action_names()[0]})


def enabled_matrix(p, c):
    m = np.zeros((p.num_states, p.num_actions))
    cs, ca = c.choice_start, c.choice_action
    for s in range(p.num_states):
        for a in ca[cs[s] : cs[s + 1]]:
            m[s, a] = 1.0
    return m / m.sum(axis=1, keepdims=True)


@settings(max_examples=60, deadline=None)
@given(
    row=st.integers(min_value=0, max_value=10**6),
    value=st.one_of(
        st.just(math.nan),
        st.just(math.inf),
        st.floats(max_value=-1e-6, allow_nan=False, allow_infinity=False),
        st.floats(min_value=1.001, max_value=1e9),
    ),
)
def test_bad_matrix_entries_raise_naming_the_state(rover, row, value):
    p, c = rover
    m = enabled_matrix(p, c)
    s = row % p.num_states
    a = int(np.flatnonzero(m[s])[0])
    m[s, a] = value
    with pytest.raises(kobuchi.InputError, match=f"product state {s} "):
        p.evaluate(m, undefined="uniform")


@settings(max_examples=60, deadline=None)
@given(row=st.integers(min_value=0, max_value=10**6), scale=st.floats(min_value=0.01, max_value=0.99))
def test_rows_not_summing_to_one_raise(rover, row, scale):
    p, c = rover
    m = enabled_matrix(p, c)
    s = row % p.num_states
    m[s] *= scale
    with pytest.raises(kobuchi.InputError, match=f"product state {s} .*sum"):
        p.evaluate(m)


@settings(max_examples=60, deadline=None)
@given(row=st.integers(min_value=0, max_value=10**6), action=st.integers(min_value=-(10**9), max_value=10**9))
def test_out_of_range_or_disabled_actions(rover, row, action):
    p, c = rover
    pol = c.policy.copy()
    pol[pol < 0] = 0
    s = row % p.num_states
    cs, ca = c.choice_start, c.choice_action
    enabled = set(int(a) for a in ca[cs[s] : cs[s + 1]])
    pol[s] = action
    if action < 0 or action in enabled:
        # -1 and below: undefined there; an enabled action: a valid policy.
        try:
            r = p.evaluate(pol, undefined="uniform")
        except kobuchi.InputError as e:
            assert "not enabled" in str(e) and f"product state {s} " not in str(e)
        else:
            assert 0.0 <= r.initial["sat_prob"] <= 1.0
    else:
        with pytest.raises(kobuchi.InputError, match=f"product state {s} "):
            p.evaluate(pol, undefined="uniform")


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(min_value=0, max_value=2**32 - 1))
def test_random_valid_matrices_evaluate_within_bounds(rover, seed):
    p, c = rover
    rng = np.random.default_rng(seed)
    m = enabled_matrix(p, c) * rng.random((p.num_states, p.num_actions))
    m /= m.sum(axis=1, keepdims=True)
    r = p.evaluate(m)
    assert 0.0 <= r.initial["sat_prob"] <= r.initial["pr_max"] + 1e-9
    assert np.all(r.sat_lower <= r.sat_upper)


def test_automata_are_checked_against_the_formula():
    """The library's check, as on the command line: an automaton for φ given as the
    automaton for ¬φ is refused at its header with the word; --phi-automaton takes it."""
    hoa = MODELS.parent / "formulas" / "hoa"
    with pytest.raises(kobuchi.InputError) as info:
        kobuchi.Problem.load(
            MODELS / "robot5.toml", spec="G !a", automaton=hoa / "translate_f_a.hoa"
        )
    assert (info.value.line, info.value.column) == (1, 1)
    assert "cycle{!a}" in str(info.value)
    p = kobuchi.Problem.load(MODELS / "robot5.toml", phi_automaton=hoa / "phi_ex_parity.hoa")
    assert p.formula == "G F a & G F b & G !c"
    alone = kobuchi.Problem.load(
        MODELS / "prism" / "robot5.prism", k=3, automaton=hoa / "phi_ex_spot.hoa"
    )
    assert alone.formula is None
