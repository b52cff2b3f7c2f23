#!/usr/bin/env python3
"""Random-action episodes from Python (tacc.ParallelEnv, one step per decision frame, actions
drawn with numpy) against episodes of the C++ in-process environment (trainer::run_gated_episode,
what tacc_eval and tacc_trainer run), side by side, alternating, on the same seeds: with the gate
random:0.5 (the same random actions, no observation computed) and with the shipped policy's gate
(what a C++ learner's environment does per decision: the observation, then the network).

  PYTHONPATH=build/python /usr/bin/python3 trainer/python/benchmarks/env_speed.py \
      --scenario launch/scenarios/swarm_30uav.json --episodes 5
"""

import argparse
import pathlib
import time

import numpy as np

import tacc

ROOT = pathlib.Path(__file__).resolve().parents[3]


def python_episode(env, seed, rng):
    observations, _ = env.reset(seed=seed)
    steps = 0
    while env.agents:
        draws = rng.random(len(env.agents)) < 0.5
        observations = env.step(dict(zip(env.agents, draws)))[0]
        steps += 1
    return steps


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default=str(ROOT / "launch/scenarios/swarm_30uav.json"))
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--first-seed", type=int, default=1)
    parser.add_argument("--policy", default=str(ROOT / "launch/policies/swarm_30uav.pb"))
    args = parser.parse_args()
    env = tacc.ParallelEnv(args.scenario)
    rng = np.random.default_rng(1)
    py_s = random_s = policy_s = 0.0
    frames = steps = 0
    for e in range(args.episodes):
        seed = args.first_seed + e
        t0 = time.perf_counter()
        steps += python_episode(env, seed, rng)
        t1 = time.perf_counter()
        cpp = tacc.run_cpp_episode(args.scenario, seed, "random:0.5")
        t2 = time.perf_counter()
        tacc.run_cpp_episode(args.scenario, seed, f"policy:{args.policy}")
        t3 = time.perf_counter()
        py_s += t1 - t0
        random_s += t2 - t1
        policy_s += t3 - t2
        frames += cpp["frames"]
    print(f"scenario {pathlib.Path(args.scenario).name}: {args.episodes} episodes, "
          f"{frames} frames, {steps} Python steps")
    print(f"python env, random actions  {frames / py_s:8.1f} frames/s  ({py_s:.2f} s)")
    print(f"C++ in process, random:0.5  {frames / random_s:8.1f} frames/s  ({random_s:.2f} s)"
          f"  python/C++ speed {random_s / py_s:.2f}")
    print(f"C++ in process, policy gate {frames / policy_s:8.1f} frames/s  ({policy_s:.2f} s)"
          f"  python/C++ speed {policy_s / py_s:.2f}")


if __name__ == "__main__":
    main()
