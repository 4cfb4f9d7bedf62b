"""sph — updated-Lagrangian solid SPH engine (numba) for the cutting scene.

Reads a :class:`cutting.Scene`; never imports ``fem``.

* :mod:`sph.smoothing_kernel` — the cubic-spline smoothing kernel (2D, support 2h, symmetrised h);
* :mod:`sph.neighbors` — cell-linked-list search into fixed-capacity buffers (overflow → regrow);
* :mod:`sph.physics` — the compiled phases of the step (velocity gradient, stress update with the
  laws of :mod:`cutting.laws`, forces, smoothing, leapfrog halves);
* :mod:`sph.effects` — the effect table: per effect, the arrays, parameters, phases,
  checkpoint and energy terms (:mod:`cutting.effect_table`);
* :mod:`sph.engine` — the generic engine: :class:`~sph.engine.Body` sets of particles and the
  :class:`~sph.engine.Simulation` derived from the effect table for a scene's effects;
* :mod:`sph.builder` — the orthogonal-cutting set-up from a scene;
* :mod:`sph.run` — ``run(scene, out, *, resume=False, progress=True)``: the result folder.
"""
