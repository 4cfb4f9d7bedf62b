"""Figure helpers (matplotlib, headless Agg): consistent look across the reports."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

METHOD_STYLE = {"sph": dict(color="#1f77b4", marker="o", label="SPH"),
                "fem": dict(color="#d62728", marker="s", label="FE (element deletion)")}


def figure(ncols=1, nrows=1, width=5.0, height=3.6, **kw):
    fig, axes = plt.subplots(nrows, ncols, figsize=(width * ncols, height * nrows),
                             squeeze=False, **kw)
    return fig, axes


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
