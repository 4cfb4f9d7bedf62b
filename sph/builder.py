r"""The orthogonal-cutting set-up of the SPH engine, built from a :class:`cutting.Scene`.

Frame (DESIGN.md): cut line y = 0, tool tip at the origin, the workpiece at x < 0 moving in +x at
the cutting speed V. The workpiece is a graded lattice: one square lattice per resolution band
(:meth:`cutting.Resolution.bands`), spacing s in the fine zone (t0 / cells_across_t0) and
factor × s below; mass ρ s² and h = h_over_dx · s per particle, so h varies across a band
boundary and the pair kernel uses the symmetrised h_ij.

Kinematic boundary conditions far from the cut (report Fig. 1): the two bottom rows and the two
upstream (left) columns of the workpiece are driven at (V, 0); every particle starts at (V, 0).
The tool is fixed: rigid, it is the analytic outline of :meth:`cutting.Tool.geometry` (contact by
its signed distance); elastic, it is a body of particles of the tool material on a lattice of the
fine spacing filling the outline, clamped (v = 0) within 1.5 s of its back edges P1–P3 and
P3–P2, where the reactions Fc, Ft, M are read. The tearing criterion acts where the scene's
separation model puts it (:func:`tear_active`).
"""

from __future__ import annotations

import numpy as np

from cutting import chip
from cutting.separation import locus

from .engine import Body, Simulation


def workpiece_layout(scene) -> tuple[np.ndarray, np.ndarray]:
    """Particle centres (n, 2) and spacings (n,) of the graded workpiece lattice."""
    x0, x1, y0, y1 = scene.workpiece_box()
    pts, sp = [], []
    for lo, hi, s in scene.resolution.bands(scene.t0, y0):
        ny = max(int(round((hi - lo) / s)), 1)
        nx = max(int(round((x1 - x0) / s)), 1)
        sx = (x1 - x0) / nx
        sy = (hi - lo) / ny
        ys = hi - sy * (np.arange(ny) + 0.5)
        xs = x0 + sx * (np.arange(nx) + 0.5)
        X, Y = np.meshgrid(xs, ys)
        pts.append(np.column_stack([X.ravel(), Y.ravel()]))
        sp.append(np.full(X.size, np.sqrt(sx * sy)))
    return np.concatenate(pts), np.concatenate(sp)


def tool_layout(tool, s) -> np.ndarray:
    """Lattice points of spacing s inside the tool outline."""
    poly = tool.polygon(32)
    lo = poly.min(0)
    hi = poly.max(0)
    xs = np.arange(lo[0] + 0.5 * s, hi[0], s)
    ys = np.arange(lo[1] + 0.5 * s, hi[1], s)
    X, Y = np.meshgrid(xs, ys)
    p = np.column_stack([X.ravel(), Y.ravel()])
    d, _ = tool.sdf(p)
    return p[d < -0.05 * s]


def tear_active(scene, x_work, n: int):
    """Where the tearing criterion may act (None: everywhere): the separation model's locus
    (:func:`cutting.separation.locus`) over the workpiece particles at their initial heights;
    never in the tool (particles after the workpiece's)."""
    on = locus(x_work[:, 1], scene.fine_spacing, scene.separation_for("sph"))
    if on is None:
        return None
    out = np.zeros(n, dtype=bool)
    out[: len(x_work)] = on
    return out


def crack_zone(scene):
    """The parting zone [m] of the ``crack`` separation model (its ``zone`` in fine spacings),
    None for every other model (a torn particle then fails)."""
    sep = scene.separation_for("sph")
    return sep.zone * scene.fine_spacing if sep.model == "crack" else None


def build(scene) -> Simulation:
    """The :class:`~sph.engine.Simulation` of a cutting scene."""
    eff = scene.effects_for("sph")
    V = scene.process.cutting_speed
    x, s = workpiece_layout(scene)
    x0, x1, y0, y1 = scene.workpiece_box()
    driven = (x[:, 1] < y0 + 2.0 * s) | (x[:, 0] < x0 + 2.0 * s)
    n = len(x)
    vel = np.tile([V, 0.0], (n, 1))
    work = Body("workpiece", x, s, scene.material, velocity=vel,
                fix=np.repeat(driven[:, None], 2, axis=1), vfix=vel)
    bodies = [work]
    tool = scene.tool
    if "elastic_tool" in eff:
        sf = scene.fine_spacing
        p = tool_layout(tool, sf)
        clamp = (p[:, 0] > tool.length - 1.5 * sf) | (p[:, 1] > tool.height - 1.5 * sf)
        bodies.append(Body("tool", p, sf, tool.material, fix=np.repeat(clamp[:, None], 2, 1),
                           load=clamp))
    sim = Simulation(bodies, eff, cfl=scene.sph.cfl, h_over_dx=scene.sph.h_over_dx,
                     tool_geometry=tool.geometry(), work_body="workpiece",
                     tool_body="tool" if "elastic_tool" in eff else None,
                     contact_penalty=scene.sph.contact_penalty,
                     friction=scene.process.friction,
                     tear_active=tear_active(scene, x, sum(len(b.x) for b in bodies)),
                     crack_zone=crack_zone(scene))
    return sim


def chip_measures(sim, scene) -> dict:
    """:func:`cutting.chip.chip_measures` of the simulation's workpiece particles (t_c, r, φ,
    the chip's continuity and failed layers, from the particles' failed flags)."""
    w = sim.body == sim.work
    return chip.chip_measures(sim.x[w], scene, None if sim.failed is None else sim.failed[w])
