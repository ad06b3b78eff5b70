"""Speed of the bindings against the CLI (issue 17): prints ratios, is not a test.

    .venv/bin/python python/benchmarks/speed.py [--bin target/release/kobuchi]

1. Problem.load + check() of robot20 at K = 40 vs `kobuchi check` (target ≤ 1.2×);
2. evaluate of a vectorised callable over that product vs `kobuchi evaluate` of the
   same policy as a file (target ≤ 2×);
3. Problem.from_arrays of a 10⁶-state model (target < 1 s), when the build has it.
"""

import argparse
import csv
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import kobuchi

REPO = Path(__file__).resolve().parents[2]
ROBOT20 = REPO / "models" / "robot20.toml"


def best(f, n=3):
    ts = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return min(ts)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=str(REPO / "target" / "release" / "kobuchi"))
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    exe, n = args.bin, args.repeat

    def cli(*a):
        subprocess.run([exe, *map(str, a)], check=True, stdout=subprocess.DEVNULL)

    t_cli = best(lambda: cli("check", ROBOT20, "-k", 40, "--format", "json"), n)
    t_py = best(lambda: kobuchi.Problem.load(ROBOT20, k=40).check().to_json(), n)
    print(f"1. load+check robot20 K=40: python {t_py:.3f} s, CLI {t_cli:.3f} s, ratio {t_py / t_cli:.2f} (target <= 1.2)")

    p = kobuchi.Problem.load(ROBOT20, k=40)
    c = p.check()
    # A memoryless policy: the optimal action of each model state's first product state.
    act = np.full(p.num_model_states, -1, dtype=np.int64)
    pol, ms = c.policy, c.model_state
    first = np.unique(ms, return_index=True)[1]
    act[ms[first]] = pol[first]
    act[act < 0] = c.choice_action[c.choice_start[first[act < 0]]]
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "agent.csv"
        names, actions = p.state_names(), p.action_names()
        with open(path, "w", newline="") as f:
            w = csv.writer(f, quoting=csv.QUOTE_ALL)
            for s, a in enumerate(act):
                w.writerow([names[s], actions[a]])
        t_file = best(lambda: cli("evaluate", ROBOT20, "-k", 40, "--product", "full", "--policy", path, "--undefined", "uniform"), n)
        calls = []

        def agent(states, model_states, memory):
            calls.append(len(states))
            return act[model_states]

        # The CLI's time includes loading and the exact analysis; so does this one.
        def py_eval():
            q = kobuchi.Problem.load(ROBOT20, k=40)
            q.evaluate(agent, undefined="uniform", states=False)

        t_call = best(py_eval, n)
    print(
        f"2. evaluate robot20 K=40 ({p.num_states} product states): python callable {t_call:.3f} s "
        f"({len(calls) // n} calls per evaluation), CLI file {t_file:.3f} s, ratio {t_call / t_file:.2f} (target <= 2)"
    )

    if hasattr(kobuchi.Problem, "from_arrays"):
        N = 10**6
        state_start = np.arange(0, 2 * N + 1, 2, dtype=np.int64)
        choice_start = np.arange(0, 4 * N + 1, 2, dtype=np.int64)
        idx = np.arange(N)
        target = np.stack([(idx + 1) % N, (idx + 2) % N, (idx + 3) % N, (idx + 5) % N], axis=1).ravel()
        prob = np.full(4 * N, 0.5)
        action = np.tile(np.array([0, 1]), N)
        labels = {"goal": np.arange(N) % 97 == 0}
        t0, c0 = time.perf_counter(), time.process_time()
        kobuchi.Problem.from_arrays(
            state_start, choice_start, target, prob, action, ["left", "right"], labels, spec='F "goal"', k=1
        )
        t_arr, c_arr = time.perf_counter() - t0, time.process_time() - c0
        print(f"3. from_arrays 10^6 states, 4·10^6 transitions: {t_arr:.3f} s wall, {c_arr:.3f} s CPU (target < 1)")
    else:
        print("3. from_arrays: not in this build")
    return 0


if __name__ == "__main__":
    sys.exit(main())
