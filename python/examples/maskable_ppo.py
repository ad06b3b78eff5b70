"""sb3-contrib's MaskablePPO trained in kobuchi's ProductEnv behind the winning shield
(A_φ as the action mask), then validated exactly: its greedy policy is evaluated by
``problem.evaluate`` (one batched call per BFS frontier) and compared with the optimum.
Needs ``pip install sb3-contrib`` (and so torch); not run in CI.

    .venv/bin/python python/examples/maskable_ppo.py [--steps 50000] [--seed 0]
"""

import argparse
from pathlib import Path

import numpy as np
from sb3_contrib import MaskablePPO

import kobuchi
import kobuchi.gym as kg

ROBOT5 = Path(__file__).resolve().parents[2] / "models" / "robot5.toml"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=50_000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    p = kobuchi.Problem.load(ROBOT5, product="reachable")
    env = kg.ProductEnv(p, reward="paper", obs="one_hot", shield="winning", max_episode_steps=200)
    model = MaskablePPO("MlpPolicy", env, seed=args.seed, verbose=0)
    model.learn(total_timesteps=args.steps)
    masks = env.unwrapped.model["action_mask"]
    tables = env.unwrapped._t

    def agent(ps, m, q):
        obs = tables.observe_batch(ps)
        act, _ = model.predict(obs, action_masks=masks[ps].astype(bool), deterministic=True)
        return np.asarray(act, dtype=np.int64)

    r = p.evaluate(agent)
    opt = p.check()
    print(f"MaskablePPO, {args.steps} steps, seed {args.seed}, winning shield")
    print(f"  Pr(φ_B) at the initial state: {r.initial['sat_prob']:.6f} (optimal {opt.to_dict()['initial']['sat_prob']:.6f})")
    print(f"  risk: {r.initial['risk']} (optimal {opt.to_dict()['initial']['risk']})")
    print(f"  states reached by the policy: {r.to_dict()['coverage']}")


if __name__ == "__main__":
    main()
