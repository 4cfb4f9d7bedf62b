"""fem — explicit element-deletion FE model in dolfinx for the cutting scene.

Behind an import wall: importing ``fem`` does not import dolfinx; the modules that need it
import it themselves (``from mpi4py import MPI`` first: the dolfinx wheel needs libmpi loaded).

Modules:

- :mod:`fem.kernels` — the numba phases of a step (stress update with the laws of
  :mod:`cutting.laws`, distortion check, CFL step, contact, central differences); no dolfinx;
- :mod:`fem.fused` — the step's fused pass over the cells (velocity gradient → stress update →
  internal force from the geometry directly; numba, no dolfinx);
- :mod:`fem.mesh` — gmsh meshes of the scene (graded zones shared with SPH, tagged boundaries),
  converted with ``dolfinx.io.gmsh``;
- :mod:`fem.model` — :class:`~fem.model.ExplicitModel`: spaces, the one compiled force form
  and the velocity-gradient ``fem.Expression`` (:mod:`fem.forms`, the reference path), state
  and :meth:`~fem.model.ExplicitModel.step`;
- :mod:`fem.run` — ``run(scene, out, *, resume=False, progress=True)``, the engine entry point
  used by ``cutbench run SCENE --method fem``.

Element: bilinear quadrilaterals with the mean-dilatation (B-bar) treatment of the volumetric
strain rate and full 2×2 Gauss integration of the deviatoric part — free of volumetric locking
in isochoric plastic flow and free of hourglass modes; row-sum lumped mass (positive for Q1).
"""
