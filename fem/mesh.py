"""gmsh meshes of the cutting scene (all-quadrilateral), converted with ``dolfinx.io.gmsh``.

Workpiece: one surface per grading band of ``scene.resolution.bands`` — the same zones as the SPH
spacing. The top band (fine spacing ``t0/N``, the tool path and the chip) is a structured
(transfinite) grid with one row of cells centred on the cut line ``y = 0`` (the parting row, see
:func:`_build`); each deeper band is an unstructured all-quad mesh at its own spacing, whose top
edge inherits the node spacing of the band above (the report's "mesh transition"). With the
``elastic_tool`` effect the tool polygon is a second surface of the same mesh (no shared nodes):
1.5 × the fine spacing along its rake and clearance faces, 4 × along the clamped back edges.

Physical groups: cells 1 workpiece, 2 tool; facets 11 workpiece bottom, 12 workpiece upstream
(left) edge, 21 tool clamped back edges (:meth:`cutting.tool.Tool.clamped_edges`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

WORKPIECE, TOOL = 1, 2
BOTTOM, UPSTREAM, CLAMP = 11, 12, 21


@dataclass
class MeshBundle:
    """A dolfinx mesh with its cell tags (body per cell) and facet tags (boundaries)."""

    mesh: object
    cell_tags: object
    facet_tags: object


def scene_mesh(scene, comm=None) -> MeshBundle:
    """Build the graded quad mesh of ``scene`` (workpiece, plus the tool when elastic)."""
    import gmsh
    from mpi4py import MPI

    # isort: split
    from dolfinx.io import gmsh as dgmsh

    comm = MPI.COMM_WORLD if comm is None else comm
    x0, x1, y0, y1 = scene.workpiece_box()
    t0 = scene.t0
    h = scene.fine_spacing
    bands = scene.resolution.bands(t0, y0)  # top first: (y_low, y_high, spacing)
    init_here = not gmsh.isInitialized()
    if init_here:
        gmsh.initialize(interruptible=False)
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.model.add("cutbench")
    try:
        if comm.rank == 0:
            _build(gmsh, scene, x0, x1, y0, t0, h, bands)
        data = dgmsh.model_to_mesh(gmsh.model, comm, 0, gdim=2)
    finally:
        gmsh.model.remove()
        if init_here:
            gmsh.finalize()
    return MeshBundle(data.mesh, data.cell_tags, data.facet_tags)


def cell_bodies(bundle: MeshBundle) -> np.ndarray:
    """The body of every local cell (owned + ghost) of ``bundle``: its cell tag,
    :data:`WORKPIECE` where it has none."""
    im = bundle.mesh.topology.index_map(2)
    body = np.full(im.size_local + im.num_ghosts, WORKPIECE, dtype=np.int64)
    body[bundle.cell_tags.indices] = bundle.cell_tags.values
    return body


def _even(n: float) -> int:
    """The nearest even count ≥ 2 (blossom full-quad recombination needs even boundaries)."""
    return max(2, 2 * int(round(n / 2.0)))


def _build(gmsh, scene, x0, x1, y0, t0, h, bands):
    """Geometry and mesh controls.

    The fine band is three structured (transfinite) blocks: the chip layer ``[h/2, t0]``, the
    **parting row** ``[−h/2, h/2]`` — one row of cells centred on the cut line, so that the tool
    tip drives into the middle of a row (the cells that element deletion removes to let the
    chip separate) instead of onto a node line, where a node would be pinned on the tip — and
    ``[band bottom, −h/2]``. The deeper bands are unstructured all-quad meshes (frontal-Delaunay
    for quads + blossom full-quad recombination, boundary counts even) at their own spacing.
    """
    geo = gmsh.model.geo
    lo0 = bands[0][0]
    levels = [t0, 0.5 * h, -0.5 * h] + [lo for lo, _, _ in bands]
    spans = [(0.5 * h, t0, h), (-0.5 * h, 0.5 * h, h), (lo0, -0.5 * h, h)] + list(bands[1:])
    left = [geo.addPoint(x0, y, 0.0) for y in levels]
    right = [geo.addPoint(x1, y, 0.0) for y in levels]
    horiz = [geo.addLine(left[k], right[k]) for k in range(len(levels))]
    lv = [geo.addLine(left[k + 1], left[k]) for k in range(len(spans))]   # left edges, upward
    rv = [geo.addLine(right[k + 1], right[k]) for k in range(len(spans))]  # right edges
    surfaces = []
    for k in range(len(spans)):
        loop = geo.addCurveLoop([horiz[k + 1], rv[k], -horiz[k], -lv[k]])
        surfaces.append(geo.addPlaneSurface([loop]))
    tool_surface = None
    clamp_lines = []
    tool_lines = []
    if scene.tool.elastic:
        poly = scene.tool.polygon(8)
        corners = scene.tool.corners()
        p1, p3, p2 = corners["P1"], corners["P3"], corners["P2"]
        pts = [geo.addPoint(float(p[0]), float(p[1]), 0.0) for p in poly]
        for k in range(len(pts)):
            a, b = poly[k], poly[(k + 1) % len(poly)]
            ln = geo.addLine(pts[k], pts[(k + 1) % len(pts)])
            clamp = ((np.allclose(a, p1) and np.allclose(b, p3))
                     or (np.allclose(a, p3) and np.allclose(b, p2)))
            if clamp:
                clamp_lines.append(ln)
            tool_lines.append((ln, float(np.hypot(*(b - a))), clamp))
        tool_surface = geo.addPlaneSurface([geo.addCurveLoop([t for t, _, _ in tool_lines])])
    geo.synchronize()
    mesh = gmsh.model.mesh
    n_top = _even((x1 - x0) / h)
    for k in range(4):
        mesh.setTransfiniteCurve(horiz[k], n_top + 1)
    for k, (lo, hi, hk) in enumerate(spans):
        n = max(1, int(round((hi - lo) / hk))) if k < 3 else _even((hi - lo) / hk)
        mesh.setTransfiniteCurve(lv[k], n + 1)
        mesh.setTransfiniteCurve(rv[k], n + 1)
        if k >= 3:
            mesh.setTransfiniteCurve(horiz[k + 1], _even((x1 - x0) / hk) + 1)
    for k, s in enumerate(surfaces):
        if k < 3:
            mesh.setTransfiniteSurface(s)
        else:
            mesh.setAlgorithm(2, s, 8)  # frontal-Delaunay for quads
        mesh.setRecombine(2, s)
    if tool_surface is not None:
        # faces at the fine spacing near the tip (the contact zone), back edges at 4×
        for ln, length, clamp in tool_lines:
            mesh.setTransfiniteCurve(ln, _even(length / ((4.0 if clamp else 1.5) * h)) + 1)
        mesh.setAlgorithm(2, tool_surface, 8)
        mesh.setRecombine(2, tool_surface)
    gmsh.option.setNumber("Mesh.RecombinationAlgorithm", 3)  # blossom full-quad
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 1)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.model.addPhysicalGroup(2, surfaces, WORKPIECE, name="workpiece")
    gmsh.model.addPhysicalGroup(1, [horiz[-1]], BOTTOM, name="bottom")
    gmsh.model.addPhysicalGroup(1, lv, UPSTREAM, name="upstream")
    if tool_surface is not None:
        gmsh.model.addPhysicalGroup(2, [tool_surface], TOOL, name="tool")
        gmsh.model.addPhysicalGroup(1, clamp_lines, CLAMP, name="clamp")
    mesh.generate(2)
    types = gmsh.model.mesh.getElementTypes(2)
    if any(gmsh.model.mesh.getElementProperties(t)[0].startswith("Triangle") for t in types):
        raise RuntimeError("gmsh left triangles in the quad mesh")


def block_mesh(nx: int, ny: int, lx: float, ly: float, *, origin=(0.0, 0.0), perturb=0.0,
               seed=0, comm=None):
    """A structured quad mesh of ``[ox, ox+lx] × [oy, oy+ly]`` (tests); ``perturb`` moves interior
    nodes randomly by up to that fraction of the spacing (a distorted mesh)."""
    from mpi4py import MPI

    # isort: split
    from dolfinx import mesh as dmesh

    comm = MPI.COMM_WORLD if comm is None else comm
    ox, oy = origin
    msh = dmesh.create_rectangle(comm, [np.array([ox, oy]), np.array([ox + lx, oy + ly])],
                                 [nx, ny], cell_type=dmesh.CellType.quadrilateral)
    if perturb > 0.0:
        rng = np.random.default_rng(seed)
        x = msh.geometry.x
        tol = 1e-12 * max(lx, ly)
        inner = ((x[:, 0] > ox + tol) & (x[:, 0] < ox + lx - tol)
                 & (x[:, 1] > oy + tol) & (x[:, 1] < oy + ly - tol))
        d = rng.uniform(-perturb, perturb, size=(int(inner.sum()), 2))
        x[inner, 0] += d[:, 0] * lx / nx
        x[inner, 1] += d[:, 1] * ly / ny
    return msh
