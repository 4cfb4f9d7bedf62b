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

Only workpiece + tool scenes with every cell alive are handled (remeshing replaces element
deletion: the issue's "no chip deletion").
"""

from __future__ import annotations

import time

import numpy as np

from . import mesh as fmesh
from . import remesh as R
from . import restart as RS
from . import run as frun


def remesh_engine(engine):
    """Remesh ``engine`` (a :class:`fem.run.FEEngine`) in place; returns the transfer report
    (:class:`fem.restart.Report`) with ``remesh_s`` (gmsh) and ``wall_s``/``cpu_s`` (all)."""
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
    bundle = R.remesh(m.x, m.cells, m.sign0, bodies, R.size_field(scene), tags)
    t_mesh = time.perf_counter() - t0
    new_body = fmesh.cell_bodies(bundle)
    out = {}

    def setup(new, bundle):
        ft = bundle.facet_tags
        driven = new.nodes_of_facets(ft.find(fmesh.BOTTOM))
        clamp = new.nodes_of_facets(ft.find(fmesh.CLAMP)) if "clamp" in info else None
        out["info"] = frun.equip(scene, new, new_body, driven, clamp)

    u = m.x[:, :2] - engine.x_initial
    new, u_new, report = _restart_by_body(m, bundle, scene, bodies, new_body, u, setup)
    engine.model, engine.info = new, out["info"]
    engine.x_initial = new.x[:, :2] - u_new
    report.remesh_s = t_mesh
    report.wall_s = time.perf_counter() - t0
    report.cpu_s = time.process_time() - c0
    return report


def _restart_by_body(m, bundle, scene, bodies, new_body, u, setup):
    """:func:`fem.restart.restart` with one transfer per body."""
    pairs = [(old, np.flatnonzero(new_body == b)) for b, old in bodies.items()]
    return RS.restart(m, bundle, frun.material_rows(scene), pairs=pairs, extra_nodal=u,
                      setup=setup)
