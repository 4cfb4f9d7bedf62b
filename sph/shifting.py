r"""Particle shifting (δ⁺-SPH form), the ``particle_shifting`` effect.

Under sustained tension SPH particles pair up and open voids (the tensile instability); the
particle arrangement, not the material, turns porous. Shifting moves each particle a small
distance down the gradient of the particle concentration, off its material path, and carries
the state to the new position (an ALE step of one particle)::

    ∇C̃_i = Σ_j V_j [1 + R (W_ij / W(Δp, h_ij))⁴] ∇_i W_ij     (Lind et al. 2012, JCP 231;
                                                                 Sun et al. 2017, CPC 211)
    δr_i = −A h_i U Δt ∇C̃_i

``R`` (``repulsion``) adds a short-range push against pairing (``Δp = h_ij / (h/Δx)`` the
initial spacing). ``A h U Δt`` is the δ⁺-SPH coefficient ``CFL·Ma·(2h)²`` written with the
step taken: ``CFL·Ma = U Δt (c + U) / (h c) ≈ U Δt / h``, so ``A = 4`` is Sun et al.'s value
(the default is ``A = 1``, see the measurements below);
``U`` is the root-mean-square speed of the particles that may be shifted, at the step (δ⁺-SPH
uses a reference maximum speed; the RMS is that of the bulk, not of one fast particle at the
tool tip; in the cutting frame the tool is fixed, so it is about the cutting speed; like
δ⁺-SPH's Mach number it is not Galilean invariant: a still body is not shifted). The shift per
unit time then depends neither on the time step nor on mass scaling. It is capped at
``max_shift`` × the particle's spacing per application.

``every = k`` applies the shift on every k-th step with Δt the time since the last one (the
same shift per unit time, the two passes k times less often; the hook's clock ``ps_clock`` is
checkpointed). The baseline takes k = 2 (issue 12). At 16 across t0 (f = 25, three workpiece
lengths each) Fc is 112.1 ± 1.3 N/mm with k = 1, 110.3 ± 2.1 with k = 2 and 102.8 ± 4.3 with
k = 4: with k = 4 the chip stood off the rake face late in the cut and the force fell to
89–105 over the last t0 of travel, while k = 4 at 6 and 12 across (122.3 ± 0.7, 113.4 ± 3.7)
and 24 across over 2 t0 (``notes/issue12/shift_every4_r24_f25_strip.png``) showed nothing.
A step at 16 across on 1 thread: 7.4 ms with k = 1, 5.4 ms with k = 4.

Free surfaces (and the workpiece's faces on the tool: the kernel sums see only the same body)
must not be pushed outwards: with the Shepard sum ``S_i = Σ_j V_j W_ij`` (self included; 1 in
the bulk, 0.76 on the face of a square lattice at h = 1.3 Δx, 0.99 one row in) a particle with
``S_i < surface`` or with such a neighbour keeps only the tangential part
``(I − n n) δr`` (Sun et al. 2017), ``n`` the direction of ∇S at itself or, in the second case,
at its nearest surface neighbour. A particle with a neighbour of another smoothing length (the
boundary between resolution bands, where ∇C̃ ≠ 0 on the ordered lattice) or a prescribed
velocity component is not shifted, nor is one on a prescribed separation locus (the row's
``shift_mask``: separation ``cut_line`` parts the particles of a band, which must then stay
material points; shifting them too let the failed band pile up on the rake face and run ahead
of the tip at 12 across, Fc falling from ~105 to ~40 N/mm over the cut).

The state is carried by a first-order Taylor step, for σ (4 components), ε̄p, T, ρ and v::

    φ_i ← φ_i + δr_i · ∇φ_i,      ∇φ_i = C_i Σ_j V_j (φ_j − φ_i) ∇_i W_ij

with the Bonet–Lok correction ``C_i = B_i^{-T}`` of :mod:`sph.physics` computed here whether or
not ``kernel_correction`` is on, so a linear field is carried exactly (where ``det B > 10⁻²``;
elsewhere the plain gradient). Each carried value is then limited to the range of the values of
i and its neighbours (no new extremum: where the gradient is ill-conditioned, at the tool tip
or an opening surface, the unlimited step put GPa stresses and −0.4 J/m of energy on single
particles of the baseline at 12 across and the run blew up); a linear field on a full support
is inside that range and still carried exactly. Failed particles (pressure only, on the
separation locus) are not shifted. Masses do not change; the momentum changes by ``Σ m'_i ∇v_i δr_i``
(zero for a uniform velocity); the kinetic and elastic energy the step changes go to
``shift_w`` (the energy term ``other``), so the balance stays closed and the term is reported.

Measured on the baseline (quick mass scaling f = 25, steady Fc ± batch-means standard error,
N/mm): without shifting 95.4 ± 2.5 / 82.1 ± 2.8 at 6 / 12 cells across t0, the chip disordered
(at 12 across 5 % of the chip particles have a neighbour closer than 0.31 Δ: pairs). Shifting
removes the pairing (that 5th percentile 0.76–0.86 Δ, nearest-neighbour scatter 0.07–0.10 Δ
against 0.19–0.20 Δ) and the chip stays one piece, but Fc at 12 across depends on A and not
monotonically: 70.1 ± 1.3 (A = 0.5), 102.8 ± 1.2 (A = 1), 89.5 ± 1.6 (A = 2), 69.1 ± 2.3
(A = 4); in every case the contact reading is ~100 N/mm at mid-cut and the low values come
from late steady windows after the thick chip stands up off the rake face. With A = 1 (the
default: the best of those four, not a converged choice) 101.1 ± 1.7 / 105.6 ± 1.3 /
102.8 ± 1.2 at 6 / 9 / 12 across.

Two passes (:func:`surface_pass`, then :func:`shift_pass`), each reading the state at the start
of the step, so the result does not depend on the order of the particles.
"""

from __future__ import annotations

import math

from numba import njit, prange

from cutting.laws import M_G, M_LAM, elastic_energy_density

from .smoothing_kernel import inv_w_spacing, w_cubic, w_over_w_spacing


@njit(cache=True, parallel=True)
def surface_pass(x, h, V, pj, pn, pF, pW, S, nrm, uni):
    """Shepard sum S_i (self included), the unit direction of ∇S_i in ``nrm`` (zero when ∇S_i
    vanishes) and ``uni[i]`` = 1 when every neighbour has particle i's smoothing length;
    ``V`` (n,) the volumes m/ρ (formed once a step by the hook, not once a pair).
    Pairs and kernel values: the step's pair geometry of
    :func:`sph.physics.velocity_gradient` (the same positions: shifting runs after the
    forces), which holds the pairs inside the support and leaves out those across an open
    crack (separation ``crack``): its faces are free surfaces here."""
    n = x.shape[0]
    for i in prange(n):
        xi = x[i, 0]
        yi = x[i, 1]
        hi = h[i]
        s = V[i] * w_cubic(0.0, hi)
        gx = 0.0
        gy = 0.0
        same = 1
        for k in range(pn[i]):
            j = pj[i, k]
            if abs(h[j] - hi) > 1e-9 * hi:
                same = 0
            Vj = V[j]
            s += Vj * pW[i, k]
            F = pF[i, k]
            gx += Vj * F * (xi - x[j, 0])
            gy += Vj * F * (yi - x[j, 1])
        S[i] = s
        g = math.sqrt(gx * gx + gy * gy)
        nrm[i, 0] = gx / g if g > 0.0 else 0.0
        nrm[i, 1] = gy / g if g > 0.0 else 0.0
        uni[i] = same


@njit(cache=True)
def _step(d, lo, hi, fj, fi, w):
    """One neighbour's part of a field's Taylor step and range: ``d + (φ_j − φ_i) w`` and the
    range widened by φ_j (inlined: the sums stay in registers)."""
    return d + (fj - fi) * w, min(lo, fj), max(hi, fj)


@njit(cache=True)
def _clip(a, lo, hi):
    return min(max(a, lo), hi)


@njit(cache=True, parallel=True)
def shift_pass(x, v, rho, mass, V, minert, h, spacing, sig, eqps, T, failed, pj, pn, pF, pW, mask,
               S, nrm, uni, dcoef, cap, rep, q0, surface, mat_id, mats, x_out, v_out, rho_out,
               sig_out, eq_out, T_out, dr, shift_w):
    """Shift of every particle (``dcoef`` = A U Δt, ``cap`` × spacing at most, ``rep`` = R,
    ``q0`` = Δp/h; ``V`` the volumes m/ρ, as :func:`surface_pass`) and its Taylor-carried
    state into the ``*_out`` arrays; the shift in ``dr``; the kinetic and elastic energy it
    removes added to ``shift_w``. Two loops over a particle's pairs: the concentration
    gradient, B and the surface test give the shift δr; then, only for a particle that
    moves, ``δr · ∇φ = Σ_j V_j (φ_j − φ_i) (∇W_ij · Cᵀδr)`` for each field φ and the range
    of φ over the particle and its neighbours (the state stays in registers: a third of the
    cost of keeping 18 gradient sums in memory).
    ``eqps``/``T`` (and their outputs) are None when their effect is off, ``failed`` when
    failure is off (failed particles are not shifted). Pairs: as :func:`surface_pass` (no
    gradient, concentration or range across an open crack)."""
    n = x.shape[0]
    iw0 = inv_w_spacing(q0)  # the repulsion's W_ij / W(Δp, h_ij) without a kernel call
    for i in prange(n):
        x_out[i, 0] = x[i, 0]
        x_out[i, 1] = x[i, 1]
        v_out[i, 0] = v[i, 0]
        v_out[i, 1] = v[i, 1]
        rho_out[i] = rho[i]
        for a in range(4):
            sig_out[i, a] = sig[i, a]
        if eqps is not None:
            eq_out[i] = eqps[i]
        if T is not None:
            T_out[i] = T[i]
        dr[i, 0] = 0.0
        dr[i, 1] = 0.0
        if mask[i] == 0 or uni[i] == 0 or pn[i] == 0:
            continue
        if failed is not None:
            if failed[i] != 0:
                continue
        xi = x[i, 0]
        yi = x[i, 1]
        hi = h[i]
        b00 = 0.0
        b01 = 0.0
        b10 = 0.0
        b11 = 0.0
        cx = 0.0
        cy = 0.0
        near = S[i] < surface
        nx = nrm[i, 0]
        ny = nrm[i, 1]
        rnear = 1e300
        for k in range(pn[i]):
            j = pj[i, k]
            ex = xi - x[j, 0]
            ey = yi - x[j, 1]
            hij = 0.5 * (hi + h[j])
            F = pF[i, k]
            gx = F * ex
            gy = F * ey
            Vj = V[j]
            b00 -= Vj * ex * gx
            b01 -= Vj * ex * gy
            b10 -= Vj * ey * gx
            b11 -= Vj * ey * gy
            f2 = w_over_w_spacing(pW[i, k], hij, iw0)
            f2 = f2 * f2
            fw = 1.0 + rep * (f2 * f2)
            cx += Vj * fw * gx
            cy += Vj * fw * gy
            r2 = ex * ex + ey * ey
            if S[i] >= surface and S[j] < surface and r2 < rnear:
                near = True
                rnear = r2
                nx = nrm[j, 0]
                ny = nrm[j, 1]
        sx = -dcoef * hi * cx
        sy = -dcoef * hi * cy
        if near:
            sn = sx * nx + sy * ny
            sx -= sn * nx
            sy -= sn * ny
        s = math.sqrt(sx * sx + sy * sy)
        lim = cap * spacing[i]
        if s > lim:
            sx *= lim / s
            sy *= lim / s
        if sx == 0.0 and sy == 0.0:
            continue
        c00 = 1.0
        c01 = 0.0
        c10 = 0.0
        c11 = 1.0
        det = b00 * b11 - b01 * b10
        if det > 1.0e-2:
            c00 = b11 / det
            c01 = -b10 / det
            c10 = -b01 / det
            c11 = b00 / det
        # δr · ∇φ with ∇φ = C G:  δr · C G = (Cᵀ δr) · G
        tx = c00 * sx + c10 * sy
        ty = c01 * sx + c11 * sy
        # the fields at i (σxx, σyy, σzz, σxy, vx, vy, ρ, ε̄p, T), their steps along δr and
        # their range over i and its neighbours
        s0 = sig[i, 0]
        s1 = sig[i, 1]
        s2 = sig[i, 2]
        s3 = sig[i, 3]
        u0 = v[i, 0]
        u1 = v[i, 1]
        p0 = rho[i]
        q_e = 0.0
        q_t = 0.0
        if eqps is not None:
            q_e = eqps[i]
        if T is not None:
            q_t = T[i]
        d_s0 = d_s1 = d_s2 = d_s3 = d_u0 = d_u1 = d_p = d_e = d_t = 0.0
        lo_s0 = hi_s0 = s0
        lo_s1 = hi_s1 = s1
        lo_s2 = hi_s2 = s2
        lo_s3 = hi_s3 = s3
        lo_u0 = hi_u0 = u0
        lo_u1 = hi_u1 = u1
        lo_p = hi_p = p0
        lo_e = hi_e = q_e
        lo_t = hi_t = q_t
        for k in range(pn[i]):
            j = pj[i, k]
            w = V[j] * pF[i, k] * ((xi - x[j, 0]) * tx + (yi - x[j, 1]) * ty)
            d_s0, lo_s0, hi_s0 = _step(d_s0, lo_s0, hi_s0, sig[j, 0], s0, w)
            d_s1, lo_s1, hi_s1 = _step(d_s1, lo_s1, hi_s1, sig[j, 1], s1, w)
            d_s2, lo_s2, hi_s2 = _step(d_s2, lo_s2, hi_s2, sig[j, 2], s2, w)
            d_s3, lo_s3, hi_s3 = _step(d_s3, lo_s3, hi_s3, sig[j, 3], s3, w)
            d_u0, lo_u0, hi_u0 = _step(d_u0, lo_u0, hi_u0, v[j, 0], u0, w)
            d_u1, lo_u1, hi_u1 = _step(d_u1, lo_u1, hi_u1, v[j, 1], u1, w)
            d_p, lo_p, hi_p = _step(d_p, lo_p, hi_p, rho[j], p0, w)
            if eqps is not None:
                d_e, lo_e, hi_e = _step(d_e, lo_e, hi_e, eqps[j], q_e, w)
            if T is not None:
                d_t, lo_t, hi_t = _step(d_t, lo_t, hi_t, T[j], q_t, w)
        dr[i, 0] = sx
        dr[i, 1] = sy
        x_out[i, 0] = xi + sx
        x_out[i, 1] = yi + sy
        sig_out[i, 0] = _clip(s0 + d_s0, lo_s0, hi_s0)
        sig_out[i, 1] = _clip(s1 + d_s1, lo_s1, hi_s1)
        sig_out[i, 2] = _clip(s2 + d_s2, lo_s2, hi_s2)
        sig_out[i, 3] = _clip(s3 + d_s3, lo_s3, hi_s3)
        nvx = _clip(u0 + d_u0, lo_u0, hi_u0)
        nvy = _clip(u1 + d_u1, lo_u1, hi_u1)
        v_out[i, 0] = nvx
        v_out[i, 1] = nvy
        rho_out[i] = _clip(p0 + d_p, lo_p, hi_p)
        if eqps is not None:
            eq_out[i] = _clip(q_e + d_e, lo_e, hi_e)
        if T is not None:
            T_out[i] = _clip(q_t + d_t, lo_t, hi_t)
        lam = mats[mat_id[i], M_LAM]
        G = mats[mat_id[i], M_G]
        e0 = V[i] * elastic_energy_density(sig[i, 0], sig[i, 1], sig[i, 2],
                                                       sig[i, 3], lam, G)
        e1 = mass[i] / rho_out[i] * elastic_energy_density(sig_out[i, 0], sig_out[i, 1],
                                                           sig_out[i, 2], sig_out[i, 3], lam, G)
        k0 = v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1]
        k1 = nvx * nvx + nvy * nvy
        shift_w[i] -= 0.5 * minert[i] * (k1 - k0) + (e1 - e0)
