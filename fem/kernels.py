r"""Compiled (numba) phases of the explicit FE step, mapped over cells and quadrature points.

No dolfinx here: these kernels see plain arrays. Shapes (``nc`` cells, ``nq`` quadrature points
per cell, ``nn`` geometry nodes):

- ``x`` (nn, 3) node coordinates [m] (dolfinx geometry layout), ``cells`` (nc, 4) geometry
  nodes of each quadrilateral in dolfinx order ``(0,0), (1,0), (0,1), (1,1)``;
- ``L`` (nc, nq, 5): velocity gradient ``(Lxx, Lxy, Lyx, Lyy)`` [1/s] and ``det J`` at each
  quadrature point, as evaluated by the ``fem.Expression`` or :func:`fem.fused.gradient_cells`;
- ``sig`` (nc, nq, 4) Cauchy stress ``(σxx, σyy, σzz, σxy)`` [Pa]; ``eqps``, ``T`` (nc, nq);
- ``sig_force`` (nc, nq*4): the stress the internal-force form integrates, laid out as the
  (2, 2) quadrature coefficient ``[σ̃xx, σ̃xy, σ̃yx, σ̃yy]``.

Mean-dilatation (B-bar) formulation (Hughes 1980, Nagtegaal, Parks & Rice 1974): the in-plane
volumetric strain rate at each point is replaced by its cell mean
``θ̄ = ∫_e tr(d) dv / ∫_e dv``, i.e. ``d̄ = d + ½(θ̄ − tr d) I₂`` (plane strain: ``d_zz = 0``).
The matching internal force ``∫ B̄ᵀσ`` equals ``∫ σ̃ : ∇w`` with
``σ̃ = σ − (p₂ − p̄₂) I₂``, ``p₂ = ½(σxx + σyy)`` and ``p̄₂`` its cell mean: so one ordinary form
over a quadrature-space coefficient assembles the B-bar force. One volumetric constraint per
cell removes volumetric locking in isochoric plastic flow; the deviatoric part keeps full 2×2
Gauss integration, so there are no hourglass modes (no hourglass control needed).

Bulk viscosity (PRONTO 2D, Taylor & Flanagan 1989): a cell pressure term
``σ_v = ρ ℓ θ̄ (b₁ c + b₂² ℓ max(−θ̄, 0))`` added to σ̃ (linear in both signs, quadratic in
compression), with dissipation ``σ_v θ̄ ≥ 0`` per unit volume.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from cutting.laws import (
    M_C,
    M_G,
    M_LAM,
    M_PLASTIC,
    M_RHO,
    M_TCRIT,
    elastic_energy_density,
    material_update,
    strain_increment,
)

from .records import (  # noqa: F401  (re-exported)  # noqa: F401
    ACCUMULATORS,
    DELETE_EQPS,
    DELETE_NONE,
    DELETE_TEARING,
    DISTORTION,
    STRESS_PARAMS,
    Cells,
    Points,
    record,
)
from .timestep import critical_step


@njit(cache=True)
def inspect_cells(x, cells, alive, sign0, mat_id, mats, ell, area, out_bad):
    """Distortion check and element sizes on the current geometry.

    For every live cell: the Jacobian at its four corners (``J = ∂x/∂ξ`` of the bilinear map,
    ``sign0`` the orientation at t = 0); a corner with ``sign0 · det J ≤ 0`` (or not finite)
    means the cell has turned inside out. The first such cell is written to ``out_bad[0]``
    (a :data:`DISTORTION` record: cell, corner, J, oriented det J, centroid) and the function
    returns its index; else −1. Also fills the area and the characteristic length
    ``ℓ = A / max(diagonal)`` and returns the CFL-limiting ``min ℓ / c`` as ``out_bad[0].hmin``.
    """
    rec = out_bad[0]
    nc = cells.shape[0]
    bad = -1
    hmin = np.inf
    for c in range(nc):
        if not alive[c]:
            continue
        n0 = cells[c, 0]
        n1 = cells[c, 1]
        n2 = cells[c, 2]
        n3 = cells[c, 3]
        x0 = x[n0, 0]
        y0 = x[n0, 1]
        x1 = x[n1, 0]
        y1 = x[n1, 1]
        x2 = x[n2, 0]
        y2 = x[n2, 1]
        x3 = x[n3, 0]
        y3 = x[n3, 1]
        # Jacobians at the corners (columns ∂x/∂ξ, ∂x/∂η; each up to the factor ½ of [-1,1]²)
        for k in range(4):
            if k == 0:
                a00, a10, a01, a11 = x1 - x0, y1 - y0, x2 - x0, y2 - y0
            elif k == 1:
                a00, a10, a01, a11 = x1 - x0, y1 - y0, x3 - x1, y3 - y1
            elif k == 2:
                a00, a10, a01, a11 = x3 - x2, y3 - y2, x2 - x0, y2 - y0
            else:
                a00, a10, a01, a11 = x3 - x2, y3 - y2, x3 - x1, y3 - y1
            det = a00 * a11 - a01 * a10
            if not (sign0[c] * det > 0.0):
                if bad < 0:
                    bad = c
                    rec.cell = c
                    rec.corner = k
                    rec.j00 = a00
                    rec.j01 = a01
                    rec.j10 = a10
                    rec.j11 = a11
                    rec.det = sign0[c] * det  # oriented: ≤ 0 when inverted
                    rec.cx = 0.25 * (x0 + x1 + x2 + x3)
                    rec.cy = 0.25 * (y0 + y1 + y2 + y3)
        # area of the quad (shoelace on the loop 0, 1, 3, 2)
        A = 0.5 * abs((x1 - x2) * (y3 - y0) - (x3 - x0) * (y1 - y2))
        d1 = math.sqrt((x3 - x0) ** 2 + (y3 - y0) ** 2)
        d2 = math.sqrt((x2 - x1) ** 2 + (y2 - y1) ** 2)
        dmax = max(d1, d2)
        area[c] = A
        ell[c] = A / dmax if dmax > 0.0 else 0.0
        h = ell[c] / mats[mat_id[c], M_C]
        if h < hmin:
            hmin = h
    rec.hmin = hmin
    return bad


@njit(cache=True)
def update_stress(cells, pts, par, acc):
    """Stress update of one step on every live cell (:func:`update_cells` over all of them);
    writes the force stress ``pts.sig_force`` and the sums into ``acc``, a one-element
    :data:`ACCUMULATORS` array (:func:`store_sums`)."""
    store_sums(acc, update_cells(0, cells.alive.shape[0], cells, pts, par, START_SUMS))


#: the running sums of :func:`update_cells`: plastic work, viscous work, elastic energy of
#: the live cells, elastic energy of cells dying now, internal work, released energy, dt_min
START_SUMS = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, np.inf)


@njit(cache=True)
def store_sums(acc, sums):
    """The sums of :func:`update_cells` into the :data:`ACCUMULATORS` record ``acc[0]``."""
    a = acc[0]
    w_pl, w_visc, e_el, e_dead, w_int, w_rel, dt_min = sums
    a.plastic += w_pl
    a.viscous += w_visc
    a.elastic = e_el
    a.elastic_dead += e_dead
    a.internal += w_int
    a.released += w_rel
    a.dt_min = dt_min


@njit(cache=True)
def update_cells(c0, c1, cells, pts, par, sums):
    """Stress update of one step on the live cells ``c0 ≤ c < c1``; writes their force stress
    ``pts.sig_force`` and returns the running ``sums`` (:data:`START_SUMS`) with their terms
    added in cell and point order (one call over all cells sums as one loop would).

    ``cells`` a :data:`Cells`, ``pts`` a :data:`Points`, ``par`` a :data:`STRESS_PARAMS`
    record. Per quadrature point: strain and spin increments from ``L``
    (:func:`strain_increment`), the B-bar volumetric correction, then the one material update
    of :mod:`cutting.laws` (:func:`~cutting.laws.material_update`: rotation, failed-point law /
    radial return / Hooke, tearing, failure now with its released energy). ``par.delete``: a
    cell whose mean criterion (ε̄p or T) reaches ``par.critical`` (≤ 0: the material's T_crit)
    dies now (``dead_now`` flag; its stress is zeroed, ``alive`` cleared). Tearing, point
    failure and death act only in cells with ``cells.crit`` set (the separation model's locus).

    The sums are the energies (see :data:`ACCUMULATORS`) and ``dt_min``, the smallest
    ``ℓ/c · (√(1+ξ²) − ξ)`` over the live cells, ξ the bulk-viscosity damping ratio
    ``b₁ + b₂² ℓ max(−θ̄, 0)/c`` (PRONTO's critical step with viscosity), so the next
    step needs no separate pass over the cells.
    """
    L, wq, mats, alive, ell = cells.L, cells.wq, cells.mats, cells.alive, cells.ell
    sig, sig_force = pts.sig, pts.sig_force
    dt = par.dt
    b1 = par.b1
    b2 = par.b2
    nq = sig.shape[1]
    w_pl, w_visc, e_el, e_dead, w_int, w_rel, dt_min = sums
    for c in range(c0, c1):
        cells.dead_now[c] = False
        if not alive[c]:
            for k in range(nq * 4):
                sig_force[c, k] = 0.0
            continue
        m = cells.mat_id[c]
        rho0 = mats[m, M_RHO]
        lam = mats[m, M_LAM]
        G = mats[m, M_G]
        # cell volume and mean volumetric strain rate
        vol = 0.0
        th = 0.0
        for q in range(nq):
            dv = wq[q] * abs(L[c, q, 4])
            vol += dv
            th += dv * (L[c, q, 0] + L[c, q, 3])
        th /= vol
        e_cell = 0.0
        crit_sum = 0.0
        on = cells.crit[c]  # the separation model's locus: the criterion acts only here
        tear = par.tearing and on
        fail = par.failure and on
        p2m = 0.0
        for q in range(nq):
            dexx, deyy, dexy, wdt = strain_increment(L[c, q, 0], L[c, q, 1], L[c, q, 2],
                                                     L[c, q, 3], dt)
            if par.bbar:
                corr = 0.5 * (th * dt - dexx - deyy)
                dexx += corr
                deyy += corr
            dv = wq[q] * abs(L[c, q, 4])
            sxx = sig[c, q, 0]
            syy = sig[c, q, 1]
            sxy = sig[c, q, 3]
            ep = pts.eqps[c, q] if par.plastic else 0.0
            Tq = pts.T[c, q] if tear else 0.0
            fq = pts.failed[c, q] if fail else False
            nxx, nyy, nzz, nxy, ep, dep, dwp, Tq, fq, rel = material_update(
                sxx, syy, sig[c, q, 2], sxy, dexx, deyy, dexy, wdt, ep, Tq, fq, mats, m,
                par.plastic, tear, fail)
            if par.plastic:
                pts.eqps[c, q] = ep
            if tear:
                pts.T[c, q] = Tq
            if fail:
                pts.failed[c, q] = fq
            w_pl += dwp * dv
            w_rel += rel * dv
            # internal work at the mid-increment stress (trapezoid; start stress unrotated)
            w_int += 0.5 * ((sxx + nxx) * dexx + (syy + nyy) * deyy
                            + 2.0 * (sxy + nxy) * dexy) * dv
            sig[c, q, 0] = nxx
            sig[c, q, 1] = nyy
            sig[c, q, 2] = nzz
            sig[c, q, 3] = nxy
            e_cell += elastic_energy_density(nxx, nyy, nzz, nxy, lam, G) * dv
            p2m += 0.5 * (nxx + nyy) * dv
            if par.delete == DELETE_EQPS:
                crit_sum += ep
            elif par.delete == DELETE_TEARING:
                crit_sum += Tq
        p2m /= vol
        if par.delete != DELETE_NONE and on:
            lim = par.critical if par.critical > 0.0 else mats[m, M_TCRIT]
            if par.plastic and mats[m, M_PLASTIC] > 0.0 and crit_sum / nq >= lim:
                alive[c] = False
                cells.dead_now[c] = True
                e_dead += e_cell
                for q in range(nq):
                    for k in range(4):
                        sig[c, q, k] = 0.0
                for k in range(nq * 4):
                    sig_force[c, k] = 0.0
                continue
        e_el += e_cell
        # bulk viscosity (cell pressure term, current density ρ0 V0/V ≈ ρ0 here)
        sv = 0.0
        cw = mats[m, M_C]
        if b1 > 0.0 or b2 > 0.0:
            le = ell[c]
            sv = rho0 * le * th * (b1 * cw + b2 * b2 * le * max(-th, 0.0))
            w_visc += sv * th * vol * dt
        # the CFL step of this cell for the next step (PRONTO's critical step with viscosity)
        dtc = critical_step(ell[c], cw, b1, b2, th)
        if dtc < dt_min:
            dt_min = dtc
        for q in range(nq):
            s = 0.5 * (sig[c, q, 0] + sig[c, q, 1])
            shift = (s - p2m) if par.bbar else 0.0
            sig_force[c, 4 * q + 0] = sig[c, q, 0] - shift + sv
            sig_force[c, 4 * q + 1] = sig[c, q, 3]
            sig_force[c, 4 * q + 2] = sig[c, q, 3]
            sig_force[c, 4 * q + 3] = sig[c, q, 1] - shift + sv
    return (w_pl, w_visc, e_el, e_dead, w_int, w_rel, dt_min)


@njit(cache=True)
def cell_mass_matrix(x, cells, rho_cell, out):
    """Row-sum lumped mass of each bilinear quad, per corner: ``∫_e ρ N_a dA`` (2×2 Gauss,
    exact for the bilinear map) → ``out`` (nc, 4) [kg/m]."""
    g = 1.0 / math.sqrt(3.0)
    pts = (-g, g)
    for c in range(cells.shape[0]):
        for a in range(4):
            out[c, a] = 0.0
        X0, X1, X2, X3 = (x[cells[c, 0], 0], x[cells[c, 1], 0], x[cells[c, 2], 0],
                          x[cells[c, 3], 0])
        Y0, Y1, Y2, Y3 = (x[cells[c, 0], 1], x[cells[c, 1], 1], x[cells[c, 2], 1],
                          x[cells[c, 3], 1])
        for xi in pts:
            for eta in pts:
                s = 0.5 * (xi + 1.0)
                t = 0.5 * (eta + 1.0)
                N0 = (1 - s) * (1 - t)
                N1 = s * (1 - t)
                N2 = (1 - s) * t
                N3 = s * t
                dxs = -(1 - t) * X0 + (1 - t) * X1 - t * X2 + t * X3
                dys = -(1 - t) * Y0 + (1 - t) * Y1 - t * Y2 + t * Y3
                dxt = -(1 - s) * X0 - s * X1 + (1 - s) * X2 + s * X3
                dyt = -(1 - s) * Y0 - s * Y1 + (1 - s) * Y2 + s * Y3
                detj = abs(dxs * dyt - dxt * dys) * 0.25  # unit square → weight ¼ per point
                out[c, 0] += rho_cell[c] * N0 * detj
                out[c, 1] += rho_cell[c] * N1 * detj
                out[c, 2] += rho_cell[c] * N2 * detj
                out[c, 3] += rho_cell[c] * N3 * detj


@njit(cache=True)
def scatter_mass(cells, cell_mass, alive, out):
    """Nodal lumped mass of the live cells: ``m_a = Σ_{live e ∋ a} m_e,a`` (geometry nodes)."""
    out[:] = 0.0
    for c in range(cells.shape[0]):
        if alive[c]:
            for a in range(4):
                out[cells[c, a]] += cell_mass[c, a]


@njit(cache=True)
def advance(v, a_, f_int, f_c, mass, free, own, dt_mid, dt, x, ke_out):
    """Central difference: ``a = (f_c − f_int)/m`` on free nodes with mass, then
    ``v ← v + Δt_mid a`` and ``x ← x + Δt v`` (``free`` (nn, 2) 1 where the velocity is not
    prescribed; nodes with no mass, the orphans, are frozen). Writes the kinetic energy at the
    integer time n, ``½ m v^{n−½}·v^{n+½}`` (the form central differences conserve exactly for
    a linear system), of the nodes with ``own`` (nn,) set (MPI: the owned ones), to
    ``ke_out``."""
    ke = 0.0
    for i in range(v.shape[0]):
        m = mass[i]
        for d in range(2):
            v_old = v[i, d]
            if m > 0.0 and free[i, d]:
                a_[i, d] = (f_c[i, d] - f_int[i, d]) / m
                v[i, d] += dt_mid * a_[i, d]
            elif m <= 0.0:
                v[i, d] = 0.0
                a_[i, d] = 0.0
            x[i, d] += dt * v[i, d]
            if own[i]:
                ke += 0.5 * m * v_old * v[i, d]
    ke_out[0] = ke


@njit(cache=True)
def drift(x, v, dt):
    """``x ← x + Δt v`` on the geometry nodes."""
    for i in range(v.shape[0]):
        x[i, 0] += dt * v[i, 0]
        x[i, 1] += dt * v[i, 1]


@njit(cache=True)
def gather_nodal(v, cells, out):
    """``out[c, a] = v[cells[c, a]]``: a nodal field packed per cell (the P1 coefficient)."""
    for c in range(cells.shape[0]):
        for a in range(cells.shape[1]):
            out[c, a, 0] = v[cells[c, a], 0]
            out[c, a, 1] = v[cells[c, a], 1]


@njit(cache=True)
def to_geometry(b, dof_to_geo, out):
    """A blocked (n, 2) dof-numbered vector into geometry numbering."""
    for i in range(dof_to_geo.shape[0]):
        out[dof_to_geo[i], 0] = b[i, 0]
        out[dof_to_geo[i], 1] = b[i, 1]


@njit(cache=True)
def reactions(free, f_int, f_c, out):
    """``out = f_int − f_c`` on the prescribed (``free == 0``) components, 0 elsewhere."""
    for i in range(free.shape[0]):
        for d in range(2):
            out[i, d] = 0.0 if free[i, d] else f_int[i, d] - f_c[i, d]


@njit(cache=True)
def power(nodes, f, v):
    """``Σ_{a ∈ nodes} f_a · v_a``."""
    p = 0.0
    for a in nodes:
        p += f[a, 0] * v[a, 0] + f[a, 1] * v[a, 1]
    return p
