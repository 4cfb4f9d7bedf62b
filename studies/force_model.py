r"""Study ``force_model``: cutting-force coefficients for machine-tool dynamics.

The report ends by proposing its steady forces as "a nonlinear interface between the
dynamically linear subsystems" of machine, tool and part. This study builds that interface:
a sweep of uncut chip thickness t0 (:data:`T0_IN`) × rake (:data:`RAKES_DEG`) with the default
method (SPH) and separation of the base scene, and per rake the linear edge-force model per
unit width (:mod:`studies.force_fit`)

    Fc = Ktc t0 + Kte,      Ft = Kfc t0 + Kfe,

fitted by weighted least squares to the steady forces and their standard errors, Kienzle's
``Fc/b = kc1.1 h^(1 − mc)`` beside it, the specific cutting energy ``u = Fc/(b t0)`` beside the
handbook range for aluminium alloys (:data:`HANDBOOK`), and Merchant's model with hardening
(:func:`cutting.theory.merchant_hardening`). It writes ``force_model.json`` (SI and
inch–pound, validity range, provenance; read back by :func:`load`) and ``force_model.csv``.

**The cases are geometrically similar.** Each case is the base scene with every length scaled
by t0 / t0_base — workpiece, tool body, travel and grading depths — except the tool's edge
radius, a property of the tool (0 in the baseline: sharp); the resolution is the level's cells
across t0. A sharp tool cutting a rate-independent, isothermal material has no length of its
own, so by dimensional analysis Fc/t0 and Ft/t0 are the same for every t0: **Kte = Kfe = 0
and mc = 0 in this model**, and the engine keeps that exactly (a run at 2 t0 reproduces the
forces ×2 bit for bit: ``tests/invariants/test_scale_invariance.py``). A fitted edge force
therefore measures only the scatter between runs; real edge forces come from the edge radius,
rate and temperature, which these scenes leave out. Because a power-of-two ratio of t0 would
repeat a run bit for bit, no two values of :data:`T0_IN` differ by one: the four cases of a
rake are one dimensionless problem perturbed at round-off. Where its force history is chaotic
they diverge early (at +30° within the first 6 % of the travel) and are independent
realisations, whose scatter the fit's Birge ratio measures; where it is not, they agree to
round-off and count as one run (:func:`studies.force_fit.replicas`; ``independent_runs``).

Only runs with a steady window (``steady`` in ``summary.json``) are fitted; the others are
listed with their ``steady_reason``. A rake with fewer than 3 steady cases is not fitted and
lies outside the validity range.
"""

from __future__ import annotations

import csv
import json
import math
from functools import cache

import numpy as np

from cutting import scene as sc
from cutting import theory
from cutting.units import INCH, LBF_PER_IN, PSI
from studies import plots
from studies.base import Study, level_scene, provenance
from studies.force_api import COEFFS, FORMAT, load  # noqa: F401  (load: the public API)
from studies.force_fit import Z95, kienzle, replicas, weighted_line
from studies.runner import Case

BASE = "baseline"
#: uncut chip thicknesses [in]; no two differ by a power of two (module doc)
T0_IN = (0.002, 0.0045, 0.0095, 0.020)
RAKES_DEG = (-30, -10, 10, 30)
RES = {"quick": 4, "standard": 8, "full": 12}
MIN_POINTS = 3
#: Groover, *Fundamentals of Modern Manufacturing*, the table of specific energy for sharp tools
#: at t0 = 0.25 mm: aluminium and its alloys 0.7–0.8 N·m/mm³ (measured cuts: they include the
#: edge, rate and temperature effects the scenes leave out)
HANDBOOK = {"u_N_m_per_mm3": (0.7, 0.8), "t0_mm": 0.25,
            "source": "Groover, Fundamentals of Modern Manufacturing: specific energy of "
                      "aluminium alloys, sharp tools, t0 = 0.25 mm"}
UNITS_SI = {"Ktc": "N/m^2", "Kte": "N/m", "Kfc": "N/m^2", "Kfe": "N/m"}
UNITS_IP = {"Ktc": "lbf/in^2", "Kte": "lbf/in", "Kfc": "lbf/in^2", "Kfe": "lbf/in"}
TO_IP = {"Ktc": 1 / PSI, "Kte": 1 / LBF_PER_IN, "Kfc": 1 / PSI, "Kfe": 1 / LBF_PER_IN}


@cache
def similar_scene(t0: float, rake_deg: float, level: str, resolution: int, base: str = BASE,
                  stop_at_steady: bool = True):
    """``base`` scaled to uncut chip thickness ``t0`` [m] (every length × t0/t0_base but the
    edge radius) at rake ``rake_deg``, with the level's overrides and ``resolution``
    (:func:`studies.base.level_scene`, ``stop_at_steady`` passed on)."""
    b = sc.load(base)
    s = t0 / b.t0
    grading = ", ".join(f'{{depth = "{z.depth * s!r} m", factor = {z.factor}}}'
                        for z in b.resolution.grading)
    mil = f"{t0 / INCH * 1000:.4g}"
    sets = [f"name=force-rake{rake_deg:g}-t{mil}mil",
            f"description=force_model: {base} scaled to t0 = {mil} mil, rake {rake_deg:g}°",
            f"workpiece.depth_of_cut={t0!r} m", f"workpiece.length={b.workpiece.length * s!r} m",
            f"workpiece.height={b.workpiece.height * s!r} m",
            f"tool.height={b.tool.height * s!r} m", f"tool.length={b.tool.length * s!r} m",
            f"process.travel={b.process.travel * s!r} m", f"resolution.grading=[{grading}]",
            f"tool.rake={rake_deg!r} deg"]
    return level_scene(base, level, resolution, sets, stop_at_steady=stop_at_steady)


def usable(summary: dict | None) -> tuple[bool, str]:
    """Whether a run's forces may be fitted: a steady window with standard errors."""
    if summary is None:
        return False, "not run"
    st = summary.get("steady")
    if not st:
        return False, summary.get("steady_reason") or f"no steady window ({summary.get('status')})"
    if not all((st.get(k) or 0) > 0 for k in ("Fc_se", "Ft_se")):
        return False, "steady window without standard errors"
    return True, ""


def _coef(value, se, ci):
    return {"value": value, "se": se, "ci95": list(ci)}


def fit_rake(points: list[dict]) -> dict:
    """The fits of one rake from its usable points ``{"t0_m", "Fc", "Fc_se", "Ft", "Ft_se"}``
    (SI, per unit width): the coefficients with intervals, the fit checks, Kienzle and the
    specific energy at the handbook's t0 with its interval. Dimensionless replicas
    (:func:`studies.force_fit.replicas`) count once: k copies each get se × √k."""
    t0 = np.array([p["t0_m"] for p in points])
    k = np.sqrt(replicas(t0, [p["Fc"] for p in points], [p["Ft"] for p in points]))
    fc = weighted_line(t0, [p["Fc"] for p in points], k * [p["Fc_se"] for p in points])
    ft = weighted_line(t0, [p["Ft"] for p in points], k * [p["Ft_se"] for p in points])
    n_ind = round(float(np.sum(1.0 / k**2)))
    si = {"Ktc": _coef(fc["slope"], fc["slope_se"], fc["slope_ci95"]),
          "Kte": _coef(fc["intercept"], fc["intercept_se"], fc["intercept_ci95"]),
          "Kfc": _coef(ft["slope"], ft["slope_se"], ft["slope_ci95"]),
          "Kfe": _coef(ft["intercept"], ft["intercept_se"], ft["intercept_ci95"])}
    ip = {k: {"value": v["value"] * TO_IP[k], "se": v["se"] * TO_IP[k],
              "ci95": [x * TO_IP[k] for x in v["ci95"]]} for k, v in si.items()}
    h = HANDBOOK["t0_mm"] * 1e-3
    g = np.array([1.0, 1.0 / h])
    u = fc["slope"] + fc["intercept"] / h
    u_se = math.sqrt(float(g @ np.array(fc["cov"]) @ g)) * max(1.0, fc["birge_ratio"] or 1.0)
    out = {"n_points": len(points), "independent_runs": n_ind, "SI": si, "inch_pound": ip,
           "fit": {q: {k: f[k] for k in ("chi2", "dof", "birge_ratio")}
                   for q, f in (("Fc", fc), ("Ft", ft))},
           "specific_energy_at_handbook_t0": {
               "t0_mm": HANDBOOK["t0_mm"], "value_N_m_per_mm3": u * 1e-9,
               "ci95": [(u - Z95 * u_se) * 1e-9, (u + Z95 * u_se) * 1e-9]}}
    if all(p["Fc"] > 0 for p in points):
        kz = kienzle(t0 * 1e3, [p["Fc"] * 1e-3 for p in points],
                     k * [p["Fc_se"] * 1e-3 for p in points])
        out["kienzle"] = {"b_mm": 1.0, "kc11_N_per_mm2": kz["kc11"],
                          "kc11_ci95": list(kz["kc11_ci95"]), "mc": kz["mc"],
                          "mc_ci95": list(kz["mc_ci95"]), "birge_ratio": kz["birge_ratio"]}
    return out


class ForceModel(Study):
    name = "force_model"
    title = "Cutting-force model for machine-tool dynamics: Ktc, Kte, Kfc, Kfe per rake"
    figure = ""
    #: 16 cases (quick: 560 s at --jobs 1 on a shared 2-core machine, about 11 s of CPU a
    #: case): built by ``cutbench study force_model``, not by ``cutbench report`` / ``make demo``
    in_report = False

    @staticmethod
    def case(level, rake, t0_in):
        return Case(similar_scene(t0_in * INCH, rake, level, RES[level]), "sph",
                    f"α {rake:+d}°, t0 {t0_in:g} in")

    def cases(self, level):
        return [self.case(level, rake, t0) for rake in RAKES_DEG for t0 in T0_IN]

    def collect(self, level, done):
        """Per rake: usable points, unusable ones with the reason, and the fit (or None)."""
        out = []
        for rake in RAKES_DEG:
            pts, bad = [], []
            for t0 in T0_IN:
                c = self.case(level, rake, t0)
                s = done.get(c)
                ok, why = usable(s)
                row = {"t0_m": c.scene.t0, "t0_in": t0, "scene": c.scene.name,
                       "hash": c.scene.hash, "status": (s or {}).get("status")}
                if ok:
                    st = s["steady"]
                    pts.append({**row, **{k: st[k] for k in ("Fc", "Fc_se", "Ft", "Ft_se")}})
                else:
                    last = (s or {}).get("last_window") or {}
                    bad.append({**row, "reason": why, "last_window_Fc": last.get("Fc"),
                                "last_window_Ft": last.get("Ft")})
            mu = c.scene.process.friction if "friction" in c.scene.effects else 0.0
            th = theory.merchant_hardening(math.radians(rake), mu, 1.0, c.scene.material)
            fit = fit_rake(pts) if len(pts) >= MIN_POINTS else None
            out.append({"rake_deg": rake, "points": pts, "unusable": bad, "fit": fit,
                        "merchant_hardening": {"Ktc": th["Fc"], "Kfc": th["Ft"]}})
        return out

    def write(self, rep, done, root, level):
        from studies.force_report import write_report

        per_rake = self.collect(level, done)
        model = model_json(per_rake, level, provenance(self, level, done, root))
        path = rep.folder / "force_model.json"
        path.write_text(json.dumps(model, indent=2))
        write_csv(model, rep.folder / "force_model.csv")
        write_report(rep, per_rake, model, path, level)
        return {r["rake_deg"]: {k: r["SI"][k]["value"] for k in COEFFS} for r in model["rakes"]}


def model_json(per_rake: list[dict], level: str, prov: dict) -> dict:
    """The ``force_model.json`` document (format :data:`FORMAT`)."""
    fitted = [r for r in per_rake if r["fit"] is not None]
    t0_lo = max((min(p["t0_m"] for p in r["points"]) for r in fitted), default=None)
    t0_hi = min((max(p["t0_m"] for p in r["points"]) for r in fitted), default=None)
    rk = [r["rake_deg"] for r in fitted]
    b = sc.load(BASE)
    return {
        "format": FORMAT,
        "model": "per unit width b: Fc/b = Ktc t0 + Kte, Ft/b = Kfc t0 + Kfe (Fc along the "
                 "cutting speed, Ft normal to the machined surface, positive pushing the tool "
                 "away); weighted least squares on the steady forces, 95 % intervals with the "
                 "PDG scale factor max(1, sqrt(chi2/dof))",
        "method": "sph", "separation": b.separation_for("sph").model, "level": level,
        "cells_across_t0": RES[level], "base_scene": BASE, "material": b.material.name,
        "cutting_speed_m_s": b.process.cutting_speed, "friction": b.process.friction,
        "edge_radius_m": b.tool.edge_radius, "clearance_deg": math.degrees(b.tool.clearance),
        "similarity": "every length of the base scene scaled with t0 except the edge radius; "
                      "a sharp tool in this rate-independent model gives Kte = Kfe = 0 by "
                      "dimensional analysis: fitted edge terms measure run-to-run scatter",
        "validity": {"t0_m": [t0_lo, t0_hi],
                     "t0_in": [None if t0_lo is None else t0_lo / INCH,
                               None if t0_hi is None else t0_hi / INCH],
                     "rake_deg": [min(rk), max(rk)] if rk else [None, None],
                     "interpolation": "linear in rake between fitted rakes; no extrapolation"},
        "units": {"SI": UNITS_SI, "inch_pound": UNITS_IP},
        "handbook": HANDBOOK,
        "rakes": [{"rake_deg": r["rake_deg"], **r["fit"], "points": r["points"],
                   "unusable": r["unusable"],
                   "merchant_hardening_SI": r["merchant_hardening"]} for r in fitted],
        "not_fitted": [{"rake_deg": r["rake_deg"], "steady_points": len(r["points"]),
                        "unusable": r["unusable"]} for r in per_rake if r["fit"] is None],
        "uncertainty": "intervals are statistical only; they inherit the SPH discretisation "
                       "error (the force is not resolution-converged: see fig7 / accuracy_cost)",
        "provenance": prov,
    }


def write_csv(model: dict, path) -> None:
    """One row per fitted rake: each coefficient with its 95 % interval, SI and inch–pound."""
    head = ["rake_deg", "n_points"]
    for units in (UNITS_SI, UNITS_IP):
        for k in COEFFS:
            u = units[k].replace("/", "_per_").replace("^2", "2")
            head += [f"{k}_{u}", f"{k}_ci95_lo_{u}", f"{k}_ci95_hi_{u}"]
    head += ["birge_Fc", "birge_Ft", "kc11_N_per_mm2", "mc", "u_at_0.25mm_N_m_per_mm3"]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(head)
        for r in model["rakes"]:
            row = [r["rake_deg"], r["n_points"]]
            for sysname in ("SI", "inch_pound"):
                for k in COEFFS:
                    c = r[sysname][k]
                    row += [c["value"], *c["ci95"]]
            kz = r.get("kienzle") or {}
            row += [r["fit"]["Fc"]["birge_ratio"], r["fit"]["Ft"]["birge_ratio"],
                    kz.get("kc11_N_per_mm2"), kz.get("mc"),
                    r["specific_energy_at_handbook_t0"]["value_N_m_per_mm3"]]
            w.writerow(row)


def plot_forces(rep, per_rake, name="force_model_forces.png"):
    """Per rake (columns): Fc and Ft vs t0 (top) and the specific forces Fc/t0, Ft/t0 vs t0
    (bottom, where similarity shows as a flat line): steady points (±1.96 se), the fits,
    Merchant with hardening, and the runs without a steady window (open, last-window values,
    not fitted)."""
    fig, axes = plots.figure(len(per_rake), 2, width=3.8, height=3.0)
    xs = np.geomspace(min(T0_IN) * INCH, max(T0_IN) * INCH, 40)
    for j, r in enumerate(per_rake):
        for row, per_t0 in ((0, False), (1, True)):
            ax = axes[row, j]
            for q, col in (("Fc", "#1f77b4"), ("Ft", "#d62728")):
                k, e = ("Ktc", "Kte") if q == "Fc" else ("Kfc", "Kfe")
                div = (lambda t: t * 1e3) if per_t0 else (lambda t: 1.0)  # N/mm², N/mm
                pts = [(x["t0_m"], x[q], x[f"{q}_se"]) for x in r["points"]]
                pts += [(x["t0_m"], x[f"last_window_{q}"], None) for x in r["unusable"]
                        if x.get(f"last_window_{q}") is not None]
                for t, f, se in pts:
                    ax.errorbar([t * 1e3], [f * 1e-3 / div(t)],
                                yerr=None if se is None else [Z95 * se * 1e-3 / div(t)],
                                fmt="o", color=col, mfc=col if se is not None else "none",
                                ms=4, capsize=2)
                if r["fit"]:
                    si = r["fit"]["SI"]
                    f = si[k]["value"] * xs + si[e]["value"]
                    ax.plot(xs * 1e3, f * 1e-3 / div(xs), "-", color=col, lw=1,
                            label=f"{q}: fit {k}·t0 + {e}")
                mk = r["merchant_hardening"][k]
                ax.plot(xs * 1e3, mk * xs * 1e-3 / div(xs), "--", color=col, lw=0.8, alpha=0.7,
                        label=f"{q}: Merchant + hardening")
            if per_t0:
                ax.set_xscale("log")
                ax.set_xticks([0.05, 0.1, 0.2, 0.5], ["0.05", "0.1", "0.2", "0.5"])
                ax.xaxis.set_minor_formatter(plots.matplotlib.ticker.NullFormatter())
            ax.set_xlabel("t0 [mm]")
            ax.grid(alpha=0.3)
            if row == 0:
                ax.set_title(f"rake {r['rake_deg']:+d}°" + ("" if r["fit"] else
                             " (no steady window: not fitted)"), fontsize=9)
    axes[0, 0].set_ylabel("force per unit width [N/mm]")
    axes[1, 0].set_ylabel("force / (b t0) [N/mm²]")
    axes[0, -1].legend(fontsize=6)
    plots.save(fig, rep.figure(name, "Top: steady Fc (blue) and Ft (red) per unit width vs t0 per "
                               "rake; bottom: the same divided by t0 (flat for a model without a "
                               "length scale). Filled: steady, error bars ±1.96 standard "
                               "errors; open: runs without a steady window (last-window mean, "
                               "not fitted); lines: the weighted fits; dashed: Merchant with "
                               "hardening"))
