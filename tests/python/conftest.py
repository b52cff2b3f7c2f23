"""Shared fixtures of the Python package's tests (run by CTest: tests/CMakeLists.txt sets
PYTHONPATH to build/python, TACC_SOURCE_DIR and TACC_BIN_DIR)."""

import os
import pathlib
import subprocess

import pytest

SOURCE = pathlib.Path(os.environ.get("TACC_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
BIN = pathlib.Path(os.environ.get("TACC_BIN_DIR", SOURCE / "build" / "bin"))
SWARM = SOURCE / "launch" / "scenarios" / "swarm_30uav.json"
SWARM_POLICY = SOURCE / "launch" / "policies" / "swarm_30uav.pb"
SAR = SOURCE / "launch" / "scenarios" / "sar_10uav_20tasks.json"
SEED = 3


def run_tool(*args):
    """Runs a tool of build/bin; returns its CompletedProcess (fails the test on a non-zero exit)."""
    done = subprocess.run([str(BIN / args[0]), *map(str, args[1:])], capture_output=True,
                          text=True, check=False)
    assert done.returncode == 0, f"{args[0]} failed ({done.returncode}): {done.stderr}"
    return done


@pytest.fixture(scope="session")
def channel_run(tmp_path_factory):
    """tacc_channel's episode of swarm_30uav (seed 3, every node virtual) under the shipped
    policy, greedy: the run directory."""
    out = tmp_path_factory.mktemp("channel")
    run_tool("tacc_channel", "--scenario", SWARM, "--nodes", "virtual", "--gate",
             f"policy:{SWARM_POLICY}", "--greedy", "--seed", SEED, "--out", out, "--quiet")
    return out


@pytest.fixture(scope="session")
def eval_run(tmp_path_factory):
    """tacc_eval of the shipped policy, greedy, on seed 3 alone: the output directory."""
    out = tmp_path_factory.mktemp("eval")
    run_tool("tacc_eval", "--scenario", SWARM, "--gate", f"policy:{SWARM_POLICY}", "--greedy",
             "--seeds", f"{SEED}-{SEED}", "--out", out, "--threads", 1)
    return out
