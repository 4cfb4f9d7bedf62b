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


@pytest.mark.fem
def test_fem_json_at_a_tiny_size():
    r = _bench("fem", "--resolutions", "2", "--steps", "5", "--json")
    assert r["benchmark"] == "fem" and [x["resolution"] for x in r["rows"]] == [2]
    assert r["rows"][0]["step_s"] > 0 and r["rows"][0]["cells"] > 0
