r"""The ``crack`` separation model of SPH tearing: a crack along the cut line (:mod:`sph.tearing`).

Problem: a 20 × 16 square lattice (spacing Δ = 0.1 mm, h = 1.3 Δ, V = Δ², one body) centred on
the cut line y = 0, so the rows at ±Δ/2 are the ``cut_line`` locus; every locus particle is
parted (the crack open along the whole block), side = sign(y). The kernels are called directly.

(a) Kinematics: the upper half slides rigidly over the lower one, v = (U, 0) for y > 0, 0 below.
    Across an open crack no pair links the halves, each half moves rigidly, and the
    Bonet–Lok-corrected velocity gradient of a constant field is zero: L = 0 at every particle,
    to round-off. With the crack closed (nothing parted) the particles by the line see the jump:
    |L_xy| ≈ U/Δ there.
(b) Tractions: the force the lower half exerts on the upper one, ``F = Σ_{i up} f_i`` (the
    pairs inside a half cancel), under a uniform stress in the whole block:
    * pure shear σxy = τ: the open crack transmits nothing, F = 0 to round-off (no pressure,
      and no pair across carries stress; the pairs inside the half cancel); the closed block
      transmits the traction, F_x ≈ −τ L;
    * uniaxial tension σyy = +s: F = 0 to round-off (no tension across the faces); closed:
      F_y ≈ −s L;
    * hydrostatic pressure σ = −p I: the faces press on each other, F_y = p L to the lattice
      quadrature of the kernel (the half-space integral of ∇W gives ½, two pressures
      ½ each: a continuum traction of p over the length L), within 2 %, the same as the
      bonded block's F_y (the pressure is transmitted either way).
    L is the block's width (20 Δ); the far rows are outside the support, so F is the interface
    traction alone.
(c) Criterion: T integrates as for the ``points`` law (uniaxial tension: dT = Δε̄p); a particle
    with T ≥ T_crit within the parting zone of the tool parts, keeps its stress, releases no
    energy and joins the side it is on; one outside the zone does not part.
"""

import numpy as np
import pytest

from cutting.laws import material_row
from cutting.tool import Tool
from sph import physics as ph
from sph.neighbors import NeighbourList
from sph.tearing import tearing_failure
from tests.sph.helpers import lattice, perfectly_plastic

DX = 1e-4
NX, NY = 20, 16
U = 3.0


def _block(parted_all=True):
    x = lattice(NX, NY, DX, origin=(0.0, -NY / 2 * DX))
    n = len(x)
    h = np.full(n, 1.3 * DX)
    nl = NeighbourList(n, skin=0.1 * DX)
    nl.build(x, h, np.zeros(n, np.int32))
    side = np.where(x[:, 1] > 0, 1, -1).astype(np.int8)
    locus = np.abs(x[:, 1]) < DX
    parted = (locus & parted_all).astype(np.uint8)
    return x, h, nl, side, parted


def _gradient(x, h, nl, side, parted, v):
    n = len(x)
    L = np.zeros((n, 4))
    C = np.zeros((n, 4))
    pcn = np.zeros(n, np.int32)
    vol = np.full(n, DX * DX)
    ph.velocity_gradient(x, v, vol, h, nl.nbr, nl.nn, L, C, None, nl.pj, nl.pn, nl.pF, None,
                         ph.kernel_scales(h), side, parted, pcn)
    return L, C, pcn, vol


def test_open_crack_lets_the_halves_slide_rigidly():
    x, h, nl, side, parted = _block()
    v = np.where(x[:, 1:2] > 0, [[U, 0.0]], [[0.0, 0.0]])
    L, _, pcn, _ = _gradient(x, h, nl, side, parted, v)
    assert pcn.sum() > 0 and np.all(pcn[np.abs(x[:, 1]) > 3 * DX] == 0)
    assert np.max(np.abs(L)) < 1e-9 * U / DX
    # closed: the particles by the line see the jump of U over about a spacing
    Lc, _, pcc, _ = _gradient(x, h, nl, side, np.zeros_like(parted), v)
    assert pcc.sum() == 0
    near = (np.abs(x[:, 1]) < DX) & (x[:, 0] > 4 * DX) & (x[:, 0] < (NX - 4) * DX)
    assert np.all(np.abs(Lc[near, 1]) > 0.2 * U / DX)


def _traction(sig_row, parted_all):
    """Σ_{i up} f_i under a uniform stress (kernel correction on, no numerical terms)."""
    x, h, nl, side, parted = _block(parted_all)
    n = len(x)
    v = np.zeros((n, 2))
    _, C, pcn, vol = _gradient(x, h, nl, side, parted, v)
    sig = np.tile(np.asarray(sig_row, float), (n, 1))
    A = np.zeros((n, 4))
    ph.stress_matrix(sig, np.ones(n), C, A, None, 0.0)
    f = np.zeros((n, 2))
    ph.internal_force(x, v, vol, vol, np.ones(n), h, np.ones(n), A, nl.pj, nl.pn, nl.pF, None,
                      f, None, None, None, 1.0, 1.0 / 1.3, np.zeros(n), 0.0, pcn, sig)
    up = x[:, 1] > 0
    return f[up].sum(0), f.sum(0)


W = NX * DX  # the interface length


@pytest.mark.parametrize("open_", [True, False])
def test_shear_and_tension_are_not_transmitted_across_an_open_crack(open_):
    tau = s = 100e6
    Fs, tot_s = _traction([0.0, 0.0, 0.0, tau], open_)
    Ft, tot_t = _traction([0.0, s, 0.0, 0.0], open_)
    for tot in (tot_s, tot_t):  # equal and opposite pair forces: no net force on the block
        assert np.all(np.abs(tot) < 1e-9 * tau * W)
    if open_:
        # nothing crosses: the sum is the intra-half pairs' cancellation, round-off
        assert np.all(np.abs(Fs) < 1e-12 * tau * W) and np.all(np.abs(Ft) < 1e-12 * s * W)
    else:
        # bonded: the traction σ·n of the upper half's face (n = −y): −τ L along x, −s L along y
        assert Fs[0] == pytest.approx(-tau * W, rel=0.05)
        assert Ft[1] == pytest.approx(-s * W, rel=0.05)


def test_pressure_is_transmitted_across_an_open_crack():
    p = 200e6
    F_open, tot = _traction([-p, -p, -p, 0.0], True)
    F_closed, _ = _traction([-p, -p, -p, 0.0], False)
    assert np.all(np.abs(tot) < 1e-9 * p * W)
    assert abs(F_open[0]) < 1e-9 * p * W
    assert F_open[1] == pytest.approx(p * W, rel=0.02)
    assert F_closed[1] == pytest.approx(p * W, rel=0.05)


def test_a_torn_particle_parts_only_near_the_tool_and_keeps_its_stress():
    """(c): a block of Δ = 0.1 mm under σxx = 300 MPa, T just below T_crit = 0.5, Δε̄p = 0.01;
    the tool's tip at the origin (rake 30°): the particles within 1 Δ of its outline part."""
    x = lattice(14, 8, DX, origin=(-14 * DX, -4 * DX))
    n = len(x)
    h = np.full(n, 1.3 * DX)
    nl = NeighbourList(n, skin=0.1 * DX)
    nl.build(x, h, np.zeros(n, np.int32))
    mats = material_row(perfectly_plastic(Tcrit=0.5)).reshape(1, -1)
    rho = np.full(n, mats[0, 0])
    sig = np.tile([300e6, 0.0, 0.0, 0.0], (n, 1))
    T = np.full(n, 0.5 - 0.5 * 0.01)
    failed = np.zeros(n, np.uint8)
    parted = np.zeros(n, np.uint8)
    side = np.where(x[:, 1] > 0, 1, -1).astype(np.int8)
    side0 = side.copy()
    active = (np.abs(x[:, 1]) < DX).astype(np.uint8)
    other_w = np.zeros(n)
    tool = Tool(rake=np.radians(30.0), clearance=np.radians(5.0), edge_radius=0.0,
                height=1e-3, length=1e-3).geometry()
    zone = 1.0 * DX
    tearing_failure(x, h, rho * DX * DX / rho, rho * DX * DX, rho, sig, nl.nbr, nl.nn,
                    np.full(n, 0.01), T, failed, active, np.zeros(n, np.int32), mats, other_w,
                    False, None, parted, tool, zone, side)
    from cutting.tool import signed_distance
    d = np.array([signed_distance(tool, *p)[0] for p in x])
    torn = active.astype(bool)
    np.testing.assert_allclose(T[torn], 0.5 + 0.5 * 0.01, rtol=1e-12)  # dT = Δε̄p
    assert np.array_equal(parted.astype(bool), torn & (d < zone))
    assert parted.sum() >= 2  # the locus particles at the tip
    assert not failed.any() and np.all(other_w == 0.0)
    assert np.all(sig == [300e6, 0.0, 0.0, 0.0])
    assert np.array_equal(side, side0)  # on their own side of y = 0 here


def test_crack_is_a_separation_model_of_both_methods():
    """``[separation] model = "crack"``: SPH builds the parting zone (``zone`` fine spacings)
    and the cut-line locus; FE runs the parting row's death (its locus is cut_line's); the
    summary line names band and zone; an unknown zone value is one SceneError naming the key."""
    from cutting import scene as sc
    from cutting.errors import SceneError
    from cutting.separation import locus
    from sph.builder import crack_zone
    s = sc.load("baseline", ['separation={model = "crack", zone = 1.5}'])
    s.check_method("sph")
    s.check_method("fem")
    assert crack_zone(s) == pytest.approx(1.5 * s.fine_spacing)
    assert crack_zone(sc.load("baseline", ['separation.model="cut_line"'])) is None
    sep = s.separation_for("sph")
    assert sep.describe() == "crack (band 1, zone 1.5 spacing)"
    y = np.array([-1.5, -0.5, 0.5, 1.5]) * s.fine_spacing
    assert locus(y, s.fine_spacing, sep).tolist() == [False, True, True, False]
    with pytest.raises(SceneError) as e:
        sc.load("baseline", ['separation={model = "crack", zone = 0}'])
    assert e.value.key == "separation.zone"


@pytest.mark.parametrize("extra", ['effects.failure={stress = "kernel_average"}'])
def test_crack_refuses_the_passes_that_would_read_across_it(extra):
    """The kernel-averaged tearing stress reads every neighbour, the pairs across the open
    crack too: with ``crack`` it is refused, one SceneError naming the separation key; with
    ``cut_line`` it is accepted. (Particle shifting leaves those pairs out and is accepted:
    :func:`test_shifting_sees_the_open_crack_as_a_free_surface`.)"""
    from cutting import scene as sc
    from cutting.errors import SceneError
    with pytest.raises(SceneError, match="crack") as e:
        sc.load("baseline", [extra]).check_method("sph")
    assert e.value.key == "separation.model"
    sc.load("baseline", [extra, 'separation.model="cut_line"']).check_method("sph")


def test_shifting_sees_the_open_crack_as_a_free_surface():
    """Problem: a square lattice (spacing Δ, h = 1.3 Δ, 12 × 12 particles, unit density and
    mass Δ²) split at y = 0 into the sides −1 / +1, every particle parted (the open crack of
    separation ``crack``). The shifting's Shepard sum (:func:`sph.shifting.surface_pass`) reads
    the step's pair geometry (:func:`sph.physics.velocity_gradient`), which leaves the pairs
    across the crack out: the rows either side of the crack then have the Shepard sum of the
    lattice's outer rows (top and bottom faces, the same free-surface sum by symmetry) to
    1e-12, below the shifting's surface threshold, and their ∇S points away from the crack
    (into their side); with no crack those rows are bulk (S of the interior rows, 1e-12)."""
    from sph.physics import kernel_scales, velocity_gradient
    from sph.shifting import surface_pass

    m = 12
    d = 1.0
    g = (np.arange(m) - (m - 1) / 2) * d
    X, Y = np.meshgrid(g, g)
    x = np.column_stack([X.ravel(), Y.ravel()])
    n = len(x)
    h = np.full(n, 1.3 * d)
    mass = np.full(n, d * d)
    rho = np.ones(n)
    r = np.sqrt(((x[:, None, :] - x[None, :, :]) ** 2).sum(-1))
    cap = 40
    nbr = np.zeros((n, cap), np.int64)
    nn = np.zeros(n, np.int64)
    for i in range(n):
        js = np.flatnonzero((r[i] < 2.9 * d) & (np.arange(n) != i))  # a skin beyond 2h
        nn[i] = len(js)
        nbr[i, :len(js)] = js
    side = np.where(x[:, 1] > 0, 1, -1).astype(np.int8)
    parted = np.ones(n, np.uint8)
    col = np.abs(x[:, 0]) < 2.0 * d  # away from the left and right faces
    lo, hi = np.isclose(x[:, 1], -0.5 * d), np.isclose(x[:, 1], 0.5 * d)
    top = np.isclose(x[:, 1], g[-1])
    mid = np.isclose(np.abs(x[:, 1]), 2.5 * d)

    def shepard(crack):
        pj = np.zeros((n, cap), np.int64)
        pn = np.zeros(n, np.int64)
        pF = np.zeros((n, cap))
        pW = np.zeros((n, cap))
        velocity_gradient(x, np.zeros((n, 2)), mass / rho, h, nbr, nn, np.zeros((n, 4)), None,
                          None, pj, pn, pF, pW, kernel_scales(h),
                          side if crack else None, parted if crack else None,
                          np.zeros(n, np.int64) if crack else None)
        S, nrm, uni = np.zeros(n), np.zeros((n, 2)), np.zeros(n, np.uint8)
        surface_pass(x, h, mass / rho, pj, pn, pF, pW, S, nrm, uni)
        return S, nrm

    S, nrm = shepard(True)
    face = S[col & top]
    assert np.allclose(S[col & hi], face, rtol=0, atol=1e-12)
    assert np.allclose(S[col & lo], face, rtol=0, atol=1e-12)
    assert face.max() < 0.95  # below the shifting's surface threshold
    assert np.all(nrm[col & hi, 1] > 0.99) and np.all(nrm[col & lo, 1] < -0.99)
    S, _ = shepard(False)
    assert np.allclose(S[col & hi], S[col & mid].mean(), rtol=0, atol=1e-12)
