#!/usr/bin/env python3
"""The learning corpus, run: per model, how often the learner finds W_p exactly and how
close its policy's exact satisfaction probability comes to the optimum (issue 21).

    benches/corpus/run.py [--split tune|held-out|all] [--runs R] [--seed S] [--all]
                          [--jobs J] [--kobuchi PATH] [-- extra validate options]

Run r of a model is `kobuchi validate MODEL --runs 1 --seed S+r --format json` (one
process each, J at a time), whose JSON says whether W_p^k = W_p and gives the learned
policy's exact Pr at the initial state beside the optimum. Prints one row per model and
a total per split: W_p exact runs, runs optimal within 1e-6 / 1e-3 / 1e-2, quantiles of
the value gap (optimum - learned), median simulated steps and the wall time.
Options after `--` go to every `validate` (e.g. `-- --confidence 0.99 --epsilon 0.01`).
With `--confidence` each run is a coverage measurement: the rows then give, per model,
W_p exact runs, runs whose every statement held (coverage), runs whose interval on the
learned policy's value is at most epsilon wide (and both intervals), runs stated
"epsilon-optimal with probability >= 1 - delta", the mean widths and certification steps.
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import json
import os
import statistics
import subprocess
import sys
import time
import tomllib
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
EPSILONS = (1e-6, 1e-3, 1e-2)


def stormpy_files() -> Path:
    py = os.environ.get("KOBUCHI_PYTHON", str(ROOT / ".venv" / "bin" / "python"))
    out = subprocess.run(
        [py, "-c", "import os, stormpy; print(os.path.dirname(stormpy.__file__))"],
        capture_output=True, text=True, check=True,
    )
    return Path(out.stdout.strip()) / "examples" / "files"


def resolve(path: str) -> Path:
    if path.startswith("repo:"):
        return ROOT / path[len("repo:"):]
    if path.startswith("stormpy:"):
        return stormpy_files() / path[len("stormpy:"):]
    return HERE / path


def entries(split: str, large: bool) -> list[dict]:
    with open(HERE / "corpus.toml", "rb") as f:
        models = tomllib.load(f)["model"]
    return [
        m for m in models
        if (split == "all" or m["split"] == split) and (large or m.get("size", "small") == "small")
    ]


def one_run(kobuchi: str, m: dict, seed: int, extra: list[str]) -> dict:
    cmd = [kobuchi, "validate", str(resolve(m["path"])), "--spec", m["spec"], "-k", str(m["k"]),
           "--runs", "1", "--seed", str(seed), "--format", "json", *extra]
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{m['name']} seed {seed}: {r.stderr.strip()}")
    d = json.loads(r.stdout)
    d["_seconds"] = time.perf_counter() - t0
    return d


def quantile(xs: list[float], q: float) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(q * len(xs)))]


def summarise_coverage(name: str, runs: list[dict]) -> dict:
    eps = [r["epsilon_statements"] for r in runs]
    total = lambda key: sum(e[key] for e in eps) if all(eps) else None
    return {
        "name": name,
        "runs": len(runs),
        "optimal": runs[0]["pr_max_exact"],
        "wp_exact": sum(r["wp_equal_runs"] for r in runs),
        "covered": sum(r["covered_runs"] for r in runs),
        "sat_width_within": total("sat_width_within_runs"),
        "widths_within": total("widths_within_runs"),
        "stated": total("stated_runs"),
        "stated_true": total("stated_true_runs"),
        "budget": sum(r["stopped_by_budget"] for r in runs),
        "sat_width_mean": statistics.mean(r["sat_width_mean"] for r in runs),
        "pr_max_width_mean": statistics.mean(r["pr_max_width_mean"] for r in runs),
        "certify_steps_median": statistics.median(r["certify_steps_mean"] for r in runs),
        "seconds": sum(r["_seconds"] for r in runs),
    }


def print_coverage(rows: list[dict]) -> None:
    o = lambda x: "-" if x is None else str(x)
    print(f"{'model':<22} {'Pr_max':>9} {'W_p':>5} {'covered':>7} {'sat<=eps':>8} {'both<=eps':>9} "
          f"{'eps-opt':>7} {'budget':>6} {'width sat':>9} {'Pr_max':>9} {'cert steps':>10} {'time':>7}")
    for r in rows:
        print(f"{r['name']:<22} {r['optimal']:>9.6f} {r['wp_exact']:>5} {r['covered']:>7} "
              f"{o(r['sat_width_within']):>8} {o(r['widths_within']):>9} {o(r['stated']):>7} "
              f"{r['budget']:>6} {r['sat_width_mean']:>9.4f} {r['pr_max_width_mean']:>9.4f} "
              f"{r['certify_steps_median']:>10.0f} {r['seconds']:>6.1f}s")
    n = sum(r["runs"] for r in rows)
    pct = lambda k: ("-" if any(r[k] is None for r in rows)
                     else f"{sum(r[k] for r in rows)}/{n} ({100 * sum(r[k] for r in rows) / n:.1f}%)")
    print(f"total: {n} runs; W_p exact {pct('wp_exact')}; covered {pct('covered')}; "
          f"Pr(phi) interval <= eps {pct('sat_width_within')}; both <= eps {pct('widths_within')}; "
          f"stated eps-optimal {pct('stated')} (true {pct('stated_true')}); budget stops {pct('budget')}")


def summarise(name: str, runs: list[dict]) -> dict:
    if "coverage" in runs[0]:
        return summarise_coverage(name, runs)
    opt = runs[0]["sat_prob"]["optimal"]
    gaps = [max(0.0, opt - r["sat_prob"]["learned_min"]) for r in runs]
    return {
        "name": name,
        "runs": len(runs),
        "optimal": opt,
        "wp_exact": sum(r["converged_runs"] for r in runs),
        "within": [sum(g <= e for g in gaps) for e in EPSILONS],
        "gap_median": statistics.median(gaps),
        "gap_p90": quantile(gaps, 0.9),
        "gap_max": max(gaps),
        "steps_median": statistics.median(r["transitions"]["median"] for r in runs),
        "seconds": sum(r["_seconds"] for r in runs),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--split", default="held-out", choices=["tune", "held-out", "all"])
    ap.add_argument("--runs", type=int, default=8)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--all", action="store_true", help="include the large models")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--kobuchi", default=str(ROOT / "target" / "release" / "kobuchi"))
    ap.add_argument("--json", help="also write the rows as JSON to this file")
    ap.add_argument("extra", nargs="*", help="options passed on to every validate")
    a = ap.parse_args()
    ms = entries(a.split, a.all)
    with cf.ThreadPoolExecutor(a.jobs) as pool:
        futs = {(m["name"], s): pool.submit(one_run, a.kobuchi, m, a.seed + s, a.extra)
                for m in ms for s in range(a.runs)}
        rows = [summarise(m["name"], [futs[(m["name"], s)].result() for s in range(a.runs)]) for m in ms]
    eps = " ".join(f"<={e:g}" for e in EPSILONS)
    print(f"split {a.split}, {len(ms)} models, {a.runs} runs each, seeds {a.seed}..{a.seed + a.runs - 1}"
          + (f", validate {' '.join(a.extra)}" if a.extra else ""))
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=2) + "\n")
    if rows and "covered" in rows[0]:
        print_coverage(rows)
        return
    print(f"{'model':<22} {'Pr_max':>9} {'W_p exact':>9}  {'optimal ' + eps:>26}  "
          f"{'gap median':>10} {'p90':>9} {'max':>9} {'steps':>8} {'time':>7}")
    for r in rows:
        w = " ".join(f"{x:>6}" for x in r["within"])
        print(f"{r['name']:<22} {r['optimal']:>9.6f} {r['wp_exact']:>5}/{r['runs']:<3}  {w:>26}  "
              f"{r['gap_median']:>10.2e} {r['gap_p90']:>9.2e} {r['gap_max']:>9.2e} "
              f"{r['steps_median']:>8.0f} {r['seconds']:>6.1f}s")
    n = sum(r["runs"] for r in rows)
    tot = [sum(r["within"][i] for r in rows) for i in range(len(EPSILONS))]
    wp = sum(r["wp_exact"] for r in rows)
    print(f"{'total':<22} {'':>9} {wp:>5}/{n:<3}  " + " ".join(f"{x:>6}" for x in tot)
          + "   (" + ", ".join(f"{100 * x / n:.1f}% <= {e:g}" for x, e in zip(tot, EPSILONS))
          + f"; W_p exact {100 * wp / n:.1f}%)")


if __name__ == "__main__":
    sys.exit(main())
