"""Small builders shared by the SPH tests: lattices, blocks and simple materials."""

from __future__ import annotations

import numpy as np

from cutting.material import Material


def lattice(nx, ny, dx, origin=(0.0, 0.0)):
    """Cell-centred square lattice of nx × ny points of spacing dx, (n, 2)."""
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="xy")
    return np.column_stack([(i.ravel() + 0.5) * dx + origin[0], (j.ravel() + 0.5) * dx + origin[1]])


def elastic(E=68.9e9, nu=0.33, rho=2700.0, name="test-elastic"):
    return Material(name=name, density=rho, youngs_modulus=E, poisson_ratio=nu)


def perfectly_plastic(sy=300e6, E=68.9e9, nu=0.33, rho=2700.0, Tcrit=None):
    return Material(name="test-plastic", density=rho, youngs_modulus=E, poisson_ratio=nu,
                    yield_stress=sy, hardening_coefficient=0.0, hardening_exponent=1.0,
                    luders_strain=0.0, critical_tearing=Tcrit)


ALL_STABILISATION = {
    "artificial_viscosity": {"alpha": 1.0, "beta": 2.0},
    "conservative_smoothing": {"coefficient": 0.05},
    "artificial_stress": {"epsilon": 0.3, "exponent": 4.0},
    "kernel_correction": {},
}
