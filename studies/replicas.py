"""Study ``replicas``: how far apart two runs of the same problem land — the run-to-run spread
of the steady force beside each run's batch-means standard error.

A steady force carries two uncertainties. The batch-means standard error of
:mod:`cutting.steady` is the noise of one run's window mean. A cutting run is also a chaotic
system: two runs of the same problem that differ only at round-off may take different chip
histories (where a tear starts, when a segment forms) and settle to different means. That
run-to-run spread is invisible to the window statistics of one run.

Replicas without changing the problem: the model has no length scale (a sharp tool, a
rate-independent isothermal material: doubling every length doubles the forces bit for bit,
``tests/invariants/test_scale_invariance.py``), so the baseline scaled by a factor λ is the same
dimensionless problem, and Fc/λ is the same force. λ = 1.1, 1.2, 1.3 (no power of two, so the
arithmetic differs at round-off) are perturbations of size 1e-16, nothing else.

Per resolution N (cells across t0): the replicas' Fc/λ, their mean, the sample standard
deviation s (run-to-run), the standard error of the ensemble mean s/√R, and the ratio of s to
the mean within-run standard error (> 1: the within-run error understates the uncertainty).
The change between the two finest levels is judged against the ensemble standard errors.

Built by ``cutbench study replicas --level quick`` (not by ``cutbench report``: 12 cases).
"""

from __future__ import annotations

import math

import numpy as np

from cutting import scene as sc
from studies import plots
from studies.base import Study, chip_pieces, level_scene, percent
from studies.force_model import similar_scene
from studies.runner import Case

BASE = "baseline"
#: λ of the replicas: 1 is the fig7 scene (run to the whole travel here, see :func:`_scene`)
FACTORS = (1.0, 1.1, 1.2, 1.3)
RESOLUTIONS = {"quick": (6, 9, 12), "standard": (10, 14, 20), "full": (10, 20, 40)}


def _scene(level: str, n: int, lam: float):
    """The baseline at ``n`` across t0 with every length × ``lam`` (1: the fig7 case at the
    whole travel). No stop at steady: the study weighs the batch-means standard error against
    the run-to-run spread, and a run that stops the first time its standard error falls below
    a tolerance reports an error biased low (optional stopping)."""
    if lam == 1.0:
        return level_scene(BASE, level, n, stop_at_steady=False)
    from cutting import scene as sc

    b = sc.load(BASE)
    return similar_scene(b.t0 * lam, round(math.degrees(b.tool.rake), 9), level, n,
                         stop_at_steady=False)


def ensemble(values, ses) -> dict:
    """Mean, sample standard deviation, standard error of the mean s/√R, mean within-run
    standard error and their ratio, of R replica values (None entries skipped)."""
    v = np.array([x for x in values if x is not None], dtype=float)
    e = np.array([x for x, y in zip(ses, values, strict=True) if y is not None and x is not None],
                 dtype=float)
    r = len(v)
    out = {"R": r, "mean": float(v.mean()) if r else None}
    out["sd"] = float(v.std(ddof=1)) if r >= 2 else None
    out["se_mean"] = out["sd"] / math.sqrt(r) if out["sd"] is not None else None
    out["within_se"] = float(e.mean()) if len(e) else None
    out["ratio"] = (out["sd"] / out["within_se"]
                    if out["sd"] is not None and out["within_se"] else None)
    return out


class Replicas(Study):
    name = "replicas"
    title = ("Run-to-run spread: the baseline repeated at round-off perturbations, beside the "
             "batch-means standard error")
    figure = ""
    in_report = False

    def cases(self, level):
        return [Case(_scene(level, n, lam), "sph", f"N={n}, λ={lam:g}")
                for n in RESOLUTIONS[level] for lam in FACTORS]

    def collect(self, level, done):
        rows, per_n = [], {}
        for n in RESOLUTIONS[level]:
            vals, ses = [], []
            for lam in FACTORS:
                c = Case(_scene(level, n, lam), "sph", "")
                s = next((v for k, v in done.items() if k.scene.hash == c.scene.hash), None)
                st = (s or {}).get("steady") or {}
                fc = st.get("Fc") / lam if st.get("Fc") is not None else None
                se = st.get("Fc_se") / lam if st.get("Fc_se") is not None else None
                vals.append(fc)
                ses.append(se)
                rows.append([n, lam, (s or {}).get("status"),
                             None if fc is None else fc * 1e-3,
                             None if se is None else se * 1e-3,
                             None if not (fc and se) else percent(se / fc),
                             "" if s is None else chip_pieces(s),
                             (s or {}).get("steady_reason", "")])
            per_n[n] = ensemble(vals, ses)
        return rows, per_n

    def write(self, rep, done, root, level):
        rows, per_n = self.collect(level, done)
        ns = RESOLUTIONS[level]
        sep = sc.load(BASE).separation_for("sph").describe()
        rep.text(f"SPH `{BASE}` (separation `{sep}`), level {level}; replicas λ = "
                 f"{', '.join(f'{x:g}' for x in FACTORS)}: every length × λ, so Fc/λ is the "
                 "same force (the model has no length scale). Forces in N/mm at the baseline "
                 "t0 = 0.01 in.")
        rep.text()
        rep.table("replicas_runs", ["N across t0", "λ", "status", "Fc/λ N/mm", "SE N/mm",
                                    "SE %", "chip pieces", "why no steady window"], rows,
                  "Every replica: steady Fc (scaled back by λ) and its batch-means standard "
                  "error")
        erows = []
        for n in ns:
            e = per_n[n]
            erows.append([n, e["R"], _k(e["mean"]), _k(e["sd"]),
                          None if not e["mean"] or e["sd"] is None else 100 * e["sd"] / e["mean"],
                          _k(e["se_mean"]), _k(e["within_se"]), e["ratio"]])
        rep.table("replicas_ensemble", ["N across t0", "replicas", "mean Fc N/mm",
                                        "run-to-run SD N/mm", "SD %", "SE of mean N/mm",
                                        "mean within-run SE N/mm", "SD / within-run SE"],
                  erows, "Per resolution: the ensemble of replicas")
        verdict = self.verdict(per_n, ns)
        rep.text(verdict["text"])
        rep.text()
        self.plot(rep, rows, per_n, ns)
        return verdict

    @staticmethod
    def verdict(per_n, ns) -> dict:
        """The change of the ensemble mean between the two finest levels, with its standard
        error from the ensembles' standard errors of the mean."""
        a, b = per_n[ns[-2]], per_n[ns[-1]]
        if not (a["mean"] and b["mean"]) or a["se_mean"] is None or b["se_mean"] is None:
            return {"text": "Not enough steady replicas to compare the two finest levels.",
                    "change": None}
        d = b["mean"] / a["mean"] - 1.0
        se = math.hypot(a["se_mean"], b["se_mean"]) / a["mean"]
        within = abs(d) <= 2 * se
        text = (f"**{ns[-2]} → {ns[-1]} across t0:** ensemble mean Fc changes by "
                f"{100 * d:+.1f} % ± {100 * se:.1f} % (one standard error, from the replicas' "
                f"spread); the change is {'within' if within else 'outside'} two standard "
                "errors. Run-to-run SD over mean within-run SE: "
                + ", ".join(f"N={n} {per_n[n]['ratio']:.2g}" for n in ns
                            if per_n[n]['ratio'] is not None) + ".")
        return {"text": text, "change": d, "change_se": se, "within_2se": within}

    def plot(self, rep, rows, per_n, ns):
        fig, axes = plots.figure(1, 1, width=5.6, height=3.8)
        ax = axes[0, 0]
        for k, r in enumerate(rows):
            if r[3] is None:
                continue
            x = r[0] * (1 + 0.03 * (FACTORS.index(r[1]) - 1.5))
            ax.errorbar(x, r[3], yerr=2 * (r[4] or 0), fmt="o", ms=4, color="tab:blue",
                        alpha=0.7, capsize=2, label="replica ±2 within-run SE" if k == 0 else None)
        m = [(n, per_n[n]) for n in ns if per_n[n]["mean"] is not None]
        if m:
            ax.errorbar([n for n, _ in m], [e["mean"] * 1e-3 for _, e in m],
                        yerr=[2 * (e["se_mean"] or 0) * 1e-3 for _, e in m], fmt="s-",
                        color="k", capsize=4, label="ensemble mean ±2 SE of mean")
        ax.set_xlabel("particles across t0")
        ax.set_ylabel("steady Fc per unit width [N/mm]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        path = rep.figure("replicas.png", "Steady Fc of each replica (blue, ±2 within-run "
                          "standard errors) and the ensemble mean (black, ±2 standard errors of "
                          "the mean from the run-to-run spread) vs resolution")
        plots.save(fig, path)


def _k(x):
    return None if x is None else x * 1e-3
