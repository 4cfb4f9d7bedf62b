r"""The fused internal-force pass of the FE model: velocity gradient → stress update → internal
force in one numba loop over the cells, from the nodal coordinates, velocities and the cell
node lists directly (no dolfinx in the step).

It computes what the dolfinx path computes (:class:`fem.forms.ForceForms`: the velocity
gradient through a ``fem.Expression``, the force by assembling the one compiled form), for the
same element — bilinear quadrilaterals, 2×2 Gauss points ``ξ_q`` and weights ``w_q`` of basix
on the reference square [0, 1]², nodes in dolfinx order ``(0,0), (1,0), (0,1), (1,1)``:

- ``N_a(s, t)`` = ``(1−s)(1−t), s(1−t), (1−s)t, st``; ``J = Σ_a x_a ⊗ ∇_ξ N_a`` at ``ξ_q``;
  ``∇N_a = J⁻ᵀ ∇_ξ N_a``;
- ``L = Σ_a v_a ⊗ ∇N_a`` and ``det J`` on the mid-step geometry ``x^{n+½}``
  (:func:`gradient_cells`, written to ``L`` (nc, nq, 5) as the Expression writes it);
- the stress update of the cells, :func:`fem.kernels.update_cells` — the very function the
  dolfinx path runs over all cells (mean-dilatation B-bar strain, the ``cutting.laws``
  material update, deletion, bulk viscosity, ``σ̃`` into ``sig_force``);
- ``f_a = Σ_q w_q |det J| σ̃_q ∇N_a`` on the end-of-step geometry ``x^{n+1}``
  (:func:`force_cells`; ``σ̃`` the (2, 2) tensor ``[σ̃xx σ̃xy; σ̃yx σ̃yy]`` of
  ``sig_force``), which is ``∫ σ̃ : ∇w_a dv`` of the form with the same quadrature rule,
  gathered into the geometry-numbered nodal force.

Layout: the cells go in chunks of :data:`CHUNK` consecutive cells (:func:`chunk`; with
threads, numba's share the chunks: :func:`fused_pass_threads`); per chunk the three phases run
back to back while its data is in cache, each cell's force ``fe`` (nc, 4, 2) is kept, and the
chunk's energy sums go to a row of ``chunk_sums``. Then the sums are added in chunk order and
each node gathers its cells' forces in cell order (:func:`node_cells`, :func:`gather_nodes`):
no two threads write the same entry, and the result is the same, bit for bit, on any number
of threads. (A call per cell instead of per chunk costs ~0.2 µs a cell in numba's reference
counting of the arrays it is handed; a chunk amortises it.) Threads: ``threads`` of
:class:`fem.model.ExplicitModel` (by default measured on the run's steps,
:mod:`cutting.threads`). Dead cells get no gradient and a zero force (their ``sig_force`` is
zero, as the assembled form integrates it). Only the owned cells
``c < n_force`` add force; in parallel (MPI) the caller completes the ghost nodes
(:meth:`fem.forms.ForceForms.complete`).
Tests: ``tests/fem/test_fused_force.py`` (equal to the assembled form and the Expression).
"""

from __future__ import annotations

import numba
import numpy as np
from numba import njit, prange

from .kernels import START_SUMS, store_sums, update_cells

#: cells per chunk of the fused pass (the unit of work of a thread)
CHUNK = 256


def use_threads(n: int) -> None:
    """Run numba's parallel regions on ``n`` threads from now on (a no-op when they do)."""
    if numba.get_num_threads() != n:
        numba.set_num_threads(n)


def node_cells(cells, n_force: int, nn: int):
    """``(ptr, ent)``: node ``n``'s corners among the first ``n_force`` cells are
    ``ent[ptr[n]:ptr[n+1]]`` (entries ``4c + a``, in cell order) — the gather of the force."""
    nodes = np.asarray(cells[:n_force], dtype=np.int64).ravel()
    ent = np.argsort(nodes, kind="stable").astype(np.int64)
    ptr = np.zeros(nn + 1, dtype=np.int64)
    ptr[1:] = np.cumsum(np.bincount(nodes, minlength=nn))
    return ptr, ent


def buffers(nc: int):
    """The pass's work arrays: ``fe`` (nc, 4, 2) cell forces, ``chunk_sums`` (chunks, 7)."""
    return np.zeros((nc, 4, 2)), np.zeros(((nc + CHUNK - 1) // CHUNK, 7))


@njit(cache=True)
def gradient_cells(c0, c1, xg, v, cn, pts, alive, L):
    """``L[c, q] = (∂vx/∂x, ∂vx/∂y, ∂vy/∂x, ∂vy/∂y, det J)`` at the points ``pts`` (nq, 2) of
    the live cells ``c0 ≤ c < c1`` on the geometry ``xg`` (nn, ≥2), from the velocity ``v``
    (nn, 2): ``L = (∂v/∂ξ) J⁻¹`` with ``∂(·)/∂s = (1−t)(·₁−·₀) + t(·₃−·₂)``,
    ``∂(·)/∂t = (1−s)(·₂−·₀) + s(·₃−·₁)`` of the nodal values (the Q1 map)."""
    for c in range(c0, c1):
        if not alive[c]:
            continue
        n0, n1, n2, n3 = cn[c, 0], cn[c, 1], cn[c, 2], cn[c, 3]
        x0, x1, x2, x3 = xg[n0, 0], xg[n1, 0], xg[n2, 0], xg[n3, 0]
        y0, y1, y2, y3 = xg[n0, 1], xg[n1, 1], xg[n2, 1], xg[n3, 1]
        u0, u1, u2, u3 = v[n0, 0], v[n1, 0], v[n2, 0], v[n3, 0]
        w0, w1, w2, w3 = v[n0, 1], v[n1, 1], v[n2, 1], v[n3, 1]
        for q in range(pts.shape[0]):
            s = pts[q, 0]
            t = pts[q, 1]
            j00 = (1.0 - t) * (x1 - x0) + t * (x3 - x2)  # ∂x/∂s
            j01 = (1.0 - s) * (x2 - x0) + s * (x3 - x1)  # ∂x/∂t
            j10 = (1.0 - t) * (y1 - y0) + t * (y3 - y2)
            j11 = (1.0 - s) * (y2 - y0) + s * (y3 - y1)
            us = (1.0 - t) * (u1 - u0) + t * (u3 - u2)
            ut = (1.0 - s) * (u2 - u0) + s * (u3 - u1)
            ws = (1.0 - t) * (w1 - w0) + t * (w3 - w2)
            wt = (1.0 - s) * (w2 - w0) + s * (w3 - w1)
            det = j00 * j11 - j01 * j10
            inv = 1.0 / det
            L[c, q, 0] = (us * j11 - ut * j10) * inv
            L[c, q, 1] = (ut * j00 - us * j01) * inv
            L[c, q, 2] = (ws * j11 - wt * j10) * inv
            L[c, q, 3] = (wt * j00 - ws * j01) * inv
            L[c, q, 4] = det


@njit(cache=True)
def force_cells(c0, c1, x, cn, pts, wq, alive, sf, fe):
    """``fe[c, a] = Σ_q w_q |det J| σ̃_q ∇N_a`` of the cells ``c0 ≤ c < c1`` on the geometry
    ``x``, ``σ̃`` from the force stress ``sf`` (nc, nq·4); zero for a dead cell. With
    ``det J · J⁻ᵀ = [[j11, −j10], [−j01, j00]]``: ``f_a = Σ_q (α_q ∂N_a/∂s + β_q ∂N_a/∂t)``,
    ``α = w (σ̃ [j11, −j01])``, ``β = w (σ̃ [−j10, j00])``, ``w = w_q |det J| / det J``."""
    for c in range(c0, c1):
        f0x = f0y = f1x = f1y = f2x = f2y = f3x = f3y = 0.0
        if alive[c]:
            n0, n1, n2, n3 = cn[c, 0], cn[c, 1], cn[c, 2], cn[c, 3]
            x0, x1, x2, x3 = x[n0, 0], x[n1, 0], x[n2, 0], x[n3, 0]
            y0, y1, y2, y3 = x[n0, 1], x[n1, 1], x[n2, 1], x[n3, 1]
            for q in range(pts.shape[0]):
                s = pts[q, 0]
                t = pts[q, 1]
                j00 = (1.0 - t) * (x1 - x0) + t * (x3 - x2)
                j01 = (1.0 - s) * (x2 - x0) + s * (x3 - x1)
                j10 = (1.0 - t) * (y1 - y0) + t * (y3 - y2)
                j11 = (1.0 - s) * (y2 - y0) + s * (y3 - y1)
                det = j00 * j11 - j01 * j10
                w = wq[q] if det > 0.0 else -wq[q]  # w_q |det J| / det J
                sxx = sf[c, 4 * q]
                sxy = sf[c, 4 * q + 1]
                syx = sf[c, 4 * q + 2]
                syy = sf[c, 4 * q + 3]
                ax = w * (sxx * j11 - sxy * j01)
                bx = w * (sxy * j00 - sxx * j10)
                ay = w * (syx * j11 - syy * j01)
                by = w * (syy * j00 - syx * j10)
                # ∂N/∂s = (−(1−t), 1−t, −t, t), ∂N/∂t = (−(1−s), −s, 1−s, s)
                f0x -= ax * (1.0 - t) + bx * (1.0 - s)
                f0y -= ay * (1.0 - t) + by * (1.0 - s)
                f1x += ax * (1.0 - t) - bx * s
                f1y += ay * (1.0 - t) - by * s
                f2x += bx * (1.0 - s) - ax * t
                f2y += by * (1.0 - s) - ay * t
                f3x += ax * t + bx * s
                f3y += ay * t + by * s
        fe[c, 0, 0] = f0x
        fe[c, 0, 1] = f0y
        fe[c, 1, 0] = f1x
        fe[c, 1, 1] = f1y
        fe[c, 2, 0] = f2x
        fe[c, 2, 1] = f2y
        fe[c, 3, 0] = f3x
        fe[c, 3, 1] = f3y


@njit(cache=True)
def gather_nodes(n0, n1, ptr, ent, fe, f):
    """``f[n] = Σ fe[c, a]`` over node ``n``'s corners (:func:`node_cells`), in cell order,
    for the nodes ``n0 ≤ n < n1``."""
    fe2 = fe.reshape(-1, 2)
    for n in range(n0, n1):
        fx = 0.0
        fy = 0.0
        for k in range(ptr[n], ptr[n + 1]):
            fx += fe2[ent[k], 0]
            fy += fe2[ent[k], 1]
        f[n, 0] = fx
        f[n, 1] = fy


@njit(cache=True)
def velocity_gradient(xg, v, cn, pts, alive, L):
    """:func:`gradient_cells` over all cells (a dead cell's ``L`` is left as it was)."""
    gradient_cells(0, cn.shape[0], xg, v, cn, pts, alive, L)


@njit(cache=True)
def internal_force(x, cn, pts, wq, n_force, alive, sf, fe, ptr, ent, f):
    """``f`` (nn, 2) ← the internal force of the live cells among the first ``n_force``."""
    force_cells(0, n_force, x, cn, pts, wq, alive, sf, fe)
    gather_nodes(0, f.shape[0], ptr, ent, fe, f)


@njit(cache=True)
def keep_geometry(x, xh):
    """``xh ← x[:, :2]``: the mid-step geometry the fused pass takes the gradient on."""
    for i in range(xh.shape[0]):
        xh[i, 0] = x[i, 0]
        xh[i, 1] = x[i, 1]


@njit(cache=True)
def chunk(k, x, xh, v, cn, qp, n_force, cells, pts, par, fe, chunk_sums):
    """Chunk ``k`` of the pass: :func:`gradient_cells` on the mid-step geometry ``xh`` (nn, 2),
    :func:`fem.kernels.update_cells` with ``par.dt`` (its sums into ``chunk_sums[k]``) and
    :func:`force_cells` (cells among the first ``n_force``) on the end-of-step geometry ``x``."""
    c0 = k * CHUNK
    c1 = min(c0 + CHUNK, cn.shape[0])
    gradient_cells(c0, c1, xh, v, cn, qp, cells.alive, cells.L)
    s0, s1, s2, s3, s4, s5, s6 = update_cells(c0, c1, cells, pts, par, START_SUMS)
    chunk_sums[k, 0] = s0
    chunk_sums[k, 1] = s1
    chunk_sums[k, 2] = s2
    chunk_sums[k, 3] = s3
    chunk_sums[k, 4] = s4
    chunk_sums[k, 5] = s5
    chunk_sums[k, 6] = s6
    force_cells(c0, min(c1, n_force), x, cn, qp, cells.wq, cells.alive, pts.sig_force, fe)


@njit(cache=True)
def add_chunk_sums(chunk_sums, acc):
    """The chunks' sums, in chunk order, into ``acc`` (:func:`fem.kernels.store_sums`)."""
    t0, t1, t2, t3, t4, t5, t6 = START_SUMS
    for k in range(chunk_sums.shape[0]):
        t0 += chunk_sums[k, 0]
        t1 += chunk_sums[k, 1]
        t2 += chunk_sums[k, 2]
        t3 += chunk_sums[k, 3]
        t4 += chunk_sums[k, 4]
        t5 += chunk_sums[k, 5]
        t6 = min(t6, chunk_sums[k, 6])
    store_sums(acc, (t0, t1, t2, t3, t4, t5, t6))


@njit(cache=True)
def fused_pass(x, xh, v, cn, qp, n_force, cells, pts, pars, acc, fe, chunk_sums, ptr, ent, f):
    """One pass over the cells, chunk by chunk (:func:`chunk`), then the energy sums into
    ``acc`` in chunk order and the nodal force ``f`` (:func:`gather_nodes`). ``cells``/``pts``/
    ``acc`` as for :func:`fem.kernels.update_stress`, ``pars`` a one-element array of its
    ``par`` record: it reproduces that function's results (state, ``sig_force``, ``acc``,
    ``L``); ``fe``, ``chunk_sums`` from :func:`buffers`, ``ptr``, ``ent`` from
    :func:`node_cells`. Serial: no numba threads (see :func:`fused_pass_threads`)."""
    for k in range(chunk_sums.shape[0]):
        chunk(k, x, xh, v, cn, qp, n_force, cells, pts, pars[0], fe, chunk_sums)
    add_chunk_sums(chunk_sums, acc)
    gather_nodes(0, f.shape[0], ptr, ent, fe, f)


@njit(cache=True, parallel=True)
def fused_pass_threads(x, xh, v, cn, qp, n_force, cells, pts, pars, acc, fe, chunk_sums, ptr,
                       ent, f):
    """:func:`fused_pass` with the chunks, then the nodes (in blocks of ``4 CHUNK``), shared
    by numba's threads (``prange``): the same result, bit for bit."""
    for k in prange(chunk_sums.shape[0]):
        chunk(k, x, xh, v, cn, qp, n_force, cells, pts, pars[0], fe, chunk_sums)
    add_chunk_sums(chunk_sums, acc)
    nn = f.shape[0]
    nb = 4 * CHUNK
    for b in prange((nn + nb - 1) // nb):
        gather_nodes(b * nb, min(nn, (b + 1) * nb), ptr, ent, fe, f)
