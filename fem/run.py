"""Run one cutting scene with the FE model: ``run(scene, out, *, resume=False, progress=True)``.

The loop, sampling, checkpoint/resume, steady state and summary are
:func:`cutting.driver.drive`'s; :class:`FEEngine` is the adapter it drives (checkpoint content:
:meth:`fem.model.ExplicitModel.state_dict`). Extra history columns: the step ``dt`` just taken,
``dead_cells`` and ``mass_lost_fraction``.

The set-up follows the report's Fig. 1: the workpiece moves in +x at the cutting speed, driven
on its bottom and upstream (left) edges; the tool is fixed, clamped on its back edges (elastic
tool) or a rigid body given by its signed-distance function. Forces on the tool go through
:func:`cutting.results.tool_loads`: minus the clamp reactions (elastic tool) or the contact
forces on the tool (rigid) — the headline clamp reading — and the contact forces on the tool
(the contact reading, :data:`cutting.results.LOAD_READINGS`). Each history row holds the loads
averaged over its interval (the driver's time-weighted mean) and the energies at its end.

Contact: node-to-segment penalty with Coulomb friction (the law of :mod:`cutting.contact`). The
penalty stiffness is :func:`cutting.contact.contact_stiffness`: ``k = ρc² = λ + 2G`` of the
softer body in contact [N/m per unit width, per node] times ``scene.fem.contact_penalty``; its
spring limit enters the CFL step. Rigid tool: the workpiece nodes against
:func:`cutting.tool.signed_distance`. Elastic tool: two passes — workpiece nodes against the
tool's boundary loop, and the tool's boundary nodes against the live boundary facets of the
workpiece (so the sharp tip cannot slip between workpiece nodes); both follow element deletion.

Effects (``scene.effects_for("fem")``, handed to the model, which derives what it runs from
its effect table :mod:`fem.effects`): ``plasticity``, ``failure`` (tearing parameter; a failed
point keeps compressive pressure, and a frictional shear √J2 ≤ μ_f p with the material's
``failed_friction`` μ_f > 0: :func:`cutting.laws.failed_stress`), ``element_deletion``
(criterion ε̄p or T; critical value 1.0 for ε̄p and the material's ``critical_tearing`` for T
unless the scene gives ``critical``) — both only in the cells of the separation model's locus
(:mod:`cutting.separation`: every cell for ``material``, the parting row for ``cut_line``;
``none`` is refused) — ``friction`` (μ of ``[process]``), ``elastic_tool``, ``artificial_viscosity``
(bulk viscosity), ``mass_scaling`` (density × factor). No ``hourglass_control``: the B-bar Q1
element with 2×2 Gauss deviatoric integration has no hourglass modes.

``remeshing`` (the third method, FE-remesh: ``--set fem.effects.remeshing=true``, parameters
``threshold`` and ``every``): before each step :func:`fem.remesh.needs_remesh` is asked, and
when it is due both bodies are meshed again and the state transferred
(:func:`fem.remesh_scene.remesh_engine`); the model is replaced between two steps. It
refuses ``element_deletion`` (no chip is deleted). The summary's ``remeshing`` gives the
count, wall time, transfer energy and mass change (:meth:`FEEngine.remesh_summary`). A
checkpoint written after a remesh does not resume (the new mesh is not in it): refused.

MPI (``mpiexec -n R``): the model is parallel (:mod:`fem.parallel`); the elastic tool's loop
and masters are then in global node numbers, the loads this rank's owned nodes summed over
the ranks, frames and chip measures gathered. FE-remesh is refused (serial gmsh).
"""

from __future__ import annotations

import math

import numpy as np
from mpi4py import MPI

from cutting import chip, results
from cutting.contact import contact_stiffness
from cutting.driver import drive
from cutting.errors import SceneError
from cutting.laws import material_row
from cutting.ranks import REMESH_SERIAL
from cutting.separation import locus

from . import contact as C
from . import mesh as fmesh
from . import parallel as P
from .model import Contact, ExplicitModel
from .records import Distortion
from .timestep import estimated_dt  # noqa: F401  (the engine's step estimate, studies.run)

#: the run ends 'distorted' when the stable step falls below this fraction of the first one
DT_COLLAPSE = 1e-4
#: a remesh below the quality threshold is kept only above this (FEEngine._remesh_if_due)
REMESH_FLOOR = 0.05


def _tool_loop(model, tool_cells) -> np.ndarray:
    """The tool's boundary as a counter-clockwise loop of geometry nodes (serial)."""
    return C.loop_of_edges(C.loop_edges(model.cells[tool_cells], model.sign0[tool_cells]))


def build(scene, *, fused: bool = True):
    """The FE model of ``scene`` with its boundary conditions and contact: (model, info);
    ``fused``: the step's internal force by the fused pass (else by the dolfinx form,
    :class:`fem.model.ExplicitModel`)."""
    fx = scene.effects_for("fem")
    bundle = fmesh.scene_mesh(scene)
    msh = bundle.mesh
    body = fmesh.cell_bodies(bundle)
    model = ExplicitModel(msh, np.where(body == fmesh.TOOL, 1, 0), material_rows(scene), fx,
                          cfl=scene.fem.cfl, friction=scene.process.friction,
                          criterion_cells=criterion_cells(scene, msh, body), fused=fused)
    V = scene.process.cutting_speed
    model.v[model.nodes_of_cells(np.flatnonzero(body == fmesh.WORKPIECE)), 0] = V
    ft = bundle.facet_tags
    driven = np.union1d(model.nodes_of_facets(ft.find(fmesh.BOTTOM)),
                        model.nodes_of_facets(ft.find(fmesh.UPSTREAM)))
    clamp = model.nodes_of_facets(ft.find(fmesh.CLAMP)) if scene.tool.elastic else None
    info = equip(scene, model, body, driven, clamp)
    model.initialise()
    return model, info


def material_rows(scene) -> list:
    """The material rows of the model of ``scene``: workpiece (0), elastic tool (1)."""
    rows = [material_row(scene.material, plastic="plasticity" in scene.effects_for("fem"))]
    if scene.tool.elastic:
        rows.append(material_row(scene.tool.material, plastic=False))
    return rows


def criterion_cells(scene, msh, body):
    """The cells of the separation model's locus (workpiece only), or None (everywhere)."""
    ys = msh.geometry.x[np.asarray(msh.geometry.dofmaps[0])][:, :, 1]
    crit = locus(ys.mean(axis=1), scene.fine_spacing, scene.separation_for("fem"),
                 half_height=0.5 * (ys.max(axis=1) - ys.min(axis=1)))
    if crit is not None:
        crit &= body == fmesh.WORKPIECE
    return crit


def equip(scene, model, body, driven, clamp) -> dict:
    """Boundary conditions and contact of ``model`` (cells of body ``body``): the ``driven``
    nodes at the cutting speed, the tool's ``clamp`` nodes fixed (elastic tool), penalty
    contact with the tool. Returns the run's info (before :meth:`initialise`)."""
    V = scene.process.cutting_speed
    work_cells = np.flatnonzero(body == fmesh.WORKPIECE)
    model.prescribe(driven, (0, 1), (V, 0.0))
    model.driven = [driven]
    k = contact_stiffness(scene.material, scene.tool.material if scene.tool.elastic else None,
                          scene.fem.contact_penalty)  # [N/m per m width]: ρc² of the softer body
    info = {"driven": driven, "notes": [], "body": body, "mass_scale": model.mass_factor}
    if scene.tool.elastic:
        model.prescribe(clamp, (0, 1), (0.0, 0.0))
        info["clamp"] = clamp
        info["tool_nodes"] = model.nodes_of_cells(np.flatnonzero(body == fmesh.TOOL))
        tool_cells = np.flatnonzero(body == fmesh.TOOL)
        if model.comm.size == 1:
            loop = _tool_loop(model, tool_cells)
            masters = np.setdiff1d(loop, clamp)
            exchange = None
        else:  # global node numbers: the loop may span ranks (fem.parallel)
            loop = P.tool_loop(model, tool_cells, C.loop_of_edges)
            masters = np.setdiff1d(loop, P.global_nodes(model, clamp))
            exchange = P.Exchange(model, loop, masters)
        model.set_contact(Contact("deformable", work_cells, loop=loop, exchange=exchange,
                                  gmax=scene.fine_spacing, stiffness=k, master_nodes=masters))
    else:
        model.set_contact(Contact("rigid", work_cells, geometry=scene.tool.geometry(),
                                  stiffness=k))
    return info


def tool_forces(model, info, reading: str = "clamp"):
    """(points, forces on the tool) for :func:`cutting.results.tool_loads`, of one reading
    (:data:`cutting.results.LOAD_READINGS`): ``"clamp"`` — the elastic tool's clamped nodes
    with minus their reactions (rigid tool: the contact reading); ``"contact"`` — the rigid
    tool's contact forces, or the contact forces on the elastic tool's nodes (``f_c`` of the
    tool's nodes: both contact passes put the force on the tool there, a segment's share by
    its projection parameter, so the moment is that of the contact points)."""
    if reading not in ("clamp", "contact"):
        raise ValueError(f"reading {reading!r}: 'clamp' or 'contact'")
    if "clamp" in info:
        c = info["clamp"] if reading == "clamp" else info["tool_nodes"]
        if model.comm.size > 1:  # this rank's share: its owned nodes (fem.parallel)
            c = c[model.owned_geo[c]]
        return model.x[c, :2], (-model.reaction[c] if reading == "clamp" else model.f_c[c])
    return model.loads_pts, model.loads_f


class FEEngine:
    """:class:`cutting.driver.Engine` adapter of :class:`fem.model.ExplicitModel` for a scene.

    A step is the model's central-difference step with the stable ``dt`` (cut to end exactly at
    the scene's duration); it ends the run ``distorted`` when a cell inverts, or when the stable
    step has collapsed below :data:`DT_COLLAPSE` × the first one (a cell crushed flat, or a
    NaN), with :attr:`ExplicitModel.distortion` recorded.
    """

    method = "fem"
    EXTRA_COLUMNS = ("dt", "dead_cells", "mass_lost_fraction")

    def __init__(self, scene):
        self.scene = scene
        fx = scene.effects_for("fem")
        self.remeshing = fx.get("remeshing")  # {threshold, every} or None (module doc)
        if self.remeshing is not None and "element_deletion" in fx:
            raise SceneError("remeshing replaces element deletion (no chip is deleted): "
                             "switch element_deletion off", key="fem.effects.remeshing")
        if self.remeshing is not None and MPI.COMM_WORLD.size > 1:
            raise SceneError(REMESH_SERIAL, key="fem.effects.remeshing")
        self.remeshes: list[dict] = []
        self.model, self.info = build(scene)
        self.comm = self.model.comm  # the driver writes the result folder on rank 0
        self.x_initial = self.model.x[:, :2].copy()
        self.t_end = scene.process.duration
        self.dt0 = self.model.stable_dt()

    t = property(lambda self: self.model.time, doc="simulated time [s]")
    steps = property(lambda self: self.model.step_count, doc="steps taken")
    dt = property(lambda self: self.model.stable_dt(), doc="the stable step now [s]")

    def step(self) -> str | None:
        if self.remeshing is not None and not self._remesh_if_due():
            return "distorted"
        m = self.model
        dt = m.stable_dt()
        if not dt > DT_COLLAPSE * self.dt0:
            m.distortion = m.degenerate_record()
            m.distortion.reason = (f"the stable time step collapsed: {dt:.3g} s is not above "
                                   f"DT_COLLAPSE {DT_COLLAPSE:g} x the first step "
                                   f"{self.dt0:.3g} s (a cell crushed flat, or a NaN)")
            return "distorted"
        if not m.step(min(dt, self.t_end - m.time)):
            return "distorted"
        if not math.isfinite(m.energy.kinetic):
            raise FloatingPointError(f"non-finite state at step {m.step_count}")
        return None

    def _remesh_if_due(self) -> bool:
        """Remesh (:func:`fem.remesh_scene.remesh_engine`) when :func:`fem.remesh.needs_remesh`
        says so; record it (:meth:`remesh_summary`). A new mesh below the threshold replaces
        the old only if better; the next remesh then waits for half the better one's quality
        (remeshing every step compounds the transfers: rake0, 6 across t0, 11 remeshes in 11
        steps at 0.04, elastic energy 1.07 → 22 J/m). False once none beats REMESH_FLOOR."""
        from . import remesh as R
        from .remesh_scene import remesh_engine

        p = self.remeshing
        every = None if p["every"] is None else int(p["every"])
        threshold = float(p["threshold"])
        trigger = min(threshold, getattr(self, "_trigger", threshold))
        due, q = R.needs_remesh(self.model, threshold=trigger, every=every)
        if not due:
            return True
        try:
            rep = remesh_engine(self, accept=min(threshold, q * (1.0 + 1e-9)))
        except RuntimeError as e:  # no valid new mesh or transfer (fem.remesh, fem.transfer)
            m = self.model
            m.distortion = m.degenerate_record()
            m.distortion.reason = f"remeshing failed at step {m.step_count}: {e}"
            return False
        if rep is None:  # the new mesh was worse: the old one goes on (declined)
            self._trigger, self.declined = 0.5 * q, getattr(self, "declined", 0) + 1
        q_new = q if rep is None else R.needs_remesh(self.model)[1]
        if rep is not None:
            self.remeshes.append({"step": self.model.step_count, "time": self.model.time,
                                  "quality_before": q, "quality_after": q_new,
                                  **rep.as_dict()})
            self._trigger = threshold if q_new >= threshold else 0.5 * q_new
        if q_new > REMESH_FLOOR:
            return True
        m = self.model
        qs = np.where(m.alive, R.scaled_jacobian(m.x, m.cells, m.sign0), np.inf)
        c = int(np.argmin(qs))  # the worst cell of the new mesh
        m.distortion = Distortion.of_cell(m.x[m.cells[c], :2], m.sign0[c], c, m.step_count,
                                          m.time)
        m.distortion.reason = (f"remeshing could not restore the element quality: no new "
                               f"mesh better than the old one's smallest scaled Jacobian "
                               f"{q:.3g} and REMESH_FLOOR {REMESH_FLOOR:g} (threshold "
                               f"{threshold:g}; fem.remesh.ATTEMPTS)")
        return False

    def remesh_summary(self) -> dict:
        """The remeshes of the run (:func:`fem.remesh_scene.remesh_summary`)."""
        from .remesh_scene import remesh_summary

        return remesh_summary(self)

    def loads(self) -> dict:
        """Both readings (:data:`cutting.results.LOAD_READINGS`); rigid tool: clamp = contact."""
        out = {r: results.tool_loads(*tool_forces(self.model, self.info, r))
               for r in ("clamp", "contact")}
        comm = self.model.comm
        if comm.size > 1:  # the ranks' shares summed (Fc, Ft, M are sums over nodes)
            tot = comm.allreduce(np.array([out["clamp"], out["contact"]]), op=MPI.SUM)
            out = {"clamp": tuple(map(float, tot[0])), "contact": tuple(map(float, tot[1]))}
        return out

    def energies(self) -> dict:
        return self.model.energies()

    def mass_lost_fraction(self) -> float:
        return 1.0 - self.model.total_mass() / self.model.initial_mass

    def history_extras(self) -> dict:
        return {"dt": self.model.dt_prev, "dead_cells": self.model.dead_cells(),
                "mass_lost_fraction": self.mass_lost_fraction()}

    def check(self) -> None:
        """Nothing at the rows: :meth:`step` checks every step."""

    def write_frame(self, folder) -> None:
        m = self.model
        eq, T, s = m.cell_means()
        alive = m.alive.astype(float)
        body = (self.info["body"] == fmesh.TOOL).astype(float)  # 0 workpiece, 1 tool (as SPH)
        two = np.concatenate  # each quad is drawn as two triangles
        parts = (m.x[:, :2], m.triangles(),
                 {"velocity": m.v, "displacement": m.x[:, :2] - self.x_initial},
                 {"eqps": two([eq, eq]), "T": two([T, T]), "stress": np.vstack([s, s]),
                  "alive": two([alive, alive]), "body": two([body, body])})
        if m.comm.size > 1:  # gathered to rank 0, which writes the one frame
            parts = P.gather_frame(m.comm, *parts)
            if parts is None:
                return
        folder.frame(m.time, parts[0], cells=parts[1], point_data=parts[2],
                     cell_data=parts[3])

    def state_dict(self) -> dict:
        return {**self.model.state_dict(), "remeshes": len(self.remeshes)}

    def load_state(self, d: dict) -> None:
        if int(d.get("remeshes", 0)) > 0:  # the mesh is not in the checkpoint (yet)
            raise ValueError(f"the checkpoint was written after {int(d['remeshes'])} remeshes; "
                             "a remeshed run cannot resume yet")
        self.model.load_state(d)

    def summary_fields(self, wall_time_s: float) -> dict:
        import dolfinx

        m = self.model
        out = {
            "n_cells": int(m.comm.allreduce(m.nc_owned, op=MPI.SUM)),
            "n_cells_tool": int(m.comm.allreduce(int((self.info["body"] == fmesh.TOOL).sum()),
                                                 op=MPI.SUM)),
            "ranks": m.comm.size,
            "mass_lost_fraction": self.mass_lost_fraction(),
            "dead_cells": m.dead_cells(), "orphan_nodes": m.orphan_nodes(),
            "load_readings": results.load_readings("clamp" in self.info),
            "element": "Q1 mean-dilatation (B-bar), 2x2 Gauss, lumped mass",
            "kernels": m.kernels,
            "threads": m.threads, "thread_choice": m.thread_report(),
            "versions": {"dolfinx": dolfinx.__version__},
            "notes": self.info["notes"],
            "energy_convention": ("external_work includes the initial kinetic energy (the "
                                  "workpiece starts at the cutting speed); other = contact "
                                  "penalty energy + kinetic and elastic energy carried away by "
                                  "deleted cells (mass_lost) + elastic energy released by "
                                  "points failing (released) + kinetic and elastic energy "
                                  "lost in remeshing transfers (remeshing.transfer_energy)"),
            "initial_kinetic": m.energy.initial_kinetic,
            "dissipation": ({"bulk_viscosity": float(self.energies()["viscous"])}
                            if "artificial_viscosity" in m.effects else {}),
        }
        if self.remeshing is not None:
            out["remeshing"] = self.remesh_summary()
            out["remeshing"]["wall_share"] = (out["remeshing"]["wall_s"] / wall_time_s
                                              if wall_time_s else 0.0)
        if m.distortion is not None:
            out["distortion"] = m.distortion.as_dict()
        out.update(self.chip_measures())
        return out

    def chip_measures(self) -> dict:
        """:func:`cutting.chip.chip_measures` of the live workpiece cells' centres (current
        positions; failed: a cell with a failed quadrature point) and ``chip_deleted_share``
        (:func:`cutting.chip.chip_deleted_share` of the initial centroids, travel V·t, tip x
        of the tool's sharp corner). Centres of a sheared chip may stand more than 1.5
        spacings apart: the FE continuity count is then an upper bound."""
        m, sc = self.model, self.scene
        work = self.info["body"] == fmesh.WORKPIECE
        live = work & m.alive
        centres = m.x[m.cells, :2].mean(axis=1)
        failed = m.failed.any(axis=1) if len(m.failed) else np.zeros(m.nc, bool)
        x0 = self.x_initial[m.cells].mean(axis=1)
        alive = m.alive
        if m.comm.size > 1:  # the cells of every rank, in rank order, on every rank
            work, live, centres, failed, x0, alive = P.gather_rows(
                m.comm, work, live, centres, failed, x0, alive)
        out = {}
        if np.all(np.isfinite(centres[live])):
            out = chip.chip_measures(centres[live], sc, failed[live])
        tip = float(sc.tool.corners()["sharp"][0])
        out["chip_deleted_share"] = chip.chip_deleted_share(
            x0[work], alive[work], sc.process.cutting_speed * m.time, sc.t0, tip)
        if out["chip_deleted_share"] is None:
            out["chip_deleted_share_reason"] = chip.DELETED_SHARE_NONE
        return out


def run(scene, out, *, resume=False, progress=True, max_steps=None) -> dict | None:
    """Run ``scene`` into the result folder ``out``; returns the summary (see module doc).

    ``resume``: continue from ``out/checkpoint.npz`` (written with every frame); another scene's
    checkpoint is refused (:class:`cutting.driver.ResumeError`). ``max_steps``: stop after that
    many steps as if killed (no summary; returns None) — for tests of ``resume``."""
    return drive(scene, out, FEEngine, resume=resume, progress=progress, max_steps=max_steps)
