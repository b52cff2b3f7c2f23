"""tacc.read_record, read_policy, read_summary: the C++ readers and their checks from Python."""

import numpy as np
import pytest

import tacc
from conftest import SWARM_POLICY


def frames_csv_columns(path):
    lines = path.read_text().splitlines()
    names = lines[0].split(",")
    rows = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    return {n: rows[:, i] for i, n in enumerate(names)}


def test_read_record_matches_frames_csv(channel_run):
    record = tacc.read_record(channel_run / "record.pb")
    header = record["header"]
    assert header["agents"] == 30 and header["sealed"] and header["clock"] == "virtual"
    csv = frames_csv_columns(channel_run / "frames.csv")
    frames = record["frames"]
    assert len(frames["frame"]) == header["frames"] == len(csv["frame"])
    assert np.array_equal(frames["frame"], np.arange(1, header["frames"] + 1))
    # Per frame: the grants' bytes and slots, the deliveries, the senders.
    bytes_per_frame = np.bincount(record["grants"]["frame"], weights=record["grants"]["bytes"],
                                  minlength=header["frames"] + 1)[1:]
    assert np.array_equal(bytes_per_frame, csv["bytes"])
    slots = np.bincount(record["grants"]["frame"], weights=record["grants"]["num_slots"],
                        minlength=header["frames"] + 1)[1:]
    assert np.array_equal(slots, csv["slots_used"])
    deliveries = np.bincount(record["deliveries"]["frame"], minlength=header["frames"] + 1)[1:]
    assert np.array_equal(deliveries, csv["deliveries"])
    up = record["uplinks"]
    assert len(up["bundle"]) == len(up["node"]) == 30 * header["frames"]
    assert np.all(up["message_bytes"][~up["transmit"]] == 0)


def test_bad_records_raise_naming_what_is_wrong(channel_run, tmp_path):
    good = (channel_run / "record.pb").read_bytes()
    with pytest.raises(FileNotFoundError, match="missing.pb"):
        tacc.read_record(tmp_path / "missing.pb")
    flipped = bytearray(good)
    flipped[len(good) // 2] ^= 0x40
    (tmp_path / "flipped.pb").write_bytes(bytes(flipped))
    with pytest.raises(tacc.FormatError, match=r"flipped.pb.*frame \d+"):
        tacc.read_record(tmp_path / "flipped.pb")
    (tmp_path / "cut.pb").write_bytes(good[: len(good) - 7])
    with pytest.raises(tacc.FormatError, match="cut.pb"):
        tacc.read_record(tmp_path / "cut.pb")
    (tmp_path / "junk.pb").write_bytes(b"not a record at all")
    with pytest.raises(tacc.FormatError, match="junk.pb"):
        tacc.read_record(tmp_path / "junk.pb")
    assert issubclass(tacc.FormatError, ValueError)


def test_policy_decides_as_the_cpp_gate_and_round_trips(tmp_path):
    policy = tacc.read_policy(SWARM_POLICY)
    rng = np.random.default_rng(5)
    batch = rng.random((64, tacc.observation_size))
    p = policy.probability(batch)
    assert p.shape == (64,) and np.all((p > 0) & (p < 1))
    assert np.array_equal(policy.decide(batch), p >= 0.5)
    assert policy.decide(batch[3]) == bool(p[3] >= 0.5)
    with pytest.raises(ValueError, match="shape"):
        policy.probability(np.zeros(tacc.observation_size + 1))
    # weights(l) and biases(l) are the network the C++ gate runs (its inference is in single
    # precision): the same probabilities from numpy.
    x = (batch - policy.mean()) * policy.inv_std()
    for l in range(policy.layers):
        x = np.tanh(x @ policy.weights(l).T + policy.biases(l))
    logit = x @ policy.weights(policy.layers).T[:, 0] + policy.biases(policy.layers)[0]
    assert np.allclose(1 / (1 + np.exp(-logit)), p, rtol=0, atol=1e-5)
    # A policy made in Python, written, and read back through the C++ checks.
    made = tacc.Policy.initial(hidden=8, layers=1, seed=4)
    w, b = made.weights(0), made.biases(0)
    assert w.shape == (8, tacc.observation_size) and b.shape == (8,)
    made.set_layer(0, w * 2, b + 0.5)
    made.set_layer(1, made.weights(1) + 1.0, made.biases(1))
    made.save(tmp_path / "made.pb")
    again = tacc.read_policy(tmp_path / "made.pb")
    assert np.array_equal(again.probability(batch), made.probability(batch))
    with pytest.raises(ValueError, match="expected weights"):
        made.set_layer(0, w[:, :3], b)
    with pytest.raises(ValueError, match="finite"):
        made.set_layer(0, w * np.inf, b)


def test_bad_policies_raise(tmp_path):
    with pytest.raises(FileNotFoundError, match="none.pb"):
        tacc.read_policy(tmp_path / "none.pb")
    good = SWARM_POLICY.read_bytes()
    broken = bytearray(good)
    broken[len(good) // 3] ^= 0x01
    (tmp_path / "broken.pb").write_bytes(bytes(broken))
    with pytest.raises(ValueError, match="broken.pb"):
        tacc.read_policy(tmp_path / "broken.pb")


def test_read_summary(channel_run, eval_run, tmp_path):
    run = tacc.read_summary(channel_run / "summary.json")
    assert run["kind"] == "run" and run["clock"] == "virtual"
    assert tacc.read_summary(eval_run / "summary.json")["kind"] == "eval"
    (tmp_path / "list.json").write_text("[1, 2]")
    with pytest.raises(tacc.FormatError, match="list.json.*JSON object"):
        tacc.read_summary(tmp_path / "list.json")
    (tmp_path / "half.json").write_text('{"metrics": ')
    with pytest.raises(tacc.FormatError, match="half.json: not JSON"):
        tacc.read_summary(tmp_path / "half.json")
    (tmp_path / "other.json").write_text('{"name": "x"}')
    with pytest.raises(tacc.FormatError, match="other.json: not a summary"):
        tacc.read_summary(tmp_path / "other.json")
    with pytest.raises(FileNotFoundError):
        tacc.read_summary(tmp_path / "absent.json")
