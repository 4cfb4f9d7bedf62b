"""``cutbench lobes``: the stability-lobe diagram of a force model (:mod:`studies.lobes`) as a
PNG and a CSV.

The cutting coefficients at the rake come from the force model file (:func:`studies.force_api.load`,
interpolated in rake, refused outside its validity range); the tool's mode is given by fn, ζ,
k and its direction (``--dof``): ``feed`` — along the chip-thickness direction, the feed of
tube-end turning, where ``K_θ = Kfc`` — or an angle θ in degrees from that direction toward
the cutting speed (``K_θ = cos θ (Kfc cos θ + Ktc sin θ)``).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from cutting.errors import SceneError
from studies import lobes as lb
from studies import plots
from studies.force_api import load


def dof_angle(dof: str) -> float:
    """θ [rad] of a ``--dof`` value (``feed`` = 0, else degrees in (−90, 90))."""
    if dof == "feed":
        return 0.0
    try:
        deg = float(dof)
    except ValueError:
        raise SceneError(f"expected 'feed' or an angle in degrees, got {dof!r}",
                         key="--dof", file="lobes") from None
    if not -90.0 < deg < 90.0:
        raise SceneError(f"the mode's angle from the feed direction must lie in (-90, 90) "
                         f"degrees, got {deg:g} (at ±90° the mode does not change the chip "
                         "thickness: no regenerative chatter)", key="--dof", file="lobes")
    return math.radians(deg)


def _check(name, value, lo, hi=math.inf):
    if not (lo < value < hi):
        raise SceneError(f"must lie in ({lo:g}, {hi:g}), got {value:g}", key=name, file="lobes")


def write_lobes(model_path, rake_deg: float, fn: float, zeta: float, k: float, *,
                dof: str = "feed", out=None, n_lobes: int = 6) -> dict:
    """Compute the lobes and write ``OUT.png`` and ``OUT.csv`` (default next to the model:
    ``lobes_rake<A>.{png,csv}``); returns the closed-form minimum and the paths."""
    _check("--fn", fn, 0.0)
    _check("--zeta", zeta, 0.0, 1.0)
    _check("--k", k, 0.0)
    if n_lobes < 1:
        raise SceneError(f"at least one lobe, got {n_lobes}", key="--lobes", file="lobes")
    theta = dof_angle(dof)
    fm = load(model_path)
    c = fm.coefficients(rake_deg)
    K = lb.directional_coefficient(c["Ktc"], c["Kfc"], theta)
    if K == 0.0 or (K < 0 and zeta >= 0.5):
        raise SceneError(f"no regenerative limit: K_θ = {K:.4g} N/m² at this rake and "
                         "direction", key="--dof", file=str(model_path))
    lobe_list = lb.lobes(K, k, zeta, fn, n_lobes=n_lobes)
    bmin, fmin = lb.b_lim_min(K, k, zeta, fn)
    stem = Path(out) if out else Path(model_path).with_name(f"lobes_rake{rake_deg:g}")
    stem.parent.mkdir(parents=True, exist_ok=True)
    png, csv_path = stem.parent / f"{stem.name}.png", stem.parent / f"{stem.name}.csv"
    with open(csv_path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["lobe", "spindle_rpm", "b_lim_mm", "chatter_hz", "epsilon_rad"])
        for L in lobe_list:
            for row in zip(L["spindle_rpm"], L["b_lim_m"] * 1e3, L["chatter_hz"], L["epsilon"],
                           strict=True):
                w.writerow([L["n"], *(f"{v:.9g}" for v in row)])
    fig, axes = plots.figure(1, 1, width=6.4, height=3.8)
    ax = axes[0, 0]
    top = 6.0 * bmin * 1e3
    rpm_all = np.concatenate([L["spindle_rpm"] for L in lobe_list])
    lo_rpm = max(np.min(rpm_all), 1e-3)
    first = lobe_list[0]
    hi_rpm = min(np.max(first["spindle_rpm"][first["b_lim_m"] * 1e3 <= top]),
                 3.0 * first["spindle_rpm"][np.argmin(first["b_lim_m"])])
    for L in lobe_list:
        ax.plot(L["spindle_rpm"], L["b_lim_m"] * 1e3, lw=0.8, color="0.6")
    grid = np.geomspace(lo_rpm, hi_rpm, 3000)
    env = lb.envelope(lobe_list, grid) * 1e3
    ax.fill_between(grid, 0, np.minimum(env, top), color="#2ca02c", alpha=0.15, label="stable")
    ax.plot(grid, env, color="k", lw=1.4, label="stability limit")
    ax.axhline(bmin * 1e3, color="#d62728", ls="--", lw=1,
               label=f"b_lim,min = 2kζ(1{'+' if K > 0 else '−'}ζ)/|K_θ| = {bmin * 1e3:.3g} mm")
    ax.set_xlim(lo_rpm, hi_rpm)
    ax.set_ylim(0, top)
    ax.set_xlabel("spindle speed [rpm]")
    ax.set_ylabel("limit width of cut b_lim [mm]")
    ax.set_title(f"rake {rake_deg:g}°, fn {fn:g} Hz, ζ {zeta:g}, k {k:.3g} N/m, mode θ "
                 f"{math.degrees(theta):g}°: K_θ = {K * 1e-6:.4g} N/mm²", fontsize=8)
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(alpha=0.3)
    plots.save(fig, png)
    return {"K_theta": K, "b_lim_min_m": bmin, "chatter_hz_at_min": fmin, "png": str(png),
            "csv": str(csv_path), "coefficients": c}
