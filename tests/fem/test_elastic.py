"""FE model, elastic verification: patch test, lumped mass, P-wave speed, energy, rigid rotation."""

import math

import numpy as np
import pytest

from tests.fem.helpers import al, block_model

pytestmark = pytest.mark.fem


def test_patch_linear_velocity_gives_uniform_stress():
    """Patch test on a distorted 5×4 quad mesh of [0, 1 mm]²: the linear velocity field
    ``v = A x`` (A = [[1, 0.3], [−0.2, 0.5]] 1/s) has the uniform rate of deformation
    ``d = sym A``; one elastic increment of Δt gives the uniform stress
    ``σ = λ tr(d)Δt I + 2G dΔt`` (rotated by the spin, negligible here) at every quadrature
    point to round-off, and the internal force vanishes at every interior node (the
    divergence of a uniform stress)."""
    mat = al(elastic=True)
    m = block_model(5, 4, 1e-3, 1e-3, mat, perturb=0.25, plastic=False)
    A = np.array([[1.0, 0.3], [-0.2, 0.5]])
    m.v[:] = m.x[:, :2] @ A.T
    m.inspect()
    m.eval_velocity_gradient()
    np.testing.assert_allclose(m.L[:, :, :4].reshape(-1, 4),
                               np.tile(A.ravel(), (m.nc * m.nq, 1)), rtol=0, atol=1e-12)
    dt = 1e-6
    m.update_stress(dt)
    lam, G = mat.lame_lambda, mat.shear_modulus
    d = 0.5 * (A + A.T) * dt
    from cutting.laws import rotate_stress

    tr = d[0, 0] + d[1, 1]
    s0 = (lam * tr + 2 * G * d[0, 0], lam * tr + 2 * G * d[1, 1], lam * tr, 2 * G * d[0, 1])
    exact = np.array(rotate_stress(0.0, 0.0, 0.0, 0.0, 0.0))  # zero stress rotates to zero
    exact = np.array(s0) + exact
    s = m.sig.reshape(-1, 4)
    assert np.max(np.abs(s - exact)) <= 1e-9 * np.max(np.abs(exact))
    f = m.internal_force()
    x = m.x
    inner = ((x[:, 0] > 1e-9) & (x[:, 0] < 1e-3 - 1e-9) & (x[:, 1] > 1e-9)
             & (x[:, 1] < 1e-3 - 1e-9))
    assert inner.sum() == 12
    assert np.max(np.abs(f[inner])) <= 1e-10 * np.max(np.abs(f))
    # the boundary forces balance and equal the traction resultants σ·n of the uniform stress
    np.testing.assert_allclose(f.sum(axis=0), 0.0, atol=1e-10 * np.max(np.abs(f)))
    # the right edge (n = +x) carries σxx × H: Σ f_x over its nodes (the corner terms of the
    # top and bottom edges, ±σxy h/2, cancel: boundary nodes are not perturbed)
    right = np.abs(x[:, 0] - 1e-3) < 1e-12
    assert f[right, 0].sum() == pytest.approx(exact[0] * 1e-3, rel=1e-10)


def test_lumped_mass_total_and_deletion():
    """Row-sum lumped mass of Q1 on a distorted mesh of [0, 2 mm] × [0, 1 mm]: the nodal masses
    sum to ρ × area = 2700 × 2e-6 kg/m and equal the assembled ∫ ρ N_a dA (dolfinx); after
    deleting cells the total drops by exactly their masses ρ × A_e (A_e on the reference
    configuration), and nodes left without a live cell (orphans) carry no mass."""
    from mpi4py import MPI  # noqa: F401

    # isort: split
    import ufl
    from dolfinx import fem

    mat = al(elastic=True)
    m = block_model(8, 4, 2e-3, 1e-3, mat, perturb=0.2, plastic=False)
    assert m.total_mass() == pytest.approx(mat.density * 2e-6, rel=1e-12)
    w = ufl.TestFunction(m.V)
    one = ufl.as_vector([1.0, 0.0])
    b = fem.assemble_vector(fem.form(mat.density * ufl.inner(one, w) * ufl.dx))
    b.scatter_reverse(__import__("dolfinx").la.InsertMode.add)
    mass_dolfinx = b.array.reshape(-1, 2)[:, 0]
    np.testing.assert_allclose(m.mass[m.dof_to_geo], mass_dolfinx, rtol=1e-12, atol=0)
    # delete the cell at the domain corner (0, 0) and an interior cell
    corner = int(np.flatnonzero((np.abs(m.x[:, 0]) < 1e-12) & (np.abs(m.x[:, 1]) < 1e-12))[0])
    c0 = int(np.flatnonzero(np.any(m.cells == corner, axis=1))[0])
    c1 = (c0 + 13) % m.nc
    area = m.area.copy()
    dead = [c0, c1]
    m.alive[dead] = False
    from fem import kernels

    kernels.scatter_mass(m.cells, m.cell_mass, m.alive, m.mass)
    drop = mat.density * 2e-6 - m.total_mass()
    assert drop == pytest.approx(mat.density * area[dead].sum(), rel=1e-10)
    assert m.dead_cells() == 2
    assert m.orphan_nodes() == 1  # the domain corner belonged to c0 only
    assert m.mass[corner] == 0.0


def _bar(n=40, effects=None):
    """Plane-strain strip 0 ≤ x ≤ L = 10 mm, height L/n, v_y = 0 everywhere (1D P-wave)."""
    mat = al(elastic=True)
    L = 10e-3
    m = block_model(n, 1, L, L / n, mat, plastic=False, cfl=0.5, effects=effects)
    m.prescribe(np.arange(m.nn), (1,), (0.0,))
    ends = m.nodes_where(lambda x, y: (np.abs(x) < 1e-12) | (np.abs(x - L) < 1e-12))
    m.prescribe(ends, (0,), (0.0,))
    return m, mat, L


def test_p_wave_speed():
    """Standing P wave in a plane-strain strip with fixed ends (x = 0, L) and v_y = 0:
    ``v(x, 0) = V0 sin(πx/L)`` oscillates as ``V0 sin(πx/L) cos(ωt)`` with
    ``ω = πc/L``, ``c = √((λ + 2G)/ρ)`` (c = 6.2 km/s for Al). The zero crossings of the
    mid-point velocity are π/ω apart: the measured c is within 2 % of the exact one."""
    m, mat, L = _bar()
    V0 = 1.0
    m.v[:, 0] = V0 * np.sin(np.pi * m.x[:, 0] / L)
    m.initialise()
    mid = int(np.argmin(np.abs(m.x[:, 0] - L / 2) + np.abs(m.x[:, 1])))
    c = mat.wave_speed
    period = 2 * L / c
    t_prev, v_prev, crossings = 0.0, m.v[mid, 0], []
    while m.time < 2.2 * period:
        assert m.step()
        v = m.v[mid, 0]
        if v_prev > 0 >= v or v_prev < 0 <= v:
            # v is the half-step velocity: it belongs to t − Δt/2
            tv, tp = m.time - 0.5 * m.dt_prev, t_prev
            crossings.append(tp + (tv - tp) * v_prev / (v_prev - v))
        t_prev, v_prev = m.time - 0.5 * m.dt_prev, v
    assert len(crossings) >= 3
    half = np.diff(crossings).mean()
    c_h = L / half  # π/ω = L/c
    assert c_h == pytest.approx(c, rel=0.02)


def test_energy_conserved_in_elastic_vibration():
    """Free vibration of an elastic 1 mm × 1 mm block clamped at its base (v = 0 at y = 0),
    started from the velocity field ``v = (V0 (y/H)², 0)``, V0 = 1 m/s, no viscosity: no
    external work is done, so kinetic + elastic energy keep their initial value (the initial
    kinetic energy) within 1 % over ~5 transit times of a P wave."""
    mat = al(elastic=True)
    H = 1e-3
    m = block_model(8, 8, H, H, mat, perturb=0.15, plastic=False)
    base = m.nodes_where(lambda x, y: np.abs(y) < 1e-12)
    m.prescribe(base, (0, 1), (0.0, 0.0))
    m.driven = [base]
    m.v[:, 0] = 1.0 * (m.x[:, 1] / H) ** 2
    m.initialise()
    e0 = m.energy.initial_kinetic
    assert e0 > 0
    worst = 0.0
    t_end = 5 * H / mat.wave_speed
    while m.time < t_end:
        assert m.step()
        e = m.energy.kinetic + m.energy.elastic
        worst = max(worst, abs(e - e0) / e0)
    assert m.energy.elastic > 0.05 * e0  # energy really went into strain and back
    assert abs(m.energy.external_work) < 1e-12 * e0
    assert worst < 0.01


def test_rigid_rotation_no_spurious_stress():
    """A block carrying the uniform stress σxx = 100 MPa (others 0) turned as a rigid body
    through a quarter turn in n steps: every node gets the incrementally rigid velocity
    ``v^{n+½} = (R(θ) − I)(x^n − x_c)/Δt``, R the rotation by θ = (π/2)/n. The velocity
    gradient at the mid-step configuration is then skew, ``L = (2/Δt) tan(θ/2) J`` (no rate of
    deformation), and the Hughes–Winget update turns σ by exactly θ per step: the von Mises
    norm stays at σ0 to round-off at every step and σ ends as σyy = σ0, σxx = σxy = 0."""
    from cutting.laws import von_mises

    mat = al(elastic=True)
    m = block_model(4, 4, 1e-3, 1e-3, mat, perturb=0.2, plastic=False)
    s0 = 100e6
    m.sig[:, :, 0] = s0
    q0 = von_mises(s0, 0.0, 0.0, 0.0)
    xc = np.array([0.5e-3, 0.5e-3])
    m.prescribe(np.arange(m.nn), (0, 1), (0.0, 0.0))
    m.inspect()
    n = 400
    theta = (math.pi / 2) / n
    dt = 1e-8
    R = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    worst = 0.0
    for _ in range(n):
        r = m.x[:, :2] - xc
        m.v_bc[:] = r @ (R - np.eye(2)).T / dt
        assert m.step(dt)
        s = m.sig.reshape(-1, 4)
        q = np.array([von_mises(*row) for row in s])
        worst = max(worst, float(np.max(np.abs(q - q0))) / q0)
    s = m.sig.reshape(-1, 4)
    assert worst < 1e-9
    np.testing.assert_allclose(s[:, 1], s0, rtol=1e-9)
    np.testing.assert_allclose(s[:, [0, 2, 3]], 0.0, atol=1e-9 * s0)


def test_bulk_viscosity_dissipates_what_it_takes():
    """The standing P wave of :func:`test_p_wave_speed` with the ``artificial_viscosity`` effect
    (PRONTO bulk viscosity, b1 = 0.06, b2 = 1.2): the wave decays, the viscous dissipation is
    positive, and kinetic + elastic + viscous stays at the initial kinetic energy within 1 %.
    Without the effect nothing viscous is assembled: the dissipation stays exactly 0."""
    for visc in ((0.06, 1.2), None):
        fx = {"artificial_viscosity": {"linear": visc[0], "quadratic": visc[1]}} if visc else {}
        m, mat, L = _bar(effects=fx)
        m.v[:, 0] = 1.0 * np.sin(np.pi * m.x[:, 0] / L)
        m.initialise()
        e0 = m.energy.initial_kinetic
        worst = 0.0
        while m.time < 4 * L / mat.wave_speed:
            assert m.step()
            e = m.energy
            worst = max(worst, abs(e.kinetic + e.elastic + e.viscous - e0) / e0)
        if visc is None:
            assert m.energy.viscous == 0.0
        else:
            assert m.energy.viscous > 0.01 * e0
            assert worst < 0.01
