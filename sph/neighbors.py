r"""Cell-linked-list neighbour search with fixed-capacity (Verlet) buffers.

Particles are binned into square cells of side ``cs`` (about the smallest support ``2 h_min``)
by a counting sort (O(N)). Each particle ``i`` then scans the cells near it; a cell is skipped
when its box lies farther than ``h_i + h_max(cell) + skin`` (``h_max(cell)`` is the largest h in
the cell), so graded layouts cost no more than uniform ones. A pair is kept when
``r < h_i + h_j + skin`` (the symmetrised support ``2 h_ij`` plus a skin): the list stays valid
until some particle has moved ``skin / 2``.

Pairs of the same body go to ``nbr`` (the SPH kernel sums), pairs of different bodies to
``xnbr`` (contact only: no kernel coupling across bodies). Both lists are full and symmetric
(``j ∈ nbr[i] ⇔ i ∈ nbr[j]``), so every sum is a race-free per-particle gather. The buffers have
fixed capacity; the true counts are returned in ``nn`` / ``xnn`` and the driver re-allocates and
redoes the search when a count exceeds the capacity (the overflow flag is ``nn.max() > cap``).
Nothing is allocated inside the compiled loops.

Particle order is the builder's (each band's lattice row by row, then the tool): already cell
coherent, and Lagrangian neighbours stay neighbours. Measured (issue 12, 1 thread, CPU time a
step, shared machine at load ≈ 2): a Morton (cell) reordering gave 5.70 / 5.88 ms against
4.62 / 5.91 ms as built at 12 across t0, 21.9 / 13.3 against 20.1 / 14.7 ms at 24 — no gain —
and a random order 7.2 / 7.5 and 38.6 / 23.8 ms; so particles are not reordered, and output,
checkpoints and the index sets (clamp, tearing locus, tool) keep the builder's order.

The list also owns the buffers of the step's *pair geometry* (``pj``, ``pn``, ``pF``, ``pW``, the
capacity of ``nbr``): :func:`sph.physics.velocity_gradient` fills them once a step with the pairs
inside the support and their kernel values, which the later pair passes of the step read.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange


@njit(cache=True, parallel=True)
def find_pairs(x, h, body, skin, cs, x0, y0, nx, ny, hmax, cell_start, cell_part, cell_hmax,
               nbr, nn, xnbr, xnn):
    """Fill the same-body list ``nbr``/``nn`` and the cross-body list ``xnbr``/``xnn``."""
    n = x.shape[0]
    cap = nbr.shape[1]
    xcap = xnbr.shape[1]
    for i in prange(n):
        xi = x[i, 0]
        yi = x[i, 1]
        hi = h[i]
        bi = body[i]
        cx = min(max(int((xi - x0) / cs), 0), nx - 1)
        cy = min(max(int((yi - y0) / cs), 0), ny - 1)
        reach = int((hi + hmax + skin) / cs) + 1
        cnt = 0
        xc = 0
        for gy in range(max(cy - reach, 0), min(cy + reach + 1, ny)):
            ylo = y0 + gy * cs
            dy = max(ylo - yi, 0.0, yi - (ylo + cs))
            for gx in range(max(cx - reach, 0), min(cx + reach + 1, nx)):
                xlo = x0 + gx * cs
                dx = max(xlo - xi, 0.0, xi - (xlo + cs))
                c = gy * nx + gx
                rr = hi + cell_hmax[c] + skin
                if dx * dx + dy * dy >= rr * rr:
                    continue
                for k in range(cell_start[c], cell_start[c + 1]):
                    j = cell_part[k]
                    if j == i:
                        continue
                    ex = xi - x[j, 0]
                    ey = yi - x[j, 1]
                    lim = hi + h[j] + skin
                    if ex * ex + ey * ey < lim * lim:
                        if body[j] == bi:
                            if cnt < cap:
                                nbr[i, cnt] = j
                            cnt += 1
                        else:
                            if xc < xcap:
                                xnbr[i, xc] = j
                            xc += 1
        nn[i] = cnt
        xnn[i] = xc


class NeighbourList:
    """Owner of the cell grid and the neighbour buffers; :meth:`build` handles overflow."""

    def __init__(self, n, *, cap=32, xcap=8, skin, kernel_values=True):
        self.skin = float(skin)
        self.kernel_values = bool(kernel_values)  # whether pW (W of the pairs) is kept
        self.pn = np.zeros(n, dtype=np.int32)
        self._alloc_same(n, cap)
        self.nn = np.zeros(n, dtype=np.int32)
        self.xnbr = np.zeros((n, xcap), dtype=np.int32)
        self.xnn = np.zeros(n, dtype=np.int32)
        self.cell_id = np.zeros(n, dtype=np.int64)
        self.cell_part = np.zeros(n, dtype=np.int64)
        self._cells = 0
        self.builds = 0
        self.reallocations = 0

    def _alloc_same(self, n, cap):
        """The same-body list and its pair-geometry buffers, of capacity ``cap``."""
        self.nbr = np.zeros((n, cap), dtype=np.int32)
        self.pj = np.zeros((n, cap), dtype=np.int32)
        self.pF = np.zeros((n, cap), dtype=np.float64)
        self.pW = np.zeros((n, cap), dtype=np.float64) if self.kernel_values else None

    def build(self, x, h, body):
        """(Re)build both lists at positions ``x``; grows the buffers until nothing overflows."""
        n = x.shape[0]
        hmin = float(h.min())
        hmax = float(h.max())
        lo = x.min(axis=0)
        hi = x.max(axis=0)
        cs = 2.0 * hmin + self.skin
        # a far-flung particle must not blow up the grid: cap the number of cells
        span = np.maximum(hi - lo, cs)
        while (span[0] / cs + 1) * (span[1] / cs + 1) > 4 * n + 4096:
            cs *= 1.5
        nx = int(span[0] / cs) + 1
        ny = int(span[1] / cs) + 1
        if nx * ny + 1 > self._cells:
            self._cells = nx * ny + 1
            self.cell_start = np.zeros(self._cells, dtype=np.int64)
            self.cell_hmax = np.zeros(self._cells, dtype=np.float64)
        bin_cells(x, h, cs, lo[0], lo[1], nx, ny, self.cell_id, self.cell_start, self.cell_part,
                  self.cell_hmax)
        while True:
            find_pairs(x, h, body, self.skin, cs, lo[0], lo[1], nx, ny, hmax, self.cell_start,
                       self.cell_part, self.cell_hmax, self.nbr, self.nn, self.xnbr, self.xnn)
            m = int(self.nn.max()) if n else 0
            mx = int(self.xnn.max()) if n else 0
            if m <= self.nbr.shape[1] and mx <= self.xnbr.shape[1]:
                break
            self.reallocations += 1  # overflow: grow the buffers and redo the search
            if m > self.nbr.shape[1]:
                self._alloc_same(n, int(math.ceil(1.25 * m)) + 2)
            if mx > self.xnbr.shape[1]:
                self.xnbr = np.zeros((n, int(math.ceil(1.25 * mx)) + 2), dtype=np.int32)
        self.builds += 1
        self.x_ref = x.copy()

    def nbytes(self):
        return (self.nbr.nbytes + self.nn.nbytes + self.xnbr.nbytes + self.xnn.nbytes
                + self.cell_id.nbytes + self.cell_part.nbytes + self.pj.nbytes + self.pn.nbytes
                + self.pF.nbytes + (self.pW.nbytes if self.pW is not None else 0))


@njit(cache=True)
def bin_cells(x, h, cs, x0, y0, nx, ny, cell_id, cell_start, cell_part, cell_hmax):
    """Counting sort into cells: ``cell_part[cell_start[c]:cell_start[c + 1]]`` are the
    particles of cell c (in index order); ``cell_hmax[c]`` their largest h."""
    n = x.shape[0]
    nc = nx * ny
    for c in range(nc + 1):
        cell_start[c] = 0
    for c in range(nc):
        cell_hmax[c] = 0.0
    for i in range(n):
        gx = min(max(int((x[i, 0] - x0) / cs), 0), nx - 1)
        gy = min(max(int((x[i, 1] - y0) / cs), 0), ny - 1)
        c = gy * nx + gx
        cell_id[i] = c
        cell_start[c + 1] += 1
        if h[i] > cell_hmax[c]:
            cell_hmax[c] = h[i]
    for c in range(nc):
        cell_start[c + 1] += cell_start[c]
    # cell_start[c + 1] is now the end of cell c; fill backwards so each end moves to the start
    for i in range(n - 1, -1, -1):
        c = cell_id[i]
        cell_start[c + 1] -= 1
        cell_part[cell_start[c + 1]] = i
    # now cell_start[c + 1] is the start of cell c: shift down by one
    for c in range(nc):
        cell_start[c] = cell_start[c + 1]
    cell_start[nc] = n
