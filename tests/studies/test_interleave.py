"""Interleaved timing (:mod:`studies.interleave`): order, statistics, stops, known costs."""

import time

import pytest

from studies.interleave import interleave, paired_ratios, spread, summarise


class FakeClock:
    """A clock that advances only when a fake stepper says so: exact, load-free timing."""

    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def test_rounds_rotate_and_every_block_is_timed():
    """Round r starts with variant r mod n (A B C, B C A, C A B, A B C) and each variant runs
    ``block`` steps per round."""
    calls = []
    steppers = {k: (lambda k=k: calls.append(k)) for k in "ABC"}
    got = interleave(steppers, block=2, rounds=4)
    assert "".join(calls[::2]) == "ABC" + "BCA" + "CAB" + "ABC"
    assert calls == [c for c in calls[::2] for _ in range(2)]
    assert all(len(got[k]["wall"]) == 4 and got[k]["round"] == [0, 1, 2, 3] for k in "ABC")


def test_known_costs_under_a_load_drift_recover_the_exact_ratio():
    """Variant costs a = 1 ms, b = 3 ms, c = 0.5 ms per step, all multiplied by a load factor
    f(r) = 1 + r that grows from round to round (a machine getting busier). Per round the
    paired ratio is exactly b/a = 3 and c/a = 0.5, so its median is that and its spread is
    zero, while the s/step spread of a is the load's: median over r = 0..4 of f(r) · 1 ms =
    3 ms, quartiles 2 and 4 ms, extremes 1 and 5 ms."""
    clock = FakeClock()
    cost = {"a": 1e-3, "b": 3e-3, "c": 0.5e-3}
    state = {"round": 0, "n": 0}

    def make(k):
        def step():
            clock.t += cost[k] * (1 + state["round"])
            state["n"] += 1
            if state["n"] % (3 * 4) == 0:  # 3 variants × block 4 steps: the round is over
                state["round"] += 1
        return step

    samples = interleave({k: make(k) for k in cost}, block=4, rounds=5, clock=clock,
                         cpu_clock=clock)
    s = summarise(samples, "a")
    assert s["b"]["ratio"]["median"] == pytest.approx(3.0, rel=1e-12)
    assert s["b"]["ratio"]["max"] - s["b"]["ratio"]["min"] == pytest.approx(0.0, abs=1e-12)
    assert s["c"]["cpu_ratio"]["median"] == pytest.approx(0.5, rel=1e-12)
    assert s["a"]["ratio"]["median"] == pytest.approx(1.0, rel=1e-12)
    sa = s["a"]["s_per_step"]
    assert (sa["median"], sa["q1"], sa["q3"], sa["min"], sa["max"]) == pytest.approx(
        (3e-3, 2e-3, 4e-3, 1e-3, 5e-3), rel=1e-12)


def test_sleeping_variants_recover_the_ratio_in_real_time():
    """Two real steppers sleeping 30 ms and 90 ms a step (``time.sleep``): the median paired
    ratio of wall time per step is 3. A sleep never ends early and overshoots by the scheduler's
    wake-up latency δ (tens of µs idle; 2 ms typical and up to 15 ms at times on this 2-core
    machine at load 5): the ratio is then (90 + δ)/(30 + δ), inside 3 ± 10 % for δ up to
    3.3 ms; the median over 7 rounds stands a few slower wake-ups."""
    samples = interleave({"fast": lambda: time.sleep(30e-3), "slow": lambda: time.sleep(90e-3)},
                         block=1, rounds=7)
    s = summarise(samples, "fast")
    assert s["slow"]["ratio"]["median"] == pytest.approx(3.0, rel=0.1)
    assert s["fast"]["s_per_step"]["min"] >= 30e-3 and s["slow"]["s_per_step"]["min"] >= 90e-3


def test_a_stopping_variant_keeps_its_full_rounds_and_its_status():
    """Variant ``b`` returns 'distorted' at its 7th step (block 3: inside round 2). It keeps
    rounds 0 and 1, drops the partial block, is not stepped again; the ratio uses only rounds
    both variants completed."""
    clock = FakeClock()
    n = {"b": 0}

    def a():
        clock.t += 1.0

    def b():
        n["b"] += 1
        clock.t += 2.0
        return "distorted" if n["b"] == 7 else None

    samples = interleave({"a": a, "b": b}, block=3, rounds=4, clock=clock, cpu_clock=clock)
    assert samples["b"]["round"] == [0, 1] and samples["b"]["status"] == "distorted"
    assert samples["b"]["stopped_round"] == 2 and n["b"] == 7
    assert len(samples["a"]["wall"]) == 4
    assert paired_ratios(samples, "b", "a") == pytest.approx([2.0, 2.0])
    assert summarise(samples, "a")["b"]["rounds"] == 2


def test_spread_of_nothing_is_none_and_bad_sizes_are_refused():
    assert spread([]) is None
    with pytest.raises(ValueError):
        interleave({"a": lambda: None}, block=0, rounds=1)
