"""Study ``theory``: Merchant and Lee–Shaffer beside every simulated case.

For each case of the other studies: shear angle φ, Fc, Ft (per unit width) and chip thickness
ratio r from both closed forms (τ_s = σ_y/√3, μ of the scene), the same with hardening — the
flow stress at the shear-plane strain ε̄ = γ/√3, γ = cot φ + tan(φ − α)
(:func:`cutting.theory.merchant_hardening`) — and, where the case has been run, the simulated
steady Fc and Ft.
"""

from __future__ import annotations

import math

from cutting import theory
from cutting.units import LBF_PER_IN
from studies.base import Study


class TheoryStudy(Study):
    name = "theory"
    title = "Slip-line and shear-plane theories beside the simulations"
    figure = ""

    def __init__(self, others):
        self.others = others

    def cases(self, level):
        seen, out = set(), []
        for st in self.others:
            for c in st.cases(level):
                if (c.scene.hash, c.method) not in seen:
                    seen.add((c.scene.hash, c.method))
                    out.append(c)
        return out

    def write(self, rep, done, root, level):
        rep.text("τ_s = σ_y/√3 (no hardening): the theories bound the shear flow stress from "
                 "below, so simulated forces of a hardening material should exceed them. "
                 "'+ hardening': τ_s = σ_f(ε̄)/√3 with the material's flow law at the "
                 "shear-plane strain ε̄ = γ/√3, γ = cot φ + tan(φ − α) (same φ and r; Fc, Ft "
                 "scale by σ_f/σ_y).")
        rep.text()
        rows, hard = [], []
        for c in self.cases(level):
            s = c.scene
            th = theory.for_scene(s)
            m, ls = th["merchant"], th["lee_shaffer"]
            sim = (done.get(c) or {}).get("steady") or {}
            rows.append([
                s.name, c.method, round(math.degrees(s.tool.rake), 3), s.t0 / 0.0254,
                math.degrees(m["phi"]), m["Fc"] / 1e3, m["Ft"] / 1e3, m["r"],
                math.degrees(ls["phi"]) if ls else None, ls["Fc"] / 1e3 if ls else None,
                ls["r"] if ls else None,
                sim.get("Fc", math.nan) / 1e3 if sim else None,
                sim.get("Ft", math.nan) / 1e3 if sim else None,
                m["Fc"] / LBF_PER_IN,
            ])
            mh, lh = th["merchant_hardening"], th["lee_shaffer_hardening"]
            hard.append([
                s.name, c.method, round(math.degrees(s.tool.rake), 3), mh["gamma"], mh["eqps"],
                mh["flow_stress"] / 1e6, mh["Fc"] / 1e3, mh["Ft"] / 1e3,
                lh["flow_stress"] / 1e6 if lh else None, lh["Fc"] / 1e3 if lh else None,
                lh["Ft"] / 1e3 if lh else None,
                sim.get("Fc", math.nan) / 1e3 if sim else None,
            ])
        rep.table("theory", ["scene", "method", "rake °", "t0 in", "Merchant φ °",
                             "Merchant Fc N/mm", "Merchant Ft N/mm", "Merchant r",
                             "Lee–Shaffer φ °", "Lee–Shaffer Fc N/mm", "Lee–Shaffer r",
                             "simulated Fc N/mm", "simulated Ft N/mm", "Merchant Fc lbf/in"],
                  rows, caption="Closed forms and simulations, forces per unit width")
        rep.table("theory_hardening", ["scene", "method", "rake °", "Merchant γ", "Merchant ε̄",
                                       "Merchant σ_f MPa", "Merchant Fc N/mm",
                                       "Merchant Ft N/mm", "Lee–Shaffer σ_f MPa",
                                       "Lee–Shaffer Fc N/mm", "Lee–Shaffer Ft N/mm",
                                       "simulated Fc N/mm"], hard,
                  caption="The closed forms with hardening: flow stress at the shear-plane "
                          "strain, forces per unit width")
        return {"cases": len(rows)}
