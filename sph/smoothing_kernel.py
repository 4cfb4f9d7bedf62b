r"""The cubic-spline (M4) smoothing kernel in 2D, with symmetrised smoothing length.

Monaghan & Lattanzio (1985), support 2h, 2D normalisation σ = 10 / (7π h²)::

    W(q, h) = σ (1 − 3/2 q² + 3/4 q³)       0 ≤ q < 1
    W(q, h) = σ / 4 (2 − q)³                1 ≤ q < 2          q = r / h
    W(q, h) = 0                             q ≥ 2

For a pair (i, j) the kernel is evaluated with ``h_ij = (h_i + h_j) / 2`` (variable h,
symmetrised), so ``W_ij = W_ji`` and ``∇_i W_ij = −∇_j W_ji`` bit for bit: pair forces are exactly
antisymmetric. :func:`grad_factor` returns ``F = (1/r) dW/dr`` so that ``∇_i W_ij = F (x_i − x_j)``
(finite at r = 0).
"""

from __future__ import annotations

import math

from numba import njit

SIGMA_2D = 10.0 / (7.0 * math.pi)


@njit(cache=True)
def scales(h):
    """``(σ/h⁴, σ/h², 1/h)``: the normalisations of :func:`grad_factor_s` and
    :func:`w_cubic_s` and the reciprocal they take, formed once here for every caller (a
    particle's own are set up once, :func:`sph.physics.kernel_scales`), so a cached value and a
    direct evaluation are the same bits."""
    ih = 1.0 / h
    return SIGMA_2D * (ih * ih) * (ih * ih), SIGMA_2D * ih * ih, ih


@njit(cache=True)
def w_cubic(r, h):
    """W(r, h) [1/m²] of the 2D cubic spline."""
    _, sW, ih = scales(h)
    return w_cubic_s(r, ih, sW)


@njit(cache=True)
def grad_factor(r, h):
    """F = (1/r) ∂W/∂r [1/m⁴]: ``∇_i W_ij = F (x_i − x_j)``; F ≤ 0 inside the support."""
    sF, _, ih = scales(h)
    return grad_factor_s(r, h, ih, sF)


@njit(cache=True)
def w_cubic_s(r, ih, s):
    """:func:`w_cubic` with ``ih = 1/h`` and the normalisation ``s = σ/h²`` given
    (:func:`scales`)."""
    q = r * ih
    if q < 1.0:
        return s * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
    if q < 2.0:
        t = 2.0 - q
        return 0.25 * s * t * t * t
    return 0.0


@njit(cache=True)
def grad_factor_s(r, h, ih, s):
    """:func:`grad_factor` with ``ih = 1/h`` and ``s = σ/h⁴`` given (:func:`scales`).
    ``q = r·(1/h)`` and, on the outer piece, ``1/q = h/r``: one division a pair (the pair
    passes are bound by the divider)."""
    q = r * ih
    if q < 1.0:
        return s * (-3.0 + 2.25 * q)
    if q < 2.0:
        t = 2.0 - q
        return -0.75 * s * t * t * (h / r)
    return 0.0


@njit(cache=True)
def inv_w_spacing(q0):
    """``1/W(q0, 1)``: with ``W(Δp, h) = W(Δp/h, 1)/h²`` (the kernel's h⁻² normalisation),
    the ratio ``W_ij / W(Δp, h_ij)`` of Monaghan's artificial stress and of the shifting's
    repulsion is :func:`w_over_w_spacing` ``(W_ij, h_ij, inv_w_spacing(Δp/h))``."""
    return 1.0 / w_cubic(q0, 1.0)


@njit(cache=True)
def w_over_w_spacing(w, hij, iw0):
    """``W_ij / W(Δp, h_ij) = W_ij h_ij² / W(Δp/h, 1)`` (``iw0`` from :func:`inv_w_spacing`):
    no kernel evaluation a pair."""
    return w * hij * hij * iw0
