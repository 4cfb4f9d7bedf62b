r"""One remesh of a cutting scene's FE model (issue 11, FE-remesh: the ``remeshing`` effect,
which :class:`fem.run.FEEngine` calls before a step when it is due).

:func:`remesh_engine` takes a :class:`fem.run.FEEngine` mid-run and replaces its model by one
on a new mesh: both bodies (workpiece, elastic tool) meshed again from their current
boundaries (:func:`fem.remesh.remesh`, the scene's size field :func:`fem.remesh.size_field`),
the driven nodes (bottom + upstream, carried as one facet tag :data:`fem.mesh.BOTTOM`) and the
tool clamp (:data:`fem.mesh.CLAMP`) carried on their facets, the state transferred body by body
(:func:`fem.restart.restart`: the source of each transfer is that body's live cells, so no
workpiece point takes a value from the tool), the boundary conditions and contact set again by
:func:`fem.run.equip`, the separation locus transferred with the state (:mod:`fem.restart`),
and the displacement (for the frames) carried as a nodal field.

The workpiece's boundary is re-sampled to the size field (the effect's ``boundary`` =
``resample``, the default; :mod:`fem.resample`): the driven nodes and the workpiece nodes
in contact with the tool (within :data:`CONTACT_GAP` × the fine spacing of the tool's
boundary; thinned where they crowd) are kept, every other boundary point is new, on (or
within the area-keeping offset of) the old boundary, and its contact is made again by the
penalty law from its position. The tool is meshed again at the first remesh only (its
boundary keeps every vertex where it turns, :data:`TOOL_RESAMPLE`) and kept from then on
(:data:`KEEP_MESH`, :mod:`fem.remesh_keep`: its cells and nodes go in as they are). The report's
``boundary`` gives the area change of the re-sampling, the mass change before the per-body
correction as a share of the chip's mass (ρ t0 V t, the material cut so far), the largest
deviation and the corners cut.

Only workpiece + tool scenes with every cell alive are handled (remeshing replaces element
deletion: the issue's "no chip deletion").
"""

from __future__ import annotations

import time

import numpy as np

from cutting.laws import M_RHO

from . import contact as C
from . import mesh as fmesh
from . import remesh as R
from . import restart as RS
from . import run as frun

#: a workpiece boundary node within this × the fine spacing of the tool's boundary is in
#: contact: kept by the re-sampling (contact of the other new boundary points is made again
#: by the penalty law from their positions, which lie on the old boundary)
CONTACT_GAP = 0.1
#: the tool's re-sampling: every vertex where its boundary turns by 1° or more is a feature
#: (kept: its edge, round or sharp, keeps its shape) and no corner is cut; only its straight
#: faces are re-sampled — where a split fallback (fem.remesh.ATTEMPTS) had halved them, the
#: halves stayed in every later remesh (baseline at 6 across t0: 1,450 → 15,992 cells)
TOOL_RESAMPLE = {"feature_deg": 1.0, "sharp_deg": 0.0, "thin": 0.0}
#: bodies whose mesh a remesh keeps as it is (:mod:`fem.remesh_keep`) from the second remesh
#: on: the elastic tool, whose cells keep their quality. The first remesh meshes it once (its
#: straight faces re-sampled, :data:`TOOL_RESAMPLE`): kept from the start, its coarser
#: initial facets at the edge raised the baseline's Fc at 6 across t0 from 125.5 to 142.4 N/mm
KEEP_MESH = {fmesh.TOOL}


def remesh_engine(engine, accept: float | None = None):
    """Remesh ``engine`` (a :class:`fem.run.FEEngine`) in place; returns the transfer report
    (:class:`fem.restart.Report`) with ``remesh_s`` (gmsh) and ``wall_s``/``cpu_s`` (all).
    ``accept``: the smallest scaled Jacobian a new mesh must have to replace the old one;
    below it nothing changes and None is returned."""
    t0, c0 = time.perf_counter(), time.process_time()
    scene, m, info = engine.scene, engine.model, engine.info
    if not m.alive.all():
        raise NotImplementedError("remeshing a model with deleted cells")
    body = info["body"]
    bodies = {b: np.flatnonzero(body == b) for b in (fmesh.WORKPIECE, fmesh.TOOL)
              if (body == b).any()}
    tags = {fmesh.BOTTOM: info["driven"]}
    if "clamp" in info:
        tags[fmesh.CLAMP] = info["clamp"]
    resample, opts = {}, {}
    if (engine.remeshing or {}).get("boundary", "resample") == "resample":
        resample[fmesh.WORKPIECE] = contact_nodes(m, bodies, CONTACT_GAP * scene.fine_spacing)
        if fmesh.TOOL in bodies:  # only its collinear points go (where it is meshed again)
            resample[fmesh.TOOL] = np.zeros(m.x.shape[0], dtype=bool)
            opts[fmesh.TOOL] = TOOL_RESAMPLE
    stats: dict = {}
    bundle = R.remesh(m.x, m.cells, m.sign0, bodies, R.size_field(scene), tags,
                      resample=resample, stats=stats, resample_opts=opts,
                      keep={b for b in KEEP_MESH if b in bodies} if engine.remeshes else set())
    t_mesh = time.perf_counter() - t0
    if accept is not None and R.mesh_quality(bundle.mesh).min() < accept:
        return None
    new_body = fmesh.cell_bodies(bundle)
    out = {}

    def setup(new, bundle):
        ft = bundle.facet_tags
        driven = new.nodes_of_facets(ft.find(fmesh.BOTTOM))
        clamp = new.nodes_of_facets(ft.find(fmesh.CLAMP)) if "clamp" in info else None
        out["info"] = frun.equip(scene, new, new_body, driven, clamp)

    u = m.x[:, :2] - engine.x_initial
    padding = 1e-10 + 1.5 * stats["deviation"]  # new points outside the old mesh (resample)
    new, u_new, report = _restart_by_body(m, bundle, scene, bodies, new_body, u, setup, padding)
    engine.model, engine.info = new, out["info"]
    engine.x_initial = new.x[:, :2] - u_new
    report.remesh_s = t_mesh
    area = stats["area_change"].get(fmesh.WORKPIECE, 0.0)
    rho0 = float(m.mats[0, M_RHO])  # the workpiece's density (as the model runs it) [kg/m³]
    chip = rho0 * scene.t0 * scene.process.cutting_speed * m.time  # the material cut so far
    report.boundary = {"area_change": area, "mass_change": rho0 * area, "chip_mass": chip,
                       "mass_change_chip": (rho0 * area / chip) if chip > 0 else 0.0,
                       "transfer_mass_change_chip": ((report.mass_interpolated
                                                     - report.mass_old) / chip)
                       if chip > 0 else 0.0,
                       "deviation": stats["deviation"],
                       "corners_cut": int(sum(r.cut for r in stats["loops"][fmesh.WORKPIECE])),
                       "nodes_old": int(sum(r.n_old for r in stats["loops"][fmesh.WORKPIECE])),
                       "nodes_new": int(sum(r.n_new for r in stats["loops"][fmesh.WORKPIECE]))}
    report.wall_s = time.perf_counter() - t0
    report.cpu_s = time.process_time() - c0
    return report


def _restart_by_body(m, bundle, scene, bodies, new_body, u, setup, padding=1e-10):
    """:func:`fem.restart.restart` with one transfer per body."""
    pairs = [(old, np.flatnonzero(new_body == b)) for b, old in bodies.items()]
    return RS.restart(m, bundle, frun.material_rows(scene), pairs=pairs, extra_nodal=u,
                      setup=setup, padding=padding)


def contact_nodes(m, bodies, gap: float) -> np.ndarray:
    """(nn,) bool: the workpiece's boundary nodes within ``gap`` [m] of the tool's boundary
    (in contact, or penetrating by less than ``gap``: kept by the re-sampling); all False
    without a tool body."""
    out = np.zeros(m.x.shape[0], dtype=bool)
    if fmesh.TOOL not in bodies:
        return out
    w, t = bodies[fmesh.WORKPIECE], bodies[fmesh.TOOL]
    pts = np.unique(C.boundary_segments(m.cells[w], m.sign0[w], m.x.shape[0]))
    seg = C.boundary_segments(m.cells[t], m.sign0[t], m.x.shape[0])
    a, b = m.x[seg[:, 0], :2], m.x[seg[:, 1], :2]
    p = m.x[pts, :2]
    ab = b - a
    r = p[:, None, :] - a[None, :, :]
    s = np.clip(np.sum(r * ab[None], axis=2) / np.sum(ab * ab, axis=1)[None], 0.0, 1.0)
    d = np.hypot(*(r - s[..., None] * ab[None]).transpose(2, 0, 1)).min(axis=1)
    out[pts[d < gap]] = True
    return out


def remesh_summary(engine) -> dict:
    """The remeshes of the run: count, wall time (all, and gmsh's part), the energy the
    transfers lost (:attr:`fem.records.Energies.remesh`, in 'other') also as a share of the
    external work, the transfers' mass change before the per-body correction
    (:attr:`fem.restart.Report.mass_change`: largest |·| and sum; the largest |·| as a
    share of the chip's mass ρ t0 V t at the remesh, ``mass_change_chip_max``), the
    re-sampled boundary's total area change [m²] and corners cut, the lowest quality
    after a remesh, and each remesh (its ``boundary``: :func:`fem.remesh_scene.remesh_engine`).
    :meth:`fem.run.FEEngine.summary_fields` adds ``wall_share``, the remeshes' share of the
    run's wall time."""
    ev = engine.remeshes
    w = engine.model.energies()["external_work"]
    lost = engine.model.energy.remesh
    bd = [e.get("boundary") or {} for e in ev]
    return {"remeshes": len(ev), "wall_s": float(sum(e["wall_s"] for e in ev)),
            "boundary_area_change": float(sum(b.get("area_change", 0.0) for b in bd)),
            "corners_cut": int(sum(b.get("corners_cut", 0) for b in bd)),
            "mass_change_chip_max": float(max(
                (abs(b.get("transfer_mass_change_chip", 0.0)) for b in bd), default=0.0)),
            "quality_after_min": float(min((e["quality_after"] for e in ev),
                                           default=float("nan"))),
            "below_threshold": sum(e["quality_after"] < engine.remeshing["threshold"]
                                   for e in ev), "declined": getattr(engine, "declined", 0),
            "gmsh_s": float(sum(e["remesh_s"] for e in ev)),
            "transfer_energy": float(lost),
            "transfer_energy_share": float(lost / w) if w else 0.0,
            "mass_change_max": float(max((abs(e["mass_change"]) for e in ev), default=0.0)),
            "mass_change_sum": float(sum(e["mass_change"] for e in ev)),
            "threshold": float(engine.remeshing["threshold"]), "every": engine.remeshing["every"]
            if engine.remeshing["every"] is not None else 0, "events": ev}
