"""FE model: volumetric locking in plastic flow, penalty contact with friction, distortion."""

import math

import numpy as np
import pytest

from tests.fem.helpers import al, block_model, limit_load_ratio, platen_compression, smooth_ramp

pytestmark = pytest.mark.fem

SY = 300e6


def _compression(bbar, *, n=8, strain=0.015):
    """Mean top pressure over the last 20 % of a slow plane-strain compression (see below),
    divided by 2σ_y/√3; the pressure is the top reaction over the current mean width (area /
    height of the deformed block)."""
    mat = al(yield_stress=SY, hardening_coefficient=0.0, luders_strain=0.0, poisson_ratio=0.49,
             critical_tearing=None)
    H = 1e-3
    m = block_model(n, n, H, H, mat, perturb=0.2, seed=3, bbar=bbar, cfl=0.5)
    bottom, top, V0 = platen_compression(m, mat, H)
    t_end = strain * H / V0 / 0.85
    return limit_load_ratio(m, top, V0, t_end, SY), m


def test_plane_strain_limit_load_without_locking():
    """Locking test. A 1 mm square block of perfectly plastic (σ_y = 300 MPa, A = 0) and nearly
    incompressible (ν = 0.49) material on a distorted 8×8 quad mesh, plane strain; bottom
    stuck (v = 0), top pressed down by a frictionless platen (v_y prescribed, slow smooth ramp,
    ≈ 1.5 % compression), sides free.

    Exact limit load: the uniform stress σyy = −2σ_y/√3 (σxx = σxy = 0, σzz = ½σyy) is
    statically admissible and at yield, and the rigid-block mechanism sliding along the
    diagonal dissipates exactly the same power, so P = (2σ_y/√3) × width (the current mean
    width). The B-bar (mean-dilatation) element gets it within 3 %; the same element with
    full 2×2 integration of the volumetric part locks (the bottom constraint makes the flow
    non-uniform) and overshoots by far more than 3 %: the test can tell."""
    ratio, m = _compression(True)
    assert ratio == pytest.approx(1.0, abs=0.03)
    assert m.eqps.max() > 0.005  # it really flowed
    locked, _ = _compression(False)
    assert locked > 1.10


def _rigid_face_block(mu, tool_rake=0.0):
    """A 1 mm × 1 mm elastic block just left of the vertical rake face (x = 0) of a rigid
    tool, 6×6 quads, y ∈ [0.5, 1.5] mm."""
    from cutting.tool import Tool
    from fem.model import Contact

    tool = Tool(rake=tool_rake, height=3e-3, length=2e-3)
    mat = al(elastic=True)
    gap = 1e-6
    m = block_model(6, 6, 1e-3, 1e-3, mat, origin=(-1e-3 - gap, 0.5e-3), plastic=False,
                    friction=mu)
    k = mat.p_wave_modulus
    m.set_contact(Contact("rigid", np.arange(m.nc), geometry=tool.geometry(), stiffness=k))
    left = m.nodes_where(lambda x, y: np.abs(x + 1e-3 + gap) < 1e-12)
    return m, mat, left


def test_contact_block_carries_the_load():
    """A block pushed against the rigid tool face by its left edge (prescribed
    v_x = 0.3 sin²(πt/T) m/s, T = 20 µs, then at rest: 3 µm of travel, a press of ≈ 2 µm past
    the 1 µm gap, 0.2 % strain): averaged over a window of many elastic periods (momentum
    balance), the force the face takes equals the force put in at the left edge within 1 %, it
    is of the plane-strain size E/(1−ν²) ε × 1 mm within 10 %, and the penetration (the penalty
    spring's compliance, k = ρc² per node) stays below 15 % of the press."""
    m, mat, left = _rigid_face_block(0.0)
    m.prescribe(left, (0, 1), (0.0, 0.0))
    m.driven = [left]
    m.initialise()
    T = 2e-5
    x_left0 = m.x[left, 0].mean()
    F_tool, F_in, pen = [], [], 0.0
    while m.time < 3 * T:
        s = m.time / T
        m.v_bc[left, 0] = 0.3 * (math.sin(math.pi * s) ** 2 if s < 1.0 else 0.0)
        assert m.step()
        if m.time > 1.2 * T:
            F_tool.append(m.loads_f[:, 0].sum())
            F_in.append(m.reaction[left, 0].sum())
            d, _ = __import__("cutting.tool", fromlist=["Tool"]).Tool(
                rake=0.0, height=3e-3, length=2e-3).sdf(m.x[:, :2])
            pen = max(pen, float(-d.min()))
    press = m.x[left, 0].mean() - x_left0 - 1e-6
    Ft, Fi = np.mean(F_tool), np.mean(F_in)
    assert Ft > 0
    assert Ft == pytest.approx(Fi, rel=0.01)
    E_ps = mat.youngs_modulus / (1 - mat.poisson_ratio ** 2)
    assert Ft == pytest.approx(E_ps * press / 1e-3 * 1e-3, rel=0.10)
    assert pen < 0.15 * press  # the penalty spring k = ρc² per node: compliance ≈ F_node/k


def test_sliding_friction_ratio():
    """Coulomb friction, μ = 0.5: the block is pressed on the face (as above) and then dragged
    up along it at 0.5 m/s by its left edge; once every contact node slips, the tangential
    force on the tool over the normal force is μ within 5 % (and points along the sliding)."""
    mu = 0.5
    m, mat, left = _rigid_face_block(mu)
    m.prescribe(left, (0, 1), (0.0, 0.0))
    m.initialise()
    T = 2e-5
    ratios = []
    while m.time < 4 * T:
        s = m.time / T
        m.v_bc[left, 0] = 0.3 * (math.sin(math.pi * s) ** 2 if s < 1.0 else 0.0)
        m.v_bc[left, 1] = 0.5 * smooth_ramp(max(s - 1.0, 0.0), 1.0)
        assert m.step()
        if m.time > 2.5 * T:
            fn = m.loads_f[:, 0].sum()
            ft = m.loads_f[:, 1].sum()
            ratios.append(ft / fn)
    r = float(np.mean(ratios))
    assert r == pytest.approx(mu, rel=0.05)


def test_forced_inversion_is_recorded():
    """An interior node of an elastic 3×3 block driven straight down at 2 km/s: the cells around
    it turn inside out within a few steps. The step returns False, the record names a cell
    holding that node, with a non-positive corner Jacobian and its centroid, and every field of
    the state is still finite (the inverted geometry is never assembled)."""
    mat = al(elastic=True)
    m = block_model(3, 3, 1e-3, 1e-3, mat, plastic=False)
    node = int(np.argmin(np.hypot(m.x[:, 0] - 1e-3 / 3, m.x[:, 1] - 2e-3 / 3)))
    m.prescribe(np.array([node]), (0, 1), (0.0, -2000.0))
    m.initialise()
    for _ in range(1000):
        if not m.step():
            break
    d = m.distortion
    assert d is not None
    assert np.any(m.cells[d.cell] == node)
    assert d.det <= 0.0
    assert all(np.isfinite(d.centroid)) and np.all(np.isfinite(d.jacobian))
    for arr in (m.x, m.v, m.sig, m.f_int):
        assert np.all(np.isfinite(arr))
