"""Per-ring momentum history from a PySPH ``rings.py`` output directory.

Run with the PySPH venv's Python (not the project's .venv), e.g.::

    /tmp/pysph-venv/bin/python benchmarks/peer/pysph_extract_momentum.py OUTDIR out.csv

Ring 1 is the left ring (centre x = 0, initial u = +0.059 c), ring 2 the right one
(centre x = 0.082, initial u = -0.059 c). ``gid`` is not set in serial/OpenMP runs
(it stays 2**32-1), but PySPH keeps creation order here (LinkedListNNPS, no sorting),
so the first half of the particle array is ring 1.
"""

import csv
import sys

import numpy as np


def ring_rows(outdir):
    from pysph.solver.utils import get_files, load

    rows = []
    for f in get_files(outdir):
        d = load(f)
        pa = d["arrays"]["solid"]
        n = pa.get_number_of_particles()
        r1 = np.arange(n) < n // 2
        r2 = ~r1
        m, u, v, x = pa.m, pa.u, pa.v, pa.x
        rows.append(
            {
                "step": int(d["solver_data"]["count"]),
                "time": float(d["solver_data"]["t"]),
                "px_ring1": float(np.sum(m[r1] * u[r1])),
                "px_ring2": float(np.sum(m[r2] * u[r2])),
                "py_ring1": float(np.sum(m[r1] * v[r1])),
                "py_ring2": float(np.sum(m[r2] * v[r2])),
                "xcom_ring1": float(np.sum(m[r1] * x[r1]) / np.sum(m[r1])),
                "xcom_ring2": float(np.sum(m[r2] * x[r2]) / np.sum(m[r2])),
                "ke_total": float(0.5 * np.sum(m * (u * u + v * v))),
            }
        )
    return rows


def main(argv):
    outdir, csvpath = argv[1], argv[2]
    rows = ring_rows(outdir)
    with open(csvpath, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.9e}" if isinstance(v, float) else v) for k, v in r.items()})
    print(f"wrote {len(rows)} rows to {csvpath}")


if __name__ == "__main__":
    main(sys.argv)
