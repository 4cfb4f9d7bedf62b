r"""Run one cutting scene with the SPH engine into a result folder (:mod:`cutting.results`).

``run(scene, out, *, resume=False, progress=True) -> dict`` is the entry point the CLI and the
study runner call (:mod:`studies.run`); the loop, sampling, checkpoint/resume, steady state and
summary are :func:`cutting.driver.drive`'s, and :class:`SPHEngine` is the adapter it drives.
The run writes ``history.csv`` (the common columns plus ``max_speed`` and ``n_failed``), VTK
frames (ε̄p, T, σ, velocity, body id, failed flag), ``checkpoint.npz`` with each frame
(``resume=True`` continues from it) and ``summary.json`` last.

Stability check at every history row: a non-finite state, or a particle faster than
:data:`SPEED_LIMIT` × V, fails the run.

Threads: ``CUTBENCH_THREADS`` (default: all numba threads) caps the threads; how many of them
pay is measured on the run's own steps (:mod:`cutting.threads`); the summary's ``threads`` is the
choice and ``thread_choice`` the figures it rests on.
"""

from __future__ import annotations

import math

import numpy as np

from cutting.driver import drive
from cutting.results import load_readings, tool_loads

from .builder import build, chip_measures
from .engine import cfl_step

#: a run is stopped as unstable when a particle moves faster than this multiple of V
SPEED_LIMIT = 20.0


class SPHEngine:
    """:class:`cutting.driver.Engine` adapter of :class:`sph.engine.Simulation` for a scene."""

    method = "sph"
    EXTRA_COLUMNS = ("max_speed", "n_failed")

    def __init__(self, scene):
        self.scene = scene
        self.sim = build(scene)
        self.V = scene.process.cutting_speed

    t = property(lambda self: self.sim.t, doc="simulated time [s]")
    steps = property(lambda self: self.sim.steps, doc="steps taken")
    dt = property(lambda self: self.sim.dt, doc="the next step [s]")

    def step(self) -> None:
        self.sim.step()  # raises FloatingPointError on a non-finite position

    def loads(self) -> dict:
        """Both readings (:data:`cutting.results.LOAD_READINGS`); rigid tool: clamp = contact."""
        return {r: tool_loads(*self.sim.tool_forces(r)) for r in ("clamp", "contact")}

    def energies(self) -> dict:
        return self.sim.energies()

    def n_failed(self) -> int:
        """Torn particles: failed ones, and the parted ones of the ``crack`` separation model."""
        sim = self.sim
        if sim.failed is None:
            return 0
        return int(sim.failed.sum()) + (int(sim.parted.sum()) if sim.pair_parting else 0)

    def history_extras(self) -> dict:
        return {"max_speed": self.sim.max_speed(), "n_failed": self.n_failed()}

    def check(self) -> None:
        sim = self.sim
        if not sim.finite():
            raise FloatingPointError(f"non-finite state at t = {sim.t:.6g} s")
        vmax = sim.max_speed()
        if vmax > SPEED_LIMIT * self.V:
            raise FloatingPointError(f"particle speed {vmax:.4g} m/s exceeds "
                                     f"{SPEED_LIMIT:g} V at t = {sim.t:.6g} s")

    def write_frame(self, folder) -> None:
        sim = self.sim
        zeros = np.zeros(sim.n)
        folder.frame(sim.t, sim.x, point_data={
            "eqps": sim.eqps if sim.eqps is not None else zeros,
            "T": sim.T if sim.T is not None else zeros,
            "stress": sim.sig,
            "velocity": sim.v,
            "body": sim.body.astype(float),
            "failed": sim.failed.astype(float) if sim.failed is not None else zeros,
            "parted": sim.parted.astype(float) if sim.pair_parting else zeros,
        })

    def state_dict(self) -> dict:
        return self.sim.state_dict()

    def load_state(self, d: dict) -> None:
        self.sim.load_state(d)

    def summary_fields(self, wall_time_s: float) -> dict:
        sim, mat = self.sim, self.scene.material
        energy = sim.energies()
        finite = sim.finite()
        rate = sim.n * sim.steps / max(wall_time_s, 1e-9)
        out = {
            "n_particles": sim.n,
            "n_tool_particles": int((sim.body == sim.tool).sum()) if sim.tool >= 0 else 0,
            "kinetic_share": energy["kinetic"] / max(abs(energy["external_work"]), 1e-300),
            "quasi_static_measure": sim.mass_factor * mat.density * self.V**2 / mat.yield_stress
            if mat.plastic else None,
            "mass_scaling_factor": sim.mass_factor,
            "mass_lost_fraction": 0.0,
            "max_speed_over_V": sim.max_speed() / self.V if finite else None,
            "n_failed": self.n_failed(),
            "load_readings": load_readings(self.sim.tool >= 0),
            "kernels": sim.kernels,
            "tearing_stress": sim.tear_stress,
            "dissipation": {name: float(np.sum(w)) for name, w in (
                ("artificial_viscosity", sim.visc_w), ("conservative_smoothing", sim.cs_w),
                ("particle_shifting", sim.shift_w), ("artificial_stress", sim.as_w))
                if w is not None},
            "threads": sim.threads,
            "thread_choice": sim.thread_report(),
            "particle_steps_per_s": rate if math.isfinite(rate) else None,
            "neighbour_builds": sim.nl.builds,
        }
        if not mat.plastic:  # the reasons of the nulls (cutting.gaps)
            out["quasi_static_measure_reason"] = "the workpiece is elastic (no yield stress)"
        if not finite:
            out["max_speed_over_V_reason"] = "the particle state is not finite"
        if out["particle_steps_per_s"] is None:
            out["particle_steps_per_s_reason"] = f"not finite ({rate})"
        if finite:
            out.update(chip_measures(sim, self.scene))
        return out


def estimated_dt(scene) -> float:
    """The first step [s] of an SPH run of ``scene`` by the engine's rule
    (:func:`sph.engine.cfl_step`), without building it: the fine-zone smoothing length
    ``h_over_dx · s`` (the tool's lattice has the same spacing), the wave speeds of the
    workpiece and (elastic) tool materials, divided by √f under mass scaling
    (:mod:`sph.effects`), and every workpiece particle starting at the cutting speed."""
    eff = scene.effects_for("sph")
    f = float(eff["mass_scaling"]["factor"]) if "mass_scaling" in eff else 1.0
    mats = [scene.material] + ([scene.tool.material] if "elastic_tool" in eff else [])
    c = [m.wave_speed / math.sqrt(f) for m in mats]
    h = [scene.sph.h_over_dx * scene.fine_spacing] * len(c)
    return cfl_step(scene.sph.cfl, h, c, scene.process.cutting_speed)


def run(scene, out, *, resume: bool = False, progress: bool = True,
        max_steps: int | None = None) -> dict | None:
    """Run ``scene`` with SPH into ``out``; returns the summary written to summary.json.

    ``resume``: continue from ``out/checkpoint.npz`` (refused for another scene's checkpoint,
    :class:`cutting.driver.ResumeError`). ``max_steps``: stop after that many steps as if
    killed (no summary; returns None)."""
    return drive(scene, out, SPHEngine, resume=resume, progress=progress, max_steps=max_steps)
