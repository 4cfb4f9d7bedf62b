r"""Workpiece–tool contact of the SPH engine: penalty with Coulomb friction (numba kernels).

The pointwise law is :mod:`cutting.contact` (called, never copied): normal force ``k p`` on the
overlap ``p = s_i/2 − d`` of a particle (radius half its spacing ``s_i``, ``d`` the signed
distance of its centre to the tool outline, :func:`cutting.tool.signed_distance`), and Coulomb
friction by the elastic tangential predictor returned to the cone ``|f_t| ≤ μ f_n``. The
tangential force is state: ``ft`` (n, 2) [N/m] holds each particle's tangential contact force
(a vector along the tangent of its last contact; zero out of contact), projected on the current
tangent ``t = (−n_y, n_x)`` at the next step; the tangential displacement of a step is
``Δu_t = (v_i − v_tool)·t Δt``.

* :func:`rigid_contact` — the particles of one body against the rigid analytic tool.
* :func:`body_contact` / :func:`body_contact_reaction` — against the elastic tool body: the tool
  surface is the outline moved by the tool displacement interpolated from its particles
  ``u = Σ w_j (x_j − X_j) / Σ w_j`` (``w_j = W(r, h_j)``), the slip is relative to the tool
  velocity interpolated alike, and the reaction goes back to those particles with the same
  weights (momentum conserved).

Penalty ``k`` [N/m per m of overlap, per unit width]: :func:`cutting.contact.contact_stiffness`
(contact_penalty × the P-wave modulus of the softer body: a particle's contact frequency is then
c/s, the wave limit, so the CFL step covers it; stable for contact_penalty up to ≈ 20).

Energy: the work dissipated by friction goes to ``fric_w``; the change of the energy stored in
the tangential spring (``½ f_t²/k``) to ``other_w``, beside the normal spring energy ``½ k p²``
the engine books from ``pen`` (both per particle; "other" of the result format).
"""

from __future__ import annotations

import math

from numba import njit, prange

from cutting.contact import coulomb_friction, normal_force
from cutting.tool import signed_distance

from .smoothing_kernel import w_cubic


@njit(cache=True)
def _tool_contact(i, px, py, d, nx, ny, vrx, vry, spacing, k, mu, dt, force, fc, cpt, pen, ft,
                  fric_w, other_w):
    """The contact force of particle i at (px, py), at distance d and normal (nx, ny) from the
    tool surface and moving at (vrx, vry) relative to it; writes force/fc/cpt/pen/ft and books
    the energies. Returns False out of contact (the tangential spring is then released)."""
    p = 0.5 * spacing[i] - d
    if p <= 0.0:
        if ft is not None:
            other_w[i] -= 0.5 * (ft[i, 0] * ft[i, 0] + ft[i, 1] * ft[i, 1]) / k
            ft[i, 0] = 0.0
            ft[i, 1] = 0.0
        return False
    fn = normal_force(k, p)
    fx = fn * nx
    fy = fn * ny
    if ft is not None:
        tx = -ny
        ty = nx
        e0 = 0.5 * (ft[i, 0] * ft[i, 0] + ft[i, 1] * ft[i, 1]) / k
        du = (tx * vrx + ty * vry) * dt
        f_t, dis = coulomb_friction(ft[i, 0] * tx + ft[i, 1] * ty, du, k, fn, mu)
        ft[i, 0] = f_t * tx
        ft[i, 1] = f_t * ty
        fx += f_t * tx
        fy += f_t * ty
        fric_w[i] += dis
        other_w[i] += 0.5 * f_t * f_t / k - e0
    force[i, 0] += fx
    force[i, 1] += fy
    fc[i, 0] = fx
    fc[i, 1] = fy
    cpt[i, 0] = px - d * nx
    cpt[i, 1] = py - d * ny
    pen[i] = p
    return True


@njit(cache=True, parallel=True)
def rigid_contact(x, v, spacing, body, wbody, g, box, k, mu, dt, force, fc, cpt, pen, ft,
                  fric_w, other_w):
    """Penalty contact of the particles of body ``wbody`` on the rigid tool ``g`` (its packed
    geometry; ``box`` = (xmin, xmax, ymin, ymax) its reach): normal force k p n, friction
    (``ft`` not None, μ = ``mu``) by :func:`cutting.contact.coulomb_friction`. Writes fc (force
    on the particle), cpt (contact point), pen (overlap)."""
    n = x.shape[0]
    for i in prange(n):
        fc[i, 0] = 0.0
        fc[i, 1] = 0.0
        pen[i] = 0.0
        if body[i] != wbody:
            continue
        px = x[i, 0]
        py = x[i, 1]
        if px < box[0] or px > box[1] or py < box[2] or py > box[3]:
            d, nx, ny = math.inf, 0.0, 0.0
        else:
            d, nx, ny = signed_distance(g, px, py)
        _tool_contact(i, px, py, d, nx, ny, v[i, 0], v[i, 1], spacing, k, mu, dt, force, fc,
                      cpt, pen, ft, fric_w, other_w)


@njit(cache=True, parallel=True)
def body_contact(x, v, X, spacing, h, body, wbody, tbody, xnbr, xnn, g, k, mu, dt, force, fc,
                 cpt, pen, wsum, ft, fric_w, other_w):
    """Contact of body ``wbody`` on the elastic tool body ``tbody`` (see the module docstring).
    Writes the force fc on the workpiece particle and the weight sum wsum for
    :func:`body_contact_reaction`."""
    n = x.shape[0]
    for i in prange(n):
        fc[i, 0] = 0.0
        fc[i, 1] = 0.0
        pen[i] = 0.0
        wsum[i] = 0.0
        if body[i] != wbody:
            continue
        px = x[i, 0]
        py = x[i, 1]
        ws = 0.0
        ux = 0.0
        uy = 0.0
        vx = 0.0
        vy = 0.0
        for kk in range(xnn[i]):
            j = xnbr[i, kk]
            if body[j] != tbody:
                continue
            ex = px - x[j, 0]
            ey = py - x[j, 1]
            w = w_cubic(math.sqrt(ex * ex + ey * ey), h[j])
            ws += w
            ux += w * (x[j, 0] - X[j, 0])
            uy += w * (x[j, 1] - X[j, 1])
            vx += w * v[j, 0]
            vy += w * v[j, 1]
        if ws <= 0.0:
            d, nx, ny = math.inf, 0.0, 0.0
        else:
            d, nx, ny = signed_distance(g, px - ux / ws, py - uy / ws)
            vx = v[i, 0] - vx / ws
            vy = v[i, 1] - vy / ws
        if _tool_contact(i, px, py, d, nx, ny, vx, vy, spacing, k, mu, dt, force, fc, cpt, pen,
                         ft, fric_w, other_w):
            wsum[i] = ws


@njit(cache=True, parallel=True)
def body_contact_reaction(x, h, body, tbody, xnbr, xnn, fc, wsum, force):
    """Each tool particle gathers minus its share w_j / Σw of the contact forces it carries."""
    n = x.shape[0]
    for j in prange(n):
        if body[j] != tbody:
            continue
        fx = 0.0
        fy = 0.0
        for kk in range(xnn[j]):
            i = xnbr[j, kk]
            if wsum[i] <= 0.0:
                continue
            ex = x[i, 0] - x[j, 0]
            ey = x[i, 1] - x[j, 1]
            w = w_cubic(math.sqrt(ex * ex + ey * ey), h[j]) / wsum[i]
            fx -= w * fc[i, 0]
            fy -= w * fc[i, 1]
        force[j, 0] += fx
        force[j, 1] += fy
