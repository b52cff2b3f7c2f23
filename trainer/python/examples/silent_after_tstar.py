#!/usr/bin/env python3
"""How much a gate sends after convergence, against what it would send if it held everything from
its own t* on (only the protocol's safety floor then sends).

For each seed: one episode under the gate (a policy file greedy, as tacc_eval runs it; "event" is
the event gate read from the observation: changed_since_send, or the staleness refresh due),
which gives its t*; then the same seed again with the same actions up to t* and "hold" from
there. Both runs are the same episode up to t*. Printed per gate: the bytes granted on the
channel in frames t* to the end (frames.csv's `bytes`, as eq. 20 and the hold-out matrix count
them) over those frames, pooled over the converged seeds, and the messages the agents decided to
send (or the floor sent) from t* on per frame, for the gate and for the silent continuation. The
hold-out matrix's split at t* (tacc_eval --matrix, matrix.md's second table) gives the first
figure as a mean of the episodes' ratios; this gives the second, a bound of what holding back
after convergence can save.

    PYTHONPATH=build/python /usr/bin/python3 trainer/python/examples/silent_after_tstar.py \\
        --scenario launch/scenarios/holdout/h_sar_10uav_20tasks.json \\
        --gate launch/policies/tacc_general7.pb --gate event --seeds 1-10
"""

import argparse
import csv
import io
import sys

import tacc

CHANGED_SINCE_SEND, REFRESH_PROGRESS = 8, 9  # the same positions in every feature set


def gate_of(spec):
    """(decide(observation) -> 0/1, feature set) for "event" or a policy file."""
    if spec == "event":
        return (lambda o: int(o[CHANGED_SINCE_SEND] > 0.5 or o[REFRESH_PROGRESS] >= 1.0),
                tacc.latest_feature_set)
    policy = tacc.read_policy(spec)
    return (lambda o: int(policy.decide(o))), policy.feature_set


def episode(scenario, seed, decide, feature_set, count_from=None, hold=False):
    """Runs one episode; returns (figures, bytes, messages): the bytes granted in frames
    `count_from` to the end and the messages sent from decisions at those frames (None: nothing
    counted). With `hold`, every decision from `count_from` on is "hold"."""
    env = tacc.ParallelEnv(scenario, seed=seed, feature_set=feature_set, frames_csv=True)
    observations, _ = env.reset(seed=seed)
    messages = 0
    while env.agents:
        frame = env.frame
        counted = count_from is not None and frame >= count_from
        actions = {a: 0 if counted and hold else decide(o) for a, o in observations.items()}
        observations, _, _, _, infos = env.step(actions)
        if counted:
            messages += sum(1 for a in actions if infos[a]["sent_bytes"])
    granted = 0
    if count_from is not None:
        granted = sum(int(row["bytes"]) for row in csv.DictReader(io.StringIO(env.frames_csv()))
                      if int(row["frame"]) >= count_from)
    return env.episode_figures(), granted, messages


def measure(scenario, spec, seeds):
    """({"gate": (B/frame, messages/frame), "silent": (...)} from t* on over the converged seeds,
    the number of those seeds); (None, 0) when none converged."""
    decide, feature_set = gate_of(spec)
    totals = {"gate": [0, 0], "silent": [0, 0]}
    frames = converged = 0
    for seed in seeds:
        figures, _, _ = episode(scenario, seed, decide, feature_set)
        if not figures["converged"]:
            continue  # no frame after t*
        t = figures["convergence_frame"]
        for name, hold in (("gate", False), ("silent", True)):
            _, sent_bytes, messages = episode(scenario, seed, decide, feature_set, t, hold)
            totals[name][0] += sent_bytes
            totals[name][1] += messages
        frames += figures["frames"] - t + 1
        converged += 1
    if not frames:
        return None, 0
    return {k: (b / frames, m / frames) for k, (b, m) in totals.items()}, converged


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", required=True, help="a scenario file")
    parser.add_argument("--gate", action="append", required=True,
                        help="event or a policy file (repeatable)")
    parser.add_argument("--seeds", default="1-10", type=tacc.seed_range,
                        help="A-B (default 1-10)")
    args = parser.parse_args(argv)
    for spec in args.gate:
        result, converged = measure(args.scenario, spec, args.seeds)
        if result is None:
            print(f"{spec}: no seed converged, nothing after t*")
            continue
        g, s = result["gate"], result["silent"]
        print(f"{spec}: from t* on ({converged} converged seeds) {g[0]:.1f} B/frame, "
              f"{g[1]:.2f} messages/frame; holding everything from t*: {s[0]:.1f} B/frame, "
              f"{s[1]:.2f} messages/frame")
    return 0


if __name__ == "__main__":
    sys.exit(main())
