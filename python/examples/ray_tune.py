"""A Ray Tune grid of kobuchi validation runs: seeds × K × learner × model, each trial
one ``kobuchi.run(config)`` (a pure function of its config), the reports gathered in
a table. Needs ``pip install 'ray[tune]'``.

    .venv/bin/python python/examples/ray_tune.py [--runs 4] [--cpus 2]

The same runs in one process: ``kobuchi validate MODEL -k K --learner L --seed S
--runs R``; each trial's figures are run r of that validation.
"""

import argparse
from pathlib import Path

import ray
from ray import tune

import kobuchi

MODELS = Path(__file__).resolve().parents[2] / "models"


def trial(config):
    r = kobuchi.run(config)
    # Tune keeps scalar metrics; the Ind^k curve stays out of its table.
    tune.report({k: v for k, v in r["metrics"].items() if not isinstance(v, list)})


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=4)
    ap.add_argument("--cpus", type=int, default=2)
    args = ap.parse_args()
    ray.init(num_cpus=args.cpus, include_dashboard=False)
    space = {
        # Absolute paths: trials run in their own working folders.
        "model": tune.grid_search([str(MODELS / "robot5.toml"), str(MODELS / "queue.toml")]),
        "k": tune.grid_search([10, 20]),
        "learner": tune.grid_search(["shared", "paper"]),
        "seed": 0,
        "run": tune.grid_search(list(range(args.runs))),
    }
    results = tune.Tuner(trial, param_space=space).fit()
    df = results.get_dataframe()
    cols = ["config/model", "config/k", "config/learner", "config/run", "sat_prob", "risk_gap", "first_exact"]
    print(df[[c for c in cols if c in df.columns]].sort_values(cols[:4]).to_string(index=False))


if __name__ == "__main__":
    main()
