"""Step the FE engine of a scene and record every step (run by ``tests/fem/test_mpi.py``,
serially and under ``mpiexec -n 2``).

``python -m tests.fem.mpi_steps SCENE RESOLUTION STEPS OUT.npz [KEY=VALUE ...]`` (scene
overrides as ``--set`` takes them): builds
:class:`fem.run.FEEngine` and takes STEPS steps; rank 0 writes, per step k (row 0: after the
set-up, t = 0), ``loads`` (k, 6) the clamp then contact (Fc, Ft, M) [N/m, N], ``energy``
(k, n) the energy terms named in ``terms``, ``dt`` (k,) [s], ``dead`` (k,) dead cells, and
the partition: ``cells``, ``tool_cells``, ``owned_nodes`` and the contact rows held
(:class:`fem.parallel.Exchange`; -1 serially) per rank.
"""

from __future__ import annotations

import sys

import numpy as np
from mpi4py import MPI  # noqa: F401  (first: the dolfinx wheel needs libmpi loaded)

from cutting import scene as sc
from cutting.driver import load_vector
from fem import mesh as fmesh
from fem.run import FEEngine


def main(name, res, steps, out, *overrides) -> None:
    scene = sc.load(name, overrides=[f"resolution.cells_across_t0={res}", *overrides])
    eng = FEEngine(scene)
    m, comm = eng.model, eng.model.comm
    terms = sorted(eng.energies())
    loads, energy, dt, dead = [], [], [], []

    def record():
        loads.append(load_vector(eng.loads()))
        e = eng.energies()
        energy.append([e[k] for k in terms])
        dt.append(m.dt_prev)
        dead.append(m.dead_cells())

    record()
    for _ in range(int(steps)):
        if eng.step() is not None:
            break
        record()
    ex = m.contact.exchange
    held = int(len(ex.held_rows)) if ex is not None else -1
    part = comm.gather((m.nc, int((eng.info["body"] == fmesh.TOOL).sum()),
                        int(m.owned_geo.sum()), held), root=0)
    if comm.rank == 0:
        np.savez(out, loads=np.array(loads), energy=np.array(energy), dt=np.array(dt), dead=np.array(dead),
                 terms=np.array(terms), partition=np.array(part), ranks=comm.size)


if __name__ == "__main__":
    main(*sys.argv[1:])
