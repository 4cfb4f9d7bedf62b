"""``python -m benchmarks NAME [OPTIONS]``: the dispatcher hands a benchmark only its own
options (``fem`` used to parse the whole argv and fail), and every benchmark's ``--json`` prints
exactly one JSON object — run for real at tiny sizes."""

import json
import subprocess
import sys

import pytest

from benchmarks import __main__ as bench
from tests.cli.console import ROOT


def _bench(*args):
    r = subprocess.run([sys.executable, "-m", "benchmarks", *args], capture_output=True,
                       text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)  # the whole stdout is one JSON object


def test_dispatcher_refuses_unknown_names_and_options_for_all(capsys):
    assert bench.main(["nope"]) == 2
    assert "unknown benchmark 'nope'" in capsys.readouterr().err
    assert bench.main(["all", "--steps", "3"]) == 2
    assert "'all' takes only --json" in capsys.readouterr().err


@pytest.mark.parametrize("name", sorted(bench.BENCHMARKS))
def test_every_benchmark_takes_json(name):
    import importlib

    mod = importlib.import_module(bench.BENCHMARKS[name])
    assert mod.parser().parse_args(["--json"]).json is True
    assert mod.parser().parse_args([]).json is False


def test_sph_and_rings_json_at_tiny_sizes():
    r = _bench("sph", "--sizes", "300", "--threads", "1", "--min-seconds", "0.05",
               "--effects-at", "0", "--memory-at", "0", "--cutting", "0", "--json")
    assert r["benchmark"] == "sph" and len(r["throughput"]) == 1
    assert r["throughput"][0]["particle_steps_per_s"] > 0 and r["effects_off"] is None
    r = _bench("rings", "--dx", "4e-3", "--t-end", "2e-6", "--threads", "1", "--json")
    assert r["benchmark"] == "rings" and r["comparable_with_pysph"] is False
    assert r["runs"][0]["steps"] > 0 and "pysph_over_ours" not in r["runs"][0]


def test_sph_json_measures_the_cutting_scene_per_phase():
    """Problem: ``python -m benchmarks sph --json`` must time the real cutting scene (the
    baseline at a resolution, here 2 across t0 after 0.1 spacing of travel, 6 steps in blocks
    of 3) on each thread count: a row per (resolution, threads) with the particle-step rate,
    wall and CPU time, the load, ms per step of every phase of the step summing to the wall
    time per step, and the engine's own thread choice."""
    r = _bench("sph", "--sizes", "300", "--threads", "1", "--min-seconds", "0.05",
               "--effects-at", "0", "--memory-at", "0", "--cutting", "2", "--cutting-steps", "6",
               "--cutting-travel", "0.1", "--json")
    (row,) = r["cutting"]
    assert row["resolution"] == 2 and row["threads"] == 1 and row["steps"] == 6
    assert row["particle_steps_per_s"] > 0 and row["cpu_s"] > 0 and row["load_before"] >= 0
    ms = row["ms_per_step"]
    assert {"velocity_gradient", "internal_force", "conservative_smoothing", "contact",
            "continuity_stress_update", "tearing", "neighbour_build", "other"} <= set(ms)
    assert sum(ms.values()) == pytest.approx(1e3 * row["wall_s"] / row["steps"])
    assert row["auto_threads"]["chosen"] >= 1 and "before" in r["load"]


@pytest.mark.fem
def test_fem_json_at_a_tiny_size():
    r = _bench("fem", "--resolutions", "2", "--block", "4", "2", "--steps", "5", "--rounds", "1",
               "--threads", "1", "--json")
    assert r["benchmark"] == "fem" and [x["resolution"] for x in r["rows"]] == [None, 2]
    for row in r["rows"]:
        assert row["cells"] > 0 and row["assemble_s"] > 0
        for path in ("fused_t1", "reference"):
            assert row[path]["step_s"] > 0 and row[path]["ratio"] > 0
            assert row[path]["phases"]["inspect_cpu_s"] > 0
