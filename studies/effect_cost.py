"""Study ``effect_cost``: the time per step of each effect and what it changes in Fc.

The ``baseline`` at one resolution, per method: every effect on, then each effect switched off
in turn, with the effects that need it (:meth:`cutting.scene.Scene.without_effect`: switching
off ``plasticity`` also drops ``failure`` and ``element_deletion``). Reported: time per step, its
change against all-on, and the change of the steady Fc.
"""

from __future__ import annotations

from studies import plots
from studies.base import Study, dissipation, level_scene
from studies.fig7 import SCENES
from studies.runner import Case

RESOLUTION = {"quick": 6, "full": 16}


class EffectCost(Study):
    name = "effect_cost"
    title = "What each effect costs per step, and what it changes in Fc"
    methods = ("sph", "fem")

    def cases(self, level):
        out = []
        for m in self.methods:
            base = level_scene(SCENES[m], level, RESOLUTION[level])
            out.append(Case(base, m, "all on"))
            for name in base.effects_for(m):
                out.append(Case(base.without_effect(m, name), m, f"no {name}"))
        return out

    def write(self, rep, done, root, level):
        rows, headline = [], {}
        fig, axes = plots.figure(2, 1, width=5.0, height=4.0)
        for k, m in enumerate(self.methods):
            ref = next((s for c, s in done.items() if c.method == m and c.label == "all on"),
                       None)
            if not ref or not ref.get("steps"):
                continue
            t_ref = ref["wall_time_s"] / ref["steps"]
            fc_ref = (ref.get("steady") or {}).get("Fc")
            labels, costs = [], []
            for c in self.cases(level):
                s = done.get(c)
                if c.method != m or s is None or not s.get("steps"):
                    continue
                tps = s["wall_time_s"] / s["steps"]
                fc = (s.get("steady") or {}).get("Fc")
                dfc = 100 * (fc - fc_ref) / fc_ref if (fc is not None and fc_ref) else None
                rows.append([m, c.label, s.get("status"), 1e3 * tps, 100 * (tps - t_ref) / t_ref,
                             fc / 1e3 if fc is not None else None, dfc, dissipation(s)])
                labels.append(c.label)
                costs.append(1e3 * tps)
            ax = axes[0, k]
            ax.barh(labels, costs, color=plots.METHOD_STYLE[m]["color"])
            ax.set_xlabel("wall time per step [ms]")
            ax.set_title(plots.METHOD_STYLE[m]["label"])
            headline[m] = {"ms_per_step_all_on": 1e3 * t_ref}
        plots.save(fig, rep.figure("effect_cost.png", "Time per step, each effect off in turn"))
        rep.table("effect_cost", ["method", "case", "status", "ms / step", "Δ time %",
                                  "steady Fc N/mm", "Δ Fc %", "numerical dissipation"], rows,
                  caption="Cost and effect of each effect (baseline). 'no mass_scaling' is "
                          "the check that forces do not depend on the mass-scaling factor: Fc "
                          "at f = 1 against the level's f (target: within 5 %)")
        return headline
