"""The peak memory a run reports is its own, not its parent's."""

import subprocess
import sys

import numpy as np

from cutting.results import peak_rss_mb

CHILD = ("import resource; from cutting.results import peak_rss_mb; "
         "print(peak_rss_mb(), resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)")


def test_a_child_of_a_large_process_reports_its_own_peak():
    """This process holds 400 MiB more than a fresh interpreter; a child started from it
    reports its own peak (VmHWM), well under that, where Linux's ru_maxrss, carried across
    exec, reports at least the parent's size."""
    big = np.ones(400 * 1024 ** 2 // 8)  # touched: resident
    parent = peak_rss_mb()
    assert parent > 400
    r = subprocess.run([sys.executable, "-c", CHILD], capture_output=True, text=True, check=True)
    own, maxrss = map(float, r.stdout.split())
    assert own < parent - 300
    assert maxrss >= parent - 50 or maxrss == own  # the inherited reading (or a kernel without it)
    del big
