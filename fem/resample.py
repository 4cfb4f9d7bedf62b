r"""Re-sampling of a body's boundary polygon at remesh time (issue 11, FE-remesh).

:func:`fem.remesh.remesh` used to keep every boundary node, so a sharp corner of the free
surface (a chip's curl, a fold on the machined surface) went into every new mesh, and a
stretched or compressed boundary facet forced a bad element next to it. :func:`resample_loop`
builds the new boundary of one closed loop instead:

* **kept** verbatim: the ``fixed`` vertices (the caller's: driven and clamped nodes, nodes in
  contact with the tool; those given as ``soft``, the contact nodes, only where they are at
  least ``thin`` = 0.6 × the size apart along the loop: compressed contact facets, 8 µm
  where the size is 42 µm, ended the baseline at 6 across t0 with a cell of quality 0.15)
  and the *feature* corners, where the boundary turns by at least ``feature_deg`` (default
  25°) either way and that are not sharp: the shape, and so the area, is kept there. Every
  run between two kept vertices is re-sampled, a single old facet too (an 80 µm facet of
  the baseline at 9 across t0 between two contact nodes at the tool's tip, 3 sizes long,
  kept as one facet: blossom then left triangles in every try).
* **sharp corners cut off**: a convex vertex (material side) of interior angle below
  ``sharp_deg`` (default 50°: the element at a corner of angle θ has a scaled Jacobian of at
  most sin θ, and a thin flap of the machined surface — a 44° tip beside a 312° notch, one
  element thick, baseline at 6 across t0, 83 % of travel — gave no gmsh mesh better than
  0.196 with the tip kept, 0.43 with it cut) that is not fixed is replaced by the two points at arc distance
  ``d = h`` (the size field at the vertex, at most half the arc to the next kept or sharp
  vertex) along the boundary either side: the chord between them becomes a facet. For a
  corner between two straight facets the area removed is the triangle ``½ d² sin θ``.
  Two chamfers that meet share their point.
* **pockets closed**: a run between two consecutive kept contact vertices (``soft``) that
  bounds a small void of the outside — chord at most ``pocket`` × h, depth at most ½ h,
  no point of the tool in it — becomes its chord (:func:`fem.polygon.pockets`: the void trapped
  between the chip's underside and the rake face, a 9° slit beside a 16° flap; baseline at
  9 across t0, 81 % of travel, where blossom left triangles in every unsplit try).
* **runs re-sampled**: between two consecutive kept points the polyline is re-sampled to
  the size field: ``n = max(1, round(∫ ds / h))`` segments at equal increments of
  ``∫ ds / h`` (h at sub-points of each facet, at most a quarter of the local size apart),
  the points placed on the old polyline by arc length. A stretched facet is so refined and
  compressed facets coarsened; on a straight run the area is unchanged. The loop's facet
  count is made even (blossom recombines a surface into quads only with an even number of
  boundary edges; an odd one sent gmsh to the split fallback).

Placed on the old polyline, the new facets (chords) would cut off the material of each
convex stretch and add a sliver outside each concave one: the area, and with it the mass
(:mod:`fem.remap`: a new cell's density is the old mass it overlaps over the area it
overlaps), would change by the sum of these lenses. So the new interior points of each run
are then moved along their normals by one offset δ that makes the signed area between the
old and the new polyline zero (``keep_area``; δ is a fraction of the sagitta), or, for the
two runs beside a cut-off corner (or a closed pocket), minus half the area
cut off each: the loop's area is kept
(to the three Newton steps' round-off) and the material of the cut corner moved beside it.
The largest distance of an old vertex from the chord that replaces it plus |δ|,
``deviation``, bounds how far a new mesh point can lie outside the old mesh:
:func:`fem.transfer.transfer` is given 1.5 × it as its ``padding`` (points within it are
evaluated by the old cell nearest to them, extrapolated; farther points still raise).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .polygon import inside_polygon, pockets, polygon_area, turning_angles  # noqa: F401


@dataclass
class LoopReport:
    """What :func:`resample_loop` did to one loop: vertices before/after, corners cut, signed
    areas [m²] before/after (shoelace, > 0 counter-clockwise), largest chord deviation [m],
    pockets closed (:func:`fem.polygon.pockets`)."""

    n_old: int
    n_new: int
    cut: int
    area_old: float
    area_new: float
    deviation: float
    pockets: int = 0


def _point_at(s_pts, pts, s):
    """Points at arc positions ``s`` along the polyline ``pts`` of arc positions ``s_pts``."""
    return np.column_stack([np.interp(s, s_pts, pts[:, 0]), np.interp(s, s_pts, pts[:, 1])])


def _weights(pts, size):
    """(arc positions of the vertices of the open polyline ``pts``, sub-point arc positions,
    ∫ ds/h at them): h at sub-points of each facet at most a quarter of the size apart."""
    seg = np.diff(pts, axis=0)
    ln = np.hypot(seg[:, 0], seg[:, 1])
    s_pts = np.concatenate([[0.0], np.cumsum(ln)])
    s_sub, w_sub = [0.0], [0.0]
    for k in range(len(ln)):
        mid = pts[k] + 0.5 * seg[k]
        m = max(1, int(np.ceil(4.0 * ln[k] / size(mid[0], mid[1]))))
        for j in range(1, m + 1):
            q = pts[k] + (j - 0.5) / m * seg[k]
            w_sub.append(w_sub[-1] + ln[k] / m / size(q[0], q[1]))
            s_sub.append(s_pts[k] + j / m * ln[k])
    return s_pts, np.array(s_sub), np.array(w_sub)


def _place(pts, s_pts, s_sub, w_sub, n):
    """(interior points of ``pts`` re-sampled to ``n`` segments at equal increments of
    ∫ ds/h, the largest distance of an old interior vertex from the new chord over it)."""
    s_new = np.interp(np.linspace(0.0, w_sub[-1], n + 1)[1:-1], w_sub, s_sub)
    new = _point_at(s_pts, pts, s_new)
    chord_s = np.concatenate([[0.0], s_new, [s_pts[-1]]])
    chord_p = np.vstack([pts[:1], new, pts[-1:]])
    dev = 0.0
    for k in range(1, len(pts) - 1):
        j = min(int(np.searchsorted(chord_s, s_pts[k], side="right")) - 1, n - 1)
        a, b = chord_p[j], chord_p[j + 1]
        t = b - a
        L = np.hypot(t[0], t[1])
        r = pts[k] - a
        d = abs(t[0] * r[1] - t[1] * r[0]) / L if L > 0 else np.hypot(r[0], r[1])
        dev = max(dev, d)
    return new, dev


def _restore_area(run, new, gain: float = 0.0):
    """(``new`` moved along its vertex normals by one offset δ so that the polygon between the
    old polyline ``run`` (k+1, 2) and the new one (its ends, ``new`` between) has the signed
    area −``gain`` (the run adds ``gain`` [m²] of material; 0: the run's area kept), |δ| [m]):
    three Newton steps on the area, which is quadratic in δ."""
    ends = run[[0, -1]]

    def lens(q):  # signed area between the old polyline and the new one
        return polygon_area(np.vstack([run, q[::-1], ends[:1]])[:-1]) if len(q) else 0.0

    full = np.vstack([ends[:1], new, ends[1:]])
    t = full[2:] - full[:-2]  # central tangents at the interior points
    nrm = np.column_stack([t[:, 1], -t[:, 0]]) / np.hypot(t[:, 0], t[:, 1])[:, None]  # right
    delta = 0.0
    for _ in range(3):
        q = new + delta * nrm
        a0 = lens(q) + gain
        eps = 1e-3 * max(abs(delta), 1e-6 * float(np.hypot(*np.diff(run, axis=0).T).sum()))
        da = (lens(q + eps * nrm) + gain - a0) / eps
        if da == 0.0:
            break
        delta -= a0 / da
    return new + delta * nrm, abs(delta)


def resample_loop(p, fixed, size, *, sharp_deg: float = 50.0, feature_deg: float = 25.0,
                  even: bool = True, keep_area: bool = True, soft=None, thin: float = 0.6,
                  pocket: float = 1.0, outside=None):
    """``(q (m, 2), src (m,), report)``: the re-sampled closed loop ``p`` (n, 2) (module doc);
    ``fixed`` (n,) bool the vertices to keep; ``size(x, y)`` the target spacing [m]. ``src[i]``
    is the index in ``p`` of a new point that is an old vertex, −1 for a new point. ``even``:
    an even number of facets (an all-quad mesh of the loop needs one; where the counts add
    up odd, the run whose spacing exceeds the size most gets one segment more).
    ``keep_area``: the new interior points of each run moved along their normals by one
    offset that restores the run's area (module doc). ``soft`` (n,) bool: fixed vertices that
    may go where they crowd — one closer than ``thin`` × h along the loop to the last kept
    vertex is not kept (unless a feature corner). ``pocket``: a run between two consecutive
    kept ``soft`` vertices that bounds a pocket of the outside (the polygon of the run closed
    by its chord has the outside's orientation) at most ``pocket`` × h long (chord) and
    ½ h deep is closed by its chord (:func:`fem.polygon.pockets`; 0: none), unless one of the points
    ``outside`` (m, 2) (the other bodies' boundary nodes: the tool) lies in the pocket."""
    p0 = np.asarray(p, dtype=float)[:, :2]
    p, orig = untangle(p0, fixed)
    n = len(p)
    fixed = np.where(orig >= 0, np.asarray(fixed, dtype=bool)[np.maximum(orig, 0)], False)
    if soft is not None:
        soft = np.where(orig >= 0, np.asarray(soft, dtype=bool)[np.maximum(orig, 0)], False)
    turn = turning_angles(p)
    feature = np.abs(turn) >= np.radians(feature_deg)
    contact = None if soft is None else np.asarray(soft, dtype=bool).copy()
    if soft is not None:  # thin the soft fixed vertices where they crowd (module doc)
        soft = np.asarray(soft, dtype=bool) & fixed & ~feature
        ln = np.hypot(*(np.roll(p, -1, axis=0) - p).T)  # facet k → k + 1
        anchor = np.flatnonzero((fixed & ~soft) | feature)
        a0 = int(anchor[0]) if len(anchor) else 0
        pos = last = 0.0
        for i, k in enumerate(np.roll(np.arange(n), -a0)):
            if i:
                pos += ln[k - 1]
            if soft[k] and pos - last < thin * size(p[k, 0], p[k, 1]):
                fixed[k] = False
            elif fixed[k] or feature[k]:
                last = pos
    interior = np.pi - turn
    sharp = (~fixed) & (interior < np.radians(sharp_deg))
    keep = fixed | (feature & ~sharp)
    closed = {} if contact is None or pocket <= 0 else pockets(p, fixed, contact & fixed,
                                                                size, pocket, outside)
    for inside in closed.values():  # the pocket's chord replaces its run (no marks on it)
        keep[inside] = sharp[inside] = False
    if not (keep | sharp).any():  # a smooth loop: keep its first vertex as the start
        keep[0] = True
    # arc length around the loop, starting at a kept or sharp vertex
    start = int(np.flatnonzero(keep | sharp)[0])
    order = np.roll(np.arange(n), -start)
    pts = np.vstack([p[order], p[order[:1]]])
    ln = np.hypot(*np.diff(pts, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(ln)])
    total = s[-1]
    # breakpoints: (arc position, point, source index or -1, is the start of a chamfer)
    marks = [k for k in range(n) if keep[order[k]] or sharp[order[k]]]
    breaks = []
    for i, k in enumerate(marks):
        v = order[k]
        if keep[v]:  # a closed pocket's start: its run is one chord, like a chamfer's
            breaks.append((s[k], p[v], int(v), int(v) in closed))
            continue
        s_prev = s[marks[i - 1]] if i > 0 else s[marks[-1]] - total
        s_next = s[marks[i + 1]] if i + 1 < len(marks) else total + s[marks[0]]
        d = min(size(p[v, 0], p[v, 1]), 0.5 * (s[k] - s_prev), 0.5 * (s_next - s[k]))
        sa, sb = s[k] - d, s[k] + d
        pa = _point_at(s, pts, np.array([sa % total]))[0]
        pb = _point_at(s, pts, np.array([sb % total]))[0]
        breaks.append((sa, pa, -1, True))
        breaks.append((sb, pb, -1, False))
    # normalise positions into [0, total) and order (a chamfer may straddle the start)
    breaks = sorted(((b[0] % total,) + b[1:] for b in breaks), key=lambda b: (b[0], not b[3]))
    # two chamfers that meet (each reaches half the arc between them) share their point
    breaks = [b for i, b in enumerate(breaks)
              if i == 0 or b[0] - breaks[i - 1][0] > 1e-12 * total]
    runs = []  # (start point, its source, polyline to re-sample or None, its weights, n)
    caps = []  # (index in runs, area [m²] cut off) of each chamfer
    for i, (sa, pa, src_a, chamfer) in enumerate(breaks):
        sb, pb, src_b, _ = breaks[(i + 1) % len(breaks)]
        if sb <= sa:
            sb += total
        sv, eps = s[:n], 1e-12 * total
        s_in = np.concatenate([sv[(sv > sa + eps) & (sv < sb - eps)],
                               sv[(sv + total > sa + eps) & (sv + total < sb - eps)] + total])
        if chamfer:  # the cut-off corner: one chord, no points on it
            caps.append((len(runs), polygon_area(np.vstack([pa, _point_at(s, pts, s_in % total), pb]))))
            runs.append((pa, src_a, None, None, 1))
            continue
        run = np.vstack([pa, _point_at(s, pts, s_in % total), pb])
        w = _weights(run, size)
        k = max(1, int(round(w[2][-1])))
        runs.append((pa, src_a, run, w, k))
    if even and sum(r[4] for r in runs) % 2:  # all quads need an even count: one more
        free = [k for k, r in enumerate(runs) if r[2] is not None]  # segment where h is
        if free:                                                     # exceeded most
            k = max(free, key=lambda k: runs[k][3][2][-1] / runs[k][4])
            runs[k] = runs[k][:4] + (runs[k][4] + 1,)
    gain = np.zeros(len(runs))  # area [m²] each run is to add: the neighbouring caps'
    for k, a in caps:
        side = [j % len(runs) for j in (k - 1, k + 1)  # runs with a point to move
                if runs[j % len(runs)][2] is not None and runs[j % len(runs)][4] > 1]
        for j in side:
            gain[j] += a / len(side)
    out_p, out_src = [], []
    dev = 0.0
    for r, (pa, src_a, run, w, k) in enumerate(runs):
        out_p.append(pa)
        out_src.append(src_a)
        if run is not None:
            new, d = _place(run, *w, k)
            if keep_area and len(new):
                new, off = _restore_area(run, new, gain[r])
                d += off
            dev = max(dev, d)
            out_p += list(new)
            out_src += [-1] * len(new)
    q = np.array(out_p)
    src = np.array(out_src, dtype=np.int64)
    src = np.where(src >= 0, orig[np.maximum(src, 0)], -1)  # indices into the given loop
    cut = int(sharp.sum())
    return q, src, LoopReport(len(p0), len(q), cut, polygon_area(p0), polygon_area(q), dev,
                              len(closed))


def _pairs(q, other=None):
    """(i, j, points): facet i of the closed loop ``q`` crosses facet j of ``q`` (not its
    neighbour; i < j) or segment j of ``other`` (m, 2, 2), at ``points`` (k, 2)."""
    a = q
    b = np.roll(q, -1, axis=0)
    if other is None:
        c, d = a, b
    else:
        c, d = other[:, 0], other[:, 1]

    def orient(p, r, s):  # (r − p) × (s − p), broadcast (n, 1) against (1, m)
        return ((r[..., 0] - p[..., 0]) * (s[..., 1] - p[..., 1])
                - (r[..., 1] - p[..., 1]) * (s[..., 0] - p[..., 0]))

    A, B, Cc, D = a[:, None], b[:, None], c[None], d[None]
    o1, o2 = orient(A, B, Cc), orient(A, B, D)
    o3, o4 = orient(Cc, D, A), orient(Cc, D, B)
    hit = (o1 * o2 < 0) & (o3 * o4 < 0)
    if other is None:
        n = len(q)
        i, j = np.indices(hit.shape)
        hit &= (j - i > 1) & (j - i != n - 1)
    i, j = np.nonzero(hit)
    t = (o1[i, j] / (o1[i, j] - o2[i, j]))[:, None]
    return i, j, (c[j] + t * (d[j] - c[j]) if len(i) else np.empty((0, 2)))


def crossings(q, other=None) -> np.ndarray:
    """Points (k, 2) where the closed loop ``q`` (n, 2) crosses itself (two facets that are
    not neighbours meet) or, with ``other`` (m, 2, 2) segments, crosses one of them."""
    return _pairs(q, other)[2]


def untangle(p, protect=None, max_knots: int = 50):
    """(loop, index of each of its vertices in ``p`` (−1: a crossing point)): the closed loop
    ``p`` (n, 2) with each self-crossing undone by cutting off its knot — at a crossing of
    facets i and j the loop runs X → p[i+1] … p[j] → X or X → p[j+1] … p[i] → X; the side
    with fewer vertices (none ``protect``-ed, else the other side) is dropped and X kept
    (a fold of the machined surface crossed the baseline's boundary at 6 across t0, 74 % of
    travel: gmsh then made a mesh dolfinx could not read)."""
    p = np.asarray(p, dtype=float)
    idx = np.arange(len(p))
    protect = np.zeros(len(p), bool) if protect is None else np.asarray(protect, bool)
    for _ in range(max_knots):
        i, j, x = _pairs(p)
        if not len(i):
            break
        i, j, x = int(i[0]), int(j[0]), x[0]
        inner = np.arange(i + 1, j + 1)
        outer = np.concatenate([np.arange(j + 1, len(p)), np.arange(0, i + 1)])
        drop_inner = len(inner) <= len(outer)
        if drop_inner and protect[idx[inner]].any() and not protect[idx[outer]].any():
            drop_inner = False
        keep = outer if drop_inner else inner  # the loop X, then the kept side in order
        p = np.vstack([x, p[keep]])
        idx = np.concatenate([[-1], idx[keep]])
    return p, idx


def resample_safe(p, fixed, soft, size, other, opts, tries: int = 4):
    """:func:`fem.resample.resample_loop`, with the old vertices within 3 sizes of a point
    where the new loop crosses itself or another body's boundary (``other`` segments) fixed
    and the loop re-sampled again; after ``tries`` every vertex is kept (the loop only
    untangled, :func:`fem.resample.untangle`). Crossings of ``other`` within 3 sizes of one
    of the old loop's own (a contact penetrating by the penalty law) do not count."""
    fixed = fixed.copy()
    hard = np.zeros(len(p), dtype=bool)  # kept near a crossing: not thinned
    before = crossings(p, other)  # the old loop's crossings of the other body (contact)

    def new_hits(q):
        hits = crossings(q, other)
        if len(before) and len(hits):
            d = np.hypot(*(hits[:, None] - before[None]).transpose(2, 0, 1)).min(axis=1)
            hits = hits[d > 3.0 * np.array([size(a, b) for a, b in hits])]
        return np.vstack([crossings(q), hits])

    for _ in range(tries):
        q, src, rep = resample_loop(p, fixed, size, soft=soft & ~hard,
                                    outside=other[:, 0] if len(other) else None, **opts)
        hits = new_hits(q)
        if not len(hits):
            return q, src, rep
        for c in hits:
            near = np.hypot(*(p - c).T) < 3.0 * size(c[0], c[1])
            fixed |= near
            hard |= near
    return resample_loop(p, np.ones(len(p), dtype=bool), size, **opts)
