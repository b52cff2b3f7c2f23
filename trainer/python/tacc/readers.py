"""Readers of the files the C++ tools write: record.pb, policy files, summary.json."""

import json
import os

from tacc import _core


def read_record(path):
    """record.pb as columns: {"header": dict, "frames", "uplinks", "grants", "deliveries": dicts
    of numpy arrays (one entry per row; uplinks' "bundle" and "path" are lists of arrays)}.

    The C++ reader checks every entry's length, seal (checksum) and values (the replay's checks);
    a bad file raises tacc.FormatError naming the entry and the field, a missing one
    FileNotFoundError."""
    return _core.read_record(os.fspath(path))


def read_policy(path):
    """A policy file (tacc_trainer's, launch/policies/*.pb) as a tacc.Policy, checked as the C++
    agents check it (size, format, shapes, value ranges, checksum)."""
    return _core.Policy.load(os.fspath(path))


def read_summary(path):
    """summary.json of tacc_channel, tacc_replay, tacc_eval or tacc_allocate as a dict, with
    "kind" added: "run" (tacc_channel/tacc_replay), "eval" (tacc_eval) or "allocation"."""
    path = os.fspath(path)
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except UnicodeDecodeError as e:
        raise _core.FormatError(f"{path}: not UTF-8 text: {e}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise _core.FormatError(f"{path}: not JSON: {e}") from None
    if not isinstance(data, dict):
        raise _core.FormatError(f"{path}: not a summary (a JSON object expected)")
    if "first_seed" in data and isinstance(data.get("conflict_ratio"), dict):
        data["kind"] = "eval"
    elif isinstance(data.get("metrics"), dict) and "channel" in data:
        data["kind"] = "run"
    elif isinstance(data.get("metrics"), dict):
        data["kind"] = "allocation"
    else:
        raise _core.FormatError(
            f"{path}: not a summary of a tacc tool (neither the metrics of a run nor the "
            "estimates of an evaluation)")
    return data


def run_cpp_episode(scenario, seed, gate="always", greedy=False):
    """One episode of the C++ in-process environment (what tacc_eval and tacc_trainer run) under
    a gate spec (always, acbba, event, news, random:P, policy:FILE): its figures as a dict."""
    return _core.run_cpp_episode(_core.ScenarioFile.load(os.fspath(scenario)), seed, gate, greedy)
