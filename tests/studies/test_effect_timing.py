"""The effect-cost benchmark (:mod:`studies.effect_timing`) on a stand-in engine with known
per-step costs, its cache, and the study's report built from it."""

import json
import time
from types import SimpleNamespace

import pytest

from studies import effect_timing as et
from studies.base import report_study, run_study
from studies.effect_cost import EffectCost

FAKE = "tests.studies.fake_engine:run_converging"
UNIT = 10e-3  # s


class Clock:
    """A clock that only the stand-in engine advances: timing free of machine load."""

    t = 0.0

    def __call__(self):
        return self.t


class CostEngine:
    """Stand-in adapter: a step costs ``UNIT × (1 + effects on)`` on ``clock`` (None: sleeps
    it) and advances t by ``dt``; ``stop_at``: the step that returns 'distorted'."""

    def __init__(self, scene, method, clock=None, dt=1.0, stop_at=None):
        self.cost = UNIT * (1 + len(scene.effects_for(method)))
        self.clock = clock
        self.t, self.steps, self.dt, self.stop_at = 0.0, 0, dt, stop_at
        self.sim = SimpleNamespace(n=100, threads=1)

    def step(self):
        if self.clock is None:
            time.sleep(self.cost)
        else:
            self.clock.t += self.cost
        self.t += self.dt
        self.steps += 1
        return "distorted" if self.steps == self.stop_at else None


def test_variants_are_the_study_cases():
    """All on, then each effect of the method off in turn, with what needs it."""
    st = EffectCost()
    base = st.scenes("quick")["sph"]
    got = et.variants(base, "sph")
    assert got[0] == ("all on", base)
    assert [lab for lab, _ in got[1:]] == [f"no {n}" for n in base.effects_for("sph")]
    noplast = dict(got)["no plasticity"]
    assert "failure" not in noplast.effects_for("sph")
    assert [(c.label, c.scene.hash) for c in st.cases("quick") if c.method == "sph"] == [
        (lab, s.hash) for lab, s in got]


def test_measure_recovers_the_known_cost_ratios():
    """SPH quick baseline, n effects (eight: plasticity, failure, friction, elastic tool,
    artificial viscosity, conservative smoothing, particle shifting, mass scaling): the
    stand-in step of a variant with k effects on costs (1 + k) × 10 ms, so all on costs
    (1 + n) × 10 ms, 'no plasticity' (plasticity and failure off) (n − 1) × 10 ms (ratio
    (n − 1)/(n + 1) exactly), any other 'no X' n × 10 ms (n/(n + 1)). One step reaches the
    start time (dt = 1 s); blocks of 2 steps, 3 rounds."""
    scene = EffectCost().scenes("quick")["sph"]
    n = len(scene.effects_for("sph"))
    assert n == 8
    clock = Clock()
    got = et.measure(scene, "sph", block=2, rounds=3, start_t0=0.5, warmup=0,
                     build=lambda s, m: CostEngine(s, m, clock), clock=clock, cpu_clock=clock)
    v = got["variants"]
    assert v["no plasticity"]["ratio"]["median"] == pytest.approx((n - 1) / (n + 1), rel=1e-12)
    assert v["no friction"]["cpu_ratio"]["median"] == pytest.approx(n / (n + 1), rel=1e-12)
    assert v["all on"]["s_per_step"]["median"] == pytest.approx((n + 1) * UNIT, rel=1e-12)
    assert all(r["rounds"] == 3 and r["advance_steps"] == 1 and r["status"] is None
               for r in v.values())
    assert len(got["load_start"]) == 3 and len(got["load_end"]) == 3


def test_a_variant_that_stops_before_timing_is_reported_not_timed():
    """A stand-in that returns 'distorted' on its first step never reaches the start time:
    it is listed with its status and no rounds; the others are timed."""
    scene = EffectCost().scenes("quick")["sph"]

    clock = Clock()

    def build(s, m):
        return CostEngine(s, m, clock, stop_at=1 if "friction" not in s.effects_for(m) else None)

    got = et.measure(scene, "sph", block=1, rounds=2, start_t0=0.5, warmup=0, build=build,
                     only=("friction", "elastic_tool"), clock=clock, cpu_clock=clock)
    v = got["variants"]
    assert list(v) == ["all on", "no friction", "no elastic_tool"]
    assert v["no friction"]["status"] == "distorted" and v["no friction"]["rounds"] == 0
    assert v["no elastic_tool"]["rounds"] == 2


def test_study_stores_the_timing_once_and_reports_it(tmp_path):
    """effect_cost: cases from the stand-in runner, the timing from the stand-in benchmark,
    stored once in the cache (a second study run and --report-only time nothing), the report
    table carries the median and the quartiles of every variant."""
    calls = []

    def fake_measure(scene, method, **params):
        calls.append(method)
        return et.measure(scene, method, **{**params, "block": 1, "rounds": 2, "warmup": 0},
                          build=lambda s, m: CostEngine(s, m))  # real sleeps, real clocks

    st = EffectCost(measure_fn=fake_measure)
    root, reports = tmp_path / "cache", tmp_path / "reports"
    head = run_study(st, "quick", root=root, reports=reports, run_fn=FAKE)
    assert calls == ["sph", "fem"]
    assert head["sph"]["wall_ms_per_step_all_on"] >= 80.0  # 7 effects on: 8 × 10 ms slept
    stored = et.read(root, st.scenes("quick"), "quick")
    assert stored["params"] == et.LEVELS["quick"]
    assert set(stored["methods"]) == {"sph", "fem"}
    run_study(st, "quick", root=root, reports=reports, run_fn=FAKE)
    report_study(st, "quick", root=root, reports=reports)
    assert calls == ["sph", "fem"]
    csv = (reports / "effect_cost" / "effect_cost.csv").read_text().splitlines()
    assert csv[0].startswith("method,case,run status,CPU ms / step,Δ CPU %,Δ CPU IQR %,"
                             "wall ms / step,Δ wall %,Δ wall IQR %")
    assert len(csv) == 1 + len(st.cases("quick"))
    readme = (reports / "effect_cost" / "README.md").read_text()
    assert "load average" in readme and "interleaved" in readme
    json.dumps(stored)  # plain JSON


def test_report_without_timing_says_so(tmp_path):
    st = EffectCost()
    root, reports = tmp_path / "cache", tmp_path / "reports"
    report_study(st, "quick", root=root, reports=reports)
    assert "No per-step timing in the cache" in (reports / "effect_cost" / "README.md").read_text()


def test_runs_that_stopped_are_marked_with_their_reason(tmp_path):
    """A failed SPH case and a distorted FE case: their Fc is marked 'until <status>' and the
    report says why each stopped (the error; the inverted cell and its time)."""
    from studies.base import Report

    st = EffectCost()
    cases = {(c.method, c.label): c for c in st.cases("quick")}
    ok = {"status": "complete", "steady": {"Fc": 100e3}, "steps": 10, "wall_time_s": 1.0}
    done = {cases["sph", "all on"]: ok, cases["fem", "all on"]: ok,
            cases["sph", "no plasticity"]: {"status": "failed", "steady": {"Fc": 1124e3},
                                            "error": "particle speed 255 m/s exceeds 20 V"},
            cases["fem", "no plasticity"]: {"status": "distorted", "steady": None,
                                            "distortion": {"time": 56.2e-6, "step": 10848,
                                                           "cell": 1134, "det_J": -1.6e-14}}}
    rep = Report(tmp_path / "r", "t")
    st.write(rep, done, tmp_path / "cache", "quick")
    text = "\n".join(rep.lines)
    assert "sph / no plasticity: failed — particle speed 255 m/s exceeds 20 V" in text
    assert "fem / no plasticity: distorted at t = 56.2 µs (step 10848, cell 1134" in text
    row = next(r for r in rep.lines if r.startswith("| sph | no plasticity |"))
    assert "1124 (until failed)" in row and "| 1024 |" in row  # ΔFc = 1024 %
