r"""Kernel verification on a square lattice (spacing Δx, h = 1.3 Δx, V_j = Δx²).

1. Normalisation: the Shepard sum ``Σ_j V_j W(|x_i − x_j|, h) = 1`` for interior particles
   (exact for the continuous kernel; the lattice quadrature error of the cubic spline at
   h/Δx = 1.3 is below 1e-3), and falls to ≈ 1/2 on a straight free edge.
2. Gradient of a linear field ``v(x) = G x`` (G an arbitrary constant 2×2 matrix): the SPH
   velocity gradient ``L_i = Σ_j V_j (v_j − v_i) ⊗ ∇W_ij`` is ``b G`` at interior particles:
   the lattice's 90° symmetry makes ``Σ_j V_j (x_j − x_i) ⊗ ∇W_ij = b I`` isotropic, with b the
   lattice quadrature of the kernel's first moment (b = 0.9895 at h/Δx = 1.3, i.e. 1 % low), the
   same for every interior particle; at the edges L is wrong by tens of percent; with the
   Bonet–Lok correction ``C_i = B_i^{-T}`` it equals G to round-off everywhere.
"""

import numpy as np

from sph import physics as ph
from sph.neighbors import NeighbourList
from tests.sph.helpers import lattice

G = np.array([[0.3, -1.2], [0.7, 0.45]])


def setup(nx=16, ny=12, dx=1e-3, jitter=0.0):
    x = lattice(nx, ny, dx)
    rng = np.random.default_rng(1)
    x = x + jitter * dx * rng.uniform(-1, 1, x.shape)
    h = np.full(len(x), 1.3 * dx)
    nl = NeighbourList(len(x), skin=0.1 * dx)
    nl.build(x, h, np.zeros(len(x), np.int32))
    mass = np.full(len(x), dx * dx)
    rho = np.ones(len(x))
    v = x @ G.T
    interior = ((x[:, 0] > 3 * dx) & (x[:, 0] < (nx - 3) * dx)
                & (x[:, 1] > 3 * dx) & (x[:, 1] < (ny - 3) * dx))
    return x, v, mass, rho, h, nl, interior


def grad(x, v, mass, rho, h, nl, corrected):
    n = len(x)
    L = np.zeros((n, 4))
    C = np.zeros((n, 4)) if corrected else None
    S = np.zeros(n)
    ph.velocity_gradient(x, v, mass / rho, h, nl.nbr, nl.nn, L, C, S, nl.pj, nl.pn, nl.pF, nl.pW,
                         ph.kernel_scales(h))
    return L.reshape(n, 2, 2), S


def test_normalisation_interior_and_edge():
    x, v, mass, rho, h, nl, interior = setup()
    _, S = grad(x, v, mass, rho, h, nl, False)
    assert np.max(np.abs(S[interior] - 1.0)) < 1e-3
    edge = (x[:, 1] < 1e-3) & interior.__invert__() & (x[:, 0] > 4e-3) & (x[:, 0] < 12e-3)
    assert np.all((S[edge] > 0.5) & (S[edge] < 0.85))  # one-sided support at the free edge


def test_linear_gradient_uncorrected_interior_only():
    x, v, mass, rho, h, nl, interior = setup()
    L, _ = grad(x, v, mass, rho, h, nl, False)
    b = L[interior] / G  # element-wise: the same scalar b everywhere in the interior
    assert np.ptp(b) < 1e-12
    assert abs(b.mean() - 1.0) < 0.02
    err = np.abs(L - G).max(axis=(1, 2)) / np.abs(G).max()
    assert err[~interior].max() > 0.1  # the deficient edge: why the correction exists


def test_linear_gradient_corrected_everywhere():
    for jitter in (0.0, 0.2):  # also on a disordered set of points
        x, v, mass, rho, h, nl, interior = setup(jitter=jitter)
        L, _ = grad(x, v, mass, rho, h, nl, True)
        err = np.abs(L - G).max(axis=(1, 2)) / np.abs(G).max()
        assert err.max() < 1e-10
