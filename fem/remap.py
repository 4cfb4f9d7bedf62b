r"""Mass-conserving transfer of the density (issue 11, FE-remesh): exact overlaps of quads.

The interpolated density of :mod:`fem.transfer` samples a field that is constant per old
cell (``ρ = m_e / A_e``, the cell's mass over its current area) at the new Gauss points; where
neighbouring old cells' densities differ strongly (the stretched, failed cells of the parting
row beside their unstretched neighbours) a new cell straddling them takes the density of
whichever cell its points fall in, and the new mass misses the old one (1.9 % of the chip's
mass late in the baseline at 6 across t0, before the per-body correction).

:func:`overlap_masses` gives each new cell the mass it overlaps instead:
``m_j = Σ_i ρ_i |A_i ∩ B_j|`` with ``A_i`` the old cells, ``B_j`` the new ones, the areas of
the intersections of the two convex quads computed exactly (Sutherland–Hodgman clipping of
``B_j`` by each edge of ``A_i``, shoelace area). Since ``Σ_j |A_i ∩ B_j| = |A_i|`` wherever the
new cells cover the old ones, the total is the old mass to round-off; the only mass change
left is the material the new boundary leaves out (a cut-off corner, the chord of a convex
stretch of a re-sampled boundary: :mod:`fem.resample`) — a new cell's part outside the old
mesh takes no mass (:func:`fem.restart.restart` gives such a cell the density of its covered
part, so that only the net change of area changes the mass). Old cells must be convex
(every cell of a model that still runs: a scaled Jacobian > 0 at all four corners).

Candidate pairs come from a uniform grid of bins (side: the largest old cell's bounding box)
over the old cells' bounding boxes.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: dolfinx quad corners (0,0), (1,0), (0,1), (1,1) in polygon order
_RING = np.array([0, 1, 3, 2], dtype=np.int64)


@njit(cache=True)
def _ccw(x, cell, out):
    """The quad's corners as a counter-clockwise polygon into ``out`` (4, 2)."""
    for k in range(4):
        out[k, 0] = x[cell[_RING[k]], 0]
        out[k, 1] = x[cell[_RING[k]], 1]
    a = 0.0
    for k in range(4):
        j = (k + 1) % 4
        a += out[k, 0] * out[j, 1] - out[j, 0] * out[k, 1]
    if a < 0.0:
        for k in range(2):
            for d in range(2):
                t = out[k, d]
                out[k, d] = out[3 - k, d]
                out[3 - k, d] = t


@njit(cache=True)
def _area(p, n) -> float:
    a = 0.0
    for k in range(n):
        j = (k + 1) % n
        a += p[k, 0] * p[j, 1] - p[j, 0] * p[k, 1]
    return 0.5 * a


@njit(cache=True)
def overlap_area(subject, clip) -> float:
    """Area [m²] of the intersection of the convex counter-clockwise polygons ``subject``
    (n, 2) and ``clip`` (m, 2) (Sutherland–Hodgman)."""
    cap = subject.shape[0] + 2 * clip.shape[0] + 2
    p = np.empty((cap, 2))
    q = np.empty((cap, 2))
    n = subject.shape[0]
    p[:n] = subject
    for e in range(clip.shape[0]):
        ax, ay = clip[e, 0], clip[e, 1]
        bx, by = clip[(e + 1) % clip.shape[0], 0], clip[(e + 1) % clip.shape[0], 1]
        m = 0
        for k in range(n):
            cx, cy = p[k, 0], p[k, 1]
            dx, dy = p[(k + 1) % n, 0], p[(k + 1) % n, 1]
            sc = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)  # ≥ 0: inside (left)
            sd = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax)
            if sc >= 0.0:
                q[m, 0], q[m, 1] = cx, cy
                m += 1
            if (sc >= 0.0) != (sd >= 0.0):
                t = sc / (sc - sd)
                q[m, 0], q[m, 1] = cx + t * (dx - cx), cy + t * (dy - cy)
                m += 1
        n = m
        if n == 0:
            return 0.0
        p[:n] = q[:n]
    return _area(p, n)


@njit(cache=True)
def _masses(xo, co, rho, xn, cn, out, cov):
    nco, ncn = co.shape[0], cn.shape[0]
    lo = np.empty((nco, 2))
    hi = np.empty((nco, 2))
    for i in range(nco):
        for d in range(2):
            v = xo[co[i], d]
            lo[i, d], hi[i, d] = v.min(), v.max()
    x0, y0 = lo[:, 0].min(), lo[:, 1].min()
    side = max((hi[:, 0] - lo[:, 0]).max(), (hi[:, 1] - lo[:, 1]).max())
    nx = int((hi[:, 0].max() - x0) / side) + 1
    ny = int((hi[:, 1].max() - y0) / side) + 1
    count = np.zeros(nx * ny + 1, dtype=np.int64)
    for i in range(nco):  # each old cell in the bins its box touches (two passes: CSR)
        for bx in range(int((lo[i, 0] - x0) / side), int((hi[i, 0] - x0) / side) + 1):
            for by in range(int((lo[i, 1] - y0) / side), int((hi[i, 1] - y0) / side) + 1):
                count[bx * ny + by + 1] += 1
    start = np.cumsum(count)
    fill = start[:-1].copy()
    items = np.empty(start[-1], dtype=np.int64)
    for i in range(nco):
        for bx in range(int((lo[i, 0] - x0) / side), int((hi[i, 0] - x0) / side) + 1):
            for by in range(int((lo[i, 1] - y0) / side), int((hi[i, 1] - y0) / side) + 1):
                items[fill[bx * ny + by]] = i
                fill[bx * ny + by] += 1
    pa = np.empty((4, 2))
    pb = np.empty((4, 2))
    seen = np.full(nco, -1, dtype=np.int64)
    for j in range(ncn):
        _ccw(xn, cn[j], pb)
        m = 0.0
        a = 0.0
        bx0 = max(int((pb[:, 0].min() - x0) / side), 0)
        bx1 = min(int((pb[:, 0].max() - x0) / side), nx - 1)
        by0 = max(int((pb[:, 1].min() - y0) / side), 0)
        by1 = min(int((pb[:, 1].max() - y0) / side), ny - 1)
        for bx in range(bx0, bx1 + 1):
            for by in range(by0, by1 + 1):
                b = bx * ny + by
                for t in range(start[b], start[b + 1]):
                    i = items[t]
                    if seen[i] == j:  # an old cell in two bins: once
                        continue
                    seen[i] = j
                    if (lo[i, 0] > pb[:, 0].max() or hi[i, 0] < pb[:, 0].min()
                            or lo[i, 1] > pb[:, 1].max() or hi[i, 1] < pb[:, 1].min()):
                        continue
                    _ccw(xo, co[i], pa)
                    ov = overlap_area(pb, pa)
                    m += rho[i] * ov
                    a += ov
        out[j] = m
        cov[j] = a


def overlap_masses(x_old, cells_old, rho_old, x_new, cells_new, *, covered=False):
    """(nc_new,) [kg/m]: ``Σ_i ρ_i |A_i ∩ B_j|`` for each new cell ``B_j`` (module doc);
    ``x_*`` node coordinates (n, ≥2), ``cells_*`` (nc, 4) in dolfinx order, ``rho_old``
    (nc_old,) [kg/m³] the old cells' densities (as mass per current area). ``covered``:
    also ``Σ_i |A_i ∩ B_j|`` [m²], the part of each new cell inside the old mesh."""
    out = np.empty(len(cells_new))
    cov = np.zeros(len(cells_new))
    if len(cells_new) and len(cells_old):
        _masses(np.ascontiguousarray(x_old[:, :2], dtype=float),
                np.ascontiguousarray(cells_old, dtype=np.int64),
                np.ascontiguousarray(rho_old, dtype=float),
                np.ascontiguousarray(x_new[:, :2], dtype=float),
                np.ascontiguousarray(cells_new, dtype=np.int64), out, cov)
    else:
        out[:] = 0.0
    return (out, cov) if covered else out
