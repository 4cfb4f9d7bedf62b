"""All studies by name, in the order the report index shows them."""

from __future__ import annotations

from studies.accuracy_cost import AccuracyCost
from studies.edge_radius import EdgeRadius
from studies.effect_cost import EffectCost
from studies.fig2 import Fig2
from studies.fig7 import Fig7
from studies.force_model import ForceModel
from studies.remesh_cost import RemeshCost
from studies.replicas import Replicas
from studies.sph_figs import Fig3, Fig4, Fig5, Fig6
from studies.theory_study import TheoryStudy


def studies() -> dict:
    core = [Fig2(), Fig3(), Fig4(), Fig5(), Fig6(), Fig7(), AccuracyCost(), EffectCost(),
            ForceModel(), Replicas(), RemeshCost(), EdgeRadius()]
    out = {s.name: s for s in core}
    out["theory"] = TheoryStudy([s for s in core if s.in_report])
    return out
