r"""Grid-convergence analysis: Richardson extrapolation, observed order, Roache's GCI.

Follows Celik et al., "Procedure for estimation and reporting of uncertainty due to
discretization in CFD applications", J. Fluids Eng. 130 (2008) 078001, which generalises
Roache's grid convergence index to non-constant refinement ratios.

Three solutions f1 (fine), f2 (medium), f3 (coarse) on cell sizes h1 < h2 < h3,
``r21 = h2/h1``, ``r32 = h3/h2``, ``ε21 = f2 − f1``, ``ε32 = f3 − f2``, ``s = sign(ε32/ε21)``:

    p = |ln|ε32/ε21| + q(p)| / ln r21,     q(p) = ln((r21^p − s)/(r32^p − s))   (fixed point)
    f_ext = (r21^p f1 − f2) / (r21^p − 1)
    GCI_fine   = Fs |(f1 − f2)/f1| / (r21^p − 1)
    GCI_medium = Fs |(f2 − f3)/f2| / (r32^p − 1) · ... (Celik eq. 6 with the medium pair)

with safety factor Fs = 1.25 for three grids. Oscillatory convergence (s < 0) is flagged.

Steady values carry a statistical error (the batch-means standard error ``se`` of
:mod:`cutting.steady`): :func:`within_noise` says when the difference between two levels is
within ``k`` (= 2) combined standard errors ``k √(se_a² + se_b²)`` — then the observed order
and the GCI of those levels measure noise rather than discretisation error.
"""

from __future__ import annotations

import math


def observed_order(h, f, *, tol: float = 1e-12, max_iter: int = 200) -> float:
    """Apparent order p from three (h, f) pairs (any order; sorted fine → coarse inside)."""
    (h1, f1), (h2, f2), (h3, f3) = sorted(zip(h, f, strict=True))
    r21, r32 = h2 / h1, h3 / h2
    e21, e32 = f2 - f1, f3 - f2
    if e21 == 0 or e32 == 0:
        return math.nan
    s = math.copysign(1.0, e32 / e21)
    p = abs(math.log(abs(e32 / e21))) / math.log(r21)  # constant-ratio start
    for _ in range(max_iter):
        q = math.log((r21**p - s) / (r32**p - s)) if (r21**p - s) / (r32**p - s) > 0 else 0.0
        p_new = abs(math.log(abs(e32 / e21)) + q) / math.log(r21)
        if abs(p_new - p) < tol:
            return p_new
        p = p_new
    return p


def richardson(h, f, *, safety: float = 1.25) -> dict:
    """Observed order, extrapolated value and GCI (fine and medium) of three solutions.

    Returns ``{"p", "f_ext", "gci_fine", "gci_medium", "e_a21", "e_ext21", "oscillatory",
    "h", "f"}`` with the relative errors as fractions.
    """
    pairs = sorted(zip(h, f, strict=True))
    (h1, f1), (h2, f2), (h3, f3) = pairs
    r21, r32 = h2 / h1, h3 / h2
    p = observed_order(h, f)
    oscillatory = (f3 - f2) * (f2 - f1) < 0
    if not math.isfinite(p) or p <= 0:
        return {"p": p, "f_ext": math.nan, "gci_fine": math.nan, "gci_medium": math.nan,
                "e_a21": abs((f1 - f2) / f1) if f1 else math.nan, "e_ext21": math.nan,
                "oscillatory": oscillatory, "h": [h1, h2, h3], "f": [f1, f2, f3]}
    f_ext = (r21**p * f1 - f2) / (r21**p - 1)
    e_a21 = abs((f1 - f2) / f1)
    e_a32 = abs((f2 - f3) / f2)
    return {
        "p": p,
        "f_ext": f_ext,
        "gci_fine": safety * e_a21 / (r21**p - 1),
        "gci_medium": safety * e_a32 / (r32**p - 1),
        "e_a21": e_a21,
        "e_ext21": abs((f_ext - f1) / f_ext) if f_ext else math.nan,
        "oscillatory": oscillatory,
        "h": [h1, h2, h3],
        "f": [f1, f2, f3],
    }


def asymptotic_ratio(res: dict) -> float:
    """Roache's check GCI_medium / (r21^p GCI_fine), with both GCIs taken as absolute bands
    (times |f2| and |f1|): ≈ 1 when the three grids are in the asymptotic range."""
    h1, h2, _ = res["h"]
    f1, f2, _ = res["f"]
    return res["gci_medium"] * abs(f2) / ((h2 / h1) ** res["p"] * res["gci_fine"] * abs(f1))


def within_noise(fa: float, se_a, fb: float, se_b, *, k: float = 2.0) -> bool | None:
    """Whether ``|fa − fb| ≤ k √(se_a² + se_b²)`` (None when a standard error is unknown)."""
    if se_a is None or se_b is None or not (math.isfinite(se_a) and math.isfinite(se_b)):
        return None
    return abs(fa - fb) <= k * math.hypot(se_a, se_b)


def noise_pairs(f, se, *, k: float = 2.0) -> list[bool | None]:
    """:func:`within_noise` of each pair of consecutive levels ``(f[i], f[i+1])``."""
    return [within_noise(f[i], se[i], f[i + 1], se[i + 1], k=k) for i in range(len(f) - 1)]
