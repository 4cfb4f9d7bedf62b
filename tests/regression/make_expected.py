"""Regenerate ``expected.json`` for the regression tests (run by hand after an intended change):

    .venv/bin/python -m tests.regression.make_expected
"""

import json
from pathlib import Path

from tests.regression.test_regression import CASES, run_case

if __name__ == "__main__":
    out = {}
    for name in CASES:
        out[name] = run_case(name, Path(f"/tmp/cutbench-regression-{name}"))
        print(name, out[name])
    (Path(__file__).parent / "expected.json").write_text(json.dumps(out, indent=2) + "\n")
