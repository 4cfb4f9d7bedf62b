r"""The compiled particle kernels of the SPH step, one per algorithm phase (numba).

Notation: ``V_i = m_i / ρ_i`` (true mass and density, frozen for the whole step so that every
pass sees the same volumes: the angular-momentum identity of the corrected form needs it),
``g = ∇_i W_ij = F(r, h_ij) (x_i − x_j)``, ``C_i`` the kernel-gradient correction (identity
when the effect is off), ``g̃ = C_i g``.

* :func:`velocity_gradient` — ``L_i = Σ_j V_j (v_j − v_i) ⊗ C_i g`` (``L_ab = ∂v_a/∂x_b``);
  with ``kernel_correction`` first ``C_i = B_i^{-T}``, ``B_i = Σ_j V_j (x_j − x_i) ⊗ g``
  (Bonet & Lok 1999), so that L is exact for linear velocity fields; with
  ``conservative_smoothing`` also the Shepard sum ``S_i = Σ_j V_j W_ij`` (self included);
  it also keeps the step's pair geometry (the pairs inside the support with their F and W),
  which :func:`internal_force` and conservative smoothing read instead of evaluating the
  kernel again (one kernel evaluation a pair and step instead of three).
* :func:`update_stress` — continuity ``ρ̇ = −ρ tr L`` and the one material update of
  :mod:`cutting.laws` (:func:`~cutting.laws.material_update`: Jaumann rotation, Hooke / J2
  radial return / the failed-point law, called, never copied): a failed particle keeps a
  compressive mean stress and, with the material's ``failed_friction`` μ_f > 0, a frictional
  shear √J2 ≤ μ_f p (its dissipation is booked as plastic work in ``wp``). Tearing is off
  there: the ``failure`` row's pass (:mod:`sph.tearing`, after conservative smoothing)
  integrates T from the kernel-averaged stress and fails particles through the same one-point
  law.
* :func:`stress_matrix` — ``A = σ C`` and Monaghan's artificial stress tensor
  ``R_i = −ε σ'_i / ρ_i²`` on the tensile principal stresses (Monaghan 2000; Gray, Monaghan &
  Swift 2001).
* :func:`internal_force` — momentum (Bonet–Lok variational form, conserving linear and angular
  momentum exactly when C is on)::

      m_i dv_i/dt = Σ_j V_i V_j (σ_i C_i + σ_j C_j) g
                    − Σ_j m_i m_j Π_ij g                           Monaghan viscosity
                    + Σ_j m_i m_j (r̂·(R_i + R_j)·r̂) f_ij^n g         artificial stress

  ``Π_ij = (−α c̄ μ_ij + β μ_ij²)/ρ̄`` for approaching pairs, ``μ_ij = h_ij v_ij·x_ij /
  (r² + 0.01 h_ij²)`` (Monaghan 1992), ``f_ij = W(r)/W(Δp)``. Mass scaling (factor f, inertial
  masses m' = f m, the wave speed of the time step c/√f) is *neutral* to the viscosity: Π uses
  the true masses m, the true density ρ and the true wave speed c0 of the material, so its
  stress ``ρ Π`` is that of the unscaled material; only the acceleration, force / m', is
  scaled, as for every other force. (With m', ρ' = fρ and c/√f the linear term grew like √f,
  the quadratic one like f.) The artificial-stress pair term is
  projected on the pair axis (a central force), so angular momentum is conserved; this differs
  from Monaghan's tensor form only by the transverse part.
* conservative smoothing (the effect's own phase): :mod:`sph.smoothing`.
* contact with the tool: :mod:`sph.contact` (the law of :mod:`cutting.contact`).
* :func:`kick`, :func:`drift` — the leapfrog halves; prescribed velocity components and their
  reactions (the external work).

Energy accumulators are per particle (summed only at output): nothing is reduced per step
except the maximum displacement and speed (chunked, race free).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from cutting.laws import (
    M_G,
    M_LAM,
    elastic_energy_density,
    material_update,
    strain_increment,
)

from .smoothing_kernel import grad_factor, grad_factor_s, scales, w_cubic, w_cubic_s


@njit(cache=True)
def elastic_energy(sig, mat_id, mats, vol):
    """Total stored elastic energy Σ V_i ½ σ_i:C⁻¹:σ_i [J/m] (the law of :mod:`cutting.laws`).
    Serial, in particle order: the sum does not depend on the thread count (read at output
    only, it costs little)."""
    n = sig.shape[0]
    e = 0.0
    for i in range(n):
        m = mat_id[i]
        e += vol[i] * elastic_energy_density(sig[i, 0], sig[i, 1], sig[i, 2], sig[i, 3],
                                             mats[m, M_LAM], mats[m, M_G])
    return e


@njit(cache=True, parallel=True)
def velocity_gradient(x, v, vol, h, nbr, nn, L, C, S, pj, pn, pF, pW, ks, side=None,
                      parted=None, pcn=None):
    """Velocity gradient L (n, 4) = (Lxx, Lxy, Lyx, Lyy); optional correction C (n, 4) and
    Shepard sums S (n,) (None when their effect is off).

    Also the step's pair geometry, for the later pair passes of the step (the positions do not
    change until the next drift): ``pj[i, :pn[i]]`` the neighbours of ``nbr`` inside the
    support ``r < 2 h_ij`` (list order kept), ``pF`` their ``F = grad_factor(r, h_ij)`` and
    ``pW`` (None when no pass reads it) their ``W(r, h_ij)`` — the very values the later passes
    computed themselves before, so their sums are bit for bit the same. ``ks`` (n, 3): each
    particle's kernel normalisations ``(σ/h⁴, σ/h², 1/h)`` (:func:`kernel_scales`), used for the
    pairs of equal h (then ``h_ij = h_i`` exactly): two divisions a pair fewer, same bits.

    Parted pairs (the ``crack`` separation model, :mod:`sph.tearing`; None
    otherwise): ``side`` (n,) int8 the side of the cut line a particle belongs to (+1 / −1, 0
    off the workpiece: where it started, or where it was when it parted), ``parted`` (n,) uint8
    the torn locus particles; a pair with
    ``side_i ≠ side_j`` and ``parted_i or parted_j`` is across an open crack. Such pairs take no
    part in L, C or S (nor in any later pass that reads ``pj[i, :pn[i]]``): they are stored from
    the end of the buffers, ``pj[i, cap − 1 − c]`` for ``c < pcn[i]``, where
    :func:`internal_force` finds them for the crack faces' contact."""
    n = x.shape[0]
    cap = pj.shape[1]
    corr = C is not None
    for i in prange(n):
        xi = x[i, 0]
        yi = x[i, 1]
        hi = h[i]
        vix = v[i, 0]
        viy = v[i, 1]
        ksF = ks[i, 0]  # loaded once: the stores below could alias them for the compiler
        ksW = ks[i, 1]
        ih = ks[i, 2]
        hi2 = 2.0 * hi
        si = 0
        pi = False
        if side is not None:
            si = side[i]
            pi = parted[i] != 0
        cnt = 0
        ncut = 0
        # one pass over the list: the pair geometry, B (with the correction) and the
        # uncorrected gradient Lr = Σ V_j (v_j − v_i) ⊗ g; then L = Lr Cᵀ, since
        # (C g)_b = C_bc g_c (exact for linear fields as before: Lr = G B and Cᵀ = B⁻¹)
        b00 = 0.0
        b01 = 0.0
        b10 = 0.0
        b11 = 0.0
        l00 = 0.0
        l01 = 0.0
        l10 = 0.0
        l11 = 0.0
        s = 0.0
        for k in range(nn[i]):
            j = nbr[i, k]
            ex = xi - x[j, 0]
            ey = yi - x[j, 1]
            r = math.sqrt(ex * ex + ey * ey)
            slot = cnt
            cut = False
            if side is not None:
                if side[j] != si and (pi or parted[j] != 0):
                    cut = True
                    slot = cap - 1 - ncut
            if h[j] == hi:  # h_ij = h_i: the particle's own normalisations
                if r >= hi2:
                    continue
                F = grad_factor_s(r, hi, ih, ksF)
                if pW is not None:
                    W = w_cubic_s(r, ih, ksW)
                    pW[i, slot] = W
            else:
                hij = 0.5 * (hi + h[j])
                if r >= 2.0 * hij:
                    continue
                F = grad_factor(r, hij)
                if pW is not None:
                    W = w_cubic(r, hij)
                    pW[i, slot] = W
            pF[i, slot] = F
            pj[i, slot] = j
            if cut:
                ncut += 1
                continue
            cnt += 1
            Vj = vol[j]
            gx = F * ex
            gy = F * ey
            if corr:
                b00 -= Vj * ex * gx
                b01 -= Vj * ex * gy
                b10 -= Vj * ey * gx
                b11 -= Vj * ey * gy
            dvx = Vj * (v[j, 0] - vix)
            dvy = Vj * (v[j, 1] - viy)
            l00 += dvx * gx
            l01 += dvx * gy
            l10 += dvy * gx
            l11 += dvy * gy
            if S is not None:
                s += Vj * W
        pn[i] = cnt
        if pcn is not None:
            pcn[i] = ncut
        if corr:
            c00 = 1.0
            c01 = 0.0
            c10 = 0.0
            c11 = 1.0
            det = b00 * b11 - b01 * b10
            # well-supported particle: C = B^{-T}; else no correction. With a crack (side set)
            # also none on an open crack face, and, for every particle, none below a half
            # support (det B ≈ 1/4 at a straight free edge): a particle the crack leaves with
            # a few neighbours at the tool's edge otherwise took a large C, and its step
            # became unstable
            ok = det > 1.0e-2
            if side is not None:
                ok = det > 0.2 and ncut == 0
            if ok:
                c00 = b11 / det
                c01 = -b10 / det
                c10 = -b01 / det
                c11 = b00 / det
            C[i, 0] = c00
            C[i, 1] = c01
            C[i, 2] = c10
            C[i, 3] = c11
            # L_ab = Σ_c Lr_ac C_bc
            L[i, 0] = l00 * c00 + l01 * c01
            L[i, 1] = l00 * c10 + l01 * c11
            L[i, 2] = l10 * c00 + l11 * c01
            L[i, 3] = l10 * c10 + l11 * c11
        else:
            L[i, 0] = l00
            L[i, 1] = l01
            L[i, 2] = l10
            L[i, 3] = l11
        if S is not None:
            S[i] = s + vol[i] * w_cubic(0.0, hi)


@njit(cache=True)
def kernel_scales(h):
    """(n, 3): each particle's :func:`~sph.smoothing_kernel.scales`, ``(σ/h⁴, σ/h², 1/h)``."""
    out = np.empty((h.shape[0], 3))
    for i in range(h.shape[0]):
        out[i, 0], out[i, 1], out[i, 2] = scales(h[i])
    return out


@njit(cache=True, parallel=True)
def update_stress(L, dt, rho, mass, sig, mat_id, mats, eqps, wp, failed, deq, dsig):
    """Continuity ``ρ ← ρ (1 − tr Δε)`` and :func:`cutting.laws.material_update` (rotation,
    failed-point law / radial return / Hooke) of every particle, with tearing and failure off:
    SPH integrates T from a kernel-averaged stress in its own pass (:mod:`sph.tearing`), which
    reads the step's plastic-strain increment stored in ``deq``.

    ``eqps``/``wp`` (plasticity) and ``failed``/``deq`` (failure) are None when their effect is
    off: the compiled kernel then has no such branch. Plastic work goes to ``wp``. ``dsig``
    (conservative smoothing, else None) receives the stress increment of the step.
    """
    n = L.shape[0]
    plastic = eqps is not None
    for i in prange(n):
        mt = mat_id[i]
        dexx, deyy, dexy, wdt = strain_increment(L[i, 0], L[i, 1], L[i, 2], L[i, 3], dt)
        rho[i] = rho[i] * (1.0 - (dexx + deyy))
        eq = 0.0
        if plastic:
            eq = eqps[i]
        fi = False
        if failed is not None:
            fi = failed[i] != 0
        sxx, syy, szz, sxy, eq, dq, dwp, _, _, _ = material_update(
            sig[i, 0], sig[i, 1], sig[i, 2], sig[i, 3], dexx, deyy, dexy, wdt, eq, 0.0, fi,
            mats, mt, plastic, False, False)
        if plastic:
            eqps[i] = eq
            wp[i] += dwp * mass[i] / rho[i]
        if deq is not None:
            deq[i] = dq
        if dsig is not None:
            dsig[i, 0] = sxx - sig[i, 0]
            dsig[i, 1] = syy - sig[i, 1]
            dsig[i, 2] = szz - sig[i, 2]
            dsig[i, 3] = sxy - sig[i, 3]
        sig[i, 0] = sxx
        sig[i, 1] = syy
        sig[i, 2] = szz
        sig[i, 3] = sxy


@njit(cache=True, parallel=True)
def kick(v, force, fext, minert, dt, fix, vfix, reaction, ext_w, dt_next):
    """v ← v + (f + f_ext) Δt / m'; prescribed components are set to vfix and their reaction
    ``m'(v_fix − v)/Δt − f`` is stored; external work (reactions, f_ext) over the next drift."""
    n = v.shape[0]
    for i in prange(n):
        w = 0.0
        for a in range(2):
            f = force[i, a]
            if fext is not None:
                f += fext[i, a]
            if fix[i, a] != 0:
                rea = minert[i] * (vfix[i, a] - v[i, a]) / dt - f
                reaction[i, a] = rea
                v[i, a] = vfix[i, a]
                w += rea * vfix[i, a]
            else:
                v[i, a] += dt * f / minert[i]
            if fext is not None:
                w += fext[i, a] * v[i, a]
        ext_w[i] += w * dt_next


@njit(cache=True, parallel=True)
def drift(x, v, dt, xref, out):
    """x ← x + v Δt; ``out[c] = (max |x − x_ref|², max |v|²)`` over chunk c (race-free)."""
    n = x.shape[0]
    nch = out.shape[0]
    for c in prange(nch):
        lo = c * n // nch
        hi = (c + 1) * n // nch
        md = 0.0
        mv = 0.0
        for i in range(lo, hi):
            x[i, 0] += v[i, 0] * dt
            x[i, 1] += v[i, 1] * dt
            dx = x[i, 0] - xref[i, 0]
            dy = x[i, 1] - xref[i, 1]
            d2 = dx * dx + dy * dy
            v2 = v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1]
            if d2 > md:
                md = d2
            if v2 > mv:
                mv = v2
        out[c, 0] = md
        out[c, 1] = mv


# the force passes live in sph.forces; the step calls them from here
from .forces import internal_force, stress_matrix  # noqa: E402, F401
