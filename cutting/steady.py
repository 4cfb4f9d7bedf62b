"""Steady state of a force history by a drift test (never a fixed cut-off time).

The steady window is the longest trailing part of the record over which the signal shows no
drift: a least-squares line through it changes by at most ``tol`` × |mean| across the window,
and the means of its two halves differ by at most ``tol`` × |mean| — each allowance widened by
two standard errors of the estimate, so that noise alone does not hide a steady state.
Candidate windows start at ``start_fractions`` of the record; the window must span at least
``min_fraction`` of it. The steady value is the window mean, its spread the standard deviation
over the window, and its standard error ``se`` the **batch-means** standard error of the window
mean (:func:`batch_means_se`): the rows of a force history are correlated (a row is a
time-average over an interval shorter than the force's correlation time), so σ/√n would
understate the uncertainty of the mean.

Batch means (Flegal & Jones, "Batch means and spectral variance estimators in Markov chain
Monte Carlo", Ann. Statist. 38 (2010) 1034–1070): the n values are cut into b = ⌊√n⌋
contiguous batches of m = ⌊n/b⌋ values (the first n − b·m values are dropped: the trailing
part of the window is kept), batch means Ȳ_k, and

    σ̂²_BM = m / (b − 1) · Σ_k (Ȳ_k − Ȳ)²,      se = √(σ̂²_BM / (b·m))

a consistent estimate of the asymptotic variance of the mean for a stationary, mixing series
(batch size ⌊√n⌋ is their recommended rule). For an AR(1) series of correlation ρ and marginal
standard deviation σ it tends to σ/√n · √((1 + ρ)/(1 − ρ)); for white noise to σ/√n.
Beside it the window reports the integrated autocorrelation time τ (:func:`integrated_autocorr_time`)
and σ·√(τ/n): a batch of ⌊√n⌋ rows shorter than τ makes the batch-means se too small, and a
window shorter than a few τ cannot measure τ at all (``_tau_converged`` false; issue 10: the
SPH baseline at 12 across t0, window 1.2–6 t0, batches of 0.27 t0 against τ ≥ 0.5 t0).

A run's steady forces (:func:`steady_forces`, what ``summary.json`` reports for both engines)
are sought only in a history of at least :data:`MIN_ROWS` rows, the t = 0 row included: a run
that stopped earlier (distorted, failed) reports none. A run without a steady window says why
(:func:`no_steady_reason`: too short, not finite, or the drift that failed the test) and still
reports the mean of its last window, marked ``"steady": false``, with that drift.
"""

from __future__ import annotations

import numpy as np


def drift(t: np.ndarray, f: np.ndarray) -> tuple[float, float, float, float, float]:
    """(mean, |line change| across the window, its standard error, |half-mean gap|, its
    standard error) of ``f(t)``."""
    n = len(f)
    mean = float(np.mean(f))
    tc = t - np.mean(t)
    sxx = float(np.sum(tc * tc))
    span = float(t[-1] - t[0])
    if n < 4 or sxx <= 0:
        return mean, 0.0, 0.0, 0.0, 0.0
    slope = float(np.sum(tc * (f - mean)) / sxx)
    resid = f - mean - slope * tc
    sig = float(np.sqrt(np.sum(resid**2) / (n - 2)))
    half = n // 2
    gap = abs(float(np.mean(f[:half]) - np.mean(f[half:])))
    gap_se = sig * np.sqrt(1.0 / half + 1.0 / (n - half))
    return mean, abs(slope) * span, sig * span / np.sqrt(sxx), gap, float(gap_se)


#: fewest history rows (the t = 0 row included) in which :func:`steady_forces` looks for a window
MIN_ROWS = 10

_STARTS = tuple(np.linspace(0.1, 0.8, 15))


def steady_window(t, f, *, tol: float = 0.02, min_fraction: float = 0.2,
                  start_fractions=_STARTS) -> tuple[float, float] | None:
    """(t_start, t_end) of the steady window of ``f(t)``, or None when the record drifts."""
    t = np.asarray(t, dtype=float)
    f = np.asarray(f, dtype=float)
    if len(t) < 8 or not np.all(np.isfinite(f)):
        return None
    t_end = t[-1]
    duration = t_end - t[0]
    for frac in start_fractions:
        ts = t[0] + frac * duration
        if t_end - ts < min_fraction * duration:
            break
        sel = t >= ts
        if sel.sum() < 8:
            break
        mean, line, line_se, gap, gap_se = drift(t[sel], f[sel])
        allow = tol * abs(mean)
        if line <= allow + 2 * line_se and gap <= allow + 2 * gap_se:
            return float(ts), float(t_end)
    return None


#: why :func:`batch_means_se` is None (a summary's ``<name>_se_reason``, :mod:`cutting.gaps`)
SE_NONE = "fewer than 4 values in the window (batch means need 2 batches of 2)"


def batch_means_se(f) -> float | None:
    """Batch-means standard error of the mean of the series ``f`` (module doc: b = ⌊√n⌋
    contiguous batches of m = ⌊n/b⌋ values); None with fewer than 4 values (2 batches of 2)."""
    f = np.asarray(f, dtype=float)
    n = len(f)
    b = int(np.sqrt(n))
    if n < 4 or b < 2:
        return None
    m = n // b
    y = f[n - b * m:].reshape(b, m).mean(axis=1)
    var = m * float(np.sum((y - y.mean()) ** 2)) / (b - 1)
    return float(np.sqrt(var / (b * m)))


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
    For AR(1), x_k = φ x_{k−1} + e_k, τ = (1 + φ)/(1 − φ).

    τ is floored at 1 (an uncorrelated record): in an anticorrelated record (the FE tool's
    undamped vibration read at the clamp, alternating sample to sample) the window sum
    1 + 2 Σ ρ(k) drops below 1 and can turn negative, where σ·√(τ/n) is no error at all (a NaN
    for the clamp moment M before the floor); an anticorrelated record is then given the error
    of an uncorrelated one, which overstates it rather than reporting less."""
    n = len(f)
    if n < 8:
        return 1.0, False
    rho = autocorrelation(f)
    if rho[0] == 0.0:  # a constant series: no fluctuation to correlate, one value's worth
        return 1.0, True
    taus = 2.0 * np.cumsum(rho) - 1.0  # taus[M] = 1 + 2 Σ_{k=1}^{M} ρ(k)
    lim = max(n // 4, 1)
    ok = np.arange(lim) >= c * taus[:lim]
    if ok.any():
        return max(float(taus[int(np.argmax(ok))]), 1.0), True
    return max(float(taus[lim - 1]), 1.0), False


def acf_se(f) -> tuple[float | None, float, bool]:
    """``(se, τ, converged)``: the standard error σ·√(τ/n) of the mean of ``f`` with τ from
    :func:`integrated_autocorr_time` (σ the standard deviation); se None with fewer than 8
    values."""
    f = np.asarray(f, dtype=float)
    if len(f) < 8:
        return None, 1.0, False
    tau, conv = integrated_autocorr_time(f)
    return float(np.std(f) * np.sqrt(tau / len(f))), tau, conv


def steady_state(t, signals: dict, *, primary: str = "Fc", tol: float = 0.02,
                 min_fraction: float = 0.2) -> dict | None:
    """Steady means and spreads of ``signals`` over the window found on ``signals[primary]``.

    Returns ``{"t_start", "t_end", "window_drift_tol", "se_rule", name: mean,
    name + "_spread": std, name + "_se": batch-means standard error of the mean,
    name + "_se_acf": σ·√(τ/n) (:func:`acf_se`), name + "_tau_s": the integrated
    autocorrelation time [s] (rows × the mean row interval), name + "_tau_converged": False
    when the window is too short to measure τ (then both standard errors may understate the
    uncertainty: the window is shorter than a few correlation times), ...}`` or None.
    """
    t = np.asarray(t, dtype=float)
    win = steady_window(t, signals[primary], tol=tol, min_fraction=min_fraction)
    if win is None:
        return None
    sel = t >= win[0]
    out = {"t_start": win[0], "t_end": win[1], "window_drift_tol": tol,
           "se_rule": "batch means, floor(sqrt(n)) batches (Flegal & Jones 2010)"}
    for name, f in signals.items():
        f = np.asarray(f, dtype=float)[sel]
        out[name] = float(np.mean(f))
        out[f"{name}_spread"] = float(np.std(f))
        out[f"{name}_se"] = batch_means_se(f)
        if out[f"{name}_se"] is None:
            out[f"{name}_se_reason"] = SE_NONE
        se_acf, tau, converged = acf_se(f)
        out[f"{name}_se_acf"] = se_acf
        out[f"{name}_tau_s"] = tau * float(np.mean(np.diff(t[sel]))) if sel.sum() > 1 else 0.0
        out[f"{name}_tau_converged"] = converged
        if se_acf is None:
            out[f"{name}_se_acf_reason"] = "fewer than 8 values in the window"
    return out


#: load columns whose steady values are reported (those present in the history): the clamp
#: (headline) and the contact reading (:data:`cutting.results.LOAD_NAMES`)
LOAD_COLUMNS = ("Fc", "Ft", "M", "Fc_contact", "Ft_contact", "M_contact")


def steady_forces(history: dict) -> dict | None:
    """Steady loads of a run's history (:func:`cutting.results.read_history`) by
    :func:`steady_state` on Fc (one window for every column of :data:`LOAD_COLUMNS` present);
    None when the history has fewer than :data:`MIN_ROWS` rows."""
    t = np.asarray(history.get("time", ()), dtype=float)
    if len(t) < MIN_ROWS:
        return None
    cols = [k for k in LOAD_COLUMNS if k in history]
    return steady_state(t, {k: history[k] for k in cols})


#: the trailing share of the record whose mean a run without a steady window still reports
LAST_WINDOW = 0.2


def no_steady_reason(history: dict, *, tol: float = 0.02) -> tuple[str, dict | None]:
    """Why :func:`steady_forces` found no steady window, and the last-window values.

    Returns ``(reason, last)``: ``last`` is None when the history is too short or not finite,
    else ``{"t_start", "t_end", "steady": False, name: mean, name + "_se", "Fc_drift_percent",
    "Fc_half_gap_percent"}`` over the trailing :data:`LAST_WINDOW` of the record — marked
    not steady: its line change and half-mean gap (per cent of the mean) are what failed the
    drift test (allowance ``tol`` plus two standard errors)."""
    t = np.asarray(history.get("time", ()), dtype=float)
    if len(t) < MIN_ROWS:
        return (f"the run stopped after {len(t)} history rows (a steady window is sought in "
                f"{MIN_ROWS} or more)"), None
    cols = [k for k in LOAD_COLUMNS if k in history]
    fc = np.asarray(history["Fc"], dtype=float)
    if not np.all(np.isfinite(fc)):
        return "non-finite Fc in the history", None
    ts = t[-1] - LAST_WINDOW * (t[-1] - t[0])
    sel = t >= ts
    if sel.sum() < 4:
        return "too few rows in the last window", None
    mean, line, line_se, gap, gap_se = drift(t[sel], fc[sel])
    scale = 100.0 / abs(mean) if mean else float("nan")
    last = {"t_start": float(ts), "t_end": float(t[-1]), "steady": False,
            "Fc_drift_percent": line * scale, "Fc_half_gap_percent": gap * scale}
    for k in cols:
        f = np.asarray(history[k], dtype=float)[sel]
        last[k] = float(np.mean(f))
        last[f"{k}_se"] = batch_means_se(f)
        if last[f"{k}_se"] is None:
            last[f"{k}_se_reason"] = SE_NONE
    reason = (f"Fc drifts: over the last {100 * LAST_WINDOW:.0f} % of the record its trend "
              f"changes it by {line * scale:.1f} % and its half means differ by "
              f"{gap * scale:.1f} % (allowed: {100 * tol:g} % plus two standard errors; no "
              f"window of at least {100 * LAST_WINDOW:.0f} % of the record passes)")
    return reason, last


def conservative_se(steady: dict, name: str) -> float | None:
    """The larger of the two standard errors of ``name``'s steady mean, batch means
    (``name_se``) and σ·√(τ/n) (``name_se_acf``); None when neither exists. The one the
    convergence reports use (fig7, accuracy_cost): a window shorter than the force's
    correlation makes the ⌊√n⌋ batches too short (issue 10: σ·√(τ/n) was 1.1–2.3× the
    batch-means value on the SPH baseline), and both are then lower bounds."""
    vals = [v for v in (steady.get(f"{name}_se"), steady.get(f"{name}_se_acf")) if v is not None]
    return max(vals) if vals else None
