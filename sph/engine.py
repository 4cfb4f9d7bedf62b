r"""The generic SPH engine: bodies of particles, each with a material, plus effects.

A :class:`Simulation` is built once from a list of :class:`Body` and the effects of a scene
(``{name: {param: value}}``, as :meth:`cutting.Scene.effects_for` returns it). What it allocates,
which compiled phases its step runs (:attr:`Simulation.kernels` names them), what it
checkpoints and which energy terms it books all come from the SPH effect table
(:mod:`sph.effects`) for those effects; the compiled phases receive ``None`` for the arrays of
effects that are off, and numba compiles a specialisation with those branches pruned.

Time integration is the leapfrog (central difference)::

    v^{n+1/2} = v^{n−1/2} + Δt (f^n + f_ext) / m'          prescribed components set
    x^{n+1}   = x^n + Δt v^{n+1/2}
    L, ρ, σ at n+1 from v^{n+1/2};  f^{n+1}; contact; conservative smoothing

with ``Δt = CFL · min_i h_i / (c_i + |v|_max)`` over all bodies (c_i the P-wave speed
``√(M/ρ')`` of the particle's material, ρ' the scaled density) — the elastic tool's wave speed
counts because it is a body like the others. ``mass_scaling`` multiplies every inertial mass by
its factor f (time step × √f); the volumes, the stress and the contact stiffness are unscaled,
and so are the artificial viscosity (true m, ρ and wave speed ``c0``) and the viscous stress of
conservative smoothing's velocity blend (its coefficient divided by √f): both are neutral to f.

State (struct of arrays; SI, per unit width): ``x``, ``v`` (n, 2) [m, m/s]; ``mass`` (n,) [kg/m]
true mass, ``minert`` inertial mass f·m; ``rho`` [kg/m³] true density (continuity equation);
``h`` [m]; ``spacing`` [m] initial spacing; ``sig`` (n, 4) (σxx, σyy, σzz, σxy) [Pa];
``eqps``, ``T``, ``failed`` (n,) with plasticity / failure; ``body``, ``mat_id`` (n,) int32.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from cutting.contact import contact_stiffness
from cutting.laws import M_C, M_RHO, N_MAT_COLS, material_row
from cutting.results import balance_error
from cutting.threads import ChosenThreads, ThreadChooser

from . import physics as ph
from .effects import PHASES, TABLE
from .neighbors import NeighbourList


@dataclass
class Body:
    """A set of particles of one material.

    ``x`` (n, 2) positions [m]; ``spacing`` (n,) initial particle spacing [m] (mass ρ s², h =
    h_over_dx · s); ``velocity`` (n, 2) initial velocity; ``fix`` (n, 2) bool: velocity
    components prescribed to ``vfix``; ``sigma`` (n, 4) initial stress; ``load`` (n,) bool:
    particles whose reactions are read (the clamp of a tool).
    """

    name: str
    x: np.ndarray
    spacing: np.ndarray
    material: object
    velocity: np.ndarray | None = None
    fix: np.ndarray | None = None
    vfix: np.ndarray | None = None
    sigma: np.ndarray | None = None
    load: np.ndarray | None = None

    def __post_init__(self):
        self.x = np.asarray(self.x, dtype=float).reshape(-1, 2)
        n = len(self.x)
        self.spacing = np.broadcast_to(np.asarray(self.spacing, dtype=float), (n,)).copy()
        self.velocity = (np.zeros((n, 2)) if self.velocity is None
                         else np.broadcast_to(np.asarray(self.velocity, float), (n, 2)).copy())
        self.fix = np.zeros((n, 2), bool) if self.fix is None else np.asarray(self.fix, bool)
        self.vfix = (np.zeros((n, 2)) if self.vfix is None
                     else np.broadcast_to(np.asarray(self.vfix, float), (n, 2)).copy())
        self.sigma = (np.zeros((n, 4)) if self.sigma is None
                      else np.broadcast_to(np.asarray(self.sigma, float), (n, 4)).copy())
        self.load = np.zeros(n, bool) if self.load is None else np.asarray(self.load, bool)


def cfl_step(cfl: float, h, c, vmax: float) -> float:
    """The SPH stable step ``CFL · min h / (c + |v|max)`` [s] over smoothing lengths ``h`` [m]
    and wave speeds ``c`` [m/s] (arrays of one shape), ``vmax`` [m/s] the fastest particle:
    the engine's rule (:meth:`Simulation.stable_dt`) and the run-size estimate's."""
    return cfl * float(np.min(np.asarray(h, float) / (np.asarray(c, float) + vmax)))


class Simulation(ChosenThreads):
    """Particles of all bodies, the effects switched on and the step that advances them.

    ``tool_geometry``: packed outline (:meth:`cutting.Tool.geometry`) for tool contact;
    ``tool_body``: name of the elastic tool body (None: the tool is rigid and analytic);
    ``work_body``: the body that contacts the tool. ``fext`` (n, 2): constant external forces
    [N/m] (tests). ``tear_active`` (n,) bool: the particles where the tearing criterion acts
    (T is integrated and particles fail only there; None: everywhere) — derived from the
    scene's separation model, not checkpointed. ``crack_zone`` [m] (None: a torn particle
    fails): the ``crack`` separation model — a torn particle within that distance of the tool
    parts its pairs across the cut line instead (:mod:`sph.tearing`).
    """

    def __init__(self, bodies, effects: dict, *, cfl=0.3, h_over_dx=1.3, tool_geometry=None,
                 tool_body=None, work_body=None, contact_penalty=1.0, friction=0.0,
                 fext=None, skin_factor=0.3, threads=None, tear_active=None,
                 crack_zone=None):
        self.effects = {k: dict(v) for k, v in effects.items()}
        self.cfl = float(cfl)
        self.h_over_dx = float(h_over_dx)
        self.bodies = list(bodies)
        names = [b.name for b in self.bodies]
        mats = []
        for b in self.bodies:
            if b.material not in mats:
                mats.append(b.material)
        self.materials = mats
        self.tool_geometry = tool_geometry
        self.work = names.index(work_body) if work_body is not None else -1
        self.tool = names.index(tool_body) if tool_body is not None else -1
        self.friction = float(friction)
        # the effect table decides what is allocated, booked, checkpointed and called
        self.table = TABLE.select(self.effects, self)
        cat = np.concatenate
        self.x = cat([b.x for b in bodies]).copy()
        self.X = self.x.copy()
        self.v = cat([b.velocity for b in bodies]).copy()
        self.spacing = cat([b.spacing for b in bodies])
        self.h = self.h_over_dx * self.spacing  # constant in time
        self._ks = ph.kernel_scales(self.h)  # each particle's kernel normalisations
        self.body = cat([np.full(len(b.x), k, np.int32) for k, b in enumerate(bodies)])
        self.mat_id = cat([np.full(len(b.x), mats.index(b.material), np.int32) for b in bodies])
        self.sig = cat([b.sigma for b in bodies]).copy()
        self.fix = cat([b.fix for b in bodies]).astype(np.int8)
        self.vfix = cat([b.vfix for b in bodies]).copy()
        self.load_mask = cat([b.load for b in bodies])
        self._load_idx = np.flatnonzero(self.load_mask)  # read every step: a take, not a mask
        n = self.n = len(self.x)
        self.fext = None if fext is None else np.asarray(fext, float).reshape(n, 2).copy()
        self.tear_active = (None if tear_active is None
                            else np.asarray(tear_active).astype(np.uint8).reshape(n).copy())
        # effect constants (set by the rows' set-up); the values of effects that are off
        self.av, self.mu, self.cs_coef, self.as_eps, self.as_n = None, None, 0.0, 0.0, 1.0
        self.mass_factor = 1.0
        self.tear_smooth, self.tear_stress = True, None
        self.pair_parting = False  # crack_zone set and the failure effect on (sph.effects)
        self.crack_zone = None if crack_zone is None else float(crack_zone)
        TABLE.allocate(self.table, self, {"n": n})
        self.table.setup(self, self.effects)
        f = self.mass_factor
        self.mats = np.array([material_row(m) for m in mats]).reshape(-1, N_MAT_COLS)
        rho0 = self.mats[self.mat_id, M_RHO]
        self.rho = rho0.copy()
        self.mass = rho0 * self.spacing**2
        self.minert = f * self.mass
        self.c0 = self.mats[self.mat_id, M_C]
        self.c = self.c0 / math.sqrt(f)
        self.vol = self.mass / self.rho
        if tool_geometry is not None:
            tmat = self.bodies[self.tool].material if self.tool >= 0 else None
            self.k_contact = contact_stiffness(self.bodies[self.work].material, tmat,
                                               contact_penalty)
            pts = tool_geometry[6:].reshape(-1, 2)
            r = 2.0 * float(self.spacing.max())
            self.tool_box = np.array([pts[:, 0].min() - r, pts[:, 0].max() + r,
                                      pts[:, 1].min() - r, pts[:, 1].max() + r])
        else:
            self.k_contact = 0.0
        self.kernels = self.table.kernels(self)
        self._hooks = {p: self.table.hooks(p) for p in PHASES}
        # threads: fixed when given, else measured on the run's steps (cutting.threads)
        # (a sample spans one shifting cycle: cutting.threads, ``block``)
        self._chooser = None if threads else ThreadChooser(block=getattr(self, "ps_every", 1))
        self._threads = int(threads) if threads else self._chooser.threads_for_step()
        numba.set_num_threads(self._threads)
        # neighbours, time step
        # W of the pairs is kept when a pass reads it: Shepard sums / smoothing, artificial
        # stress, particle shifting
        self.nl = NeighbourList(n, skin=skin_factor * float(self.h.min()),
                                kernel_values=(self.S is not None or self.R is not None
                                               or self.shift_w is not None))
        self._hc = np.unique(np.column_stack([self.h, self.c]), axis=0)
        self._chunks = np.zeros((max(4 * numba.config.NUMBA_NUM_THREADS, 1), 2))
        self.t = 0.0
        self.steps = 0
        self.dt = self.stable_dt(float(np.sqrt((self.v**2).sum(1)).max()) if n else 0.0)
        self.nl.build(self.x, self.h, self.body)
        self._compute_forces(self.dt, first=True)
        self.E0 = self.kinetic_energy() + self.elastic_energy()
        self._dt_prev = None

    def stable_dt(self, vmax: float) -> float:
        """CFL step over all bodies (:func:`cfl_step`)."""
        return cfl_step(self.cfl, self._hc[:, 0], self._hc[:, 1], vmax)

    # -- the step -------------------------------------------------------------------------------
    def _compute_forces(self, dt, first=False):
        """Velocity gradient, stress update, internal force and the rows' phases (``first``:
        at t = 0, no stress increment and no smoothing)."""
        nl = self.nl
        np.divide(self.mass, self.rho, out=self.vol)
        pp = self.pair_parting  # a crack along the cut line (sph.tearing): its open pairs
        pcn = self.pcn if pp else None
        ph.velocity_gradient(self.x, self.v, self.vol, self.h, nl.nbr, nl.nn, self.L, self.C,
                             self.S, nl.pj, nl.pn, nl.pF, nl.pW, self._ks,
                             self.side if pp else None, self.parted if pp else None, pcn)
        ph.update_stress(self.L, 0.0 if first else dt, self.rho, self.mass, self.sig,
                         self.mat_id, self.mats, self.eqps, self.wp, self.failed, self.deq,
                         self._dsig)
        for phase in ("smoothing", "tearing"):
            for hook in self._hooks[phase]:
                hook(self, 0.0 if first else dt)
        ph.stress_matrix(self.sig, self.rho, self.C, self.A, self.R, self.as_eps, self.body,
                         self.tool)
        as_n = None if self.as_n == 4.0 else self.as_n  # n = 4: squarings, compiled apart
        ph.internal_force(self.x, self.v, self.vol, self.mass, self.rho, self.h, self.c0,
                          self.A, nl.pj, nl.pn, nl.pF, nl.pW, self.force, self.av, self.visc_w, self.R,
                          as_n, 1.0 / self.h_over_dx, self.other_w, dt, pcn,
                          self.sig if pp else None, self.as_w)
        dtc = 0.0 if first else dt  # work and slip of the step: none before the first
        for phase in ("contact", "forces"):
            for hook in self._hooks[phase]:
                hook(self, dtc)

    def step(self):
        """Advance one leapfrog step (threads: :meth:`~cutting.threads.ChosenThreads._timed_step`)."""
        self._timed_step(self._step)

    def _step(self):
        if numba.get_num_threads() != self._threads:
            numba.set_num_threads(self._threads)
        dt = self.dt
        dt_kick = 0.5 * dt if self._dt_prev is None else 0.5 * (self._dt_prev + dt)
        ph.kick(self.v, self.force, self.fext, self.minert, dt_kick, self.fix, self.vfix,
                self.reaction, self.ext_w, dt)
        ph.drift(self.x, self.v, dt, self.nl.x_ref, self._chunks)
        d2max = float(self._chunks[:, 0].max())
        vmax = math.sqrt(float(self._chunks[:, 1].max()))
        if 4.0 * d2max > self.nl.skin**2 or not math.isfinite(d2max):
            if not np.all(np.isfinite(self.x)):
                raise FloatingPointError("non-finite particle position")
            self.nl.build(self.x, self.h, self.body)
        self._compute_forces(dt)
        self.t += dt
        self.steps += 1
        self._dt_prev = dt
        self.dt = self.stable_dt(vmax)

    # -- read-out -------------------------------------------------------------------------------
    def kinetic_energy(self) -> float:
        return 0.5 * float(np.sum(self.minert * (self.v**2).sum(1)))

    def elastic_energy(self) -> float:
        return float(ph.elastic_energy(self.sig, self.mat_id, self.mats, self.mass / self.rho))

    def energies(self) -> dict:
        """Energy terms [J/m] of the result format, each the sum of what the effect table's
        rows book under it; external work includes the initial kinetic and elastic energy
        (the work that set the initial state up)."""
        out = self.table.energies(self, ("external_work", "plastic", "friction", "viscous",
                                         "other"))
        out["external_work"] += self.E0
        out["kinetic"] = self.kinetic_energy()
        out["elastic"] = self.elastic_energy()
        out = {k: out[k] for k in ("external_work", "kinetic", "elastic", "plastic", "friction",
                                   "viscous", "other")}
        out["balance_error"] = balance_error(out["external_work"], out)
        return out

    def momentum(self) -> tuple[np.ndarray, float]:
        """Total linear momentum (2,) and angular momentum about the origin [per unit width]."""
        p = self.minert[:, None] * self.v
        return p.sum(0), float(np.sum(self.x[:, 0] * p[:, 1] - self.x[:, 1] * p[:, 0]))

    def tool_forces(self, reading: str = "clamp") -> tuple[np.ndarray, np.ndarray]:
        """(points, forces on the tool) for :func:`cutting.results.tool_loads`, of one reading
        (:data:`cutting.results.LOAD_READINGS`): ``"clamp"`` — the elastic tool's clamped
        particles with minus their clamp reactions (rigid tool: the contact reading);
        ``"contact"`` — the contact points with minus the contact forces on the workpiece."""
        if reading not in ("clamp", "contact"):
            raise ValueError(f"reading {reading!r}: 'clamp' or 'contact'")
        if self.tool >= 0 and reading == "clamp":
            m = self._load_idx
            return self.x[m], -self.reaction[m]
        if self.tool_geometry is None:
            return np.zeros((0, 2)), np.zeros((0, 2))
        m = np.flatnonzero(self.pen > 0.0)
        return self.cpt[m], -self.fc[m]

    def max_speed(self) -> float:
        return float(np.sqrt((self.v**2).sum(1)).max())

    def finite(self) -> bool:
        return bool(np.isfinite(self.x).all() and np.isfinite(self.v).all()
                    and np.isfinite(self.sig).all())

    # -- checkpoint ------------------------------------------------------------------------------
    def state_dict(self) -> dict:
        d = {k: getattr(self, k) for k in self.table.checkpoint()}
        d.update(t=self.t, steps=self.steps, dt=self.dt, E0=self.E0,
                 dt_prev=-1.0 if self._dt_prev is None else self._dt_prev)
        return d

    def load_state(self, d):
        for k in self.table.checkpoint():
            getattr(self, k)[...] = d[k]
        self.t = float(d["t"])
        self.steps = int(d["steps"])
        self.dt = float(d["dt"])
        self.E0 = float(d["E0"])
        self._dt_prev = None if float(d["dt_prev"]) < 0 else float(d["dt_prev"])
        self.nl.build(self.x, self.h, self.body)

    def memory_bytes(self) -> int:
        """Bytes held in particle arrays and neighbour buffers."""
        tot = self.nl.nbytes()
        for v in self.__dict__.values():
            if isinstance(v, np.ndarray):
                tot += v.nbytes
        return tot
