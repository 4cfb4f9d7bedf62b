"""Issue 10 (window): a run's Fc_contact history in bins of travel and over chosen windows,
with three standard errors of the window mean.

Per window [a, b] t0 of travel: mean [N/mm]; se_bm, the ⌊√n⌋ batch-means se of
:func:`cutting.steady.batch_means_se` (what summary.json reports), and how many t0 one batch
spans; τ, the integrated autocorrelation time (``integrated_autocorr_time``,
copied below from branch wt-sph10)
in t0 of travel, with a * when not converged (a lower bound); se_acf = σ·√(τ/n); se_1t0, the
batch-means se with batches of 1 t0 fixed (b = the window's length in t0), and se_2t0 alike.

    PYTHONPATH=$PWD python notes/issue10/window.py RUN_FOLDER [a-b ...]   (default 1.2-6)
"""

from __future__ import annotations

import sys

import numpy as np

from cutting import scene_io
from cutting.results import read_history
from cutting.steady import batch_means_se


# copied from branch wt-sph10's cutting/steady.py (not yet on main)
def autocorrelation(f) -> np.ndarray:
    """Normalised autocorrelation ρ(k), k = 0 … n−1, of the series ``f`` (mean removed; the
    biased estimator Σ_i x_i x_{i+k} / Σ_i x_i², by FFT); all zeros for a constant series."""
    x = np.asarray(f, dtype=float) - np.mean(f)
    n = len(x)
    size = 1 << (2 * n - 1).bit_length()
    spec = np.fft.rfft(x, size)
    acov = np.fft.irfft(spec * np.conj(spec), size)[:n]
    return acov / acov[0] if acov[0] > 0 else np.zeros(n)


def integrated_autocorr_time(f, *, c: float = 5.0) -> tuple[float, bool]:
    """Integrated autocorrelation time τ = 1 + 2 Σ_{k=1}^{M} ρ(k) of ``f`` [in samples], with
    Sokal's automatic window: the least M with M ≥ c·τ(M) (Sokal, "Monte Carlo methods in
    statistical mechanics", 1997, § 3; c = 5). The standard error of the mean of n values is
    then σ·√(τ/n), and n/τ is the number of effectively independent values. Returns
    ``(τ, converged)``: ``converged`` is False when no M < n/4 satisfies the rule — the record
    is then shorter than a few correlation times, and τ (taken at M = n/4) is a lower bound.
    For AR(1), x_k = φ x_{k−1} + e_k, τ = (1 + φ)/(1 − φ)."""
    n = len(f)
    if n < 8:
        return 1.0, False
    rho = autocorrelation(f)
    taus = 2.0 * np.cumsum(rho) - 1.0  # taus[M] = 1 + 2 Σ_{k=1}^{M} ρ(k)
    lim = max(n // 4, 1)
    ok = np.arange(lim) >= c * taus[:lim]
    if ok.any():
        return float(taus[int(np.argmax(ok))]), True
    return float(taus[lim - 1]), False


def acf_se(f) -> tuple[float | None, float, bool]:
    """``(se, τ, converged)``: the standard error σ·√(τ/n) of the mean of ``f`` with τ from
    :func:`integrated_autocorr_time` (σ the standard deviation); se None with fewer than 8
    values."""
    f = np.asarray(f, dtype=float)
    if len(f) < 8:
        return None, 1.0, False
    tau, conv = integrated_autocorr_time(f)
    return float(np.std(f) * np.sqrt(max(tau, 1e-12) / len(f))), tau, conv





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
