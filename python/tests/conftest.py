"""Shared fixtures: the repository, its models and the release CLI to compare with."""

import csv
import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
MODELS = REPO / "models"
TOML_MODELS = sorted(MODELS.glob("*.toml"))
ROVER = MODELS / "prism" / "rover.nm"
ROVER_OPTS = {"spec": 'F "sample" & G !"crater"', "k": 6}
ROVER_ARGS = ["--spec", ROVER_OPTS["spec"], "-k", "6"]


def _find_cli():
    env = os.environ.get("KOBUCHI_BIN")
    if env:
        return Path(env)
    dirs = [os.environ.get("CARGO_TARGET_DIR"), str(REPO / "target")]
    for d in dirs:
        if d and (Path(d) / "release" / "kobuchi").is_file():
            return Path(d) / "release" / "kobuchi"
    if shutil.which("cargo"):
        subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=REPO, check=True)
        for d in dirs:
            if d and (Path(d) / "release" / "kobuchi").is_file():
                return Path(d) / "release" / "kobuchi"
    return None


@pytest.fixture(scope="session")
def cli():
    """Runs the release CLI and returns its JSON output (parsed)."""
    exe = _find_cli()
    if exe is None:
        pytest.skip("skipped: no kobuchi release binary and no cargo to build it (set KOBUCHI_BIN)")

    def run(*args, parse=True):
        out = subprocess.run([str(exe), *map(str, args)], cwd=REPO, capture_output=True, text=True)
        if not parse:
            return out
        assert out.returncode == 0, out.stderr
        return json.loads(out.stdout)

    return run


def write_memoryless_csv(path, problem, act):
    """A memoryless CSV policy (`state,action`): action index `act[s]` per model state."""
    names, actions = problem.state_names(), problem.action_names()
    with open(path, "w", newline="") as f:
        w = csv.writer(f, quoting=csv.QUOTE_ALL)
        w.writerow(["state", "action"])
        for s, a in enumerate(act):
            w.writerow([names[s], actions[a]])
