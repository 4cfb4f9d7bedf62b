r"""Tearing-parameter failure of SPH particles from a kernel-averaged stress (the ``failure`` row).

The raw particle stress carries an odd–even (checkerboard) pressure mode that is not material
physics: in the plastic zone of the baseline its RMS is a third of σ_f or more, with a negative
nearest-neighbour correlation, so a point-wise tearing criterion fired on particles whose kernel
average was compressive. The criterion therefore reads a smoothed stress::

    σ̄_i = Σ_j V_j σ_j W_ij / Σ_j V_j W_ij        j: i itself and its same-body, non-failed
                                                     neighbours (Shepard-normalised)
    T_i += tearing_increment(σ̄_i, Δε̄p_i)         (:func:`cutting.laws.tearing_increment`)

with Δε̄p_i the particle's plastic-strain increment of the step (the radial return of
:func:`sph.physics.update_stress`, which runs the material update with tearing off). A particle
whose T reaches T_crit fails now through :func:`cutting.laws.fail_if_torn` — the same one-point
law as the FE model — on its own (raw) stress; the elastic energy that releases goes to
``other_w``. ``active`` (uint8 (n,), or None: everywhere) is where the criterion may act: T is
integrated and particles fail only there (the scene's separation model decides it).

The failure effect's ``stress`` parameter chooses the stress the criterion reads:
``"kernel_average"`` (σ̄) or ``"particle"`` (the particle's own σ). Not given, it follows the
separation model: the kernel average where the criterion acts everywhere (``material``: there
the noise-fired failures inside the chip body are what the average removes), the particle's own
stress on the prescribed ``cut_line`` locus. On the locus the average is the wrong measure: its
support (2h = 2.6 spacings) straddles the surface that is to part and reaches into the
compressed zone under the tool tip, so σ̄ there stays compressive and the layer does not part
at the tip — measured on the baseline (6 across t0, mass scaling 25): 23 failures and Fc 138
N/mm with σ̄, 65 failures and Fc 95 N/mm with σ; on ``rake30-round`` the layer did not part
at all and the ploughed chip went unstable without artificial stress. Noise on the locus only
moves the parting point by about a spacing; the chip body, where noise did the harm, is off
the locus.

Two passes, so the result does not depend on the order of the particles: T of every particle
from the stress at the start of the pass, then the failures.
"""

from __future__ import annotations

from numba import njit, prange

from cutting.laws import M_MTEAR, fail_if_torn, tearing_increment

from .smoothing_kernel import w_cubic


@njit(cache=True)
def smoothed_stress(i, x, h, vol, sig, nbr, nn, failed):
    """σ̄_i (4 components): Shepard kernel mean over i and its non-failed neighbours."""
    xi = x[i, 0]
    yi = x[i, 1]
    hi = h[i]
    w0 = vol[i] * w_cubic(0.0, hi)
    s = w0
    a0 = w0 * sig[i, 0]
    a1 = w0 * sig[i, 1]
    a2 = w0 * sig[i, 2]
    a3 = w0 * sig[i, 3]
    for k in range(nn[i]):
        j = nbr[i, k]
        if failed[j] != 0:
            continue
        ex = xi - x[j, 0]
        ey = yi - x[j, 1]
        r = (ex * ex + ey * ey) ** 0.5
        hij = 0.5 * (hi + h[j])
        if r >= 2.0 * hij:
            continue
        w = vol[j] * w_cubic(r, hij)
        s += w
        a0 += w * sig[j, 0]
        a1 += w * sig[j, 1]
        a2 += w * sig[j, 2]
        a3 += w * sig[j, 3]
    return a0 / s, a1 / s, a2 / s, a3 / s


@njit(cache=True, parallel=True)
def tearing_failure(x, h, vol, mass, rho, sig, nbr, nn, deq, T, failed, active, mat_id, mats,
                    other_w, smooth, eqps=None):
    """T += tearing_increment(σ̄, Δε̄p) where active, then fail the particles with T ≥ T_crit
    (:func:`cutting.laws.fail_if_torn`); released elastic energy to ``other_w`` [J/m].
    ``smooth`` False: the particle's own stress instead of σ̄ (the ``stress = "particle"``
    choice of the failure effect). ``eqps`` (None: 0) the particles' ε̄p, for the bound
    σ_f(ε̄p)/√3 on a failed particle's frictional shear."""
    n = x.shape[0]
    for i in prange(n):
        if failed[i] != 0 or deq[i] <= 0.0:
            continue
        if active is not None:
            if active[i] == 0:
                continue
        if smooth:
            sxx, syy, szz, sxy = smoothed_stress(i, x, h, vol, sig, nbr, nn, failed)
        else:
            sxx, syy, szz, sxy = sig[i, 0], sig[i, 1], sig[i, 2], sig[i, 3]
        T[i] += tearing_increment(sxx, syy, szz, sxy, deq[i], mats[mat_id[i], M_MTEAR])
    for i in prange(n):
        if failed[i] != 0:
            continue
        if active is not None:
            if active[i] == 0:
                continue
        ep = 0.0
        if eqps is not None:
            ep = eqps[i]
        sxx, syy, szz, sxy, fi, rel = fail_if_torn(sig[i, 0], sig[i, 1], sig[i, 2], sig[i, 3],
                                                   T[i], mats, mat_id[i], ep)
        if fi:
            failed[i] = 1
            sig[i, 0] = sxx
            sig[i, 1] = syy
            sig[i, 2] = szz
            sig[i, 3] = sxy
            other_w[i] += rel * mass[i] / rho[i]
