"""Issue 10 (window): a run's Fc_contact history in bins of travel and over chosen windows,
with three standard errors of the window mean.

Per window [a, b] t0 of travel: mean [N/mm]; se_bm, the ⌊√n⌋ batch-means se of
:func:`cutting.steady.batch_means_se` (what summary.json reports), and how many t0 one batch
spans; τ, the integrated autocorrelation time (:func:`cutting.steady.integrated_autocorr_time`)
in t0 of travel, with a * when not converged (a lower bound); se_acf = σ·√(τ/n); se_1t0, the
batch-means se with batches of 1 t0 fixed (b = the window's length in t0), and se_2t0 alike.

    PYTHONPATH=$PWD python notes/issue10/window.py RUN_FOLDER [a-b ...]   (default 1.2-6)
"""

from __future__ import annotations

import sys

import numpy as np

from cutting import scene_io
from cutting.results import read_history
from cutting.steady import acf_se, batch_means_se


def fixed_batches_se(f, b: int) -> float | None:
    """Batch-means se of the mean of ``f`` with ``b`` contiguous batches (leading remainder
    dropped); None with b < 2."""
    f = np.asarray(f, float)
    if b < 2 or len(f) < 2 * b:
        return None
    m = len(f) // b
    y = f[len(f) - b * m:].reshape(b, m).mean(axis=1)
    return float(np.sqrt(m * np.sum((y - y.mean()) ** 2) / (b - 1) / (b * m)))


def travel_and_force(folder, column="Fc_contact"):
    scene = scene_io.load(f"{folder}/scene.toml")
    h = read_history(f"{folder}/history.csv")
    x = np.asarray(h["time"]) * scene.process.cutting_speed / scene.t0
    return x, np.asarray(h[column]) / 1e3, scene


def bins(x, f, width=0.5):
    edges = np.arange(0.0, x[-1] + 1e-9, width)
    return [float(np.mean(f[(x >= a) & (x < a + width)])) for a in edges[:-1]]


def window_row(x, f, a, b) -> dict:
    sel = (x >= a) & (x <= b)
    w, xs = f[sel], x[sel]
    n = len(w)
    dx = (xs[-1] - xs[0]) / max(n - 1, 1)  # t0 per row
    se_a, tau, conv = acf_se(w)
    L = b - a
    return {"window": f"{a:g}-{b:g}", "n": n, "mean": float(np.mean(w)),
            "se_bm": batch_means_se(w), "batch_t0": (n // int(np.sqrt(n))) * dx,
            "tau_t0": tau * dx, "conv": conv, "se_acf": se_a,
            "se_1t0": fixed_batches_se(w, int(L)), "se_2t0": fixed_batches_se(w, int(L / 2))}


def fmt(v):
    if v is None:
        return "–"
    return f"{v:.3g}" if isinstance(v, float) else str(v)


def main(folder, windows) -> None:
    x, f, scene = travel_and_force(folder)
    print(f"# {folder} ({scene.resolution.cells_across_t0} across t0, travel {x[-1]:.2f} t0)")
    print("Fc_contact per 0.5 t0 [N/mm]:", " ".join(f"{v:.0f}" for v in bins(x, f)))
    print("Fc_contact per 1 t0 [N/mm]:  ", " ".join(f"{v:.1f}" for v in bins(x, f, 1.0)))
    cols = ("window", "n", "mean", "se_bm", "batch_t0", "tau_t0", "conv", "se_acf", "se_1t0",
            "se_2t0")
    print("| " + " | ".join(cols) + " |\n|" + "---|" * len(cols))
    for wdw in windows:
        a, b = (float(v) for v in wdw.split("-"))
        r = window_row(x, f, a, b)
        print("| " + " | ".join(fmt(r[c]) for c in cols) + " |")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2:] or ["1.2-6"])
