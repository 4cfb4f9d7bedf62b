"""Figure helpers (matplotlib, headless Agg): consistent look across the reports."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

METHOD_STYLE = {"sph": dict(color="#1f77b4", marker="o", label="SPH"),
                "fem": dict(color="#d62728", marker="s", label="FE (element death everywhere: erosion)"),
                "fem-remesh": dict(color="#2ca02c", marker="^",
                                   label="FE-remesh (adaptive remeshing, no deletion)")}


def figure(ncols=1, nrows=1, width=5.0, height=3.6, **kw):
    kw.setdefault("layout", "constrained")
    fig, axes = plt.subplots(nrows, ncols, figsize=(width * ncols, height * nrows),
                             squeeze=False, **kw)
    return fig, axes


def save(fig, path):
    fig.savefig(path, dpi=130)
    plt.close(fig)


def smooth(x, y, width):
    """Moving average of y(x) over a window ``width`` in x (centred; ends use what exists)."""
    import numpy as np

    x = np.asarray(x, float)
    y = np.asarray(y, float)
    if len(x) < 3 or width <= 0:
        return y
    c = np.concatenate([[0.0], np.cumsum(y)])
    lo = np.searchsorted(x, x - width / 2, side="left")
    hi = np.searchsorted(x, x + width / 2, side="right")
    return (c[hi] - c[lo]) / np.maximum(hi - lo, 1)


def history(ax, x, y, label, color=None, width=0.5):
    """A force history: raw samples thin and light, the moving average over ``width`` bold."""
    (line,) = ax.plot(x, y, lw=0.5, alpha=0.35, color=color)
    ax.plot(x, smooth(x, y, width), lw=1.6, color=line.get_color(), label=label)
