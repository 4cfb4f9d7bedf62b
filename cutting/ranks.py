"""The MPI ranks a run is started with (``mpiexec -n R``), asked without starting MPI in a
serial run: MPI is only initialised (mpi4py imported) when a launcher's variables say the
process is one of several (``PMI_SIZE`` of MPICH's hydra, ``OMPI_COMM_WORLD_SIZE`` of Open
MPI, ``PMIX_SIZE`` of PMIx launchers)."""

from __future__ import annotations

import os

_SIZE_VARS = ("PMI_SIZE", "OMPI_COMM_WORLD_SIZE", "PMIX_SIZE")


def world() -> tuple[int, int]:
    """(rank, size) of ``MPI.COMM_WORLD``; (0, 1) when no launcher started several."""
    if not any(int(os.environ.get(k, "1") or "1") > 1 for k in _SIZE_VARS):
        return 0, 1
    from mpi4py import MPI

    return MPI.COMM_WORLD.rank, MPI.COMM_WORLD.size


def is_root() -> bool:
    """True on rank 0 (and in every serial run): the rank that prints and writes."""
    return world()[0] == 0


#: why a method / effect runs on one process only (the refusals under mpiexec, exit 2)
SPH_SERIAL = ("the SPH engine runs on one process only (shared memory: numba threads over one "
              "particle set, no domain decomposition): run it without mpiexec")
REMESH_SERIAL = ("remeshing runs serially only: its remesh step meshes the whole deformed body "
                 "again with gmsh on one process and transfers the state between two meshes "
                 "held whole; run FE-remesh without mpiexec")


def check_ranks(scene, method: str, *, resume: bool = False) -> None:
    """:class:`cutting.errors.SceneError` (one line, exit 2) for what does not run under
    ``mpiexec -n R``, R > 1: SPH, FE-remesh, ``--resume``; nothing in a serial run."""
    from .errors import SceneError

    if world()[1] == 1:
        return
    if method == "sph":
        raise SceneError(SPH_SERIAL, key="method")
    if method == "fem" and "remeshing" in scene.effects_for("fem"):
        raise SceneError(REMESH_SERIAL, key="fem.effects.remeshing")
    if resume:
        raise SceneError(MPI_RESUME, key="resume")


#: the refusal of ``resume`` under MPI (each rank's checkpoint holds its own partition)
MPI_RESUME = ("resume under MPI is not supported yet (each rank writes its own partition's "
              "checkpoint.rank<r>of<n>.npz): run again without --resume")


def engine_comm(engine, size: int):
    """The engine's communicator under MPI (``engine.comm``), None in a serial run; an engine
    without one under mpiexec is refused."""
    if size == 1:
        return None
    comm = getattr(engine, "comm", None)
    if comm is None:
        from .errors import SceneError

        raise SceneError(f"the {engine.method} engine runs on one process only: run it "
                         "without mpiexec", key="method")
    return comm


class Elsewhere:
    """The result folder on the ranks other than 0 under MPI (:func:`cutting.driver.drive`):
    rank 0 writes it (history, frames, summary) once, so these calls do nothing."""

    def history_row(self, values) -> None:
        pass

    def frame(self, *args, **kwargs) -> None:
        pass

    def close(self) -> None:
        pass
