r"""Boundary wedges of a recombined quad mesh undone by a diagonal flip (issue 11, FE-remesh).

Blossom recombination can leave a quad with two consecutive boundary facets a–v–b at a
boundary vertex v that belongs to that quad only: where the boundary is straight at v the
quad's angle there is ≈ 180° and its scaled Jacobian ≈ 0 (a "wedge": baseline at 9 across
t0, a straight stretch of the chip's free surface, 0.039 in the frontal-Delaunay-for-quads
try while the other tries left triangles; the remesh was refused and the run ended
``distorted``). Gmsh's smoothing, topology optimisation and minimum-quality options did not
remove it. :func:`flip_wedges` does: the wedge quad (a, v, b, c) and its neighbour across
b–c (or c–a) form a hexagon, which is split again into two quads by the diagonal from v to
the hexagon's opposite vertex — each then has v as a corner with one boundary facet and one
interior edge, so its angle at v is that of the diagonal (about 90° on a straight
boundary). The flip is taken only where both new quads are better than the worse of the
two old ones; nodes and boundary facets are unchanged.
"""

from __future__ import annotations

import numpy as np


def quad_quality(x, q) -> float:
    """Minimum over the corners of the counter-clockwise quad ``q`` (4 node indices into
    ``x`` (n, 2)) of ``det[e_next, e_prev] / (|e_next| |e_prev|)`` (the sine of the corner
    angle: 1 for a rectangle, ≤ 0 for a reflex or inverted corner)."""
    p = x[np.asarray(q)]
    out = np.inf
    for i in range(4):
        e1 = p[(i + 1) % 4] - p[i]
        e2 = p[i - 1] - p[i]
        n = np.hypot(*e1) * np.hypot(*e2)
        out = min(out, (e1[0] * e2[1] - e1[1] * e2[0]) / n if n > 0 else -1.0)
    return float(out)


def _qualities(x, quads) -> np.ndarray:
    """:func:`quad_quality` of every quad (m,), vectorised."""
    p = x[quads]
    e1 = np.roll(p, -1, axis=1) - p
    e2 = np.roll(p, 1, axis=1) - p
    n = np.hypot(e1[..., 0], e1[..., 1]) * np.hypot(e2[..., 0], e2[..., 1])
    s = (e1[..., 0] * e2[..., 1] - e1[..., 1] * e2[..., 0]) / np.where(n > 0, n, 1.0)
    return np.where(n > 0, s, -1.0).min(axis=1)


def flip_wedges(x, quads, below: float = 0.3) -> tuple[np.ndarray, int]:
    """(quads, flips): the counter-clockwise quads (m, 4) (node indices into ``x`` (n, 2))
    with each wedge (module doc) whose quality is below ``below`` flipped with a neighbour
    where that makes both new quads better than the worse old one."""
    quads = np.array(quads, dtype=np.int64)
    edges: dict = {}

    def index(c, sign):
        for i in range(4):
            key = frozenset((int(quads[c, i]), int(quads[c, (i + 1) % 4])))
            if sign > 0:
                edges.setdefault(key, set()).add(c)
            else:
                edges[key].discard(c)

    for c in range(len(quads)):
        index(c, +1)
    count = np.bincount(quads.ravel(), minlength=len(x))
    flips = 0
    for c in np.flatnonzero(_qualities(x, quads) < below):
        q = [int(t) for t in quads[c]]
        qc = quad_quality(x, q)
        for i in range(4):
            a, v, b, o = (q[(i + k) % 4] for k in (-1, 0, 1, 2))
            if count[v] != 1 or len(edges[frozenset((a, v))]) != 1 \
                    or len(edges[frozenset((v, b))]) != 1:
                continue
            best = None
            for e in ((b, o), (o, a)):
                nb = [k for k in edges[frozenset(e)] if k != c]
                if not nb:
                    continue
                p = [int(t) for t in quads[nb[0]]]
                j = p.index(e[1])  # the neighbour runs e[1] → e[0] (counter-clockwise)
                if p[(j + 1) % 4] != e[0]:
                    continue
                r, s = p[(j + 2) % 4], p[(j + 3) % 4]  # its two other corners, in order
                if e == (b, o):  # hexagon a v b r s o: the diagonal v–s
                    n1, n2 = (v, b, r, s), (s, o, a, v)
                else:  # hexagon a v b o r s: the diagonal v–r
                    n1, n2 = (v, b, o, r), (r, s, a, v)
                worse = min(qc, quad_quality(x, p))
                qn = min(quad_quality(x, n1), quad_quality(x, n2))
                if qn > worse and (best is None or qn > best[0]):
                    best = (qn, nb[0], n1, n2)
            if best is not None:
                index(c, -1)
                index(best[1], -1)
                quads[c], quads[best[1]] = best[2], best[3]
                index(c, +1)
                index(best[1], +1)
                count = np.bincount(quads.ravel(), minlength=len(x))
                flips += 1
                break
    return quads, flips


def flip_surface(gmsh, surface: int, below: float = 0.3) -> int:
    """:func:`flip_wedges` on the quads of the meshed gmsh ``surface`` (its elements
    replaced where a flip was made); returns the number of flips."""
    mesh = gmsh.model.mesh
    types, etags, enodes = mesh.getElements(2, surface)
    if len(types) != 1 or mesh.getElementProperties(types[0])[0] != "Quadrilateral 4":
        return 0
    ntags, xyz, _ = mesh.getNodes()
    index = {int(t): k for k, t in enumerate(ntags)}
    x = np.asarray(xyz).reshape(-1, 3)[:, :2]
    quads = np.array([index[int(t)] for t in enodes[0]], dtype=np.int64).reshape(-1, 4)
    area = 0.5 * np.sum(x[quads, 0] * np.roll(x[quads, 1], -1, axis=1)
                        - np.roll(x[quads, 0], -1, axis=1) * x[quads, 1], axis=1)
    cw = area < 0
    quads[cw] = quads[cw, ::-1]
    new, flips = flip_wedges(x, quads, below)
    if flips:
        new[cw] = new[cw, ::-1]  # each cell back in the surface's orientation
        inv = np.asarray(ntags, dtype=np.int64)
        mesh.removeElements(2, surface)
        mesh.addElementsByType(surface, types[0], list(map(int, etags[0])),
                               inv[new].ravel().tolist())
    return flips
