r"""SPH tearing from the kernel-averaged stress (:func:`sph.tearing.tearing_failure`).

Problem: a 14 × 14 square lattice (spacing Δ = 0.1 mm, h = 1.3 Δ, V = Δ², one body) with the
real :class:`~sph.neighbors.NeighbourList`, a perfectly plastic material (m = 4), the same
plastic increment Δε̄p = 0.01 on every particle, and the pass called directly. "Interior": the
particles farther than 3Δ from the edges (full kernel support).

(a) Odd–even pressure mode under compression: σxx = σyy = σzz = −200 MPa ± 500 MPa
    (checkerboard, + on even i + j) and σxy = 100 MPa. The raw stress of a + particle is
    σm = +300 MPa, σ_max = 400 MPa: a point-wise criterion gives dT = (8/3)^4 Δε̄p > 0. The
    cubic spline at h = 1.3 Δ averages the checkerboard to 5e-4 of its amplitude, so σ̄ has
    σm ≈ −200 MPa, σ_max ≈ −100 MPa < 0: the smoothed pass accumulates no tearing, T stays 0;
    with ``smooth`` off (the failure effect's ``stress = "particle"``) the + particles get
    exactly (8/3)^4 Δε̄p.
(b) Uniform uniaxial tension σxx = 300 MPa (σ_max = σ, σm = σ/3: integrand 1): the Shepard
    mean of a uniform field is the field, so dT = Δε̄p to 1e-12 in the interior.
(c) Failure: T starts just below T_crit = 0.5 under (b); the step takes it past T_crit, every
    interior particle fails now: stress 0 (tension: no pressure is kept) and the whole elastic
    energy ``e(σ) V`` booked in ``other_w``; where ``active`` is 0 (half the block) nothing is
    integrated or failed.
"""

import numpy as np
import pytest

from cutting.laws import M_G, M_LAM, elastic_energy_density, material_row, tearing_increment
from sph.neighbors import NeighbourList
from sph.tearing import tearing_failure
from tests.sph.helpers import lattice, perfectly_plastic

DX = 1e-4
N1 = 14
DEQ = 0.01


def _block(sig, T0=0.0, active=None, smooth=True):
    x = lattice(N1, N1, DX)
    n = len(x)
    h = np.full(n, 1.3 * DX)
    nl = NeighbourList(n, skin=0.3 * h.min())
    nl.build(x, h, np.zeros(n, np.int32))
    mats = material_row(perfectly_plastic(Tcrit=0.5)).reshape(1, -1)
    rho = np.full(n, mats[0, 0])
    mass = rho * DX * DX
    vol = mass / rho
    s = np.array(sig(x), float)
    T = np.full(n, T0)
    failed = np.zeros(n, np.uint8)
    other_w = np.zeros(n)
    tearing_failure(x, h, vol, mass, rho, s, nl.nbr, nl.nn, np.full(n, DEQ), T, failed, active,
                    np.zeros(n, np.int32), mats, other_w, smooth)
    interior = np.all((x > 3 * DX) & (x < (N1 - 3) * DX), axis=1)
    return x, s, T, failed, other_w, interior, mats, vol


def _checker(x):
    c = np.where((np.round(x[:, 0] / DX - 0.5) + np.round(x[:, 1] / DX - 0.5)) % 2 == 0, 1, -1)
    p = -200e6 + 500e6 * c
    return np.column_stack([p, p, p, np.full(len(x), 100e6)]), c


def test_odd_even_mode_under_compression_does_not_tear():
    sig0, c = _checker(lattice(N1, N1, DX))
    _, _, T, failed, _, interior, _, _ = _block(lambda x: _checker(x)[0])
    # the raw stress would tear the tensile (+) particles: the test is sensitive
    raw = np.array([tearing_increment(*row, DEQ, 4.0) for row in sig0])
    assert np.all(raw[c > 0] > 0.0) and np.all(raw[c > 0] == pytest.approx((8 / 3) ** 4 * DEQ))
    assert np.all(T[interior] == 0.0)
    assert not failed.any()
    # the 'particle' choice of the failure effect reads the raw stress: the same block tears
    _, _, Tp, _, _, interior, _, _ = _block(lambda x: _checker(x)[0], smooth=False)
    np.testing.assert_allclose(Tp[interior & (c > 0)], (8 / 3) ** 4 * DEQ, rtol=1e-12)
    assert np.all(Tp[c < 0] == 0.0)


def test_uniaxial_tension_gives_dT_equal_deq():
    _, _, T, failed, _, interior, _, _ = _block(
        lambda x: np.tile([300e6, 0.0, 0.0, 0.0], (len(x), 1)))
    assert interior.sum() > 30
    np.testing.assert_allclose(T[interior], DEQ, rtol=1e-12, atol=0)
    assert not failed.any()


def test_failure_now_books_released_energy_and_respects_the_mask():
    n = N1 * N1
    active = np.ones(n, np.uint8)
    active[: n // 2] = 0
    _, s, T, failed, ow, interior, mats, vol = _block(
        lambda x: np.tile([300e6, 0.0, 0.0, 0.0], (len(x), 1)), T0=0.495, active=active)
    on = active == 1
    assert np.all(T[~on] == 0.495) and not failed[~on].any()
    assert np.all(s[~on, 0] == 300e6) and np.all(ow[~on] == 0.0)
    assert np.all(failed[on & interior] == 1)
    assert np.all(s[on & interior] == 0.0)
    e = elastic_energy_density(300e6, 0.0, 0.0, 0.0, mats[0, M_LAM], mats[0, M_G])
    np.testing.assert_allclose(ow[on & interior], e * vol[on & interior], rtol=1e-12)
