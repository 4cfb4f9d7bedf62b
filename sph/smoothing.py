r"""Wen, Hicks & Swegle (1994) conservative smoothing, the ``conservative_smoothing`` effect.

Each field is blended towards its kernel average. Velocity is smoothed by pairwise, equal and
opposite, central impulses ``J_ij = 2c μ_ij ω_ij ((v_j − v_i)·r̂) r̂`` (``μ_ij`` the reduced
mass, ``ω_ij`` a symmetric Shepard weight), so linear and angular momentum are conserved and a
rigid rotation is left alone. The stress *increment* of the step is blended with weights
``c V_j W_ij / S_i`` (failed particles excluded): blending the stress itself would relax any
body under a sustained load (an elastic tool crept by ~2 spacings over a short cut), blending
its increment filters the same step-to-step noise without that creep.

Mass scaling (factor f: inertial masses m' = f m, time step ≈ √f Δt₀): the velocity blend
exchanges the impulse ``J ∝ c m' Δv`` each step, a viscous force ``J/Δt ∝ c √f m Δv/Δt₀``, so at
a fixed coefficient its viscous stress grows like √f. The engine passes ``c/√f`` for the
velocity blend (``vcoef``), which makes that stress independent of f (the velocity blend per
step then shrinks like 1/√f, the relaxation per unit time like 1/f, as for any force acting on
the scaled masses). The stress-increment blend is relative — a fraction c of the deviation of
the increment, whatever the step — so its total effect over a cut does not depend on the number
of steps; it keeps ``c``.
"""

from __future__ import annotations

from numba import njit, prange

from cutting.laws import M_G, M_LAM, elastic_energy_density

from .jit import PAIR_PASS


@njit(**PAIR_PASS)
def conservative_smoothing(x, v, vol, minert, sig, dsig, S, iS, pj, pn, pW, vcoef, coef, failed,
                           mat_id, mats, v_out, sig_out, visc_w, other_w):
    """Wen–Hicks–Swegle smoothing of velocity (pairwise central impulses, coefficient ``vcoef``)
    and of the stress increment of the step ``dsig`` (coefficient ``coef``) into v_out /
    sig_out; the kinetic and elastic energy it removes go to visc_w / other_w. Pairs inside
    the support and their W: the step's pair geometry (:func:`sph.physics.velocity_gradient`).
    ``iS`` (n,): work array, filled with 1/S first (the pair loop is bound by the divider: one
    division a pair left)."""
    n = x.shape[0]
    for i in prange(n):
        iS[i] = 1.0 / S[i]
    for i in prange(n):
        xi = x[i, 0]
        yi = x[i, 1]
        mi = minert[i]
        Vi = vol[i]
        iSi = iS[i]
        # branch-free pair loop (the selects below; reassociated sums): a failed particle takes
        # no stress blend, and none from failed neighbours
        wi = coef * iSi
        if failed is not None:
            if failed[i] != 0:
                wi = 0.0
        dvx = 0.0
        dvy = 0.0
        d0 = 0.0
        d1 = 0.0
        d2 = 0.0
        d3 = 0.0
        for k in range(pn[i]):
            j = pj[i, k]
            ex = xi - x[j, 0]
            ey = yi - x[j, 1]
            r2 = ex * ex + ey * ey
            w = pW[i, k]
            Vj = vol[j]
            om = 0.5 * w * (Vj * iSi + Vi * iS[j])
            mj = minert[j]
            # J = 2 c μ ω ((v_j − v_i)·e)/r², μ = m_i m_j/(m_i + m_j): one division; none for
            # coincident particles
            rr = r2 if r2 > 0.0 else 1.0
            J = (2.0 * vcoef * om * ((v[j, 0] - v[i, 0]) * ex + (v[j, 1] - v[i, 1]) * ey)
                 * (mi * mj / ((mi + mj) * rr)))
            J = J if r2 > 0.0 else 0.0
            dvx += J * ex
            dvy += J * ey
            wj = wi * Vj * w
            if failed is not None:
                wj = wj if failed[j] == 0 else 0.0
            d0 += wj * (dsig[j, 0] - dsig[i, 0])
            d1 += wj * (dsig[j, 1] - dsig[i, 1])
            d2 += wj * (dsig[j, 2] - dsig[i, 2])
            d3 += wj * (dsig[j, 3] - dsig[i, 3])
        nvx = v[i, 0] + dvx / mi
        nvy = v[i, 1] + dvy / mi
        v_out[i, 0] = nvx
        v_out[i, 1] = nvy
        visc_w[i] -= 0.5 * mi * (nvx * nvx + nvy * nvy - v[i, 0] ** 2 - v[i, 1] ** 2)
        sig_out[i, 0] = sig[i, 0] + d0
        sig_out[i, 1] = sig[i, 1] + d1
        sig_out[i, 2] = sig[i, 2] + d2
        sig_out[i, 3] = sig[i, 3] + d3
        lam = mats[mat_id[i], M_LAM]
        G = mats[mat_id[i], M_G]
        e0 = elastic_energy_density(sig[i, 0], sig[i, 1], sig[i, 2], sig[i, 3], lam, G)
        e1 = elastic_energy_density(sig_out[i, 0], sig_out[i, 1], sig_out[i, 2], sig_out[i, 3],
                                    lam, G)
        other_w[i] -= Vi * (e1 - e0)
