"""Run one cutting scene with the FE model: ``run(scene, out, *, resume=False, progress=True)``.

The set-up follows the report's Fig. 1: the workpiece moves in +x at the cutting speed, driven
on its bottom and upstream (left) edges; the tool is fixed, clamped on its back edges (elastic
tool) or a rigid body given by its signed-distance function. Forces on the tool go through
:func:`cutting.results.tool_loads`: minus the clamp reactions (elastic tool) or the contact
forces on the tool (rigid). Each history row holds the loads averaged over its sample interval
and the energies at its end.

Contact: node-to-segment penalty with Coulomb friction (the law of :mod:`cutting.contact`). The
penalty stiffness is :func:`cutting.contact.contact_stiffness`: ``k = ρc² = λ + 2G`` of the
softer body in contact [N/m per unit width, per node] times ``scene.fem.contact_penalty``; its
spring limit enters the CFL step. Rigid tool: the workpiece nodes against
:func:`cutting.tool.signed_distance`. Elastic tool: two passes — workpiece nodes against the
tool's boundary loop, and the tool's boundary nodes against the live boundary facets of the
workpiece (so the sharp tip cannot slip between workpiece nodes); both follow element deletion.

Effects (``scene.effects_for("fem")``): ``plasticity``, ``failure`` (tearing parameter; a failed
point keeps only compressive pressure), ``element_deletion`` (criterion ε̄p or T; for T the
critical value is the material's ``critical_tearing`` unless the scene gives ``critical``),
``friction`` (μ of ``[process]``), ``elastic_tool``, ``artificial_viscosity`` (bulk viscosity),
``mass_scaling`` (density × factor). No ``hourglass_control``: the B-bar Q1 element with 2×2
Gauss deviatoric integration has no hourglass modes.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
from mpi4py import MPI

from cutting import results
from cutting.contact import contact_stiffness
from cutting.progress import Progress
from cutting.steady import steady_state

from . import mesh as fmesh
from .model import Contact, ExplicitModel, Options, material_row

CHECKPOINT = "checkpoint.npz"


def _given(scene, effect, param):
    for table in (scene.effects, scene.fem_effects):
        if effect in table and param in (table[effect] or {}):
            return True
    return False


def options_for(scene) -> tuple[Options, list[str]]:
    """Model options from the scene's FE effects, and notes for the summary."""
    fx = scene.effects_for("fem")
    notes = []
    deletion = None
    if "element_deletion" in fx:
        p = fx["element_deletion"]
        if p["criterion"] == "eqps":
            deletion = ("eqps", float(p["critical"]))
        else:
            crit = float(p["critical"]) if _given(scene, "element_deletion", "critical") else -1.0
            deletion = ("tearing", crit)
    visc = None
    if "artificial_viscosity" in fx:
        visc = (float(fx["artificial_viscosity"]["linear"]),
                float(fx["artificial_viscosity"]["quadratic"]))
    tearing_delete = deletion is not None and deletion[0] == "tearing"
    opt = Options(plastic="plasticity" in fx, bbar=True,
                  tearing="failure" in fx or tearing_delete,
                  failure="failure" in fx and not tearing_delete,
                  viscosity=visc, deletion=deletion, cfl=scene.fem.cfl,
                  friction=scene.process.friction if "friction" in fx else 0.0)
    return opt, notes


def _tool_loop(model, tool_cells) -> np.ndarray:
    """The tool's boundary as a counter-clockwise loop of geometry nodes."""
    order = [(0, 1), (1, 3), (3, 2), (2, 0)]  # counter-clockwise for a positive cell
    count: dict = {}
    for c in tool_cells:
        nodes = model.cells[c]
        for a, b in order:
            p, q = int(nodes[a]), int(nodes[b])
            if model.sign0[c] < 0:
                p, q = q, p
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


def build(scene):
    """The FE model of ``scene`` with its boundary conditions and contact: (model, info)."""
    fx = scene.effects_for("fem")
    opt, notes = options_for(scene)
    bundle = fmesh.scene_mesh(scene)
    msh = bundle.mesh
    nc = msh.topology.index_map(2).size_local + msh.topology.index_map(2).num_ghosts
    body = np.full(nc, fmesh.WORKPIECE, dtype=np.int64)
    body[bundle.cell_tags.indices] = bundle.cell_tags.values
    scale = float(fx["mass_scaling"]["factor"]) if "mass_scaling" in fx else 1.0
    work = scene.material.replace(density=scene.material.density * scale)
    rows = [material_row(work, plastic=opt.plastic)]
    if scene.tool.elastic:
        tm = scene.tool.material
        rows.append(material_row(tm.replace(density=tm.density * scale), plastic=False))
    mat_id = np.where(body == fmesh.TOOL, 1, 0)
    model = ExplicitModel(msh, mat_id, rows, opt)
    V = scene.process.cutting_speed
    work_cells = np.flatnonzero(body == fmesh.WORKPIECE)
    work_nodes = model.nodes_of_cells(work_cells)
    model.v[work_nodes, 0] = V
    ft = bundle.facet_tags
    driven = np.union1d(model.nodes_of_facets(ft.find(fmesh.BOTTOM)),
                        model.nodes_of_facets(ft.find(fmesh.UPSTREAM)))
    model.prescribe(driven, (0, 1), (V, 0.0))
    model.driven = [driven]
    k = contact_stiffness(scene.material, scene.tool.material if scene.tool.elastic else None,
                          scene.fem.contact_penalty)  # [N/m per m width]: ρc² of the softer body
    info = {"driven": driven, "notes": notes, "body": body, "mass_scale": scale}
    if scene.tool.elastic:
        clamp = model.nodes_of_facets(ft.find(fmesh.CLAMP))
        model.prescribe(clamp, (0, 1), (0.0, 0.0))
        info["clamp"] = clamp
        loop = _tool_loop(model, np.flatnonzero(body == fmesh.TOOL))
        masters = np.setdiff1d(loop, clamp)
        model.set_contact(Contact("deformable", work_cells, loop=loop,
                                  gmax=scene.fine_spacing, stiffness=k, master_nodes=masters))
    else:
        model.set_contact(Contact("rigid", work_cells, geometry=scene.tool.geometry(),
                                  stiffness=k))
    model.initialise()
    return model, info


def tool_forces(model, info):
    """(points, forces on the tool) for :func:`cutting.results.tool_loads`."""
    if "clamp" in info:
        c = info["clamp"]
        return model.x[c, :2], -model.reaction[c]
    return model.loads_pts, model.loads_f


_STATE = ("x", "v", "a", "f_int", "f_c", "ft", "sig", "eqps", "T", "failed", "alive", "mass",
          "sig_force", "reaction")


def _save_checkpoint(path: Path, model, extra: dict):
    data = {name: np.asarray(getattr(model, name)) for name in _STATE}
    data["_acc"] = model._acc
    e = model.energy
    data["energy"] = np.array([e.external_work, e.kinetic, e.elastic, e.plastic, e.friction,
                               e.viscous, e.penalty, e.mass_lost, e.internal_work,
                               e.initial_kinetic])
    data["scalars"] = np.array([model.time, model.step_count, model.dt_prev, model._power,
                                *model._pending])
    for k, v in extra.items():
        data["x_" + k] = np.asarray(v)
    tmp = path.with_suffix(".tmp.npz")
    np.savez(tmp, **data)
    tmp.replace(path)


def _load_checkpoint(path: Path, model) -> dict:
    d = np.load(path)
    for name in _STATE:
        getattr(model, name)[...] = d[name]
    model._acc[:] = d["_acc"]
    e = model.energy
    (e.external_work, e.kinetic, e.elastic, e.plastic, e.friction, e.viscous, e.penalty,
     e.mass_lost, e.internal_work, e.initial_kinetic) = map(float, d["energy"])
    model.time, steps, model.dt_prev, model._power, *pending = map(float, d["scalars"])
    model._pending = tuple(pending)
    model.step_count = int(steps)
    model.refresh_contact()
    return {k[2:]: d[k] for k in d.files if k.startswith("x_")}


def write_frame(folder, model, info):
    eq, T, s = model.cell_means()
    tri = model.triangles()
    alive = model.alive.astype(float)
    x0 = info.get("x_initial")
    pdata = {"velocity": model.v}
    if x0 is not None:
        pdata["displacement"] = model.x[:, :2] - x0
    body = (info["body"] == fmesh.TOOL).astype(float)  # frames: 0 workpiece, 1 tool (as SPH)
    folder.frame(model.time, model.x[:, :2], cells=tri, point_data=pdata,
                 cell_data={"eqps": np.concatenate([eq, eq]), "T": np.concatenate([T, T]),
                            "stress": np.vstack([s, s]), "alive": np.concatenate([alive, alive]),
                            "body": np.concatenate([body, body])})


def run(scene, out, *, resume=False, progress=True, max_steps=None) -> dict | None:
    """Run ``scene`` into the result folder ``out``; returns the summary (see module doc).

    ``resume``: continue from ``out/checkpoint.npz`` (written with every frame) when it belongs
    to the same scene. ``max_steps``: stop after that many steps as if killed (no summary;
    returns None) — for tests of ``resume``."""
    import dolfinx

    wall0 = time.perf_counter()
    wall_before = 0.0  # wall time of the segments before a resume
    out = Path(out)
    model, info = build(scene)
    info["x_initial"] = model.x[:, :2].copy()
    t_end = scene.process.duration
    n_hist = scene.outputs.history_samples
    n_frames = scene.outputs.frames
    ckpt = out / CHECKPOINT
    acc = {"t_hist": 0.0, "n_hist": 0, "n_frame": 0, "load_sum": np.zeros(3),
           "load_time": 0.0}
    resume_time = None
    if resume and ckpt.exists():
        extra = _load_checkpoint(ckpt, model)
        if str(extra.get("hash", "")) == scene.hash:
            acc.update(n_hist=int(extra["n_hist"]), n_frame=int(extra["n_frame"]),
                       load_sum=np.array(extra["load_sum"], dtype=float),
                       load_time=float(extra["load_time"]))
            info["x_initial"] = np.array(extra["x_initial"])
            wall_before = float(extra.get("wall", 0.0))
            resume_time = model.time
        else:  # another scene: start afresh
            model, info = build(scene)
            info["x_initial"] = model.x[:, :2].copy()
    folder = results.RunFolder(out).start(scene, "fem", extra_columns=(
        "dt", "dead_cells", "mass_lost_fraction"), resume_time=resume_time)
    if resume_time is None:
        write_frame(folder, model, info)
        acc["n_frame"] = 1
    bar = Progress(t_end, label=f"{scene.name} fem", enabled=progress, t_start=model.time,
                   steps_start=model.step_count)
    status, error = "complete", None
    m0 = model.initial_mass
    dt0 = model.stable_dt()
    while model.time < t_end * (1.0 - 1e-12):
        dt = model.stable_dt()
        if not dt > 1e-4 * dt0:  # the step has collapsed: a crushed cell (or a NaN)
            model.distortion = model.degenerate_record()
            status = "distorted"
            break
        dt = min(dt, t_end - model.time)
        ok = model.step(dt)
        if not ok:
            status = "distorted"
            break
        pts, f = tool_forces(model, info)
        loads = np.array(results.tool_loads(pts, f))
        if not (np.all(np.isfinite(loads)) and math.isfinite(model.energy.kinetic)):
            status, error = "failed", f"non-finite state at step {model.step_count}"
            break
        acc["load_sum"] += loads * dt
        acc["load_time"] += dt
        if model.time >= (acc["n_hist"] + 1) * t_end / n_hist * (1 - 1e-9):
            mean = acc["load_sum"] / max(acc["load_time"], 1e-300)
            row = {"time": model.time, "Fc": mean[0], "Ft": mean[1], "M": mean[2],
                   **model.energy.as_row(), "dt": dt, "dead_cells": model.dead_cells(),
                   "mass_lost_fraction": 1.0 - model.total_mass() / m0}
            folder.history_row(row)
            acc["n_hist"] += 1
            acc["load_sum"][:] = 0.0
            acc["load_time"] = 0.0
        if model.time >= acc["n_frame"] * t_end / n_frames * (1 - 1e-9):
            write_frame(folder, model, info)
            acc["n_frame"] += 1
            _save_checkpoint(ckpt, model, {"hash": scene.hash, "n_hist": acc["n_hist"],
                                           "n_frame": acc["n_frame"],
                                           "load_sum": acc["load_sum"],
                                           "load_time": acc["load_time"],
                                           "x_initial": info["x_initial"],
                                           "wall": wall_before + time.perf_counter() - wall0})
        bar.update(model.time, model.step_count, f"dead {int((~model.alive).sum())}")
        if max_steps is not None and model.step_count >= max_steps:
            folder._hist.close()
            return None
    bar.close(status)
    if status != "complete":
        write_frame(folder, model, info)
    hist = results.read_history(out / "history.csv")
    steady = None
    if len(hist.get("time", [])) >= 10:
        steady = steady_state(hist["time"], {k: hist[k] for k in ("Fc", "Ft", "M")})
    e = model.energy.as_row()
    energy = {**e, "balance_error": results.balance_error(e["external_work"], e),
              "penalty": model.energy.penalty, "mass_lost": model.energy.mass_lost,
              "internal_work": model.energy.internal_work}
    summary = {
        "status": status, "method": "fem", "scene": scene.name, "scene_hash": scene.hash,
        "steps": model.step_count, "time": model.time,
        "wall_time_s": wall_before + time.perf_counter() - wall0,  # all segments of a resume
        "n_cells": int(model.comm.allreduce(model.nc_owned, op=MPI.SUM)),
        "n_cells_tool": int((info["body"] == fmesh.TOOL).sum()),
        "steady": steady, "energy": energy,
        "mass_lost_fraction": 1.0 - model.total_mass() / m0,
        "dead_cells": model.dead_cells(), "orphan_nodes": model.orphan_nodes(),
        "element": "Q1 mean-dilatation (B-bar), 2x2 Gauss, lumped mass",
        "versions": {**results.versions(), "dolfinx": dolfinx.__version__},
        "notes": info["notes"],
        "energy_convention": ("external_work includes the initial kinetic energy (the workpiece "
                              "starts at the cutting speed); other = contact penalty energy + "
                              "kinetic and elastic energy carried away by deleted cells "
                              "(mass_lost)"),
        "initial_kinetic": model.energy.initial_kinetic,
    }
    if model.distortion is not None:
        summary["distortion"] = model.distortion.as_dict()
    if error:
        summary["error"] = error
    return folder.finish(summary)
