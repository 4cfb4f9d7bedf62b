"""``python -m benchmarks effects`` at a tiny size: real engines, two variants, two rounds."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from benchmarks import effect_bench

ROOT = Path(__file__).resolve().parents[2]
TINY = ["--resolution", "3", "--block", "2", "--rounds", "2", "--start", "0.1", "--warmup", "1",
        "--effects", "friction"]


def _check(m: dict, method: str):
    assert m["method"] == method and m["resolution"] == 3
    assert list(m["variants"]) == ["all on", "no friction"]
    for label, v in m["variants"].items():
        assert v["status"] is None and v["rounds"] == 2, label
        assert 0 < v["s_per_step"]["min"] <= v["s_per_step"]["median"] <= v["s_per_step"]["max"]
        assert v["advance_steps"] >= 1 and v["size"] > 0
        # one fixed thread count for every variant: an engine measuring its own threads
        # (cutting.threads) could differ between variants and time its calibration steps
        assert v["threads"] == 1, label
    assert m["variants"]["all on"]["ratio"]["median"] == pytest.approx(1.0, rel=1e-12)
    assert len(m["load_start"]) == 3 and len(m["load_end"]) == 3


def test_sph_tiny_json(capsys):
    out = effect_bench.main(["--methods", "sph", "--json", *TINY])
    _check(out["methods"]["sph"], "sph")
    assert json.loads(capsys.readouterr().out) == json.loads(json.dumps(out))


@pytest.mark.fem
def test_fem_tiny_table(capsys):
    out = effect_bench.main(["--methods", "fem", *TINY])
    _check(out["methods"]["fem"], "fem")
    text = capsys.readouterr().out
    assert "no friction" in text and "load" in text and "CPU vs all on %" in text


@pytest.mark.parametrize("args, msg", [(["--rounds", "0"], "--rounds must be at least 1"),
                                       (["--effects", "nonsense"], "has no effect nonsense")])
def test_bad_arguments_exit_2_in_one_line(args, msg):
    """Through ``python -m benchmarks effects``: exit 2, the message, no traceback."""
    r = subprocess.run([sys.executable, "-m", "benchmarks", "effects", "--methods", "sph", *args],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 2 and msg in r.stderr and "Traceback" not in r.stderr
