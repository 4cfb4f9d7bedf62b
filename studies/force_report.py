"""The README of the ``force_model`` study (:mod:`studies.force_model`): the coefficient and
point tables, the specific energy beside the handbook, Kienzle, Merchant with hardening, the
force plots and one stability-lobe diagram (:mod:`studies.lobes_plot`)."""

from __future__ import annotations

from cutting.errors import SceneError
from studies.force_fit import Z95
from studies.force_model import HANDBOOK, MIN_POINTS, RES, T0_IN, plot_forces

#: the example mode of the report's lobe diagram: a stiff turning tool
LOBE_EXAMPLE = {"rake_deg": 10.0, "fn": 1500.0, "zeta": 0.03, "k": 2.0e7, "dof": "feed"}


def _ci(c, scale):
    return f"{c['value'] * scale:.4g} [{c['ci95'][0] * scale:.4g}, {c['ci95'][1] * scale:.4g}]"


def write_report(rep, per_rake, model, path, level):
    """Fill ``rep`` (a :class:`studies.base.Report`) from the collected rakes and the model."""
    rep.text(f"SPH (separation `{model['separation']}`), base scene `{model['base_scene']}` "
             f"({model['material']}, V = {model['cutting_speed_m_s']:g} m/s, μ = "
             f"{model['friction']:g}, sharp tool), {RES[level]} particles across t0, level "
             f"{level}; t0 = {', '.join(f'{t:g}' for t in T0_IN)} in × rake "
             f"{', '.join(f'{r['rake_deg']:+d}°' for r in per_rake)}. Every case is the base "
             "scene scaled with t0 (workpiece, tool body, travel, grading); its fine spacing is "
             "t0 / N. Data: [force_model.json](force_model.json) (SI and inch–pound, validity "
             "range, provenance; `studies.force_model.load`), [force_model.csv](force_model.csv).")
    rep.text()
    rep.text("**Read this first.** A sharp tool cutting a rate-independent, isothermal material "
             "has no length of its own, so Fc/t0 and Ft/t0 cannot depend on t0: in this model "
             "Kte = Kfe = 0 and Kienzle's mc = 0 exactly, and the engine keeps it bit for bit "
             "(a run at 2 t0 gives twice the forces: `tests/invariants/test_scale_invariance.py`). "
             "The four t0 of a rake are one dimensionless problem perturbed at round-off: where "
             "the force history is chaotic they diverge early and are independent realisations, "
             "whose scatter — the run-to-run spread, which each run's batch-means standard error "
             "does not contain — the Birge ratio √(χ²/ν) measures and the intervals are widened "
             "by (PDG scale factor); where it is not, they agree to round-off and count as one "
             "run (column 'independent runs': copies get their standard error × √k, and "
             "with one independent run the run-to-run spread is not measured). Real edge "
             "forces come from the edge radius, rate and temperature, which the scenes leave "
             "out. The intervals are statistical only: they inherit the SPH discretisation error "
             "(the SPH force is not resolution-converged; see fig7 and accuracy_cost).")
    rep.text()
    rows = []
    for r in model["rakes"]:
        si, fit = r["SI"], r["fit"]
        kz = r.get("kienzle") or {}
        rows.append([f"{r['rake_deg']:+d}°", r["n_points"], r["independent_runs"],
                     _ci(si["Ktc"], 1e-6),
                     _ci(si["Kte"], 1e-3), _ci(si["Kfc"], 1e-6), _ci(si["Kfe"], 1e-3),
                     fit["Fc"]["birge_ratio"], fit["Ft"]["birge_ratio"],
                     r["merchant_hardening_SI"]["Ktc"] * 1e-6,
                     r["merchant_hardening_SI"]["Kfc"] * 1e-6,
                     f"{kz['kc11_N_per_mm2']:.4g}" if kz else None,
                     f"{kz['mc']:.3g} [{kz['mc_ci95'][0]:.3g}, {kz['mc_ci95'][1]:.3g}]"
                     if kz else None])
    rep.table("coefficients", ["rake", "steady cases", "independent runs", "Ktc N/mm² [95 %]",
                               "Kte N/mm [95 %]",
                               "Kfc N/mm² [95 %]", "Kfe N/mm [95 %]", "Birge Fc", "Birge Ft",
                               "Merchant + hardening Ktc N/mm²", "Merchant + hardening Kfc N/mm²",
                               "Kienzle kc1.1 N/mm²", "Kienzle mc [95 %]"], rows,
              caption="Linear edge-force model per unit width (weighted least squares, 95 % "
                      "intervals ±1.96 se × max(1, Birge ratio)); Merchant's shear-plane model "
                      "with the flow stress at the shear-plane strain (its Kte = 0); Kienzle "
                      "Fc/b = kc1.1 h^(1−mc), h in mm, b = 1 mm (kc1.1 is an extrapolation to "
                      "h = 1 mm, outside the sweep)")
    lo, hi = HANDBOOK["u_N_m_per_mm3"]
    rows = []
    for r in model["rakes"]:
        u = r["specific_energy_at_handbook_t0"]
        rows.append([f"{r['rake_deg']:+d}°", f"{u['value_N_m_per_mm3']:.3g} "
                     f"[{u['ci95'][0]:.3g}, {u['ci95'][1]:.3g}]", f"{lo:g}–{hi:g}",
                     r["merchant_hardening_SI"]["Ktc"] * 1e-9])
    rep.table("specific_energy", ["rake", "u = Fc/(b t0) at t0 = 0.25 mm, N·m/mm³ [95 %]",
                                  "handbook, aluminium alloys", "Merchant + hardening"], rows,
              caption=f"Specific cutting energy beside the handbook ({HANDBOOK['source']})")
    _comparison(rep, model)
    rows = []
    for r in per_rake:
        for p in r["points"]:
            rows.append([f"{r['rake_deg']:+d}°", p["t0_in"], p["t0_m"] * 1e3, p["status"], "yes",
                         f"{p['Fc'] * 1e-3:.4g} ± {Z95 * p['Fc_se'] * 1e-3:.2g}",
                         f"{p['Ft'] * 1e-3:.4g} ± {Z95 * p['Ft_se'] * 1e-3:.2g}",
                         p["Fc"] / p["t0_m"] * 1e-9, ""])
        for p in r["unusable"]:
            lw = p.get("last_window_Fc")
            rows.append([f"{r['rake_deg']:+d}°", p["t0_in"], p["t0_m"] * 1e3, p["status"],
                         "no (not fitted)", None if lw is None else f"{lw * 1e-3:.4g} (last window)",
                         None if p.get("last_window_Ft") is None
                         else f"{p['last_window_Ft'] * 1e-3:.4g} (last window)",
                         None, p["reason"]])
    rep.table("force_points", ["rake", "t0 in", "t0 mm", "status", "steady", "Fc N/mm ± 1.96 se",
                               "Ft N/mm ± 1.96 se", "Fc/(b t0) N·m/mm³", "why not fitted"], rows,
              caption="Every case: the steady forces fitted, and the runs without a steady "
                      "window with the reason")
    if model["not_fitted"]:
        rep.text("Not fitted (fewer than " + str(MIN_POINTS) + " steady cases): " + ", ".join(
            f"rake {r['rake_deg']:+d}° ({r['steady_points']} steady)" for r in model["not_fitted"])
            + ". These rakes lie outside the validity range.")
        rep.text()
    v = model["validity"]
    if v["rake_deg"][0] is not None:
        rep.text(f"Validity range: t0 {v['t0_in'][0]:.4g}–{v['t0_in'][1]:.4g} in "
                 f"({v['t0_m'][0] * 1e3:.4g}–{v['t0_m'][1] * 1e3:.4g} mm), rake "
                 f"{v['rake_deg'][0]:+g}° to {v['rake_deg'][1]:+g}° (linear in rake between "
                 "fitted rakes; `forces` refuses anything outside).")
        rep.text()
    plot_forces(rep, per_rake)
    _lobe_example(rep, model, path)


def _where(ci, lo, hi):
    """Where an interval lies against the range [lo, hi]."""
    if ci[1] < lo:
        return "below"
    if ci[0] > hi:
        return "above"
    return "overlaps"


def _comparison(rep, model):
    """Simulated over Merchant-with-hardening coefficients, the edge share of Fc at the
    handbook t0, and where the specific energy's interval lies against the handbook range."""
    lo, hi = HANDBOOK["u_N_m_per_mm3"]
    h = HANDBOOK["t0_mm"] * 1e-3
    rows = []
    for r in model["rakes"]:
        si, mh = r["SI"], r["merchant_hardening_SI"]
        u = r["specific_energy_at_handbook_t0"]
        fc = si["Ktc"]["value"] * h + si["Kte"]["value"]
        rows.append([f"{r['rake_deg']:+d}°", si["Ktc"]["value"] / mh["Ktc"],
                     si["Kfc"]["value"] / mh["Kfc"] if mh["Kfc"] else None,
                     100 * si["Kte"]["value"] / fc if fc else None,
                     "yes" if si["Kte"]["ci95"][0] <= 0 <= si["Kte"]["ci95"][1] else "no",
                     "yes" if si["Kfe"]["ci95"][0] <= 0 <= si["Kfe"]["ci95"][1] else "no",
                     _where(u["ci95"], lo, hi)])
    rep.table("comparison", ["rake", "Ktc / Merchant+hardening", "Kfc / Merchant+hardening",
                             "Kte share of Fc at 0.25 mm, %", "Kte interval holds 0",
                             "Kfe interval holds 0", f"u interval vs handbook {lo:g}–{hi:g}"],
              rows, caption="Credibility checks: the simulated coefficients over Merchant's "
                            "with hardening; the edge terms against the similarity argument "
                            "(zero for a sharp tool); the specific energy against the handbook")


def _lobe_example(rep, model, path):
    from studies.lobes_plot import write_lobes

    ex = LOBE_EXAMPLE
    lo, hi = model["validity"]["rake_deg"]
    if lo is None or not lo <= ex["rake_deg"] <= hi:
        rep.text(f"No lobe example: rake {ex['rake_deg']:g}° is outside the validity range.")
        return
    try:
        res = write_lobes(path, ex["rake_deg"], ex["fn"], ex["zeta"], ex["k"], dof=ex["dof"],
                          out=rep.folder / "lobes_example")
    except SceneError as exc:
        rep.text(f"No lobe example: {exc}")
        return
    sign = "+" if res["K_theta"] > 0 else "−"
    rep.text("## One use: a stability-lobe diagram")
    rep.text()
    rep.text(f"`cutbench lobes reports/force_model/force_model.json --rake {ex['rake_deg']:g} "
             f"--fn {ex['fn']:g} --zeta {ex['zeta']:g} --k {ex['k']:g} --dof {ex['dof']}` "
             "(regenerative chatter in orthogonal turning, one mode along the chip-thickness "
             "direction; derivation in `studies/lobes.py`): K_θ = Kfc = "
             f"{res['K_theta'] * 1e-6:.4g} N/mm², b_lim,min = 2kζ(1{sign}ζ)/|K_θ| = "
             f"{res['b_lim_min_m'] * 1e3:.3g} mm at a chatter frequency of "
             f"{res['chatter_hz_at_min']:.5g} Hz. Data: [lobes_example.csv](lobes_example.csv).")
    rep.text()
    rep.lines += ["![stability lobes](lobes_example.png)", ""]
