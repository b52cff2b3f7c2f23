"""The examples of trainer/python/examples that need nothing beyond the package."""

import importlib.util

import pytest

import tacc

from conftest import SAR, SOURCE

GENERAL = SOURCE / "launch" / "policies" / "tacc_general8.pb"


def load_example(name):
    spec = importlib.util.spec_from_file_location(
        name, SOURCE / "trainer" / "python" / "examples" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_holding_everything_after_tstar_sends_only_the_floor():
    example = load_example("silent_after_tstar")
    for spec in ("event", str(GENERAL)):
        decide, feature_set = example.gate_of(spec)
        figures, _, _ = example.episode(SAR, 3, decide, feature_set)
        assert figures["converged"]
        t = figures["convergence_frame"]
        # Counting from t*, the gate's own run sends what the episode's split says it does.
        _, own, own_messages = example.episode(SAR, 3, decide, feature_set, t)
        assert own == figures["bytes_after_convergence"] > 0
        # Holding from t* is the same episode up to t*: the same t*, fewer bytes after it, and
        # still some (the safety floor's messages).
        held, silent, silent_messages = example.episode(SAR, 3, decide, feature_set, t, hold=True)
        assert held["convergence_frame"] == t
        assert held["bytes_before_convergence"] == figures["bytes_before_convergence"]
        assert 0 < silent < own and 0 < silent_messages < own_messages
    result, converged = example.measure(SAR, "event", range(3, 5))
    assert converged == 2 and result["silent"][0] < result["gate"][0]


def test_bad_seeds_are_refused():
    example = load_example("silent_after_tstar")
    with pytest.raises(SystemExit) as e:
        example.main(["--scenario", str(SAR), "--gate", "event", "--seeds", "5-2"])
    assert e.value.code == 2


def test_news_only_drops_the_repeats_and_keeps_the_news():
    example = load_example("news_only")
    # The event gate restricted to news is its rule without the staleness refresh: here the
    # same t*, fewer bytes after it (the floor sends the refreshes, after K rounds held), but
    # some (the floor is never switched off).
    full = example.measure(SAR, "event", range(3, 5))
    news = example.measure(SAR, "event", range(3, 5), news_only=True)
    assert full["converged"] == 2 and news["converged"] == 2
    assert news["tstar"] == full["tstar"]
    assert 0 < news["after"][0] < full["after"][0]
    # ... which is the C++ news gate (--gate news), episode for episode.
    decide, feature_set = example.gate_of("event", news_only=True)
    for seed in (3, 4):
        python_side = example.episode(SAR, seed, decide, feature_set)
        cpp_side = tacc.run_cpp_episode(SAR, seed, "news")
        for key in ("convergence_frame", "bytes_per_frame", "bytes_after_convergence"):
            assert python_side[key] == cpp_side[key], key
    # A policy file runs both ways too, and its news-only run never sends more after t*.
    gate = example.measure(SAR, str(GENERAL), range(3, 4))
    gate_news = example.measure(SAR, str(GENERAL), range(3, 4), news_only=True)
    assert gate["converged"] == 1 and gate_news["converged"] == 1
    assert 0 < gate_news["after"][0] <= gate["after"][0]
    with pytest.raises(SystemExit) as e:
        example.main(["--scenario", str(SAR), "--gate", "event", "--seeds", "x"])
    assert e.value.code == 2


def test_the_ci_is_tacc_evals():
    # Student t at 4 degrees of freedom (2.776) x sd / sqrt(5); none for fewer than 2 values.
    x = [30.0, 31.0, 35.0, 29.0, 40.0]
    mean = sum(x) / 5
    sd = (sum((v - mean) ** 2 for v in x) / 4) ** 0.5
    assert tacc.ci95_half_width(x) == pytest.approx(2.776 * sd / 5 ** 0.5, rel=1e-12)
    assert tacc.ci95_half_width([3.0]) == 0.0


def test_seed_ranges_read_as_the_tools_read_them():
    import argparse
    assert tacc.seed_range("3-5") == range(3, 6)
    assert tacc.seed_range("0-0") == range(0, 1)
    for bad in ("5-2", "x", "1-", "-1-3", "1-2-3"):
        with pytest.raises(argparse.ArgumentTypeError):
            tacc.seed_range(bad)
