r"""FE contact: stick and slip of a block under known loads on a rigid tool face.

The rigid tool has rake 0 and clearance 0, so its clearance face is the plane y = 0 for
0 < x < 2 mm with the tool above (outward normal −y). Under it sits a free elastic block,
1 mm × 0.5 mm, x ∈ [0.5, 1.5] mm, 8 × 4 Q1 cells, ν = 0, its top face 1 nm below the tool;
penalty k = contact_stiffness = λ + 2G, Coulomb μ = 0.3. Known loads act as nodal body forces
(lumped-mass shares, added to the model's contact force vector, its only external-force slot):
N = 2e4 N/m up (smooth ramp over 3 µs), then Q along +x ramped in over the next 3 µs and held;
loads are averaged over 7–12 µs.

1. Stick, Q = μN/2: every top-face node sticks — its tangential displacement since the pull
   began is exactly the elastic spring displacement −Δf_t/k (to 1e-6) and stays below its
   Coulomb range μ g (g its penetration; no slip); the tangential force on the tool equals Q
   and k Σ Δu = Q (within 1 %).
2. Slip, Q = 2μN: every top-face node slides, the tangential force on the tool is μ times the
   normal one at every sample (to 1e-9), its mean is μN (within 1 %), and the block slides by
   far more than its elastic range (> 100 μ g).

Checks and tolerances: tests/stick_slip.py (1 % on the means: the undamped block rings on its
contact springs, and a 5 µs time average equals the load up to the change of the block's
momentum over the window, seen ≤ 1e-4 of the load). μ = 0.3, not the report's 0.5: at μ = 0.5
this free block's steady sliding is dynamically unstable — the sliding force μ k g couples the
tangential to the normal motion (a non-symmetric stiffness: flutter, the friction-induced
instability of sliding elastic bodies, Adams 1995; Martins et al. 1995); its rocking grows over
~4 µs of sliding until nodes lose contact, at the same physical time with a 2.5× smaller step,
so it is the dynamics of the discrete system, not the integrator. ν = 0 for the reason given in
tests/verification/test_sph_contact.py (no Poisson preload of the edges).
"""

import numpy as np
import pytest

from tests.fem.helpers import al, block_model, smooth_ramp
from tests.stick_slip import assert_slides, assert_sticks

pytestmark = pytest.mark.fem


def pulled_block(q_over_muN, mu=0.3, N=2e4, T=(3e-6, 6e-6, 7e-6, 12e-6)):
    """(loads on the tool per sample, Δu of the top nodes per sample, their Δf_t at the end,
    their penetration per sample, k)."""
    from cutting.contact import contact_stiffness
    from cutting.results import tool_loads
    from cutting.tool import Tool
    from fem.model import Contact

    tool = Tool(rake=0.0, clearance=0.0, height=2e-3, length=2e-3)
    mat = al(elastic=True, poisson_ratio=0.0)
    gap = 1e-9
    m = block_model(8, 4, 1e-3, 0.5e-3, mat, origin=(0.5e-3, -0.5e-3 - gap), plastic=False,
                    friction=mu)
    k = contact_stiffness(mat, None, 1.0)
    m.set_contact(Contact("rigid", np.arange(m.nc), geometry=tool.geometry(), stiffness=k))
    share = m.mass / m.mass.sum()
    fext = np.zeros((m.nn, 2))
    contact_only = m.contact_forces

    def with_load(dt):
        out = contact_only(dt)
        m.f_c += fext
        return out

    m.contact_forces = with_load
    top = m.nodes_where(lambda x, y: np.abs(y + gap) < 1e-12)
    m.initialise()
    loads, du, pen = [], [], []
    x0 = ft0 = None
    while m.time < T[3]:
        fext[:, 1] = N * share * smooth_ramp(m.time, T[0])
        fext[:, 0] = q_over_muN * mu * N * share * smooth_ramp(max(m.time - T[0], 0.0),
                                                               T[1] - T[0])
        assert m.step()
        if x0 is None and m.time >= T[0]:
            x0, ft0 = m.x[top, 0].copy(), m.ft[top, 0].copy()
        if m.time > T[2]:
            loads.append(tool_loads(m.loads_pts, m.loads_f))
            du.append(m.x[top, 0] - x0)
            pen.append(-tool.sdf(m.x[top, :2])[0])
    return np.array(loads), np.array(du), m.ft[top, 0] - ft0, np.array(pen), k


def test_block_below_the_coulomb_load_sticks():
    loads, du, dft, pen, k = pulled_block(0.5)
    assert_sticks(loads, du, dft, pen, k, 0.3, 2e4, 0.5 * 0.3 * 2e4)


def test_block_above_the_coulomb_load_slides_at_mu_N():
    loads, du, _, pen, _ = pulled_block(2.0)
    assert_slides(loads, du, pen, 0.3, 2e4)
