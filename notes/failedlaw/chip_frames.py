"""Issue 10 (window): what the chip does frame by frame in an SPH run folder.

Per frame: travel [t0], Fc_contact averaged over ±0.15 t0 of history around the frame [N/mm],
tool–chip contact length along the rake face [t0] (workpiece particles whose signed distance
to the undeformed tool outline is below 0.6 fine spacings — the contact law acts below 0.5 —
farthest projection up the rake face from the sharp corner), the number of such particles,
the chip thickness t_c [t0] and ratio r = t0/t_c (:func:`cutting.chip.chip_measures`), the
speed ratio of the chip in contact 1.5–3.5 t0 up the rake (|v|/V: r by mass conservation in a
steady chip), the stagnation area within t0 of the tip (|v| < 0.1 V) [spacing²], failed
workpiece particles within 2 t0 of the tip, ``touch_failed`` the failed share of the particles
touching the rake face more than 0.5 t0 up from the corner, failed share inside the chip body; ``head``: the
chip's farthest point up the rake face [t0] (projection from the sharp corner: the chip head
is past the top of the rake face when it exceeds the face's length, printed in the title);
``cover``: the share of the 0.5 t0 bins along the rake face under the chip (from the corner to
the head or the face's top) that hold a touching particle (1: the chip lies on the face
along its length; low: it arches off the face between the tip and its head); ``nbr``: the
mean number of workpiece particles within 1.5 spacings of those points (8 on the intact
lattice, fewer on a free surface or where the chip opens voids); ``fill``: their count × s²
over the area t_c × 2 t0 they are measured in (1: a dense chip; < 1: voids, or t_c inflated);
``flux``: fill × v_ratio × t_c / t0, the chip's mass flux over the uncut layer's (1 in a
steady chip of constant density).

    PYTHONPATH=$PWD python notes/issue10/chip_frames.py RUN_FOLDER [RUN_FOLDER ...]
"""

from __future__ import annotations

import sys

import numpy as np

from cutting import chip, scene_io
from cutting import tool as tool_mod
from cutting.results import read_history
from studies.frames import frame_files, read_frame


def frame_row(fr, scene, hist) -> dict:
    t0, s = scene.t0, scene.fine_spacing
    V = scene.process.cutting_speed
    wp = fr.point_data["body"] == 0
    p = fr.points[wp]
    v = fr.point_data["velocity"][wp, :2]
    failed = fr.point_data["failed"][wp] > 0.5
    g = scene.tool.geometry()
    d = np.array([tool_mod.signed_distance(g, x, y)[0] for x, y in p])
    corner = scene.tool.corners()["sharp"]
    up, nrm = chip.rake_frame(scene.tool.rake)
    q = p - corner
    along = q @ up
    touch = (d < 0.6 * s) & (along > -0.5 * s) & (q @ nrm > -s)
    lc = float(along[touch].max()) / t0 if touch.any() else 0.0
    m = chip.chip_measures(p, scene, failed)
    dist = q @ nrm
    sel = (p[:, 1] > t0 + 0.5 * s) & (along >= 1.5 * t0) & (along <= 3.5 * t0) & (dist > 0) & (
        dist < 8 * t0)  # the points chip.chip_thickness measures
    vr = float(np.mean(v[sel] @ up) / V) if sel.sum() >= 3 else float("nan")
    above = p[:, 1] > t0 + 0.5 * s
    head = float(along[above].max()) / t0 if above.any() else 0.0
    face = float(np.linalg.norm(scene.tool.corners()["P2"] - corner)) / t0
    edges = np.arange(0.0, min(head, face) - 0.25, 0.5)  # 0.5 t0 bins under the chip
    hit = np.histogram(along[touch] / t0, bins=np.append(edges, edges[-1] + 0.5))[0] if len(
        edges) else np.zeros(0)
    cover = float(np.mean(hit > 0)) if len(hit) else float("nan")
    gap = float(dist[sel].min() - 0.5 * s) / t0 if sel.sum() >= 3 else float("nan")
    i, j = chip.neighbour_pairs(p, 1.5 * s)
    nb = np.bincount(i, minlength=len(p)) + np.bincount(j, minlength=len(p))
    nbr = float(np.mean(nb[sel])) if sel.sum() >= 3 else float("nan")
    fill = float(sel.sum() * s * s / (tc * 2.0 * t0)) if (tc := chip.chip_thickness(
        p, scene.tool.rake, t0, s, origin=corner)) else float("nan")
    stag = chip.stagnation_area(p, v, V, s, radius=t0, origin=corner) / s**2
    near = np.hypot(q[:, 0], q[:, 1]) < 2 * t0
    face_touch = touch & (along > 0.5 * t0)  # on the rake face, past the corner
    tf = float(np.mean(failed[face_touch])) if face_touch.any() else float("nan")
    travel = fr.time * V / t0
    th = np.asarray(hist["time"]) * V / t0
    w = np.abs(th - travel) <= 0.15
    fc = float(np.mean(hist["Fc_contact"][w])) / 1e3 if w.any() else float("nan")
    tc = m["chip_thickness"]
    return {"travel": travel, "Fc": fc, "lc": lc, "n_touch": int(touch.sum()),
            "tc": (tc / t0) if tc else float("nan"), "r": m["chip_thickness_ratio"] or float("nan"),
            "v_ratio": vr, "gap": gap, "head": head, "cover": cover, "nbr": nbr,
            "fill": fill, "flux": fill * vr * tc / t0 if tc else float("nan"),
            "stag": stag, "failed_tip": int((failed & near).sum()),
            "touch_failed": tf,
            "failed_in_chip": m["failed_in_chip_share"] or 0.0,
            "components": m["chip_components"]}


def main(folders) -> None:
    cols = ("travel", "Fc", "head", "lc", "cover", "n_touch", "tc", "r", "gap", "v_ratio",
            "nbr", "fill", "flux",
            "stag", "failed_tip", "touch_failed", "failed_in_chip", "components")
    for folder in folders:
        scene = scene_io.load(f"{folder}/scene.toml")
        hist = read_history(f"{folder}/history.csv")
        face = float(np.linalg.norm(scene.tool.corners()["P2"] - scene.tool.corners()["sharp"]))
        print(f"# {folder}  ({scene.resolution.cells_across_t0} across t0; rake face "
              f"{face / scene.t0:.2f} t0 long)")
        print("| " + " | ".join(cols) + " |")
        print("|" + "---|" * len(cols))
        for t, path in frame_files(folder):
            r = frame_row(read_frame(t, path), scene, hist)
            print("| " + " | ".join(f"{r[c]:.3g}" if isinstance(r[c], float) else str(r[c])
                                    for c in cols) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
