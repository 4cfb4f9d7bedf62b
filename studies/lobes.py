r"""Regenerative chatter in orthogonal turning with a single-degree-of-freedom tool: the
stability-lobe diagram (Tlusty & Polacek 1963; Tlusty, *Manufacturing Processes and Equipment*,
2000, ch. 9; Altintas, *Manufacturing Automation*, 2nd ed., 2012, §3.3). Pure numpy.

**The loop.** The tool has one mode along the unit vector ``n``, at the angle θ from the
chip-thickness direction ``y`` (normal to the machined surface, pointing away from the work:
the direction of ``Ft`` in DESIGN.md) toward the cutting-speed direction ``x`` (the direction
of ``Fc`` on the tool): ``n = (sin θ, cos θ)`` in (x, y). Its displacement ``q(t) n`` obeys
``m q'' + c q' + k q = F·n``; with ``ωn = 2π fn``, ``ζ = c / (2√(km))`` its frequency response
is

    G(iω) = 1 / (k (1 − r² + 2iζr)),   r = ω/ωn,
    Re G = (1 − r²) / (k D),   Im G = −2ζr / (k D),   D = (1 − r²)² + (2ζr)².

The tool moving along +y thins the chip; the surface it leaves is cut again one spindle
revolution ``T = 60/N`` later (N in rpm; one cutting edge), so the dynamic chip thickness is
``h(t) = h0 − cos θ [q(t) − q(t − T)]``. The linear edge-force model (:mod:`studies.force_model`)
gives per width of cut ``b``: ``Fc = b (Ktc h + Kte)``, ``Ft = b (Kfc h + Kfe)``; the edge
terms are constant and drop out of the dynamics, and the force along the mode is

    F·n = b h (Ktc sin θ + Kfc cos θ) + const,   so   K_θ = cos θ (Kfc cos θ + Ktc sin θ)

is the *directional* cutting coefficient the mode sees (:func:`directional_coefficient`; Tlusty
writes it ``Ks u`` with the resultant ``Ks`` and the orientation factor ``u = cos(β − θ) cos θ``).
For the mode along the chip-thickness direction (θ = 0, the feed direction of tube-end
turning) ``K_θ = Kfc``, as in Altintas's orthogonal model; a mode along the cutting speed
(θ = 90°) does not change the chip thickness and gives no regeneration.

**Stability limit.** With ``u = q cos θ`` the loop in the Laplace domain is
``u = K_θ b G(s) [h0 − u (1 − e^{−sT})]``, whose characteristic equation is

    1 + K_θ b (1 − e^{−sT}) G(s) = 0.

On the limit ``s = iω`` (ω the chatter frequency); write ``G = R + iI``,
``1 − e^{−iωT} = (1 − cos ωT) + i sin ωT``. The imaginary part of the equation gives
``(1 − cos ωT) I + sin ωT R = 0``, i.e. ``I/R = −sin ωT / (1 − cos ωT) = −cot(ωT/2)``; the real part,
``1 + K_θ b [(1 − cos ωT) R − sin ωT I] = 0``, with ``sin ωT I = −sin² ωT R / (1 − cos ωT)``
becomes ``1 + K_θ b R [(1 − cos ωT)² + sin² ωT] / (1 − cos ωT) = 1 + 2 K_θ b R = 0``:

    b_lim(ω) = −1 / (2 K_θ Re G(iω))         (meaningful where K_θ Re G < 0).

**Spindle speed.** ``tan(ωT/2) = −R/I = tan(ψ + π/2)`` with ``ψ = atan2(I, R)`` the phase of G,
so ``ωT = π + 2ψ + 2πn'``. The phase between the inner and the outer modulation,
``ε = ωT − 2πn`` with n = 0, 1, 2, … whole waves left on the surface per revolution, is taken
in (0, 2π]: for K_θ > 0 the limit lies where R < 0, I < 0, i.e. ψ ∈ (−π, −π/2), and
``ε = 3π + 2ψ ∈ (π, 2π)``; in general ``ε = (π + 2ψ) mod 2π`` (:func:`phase_epsilon`). Then

    T = (ε + 2πn) / ω,      N = 60 / T  [rpm],     lobe n.

(With ψ' = atan(R/I) ∈ (0, π/2) on that branch, ψ = −π/2 − ψ' and ε = 2π − 2ψ'.)

**Closed-form minimum** (:func:`b_lim_min`). For K_θ > 0 the smallest b_lim is at the most
negative Re G: ``d/dr² Re G = 0`` at ``r² = 1 + 2ζ``, where ``1 − r² = −2ζ``,
``D = 4ζ² + 4ζ²(1 + 2ζ) = 8ζ²(1 + ζ)`` and ``min Re G = −1 / (4kζ(1 + ζ))``, so

    b_lim,min = 2 k ζ (1 + ζ) / K_θ,    at the chatter frequency ω = ωn √(1 + 2ζ).

For K_θ < 0 (a thicker chip pulls the tool into the work) the limit lies below ωn:
``max Re G = 1 / (4kζ(1 − ζ))`` at ``r² = 1 − 2ζ`` (ζ < 1/2), ``b_lim,min = 2kζ(1 − ζ)/|K_θ|``.
Every lobe reaches the same minimum; below it the cut is stable at every spindle speed.
"""

from __future__ import annotations

import math

import numpy as np


def frf(omega, k: float, zeta: float, fn: float):
    """Receptance G(iω) [m/N] of one mode: stiffness k [N/m], damping ratio ζ, natural
    frequency fn [Hz]; ω [rad/s] (array)."""
    r = np.asarray(omega, dtype=float) / (2.0 * math.pi * fn)
    return 1.0 / (k * (1.0 - r * r + 2j * zeta * r))


def directional_coefficient(ktc: float, kfc: float, theta: float) -> float:
    """``K_θ = cos θ (Kfc cos θ + Ktc sin θ)`` [N/m²] for a mode at θ [rad] from the
    chip-thickness (thrust) direction toward the cutting speed (module doc)."""
    return math.cos(theta) * (kfc * math.cos(theta) + ktc * math.sin(theta))


def phase_epsilon(g):
    """ε ∈ (0, 2π]: the phase between inner and outer modulation at the limit,
    ``(π + 2 atan2(Im G, Re G)) mod 2π`` (module doc)."""
    eps = np.mod(math.pi + 2.0 * np.angle(g), 2.0 * math.pi)
    return np.where(eps <= 0.0, 2.0 * math.pi, eps)


def b_lim_min(K: float, k: float, zeta: float, fn: float) -> tuple[float, float]:
    """Closed-form (b_lim,min [m], chatter frequency there [Hz]) for one mode (module doc)."""
    if K > 0:
        return 2.0 * k * zeta * (1.0 + zeta) / K, fn * math.sqrt(1.0 + 2.0 * zeta)
    if K < 0 and zeta < 0.5:
        return 2.0 * k * zeta * (1.0 - zeta) / -K, fn * math.sqrt(1.0 - 2.0 * zeta)
    raise ValueError("no regenerative limit: K_θ = 0 (or K_θ < 0 with ζ ≥ 1/2)")


def lobes(K: float, k: float, zeta: float, fn: float, *, n_lobes: int = 6,
          n_freq: int = 1000, span: float = 3.0) -> list[dict]:
    """The stability lobes n = 0 … n_lobes − 1.

    Chatter frequencies are sampled on the branch where ``K Re G < 0`` (above fn for K > 0,
    below for K < 0), from fn·(1 + 1e-6) to fn·span (or fn·(1 − 1e-6) down to fn/span), with
    the closed-form minimum's frequency among them. Returns, per lobe,
    ``{"n", "chatter_hz", "spindle_rpm", "b_lim_m", "epsilon"}`` (arrays, rpm increasing).
    """
    if K == 0.0:
        raise ValueError("K_θ = 0: the mode does not change the chip thickness")
    f_min = b_lim_min(K, k, zeta, fn)[1]
    if K > 0:
        f = np.geomspace(fn * (1.0 + 1e-6), fn * span, n_freq)
    else:
        f = np.geomspace(fn / span, fn * (1.0 - 1e-6), n_freq)
    f = np.unique(np.append(f, f_min))
    w = 2.0 * math.pi * f
    g = frf(w, k, zeta, fn)
    ok = K * g.real < 0
    f, w, g = f[ok], w[ok], g[ok]
    b = -1.0 / (2.0 * K * g.real)
    eps = phase_epsilon(g)
    out = []
    for n in range(n_lobes):
        T = (eps + 2.0 * math.pi * n) / w
        rpm = 60.0 / T
        order = np.argsort(rpm)
        out.append({"n": n, "chatter_hz": f[order], "spindle_rpm": rpm[order],
                    "b_lim_m": b[order], "epsilon": eps[order]})
    return out


def envelope(lobe_list: list[dict], rpm) -> np.ndarray:
    """The stability boundary: the lowest lobe's b_lim [m] at each spindle speed ``rpm``
    (interpolated in each lobe; +inf where no lobe covers the speed)."""
    rpm = np.asarray(rpm, dtype=float)
    out = np.full(rpm.shape, np.inf)
    for lb in lobe_list:
        x, y = lb["spindle_rpm"], lb["b_lim_m"]
        inside = (rpm >= x[0]) & (rpm <= x[-1])
        out[inside] = np.minimum(out[inside], np.interp(rpm[inside], x, y))
    return out
