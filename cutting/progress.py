"""A plain progress line for long runs: simulated time, steps/s, ETA (stderr, no dependency).

    bar = Progress(t_end, label="baseline sph")
    bar.update(t, steps)          # call as often as you like; redraws at most every 0.5 s
    bar.close(status)

On a terminal the line is redrawn in place; otherwise (CI, a log file) a line is printed every
``log_every`` seconds.
"""

from __future__ import annotations

import sys
import time


def _fmt_time(s: float) -> str:
    if s != s or s == float("inf"):
        return "--:--"
    s = int(s)
    h, rem = divmod(s, 3600)
    m, sec = divmod(rem, 60)
    return f"{h:d}:{m:02d}:{sec:02d}" if h else f"{m:02d}:{sec:02d}"


class Progress:
    """Progress of a run towards the simulated end time ``t_end`` [s]."""

    def __init__(self, t_end: float, *, label: str = "", stream=None, enabled: bool = True,
                 log_every: float = 10.0, t_start: float = 0.0, steps_start: int = 0):
        self.t_end = float(t_end)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.min_interval = 0.5 if self.tty else log_every
        self.t0_wall = time.perf_counter()
        self.t_start = t_start
        self.steps_start = steps_start
        self._last = -1e9
        self.t = t_start
        self.steps = steps_start

    def update(self, t: float, steps: int, extra: str = "") -> None:
        self.t, self.steps = t, steps
        now = time.perf_counter()
        if not self.enabled or now - self._last < self.min_interval:
            return
        self._last = now
        self._draw(now, extra)

    def _draw(self, now, extra="", end=""):
        wall = now - self.t0_wall
        frac = min(max((self.t - self.t_start) / max(self.t_end - self.t_start, 1e-300), 0), 1)
        rate = (self.steps - self.steps_start) / wall if wall > 0 else 0.0
        eta = wall * (1 - frac) / frac if frac > 0 else float("inf")
        done = int(30 * frac)
        line = (f"{self.label} [{'#' * done}{'.' * (30 - done)}] {100 * frac:5.1f}%  "
                f"t={self.t:.4g}/{self.t_end:.4g} s  {self.steps} steps  {rate:,.0f} steps/s  "
                f"elapsed {_fmt_time(wall)}  ETA {_fmt_time(eta)}")
        if extra:
            line += f"  {extra}"
        if self.tty:
            self.stream.write("\r" + line + "\x1b[K" + end)
        else:
            self.stream.write(line + "\n")
        self.stream.flush()

    def close(self, status: str = "") -> None:
        if not self.enabled:
            return
        self._draw(time.perf_counter(), status, end="\n" if self.tty else "")
