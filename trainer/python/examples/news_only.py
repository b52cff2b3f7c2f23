#!/usr/bin/env python3
"""How much of a gate's traffic repeats what it has sent already, and what that buys.

For each scenario and seed: one episode under the gate (a policy file greedy, as tacc_eval runs
it; "event" is the event gate read from the observation: changed_since_send, or the staleness
refresh due), and one under the same gate restricted to news: it transmits only when the agent
has something it has not sent (changed_since_send) and the gate says so; whatever it holds
otherwise is sent by the protocol's safety floor after K rounds, as for every gate. Printed per
gate and scenario, over the seeds: converged episodes, t* (a censored episode counts at its
length, as in the hold-out matrix), B/frame over the episode and from t* on, each mean +- 95% CI
(tacc_eval's: tacc.ci95_half_width). A gate's repeats are its own repair of lost messages before
t*, and after t* its heartbeat beyond the floor's, which is where most of an episode's bytes are.

    PYTHONPATH=build/python /usr/bin/python3 trainer/python/examples/news_only.py \\
        --scenario launch/scenarios/swarm_30uav.json \\
        --gate launch/policies/tacc_general8.pb --seeds 101-110
"""

import argparse
import statistics
import sys

import tacc

CHANGED_SINCE_SEND, REFRESH_PROGRESS = 8, 9  # the same positions in every feature set


def gate_of(spec, news_only=False):
    """(decide(observation) -> 0/1, feature set) for "event" or a policy file; with
    `news_only`, it transmits only what the agent has not sent."""
    if spec == "event":
        decide = lambda o: o[CHANGED_SINCE_SEND] > 0.5 or o[REFRESH_PROGRESS] >= 1.0
        feature_set = tacc.latest_feature_set
    else:
        policy = tacc.read_policy(spec)
        decide, feature_set = policy.decide, policy.feature_set
    if news_only:
        return (lambda o: int(o[CHANGED_SINCE_SEND] > 0.5 and bool(decide(o)))), feature_set
    return (lambda o: int(decide(o))), feature_set


def episode(scenario, seed, decide, feature_set):
    """One episode's figures (tacc.ParallelEnv.episode_figures)."""
    env = tacc.ParallelEnv(scenario, seed=seed, feature_set=feature_set)
    observations, _ = env.reset(seed=seed)
    while env.agents:
        observations, _, _, _, _ = env.step({a: decide(o) for a, o in observations.items()})
    return env.episode_figures()


def measure(scenario, spec, seeds, news_only=False):
    """{"converged": n, "tstar": (mean, ci), "bytes": (mean, ci), "after": (mean, ci)} over
    `seeds`; "after" is B/frame from t* on, over the converged episodes (None if none)."""
    decide, feature_set = gate_of(spec, news_only)
    tstar, per_frame, after = [], [], []
    for seed in seeds:
        f = episode(scenario, seed, decide, feature_set)
        tstar.append(f["convergence_frame"])
        per_frame.append(f["bytes_per_frame"])
        if f["converged"]:
            after.append(f["bytes_after_convergence"] /
                         max(1, f["frames"] - f["convergence_frame"] + 1))
    pair = lambda x: (statistics.mean(x), tacc.ci95_half_width(x)) if x else None
    return {"converged": len(after), "tstar": pair(tstar), "bytes": pair(per_frame),
            "after": pair(after)}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", action="append", required=True,
                        help="a scenario file (repeatable)")
    parser.add_argument("--gate", action="append", required=True,
                        help="event or a policy file (repeatable)")
    parser.add_argument("--seeds", default="1-10", type=tacc.seed_range,
                        help="A-B (default 1-10)")
    args = parser.parse_args(argv)
    seeds = args.seeds
    show = lambda p: "-" if p is None else f"{p[0]:.2f} +- {p[1]:.2f}"
    print("| scenario | gate | converged | t* | B/frame | B/frame from t* |")
    print("|---|---|---|---|---|---|")
    for scenario in args.scenario:
        for spec in args.gate:
            for news_only in (False, True):
                r = measure(scenario, spec, seeds, news_only)
                name = spec + (" (news only)" if news_only else "")
                print(f"| {scenario} | {name} | {r['converged']}/{len(seeds)} | "
                      f"{show(r['tstar'])} | {show(r['bytes'])} | {show(r['after'])} |",
                      flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
