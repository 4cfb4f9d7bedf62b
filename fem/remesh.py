r"""Remeshing of the FE model's bodies (issue 11, FE-remesh): quality, boundary, a new quad mesh.

* :func:`scaled_jacobian` — the quality measure: per cell the minimum over its four corners of
  the oriented scaled Jacobian ``s = sign0 · det[e₁, e₂] / (|e₁||e₂|)`` (e₁, e₂ the two edges
  leaving the corner; the sine of the corner angle for a parallelogram: 1 for a rectangle,
  0 when two edges at a corner line up, < 0 inverted — the distortion check of
  :func:`fem.kernels.inspect_cells` that ends a run is ``s ≤ 0``).
  :func:`needs_remesh` the trigger: ``min s < threshold`` over live cells (default 0.2, an
  angle of 11.5° or 168.5° at a corner, chosen because the baseline's cells at the tool tip
  go from 0.2 to inverted in ≈ 500 steps at 6 across t0, while a fresh gmsh mesh of it starts
  at 0.4–0.55), or every ``every`` steps.
* :func:`boundary_loops` — the current boundary of a set of live cells as closed, ordered
  loops of geometry nodes (counter-clockwise outer loop, clockwise holes), from the oriented
  boundary facets of :func:`fem.contact.boundary_segments`.
* :func:`size_field` — the scene's graded size: :meth:`cutting.scene.Resolution.spacing_at`
  (the same bands as :mod:`fem.mesh` and the SPH spacing; the function is reused, not copied)
  and the fine spacing within ``t0`` of the tool's sharp corner (the field follows the edge).
* :func:`remesh` — each body (but ``keep``: :mod:`fem.remesh_keep`) meshed again by gmsh
  from its boundary polygon, one gmsh line per facet, transfinite with its two end nodes. By default **every
  current boundary node is kept** (the new boundary *is* the old polygon: area to round-off,
  the clamp corners kept); with ``resample`` a body's loops are first re-sampled
  (:func:`fem.resample.resample_loop`: runs between kept vertices to the size field, sharp
  corners cut off, an even facet count; the tagged nodes and the caller's fixed nodes kept;
  a re-sampled loop that would cross itself or another body is re-sampled with the vertices
  near the crossing kept, else kept whole). The interior is frontal-Delaunay for quads (else
  frontal-Delaunay, else Delaunay: :data:`ATTEMPTS`, the next also tried when one's quality
  is below ``min_quality``) + blossom recombination at the size field. The
  element stays the B-bar Q1 of :mod:`fem.model` (locking-free, ``tests/fem/test_remesh.py``
  reruns the locking test on a remeshed block). If blossom leaves triangles (it can on a badly
  graded boundary), the surface is meshed again at twice the size and every element split
  (gmsh ``Mesh.SubdivisionAlgorithm`` 1, all quads; the boundary facets are then halved at
  their midpoints, which lie on the old polygon, so it is still reproduced exactly).

Boundary tags are carried **per facet**: ``tags`` maps a facet tag (e.g. :data:`fem.mesh.BOTTOM`)
to a node set (the driven nodes, the clamp); an old boundary facet whose two nodes both lie in
the set is tagged, and a new facet whose midpoint lies on a tagged old facet becomes a gmsh
line of that physical group, and so a facet of the new mesh's ``facet_tags`` with that value
(a re-sampled tagged stretch — straight: driven edges, the clamp — keeps its ends and its
tag; split fallbacks had halved the driven edge's facets for good: 10,992 cells at 77 % of
the baseline's travel at 6 across t0). Cell tags: the body number of each surface.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from . import contact as C
from .mesh import TOOL, MeshBundle
from .resample import polygon_area

#: further gmsh options of the remesh (name: value)
GMSH_OPTIONS: dict = {"Mesh.Smoothing": 5}  # Laplacian smoothing passes: blossom then
# recombines the baseline at 9 cells across t0 without the split fallback (and a better
# minimum scaled Jacobian at 6, 9 and 12)
#: the gmsh tries in turn (2-D algorithm, split): frontal-Delaunay for quads, frontal-Delaunay,
#: Delaunay — each recombined by blossom — then the split fallback (module doc), whose halved
#: boundary facets stay in later remeshes (the boundary nodes are kept), so it comes last.
#: The next is tried when blossom leaves triangles or the mesh's quality is below
#: :func:`remesh`'s ``min_quality`` (rake0 at 6 across t0, 28 % of travel: frontal-Delaunay
#: for quads put a 177.5° corner on the chip's free surface, 0.043; frontal-Delaunay 0.52)
ATTEMPTS = ((8, False), (6, False), (5, False), (8, True))
#: where no unsplit try reaches ``min_quality``, the re-sampled boundaries are re-sampled
#: again at these × the size field and meshed (the interior size unchanged) before the split
#: fallback: blossom put a 180° corner of a quad on a straight stretch of the chip's free
#: surface (0.046, baseline at 9 across t0, 52 % of travel); at 0.8 × h it made 0.59
RESAMPLE_RETRY = (0.8, 1.15)
#: bodies meshed again whose interior size comes from their own boundary facets, not the
#: size field: the tool (body 2) where it is not kept (:mod:`fem.remesh_keep`), with the fine
#: facets of its edge (rake30-round's 4 µm where the field asks 42 µm at 6 across t0)
BOUNDARY_SIZED: set = {TOOL}
#: dolfinx quad corners (0,0), (1,0), (0,1), (1,1): the two neighbours of each corner
_NEIGHBOURS = ((0, 1, 2), (1, 3, 0), (3, 2, 1), (2, 0, 3))
_NB = np.array(_NEIGHBOURS, dtype=np.int64)


@njit(cache=True)
def _cell_scaled_jacobian(x, cells, c, s0):
    """Minimum oriented scaled Jacobian of quad ``c``: over its corners, ``s0 · det[e1, e2] /
    (|e1| |e2|)`` with ``e1, e2`` the edges to the corner's two neighbours
    (:data:`_NEIGHBOURS`); −1 for a corner with a zero-length edge."""
    out = np.inf
    for k in range(4):
        a = cells[c, _NB[k, 0]]
        b = cells[c, _NB[k, 1]]
        d = cells[c, _NB[k, 2]]
        e1x, e1y = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1]
        e2x, e2y = x[d, 0] - x[a, 0], x[d, 1] - x[a, 1]
        n = np.sqrt(e1x * e1x + e1y * e1y) * np.sqrt(e2x * e2x + e2y * e2y)
        s = s0 * (e1x * e2y - e1y * e2x) / n if n > 0.0 else -1.0
        out = min(out, s)
    return out


@njit(cache=True)
def _scaled_jacobians(x, cells, sign0, out):
    for c in range(cells.shape[0]):
        out[c] = _cell_scaled_jacobian(x, cells, c, sign0[c])


@njit(cache=True)
def min_scaled_jacobian(x, cells, alive, sign0) -> float:
    """The smallest :func:`scaled_jacobian` over the live cells (no allocation: it is asked
    before every step of a remeshing run)."""
    q = np.inf
    for c in range(cells.shape[0]):
        if alive[c]:
            q = min(q, _cell_scaled_jacobian(x, cells, c, sign0[c]))
    return q


def scaled_jacobian(x, cells, sign0) -> np.ndarray:
    """Minimum oriented scaled Jacobian of each quad (nc,) on the coordinates ``x``; the two
    edges at each corner taken counter-clockwise for a cell of ``sign0`` > 0."""
    cells = np.ascontiguousarray(cells, dtype=np.int64)
    out = np.empty(len(cells))
    _scaled_jacobians(x, cells, np.broadcast_to(np.asarray(sign0, dtype=float),
                                                (len(cells),)).copy(), out)
    return out


def mesh_quality(msh) -> np.ndarray:
    """Minimum scaled Jacobian of each cell of a dolfinx quad mesh in its own orientation
    (the larger of the two orientations' values: > 0 for every valid quad)."""
    x = msh.geometry.x
    c = np.asarray(msh.geometry.dofmaps[0])
    one = np.ones(len(c))
    return np.maximum(scaled_jacobian(x, c, one), scaled_jacobian(x, c, -one))


def needs_remesh(model, *, threshold: float = 0.2, every: int | None = None,
                 cells=None) -> tuple[bool, float]:
    """(remesh now?, min scaled Jacobian of the live ``cells``): quality below ``threshold``,
    or ``every`` steps since the start (the model's :attr:`step_count`)."""
    if cells is None:
        q = float(min_scaled_jacobian(model.x, model.cells, model.alive, model.sign0))
    else:
        sel = np.asarray(cells)
        sel = sel[model.alive[sel]]
        q = float(scaled_jacobian(model.x, model.cells[sel], model.sign0[sel]).min())
    due = every is not None and model.step_count > 0 and model.step_count % every == 0
    return bool(q < threshold or due), q


def boundary_loops(x, cells, sign0) -> list[np.ndarray]:
    """Closed loops of geometry nodes around the cell set ``cells`` ((m, 4) node indices),
    each ordered along the oriented boundary facets (outward normal on the right of the
    direction of travel for a counter-clockwise loop); outer loop first (largest |area|).
    Raises on a pinched boundary (a node with two outgoing facets)."""
    seg = C.boundary_segments(cells, sign0, x.shape[0])
    nxt: dict[int, int] = {}
    for p, q in seg:
        if int(p) in nxt:
            raise RuntimeError(f"pinched boundary at node {int(p)}: two facets leave it")
        nxt[int(p)] = int(q)
    loops = []
    while nxt:
        start = next(iter(nxt))
        loop = [start]
        n = nxt.pop(start)
        while n != start:
            loop.append(n)
            n = nxt.pop(n)
        loops.append(np.array(loop, dtype=np.int64))
    areas = [abs(polygon_area(x[lp, :2])) for lp in loops]
    order = np.argsort(areas)[::-1]
    return [loops[k] for k in order]


def size_field(scene):
    """``h(x, y)`` [m]: the scene's graded spacing at height y (cut line at 0), and the fine
    spacing within t0 of the tool's sharp corner."""
    res, t0 = scene.resolution, scene.t0
    fine = scene.fine_spacing
    tip = np.asarray(scene.tool.corners()["sharp"], dtype=float)

    def h(x, y):
        s = res.spacing_at(y, t0)
        if (x - tip[0]) ** 2 + (y - tip[1]) ** 2 < t0 * t0:
            s = min(s, fine)
        return s

    return h


def remesh(x, cells, sign0, bodies: dict, size, tags: dict | None = None,
           comm=None, *, resample: dict | None = None, stats: dict | None = None,
           min_quality: float = 0.3, split_below: float = 0.25,
           resample_opts: dict | None = None, keep=()) -> MeshBundle:
    """A new all-quad dolfinx mesh of the bodies ``{body tag: cell indices}`` (their current
    boundaries on the coordinates ``x``, cells ``cells`` (nc, 4), orientation ``sign0``);
    ``size(x, y)`` the target spacing; ``tags`` ``{facet tag: node set}`` (module doc).
    ``resample`` ``{body tag: fixed (nn,) bool}``: the boundary of those bodies re-sampled
    (:func:`fem.resample.resample_loop`, the ends of each tagged stretch kept, the ``fixed`` ones as its
    ``soft`` vertices: kept where they do not crowd; ``resample_opts`` ``{body: keyword
    arguments of resample_loop}``); the
    others keep every boundary node. ``stats`` (a dict, filled in): per body the loops'
    :class:`fem.resample.LoopReport` (``"loops"``), the area change [m²] ``"area_change"``
    and the largest chord deviation [m] ``"deviation"`` (0 without re-sampling). The gmsh
    tries of :data:`ATTEMPTS` (then at :data:`RESAMPLE_RETRY`) are taken in turn until one's
    smallest scaled Jacobian reaches
    ``min_quality``; else the best of them is returned — the split one only where no unsplit
    one reached ``split_below`` (it doubles the cells and halves the kept boundary facets for
    good: rake-30 at 6 across t0 ended up with 9.7 µm facets on its driven edge). ``keep``:
    bodies whose cells go into the new mesh as they are (:mod:`fem.remesh_keep`: the
    tool), their tagged boundary facets with their tags."""
    import gmsh
    from mpi4py import MPI

    # isort: split
    from dolfinx.io import gmsh as dgmsh

    comm = MPI.COMM_WORLD if comm is None else comm
    tags = tags or {}
    init_here = not gmsh.isInitialized()
    if init_here:
        gmsh.initialize(interruptible=False)
    gmsh.option.setNumber("General.Terminal", 0)
    from .remesh_keep import kept_bodies
    kept = kept_bodies(x, cells, sign0, bodies, keep, tags)
    geometries: dict = {}

    def geometry_at(f):  # the bodies' loops, re-sampled at f × the size field
        if f not in geometries:
            st: dict = {}
            sz = size if f == 1.0 else (lambda px, py: f * size(px, py))
            geometries[f] = (_geometry(x, cells, sign0, bodies, sz, tags, resample or {}, st,
                                       resample_opts or {}, keep), st)
        return geometries[f]

    tries = [(1.0, a, sp) for a, sp in ATTEMPTS if not sp]
    tries += [(f, a, sp) for f in (RESAMPLE_RETRY if resample else ()) for a, sp in ATTEMPTS
              if not sp] + [(1.0, a, sp) for a, sp in ATTEMPTS if sp]
    best = None
    try:
        for factor, algorithm, split in tries:
            if split and best is not None and best[0] >= split_below:
                break  # an unsplit mesh good enough: the split doubles cells (module doc)
            geometry, st = geometry_at(factor)
            gmsh.model.add("cutbench-remesh")
            try:
                if comm.rank == 0:
                    ok = _build(gmsh, geometry, size, tags, algorithm, split, kept)
                    if not ok:
                        continue
                data = dgmsh.model_to_mesh(gmsh.model, comm, 0, gdim=2)
                q = comm.allreduce(float(mesh_quality(data.mesh).min(initial=np.inf)),
                                   op=MPI.MIN)
                if best is None or q > best[0]:
                    best = (q, MeshBundle(data.mesh, data.cell_tags, data.facet_tags), st)
                if q >= min_quality:
                    break
            finally:
                gmsh.model.remove()
        if best is None:
            raise RuntimeError("gmsh left triangles in the remeshed quad mesh")
        if not best[0] > 0.0:
            raise RuntimeError(f"remeshed cell with scaled Jacobian {best[0]:.3g} <= 0")
        if stats is not None:
            stats.update(best[2])
        return best[1]
    finally:
        if init_here:
            gmsh.finalize()


def _geometry(x, cells, sign0, bodies, size, tags, resample, stats, opts, keep=()):
    """``{body: [(points (k, 2), facet tags [[tag, ...] per facet]) per loop]}``: each body's
    boundary loops, re-sampled for the bodies in ``resample``; none for those in ``keep``
    (their boundaries still count as the other bodies' of a re-sampled one)."""
    from .resample import LoopReport, crossings, resample_safe

    sets = {t: np.zeros(x.shape[0], dtype=bool) for t in tags}
    for t, nodes in tags.items():
        sets[t][np.asarray(nodes, dtype=np.int64)] = True
    tagged = np.zeros(x.shape[0], dtype=bool)
    for s in sets.values():
        tagged |= s
    out = {}
    reports: dict = {}

    def others(body):  # the other bodies' boundary facets (m, 2, 2)
        seg = [C.boundary_segments(cells[np.asarray(s)], sign0[np.asarray(s)], x.shape[0])
               for b, s in bodies.items() if b != body]
        seg = np.vstack(seg) if seg else np.empty((0, 2), dtype=np.int64)
        return x[seg][..., :2]

    for body, sel in bodies.items():
        if body in keep:
            continue
        sel = np.asarray(sel, dtype=np.int64)
        out[body] = []
        for loop in boundary_loops(x, cells[sel], sign0[sel]):
            p = x[loop, :2]
            old_tags = [[t for t in tags if sets[t][a] and sets[t][b]]
                        for a, b in zip(loop, np.roll(loop, -1), strict=True)]  # per old facet k → k+1
            if body in resample:
                soft = np.asarray(resample[body], dtype=bool)[loop] & ~tagged[loop]
                # a tagged stretch keeps its ends; its inside is re-sampled like the rest
                ends = np.array([old_tags[k] != old_tags[k - 1] for k in range(len(loop))])
                p, _, rep = resample_safe(p, ends | soft, soft, size, others(body),
                                             opts.get(body, {}))
            else:
                a = polygon_area(p)
                rep = LoopReport(len(loop), len(loop), 0, a, a, 0.0)
            reports.setdefault(body, []).append(rep)
            ftags = _facet_tags(x[loop, :2], old_tags, p)
            if len(crossings(p)):
                raise RuntimeError(f"remesh: the boundary of body {body} crosses itself at "
                                   f"{crossings(p)[0].tolist()} m")
            out[body].append((p, ftags))
    if stats is not None:
        stats["loops"] = reports
        stats["area_change"] = {b: float(sum(r.area_new - r.area_old for r in rs))
                                for b, rs in reports.items()}
        stats["deviation"] = float(max((r.deviation for rs in reports.values() for r in rs),
                                       default=0.0))
    return out


def _facet_tags(old, old_tags, new) -> list:
    """The tags of each facet of the loop ``new``: those of the old facet of the loop ``old``
    its midpoint lies on (within 1e-9 of the loop's size; re-sampled points lie on the old
    straight facets, so a tagged straight stretch re-sampled keeps its tag)."""
    mid = 0.5 * (new + np.roll(new, -1, axis=0))
    a, ab = old, np.roll(old, -1, axis=0) - old
    r = mid[:, None, :] - a[None]
    s = np.clip(np.sum(r * ab[None], axis=2) / np.maximum(np.sum(ab * ab, axis=1), 1e-300),
                0.0, 1.0)
    d = np.hypot(*(r - s[..., None] * ab[None]).transpose(2, 0, 1))
    k = np.argmin(d, axis=1)
    tol = 1e-9 * float(np.ptp(old, axis=0).max())
    return [list(old_tags[j]) if d[i, j] <= tol else [] for i, j in enumerate(k)]


def _build(gmsh, geometry, size, tags, algorithm, split, kept=None) -> bool:
    """The gmsh model of the bodies (the ``kept`` ones added as they are after meshing the
    others: :func:`fem.remesh_keep.add_kept`); False if the mesh holds triangles."""
    from .remesh_keep import add_kept

    geo = gmsh.model.geo
    lines_of_tag: dict[int, list[int]] = {t: [] for t in tags}
    surfaces = {}
    all_lines = []
    for body, loops in geometry.items():
        curve_loops = []
        for p, ftags in loops:
            pts = [geo.addPoint(float(a), float(b), 0.0) for a, b in p]
            lines = []
            for k in range(len(p)):
                ln = geo.addLine(pts[k], pts[(k + 1) % len(p)])
                lines.append(ln)
                for t in ftags[k]:
                    lines_of_tag[t].append(ln)
            all_lines += lines
            curve_loops.append(geo.addCurveLoop(lines))
        surfaces[body] = geo.addPlaneSurface(curve_loops)
    geo.synchronize()
    mesh = gmsh.model.mesh
    for ln in all_lines:
        mesh.setTransfiniteCurve(ln, 2)
    for s in surfaces.values():
        mesh.setAlgorithm(2, s, algorithm)
        mesh.setRecombine(2, s)
    f = 2.0 if split else 1.0
    own = {s for b, s in surfaces.items() if b in BOUNDARY_SIZED}

    def size_at(dim, tag, px, py, pz, lc):  # gmsh's size callback
        return lc if (dim == 2 and tag in own) else f * size(px, py)

    mesh.setSizeCallback(size_at)
    gmsh.option.setNumber("Mesh.RecombinationAlgorithm", 1)  # blossom
    gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 1 if split else 0)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 1)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    for key, val in GMSH_OPTIONS.items():
        gmsh.option.setNumber(key, val)
    mesh.generate(2)
    types = mesh.getElementTypes(2)
    if any(mesh.getElementProperties(t)[0].startswith("Triangle") for t in types):
        return False
    surfaces.update(add_kept(gmsh, kept or {}, lines_of_tag))
    for body, s in surfaces.items():
        gmsh.model.addPhysicalGroup(2, [s], int(body))
    for t, lns in lines_of_tag.items():
        if lns:
            gmsh.model.addPhysicalGroup(1, lns, int(t))
    return True
