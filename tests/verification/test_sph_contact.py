r"""Penalty contact with Coulomb friction against the rigid analytic tool.

The tool has rake 0 and clearance 0, so its clearance face is the plane y = 0 for 0 < x < 2 mm
with the tool above it (outward normal −y). A block of 10 × 5 particles (spacing 0.1 mm) sits
under the face, x ∈ [0.5, 1.5] mm, its top particles one radius below it.

1. Pressing: a uniform upward body force of total P = 2e4 N/m acts on the block. Momentum balance
   of the block, ``P − F_contact = d(Σ m v_y)/dt``, with a bounded velocity means the contact force
   on the tool, averaged over time, equals P; it must within 2 % (Ft of tool_loads, positive
   pushing the tool away, i.e. +y here).
2. Sliding: the same block, its x-velocity held at 1 m/s, slides along the face. In Coulomb
   sliding the tangential force is μ times the normal one; Fc/Ft on the tool must be μ = 0.5
   within 5 %.

Stick and slip under known loads (the same tool face, a 10 × 5 block of an elastic material
with ν = 0, k = contact_stiffness = λ + 2G, μ = 0.5): a uniform body force presses the block up
with N = 2e4 N/m (smooth ramp over 3 µs), then a uniform body force Q along +x is ramped in over
the next 3 µs and held; loads are averaged over 7–12 µs.

3. Stick, Q = μN/2: every contact particle sticks, i.e. its tangential displacement since the
   pull began is exactly the elastic spring displacement −Δf_t/k (to 1e-6) and stays below
   its Coulomb range μ p (p its overlap; no slip); the tangential reaction on the tool equals
   Q and k Σ Δu = Q (within 1 %).
4. Slip, Q = 2μN: every contact particle slides, the tangential force on the tool is μ times
   the normal one at every sample (to 1e-9), its mean is μN (within 1 %) and the block slides
   by far more than its elastic range (> 100 μ p).

Checks and tolerances: tests/stick_slip.py (1 % on the means: the block rings on its contact
springs, period ≈ 0.2 µs, and a 5 µs time average equals the load up to the change of the
block's momentum over the window, seen ≤ 1e-4 of the load). ν = 0 so that pressing does not
spread the block: with ν > 0 the Poisson expansion preloads the edge contacts tangentially and
the leading edge slips locally under Q < μN (partial slip, Cattaneo–Mindlin), true but not this
closed form. The regularised Coulomb law this engine used before crept in stick: 2 µm here,
300 times the elastic range.
"""

import numpy as np

from cutting.results import tool_loads
from cutting.tool import Tool
from sph.engine import Body, Simulation
from tests.sph.helpers import elastic, lattice
from tests.stick_slip import assert_slides, assert_sticks


def pressed_block(slide):
    tool = Tool(rake=0.0, clearance=0.0, height=2e-3, length=2e-3)
    dx = 1e-4
    x = lattice(10, 5, dx, origin=(0.5e-3, -5 * dx))
    P = 2e4
    fext = np.column_stack([np.zeros(len(x)), np.full(len(x), P / len(x))])
    fix = np.zeros((len(x), 2), bool)
    vfix = np.zeros((len(x), 2))
    if slide:
        fix[:, 0] = True
        vfix[:, 0] = 1.0
    body = Body("block", x, dx, elastic(), velocity=vfix, fix=fix, vfix=vfix)
    sim = Simulation([body], {"friction": {}, "artificial_viscosity": {"alpha": 1.0, "beta": 2.0}},
                     tool_geometry=tool.geometry(), work_body="block", friction=0.5, fext=fext,
                     threads=1)
    loads = []
    while sim.t < 2e-5:
        sim.step()
        if sim.t > 0.5e-5:
            loads.append(tool_loads(*sim.tool_forces()))
    return np.array(loads), P


def test_block_pressed_on_tool_face_carries_the_load():
    loads, P = pressed_block(slide=False)
    assert abs(loads[:, 1].mean() / P - 1) < 0.02
    assert abs(loads[:, 0].mean()) < 0.01 * P


def test_sliding_friction_ratio_is_mu():
    loads, P = pressed_block(slide=True)
    assert abs(loads[:, 0].mean() / loads[:, 1].mean() / 0.5 - 1) < 0.05
    assert abs(loads[:, 1].mean() / P - 1) < 0.02


def _ramp(t, t0, t1):
    s = min(max((t - t0) / (t1 - t0), 0.0), 1.0)
    return 0.5 * (1.0 - np.cos(np.pi * s))


def pulled_block(q_over_muN, mu=0.5, N=2e4, T=(3e-6, 6e-6, 7e-6, 12e-6)):
    """The block of cases 3/4: (loads on the tool per sample, Δu of the top row per sample,
    Δf_t of the top row at the end, overlap of the top row per sample, simulation)."""
    tool = Tool(rake=0.0, clearance=0.0, height=2e-3, length=2e-3)
    dx = 1e-4
    x = lattice(10, 5, dx, origin=(0.5e-3, -5 * dx))
    n = len(x)
    sim = Simulation([Body("block", x, dx, elastic(nu=0.0))],
                     {"friction": {}, "artificial_viscosity": {"alpha": 1.0, "beta": 2.0}},
                     tool_geometry=tool.geometry(), work_body="block", friction=mu,
                     fext=np.zeros((n, 2)), threads=1)
    top = np.flatnonzero(x[:, 1] > -dx)
    loads, du, pen = [], [], []
    x0 = ft0 = None
    while sim.t < T[3]:
        sim.fext[:, 1] = N / n * _ramp(sim.t, 0.0, T[0])
        sim.fext[:, 0] = q_over_muN * mu * N / n * _ramp(sim.t, T[0], T[1])
        sim.step()
        if x0 is None and sim.t >= T[0]:
            x0, ft0 = sim.x[top, 0].copy(), sim.ft[top, 0].copy()
        if sim.t > T[2]:
            loads.append(tool_loads(*sim.tool_forces()))
            du.append(sim.x[top, 0] - x0)
            pen.append(sim.pen[top].copy())
    return np.array(loads), np.array(du), sim.ft[top, 0] - ft0, np.array(pen), sim


def test_block_below_the_coulomb_load_sticks():
    loads, du, dft, pen, sim = pulled_block(0.5)
    assert_sticks(loads, du, dft, pen, sim.k_contact, 0.5, 2e4, 0.5 * 0.5 * 2e4)


def test_block_above_the_coulomb_load_slides_at_mu_N():
    loads, du, _, pen, _ = pulled_block(2.0)
    assert_slides(loads, du, pen, 0.5, 2e4)
