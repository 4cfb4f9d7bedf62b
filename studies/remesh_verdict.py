"""The closing paragraph of the ``remesh_cost`` report (:mod:`studies.remesh_cost`) and its
table of the remeshes of one run: every figure from the measurements, nothing typed in."""

from __future__ import annotations


def _pct(a, b):
    return None if a is None or b in (None, 0) else 100.0 * (a - b) / abs(b)


def events_table(rep, case, summary: dict) -> None:
    """Each remesh of one run (``summary["remeshing"]["events"]``, :meth:`fem.run.FEEngine.
    remesh_summary`): when, cells, quality before/after, wall time and its gmsh part, peak ε̄p
    before/after, the energy the transfer lost and the mass change before the correction."""
    ev = (summary.get("remeshing") or {}).get("events", [])
    v, t0 = case.scene.process.cutting_speed, case.scene.t0
    rows = [[e["step"], e["time"] * v / t0, e["cells_old"], e["cells_new"], e["quality_before"],
             e["quality_after"], 1e3 * e["wall_s"], 1e3 * e["remesh_s"], e["eqps_max_old"],
             e["eqps_max_new"], _pct(e["eqps_max_new"], e["eqps_max_old"]), e["energy_lost"],
             1e6 * e["mass_change"]] for e in ev]
    rep.table("remesh_events", ["step", "travel t0", "cells before", "cells after",
                                "quality before", "quality after", "wall ms", "gmsh wall ms",
                                "peak ε̄p before", "peak ε̄p after", "Δ peak %",
                                "energy lost J/m", "mass change ppm"], rows,
              caption=f"Every remesh of the run '{case.label}' (status "
                      f"{summary.get('status')}; wall times inside the run, a case of the pool)")


def _range(vals, fmt="{:.3g}") -> str:
    vals = [v for v in vals if v is not None]
    if not vals:
        return "—"
    lo, hi = min(vals), max(vals)
    return fmt.format(lo) if lo == hi else f"{fmt.format(lo)} to {fmt.format(hi)}"


def verdict(rep, ok: dict, head: dict, travel_t0: float, every: tuple) -> None:
    """The closing paragraph: the two objections against the measured numbers (every figure
    from the tables above; nothing here is typed in)."""
    if not ok:
        return
    cells = [d["cells_old"] for d in ok.values()]
    steps = [d["cpu_s"]["median"] / d["step_cpu_s"]["median"] for d in ok.values()]
    b_r, b_s = head.get("exponent_cpu_s"), head.get("exponent_step_cpu_s")
    freq = {k: v for k, v in head.items() if isinstance(v, dict) and "wall_share" in v}
    shares = "; ".join(f"{k}: {v['remeshes']} remeshes, "
                       + ("—" if v["wall_share"] is None else f"{100 * v['wall_share']:.2g} %")
                       + " of the wall" for k, v in freq.items())
    trend = ("" if b_r is None or b_s is None else
             f" Its time grows as cells^{b_r:.2g} against the step's cells^{b_s:.2g}"
             + (": about the same power, so over this range a remesh costs about the same "
                "number of steps at every resolution." if abs(b_r - b_s) < 0.15 else
                f", so a remesh costs {'more' if b_r > b_s else 'fewer'} steps as the mesh is "
                "refined (over this range)."))
    waits = [(d["wall_s"]["median"] / d["cpu_s"]["median"],
              d["step_wall_s"]["median"] / d["step_cpu_s"]["median"]) for d in ok.values()]
    wait = ""
    if any(r > 1.3 * s for r, s in waits):
        wait = (f" The remesh's wall time is {_range([r for r, _ in waits])}× its CPU time, a "
                f"step's median {_range([s for _, s in waits])}×: on a loaded machine a remesh "
                "(hundreds of ms) always shares the core with other processes' time slices, "
                "while most steps (well under a time slice) run uninterrupted and the median "
                "drops the others — so the wall-time ratio overstates the cost and the CPU one "
                "is the figure to use.")
    travel = _range([d["travel_to_trigger_t0"] for d in ok.values()], "{:.2g}")
    rep.text("## What the numbers say about the report's two objections")
    rep.text()
    rep.text(f"*Cost.* One remesh + transfer costs {_range(steps, '{:.0f}')} steps (CPU time) "
             f"at {_range(cells, '{:.0f}')} cells (the first trigger, at {travel} t0 of "
             f"travel: before the chip has formed; the runs' later remeshes are in the events "
             f"table).{trend}{wait} Over the frequency runs' "
             f"{travel_t0:g} t0: {shares or '—'}: what remeshing adds to a run is the cost "
             "per event times how often the mesh must be rebuilt.")
    rep.text()
    pk = [head.get(f"peak_eqps_change_percent_r{n}") for n in ok]
    l2 = [head.get(f"l2_eqps_change_percent_r{n}") for n in ok]
    integ = [_pct(d["eqps_new"]["integral"], d["eqps_old"]["integral"]) for d in ok.values()]
    lost = [100 * d["transfer"]["energy_lost"] / d["external_work"] for d in ok.values()
            if d["external_work"]]
    mass = [1e6 * d["transfer"]["mass_change"] for d in ok.values()]
    jump = [100 * d["Fc"]["jump"] / d["Fc"]["mean_before"] for d in ok.values()
            if d["Fc"]["jump"] is not None and d["Fc"]["mean_before"]]
    noise = [100 * d["Fc"]["noise"] / d["Fc"]["mean_before"] for d in ok.values()
             if d["Fc"]["noise"] is not None and d["Fc"]["mean_before"]]
    q = freq.get("quality only")
    often = freq.get(f"every {min(every)} steps")
    cmp = ("" if not (q and often and q["Fc"] and often["Fc"]) else
           f" Remeshing every {min(every)} steps, the peak ε̄p lost over the transfers adds up "
           f"to {often['peak_loss']:.3g} ({often['remeshes']} transfers; quality only: "
           f"{q['peak_loss']:.3g} in {q['remeshes']}), and Fc over the second half of the "
           f"travel is {_pct(often['Fc'], q['Fc']):+.2g} % from the quality-only run's.")
    smear = (": the plastic strain is kept in the mean and smeared at its peak" if pk and
             max(pk) < -5 and max(abs(v) for v in integ) < 2 else "")
    rep.text(f"*State variables.* Per transfer the peak ε̄p changes by {_range(pk)} % while "
             f"∫ε̄p dA changes by {_range(integ)} % and ‖ε̄p‖₂ by {_range(l2)} %{smear}. "
             f"The energy a transfer changes is {_range(lost)} % "
             f"of the external work so far, the interpolated mass misses by {_range(mass)} ppm "
             f"before the per-body correction, and Fc on the new mesh differs from the old "
             f"mesh's over the same steps by {_range(jump)} % of Fc (the window mean itself "
             f"moves by {_range(noise)} % from one window to the next).{cmp}")
    rep.text()
