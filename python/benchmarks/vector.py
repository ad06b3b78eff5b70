"""Env steps/s of kobuchi.ProductVectorEnv (Rust batched simulator) against Gymnasium's
SyncVectorEnv over as many ProductEnvs, on robot5 (issue 18: target ≥ 50×), beside the
steps/s of kobuchi's own learner. Prints figures; is not a test.

    .venv/bin/python python/benchmarks/vector.py [--envs 1024] [--seconds 3]

Both vector envs take uniformly random enabled actions (drawn with numpy from the
masks in `info`, the same work for both) and autoreset; episodes are capped at 200
steps. Steps are counted per sub-environment.
"""

import argparse
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import kobuchi
import kobuchi.gym as kg

REPO = Path(__file__).resolve().parents[2]
ROBOT5 = REPO / "models" / "robot5.toml"


def random_actions(rng, masks):
    # One uniform enabled action per row of an int8 mask matrix.
    u = rng.random(masks.shape) * masks
    return np.argmax(u, axis=1)


def steps_per_second(vec, seconds, rng):
    obs, info = vec.reset(seed=0)
    n = vec.num_envs
    steps, t0 = 0, time.perf_counter()
    while True:
        acts = random_actions(rng, info["action_mask"])
        obs, r, te, tr, info = vec.step(acts)
        steps += n
        dt = time.perf_counter() - t0
        if dt >= seconds:
            return steps / dt


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--envs", type=int, default=1024)
    ap.add_argument("--seconds", type=float, default=3.0)
    args = ap.parse_args()
    p = kobuchi.Problem.load(ROBOT5)
    rng = np.random.default_rng(0)
    n = args.envs
    native = kg.ProductVectorEnv(p, n, max_episode_steps=200)
    fast = steps_per_second(native, args.seconds, rng)
    sync = gym.vector.SyncVectorEnv([lambda: kg.ProductEnv(p, max_episode_steps=200) for _ in range(n)])
    slow = steps_per_second(sync, args.seconds, rng)
    t = time.perf_counter()
    rep = p.learn(seed=0).to_dict()
    learn_s = time.perf_counter() - t
    learner_steps = rep["transitions"]
    print(f"robot5, {n} environments, {p.num_states} product states")
    print(f"ProductVectorEnv({n}):            {fast:14,.0f} env steps/s")
    print(f"SyncVectorEnv({n} x ProductEnv):  {slow:14,.0f} env steps/s")
    print(f"ratio:                             {fast / slow:14.1f}x   (target >= 50x)")
    print(f"kobuchi learner (learn, seed 0):   {learner_steps / learn_s:14,.0f} simulated steps/s ({learner_steps} steps in one learn() call of {learn_s:.2f} s)")


if __name__ == "__main__":
    main()
