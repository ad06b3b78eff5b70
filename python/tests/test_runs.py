"""Many runs: ``kobuchi.run(config)`` is a pure function giving the per-run figures of
``kobuchi validate`` (its ``--shard`` part records), serially and gathered from Ray
workers (``ray.init(num_cpus=2)``)."""

import json
import pickle

import pytest

import kobuchi
from conftest import MODELS

ROBOT5 = MODELS / "robot5.toml"
RUNS, SEED = 6, 3


@pytest.fixture(scope="module")
def serial_part(cli, tmp_path_factory):
    """The serial validation's per-run records (one shard holding every run)."""
    path = tmp_path_factory.mktemp("part") / "part.json"
    out = cli("validate", ROBOT5, "--runs", RUNS, "--seed", SEED, "--shard", "0/1", "-o", path, parse=False)
    assert out.returncode == 0, out.stderr
    return json.loads(path.read_text())


def configs(model=ROBOT5):
    return [{"model": str(model), "seed": SEED, "run": r, "learner": "shared"} for r in range(RUNS)]


def test_run_is_a_pure_function_and_matches_validate(serial_part):
    got = [kobuchi.run(c) for c in configs()]
    assert [g["metrics"] for g in got] == [r["metrics"] for r in serial_part["results"]]
    assert [g["run"] for g in got] == list(range(RUNS))
    assert kobuchi.run(configs()[2]) == got[2]
    # A pickled Problem in the config gives the same figures.
    p = pickle.loads(pickle.dumps(kobuchi.Problem.load(ROBOT5)))
    assert kobuchi.run({"model": p, "seed": SEED, "run": 1})["metrics"] == got[1]["metrics"]
    with pytest.raises(ValueError, match="unknown config keys"):
        kobuchi.run({"model": str(ROBOT5), "sed": 1})


def test_ray_gathered_runs_equal_the_serial_validate(serial_part):
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        remote = ray.remote(kobuchi.run)
        got = ray.get([remote.remote(c) for c in configs()])
    finally:
        ray.shutdown()
    assert [g["metrics"] for g in got] == [r["metrics"] for r in serial_part["results"]]
