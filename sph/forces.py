r"""The force passes of the SPH step (numba): the stress matrix and the internal force.

Split from :mod:`sph.physics` (whose docstring gives the notation and the equations); the engine
calls them as ``sph.physics.stress_matrix`` / ``sph.physics.internal_force`` (re-exported there).
"""

from __future__ import annotations

import math

from numba import njit, prange

from .jit import PAIR_PASS
from .smoothing_kernel import inv_w_spacing, w_over_w_spacing


@njit(cache=True, parallel=True)
def stress_matrix(sig, rho, C, A, R, as_eps, body=None, as_skip=-1):
    """The stress matrix ``A = σ C`` read by :func:`internal_force` (σ when C is None) and,
    when R is not None, Monaghan's artificial stress ``R = −ε σ'/ρ²`` on the tensile principal
    stresses σ' (rotated back to x, y), zero on the particles of body ``as_skip``: the engine
    leaves the elastic tool out (at small strain it shows no tensile instability; with the
    term on it, its lattice paired up from 1.5 t0 of travel at 24 across t0, and the chip's
    force moved with it: notes/issue10_artificial_stress.md)."""
    n = sig.shape[0]
    for i in prange(n):
        sxx = sig[i, 0]
        syy = sig[i, 1]
        sxy = sig[i, 3]
        if C is not None:
            A[i, 0] = sxx * C[i, 0] + sxy * C[i, 2]
            A[i, 1] = sxx * C[i, 1] + sxy * C[i, 3]
            A[i, 2] = sxy * C[i, 0] + syy * C[i, 2]
            A[i, 3] = sxy * C[i, 1] + syy * C[i, 3]
        else:
            A[i, 0] = sxx
            A[i, 1] = sxy
            A[i, 2] = sxy
            A[i, 3] = syy
        if R is not None and body is not None and body[i] == as_skip:
            R[i, 0] = 0.0
            R[i, 1] = 0.0
            R[i, 2] = 0.0
        elif R is not None:
            # principal in-plane stresses s1 ≥ s2; R' = −ε σ'/ρ² where σ' > 0, rotated back
            # without angles: R = r2 I + (r1 − r2) P1, P1 = (σ − s2 I)/(s1 − s2)
            cc = 0.5 * (sxx + syy)
            rr = math.sqrt(0.25 * (sxx - syy) ** 2 + sxy * sxy)
            s1 = cc + rr
            s2 = cc - rr
            ir2 = 1.0 / (rho[i] * rho[i])
            r1 = -as_eps * s1 * ir2 if s1 > 0.0 else 0.0
            r2 = -as_eps * s2 * ir2 if s2 > 0.0 else 0.0
            a = (r1 - r2) / (2.0 * rr) if rr > 0.0 else 0.0
            R[i, 0] = r2 + a * (sxx - s2)
            R[i, 1] = r2 + a * (syy - s2)
            R[i, 2] = a * sxy


@njit(cache=True, error_model="numpy")
def monaghan_q(i, j, v, ex, ey, r2, hij, c0, rho, mass, av):
    """Monaghan's pair term ``m_i m_j Π_ij`` of :func:`internal_force` (0 unless the pair
    approaches): ``Π_ij = (−α c̄ μ_ij + β μ_ij²)/ρ̄``, ``μ_ij = h_ij v_ij·x_ij / (r² + 0.01 h_ij²)``
    with the true masses, density and wave speed ``c0``."""
    vr = min((v[i, 0] - v[j, 0]) * ex + (v[i, 1] - v[j, 1]) * ey, 0.0)
    mu = hij * vr / (r2 + 0.01 * hij * hij)
    cij = 0.5 * (c0[i] + c0[j])
    rij = 0.5 * (rho[i] + rho[j])
    return mass[i] * mass[j] * (-av[0] * cij * mu + av[1] * mu * mu) / rij


@njit(**PAIR_PASS)
def internal_force(x, v, vol, mass, rho, h, c0, A, pj, pn, pF, pW, force, av, visc_w, R, as_n,
                   as_wdp, other_w, dt, pcn=None, sig=None, as_w=None):
    """Force (n, 2) [N/m] from the stress matrix A, plus Monaghan viscosity (``av`` = (α, β),
    or None; true masses, density and wave speed ``c0``, so that its stress does not depend on
    mass scaling) and artificial stress (``R``, or None; ``as_n`` the exponent, None for the
    usual n = 4, ``as_wdp`` = q of the initial spacing Δp/h). The work of the numerical terms
    goes to visc_w, and to ``as_w`` (given with R) for the artificial stress: that term is not
    conservative, and in plastic flow it feeds energy in (its work is negative:
    notes/issue10_artificial_stress.md).
    Pairs and kernel values: the step's pair geometry of :func:`velocity_gradient`.

    Pairs across an open crack (``pcn`` not None, :func:`sph.physics.velocity_gradient`)
    carry neither shear nor tension: the crack faces act on each other frictionlessly through
    the compressive pressure alone, ``m_i dv_i/dt ∋ −V_i V_j (p⁺_i + p⁺_j) ∇_i W_ij``
    (``sig`` (n, 4) the stresses, p⁺ = ⟨−tr σ/3⟩; the uncorrected gradient: a central force, so linear and
    angular momentum are kept), plus the same Monaghan viscosity on approach. The pressure acts
    on every pair across the crack inside the kernel support (2 h_ij ≈ 2.6 spacings), not only
    on faces in contact: compressed faces near the tool push apart while a gap opens (review,
    not changed: the measured runs of notes/crack_model.md use this law). Those pairs take no
    part in L, so the work of that pressure is not stress work: it goes to other_w."""
    n = x.shape[0]
    cap = pj.shape[1]
    iw0 = inv_w_spacing(as_wdp)  # f_ij = W_ij / W(Δp, h_ij) without a kernel call a pair
    for i in prange(n):
        xi = x[i, 0]
        yi = x[i, 1]
        hi = h[i]
        Vi = vol[i]
        a00 = A[i, 0]
        a01 = A[i, 1]
        a10 = A[i, 2]
        a11 = A[i, 3]
        fx = 0.0
        fy = 0.0
        fvx = 0.0
        fvy = 0.0
        fax = 0.0
        fay = 0.0
        for k in range(pn[i]):
            j = pj[i, k]
            ex = xi - x[j, 0]
            ey = yi - x[j, 1]
            r2 = ex * ex + ey * ey
            hij = 0.5 * (hi + h[j])
            F = pF[i, k]
            gx = F * ex
            gy = F * ey
            VV = Vi * vol[j]
            fx += VV * ((a00 + A[j, 0]) * gx + (a01 + A[j, 1]) * gy)
            fy += VV * ((a10 + A[j, 2]) * gx + (a11 + A[j, 3]) * gy)
            if av is not None:
                q = monaghan_q(i, j, v, ex, ey, r2, hij, c0, rho, mass, av)
                fvx -= q * gx
                fvy -= q * gy
            if R is not None:
                # branch-free (most pairs have R_i + R_j = 0, at random): r2 + 1e-12 h_ij²
                # keeps a coincident pair (e = 0, so rn = 0) finite
                rn = ((R[i, 0] + R[j, 0]) * ex * ex + (R[i, 1] + R[j, 1]) * ey * ey
                      + 2.0 * (R[i, 2] + R[j, 2]) * ex * ey) / (r2 + 1e-12 * hij * hij)
                fq = w_over_w_spacing(pW[i, k], hij, iw0)
                if as_n is None:  # n = 4 (pruned at compile time: a power in the
                    fq = fq * fq      # loop, even one never taken, costs 3× the pass)
                    fq = fq * fq
                else:
                    fq = fq ** as_n
                q = mass[i] * mass[j] * rn * fq
                fax += q * gx
                fay += q * gy
        if pcn is not None:
            fpx = 0.0
            fpy = 0.0
            for c in range(pcn[i]):
                k = cap - 1 - c
                j = pj[i, k]
                ex = xi - x[j, 0]
                ey = yi - x[j, 1]
                r2 = ex * ex + ey * ey
                hij = 0.5 * (hi + h[j])
                F = pF[i, k]
                pij = max(-((sig[i, 0] + sig[i, 1] + sig[i, 2]) / 3.0), 0.0) + max(
                    -((sig[j, 0] + sig[j, 1] + sig[j, 2]) / 3.0), 0.0)
                if pij > 0.0:
                    q = -Vi * vol[j] * pij * F
                    fpx += q * ex
                    fpy += q * ey
                if av is not None:
                    q = monaghan_q(i, j, v, ex, ey, r2, hij, c0, rho, mass, av)
                    fvx -= q * F * ex
                    fvy -= q * F * ey
            fx += fpx
            fy += fpy
            other_w[i] -= (fpx * v[i, 0] + fpy * v[i, 1]) * dt
        force[i, 0] = fx + fvx + fax
        force[i, 1] = fy + fvy + fay
        if visc_w is not None:
            visc_w[i] -= (fvx * v[i, 0] + fvy * v[i, 1]) * dt
        if R is not None:
            as_w[i] -= (fax * v[i, 0] + fay * v[i, 1]) * dt
