r"""Compile options of the SPH pair passes (numba), written once.

:data:`PAIR_PASS` is for the passes that sum over the step's pairs (internal force,
conservative smoothing): ``fastmath={"reassoc"}`` lets the compiler split each per-particle
sum into independent partial sums (the loop is then bound by throughput, not by the latency of
one chain of additions); ``error_model="numpy"`` makes a division by zero give ±inf / NaN (which
the run's finiteness check catches) instead of a Python exception, so there is no test and
branch at each division. No other fast-math flag is set: NaN and inf keep their IEEE meaning,
and no operation is contracted or approximated. Reassociation changes the sums' rounding (the
order of the terms of a particle's sum), not their value beyond it; the order does not depend on
the thread count, so a run is the same on 1 and on 2 threads.

Measured on the baseline at 16 across t0 (10,190 particles, in contact, 1 thread, idle), the
same branch-free loops compiled without and with ``reassoc``: internal force 1.56 → 1.10 ms,
conservative smoothing 1.50 → 1.08 ms a step (from the loops as they were before issue 12's
rewrite, with branches and the default options: 1.73 and 1.47 ms; ``notes/issue12_speed.md``).
The velocity-gradient pass gains nothing from it (its pair-geometry loop branches on the
support and on the kernel's pieces) and keeps the default options.
"""

#: options of :func:`numba.njit` for a parallel pass over the step's pairs
PAIR_PASS = dict(cache=True, parallel=True, error_model="numpy", fastmath={"reassoc"})
