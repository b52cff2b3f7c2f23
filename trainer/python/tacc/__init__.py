"""tacc: the TACC swarm emulator from Python.

The environment (ParallelEnv) runs the same frame engine, TDMA channel and agent nodes as the C++
tools (tacc_channel's virtual nodes, tacc_eval, tacc_trainer); the readers use the C++ readers and
their checks. See trainer/python/README.md.
"""

from tacc.cli import seed_range
from tacc._core import (FormatError, Policy, ci95_half_width, feature_names, feature_names_of,
                        latest_feature_set, observation_size)
from tacc.env import ParallelEnv
from tacc.readers import read_policy, read_record, read_summary, run_cpp_episode

__all__ = [
    "FormatError",
    "ParallelEnv",
    "Policy",
    "ci95_half_width",
    "feature_names",
    "feature_names_of",
    "latest_feature_set",
    "observation_size",
    "read_policy",
    "read_record",
    "read_summary",
    "run_cpp_episode",
    "seed_range",
]
