"""Where SPH tearing fails particles, and the odd–even pressure mode of the plastic zone.

Usage (after the runs; one result folder each)::

    cutbench run baseline --method sph --resolution 6 \\
        --set 'effects.mass_scaling={factor = 25}' --out runs/tear-f25
    python -m benchmarks.tearing_measure runs/tear-f25 [more folders ...]

For each folder it rebuilds the scene (``scene.toml``) to know every particle's initial position,
loads the final state from ``checkpoint.npz`` and prints one JSON line:

* ``Fc``, ``Ft`` — steady forces of ``summary.json`` [N/m]; ``n_failed``;
* ``chip_share`` — share of the failed particles whose initial y lies in the chip body,
  1.5 s < y < t0 (cut line y = 0, chip layer 0 < y < t0, s the particle's spacing);
  ``cut_line_share`` — share within |y| ≤ 1.5 s;
* ``mode_rms`` — RMS over the plastic zone of σm − ⟨σm⟩ over σf, ⟨·⟩ the Shepard kernel mean
  over same-body, non-failed neighbours and the particle itself; the plastic zone: workpiece,
  not failed, von Mises ≥ 0.95 σf(ε̄p) and ε̄p > 0;
* ``mode_corr`` — correlation of that fluctuation between nearest neighbours (pairs of plastic
  particles closer than 1.2 s): −1 for a pure odd–even (checkerboard) mode;
* ``sm_raw_median``, ``sm_smooth_median`` — median raw and kernel-mean σm [Pa] of the plastic
  particles in tension (σm > 0): what a point-wise criterion sees there and what the smoothed one
  sees.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from cutting import scene as sc
from cutting.driver import read_checkpoint
from cutting.laws import M_A, M_EL, M_N, M_SY, flow_stress, von_mises
from sph.builder import build
from sph.tearing import smoothed_stress


def kernel_mean_pressure(sim, failed, use):
    """σm of the Shepard kernel mean stress at the particles ``use`` — the mean the tearing
    criterion reads (:func:`sph.tearing.smoothed_stress`, over i and its same-body, non-failed
    neighbours); the particle's own σm elsewhere."""
    sm = sim.sig[:, :3].sum(1) / 3.0
    nl, f8 = sim.nl, failed.astype(np.uint8)
    for i in np.flatnonzero(use):
        sxx, syy, szz, _ = smoothed_stress(i, sim.x, sim.h, sim.vol, sim.sig, nl.nbr, nl.nn, f8)
        sm[i] = (sxx + syy + szz) / 3.0
    return sm


def measure(folder: Path) -> dict:
    scene = sc.load(folder / "scene.toml")
    summ = json.loads((folder / "summary.json").read_text())
    sim = build(scene)
    _, state = read_checkpoint(folder / "checkpoint.npz", scene)
    sim.load_state(state)
    sim.vol[:] = sim.mass / sim.rho
    work = sim.body == sim.work
    failed = sim.failed.astype(bool) if sim.failed is not None else np.zeros(sim.n, bool)
    s, y0, t0 = sim.spacing, sim.X[:, 1], scene.t0
    fw = failed & work
    nf = int(fw.sum())
    chip = fw & (y0 > 1.5 * s) & (y0 < t0)
    line = fw & (np.abs(y0) <= 1.5 * s)
    sig = sim.sig
    sm = sig[:, :3].sum(1) / 3.0
    mats = sim.mats
    sf = np.array([flow_stress(e, mats[m, M_SY], mats[m, M_A], mats[m, M_N], mats[m, M_EL])
                   for e, m in zip(sim.eqps, sim.mat_id, strict=True)])
    q = np.array([von_mises(*row) for row in sig])
    plastic = work & ~failed & (sim.eqps > 0) & (q >= 0.95 * sf)
    mean = kernel_mean_pressure(sim, failed, work & ~failed)
    d = (sm - mean) / np.where(sf > 0, sf, 1.0)
    rms = float(np.sqrt(np.mean(d[plastic] ** 2))) if plastic.any() else None
    a, b = [], []
    nl = sim.nl
    for i in np.flatnonzero(plastic):
        for j in nl.nbr[i, :nl.nn[i]]:
            if plastic[j] and np.hypot(*(sim.x[i] - sim.x[j])) < 1.2 * s[i]:
                a.append(d[i])
                b.append(d[j])
    corr = float(np.corrcoef(a, b)[0, 1]) if len(a) > 2 else None
    tens = plastic & (sm > 0)
    st = summ.get("steady") or {}
    return {"folder": str(folder), "mass_scaling_factor": summ.get("mass_scaling_factor"),
            "Fc": st.get("Fc"), "Ft": st.get("Ft"), "n_failed": nf,
            "chip_share": chip.sum() / nf if nf else 0.0,
            "cut_line_share": line.sum() / nf if nf else 0.0,
            "n_plastic": int(plastic.sum()), "mode_rms": rms, "mode_corr": corr,
            "sm_raw_median": float(np.median(sm[tens])) if tens.any() else None,
            "sm_smooth_median": float(np.median(mean[tens])) if tens.any() else None}


def main(argv=None) -> int:
    for f in (argv if argv is not None else sys.argv[1:]):
        print(json.dumps(measure(Path(f))))
    return 0


if __name__ == "__main__":
    sys.exit(main())
