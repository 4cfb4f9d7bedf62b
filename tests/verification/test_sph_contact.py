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
"""

import numpy as np

from cutting.results import tool_loads
from cutting.tool import Tool
from sph.engine import Body, Simulation
from tests.sph.helpers import elastic, lattice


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
