r"""Fits of the cutting-force models to steady forces with standard errors (pure numpy).

**Linear edge-force model** (Altintas, *Manufacturing Automation*, §2.4; Armarego & Brown):
per unit width ``F = Kc t0 + Ke`` — Kc the cutting (shearing) coefficient, Ke the edge
(ploughing) force. :func:`weighted_line` is the weighted least-squares fit of ``y = a x + c``
to points ``(x_i, y_i ± σ_i)``, weights ``w_i = 1/σ_i²``: with the design matrix
``A = [x 1]`` and ``W = diag(w)``,

    β = (Aᵀ W A)⁻¹ Aᵀ W y,    C = (Aᵀ W A)⁻¹,    χ² = Σ w_i (y_i − a x_i − c)²,   ν = n − 2.

C is the covariance of β if the σ_i are the true standard errors. They are the batch-means
standard errors of each run's steady window (:mod:`cutting.steady`), which do not contain the
spread between realisations of a chaotic force history (two runs of one dimensionless problem
differing in round-off differ by more than their σ's), so the fit checks them: the Birge ratio
``R = √(χ²/ν)`` and, as the Particle Data Group does when measurements scatter more than their
errors (PDG, *Review of Particle Physics*, Introduction, "scale factor"), the standard errors of
the coefficients are ``√C_jj · max(1, R)``; the 95 % interval is ±1.96 of those. With ν = 0
(two points) the errors are not checked and R is None.

**Kienzle** (Kienzle 1952): ``Fc/b = kc1.1 h^(1 − mc)`` with h = t0 in mm and b = 1 mm, so
kc1.1 [N/mm²] is the specific cutting force at h = b = 1 mm. :func:`kienzle` fits
``ln(Fc/b) = ln kc1.1 + (1 − mc) ln h`` by :func:`weighted_line` with
``σ_ln = σ/(Fc/b)`` (first order); kc1.1's interval is the exponential of that of its log.
"""

from __future__ import annotations

import math

import numpy as np

Z95 = 1.959963984540054  # two-sided 95 % normal quantile


def weighted_line(x, y, se) -> dict:
    """Weighted least-squares ``y = slope x + intercept`` (module doc).

    Returns ``{"slope", "intercept", "slope_se", "intercept_se", "slope_ci95",
    "intercept_ci95", "cov", "chi2", "dof", "birge_ratio", "n"}``; the ``*_se`` include the
    Birge-ratio scale ``max(1, R)``, ``cov`` does not.
    """
    x, y, se = (np.asarray(v, dtype=float) for v in (x, y, se))
    n = len(x)
    if n < 2 or len(set(x.tolist())) < 2:
        raise ValueError("a line needs at least two distinct x")
    if not (np.all(np.isfinite(se)) and np.all(se > 0)):
        raise ValueError("every point needs a positive, finite standard error")
    w = 1.0 / se**2
    A = np.column_stack([x, np.ones(n)])
    cov = np.linalg.inv(A.T @ (w[:, None] * A))
    beta = cov @ (A.T @ (w * y))
    chi2 = float(np.sum(w * (y - A @ beta) ** 2))
    dof = n - 2
    birge = math.sqrt(chi2 / dof) if dof > 0 else None
    scale = max(1.0, birge) if birge is not None else 1.0
    s_se, c_se = (float(math.sqrt(cov[j, j]) * scale) for j in (0, 1))
    a, c = float(beta[0]), float(beta[1])
    return {"slope": a, "intercept": c, "slope_se": s_se, "intercept_se": c_se,
            "slope_ci95": (a - Z95 * s_se, a + Z95 * s_se),
            "intercept_ci95": (c - Z95 * c_se, c + Z95 * c_se),
            "cov": cov.tolist(), "chi2": chi2, "dof": dof, "birge_ratio": birge, "n": n}


def kienzle(t0_mm, fc_n_per_mm, se_n_per_mm) -> dict:
    """Kienzle's ``Fc/b = kc1.1 h^(1 − mc)`` (h = t0 in mm, b = 1 mm; module doc).

    Returns ``{"kc11", "kc11_ci95" [N/mm²], "mc", "mc_se", "mc_ci95", "birge_ratio", "n"}``."""
    h, f, se = (np.asarray(v, dtype=float) for v in (t0_mm, fc_n_per_mm, se_n_per_mm))
    if np.any(f <= 0) or np.any(h <= 0):
        raise ValueError("Kienzle's power law needs positive t0 and Fc")
    fit = weighted_line(np.log(h), np.log(f), se / f)
    lo, hi = fit["intercept_ci95"]
    s_lo, s_hi = fit["slope_ci95"]
    return {"kc11": math.exp(fit["intercept"]), "kc11_ci95": (math.exp(lo), math.exp(hi)),
            "mc": 1.0 - fit["slope"], "mc_se": fit["slope_se"], "mc_ci95": (1.0 - s_hi, 1.0 - s_lo),
            "birge_ratio": fit["birge_ratio"], "n": fit["n"]}


#: relative agreement of Fc/t0 and Ft/t0 under which two runs count as one (:func:`replicas`)
REPLICA_REL = 1e-6


def replicas(t0, fc, ft, rel: float = REPLICA_REL) -> list[int]:
    """For each run, how many runs (itself included) are its dimensionless replicas:
    ``|Fc_i/t0_i − Fc_j/t0_j|`` and ``|Ft_i/t0_i − Ft_j/t0_j|`` both within ``rel`` ×
    max(|Fc/t0|, |Ft/t0|). Geometrically similar runs of a problem without a length scale
    whose history is not chaotic agree to round-off: k such copies carry the information of
    one run, so a fit gives each a standard error × √k (their weights sum to one run's)."""
    fc_t = np.asarray(fc, dtype=float) / np.asarray(t0, dtype=float)
    ft_t = np.asarray(ft, dtype=float) / np.asarray(t0, dtype=float)
    scale = np.maximum(np.abs(fc_t), np.abs(ft_t))
    out = []
    for i in range(len(fc_t)):
        tol = rel * scale[i]
        same = (np.abs(fc_t - fc_t[i]) <= tol) & (np.abs(ft_t - ft_t[i]) <= tol)
        out.append(int(same.sum()))
    return out
