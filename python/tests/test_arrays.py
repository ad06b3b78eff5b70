"""Problem.from_arrays: models built in Python, validated like a model file."""

import pickle

import numpy as np
import pytest

import kobuchi
from conftest import MODELS


def chain_model():
    # 0 --go--> 1 (0.5) | 2 (0.5); 0 --stay--> 0; 1, 2 absorbing; 'goal' holds in 1.
    return dict(
        state_start=np.array([0, 2, 3, 4]),
        choice_start=np.array([0, 2, 3, 4, 5]),
        target=np.array([1, 2, 0, 1, 2]),
        prob=np.array([0.5, 0.5, 1.0, 1.0, 1.0]),
        action=np.array([0, 1, 0, 0]),
        actions=["go", "stay"],
        labels={"goal": np.array([False, True, False])},
    )


def build(**over):
    m = chain_model()
    m.update(over)
    return kobuchi.Problem.from_arrays(
        m["state_start"], m["choice_start"], m["target"], m["prob"], m["action"], m["actions"], m["labels"],
        spec='F "goal"', k=3,
    )


def test_from_arrays_checks_like_a_model():
    p = build()
    c = p.check()
    assert c.p_max[c.initial] == pytest.approx(0.5, abs=1e-12)
    assert p.state_names() == ["0", "1", "2"]
    q = pickle.loads(pickle.dumps(p))
    assert q.check().to_json() == c.to_json()




@pytest.mark.parametrize(
    "over,match",
    [
        (dict(prob=np.array([0.5, 0.6, 1.0, 1.0, 1.0])), "state 0, choice 0.*sum"),
        (dict(prob=np.array([0.5, np.nan, 1.0, 1.0, 1.0])), "state 0, choice 0: probability NaN"),
        (dict(prob=np.array([0.5, -0.5, 1.0, 1.0, 1.0])), "state 0, choice 0: probability"),
        (dict(target=np.array([1, 7, 0, 1, 2])), "state 0, choice 0: target 7 out of range"),
        (dict(target=np.array([1, -2, 0, 1, 2])), r"target\[1\] = -2 is negative"),
        (dict(action=np.array([0, 0, 0, 0])), "state 0: action `go` has two choices"),
        (dict(action=np.array([0, 5, 0, 0])), "action index 5 out of range"),
        (dict(state_start=np.array([0, 2, 3])), "choice_start"),
        (dict(labels={"goal": np.array([True, False])}), "label `goal`: 2 entries for 3 states"),
        (dict(labels={"goal": np.array([1, 0, 0])}), "bool"),
        (dict(prob=np.array([[0.5, 0.5]])), "1-D"),
    ],
)
def test_from_arrays_bad_input(over, match):
    with pytest.raises(kobuchi.InputError, match=match):
        build(**over)
