r"""Node-to-surface contact of the FE model: penalty with Coulomb friction (numba kernels).

No dolfinx here: plain arrays in geometry-node numbering (``x`` (nn, 3) node coordinates [m],
``v`` (nn, 2) velocities at the half step [m/s], ``f`` (nn, 2) the contact force being summed
[N/m]). The pointwise law is :mod:`cutting.contact` (called, never copied): normal force
``k g`` on the penetration ``g`` of a node, and Coulomb friction by the elastic tangential
predictor returned to the cone ``|f_t| ≤ μ f_n``. The tangential force is state: ``ft`` (nn, 2)
[N/m] holds each node's tangential contact force (a vector along the tangent of its last
contact; zero out of contact), projected on the current tangent ``t = (−n_y, n_x)`` at the next
step; the tangential displacement of a step is ``Δu_t = (v_a − v_surface)·t Δt``.

* :func:`contact_rigid` — nodes against the rigid tool's signed distance
  (:func:`cutting.tool.signed_distance`);
* :func:`contact_deformable` — nodes against a closed boundary loop of a deformable body (the
  elastic tool), :func:`contact_segments` — nodes against a set of oriented boundary facets
  (the live boundary of the workpiece), both through :func:`node_segment_force`, whose normal is
  the gradient of the distance (the penalty force derives from ½ k g²) and whose reaction is
  shared by the segment's two nodes by the projection parameter.

Each returns ``(frictional work, spring energy)`` of the step [J/m]: the work dissipated by
friction (:func:`cutting.contact.coulomb_friction`) and the energy now stored in the normal and
tangential penalty springs (:func:`cutting.contact.spring_energy`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from cutting.contact import coulomb_friction, normal_force, spring_energy
from cutting.tool import signed_distance


@dataclass
class Contact:
    """Contact set-up: ``kind`` 'rigid' (``geometry`` the packed tool) or 'deformable'
    (``loop`` the tool's boundary node loop), slave nodes drawn from the cells ``slave_cells``."""

    kind: str
    slave_cells: np.ndarray
    geometry: np.ndarray | None = None
    loop: np.ndarray | None = None
    gmax: float = 0.0
    stiffness: float = 0.0
    candidates: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    master_nodes: np.ndarray | None = None  # deformable: tool nodes checked against the
    segments: np.ndarray | None = None      # live boundary facets of the slave cells (2nd pass)
    exchange: object = None  # MPI: the global contact set (fem.parallel.Exchange); loop,
    cand_own: np.ndarray | None = None    # master_nodes then in global node numbers; the
    cand_ghost: np.ndarray | None = None  # candidates split into owned and ghost copies


@njit(cache=True)
def _release(a, ft):
    ft[a, 0] = 0.0
    ft[a, 1] = 0.0


@njit(cache=True)
def _tangential(a, nx, ny, vtx, vty, k, fn, mu, dt, ft):
    """The Coulomb law at node ``a`` with normal (nx, ny), moving at (vtx, vty) relative to the
    surface: updates ``ft[a]``; returns (f_t along t = (−n_y, n_x), frictional work)."""
    tx = -ny
    ty = nx
    f_t, dis = coulomb_friction(ft[a, 0] * tx + ft[a, 1] * ty, (vtx * tx + vty * ty) * dt, k,
                                fn, mu)
    ft[a, 0] = f_t * tx
    ft[a, 1] = f_t * ty
    return f_t, dis


@njit(cache=True)
def contact_rigid(x, v, cand, g, k, mu, dt, ft, f, loads_pts, loads_f):
    """Node-to-surface penalty contact of the nodes ``cand`` against the rigid tool ``g`` (its
    packed geometry): a node inside the tool (signed distance d < 0) gets ``f_n = −k d`` along
    the outward normal and the Coulomb force on its velocity.

    Adds the contact forces to ``f``; the forces on the tool (the opposite) are written to
    ``loads_f`` at ``loads_pts`` (zero rows for nodes out of contact). Returns
    ``(frictional work, spring energy)``.
    """
    w_fr = 0.0
    e_pen = 0.0
    for i in range(cand.shape[0]):
        a = cand[i]
        loads_pts[i, 0] = x[a, 0]
        loads_pts[i, 1] = x[a, 1]
        loads_f[i, 0] = 0.0
        loads_f[i, 1] = 0.0
        d, nx, ny = signed_distance(g, x[a, 0], x[a, 1])
        if d >= 0.0:
            _release(a, ft)
            continue
        fn = normal_force(k, -d)
        f_t, dis = _tangential(a, nx, ny, v[a, 0], v[a, 1], k, fn, mu, dt, ft)
        w_fr += dis
        e_pen += spring_energy(k, -d, f_t)
        fx = fn * nx - f_t * ny
        fy = fn * ny + f_t * nx
        f[a, 0] += fx
        f[a, 1] += fy
        loads_f[i, 0] = -fx
        loads_f[i, 1] = -fy
    return w_fr, e_pen


@njit(cache=True)
def node_segment_force(a, p0, p1, bxi, dist, x, v, xs, vs, k, mu, dt, ft, f, fs):
    """Penalty and Coulomb friction between node ``a`` (of ``x``, ``v``, ``ft``, ``f``) and the
    segment ``p0``–``p1`` (nodes of ``xs``, ``vs``, ``fs``: the same arrays, or under MPI the
    gathered contact rows, :mod:`fem.parallel`) whose nearest point to it is at parameter
    ``bxi`` and distance ``dist`` (the node is behind the segment: penetrating by ``dist``).
    The normal points from the node to that nearest point (the gradient of the distance, so
    the penalty force derives from ½ k g²: conservative); the slip is relative to the
    segment's velocity at ``bxi``. Adds the forces to ``f`` (the node) and, with opposite
    sign, to ``fs`` (the segment's ends); returns (frictional work, spring energy)."""
    if dist <= 0.0:
        _release(a, ft)
        return 0.0, 0.0
    px = x[a, 0]
    py = x[a, 1]
    nx = (xs[p0, 0] + bxi * (xs[p1, 0] - xs[p0, 0]) - px) / dist
    ny = (xs[p0, 1] + bxi * (xs[p1, 1] - xs[p0, 1]) - py) / dist
    fn = normal_force(k, dist)
    vmx = (1.0 - bxi) * vs[p0, 0] + bxi * vs[p1, 0]
    vmy = (1.0 - bxi) * vs[p0, 1] + bxi * vs[p1, 1]
    f_t, dis = _tangential(a, nx, ny, v[a, 0] - vmx, v[a, 1] - vmy, k, fn, mu, dt, ft)
    fx = fn * nx - f_t * ny
    fy = fn * ny + f_t * nx
    f[a, 0] += fx
    f[a, 1] += fy
    fs[p0, 0] -= (1.0 - bxi) * fx
    fs[p0, 1] -= (1.0 - bxi) * fy
    fs[p1, 0] -= bxi * fx
    fs[p1, 1] -= bxi * fy
    return dis, spring_energy(k, dist, f_t)


@njit(cache=True)
def contact_deformable(x, v, cand, loop, k, mu, dt, ft, f, gmax):
    """Node-to-segment penalty contact of the nodes ``cand`` against a deformable body whose
    boundary is the closed counter-clockwise node loop ``loop`` (the elastic tool).

    A node is in contact when it lies inside the loop (crossing-number test) within ``gmax`` of
    the nearest segment (:func:`node_segment_force` on that segment). Returns
    ``(frictional work, spring energy)``. (:func:`contact_loop` with the loop's nodes in the
    same arrays.)
    """
    return contact_loop(x, v, cand, x, v, loop, k, mu, dt, ft, f, f, gmax)


@njit(cache=True)
def contact_loop(x, v, cand, xs, vs, loop, k, mu, dt, ft, f, fs, gmax):
    """:func:`contact_deformable` of the nodes ``cand`` of ``x``, ``v`` (their forces into
    ``f``, their friction state ``ft``) against the loop ``loop`` of nodes of ``xs``, ``vs``
    (their reactions into ``fs``): under MPI the loop is in the gathered contact rows."""
    w_fr = 0.0
    e_pen = 0.0
    nl = loop.shape[0]
    xmin = np.inf
    xmax = -np.inf
    ymin = np.inf
    ymax = -np.inf
    for j in range(nl):
        xmin = min(xmin, xs[loop[j], 0])
        xmax = max(xmax, xs[loop[j], 0])
        ymin = min(ymin, xs[loop[j], 1])
        ymax = max(ymax, xs[loop[j], 1])
    for i in range(cand.shape[0]):
        a = cand[i]
        px = x[a, 0]
        py = x[a, 1]
        if px < xmin or px > xmax or py < ymin or py > ymax:
            _release(a, ft)
            continue
        inside = False
        best = np.inf
        bj = -1
        bxi = 0.0
        for j in range(nl):
            p0 = loop[j]
            p1 = loop[(j + 1) % nl]
            x0 = xs[p0, 0]
            y0 = xs[p0, 1]
            x1 = xs[p1, 0]
            y1 = xs[p1, 1]
            if (y0 > py) != (y1 > py):
                xc = x0 + (py - y0) * (x1 - x0) / (y1 - y0)
                if px < xc:
                    inside = not inside
            ex = x1 - x0
            ey = y1 - y0
            L2 = ex * ex + ey * ey
            xi = ((px - x0) * ex + (py - y0) * ey) / L2
            xi = min(max(xi, 0.0), 1.0)
            dd = (px - x0 - xi * ex) ** 2 + (py - y0 - xi * ey) ** 2
            if dd < best:
                best = dd
                bj = j
                bxi = xi
        if not inside or bj < 0 or best > gmax * gmax:
            _release(a, ft)
            continue
        dw, de = node_segment_force(a, loop[bj], loop[(bj + 1) % nl], bxi, math.sqrt(best), x,
                                    v, xs, vs, k, mu, dt, ft, f, fs)
        w_fr += dw
        e_pen += de
    return w_fr, e_pen


@njit(cache=True)
def _vertex_side(x, seg, vtx, px, py):
    """``(p − V)·N`` for the node ``vtx`` = V of the oriented segments ``seg``, ``N`` the sum
    of the unit outward normals ``(e_y, −e_x)/|e|`` of the segments that start or end at V
    (its pseudo-normal): < 0 when the point p lies inside."""
    nx = 0.0
    ny = 0.0
    for j in range(seg.shape[0]):
        if seg[j, 0] == vtx or seg[j, 1] == vtx:
            ex = x[seg[j, 1], 0] - x[seg[j, 0], 0]
            ey = x[seg[j, 1], 1] - x[seg[j, 0], 1]
            L = math.sqrt(ex * ex + ey * ey)
            if L > 0.0:
                nx += ey / L
                ny -= ex / L
    return (px - x[vtx, 0]) * nx + (py - x[vtx, 1]) * ny


@njit(cache=True)
def contact_segments(x, v, slaves, seg, k, mu, dt, ft, f, gmax, box):
    """Node-to-segment penalty contact of the nodes ``slaves`` against the oriented segments
    ``seg`` (ns, 2) — the live boundary facets of a body, each oriented counter-clockwise
    around its cell so that ``(e_y, −e_x)/|e|`` is the outward normal.

    The nearest segment gives the gap, and the node is in contact when it lies behind it.
    When the nearest point is an end node ``V`` of that segment (projection clamped), the side
    comes from V's pseudo-normal: ``N = Σ n̂`` over the segments that end or start at V, the
    node behind when ``(p − V)·N < 0`` (Bærentzen & Aanæs, IEEE TVCG 11, 2005; in 2-D the
    vertex normal is the sum of its two facet normals). That means behind both segments at a
    convex vertex and behind either one at a reflex vertex, which is the exact inside test of
    a simple polygon.

    The earlier rule, "behind all the segments that share the nearest point", fails at a
    reflex vertex that turns more than 90° (interior angle > 270°, e.g. the workpiece's notch
    around a sharp tool tip). Part of that vertex's normal cone lies inside the body but in
    front of one segment's line. A node in that part was released at a finite depth g and
    caught again deeper, so each such cycle lost and then created ``½ k g²``
    (``tests/fem/test_contact_vertex.py``).

    Only segments with a node inside ``box`` = (xmin, xmax, ymin, ymax) are searched. Returns
    ``(frictional work, spring energy)``.
    """
    w_fr = 0.0
    e_pen = 0.0
    ns = seg.shape[0]
    for i in range(slaves.shape[0]):
        a = slaves[i]
        px = x[a, 0]
        py = x[a, 1]
        best = np.inf
        bj = -1
        bxi = 0.0
        sgn_best = 0.0
        for j in range(ns):
            p0 = seg[j, 0]
            p1 = seg[j, 1]
            x0 = x[p0, 0]
            y0 = x[p0, 1]
            x1 = x[p1, 0]
            y1 = x[p1, 1]
            if not ((box[0] <= x0 <= box[1] and box[2] <= y0 <= box[3])
                    or (box[0] <= x1 <= box[1] and box[2] <= y1 <= box[3])):
                continue
            ex = x1 - x0
            ey = y1 - y0
            L2 = ex * ex + ey * ey
            if L2 <= 0.0:
                continue
            xi = ((px - x0) * ex + (py - y0) * ey) / L2
            xi = min(max(xi, 0.0), 1.0)
            dd = (px - x0 - xi * ex) ** 2 + (py - y0 - xi * ey) ** 2
            sgn = (px - x0) * ey - (py - y0) * ex  # > 0: in front (outside)
            if dd < best:
                best = dd
                bj = j
                bxi = xi
                sgn_best = sgn
        if bj < 0 or best > gmax * gmax:
            _release(a, ft)
            continue
        behind = sgn_best < 0.0
        if bxi <= 0.0 or bxi >= 1.0:  # nearest point: the end node V (module doc)
            vtx = seg[bj, 0] if bxi <= 0.0 else seg[bj, 1]
            behind = _vertex_side(x, seg, vtx, px, py) < 0.0
        if not behind:
            _release(a, ft)
            continue
        dw, de = node_segment_force(a, seg[bj, 0], seg[bj, 1], bxi, math.sqrt(best), x, v, x,
                                    v, k, mu, dt, ft, f, f)
        w_fr += dw
        e_pen += de
    return w_fr, e_pen


def oriented_edges(cell_nodes, sign0) -> np.ndarray:
    """The four facets of each quad (``cell_nodes`` (m, 4) geometry nodes in dolfinx order,
    ``sign0`` their orientation at t = 0) as node pairs oriented counter-clockwise around their
    cell, facet by facet: (4m, 2)."""
    c = cell_nodes
    edges = np.concatenate([c[:, [0, 1]], c[:, [1, 3]], c[:, [3, 2]], c[:, [2, 0]]])
    flip = np.tile(sign0 < 0, 4)
    edges[flip] = edges[flip][:, ::-1]
    return edges


def single_edges(edges, nn) -> np.ndarray:
    """The oriented ``edges`` (node numbers below ``nn``) that occur once (either way round)."""
    key = np.sort(edges, axis=1)
    _, inv, cnt = np.unique(key[:, 0] * nn + key[:, 1], return_inverse=True,
                            return_counts=True)
    return np.ascontiguousarray(edges[cnt[inv] == 1])


def boundary_segments(cell_nodes, sign0, nn) -> np.ndarray:
    """Boundary facets of a set of quads (``cell_nodes`` (m, 4) geometry nodes in dolfinx order,
    ``sign0`` their orientation at t = 0, ``nn`` the number of nodes) as node pairs oriented
    counter-clockwise around their cell (outward normal ``(e_y, −e_x)``): the facets that
    belong to one cell of the set only."""
    return single_edges(oriented_edges(cell_nodes, sign0), nn)


def loop_edges(cell_nodes, sign0) -> np.ndarray:
    """The facets of each quad oriented counter-clockwise, cell by cell: (4m, 2) (the order in
    which :func:`loop_of_edges` meets them)."""
    order = np.array([0, 1, 1, 3, 3, 2, 2, 0])
    e = np.asarray(cell_nodes, dtype=np.int64)[:, order].reshape(-1, 4, 2)
    flip = np.asarray(sign0) < 0
    e[flip] = e[flip][:, :, ::-1]
    return e.reshape(-1, 2)


def loop_of_edges(edges) -> np.ndarray:
    """The boundary of a set of cells (their :func:`loop_edges`) as one counter-clockwise loop
    of nodes: the facets met once, chained from the first one met."""
    count: dict = {}
    for p, q in np.asarray(edges, dtype=np.int64).tolist():
        key = (min(p, q), max(p, q))
        count[key] = (count.get(key, (0, None))[0] + 1, (p, q))
    nxt = {pq[0]: pq[1] for n, pq in count.values() if n == 1}
    start = next(iter(nxt))
    loop = [start]
    while True:
        n = nxt[loop[-1]]
        if n == start:
            break
        loop.append(n)
        if len(loop) > len(nxt):
            raise RuntimeError("tool boundary is not one closed loop")
    return np.array(loop, dtype=np.int64)


def contact_forces(c: Contact | None, x, v, mu, dt, ft, f_c, loads_pts, loads_f):
    """All contact forces of the set-up ``c`` into ``f_c`` (zeroed first): rigid — the
    candidates against the tool's signed distance (:func:`contact_rigid`, loads on the tool
    into ``loads_pts``/``loads_f``); deformable — the candidates against the tool's boundary
    loop (:func:`contact_deformable`) and the tool's nodes against the live boundary facets of
    the workpiece (:func:`contact_segments`). Returns (friction dissipation, spring energy)."""
    f_c[:] = 0.0
    if c is None or len(c.candidates) == 0:
        return 0.0, 0.0
    if c.kind == "rigid":
        return contact_rigid(x, v, c.candidates, c.geometry, c.stiffness, mu, dt, ft, f_c,
                             loads_pts, loads_f)
    w1, e1 = contact_deformable(x, v, c.candidates, c.loop, c.stiffness, mu, dt, ft, f_c,
                                c.gmax)
    box = np.array([x[c.loop, 0].min() - c.gmax, x[c.loop, 0].max() + c.gmax,
                    x[c.loop, 1].min() - c.gmax, x[c.loop, 1].max() + c.gmax])
    w2, e2 = contact_segments(x, v, c.master_nodes, c.segments, c.stiffness, mu, dt, ft, f_c,
                              c.gmax, box)
    return w1 + w2, e1 + e2
