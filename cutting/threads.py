r"""How many threads a compiled step uses (the SPH step, the FE fused pass): measured on the
run's own steps, not a fixed rule. One chooser, both engines.

Whether a second thread pays depends on the particle count, the effects, the machine and what
else runs on it. Measured on the 2-core development machine (December, issue 12): the baseline
at 12 across t0 (5,730 particles), 300 steps: 3.3 ms/step on 1 thread, 1.58 ms on 2 (2.1×) at
load 0.7 in one measurement, 3.36 and 1.87 ms (1.8×) in the idle benchmark of the issue's note
(``python -m benchmarks sph``; the two-thread time varies by ~30 % from run to run on this VM,
the one-thread time by a few %) — the old fixed rule (one thread per 8000 particles) gave it
one thread, and one up to 16k particles; with other processes busy on the cores (load 1.7–5),
the calibration below measured 12.8 ms/step on 1 thread against 169 ms on 2 at 12 across t0,
and 10.5 against 170 ms at 16 (10,190 particles): every parallel region then waits for a
scheduler time slice of its second thread. No particle count separates the two cases, so the
:class:`ThreadChooser` times the run's steps:

* **calibration** — the first ``2 · (warm + samples)`` steps cycle through the candidates
  (1, the cap ``CUTBENCH_THREADS`` or numba's threads, and half the cap), each step on one of
  them; per candidate the first ``warm`` steps are not timed (the thread pool starts, caches
  fill), the median wall time of the other ``samples`` decides;
* **re-checks** — every ``recheck`` steps, ``samples`` steps on each candidate again, so that a
  run that started on an idle machine leaves the second core when someone else takes it (and
  takes it back later);
* the choice: the fastest candidate, but more threads only when they are at least
  ``margin`` (5 %) faster than fewer — a core is not taken for noise;
* ``block``: a sample is the wall time of ``block`` consecutive steps on one candidate, for a
  step whose cost repeats over a cycle (particle shifting every ``k`` steps: ``block = k``,
  so each sample holds one shifted step; stepped one by one, the candidates alternating with
  period 2 and the shift with period 4, every shifted step fell on the same candidate, and the
  baseline at 24 across t0 timed 11.8 ms/step on 1 thread against 11.6 on 2 and ran on one).

The steps are real steps of the run: every compiled SPH phase is a race-free per-particle
gather, and the FE fused pass (:mod:`fem.fused`) sums chunk by chunk in a fixed order, so the
state after a step is bit for bit the same whatever the thread count
(``tests/sph/test_sph_speed.py``, ``tests/fem/test_fused_force.py`` pin it). FE, idle 2-core
machine (``python -m benchmarks fem``): baseline at 12 across t0, 5,158 cells, 1.60 ms/step
on 1 thread, 1.26 on 2. ``threads`` given to the engine fixes the count (no measuring).
"""

from __future__ import annotations

import os
import statistics
import time

import numba


def thread_cap() -> int:
    """Most threads the engine may use: ``CUTBENCH_THREADS`` (the study runner's cap), else all
    of numba's threads."""
    cap = int(os.environ.get("CUTBENCH_THREADS", numba.config.NUMBA_NUM_THREADS))
    return max(1, min(cap, numba.config.NUMBA_NUM_THREADS))


class ThreadChooser:
    """Picks the thread count of each step from timed steps (module docstring).

    Use: ``t = chooser.threads_for_step()`` before a step, ``chooser.record(t, seconds)``
    after it. ``chosen`` is the count for the steps outside the measurements;
    :meth:`report` gives the figures for the run's summary."""

    def __init__(self, cap: int | None = None, *, warm: int = 2, samples: int = 6,
                 recheck: int = 3000, margin: float = 0.05, block: int = 1):
        cap = thread_cap() if cap is None else max(1, int(cap))
        self.candidates = sorted({1, max(1, cap // 2), cap})
        self.warm, self.samples, self.recheck, self.margin = warm, samples, recheck, margin
        self.block = max(1, int(block))
        self._acc = 0.0
        self.chosen = self.candidates[-1] if len(self.candidates) == 1 else 1
        self.checks = 0
        self.median_s: dict[int, float] = {}
        self._plan: list[tuple[int, bool]] = []
        self._times: dict[int, list[float]] = {}
        self._since = 0
        if len(self.candidates) > 1:
            self._start(self.warm)

    def _start(self, warm: int):
        """Queue a measurement: per candidate ``warm`` untimed then ``samples`` timed blocks
        of ``block`` steps, the candidates interleaved block by block (slow drifts of the load
        hit all alike); a plan entry is (threads, timed, last step of its block)."""
        plan = []
        b = self.block
        for k in range(warm + self.samples):
            for t in self.candidates:
                plan += [(t, k >= warm, j == b - 1) for j in range(b)]
        self._plan = plan[::-1]  # popped from the end
        self._times = {t: [] for t in self.candidates}
        self._acc = 0.0

    def threads_for_step(self) -> int:
        """Thread count for the next step."""
        if self._plan:
            return self._plan[-1][0]
        return self.chosen

    def record(self, threads: int, seconds: float) -> None:
        """The step just taken ran on ``threads`` in ``seconds`` (wall)."""
        if self._plan:
            t, timed, last = self._plan.pop()
            if timed and t == threads:
                self._acc += seconds
                if last:
                    self._times[t].append(self._acc / self.block)
                    self._acc = 0.0
            if not self._plan:
                self._decide()
            return
        self._since += 1
        if len(self.candidates) > 1 and self._since >= self.recheck:
            self._start(1)

    def _decide(self):
        med = {t: statistics.median(v) for t, v in self._times.items() if v}
        best = self.candidates[0]
        for t in self.candidates[1:]:  # more threads only when clearly faster
            if t in med and med[t] < (1.0 - self.margin) * med[best]:
                best = t
        self.chosen = best
        self.median_s = med
        self.checks += 1
        self._since = 0

    def report(self) -> dict:
        """``{"rule", "candidates", "chosen", "checks", "ms_per_step", "block"}`` (the last
        measurement's median wall time per step of each candidate, over blocks of ``block``
        steps)."""
        return {"rule": "measured", "candidates": self.candidates, "chosen": self.chosen,
                "checks": self.checks,
                "ms_per_step": {str(t): 1e3 * s for t, s in self.median_s.items()},
                "block": self.block}


class ChosenThreads:
    """Mixed into an engine that steps on numba threads (:class:`sph.engine.Simulation`,
    :class:`fem.model.ExplicitModel`): it holds ``_chooser`` (a :class:`ThreadChooser`, or None
    for a fixed count) and ``_threads`` (the count of the current step)."""

    _chooser: ThreadChooser | None = None
    _threads: int = 1

    @property
    def threads(self) -> int:
        """Threads of the steps: the fixed count, or the :class:`ThreadChooser`'s choice;
        setting it fixes the count (no more measuring)."""
        return self._chooser.chosen if self._chooser is not None else self._threads

    @threads.setter
    def threads(self, value: int):
        self._chooser = None
        self._threads = int(value)

    def _timed_step(self, body, *args):
        """One step ``body(*args)`` on the thread count the chooser gives it, its wall time
        recorded for the chooser (a fixed count: just the step)."""
        chooser = self._chooser
        if chooser is None:
            return body(*args)
        self._threads = chooser.threads_for_step()
        wall0 = time.perf_counter()
        out = body(*args)
        chooser.record(self._threads, time.perf_counter() - wall0)
        return out

    def thread_report(self) -> dict:
        """How the thread count was chosen (:meth:`ThreadChooser.report`, or ``{"rule":
        "fixed", "chosen": n}``)."""
        if self._chooser is None:
            return {"rule": "fixed", "chosen": self._threads}
        return self._chooser.report()
