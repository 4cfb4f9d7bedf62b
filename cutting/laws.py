r"""Pointwise material laws, written once for both engines (numba ``@njit`` scalar functions).

The SPH engine calls them inside its particle kernels, the FE model maps them over quadrature
points: one law, two callers. Plane strain; stress is carried as the four components
``(σxx, σyy, σzz, σxy)`` in Pa; strain increments as the tensor components
``(Δεxx, Δεyy, Δεxy)`` (``Δεxy`` is half the engineering shear increment), ``Δεzz = 0``.

Laws
----
Flow stress, Stone–Wellman–Krieg power law with Lüders strain (SAND90-0153)::

    σ_f(ε̄p) = σ_y                          ε̄p ≤ ε_L
    σ_f(ε̄p) = σ_y + A (ε̄p − ε_L)^n         ε̄p > ε_L

Return mapping: J2 (von Mises) with isotropic hardening, backward Euler radial return. With the
trial von Mises stress ``q*`` the plastic increment Δε̄p solves ``q* − 3GΔε̄p = σ_f(ε̄p + Δε̄p)``.
For n < 1 the slope of σ_f is infinite just past ε_L, so the hardening branch is solved in the
variable ``u = (ε̄p − ε_L)^n`` (finite slope there) by a bracketed, safeguarded Newton iteration;
the plateau branch has a closed form. After the return, ``q = σ_f(ε̄p)`` holds to round-off
(the deviator is scaled to exactly ``σ_f`` of the returned ε̄p).

Tearing parameter (Wellman; Stone et al.)::

    dT = ⟨ 2σ_max / (3(σ_max − σ_m)) ⟩^m dε̄p,     m = 4

σ_max is the largest principal stress (including σzz), σ_m the mean stress and ⟨x⟩ = max(x, 0):
it is 1 in uniaxial tension, (2/3)^4 in pure shear and 0 in compression.

Objective rate: Jaumann, integrated with the Hughes–Winget rotation
``R = (I − ½WΔt)⁻¹(I + ½WΔt)``, ``σ ← R σ Rᵀ`` — an exact rotation, so a rigidly spinning
stressed body keeps its stress magnitude to round-off.

Failed material (tearing parameter past T_crit; the loss of cohesion of the report): no tension,
a compressive pressure ``p = −σm ≥ 0`` (``σm ← min(min(σm, 0) + K tr Δε, 0)``) and, with the
material's friction coefficient μ_f > 0 (``failed_friction``), a frictional residual shear: the
deviator is updated elastically (``s* = s + 2G Δe``, after the same Jaumann rotation) and returned
radially to the cohesionless Drucker–Prager (Coulomb-like) cap::

    √J2 ≤ τ_cap = min(μ_f p, σ_f(ε̄p)/√3),      p = max(−σm, 0)

(the second bound: a failed point is never stronger in shear than the intact material at its
ε̄p). The return's dissipated work density ``s:(s* − s)/(2G)`` [J/m³] is returned as plastic work.
μ_f = 0 (``failed_update``) keeps only the pressure, as before, bit for bit. Source: the failed
material as granular/frictional (cohesionless Mohr–Coulomb, e.g. Drucker & Prager 1952); the
report states only the loss of cohesion.

Material update (``material_update``): the whole sequence of one point and one increment, the
same for both engines — Jaumann rotation, then the failed-point law for a failed point, else the
radial return (plastic material) or Hooke (elastic), then the tearing increment; a point whose T
reaches T_crit fails *in this increment* (``fail_if_torn``): its stress is replaced at once by the
failed-point stress and the elastic energy that releases is returned (the engines book it under
'other'). FE integrates T from its point stress inside ``material_update``; SPH calls it with
tearing off and integrates T from a kernel-averaged stress (:mod:`sph.tearing`), failing through
the same ``fail_if_torn``.

Material table (``material_row``): one row of floats per material, columns ``M_*`` below, read
by both engines' kernels (one layout for SPH particles and FE quadrature points).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_TINY = 1.0e-300

# INLINE_NOTE: the functions that take the material table ``mats`` (an array) are inlined by
# numba into their callers (``inline="always"``). A call that hands an array on costs numba's
# reference counting of it (atomic increments and decrements) and blocks LLVM's inlining: over
# the 20,040 quadrature points of the FE baseline at 12 across t0 (1.5 t0 into the cut, 1
# thread), ``material_update`` took 1,438 µs called, 920 µs inlined; the rotation plus radial
# return alone, 328 µs (issue 12, ``notes/issue12_speed.md``).

#: columns of the material table (one row per material, see :func:`material_row`)
(M_RHO, M_LAM, M_G, M_K, M_C, M_SY, M_A, M_N, M_EL, M_PLASTIC, M_MTEAR, M_TCRIT,
 M_FFRIC) = range(13)
N_MAT_COLS = 13


def material_row(m, *, plastic: bool | None = None, density_scale: float = 1.0) -> np.ndarray:
    """One row of the material table for :class:`cutting.material.Material` ``m``.

    ``plastic`` (default: ``m.plastic``) False stores no flow law (the point stays elastic);
    ``density_scale`` multiplies ρ (mass scaling) and divides the wave speed c = √(M/ρ) by its
    square root. T_crit is ∞ for a material without one (it never fails); ``M_FFRIC`` holds the
    failed material's friction coefficient μ_f.
    """
    row = np.zeros(N_MAT_COLS)
    row[M_RHO] = m.density * density_scale
    row[M_LAM] = m.lame_lambda
    row[M_G] = m.shear_modulus
    row[M_K] = m.bulk_modulus
    row[M_C] = m.wave_speed / math.sqrt(density_scale)
    if (m.plastic if plastic is None else plastic) and m.plastic:
        row[M_SY], row[M_A], row[M_N], row[M_EL] = m.flow_params()
        row[M_PLASTIC] = 1.0
    row[M_MTEAR] = m.tearing_exponent
    row[M_TCRIT] = m.critical_tearing if m.critical_tearing is not None else math.inf
    row[M_FFRIC] = m.failed_friction
    return row


@njit(cache=True)
def flow_stress(eqps, sy, A, n, eL):
    """σ_f(ε̄p) [Pa] of the power law with Lüders strain (see module docstring)."""
    if eqps <= eL or A == 0.0:
        return sy
    return sy + A * (eqps - eL) ** n


@njit(cache=True)
def von_mises(sxx, syy, szz, sxy):
    """q = √(3/2 s:s) [Pa], s the stress deviator."""
    p = (sxx + syy + szz) / 3.0
    dx = sxx - p
    dy = syy - p
    dz = szz - p
    return math.sqrt(1.5 * (dx * dx + dy * dy + dz * dz + 2.0 * sxy * sxy))


@njit(cache=True)
def max_principal(sxx, syy, szz, sxy):
    """Largest principal stress [Pa] of the plane-strain state (in-plane pair and σzz)."""
    c = 0.5 * (sxx + syy)
    r = math.sqrt(0.25 * (sxx - syy) ** 2 + sxy * sxy)
    return max(c + r, szz)


@njit(cache=True)
def strain_increment(Lxx, Lxy, Lyx, Lyy, dt):
    """Rate of deformation and spin increments from the velocity gradient ``L_ij = ∂v_i/∂x_j``.

    Returns ``(Δεxx, Δεyy, Δεxy, ΔωΔt)`` with ``Δεxy = ½(Lxy + Lyx)Δt`` and the spin increment
    ``W_xy Δt = ½(Lxy − Lyx)Δt`` that :func:`rotate_stress` takes.
    """
    return Lxx * dt, Lyy * dt, 0.5 * (Lxy + Lyx) * dt, 0.5 * (Lxy - Lyx) * dt


@njit(cache=True)
def rotate_stress(sxx, syy, szz, sxy, wdt):
    """Jaumann rotation of the stress by the spin increment ``wdt = W_xy Δt`` (Hughes–Winget).

    ``R = [[c, s], [−s, c]]`` with ``a = wdt/2``, ``c = (1 − a²)/(1 + a²)``, ``s = 2a/(1 + a²)``;
    returns ``R σ Rᵀ`` (σzz is unchanged by an in-plane rotation).
    """
    a = 0.5 * wdt
    d = 1.0 + a * a
    c = (1.0 - a * a) / d
    s = 2.0 * a / d
    cc = c * c
    ss = s * s
    cs = c * s
    nxx = cc * sxx + 2.0 * cs * sxy + ss * syy
    nyy = ss * sxx - 2.0 * cs * sxy + cc * syy
    nxy = -cs * sxx + (cc - ss) * sxy + cs * syy
    return nxx, nyy, szz, nxy


@njit(cache=True)
def elastic_update(sxx, syy, szz, sxy, dexx, deyy, dexy, lam, G):
    """Hooke's law increment in plane strain: ``σ += λ tr(Δε) I + 2G Δε`` with ``Δεzz = 0``."""
    tr = dexx + deyy
    return (sxx + lam * tr + 2.0 * G * dexx,
            syy + lam * tr + 2.0 * G * deyy,
            szz + lam * tr,
            sxy + 2.0 * G * dexy)


@njit(cache=True)
def failed_update(sxx, syy, szz, sxy, dexx, deyy, dexy, lam, G):
    """Stress of a failed point (tearing parameter past T_crit): loss of cohesion, so it keeps
    only a compressive pressure, ``σ ← min(σ_m⁻ + K tr Δε, 0) I`` with ``σ_m⁻ = min(tr σ/3, 0)``
    and ``K = λ + 2G/3``: no tension and no shear are carried."""
    pm = min((sxx + syy + szz) / 3.0, 0.0) + (lam + 2.0 * G / 3.0) * (dexx + deyy)
    pm = min(pm, 0.0)
    return pm, pm, pm, 0.0


@njit(cache=True)
def failed_friction_update(sxx, syy, szz, sxy, dexx, deyy, dexy, lam, G, mu, tau_max):
    """Stress of a failed point with a frictional residual shear (μ_f = ``mu`` > 0).

    Pressure as :func:`failed_update`: ``σm ← min(min(σm, 0) + K tr Δε, 0)``, p = −σm. Deviator:
    elastic trial ``s* = s + 2G Δe`` (the deviator of :func:`elastic_update`), returned radially
    to ``√J2 ≤ τ_cap = min(μ_f p, τ_max)`` (``τ_max`` [Pa]: the intact shear flow stress
    σ_f/√3); no tension, so at p = 0 no shear either.

    Returns ``(σxx, σyy, σzz, σxy, Δw)`` with ``Δw = s:(s* − s)/(2G) = β(1 − β) J2*/G`` [J/m³] the
    work dissipated by the return (β = τ_cap/√J2* ≤ 1), exact for this backward-Euler return.
    """
    pm = failed_update(sxx, syy, szz, sxy, dexx, deyy, dexy, lam, G)[0]
    txx, tyy, tzz, txy = elastic_update(sxx, syy, szz, sxy, dexx, deyy, dexy, lam, G)
    pt = (txx + tyy + tzz) / 3.0
    dx = txx - pt
    dy = tyy - pt
    dz = tzz - pt
    j2 = 0.5 * (dx * dx + dy * dy + dz * dz) + txy * txy
    cap = min(mu * (-pm), tau_max)
    rt = math.sqrt(j2)
    if rt <= cap:
        return pm + dx, pm + dy, pm + dz, txy, 0.0
    b = cap / rt
    return pm + b * dx, pm + b * dy, pm + b * dz, b * txy, b * (1.0 - b) * j2 / G


@njit(cache=True, inline="always")  # takes `mats`: see INLINE_NOTE
def failed_stress(sxx, syy, szz, sxy, dexx, deyy, dexy, eqps, mats, m):
    """The failed-point law of row ``m``: :func:`failed_update` (pressure only) when its μ_f is
    0, else :func:`failed_friction_update` with τ_max = σ_f(ε̄p)/√3 (∞ for a row without a flow
    law). Returns ``(σxx, σyy, σzz, σxy, Δw)``, Δw the dissipated work density [J/m³]."""
    lam = mats[m, M_LAM]
    G = mats[m, M_G]
    mu = mats[m, M_FFRIC]
    if mu <= 0.0:
        fxx, fyy, fzz, fxy = failed_update(sxx, syy, szz, sxy, dexx, deyy, dexy, lam, G)
        return fxx, fyy, fzz, fxy, 0.0
    tau_max = math.inf
    if mats[m, M_PLASTIC] > 0.0:
        tau_max = flow_stress(eqps, mats[m, M_SY], mats[m, M_A], mats[m, M_N],
                              mats[m, M_EL]) / math.sqrt(3.0)
    return failed_friction_update(sxx, syy, szz, sxy, dexx, deyy, dexy, lam, G, mu, tau_max)


@njit(cache=True)
def _hardening_root(c, G3, A, n, u_lo, u_hi):
    """Root in [u_lo, u_hi] of ``f(u) = c − G3 u^(1/n) − A u`` (decreasing, f(u_lo) > 0 ≥ f(u_hi)).

    Safeguarded Newton: a Newton step that leaves the bracket is replaced by bisection.
    """
    p = 1.0 / n
    u = u_lo
    f_scale = abs(c) + 1.0
    for _ in range(200):
        f = c - G3 * u**p - A * u
        if abs(f) <= 1.0e-15 * f_scale:
            return u
        if f > 0.0:
            u_lo = u
        else:
            u_hi = u
        if u_hi - u_lo <= 1.0e-16 * u_hi:
            return u
        if u == 0.0 and p < 1.0:
            u_new = 0.5 * (u_lo + u_hi)  # n > 1: u^(1/n) has infinite slope at 0
        else:
            u_new = u - f / (-A - G3 * p * u ** (p - 1.0))
        if not (u_lo < u_new < u_hi):
            u_new = 0.5 * (u_lo + u_hi)
        u = u_new
    return u


@njit(cache=True)
def radial_return(sxx, syy, szz, sxy, dexx, deyy, dexy, eqps, lam, G, sy, A, n, eL):
    """Plane-strain J2 elastic–plastic stress update for one strain increment.

    Parameters: the stress at the start of the increment [Pa], the strain increment, the
    equivalent plastic strain ε̄p, Lamé λ and G [Pa], and the flow law (σ_y [Pa], A [Pa], n, ε_L).

    Returns ``(σxx, σyy, σzz, σxy, ε̄p, Δε̄p, Δw_p)`` at the end of the increment; ``Δw_p`` is the
    plastic work per unit volume of the increment [J/m³] (``σ_f Δε̄p``, exact for backward Euler).
    """
    txx, tyy, tzz, txy = elastic_update(sxx, syy, szz, sxy, dexx, deyy, dexy, lam, G)
    q_tr = von_mises(txx, tyy, tzz, txy)
    sf = flow_stress(eqps, sy, A, n, eL)
    if q_tr <= sf:
        return txx, tyy, tzz, txy, eqps, 0.0, 0.0
    G3 = 3.0 * G
    # Plateau branch: σ_f = σ_y, closed form.
    eq_new = eqps + (q_tr - sy) / G3 if eqps <= eL else eqps
    if eqps > eL or eq_new > eL:
        if A == 0.0:
            eq_new = eqps + (q_tr - sy) / G3  # perfectly plastic beyond the plateau too
        else:
            # Hardening branch in u = x^n, x = ε̄p_new − ε_L ≥ x_lo.
            c = q_tr - sy - G3 * (eL - eqps)
            x_lo = eqps - eL if eqps > eL else 0.0
            u_lo = x_lo**n
            u_hi = max(c / A, u_lo)
            u = _hardening_root(c, G3, A, n, u_lo, u_hi)
            eq_new = max(eL + u ** (1.0 / n), eqps)
    q_new = flow_stress(eq_new, sy, A, n, eL)
    scale = q_new / q_tr
    p = (txx + tyy + tzz) / 3.0
    deqps = eq_new - eqps
    return (p + (txx - p) * scale, p + (tyy - p) * scale, p + (tzz - p) * scale, txy * scale,
            eq_new, deqps, q_new * deqps)


@njit(cache=True)
def tearing_increment(sxx, syy, szz, sxy, deqps, m):
    """dT = ⟨2σ_max / (3(σ_max − σ_m))⟩^m dε̄p (see module docstring); 0 in compression."""
    if deqps <= 0.0:
        return 0.0
    smax = max_principal(sxx, syy, szz, sxy)
    if smax <= 0.0:
        return 0.0
    d = smax - (sxx + syy + szz) / 3.0
    # d ≥ 0; it vanishes only for a hydrostatic state, where J2 flow gives Δε̄p = 0 anyway.
    d = max(d, 1.0e-12 * smax)
    return (2.0 * smax / (3.0 * d)) ** m * deqps


@njit(cache=True)
def elastic_energy_density(sxx, syy, szz, sxy, lam, G):
    """Stored elastic energy per volume ½ σ:C⁻¹:σ = s:s/(4G) + p²/(2K) [J/m³] of the isotropic
    law (plane strain: σzz included), K = λ + 2G/3, p the mean stress."""
    p = (sxx + syy + szz) / 3.0
    dx = sxx - p
    dy = syy - p
    dz = szz - p
    return ((dx * dx + dy * dy + dz * dz + 2.0 * sxy * sxy) / (4.0 * G)
            + p * p / (2.0 * (lam + 2.0 * G / 3.0)))


@njit(cache=True, inline="always")  # takes `mats`: see INLINE_NOTE
def fail_if_torn(sxx, syy, szz, sxy, T, mats, m, eqps=0.0):
    """The point fails now if ``T ≥ T_crit`` of row ``m``: loss of cohesion, its stress becomes
    :func:`failed_stress` of itself with no further strain (the compressive pressure remains;
    with μ_f > 0 the deviator is capped at ``min(μ_f p, σ_f(ε̄p)/√3)``, not zeroed; ``eqps`` the
    point's ε̄p for that bound).

    Returns ``(σxx, σyy, σzz, σxy, failed, Δe_release)``: the stress unchanged, False and 0 below
    T_crit; else the failed stress, True and the released elastic energy density
    ``e(σ) − e(σ_failed)`` [J/m³] (:func:`elastic_energy_density`). Both engines' failure goes
    through it (FE in :func:`material_update`, SPH on its kernel-averaged T in
    :mod:`sph.tearing`).
    """
    if T < mats[m, M_TCRIT]:
        return sxx, syy, szz, sxy, False, 0.0
    lam = mats[m, M_LAM]
    G = mats[m, M_G]
    e0 = elastic_energy_density(sxx, syy, szz, sxy, lam, G)
    fxx, fyy, fzz, fxy, _ = failed_stress(sxx, syy, szz, sxy, 0.0, 0.0, 0.0, eqps, mats, m)
    return fxx, fyy, fzz, fxy, True, e0 - elastic_energy_density(fxx, fyy, fzz, fxy, lam, G)


@njit(cache=True, inline="always")  # takes `mats`: see INLINE_NOTE
def material_update(sxx, syy, szz, sxy, dexx, deyy, dexy, wdt, eqps, T, failed, mats, m,
                    plastic, tearing, failure):
    """One material point through one increment: the sequence both engines run.

    Input: the stress at the start [Pa], the strain increment ``(Δεxx, Δεyy, Δεxy)`` and spin
    increment ``wdt`` (:func:`strain_increment`, after any B-bar correction), the state ε̄p, T
    and the failed flag, the material table ``mats`` and the row ``m``; switches ``plastic``
    (radial return for a plastic row, else Hooke), ``tearing`` (integrate T) and ``failure``
    (T ≥ T_crit fails the point).

    1. :func:`rotate_stress` (Jaumann, Hughes–Winget);
    2. failed point: :func:`failed_stress` (compressive pressure, and the frictional residual
       shear when μ_f > 0, its dissipation returned as Δw_p); else plastic:
       :func:`radial_return`; else :func:`elastic_update`;
    3. ``tearing``: T += :func:`tearing_increment` at the returned stress;
    4. ``failure``: :func:`fail_if_torn` — at T ≥ T_crit the point fails now: the stress
       becomes ``failed_stress`` of it with no further strain, and the elastic energy density
       that this releases, ``e(σ) − e(σ_failed)`` (:func:`elastic_energy_density`), is returned.

    Returns ``(σxx, σyy, σzz, σxy, ε̄p, Δε̄p, Δw_p, T, failed, Δe_release)`` with Δw_p the
    plastic work per volume of the increment [J/m³] (for a failed point: the frictional
    dissipation of its shear return; Δε̄p = 0 there) and Δe_release the released energy [J/m³].
    """
    lam = mats[m, M_LAM]
    G = mats[m, M_G]
    sxx, syy, szz, sxy = rotate_stress(sxx, syy, szz, sxy, wdt)
    deq = 0.0
    dwp = 0.0
    rel = 0.0
    if failed:
        sxx, syy, szz, sxy, dwp = failed_stress(sxx, syy, szz, sxy, dexx, deyy, dexy, eqps,
                                                mats, m)
    elif plastic and mats[m, M_PLASTIC] > 0.0:
        sxx, syy, szz, sxy, eqps, deq, dwp = radial_return(
            sxx, syy, szz, sxy, dexx, deyy, dexy, eqps, lam, G, mats[m, M_SY], mats[m, M_A],
            mats[m, M_N], mats[m, M_EL])
        if tearing:
            T += tearing_increment(sxx, syy, szz, sxy, deq, mats[m, M_MTEAR])
            if failure:
                sxx, syy, szz, sxy, failed, rel = fail_if_torn(sxx, syy, szz, sxy, T, mats, m,
                                                               eqps)
    else:
        sxx, syy, szz, sxy = elastic_update(sxx, syy, szz, sxy, dexx, deyy, dexy, lam, G)
    return sxx, syy, szz, sxy, eqps, deq, dwp, T, failed, rel
