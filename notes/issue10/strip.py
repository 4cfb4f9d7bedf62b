"""Issue 10 (window): a run's frames at chosen travels side by side (ε̄p, failed particles in
red), zoomed wide enough to show the chip's curl and its contact with the rake face.

    PYTHONPATH=$PWD python notes/issue10/strip.py RUN_FOLDER OUT.png 2 4 6 ...   (travel, t0)

``ZOOM=l,r,b,a`` in the environment sets the view in t0 around the tool tip (default 2,5,1,7).
"""

from __future__ import annotations

import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from cutting import scene_io  # noqa: E402
from studies.frames import draw, frame_files, read_frame  # noqa: E402


def main(folder, out, travels) -> None:
    scene = scene_io.load(f"{folder}/scene.toml")
    t0, V = scene.t0, scene.process.cutting_speed
    files = frame_files(folder)
    zoom = tuple(float(v) for v in os.environ.get("ZOOM", "2,5,1,7").split(","))
    ft = np.array([t for t, _ in files]) * V / t0
    ncol = min(4, len(travels))
    nrow = -(-len(travels) // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.0 * ncol, 4.4 * nrow), squeeze=False)
    for ax in axes.flat[len(travels):]:
        ax.set_visible(False)
    for ax, x in zip(axes.flat, travels, strict=False):
        k = int(np.argmin(np.abs(ft - x)))
        fr = read_frame(*files[k])
        draw(ax, fr, scene, vmax=3.0, zoom=zoom,
             title=f"{scene.resolution.cells_across_t0} across, {ft[k]:.1f} t0")
        bad = (fr.point_data["failed"] > 0.5) & (fr.point_data["body"] == 0)
        ax.scatter(fr.points[bad, 0] * 1e3, fr.points[bad, 1] * 1e3, s=1.5, c="red",
                   linewidths=0, zorder=4)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], [float(v) for v in sys.argv[3:]])
