"""sph — updated-Lagrangian solid SPH engine (numba) for the cutting scene.

Reads a :class:`cutting.Scene`; never imports ``fem``. The engine itself is the subject of the
SPH issue; this package holds it as it is built.
"""
