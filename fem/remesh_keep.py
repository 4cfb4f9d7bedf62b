r"""Bodies whose mesh a remesh keeps as it is (issue 11, FE-remesh: the elastic tool).

:func:`fem.remesh.remesh` meshes again only the bodies that distort (the workpiece). A body
given in its ``keep`` goes into the gmsh model as a *discrete* surface holding its current
quads verbatim — the same cells on the same nodes at their current positions — added after
gmsh has meshed the other surfaces, so gmsh neither re-samples nor recombines it; its
boundary facets whose two nodes lie in a tag's node set (the clamp) go in as discrete
curves of that physical group. Why: the tool is elastic and hardly strains (its cells keep
the quality they started with), but meshing it again at every remesh from its boundary
facets (:data:`fem.remesh.BOUNDARY_SIZED`) made a different mesh each time (baseline at 9
across t0: 271 cells at the start, 1,011–1,280 after the remeshes), and where blossom left
triangles in the tool (baseline at 9 across t0, the 32nd remesh: 4 and 2 triangles in the
tool in the two frontal tries, a 0.023 cell of the tool's rake face in the Delaunay one)
the whole model went to the split fallback (10,134 cells, the worst cell 0.046 on the
chip). Kept, the tool's state moves to the new mesh unchanged (the same points).
"""

from __future__ import annotations

import numpy as np

from . import contact as C

#: gmsh element types: 2-node line, 4-node quadrangle
_LINE, _QUAD = 1, 3
#: dolfinx quad corners (0,0), (1,0), (0,1), (1,1) in gmsh's order (around the cell)
_TO_GMSH = (0, 1, 3, 2)


def kept_bodies(x, cells, sign0, bodies: dict, keep, tags: dict) -> dict:
    """``{body: (points (k, 2), quads (m, 4) into points in gmsh order, {tag: facets (f, 2)
    into points})}`` for each body in ``keep``: its live cells' nodes at the coordinates ``x``
    and its boundary facets whose two nodes are both in a tag's node set ``tags[tag]``."""
    out = {}
    for body in keep or ():
        sel = np.asarray(bodies[body], dtype=np.int64)
        c = np.asarray(cells[sel], dtype=np.int64)
        nodes, inv = np.unique(c, return_inverse=True)
        quads = inv.reshape(c.shape)[:, list(_TO_GMSH)]
        seg = C.boundary_segments(c, sign0[sel], x.shape[0])
        local = np.full(x.shape[0], -1, dtype=np.int64)
        local[nodes] = np.arange(len(nodes))
        facets = {}
        for t, ns in tags.items():
            inset = np.zeros(x.shape[0], dtype=bool)
            inset[np.asarray(ns, dtype=np.int64)] = True
            f = seg[inset[seg[:, 0]] & inset[seg[:, 1]]]
            if len(f):
                facets[t] = local[f]
        out[body] = (np.asarray(x[nodes, :2], dtype=float), quads, facets)
    return out


def add_kept(gmsh, kept: dict, lines_of_tag: dict) -> dict:
    """Add the :func:`kept_bodies` to the meshed gmsh model as discrete entities (node and
    element tags after the largest ones gmsh has used); the curves of each tag appended to
    ``lines_of_tag``. Returns ``{body: surface tag}``."""
    mesh = gmsh.model.mesh
    surfaces = {}
    for body, (p, quads, facets) in kept.items():
        s = gmsh.model.addDiscreteEntity(2)
        n0 = int(mesh.getMaxNodeTag())
        ntags = n0 + 1 + np.arange(len(p))
        xyz = np.column_stack([p, np.zeros(len(p))]).ravel()
        mesh.addNodes(2, s, ntags.tolist(), xyz.tolist())
        e0 = int(mesh.getMaxElementTag())
        mesh.addElementsByType(s, _QUAD, (e0 + 1 + np.arange(len(quads))).tolist(),
                               ntags[quads].ravel().tolist())
        for t, f in facets.items():
            c = gmsh.model.addDiscreteEntity(1)
            e0 = int(mesh.getMaxElementTag())
            mesh.addElementsByType(c, _LINE, (e0 + 1 + np.arange(len(f))).tolist(),
                                   ntags[f].ravel().tolist())
            lines_of_tag.setdefault(t, []).append(c)
        surfaces[body] = s
    if kept:
        mesh.renumberNodes()  # dolfinx reads node tags 1..N (gmsh leaves gaps)
        mesh.renumberElements()
    return surfaces
