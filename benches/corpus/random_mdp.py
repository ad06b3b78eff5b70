#!/usr/bin/env python3
"""Random MDPs for kobuchi's learning corpus, written as PRISM files.

   random_mdp.py SEED OUT.nm

One variable s in 0..n-1; every non-absorbing state has 2..4 actions, each with 1..3
successors and probabilities in twentieths; a few goal states, a few absorbing bad
states. Structure varies with the seed (size, branching, a chain bias that makes the
goal far or near). Python's random.Random(seed): the file depends on the seed only.
"""
import random
import sys


def generate(seed: int) -> str:
    rng = random.Random(seed)
    n = rng.randint(8, 48)
    bias = rng.choice([0, 1, 2])  # 0: uniform successors, 1/2: drift towards higher s
    goals = sorted(rng.sample(range(n // 2, n), max(1, n // 12)))
    bad = sorted(rng.sample([s for s in range(1, n) if s not in goals], max(1, n // 10)))
    lines = [
        f"// Random MDP, seed {seed} (benches/corpus/random_mdp.py): {n} states,",
        f"// goals {goals}, absorbing bad states {bad}, drift {bias}.",
        "mdp",
        "module random",
        f"  s : [0..{n - 1}] init 0;",
    ]
    for s in range(n):
        if s in bad:
            lines.append(f"  [stay] s={s} -> true;")
            continue
        for a in range(rng.randint(2, 4)):
            k = rng.randint(1, 3)
            lo = min(n - 1, s + 1) if bias and rng.random() < 0.5 * bias else 0
            succ = rng.sample(range(lo, n), min(k, n - lo))
            cuts = sorted(rng.sample(range(1, 20), len(succ) - 1))
            parts = [b - a_ for a_, b in zip([0] + cuts, cuts + [20])]
            rhs = " + ".join(f"{w / 20}:(s'={t})" for w, t in zip(parts, succ))
            lines.append(f"  [a{a}] s={s} -> {rhs};")
    lines.append("endmodule")
    lines.append("label \"goal\" = " + " | ".join(f"s={g}" for g in goals) + ";")
    lines.append("label \"bad\" = " + " | ".join(f"s={b}" for b in bad) + ";")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    with open(sys.argv[2], "w") as f:
        f.write(generate(int(sys.argv[1])))
