"""tacc.ParallelEnv against the C++ tools: the same frame engine, byte for byte."""

import csv
import io

import numpy as np
import pytest

import tacc
from conftest import SAR, SEED, SOURCE, SWARM, SWARM_POLICY, run_tool


def drive(env, choose, seed):
    """One episode; choose(agent, observation) -> action. Returns the trajectory."""
    observations, infos = env.reset(seed=seed)
    trajectory = []
    while env.agents:
        assert set(observations) == set(env.agents)
        actions = {a: choose(a, o) for a, o in observations.items()}
        step = env.step(actions)
        trajectory.append((env.frame, {a: o.copy() for a, o in observations.items()}, actions,
                           step[1]["uav_0"], step[4]["uav_0"]["bytes"]))
        observations = step[0]
    return trajectory


def test_policy_episode_reproduces_the_cpp_tools_byte_for_byte(channel_run, eval_run):
    policy = tacc.read_policy(SWARM_POLICY)
    assert policy.feature_set == 1  # the shipped file predates feature set 2
    env = tacc.ParallelEnv(SWARM, seed=SEED, frames_csv=True, feature_set=policy.feature_set)
    drive(env, lambda a, o: policy.decide(o), SEED)
    # tacc_channel's frames.csv (virtual nodes, the same policy, greedy).
    assert env.frames_csv() == (channel_run / "frames.csv").read_text()
    # tacc_eval's episode of the same seed: its figures are the one episode's.
    figures = env.episode_figures()
    summary = tacc.read_summary(eval_run / "summary.json")
    assert summary["kind"] == "eval" and summary["episodes"] == 1
    assert figures["conflict_ratio"] == summary["conflict_ratio"]["mean"]
    assert figures["bytes_per_frame"] == summary["overhead_bytes_per_frame"]["mean"]
    assert figures["convergence_frame"] == summary["convergence_frames"]["mean"]
    assert figures["total_reward"] == summary["total_reward"]["mean"]
    assert figures["mean_conflict_ratio"] == summary["mean_conflict_ratio"]["mean"]
    # eq. 20's bytes split at t*: frames.csv's bytes of frames 1 to t* - 1, and of t* on.
    rows = list(csv.DictReader(io.StringIO(env.frames_csv())))
    t = figures["convergence_frame"]
    assert figures["bytes_before_convergence"] == sum(
        int(r["bytes"]) for r in rows if int(r["frame"]) < t)
    assert figures["bytes_after_convergence"] == sum(
        int(r["bytes"]) for r in rows if int(r["frame"]) >= t) > 0
    # And the C++ in-process episode through the binding.
    cpp = tacc.run_cpp_episode(SWARM, SEED, f"policy:{SWARM_POLICY}", greedy=True)
    assert cpp == figures


def test_an_ensemble_with_the_news_fits_rule_reproduces_the_cpp_tools_byte_for_byte(tmp_path):
    """The default general gate (an ensemble of three networks with the news-fits rule) driven
    from Python as tacc_channel and tacc_eval deploy it, on a lossy 30-UAV variant."""
    general = SOURCE / "launch" / "policies" / "tacc_general.pb"
    lossy = SOURCE / "launch" / "scenarios" / "holdout" / "h_30uav_lossy.json"
    policy = tacc.read_policy(general)
    assert policy.news_fits and policy.ensemble_size == 3
    env = tacc.ParallelEnv(lossy, seed=5, frames_csv=True, feature_set=policy.feature_set,
                           news_fits=policy.news_fits)
    asked = drive(env, lambda a, o: policy.decide(o), 5)
    run_tool("tacc_channel", "--scenario", lossy, "--nodes", "virtual", "--gate",
             f"policy:{general}", "--greedy", "--seed", 5, "--out", tmp_path, "--quiet")
    assert env.frames_csv() == (tmp_path / "frames.csv").read_text()
    cpp = tacc.run_cpp_episode(lossy, 5, f"policy:{general}", greedy=True)
    assert env.episode_figures() == cpp
    # Without the rule every pending send is asked for: more decisions, another episode.
    plain = tacc.ParallelEnv(lossy, seed=5, feature_set=policy.feature_set)
    asked_all = drive(plain, lambda a, o: policy.decide(o), 5)
    assert sum(len(s[2]) for s in asked_all) > sum(len(s[2]) for s in asked)
    assert plain.episode_figures() != cpp


def test_transmitting_at_every_decision_is_the_cpp_always_gate():
    env = tacc.ParallelEnv(SAR, seed=4)
    drive(env, lambda a, o: True, 4)
    assert env.episode_figures() == tacc.run_cpp_episode(SAR, 4, "always")
    assert env.episode_figures() != tacc.run_cpp_episode(SAR, 4, "event")


def test_reset_with_the_same_seed_reproduces_the_episode():
    env = tacc.ParallelEnv(SAR, frames=80)
    rng = np.random.default_rng(11)
    draws = rng.random(100000)
    state = {"k": 0}

    def coin(agent, observation):
        state["k"] += 1
        return bool(draws[state["k"]] < 0.5)

    first = drive(env, coin, 7)
    state["k"] = 0
    second = drive(env, coin, 7)
    assert len(first) == len(second) > 10
    for a, b in zip(first, second):
        assert a[0] == b[0] and a[2] == b[2] and a[3] == b[3] and a[4] == b[4]
        assert a[1].keys() == b[1].keys()
        assert all(np.array_equal(a[1][k], b[1][k]) for k in a[1])
    state["k"] = 0
    other = drive(env, coin, 8)
    assert [t[3] for t in other] != [t[3] for t in first]


def test_the_parallel_api_shape():
    env = tacc.ParallelEnv(SAR, seed=2, frames=40)
    assert env.possible_agents == [f"uav_{i}" for i in range(10)]
    space = env.observation_space("uav_3")
    assert space["shape"] == (tacc.observation_size,)
    assert space["features"] == list(tacc.feature_names)  # the latest set by default
    assert space["feature_set"] == tacc.latest_feature_set == 3
    assert space["features"][3] == "reception_share"
    old = tacc.ParallelEnv(SAR, feature_set=1).observation_space("uav_0")
    assert old["features"] == tacc.feature_names_of(1) != tacc.feature_names_of(2)
    assert tacc.feature_names_of(2)[3] == "staleness"
    with pytest.raises(ValueError, match="feature_set: must be 1 to 3, got 4"):
        tacc.ParallelEnv(SAR, feature_set=4)
    assert len(tacc.feature_names) == tacc.observation_size
    assert env.action_space("uav_3")["n"] == 2
    with pytest.raises(KeyError, match="unknown agent"):
        env.observation_space("uav_10")
    with pytest.raises(ValueError, match="reset"):
        env.step({})
    observations, infos = env.reset()
    assert env.agents and set(observations) == set(env.agents)
    assert set(infos) == set(env.possible_agents)
    for o in observations.values():
        assert o.shape == (tacc.observation_size,) and o.dtype == np.float64
        assert np.all((o >= 0) & (o <= 1))
    with pytest.raises(ValueError, match="missing"):
        env.step({})
    decided_frames = set()
    while env.agents:
        decided_frames.add(env.frame)
        observations, rewards, terminations, truncations, infos = env.step(
            {a: 1 for a in env.agents})
        assert set(rewards) == set(env.possible_agents)
        assert not any(terminations.values())
        info = infos["uav_0"]
        assert {"conflicts", "bytes", "slots", "deliveries", "sent_bytes", "forced"} <= set(info)
        assert info["frames"][0] <= info["frames"][1]
    assert all(truncations.values()) and env.agents == []
    assert max(decided_frames) <= 40
    with pytest.raises(ValueError, match="over"):
        env.step({})
    with pytest.raises(ValueError, match="frames_csv"):
        env.frames_csv()


def test_bad_scenarios_raise(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.json"):
        tacc.ParallelEnv(tmp_path / "nope.json")
    bad = tmp_path / "bad.json"
    bad.write_text('{"agents": 3}')
    with pytest.raises(ValueError, match="bad.json"):
        tacc.ParallelEnv(bad)
    with pytest.raises(ValueError, match="reward"):
        tacc.ParallelEnv(SAR, reward="nope").reset()
