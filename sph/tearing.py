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

What a torn particle becomes depends on the separation model (:mod:`cutting.separation`):

* ``material`` and ``cut_line``: it fails (the failed-point law of :mod:`cutting.laws`: compressive
  pressure only, or the frictional residual shear). On the ``cut_line`` locus the torn rows at
  ±s/2 become the chip's underside and the new surface, layers that carry no shear; the chip
  slides on them, and the SPH cut switches chaotically between a high- and a low-force state
  (``notes/issue10_window.md``: the 9 → 12 across drop of the baseline is that state's
  occupation).
* ``crack``: a crack along the cut line (the ``cut_line`` locus). The torn particle keeps its
  stress and strength; the pairs between it and particles on the other side of the cut line open
  (they leave L, the kernel correction, the Shepard sums and smoothing,
  :func:`sph.physics.velocity_gradient`), and across them the faces touch frictionlessly through
  compressive pressure alone (:func:`sph.forces.internal_force`). So nothing in the chip loses
  strength. Two rules keep the crack where the material parts: a particle parts only within
  ``zone`` fine spacings of the tool (otherwise the crack runs ahead of the tool — measured on
  the baseline at 6 across: the layer peeled off 2 t0 ahead and Fc fell to 15–45 N/mm), and a
  particle that parts joins the side of y = 0 it is on then (an upper-row particle the tool
  pushes under its edge stays with the machined surface). The faces' pressure work is booked in
  ``other``. Measured (``notes/crack_model.md``): one chip and no two-state switching, but the
  force still falls from 9 to 12 across t0, and with the zone.

Two passes, so the result does not depend on the order of the particles: T of every particle
from the stress at the start of the pass, then the failures.
"""

from __future__ import annotations

from numba import njit, prange

from cutting.laws import M_MTEAR, M_TCRIT, fail_if_torn, tearing_increment
from cutting.tool import signed_distance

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
                    other_w, smooth, eqps=None, parted=None, tool_g=None, zone=0.0,
                    side=None):
    """T += tearing_increment(σ̄, Δε̄p) where active, then fail the particles with T ≥ T_crit
    (:func:`cutting.laws.fail_if_torn`); released elastic energy to ``other_w`` [J/m].
    ``smooth`` False: the particle's own stress instead of σ̄ (the ``stress = "particle"``
    choice of the failure effect). ``eqps`` (None: 0) the particles' ε̄p, for the bound
    σ_f(ε̄p)/√3 on a failed particle's frictional shear. ``parted`` (uint8 (n,), or None) the
    ``crack`` model: a particle with T ≥ T_crit is marked parted instead — its
    stress and strength unchanged, its pairs across the cut line opened
    (:func:`sph.physics.velocity_gradient`) — and T is no longer integrated there; with a
    tool outline ``tool_g`` (:func:`cutting.tool.signed_distance`) only once it is within
    ``zone`` [m] of the tool (the crack tip stays at the cutting edge). A particle that parts
    joins the side of the cut line it is on then (``side`` (n,) int8: +1 above y = 0, the
    tool's lowest point, −1 below): the crack runs where the material parts at the edge, and a
    particle of the upper row that the tool pushes under its edge stays with the machined
    surface instead of being cut off from every neighbour."""
    n = x.shape[0]
    for i in prange(n):
        if failed[i] != 0 or deq[i] <= 0.0:
            continue
        if parted is not None:
            if parted[i] != 0:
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
        if parted is not None:
            if parted[i] == 0 and T[i] >= mats[mat_id[i], M_TCRIT]:
                near = True
                if tool_g is not None:
                    near = signed_distance(tool_g, x[i, 0], x[i, 1])[0] < zone
                if near:
                    parted[i] = 1
                    if side is not None:
                        side[i] = 1 if x[i, 1] > 0.0 else -1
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
