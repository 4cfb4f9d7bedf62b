"""The progress of a long run (stderr, through tqdm): simulated time, steps/s, ETA.

    bar = Progress(t_end, label="baseline sph")
    bar.update(t, steps)          # call as often as you like
    bar.close(status)

On a terminal a tqdm bar is redrawn in place (at most every 0.5 s); otherwise (CI, a log
file) the same text, tqdm's ``format_meter`` of it, is printed as a plain line every
``log_every`` seconds. The bar counts simulated seconds from ``t_start`` to ``t_end``, so its
ETA is tqdm's, from the simulated time per wall second; steps and steps/s follow it.
``close`` prints the final state with the run's status.
"""

from __future__ import annotations

import sys
import time

from tqdm import tqdm

#: the bar's text: fraction, bar, simulated time, elapsed and ETA, then (tqdm's postfix, after
#: a comma) steps, steps/s and the driver's notes
BAR_FORMAT = ("{desc} {percentage:5.1f}%|{bar:20}| t={n:.4g}/{total:.4g} s  "
              "elapsed {elapsed}  ETA {remaining}{postfix}")


class Progress:
    """Progress of a run towards the simulated end time ``t_end`` [s]."""

    def __init__(self, t_end: float, *, label: str = "", stream=None, enabled: bool = True,
                 log_every: float = 10.0, t_start: float = 0.0, steps_start: int = 0):
        self.t_end = float(t_end)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.log_every = log_every
        self.t_start = t_start
        self.steps_start = steps_start
        self.t = t_start
        self.steps = steps_start
        self.t0_wall = time.perf_counter()
        self._last = self.t0_wall
        self._bar = None
        if enabled and self.tty:
            self._bar = tqdm(total=self.t_end, initial=t_start, desc=label, file=self.stream,
                             bar_format=BAR_FORMAT, mininterval=0.5, dynamic_ncols=True,
                             leave=True)

    def _postfix(self, extra: str) -> str:
        wall = time.perf_counter() - self.t0_wall
        rate = (self.steps - self.steps_start) / wall if wall > 0 else 0.0
        text = f"{self.steps} steps, {rate:,.0f} steps/s"
        return f"{text}, {extra}" if extra else text

    def update(self, t: float, steps: int, extra: str = "") -> None:
        if not self.enabled:
            return
        t = min(t, self.t_end)  # the last step may end a hair past t_end
        advance = t - self.t
        self.t, self.steps = t, steps
        now = time.perf_counter()
        if self._bar is not None:
            if now - self._last >= self._bar.mininterval:  # the text for the next redraw
                self._last = now
                self._bar.set_postfix_str(self._postfix(extra), refresh=False)
            self._bar.update(advance)
            return
        if now - self._last >= self.log_every:
            self._last = now
            self._line(extra)

    def _line(self, extra: str) -> None:
        """One plain line: the bar's text for the current state."""
        wall = time.perf_counter() - self.t0_wall
        rate = (self.t - self.t_start) / wall if wall > 0 and self.t > self.t_start else None
        line = tqdm.format_meter(self.t, self.t_end, wall, prefix=self.label, rate=rate,
                                 bar_format=BAR_FORMAT, postfix=self._postfix(extra))
        self.stream.write(line + "\n")
        self.stream.flush()

    def close(self, status: str = "") -> None:
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.set_postfix_str(self._postfix(status), refresh=False)
            self._bar.refresh()
            self._bar.close()
            self._bar = None
            return
        self._line(status)
