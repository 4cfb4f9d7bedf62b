"""Interleaved, repeated timing of several steppers in one process, and its statistics.

Wall times of whole runs made one at a time (or two at a time on a shared machine) mix the cost
of a step with whatever else the machine did meanwhile. Here every variant lives in the same
process and the timing alternates between them in short blocks,

    round 0:  A B C      round 1:  B C A      round 2:  C A B   ...

(each round starts one variant later, so no variant always follows the same one), so a change of
machine load falls on all variants alike. The cost of a variant relative to the reference is
taken *per round* (its block against the reference's block of the same round) before the median
over rounds, which cancels load drifts slower than one round.

:func:`interleave` records, per variant and round, the wall time per step (``time.perf_counter``)
and the process CPU time per step (``time.process_time``: all threads of this process, so it
is not inflated by time the scheduler gave other processes). :func:`summarise` gives the median,
the quartiles (numpy's linear interpolation) and the extremes of both, and of the paired ratio.
A stepper that returns a status (e.g. ``"distorted"``) stops; the block it stopped in is
dropped, and the rounds it completed are kept.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

#: the figures :func:`spread` reports
STATS = ("median", "q1", "q3", "min", "max")


def interleave(steppers: dict[str, Callable[[], object]], block: int, rounds: int, *,
               clock=time.perf_counter, cpu_clock=time.process_time) -> dict[str, dict]:
    """Time ``rounds`` rounds of ``block`` steps of every stepper, interleaved.

    ``steppers``: label → a function doing one step and returning None (or a status that stops
    that stepper). Returns label → ``{"wall": [s/step per round], "cpu": [...], "round":
    [round index of each entry], "status": None or the stop status, "stopped_round": int or
    None}``.
    """
    if block < 1 or rounds < 1:
        raise ValueError("block and rounds must be at least 1")
    labels = list(steppers)
    out = {k: {"wall": [], "cpu": [], "round": [], "status": None, "stopped_round": None}
           for k in labels}
    for r in range(rounds):
        k0 = r % len(labels)
        for label in labels[k0:] + labels[:k0]:
            rec = out[label]
            if rec["status"] is not None:
                continue
            step = steppers[label]
            w0, c0 = clock(), cpu_clock()
            for _ in range(block):
                st = step()
                if st is not None:
                    rec["status"], rec["stopped_round"] = str(st), r
                    break
            w1, c1 = clock(), cpu_clock()
            if rec["status"] is None:
                rec["wall"].append((w1 - w0) / block)
                rec["cpu"].append((c1 - c0) / block)
                rec["round"].append(r)
    return out


def spread(values) -> dict | None:
    """Median, quartiles and extremes of ``values`` (None when empty)."""
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        return None
    q1, med, q3 = np.percentile(v, [25, 50, 75])
    return {"median": float(med), "q1": float(q1), "q3": float(q3),
            "min": float(v.min()), "max": float(v.max()), "n": int(v.size)}


def paired_ratios(samples: dict[str, dict], label: str, ref: str, clock: str = "wall"
                  ) -> list[float]:
    """``label``'s s/step over ``ref``'s in each round both completed."""
    by_round = dict(zip(samples[ref]["round"], samples[ref][clock], strict=True))
    return [t / by_round[r] for r, t in zip(samples[label]["round"], samples[label][clock],
                                            strict=True) if r in by_round and by_round[r] > 0]


def summarise(samples: dict[str, dict], ref: str) -> dict[str, dict]:
    """Per label: ``s_per_step`` and ``cpu_s_per_step`` (:func:`spread` over rounds),
    ``ratio`` and ``cpu_ratio`` (:func:`spread` of the paired ratio to ``ref``), ``rounds``,
    ``status``."""
    out = {}
    for label, rec in samples.items():
        out[label] = {
            "s_per_step": spread(rec["wall"]),
            "cpu_s_per_step": spread(rec["cpu"]),
            "ratio": spread(paired_ratios(samples, label, ref, "wall")),
            "cpu_ratio": spread(paired_ratios(samples, label, ref, "cpu")),
            "rounds": len(rec["wall"]),
            "status": rec["status"],
            "stopped_round": rec["stopped_round"],
        }
    return out
