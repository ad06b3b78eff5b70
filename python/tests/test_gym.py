"""kobuchi.gym: Gymnasium's env checker on every option combination, seeding, the
exact model (value iteration in Python against check()), masks and shields, SMDP
discounting, the vector env, pickling."""

import itertools
import pickle

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import kobuchi  # noqa: E402
import kobuchi.gym as kg  # noqa: E402
from conftest import MODELS  # noqa: E402

ROBOT5 = MODELS / "robot5.toml"


@pytest.fixture(scope="module")
def robot5():
    return kobuchi.Problem.load(ROBOT5)


def dwell_penalty(s, a, s2, tau):
    return -0.01 * np.asarray(tau) + 0.0 * np.asarray(s2)


COMBOS = list(
    itertools.product(["paper", "safety", dwell_penalty], ["index", "valuations", "one_hot"], [None, "winning"], [None, 25])
)


@pytest.mark.parametrize(
    "reward,obs,shield,steps",
    COMBOS,
    ids=[f"{r if isinstance(r, str) else 'callable'}-{o}-{s}-{t}" for r, o, s, t in COMBOS],
)
def test_check_env_every_combination(robot5, reward, obs, shield, steps):
    env = kg.ProductEnv(robot5, reward=reward, obs=obs, shield=shield, max_episode_steps=steps)
    check_env(env, skip_render_check=True)
    vec = kg.ProductVectorEnv(robot5, 3, reward=reward, obs=obs, shield=shield, max_episode_steps=steps)
    o, _ = vec.reset(seed=0)
    assert vec.observation_space.contains(o)
    o, r, te, tr, info = vec.step(vec.action_space.sample())
    assert vec.observation_space.contains(o) and r.shape == (3,)


def test_registered_and_make(robot5):
    env = gym.make(kg.ENV_ID, problem=str(ROBOT5), max_episode_steps=10)
    check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=3)
    assert obs == robot5.initial
    assert info["state"] == "(5,5)" and info["dwell_time"] == 0.0
    vec = gym.make_vec(kg.ENV_ID, num_envs=4, vectorization_mode="vector_entry_point", problem=robot5)
    assert vec.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    assert vec.num_envs == 4


def rollout(env, actions, seed=None):
    out = []
    obs, _ = env.reset(seed=seed)
    for a in actions:
        obs, r, te, tr, info = env.step(a)
        out.append((info["product_state"], r, te, tr, info["dwell_time"]))
        if te or tr:
            break
    return out


def test_seeding_first_reset_seeds_later_resets_continue(robot5):
    acts = [0, 1, 2, 3] * 10
    a = kg.ProductEnv(robot5, max_episode_steps=30)
    b = kg.ProductEnv(robot5, max_episode_steps=30)
    first_a, second_a = rollout(a, acts, seed=9), rollout(a, acts)
    first_b, second_b = rollout(b, acts, seed=9), rollout(b, acts)
    assert first_a == first_b and second_a == second_b
    assert first_a != second_a  # the second episode continues the stream
    assert rollout(a, acts, seed=9) == first_a  # reseeding restarts it
    assert rollout(a, acts, seed=10) != first_a


def test_exact_model_value_iteration_matches_check(robot5):
    env = kg.ProductEnv(robot5)
    m = env.unwrapped.model
    c = robot5.check()
    # Pr_max(G ¬Acc⊗) as the greatest fixpoint: value iteration from 1 (outside Acc⊗).
    v = np.where(m["rejecting"], 0.0, 1.0)
    cs, ss = m["choice_start"], m["succ_start"]
    for _ in range(3000):
        q = np.add.reduceat(m["succ_prob"] * v[m["succ_target"]], ss[:-1])
        v = np.where(m["rejecting"], 0.0, np.maximum.reduceat(q, cs[:-1]))
    assert np.all(v >= c.p_max_lower - 1e-9)
    assert np.max(np.abs(v - c.p_max)) < 1e-6
    # P in toy_text's form agrees with the arrays.
    P = env.unwrapped.P
    s = robot5.initial
    for a, outs in P[s].items():
        assert abs(sum(p for p, *_ in outs) - 1.0) < 1e-12
        for p, t, r, term in outs:
            assert term == bool(m["rejecting"][t]) and r == (-1.0 if term else 0.0)
    assert set(P[s]) == set(np.flatnonzero(m["enabled"][s]))


def test_info_masks_and_counters(robot5):
    env = kg.ProductEnv(robot5, shield="winning")
    sh = robot5.shield()
    c = robot5.check()
    obs, info = env.reset(seed=1)
    rng = np.random.default_rng(0)
    for _ in range(200):
        s = int(obs)
        mask = info["action_mask"]
        assert mask.dtype == np.int8 and mask.shape == (robot5.num_actions,)
        assert np.array_equal(env.action_masks(), mask)
        if c.winning[s]:
            assert sorted(np.flatnonzero(mask)) == sorted(sh.allowed(s))
        else:
            assert np.array_equal(mask, env.unwrapped.model["enabled"][s])
        assert (info["state"], info["memory"]) == robot5.state_memory(s)
        if info["memory"] != "sink":
            assert info["memory"] == "{" + ",".join(f"{k}:{v}" for k, v in info["counters"].items()) + "}"
        obs, r, te, tr, info = env.step(int(rng.choice(np.flatnonzero(mask))))
        assert info["dwell_time"] > 0
        if te or tr:
            obs, info = env.reset()


@pytest.mark.filterwarnings("ignore:.*different from the unwrapped")
def test_shield_wrapper_keeps_the_run_in_w(robot5):
    c = robot5.check()
    for mode in ("mask", "replace"):
        env = kg.ShieldWrapper(kg.ProductEnv(robot5, max_episode_steps=200), mode=mode)
        check_env(env, skip_render_check=True)
        obs, info = env.reset(seed=4)
        rng = np.random.default_rng(1)
        in_w, interfered = False, 0
        for _ in range(2000):
            a = int(rng.integers(robot5.num_actions))
            s = int(obs)
            obs, r, te, tr, info = env.step(a)
            assert info["original_action"] == a
            allowed = env.shield.allowed(s) if c.winning[s] else list(range(robot5.num_actions))
            assert info["shield_interference"] == (a not in allowed)
            assert info["shielded_action"] in allowed
            interfered += info["shield_interference"]
            if in_w:
                assert c.winning[int(obs)], "the shielded run left W"
            in_w = in_w or bool(c.winning[int(obs)])
            if te or tr:
                obs, info = env.reset()
                in_w = False
        assert interfered > 0
        if mode == "replace":
            assert np.array_equal(info["action_mask"], env.unwrapped.model["enabled"][int(obs)])


def test_smdp_discount(robot5):
    g = 0.9
    base = kg.ProductEnv(robot5, reward=lambda s, a, s2, tau: 1.0)
    env = kg.SMDPDiscount(base, gamma=g)
    obs, info = env.reset(seed=2)
    t = 0.0
    for _ in range(5):
        obs, r, te, tr, info = env.step(0)
        assert r == pytest.approx(g**t)
        assert info["discount"] == pytest.approx(g ** info["dwell_time"])
        t += info["dwell_time"]
        assert info["elapsed_time"] == pytest.approx(t)


def test_vector_env_steps_the_model(robot5):
    n = 64
    vec = kg.ProductVectorEnv(robot5, n, max_episode_steps=7)
    m = vec.model
    obs, info = vec.reset(seed=5)
    again = kg.ProductVectorEnv(robot5, n, max_episode_steps=7)
    again.reset(seed=5)
    rng = np.random.default_rng(3)
    prev, ended = obs, np.zeros(n, dtype=bool)
    succ = {}
    cs, ca, ss = m["choice_start"], m["choice_action"], m["succ_start"]
    for s in range(len(cs) - 1):
        for ch in range(cs[s], cs[s + 1]):
            succ[(s, int(ca[ch]))] = set(m["succ_target"][ss[ch] : ss[ch + 1]].tolist())
    for _ in range(60):
        acts = np.array([rng.choice(np.flatnonzero(mk)) for mk in info["action_mask"]])
        obs, r, te, tr, info = vec.step(acts)
        o2, r2, te2, tr2, _ = again.step(acts)
        assert np.array_equal(obs, o2) and np.array_equal(r, r2)
        for i in range(n):
            if ended[i]:
                assert obs[i] == robot5.initial and r[i] == 0 and not te[i] and not tr[i]
            else:
                assert int(obs[i]) in succ[(int(prev[i]), int(acts[i]))]
                assert te[i] == m["rejecting"][obs[i]] and r[i] == (-1.0 if te[i] else 0.0)
        ended = te | tr
        prev = obs
    with pytest.raises(ValueError, match="not enabled|outside"):
        vec.step(np.full(n, 99))


def test_envs_and_problems_pickle(robot5):
    env = kg.ProductEnv(robot5, obs="one_hot", shield="winning", max_episode_steps=5)
    env2 = pickle.loads(pickle.dumps(env))
    assert rollout(env, [0] * 5, seed=1) == rollout(env2, [0] * 5, seed=1)
    vec = pickle.loads(pickle.dumps(kg.ProductVectorEnv(robot5, 2)))
    assert vec.num_envs == 2


def test_bad_options(robot5):
    for kw in ({"reward": "nope"}, {"obs": "pixels"}, {"shield": "psychic"}, {"max_episode_steps": 0}):
        with pytest.raises(ValueError):
            kg.ProductEnv(robot5, **kw)
    env = kg.ProductEnv(robot5)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="outside Discrete"):
        env.step(7)
    with pytest.raises(kobuchi.InputError, match=r"expected a number in \[0, 1\]"):
        robot5.shield(2.0)
